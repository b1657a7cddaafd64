#include "torch_resnet.h"

#include <cstring>

#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"

namespace navforge {

namespace {
// torchvision's BatchNorm2d eps.
constexpr double kBatchNormEps = 1e-5;

torch::ScalarType torch_type(DType d) {
  switch (d) {
    case DType::F32: return torch::kFloat32;
    case DType::F16: return torch::kFloat16;
    case DType::BF16: return torch::kBFloat16;
    case DType::F64: return torch::kFloat64;
    default: return torch::kUInt8;  // not a weight type: refused by the caller
  }
}

class StateDict {
 public:
  explicit StateDict(const std::string& path) : r_(path) {}
  bool has(const std::string& name) const { return r_.has(name); }
  // The parameter as float32 of the given rank; InputError naming the file and tensor otherwise.
  torch::Tensor get(const std::string& name, size_t rank) const {
    if (!r_.has(name)) throw InputError(r_.path(), name, "not in the state dict (a torchvision ResNet's parameter names are expected)");
    const TensorView& t = r_.tensor(name);
    const torch::ScalarType type = torch_type(t.dtype);
    if (type == torch::kUInt8) throw InputError(r_.path(), name, "not a floating-point tensor");
    if (t.shape.size() != rank) throw InputError(r_.path(), name, "has rank " + std::to_string(t.shape.size()) + ", expected " + std::to_string(rank));
    torch::Tensor out = torch::empty(t.shape, torch::TensorOptions().dtype(type));
    if (size_t(out.nbytes()) != t.bytes) throw InputError(r_.path(), name, "its byte size does not match its shape");
    std::memcpy(out.data_ptr(), t.data, t.bytes);  // a copy: the file's bytes need not be aligned
    return out.to(torch::kFloat32);
  }
  const std::string& path() const { return r_.path(); }

