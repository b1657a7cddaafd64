// The speaker: metrics against NLTK and an independent CIDEr-D, overfitting, beam search,
// determinism and resuming, sharded synthesis, and bad input. Trained on R2R train paths over
// the shared graphs with orientation features (no images here).
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>

#include "navforge/features/feature_store.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/formats/shard.h"
#include "navforge/speaker/training.h"

#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

// The first n R2R train paths, keeping `instructions_per_path` instructions each.
std::string write_subset(const test::TempDir& dir, const std::string& name, size_t first, size_t n,
                         size_t instructions_per_path) {
  std::vector<R2RPath> all = read_r2r(test::r2r_file("train"));
  std::vector<R2RPath> sub(all.begin() + long(first), all.begin() + long(first + n));
  for (auto& p : sub) p.instructions.resize(std::min(p.instructions.size(), instructions_per_path));
  const std::string f = dir.file(name);
  write_r2r(f, sub);
  return f;
}

std::string vocab_file() { return test::shared_dir() + "/data/r2r/train_vocab.txt"; }

std::string train_cmd(const std::string& train, const std::string& out, int iterations, const std::string& extra = "") {
  return test::tool("train-speaker") + " --connectivity " + test::connectivity_dir() + " --train " + train +
         " --vocab " + vocab_file() + " -o " + out + " --iterations " + std::to_string(iterations) +
         " --batch 16 --hidden 128 --word-embedding 64 --feature-dropout 0 --threads 1 "
         "--log-every 1000 " + extra;
}

