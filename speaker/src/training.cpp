#include "navforge/speaker/training.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/nn/training_loop.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace fs = std::filesystem;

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

// Validation on the first `limit` paths: the teacher-forced loss, the argmax BLEU-4 (closest
// reference length) and how many of the argmax instructions differ (a speaker that has learned
// the language but not yet to read the path says one instruction for every path, and BLEU-4 alone
// does not show it).
struct SpeakerValidation {
  double loss = 0, bleu4 = -1;
  size_t distinct = 0, paths = 0;
};
SpeakerValidation validate(Speaker& model, const SpeakerWorld& world, const SpeakerCorpus& val, const R2RVocab& vocab,
                           int limit, int batch, int threads, torch::Device device) {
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
    SpeakerBatch b = make_speaker_batch(world, ptrs, device);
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
  SpeakerDecodeOptions d;
  d.batch = batch;
  d.threads = threads;
  auto gen = generate_instructions(model, world, paths, ids, vocab, d, device);
  std::vector<Tokens> hyps;
  for (auto& g : gen) hyps.push_back(r2r_split_sentence(vocab.decode(g[0].words)));
  std::vector<std::vector<Tokens>> refs(val.references.begin(), val.references.begin() + long(n));
  model->train();
  SpeakerValidation v;
  v.loss = tokens ? loss_sum / double(tokens) : 0;
  v.bleu4 = corpus_bleu(hyps, refs).bleu[3];
  v.paths = hyps.size();
  std::sort(hyps.begin(), hyps.end());
  v.distinct = size_t(std::unique(hyps.begin(), hyps.end()) - hyps.begin());
  return v;
}

// The speaker's step (a teacher-forced batch of an epoch's seeded order), its validation (loss
// and BLEU-4) and checkpoints, for run_training.
struct SpeakerTrainer : Trainer {
  SpeakerTrainer(const SpeakerTrainOptions& o, const SpeakerWorld& world, const SpeakerCorpus& train,
                 const SpeakerCorpus& val, const R2RVocab& vocab, const SpeakerConfig& cfg, Speaker& model,
                 torch::optim::Adam& opt, const std::vector<Sample>& samples, const nlohmann::ordered_json& extra,
                 double best, torch::Device device)
      : o(o), world(world), train(train), val(val), vocab(vocab), cfg(cfg), model(model), opt(opt), samples(samples),
        extra(extra), best(best), device(device),
        batches(samples.size(), o.batch, o.seed, EpochBatches::Short::kFewer), t0(now_seconds()) {}

  double step(int64_t it) override {
    std::vector<const SpeakerPath*> ptrs;
    std::vector<const std::vector<int32_t>*> seqs;
    for (size_t i : batches.batch(it)) {
      ptrs.push_back(&train.paths[samples[i].path]);
      seqs.push_back(&train.encoded[samples[i].path][samples[i].instr]);
    }
    SpeakerBatch b = make_speaker_batch(world, ptrs, device);
    auto [in, tgt] = teacher_forcing(seqs, &words);
    auto logits = model->decode(model->encode(b.actions, b.views, b.lengths), in.to(device));
    auto loss = torch::nn::functional::cross_entropy(logits.reshape({-1, logits.size(-1)}), tgt.to(device).reshape({-1}),
                                                     torch::nn::functional::CrossEntropyFuncOptions().ignore_index(R2RVocab::kPad));
    return optimizer_step(opt, *model, loss, o.clip);
  }
  // The words and seconds so far let a benchmark take the time per iteration without the setup.
  std::string progress() override {
    char s[96];
    std::snprintf(s, sizeof s, "%.0f words/s, %lld words", double(words) / (now_seconds() - t0), (long long)words);
    return s;
  }
  std::string train_columns(double mean_loss) override { return fixed(mean_loss, 5); }
  Validation validate(int64_t) override {
    SpeakerValidation s;
    if (!o.val_file.empty()) s = navforge::validate(model, world, val, vocab, o.val_paths, 64, o.threads, device);
    Validation v;
    v.columns = fixed(s.loss, 5) + "\t" + fixed(s.bleu4, 5);
    if (!o.val_file.empty())
      v.shown = "val loss " + fixed(s.loss, 4) + ", val BLEU-4 " + fixed(s.bleu4, 4) + ", " + std::to_string(s.distinct) +
                " distinct instructions for " + std::to_string(s.paths) + " paths";
    v.best = s.bleu4 > best || o.val_file.empty();
    best = std::max(best, s.bleu4);
    return v;
  }
  void save(int64_t done, bool is_best) override {
    const SpeakerCheckpoint ci{cfg, vocab.words(), done, best, extra};
    if (is_best) save_speaker(o.output_dir + "/best.safetensors", model, ci);
    save_speaker(o.output_dir + "/last.safetensors", model, ci, &opt);
  }

