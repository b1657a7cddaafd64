// The follower: trained on a few R2R train instructions (orientation features only) it learns to
// follow them (SR above a random walk's on the same episodes), training is deterministic for a
// seed and a resumed run gives the straight run's bytes; run-follower's submission is what
// eval-nav scores; bad inputs are named.
#include <filesystem>

#include "navforge/follower/training.h"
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
}

}  // namespace
}  // namespace navforge