TEST(SpeakerMetrics, MatchNltkAndAnIndependentCiderD) {
  NAVFORGE_NEED_SHARED();
  // Hypotheses that overlap their references partly: path i's first instruction scored against
  // path i's other instructions (and, for some, against another path's).
  std::vector<R2RPath> val = read_r2r(test::r2r_file("val_seen"));
  std::vector<Tokens> hyps;
  std::vector<std::vector<Tokens>> refs;
  nlohmann::json cases = nlohmann::json::array();
  for (size_t i = 0; i < 120; ++i) {
    const R2RPath& p = val[i];
    const R2RPath& other = val[(i * 7 + 3) % val.size()];
    Tokens h = r2r_split_sentence(p.instructions[0]);
    std::vector<Tokens> r;
    for (size_t k = 1; k < p.instructions.size(); ++k) r.push_back(r2r_split_sentence(p.instructions[k]));
    if (i % 3 == 0) r.push_back(r2r_split_sentence(other.instructions[0]));
    if (i % 2 == 0) h.resize(h.size() * 2 / 3);  // short ones: the brevity penalty and the length rules matter
    hyps.push_back(h);
    refs.push_back(r);
    cases.push_back({{"hyp", h}, {"refs", r}});
  }
  test::TempDir dir;
  test::write_text(dir.file("cases.json"), cases.dump());
  auto r = test::run("/usr/bin/python3 " + std::string(NAVFORGE_SOURCE_DIR) + "/tests/reference/speaker_metrics_reference.py " +
                     dir.file("cases.json") + " 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto want = nlohmann::json::parse(r.output);
  const BleuScore closest = corpus_bleu(hyps, refs, BleuLength::kClosest);
  const BleuScore shortest = corpus_bleu(hyps, refs, BleuLength::kShortest);
  for (int n = 0; n < 4; ++n) {
    EXPECT_NEAR(closest.bleu[n], want["closest"][n].get<double>(), 1e-12) << "BLEU-" << n + 1;
    EXPECT_NEAR(shortest.bleu[n], want["shortest"][n].get<double>(), 1e-12) << "BLEU-" << n + 1;
  }
  EXPECT_GT(closest.bleu[3], 0.05);
  EXPECT_NE(closest.bleu[3], shortest.bleu[3]);  // the two length rules do differ here
  EXPECT_NEAR(corpus_cider_d(hyps, refs), want["cider_d"].get<double>(), 1e-9);
  // Perfect hypotheses: BLEU 1.
  std::vector<Tokens> same;
  std::vector<std::vector<Tokens>> same_refs;
  for (auto& rs : refs) { same.push_back(rs[0]); same_refs.push_back({rs[0]}); }
  EXPECT_DOUBLE_EQ(corpus_bleu(same, same_refs).bleu[3], 1.0);
}

TEST(SpeakerMetrics, EvalToolScoresTheMostCommonInstructionBaseline) {
  test::TempDir dir;
  auto path = [](int64_t id, std::vector<std::string> instr) {
    R2RPath p;
    p.scan = "s";
    p.path_id = id;
    p.path = {"a", "b"};
    p.instructions = std::move(instr);
    return p;
  };
  write_r2r(dir.file("train.json"), {path(1, {"Go left.", "Walk up the stairs."}), path(2, {"walk up the STAIRS .", "Stop."})});
  write_r2r(dir.file("val.json"), {path(7, {"walk up the stairs .", "climb the stairs"}), path(8, {"turn left"})});
  auto r = test::run(test::tool("eval-speaker") + " --baseline-most-common " + dir.file("train.json") + " --references " +
                     dir.file("val.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("baseline: \"walk up the stairs .\" (2 times"), std::string::npos) << r.output;
  // As if predicted: the same scores through --predictions.
  write_r2r(dir.file("pred.json"), {path(7, {"walk up the stairs."}), path(8, {"walk up the stairs."})});
  auto p = test::run(test::tool("eval-speaker") + " --predictions " + dir.file("pred.json") + " --references " + dir.file("val.json"));
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_EQ(r.output.substr(r.output.find('\n') + 1), p.output);
}

TEST(SpeakerEncoder, StreamingGivesTheBatchedNumbers) {
  // Synthesis encodes with each path's views filled on demand and the first bi-LSTM's visual
  // products computed apart (encode_streaming), training with the batch's views tensor and
  // torch's packed LSTM (encode): the same context to float rounding, on paths of unequal length
  // and features from a store (F16, so the action's single view is read on its own path too).
  // Synthesis computes those visual products once per (viewpoint, view) for all the paths: the
  // instructions do not depend on which paths are decoded together (as shards are).
  NAVFORGE_NEED_SHARED();
  test::TempDir dir;
  std::vector<R2RPath> records = read_r2r(test::r2r_file("train"));
  records.resize(8);
  {
    FeatureStoreInfo info;
    info.dim = 40;
    info.dtype = DType::F16;
    FeatureStoreWriter w(dir.file("store"), info);
    std::set<std::pair<std::string, std::string>> seen;
    std::vector<float> f(size_t(36 * info.dim));
    Rng rng(3);
    for (auto& p : records)
      for (auto& vp : p.path)
        if (seen.insert({p.scan, vp}).second) {
          for (auto& x : f) x = float(rng.uniform() - 0.5);
          w.add(p.scan, vp, f.data());
        }
    w.finish({});
  }
  SpeakerWorld world(test::connectivity_dir(), scans_of(records), dir.file("store"), AgentModel::kDiscretized);
  std::vector<SpeakerPath> paths;
  for (auto& p : records) paths.push_back(world.prepare(p, "train", std::to_string(p.path_id)));
  std::vector<const SpeakerPath*> ptrs;
  std::set<size_t> lengths;
  for (auto& p : paths) ptrs.push_back(&p), lengths.insert(p.steps.size());
  ASSERT_GT(lengths.size(), 1u);
  SpeakerConfig c;
  c.feature_dim = world.feature_dim();
  c.store_dim = world.store_dim();
  c.vocab = 50;
  c.hidden = 64;
  c.word_embedding = 32;
  torch::manual_seed(5);
  Speaker model(c);
  model->eval();
  torch::NoGradGuard no_grad;
  const SpeakerBatch full = make_speaker_batch(world, ptrs, torch::kCPU);
  const SpeakerBatch lean = make_speaker_batch(world, ptrs, torch::kCPU, /*with_views=*/false);
  EXPECT_FALSE(lean.views.defined());
  EXPECT_TRUE(torch::equal(full.actions, lean.actions));
  const SpeakerContext a = model->encode(full.actions, full.views, full.lengths);
  const SpeakerDecodingWeights w = model->decoding_weights();
  const int64_t b = lean.actions.size(0), t = lean.actions.size(1);
  auto visual = model->action_visual_products(w, lean.actions.narrow(2, 0, c.store_dim).reshape({b * t, c.store_dim})).view({b, t, -1});
  const SpeakerContext s = model->encode_streaming(w, lean.actions, visual, lean.lengths, [&](int64_t i, float* views) {
    world.fill(*ptrs[size_t(i)], views, nullptr);
  });
  auto close = [](const torch::Tensor& x, const torch::Tensor& y) { return torch::allclose(x, y, 1e-4, 1e-5); };
  EXPECT_TRUE(close(a.ctx, s.ctx)) << (a.ctx - s.ctx).abs().max().item<float>();
  EXPECT_TRUE(torch::equal(a.mask, s.mask));
  EXPECT_TRUE(close(a.h0, s.h0)) << (a.h0 - s.h0).abs().max().item<float>();
  EXPECT_TRUE(close(a.c0, s.c0)) << (a.c0 - s.c0).abs().max().item<float>();

  R2RVocab vocab([&] {
    std::vector<std::string> words{"<PAD>", "<UNK>", "<EOS>"};
    while (int(words.size()) < c.vocab - 1) words.push_back("w" + std::to_string(words.size()));
    return words;  // <BOS> appended: c.vocab words
  }());
  ASSERT_EQ(int(vocab.size()), c.vocab);
  SpeakerDecodeOptions o;
  o.batch = 3;
  o.max_length = 12;
  std::vector<int64_t> ids(paths.size());
  std::iota(ids.begin(), ids.end(), 0);
  auto all = generate_instructions(model, world, paths, ids, vocab, o);
  for (size_t at = 0; at < paths.size(); at += 3) {  // as three shards of whole batches
    const size_t end = std::min(paths.size(), at + 3);
    auto part = generate_instructions(model, world, {paths.begin() + long(at), paths.begin() + long(end)},
                                      {ids.begin() + long(at), ids.begin() + long(end)}, vocab, o);
    for (size_t i = at; i < end; ++i) {
      EXPECT_EQ(all[i][0].words, part[i - at][0].words) << "path " << i;
      EXPECT_EQ(all[i][0].logprob, part[i - at][0].logprob) << "path " << i;
    }
  }
  model->train();
  EXPECT_THROW(model->encode_streaming(w, lean.actions, visual, lean.lengths, [](int64_t, float*) {}), std::logic_error);
}

TEST(SpeakerDecoder, StepIsTeacherForcedDecodeOneWordAtATime) {
  // step() regroups decode()'s products (a word table for the LSTM's input product; the
  // attention's query and output products applied to the encoder states once): stepping through
  // the words from the encoder's state gives decode()'s logits (torch's LSTM over the whole
  // sequence) at every position, to float rounding, with a masked step in the shorter paths.
  SpeakerConfig c;
  c.feature_dim = 24;
  c.store_dim = 16;
  c.vocab = 40;
  c.hidden = 32;
  c.word_embedding = 12;
  torch::manual_seed(7);
  Speaker model(c);
  model->eval();
  torch::NoGradGuard no_grad;
  const int64_t b = 5, t = 4, l = 9;
  SpeakerContext e;
  e.ctx = torch::randn({b, t, c.hidden});
  auto lengths = torch::tensor({4, 2, 3, 1, 4}, torch::kLong);
  e.mask = torch::arange(t).unsqueeze(0) < lengths.unsqueeze(1);
  e.ctx = e.ctx * e.mask.unsqueeze(2);  // the encoder's states are zero past a path's length
  e.h0 = torch::randn({1, b, c.hidden});
  e.c0 = torch::randn({1, b, c.hidden});
  auto words = torch::randint(3, c.vocab, {b, l}, torch::kLong);
  const torch::Tensor teacher = model->decode(e, words);  // [B, L, V]
  const SpeakerDecodingWeights w = model->decoding_weights();
  const SpeakerContext d = model->for_decoding(e);
  torch::Tensor h = e.h0[0], cell = e.c0[0];
  for (int64_t i = 0; i < l; ++i) {
    const torch::Tensor stepped = model->step(w, d, words.select(1, i), h, cell);
    EXPECT_TRUE(torch::allclose(stepped, teacher.select(1, i), 1e-4, 1e-5)) << "word " << i << ": max difference "
        << (stepped - teacher.select(1, i)).abs().max().item<float>();
  }
  // select() and repeat() keep the rows' prepared states with them.
  const SpeakerContext r = d.repeat(2).select(torch::tensor({3, 8}, torch::kLong));  // items 1 and 4
  EXPECT_TRUE(torch::equal(r.keys, d.keys.index_select(0, torch::tensor({1, 4}, torch::kLong))));
  EXPECT_TRUE(torch::equal(r.values[1], d.values[4]));
  EXPECT_TRUE(torch::equal(r.h0[0][0], e.h0[0][1]));
  model->train();
  EXPECT_THROW(model->decoding_weights(), std::logic_error);
}

// The sampler's word against the rule written out with a comparison sort (the code before the
// radix sort): the same word for every draw, on peaked, flat, tied and zero-filled rows, with
// top-k and top-p cuts.
int draw_by_stable_sort(const std::vector<float>& probs, int top_k, double top_p, double u) {
  std::vector<int> order(probs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return probs[size_t(a)] > probs[size_t(b)]; });
  size_t keep = top_k > 0 ? std::min(size_t(top_k), order.size()) : order.size();
  double mass = 0;
  for (size_t i = 0; i < keep; ++i) {
    mass += probs[size_t(order[i])];
    if (mass >= top_p) { keep = i + 1; break; }
  }
  double total = 0;
  for (size_t i = 0; i < keep; ++i) total += probs[size_t(order[i])];
  double x = u * total;
  for (size_t i = 0; i < keep; ++i) {
    x -= probs[size_t(order[i])];
    if (x <= 0) return order[i];
  }
  return order[keep - 1];
}

