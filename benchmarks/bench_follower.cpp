// Follower training at EnvDrop's size (batch 64, hidden 512, word embedding 256, features 2048 + 128):
// train-follower's iterations/s on R2R val_seen's instructions with random F16 features, teacher
// forcing (so every episode is its path's length), and the FLOP rate achieved beside the machine's
// GEMM rate measured in the same run.
//   bench-follower --shared ../shared [--threads 2] [--iterations 10]
// The rate is EnvDrop's whole training step: observations from the store, the model forward and
// backward, Adam.
#include <cstdio>
#include <filesystem>
#include <set>

#include "navforge/common/tool.h"
#include "navforge/follower/training.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/random.h"
#include "navforge/nn/torch_io.h"

using namespace navforge;

namespace {
// Multiply-adds x 2 x 3 (forward and backward) of one episode: an instruction of L words and T steps.
double flops(const FollowerConfig& c, double l, double t, double k) {
  const double h = c.hidden, f = c.feature_dim, e = c.word_embedding, a = c.action_embedding, hh = h / 2;
  const double encoder = l * 2 * 4 * hh * (e + hh) + h * h;
  const double step = 128 * a + h * f + 36 * f * 2 + 4 * h * (a + f + h) + h * h + 2 * l * h + 2 * h * h + h * f + k * f;
  return 3 * 2 * (encoder + t * step);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"follower training benchmark", "bench-follower"};
  std::string shared = "../shared", tmp = "/tmp/navforge-bench-follower";
  int threads = 2, iterations = 10;
  app.add_option("--shared", shared)->capture_default_str();
  app.add_option("--threads", threads)->capture_default_str();
  app.add_option("--iterations", iterations)->capture_default_str();
  app.add_option("--tmp", tmp)->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    const std::string conn = shared + "/data/matterport/connectivity", split = shared + "/data/r2r/R2R_val_seen.json";
    const std::vector<R2RPath> records = read_r2r(split);
    std::set<std::string> scans;
    for (auto& p : records) scans.insert(p.scan);
    std::filesystem::remove_all(tmp);
    {
      FeatureStoreInfo info;
      info.dim = 2048;
      info.dtype = DType::F16;
      FeatureStoreWriter w(tmp + "/store", info);
      std::vector<float> f(36 * 2048);
      Rng rng(1);
      for (auto& s : scans)
        for (auto& v : read_connectivity(connectivity_file(conn, s), s).viewpoints)
          if (v.included) {
            for (auto& x : f) x = float(rng.uniform());
            w.add(s, v.image_id, f.data());
          }
      w.finish({});
    }
    FollowerTrainOptions o;
    o.connectivity = conn;
    o.store = tmp + "/store";
    o.train_file = split;
    o.vocab_file = shared + "/data/r2r/train_vocab.txt";
    o.output_dir = tmp + "/out";
    o.feedback = "teacher";
    o.threads = threads;
    set_torch_threads(threads);
    const double gemm = measured_gemm_gflops();
    // Two runs, N and 2N iterations: their difference is N iterations without the set-up
    // (graphs, candidates, store, vocabulary).
    double took[2];
    for (int r = 0; r < 2; ++r) {
      o.iterations = o.val_every = o.log_every = iterations * (r + 1);
      std::filesystem::remove_all(o.output_dir);
      const double t0 = now_seconds();
      train_follower(o);
      took[r] = now_seconds() - t0;
    }
    const double seconds = took[1] - took[0];
    // The mean episode of R2R val_seen: its words and its path length (teacher forcing).
    double words = 0, steps = 0, n = 0;
    const R2RVocab vocab = R2RVocab::read(o.vocab_file);
    for (auto& p : records)
      for (auto& s : p.instructions) {
        const auto ids = vocab.encode(s, 80);
        words += double(std::count_if(ids.begin(), ids.end(), [](int32_t id) { return id != R2RVocab::kPad; }));
        steps += double(p.path.size());
        ++n;
      }
    FollowerConfig c;
    c.feature_dim = 2048 + 128;
    const double per_iteration = o.batch * flops(c, words / n, steps / n, 6);
    std::printf("bench-follower: batch %d, hidden %d, F %d: %.3f iterations/s (%.1f s for %d), "
                "~%.1f GFLOP/s = %.2f of GEMM (%.0f GFLOP/s)\n",
                o.batch, c.hidden, c.feature_dim, iterations / seconds, seconds, iterations,
                per_iteration * iterations / seconds / 1e9, per_iteration * iterations / seconds / 1e9 / gemm, gemm);
    std::filesystem::remove_all(tmp);
  });
}
