#include "navforge/speaker/decoding.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/nn/torch_io.h"
#include "navforge/speaker/corpus.h"

namespace navforge {

bool speaker_decode_mode_from_name(const std::string& name, SpeakerDecodeOptions::Mode* out) {
  if (name == "argmax") *out = SpeakerDecodeOptions::Mode::kArgmax;
  else if (name == "sample") *out = SpeakerDecodeOptions::Mode::kSample;
  else if (name == "beam") *out = SpeakerDecodeOptions::Mode::kBeam;
  else return false;
  return true;
}

namespace {
// Word ids in order of falling probability, ties in rising id: what std::stable_sort over the
// ids with `probs[a] > probs[b]` gives. Probabilities are non-negative floats, whose bit patterns
// order as their values, so a stable LSD radix sort of the inverted bits (4 passes of a byte) gives
// that order in O(V): a comparison sort of a 991-word vocabulary was most of a sampled step's
// per-row work.
void order_by_falling_probability(const float* probs, int v, WordOrderScratch& s) {
  const size_t n = size_t(v);
  s.keys.resize(n);
  s.spare.resize(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, probs + i, sizeof bits);
    s.keys[i] = (uint64_t(~bits) << 32) | uint64_t(i);  // the id below: ties stay in id order
  }
  for (int shift = 32; shift < 64; shift += 8) {
    size_t count[257] = {0};
    for (uint64_t k : s.keys) ++count[((k >> shift) & 0xff) + 1];
    if (count[((s.keys[0] >> shift) & 0xff) + 1] == n) continue;  // one digit value: the pass keeps the order
    for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
    for (uint64_t k : s.keys) s.spare[count[(k >> shift) & 0xff]++] = k;
    s.keys.swap(s.spare);
  }
}

}  // namespace

int draw_word(const float* probs, int v, int top_k, double top_p, double u, WordOrderScratch& s) {
  order_by_falling_probability(probs, v, s);
  auto word = [&](size_t i) { return int(uint32_t(s.keys[i])); };
  size_t keep = top_k > 0 ? std::min(size_t(top_k), s.keys.size()) : s.keys.size();
  double mass = 0;
  for (size_t i = 0; i < keep; ++i) {
    mass += probs[word(i)];
    if (mass >= top_p) { keep = i + 1; break; }
  }
  double total = 0;
  for (size_t i = 0; i < keep; ++i) total += probs[word(i)];
  double x = u * total;
  for (size_t i = 0; i < keep; ++i) {
    x -= probs[word(i)];
    if (x <= 0) return word(i);
  }
  return word(keep - 1);
}

