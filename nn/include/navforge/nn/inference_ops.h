#pragma once
// Inference-time forms of three ops that torch runs slowly on the CPU at decoding's shapes, where
// a step's products take about 1.5 ms and these took another 0.7 ms (docs/speaker.md, "Decoding").
// The same values to float rounding; no autograd (eval mode only).
#include <torch/torch.h>

namespace navforge {

// tanh(x) as 2 sigmoid(2x) - 1 (absolute error under 2e-7): torch's tanh (SLEEF's 1-ulp kernel)
// costs 3.4 ns an element here, sigmoid 0.9.
torch::Tensor tanh_by_sigmoid(const torch::Tensor& x);

// Attention over a few states per row: scores [N, T] = keys [N, T, H] · q [N, H], and the
// weighted sum [N, H] = Σ_t w [N, T] · values [N, T, H]. torch's bmm sends each of these batched
// matrix-vector products to BLAS one row at a time (0.24 ms for 64 rows of 7 states of 512); on a
// contiguous CPU float tensor these are plain loops. Elsewhere, bmm.
torch::Tensor batched_dot(const torch::Tensor& keys, const torch::Tensor& q);
torch::Tensor batched_weighted_sum(const torch::Tensor& w, const torch::Tensor& values);

}  // namespace navforge
