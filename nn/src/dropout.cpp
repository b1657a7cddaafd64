#include "navforge/nn/dropout.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/MT19937RNGEngine.h>

namespace navforge {

namespace {
// torch::rand_like's draws on the CPU, without its passes over tensors. ATen's CPU uniform kernel
// fills a float tensor one element at a time in memory order, each from one 32-bit output of the
// default generator's mt19937 (uniform_real_distribution<float>: the low 24 bits times 2^-24).
// This takes that engine's state, makes the same outputs in blocks (ATen/core/MT19937RNGEngine.h's
// twist and tempering, the counters moved as its operator() moves them), turns each into the keep
// decision `rand_like(x).ge_(p)` makes (p compared as a float), and puts the state back when it
// goes: the generator ends where torch::rand_like would have left it, and the masks are the same.
class KeepDraws {
 public:
  explicit KeepDraws(double p)
      : generator_(at::check_generator<at::CPUGeneratorImpl>(at::detail::getDefaultCPUGenerator())),
        lock_(generator_->mutex_), mt_(generator_->engine().data()), threshold_(float(p)) {}
  ~KeepDraws() {
    at::mt19937 engine;
    engine.set_data(mt_);
    generator_->set_engine(engine);
  }
  // out[i] = in[i] * (keep ? scale : 0) for i < n, or the mask itself where in is null.
  void apply(const float* in, float* out, int64_t n, float scale) {
    while (n > 0) {
      // The engine's operator() hands out state_[next_] while --left_ stays above 0, and twists
      // the state (then left_ = N, next_ = 0) when it reaches 0: left_ - 1 outputs are ready.
      if (mt_.left_ == 1) {
        twist();
        mt_.left_ = kN + 1;
        mt_.next_ = 0;
      }
      const int m = int(std::min<int64_t>(n, mt_.left_ - 1));
      const uint32_t* state = mt_.state_.data() + mt_.next_;
      for (int k = 0; k < m; ++k) {
        const bool kept = keep(temper(state[k]));
        out[k] = in ? in[k] * (kept ? scale : 0.0f) : (kept ? scale : 0.0f);
      }
      mt_.left_ -= m;
      mt_.next_ += uint32_t(m);
      n -= m;
      out += m;
      if (in) in += m;
    }
  }

 private:
  static constexpr int kN = 624, kM = 397;
  static uint32_t temper(uint32_t y) {
    y ^= (y >> 11);
    y ^= (y << 7) & 0x9d2c5680u;
    y ^= (y << 15) & 0xefc60000u;
    return y ^ (y >> 18);
  }
  static uint32_t twisted(uint32_t u, uint32_t v) {
    return (((u & 0x80000000u) | (v & 0x7fffffffu)) >> 1) ^ ((v & 1u) ? 0x9908b0dfu : 0u);
  }
  void twist() {
    uint32_t* p = mt_.state_.data();
    for (int j = 0; j < kN - kM; ++j) p[j] = p[j + kM] ^ twisted(p[j], p[j + 1]);
    for (int j = kN - kM; j < kN - 1; ++j) p[j] = p[j + kM - kN] ^ twisted(p[j], p[j + 1]);
    p[kN - 1] = p[kM - 1] ^ twisted(p[kN - 1], p[0]);
  }
  bool keep(uint32_t draw) const { return float(draw & 0xFFFFFFu) * (1.0f / 16777216.0f) >= threshold_; }

  at::CPUGeneratorImpl* generator_;
  std::lock_guard<std::mutex> lock_;
  at::mt19937_data_pod mt_;
  float threshold_;
};

bool is_cpu_float(const torch::Tensor& x) { return x.device().is_cpu() && x.scalar_type() == torch::kFloat; }
}  // namespace

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training) {
  if (!training || p == 0) return x;
  if (p >= 1) return x * 0;
  const float scale = float(1.0 / (1.0 - p));  // what `mul_(1 / (1 - p))` multiplies a float tensor by
  // The mask, in x's type, layout and device: 1 / (1 - p) where a uniform draw is at least p, else
  // 0. empty_like keeps a dense x's strides as rand_like does, and the draws fill it in memory order.
  const torch::Tensor keep = [&] {
    torch::NoGradGuard no_grad;  // a constant of the graph
    if (!is_cpu_float(x)) return torch::rand_like(x).ge_(p).mul_(1.0 / (1.0 - p));
    torch::Tensor k = torch::empty_like(x);
    float* m = k.data_ptr<float>();
    KeepDraws(p).apply(nullptr, m, k.numel(), scale);
    return k;
  }();
  return x * keep;
}

torch::Tensor fast_dropout_columns(const torch::Tensor& x, int64_t columns, double p, bool training) {
  const int64_t width = x.size(-1);
  if (columns < 0 || columns > width) throw std::invalid_argument("fast_dropout_columns: columns outside the last dimension");
  if (!training || p == 0 || columns == 0) return x;
  const bool constant = !(x.requires_grad() && torch::GradMode::is_enabled());
  if (!constant || !is_cpu_float(x) || !x.is_contiguous() || p >= 1) {
    auto parts = x.split_with_sizes({columns, width - columns}, -1);
    return torch::cat({fast_dropout(parts[0], p, training), parts[1]}, -1);
  }
  // A constant input (features, not activations) on the CPU: one pass, and no mask kept for a
  // backward pass. The draws go row by row over the dropped columns, the order rand_like fills
  // their (contiguous) slice in.
  const float scale = float(1.0 / (1.0 - p));
  torch::Tensor out = torch::empty_like(x);
  const float* in = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  KeepDraws draws(p);
  for (int64_t row = 0, rows = x.numel() / width; row < rows; ++row, in += width, o += width) {
    draws.apply(in, o, columns, scale);
    std::memcpy(o + columns, in + columns, size_t(width - columns) * sizeof(float));
  }
  return out;
}

}  // namespace navforge
