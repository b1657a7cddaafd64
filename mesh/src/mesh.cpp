#include "navforge/mesh/mesh.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"

namespace navforge {

std::array<std::array<float, 3>, 2> TriangleMesh::bounds() const {
  std::array<std::array<float, 3>, 2> b{{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}}};
  for (auto& v : vertices)
    for (int k = 0; k < 3; ++k) {
      b[0][k] = std::min(b[0][k], v[k]);
      b[1][k] = std::max(b[1][k], v[k]);
    }
  return b;
}

Eigen::Vector3f TriangleMesh::normal(size_t t) const {
  const auto vertex = [&](int k) { return Eigen::Vector3f::Map(vertices[triangles[t][size_t(k)]].data()); };
  const Eigen::Vector3f n = (vertex(1) - vertex(0)).cross(vertex(2) - vertex(0));
  const float len = length_in_order(n);
  return len > 0 ? Eigen::Vector3f(n / len) : n;
}

void TriangleMesh::add_quad(const std::array<std::array<float, 3>, 4>& corners, int material,
                            const std::array<std::array<float, 2>, 4>& uv) {
  const uint32_t base = uint32_t(vertices.size());
  for (int i = 0; i < 4; ++i) {
    vertices.push_back(corners[size_t(i)]);
    uvs.push_back(uv[size_t(i)]);
  }
  triangles.push_back({base, base + 1, base + 2});
  triangles.push_back({base, base + 2, base + 3});
  material_of.push_back(material);
  material_of.push_back(material);
}

void TriangleMesh::add_box(double x0, double x1, double y0, double y1, double z0, double z1,
                           const std::array<int, 6>& materials) {
  add_box(x0, x1, y0, y1, z0, z1, materials, BoxUv{});
}

void TriangleMesh::add_box(double x0, double x1, double y0, double y1, double z0, double z1,
                           const std::array<int, 6>& materials, const BoxUv& uv) {
  using P = std::array<float, 3>;
  const float a = float(x0), b = float(x1), c = float(y0), d = float(y1), e = float(z0), f = float(z1);
  const std::array<std::array<P, 4>, 6> faces = {{{{{b, c, e}, {b, d, e}, {b, d, f}, {b, c, f}}},
                                                   {{{a, d, e}, {a, c, e}, {a, c, f}, {a, d, f}}},
                                                   {{{b, d, e}, {a, d, e}, {a, d, f}, {b, d, f}}},
                                                   {{{a, c, e}, {b, c, e}, {b, c, f}, {a, c, f}}},
                                                   {{{a, c, f}, {b, c, f}, {b, d, f}, {a, d, f}}},
                                                   {{{a, c, e}, {a, d, e}, {b, d, e}, {b, c, e}}}}};
  // The two in-plane axes of each face (x faces: y and z; y faces: x and z; z faces: x and y).
  const int plane[6][2] = {{1, 2}, {1, 2}, {0, 2}, {0, 2}, {0, 1}, {0, 1}};
  const std::array<float, 3> lo = {a, c, e}, hi = {b, d, f};
  for (size_t i = 0; i < 6; ++i) {
    if (materials[i] < 0) continue;
    std::array<std::array<float, 2>, 4> st{};
    if (uv.mode != BoxUv::Mode::kNone)
      for (size_t k = 0; k < 4; ++k)
        for (size_t j = 0; j < 2; ++j) {
          const int axis = plane[i][j];
          const float v = faces[i][k][size_t(axis)];
          st[k][j] = uv.mode == BoxUv::Mode::kWorld
                         ? float(v / uv.metres)
                         : (hi[size_t(axis)] > lo[size_t(axis)] ? (v - lo[size_t(axis)]) / (hi[size_t(axis)] - lo[size_t(axis)]) : 0);
        }
    add_quad(faces[i], materials[i], st);
  }
}

bool up_axis_from_name(const std::string& name, UpAxis* out) {
  if (name == "z") *out = UpAxis::kZ;
  else if (name == "y") *out = UpAxis::kY;
  else return false;
  return true;
}

