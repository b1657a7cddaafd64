#pragma once
// Dropout as torch::nn::Dropout computes it (in training, each element zeroed with probability p
// and the rest scaled by 1 / (1 - p); the identity in evaluation), with the mask drawn by
// torch::rand from the same generator. Why not libtorch's own: on the CPU without MKL (Debian's
// build) its Bernoulli draw runs one element at a time, 43 ns an element here against torch::rand's
// 3.8 ns, which made dropout a fifth to a half of train-follower's time. Same distribution, other
// draws: a model's bytes change when it moves to this module, so each one moves with its curves
// re-measured (the follower has; the speaker and pretrain still use torch::nn::Dropout).
#include <torch/torch.h>

namespace navforge {

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training);

class DropoutImpl : public torch::nn::Cloneable<DropoutImpl> {
 public:
  explicit DropoutImpl(double p = 0.5) : p(p) {}
  void reset() override {}
  torch::Tensor forward(const torch::Tensor& x) { return fast_dropout(x, p, is_training()); }
  double p;
};
TORCH_MODULE(Dropout);

}  // namespace navforge