  const SpeakerTrainOptions& o;
  const SpeakerWorld& world;
  const SpeakerCorpus &train, &val;
  const R2RVocab& vocab;
  const SpeakerConfig& cfg;
  Speaker& model;
  torch::optim::Adam& opt;
  const std::vector<Sample>& samples;
  const nlohmann::ordered_json& extra;
  double best;
  const torch::Device device;
  EpochBatches batches;  // epoch orders drawn from (seed, epoch): a resumed run draws the same
  const double t0;
  int64_t words = 0;
};
}  // namespace

double train_speaker(const SpeakerTrainOptions& o) {
  set_torch_threads(o.threads);
  const torch::Device device = parse_device(o.device);
  require_positive("batch", o.batch);
  require_positive("iterations", o.iterations);
  require_positive("val_every", o.val_every);
  require_positive("log_every", o.log_every);
  require_positive("lr", o.lr);
  if (o.model.hidden < 2 || o.model.hidden % 2) throw OptionError("hidden", "must be an even number of at least 2");
  if (o.model.word_embedding < 1) throw OptionError("word_embedding", "must be positive");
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
  SpeakerCheckpoint info;
  if (!o.resume.empty()) {
    info = read_speaker_checkpoint(o.resume);
    if (speaker_checkpoint_agent(info, o.resume) != o.agent)
      throw InputError(o.resume, "agent", std::string("the checkpoint was trained with the ") +
                                              agent_model_name(speaker_checkpoint_agent(info, o.resume)) + " agent, not --agent " +
                                              agent_model_name(o.agent));
  }
  std::vector<std::string> texts;
  for (auto& p : train_records) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
  R2RVocab vocab = o.vocab_file.empty() ? R2RVocab::build(texts, o.min_count) : R2RVocab::read(o.vocab_file);
  if (!o.resume.empty() && info.vocab != vocab.words())
    throw InputError(o.resume, "vocab", "the checkpoint was trained with another vocabulary (" +
                                            std::to_string(info.vocab.size()) + " words, here " +
                                            std::to_string(vocab.size()) + ")");
  SpeakerCorpus train = load_speaker_corpus(world, o.train_file, vocab, true);
  SpeakerCorpus val;
  if (!o.val_file.empty()) val = load_speaker_corpus(world, o.val_file, vocab, true);

  SpeakerConfig cfg = o.model;
  cfg.feature_dim = world.feature_dim();
  cfg.store_dim = world.store_dim();
  cfg.vocab = int(vocab.size());
  if (!o.resume.empty() && (info.config.feature_dim != cfg.feature_dim || info.config.store_dim != cfg.store_dim))
    throw InputError(o.resume, "config", "the checkpoint takes features of size " + std::to_string(info.config.feature_dim) +
                                             ", the data give " + std::to_string(cfg.feature_dim));
  torch::manual_seed(o.seed);
  Speaker model = o.resume.empty() ? Speaker(cfg) : load_speaker(o.resume, &info, device);
  model->to(device);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  int64_t start = 0;
  double best = -1;
  if (!o.resume.empty()) {
    restore_speaker_training_state(o.resume, model, opt);  // Adam's moments and the RNG state
    start = info.iteration;
    best = info.best_bleu;
  }
  fs::create_directories(o.output_dir);
  write_file_atomic(o.output_dir + "/vocab.txt", vocab.to_text());

  std::vector<Sample> samples;
  for (uint32_t p = 0; p < train.paths.size(); ++p)
    for (uint32_t k = 0; k < train.encoded[p].size(); ++k) samples.push_back({p, k});
  nlohmann::ordered_json extra = {{"train", o.train_file}, {"val", o.val_file}, {"store", o.store},
                                  {"batch", o.batch}, {"lr", o.lr}, {"clip", o.clip}, {"seed", o.seed},
                                  {"agent", agent_model_name(o.agent)}};
  model->train();
  SpeakerTrainer trainer{o, world, train, val, vocab, cfg, model, opt, samples, extra, best, device};
  run_training("train-speaker", "iteration", o.output_dir + "/train_log.tsv",
               "iteration\ttrain_loss\tval_loss\tval_bleu4\tseconds\n",
               {.start = start, .iterations = o.iterations, .val_every = o.val_every, .log_every = o.log_every}, trainer);
  return trainer.best;
}

}  // namespace navforge
