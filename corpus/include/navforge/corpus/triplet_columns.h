#pragma once
// The per-triplet columns, described once (docs/formats.md, "Triplet set"). Triplet shards and
// pre-training shards hold the same columns; the writer (TripletColumns), the shard views, the
// Triplet a reader returns and the step record make-triplets fills are all generated from this
// table, and a test checks docs/formats.md against it. A new column is one line here (plus the
// value make-triplets computes for it, and a bump of kTripletColumnsVersion below); it reaches
// the pre-training batch (PretrainBatch::triplets) with no further edit.
//
// X(name, C++ type, per_candidate, padding): per_candidate columns are [n, K] (candidate k is
// PREVALENT's candidate k + 1, `padding` past num_candidates), the others [n].
#include <cstdint>
#include <type_traits>

#define NAVFORGE_TRIPLET_COLUMNS(X)              \
  X(instruction, int32_t, false, 0)              \
  X(step, int16_t, false, 0)                     \
  X(num_steps, int16_t, false, 0)                \
  X(feature_index, int32_t, false, 0)            \
  X(heading, float, false, 0)                    \
  X(elevation, float, false, 0)                  \
  X(view_index, int8_t, false, 0)                \
  X(num_candidates, int16_t, false, 0)           \
  X(cand_feature_index, int32_t, true, -1)       \
  X(cand_view_index, int8_t, true, -1)           \
  X(cand_rel_heading, float, true, 0)            \
  X(cand_rel_elevation, float, true, 0)          \
  X(teacher_action, int16_t, false, 0)           \
  X(teacher_view, int8_t, false, 0)              \
  X(teacher_rel_heading, float, false, 0)        \
  X(teacher_rel_elevation, float, false, 0)

namespace navforge {

// The table's version. Triplet sets and pre-training shards both hold these columns, so both
// schemas' versions follow it (kTripletSchemaVersion, kPretrainSchemaVersion): bump it with any
// change to the table or to what a column means. Version 2: the agent model named in the
// manifest's "agent" sets each step's heading, view index and candidates.
constexpr int kTripletColumnsVersion = 2;

// One triplet as stored: a value per row column, a pointer to the K values of a candidate column.
// (What the columns mean: docs/formats.md; instruction is a row of the instruction table,
// feature_index a row of the feature store's keys(), teacher_action STOP = 0.)
template <class T, bool per_candidate>
using TripletField = std::conditional_t<per_candidate, const T*, T>;

struct Triplet {
#define NAVFORGE_TRIPLET_FIELD(name, type, per_candidate, padding) TripletField<type, per_candidate> name;
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_TRIPLET_FIELD)
#undef NAVFORGE_TRIPLET_FIELD
};

}  // namespace navforge
