#include "navforge/featurize/backbone.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/nn/torch_io.h"
#include "torch_resnet.h"

namespace navforge {
namespace fs = std::filesystem;

// The network behind a Backbone, by the model file: a torchvision ResNet's state dict
// (.safetensors) runs on libtorch, anything else (ONNX, Caffe) on OpenCV DNN. run(): the feature
// layer's output (and the logits layer's) for an NCHW float blob of any number of views, each
// [n, C, ...]; the runtime batches them.
struct Backbone::Net {
  virtual ~Net() = default;
  virtual void run(const cv::Mat& blob, std::vector<cv::Mat>* outs) = 0;
};

namespace {
bool is_torch_model(const std::string& path) { return fs::path(path).extension() == ".safetensors"; }

class OpenCvNet : public Backbone::Net {
 public:
  explicit OpenCvNet(const BackboneOptions& o) : o_(o) {
    try {
      net_ = cv::dnn::readNet(o.model, o.config);
    } catch (const cv::Exception& e) {
      throw InputError(o.model, "", std::string("OpenCV DNN cannot read this network: ") + e.what());
    }
    if (net_.empty()) throw InputError(o.model, "", "OpenCV DNN read an empty network");
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    if (!o.output_layer.empty() && net_.getLayerId(o.output_layer) < 0)
      throw InputError(o.model, o.output_layer, "the network has no layer of this name");
    if (!o.logits_layer.empty()) {
      if (o.output_layer.empty())
        throw OptionError("output_layer", "keeping the logits of " + o.model + " needs its feature layer named too");
      if (net_.getLayerId(o.logits_layer) < 0)
        throw InputError(o.model, o.logits_layer, "the network has no logits layer of this name");
    }
    cv::setNumThreads(std::max(1, o.threads));
  }
  // --batch views at a time (the features do not depend on it), each batch's outputs copied into
  // rows [at, at + m) of the whole blob's.
  void run(const cv::Mat& blob, std::vector<cv::Mat>* outs) override {
    const int n = blob.size[0];
    outs->clear();
    for (int at = 0; at < n; at += o_.batch) {
      const int m = std::min(n - at, o_.batch);
      const cv::Mat part({m, blob.size[1], blob.size[2], blob.size[3]}, CV_32F, const_cast<float*>(blob.ptr<float>(at)));
      std::vector<cv::Mat> got;
      net_.setInput(part);
      if (o_.logits_layer.empty()) got.assign(1, net_.forward(o_.output_layer));
      else net_.forward(got, std::vector<cv::String>{o_.output_layer, o_.logits_layer});
      if (outs->empty())
        for (const cv::Mat& g : got) {
          std::vector<int> shape(g.size.p, g.size.p + g.dims);
          shape[0] = n;
          outs->emplace_back(shape, CV_32F);
        }
      for (size_t k = 0; k < got.size(); ++k) {
        if (got[k].type() != CV_32F || got[k].size[0] != m || got[k].total() * n != (*outs)[k].total() * m)
          throw std::runtime_error("backbone output has an unexpected shape");
        std::memcpy((*outs)[k].ptr<float>(at), got[k].ptr<float>(), got[k].total() * sizeof(float));
      }
    }
  }

