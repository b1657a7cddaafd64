#include "navforge/speaker/training.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/formats/shard.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace fs = std::filesystem;

// ---- data ----

SpeakerCorpus load_corpus(const SpeakerWorld& world, const std::string& file, const R2RVocab& vocab,
                          bool need_instructions, size_t max_length) {
  SpeakerCorpus c;
  c.file = file;
  c.records = read_r2r(file);
  if (c.records.empty()) throw InputError(file, "", "holds no paths");
  for (size_t i = 0; i < c.records.size(); ++i) {
    const R2RPath& p = c.records[i];
    const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
    c.paths.push_back(world.prepare(p, file, record));
    if (need_instructions && p.instructions.empty()) throw InputError(file, record, "has no instructions");
    std::vector<std::vector<int32_t>> enc;
    std::vector<Tokens> refs;
    for (auto& text : p.instructions) {
      std::vector<int32_t> ids = vocab.encode(text, max_length);
      while (!ids.empty() && ids.back() == R2RVocab::kPad) ids.pop_back();
      enc.push_back(std::move(ids));
      refs.push_back(r2r_split_sentence(text));
    }
    c.encoded.push_back(std::move(enc));
    c.references.push_back(std::move(refs));
  }
  return c;
}

SpeakerBatch make_batch(const SpeakerWorld& world, const std::vector<const SpeakerPath*>& paths, torch::Device device) {
  const int64_t b = int64_t(paths.size()), f = world.feature_dim();
  int64_t t = 0;
  for (auto* p : paths) t = std::max<int64_t>(t, int64_t(p->steps.size()));
  auto views = torch::zeros({b, t, kNumViews, f});
  auto actions = torch::zeros({b, t, f});
  auto lengths = torch::empty({b}, torch::kLong);
  for (int64_t i = 0; i < b; ++i) {
    world.fill(*paths[size_t(i)], views[i].data_ptr<float>(), actions[i].data_ptr<float>());
    lengths[i] = int64_t(paths[size_t(i)]->steps.size());
  }
  return {actions.to(device), views.to(device), lengths};
}

// ---- checkpoints ----

namespace {
const char* kSchema = "navforge.speaker";
constexpr int kSchemaVersion = 1;

}  // namespace

AgentModel checkpoint_agent(const CheckpointInfo& info, const std::string& path) {
  AgentModel m = AgentModel::kContinuous;
  if (info.extra.contains("agent") &&
      !(info.extra["agent"].is_string() && agent_model_from_name(info.extra["agent"].get<std::string>(), &m)))
    throw InputError(path, "extra.agent", "not an agent model (discretized or continuous)");
  return m;
}

void save_checkpoint(const std::string& path, Speaker& model, const CheckpointInfo& info, torch::optim::Adam* opt) {
  ShardWriter w;
  add_parameters(w, *model);
  if (opt) add_adam_state(w, *model, *opt);
  set_checkpoint_header(w, kSchema, kSchemaVersion, {info.config.to_json(), info.vocab, info.iteration, info.extra});
  char best[64];
  std::snprintf(best, sizeof best, "%.17g", info.best_bleu);
  w.set_metadata("best_bleu", best);
  w.write(path);
}

CheckpointInfo read_checkpoint_info(const std::string& path) {
  ShardReader r(path);
  const CheckpointHeader h = read_checkpoint_header(r, kSchema, kSchemaVersion, "speaker");
  CheckpointInfo info;
  try {
    info.config = SpeakerConfig::from_json(h.config);
    info.best_bleu = std::stod(r.metadata("best_bleu"));
  } catch (const std::exception& e) {
    throw InputError(path, "metadata", std::string("checkpoint description is damaged: ") + e.what());
  }
  info.vocab = h.vocab;
  info.iteration = h.iteration;
  info.extra = h.extra;
  if (int(info.vocab.size()) != info.config.vocab) throw InputError(path, "vocab", "vocabulary size disagrees with the config");
  return info;
}

Speaker load_checkpoint(const std::string& path, CheckpointInfo* info, torch::Device device) {
  *info = read_checkpoint_info(path);
  ShardReader r(path);
  Speaker model(info->config);
  copy_parameters(r, *model);
  model->to(device);
  return model;
}

