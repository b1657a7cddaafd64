#pragma once
// torchvision's ResNet-18 and ResNet-34 as trainable libtorch modules, with torchvision's module
// tree, so that named_parameters() and named_buffers() are torchvision's state-dict names
// (conv1.weight, bn1.running_mean, layer1.0.conv1.weight, layer2.0.downsample.1.bias, ...) and
// the file save_resnet writes is one featurize reads as it reads torchvision's own (its
// --model, libtorch path). Initialised as torchvision initialises (Kaiming normal fan-out for
// convolutions, batch norms γ = 1, β = 0), from libtorch's generator. train-backbone trains it.
#include <map>
#include <string>

#include <torch/torch.h>

namespace navforge {

struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};  // 1×1 conv + batch norm where the shape changes
};
TORCH_MODULE(BasicBlock);

struct ResNetTrunkImpl : torch::nn::Module {
  // depth 18 or 34 (basic blocks); InputError naming --arch otherwise.
  explicit ResNetTrunkImpl(int depth);
  // x [n, 3, h, w] (torchvision's preprocessing) -> the pooled trunk [n, 512].
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
};
TORCH_MODULE(ResNetTrunk);

// The trunk's parameters and buffers under torchvision's names (float32; num_batches_tracked
// left out, as featurize never reads it), plus `extra` tensors (a classifier: "fc.weight",
// "fc.bias"), into a safetensors file, atomically.
void save_resnet(const std::string& path, ResNetTrunk& trunk, const std::vector<std::pair<std::string, torch::Tensor>>& extra,
                 const std::map<std::string, std::string>& metadata);

// The trunk's parameters and buffers from a torchvision ResNet state dict (save_resnet's file,
// or scripts/resnet_to_safetensors.py's); InputError naming the file and tensor when one is
// missing or of another shape.
void load_resnet(const std::string& path, ResNetTrunk& trunk);

}  // namespace navforge
