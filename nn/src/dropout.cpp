#include "navforge/nn/dropout.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/MT19937RNGEngine.h>

namespace navforge {

namespace {
// The default CPU generator's mt19937 outputs, in the order its operator() hands them out, made in
// blocks (ATen/core/MT19937RNGEngine.h's twist and tempering, its counters moved as operator()
// moves them). It holds the generator's lock and puts the state back when it goes, so the
// generator ends where the same number of torch draws would have left it.
class TorchDraws {
 public:
  TorchDraws()
      : generator_(at::check_generator<at::CPUGeneratorImpl>(at::detail::getDefaultCPUGenerator())),
        lock_(generator_->mutex_), mt_(generator_->engine().data()) {}
  ~TorchDraws() {
    at::mt19937 engine;
    engine.set_data(mt_);
    generator_->set_engine(engine);
  }
  void draw(uint32_t* out, int64_t n) {
    while (n > 0) {
      // operator() hands out state_[next_] while --left_ stays above 0, and twists the state
      // (then left_ = N, next_ = 0) when it reaches 0: left_ - 1 outputs are ready.
      if (mt_.left_ == 1) {
        twist();
        mt_.left_ = kN + 1;
        mt_.next_ = 0;
      }
      const int m = int(std::min<int64_t>(n, mt_.left_ - 1));
      const uint32_t* state = mt_.state_.data() + mt_.next_;
      for (int k = 0; k < m; ++k) out[k] = temper(state[k]);
      mt_.left_ -= m;
      mt_.next_ += uint32_t(m);
      n -= m;
      out += m;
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

  at::CPUGeneratorImpl* generator_;
  std::lock_guard<std::mutex> lock_;
  at::mt19937_data_pod mt_;
};

// The kept value as torch computes it on a float mask: mul_(1 / (1 - p)) multiplies by that
// double cast to float; div_(1 - p) divides 1 by (1 - p) cast to float.
float kept_scale(DropoutMask rule, double p) { return rule == DropoutMask::kRand ? float(1.0 / (1.0 - p)) : 1.0f / float(1 - p); }

// How a torch mask turns the draws into keep decisions.
//   kRand: `rand_like(x).ge_(p)`. ATen's CPU uniform kernel gives a float element one 32-bit
//     output (uniform_real_distribution<float>: the low 24 bits times 2^-24), compared as a float.
//   kBernoulli: `empty_like(x).bernoulli_(1 - p)`, as torch::nn::Dropout draws on the CPU without
//     MKL. The scalar Bernoulli kernel draws a double for each element: random64(), two 32-bit
//     outputs, the first the high word; the low 53 bits times 2^-53; kept where it is below 1 - p.
// out[i] = in[i] * (keep ? scale : 0) for i < n, or the mask itself where in is null. The draws
// are made a block at a time so that the arithmetic over a block vectorizes.
void keep_or_drop(TorchDraws& draws, DropoutMask rule, double p, const float* in, float* out, int64_t n, float scale) {
  constexpr int kBlock = 512;
  uint32_t block[2 * kBlock];
  const float threshold = float(p);
  const double keep_below = 1 - p;
  for (int64_t first = 0; first < n; first += kBlock) {
    const int m = int(std::min<int64_t>(kBlock, n - first));
    float* o = out + first;
    const float* x = in ? in + first : nullptr;
    auto put = [&](int k, bool kept) { o[k] = x ? x[k] * (kept ? scale : 0.0f) : (kept ? scale : 0.0f); };
    if (rule == DropoutMask::kRand) {
      draws.draw(block, m);
      for (int k = 0; k < m; ++k) put(k, float(block[k] & 0xFFFFFFu) * (1.0f / 16777216.0f) >= threshold);
    } else {
      draws.draw(block, 2 * m);
      for (int k = 0; k < m; ++k) {
        const uint64_t bits = (uint64_t(block[2 * k]) << 32 | block[2 * k + 1]) & ((uint64_t(1) << 53) - 1);
        put(k, double(bits) * (1.0 / 9007199254740992.0) < keep_below);
      }
    }
  }
}

bool is_cpu_float(const torch::Tensor& x) { return x.device().is_cpu() && x.scalar_type() == torch::kFloat; }

// The torch way, for other devices and types.
torch::Tensor torch_mask(const torch::Tensor& x, DropoutMask rule, double p) {
  if (rule == DropoutMask::kRand) return torch::rand_like(x).ge_(p).mul_(1.0 / (1.0 - p));
  return torch::empty_like(x, torch::MemoryFormat::Contiguous).bernoulli_(1 - p).div_(1 - p);
}

torch::Tensor dropout_by(DropoutMask rule, const torch::Tensor& x, double p, bool training) {
  if (!training || p == 0) return x;
  if (p >= 1) return x * 0;
  const float scale = kept_scale(rule, p);
  // The mask: its layout is torch's (rand_like's empty_like keeps a dense x's strides; Dropout's
  // mask is contiguous), and the draws fill its memory in order, as torch's serial kernels do.
  const torch::Tensor keep = [&] {
    torch::NoGradGuard no_grad;  // a constant of the graph
    if (!is_cpu_float(x)) return torch_mask(x, rule, p);
    torch::Tensor k = rule == DropoutMask::kRand ? torch::empty_like(x) : torch::empty_like(x, torch::MemoryFormat::Contiguous);
    TorchDraws draws;
    keep_or_drop(draws, rule, p, nullptr, k.data_ptr<float>(), k.numel(), scale);
    return k;
  }();
  return x * keep;
}
}  // namespace

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training) {
  return dropout_by(DropoutMask::kRand, x, p, training);
}

torch::Tensor torch_dropout(const torch::Tensor& x, double p, bool training) {
  return dropout_by(DropoutMask::kBernoulli, x, p, training);
}

torch::Tensor fast_dropout_columns(const torch::Tensor& x, int64_t columns, double p, bool training, DropoutMask mask) {
  const int64_t width = x.size(-1);
  if (columns < 0 || columns > width) throw std::invalid_argument("fast_dropout_columns: columns outside the last dimension");
  if (!training || p == 0 || columns == 0) return x;
  const bool constant = !(x.requires_grad() && torch::GradMode::is_enabled());
  if (!constant || !is_cpu_float(x) || !x.is_contiguous() || p >= 1) {
    auto parts = x.split_with_sizes({columns, width - columns}, -1);
    return torch::cat({dropout_by(mask, parts[0], p, training), parts[1]}, -1);
  }
  // A constant input (features, not activations) on the CPU: one pass, and no mask kept for a
  // backward pass. The draws go row by row over the dropped columns, the order both masks fill
  // their slice in (rand_like's keeps the slice's strides and fills them in memory order; the
  // Bernoulli mask is a contiguous copy of the slice's shape).
  const float scale = kept_scale(mask, p);
  torch::Tensor out = torch::empty_like(x);
  const float* in = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  TorchDraws draws;
  for (int64_t row = 0, rows = x.numel() / width; row < rows; ++row, in += width, o += width) {
    keep_or_drop(draws, mask, p, in, o, columns, scale);
    std::memcpy(o + columns, in + columns, size_t(width - columns) * sizeof(float));
  }
  return out;
}

}  // namespace navforge
