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

// The visual input every model stage feeds its network (the speaker, the follower, PREVALENT):
// a view is its `dim` stored features followed by its 128-d orientation, so a panorama is
// [36, dim + 128]. dim may be 0 (orientation only: a blind model, or no feature store).
//
// out := the 36 views of a panorama: stored [36, dim] beside orientation [36, 128].
void panorama_input(const float* stored, int dim, const float* orientation, float* out);
// out := one view of it as a candidate or an action sees it: stored view `view_index`'s features,
// then the orientation of (rel_heading, rel_elevation).
void view_input(const float* stored, int dim, int view_index, double rel_heading, double rel_elevation,
                AngleLayout layout, float* out);

}  // namespace navforge
