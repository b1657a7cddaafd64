#pragma once
// The EnvDrop follower (the agent PREVALENT fine-tunes) in libtorch, device-agnostic
// (docs/follower.md).
//
// Encoder: word embedding (padding 0), dropout, a bi-LSTM (hidden / 2 per direction); the
// decoder starts from tanh(W · [final forward; final backward state]) and the cells' state.
// Decoder step: the previous action's 128-d angle feature embedded (Linear + tanh); soft-dot
// attention of the previous attended state h̃ over the 36 view features; an LSTM cell over
// [action embedding; attended view] from (h̃, c); soft-dot attention over the words with
// h̃' = tanh(W [context; h]); candidate logits = each candidate's feature · W h̃' (STOP is slot 0
// with a zero feature, so its logit is 0). Feature dropout on the visual dims of views and candidates.
#include <nlohmann/json.hpp>
#include <torch/torch.h>

namespace navforge {

struct FollowerConfig {
  int vocab = 0;
  int feature_dim = 2048 + 128;  // F = D + 128
  int store_dim = 2048;          // D: where feature dropout applies
  int word_embedding = 256;
  int hidden = 512;
  int action_embedding = 64;
  double dropout = 0.5, feature_dropout = 0.3;

  nlohmann::ordered_json to_json() const;
  static FollowerConfig from_json(const nlohmann::json& j);  // std::exception on a bad field
};

struct FollowerContext {
  torch::Tensor ctx;   // [B, L, H]
  torch::Tensor mask;  // [B, L] bool, true at words
};

// The recurrent state between steps.
struct FollowerState {
  torch::Tensor h, c;  // [B, H]; h is the previous attended state h̃ (EnvDrop's)
};

class FollowerImpl : public torch::nn::Module {
 public:
  explicit FollowerImpl(const FollowerConfig& c);
  const FollowerConfig& config() const { return c_; }
  // words [B, L] int64 (PAD 0 after each instruction), lengths [B] int64 on the CPU.
  FollowerContext encode(torch::Tensor words, torch::Tensor lengths, FollowerState* start);
  // One step: action [B, 128], views [B, 36, F], candidates [B, K + 1, F] (slot 0 STOP),
  // valid [B, K + 1] bool -> logits [B, K + 1] (−inf where not valid); state advanced.
  torch::Tensor step(const FollowerContext& e, torch::Tensor action, torch::Tensor views, torch::Tensor candidates,
                     torch::Tensor valid, FollowerState* state);

 private:
  torch::Tensor feature_drop(torch::Tensor x);
  FollowerConfig c_;
  torch::nn::Embedding embedding_{nullptr};
  torch::nn::LSTM encoder_{nullptr};
  torch::nn::Linear encoder_to_decoder_{nullptr}, action_in_{nullptr}, view_query_{nullptr}, word_query_{nullptr},
      word_out_{nullptr}, candidate_query_{nullptr};
  torch::nn::LSTMCell cell_{nullptr};
  torch::nn::Dropout drop_{nullptr}, feat_drop_{nullptr};
};
TORCH_MODULE(Follower);

}  // namespace navforge
