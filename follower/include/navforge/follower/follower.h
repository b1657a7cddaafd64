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
//
// The encoder's input, one of three (FollowerLanguage, PREVALENT's fine-tuning experiment):
//   embedding: EnvDrop's own word embedding over the R2R vocabulary, learned from scratch;
//   features:  the contextual word features `encode` wrote from a PREVALENT checkpoint (BERT
//              tokens), read from a file and fixed — PREVALENT's "feature-based" follower;
//   prevalent: the PREVALENT encoder's language stream inside the follower, initialised from a
//              pre-training checkpoint and trained with it — PREVALENT's "fine-tuning" follower.
// In the last two the bi-LSTM reads the pre-trained word features in place of the embedding.
// A critic (EnvDrop's: Linear, ReLU, dropout, Linear) over h̃ gives the A2C loss its baseline.
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "navforge/nn/dropout.h"
#include "navforge/pretrain/model.h"

namespace navforge {

enum class FollowerLanguage { kEmbedding, kFeatures, kPrevalent };
bool follower_language_from_name(const std::string& name, FollowerLanguage* out);  // embedding | features | prevalent
const char* follower_language_name(FollowerLanguage language);

struct FollowerConfig {
  FollowerLanguage language = FollowerLanguage::kEmbedding;
  int vocab = 0;           // embedding: R2R words; prevalent: BERT tokens; features: the R2R words (unused)
  int language_dim = 0;    // features: the word features' size (the PREVALENT encoder's hidden)
  nlohmann::json prevalent;  // prevalent: the encoder's PrevalentConfig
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
  // words [B, L] int64 (PAD 0 after each instruction: R2R word ids, or BERT token ids for
  // `prevalent`), lengths [B] int64 on the CPU; word_features [B, L, language_dim] for `features`.
  FollowerContext encode(torch::Tensor words, torch::Tensor lengths, FollowerState* start,
                         torch::Tensor word_features = {});
  // One step: action [B, 128], views [B, 36, F], candidates [B, K + 1, F] (slot 0 STOP),
  // valid [B, K + 1] bool -> logits [B, K + 1] (−inf where not valid); state advanced.
  torch::Tensor step(const FollowerContext& e, torch::Tensor action, torch::Tensor views, torch::Tensor candidates,
                     torch::Tensor valid, FollowerState* state);
  // The critic's value of each state's h̃ [B, H] -> [B].
  torch::Tensor value(const FollowerState& state);
  // The PREVALENT encoder inside a `prevalent` follower (nullptr otherwise).
  Prevalent prevalent() const { return prevalent_; }

 private:
  torch::Tensor feature_drop(torch::Tensor x);
  FollowerConfig c_;
  torch::nn::Embedding embedding_{nullptr};
  torch::nn::LSTM encoder_{nullptr};
  torch::nn::Linear encoder_to_decoder_{nullptr}, action_in_{nullptr}, view_query_{nullptr}, word_query_{nullptr},
      word_out_{nullptr}, candidate_query_{nullptr};
  torch::nn::LSTMCell cell_{nullptr};
  Dropout drop_{nullptr}, feat_drop_{nullptr};  // nn/dropout.h: libtorch's CPU dropout is 11x slower
  torch::nn::Sequential critic_{nullptr};
  Prevalent prevalent_{nullptr};
};
TORCH_MODULE(Follower);

}  // namespace navforge
