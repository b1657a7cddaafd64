#include "navforge/featurize/backbone.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/formats/error.h"

namespace navforge {
namespace fs = std::filesystem;

struct Backbone::Net {
  cv::dnn::Net net;
};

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
  return s.str();
}

Backbone::Backbone(const BackboneOptions& o, int view_w, int view_h) : net_(std::make_unique<Net>()), o_(o) {
  if (!fs::exists(o_.model)) throw InputError(o_.model, "", "model file does not exist");
  if (!o_.config.empty() && !fs::exists(o_.config)) throw InputError(o_.config, "", "model config does not exist");
  if (o_.batch <= 0) throw InputError("", "options", "--batch must be positive");
  if (!(o_.scale > 0) || o_.std[0] <= 0 || o_.std[1] <= 0 || o_.std[2] <= 0)
    throw InputError("", "options", "scale and std must be positive");
  try {
    net_->net = cv::dnn::readNet(o_.model, o_.config);
  } catch (const cv::Exception& e) {
    throw InputError(o_.model, "", std::string("OpenCV DNN cannot read this network: ") + e.what());
  }
  if (net_->net.empty()) throw InputError(o_.model, "", "OpenCV DNN read an empty network");
  net_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  if (!o_.output_layer.empty() && net_->net.getLayerId(o_.output_layer) < 0)
    throw InputError(o_.model, o_.output_layer, "the network has no layer of this name");
  if (!o_.logits_layer.empty()) {
    if (o_.output_layer.empty())
      throw InputError(o_.model, o_.logits_layer, "keeping logits needs the feature layer named (--output-layer)");
    if (net_->net.getLayerId(o_.logits_layer) < 0)
      throw InputError(o_.model, o_.logits_layer, "the network has no logits layer of this name");
  }
  in_w_ = o_.input_w > 0 ? o_.input_w : view_w;
  in_h_ = o_.input_h > 0 ? o_.input_h : view_h;
  if (o_.crop_w > 0 || o_.crop_h > 0) {
    if (o_.crop_w <= 0 || o_.crop_h <= 0 || o_.crop_w > in_w_ || o_.crop_h > in_h_)
      throw InputError("", "options", "the crop must be positive and fit inside the resized view");
    in_w_ = o_.crop_w;
    in_h_ = o_.crop_h;
  }
  cv::setNumThreads(std::max(1, o_.threads));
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

void Backbone::run(const cv::Mat& blob, std::vector<cv::Mat>* outs) {
  net_->net.setInput(blob);
  if (o_.logits_layer.empty()) outs->assign(1, net_->net.forward(o_.output_layer));
  else net_->net.forward(*outs, std::vector<cv::String>{o_.output_layer, o_.logits_layer});
}

Backbone::~Backbone() = default;

void Backbone::preprocess(const cv::Mat& bgr, float* out) const {
  cv::Mat img = bgr;
  const int rw = o_.input_w > 0 ? o_.input_w : bgr.cols, rh = o_.input_h > 0 ? o_.input_h : bgr.rows;
  if (rw != img.cols || rh != img.rows) {
    cv::Mat resized;
    cv::resize(img, resized, {rw, rh}, 0, 0, o_.resize_area ? cv::INTER_AREA : cv::INTER_LINEAR);
    img = resized;
  }
  if (in_w_ != img.cols || in_h_ != img.rows) {
    // torchvision's CenterCrop: offsets rounded half to even of (size − crop) / 2
    const int x0 = int(std::nearbyint((img.cols - in_w_) / 2.0)), y0 = int(std::nearbyint((img.rows - in_h_) / 2.0));
    img = img(cv::Rect(x0, y0, in_w_, in_h_));
  }
  const size_t plane = size_t(in_w_) * in_h_;
  for (int c = 0; c < 3; ++c) {
    const int src = o_.rgb ? 2 - c : c;  // BGR pixels; channel c of the network input
    const float scale = float(o_.scale / o_.std[c]), shift = float(-o_.mean[c] / o_.std[c]);
    float* dst = out + c * plane;
    for (int y = 0; y < in_h_; ++y) {
      const uint8_t* p = img.ptr<uint8_t>(y);
      for (int x = 0; x < in_w_; ++x) *dst++ = float(p[3 * x + src]) * scale + shift;
    }
  }
}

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

void Backbone::extract(const std::vector<cv::Mat>& views, float* out, float* logits) {
  const size_t plane = size_t(3) * in_w_ * in_h_;
  for (size_t at = 0; at < views.size(); at += size_t(o_.batch)) {
    const int n = int(std::min(views.size() - at, size_t(o_.batch)));
    cv::Mat blob({n, 3, in_h_, in_w_}, CV_32F);
    for (int i = 0; i < n; ++i) preprocess(views[at + i], blob.ptr<float>() + i * plane);
    forward(blob, out + at * size_t(dim_), logits ? logits + at * size_t(logits_dim_) : nullptr, n);
  }
}

}  // namespace navforge