void restore_training_state(const std::string& path, Speaker& model, torch::optim::Adam& optimizer) {
  restore_adam_state(ShardReader(path), *model, optimizer);
}

// ---- decoding ----

bool decode_mode_from_name(const std::string& name, DecodeOptions::Mode* out) {
  if (name == "argmax") *out = DecodeOptions::Mode::kArgmax;
  else if (name == "sample") *out = DecodeOptions::Mode::kSample;
  else if (name == "beam") *out = DecodeOptions::Mode::kBeam;
  else return false;
  return true;
}

namespace {
// Words never generated: padding, unknown, and BOS.
void mask_specials(torch::Tensor& logits, const R2RVocab& vocab) {
  logits.index_fill_(1, torch::tensor({int64_t(R2RVocab::kPad), int64_t(R2RVocab::kUnk), int64_t(vocab.bos())}, torch::kLong).to(logits.device()),
                     -std::numeric_limits<float>::infinity());
}

// Draws one word from a row of probabilities with top-k / top-p filtering.
int draw(const float* probs, int v, const DecodeOptions& o, double u) {
  std::vector<int> order(static_cast<size_t>(v));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return probs[a] > probs[b]; });
  size_t keep = o.top_k > 0 ? std::min(size_t(o.top_k), order.size()) : order.size();
  double mass = 0;
  for (size_t i = 0; i < keep; ++i) {
    mass += probs[order[i]];
    if (mass >= o.top_p) { keep = i + 1; break; }
  }
  double total = 0;
  for (size_t i = 0; i < keep; ++i) total += probs[order[i]];
  double x = u * total;
  for (size_t i = 0; i < keep; ++i) {
    x -= probs[order[i]];
    if (x <= 0) return order[i];
  }
  return order[keep - 1];
}

// Argmax (k = 1) or k samples per path.
std::vector<std::vector<Generated>> greedy_or_sample(Speaker& model, const SpeakerContext& enc, const R2RVocab& vocab,
                                                     const std::vector<int64_t>& ids, const DecodeOptions& o, int k) {
  const int64_t n = int64_t(ids.size()), rows = n * k;
  const bool sample = o.mode == DecodeOptions::Mode::kSample;
  SpeakerContext e = enc.repeat(k);
  torch::Tensor h = e.h0, c = e.c0;
  auto words = torch::full({rows}, int64_t(vocab.bos()), torch::kLong).to(e.ctx.device());
  std::vector<Generated> out(static_cast<size_t>(rows));
  std::vector<char> done(static_cast<size_t>(rows), 0);
  int64_t remaining = rows;
  for (int t = 0; t <= o.max_length && remaining > 0; ++t) {
    auto logits = model->step(e, words, h, c);
    mask_specials(logits, vocab);
    if (t == o.max_length) {  // only EOS is left to say
      logits.fill_(-std::numeric_limits<float>::infinity());
      logits.index_fill_(1, torch::tensor({int64_t(R2RVocab::kEos)}).to(logits.device()), 0.0);
    }
    auto logp = torch::log_softmax(logits, -1).to(torch::kCPU).contiguous();
    torch::Tensor chosen;
    if (!sample) {
      chosen = logp.argmax(-1);
    } else {
      auto probs = torch::softmax(logits.to(torch::kCPU) / o.temperature, -1).contiguous();
      chosen = torch::empty({rows}, torch::kLong);
      const int v = int(probs.size(1));
      for (int64_t r = 0; r < rows; ++r) {
        if (done[size_t(r)]) { chosen[r] = int64_t(R2RVocab::kPad); continue; }
        const uint64_t hsh = hash_combine(hash_combine(hash_combine(o.seed, uint64_t(ids[size_t(r / k)])), uint64_t(r % k)), uint64_t(t));
        chosen[r] = int64_t(draw(probs[r].data_ptr<float>(), v, o, unit_double(hsh)));
      }
    }
    auto acc = chosen.accessor<int64_t, 1>();
    auto lp = logp.accessor<float, 2>();
    for (int64_t r = 0; r < rows; ++r) {
      if (done[size_t(r)]) continue;
      const int64_t w = acc[r];
      out[size_t(r)].logprob += lp[r][w];
      if (w == R2RVocab::kEos) {
        done[size_t(r)] = 1;
        --remaining;
      } else {
        out[size_t(r)].words.push_back(int32_t(w));
      }
    }
    words = chosen.clamp_min(0).to(e.ctx.device());
  }
  std::vector<std::vector<Generated>> res(static_cast<size_t>(n));
  for (int64_t r = 0; r < rows; ++r) res[size_t(r / k)].push_back(std::move(out[size_t(r)]));
  return res;
}

