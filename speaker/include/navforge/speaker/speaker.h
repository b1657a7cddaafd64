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
  // The same context repeated k times per item (for beams and several samples): [B·k, ...].
  SpeakerContext repeat(int64_t k) const;
};

class SpeakerImpl : public torch::nn::Module {
 public:
  explicit SpeakerImpl(const SpeakerConfig& c);
  const SpeakerConfig& config() const { return c_; }
  // actions [B, T, F], views [B, T, 36, F], lengths [B] (int64, on the CPU).
  SpeakerContext encode(torch::Tensor actions, torch::Tensor views, torch::Tensor lengths);
  // encode() in eval mode without the batch's views tensor ([B, T, 36, F], 140 MB at batch 64):
  // fill_views(b, out) writes path b's [T_b, 36, F] floats into a CPU buffer, and each path's
  // attention runs while they are in cache. The same numbers as encode(): its batched products
  // compute each step on its own, as here.
  using ViewFiller = std::function<void(int64_t path, float* views)>;
  SpeakerContext encode_streaming(torch::Tensor actions, torch::Tensor lengths, const ViewFiller& fill_views);
  // Teacher forcing: words [B, L] (BOS first) -> logits [B, L, V].
  torch::Tensor decode(const SpeakerContext& e, torch::Tensor words);
  // One decoding step: words [N] -> logits [N, V]; h, c ([1, N, H]) are advanced in place.
  torch::Tensor step(const SpeakerContext& e, torch::Tensor words, torch::Tensor& h, torch::Tensor& c);

 private:
  torch::Tensor feature_drop(torch::Tensor x);
  // encode()'s parts: the first bi-LSTM over the actions, giving ctx [B, T, H] and the views'
  // query [B, T, F]; each step's attention over its views, v [N, 36, F] and q [N, F] -> [N, F];
  // and the rest, from ctx and the attended views [B, T, F].
  std::pair<torch::Tensor, torch::Tensor> encode_actions(torch::Tensor actions, torch::Tensor lengths);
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
