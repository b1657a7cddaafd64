// The PREVALENT encoder and its training: gradients of the layers against finite differences,
// padding that does not leak, and on a small grid-world corpus: the untrained model is at
// chance, a seed gives the same checkpoint bytes, a resumed run is the straight run, hostile
// checkpoint sizes are named; `encode` writes the language stream's outputs. (That training lifts
// the accuracies is checked on the demo's runs: tests/scaleout/pretrain_demo.py.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "navforge/features/feature_store.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/pretrain/training.h"
#include "navforge/sampler/house_graph.h"

#include "test_util.h"

using namespace navforge;
namespace fs = std::filesystem;

namespace {

PrevalentConfig small_config() {
  PrevalentConfig c;
  c.vocab = 40;
  c.hidden = 8;
  c.heads = 2;
  c.ffn = 12;
  c.language_layers = 1;
  c.cross_layers = 1;
  c.max_positions = 16;
  c.visual_dim = 6;
  c.actions = 5;
  c.dropout = 0;
  return c;
}

// Central differences of f at a sample of the entries of each tensor, against autograd: the
// worst relative error (|a - n| / max(1e-3, |a| + |n|)). Double precision, eps 1e-6.
template <class F>
double worst_gradient_error(F&& f, std::vector<torch::Tensor> tensors, int samples_per_tensor) {
  torch::Tensor loss = f();
  for (auto& t : tensors)
    if (t.grad().defined()) t.mutable_grad().zero_();
  loss.backward();
  double worst = 0;
  Rng rng(7);
  torch::NoGradGuard ng;
  for (auto& t : tensors) {
    // No gradient: the tensor does not reach the loss (the last layer's vision stream), so the
    // differences must be zero too.
    const torch::Tensor g = t.grad().defined() ? t.grad().clone() : torch::zeros_like(t);
    auto flat = t.view({-1});
    for (int s = 0; s < samples_per_tensor; ++s) {
      const int64_t i = int64_t(rng.below(uint64_t(flat.numel())));
      const double x = flat[i].item<double>(), eps = 1e-6;
      flat[i] = x + eps;
      const double up = f().template item<double>();
      flat[i] = x - eps;
      const double down = f().template item<double>();
      flat[i] = x;
      const double numeric = (up - down) / (2 * eps), analytic = g.view({-1})[i].item<double>();
      worst = std::max(worst, std::abs(numeric - analytic) / std::max(1e-3, std::abs(numeric) + std::abs(analytic)));
    }
  }
  return worst;
}

}  // namespace

TEST(Prevalent, LayerGradientsMatchFiniteDifferences) {
  torch::manual_seed(3);
  const PrevalentConfig c = small_config();
  auto x = torch::randn({2, 5, c.hidden}, torch::kDouble).requires_grad_();
  auto ctx = torch::randn({2, 4, c.hidden}, torch::kDouble).requires_grad_();
  auto mask = torch::tensor({1, 1, 1, 0, 1, 1, 0, 0}, torch::kLong).view({2, 4});
  auto lmask = torch::tensor({1, 1, 1, 1, 0, 1, 1, 1, 0, 0}, torch::kLong).view({2, 5});
  auto weights = torch::randn({2, 5, c.hidden}, torch::kDouble);
  auto vweights = torch::randn({2, 4, c.hidden}, torch::kDouble);

  AttentionBlock attention(c);
  attention->to(torch::kDouble);
  auto params = attention->parameters();
  params.push_back(x);
  params.push_back(ctx);
  EXPECT_LT(worst_gradient_error([&] { return (attention(x, ctx, mask) * weights).sum(); }, params, 6), 1e-5);

  FeedForward ffn(c);
  ffn->to(torch::kDouble);
  params = ffn->parameters();
  params.push_back(x);
  EXPECT_LT(worst_gradient_error([&] { return (ffn(x) * weights).sum(); }, params, 6), 1e-5);

  CrossLayer cross(c);
  cross->to(torch::kDouble);
  params = cross->parameters();
  params.push_back(x);
  params.push_back(ctx);
  EXPECT_LT(worst_gradient_error(
                [&] {
                  auto [l, v] = cross(x, lmask, ctx, mask);
                  return (l * weights).sum() + (v * vweights).sum();
                },
                params, 4),
            1e-5);
}

