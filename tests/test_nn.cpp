// nn/'s inference-time ops against torch's own ops computed in double.
#include <gtest/gtest.h>

#include "navforge/nn/inference_ops.h"

using namespace navforge;

TEST(InferenceOps, EqualTorchsOpsToFloatRounding) {
  torch::manual_seed(11);
  auto x = torch::randn({64, 515}) * 4;  // tails of both signs, saturated ends
  EXPECT_LT((tanh_by_sigmoid(x).to(torch::kDouble) - torch::tanh(x.to(torch::kDouble))).abs().max().item<double>(), 2e-7);
  for (int64_t h : {1, 7, 8, 13, 512}) {  // lengths below, at and past the loops' 8-wide blocks
    auto keys = torch::randn({5, 9, h}), q = torch::randn({5, h}), w = torch::softmax(torch::randn({5, 9}), -1);
    auto want_scores = torch::bmm(keys.to(torch::kDouble), q.to(torch::kDouble).unsqueeze(2)).squeeze(2);
    auto want_sum = torch::bmm(w.to(torch::kDouble).unsqueeze(1), keys.to(torch::kDouble)).squeeze(1);
    const double tol = 1e-5 * std::sqrt(double(h));
    EXPECT_LT((batched_dot(keys, q).to(torch::kDouble) - want_scores).abs().max().item<double>(), tol) << "H = " << h;
    EXPECT_LT((batched_weighted_sum(w, keys).to(torch::kDouble) - want_sum).abs().max().item<double>(), tol) << "H = " << h;
    // Not contiguous: the bmm path, the same values.
    auto kt = keys.transpose(0, 1).contiguous().transpose(0, 1);
    EXPECT_LT((batched_dot(kt, q).to(torch::kDouble) - want_scores).abs().max().item<double>(), tol) << "H = " << h;
  }
}
