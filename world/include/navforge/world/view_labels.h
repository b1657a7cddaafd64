#pragma once
// What each of a viewpoint's 36 MatterSim views shows, from the labels the generator knows:
// found by casting rays from the camera through the view (MatterSim's pinhole: heading from +y,
// right positive, elevation up; vertical field of view vfov, aspect width/height) into the house
// mesh, each hit named by its triangle's material (room<r>_..., object<j>_...; house.h).
// train-backbone learns them; they are also what a linear probe of a feature store predicts.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/mesh/raycast.h"
#include "navforge/world/house.h"

namespace navforge {

struct ViewLabels {
  int room_type = -1;     // view_room_types() index of the room the view's centre ray lands in
  int wall_pattern = -1;  // view_wall_patterns() index when that ray meets a room's wall, else -1
  std::vector<uint8_t> categories;  // multi-hot over view_categories(): what any of the grid's rays meets
};

const std::vector<std::string>& view_room_types();     // the generator's 14 room types
const std::vector<std::string>& view_wall_patterns();  // its 7 wall patterns
const std::vector<std::string>& view_categories();     // its object categories (furniture and decor)

class ViewLabeller {
 public:
  // The house and the mesh written from it (house_mesh: the material names carry the labels).
  ViewLabeller(const House& house, const TriangleMesh& mesh);
  // The 36 views' labels from the camera pose (Matterport's 4×4, row-major), `grid` × `grid`
  // rays a view for the categories.
  std::vector<ViewLabels> label(const std::array<double, 16>& pose, double vfov_deg = 60, double aspect = 4.0 / 3,
                                int grid = 8) const;

 private:
  const House& house_;
  const TriangleMesh& mesh_;
  RayScene scene_;
  std::vector<int> material_room_, material_object_;  // per material: room / object index, -1 none
  std::vector<int> object_category_;                   // per object: view_categories() index
};

}  // namespace navforge
