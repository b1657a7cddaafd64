// Benchmark of the pre-training stage's model: forward + backward + AdamW step of the PREVALENT
// encoder on PREVALENT-shaped batches (80 tokens, 15% masked, 36 views x 2176), for the tiny and
// the base (released) configuration: samples/s and the FLOP rate beside the GEMM rate measured in
// the same run on the same device.
//
//   bench-pretrain-model [--threads N] [--device cpu|cuda] [--tiny-batch 32] [--base-batch 8]
#include <cstdio>
#include <thread>
#include <tuple>

#include "navforge/common/tool.h"
#include "navforge/nn/torch_io.h"
#include "navforge/pretrain/model.h"

using namespace navforge;

namespace {
struct Result {
  double samples_per_s, gflops;
};

Result measure(const PrevalentConfig& c, int batch, int steps, torch::Device device) {
  torch::manual_seed(0);
  Prevalent model(c);
  model->to(device);
  model->train();
  torch::optim::AdamW opt(model->parameters(), torch::optim::AdamWOptions(5e-5));
  const int L = 80, V = 36, real = 40;  // R2R instructions: ~26 words, ~35-40 WordPieces
  auto ids = torch::randint(1000, c.vocab, {batch, L}, torch::kLong);
  auto mask = torch::zeros({batch, L}, torch::kLong);
  mask.slice(1, 0, real).fill_(1);
  ids = (ids * mask).to(device);
  mask = mask.to(device);
  auto visual = torch::randn({batch, V, c.visual_dim}).to(device);
  const int masked = int(0.15 * real);
  std::vector<int64_t> pos;
  for (int b = 0; b < batch; ++b)
    for (int k = 0; k < masked; ++k) pos.push_back(int64_t(b) * L + 1 + 5 * k);
  auto positions = torch::tensor(pos).to(device);
  auto targets = torch::randint(1000, c.vocab, {int64_t(pos.size())}, torch::kLong).to(device);
  auto actions = torch::randint(0, 5, {batch}, torch::kLong).to(device);
  auto step = [&] {
    auto out = model->forward(ids, mask, visual);
    auto loss = torch::nn::functional::cross_entropy(model->mlm_logits(out.language, positions), targets) +
                torch::nn::functional::cross_entropy(model->action_logits(out.pooled), actions);
    opt.zero_grad();
    loss.backward();
    opt.step();
  };
  step();  // warm-up: allocations, lazy initialisation
  if (device.is_cuda()) torch::cuda::synchronize();
  const double t0 = now_seconds();
  for (int s = 0; s < steps; ++s) step();
  if (device.is_cuda()) torch::cuda::synchronize();
  const double dt = now_seconds() - t0;
  const double rate = double(batch) * steps / dt;
  // Backward costs about twice the forward pass.
  return {rate, rate * 3 * c.forward_flops(L, V, masked) / 1e9};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmark of PREVALENT pre-training steps (tiny and base configurations).", "bench-pretrain-model"};
  int threads = int(std::max(1u, std::thread::hardware_concurrency())), tiny_batch = 32, base_batch = 8, steps = 5;
  std::string device_name = "cpu";
  app.add_option("--threads", threads)->capture_default_str();
  app.add_option("--device", device_name)->capture_default_str();
  app.add_option("--tiny-batch", tiny_batch)->capture_default_str();
  app.add_option("--base-batch", base_batch)->capture_default_str();
  app.add_option("--steps", steps, "timed steps per configuration")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    set_torch_threads(threads);
    const torch::Device device = parse_device(device_name);
    const double gemm = measured_gemm_gflops(device);
    std::printf("PREVALENT pre-training step (forward + backward + AdamW), 80 tokens (40 real, 6 masked), 36 x 2176 "
                "visual, %s, %d threads\n", device_name.c_str(), threads);
    std::printf("  GEMM (1024^2 float32, torch): %.1f GFLOP/s\n", gemm);
    for (auto [name, c, batch] : {std::tuple{"tiny", PrevalentConfig::tiny(), tiny_batch},
                                  std::tuple{"base", PrevalentConfig::base(), base_batch}}) {
      const Result r = measure(c, batch, name == std::string("tiny") ? steps * 6 : steps, device);
      std::printf("  %-4s (%5.1fM parameters, batch %3d): %8.1f samples/s, %7.1f GFLOP/s = %.2f of GEMM", name,
                  double(c.parameters()) / 1e6, batch, r.samples_per_s, r.gflops, r.gflops / gemm);
      if (name == std::string("base"))
        std::printf("; the paper's step (8 GPUs x 96) would take %.0f s here", 768 / r.samples_per_s);
      std::printf("\n");
      // The model's own product shapes, timed alone: a model of small products cannot beat them.
      const int64_t tokens = int64_t(batch) * 80, views = int64_t(batch) * 36, h = c.hidden;
      std::printf("         its products alone (GFLOP/s, share of GEMM): ");
      for (auto [label, m, k, n] : {std::tuple{"attention", tokens, h, h}, std::tuple{"ffn in", tokens, h, int64_t(c.ffn)},
                                    std::tuple{"ffn out", tokens, int64_t(c.ffn), h},
                                    std::tuple{"visual", views, int64_t(c.visual_dim), h},
                                    std::tuple{"mlm head", int64_t(batch) * 6, h, int64_t(c.vocab)}}) {
        const double g = measured_linear_gflops(m, k, n, device);
        std::printf("%s [%lld x %lld]x[%lld x %lld] %.1f (%.2f)%s", label, (long long)m, (long long)k, (long long)k,
                    (long long)n, g, g / gemm, std::string(label) == "mlm head" ? "\n" : ", ");
      }
    }
  });
}