TEST(SpeakerSampling, RadixOrderedDrawIsTheStableSortDraw) {
  Rng rng(11);
  WordOrderScratch scratch;
  int draws = 0;
  std::set<int> seen;  // the words drawn
  for (int row = 0; row < 400; ++row) {
    const int v = row % 5 == 0 ? 7 : 991;
    const double sharpness = std::vector<double>{0.1, 1, 4, 12}[size_t(row % 4)];
    std::vector<float> logits(static_cast<size_t>(v));
    for (auto& l : logits) l = float((rng.uniform() - 0.5) * 6 * sharpness);
    if (row % 3 == 1)  // ties: a few logit values shared by many words
      for (auto& l : logits) l = std::round(l / 2) * 2;
    auto t = torch::softmax(torch::from_blob(logits.data(), {v}), 0).contiguous();
    std::vector<float> probs(t.data_ptr<float>(), t.data_ptr<float>() + v);
    if (row % 7 == 2)  // exact zeros (masked words) and an underflowed tail
      for (int i = 0; i < v; i += 3) probs[size_t(i)] = 0;
    for (auto [top_k, top_p] : std::vector<std::pair<int, double>>{{0, 1.0}, {0, 0.9}, {5, 1.0}, {40, 0.5}}) {
      for (double u : {0.0, rng.uniform(), rng.uniform(), 0.999999999}) {
        const int want = draw_by_stable_sort(probs, top_k, top_p, u);
        ASSERT_EQ(draw_word(probs.data(), v, top_k, top_p, u, scratch), want)
            << "row " << row << " top_k " << top_k << " top_p " << top_p << " u " << u;
        ++draws;
        seen.insert(want);
      }
    }
  }
  EXPECT_EQ(draws, 400 * 16);
  EXPECT_GT(seen.size(), 100u);  // the draws reach far down the order, not only the top word
}

