// featurize: 36-view panoramas from Matterport skyboxes → CNN features → a feature store.
#include <cstdio>
#include <filesystem>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/common/tool.h"
#include "navforge/dist/dist.h"
#include "navforge/featurize/featurize.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"

using namespace navforge;

namespace {
std::array<double, 3> parse_triple(const std::string& flag, const std::string& text) {
  std::vector<std::string> parts = split_commas(text);
  std::array<double, 3> v{};
  if (parts.size() != 3) throw InputError("", flag, "'" + text + "' is not three comma-separated numbers");
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(parts[i].c_str(), &end);
    if (end == parts[i].c_str() || *end) throw InputError("", flag, "'" + parts[i] + "' is not a number");
  }
  return v;
}

void parse_size(const std::string& flag, const std::string& text, int* w, int* h) {
  if (text.empty() || text == "none") return;
  if (std::sscanf(text.c_str(), "%dx%d", w, h) != 2 || *w <= 0 || *h <= 0)
    throw InputError("", flag, "'" + text + "' is not WIDTHxHEIGHT");
}

// One viewpoint's 36 views as a contact sheet PNG, for a person to look at; or, when `out` ends
// with '/', as 36 lossless PNGs <out><ix>.png (what other renderers are compared with).
void dump_views(const FeaturizeOptions& o, const std::string& which, const std::string& out, int cell) {
  const auto sep = which.find_first_of(":/");
  if (sep == std::string::npos) throw InputError("", "--dump-views", "give SCAN:VIEWPOINT");
  const std::string scan = which.substr(0, sep), vp = which.substr(sep + 1);
  Connectivity c = read_connectivity(connectivity_file(o.connectivity_dir, scan), scan);
  const Viewpoint* v = nullptr;
  for (auto& x : c.viewpoints)
    if (x.image_id == vp) v = &x;
  if (!v) throw InputError(connectivity_file(o.connectivity_dir, scan), vp, "no such viewpoint");
  Skybox sky = load_skybox(skybox_dir(o.images_dir, scan), vp, o.layout);
  const std::vector<cv::Mat> views = ViewRenderer(o.view).render_views(sky, v->pose, o.threads);
  auto write_png = [](const cv::Mat& image, const std::string& path) {
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", image, png)) throw std::runtime_error("PNG encoding failed");
    write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  };
  if (!out.empty() && out.back() == '/') {
    std::filesystem::create_directories(out);
    for (size_t ix = 0; ix < views.size(); ++ix) write_png(views[ix], out + std::to_string(ix) + ".png");
  } else {
    write_png(contact_sheet(views, cell), out);
  }
  std::fprintf(stderr, "featurize: wrote the 36 views of %s to %s\n", which.c_str(), out.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render the 36 MatterSim views of every included viewpoint from its skybox, run a CNN over\n"
               "them (a torchvision ResNet on libtorch, or an ONNX/Caffe network on OpenCV DNN) and write a\n"
               "feature store. Rerun the same command to resume a killed run.",
               "featurize"};
  FeaturizeOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  std::string scans_csv, scans_file, exclude_csv, exclude_file, layout = "auto", preset = "torchvision", dtype = "f16";
  std::string mean, std_dev, input_size, crop, resize = "area", dump, dump_out;
  bool rgb = false, bgr = false, logits = false;
  double scale = 0;
  int sheet_cell = 160;
  ProvenanceOptions recorded(app);
  recorded.record(add_connectivity_option(app, &o.connectivity_dir), o.connectivity_dir);
  recorded.add_option("--images", o.images_dir, "folder holding <scan>/matterport_skybox_images/")->required();
  app.add_option("--scans", scans_csv, "comma-separated scans (default: all of the folder)");
  app.add_option("--scans-file", scans_file, "file of scan ids, one per line");
  app.add_option("--exclude-scans", exclude_csv, "comma-separated scans to leave out");
  app.add_option("--exclude-scans-file", exclude_file, "file of scan ids to leave out");
  recorded.derived("scans", [&] { return o.scans; });  // the four options' selection
  recorded.add_option("--skybox-layout", layout, "auto, faces (<pano>_skybox<i>_sami.jpg) or strip (<pano>_skybox_small.jpg)")
      ->capture_default_str();
  app.add_option("--width", o.view.width, "view width")->capture_default_str();
  app.add_option("--height", o.view.height, "view height")->capture_default_str();
  app.add_option("--vfov", o.view.vfov_deg, "vertical field of view, degrees")->capture_default_str();
  recorded.derived("view", [&] {
    return nlohmann::ordered_json{{"width", o.view.width}, {"height", o.view.height}, {"vfov", o.view.vfov_deg}};
  });
  recorded.add_option("--model", o.backbone.model, "network: .safetensors (a torchvision ResNet's state dict: libtorch), "
                                              ".onnx, or .caffemodel with --model-config (OpenCV DNN)");
  add_device_option(app, &o.backbone.device);
  app.add_option("--precision", o.backbone.precision, "a .safetensors ResNet's convolutions: float32, or bf16 (a GPU, or a CPU with AVX512-BF16)")
      ->capture_default_str();
  app.add_option("--model-config", o.backbone.config, "the .prototxt of a Caffe model");
  recorded.add_option("--preset", preset, "preprocessing and output: caffe-resnet152, torchvision or none")->capture_default_str();
  app.add_option("--output-layer", o.backbone.output_layer, "layer whose output is the feature (default: the preset's)");
  app.add_flag("--logits", logits, "also keep the classifier's output per view (HAMT/DUET's MRC targets), from the "
                                  "preset's logits layer (caffe-resnet152: fc1000; torchvision: an export with outputs "
                                  "'features' and 'logits')");
  app.add_option("--logits-layer", o.backbone.logits_layer, "keep this layer's output as the logits (implies --logits)");
  app.add_flag("--rgb", rgb, "feed RGB (overrides the preset)");
  app.add_flag("--bgr", bgr, "feed BGR (overrides the preset)");
  app.add_option("--scale", scale, "pixel scale before mean/std, e.g. 0.00392156862745098 (overrides the preset)");
  app.add_option("--mean", mean, "per-channel mean in the network's channel order, a,b,c (overrides the preset)");
  app.add_option("--std", std_dev, "per-channel std, a,b,c (overrides the preset)");
  app.add_option("--input-size", input_size, "resize views to WxH before the network (overrides the preset)");
  app.add_option("--crop", crop, "centre crop WxH after resizing (default none)");
  app.add_option("--resize", resize, "area (anti-aliased) or linear")->capture_default_str();
  app.add_option("--batch", o.backbone.batch, "views per forward pass")->capture_default_str();
  // The preset with the options above applied (and the device, where not the CPU).
  recorded.derived("preprocessing", [&] { return describe_backbone(o.backbone); });
  recorded.add_option("--dtype", dtype, "store dtype: f16 or f32")->capture_default_str();
  recorded.add_option("--per-shard", o.per_shard, "viewpoints per store shard (the unit of resuming)")->capture_default_str();
  recorded.add_flag("--skip-missing", o.skip_missing, "leave out viewpoints whose images are missing or corrupt, listed in the manifest");
  app.add_option("-o,--output", o.output, "output store folder (with --dump-views: the PNG)")->required();
  add_threads_option(app, &o.threads);
  add_shard_options(app, &o.shard, &o.num_shards, "the store shards c with c % N == I");
  app.add_option("--dump-views", dump, "SCAN:VIEWPOINT: write its 36 views as one contact-sheet PNG to -o instead "
                                       "(-o DIR/: as DIR/0.png .. DIR/35.png)");
  app.add_option("--sheet-cell", sheet_cell, "width of one view on the contact sheet")->capture_default_str();

  auto run = [&](const Ranks& ranks, bool finish) {
    apply_ranks(ranks, &o.shard, &o.num_shards);
    o.finish = finish;
    FeaturizeReport r = run_featurize(o, recorded.provenance());
    const double views = double(r.computed) * 36;
    std::fprintf(stderr,
                 "featurize: %lld viewpoints in %d shards: %d written now, %d kept from before; %lld featurized, "
                 "%lld skipped; %.1f s (%.1f views/s; render %.1f s, CNN %.1f s)%s\n",
                 (long long)r.viewpoints, r.shards, r.shards_written, r.shards_reused, (long long)r.computed,
                 (long long)r.skipped, r.seconds, views / std::max(r.seconds, 1e-9), r.render_seconds, r.cnn_seconds,
                 r.complete ? "; store complete" : finish ? "; waiting for the other shards' processes" : "");
  };
  return sharded_stage_main(app, argc, argv, [&](const Ranks& ranks, bool finish) {
    if (!skybox_layout_from_name(layout, &o.layout)) throw InputError("", "--skybox-layout", "'" + layout + "' is unknown");
    if (!dump.empty()) {
      if (ranks.root() && finish) dump_views(o, dump, o.output, sheet_cell);
      return;
    }
    if (o.backbone.model.empty()) throw InputError("", "--model", "a network is required");
    if (!apply_backbone_preset(preset, &o.backbone, logits || !o.backbone.logits_layer.empty())) throw InputError("", "--preset", "'" + preset + "' is unknown");
    if (rgb && bgr) throw InputError("", "--rgb", "give --rgb or --bgr, not both");
    if (rgb) o.backbone.rgb = true;
    if (bgr) o.backbone.rgb = false;
    if (scale != 0) o.backbone.scale = scale;
    if (!mean.empty()) o.backbone.mean = parse_triple("--mean", mean);
    if (!std_dev.empty()) o.backbone.std = parse_triple("--std", std_dev);
    parse_size("--input-size", input_size, &o.backbone.input_w, &o.backbone.input_h);
    parse_size("--crop", crop, &o.backbone.crop_w, &o.backbone.crop_h);
    if (resize != "area" && resize != "linear") throw InputError("", "--resize", "'" + resize + "' is not area or linear");
    o.backbone.resize_area = resize == "area";
    if (dtype == "f16") o.dtype = DType::F16;
    else if (dtype == "f32") o.dtype = DType::F32;
    else throw InputError("", "--dtype", "'" + dtype + "' is not f16 or f32");
    o.scans = select_scans(o.connectivity_dir, scans_csv, scans_file, exclude_csv, exclude_file);
    o.model_name = preset + ":" + std::filesystem::path(o.backbone.model).filename().string();
    run(ranks, finish);
  });
}
