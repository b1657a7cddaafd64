#pragma once
// The EnvDrop speaker (docs/speaker.md) in libtorch, device-agnostic.
//
// Encoder: feature dropout on the visual dims; a bi-LSTM over the action features of the steps;
// soft-dot attention of each step's state over that step's 36 view features, tanh(W[ctx; h]);
// a second bi-LSTM. Decoder: word embedding, LSTM initialised from the encoder's final state,
// soft-dot attention over the encoder states (length-masked), dropout, linear to the vocabulary.
#include <functional>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "navforge/nn/dropout.h"

namespace navforge {

struct SpeakerConfig {
  int feature_dim = 2048 + 128;  // F: the store's D plus the 128-d orientation
  int store_dim = 2048;          // D: the leading visual dims, where feature dropout applies
  int vocab = 0;
  int word_embedding = 256;
  int hidden = 512;  // decoder state; each encoder bi-LSTM direction has hidden / 2
  double dropout = 0.6, feature_dropout = 0.3;

  nlohmann::ordered_json to_json() const;
  static SpeakerConfig from_json(const nlohmann::json& j);  // std::exception on a bad field
};

// What the encoder hands the decoder.
struct SpeakerContext {
  torch::Tensor ctx;   // [B, T, H]
  torch::Tensor mask;  // [B, T] bool, true at real steps
  torch::Tensor h0, c0;  // [1, B, H]
  // For step() only (SpeakerImpl::for_decoding): the encoder states through the two products of
  // the decoder's attention that read them, [B, T, H] each (see step()).
  torch::Tensor keys, values;
  // The same context repeated k times per item (for beams and several samples): [B·k, ...].
  SpeakerContext repeat(int64_t k) const;
  // The items at `rows` (int64 on the context's device), in that order.
  SpeakerContext select(torch::Tensor rows) const;
};

// A bi-LSTM layer's weights with both directions' gates stacked (forward, then reverse).
struct StackedBiLstm {
  torch::Tensor input;  // [2 · 4 · hh, in]: W_ih
  torch::Tensor bias;   // [2 · 4 · hh]: b_ih + b_hh
  torch::Tensor hh[2];  // [4 · hh, hh]: each direction's W_hh
};

// The weights in the form synthesis multiplies them (built by SpeakerImpl::decoding_weights()
// from the trained weights, once for a decoding run).
struct SpeakerDecodingWeights {
  // The encoder's bi-LSTMs. lstm1's input weights are kept split at the store's D columns instead
  // (lstm1.input undefined):
  StackedBiLstm lstm1, lstm2;
  torch::Tensor lstm1_visual;       // [4H, D]: the columns that read the stored features
  torch::Tensor lstm1_orientation;  // [4H, F - D]: those that read the orientation
  // The decoder.
  torch::Tensor word_gates;   // [V, 4H]: each word's LSTM input product, embedding · W_ih^T + b_ih + b_hh
  torch::Tensor w_hh;         // [4H, H]: the LSTM's recurrent weights
  torch::Tensor w_out_state;  // [H, H]: word_out's columns that read the decoder's state
};

class SpeakerImpl : public torch::nn::Module {
 public:
  explicit SpeakerImpl(const SpeakerConfig& c);
  const SpeakerConfig& config() const { return c_; }
  // actions [B, T, F], views [B, T, 36, F], lengths [B] (int64, on the CPU).
  SpeakerContext encode(torch::Tensor actions, torch::Tensor views, torch::Tensor lengths);
  // encode() in eval mode, as synthesis runs it (docs/speaker.md, "Decoding"):
  //  - without the batch's views tensor ([B, T, 36, F], 140 MB at batch 64): fill_views(b, out)
  //    writes path b's [T_b, 36, F] floats into a CPU buffer, and each path's attention runs while
  //    they are in cache;
  //  - with both bi-LSTMs' input products computed for all steps at once, outside the recurrence;
  //  - with the first bi-LSTM's input product of each action feature [visual D; orientation 128]
  //    split as W_visual · visual + (W_orientation · orientation + b): the visual half depends
  //    only on the (viewpoint, view) the action goes towards, which a large corpus revisits, so the
  //    caller computes it once for each with action_visual_products() and passes the batch's
  //    [B, T, 4H] (zeros at STOP and past a path's length; undefined when D = 0).
  // encode()'s numbers to float rounding (tested), not to the bit.
  using ViewFiller = std::function<void(int64_t path, float* views)>;
  // w: decoding_weights().
  torch::Tensor action_visual_products(const SpeakerDecodingWeights& w, torch::Tensor visual);  // [N, D] -> [N, 4H]
  SpeakerContext encode_streaming(const SpeakerDecodingWeights& w, torch::Tensor actions, torch::Tensor visual_products,
                                  torch::Tensor lengths, const ViewFiller& fill_views);
  // Teacher forcing: words [B, L] (BOS first) -> logits [B, L, V].
  torch::Tensor decode(const SpeakerContext& e, torch::Tensor words);
  // Inference (eval mode). decode()'s function one word at a time, with its products regrouped
  // so that a step multiplies 7 MB of weights instead of 11 (docs/speaker.md, "Decoding"): a
  // word's LSTM input product is a row of a table, and the attention's query product and the half
  // of word_out that reads the attended states are applied to the encoder states once, by
  // for_decoding(), as score_t = h · (ctx_t W_in) and W_a Σ_t a_t ctx_t = Σ_t a_t (W_a ctx_t).
  // Equal to decode()'s logits to float rounding (tested), not to the bit.
  SpeakerDecodingWeights decoding_weights();
  SpeakerContext for_decoding(const SpeakerContext& e);
  // One decoding step: words [N] -> logits [N, V]; h, c ([N, H]) are advanced in place.
  torch::Tensor step(const SpeakerDecodingWeights& w, const SpeakerContext& e, torch::Tensor words, torch::Tensor& h,
                     torch::Tensor& c);