struct Hypothesis {
  std::vector<int32_t> words;
  double logprob;
  double rank;  // logprob / (length + 1)^alpha
};

std::vector<std::vector<Generated>> beam_search(Speaker& model, const SpeakerContext& enc, const R2RVocab& vocab,
                                                int64_t n, const DecodeOptions& o) {
  const int64_t b = o.beam;
  const double ninf = -std::numeric_limits<double>::infinity();
  SpeakerContext e = enc.repeat(b);
  torch::Tensor h = e.h0, c = e.c0;
  const auto device = e.ctx.device();
  auto words = torch::full({n * b}, int64_t(vocab.bos()), torch::kLong).to(device);
  std::vector<double> score(static_cast<size_t>(n * b), ninf);
  for (int64_t i = 0; i < n; ++i) score[size_t(i * b)] = 0;  // the first step expands beam 0 only
  std::vector<std::vector<int32_t>> hist(static_cast<size_t>(n * b));
  std::vector<std::vector<Hypothesis>> finished(static_cast<size_t>(n));
  std::vector<char> done(static_cast<size_t>(n), 0);
  auto rank = [&](double lp, size_t len) { return o.length_penalty == 0 ? lp : lp / std::pow(double(len + 1), o.length_penalty); };
  for (int t = 0; t <= o.max_length; ++t) {
    auto logits = model->step(e, words, h, c);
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
    h = h.index_select(1, sel);
    c = c.index_select(1, sel);
    words = torch::tensor(next, torch::kLong).to(device);
    score = std::move(nscore);
    hist = std::move(nhist);
  }
  std::vector<std::vector<Generated>> res(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    auto& fin = finished[size_t(i)];
    std::stable_sort(fin.begin(), fin.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.rank > b.rank; });
    for (int k = 0; k < o.per_path && k < int(fin.size()); ++k) res[size_t(i)].push_back({fin[size_t(k)].words, fin[size_t(k)].logprob});
  }
  return res;
}
}  // namespace

std::vector<std::vector<Generated>> generate(Speaker& model, const SpeakerWorld& world,
                                             const std::vector<SpeakerPath>& paths,
                                             const std::vector<int64_t>& path_ids, const R2RVocab& vocab,
                                             const DecodeOptions& o, torch::Device device) {
  if (o.per_path < 1 || o.batch < 1 || o.max_length < 1 || o.beam < 1 || !(o.temperature > 0) || !(o.top_p > 0))
    throw InputError("", "options", "decoding needs positive per-path count, batch, max length, beam, temperature, top-p");
  if (o.mode == DecodeOptions::Mode::kBeam && o.per_path > o.beam)
    throw InputError("", "options", "beam search gives at most --beam instructions per path");
  model->eval();
  // Workers decode whole batches, each with a single-threaded BLAS: a batch's numbers then do
  // not depend on --threads (a multi-threaded GEMM rounds differently with its thread count),
  // and small per-step products run without synchronisation.
  const size_t batches = (paths.size() + size_t(o.batch) - 1) / size_t(o.batch);
  std::vector<std::vector<std::vector<Generated>>> parts(batches);
  {
    ScopedBlasThreads single(1);
    parallel_for(batches, device.is_cpu() ? std::max(1, o.threads) : 1, [&](size_t bi) {
      torch::NoGradGuard no_grad;
      const size_t at = bi * size_t(o.batch), end = std::min(paths.size(), at + size_t(o.batch));
      std::vector<const SpeakerPath*> ptrs;
      for (size_t i = at; i < end; ++i) ptrs.push_back(&paths[i]);
      SpeakerBatch b = make_batch(world, ptrs, device);
      SpeakerContext e = model->encode(b.actions, b.views, b.lengths);
      std::vector<int64_t> ids(path_ids.begin() + long(at), path_ids.begin() + long(end));
      parts[bi] = o.mode == DecodeOptions::Mode::kBeam
                      ? beam_search(model, e, vocab, int64_t(end - at), o)
                      : greedy_or_sample(model, e, vocab, ids, o, o.mode == DecodeOptions::Mode::kArgmax ? 1 : o.per_path);
    });
  }
  std::vector<std::vector<Generated>> out;
  out.reserve(paths.size());
  for (auto& part : parts)
    for (auto& p : part) out.push_back(std::move(p));
  return out;
}

