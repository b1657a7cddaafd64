// The featurize hot paths, timed alone; bench_featurize.py runs this beside torch peers.
//   bench-featurize render --face 1024 --width 640 --height 480 --panos 4 --threads 2 [--jpeg DIR]
//   bench-featurize cnn --model m.onnx --input 224 --views 36 --batch 12 --threads 2 [--precision bf16]
// Each prints one line "<what> <rate> <unit>" after a warm-up.
#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/common/tool.h"
#include "navforge/featurize/backbone.h"
#include "navforge/formats/random.h"
#include "navforge/views/skybox.h"

using namespace navforge;

namespace {
// A skybox of smooth noise (JPEG-like content, not a flat colour the codec would make trivial).
Skybox random_skybox(int n, uint64_t seed) {
  Skybox sky;
  cv::RNG rng(seed);
  for (auto& f : sky.faces) {
    cv::Mat small(n / 16, n / 16, CV_8UC3);
    rng.fill(small, cv::RNG::UNIFORM, 0, 255);
    cv::resize(small, f, {n, n}, 0, 0, cv::INTER_CUBIC);
  }
  return sky;
}

// A Matterport-like pose: yaw about z composed with the camera frame's axis change.
std::array<double, 16> pose_of(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c, 0, -s, 0, s, 0, c, 0, 0, -1, 0, 1.5, 0, 0, 0, 1};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"featurize micro-benchmarks", "bench-featurize"};
  app.require_subcommand(1);
  int face = 1024, width = 640, height = 480, panos = 4, threads = 2, input = 224, views = 36, batch = 12;
  std::string model, jpeg_dir, precision = "float32";
  auto* render = app.add_subcommand("render", "skybox -> 36 views");
  render->add_option("--face", face)->capture_default_str();
  render->add_option("--width", width)->capture_default_str();
  render->add_option("--height", height)->capture_default_str();
  render->add_option("--panos", panos)->capture_default_str();
  render->add_option("--threads", threads)->capture_default_str();
  render->add_option("--jpeg", jpeg_dir, "also time decoding: write the faces here as JPEG and read them back");
  auto* cnn = app.add_subcommand("cnn", "views -> CNN features");
  cnn->add_option("--model", model)->required();
  cnn->add_option("--input", input)->capture_default_str();
  cnn->add_option("--views", views)->capture_default_str();
  cnn->add_option("--batch", batch)->capture_default_str();
  cnn->add_option("--threads", threads)->capture_default_str();
  cnn->add_option("--precision", precision, "a .safetensors ResNet's: float32 or bf16")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    if (*render) {
      const Skybox sky = random_skybox(face, 1);
      const ViewRenderer r({width, height, 60});
      if (!jpeg_dir.empty()) {
        std::filesystem::create_directories(jpeg_dir);
        for (int i = 0; i < 6; ++i)
          cv::imwrite(jpeg_dir + "/p_skybox" + std::to_string(i) + "_sami.jpg", sky.faces[i]);
      }
      r.render_views(sky, pose_of(0.3), threads);  // warm-up
      double t0 = now_seconds();
      for (int p = 0; p < panos; ++p) {
        const Skybox s = jpeg_dir.empty() ? sky : load_skybox(jpeg_dir, "p", SkyboxLayout::kFaces);
        r.render_views(s, pose_of(0.3 + p), threads);
      }
      const double dt = now_seconds() - t0;
      // A hash of every pixel of the first panorama's 36 views (untimed): a change to the
      // renderer that moves one pixel shows here.
      uint64_t checksum = 0;
      for (const cv::Mat& view : r.render_views(sky, pose_of(0.3), threads))
        checksum = hash_combine(checksum, hash_string({reinterpret_cast<const char*>(view.data), view.total() * view.elemSize()}));
      std::printf("render%s %.3f panoramas/s (%d panoramas of 36 x %dx%d from %d^2 faces, %d threads; checksum %016llx)\n",
                  jpeg_dir.empty() ? "" : "+decode", panos / dt, panos, width, height, face, threads, (unsigned long long)checksum);
      if (jpeg_dir.empty()) {
        // Where one panorama's time goes, on one thread, in render()'s own bands: the atlas, the
        // coordinates, and OpenCV's remap alone. The remap bounds the rate for these pixels: the
        // atlas and coordinates could be free and the rate would still be threads / remap.
        double atlas_s = 0, coords_s = 0, remap_s = 0;
        cv::Mat map_x, map_y, view(height, width, CV_8UC3);
        for (int p = 0; p < panos; ++p) {
          double a = now_seconds();
          const cv::Mat atlas = ViewRenderer::make_atlas(sky);
          atlas_s += now_seconds() - a;
          for (int ix = 0; ix < kNumViews; ++ix) {
            const std::array<float, 9> rotation = ViewRenderer::cube_rotation(pose_of(0.3 + p), view_heading(ix), view_elevation(ix));
            for (int r0 = 0; r0 < height; r0 += ViewRenderer::kBandRows) {
              const int rows = std::min(ViewRenderer::kBandRows, height - r0);
              a = now_seconds();
              r.remap_coordinates(face, rotation, r0, rows, &map_x, &map_y);
              const double b = now_seconds();
              ViewRenderer::remap_atlas(atlas, map_x, map_y, view.rowRange(r0, r0 + rows));
              remap_s += now_seconds() - b;
              coords_s += b - a;
            }
          }
        }
        std::printf("phases per panorama, 1 thread: atlas %.1f ms, coordinates %.1f ms, remap %.1f ms -> the remap "
                    "alone bounds %d threads at %.1f panoramas/s\n",
                    1e3 * atlas_s / panos, 1e3 * coords_s / panos, 1e3 * remap_s / panos, threads, threads * panos / remap_s);
      }
    } else {
      BackboneOptions o;
      o.model = model;
      apply_backbone_preset("torchvision", &o);
      o.input_w = o.input_h = input;
      o.batch = batch;
      o.threads = threads;
      o.precision = precision;
      Backbone net(o, input, input);
      cv::RNG rng(2);
      std::vector<cv::Mat> imgs(size_t(views), cv::Mat(input, input, CV_8UC3));
      for (auto& m : imgs) {
        m = cv::Mat(input, input, CV_8UC3);
        rng.fill(m, cv::RNG::UNIFORM, 0, 255);
      }
      std::vector<float> out(size_t(views) * net.dim());
      net.extract({imgs.begin(), imgs.begin() + std::min(views, batch)}, out.data());  // warm-up
      double t0 = now_seconds();
      net.extract(imgs, out.data());
      const double dt = now_seconds() - t0;
      std::printf("cnn %.3f views/s (%d views %dx%d, batch %d, %d threads, D=%d)\n", views / dt, views, input, input,
                  batch, threads, net.dim());
    }
  });
}
