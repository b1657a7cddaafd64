#pragma once
// Matterport skyboxes → the 36 discretized MatterSim views (docs/featurize.md, docs/conventions.md).
//
// A skybox is six square BGR faces numbered as Matterport numbers its files (0..5). The renderer
// does what MatterSim's OpenGL cube map does, on the CPU: for every output pixel an eye ray,
// rotated by the view and the panorama's pose into the cube frame, picks a face and texel by
// OpenGL's cube-map rule and is filtered bilinearly. Faces are packed into one atlas with a
// one-texel border copied from the neighbouring faces, so bilinear filtering is continuous
// across seams, and the sampling is a single cv::remap per view.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "navforge/sampler/geometry.h"

namespace navforge {

struct ViewGeometry {
  int width = 640, height = 480;
  double vfov_deg = 60;
};

enum class SkyboxLayout {
  kAuto,   // the six faces if present, else the strip
  kFaces,  // <dir>/<pano>_skybox<i>_sami.jpg, i = 0..5
  kStrip,  // <dir>/<pano>_skybox_small.jpg: faces 0..5 side by side
};
bool skybox_layout_from_name(const std::string& name, SkyboxLayout* out);

struct Skybox {
  std::array<cv::Mat, 6> faces;  // CV_8UC3, all N×N, Matterport numbering
};

// A scan's skybox folder in MatterSim's layout: <images_dir>/<scan>/matterport_skybox_images.
std::string skybox_dir(const std::string& images_dir, const std::string& scan);
// The files a panorama's skybox is read from under `layout` (for kAuto: the layout present).
std::vector<std::string> skybox_files(const std::string& dir, const std::string& pano, SkyboxLayout layout);
// InputError naming the file when it is missing, not an image, or not square faces of one size.
Skybox load_skybox(const std::string& dir, const std::string& pano, SkyboxLayout layout);
// The strip layout of a skybox (what MatterSim's downsize_skybox.py writes).
cv::Mat skybox_strip(const Skybox& sky);
// Writes a skybox as JPEG in a layout (kFaces or kStrip; kAuto means kStrip), each file atomically.
void write_skybox(const std::string& dir, const std::string& pano, const Skybox& sky, SkyboxLayout layout,
                  int quality = 95);

// Where a cube-frame direction lands: Matterport face number and (s, t) in [0, 1], t = 0 at the
// face image's top row (OpenGL's cube-map rule, docs/featurize.md).
struct CubeHit {
  int face;
  double s, t;
};
CubeHit cube_lookup(double x, double y, double z);
// The inverse: the cube-frame direction (not normalised, |major axis| = 1) that lands on (s, t)
// of `face`. For painting faces and filling the atlas borders; CameraPose::cube_to_world turns it
// into the world direction the texel shows (sampler/geometry.h, with the eye-to-cube rotation).
Vec3 cube_direction(int face, double s, double t);

class ViewRenderer {
 public:
  explicit ViewRenderer(ViewGeometry g);
  const ViewGeometry& geometry() const { return g_; }
  // One view looking along (heading, elevation), BGR uint8 width×height, row 0 = top.
  cv::Mat render(const cv::Mat& atlas, int face_size, const std::array<double, 16>& pose, double heading,
                 double elevation) const;
  // render() in its parts, one band of rows [row0, row0 + rows) at a time: the rotation from the
  // eye to the cube frame (row-major), where each pixel of the band samples the atlas (CV_32FC1 x
  // and y planes, rows × width), and OpenCV's bilinear remap of the atlas at those coordinates
  // into the band's rows of the view.
  static std::array<float, 9> cube_rotation(const std::array<double, 16>& pose, double heading, double elevation);
  void remap_coordinates(int face_size, const std::array<float, 9>& cube_rotation, int row0, int rows,
                         cv::Mat* map_x, cv::Mat* map_y) const;
  static void remap_atlas(const cv::Mat& atlas, const cv::Mat& map_x, const cv::Mat& map_y, cv::Mat view_rows);
  // The band render() works in: its coordinates stay in cache until the remap reads them, and
  // it is small enough that cv::remap runs it on the calling thread, not on OpenCV's own pool.
  static constexpr int kBandRows = 16;
  // The 36 views in MatterSim's order (ix = heading_step + 12·level), rendered on `threads` threads.
  std::vector<cv::Mat> render_views(const Skybox& sky, const std::array<double, 16>& pose, int threads = 1) const;
  // The faces packed side by side with a one-texel border from their neighbours (`threads`
  // faces at a time).
  static cv::Mat make_atlas(const Skybox& sky, int threads = 1);

 private:
  ViewGeometry g_;
  // The eye ray (x, y, −1) of every pixel, the same for all views: x depends on the column only,
  // y on the row only, so one float per column and one per row.
  std::vector<float> ray_x_, ray_y_;
};

// The 36 views as one image, 12 columns (heading 0°..330°) × 3 rows (elevation +30° on top),
// each view scaled to `cell_width` and labelled with its index.
cv::Mat contact_sheet(const std::vector<cv::Mat>& views, int cell_width = 160);

}  // namespace navforge
