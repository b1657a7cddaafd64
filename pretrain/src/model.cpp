#include "navforge/pretrain/model.h"

#include <cmath>

#include "navforge/formats/json_io.h"
#include "navforge/nn/torch_io.h"

namespace navforge {

// ---- configuration ---------------------------------------------------------------------------

PrevalentConfig PrevalentConfig::base() { return PrevalentConfig{}; }

PrevalentConfig PrevalentConfig::tiny() {
  PrevalentConfig c;
  c.hidden = 64;
  c.heads = 4;
  c.ffn = 256;
  c.language_layers = 2;
  c.cross_layers = 1;
  c.max_positions = 128;
  return c;
}

nlohmann::ordered_json PrevalentConfig::to_json() const {
  return {{"architecture", "prevalent"}, {"vocab", vocab}, {"hidden", hidden}, {"heads", heads}, {"ffn", ffn},
          {"language_layers", language_layers}, {"cross_layers", cross_layers}, {"max_positions", max_positions},
          {"type_vocab", type_vocab}, {"visual_dim", visual_dim}, {"actions", actions}, {"dropout", dropout},
          {"layer_norm_eps", layer_norm_eps}, {"action_head", action_head}};
}

PrevalentConfig PrevalentConfig::from_json(const nlohmann::json& j) {
  if (j.at("architecture").get<std::string>() != "prevalent") throw std::invalid_argument("architecture is not prevalent");
  PrevalentConfig c;
  const RecordReader r("", "config", j);  // every size an integer in range: no narrowing of a hostile value
  c.vocab = int(r.integer_in("vocab", 0, kMaxModelSize));
  c.hidden = int(r.integer_in("hidden", 0, kMaxModelSize));
  c.heads = int(r.integer_in("heads", 0, kMaxModelSize));
  c.ffn = int(r.integer_in("ffn", 0, kMaxModelSize));
  c.language_layers = int(r.integer_in("language_layers", 0, kMaxModelSize));
  c.cross_layers = int(r.integer_in("cross_layers", 0, kMaxModelSize));
  c.max_positions = int(r.integer_in("max_positions", 0, kMaxModelSize));
  c.type_vocab = int(r.integer_in("type_vocab", 0, kMaxModelSize));
  c.visual_dim = int(r.integer_in("visual_dim", 0, kMaxModelSize));
  c.actions = int(r.integer_in("actions", 0, kMaxModelSize));
  c.dropout = r.number_in("dropout", 0, 1);
  c.layer_norm_eps = r.number_in("layer_norm_eps", 0, 1);
  c.action_head = j.value("action_head", std::string("cls"));  // absent before checkpoint version 2
  if (c.action_head != "cls" && c.action_head != "candidates")
    throw std::invalid_argument("action_head '" + c.action_head + "' is not cls or candidates");
  return c;
}

int64_t PrevalentConfig::parameters() const {
  const int64_t H = hidden, F = ffn;
  const int64_t attn = 4 * (H * H + H) + 2 * H;            // q, k, v, output dense + LayerNorm
  const int64_t ff = H * F + F + F * H + H + 2 * H;        // intermediate, output dense + LayerNorm
  const int64_t embeddings = (int64_t(vocab) + max_positions + type_vocab) * H + 2 * H;
  const int64_t visual = int64_t(visual_dim) * H + H + 2 * H;
  const int64_t action = action_head == "cls" ? H * actions + actions : (4 * H + H) + (H * H + H) + (H + 1);
  const int64_t heads_ = (H * H + H) + (H * H + H + 2 * H + vocab) + action;
  return embeddings + visual + language_layers * (attn + ff) + cross_layers * (3 * attn + 2 * ff) + heads_;
}

double PrevalentConfig::forward_flops(int L, int V, int masked) const {
  const double H = hidden, F = ffn, l = L, v = V;
  double ma = 0;  // multiply-adds
  ma += language_layers * (4 * l * H * H + 2 * l * H * F + 2 * l * l * H);
  ma += cross_layers * ((2 * l + 2 * v) * H * H * 2 + 4 * l * v * H     // cross-attention both ways
                        + 4 * l * H * H + 2 * l * l * H + 4 * v * H * H + 2 * v * v * H  // self-attention
                        + 2 * (l + v) * H * F);                           // feed-forward
  // The action head: cls, Linear(H -> actions); candidates, the query and K = 13 (Matterport3D's
  // most) candidates' angle embeddings and dot products, and STOP.
  const double action = action_head == "cls" ? H * actions : H * H + 13 * (4 * H + H) + H;
  ma += v * visual_dim * H + H * H + action + masked * (H * H + H * vocab);
  return 2 * ma;
}

// ---- layers ----------------------------------------------------------------------------------

AttentionImpl::AttentionImpl(int hidden, int heads, double dropout) : heads_(heads) {
  if (hidden % heads) throw std::invalid_argument("hidden size is not a multiple of the heads");
  query_ = register_module("query", torch::nn::Linear(hidden, hidden));
  key_ = register_module("key", torch::nn::Linear(hidden, hidden));
  value_ = register_module("value", torch::nn::Linear(hidden, hidden));
  drop_ = register_module("drop", Dropout(dropout, DropoutMask::kBernoulli));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& ctx, const torch::Tensor& ctx_mask) {
  const int64_t B = x.size(0), N = x.size(1), M = ctx.size(1), H = x.size(2), d = H / heads_;
  auto split = [&](const torch::Tensor& t, int64_t n) { return t.view({B, n, heads_, d}).transpose(1, 2); };
  const torch::Tensor q = split(query_(x), N), k = split(key_(ctx), M), v = split(value_(ctx), M);
  torch::Tensor scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(double(d));
  // BERT's additive mask: -10000 where the context is padding.
  scores = scores + (1.0 - ctx_mask.view({B, 1, 1, M}).to(scores.dtype())) * -10000.0;
  const torch::Tensor probs = drop_(torch::softmax(scores, -1));
  return torch::matmul(probs, v).transpose(1, 2).contiguous().view({B, N, H});
}

AddNormImpl::AddNormImpl(int in, int hidden, double dropout, double eps) {
  dense_ = register_module("dense", torch::nn::Linear(in, hidden));
  norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden}).eps(eps)));
  drop_ = register_module("drop", Dropout(dropout, DropoutMask::kBernoulli));
}