namespace {
// A material's texture as BGR: embedded in the file (glb) or a file beside the mesh (obj).
int load_texture(const aiScene* scene, const aiMaterial* m, const std::string& mesh_file, TriangleMesh* out,
                 std::map<std::string, int>* cache) {
  aiString path;
  if (m->GetTexture(aiTextureType_BASE_COLOR, 0, &path) != AI_SUCCESS &&
      m->GetTexture(aiTextureType_DIFFUSE, 0, &path) != AI_SUCCESS)
    return -1;
  const std::string key = path.C_Str();
  if (auto it = cache->find(key); it != cache->end()) return it->second;
  cv::Mat image;
  if (const aiTexture* t = scene->GetEmbeddedTexture(path.C_Str())) {
    if (t->mHeight == 0) {  // compressed (png/jpg bytes)
      cv::Mat bytes(1, int(t->mWidth), CV_8UC1, const_cast<aiTexel*>(t->pcData));
      image = cv::imdecode(bytes, cv::IMREAD_COLOR);
    } else {  // raw ARGB8888 texels
      image.create(int(t->mHeight), int(t->mWidth), CV_8UC3);
      for (unsigned y = 0; y < t->mHeight; ++y)
        for (unsigned x = 0; x < t->mWidth; ++x) {
          const aiTexel& p = t->pcData[y * t->mWidth + x];
          image.at<cv::Vec3b>(int(y), int(x)) = {p.b, p.g, p.r};
        }
    }
  } else {
    const std::string file = (std::filesystem::path(mesh_file).parent_path() / key).string();
    image = cv::imread(file, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(mesh_file, "texture '" + key + "'", "cannot be read (looked for " + file + ")");
  }
  if (image.empty()) throw InputError(mesh_file, "texture '" + key + "'", "cannot be decoded");
  out->textures.push_back(image);
  out->texture_files.push_back(key);
  return (*cache)[key] = int(out->textures.size() - 1);
}
}  // namespace

TriangleMesh load_mesh(const std::string& file, UpAxis up) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file, "", "no such mesh file");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) throw InputError(file, "", std::string("assimp cannot read it: ") + importer.GetErrorString());
  TriangleMesh out;
  std::map<std::string, int> texture_cache;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    const aiMaterial* m = scene->mMaterials[i];
    Material mat;
    mat.name = m->GetName().C_Str();
    aiColor4D c(1, 1, 1, 1);
    if (aiGetMaterialColor(m, AI_MATKEY_BASE_COLOR, &c) != AI_SUCCESS) aiGetMaterialColor(m, AI_MATKEY_COLOR_DIFFUSE, &c);
    mat.rgb = {c.r, c.g, c.b};
    mat.texture = load_texture(scene, m, file, &out, &texture_cache);
    out.materials.push_back(mat);
  }
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* m = scene->mMeshes[mi];
    if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;  // points and lines are not surfaces
    const uint32_t base = uint32_t(out.vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiVector3D& p = m->mVertices[v];
      if (up == UpAxis::kY) out.vertices.push_back({p.x, -p.z, p.y});
      else out.vertices.push_back({p.x, p.y, p.z});
      if (m->HasTextureCoords(0)) out.uvs.push_back({m->mTextureCoords[0][v].x, m->mTextureCoords[0][v].y});
      else out.uvs.push_back({0, 0});
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      out.material_of.push_back(int(m->mMaterialIndex));
    }
  }
  if (out.triangles.empty()) throw InputError(file, "", "the mesh has no triangles");
  if (out.materials.empty()) out.materials.push_back(Material{"default", {0.7f, 0.7f, 0.7f}, -1});
  return out;
}

std::string find_scan_mesh(const std::string& dir, const std::string& scan) {
  namespace fs = std::filesystem;
  const char* exts[] = {".glb", ".gltf", ".obj", ".ply"};
  for (const char* e : exts) {
    for (const fs::path& p : {fs::path(dir) / scan / (scan + e), fs::path(dir) / (scan + e)})
      if (fs::is_regular_file(p)) return p.string();
  }
  std::vector<std::string> found;
  const fs::path sub = fs::path(dir) / scan;
  if (fs::is_directory(sub))
    for (auto& entry : fs::directory_iterator(sub))
      for (const char* e : exts)
        if (entry.is_regular_file() && entry.path().extension() == e) found.push_back(entry.path().string());
  if (found.size() == 1) return found[0];
  throw InputError(dir, scan, found.empty() ? "no mesh (looked for <scan>/<scan>.glb|gltf|obj|ply and <scan>.glb|...)"
                                             : "several meshes in " + sub.string() + "; name one with --mesh");
}

void write_obj(const std::string& obj_path, const TriangleMesh& mesh) {
  const std::filesystem::path obj(obj_path);
  const std::string mtl_name = obj.stem().string() + ".mtl";
  const std::filesystem::path dir = obj.parent_path();
  std::string text = "# navforge mesh: z up, metres\nmtllib " + mtl_name + "\n";
  char line[160];
  for (auto& v : mesh.vertices) {
    std::snprintf(line, sizeof line, "v %.5f %.5f %.5f\n", v[0], v[1], v[2]);
    text += line;
  }
  for (auto& t : mesh.uvs) {
    std::snprintf(line, sizeof line, "vt %.5f %.5f\n", t[0], t[1]);
    text += line;
  }
  // Faces grouped by material, in triangle order within a material.
  std::vector<std::vector<size_t>> by_material(mesh.materials.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) by_material[size_t(mesh.material_of[t])].push_back(t);
  for (size_t m = 0; m < by_material.size(); ++m) {
    if (by_material[m].empty()) continue;
    text += "usemtl " + mesh.materials[m].name + "\n";
    for (size_t t : by_material[m]) {
      const auto& tri = mesh.triangles[t];
      std::snprintf(line, sizeof line, "f %u/%u %u/%u %u/%u\n", tri[0] + 1, tri[0] + 1, tri[1] + 1, tri[1] + 1,
                    tri[2] + 1, tri[2] + 1);
      text += line;
    }
  }
  std::string mtl = "# navforge materials\n";
  for (auto& m : mesh.materials) {
    std::snprintf(line, sizeof line, "newmtl %s\nKa 0 0 0\nKd %.4f %.4f %.4f\nKs 0 0 0\nillum 1\n", m.name.c_str(),
                  m.rgb[0], m.rgb[1], m.rgb[2]);
    mtl += line;
    if (m.texture >= 0) mtl += "map_Kd " + mesh.texture_files[size_t(m.texture)] + "\n";
    mtl += "\n";
  }
  for (size_t i = 0; i < mesh.textures.size(); ++i) {
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", mesh.textures[i], png)) throw std::runtime_error("PNG encoding failed");
    write_file_atomic((dir / mesh.texture_files[i]).string(),
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }
  write_file_atomic((dir / mtl_name).string(), mtl);
  write_file_atomic(obj_path, text);
}

}  // namespace navforge
