#include "navforge/speaker/speaker.h"

#include <limits>

#include "navforge/formats/json_io.h"
#include "navforge/nn/inference_ops.h"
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

namespace {
// [B, T] bool: true at the steps of each path (lengths [B] on the CPU).
torch::Tensor steps_within(const torch::Tensor& lengths, int64_t t) {
  return torch::arange(t).unsqueeze(0) < lengths.to(torch::kLong).unsqueeze(1);
}

StackedBiLstm stacked(torch::nn::LSTM& lstm) {
  auto p = lstm->named_parameters();
  StackedBiLstm w;
  w.input = torch::cat({p["weight_ih_l0"], p["weight_ih_l0_reverse"]}, 0);
  w.bias = torch::cat({p["bias_ih_l0"] + p["bias_hh_l0"], p["bias_ih_l0_reverse"] + p["bias_hh_l0_reverse"]});
  w.hh[0] = p["weight_hh_l0"];
  w.hh[1] = p["weight_hh_l0_reverse"];
  return w;
}
}  // namespace

SpeakerContext SpeakerContext::repeat(int64_t k) const {
  if (k == 1) return *this;
  auto rep = [k](const torch::Tensor& x, int64_t dim) { return x.defined() ? x.repeat_interleave(k, dim) : x; };
  return {rep(ctx, 0), rep(mask, 0), rep(h0, 1), rep(c0, 1), rep(keys, 0), rep(values, 0)};
}

