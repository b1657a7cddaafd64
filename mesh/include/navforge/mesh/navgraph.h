#pragma once
// Navigation graphs from any mesh, written as Matterport connectivity (docs/formats.md), so
// `sample-paths` and every later stage use them unchanged. The steps (docs/mesh.md):
//  1. floor points: on a `grid` in x and y, rays cast straight down find every up-facing
//     surface with |n_z| ≥ min_floor_normal (several per column in a house with floors above);
//  2. free points: head-room above, and no surface within `clearance` around the body at three
//     heights (knee, waist, camera);
//     free points joined to their grid neighbours (floor steps up to max_step) form regions;
//     those under `min_region_area` (the tops of beds, sofas, tables) are left out;
//  3. viewpoints: a seeded Poisson-disk choice of free points at least `min_spacing` apart;
//  4. edges: pairs whose cameras are at most `max_edge` apart with a free line of sight at
//     camera height and at knee height, and floor under the whole segment (no holes, no steps
//     higher than max_step: nobody climbs onto a sofa, stairs are fine);
//  5. bridges: where a free point not chosen would join two components, or two viewpoints
//     whose way through the graph is more than `bridge_detour` times longer than through it
//     (a doorway between rooms whose viewpoints are too far apart), it becomes a viewpoint too
//     (at least min_spacing / 2 from the others);
//  6. components with fewer than `min_component` viewpoints are dropped (tables, beds, roofs);
//  7. `visible`: line of sight at camera height within `max_visible`; `unobstructed`: the edges.
// Deterministic for a seed, whatever the thread count.
#include <cstdint>
#include <string>

#include "navforge/formats/connectivity.h"
#include "navforge/mesh/raycast.h"

namespace navforge {

struct GraphOptions {
  double grid = 0.25;
  double min_spacing = 1.5;
  double max_edge = 3.0;
  double camera_height = 1.5;
  double knee_height = 0.4;
  double headroom = 1.9;
  double clearance = 0.3;
  double min_floor_normal = 0.9;
  double max_climb = 0.4;  // the floor under an edge stays within this of the straight line between its ends
  double max_step = 0.3;   // and rises or falls at most this between samples 25 cm apart
  double bridge_detour = 2.0;  // a bridge also where the graph's way round is this many times longer
  double max_visible = 12;
  double min_region_area = 5.0;  // m²: smaller free regions (furniture tops) get no viewpoints
  int min_component = 4;
  uint64_t seed = 0;
  int threads = 1;
};

struct GraphReport {
  size_t floor_points = 0, free_points = 0, walkable_points = 0;
  size_t viewpoints = 0, bridges = 0, dropped = 0, components = 0, edges = 0;
  double mean_edge_length = 0;
  double seconds = 0;
};

// InputError (naming the scan) when no viewpoint survives.
Connectivity build_graph(const RayScene& scene, const std::string& scan, const GraphOptions& o,
                         GraphReport* report = nullptr);

// The floor point a viewpoint stands on: its camera position minus its height.
Vec3f floor_point(const Viewpoint& v);

}  // namespace navforge