namespace {
// Words never generated: padding, unknown, and BOS.
void mask_specials(torch::Tensor& logits, const R2RVocab& vocab) {
  logits.index_fill_(1, torch::tensor({int64_t(R2RVocab::kPad), int64_t(R2RVocab::kUnk), int64_t(vocab.bos())}, torch::kLong).to(logits.device()),
                     -std::numeric_limits<float>::infinity());
}

// Each row's first largest entry ([N, V] CPU float): torch's argmax, a loop (torch's took 0.1 ms
// for 64 rows of 992).
torch::Tensor first_argmax(const torch::Tensor& x) {
  const int64_t n = x.size(0), v = x.size(1);
  auto out = torch::empty({n}, torch::kLong);
  const float* p = x.data_ptr<float>();
  int64_t* o = out.data_ptr<int64_t>();
  for (int64_t r = 0; r < n; ++r, p += v) o[r] = std::max_element(p, p + v) - p;
  return out;
}

// Argmax (k = 1) or k samples per path. Rows that have said EOS leave the batch at once: a batch
// runs as many steps as its longest instruction, and with sampling nearly every batch of 384 rows
// has one that runs to --max-length (80 words against a mean of 29), so computing finished rows
// to the end was most of synthesis' work. The products' row count then falls as rows finish.
// Here that left every number as it was (prevalent.mk's first shard, 66,816 sampled instructions:
// the same bytes as decoding every row to the end); where a GEMM's rounding depends on its row
// count, the numbers still depend only on the batch, not on --threads.
std::vector<std::vector<GeneratedInstruction>> greedy_or_sample(Speaker& model, const SpeakerDecodingWeights& dw,
                                                     const SpeakerContext& enc, const R2RVocab& vocab,
                                                     const std::vector<int64_t>& ids, const SpeakerDecodeOptions& o, int k) {
  const int64_t n = int64_t(ids.size()), rows = n * k;
  const bool sample = o.mode == SpeakerDecodeOptions::Mode::kSample;
  SpeakerContext e = enc.repeat(k);
  torch::Tensor h = e.h0[0], c = e.c0[0];
  auto words = torch::full({rows}, int64_t(vocab.bos()), torch::kLong).to(e.ctx.device());
  std::vector<GeneratedInstruction> out(static_cast<size_t>(rows));
  std::vector<int64_t> live(static_cast<size_t>(rows));  // the row (path i * k + draw) at each batch position
  std::iota(live.begin(), live.end(), 0);
  WordOrderScratch scratch;
  for (int t = 0; t <= o.max_length && !live.empty(); ++t) {
    const int64_t m = int64_t(live.size());
    auto logits = model->step(dw, e, words, h, c);
    mask_specials(logits, vocab);
    if (t == o.max_length) {  // only EOS is left to say
      logits.fill_(-std::numeric_limits<float>::infinity());
      logits.index_fill_(1, torch::tensor({int64_t(R2RVocab::kEos)}).to(logits.device()), 0.0);
    }
    auto logp = torch::log_softmax(logits, -1).to(torch::kCPU).contiguous();
    torch::Tensor chosen;
    if (!sample) {
      chosen = first_argmax(logp);
    } else {
      auto probs = torch::softmax(logits.to(torch::kCPU) / o.temperature, -1).contiguous();
      chosen = torch::empty({m}, torch::kLong);
      const int v = int(probs.size(1));
      const float* p = probs.data_ptr<float>();
      int64_t* w = chosen.data_ptr<int64_t>();
      for (int64_t j = 0; j < m; ++j) {
        const int64_t r = live[size_t(j)];
        const uint64_t hsh = hash_combine(hash_combine(hash_combine(o.seed, uint64_t(ids[size_t(r / k)])), uint64_t(r % k)), uint64_t(t));
        w[j] = int64_t(draw_word(p + j * v, v, o.top_k, o.top_p, unit_double(hsh), scratch));
      }
    }
    auto acc = chosen.accessor<int64_t, 1>();
    auto lp = logp.accessor<float, 2>();
    std::vector<int64_t> staying;  // batch positions still speaking
    for (int64_t j = 0; j < m; ++j) {
      GeneratedInstruction& g = out[size_t(live[size_t(j)])];
      const int64_t w = acc[j];
      g.logprob += lp[j][w];
      if (w == R2RVocab::kEos) continue;
      g.words.push_back(int32_t(w));
      staying.push_back(j);
    }
    if (int64_t(staying.size()) < m && !staying.empty()) {
      auto sel = torch::tensor(staying, torch::kLong).to(e.ctx.device());
      e = e.select(sel);
      h = h.index_select(0, sel);
      c = c.index_select(0, sel);
      chosen = chosen.index_select(0, sel.to(chosen.device()));
      for (size_t q = 0; q < staying.size(); ++q) live[q] = live[size_t(staying[q])];
    }
    live.resize(staying.size());
    words = chosen.to(e.ctx.device());
  }
  std::vector<std::vector<GeneratedInstruction>> res(static_cast<size_t>(n));
  for (int64_t r = 0; r < rows; ++r) res[size_t(r / k)].push_back(std::move(out[size_t(r)]));
  return res;
}

struct Hypothesis {
  std::vector<int32_t> words;
  double logprob;
  double rank;  // logprob / (length + 1)^alpha
};

std::vector<std::vector<GeneratedInstruction>> beam_search(Speaker& model, const SpeakerDecodingWeights& dw,
                                                const SpeakerContext& enc, const R2RVocab& vocab, int64_t n,
                                                const SpeakerDecodeOptions& o) {
  const int64_t b = o.beam;
  const double ninf = -std::numeric_limits<double>::infinity();
  SpeakerContext e = enc.repeat(b);
  torch::Tensor h = e.h0[0], c = e.c0[0];
  const auto device = e.ctx.device();
  auto words = torch::full({n * b}, int64_t(vocab.bos()), torch::kLong).to(device);
  std::vector<double> score(static_cast<size_t>(n * b), ninf);
  for (int64_t i = 0; i < n; ++i) score[size_t(i * b)] = 0;  // the first step expands beam 0 only
  std::vector<std::vector<int32_t>> hist(static_cast<size_t>(n * b));
  std::vector<std::vector<Hypothesis>> finished(static_cast<size_t>(n));
  std::vector<char> done(static_cast<size_t>(n), 0);
  auto rank = [&](double lp, size_t len) { return o.length_penalty == 0 ? lp : lp / std::pow(double(len + 1), o.length_penalty); };
  for (int t = 0; t <= o.max_length; ++t) {
    auto logits = model->step(dw, e, words, h, c);
    mask_specials(logits, vocab);
    if (t == o.max_length) {
      logits.fill_(-std::numeric_limits<float>::infinity());
      logits.index_fill_(1, torch::tensor({int64_t(R2RVocab::kEos)}).to(device), 0.0);
    }
    auto logp = torch::log_softmax(logits, -1).to(torch::kCPU).to(torch::kDouble);
    const int64_t v = logp.size(1);
    auto total = logp + torch::tensor(score, torch::kDouble).unsqueeze(1);
    auto top = total.view({n, b * v}).topk(std::min<int64_t>(2 * b, b * v), 1);
    auto vals = std::get<0>(top).contiguous(), idx = std::get<1>(top).contiguous();
    auto va = vals.accessor<double, 2>();
    auto ia = idx.accessor<int64_t, 2>();
    std::vector<int64_t> src(static_cast<size_t>(n * b), 0), next(size_t(n * b), int64_t(R2RVocab::kEos));
    std::vector<double> nscore(static_cast<size_t>(n * b), ninf);
    std::vector<std::vector<int32_t>> nhist(static_cast<size_t>(n * b));
    for (int64_t i = 0; i < n; ++i) {
      if (done[size_t(i)]) continue;
      int64_t filled = 0;
      for (int64_t j = 0; j < idx.size(1) && filled < b; ++j) {
        const double s = va[i][j];
        if (s == ninf) break;
        const int64_t beam = ia[i][j] / v, w = ia[i][j] % v, row = i * b + beam;
        if (w == R2RVocab::kEos) {
          finished[size_t(i)].push_back({hist[size_t(row)], s, rank(s, hist[size_t(row)].size())});
          continue;
        }
        const int64_t dst = i * b + filled++;
        src[size_t(dst)] = row;
        next[size_t(dst)] = w;
        nscore[size_t(dst)] = s;
        nhist[size_t(dst)] = hist[size_t(row)];
        nhist[size_t(dst)].push_back(int32_t(w));
      }
      // Done when the beam holds enough finished hypotheses and no live one ranks above the best
      // (exact for length_penalty 0: log-probabilities only fall as words are added).
      auto& fin = finished[size_t(i)];
      if (int64_t(fin.size()) >= std::max<int64_t>(b, o.per_path)) {
        double best_fin = ninf, best_live = ninf;
        for (auto& hy : fin) best_fin = std::max(best_fin, hy.rank);
        for (int64_t k = 0; k < filled; ++k) best_live = std::max(best_live, rank(nscore[size_t(i * b + k)], nhist[size_t(i * b + k)].size()));
        if (best_fin >= best_live) done[size_t(i)] = 1;
      }
      if (filled == 0) done[size_t(i)] = 1;
    }
    if (std::all_of(done.begin(), done.end(), [](char d) { return d != 0; })) break;
    auto sel = torch::tensor(src, torch::kLong).to(device);
    h = h.index_select(0, sel);
    c = c.index_select(0, sel);
    words = torch::tensor(next, torch::kLong).to(device);
    score = std::move(nscore);
    hist = std::move(nhist);
  }
  std::vector<std::vector<GeneratedInstruction>> res(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    auto& fin = finished[size_t(i)];
    std::stable_sort(fin.begin(), fin.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.rank > b.rank; });
    for (int k = 0; k < o.per_path && k < int(fin.size()); ++k) res[size_t(i)].push_back({fin[size_t(k)].words, fin[size_t(k)].logprob});
  }
  return res;
}

