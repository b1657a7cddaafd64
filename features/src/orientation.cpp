#include "navforge/features/orientation.h"

#include <cmath>

#include "navforge/sampler/geometry.h"

namespace navforge {

void orientation_feature(double rel_heading, double elevation, AngleLayout layout, float* out) {
  const float v[4] = {float(std::sin(rel_heading)), float(std::cos(rel_heading)), float(std::sin(elevation)),
                      float(std::cos(elevation))};
  for (int k = 0; k < 4; ++k)
    for (int r = 0; r < 32; ++r) {
      int i = layout == AngleLayout::kBlocked ? k * 32 + r : r * 4 + k;
      out[i] = v[k];
    }
}

std::vector<float> view_orientation_features(double reference_heading, AngleLayout layout) {
  std::vector<float> out(size_t(kNumViews) * kOrientationDim);
  for (int ix = 0; ix < kNumViews; ++ix)
    orientation_feature(view_heading(ix) - reference_heading, view_elevation(ix), layout,
                        out.data() + size_t(ix) * kOrientationDim);
  return out;
}

}  // namespace navforge
