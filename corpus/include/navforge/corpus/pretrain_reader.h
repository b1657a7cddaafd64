#pragma once
// The pre-training shards, read, and the tokenizer rule they are written with (docs/formats.md, schema navforge.pretrain).
//
// The shards hold every triplet of a triplet set in one seeded global order, each row carrying
// its instruction's BERT WordPiece ids ([CLS] s1 [SEP] s2 [SEP] ..., sentences split, padded
// with [PAD] to a fixed length) beside the triplet's columns. Masking is not in the shards: the
// reader masks at load time, seeded by (seed, epoch, sample), so one set of shards serves every
// epoch and any reader (this one, the Python package in python/navforge_data) masks alike.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "navforge/corpus/columns.h"
#include "navforge/corpus/triplet_set.h"
#include "navforge/features/feature_store.h"
#include "navforge/features/orientation.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/tokenizer.h"

namespace navforge {

// The shards carry the triplet columns, so their version is the column table's
// (navforge/corpus/triplet_columns.h) plus the revisions of their own tensors (input_ids,
// num_tokens) and of the masking rule: none yet. Version 2: the triplets' agent model sets each
// step's heading, view index and candidates, and so the orientation features read from them.
constexpr int kPretrainOwnRevisions = 0;
constexpr int kPretrainSchemaVersion = kTripletColumnsVersion + kPretrainOwnRevisions;
constexpr const char* kPretrainSchema = "navforge.pretrain";

// "Walk past the bed. Turn left!" -> {"Walk past the bed.", "Turn left!"}: a sentence ends at a
// run of . ! ? followed by whitespace or the end (so "2.5 metres" stays whole).
std::vector<std::string> split_sentences(std::string_view text);
// [CLS] s1 [SEP] s2 [SEP] ... (split_sentences) or [CLS] text [SEP]. With max_length > 0, cut to
// max_length keeping a final [SEP] (*truncated set) and padded with [PAD] to max_length.
std::vector<int32_t> encode_instruction(const WordPiece& vocab, std::string_view text, bool split_sentences,
                                        int max_length, bool* truncated = nullptr);

// The masking every reader applies (docs/formats.md gives it exactly, for other languages).
struct MaskingOptions {
  uint64_t seed = 0;
  double probability = 0.15;  // of each non-special token
};

struct PretrainBatch {
  int64_t size = 0, length = 0, views = 36, feature_dim = 0;  // feature_dim = D + 128 (0 without a store)
  std::vector<int64_t> sample;                                // [B]: global record index
  std::vector<int64_t> input_ids, mlm_labels, attention_mask;  // [B, L]; labels -1 where not masked
  std::vector<float> visual;                                  // [B, 36, D + 128]
  std::vector<int64_t> teacher_action, teacher_view;          // [B]: candidate index (STOP 0), view (STOP -1)
  int64_t max_candidates = 0;                                 // K, the set's
  std::vector<int64_t> candidate_view;                        // [B, K]: cand_view_index, -1 past the last
  std::vector<float> candidate_angles;                        // [B, K, 4]: sin, cos of cand_rel_heading, _elevation
  // Every triplet column of the batch's records as stored, [B] or [B, K] (padding past
  // num_candidates): a column added to the table arrives here with no edit.
  TripletColumns triplets{0, 0};
};

struct ReaderOptions {
  MaskingOptions masking;
  AngleLayout layout = AngleLayout::kBlocked;  // PREVALENT pre-training's orientation layout
  bool shuffle_epochs = false;  // epoch e > 0 visits shards, and rows within each, in a seeded order
  int threads = 1;
};

class PretrainReader {
 public:
  // feature_store "" reads tokens and actions only (visual left empty).
  PretrainReader(const std::string& dir, const std::string& feature_store, ReaderOptions options,
                 bool verify_hashes = false);
  ~PretrainReader();
  int64_t size() const { return data_->size(); }
  int max_length() const { return length_; }
  int max_candidates() const { return max_candidates_; }
  const InstructionTable& instructions() const { return *instructions_; }
  const Manifest& manifest() const { return data_->manifest(); }

  // Random access: the triplet and the (unmasked) token ids of record i.
  Triplet triplet(int64_t i) const;
  int num_tokens(int64_t i) const;
  void tokens(int64_t i, int32_t* out) const;  // max_length() ids

  // The records of epoch e in the order they are visited.
  std::vector<int64_t> epoch_order(int epoch) const;
  // Batch b of an epoch order (the last batch may be short).
  void batch(const std::vector<int64_t>& order, int epoch, int64_t b, int batch_size, PretrainBatch* out) const;
  // A batch of the given records, masked for epoch e.
  void assemble(const int64_t* samples, size_t n, int epoch, PretrainBatch* out) const;

 private:
  struct Shard;
  std::pair<size_t, int64_t> locate(int64_t i) const;
  std::unique_ptr<DatasetReader> data_;  // the manifest, the mapped shards, the row index
  ReaderOptions options_;
  std::unique_ptr<InstructionTable> instructions_;
  std::unique_ptr<FeatureStore> store_;
  std::vector<std::unique_ptr<Shard>> shards_;  // the columns of data_'s shards
  int length_ = 0, max_candidates_ = 0;
  int64_t vocab_size_ = 0;
  int32_t mask_id_ = 0;
  std::vector<int32_t> special_ids_;
};

}  // namespace navforge