class SpeakerTraining : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::shared_dir().empty()) return;
    train_ = write_subset(dir_, "train16.json", 0, 16, 1);
  }
  test::TempDir dir_;
  std::string train_;
};

TEST_F(SpeakerTraining, OverfitsAndArgmaxReproducesTheInstructions) {
  NAVFORGE_NEED_SHARED();
  const std::string out = dir_.file("overfit");
  auto r = test::run(train_cmd(train_, out, 400, "--dropout 0 --lr 5e-3 --val " + train_ + " --val-every 400"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The loss on the training instructions (teacher forced, eval mode: the log's val_loss) is near zero.
  std::vector<std::string> log = read_lines(out + "/train_log.tsv");
  ASSERT_EQ(log.size(), 2u);
  const size_t c1 = log[1].find('\t'), c2 = log[1].find('\t', c1 + 1);
  EXPECT_LT(std::stod(log[1].substr(c2 + 1)), 0.05) << log[1];

  SpeakerCheckpoint info;
  Speaker model = load_speaker(out + "/best.safetensors", &info);
  R2RVocab vocab(info.vocab);
  SpeakerWorld world(test::connectivity_dir(), scans_of(read_r2r(train_)), "", AgentModel::kDiscretized);
  SpeakerCorpus corpus = load_speaker_corpus(world, train_, vocab, true);
  std::vector<int64_t> ids;
  for (auto& p : corpus.records) ids.push_back(p.path_id);
  SpeakerDecodeOptions d;
  auto gen = generate_instructions(model, world, corpus.paths, ids, vocab, d);
  // Decoding never emits <UNK>, so instructions with out-of-vocabulary words cannot come back.
  int same = 0, reproducible = 0;
  for (size_t i = 0; i < gen.size(); ++i) {
    const std::vector<int32_t>& want = corpus.encoded[i][0];  // BOS .. EOS
    if (std::count(want.begin(), want.end(), int32_t(R2RVocab::kUnk))) continue;
    ++reproducible;
    const bool ok = std::vector<int32_t>(want.begin() + 1, want.end() - 1) == gen[i][0].words;
    same += ok;
    if (!ok) std::printf("not reproduced:\n  want %s\n  got  %s\n", vocab.decode(want).c_str(), vocab.decode(gen[i][0].words).c_str());
  }
  EXPECT_GE(reproducible, 12);
  EXPECT_EQ(same, reproducible) << "instructions without <UNK> reproduced by argmax";
  // The validation line counts the distinct argmax instructions: those generated here.
  std::set<std::vector<int32_t>> distinct;
  for (auto& g : gen) distinct.insert(g[0].words);
  EXPECT_GE(distinct.size(), 12u);
  EXPECT_NE(r.output.find(std::to_string(distinct.size()) + " distinct instructions for " + std::to_string(gen.size()) + " paths"),
            std::string::npos) << r.output;

  // Beam search (no length normalisation) finds sequences at least as likely as argmax's. This
  // is not a theorem (the greedy prefix can be pruned), and on a random, near-uniform model it
  // fails often; it holds on trained models, which is where it is claimed. Checked on the
  // overfit model and on one trained for 30 iterations only.
  auto r30 = test::run(train_cmd(train_, dir_.file("early"), 30, "--dropout 0 --lr 3e-3"));
  ASSERT_EQ(r30.exit_code, 0) << r30.output;
  SpeakerCheckpoint early_info;
  Speaker early = load_speaker(dir_.file("early/best.safetensors"), &early_info);
  for (Speaker* m : {&model, &early}) {
    SpeakerDecodeOptions beam;
    beam.mode = SpeakerDecodeOptions::Mode::kBeam;
    beam.beam = 5;
    beam.length_penalty = 0;
    beam.max_length = 40;
    SpeakerDecodeOptions greedy;
    greedy.max_length = 40;
    auto a = generate_instructions(*m, world, corpus.paths, ids, vocab, greedy);
    auto b = generate_instructions(*m, world, corpus.paths, ids, vocab, beam);
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_FALSE(b[i].empty());
      // (the two run in batches of different shapes: float rounding differs in the 6th digit)
      EXPECT_GE(b[i][0].logprob, a[i][0].logprob - 1e-4) << "path " << i;
    }
  }
}

TEST_F(SpeakerTraining, DeterministicAndResumesToTheSameBytes) {
  NAVFORGE_NEED_SHARED();
  const std::string val = write_subset(dir_, "val4.json", 100, 4, 3);
  const std::string common = "--val " + val + " --val-every 20 --seed 5 --lr 3e-3 --dropout 0.3";  // dropout: RNG state must resume too
  auto r = test::run(train_cmd(train_, dir_.file("a"), 40, common));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(train_, dir_.file("b"), 40, common));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir_.file("a/last.safetensors")), read_file(dir_.file("b/last.safetensors")));
  EXPECT_EQ(read_file(dir_.file("a/best.safetensors")), read_file(dir_.file("b/best.safetensors")));
  // Stopped at 20 and resumed to 40: the same model, optimizer and log as the straight run.
  r = test::run(train_cmd(train_, dir_.file("c"), 20, common));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The same checkpoint as version 1 wrote it (Adam's step counts as decimal strings) resumes alike.
  {
    const ShardReader in(dir_.file("c/last.safetensors"));
    ShardWriter w;
    for (const std::string& n : in.names()) {
      const TensorView& t = in.tensor(n);
      w.add(n, t.dtype, t.shape, t.data, t.bytes);
    }
    for (auto& [k, v] : in.metadata()) w.set_metadata(k, v);
    nlohmann::json steps = nlohmann::json::parse(in.metadata("adam_steps"));
    ASSERT_FALSE(steps.empty());
    for (auto& [name, count] : steps.items()) count = std::to_string(count.get<int64_t>());
    w.set_metadata("adam_steps", steps.dump());
    w.set_metadata("schema_version", "1");
    w.write(dir_.file("v1.safetensors"));
  }
  r = test::run(train_cmd(train_, dir_.file("d"), 40, common + " --resume " + dir_.file("v1.safetensors")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir_.file("a/last.safetensors")), read_file(dir_.file("d/last.safetensors")));
  r = test::run(train_cmd(train_, dir_.file("c"), 40, common + " --resume " + dir_.file("c/last.safetensors")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir_.file("a/last.safetensors")), read_file(dir_.file("c/last.safetensors")));
  std::vector<std::string> la = read_lines(dir_.file("a/train_log.tsv")), lc = read_lines(dir_.file("c/train_log.tsv"));
  ASSERT_EQ(la.size(), lc.size());
  for (size_t i = 0; i < la.size(); ++i)  // all but the wall-clock column
    EXPECT_EQ(la[i].substr(0, la[i].rfind('\t')), lc[i].substr(0, lc[i].rfind('\t')));
}

