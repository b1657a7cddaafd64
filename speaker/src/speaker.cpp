#include "navforge/speaker/speaker.h"

#include <limits>

#include "navforge/formats/json_io.h"
#include "navforge/nn/torch_io.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace F = torch::nn::functional;

nlohmann::ordered_json SpeakerConfig::to_json() const {
  return {{"architecture", "envdrop"}, {"feature_dim", feature_dim}, {"store_dim", store_dim},
          {"vocab", vocab},            {"word_embedding", word_embedding}, {"hidden", hidden},
          {"dropout", dropout},        {"feature_dropout", feature_dropout}};
}

SpeakerConfig SpeakerConfig::from_json(const nlohmann::json& j) {
  SpeakerConfig c;
  if (j.at("architecture").get<std::string>() != "envdrop") throw std::invalid_argument("architecture");
  const RecordReader r("", "config", j);  // every size an integer in range: no narrowing of a hostile value
  c.feature_dim = int(r.integer_in("feature_dim", 0, kMaxModelSize));
  c.store_dim = int(r.integer_in("store_dim", 0, kMaxModelSize));
  c.vocab = int(r.integer_in("vocab", 0, kMaxModelSize));
  c.word_embedding = int(r.integer_in("word_embedding", 0, kMaxModelSize));
  c.hidden = int(r.integer_in("hidden", 0, kMaxModelSize));
  c.dropout = r.number_in("dropout", 0, 1);
  c.feature_dropout = r.number_in("feature_dropout", 0, 1);
  return c;
}

SpeakerContext SpeakerContext::repeat(int64_t k) const {
  if (k == 1) return *this;
  return {ctx.repeat_interleave(k, 0), mask.repeat_interleave(k, 0), h0.repeat_interleave(k, 1),
          c0.repeat_interleave(k, 1)};
}

SpeakerImpl::SpeakerImpl(const SpeakerConfig& c) : c_(c) {
  if (c_.vocab <= 3 || c_.feature_dim <= 0 || c_.hidden <= 0 || c_.hidden % 2 || c_.word_embedding <= 0 ||
      c_.store_dim < 0 || c_.store_dim > c_.feature_dim)
    throw std::invalid_argument("speaker config: sizes must be positive, hidden even, store_dim <= feature_dim");
  const int h = c_.hidden, f = c_.feature_dim;
  lstm1_ = register_module("lstm1", torch::nn::LSTM(torch::nn::LSTMOptions(f, h / 2).batch_first(true).bidirectional(true)));
  view_in_ = register_module("view_in", torch::nn::Linear(torch::nn::LinearOptions(h, f).bias(false)));
  view_out_ = register_module("view_out", torch::nn::Linear(torch::nn::LinearOptions(f + h, h).bias(false)));
  lstm2_ = register_module("lstm2", torch::nn::LSTM(torch::nn::LSTMOptions(h, h / 2).batch_first(true).bidirectional(true)));
  embedding_ = register_module("embedding", torch::nn::Embedding(torch::nn::EmbeddingOptions(c_.vocab, c_.word_embedding).padding_idx(0)));
  decoder_ = register_module("decoder", torch::nn::LSTM(torch::nn::LSTMOptions(c_.word_embedding, h).batch_first(true)));
  word_in_ = register_module("word_in", torch::nn::Linear(torch::nn::LinearOptions(h, h).bias(false)));
  word_out_ = register_module("word_out", torch::nn::Linear(torch::nn::LinearOptions(2 * h, h).bias(false)));
  project_ = register_module("project", torch::nn::Linear(h, c_.vocab));
  drop_ = register_module("drop", Dropout(c_.dropout, DropoutMask::kBernoulli));
  feat_drop_ = register_module("feat_drop", Dropout(c_.feature_dropout, DropoutMask::kBernoulli));
}

torch::Tensor SpeakerImpl::feature_drop(torch::Tensor x) {
  return fast_dropout_columns(x, c_.store_dim, feat_drop_->p, is_training(), feat_drop_->mask);  // x itself when store_dim is 0 or in eval
}

std::pair<torch::Tensor, torch::Tensor> SpeakerImpl::encode_actions(torch::Tensor actions, torch::Tensor lengths) {
  const int64_t t = actions.size(1);
  namespace rnn = torch::nn::utils::rnn;
  auto packed = rnn::pack_padded_sequence(actions, lengths, /*batch_first=*/true, /*enforce_sorted=*/false);
  auto ctx = std::get<0>(rnn::pad_packed_sequence(std::get<0>(lstm1_->forward_with_packed_input(packed)), true, 0.0, t));
  ctx = drop_(ctx);  // [B, T, H]
  return {ctx, view_in_(ctx)};
}