// The first bi-LSTM's visual products (SpeakerImpl::action_visual_products) of every (viewpoint,
// view) the paths take an action towards, computed once for a decoding run: PREVALENT's 178,300
// paths take about a million actions towards some 30,000 (viewpoint, view) pairs. Rows are
// computed 64 at a time, as products of one shape, [64, D] x [D, 4H], on a single-threaded BLAS.
// A GEMM kernel rounds a row by its position in the product (OpenBLAS on a 2-core AMD EPYC: rows
// 0-5, 6-11 and 12-15 of every 16 sum in three orders), so each (viewpoint, view) sits at the
// slot its key names, key % 64, in the next group with that slot free; the others are zeros. A
// row's numbers then depend on its key alone, not on the paths decoded beside it nor on the
// sharding (tested).
class ActionVisualTable {
 public:
  ActionVisualTable(Speaker& model, const SpeakerDecodingWeights& w, const SpeakerWorld& world,
                    const std::vector<SpeakerPath>& paths, int threads, torch::Device device)
      : world_(world) {
    const int64_t d = world.store_dim();
    if (d == 0) return;
    std::vector<std::vector<SpeakerWorld::ActionView>> slots(kGroup);  // by key % kGroup, in first-use order
    for (const SpeakerPath& p : paths)
      for (size_t t = 0; t < p.steps.size(); ++t) {
        const SpeakerWorld::ActionView a = world.action_view(p, t);
        if (a.record < 0) continue;
        const uint64_t k = key(a);
        auto& slot = slots[k % kGroup];
        if (row_of_.emplace(k, int64_t(slot.size()) * kGroup + int64_t(k % kGroup)).second) slot.push_back(a);
      }
    size_t groups = 0;
    for (const auto& slot : slots) groups = std::max(groups, slot.size());
    std::vector<torch::Tensor> parts(groups);
    parallel_for(groups, device.is_cpu() ? std::max(1, threads) : 1, [&](size_t gi) {
      torch::NoGradGuard no_grad;
      auto visual = torch::zeros({kGroup, d});
      for (int64_t r = 0; r < kGroup; ++r)
        if (gi < slots[size_t(r)].size()) world.read_view(slots[size_t(r)][gi], visual[r].data_ptr<float>());
      parts[gi] = model->action_visual_products(w, visual.to(device));
    });
    parts.push_back(torch::zeros({1, 4 * int64_t(model->config().hidden)}, device));  // for STOP and padding
    zero_row_ = int64_t(groups) * kGroup;
    rows_ = torch::cat(parts, 0);
  }
  // [B, T, 4H] for a batch of paths padded to T steps; undefined without a store.
  torch::Tensor batch(const std::vector<const SpeakerPath*>& paths, int64_t t) const {
    if (!rows_.defined()) return {};
    std::vector<int64_t> idx(paths.size() * size_t(t), zero_row_);
    for (size_t i = 0; i < paths.size(); ++i)
      for (size_t s = 0; s < paths[i]->steps.size(); ++s) {
        const SpeakerWorld::ActionView a = world_.action_view(*paths[i], s);
        if (a.record >= 0) idx[i * size_t(t) + s] = row_of_.at(key(a));
      }
    return rows_.index_select(0, torch::tensor(idx, torch::kLong).to(rows_.device())).view({int64_t(paths.size()), t, -1});
  }