 private:
  ShardReader r_;
};

// conv (no bias in torchvision's ResNets) followed by bn, folded: w·γ/√(σ²+ε), β − μ·γ/√(σ²+ε).
TorchResNet::Conv fold(const StateDict& sd, const std::string& conv, const std::string& bn, int64_t in_channels,
                       int64_t stride, int64_t padding) {
  TorchResNet::Conv c;
  torch::Tensor w = sd.get(conv + ".weight", 4);
  const int64_t out = w.size(0);
  auto vec = [&](const std::string& name) {
    torch::Tensor v = sd.get(bn + "." + name, 1);
    if (v.size(0) != out) throw InputError(sd.path(), bn + "." + name, "has " + std::to_string(v.size(0)) + " channels, the convolution " + std::to_string(out));
    return v.to(torch::kFloat64);
  };
  const torch::Tensor scale = vec("weight") / (vec("running_var") + kBatchNormEps).sqrt();
  c.w = (w.to(torch::kFloat64) * scale.view({-1, 1, 1, 1})).to(torch::kFloat32).contiguous();
  c.b = (vec("bias") - vec("running_mean") * scale).to(torch::kFloat32);
  if (w.size(1) <= 0 || in_channels % w.size(1) != 0)
    throw InputError(sd.path(), conv + ".weight", "takes " + std::to_string(w.size(1)) + " input channels per group; the layer before gives " + std::to_string(in_channels));
  c.groups = in_channels / w.size(1);
  c.stride = stride;
  c.padding = padding;
  return c;
}

// On the CPU every convolution goes to oneDNN. torch::conv2d would send the 1x1 convolutions of
// fewer than 16 images on one thread (half a bottleneck ResNet's work at featurize's batch 6)
// to its im2col + BLAS path instead, which is slower and calls OpenBLAS, whose own threads make
// the concurrent passes of TorchNet wait on one another (ResNet-152 ran no faster on 2 passes
// than on 1).
torch::Tensor apply(const TorchResNet::Conv& c, const torch::Tensor& x) {
  if (x.device().is_cpu() && at::hasMKLDNN())
    return at::mkldnn_convolution(x, c.w, c.b, {c.padding, c.padding}, {c.stride, c.stride}, {1, 1}, c.groups);
  return torch::conv2d(x, c.w, c.b, c.stride, c.padding, 1, c.groups);
}
}  // namespace

TorchResNet::TorchResNet(const std::string& path, torch::Device device, torch::ScalarType dtype)
    : device_(device), dtype_(dtype) {
  const StateDict sd(path);
  stem_ = fold(sd, "conv1", "bn1", 3, 2, 3);
  bottleneck_ = sd.has("layer1.0.conv3.weight");
  int64_t channels = stem_.w.size(0);
  for (int stage = 1; stage <= 4; ++stage) {
    int n = 0;
    while (sd.has("layer" + std::to_string(stage) + "." + std::to_string(n) + ".conv1.weight")) ++n;
    if (n == 0) throw InputError(path, "layer" + std::to_string(stage) + ".0.conv1.weight", "not in the state dict (a torchvision ResNet's parameter names are expected)");
    stage_blocks_.push_back(n);
    for (int i = 0; i < n; ++i) {
      const std::string p = "layer" + std::to_string(stage) + "." + std::to_string(i) + ".";
      const int64_t stride = (stage > 1 && i == 0) ? 2 : 1;  // torchvision: the first block of stages 2-4
      Block b;
      if (bottleneck_) {  // 1×1, 3×3 (the stride, as torchvision's v1.5), 1×1
        b.c1 = fold(sd, p + "conv1", p + "bn1", channels, 1, 0);
        b.c2 = fold(sd, p + "conv2", p + "bn2", b.c1.w.size(0), stride, 1);
        b.c3 = fold(sd, p + "conv3", p + "bn3", b.c2.w.size(0), 1, 0);
      } else {  // 3×3, 3×3
        b.c1 = fold(sd, p + "conv1", p + "bn1", channels, stride, 1);
        b.c2 = fold(sd, p + "conv2", p + "bn2", b.c1.w.size(0), 1, 1);
      }
      const int64_t out = (bottleneck_ ? b.c3 : b.c2).w.size(0);
      if (sd.has(p + "downsample.0.weight")) b.down = fold(sd, p + "downsample.0", p + "downsample.1", channels, stride, 0);
      else if (stride != 1 || out != channels)
        throw InputError(path, p + "downsample.0.weight", "missing: the block changes the shape of its input");
      channels = out;
      blocks_.push_back(std::move(b));
    }
  }
  feature_dim_ = channels;
  if (sd.has("fc.weight")) {
    fc_w_ = sd.get("fc.weight", 2);
    fc_b_ = sd.get("fc.bias", 1);
    if (fc_w_.size(1) != channels || fc_b_.size(0) != fc_w_.size(0))
      throw InputError(path, "fc.weight", "does not take the trunk's " + std::to_string(channels) + " features");
  }
  auto move = [&](Conv& c) {
    if (!c.w.defined()) return;
    c.w = c.w.to(device_, dtype_).contiguous(layout_on(device_));
    c.b = c.b.to(device_, dtype_);
  };
  move(stem_);
  for (Block& b : blocks_) {
    move(b.c1);
    move(b.c2);
    move(b.c3);
    move(b.down);
  }
  if (fc_w_.defined()) {
    fc_w_ = fc_w_.to(device_);
    fc_b_ = fc_b_.to(device_);
  }
}

std::pair<torch::Tensor, torch::Tensor> TorchResNet::forward(const torch::Tensor& input, bool logits) const {
  torch::InferenceMode inference;
  torch::Tensor x = apply(stem_, input.to(device_, dtype_).contiguous(layout_on(device_))).relu_();
  x = torch::max_pool2d(x, 3, 2, 1);
  for (const Block& b : blocks_) {
    const torch::Tensor identity = b.down.w.defined() ? apply(b.down, x) : x;
    torch::Tensor y = apply(b.c1, x).relu_();
    if (bottleneck_) y = apply(b.c3, apply(b.c2, y).relu_());
    else y = apply(b.c2, y);
    x = y.add_(identity).relu_();
  }
  torch::Tensor features = x.to(torch::kFloat32).mean({2, 3});  // the global average pool
  torch::Tensor out_logits;
  if (logits && fc_w_.defined()) out_logits = torch::linear(features, fc_w_, fc_b_);
  return {features, out_logits};
}

std::string TorchResNet::describe() const {
  std::string s = bottleneck_ ? "bottleneck " : "basic ";
  int depth = 2;  // the stem's convolution and fc
  for (size_t i = 0; i < stage_blocks_.size(); ++i) {
    if (i) s += ",";  // not `(i ? "," : "") + to_string(...)`: GCC 12 warns falsely on it (-Wstringop-overflow)
    s += std::to_string(stage_blocks_[i]);
    depth += stage_blocks_[i] * (bottleneck_ ? 3 : 2);
  }
  const int64_t groups = blocks_.empty() ? 1 : (bottleneck_ ? blocks_[0].c2 : blocks_[0].c1).groups;
  return "resnet-" + std::to_string(depth) + " (" + s + "; groups " + std::to_string(groups) + ")";
}

}  // namespace navforge
