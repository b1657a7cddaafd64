#pragma once
// A triplet set, read: PREVALENT's image-text-action triplets (docs/formats.md, "Triplet set"; PREVALENT pre-training
// data"), one per (instruction, step of its trajectory), in a triplet set (schema
// navforge.triplets, docs/formats.md):
//
//   <dir>/instructions.safetensors   one row per instruction: path_id, number within the path,
//                                    scan, start heading, distance, its first triplet and step
//                                    count, the text; plus the feature store's key table, so a
//                                    triplet's feature_index names a viewpoint without the store
//   <dir>/triplets-NNNNN.safetensors one row per triplet, fixed width (candidates padded to K)
//   <dir>/manifest.json
//
// Features are referenced by their row in the feature store's keys(), never copied.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "navforge/corpus/triplet_columns.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/shard.h"

namespace navforge {

class TripletColumns;  // navforge/corpus/columns.h: rows being assembled into shards

// The column table's version (navforge/corpus/triplet_columns.h). Version 2: steps follow the
// agent model named in the manifest's "agent" (MatterSim's discretized agent by default:
// headings, elevations and view indices are those of a view); version 1 sets were made with the
// continuous agent and are no longer read.
constexpr int kTripletSchemaVersion = kTripletColumnsVersion;
constexpr const char* kTripletSchema = "navforge.triplets";

// The instruction table and the viewpoint key table of a triplet or pre-training set.
class InstructionTable {
 public:
  explicit InstructionTable(const std::string& file);
  size_t size() const { return size_t(path_id_.size()); }
  int64_t path_id(size_t i) const { return path_id_[i]; }
  int number(size_t i) const { return number_[i]; }  // j of instr_id "<path_id>_<j>"
  std::string instr_id(size_t i) const { return instruction_id(path_id(i), size_t(number(i))); }
  const std::string& scan(size_t i) const { return scans_[size_t(scan_index_[i])]; }
  double heading(size_t i) const { return heading_[i]; }
  double distance(size_t i) const { return distance_[i]; }
  int64_t first_triplet(size_t i) const { return first_triplet_[i]; }
  int num_steps(size_t i) const { return num_steps_[i]; }
  std::string_view text(size_t i) const;
  const std::vector<std::string>& keys() const { return keys_; }  // the feature store's, in its order
  std::string viewpoint(int32_t feature_index) const;             // the key's part after "<scan>_"
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::unique_ptr<ShardReader> shard_;
  std::span<const int64_t> path_id_, first_triplet_, text_offsets_;
  std::span<const int32_t> number_, scan_index_, num_steps_;
  std::span<const double> heading_, distance_;
  std::span<const uint8_t> text_;
  std::vector<std::string> scans_, keys_;
};

// Writes an instruction table (make-triplets, and pretrain-shards copying it).
struct InstructionRows {
  std::vector<int64_t> path_id, first_triplet;
  std::vector<int32_t> number, scan_index, num_steps;
  std::vector<double> heading, distance;
  std::vector<int64_t> text_offsets{0};
  std::string text;
  std::vector<std::string> scans, keys;
};
void write_instruction_table(const std::string& file, const InstructionRows& rows, const std::string& schema);

// A triplet set opened for reading: shards mapped, triplets reached in O(1) by global index.
class TripletColumnsView;  // a shard's columns (src/columns.h)

class TripletSet {
 public:
  explicit TripletSet(const std::string& dir, bool verify_hashes = false);
  ~TripletSet();
  int64_t size() const { return data_->size(); }
  int max_candidates() const { return max_candidates_; }
  Triplet get(int64_t i) const;
  // Shard by shard, for passes that read every row in order (pretrain-shards' shuffle).
  size_t shard_count() const { return data_->shard_count(); }
  int64_t shard_start(size_t shard) const { return data_->shard_start(shard); }
  int64_t shard_records(size_t shard) const { return data_->shard_records(shard); }
  // Copies row `row` of a shard into row `to` of dst.
  void copy_to(size_t shard, int64_t row, TripletColumns& dst, int64_t to) const;
  const InstructionTable& instructions() const { return *instructions_; }
  const Manifest& manifest() const { return data_->manifest(); }
  const std::string& dir() const { return data_->dir(); }

 private:
  std::unique_ptr<DatasetReader> data_;  // the manifest, the mapped shards, the row index
  std::unique_ptr<InstructionTable> instructions_;
  std::vector<std::unique_ptr<TripletColumnsView>> views_;  // one per shard
  int max_candidates_ = 0;
};

}  // namespace navforge