TEST(Prevalent, ModelGradientsMatchFiniteDifferencesWithTiedMlmHead) {
  torch::manual_seed(4);
  const PrevalentConfig c = small_config();
  Prevalent model(c);
  model->to(torch::kDouble);
  auto ids = torch::tensor({2, 7, 9, 3, 0, 2, 11, 3, 0, 0}, torch::kLong).view({2, 5});
  auto mask = (ids != 0).to(torch::kLong);
  auto visual = torch::randn({2, 4, c.visual_dim}, torch::kDouble);
  auto positions = torch::tensor({1, 2, 6}, torch::kLong);
  auto targets = torch::tensor({5, 9, 30}, torch::kLong);
  auto actions = torch::tensor({1, 4}, torch::kLong);
  auto loss = [&] {
    auto out = model->forward(ids, mask, visual);
    return torch::nn::functional::cross_entropy(model->mlm_logits(out.language, positions), targets) +
           torch::nn::functional::cross_entropy(model->action_logits(out.pooled), actions);
  };
  EXPECT_LT(worst_gradient_error(loss, model->parameters(), 3), 1e-5);
  // The MLM decoder is the word embedding: one tensor, not two.
  int embeddings = 0;
  for (auto& p : model->named_parameters()) embeddings += p.value().size(0) == c.vocab && p.value().dim() == 2;
  EXPECT_EQ(embeddings, 1);
}

// The candidates head: gradients by finite differences through the gathered vision outputs, the
// angle embedding and the pooled query; padded candidates take no probability and their views
// and angles change nothing; STOP is logit 0 (PREVALENT's numbering).
TEST(Prevalent, CandidatesHeadGradientsAndPadding) {
  torch::manual_seed(6);
  PrevalentConfig c = small_config();
  c.action_head = "candidates";
  Prevalent model(c);
  model->to(torch::kDouble);
  EXPECT_THROW(model->action_logits(torch::zeros({1, c.hidden}, torch::kDouble)), std::logic_error);
  auto ids = torch::tensor({2, 7, 9, 3, 0, 2, 11, 3, 0, 0}, torch::kLong).view({2, 5});
  auto mask = (ids != 0).to(torch::kLong);
  auto visual = torch::randn({2, 4, c.visual_dim}, torch::kDouble);
  auto views = torch::tensor({2, 0, 3, 1, -1, -1}, torch::kLong).view({2, 3});  // 3 and 1 candidates
  auto angles = torch::randn({2, 3, 4}, torch::kDouble);
  auto actions = torch::tensor({3, 1}, torch::kLong);  // the third candidate; the only one
  auto loss = [&] {
    auto out = model->forward(ids, mask, visual);
    return torch::nn::functional::cross_entropy(model->candidate_logits(out, views, angles), actions);
  };
  EXPECT_LT(worst_gradient_error(loss, model->parameters(), 3), 1e-5);
  EXPECT_EQ(c.parameters(), [&] {
    int64_t n = 0;
    for (auto& p : model->parameters()) n += p.numel();
    return n;
  }());
  model->eval();
  torch::NoGradGuard ng;
  auto out = model->forward(ids, mask, visual);
  auto logits = model->candidate_logits(out, views, angles);
  ASSERT_EQ(logits.sizes(), (std::vector<int64_t>{2, 4}));
  auto p = torch::softmax(logits, 1);
  EXPECT_LT(p[1][2].item<double>() + p[1][3].item<double>(), 1e-12);
  auto other_angles = angles.clone();
  other_angles[1].slice(0, 1, 3).normal_();
  auto other_views = views.clone();
  other_views[1][2] = -1;
  EXPECT_TRUE(torch::allclose(logits, model->candidate_logits(out, other_views, other_angles)));
  // Candidate k's logit reads view views[k]: swapping two candidates swaps their logits.
  auto swapped_views = torch::tensor({3, 0, 2, 1, -1, -1}, torch::kLong).view({2, 3});
  auto swapped_angles = angles.clone();
  swapped_angles[0][0] = angles[0][2];
  swapped_angles[0][2] = angles[0][0];
  auto s = model->candidate_logits(out, swapped_views, swapped_angles);
  EXPECT_NEAR(s[0][1].item<double>(), logits[0][3].item<double>(), 1e-9);
  EXPECT_NEAR(s[0][3].item<double>(), logits[0][1].item<double>(), 1e-9);
  EXPECT_NEAR(s[0][0].item<double>(), logits[0][0].item<double>(), 1e-12);
}

