#pragma once
// torchvision's ResNets (ResNet-18/34/50/101/152, and the ResNeXt/wide variants of the same
// code) in libtorch, for inference: the weights are a safetensors file of torchvision's state
// dict (its parameter names: conv1.weight, bn1.running_mean, layer1.0.conv1.weight, ...,
// fc.weight), which scripts/resnet_to_safetensors.py writes from torchvision or any checkpoint.
// The architecture is read from the names and shapes (bottleneck blocks when layerN.0.conv3
// exists, blocks per stage, groups from conv2's shape); each batch norm is folded into the
// convolution before it, as inference allows. On the CPU the activations and weights are kept
// channels-last (NHWC), the layout oneDNN's convolutions run natively (ResNet-152: 1.2-1.3x
// NCHW's views/s, docs/featurize.md); the features differ from NCHW's in the last bits only. On a
// GPU the layout stays NCHW. Private to featurize (backbone.cpp).
#include <string>

#include <torch/torch.h>

namespace navforge {

class TorchResNet {
 public:
  // InputError naming the file and tensor when a parameter is missing or of the wrong shape.
  // dtype: the convolutions' type (float32, or bfloat16 for --precision bf16); the batch norms
  // are folded in double first, and the pooling and fc run in float32 either way.
  TorchResNet(const std::string& safetensors_path, torch::Device device, torch::ScalarType dtype = torch::kFloat32);
  // x: [n, 3, h, w] float32 (torchvision's preprocessing), on any device. Returns the pooled
  // trunk [n, C] and, when logits is set, fc's output [n, classes] (undefined otherwise), float32.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x, bool logits) const;
  torch::Device device() const { return device_; }
  int64_t feature_dim() const { return feature_dim_; }
  int64_t classes() const { return fc_w_.defined() ? fc_w_.size(0) : 0; }
  std::string describe() const;  // "resnet-50 (bottleneck 3,4,6,3; groups 1)", for messages
  // The activations' and weights' layout on a device: channels-last on the CPU, NCHW elsewhere.
  static torch::MemoryFormat layout_on(torch::Device device) {
    return device.is_cpu() ? torch::MemoryFormat::ChannelsLast : torch::MemoryFormat::Contiguous;
  }

  struct Conv {  // a convolution with its batch norm folded in
    torch::Tensor w, b;
    int64_t stride = 1, padding = 0, groups = 1;
  };
  struct Block {
    Conv c1, c2, c3, down;  // c3 only in bottleneck blocks, down only where the shape changes
  };

 private:
  torch::Device device_;
  torch::ScalarType dtype_;
  Conv stem_;
  std::vector<Block> blocks_;
  bool bottleneck_ = false;
  std::vector<int> stage_blocks_;
  int64_t feature_dim_ = 0;
  torch::Tensor fc_w_, fc_b_;
};

}  // namespace navforge
