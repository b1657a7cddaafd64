#pragma once
// Dropout as torch::nn::Dropout computes it (in training, each element zeroed with probability p
// and the rest scaled by 1 / (1 - p); the identity in evaluation), with the mask drawn as
// torch::rand draws it, from the same generator. Why not libtorch's own: on the CPU without MKL (Debian's
// build) its Bernoulli draw runs one element at a time, 43 ns an element here against torch::rand's
// 3.8 ns, which made dropout a fifth to a half of train-follower's time. Same distribution, other
// draws: a model's bytes change when it moves to this module, so each one moves with its curves
// re-measured (the follower has; the speaker and pretrain still use torch::nn::Dropout).
#include <torch/torch.h>

namespace navforge {

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training);

// Dropout of the first `columns` of x's last dimension, the rest passed through: what
// `cat({fast_dropout(x[..., :columns]), x[..., columns:]}, -1)` gives, with the same draws (a
// feature vector's image part dropped, its orientation part kept). For a constant CPU input it is
// one pass over x. The draws are torch::rand's, from the default generator, made in the order its
// CPU kernel makes them, without its passes over tensors: a model trained through the torch::rand
// masks before trains to the same bytes.
torch::Tensor fast_dropout_columns(const torch::Tensor& x, int64_t columns, double p, bool training);

class DropoutImpl : public torch::nn::Cloneable<DropoutImpl> {
 public:
  explicit DropoutImpl(double p = 0.5) : p(p) {}
  void reset() override {}
  torch::Tensor forward(const torch::Tensor& x) { return fast_dropout(x, p, is_training()); }
  double p;
};
TORCH_MODULE(Dropout);

}  // namespace navforge
