// Speaker synthesis at paper size: hidden 512, word embedding 256, features 2048 + 128, the R2R
// vocabulary, R2R-length paths (R2R val_seen's 340, repeated up to --paths). Prints
// instructions/s for argmax, 6 sampled draws a path and beam 5 at each --batch (paths per forward pass: the default 64 and
// a large one), the FLOP rate achieved beside the machine's GEMM rate measured in the same run,
// the bound the decoder's per-step products, [batch x 512] x [512 x 2048] and smaller, set, and
// the rate the whole model's products (encoder and decoder) would allow at the GEMM rate.
//   bench-speaker --shared ../shared [--threads 2] [--batch 64,512] [--modes argmax,sample,beam] [--paths 2048]
// The model is randomly initialised and the features are random (a store is written to a
// temporary folder): throughput does not depend on the weights, only on the lengths decoded,
// which are fixed here by capping every instruction at R2R's mean length (29 words).
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <set>

#include "navforge/common/tool.h"
#include "navforge/features/feature_store.h"
#include "navforge/formats/error.h"
#include "navforge/formats/random.h"
#include "navforge/nn/torch_io.h"
#include "navforge/speaker/training.h"

using namespace navforge;

namespace {
// Multiply-adds x 2 that synthesis performs (docs/speaker.md, "Decoding") for one path of T steps
// and one instruction of L words decoded `rows` times (beam width, or 1): the encoder without the
// first bi-LSTM's visual products (computed once per (viewpoint, view): visual_flops), the keys and
// values the decoder's attention reads, and the decoder's steps as step() regroups them.
double flops(const SpeakerConfig& c, double t, double l, double rows) {
  const double h = c.hidden, f = c.feature_dim, d = c.store_dim, v = c.vocab, hh = h / 2;
  const double enc = t * (2 * 4 * hh * (f - d + hh) + h * f + 2 * 36 * f + (f + h) * h + 2 * 4 * hh * (h + hh)) + 2 * t * h * h;
  const double dec_word = 4 * h * h + 2 * t * h + h * h + h * v;
  return 2 * (enc + rows * l * dec_word);
}
double visual_flops(const SpeakerConfig& c) { return 2.0 * 4 * c.hidden * c.store_dim; }  // one (viewpoint, view)
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"speaker synthesis benchmark", "bench-speaker"};
  std::string shared = "../shared", tmp = "/tmp/navforge-bench-speaker";
  int threads = 2, limit = 2048, words = 29;
  std::vector<int> batches{64, 512};
  std::vector<std::string> modes{"argmax", "sample", "beam"};
  app.add_option("--shared", shared)->capture_default_str();
  app.add_option("--threads", threads)->capture_default_str();
  app.add_option("--batch", batches, "paths per forward pass (one run per value)")->delimiter(',')->capture_default_str();
  app.add_option("--modes", modes, "decoding modes to time (argmax, sample: 6 draws a path, beam: width 5)")
      ->delimiter(',')->check(CLI::IsMember({"argmax", "sample", "beam"}))->capture_default_str();
  app.add_option("--paths", limit, "paths (R2R val_seen's, repeated to N)")->capture_default_str();
  app.add_option("--words", words, "words per instruction (R2R's mean is 29)")->capture_default_str();
  app.add_option("--tmp", tmp)->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    set_torch_threads(threads);
    const std::string conn = shared + "/data/matterport/connectivity";
    std::vector<R2RPath> records = read_r2r(shared + "/data/r2r/R2R_val_seen.json");
    if (limit < 1) throw InputError("", "--paths", "must be positive");
    // A store of random F16 features for the viewpoints these paths visit.
    std::filesystem::remove_all(tmp);
    {
      FeatureStoreInfo info;
      info.dim = 2048;
      info.dtype = DType::F16;
      FeatureStoreWriter w(tmp, info);
      std::set<std::pair<std::string, std::string>> seen;
      std::vector<float> f(36 * 2048);
      Rng rng(1);
      for (auto& p : records)
        for (auto& vp : p.path)
          if (seen.insert({p.scan, vp}).second) {
            for (auto& x : f) x = float(rng.uniform());
            w.add(p.scan, vp, f.data());
          }
      w.finish({});
    }
    SpeakerWorld world(conn, scans_of(records), tmp, AgentModel::kDiscretized);
    R2RVocab vocab = R2RVocab::read(shared + "/data/r2r/train_vocab.txt");
    SpeakerConfig cfg;
    cfg.feature_dim = world.feature_dim();
    cfg.store_dim = world.store_dim();
    cfg.vocab = int(vocab.size());
    torch::manual_seed(0);
    Speaker model(cfg);
    std::vector<SpeakerPath> paths;
    std::vector<int64_t> ids;
    double steps = 0;
    // Repeated to --paths (an R2R path id per copy): enough for several large batches per thread.
    for (size_t k = 0; int(paths.size()) < limit; ++k) {
      const R2RPath& p = records[k % records.size()];
      paths.push_back(world.prepare(p, "R2R_val_seen.json", std::to_string(p.path_id)));
      ids.push_back(p.path_id + int64_t(k / records.size()) * 100000);
      steps += double(paths.back().steps.size());
    }
    const double mean_t = steps / double(paths.size());
    std::set<std::pair<int64_t, int>> action_views;  // the (viewpoint, view) pairs of the paths' actions
    for (const SpeakerPath& p : paths)
      for (size_t t = 0; t < p.steps.size(); ++t) {
        const SpeakerWorld::ActionView a = world.action_view(p, t);
        if (a.record >= 0) action_views.insert({a.record, a.view});
      }
    const double gemm = measured_gemm_gflops();
    std::printf("speaker synthesis: %zu R2R val_seen paths (%.2f steps each, actions towards %zu (viewpoint, view) pairs), "
                "hidden %d, embedding %d, F = %d, vocab %d, %d words per instruction, %d threads\n",
                paths.size(), mean_t, action_views.size(), cfg.hidden, cfg.word_embedding, cfg.feature_dim, cfg.vocab, words, threads);
    std::printf("  GEMM (1024^2 float32, torch): %.1f GFLOP/s\n", gemm);
    // The decoder's three products per word at a batch's shape (step(): the recurrence, the output
    // layer's half that reads the state, the vocabulary), one after another as a step runs them
    // (their 7 MB of weights do not stay in cache), with one BLAS thread (as each synthesis worker
    // runs): the bound they put on argmax, the encoder and every other op not counted.
    auto decoder_bound = [&](int64_t rows, double* gflops) {
      torch::NoGradGuard no_grad;
      const int64_t h = cfg.hidden, v = cfg.vocab;
      const std::vector<std::array<int64_t, 2>> shapes{{h, 4 * h}, {h, h}, {h, v}};
      std::vector<torch::Tensor> x, w, b;
      double flop = 0;
      for (auto [k, n] : shapes) {
        x.push_back(torch::randn({rows, k}));
        w.push_back(torch::randn({n, k}));
        b.push_back(torch::randn({n}));
        flop += 2.0 * double(rows) * double(k) * double(n);
      }
      ScopedBlasThreads one(1);
      *gflops = measured_gflops([&] {
        for (size_t i = 0; i < shapes.size(); ++i) torch::linear(x[i], w[i], b[i]);
      }, flop, 10);
      const double step_seconds = flop / (*gflops * 1e9);
      return double(threads) * double(rows) / (double(words + 1) * step_seconds);  // instructions/s
    };
    for (int batch : batches) {
      double g = 0;
      const double bound = decoder_bound(batch, &g);
      std::printf("  batch %4d: the decoder's products, one step's in a row, run at %.1f GFLOP/s a thread (%.2f of the GEMM rate per "
                  "thread) -> at most %.0f argmax instructions/s on %d threads\n",
                  batch, g, g * threads / gemm, bound, threads);
    }
    // argmax; 6 sampled draws a path (examples/prevalent.mk's synthesis: the path encoded once,
    // its 6 rows decoded together); beam 5 (a batch of batch / 5 paths, 5 rows each).
    struct Run { const char* mode_name; const char* name; SpeakerDecodeOptions::Mode mode; int rows; };
    const Run runs[] = {{"argmax", "argmax", SpeakerDecodeOptions::Mode::kArgmax, 1},
                        {"sample", "sample 6", SpeakerDecodeOptions::Mode::kSample, 6},
                        {"beam", "beam 5", SpeakerDecodeOptions::Mode::kBeam, 5}};
    for (int batch : batches) for (const Run& run : runs) {
      if (std::find(modes.begin(), modes.end(), run.mode_name) == modes.end()) continue;
      SpeakerDecodeOptions d;
      d.mode = run.mode;
      d.beam = 5;
      const bool sample = run.mode == SpeakerDecodeOptions::Mode::kSample;
      d.per_path = sample ? run.rows : 1;
      d.batch = sample || run.rows == 1 ? batch : std::max(1, batch / run.rows);
      d.max_length = words;  // a random model rarely says EOS: every instruction runs to this length
      d.length_penalty = 0;
      d.threads = threads;
      generate_instructions(model, world, {paths.begin(), paths.begin() + std::min<long>(long(paths.size()), 16)}, ids, vocab, d);  // warm-up
      const double t0 = now_seconds();
      auto gen = generate_instructions(model, world, paths, ids, vocab, d);
      const double dt = now_seconds() - t0;
      double len = 0, count = 0;
      for (auto& g : gen)
        for (size_t k = 0; k < (sample ? g.size() : 1); ++k) len += double(g[k].words.size()) + 1, count += 1;
      len /= count;
      // FLOPs per instruction: a sampled path's encoder is shared by its draws.
      const double per = (sample ? flops(cfg, mean_t, len, run.rows) / run.rows : flops(cfg, mean_t, len, run.rows)) +
                         visual_flops(cfg) * double(action_views.size()) / count;
      const double rate = count / dt;
      // Those products at the GEMM rate: the rate no runtime that computes them can pass on these
      // cores.
      std::printf("  batch %4d %-8s %8.1f instructions/s  (%.1f tokens each)  %.1f GFLOP/s = %.2f of GEMM  -> 1M instructions in %.1f h;"
                  " at the GEMM rate %.0f/s\n",
                  d.batch, run.name, rate, len, rate * per / 1e9, rate * per / 1e9 / gemm, 1e6 / rate / 3600, gemm * 1e9 / per);
    }
    std::filesystem::remove_all(tmp);
  });
}
