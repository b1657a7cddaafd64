#pragma once
// Triangle meshes of houses, as every mesh-based stage sees them: one flat list of triangles
// in world coordinates (z up, metres), each with a material (a base colour, optionally a
// texture). Loaded through assimp from anything it reads (glb/gltf, obj, ply: HM3D, Gibson,
// the synthetic houses), with the scene graph's transforms applied; written as OBJ + MTL.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace navforge {

using Vec3f = Eigen::Vector3f;  // mesh coordinates (floats, as Embree takes them)
// a · b summed x, y, z in this order. Eigen's own float reductions sum in another order; a last
// bit moved in a normal or a distance would move a skybox pixel or a graph edge, and the meshes'
// outputs are compared byte for byte (docs/mesh.md).
inline float dot_in_order(const Vec3f& a, const Vec3f& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline float length_in_order(const Vec3f& a) { return std::sqrt(dot_in_order(a, a)); }

struct Material {
  std::string name;
  std::array<float, 3> rgb{1, 1, 1};  // base colour, linear 0..1, multiplies the texture
  int texture = -1;                   // index into TriangleMesh::textures, -1 for none
};

// How add_box maps textures onto a box's faces: not at all (uv 0), by world position (each face's
// two in-plane coordinates over `metres` per repeat: walls, floors and tiles line up across boxes),
// or fitted (each face spans the texture once: a rug, a painting).
struct BoxUv {
  enum class Mode { kNone, kWorld, kFit } mode = Mode::kNone;
  double metres = 1;
};

struct TriangleMesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<float, 2>> uvs;  // one per vertex; (0, 0) where the source had none
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<int> material_of;  // per triangle
  std::vector<Material> materials;
  std::vector<cv::Mat> textures;      // CV_8UC3 BGR
  std::vector<std::string> texture_files;  // where each texture came from / goes to (for OBJ)

  // Axis-aligned bounds of the vertices: {min x, min y, min z}, {max x, max y, max z}.
  std::array<std::array<float, 3>, 2> bounds() const;
  // The unit normal of a triangle by its winding (counter-clockwise seen from the front).
  Vec3f normal(size_t triangle) const;
  // Appends a quad (a, b, c, d counter-clockwise seen from the front) as two triangles, with
  // uvs given per corner.
  void add_quad(const std::array<std::array<float, 3>, 4>& corners, int material,
                const std::array<std::array<float, 2>, 4>& uv = {});
  // Appends an axis-aligned box's faces, wound to face outwards, in the order +x, −x, +y, −y,
  // +z, −z, each with its material (−1: that face left out), with texture coordinates by `uv`.
  void add_box(double x0, double x1, double y0, double y1, double z0, double z1, const std::array<int, 6>& materials,
               const BoxUv& uv);
  void add_box(double x0, double x1, double y0, double y1, double z0, double z1, const std::array<int, 6>& materials);
};

// Which source axis is up. glTF (HM3D, the habitat glb) is y-up and is turned to z-up
// ((x, y, z) → (x, −z, y)); OBJ and PLY files from Matterport and our generator are z-up.
enum class UpAxis { kZ, kY };
bool up_axis_from_name(const std::string& name, UpAxis* out);

// InputError naming the file when assimp cannot read it or it has no triangles.
TriangleMesh load_mesh(const std::string& file, UpAxis up = UpAxis::kZ);

// The mesh of a scan under a folder: <dir>/<scan>/<scan>.{glb,obj,ply}, <dir>/<scan>.{glb,obj,ply},
// or the one mesh file in <dir>/<scan>/ (HM3D's <id>-<scan>/<scan>.glb folders name theirs so).
// InputError naming the folder when there is none, or several candidates.
std::string find_scan_mesh(const std::string& dir, const std::string& scan);

// <obj_path> and <obj_path minus .obj>.mtl; textures are written beside them as PNG under
// texture_files' names (relative to the OBJ's folder). Each file atomically.
void write_obj(const std::string& obj_path, const TriangleMesh& mesh);

}  // namespace navforge