 private:
  static constexpr int64_t kGroup = 64;
  static uint64_t key(const SpeakerWorld::ActionView& a) { return uint64_t(a.record) * kNumViews + uint64_t(a.view); }
  const SpeakerWorld& world_;
  std::unordered_map<uint64_t, int64_t> row_of_;
  torch::Tensor rows_;
  int64_t zero_row_ = 0;
};

}  // namespace

std::vector<std::vector<GeneratedInstruction>> generate_instructions(Speaker& model, const SpeakerWorld& world,
                                             const std::vector<SpeakerPath>& paths,
                                             const std::vector<int64_t>& path_ids, const R2RVocab& vocab,
                                             const SpeakerDecodeOptions& o, torch::Device device) {
  if (o.per_path < 1 || o.batch < 1 || o.max_length < 1 || o.beam < 1 || !(o.temperature > 0) || !(o.top_p > 0))
    throw InputError("", "options", "decoding needs positive per-path count, batch, max length, beam, temperature, top-p");
  if (o.mode == SpeakerDecodeOptions::Mode::kBeam && o.per_path > o.beam)
    throw OptionError("per_path", "beam search gives at most beam instructions per path");
  model->eval();
  // Workers decode whole batches, each with a single-threaded BLAS: a batch's numbers then do
  // not depend on --threads (a multi-threaded GEMM rounds differently with its thread count),
  // and small per-step products run without synchronisation. The decoding weights' products
  // (the word table) are made single-threaded too: on a 2-core AMD EPYC a two-thread GEMM there
  // changed the output's bytes with --threads.
  const size_t batches = (paths.size() + size_t(o.batch) - 1) / size_t(o.batch);
  std::vector<std::vector<std::vector<GeneratedInstruction>>> parts(batches);
  {
    ScopedBlasThreads single(1);
    const SpeakerDecodingWeights dw = [&] {
      torch::NoGradGuard no_grad;
      return model->decoding_weights();
    }();
    const ActionVisualTable visual(model, dw, world, paths, o.threads, device);
    parallel_for(batches, device.is_cpu() ? std::max(1, o.threads) : 1, [&](size_t bi) {
      torch::NoGradGuard no_grad;
      const size_t at = bi * size_t(o.batch), end = std::min(paths.size(), at + size_t(o.batch));
      std::vector<const SpeakerPath*> ptrs;
      for (size_t i = at; i < end; ++i) ptrs.push_back(&paths[i]);
      SpeakerBatch b = make_speaker_batch(world, ptrs, device, /*with_views=*/false);
      auto visual_products = visual.batch(ptrs, b.actions.size(1));
      SpeakerContext e = model->for_decoding(model->encode_streaming(dw, b.actions, visual_products, b.lengths, [&](int64_t i, float* views) {
        world.fill(*ptrs[size_t(i)], views, nullptr);
      }));
      std::vector<int64_t> ids(path_ids.begin() + long(at), path_ids.begin() + long(end));
      parts[bi] = o.mode == SpeakerDecodeOptions::Mode::kBeam
                      ? beam_search(model, dw, e, vocab, int64_t(end - at), o)
                      : greedy_or_sample(model, dw, e, vocab, ids, o, o.mode == SpeakerDecodeOptions::Mode::kArgmax ? 1 : o.per_path);
    });
  }
  std::vector<std::vector<GeneratedInstruction>> out;
  out.reserve(paths.size());
  for (auto& part : parts)
    for (auto& p : part) out.push_back(std::move(p));
  return out;
}

}  // namespace navforge
