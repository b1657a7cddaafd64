#pragma once
// Skyboxes rendered from a mesh by ray casting, in Matterport's layout and conventions
// (docs/featurize.md, docs/conventions.md), so `featurize` treats a rendered house exactly like a
// Matterport scan. Every face texel's ray leaves the camera position along the world direction
// w = −R·u of its cube direction u (R = the pose's rotation) and takes the colour of the first
// surface it hits, shaded by a fixed rule (docs/mesh.md):
//   colour = base · (ambient + (1 − ambient) · |n · light|)
// where base is the material's colour times its texture (bilinear, wrapping) and n the
// triangle's normal. Missed rays get the background colour.
#include <array>
#include <cstdint>

#include "navforge/mesh/raycast.h"
#include "navforge/views/skybox.h"

namespace navforge {

struct ShadeOptions {
  Vec3f light{0.35f, 0.55f, 0.7583f};  // unit; a sky light from above, turned so walls facing x and y differ
  float ambient = 0.45f;
  std::array<uint8_t, 3> background_bgr{0, 0, 0};
};

// The shaded BGR colour of a hit (background when it missed).
std::array<uint8_t, 3> shade(const TriangleMesh& mesh, const RayHit& hit, const ShadeOptions& o = {});
// The base colour (material × texture, BGR 0..255, before lighting) at a hit.
std::array<float, 3> base_colour(const TriangleMesh& mesh, const RayHit& hit);

// The six faces (face_size² each, Matterport numbering) seen from the pose's position.
Skybox render_skybox(const RayScene& scene, const std::array<double, 16>& pose, int face_size,
                     const ShadeOptions& o = {});

}  // namespace navforge
