#include "navforge/features/orientation.h"

#include <cmath>
#include <cstring>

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

void panorama_input(const float* stored, int dim, const float* orientation, float* out) {
  const size_t D = size_t(dim), F = D + kOrientationDim;
  for (size_t ix = 0; ix < size_t(kNumViews); ++ix) {
    if (D) std::memcpy(out + ix * F, stored + ix * D, D * sizeof(float));
    std::memcpy(out + ix * F + D, orientation + ix * kOrientationDim, kOrientationDim * sizeof(float));
  }
}

void view_input(const float* stored, int dim, int view_index, double rel_heading, double rel_elevation,
                AngleLayout layout, float* out) {
  const size_t D = size_t(dim);
  if (D) std::memcpy(out, stored + size_t(view_index) * D, D * sizeof(float));
  orientation_feature(rel_heading, rel_elevation, layout, out + D);
}

}  // namespace navforge