torch::Tensor AddNormImpl::forward(const torch::Tensor& x, const torch::Tensor& residual) {
  return norm_(drop_(dense_(x)) + residual);
}

AttentionBlockImpl::AttentionBlockImpl(const PrevalentConfig& c) {
  attention_ = register_module("attention", Attention(c.hidden, c.heads, c.dropout));
  output_ = register_module("output", AddNorm(c.hidden, c.hidden, c.dropout, c.layer_norm_eps));
}

torch::Tensor AttentionBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& ctx,
                                          const torch::Tensor& ctx_mask) {
  return output_(attention_(x, ctx, ctx_mask), x);
}

FeedForwardImpl::FeedForwardImpl(const PrevalentConfig& c) {
  intermediate_ = register_module("intermediate", torch::nn::Linear(c.hidden, c.ffn));
  output_ = register_module("output", AddNorm(c.ffn, c.hidden, c.dropout, c.layer_norm_eps));
}

torch::Tensor FeedForwardImpl::forward(const torch::Tensor& x) { return output_(torch::gelu(intermediate_(x)), x); }

LanguageLayerImpl::LanguageLayerImpl(const PrevalentConfig& c) {
  attention_ = register_module("attention", AttentionBlock(c));
  ffn_ = register_module("ffn", FeedForward(c));
}

torch::Tensor LanguageLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  return ffn_(attention_(x, x, mask));
}

CrossLayerImpl::CrossLayerImpl(const PrevalentConfig& c) {
  cross_ = register_module("cross", AttentionBlock(c));
  lang_self_ = register_module("lang_self", AttentionBlock(c));
  visn_self_ = register_module("visn_self", AttentionBlock(c));
  lang_ffn_ = register_module("lang_ffn", FeedForward(c));
  visn_ffn_ = register_module("visn_ffn", FeedForward(c));
}

std::pair<torch::Tensor, torch::Tensor> CrossLayerImpl::forward(const torch::Tensor& lang, const torch::Tensor& lang_mask,
                                                                const torch::Tensor& visn,
                                                                const torch::Tensor& visn_mask) {
  // Both directions read the layer's inputs (LXMERT), with one set of cross-attention weights.
  torch::Tensor l = cross_(lang, visn, visn_mask), v = cross_(visn, lang, lang_mask);
  l = lang_self_(l, l, lang_mask);
  v = visn_self_(v, v, visn_mask);
  return {lang_ffn_(l), visn_ffn_(v)};
}

// ---- the model -------------------------------------------------------------------------------