SpeakerScores score_instructions(const std::vector<Tokens>& hyps, const std::vector<std::vector<Tokens>>& refs) {
  SpeakerScores s;
  s.count = hyps.size();
  s.closest = corpus_bleu(hyps, refs, BleuLength::kClosest);
  s.shortest = corpus_bleu(hyps, refs, BleuLength::kShortest);
  s.cider_d = corpus_cider_d(hyps, refs);
  double len = 0;
  for (auto& h : hyps) len += double(h.size());
  s.average_length = hyps.empty() ? 0 : len / double(hyps.size());
  return s;
}

// ---- training ----

namespace {
struct Sample {
  uint32_t path, instr;
};

// Decoder inputs (BOS w1 .. wn) and targets (w1 .. wn EOS) of encoded instructions, padded.
std::pair<torch::Tensor, torch::Tensor> teacher_forcing(const std::vector<const std::vector<int32_t>*>& seqs,
                                                        int64_t* words = nullptr) {
  int64_t l = 0;
  for (auto* s : seqs) l = std::max<int64_t>(l, int64_t(s->size()) - 1);
  auto in = torch::zeros({int64_t(seqs.size()), l}, torch::kLong), tgt = torch::zeros({int64_t(seqs.size()), l}, torch::kLong);
  auto ia = in.accessor<int64_t, 2>(), ta = tgt.accessor<int64_t, 2>();
  for (size_t r = 0; r < seqs.size(); ++r)
    for (size_t k = 0; k + 1 < seqs[r]->size(); ++k) {
      ia[int64_t(r)][int64_t(k)] = (*seqs[r])[k];
      ta[int64_t(r)][int64_t(k)] = (*seqs[r])[k + 1];
      if (words) ++*words;
    }
  return {in, tgt};
}

// Validation: teacher-forced loss and argmax BLEU-4 (closest reference length) on the first
// `limit` paths.
std::pair<double, double> validate(Speaker& model, const SpeakerWorld& world, const SpeakerCorpus& val,
                                   const R2RVocab& vocab, int limit, int batch, int threads, torch::Device device) {
  const size_t n = limit > 0 ? std::min(val.paths.size(), size_t(limit)) : val.paths.size();
  torch::NoGradGuard ng;
  model->eval();
  double loss_sum = 0;
  int64_t tokens = 0;
  for (size_t at = 0; at < n; at += size_t(batch)) {
    std::vector<const SpeakerPath*> ptrs;
    std::vector<const std::vector<int32_t>*> seqs;
    for (size_t i = at; i < std::min(n, at + size_t(batch)); ++i)
      for (auto& s : val.encoded[i]) {
        ptrs.push_back(&val.paths[i]);
        seqs.push_back(&s);
      }
    if (ptrs.empty()) continue;
    SpeakerBatch b = make_batch(world, ptrs, device);
    auto [in, tgt] = teacher_forcing(seqs);
    auto logits = model->decode(model->encode(b.actions, b.views, b.lengths), in.to(device));
    auto loss = torch::nn::functional::cross_entropy(
        logits.reshape({-1, logits.size(-1)}), tgt.to(device).reshape({-1}),
        torch::nn::functional::CrossEntropyFuncOptions().ignore_index(R2RVocab::kPad).reduction(torch::kSum));
    loss_sum += loss.item<double>();
    tokens += (tgt != R2RVocab::kPad).sum().item<int64_t>();
  }
  std::vector<SpeakerPath> paths(val.paths.begin(), val.paths.begin() + long(n));
  std::vector<int64_t> ids;
  for (size_t i = 0; i < n; ++i) ids.push_back(val.records[i].path_id);
  DecodeOptions d;
  d.batch = batch;
  d.threads = threads;
  auto gen = generate(model, world, paths, ids, vocab, d, device);
  std::vector<Tokens> hyps;
  for (auto& g : gen) hyps.push_back(r2r_split_sentence(vocab.decode(g[0].words)));
  std::vector<std::vector<Tokens>> refs(val.references.begin(), val.references.begin() + long(n));
  model->train();
  return {tokens ? loss_sum / double(tokens) : 0, corpus_bleu(hyps, refs).bleu[3]};
}
}  // namespace

