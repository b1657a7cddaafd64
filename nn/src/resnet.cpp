#include "navforge/nn/resnet.h"

#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"
#include "navforge/nn/torch_io.h"

namespace navforge {

namespace {
torch::nn::Conv2d conv(int64_t in, int64_t out, int64_t k, int64_t stride, int64_t padding) {
  torch::nn::Conv2d c(torch::nn::Conv2dOptions(in, out, k).stride(stride).padding(padding).bias(false));
  torch::nn::init::kaiming_normal_(c->weight, 0, torch::kFanOut, torch::kReLU);
  return c;
}
torch::nn::BatchNorm2d bn(int64_t c) { return torch::nn::BatchNorm2d(c); }  // γ 1, β 0: libtorch's defaults
}  // namespace

BasicBlockImpl::BasicBlockImpl(int64_t in, int64_t out, int64_t stride) {
  conv1 = register_module("conv1", conv(in, out, 3, stride, 1));
  bn1 = register_module("bn1", bn(out));
  conv2 = register_module("conv2", conv(out, out, 3, 1, 1));
  bn2 = register_module("bn2", bn(out));
  if (stride != 1 || in != out) {
    downsample = torch::nn::Sequential(conv(in, out, 1, stride, 0), bn(out));
    register_module("downsample", downsample);
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1(conv1(x)));
  y = bn2(conv2(y));
  return torch::relu(y + (downsample ? downsample->forward(x) : x));
}

ResNetTrunkImpl::ResNetTrunkImpl(int depth) {
  std::array<int, 4> blocks;
  if (depth == 18) blocks = {2, 2, 2, 2};
  else if (depth == 34) blocks = {3, 4, 6, 3};
  else throw OptionError("arch", "resnet" + std::to_string(depth) + " is not resnet18 or resnet34");
  conv1 = register_module("conv1", conv(3, 64, 7, 2, 3));
  bn1 = register_module("bn1", bn(64));
  int64_t channels = 64;
  torch::nn::Sequential* layers[4] = {&layer1, &layer2, &layer3, &layer4};
  for (int s = 0; s < 4; ++s) {
    const int64_t out = 64 << s;
    torch::nn::Sequential seq;
    for (int b = 0; b < blocks[size_t(s)]; ++b) seq->push_back(BasicBlock(b == 0 ? channels : out, out, b == 0 && s > 0 ? 2 : 1));
    channels = out;
    *layers[s] = register_module("layer" + std::to_string(s + 1), seq);
  }
}

torch::Tensor ResNetTrunkImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1(conv1(x)));
  y = torch::max_pool2d(y, 3, 2, 1);
  y = layer4->forward(layer3->forward(layer2->forward(layer1->forward(y))));
  return y.mean({2, 3});
}

void save_resnet(const std::string& path, ResNetTrunk& trunk, const std::vector<std::pair<std::string, torch::Tensor>>& extra,
                 const std::map<std::string, std::string>& metadata) {
  ShardWriter w;
  for (auto& p : trunk->named_parameters()) add_tensor(w, p.key(), p.value().detach());
  for (auto& b : trunk->named_buffers())
    if (b.key().find("num_batches_tracked") == std::string::npos) add_tensor(w, b.key(), b.value().detach());
  for (auto& [name, t] : extra) add_tensor(w, name, t.detach());
  for (auto& [k, v] : metadata) w.set_metadata(k, v);
  w.write(path);
}

void load_resnet(const std::string& path, ResNetTrunk& trunk) {
  const ShardReader r(path);
  torch::NoGradGuard no_grad;
  for (auto& p : trunk->named_parameters()) copy_into(r, p.key(), p.value());
  for (auto& b : trunk->named_buffers())
    if (b.key().find("num_batches_tracked") == std::string::npos) copy_into(r, b.key(), b.value());
}

}  // namespace navforge
