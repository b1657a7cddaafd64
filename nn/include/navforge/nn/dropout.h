#pragma once
// Dropout as torch::nn::Dropout computes it (in training, each element zeroed with probability p
// and the rest scaled by 1 / (1 - p); the identity in evaluation), with torch's own draws from the
// default generator made without its passes over tensors (nn/src/dropout.cpp reads the generator's
// mt19937 state, makes the outputs in blocks and puts the state back). Two draw rules, one per
// torch mask, so that a model keeps the bytes it trained to:
//   fast_dropout / Dropout: `rand_like(x).ge_(p)`'s mask (the follower). torch::nn::Dropout's
//     own Bernoulli draw runs one element at a time on the CPU without MKL (Debian's build), 43 ns
//     an element here against torch::rand's 3.8 ns, so the follower moved to this mask (its curves
//     re-measured then); this code makes the same mask at about 2 ns.
//   torch_dropout / Dropout(p, DropoutMask::kBernoulli): torch::nn::Dropout's Bernoulli mask
//     itself, the same bits (the speaker and pretrain), at about 4 ns an element.
// Elsewhere than a CPU float tensor both fall back to the tensor calls of those CPU masks (on
// CUDA torch::nn::Dropout itself uses a fused kernel with other draws).
#include <torch/torch.h>

namespace navforge {

torch::Tensor fast_dropout(const torch::Tensor& x, double p, bool training);
torch::Tensor torch_dropout(const torch::Tensor& x, double p, bool training);

// Which torch mask a dropout draws (above): rand_like's (the follower) or torch::nn::Dropout's
// Bernoulli mask (the speaker, pretrain).
enum class DropoutMask { kRand, kBernoulli };

// Dropout of the first `columns` of x's last dimension, the rest passed through: what
// `cat({dropout(x[..., :columns]), x[..., columns:]}, -1)` gives with the mask's draws (a feature
// vector's image part dropped, its orientation part kept). For a constant CPU input it is one pass
// over x. The draws are the mask's torch draws, from the default generator, made in the order its
// CPU kernel makes them over the (contiguous) slice, without its passes over tensors: a model
// trained through the torch masks before trains to the same bytes.
torch::Tensor fast_dropout_columns(const torch::Tensor& x, int64_t columns, double p, bool training,
                                   DropoutMask mask = DropoutMask::kRand);

class DropoutImpl : public torch::nn::Cloneable<DropoutImpl> {
 public:
  explicit DropoutImpl(double p = 0.5, DropoutMask mask = DropoutMask::kRand) : p(p), mask(mask) {}
  void reset() override {}
  torch::Tensor forward(const torch::Tensor& x) {
    return mask == DropoutMask::kRand ? fast_dropout(x, p, is_training()) : torch_dropout(x, p, is_training());
  }
  double p;
  DropoutMask mask;
};
TORCH_MODULE(Dropout);

}  // namespace navforge