SpeakerContext SpeakerContext::select(torch::Tensor rows) const {
  auto sel = [&rows](const torch::Tensor& x, int64_t dim) { return x.defined() ? x.index_select(dim, rows) : x; };
  return {sel(ctx, 0), sel(mask, 0), sel(h0, 1), sel(c0, 1), sel(keys, 0), sel(values, 0)};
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
  const int64_t t = ctx.size(1);
  namespace rnn = torch::nn::utils::rnn;
  auto x = drop_(torch::tanh(view_out_(torch::cat({seen, ctx}, -1))));
  auto out2 = lstm2_->forward_with_packed_input(rnn::pack_padded_sequence(x, lengths, true, false));
  auto enc = std::get<0>(rnn::pad_packed_sequence(std::get<0>(out2), true, 0.0, t));
  auto hn = std::get<0>(std::get<1>(out2)), cn = std::get<1>(std::get<1>(out2));  // [2, B, H/2]
  SpeakerContext e;
  e.ctx = drop_(enc);
  e.mask = steps_within(lengths, t).to(ctx.device());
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

torch::Tensor SpeakerImpl::action_visual_products(const SpeakerDecodingWeights& w, torch::Tensor visual) {
  return torch::mm(visual, w.lstm1_visual.t());
}

SpeakerImpl::BiLstmOutput SpeakerImpl::bilstm_from_input_products(torch::Tensor x, const StackedBiLstm& w,
                                                                  torch::Tensor valid) {
  const int64_t b = x.size(0), t = x.size(1), hh = w.hh[0].size(1);
  BiLstmOutput r;
  r.out = torch::zeros({b, t, 2 * hh}, x.options());
  for (int dir = 0; dir < 2; ++dir) {
    auto w_hh = w.hh[dir].t();
    auto gx = x.narrow(2, dir * 4 * hh, 4 * hh);
    auto h = torch::zeros({b, hh}, x.options()), c = torch::zeros({b, hh}, x.options());
    for (int64_t s = 0; s < t; ++s) {
      const int64_t at = dir ? t - 1 - s : s;
      auto g = torch::addmm(gx.select(1, at), h, w_hh).chunk(4, 1);  // torch's order: i, f, g, o
      auto c_next = torch::sigmoid(g[1]) * c + torch::sigmoid(g[0]) * tanh_by_sigmoid(g[2]);
      auto h_next = torch::sigmoid(g[3]) * tanh_by_sigmoid(c_next);
      auto m = valid.select(1, at).unsqueeze(1);  // a path's state stays as it is past its length
      c = torch::where(m, c_next, c);
      h = torch::where(m, h_next, h);
      r.out.select(1, at).narrow(1, dir * hh, hh).copy_(h_next * m);
    }
    r.h[dir] = h;
    r.c[dir] = c;
  }
  return r;
}

SpeakerContext SpeakerImpl::encode_streaming(const SpeakerDecodingWeights& w, torch::Tensor actions,
                                             torch::Tensor visual_products, torch::Tensor lengths, const ViewFiller& fill_views) {
  if (is_training()) throw std::logic_error("encode_streaming is for inference (eval mode)");
  const int64_t b = actions.size(0), t = actions.size(1), f = actions.size(2), d = c_.store_dim;
  auto x = torch::addmm(w.lstm1.bias, actions.narrow(2, d, f - d).reshape({b * t, f - d}), w.lstm1_orientation.t()).view({b, t, -1});
  if (d > 0) x += visual_products;
  const torch::Tensor valid = steps_within(lengths, t).to(x.device());
  auto ctx = bilstm_from_input_products(x, w.lstm1, valid).out;
  auto q = view_in_(ctx);
  // Steps past a path's length attend over zero views in encode(), which gives zero.
  auto seen = torch::zeros({b, t, f}, q.options());
  auto buffer = torch::empty({t, kNumViews, f});
  auto len = lengths.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    fill_views(i, buffer.data_ptr<float>());
    auto v = buffer.narrow(0, 0, len[i]).to(q.device());
    auto attn = torch::softmax(batched_dot(v, q[i].narrow(0, 0, len[i]).contiguous()), -1);  // [T_i, 36]
    seen[i].narrow(0, 0, len[i]).copy_(batched_weighted_sum(attn, v));
  }
  // encode_rest()'s function.
  auto x2 = tanh_by_sigmoid(view_out_(torch::cat({seen, ctx}, -1)));
  auto g2 = torch::addmm(w.lstm2.bias, x2.reshape({b * t, x2.size(2)}), w.lstm2.input.t()).view({b, t, -1});
  BiLstmOutput r = bilstm_from_input_products(g2, w.lstm2, valid);
  SpeakerContext e;
  e.ctx = r.out;
  e.mask = valid;
  e.h0 = torch::cat({r.h[0], r.h[1]}, -1).unsqueeze(0);
  e.c0 = torch::cat({r.c[0], r.c[1]}, -1).unsqueeze(0);
  return e;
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

SpeakerDecodingWeights SpeakerImpl::decoding_weights() {
  if (is_training()) throw std::logic_error("decoding_weights is for inference (eval mode)");
  torch::NoGradGuard no_grad;
  SpeakerDecodingWeights w;
  w.lstm1 = stacked(lstm1_);
  w.lstm1_visual = w.lstm1.input.narrow(1, 0, c_.store_dim).contiguous();
  w.lstm1_orientation = w.lstm1.input.narrow(1, c_.store_dim, c_.feature_dim - c_.store_dim).contiguous();
  w.lstm1.input = torch::Tensor();
  w.lstm2 = stacked(lstm2_);
  auto param = [&](const char* name) { return decoder_->named_parameters()[name]; };
  w.word_gates = torch::addmm(param("bias_ih_l0") + param("bias_hh_l0"), embedding_->weight, param("weight_ih_l0").t());
  w.w_hh = param("weight_hh_l0");
  w.w_out_state = word_out_->weight.narrow(1, c_.hidden, c_.hidden);  // word_out reads [weighted; state]
  return w;
}

SpeakerContext SpeakerImpl::for_decoding(const SpeakerContext& e) {
  if (is_training()) throw std::logic_error("for_decoding is for inference (eval mode)");
  SpeakerContext d = e;
  d.keys = torch::matmul(e.ctx, word_in_->weight);                                     // ctx_t W_in
  d.values = torch::matmul(e.ctx, word_out_->weight.narrow(1, 0, c_.hidden).t());  // W_a ctx_t
  return d;
}

torch::Tensor SpeakerImpl::step(const SpeakerDecodingWeights& w, const SpeakerContext& e, torch::Tensor words,
                                torch::Tensor& h, torch::Tensor& c) {
  auto gates = torch::addmm(w.word_gates.index_select(0, words), h, w.w_hh.t()).chunk(4, 1);  // torch's order: i, f, g, o
  c = torch::sigmoid(gates[1]) * c + torch::sigmoid(gates[0]) * tanh_by_sigmoid(gates[2]);
  h = torch::sigmoid(gates[3]) * tanh_by_sigmoid(c);
  auto scores = batched_dot(e.keys, h);  // [N, T]
  auto attn = torch::softmax(scores.masked_fill(~e.mask, -std::numeric_limits<float>::infinity()), -1);
  auto attended = batched_weighted_sum(attn, e.values);  // [N, H]
  return project_(tanh_by_sigmoid(torch::addmm(attended, h, w.w_out_state.t())));
}

}  // namespace navforge
