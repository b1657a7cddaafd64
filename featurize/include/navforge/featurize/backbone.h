#pragma once
// CNN backbones: a network file and the preprocessing it was trained with. A torchvision ResNet
// (ResNet-18 ... 152) as a safetensors state dict (.safetensors) runs on libtorch, on the CPU or a
// --device; an ONNX network or a Caffe model with its prototxt runs on OpenCV DNN, on the CPU, with
// the layer whose output is the feature named (docs/featurize.md: which to pick).
//
// Preprocessing of a BGR uint8 view: resize to the input size, centre crop, then per channel
// value = (pixel · scale − mean) / std in the network's channel order (RGB when rgb is set),
// laid out NCHW. A 4-D output [N, C, h, w] is averaged over h·w, so a pool5 that is not global
// (Caffe ResNet-152 at 640×480) still gives one C-vector per view.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace navforge {

struct BackboneOptions {
  std::string model;         // .safetensors (libtorch), .onnx, or .caffemodel (with config)
  std::string config;        // .prototxt of a Caffe model
  std::string output_layer;  // "" = the network's own output
  std::string logits_layer;  // "" = none; else the classifier's output, kept beside the feature (MRC targets)
  bool rgb = false;
  double scale = 1.0;
  std::array<double, 3> mean = {0, 0, 0}, std = {1, 1, 1};
  int input_w = 0, input_h = 0;  // 0 = the view's own size
  int crop_w = 0, crop_h = 0;    // 0 = no crop
  bool resize_area = true;       // INTER_AREA (anti-aliased) or INTER_LINEAR
  int batch = 6;                 // views per forward pass (libtorch: part of what fixes the features' bits)
  int threads = 1;
  std::string device = "cpu";  // libtorch's models only: cpu, cuda[:N]
  std::string precision = "float32";  // libtorch's models only: float32, or bf16 (docs/featurize.md)
};

// Presets (docs/featurize.md):
//   caffe-resnet152  BGR, mean [103.1, 115.9, 123.2], scale 1, the view as is (640×480), layer pool5;
//                    logits: fc1000
//   torchvision      RGB, /255, ImageNet mean/std, resized to 224×224, the network output; with
//                    logits, a network exported with two outputs named "features" and "logits"
//   none             no normalisation; everything from explicit flags
// Applies the preset's values to `o` (with `logits`, its logits layer unless one is named);
// false for an unknown name.
bool apply_backbone_preset(const std::string& name, BackboneOptions* o, bool logits = false);
// The options that determine the features, as text, for provenance and resume checks.
std::string describe_backbone(const BackboneOptions& o);

// Backbone::preprocess in its two parts, for trainers that keep views at the network's input size:
// the view resized to the input size and centre-cropped (BGR uint8), then normalised into NCHW
// floats (channels × rows × columns of that image).
cv::Mat resize_and_crop_view(const BackboneOptions& o, const cv::Mat& bgr);
void normalize_view(const BackboneOptions& o, const cv::Mat& input_bgr, float* out);

class Backbone {
 public:
  // Reads the network; InputError naming the file if it cannot. Runs one probe pass to learn
  // the feature size (and to fail early on a wrong output layer or input size).
  Backbone(const BackboneOptions& o, int view_w, int view_h);
  ~Backbone();
  int dim() const { return dim_; }
  int logits_dim() const { return logits_dim_; }  // 0 without a logits layer
  // Fills preprocessed NCHW floats of one view (channels × input_h × input_w).
  void preprocess(const cv::Mat& bgr, float* out) const;
  // Features of views (each BGR uint8 of the size given at construction): n × dim floats; with
  // a logits layer also n × logits_dim floats into logits.
  void extract(const std::vector<cv::Mat>& views, float* out, float* logits = nullptr);

 private:
  void run(const cv::Mat& blob, std::vector<cv::Mat>* outs);  // the feature (and logits) layer outputs
  void forward(const cv::Mat& blob, float* out, float* logits, int n);

 public:
  struct Net;  // the runtime (backbone.cpp)

 private:
  std::unique_ptr<Net> net_;
  BackboneOptions o_;
  int in_w_ = 0, in_h_ = 0;  // network input size after resize and crop
  int dim_ = 0, logits_dim_ = 0;
};

}  // namespace navforge
