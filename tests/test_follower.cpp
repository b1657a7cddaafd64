// The follower: trained on a few R2R train instructions (orientation features only) it learns to
// follow them (SR above a random walk's on the same episodes), training is deterministic for a
// seed and a resumed run gives the straight run's bytes; run-follower's submission is what
// eval-nav scores; bad inputs are named. EnvDrop's A2C: its rewards and returns by hand, its
// training deterministic and resumable. PREVALENT's two language inputs: the follower's BERT
// tokens give, through the pre-trained encoder, exactly the word features `encode` wrote; the
// fine-tuned follower starts from the checkpoint's encoder; both train and decode.
#include <algorithm>
#include <filesystem>

#include "navforge/follower/training.h"
#include "navforge/nn/dropout.h"
#include "navforge/formats/shard.h"
#include "navforge/pretrain/training.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/r2r.h"
#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

class FollowerTraining : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::shared_dir().empty()) return;
    std::vector<R2RPath> all = read_r2r(test::r2r_file("train"));
    all.resize(24);
    train_ = dir_.file("train24.json");
    write_r2r(train_, all);
  }
  std::string train_cmd(const std::string& out, int iterations, const std::string& extra = "") const {
    return test::tool("train-follower") + " --connectivity " + test::connectivity_dir() + " --train " + train_ +
           " --vocab " + test::shared_dir() + "/data/r2r/train_vocab.txt -o " + out + " --iterations " +
           std::to_string(iterations) + " --batch 16 --hidden 64 --word-embedding 32 --threads 1 --log-every 1000 " + extra;
  }
  test::TempDir dir_;
  std::string train_;
};