 private:
  BackboneOptions o_;
  cv::dnn::Net net_;
};

// --precision: float32, or bf16 where the hardware multiplies bfloat16 (a GPU, or a CPU with
// AVX512-BF16; elsewhere libtorch emulates it, slower than float32, so it is refused).
torch::ScalarType convolution_type(const BackboneOptions& o) {
  if (o.precision == "float32") return torch::kFloat32;
  if (o.precision != "bf16") throw OptionError("precision", "is float32 or bf16, not '" + o.precision + "'");
  if (parse_device(o.device).is_cpu() && !__builtin_cpu_supports("avx512bf16"))
    throw OptionError("precision", "bf16 needs a CPU with AVX512-BF16 (or a GPU); this CPU would emulate it, slower than float32");
  return torch::kBFloat16;
}

// The libtorch ResNet's two outputs go by the names of the torchvision preset's export.
//
// Why batches of exactly --batch views, one thread each: oneDNN's convolutions give other last
// bits at another thread count (bottleneck ResNets) or another batch size (any), though not for
// other contents of the rest of a batch. So on the CPU every forward pass is --batch views (the
// last batch padded with zeros) on one thread, and --threads such passes run at once: the
// features depend on --batch (recorded with them: describe_backbone) but not on --threads, the
// sharding, or how many views a call gives. On a GPU the batches run one after another.
class TorchNet : public Backbone::Net {
 public:
  explicit TorchNet(const BackboneOptions& o)
      : resnet_(o.model, parse_device(o.device), convolution_type(o)), logits_(!o.logits_layer.empty()), batch_(o.batch),
        threads_(std::max(1, o.threads)) {
    if (!o.config.empty()) throw InputError(o.config, "", "a .safetensors ResNet takes no model config");
    if (!o.output_layer.empty() && o.output_layer != "features")
      throw InputError(o.model, o.output_layer, "a libtorch ResNet's feature layer is 'features' (the pooled trunk)");
    if (logits_ && o.logits_layer != "logits")
      throw InputError(o.model, o.logits_layer, "a libtorch ResNet's logits layer is 'logits' (fc)");
    if (logits_ && resnet_.classes() == 0) throw InputError(o.model, "fc.weight", "no classifier in the state dict to keep logits of");
    // One intra-op thread for every pass: libtorch's threads take this count when they start.
    torch::set_num_threads(1);
  }
  void run(const cv::Mat& blob, std::vector<cv::Mat>* outs) override {
    const int64_t n = blob.size[0], c = blob.size[1], h = blob.size[2], w = blob.size[3];
    const int64_t batches = (n + batch_ - 1) / batch_;
    const int64_t logits_dim = logits_ ? resnet_.classes() : 0;
    outs->assign(1, cv::Mat(int(n), int(resnet_.feature_dim()), CV_32F));
    if (logits_) outs->push_back(cv::Mat(int(n), int(logits_dim), CV_32F));
    auto pass = [&](size_t b) {
      const int64_t at = int64_t(b) * batch_, m = std::min<int64_t>(batch_, n - at);
      torch::Tensor x = torch::zeros({batch_, c, h, w});
      x.narrow(0, 0, m).copy_(torch::from_blob(const_cast<float*>(blob.ptr<float>(int(at))), {m, c, h, w}));
      auto [features, logits] = resnet_.forward(x, logits_);
      auto copy_rows = [&](const torch::Tensor& t, cv::Mat& dst) {
        const torch::Tensor rows = t.narrow(0, 0, m).to(torch::kCPU).contiguous();
        std::memcpy(dst.ptr<float>(int(at)), rows.data_ptr<float>(), size_t(rows.numel()) * sizeof(float));
      };
      copy_rows(features, (*outs)[0]);
      if (logits_) copy_rows(logits, (*outs)[1]);
    };
    if (resnet_.device().is_cpu()) {
      parallel_for(size_t(batches), int(std::min<int64_t>(threads_, batches)), pass);
    } else {
      for (int64_t b = 0; b < batches; ++b) pass(size_t(b));
    }
  }

