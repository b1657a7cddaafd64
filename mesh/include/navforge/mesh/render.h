#pragma once
// Skyboxes rendered from a mesh by ray casting, in Matterport's layout and conventions
// (docs/featurize.md, docs/conventions.md), so `featurize` treats a rendered house exactly like a
// Matterport scan. Every face texel's ray leaves the camera position along the world direction
// w = −R·u of its cube direction u (R = the pose's rotation) and takes the colour of the first
// surface it hits, shaded by a fixed rule (docs/mesh.md):
//   colour = base · (ambient + (1 − ambient) · |n · light|)
// where base is the material's colour times its texture (bilinear, wrapping) and n the
// triangle's normal. Missed rays get the background colour.
//
// A mesh with a Lighting (lighting.h: the synthetic houses) is shaded instead by
//   colour = base · (Σ_rooms(p) [ambient·L + L·max(0, n·l)·vis(l)/(1 + (d/3 m)²)] + S·max(0, n·s)·vis(s))
// with n turned towards the camera, L, l, d each room light's colour, unit direction and distance
// from the hit point p (the lights whose box holds p; outside_ambient where none does), S and s
// the sun's colour and direction, and vis a shadow ray (1 when nothing lies between); missed rays
// see the sky: zenith to horizon by the ray's elevation above the horizon, ground below it.
#include <array>
#include <cstdint>

#include "navforge/mesh/lighting.h"
#include "navforge/mesh/raycast.h"
#include "navforge/views/skybox.h"

namespace navforge {

struct ShadeOptions {
  Vec3f light{0.35f, 0.55f, 0.7583f};  // unit; a sky light from above, turned so walls facing x and y differ
  float ambient = 0.45f;
  std::array<uint8_t, 3> background_bgr{0, 0, 0};
  const Lighting* lighting = nullptr;  // when set, the lit rule above
};

// The shaded BGR colour of the hit of the ray origin + t·dir (dir unit; background when it missed).
std::array<uint8_t, 3> shade(const RayScene& scene, const Vec3f& origin, const Vec3f& dir, const RayHit& hit,
                             const ShadeOptions& o = {});
// The base colour (material × texture, BGR 0..255, before lighting) at a hit.
std::array<float, 3> base_colour(const TriangleMesh& mesh, const RayHit& hit);

// The six faces (face_size² each, Matterport numbering) seen from the pose's position.
Skybox render_skybox(const RayScene& scene, const std::array<double, 16>& pose, int face_size,
                     const ShadeOptions& o = {});

}  // namespace navforge