TEST_F(FollowerTraining, LearnsBeyondARandomWalkDeterministicallyAndResumes) {
  NAVFORGE_NEED_SHARED();
  const std::string a = dir_.file("a"), b = dir_.file("b"), c = dir_.file("c");
  auto r = test::run(train_cmd(a, 60, "--dropout 0 --lr 3e-3 --feedback teacher --val " + train_ + " --val-every 30"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(b, 60, "--dropout 0 --lr 3e-3 --feedback teacher --val " + train_ + " --val-every 30"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(a + "/last.safetensors"), read_file(b + "/last.safetensors")) << "same seed, other bytes";
  r = test::run(train_cmd(c, 30, "--dropout 0 --lr 3e-3 --feedback teacher --val " + train_ + " --val-every 30"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(c, 60, "--dropout 0 --lr 3e-3 --feedback teacher --val " + train_ + " --val-every 30 --resume " +
                                     c + "/last.safetensors"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(a + "/last.safetensors"), read_file(c + "/last.safetensors")) << "the resumed run differs";

  // Greedy decoding of the (memorised) training instructions beats a random walk on them.
  const std::string sub = dir_.file("sub.json"), rnd = dir_.file("random.json");
  r = test::run(test::tool("run-follower") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                " --follower " + a + "/last.safetensors --threads 1 -o " + sub);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double sr = std::stod(r.output.substr(r.output.find("SR ") + 3));
  r = test::run(test::tool("run-follower") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                " --policy random --seed 2 --threads 1 -o " + rnd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double random_sr = std::stod(r.output.substr(r.output.find("SR ") + 3));
  std::printf("follower SR %.3f, random walk SR %.3f on the 72 training instructions\n", sr, random_sr);
  EXPECT_GT(sr, 2 * random_sr + 0.1);
  // eval-nav reads the submission and agrees.
  r = test::run(test::tool("eval-nav") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                " --trajectories " + sub + " -o " + dir_.file("m.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto m = nlohmann::json::parse(read_file(dir_.file("m.json")));
  EXPECT_NEAR(m["total"]["SR"].get<double>(), sr, 1e-4);
  EXPECT_EQ(m["total"]["episodes"].get<int>(), 72);
}

TEST_F(FollowerTraining, BadInputsAreNamed) {
  NAVFORGE_NEED_SHARED();
  auto r = test::run(train_cmd(dir_.file("x"), 5, "--feedback sometimes"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--feedback"), std::string::npos) << r.output;
  r = test::run(train_cmd(dir_.file("y"), 5, "--hidden 7"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  r = test::run(test::tool("run-follower") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                " --follower " + train_ + " -o " + dir_.file("never.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("train24.json"), std::string::npos) << r.output;  // not a checkpoint at all: named
  EXPECT_FALSE(fs::exists(dir_.file("never.json")));
  r = test::run(train_cmd(dir_.file("z"), 5, "--aug-mixing alternate"));  // nothing to alternate with
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--aug"), std::string::npos) << r.output;
  r = test::run(train_cmd(dir_.file("z"), 5, "--aug " + train_ + " --aug-mixing first --aug-iterations 5"));  // no human left
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--aug-iterations"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_.file("z")));
}

// --aug-mixing: pool is the one seeded order over human + aug episodes that training always drew;
// alternate gives human batches at even iterations and aug batches at odd ones, each pool visited
// once per its own epoch.
TEST(FollowerBatches, PoolIsOneOrderAlternateTakesTurns) {
  const size_t human = 40, aug = 100;
  const int64_t batch = 8;
  FollowerBatches pool(human, aug, batch, 3, "pool");
  EpochBatches one(human + aug, batch, 3, EpochBatches::Short::kWrap);
  for (int64_t it = 0; it < 40; ++it) EXPECT_EQ(pool.batch(it), one.batch(it)) << it;
  FollowerBatches alt(human, aug, batch, 3, "alternate");
  std::vector<int> seen_human(human, 0), seen_aug(aug, 0);
  for (int64_t it = 0; it < 2 * int64_t(aug / batch); ++it) {  // 12 aug batches, 12 human ones (1.2 human epochs)
    const std::vector<size_t> b = alt.batch(it);
    ASSERT_EQ(b.size(), size_t(batch));
    for (size_t i : b) {
      if (it % 2 == 0) {
        ASSERT_LT(i, human) << it;
        if (it / 2 < int64_t(human / batch)) ++seen_human[i];  // the first human epoch
      } else {
        ASSERT_GE(i, human) << it;
        ++seen_aug[i - human];
      }
    }
  }
  EXPECT_EQ(std::count(seen_human.begin(), seen_human.end(), 1), int64_t(human));
  EXPECT_EQ(std::count(seen_aug.begin(), seen_aug.end(), 1), int64_t(12 * batch));  // 96 of 100: no wrap yet
  EXPECT_EQ(alt.batch(5), FollowerBatches(human, aug, batch, 3, "alternate").batch(5));  // resumable: a function of it
  // first: 7 aug batches (the aug pool's own order, as alternate's odd batches), then human ones
  // from the human pool's first batch on.
  FollowerBatches first(human, aug, batch, 3, "first", 7);
  for (int64_t it = 0; it < 7; ++it) EXPECT_EQ(first.batch(it), alt.batch(2 * it + 1)) << it;
  for (int64_t it = 7; it < 20; ++it) EXPECT_EQ(first.batch(it), alt.batch(2 * (it - 7))) << it;
}

// The follower's dropout (nn/dropout.h) is torch::nn::Dropout's distribution: in training about p
// of the elements are zero and the rest x / (1 - p), so the mean is kept; the gradient is the
// mask itself; evaluation is the identity; and the same seed gives the same mask.
TEST(FollowerDropout, IsTorchsDropoutDistribution) {
  const double p = 0.3;
  torch::manual_seed(5);
  const torch::Tensor x = torch::full({400, 500}, 2.0, torch::requires_grad());
  Dropout drop(p);
  const torch::Tensor y = drop(x);
  const torch::Tensor zero = y.eq(0);
  const double zeroed = zero.to(torch::kDouble).mean().item<double>();
  EXPECT_NEAR(zeroed, p, 4 * std::sqrt(p * (1 - p) / 200000.0));  // 4 standard deviations
  EXPECT_TRUE(torch::allclose(y.masked_select(zero.logical_not()), torch::full({1}, 2.0 / (1 - p))));
  EXPECT_NEAR(y.mean().item<double>(), 2.0, 0.02);
  y.sum().backward();
  EXPECT_TRUE(torch::equal(x.grad(), y.detach() / 2.0));
  torch::manual_seed(5);
  EXPECT_TRUE(torch::equal(drop(x), y));
  drop->eval();
  EXPECT_TRUE(torch::equal(drop(x), x));
}

// The masks are torch::rand's, made without its passes (nn/dropout.cpp): checked against
// torch's own `x * rand_like(x).ge_(p).mul_(1 / (1 - p))` after the same seed, bit for bit, for
// a contiguous input, a transposed one (rand_like keeps its strides, so the draws follow memory
// order), one that needs a gradient, and the columns form against its split-and-cat (with either
// mask: torch::nn::Dropout on the slice for the Bernoulli one); and the
// generator is left where torch's path leaves it (the next draw agrees).
TEST(FollowerDropout, MasksAreTorchRandsDrawForDraw) {
  const double p = 0.3;
  const auto torchs = [&](const torch::Tensor& x) { return x * torch::rand_like(x).ge_(p).mul_(1.0 / (1.0 - p)); };
  const torch::Tensor base = torch::randn({7, 36, 53});
  const std::vector<torch::Tensor> inputs = {base, base.transpose(0, 2), base.clone().requires_grad_(true)};
  for (size_t i = 0; i < inputs.size(); ++i) {
    torch::manual_seed(11);
    const torch::Tensor want = torchs(inputs[i]);
    const torch::Tensor want_next = torch::rand({3});
    torch::manual_seed(11);
    const torch::Tensor got = fast_dropout(inputs[i], p, true);
    EXPECT_TRUE(torch::equal(got, want)) << "input " << i;
    EXPECT_TRUE(torch::equal(torch::rand({3}), want_next)) << "input " << i;
  }
  for (const torch::Tensor& x : {base, base.clone().requires_grad_(true)}) {
    torch::manual_seed(12);
    auto parts = x.split_with_sizes({45, 8}, -1);
    const torch::Tensor want = torch::cat({torchs(parts[0]), parts[1]}, -1);
    const torch::Tensor want_next = torch::rand({3});
    torch::manual_seed(12);
    const torch::Tensor got = fast_dropout_columns(x, 45, p, true);
    EXPECT_TRUE(torch::equal(got, want));
    EXPECT_TRUE(torch::equal(torch::rand({3}), want_next));
    EXPECT_EQ(got.requires_grad(), x.requires_grad());
  }
  // The Bernoulli mask's columns form (the speaker's feature dropout): torch::nn::Dropout on the
  // slice, then cat.
  for (const torch::Tensor& x : {base, base.clone().requires_grad_(true)}) {
    torch::manual_seed(13);
    auto parts = x.split_with_sizes({45, 8}, -1);
    const torch::Tensor want = torch::cat({torch::nn::functional::dropout(parts[0], torch::nn::functional::DropoutFuncOptions().p(p).training(true)), parts[1]}, -1);
    const torch::Tensor want_next = torch::rand({3});
    torch::manual_seed(13);
    const torch::Tensor got = fast_dropout_columns(x, 45, p, true, DropoutMask::kBernoulli);
    EXPECT_TRUE(torch::equal(got, want));
    EXPECT_TRUE(torch::equal(torch::rand({3}), want_next));
    EXPECT_EQ(got.requires_grad(), x.requires_grad());
  }
  EXPECT_TRUE(torch::equal(fast_dropout_columns(base, 45, p, false), base));
  EXPECT_THROW(fast_dropout_columns(base, 54, p, true), std::invalid_argument);
}

// torch_dropout (the speaker's and pretrain's) is torch::nn::Dropout bit for bit: after the same
// seed, the same outputs and gradients for several p, a transposed input (Dropout's mask is
// contiguous: the draws follow logical order), and the generator's next draw.
TEST(FollowerDropout, TorchDropoutIsTorchsNnDropoutBitForBit) {
  const torch::Tensor base = torch::randn({9, 31, 17});
  for (double p : {0.1, 0.3, 0.5, 0.6}) {
    for (const torch::Tensor& input : {base, base.transpose(0, 2)}) {
      const torch::Tensor x1 = input.clone().requires_grad_(true), x2 = input.clone().requires_grad_(true);
      torch::manual_seed(21);
      const torch::Tensor want = torch::nn::functional::dropout(x1, torch::nn::functional::DropoutFuncOptions().p(p));
      const torch::Tensor want_next = torch::rand({3});
      torch::manual_seed(21);
      const torch::Tensor got = torch_dropout(x2, p, true);
      EXPECT_TRUE(torch::equal(got, want)) << "p " << p;
      EXPECT_TRUE(torch::equal(torch::rand({3}), want_next)) << "p " << p;
      (want * want).sum().backward();
      (got * got).sum().backward();
      EXPECT_TRUE(torch::equal(x1.grad(), x2.grad())) << "p " << p;
    }
  }
  EXPECT_TRUE(torch::equal(torch_dropout(base, 0.3, false), base));
}

TEST(FollowerA2c, RewardsAndReturnsAreEnvDrops) {
  EXPECT_EQ(a2c_reward(true, 5.0, 2.9), 2.0f);   // stopped within 3 m
  EXPECT_EQ(a2c_reward(true, 1.0, 3.0), -2.0f);  // 3 m is not within
  EXPECT_EQ(a2c_reward(false, 5.0, 4.0), 1.0f);
  EXPECT_EQ(a2c_reward(false, 4.0, 5.0), -1.0f);
  EXPECT_EQ(a2c_reward(false, 4.0, 4.0), 0.0f);
  // Episode 0 moves closer twice then stops at the goal (bootstrap 0); episode 1 is cut after
  // three moves (bootstrap = the critic's 0.5).
  const auto R = discounted_returns({{1, 1}, {1, -1}, {2, 1}}, {0.0f, 0.5f}, 0.9);
  ASSERT_EQ(R.size(), 3u);
  EXPECT_NEAR(R[2][0], 2.0, 1e-6);
  EXPECT_NEAR(R[1][0], 1 + 0.9 * 2, 1e-6);
  EXPECT_NEAR(R[0][0], 1 + 0.9 * (1 + 0.9 * 2), 1e-6);
  EXPECT_NEAR(R[2][1], 1 + 0.9 * 0.5, 1e-6);
  EXPECT_NEAR(R[1][1], -1 + 0.9 * (1 + 0.9 * 0.5), 1e-6);
  EXPECT_NEAR(R[0][1], 1 + 0.9 * (-1 + 0.9 * (1 + 0.9 * 0.5)), 1e-6);
}

TEST_F(FollowerTraining, A2cIsDeterministicAndResumes) {
  NAVFORGE_NEED_SHARED();
  const std::string a = dir_.file("a"), b = dir_.file("b");
  const std::string args = "--feedback sample --val-every 4 --seed 3";  // EnvDrop's sample: imitation + A2C
  auto r = test::run(train_cmd(a, 8, args));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(b, 4, args));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(b, 8, args + " --resume " + b + "/last.safetensors"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(a + "/last.safetensors"), read_file(b + "/last.safetensors")) << "the resumed A2C run differs";
  FollowerCheckpoint info;
  load_follower(a + "/last.safetensors", &info);
  EXPECT_TRUE(info.extra["a2c"].get<bool>());
  // The critic trained: its parameters moved from their initial values.
  const ShardReader ck(a + "/last.safetensors");
  EXPECT_TRUE(ck.has("adam.critic.0.weight.exp_avg")) << "the critic has no optimizer state: it got no gradient";
}

// --resume's one rule (common/resume_option.h): the checkpoint decides the model, so a model option
// given with a different value is an error naming both values (it was silently ignored); the run's
// folder stands for its last.safetensors, and a folder without one is named.
TEST_F(FollowerTraining, ResumeTakesTheRunsFolderAndRefusesAnotherModel) {
  NAVFORGE_NEED_SHARED();
  const std::string a = dir_.file("a"), b = dir_.file("b");
  auto r = test::run(train_cmd(a, 8, "--val-every 4"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(b, 4, "--val-every 4"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string base = test::tool("train-follower") + " --connectivity " + test::connectivity_dir() + " --train " +
                           train_ + " --vocab " + test::shared_dir() + "/data/r2r/train_vocab.txt --batch 16 " +
                           "--threads 1 --log-every 1000 --val-every 4 --iterations 8 ";
  r = test::run(base + "--hidden 128 --resume " + b + "/last.safetensors -o " + b);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("hidden 64, the command line --hidden 128"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(b + "/last.safetensors"), std::string::npos) << r.output;
  r = test::run(base + "--language prevalent --resume " + b + " -o " + b);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("language embedding, the command line --language prevalent"), std::string::npos) << r.output;
  // The folder, without the model options (the checkpoint's are used): the straight run's bytes.
  r = test::run(base + "--resume " + b + " -o " + b);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(a + "/last.safetensors"), read_file(b + "/last.safetensors")) << "resumed from the folder";
  fs::create_directories(dir_.file("empty"));
  r = test::run(base + "--resume " + dir_.file("empty") + " -o " + b);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("without last.safetensors"), std::string::npos) << r.output;
}

TEST_F(FollowerTraining, PrevalentWordFeaturesAndFineTuning) {
  NAVFORGE_NEED_SHARED();
  const std::string bert = test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt";
  const WordPiece wordpiece = WordPiece::read(bert);
  // A tiny PREVALENT checkpoint (random weights: the test is about plumbing, not pre-training).
  PrevalentConfig pc = PrevalentConfig::tiny();
  pc.vocab = int(wordpiece.size());
  pc.visual_dim = 128;
  torch::manual_seed(5);
  Prevalent encoder(pc);
  const std::string ckpt = dir_.file("prevalent.safetensors"), words = dir_.file("words.safetensors");
  PrevalentCheckpoint pinfo;
  pinfo.config = pc;
  save_prevalent(ckpt, encoder, pinfo);
  auto r = test::run(test::tool("encode") + " --checkpoint " + ckpt + " --instructions " + train_ + " --bert-vocab " + bert +
                     " --f32 --threads 1 -o " + words);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // The follower's BERT tokens through the checkpoint's encoder are the features encode wrote.
  const WordFeatures features(words);
  std::vector<FollowerEpisode> eps = load_episodes(train_, wordpiece);
  attach_word_features(eps, 0, features);
  ASSERT_EQ(features.rows(), 72);
  encoder->eval();
  double worst = 0;
  for (size_t i = 0; i < eps.size(); i += 7) {
    ASSERT_EQ(int64_t(eps[i].words.size()), features.num_tokens(eps[i].feature_row)) << eps[i].instr_id;
    torch::NoGradGuard ng;
    const auto ids = torch::tensor(eps[i].words).unsqueeze(0);
    const auto mine = encoder->language_features(ids, torch::ones_like(ids))[0];
    std::vector<float> theirs(size_t(features.num_tokens(eps[i].feature_row) * features.dim()));
    features.copy_row(eps[i].feature_row, theirs.data());
    const auto t = torch::from_blob(theirs.data(), mine.sizes(), torch::kFloat);
    worst = std::max(worst, (mine - t).abs().max().item<double>());
  }
  EXPECT_LT(worst, 1e-5);

  // Feature-based: trains, decodes with the split's features; without them, or with another
  // split's, a named error.
  const std::string fdir = dir_.file("features"), sub = dir_.file("sub.json");
  r = test::run(train_cmd(fdir, 6, "--language features --train-features " + words + " --val-every 6"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string run = test::tool("run-follower") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                          " --follower " + fdir + "/last.safetensors --threads 1 -o " + sub;
  r = test::run(run + " --word-features " + words);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(run);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("word features"), std::string::npos) << r.output;
  std::vector<R2RPath> other = read_r2r(test::r2r_file("train"));
  other.erase(other.begin(), other.begin() + 24);
  other.resize(24);
  const std::string other_file = dir_.file("other24.json"), other_words = dir_.file("other_words.safetensors");
  write_r2r(other_file, other);
  r = test::run(test::tool("encode") + " --checkpoint " + ckpt + " --instructions " + other_file + " --bert-vocab " + bert +
                " --threads 1 -o " + other_words);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(run + " --word-features " + other_words);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("instr_ids"), std::string::npos) << r.output;

  // Fine-tuned: the follower's encoder starts as the checkpoint's (a vanishing learning rate
  // keeps it there after one step), trains, and decodes with BERT tokens alone.
  const std::string pdir = dir_.file("prevalent");
  r = test::run(train_cmd(pdir, 1, "--language prevalent --prevalent " + ckpt + " --bert-vocab " + bert +
                                       " --lr 1e-12 --val-every 1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  FollowerCheckpoint info;
  Follower follower = load_follower(pdir + "/last.safetensors", &info);
  EXPECT_EQ(info.config.language, FollowerLanguage::kPrevalent);
  auto inside = follower->prevalent()->named_parameters();
  double moved = 0;
  for (auto& p : encoder->named_parameters()) moved = std::max(moved, (inside[p.key()] - p.value()).abs().max().item<double>());
  EXPECT_LT(moved, 1e-6) << "the follower's encoder is not the checkpoint's";
  r = test::run(test::tool("run-follower") + " --connectivity " + test::connectivity_dir() + " --split " + train_ +
                " --follower " + pdir + "/last.safetensors --threads 1 -o " + sub);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(train_cmd(dir_.file("nobert"), 1, "--language prevalent --prevalent " + ckpt));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--bert-vocab"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace navforge
