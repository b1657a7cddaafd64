#include "navforge/nn/inference_ops.h"

#include <stdexcept>

namespace navforge {

torch::Tensor tanh_by_sigmoid(const torch::Tensor& x) { return torch::sigmoid(x * 2).mul_(2).sub_(1); }

namespace {
bool plain_cpu(const torch::Tensor& x) {
  return x.device().is_cpu() && x.scalar_type() == torch::kFloat && x.is_contiguous();
}

// Eight partial sums in a fixed order: the compiler vectorises them without reassociating, so
// the result does not depend on the build's instruction set width.
float dot(const float* a, const float* b, int64_t n) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) acc[k] += a[i + k] * b[i + k];
  for (; i < n; ++i) acc[i % 8] += a[i] * b[i];
  return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}
}  // namespace

torch::Tensor batched_dot(const torch::Tensor& keys, const torch::Tensor& q) {
  if (!plain_cpu(keys) || !plain_cpu(q)) return torch::bmm(keys, q.unsqueeze(2)).squeeze(2);
  const int64_t n = keys.size(0), t = keys.size(1), h = keys.size(2);
  if (q.size(0) != n || q.size(1) != h) throw std::invalid_argument("batched_dot: keys [N, T, H] and q [N, H]");
  auto out = torch::empty({n, t});
  const float *k = keys.data_ptr<float>(), *x = q.data_ptr<float>();
  float* o = out.data_ptr<float>();
  for (int64_t r = 0; r < n; ++r)
    for (int64_t s = 0; s < t; ++s) o[r * t + s] = dot(k + (r * t + s) * h, x + r * h, h);
  return out;
}

torch::Tensor batched_weighted_sum(const torch::Tensor& w, const torch::Tensor& values) {
  if (!plain_cpu(w) || !plain_cpu(values)) return torch::bmm(w.unsqueeze(1), values).squeeze(1);
  const int64_t n = values.size(0), t = values.size(1), h = values.size(2);
  if (w.size(0) != n || w.size(1) != t) throw std::invalid_argument("batched_weighted_sum: w [N, T] and values [N, T, H]");
  auto out = torch::zeros({n, h});
  const float *a = w.data_ptr<float>(), *v = values.data_ptr<float>();
  float* o = out.data_ptr<float>();
  for (int64_t r = 0; r < n; ++r)
    for (int64_t s = 0; s < t; ++s) {
      const float ws = a[r * t + s];
      const float* row = v + (r * t + s) * h;
      float* y = o + r * h;
      for (int64_t j = 0; j < h; ++j) y[j] += ws * row[j];
    }
  return out;
}

}  // namespace navforge