double train_speaker(const TrainOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  if (o.batch < 1 || o.iterations < 1 || o.val_every < 1 || o.log_every < 1 || !(o.lr > 0))
    throw InputError("", "options", "batch, iterations, --val-every, --log-every and --lr must be positive");
  if (o.model.hidden < 2 || o.model.hidden % 2) throw InputError("", "--hidden", "must be an even number of at least 2");
  if (o.model.word_embedding < 1) throw InputError("", "--word-embedding", "must be positive");
  std::vector<R2RPath> train_records = read_r2r(o.train_file);
  std::vector<std::string> scans = scans_of(train_records);
  std::vector<R2RPath> val_records;
  if (!o.val_file.empty()) {
    val_records = read_r2r(o.val_file);
    for (auto& s : scans_of(val_records)) scans.push_back(s);
    std::sort(scans.begin(), scans.end());
    scans.erase(std::unique(scans.begin(), scans.end()), scans.end());
  }
  SpeakerWorld world(o.connectivity, scans, o.store, o.agent);

  // The vocabulary: a file, or built from the training instructions; a resumed run keeps its own.
  CheckpointInfo info;
  if (!o.resume.empty()) {
    info = read_checkpoint_info(o.resume);
    if (checkpoint_agent(info, o.resume) != o.agent)
      throw InputError(o.resume, "agent", std::string("the checkpoint was trained with the ") +
                                              agent_model_name(checkpoint_agent(info, o.resume)) + " agent, not --agent " +
                                              agent_model_name(o.agent));
  }
  std::vector<std::string> texts;
  for (auto& p : train_records) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
  R2RVocab vocab = o.vocab_file.empty() ? R2RVocab::build(texts, o.min_count) : R2RVocab::read(o.vocab_file);
  if (!o.resume.empty() && info.vocab != vocab.words())
    throw InputError(o.resume, "vocab", "the checkpoint was trained with another vocabulary (" +
                                            std::to_string(info.vocab.size()) + " words, here " +
                                            std::to_string(vocab.size()) + ")");
  SpeakerCorpus train = load_corpus(world, o.train_file, vocab, true);
  SpeakerCorpus val;
  if (!o.val_file.empty()) val = load_corpus(world, o.val_file, vocab, true);

  SpeakerConfig cfg = o.model;
  cfg.feature_dim = world.feature_dim();
  cfg.store_dim = world.store_dim();
  cfg.vocab = int(vocab.size());
  if (!o.resume.empty() && (info.config.feature_dim != cfg.feature_dim || info.config.store_dim != cfg.store_dim))
    throw InputError(o.resume, "config", "the checkpoint takes features of size " + std::to_string(info.config.feature_dim) +
                                             ", the data give " + std::to_string(cfg.feature_dim));
  torch::manual_seed(o.seed);
  Speaker model = o.resume.empty() ? Speaker(cfg) : load_checkpoint(o.resume, &info, device);
  model->to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  int64_t start = 0;
  double best = -1;
  if (!o.resume.empty()) {
    restore_training_state(o.resume, model, opt);  // Adam's moments and the RNG state
    start = info.iteration;
    best = info.best_bleu;
  }
  fs::create_directories(o.output_dir);
  write_file_atomic(o.output_dir + "/vocab.txt", vocab.to_text());
  const std::string log_path = o.output_dir + "/train_log.tsv";
  std::string log = resumed_training_log(log_path, "iteration\ttrain_loss\tval_loss\tval_bleu4\tseconds\n", start);

  std::vector<Sample> samples;
  for (uint32_t p = 0; p < train.paths.size(); ++p)
    for (uint32_t k = 0; k < train.encoded[p].size(); ++k) samples.push_back({p, k});
  const int64_t per_epoch = int64_t(samples.size()) / o.batch > 0 ? int64_t(samples.size()) / o.batch : 1;
  std::vector<Sample> order;
  int64_t order_epoch = -1;

  nlohmann::ordered_json extra = {{"train", o.train_file}, {"val", o.val_file}, {"store", o.store},
                                  {"batch", o.batch}, {"lr", o.lr}, {"clip", o.clip}, {"seed", o.seed},
                                  {"agent", agent_model_name(o.agent)}};
  model->train();
  const double t0 = now_seconds();
  double loss_acc = 0;
  int64_t loss_n = 0, words = 0;
  for (int64_t it = start; it < o.iterations; ++it) {
    // Epoch e visits the samples in an order drawn from (seed, e); iteration it takes the
    // (it mod per_epoch)-th batch of it: the same whether or not the run was resumed.
    const int64_t epoch = it / per_epoch;
    if (epoch != order_epoch) {
      order = samples;
      Rng rng(hash_combine(o.seed, uint64_t(epoch)));
      for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
      order_epoch = epoch;
    }
    const size_t first = size_t(it % per_epoch) * size_t(o.batch);
    std::vector<const SpeakerPath*> ptrs;
    std::vector<const std::vector<int32_t>*> seqs;
    for (size_t i = first; i < std::min(order.size(), first + size_t(o.batch)); ++i) {
      ptrs.push_back(&train.paths[order[i].path]);
      seqs.push_back(&train.encoded[order[i].path][order[i].instr]);
    }
    SpeakerBatch b = make_batch(world, ptrs, device);
    auto [in, tgt] = teacher_forcing(seqs, &words);
    auto logits = model->decode(model->encode(b.actions, b.views, b.lengths), in.to(device));
    auto loss = torch::nn::functional::cross_entropy(logits.reshape({-1, logits.size(-1)}), tgt.to(device).reshape({-1}),
                                                     torch::nn::functional::CrossEntropyFuncOptions().ignore_index(R2RVocab::kPad));
    opt.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), o.clip);
    opt.step();
    loss_acc += loss.item<double>();
    ++loss_n;
    const int64_t done = it + 1;
    if (done % o.log_every == 0) {
      const double dt = now_seconds() - t0;
      std::fprintf(stderr, "train-speaker: iteration %lld/%lld loss %.4f (%.0f words/s, ETA %.0f s)\n", (long long)done,
                   (long long)o.iterations, loss_acc / double(loss_n), double(words) / dt,
                   dt / double(done - start) * double(o.iterations - done));
    }
    if (done % o.val_every == 0 || done == o.iterations) {
      double vloss = 0, bleu = -1;
      if (!o.val_file.empty()) std::tie(vloss, bleu) = validate(model, world, val, vocab, o.val_paths, 64, o.threads, device);
      char row[256];
      std::snprintf(row, sizeof row, "%lld\t%.5f\t%.5f\t%.5f\t%.1f\n", (long long)done, loss_acc / double(std::max<int64_t>(loss_n, 1)),
                    vloss, bleu, now_seconds() - t0);
      log += row;
      write_file_atomic(log_path, log);
      std::fprintf(stderr, "train-speaker: iteration %lld: train loss %.4f, val loss %.4f, val BLEU-4 %.4f%s\n",
                   (long long)done, loss_acc / double(std::max<int64_t>(loss_n, 1)), vloss, bleu,
                   bleu > best ? " (best so far)" : "");
      loss_acc = 0;
      loss_n = 0;
      CheckpointInfo ci{cfg, vocab.words(), done, std::max(best, bleu), extra};
      if (bleu > best || o.val_file.empty()) {
        best = std::max(best, bleu);
        ci.best_bleu = best;
        save_checkpoint(o.output_dir + "/best.safetensors", model, ci);
      }
      save_checkpoint(o.output_dir + "/last.safetensors", model, ci, &opt);
    }
  }
  return best;
}

}  // namespace navforge
