#include "navforge/follower/follower.h"

#include <limits>

#include "navforge/features/orientation.h"
#include "navforge/formats/json_io.h"
#include "navforge/nn/torch_io.h"

namespace navforge {

bool follower_language_from_name(const std::string& name, FollowerLanguage* out) {
  if (name == "embedding") *out = FollowerLanguage::kEmbedding;
  else if (name == "features") *out = FollowerLanguage::kFeatures;
  else if (name == "prevalent") *out = FollowerLanguage::kPrevalent;
  else return false;
  return true;
}

const char* follower_language_name(FollowerLanguage language) {
  switch (language) {
    case FollowerLanguage::kEmbedding: return "embedding";
    case FollowerLanguage::kFeatures: return "features";
    case FollowerLanguage::kPrevalent: return "prevalent";
  }
  return "?";
}

nlohmann::ordered_json FollowerConfig::to_json() const {
  nlohmann::ordered_json j = {{"architecture", "envdrop-follower"}, {"language", follower_language_name(language)},
                              {"vocab", vocab}, {"language_dim", language_dim}, {"feature_dim", feature_dim},
                              {"store_dim", store_dim}, {"word_embedding", word_embedding}, {"hidden", hidden},
                              {"action_embedding", action_embedding}, {"dropout", dropout},
                              {"feature_dropout", feature_dropout}};
  if (language == FollowerLanguage::kPrevalent) j["prevalent"] = prevalent;
  return j;
}

FollowerConfig FollowerConfig::from_json(const nlohmann::json& j) {
  if (j.at("architecture").get<std::string>() != "envdrop-follower") throw std::invalid_argument("architecture");
  FollowerConfig c;
  const RecordReader r("", "config", j);  // every size an integer in range: no narrowing of a hostile value
  if (!follower_language_from_name(j.at("language").get<std::string>(), &c.language)) throw std::invalid_argument("language");
  c.vocab = int(r.integer_in("vocab", 0, kMaxModelSize));
  c.language_dim = int(r.integer_in("language_dim", 0, kMaxModelSize));
  if (c.language == FollowerLanguage::kPrevalent) {
    c.prevalent = j.at("prevalent");
    c.language_dim = PrevalentConfig::from_json(c.prevalent).hidden;
  }
  c.feature_dim = int(r.integer_in("feature_dim", 0, kMaxModelSize));
  c.store_dim = int(r.integer_in("store_dim", 0, kMaxModelSize));
  c.word_embedding = int(r.integer_in("word_embedding", 0, kMaxModelSize));
  c.hidden = int(r.integer_in("hidden", 0, kMaxModelSize));
  c.action_embedding = int(r.integer_in("action_embedding", 0, kMaxModelSize));
  c.dropout = r.number_in("dropout", 0, 1);
  c.feature_dropout = r.number_in("feature_dropout", 0, 1);
  if (c.vocab < 4 || c.feature_dim < kOrientationDim || c.store_dim != c.feature_dim - kOrientationDim || c.hidden < 2 || c.hidden % 2 ||
      c.word_embedding < 1 || c.action_embedding < 1 || (c.language != FollowerLanguage::kEmbedding && c.language_dim < 1))
    throw std::invalid_argument("sizes");
  return c;
}

FollowerImpl::FollowerImpl(const FollowerConfig& c) : c_(c) {
  namespace nn = torch::nn;
  const int H = c.hidden, F = c.feature_dim;
  int input = c.word_embedding;
  if (c.language == FollowerLanguage::kEmbedding) {
    embedding_ = register_module("embedding", nn::Embedding(nn::EmbeddingOptions(c.vocab, c.word_embedding).padding_idx(0)));
  } else if (c.language == FollowerLanguage::kPrevalent) {
    const PrevalentConfig pc = PrevalentConfig::from_json(c.prevalent);
    if (pc.vocab != c.vocab) throw std::invalid_argument("the PREVALENT encoder's vocabulary is not the follower's");
    prevalent_ = register_module("prevalent", Prevalent(pc));
    input = pc.hidden;
  } else {
    input = c.language_dim;
  }
  encoder_ = register_module("encoder", nn::LSTM(nn::LSTMOptions(input, H / 2).batch_first(true).bidirectional(true)));
  encoder_to_decoder_ = register_module("encoder_to_decoder", nn::Linear(H, H));
  action_in_ = register_module("action_in", nn::Linear(kOrientationDim, c.action_embedding));
  view_query_ = register_module("view_query", nn::Linear(nn::LinearOptions(H, F).bias(false)));
  cell_ = register_module("cell", nn::LSTMCell(c.action_embedding + F, H));
  word_query_ = register_module("word_query", nn::Linear(nn::LinearOptions(H, H).bias(false)));
  word_out_ = register_module("word_out", nn::Linear(nn::LinearOptions(2 * H, H).bias(false)));
  candidate_query_ = register_module("candidate_query", nn::Linear(nn::LinearOptions(H, F).bias(false)));
  drop_ = register_module("drop", Dropout(c.dropout));
  feat_drop_ = register_module("feat_drop", Dropout(c.feature_dropout));
  critic_ = register_module("critic", nn::Sequential(nn::Linear(H, H), nn::ReLU(), Dropout(c.dropout), nn::Linear(H, 1)));
}

torch::Tensor FollowerImpl::value(const FollowerState& state) { return critic_->forward(state.h).squeeze(1); }

torch::Tensor FollowerImpl::feature_drop(torch::Tensor x) {
  return fast_dropout_columns(x, c_.store_dim, feat_drop_->p, feat_drop_->is_training());
}

FollowerContext FollowerImpl::encode(torch::Tensor words, torch::Tensor lengths, FollowerState* start,
                                     torch::Tensor word_features) {
  // Words are the first `lengths` positions of each row (PAD after them).
  const int64_t L = word_features.defined() ? word_features.size(1) : words.size(1);
  const torch::Tensor mask = torch::arange(L).unsqueeze(0).lt(lengths.unsqueeze(1)).to(lengths.device());
  torch::Tensor emb;
  if (c_.language == FollowerLanguage::kEmbedding) {
    emb = drop_(embedding_(words));
  } else if (c_.language == FollowerLanguage::kPrevalent) {
    emb = drop_(prevalent_->language_features(words, mask.to(words.device()).to(torch::kLong)));
  } else {
    if (!word_features.defined() || word_features.size(2) != c_.language_dim)
      throw std::logic_error("a feature-based follower needs word features of its language_dim");
    emb = drop_(word_features);
  }
  auto packed = torch::nn::utils::rnn::pack_padded_sequence(emb, lengths, /*batch_first=*/true, /*enforce_sorted=*/false);
  auto [out, hc] = encoder_->forward_with_packed_input(packed);
  auto [ctx, unused] = torch::nn::utils::rnn::pad_packed_sequence(out, /*batch_first=*/true, 0.0, L);
  (void)unused;
  auto h = std::get<0>(hc), c = std::get<1>(hc);  // [2, B, H/2]
  auto h_last = torch::cat({h[0], h[1]}, 1), c_last = torch::cat({c[0], c[1]}, 1);
  start->h = torch::tanh(encoder_to_decoder_(h_last));
  start->c = c_last;
  FollowerContext e;
  e.ctx = drop_(ctx);
  e.mask = mask.to(e.ctx.device());
  return e;
}

namespace {
// Soft-dot attention weights of queries q [B, C] over keys [B, N, C] (masked where !valid).
torch::Tensor attend(torch::Tensor q, torch::Tensor keys, torch::Tensor valid = {}) {
  auto scores = torch::bmm(keys, q.unsqueeze(2)).squeeze(2);
  if (valid.defined()) scores = scores.masked_fill(valid.logical_not(), -std::numeric_limits<float>::infinity());
  return torch::softmax(scores, 1);
}
}  // namespace

torch::Tensor FollowerImpl::step(const FollowerContext& e, torch::Tensor action, torch::Tensor views,
                                 torch::Tensor candidates, torch::Tensor valid, FollowerState* s) {
  auto a = drop_(torch::tanh(action_in_(action)));
  views = feature_drop(views);
  candidates = feature_drop(candidates);
  auto prev = drop_(s->h);
  auto view_weights = attend(view_query_(prev), views);
  auto attended_view = torch::bmm(view_weights.unsqueeze(1), views).squeeze(1);
  auto hc = cell_(torch::cat({a, attended_view}, 1), std::make_tuple(s->h, s->c));
  auto h = std::get<0>(hc), c = std::get<1>(hc);
  auto word_weights = attend(word_query_(drop_(h)), e.ctx, e.mask);
  auto context = torch::bmm(word_weights.unsqueeze(1), e.ctx).squeeze(1);
  auto h_tilde = torch::tanh(word_out_(torch::cat({context, drop_(h)}, 1)));
  auto logits = torch::bmm(candidates, candidate_query_(drop_(h_tilde)).unsqueeze(2)).squeeze(2);
  logits = logits.masked_fill(valid.logical_not(), -std::numeric_limits<float>::infinity());
  s->h = h_tilde;
  s->c = c;
  return logits;
}

}  // namespace navforge
