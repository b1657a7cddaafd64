#include "navforge/nn/dropout.h"

namespace navforge {

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training) {
  if (!training || p == 0) return x;
  if (p >= 1) return x * 0;
  // The mask, in x's type and on its device: 1 / (1 - p) where a uniform draw is at least p, else 0.
  const torch::Tensor keep = [&] {
    torch::NoGradGuard no_grad;  // a constant of the graph
    return torch::rand_like(x).ge_(p).mul_(1.0 / (1.0 - p));
  }();
  return x * keep;
}

}  // namespace navforge