TEST(Prevalent, PaddingDoesNotChangeRealTokens) {
  torch::manual_seed(5);
  const PrevalentConfig c = small_config();
  Prevalent model(c);
  model->eval();
  auto a = torch::tensor({2, 7, 9, 3, 0, 0}, torch::kLong).view({1, 6});
  auto b = torch::tensor({2, 7, 9, 3, 13, 21}, torch::kLong).view({1, 6});  // other ids where the mask is 0
  auto mask = torch::tensor({1, 1, 1, 1, 0, 0}, torch::kLong).view({1, 6});
  auto visual = torch::randn({1, 4, c.visual_dim});
  auto oa = model->forward(a, mask, visual), ob = model->forward(b, mask, visual);
  EXPECT_TRUE(torch::allclose(oa.language.slice(1, 0, 4), ob.language.slice(1, 0, 4), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(oa.pooled, ob.pooled, 1e-5, 1e-6));
  EXPECT_GT(c.parameters(), 0);
  int64_t counted = 0;
  for (auto& p : model->parameters()) counted += p.numel();
  EXPECT_EQ(counted, c.parameters());
}

// A safetensors file's bytes with one edit in its JSON header (which holds a checkpoint's config
// as a JSON string), the header length fixed and the format's space padding keeping tensors aligned.
std::string with_header_edit(const std::string& good, const std::string& from, const std::string& to) {
  uint64_t n;
  std::memcpy(&n, good.data(), 8);
  std::string header = good.substr(8, n);
  const size_t at = header.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) header.replace(at, from.size(), to);
  while (!header.empty() && header.back() == ' ') header.pop_back();
  header.append((8 - header.size() % 8) % 8, ' ');
  const uint64_t m = header.size();
  std::string bytes(reinterpret_cast<const char*>(&m), 8);
  bytes += header;
  bytes += good.substr(8 + n);
  return bytes;
}