 private:
  torch::Tensor feature_drop(torch::Tensor x);
  // encode()'s parts: the first bi-LSTM over the actions, giving ctx [B, T, H] and the views'
  // query [B, T, F]; each step's attention over its views, v [N, 36, F] and q [N, F] -> [N, F];
  // and the rest, from ctx and the attended views [B, T, F].
  std::pair<torch::Tensor, torch::Tensor> encode_actions(torch::Tensor actions, torch::Tensor lengths);
  // A bi-LSTM layer from its input products x [B, T, 2 · 4 · hh] (the forward direction's gates,
  // then the reverse's) and its recurrent weights, as torch's packed bi-LSTM computes it over the
  // steps marked in `valid` ([B, T] bool, each path's first steps): the reverse direction starts
  // at each path's last step, outputs past a path's length are zero, and the final states are the
  // forward direction's at the last step and the reverse's at the first.
  struct BiLstmOutput {
    torch::Tensor out;         // [B, T, 2 · hh]
    torch::Tensor h[2], c[2];  // [B, hh]: forward, reverse
  };
  static BiLstmOutput bilstm_from_input_products(torch::Tensor x, const StackedBiLstm& w, torch::Tensor valid);
  static torch::Tensor attend_views(torch::Tensor v, torch::Tensor q);
  SpeakerContext encode_rest(torch::Tensor ctx, torch::Tensor seen, torch::Tensor lengths);
  torch::Tensor attend_words(torch::Tensor q, const SpeakerContext& e);  // [B, L, H] -> [B, L, H]
  SpeakerConfig c_;
  torch::nn::LSTM lstm1_{nullptr}, lstm2_{nullptr}, decoder_{nullptr};
  torch::nn::Linear view_in_{nullptr}, view_out_{nullptr}, word_in_{nullptr}, word_out_{nullptr}, project_{nullptr};
  torch::nn::Embedding embedding_{nullptr};
  Dropout drop_{nullptr}, feat_drop_{nullptr};  // torch::nn::Dropout's Bernoulli draws, faster (nn/dropout.h)
};
TORCH_MODULE(Speaker);

}  // namespace navforge
