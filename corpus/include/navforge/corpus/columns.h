#pragma once
// Column buffers and shard views of the per-triplet columns shared by triplet shards and
// pre-training shards (docs/formats.md), all generated from NAVFORGE_TRIPLET_COLUMNS
// (navforge/corpus/triplet_columns.h): the same names, dtypes and meaning in both, so one
// writer and one view serve both.
#include <cstdint>
#include <span>
#include <vector>

#include "navforge/formats/shard.h"
#include "navforge/corpus/triplet_columns.h"

namespace navforge {

// One step of a trajectory as make-triplets builds it: a value per row column, the candidates'
// values in a vector per candidate column (num_candidates of them).
template <class T, bool per_candidate>
using StepField = std::conditional_t<per_candidate, std::vector<T>, T>;

struct StepRecord {
#define NAVFORGE_STEP_FIELD(name, type, per_candidate, padding) StepField<type, per_candidate> name{};
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_STEP_FIELD)
#undef NAVFORGE_STEP_FIELD
};

// Column buffers for n rows with K candidate slots, candidate slots filled with the padding.
class TripletColumns {
 public:
  TripletColumns(int64_t n, int K);
  // Row `row` := s (its candidate vectors hold at most K values).
  void set(int64_t row, const StepRecord& s);
  // Borrowed: the columns must outlive w.write().
  void add_to(ShardWriter& w) const;

  int64_t rows() const { return n_; }
  int k() const { return k_; }
  // The bytes one row of these columns takes with K candidate slots.
  static int64_t row_bytes(int K) {
    int64_t bytes = 0;
#define NAVFORGE_ROW_BYTES(name, type, per_candidate, padding) bytes += int64_t(sizeof(type)) * (per_candidate ? K : 1);
    NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_ROW_BYTES)
#undef NAVFORGE_ROW_BYTES
    return bytes;
  }

  int64_t n_;
  int k_;
#define NAVFORGE_COLUMN_BUFFER(name, type, per_candidate, padding) std::vector<type> name;
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_COLUMN_BUFFER)
#undef NAVFORGE_COLUMN_BUFFER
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
#define NAVFORGE_COLUMN_SPAN(name, type, per_candidate, padding) std::span<const type> name;
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_COLUMN_SPAN)
#undef NAVFORGE_COLUMN_SPAN
};

}  // namespace navforge