// Each step's state attends over its 36 views, as batched matrix products over the steps: no
// [N, 36, F] temporaries.
torch::Tensor SpeakerImpl::attend_views(torch::Tensor v, torch::Tensor q) {
  auto attn = torch::softmax(torch::bmm(v, q.unsqueeze(-1)).squeeze(-1), -1);  // [N, 36]
  return torch::bmm(attn.unsqueeze(1), v).squeeze(1);                           // [N, F]
}

SpeakerContext SpeakerImpl::encode_rest(torch::Tensor ctx, torch::Tensor seen, torch::Tensor lengths) {
  const int64_t b = ctx.size(0), t = ctx.size(1);
  namespace rnn = torch::nn::utils::rnn;
  auto x = drop_(torch::tanh(view_out_(torch::cat({seen, ctx}, -1))));
  auto out2 = lstm2_->forward_with_packed_input(rnn::pack_padded_sequence(x, lengths, true, false));
  auto enc = std::get<0>(rnn::pad_packed_sequence(std::get<0>(out2), true, 0.0, t));
  auto hn = std::get<0>(std::get<1>(out2)), cn = std::get<1>(std::get<1>(out2));  // [2, B, H/2]
  SpeakerContext e;
  e.ctx = drop_(enc);
  e.mask = torch::arange(t).unsqueeze(0).expand({b, t}) < lengths.to(torch::kLong).unsqueeze(1);
  e.mask = e.mask.to(ctx.device());
  e.h0 = torch::cat({hn[0], hn[1]}, -1).unsqueeze(0);
  e.c0 = torch::cat({cn[0], cn[1]}, -1).unsqueeze(0);
  return e;
}

SpeakerContext SpeakerImpl::encode(torch::Tensor actions, torch::Tensor views, torch::Tensor lengths) {
  const int64_t b = actions.size(0), t = actions.size(1), f = views.size(3);
  actions = feature_drop(actions);
  views = feature_drop(views);
  auto [ctx, q] = encode_actions(actions, lengths);
  auto seen = attend_views(views.reshape({b * t, kNumViews, f}), q.reshape({b * t, f})).reshape({b, t, f});
  return encode_rest(ctx, seen, lengths);
}

SpeakerContext SpeakerImpl::encode_streaming(torch::Tensor actions, torch::Tensor lengths, const ViewFiller& fill_views) {
  if (is_training()) throw std::logic_error("encode_streaming is for inference (eval mode)");
  const int64_t b = actions.size(0), t = actions.size(1), f = actions.size(2);
  auto [ctx, q] = encode_actions(actions, lengths);
  // Steps past a path's length attend over zero views in encode(), which gives zero.
  auto seen = torch::zeros({b, t, f}, q.options());
  auto buffer = torch::empty({t, kNumViews, f});
  auto len = lengths.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    fill_views(i, buffer.data_ptr<float>());
    auto v = buffer.narrow(0, 0, len[i]).to(q.device());
    seen[i].narrow(0, 0, len[i]).copy_(attend_views(v, q[i].narrow(0, 0, len[i])));
  }
  return encode_rest(ctx, seen, lengths);
}

torch::Tensor SpeakerImpl::attend_words(torch::Tensor q, const SpeakerContext& e) {
  auto target = word_in_(q);                                   // [B, L, H]
  auto scores = torch::bmm(target, e.ctx.transpose(1, 2));     // [B, L, T]
  scores = scores.masked_fill(~e.mask.unsqueeze(1), -std::numeric_limits<float>::infinity());
  auto attn = torch::softmax(scores, -1);
  auto weighted = torch::bmm(attn, e.ctx);                     // [B, L, H]
  return torch::tanh(word_out_(torch::cat({weighted, q}, -1)));
}

torch::Tensor SpeakerImpl::decode(const SpeakerContext& e, torch::Tensor words) {
  auto emb = drop_(embedding_(words));
  auto out = std::get<0>(decoder_->forward(emb, std::make_tuple(e.h0, e.c0)));  // [B, L, H]
  return project_(drop_(attend_words(out, e)));
}

torch::Tensor SpeakerImpl::step(const SpeakerContext& e, torch::Tensor words, torch::Tensor& h, torch::Tensor& c) {
  auto emb = drop_(embedding_(words.unsqueeze(1)));            // [N, 1, E]
  auto r = decoder_->forward(emb, std::make_tuple(h, c));
  h = std::get<0>(std::get<1>(r));
  c = std::get<1>(std::get<1>(r));
  return project_(drop_(attend_words(std::get<0>(r), e))).squeeze(1);  // [N, V]
}

}  // namespace navforge
