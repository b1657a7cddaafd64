#pragma once
// The per-triplet columns shared by triplet shards and pre-training shards (docs/formats.md):
// the same names, dtypes and meaning in both, so one writer and one view serve both.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"
#include "navforge/pipeline/triplets.h"

namespace navforge {

// One step of a trajectory, before it is attached to an instruction.
struct StepRecord {
  int16_t step = 0, num_steps = 0;
  int32_t feature_index = -1;
  int8_t view_index = 0;
  float heading = 0, elevation = 0;
  int16_t teacher_action = 0;
  int8_t teacher_view = -1;
  float teacher_rel_heading = 0, teacher_rel_elevation = 0;
  std::vector<int32_t> cand_feature_index;  // the navigable neighbours, sorted as candidates 1..n
  std::vector<int8_t> cand_view_index;
  std::vector<float> cand_rel_heading, cand_rel_elevation;
};

// Column buffers for n rows with K candidate slots.
class TripletColumns {
 public:
  TripletColumns(int64_t n, int K)
      : n_(n), k_(K), instruction(size_t(n)), feature_index(size_t(n)), step(size_t(n)), num_steps(size_t(n)),
        num_candidates(size_t(n)), teacher_action(size_t(n)), view_index(size_t(n)), teacher_view(size_t(n)),
        heading(size_t(n)), elevation(size_t(n)), teacher_rel_heading(size_t(n)), teacher_rel_elevation(size_t(n)),
        cand_feature_index(size_t(n * K), -1), cand_view_index(size_t(n * K), -1), cand_rel_heading(size_t(n * K), 0.f),
        cand_rel_elevation(size_t(n * K), 0.f) {}

  void set(int64_t row, int32_t instruction_row, const StepRecord& s) {
    const size_t r = size_t(row);
    instruction[r] = instruction_row;
    step[r] = s.step;
    num_steps[r] = s.num_steps;
    feature_index[r] = s.feature_index;
    view_index[r] = s.view_index;
    heading[r] = s.heading;
    elevation[r] = s.elevation;
    teacher_action[r] = s.teacher_action;
    teacher_view[r] = s.teacher_view;
    teacher_rel_heading[r] = s.teacher_rel_heading;
    teacher_rel_elevation[r] = s.teacher_rel_elevation;
    num_candidates[r] = int16_t(s.cand_feature_index.size());
    for (size_t k = 0; k < s.cand_feature_index.size(); ++k) {
      const size_t c = r * size_t(k_) + k;
      cand_feature_index[c] = s.cand_feature_index[k];
      cand_view_index[c] = s.cand_view_index[k];
      cand_rel_heading[c] = s.cand_rel_heading[k];
      cand_rel_elevation[c] = s.cand_rel_elevation[k];
    }
  }
  // Borrowed: the columns must outlive w.write().
  void add_to(ShardWriter& w) const;

  int64_t rows() const { return n_; }
  int k() const { return k_; }

  int64_t n_;
  int k_;
  std::vector<int32_t> instruction, feature_index;
  std::vector<int16_t> step, num_steps, num_candidates, teacher_action;
  std::vector<int8_t> view_index, teacher_view;
  std::vector<float> heading, elevation, teacher_rel_heading, teacher_rel_elevation;
  std::vector<int32_t> cand_feature_index;
  std::vector<int8_t> cand_view_index;
  std::vector<float> cand_rel_heading, cand_rel_elevation;
};

// The same columns as mapped from a shard, checked for names, dtypes and shapes.
class TripletColumnsView {
 public:
  TripletColumnsView(const ShardReader& r, int64_t rows, int K);
  Triplet get(int64_t row) const;
  // Copies row `row` into dst's row `to`.
  void copy_to(int64_t row, TripletColumns& dst, int64_t to) const;

 private:
  int k_;
  std::span<const int32_t> instruction_, feature_index_, cand_feature_index_;
  std::span<const int16_t> step_, num_steps_, num_candidates_, teacher_action_;
  std::span<const int8_t> view_index_, teacher_view_, cand_view_index_;
  std::span<const float> heading_, elevation_, teacher_rel_heading_, teacher_rel_elevation_, cand_rel_heading_,
      cand_rel_elevation_;
};

}  // namespace navforge