// A small corpus: grid houses, template instructions, random features, train and held-out shards.
class PretrainCorpus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("navforge-pretrain-corpus-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    auto f = [](const std::string& n) { return (*dir_ / n).string(); };
    auto ok = [](const std::string& cmd) {
      auto r = test::run(cmd);
      ASSERT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
    };
    ok(test::tool("make-grid-world") + " --houses 4 --min-side 4 --max-side 6 --skyboxes 8 --seed 2 -o " + f("world"));
    {
      FeatureStoreInfo info;
      info.dim = 16;
      FeatureStoreWriter w(f("features"), info);
      std::vector<float> x(36 * 16);
      for (auto& scan : list_scans(f("world"))) {
        HouseGraph g = HouseGraph::load(f("world"), scan);
        for (int v = 0; v < g.size(); ++v) {
          if (!g.included(v)) continue;
          Rng rng(hash_string(g.id(v)));
          for (auto& e : x) e = float(rng.uniform() - 0.5);
          w.add(scan, g.id(v), x.data());
        }
      }
      w.finish({});
    }
    const std::string vocab = std::string(NAVFORGE_SOURCE_DIR) + "/examples/data/bert-base-uncased-vocab.txt";
    for (auto [name, n, seed] : {std::tuple{"train", 300, 1}, std::tuple{"val", 60, 2}}) {
      const std::string s = std::to_string(seed);
      ok(test::tool("sample-paths") + " --connectivity " + f("world") + " -n " + std::to_string(n) + " --seed " + s +
         " --path-id-base " + std::to_string(seed * 100000) + " -o " + f(std::string(name) + "_paths.json"));
      ok(test::tool("make-grid-instructions") + " --world " + f("world") + " --paths " + f(std::string(name) + "_paths.json") +
         " -k 3 --seed " + s + " -o " + f(std::string(name) + "_instr.json"));
      ok(test::tool("make-triplets") + " --instructions " + f(std::string(name) + "_instr.json") + " --connectivity " +
         f("world") + " --features " + f("features") + " -o " + f(std::string(name) + "_triplets"));
      ok(test::tool("pretrain-shards") + " --triplets " + f(std::string(name) + "_triplets") + " --bert-vocab " + vocab +
         " --seed " + s + " -o " + f(std::string(name)));
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string file(const std::string& n) { return (*dir_ / n).string(); }

  PretrainOptions options(const std::string& out, int64_t steps) const {
    PretrainOptions o;
    o.data = file("train");
    o.val_data = file("val");
    o.features = file("features");
    o.output_dir = file(out);
    o.model = PrevalentConfig::tiny();
    o.batch = 32;
    o.steps = steps;
    o.lr = 1e-3;
    o.eval_every = steps;
    o.log_every = 10;
    o.threads = 2;
    o.seed = 1;
    return o;
  }
  static fs::path* dir_;
};
fs::path* PretrainCorpus::dir_ = nullptr;

// That training lifts both accuracies far above these, and that the action loss is what teaches
// actions, is checked on the demo's own pre-training runs (tests/scaleout/pretrain_demo.py), which
// train the same tiny model with both losses and with MLM alone.
TEST_F(PretrainCorpus, TheUntrainedModelIsAtChance) {
  torch::manual_seed(1);
  PrevalentConfig cfg = PrevalentConfig::tiny();
  cfg.vocab = 30522;
  cfg.visual_dim = 16 + 128;
  Prevalent untrained(cfg);
  ReaderOptions ro;
  ro.threads = 2;
  const PretrainReader val(file("val"), file("features"), ro);
  const PretrainMetrics before = evaluate(untrained, val, 64, 0, torch::kCPU);
  std::printf("untrained MLM %.4f action %.4f\n", before.mlm_accuracy, before.action_accuracy);
  EXPECT_LT(before.mlm_accuracy, 0.01);  // chance is 1/30,522
}

TEST_F(PretrainCorpus, SameSeedSameBytesAndResumeIsTheStraightRun) {
  PretrainOptions a = options("a", 20);
  a.eval_every = 10;
  pretrain(a);
  // A second run of the same seed, stopped at step 10 of the 20-step schedule (as a killed or
  // time-limited job stops), then resumed: the straight run's bytes (so both halves are
  // deterministic and resuming loses nothing).
  PretrainOptions c = options("c", 20);
  c.eval_every = 10;
  c.stop_after = 10;
  pretrain(c);
  PrevalentCheckpoint at10;
  load_prevalent(file("c/last.safetensors"), &at10);
  EXPECT_EQ(at10.step, 10);
  c.stop_after = 0;
  c.resume = file("c/last.safetensors");
  pretrain(c);
  EXPECT_EQ(read_file(file("c/last.safetensors")), read_file(file("a/last.safetensors")));
  // The logs agree but for the seconds column.
  auto without_seconds = [](const std::string& path) {
    std::string out;
    for (const std::string& line : read_lines(path)) out += line.substr(0, line.rfind('\t')) + "\n";
    return out;
  };
  EXPECT_EQ(without_seconds(file("c/train_log.tsv")), without_seconds(file("a/train_log.tsv")));
}

// A checkpoint's configuration is read with checked integers: a width of 64.5 or 1e300 is named
// (it was narrowed to 64, or undefined behaviour), as is a fractional optimizer step count.
TEST_F(PretrainCorpus, CheckpointSizesAreCheckedNotNarrowed) {
  PretrainOptions o = options("cfg", 2);
  pretrain(o);
  const std::string good = read_file(file("cfg/last.safetensors"));
  auto edited = [&](const std::string& name, const std::string& from, const std::string& to) {
    const std::string f = file(name + ".safetensors");
    write_file_atomic(f, with_header_edit(good, from, to));
    return f;
  };
  for (const std::string& bad : {std::string("64.5"), std::string("1e300")}) {
    const std::string f = edited("hidden", "\\\"hidden\\\":64,", "\\\"hidden\\\":" + bad + ",");
    const std::string msg = test::input_error_of([&] { load_prevalent(f, nullptr); });
    EXPECT_NE(msg.find("hidden"), std::string::npos) << msg;
  }
  PretrainOptions resumed = options("cfg2", 4);
  resumed.resume = edited("steps", "\\\"action.bias\\\":2,", "\\\"action.bias\\\":2.5,");
  const std::string msg = test::input_error_of([&] { pretrain(resumed); });
  EXPECT_NE(msg.find("action.bias"), std::string::npos) << msg;
}

TEST_F(PretrainCorpus, EncodeWritesTheLanguageStream) {
  PretrainOptions o = options("enc", 5);
  pretrain(o);
  const std::string vocab = std::string(NAVFORGE_SOURCE_DIR) + "/examples/data/bert-base-uncased-vocab.txt";
  auto r = test::run(test::tool("encode") + " --checkpoint " + file("enc/last.safetensors") + " --instructions " +
                     file("val_instr.json") + " --bert-vocab " + vocab + " --f32 --max-length 40 -o " + file("enc.safetensors"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ShardReader out(file("enc.safetensors"));
  const TensorView& f = out.tensor("features");
  ASSERT_EQ(f.shape, (std::vector<int64_t>{180, 40, 64}));  // 60 paths x 3 instructions
  // The first instruction again, through the model directly.
  PrevalentCheckpoint info;
  Prevalent model = load_prevalent(file("enc/last.safetensors"), &info);
  model->eval();
  const WordPiece wp = WordPiece::read(vocab);
  const std::string text = read_r2r(file("val_instr.json"))[0].instructions[0];
  std::vector<int32_t> ids = encode_instruction(wp, text, true, 40);
  std::vector<int64_t> ids64(ids.begin(), ids.end()), mask(40);
  for (int j = 0; j < 40; ++j) mask[size_t(j)] = ids[size_t(j)] != 0;
  torch::NoGradGuard ng;
  auto want = model->language_features(torch::tensor(ids64).view({1, 40}), torch::tensor(mask).view({1, 40}));
  auto got = torch::from_blob(const_cast<uint8_t*>(f.data), {180, 40, 64}, torch::kFloat)[0];
  EXPECT_TRUE(torch::allclose(got, want[0], 1e-5, 1e-5));
  EXPECT_EQ(shard_key(out.tensor("instr_ids"), 0), std::to_string(read_r2r(file("val_instr.json"))[0].path_id) + "_0");
  // Whatever --threads, the same bytes (each batch on one worker with a single-threaded BLAS).
  for (const char* threads : {"1", "2"}) {
    auto t = test::run(test::tool("encode") + " --checkpoint " + file("enc/last.safetensors") + " --instructions " +
                       file("val_instr.json") + " --bert-vocab " + vocab + " --f32 --max-length 40 --batch 16 --threads " +
                       threads + " -o " + file(std::string("enc_") + threads + ".safetensors"));
    ASSERT_EQ(t.exit_code, 0) << t.output;
  }
  EXPECT_EQ(read_file(file("enc_1.safetensors")), read_file(file("enc_2.safetensors")));
}

// The batch's candidates are the triplet's (views, -1 padding; sin/cos of the relative angles), and
// the teacher's candidate is the teacher's view: candidate_view[teacher_action - 1] == teacher_view.
TEST_F(PretrainCorpus, BatchCandidatesAreTheTripletsAndHoldTheTeachersView) {
  ReaderOptions ro;
  ro.threads = 2;
  const PretrainReader reader(file("val"), file("features"), ro);
  const std::vector<int64_t> order = reader.epoch_order(0);
  PretrainBatch b;
  reader.batch(order, 0, 0, 64, &b);
  const int64_t K = reader.max_candidates();
  ASSERT_EQ(b.max_candidates, K);
  ASSERT_EQ(b.candidate_view.size(), size_t(b.size * K));
  int moves = 0;
  for (int64_t r = 0; r < b.size; ++r) {
    const Triplet t = reader.triplet(b.sample[size_t(r)]);
    for (int64_t k = 0; k < K; ++k) {
      const int64_t v = b.candidate_view[size_t(r * K + k)];
      const float* a = &b.candidate_angles[size_t((r * K + k) * 4)];
      if (k < t.num_candidates) {
        EXPECT_EQ(v, t.cand_view_index[k]);
        EXPECT_FLOAT_EQ(a[0], std::sin(t.cand_rel_heading[k]));
        EXPECT_FLOAT_EQ(a[1], std::cos(t.cand_rel_heading[k]));
        EXPECT_FLOAT_EQ(a[2], std::sin(t.cand_rel_elevation[k]));
        EXPECT_FLOAT_EQ(a[3], std::cos(t.cand_rel_elevation[k]));
      } else {
        EXPECT_EQ(v, -1);
        EXPECT_EQ(a[0] + a[1] + a[2] + a[3], 0.f);
      }
    }
    const int64_t action = b.teacher_action[size_t(r)];
    ASSERT_LE(action, t.num_candidates);
    if (action > 0) {
      ++moves;
      EXPECT_EQ(b.candidate_view[size_t(r * K + action - 1)], b.teacher_view[size_t(r)]);
    } else {
      EXPECT_EQ(b.teacher_view[size_t(r)], -1);
    }
  }
  EXPECT_GT(moves, 20);
}

// Row r of a batch column against the triplet's field: the value, or the K candidate slots (the
// column's padding past num_candidates). Returns the padded slots seen.
template <bool per_candidate, class T, class Field>
int expect_batch_column(const char* name, const std::vector<T>& got, size_t r, size_t K, const Field& want,
                        int num_candidates, T padding) {
  if constexpr (per_candidate) {
    for (size_t k = 0; k < K; ++k)
      EXPECT_EQ(got[r * K + k], int(k) < num_candidates ? want[k] : padding) << name << " row " << r << " slot " << k;
    return int(K) - std::min(int(K), num_candidates);
  } else {
    EXPECT_EQ(got[r], want) << name << " row " << r;
    return 0;
  }
}

// PretrainBatch::triplets holds every column of the table for the batch's records, as the
// reader's triplet() reads them, so a column added to the table reaches a model with no edit of
// the reader.
TEST_F(PretrainCorpus, BatchCarriesEveryTripletColumnAsStored) {
  const PretrainReader reader(file("val"), "", ReaderOptions{});
  const std::vector<int64_t> order = reader.epoch_order(0);
  PretrainBatch b;
  reader.batch(order, 0, 1, 48, &b);
  const size_t K = size_t(reader.max_candidates());
  ASSERT_EQ(b.triplets.rows(), b.size);
  ASSERT_EQ(size_t(b.triplets.k()), K);
  int padded = 0;
  for (size_t r = 0; r < size_t(b.size); ++r) {
    const Triplet t = reader.triplet(b.sample[r]);
#define NAVFORGE_CHECK_COLUMN(name, type, per_candidate, padding) \
  padded += expect_batch_column<per_candidate>(#name, b.triplets.name, r, K, t.name, t.num_candidates, type(padding));
    NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_CHECK_COLUMN)
#undef NAVFORGE_CHECK_COLUMN
  }
  EXPECT_GT(padded, 0);  // some steps have fewer than K candidates, so the padding is checked
}

// The candidates head's checkpoint says so (that it learns actions the release's head cannot is
// checked on the demo's pre-training, tests/scaleout/pretrain_demo.py); a version-1 checkpoint
// (before action_head) still loads, as the cls head.
TEST_F(PretrainCorpus, CheckpointsNameTheirActionHeadAndVersionOneLoads) {
  PretrainOptions cls = options("head_cls", 2), cand = options("head_cand", 2);
  cand.model.action_head = "candidates";
  pretrain(cls);
  pretrain(cand);
  PrevalentCheckpoint info;
  load_prevalent(file("head_cand/last.safetensors"), &info);
  EXPECT_EQ(info.config.action_head, "candidates");
  EXPECT_EQ(info.config.to_json()["action_head"], "candidates");
  const std::string v1 = file("v1.safetensors");
  write_file_atomic(v1, with_header_edit(with_header_edit(read_file(file("head_cls/last.safetensors")),
                                                          "\"schema_version\":\"2\"", "\"schema_version\":\"1\""),
                                         ",\\\"action_head\\\":\\\"cls\\\"", ""));
  Prevalent old = load_prevalent(v1, &info);
  EXPECT_EQ(info.config.action_head, "cls");
  EXPECT_EQ(old->action_logits(torch::zeros({1, info.config.hidden})).size(1), info.config.actions);
}

// pretrain's --resume follows the one rule (common/resume_option.h): a model option that differs
// from the checkpoint's is an error naming both values; the run's folder stands for its checkpoint.
TEST_F(PretrainCorpus, ResumeRefusesAnotherModel) {
  const std::string cmd = test::tool("pretrain") + " --data " + file("train") + " --features " + file("features") +
                          " --config tiny --batch 8 --steps 4 --eval-every 2 --log-every 2 --threads 1 ";
  auto r = test::run(cmd + "--stop-after 2 -o " + file("rr"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(cmd + "--hidden 32 --resume " + file("rr") + " -o " + file("rr"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("hidden 64, the command line --hidden 32"), std::string::npos) << r.output;
  r = test::run(cmd + "--action-head candidates --resume " + file("rr") + " -o " + file("rr"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("action_head cls, the command line --action-head candidates"), std::string::npos) << r.output;
  // --config names a preset: given with --resume, its sizes must be the checkpoint's too.
  std::string base = cmd;
  base.replace(base.find("--config tiny"), 13, "--config base");
  r = test::run(base + "--resume " + file("rr") + " -o " + file("rr"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("hidden 64, the command line --config base (hidden 768)"), std::string::npos) << r.output;
  r = test::run(cmd + "--hidden 64 --resume " + file("rr") + " -o " + file("rr"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  PrevalentCheckpoint info;
  load_prevalent(file("rr/last.safetensors"), &info);
  EXPECT_EQ(info.step, 4);
}