TEST_F(SpeakerTraining, SynthesisIsTheSameWhateverTheShardsAndThreads) {
  NAVFORGE_NEED_SHARED();
  auto r = test::run(train_cmd(train_, dir_.file("m"), 30, "--dropout 0 --lr 3e-3"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string paths = write_subset(dir_, "paths.json", 200, 30, 0);
  auto synth = [&](const std::string& out, const std::string& extra) {
    return test::run(test::tool("synth-instructions") + " --speaker " + dir_.file("m/best.safetensors") +
                     " --connectivity " + test::connectivity_dir() + " --paths " + paths + " -o " + out +
                     " --batch 8 --seed 3 " + extra);
  };
  for (const std::string mode : {"--mode sample -k 2 --top-p 0.9", "--mode beam --beam 3 -k 2", "--mode argmax"}) {
    ASSERT_EQ(synth(dir_.file("one.json"), mode + " --threads 1").exit_code, 0);
    ASSERT_EQ(synth(dir_.file("two.json"), mode + " --threads 2").exit_code, 0);
    EXPECT_EQ(read_file(dir_.file("one.json")), read_file(dir_.file("two.json"))) << mode;
    std::vector<R2RPath> joined;
    for (int s = 0; s < 3; ++s) {
      auto rr = synth(dir_.file("s" + std::to_string(s) + ".json"), mode + " --shard " + std::to_string(s) + " --num-shards 3");
      ASSERT_EQ(rr.exit_code, 0) << rr.output;
      for (auto& p : read_r2r(dir_.file("s" + std::to_string(s) + ".json"))) joined.push_back(p);
    }
    write_r2r(dir_.file("joined.json"), joined);
    EXPECT_EQ(read_file(dir_.file("one.json")), read_file(dir_.file("joined.json"))) << mode;
    std::vector<R2RPath> got = read_r2r(dir_.file("one.json"));
    ASSERT_EQ(got.size(), 30u);
    const size_t k = mode == "--mode argmax" ? 1 : 2;
    for (auto& p : got) {
      EXPECT_EQ(p.instructions.size(), k);
      EXPECT_EQ(p.extra["instruction_logprobs"].size(), k);
    }
  }
}

TEST_F(SpeakerTraining, BadInputsAreNamed) {
  NAVFORGE_NEED_SHARED();
  auto r = test::run(train_cmd(train_, dir_.file("m"), 10, "--dropout 0 --lr 3e-3"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Resuming with another vocabulary.
  std::vector<std::string> words = R2RVocab::read(vocab_file()).words();
  words.pop_back();  // <BOS>
  words.push_back("zyzzyva");
  std::string text;
  for (auto& w : words) text += w + "\n";
  test::write_text(dir_.file("other_vocab.txt"), text);
  r = test::run(test::tool("train-speaker") + " --connectivity " + test::connectivity_dir() + " --train " + train_ +
                " --vocab " + dir_.file("other_vocab.txt") + " -o " + dir_.file("m") + " --iterations 20 --hidden 128 "
                "--word-embedding 64 --resume " + dir_.file("m/last.safetensors"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("another vocabulary"), std::string::npos) << r.output;
  // A model size the speaker cannot have: named, exit 1 (it was an internal error, exit 2).
  r = test::run(train_cmd(train_, dir_.file("odd"), 10, "--hidden 7"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--hidden"), std::string::npos) << r.output;
  // A store whose features the checkpoint was not trained with; and paths without features.
  FeatureStoreInfo fi;
  fi.dim = 8;
  {
    FeatureStoreWriter w(dir_.file("store"), fi);
    std::vector<float> zeros(36 * 8, 0.0f);
    const R2RPath p0 = read_r2r(train_)[0];
    w.add(p0.scan, p0.path[0], zeros.data());
    w.finish({});
  }
  const std::string synth = test::tool("synth-instructions") + " --speaker " + dir_.file("m/best.safetensors") +
                            " --connectivity " + test::connectivity_dir() + " -o " + dir_.file("out.json");
  r = test::run(synth + " --paths " + train_ + " --features " + dir_.file("store"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("has no features"), std::string::npos) << r.output;
  const std::string one = write_subset(dir_, "one.json", 0, 1, 0);
  std::vector<R2RPath> p1 = read_r2r(one);
  p1[0].path.resize(1);
  write_r2r(one, p1);
  r = test::run(synth + " --paths " + one + " --features " + dir_.file("store"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("takes features of size 128"), std::string::npos) << r.output;
  // Empty and missing files.
  test::write_text(dir_.file("empty.json"), "[]");
  r = test::run(synth + " --paths " + dir_.file("empty.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("holds no paths"), std::string::npos) << r.output;
  r = test::run(synth + " --paths " + train_ + " --vocab " + dir_.file("other_vocab.txt"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(fs::exists(dir_.file("out.json")));
  test::write_text(dir_.file("not_ckpt.safetensors"), "garbage");
  r = test::run(test::tool("synth-instructions") + " --speaker " + dir_.file("not_ckpt.safetensors") + " --connectivity " +
                test::connectivity_dir() + " --paths " + train_ + " -o " + dir_.file("out.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not_ckpt.safetensors"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace navforge
