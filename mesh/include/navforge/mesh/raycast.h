#pragma once
// Ray casting against a triangle mesh with Embree 3: closest hits for rendering, occlusion
// tests for visibility. One RayScene is built per mesh and shared by threads (Embree's
// queries are thread-safe). A hit depends only on the ray and the triangles, not on how the
// BVH was built, so results are the same whatever the thread count.
#include <array>
#include <limits>
#include <memory>

#include "navforge/mesh/mesh.h"

namespace navforge {

struct RayHit {
  float t = std::numeric_limits<float>::infinity();  // distance along the (unit) direction; inf: missed
  int triangle = -1;
  float u = 0, v = 0;  // barycentrics: point = (1 − u − v)·a + u·b + v·c
  bool hit() const { return triangle >= 0; }
};

class RayScene {
 public:
  explicit RayScene(const TriangleMesh& mesh);  // keeps a reference: the mesh must outlive the scene
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  const TriangleMesh& mesh() const { return mesh_; }
  // The closest hit of origin + t·direction with t in [tnear, tfar]; direction need not be unit
  // (t is then in its units).
  RayHit intersect(const Vec3f& origin, const Vec3f& direction, float tnear = 0,
                   float tfar = std::numeric_limits<float>::infinity()) const;
  // Whether anything lies on the segment origin + t·direction, t in [tnear, tfar].
  bool occluded(const Vec3f& origin, const Vec3f& direction, float tnear, float tfar) const;
  // Free line of sight between two points (both ends excluded by `margin` metres).
  bool line_of_sight(const Vec3f& a, const Vec3f& b, float margin = 0.01f) const;

 private:
  struct Impl;
  const TriangleMesh& mesh_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navforge
