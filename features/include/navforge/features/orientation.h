#pragma once
// The 128-d orientation feature of a view (docs/conventions.md): sin and cos of its heading relative
// to a reference heading and of its absolute elevation, each repeated 32 times.
#include <vector>

namespace navforge {

constexpr int kOrientationDim = 128;

enum class AngleLayout {
  kBlocked,      // [sin h x32, cos h x32, sin e x32, cos e x32]: Speaker-Follower, PREVALENT pre-training
  kInterleaved,  // [sin h, cos h, sin e, cos e] x32: EnvDrop, PREVALENT fine-tuning
};

void orientation_feature(double rel_heading, double elevation, AngleLayout layout, float* out);
// [36, 128]: every discretized view's feature, headings relative to reference_heading.
std::vector<float> view_orientation_features(double reference_heading, AngleLayout layout);

}  // namespace navforge