PrevalentImpl::PrevalentImpl(const PrevalentConfig& c) : c_(c) {
  auto norm = [&](const char* name) {
    return register_module(name, torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.hidden}).eps(c.layer_norm_eps)));
  };
  word_ = register_module("word", torch::nn::Embedding(torch::nn::EmbeddingOptions(c.vocab, c.hidden).padding_idx(0)));
  position_ = register_module("position", torch::nn::Embedding(c.max_positions, c.hidden));
  token_type_ = register_module("token_type", torch::nn::Embedding(c.type_vocab, c.hidden));
  embed_norm_ = norm("embed_norm");
  drop_ = register_module("drop", Dropout(c.dropout, DropoutMask::kBernoulli));
  language_ = register_module("language", torch::nn::ModuleList());
  for (int i = 0; i < c.language_layers; ++i) language_->push_back(LanguageLayer(c));
  visual_ = register_module("visual", torch::nn::Linear(c.visual_dim, c.hidden));
  visual_norm_ = norm("visual_norm");
  cross_ = register_module("cross", torch::nn::ModuleList());
  for (int i = 0; i < c.cross_layers; ++i) cross_->push_back(CrossLayer(c));
  pooler_ = register_module("pooler", torch::nn::Linear(c.hidden, c.hidden));
  mlm_transform_ = register_module("mlm_transform", torch::nn::Linear(c.hidden, c.hidden));
  mlm_norm_ = norm("mlm_norm");
  mlm_bias_ = register_parameter("mlm_bias", torch::zeros({c.vocab}));
  if (c.action_head == "cls") {
    action_ = register_module("action", torch::nn::Linear(c.hidden, c.actions));
  } else if (c.action_head == "candidates") {
    candidate_angle_ = register_module("candidate_angle", torch::nn::Linear(4, c.hidden));
    action_query_ = register_module("action_query", torch::nn::Linear(c.hidden, c.hidden));
    action_stop_ = register_module("action_stop", torch::nn::Linear(c.hidden, 1));
  } else {
    throw std::invalid_argument("action_head '" + c.action_head + "' is not cls or candidates");
  }
  // BERT's initialisation: N(0, 0.02) weights, zero biases, LayerNorms at identity.
  torch::NoGradGuard ng;
  for (auto& p : named_parameters()) {
    const std::string& name = p.key();
    if (name.find("norm.") != std::string::npos) {
      if (name.ends_with("weight")) p.value().fill_(1);
      else p.value().zero_();
    } else if (name.ends_with("bias")) {
      p.value().zero_();
    } else {
      p.value().normal_(0, 0.02);
    }
  }
  word_->weight[0].zero_();  // [PAD]
}

torch::Tensor PrevalentImpl::embed(const torch::Tensor& input_ids) {
  const int64_t L = input_ids.size(1);
  if (L > c_.max_positions) throw std::invalid_argument("sequence longer than max_positions");
  const torch::Tensor pos = torch::arange(L, input_ids.options()).unsqueeze(0);
  const torch::Tensor x = word_(input_ids) + position_(pos) + token_type_(torch::zeros_like(input_ids));
  return drop_(embed_norm_(x));
}

torch::Tensor PrevalentImpl::language_features(const torch::Tensor& input_ids, const torch::Tensor& attention_mask) {
  torch::Tensor x = embed(input_ids);
  for (auto& layer : *language_) x = layer->as<LanguageLayer>()->forward(x, attention_mask);
  return x;
}

PrevalentOutput PrevalentImpl::forward(const torch::Tensor& input_ids, const torch::Tensor& attention_mask,
                                       const torch::Tensor& visual) {
  torch::Tensor lang = language_features(input_ids, attention_mask);
  torch::Tensor visn = drop_(visual_norm_(visual_(visual)));
  const torch::Tensor visn_mask = torch::ones({visual.size(0), visual.size(1)}, attention_mask.options());
  for (auto& layer : *cross_) std::tie(lang, visn) = layer->as<CrossLayer>()->forward(lang, attention_mask, visn, visn_mask);
  const torch::Tensor pooled = torch::tanh(pooler_(lang.select(1, 0)));
  return {lang, visn, pooled};
}

torch::Tensor PrevalentImpl::mlm_logits(const torch::Tensor& language, const torch::Tensor& flat_positions) {
  const torch::Tensor h = language.reshape({-1, c_.hidden}).index_select(0, flat_positions);
  const torch::Tensor t = mlm_norm_(torch::gelu(mlm_transform_(h)));
  return torch::matmul(t, word_->weight.t()) + mlm_bias_;  // tied to the word embeddings
}

torch::Tensor PrevalentImpl::action_logits(const torch::Tensor& pooled) {
  if (!action_) throw std::logic_error("action_logits: the model has the candidates head (candidate_logits)");
  return action_(pooled);
}

torch::Tensor PrevalentImpl::candidate_logits(const PrevalentOutput& out, const torch::Tensor& candidate_view,
                                              const torch::Tensor& candidate_angles) {
  if (!action_query_) throw std::logic_error("candidate_logits: the model has the cls head (action_logits)");
  const int64_t B = candidate_view.size(0), K = candidate_view.size(1), H = c_.hidden;
  const torch::Tensor index = candidate_view.clamp_min(0).unsqueeze(2).expand({B, K, H});
  const torch::Tensor candidates = out.vision.gather(1, index) + candidate_angle_(candidate_angles);  // [B, K, H]
  const torch::Tensor query = action_query_(out.pooled).unsqueeze(2);                               // [B, H, 1]
  torch::Tensor scores = torch::bmm(candidates, query).squeeze(2) / std::sqrt(double(H));            // [B, K]
  scores = scores.masked_fill(candidate_view < 0, -1e4);
  return torch::cat({action_stop_(out.pooled), scores}, 1);
}

std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> PrevalentImpl::decay_groups() {
  std::vector<torch::Tensor> decay, no_decay;
  for (auto& p : named_parameters()) {
    const std::string& name = p.key();
    (name.ends_with("bias") || name.find("norm.") != std::string::npos ? no_decay : decay).push_back(p.value());
  }
  return {decay, no_decay};
}

}  // namespace navforge
