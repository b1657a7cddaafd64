#pragma once
// PREVALENT's encoder as released (docs/pretrain.md), in
// libtorch, device-agnostic:
//
//   text:   BERT embeddings (word + position + token type, LayerNorm) -> N language layers
//           (self-attention + feed-forward, post-LayerNorm, GELU)
//   vision: Linear(36 views x 2176 -> hidden) + LayerNorm
//   both:   M cross-modal layers (LXMERT's): one cross-attention (shared by the two directions:
//           language attends to vision and vision to language), then self-attention and a
//           feed-forward network per modality
//   heads:  MLM on the language outputs (dense + GELU + LayerNorm, decoder tied to the word
//           embeddings, own bias); action on the pooled [CLS] (dense + tanh) -> Linear(hidden -> 36)
//           (`action_head` "cls", the release), or (`action_head` "candidates") a score for each
//           navigable candidate: its view's vision output plus an embedding of its (sin, cos)
//           heading and elevation, dotted with a projection of the pooled [CLS]; STOP is a
//           Linear(hidden -> 1) of the pooled [CLS]. The release's head sees no candidates, so
//           its label (which candidate, in |rel_heading| order) is not a function of its input.
//
// Sizes are configurable: `base` is the release (BERT-base, 9 + 4 layers), `tiny` a CPU-sized one
// for tests and demos. Parameter names follow the modules (e.g. language.0.attention.query.weight).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "navforge/nn/dropout.h"

namespace navforge {

struct PrevalentConfig {
  int vocab = 30522, hidden = 768, heads = 12, ffn = 3072;
  int language_layers = 9, cross_layers = 4;
  int max_positions = 512, type_vocab = 2;
  int visual_dim = 2048 + 128, actions = 36;
  double dropout = 0.1, layer_norm_eps = 1e-12;
  std::string action_head = "cls";  // "cls" (the release) or "candidates" (see above)

  static PrevalentConfig base();  // the release: 9 language, 4 cross-modal layers
  static PrevalentConfig tiny();  // hidden 64, 4 heads, ffn 256, 2 + 1 layers
  nlohmann::ordered_json to_json() const;
  static PrevalentConfig from_json(const nlohmann::json& j);  // std::exception on a bad field
  int64_t parameters() const;
  // Multiply-adds x 2 of one sample's forward pass with L tokens and V views (matmuls only:
  // the linear layers, attention scores and weighted sums, the MLM head on `masked` tokens).
  double forward_flops(int L, int V, int masked) const;
};

// Multi-head attention of queries x over keys/values ctx (BertSelfAttention / BertCrossattention
// before the output projection). mask [B, M]: 1 where ctx is real.
class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int hidden, int heads, double dropout);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& ctx, const torch::Tensor& ctx_mask);

 private:
  int heads_;
  torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr};
  Dropout drop_{nullptr};  // DropoutMask::kBernoulli: torch::nn::Dropout's draws
};
TORCH_MODULE(Attention);

// dense + dropout + LayerNorm(x + residual): BertSelfOutput / BertOutput.
class AddNormImpl : public torch::nn::Module {
 public:
  AddNormImpl(int in, int hidden, double dropout, double eps);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& residual);

 private:
  torch::nn::Linear dense_{nullptr};
  torch::nn::LayerNorm norm_{nullptr};
  Dropout drop_{nullptr};  // DropoutMask::kBernoulli: torch::nn::Dropout's draws
};
TORCH_MODULE(AddNorm);

// Attention over ctx + AddNorm with the queries as residual (BertAttention, BertCrossattLayer).
class AttentionBlockImpl : public torch::nn::Module {
 public:
  AttentionBlockImpl(const PrevalentConfig& c);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& ctx, const torch::Tensor& ctx_mask);

 private:
  Attention attention_{nullptr};
  AddNorm output_{nullptr};
};
TORCH_MODULE(AttentionBlock);

// GELU feed-forward + AddNorm (BertIntermediate + BertOutput).
class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(const PrevalentConfig& c);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Linear intermediate_{nullptr};
  AddNorm output_{nullptr};
};
TORCH_MODULE(FeedForward);

// A BERT layer: self-attention, feed-forward.
class LanguageLayerImpl : public torch::nn::Module {
 public:
  LanguageLayerImpl(const PrevalentConfig& c);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);

 private:
  AttentionBlock attention_{nullptr};
  FeedForward ffn_{nullptr};
};
TORCH_MODULE(LanguageLayer);

// LXMERT's cross-modality layer.
class CrossLayerImpl : public torch::nn::Module {
 public:
  CrossLayerImpl(const PrevalentConfig& c);
  // Returns {language, vision}.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& lang, const torch::Tensor& lang_mask,
                                                  const torch::Tensor& visn, const torch::Tensor& visn_mask);

 private:
  AttentionBlock cross_{nullptr}, lang_self_{nullptr}, visn_self_{nullptr};
  FeedForward lang_ffn_{nullptr}, visn_ffn_{nullptr};
};
TORCH_MODULE(CrossLayer);

struct PrevalentOutput {
  torch::Tensor language, vision, pooled;  // [B, L, H], [B, V, H], [B, H]
};

class PrevalentImpl : public torch::nn::Module {
 public:
  explicit PrevalentImpl(const PrevalentConfig& c);
  const PrevalentConfig& config() const { return c_; }
  // input_ids, attention_mask [B, L] int64; visual [B, V, visual_dim] float.
  PrevalentOutput forward(const torch::Tensor& input_ids, const torch::Tensor& attention_mask,
                          const torch::Tensor& visual);
  // The language stream alone (embeddings + language layers): the contextual word features the
  // paper's feature-based fine-tuners take.
  torch::Tensor language_features(const torch::Tensor& input_ids, const torch::Tensor& attention_mask);
  // MLM logits [N, vocab] of the language outputs at N selected positions (rows of [B·L, H]).
  torch::Tensor mlm_logits(const torch::Tensor& language, const torch::Tensor& flat_positions);
  torch::Tensor action_logits(const torch::Tensor& pooled);  // [B, actions]: the "cls" head
  // The "candidates" head: logits [B, 1 + K] in PREVALENT's numbering (0 = STOP, k = candidate
  // k - 1). candidate_view [B, K] int64, the candidates' view indices (-1 past the last: logit
  // -1e4); candidate_angles [B, K, 4] float, (sin, cos) of rel_heading and of rel_elevation.
  torch::Tensor candidate_logits(const PrevalentOutput& out, const torch::Tensor& candidate_view,
                                 const torch::Tensor& candidate_angles);
  // Parameters that AdamW decays (not biases, LayerNorms or the MLM bias), and the rest.
  std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> decay_groups();

 private:
  torch::Tensor embed(const torch::Tensor& input_ids);
  PrevalentConfig c_;
  torch::nn::Embedding word_{nullptr}, position_{nullptr}, token_type_{nullptr};
  torch::nn::LayerNorm embed_norm_{nullptr}, visual_norm_{nullptr}, mlm_norm_{nullptr};
  Dropout drop_{nullptr};  // DropoutMask::kBernoulli: torch::nn::Dropout's draws
  torch::nn::ModuleList language_{nullptr}, cross_{nullptr};
  torch::nn::Linear visual_{nullptr}, pooler_{nullptr}, mlm_transform_{nullptr}, action_{nullptr};
  torch::nn::Linear candidate_angle_{nullptr}, action_query_{nullptr}, action_stop_{nullptr};  // "candidates"
  torch::Tensor mlm_bias_;
};
TORCH_MODULE(Prevalent);

}  // namespace navforge