 private:
  TorchResNet resnet_;
  bool logits_;
  int64_t batch_;
  int threads_;
};
}  // namespace

bool apply_backbone_preset(const std::string& name, BackboneOptions* o, bool logits) {
  if (name == "caffe-resnet152") {
    // The R2R release (precompute_img_features.py): Caffe ResNet-152 on the 640×480 BGR view.
    o->rgb = false;
    o->scale = 1.0;
    o->mean = {103.1, 115.9, 123.2};
    o->std = {1, 1, 1};
    o->input_w = o->input_h = 0;
    if (o->output_layer.empty()) o->output_layer = "pool5";
    if (logits && o->logits_layer.empty()) o->logits_layer = "fc1000";
  } else if (name == "torchvision") {
    o->rgb = true;
    o->scale = 1.0 / 255;
    o->mean = {0.485, 0.456, 0.406};
    o->std = {0.229, 0.224, 0.225};
    if (o->input_w == 0) o->input_w = o->input_h = 224;
    if (logits && o->output_layer.empty()) o->output_layer = "features";
    if (logits && o->logits_layer.empty()) o->logits_layer = "logits";
  } else if (name != "none") {
    return false;
  }
  return true;
}

std::string describe_backbone(const BackboneOptions& o) {
  std::ostringstream s;
  s.precision(17);
  s << "output_layer=" << o.output_layer << " rgb=" << o.rgb << " scale=" << o.scale << " mean=" << o.mean[0] << ","
    << o.mean[1] << "," << o.mean[2] << " std=" << o.std[0] << "," << o.std[1] << "," << o.std[2]
    << " input=" << o.input_w << "x" << o.input_h << " crop=" << o.crop_w << "x" << o.crop_h
    << " resize=" << (o.resize_area ? "area" : "linear");
  if (!o.logits_layer.empty()) s << " logits_layer=" << o.logits_layer;
  // libtorch's features depend on the batch size (TorchNet), the layout and may on the device;
  // OpenCV's on neither. Absent for OpenCV DNN on the CPU, so that older runs' descriptions stand.
  if (is_torch_model(o.model)) {
    s << " runtime=libtorch batch=" << o.batch;
    if (TorchResNet::layout_on(parse_device(o.device)) == torch::MemoryFormat::ChannelsLast) s << " layout=channels_last";
  }
  if (o.device != "cpu") s << " device=" << o.device;
  if (o.precision != "float32") s << " precision=" << o.precision;
  return s.str();
}

Backbone::Backbone(const BackboneOptions& o, int view_w, int view_h) : o_(o) {
  if (!fs::exists(o_.model)) throw InputError(o_.model, "", "model file does not exist");
  if (!o_.config.empty() && !fs::exists(o_.config)) throw InputError(o_.config, "", "model config does not exist");
  if (o_.batch <= 0) throw OptionError("batch", "must be positive");
  if (!(o_.scale > 0) || o_.std[0] <= 0 || o_.std[1] <= 0 || o_.std[2] <= 0)
    throw InputError("", "options", "scale and std must be positive");
  if (is_torch_model(o_.model)) {
    net_ = std::make_unique<TorchNet>(o_);
  } else {
    if (o_.device != "cpu") throw OptionError("device", "OpenCV DNN (" + o_.model + ") runs on the CPU only; a device needs a .safetensors ResNet (libtorch)");
    if (o_.precision != "float32") throw OptionError("precision", "OpenCV DNN (" + o_.model + ") runs float32 only; bf16 needs a .safetensors ResNet (libtorch)");
    net_ = std::make_unique<OpenCvNet>(o_);
  }
  in_w_ = o_.input_w > 0 ? o_.input_w : view_w;
  in_h_ = o_.input_h > 0 ? o_.input_h : view_h;
  if (o_.crop_w > 0 || o_.crop_h > 0) {
    if (o_.crop_w <= 0 || o_.crop_h <= 0 || o_.crop_w > in_w_ || o_.crop_h > in_h_)
      throw InputError("", "options", "the crop must be positive and fit inside the resized view");
    in_w_ = o_.crop_w;
    in_h_ = o_.crop_h;
  }
  // The probe: one black view tells the feature size.
  cv::Mat probe(view_h, view_w, CV_8UC3, cv::Scalar::all(0));
  cv::Mat blob({1, 3, in_h_, in_w_}, CV_32F);
  preprocess(probe, blob.ptr<float>());
  std::vector<cv::Mat> outs;
  try {
    run(blob, &outs);
  } catch (const cv::Exception& e) {
    throw InputError(o_.model, o_.output_layer,
                     "forward pass failed at input " + std::to_string(in_w_) + "x" + std::to_string(in_h_) + ": " + e.what());
  }
  for (size_t k = 0; k < outs.size(); ++k)
    if (outs[k].dims < 2 || outs[k].size[0] != 1)
      throw InputError(o_.model, k ? o_.logits_layer : o_.output_layer, "output is not [batch, C, ...]");
  dim_ = outs[0].size[1];
  if (outs.size() > 1) logits_dim_ = outs[1].size[1];
}

void Backbone::run(const cv::Mat& blob, std::vector<cv::Mat>* outs) { net_->run(blob, outs); }

Backbone::~Backbone() = default;

cv::Mat resize_and_crop_view(const BackboneOptions& o, const cv::Mat& bgr) {
  cv::Mat img = bgr;
  const int rw = o.input_w > 0 ? o.input_w : bgr.cols, rh = o.input_h > 0 ? o.input_h : bgr.rows;
  if (rw != img.cols || rh != img.rows) {
    cv::Mat resized;
    cv::resize(img, resized, {rw, rh}, 0, 0, o.resize_area ? cv::INTER_AREA : cv::INTER_LINEAR);
    img = resized;
  }
  if (o.crop_w > 0 && o.crop_h > 0 && (o.crop_w != img.cols || o.crop_h != img.rows)) {
    // torchvision's CenterCrop: offsets rounded half to even of (size − crop) / 2
    const int x0 = int(std::nearbyint((img.cols - o.crop_w) / 2.0)), y0 = int(std::nearbyint((img.rows - o.crop_h) / 2.0));
    img = img(cv::Rect(x0, y0, o.crop_w, o.crop_h));
  }
  return img;
}

void normalize_view(const BackboneOptions& o, const cv::Mat& img, float* out) {
  const int w = img.cols, h = img.rows;
  const size_t plane = size_t(w) * size_t(h);
  for (int c = 0; c < 3; ++c) {
    const int src = o.rgb ? 2 - c : c;  // BGR pixels; channel c of the network input
    const float scale = float(o.scale / o.std[c]), shift = float(-o.mean[c] / o.std[c]);
    float* dst = out + c * plane;
    for (int y = 0; y < h; ++y) {
      const uint8_t* p = img.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) *dst++ = float(p[3 * x + src]) * scale + shift;
    }
  }
}

void Backbone::preprocess(const cv::Mat& bgr, float* out) const { normalize_view(o_, resize_and_crop_view(o_, bgr), out); }

namespace {
// [n, C, ...] averaged over what follows C into n × C floats.
void pool_output(const cv::Mat& r, int n, int dim, float* out) {
  if (r.type() != CV_32F || r.size[0] != n || r.size[1] != dim)
    throw std::runtime_error("backbone output has an unexpected shape");
  const size_t spatial = r.total() / (size_t(n) * dim);
  const float* p = r.ptr<float>();
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < dim; ++c) {
      const float* q = p + (size_t(i) * dim + c) * spatial;
      double sum = 0;
      for (size_t k = 0; k < spatial; ++k) sum += q[k];
      out[size_t(i) * dim + c] = float(sum / double(spatial));
    }
}
}  // namespace

void Backbone::forward(const cv::Mat& blob, float* out, float* logits, int n) {
  std::vector<cv::Mat> outs;
  run(blob, &outs);
  pool_output(outs[0], n, dim_, out);
  if (logits_dim_ > 0 && logits) pool_output(outs[1], n, logits_dim_, logits);
}

// Every view preprocessed into one blob; the runtime batches it (Net::run).
void Backbone::extract(const std::vector<cv::Mat>& views, float* out, float* logits) {
  if (views.empty()) return;
  const size_t plane = size_t(3) * in_w_ * in_h_;
  const int n = int(views.size());
  cv::Mat blob({n, 3, in_h_, in_w_}, CV_32F);
  for (int i = 0; i < n; ++i) preprocess(views[size_t(i)], blob.ptr<float>() + size_t(i) * plane);
  forward(blob, out, logits, n);
}

}  // namespace navforge
