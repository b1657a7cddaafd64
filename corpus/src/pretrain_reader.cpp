#include "navforge/corpus/pretrain_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "navforge/corpus/columns.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

namespace {
// The salts that keep the epoch orders and the masking apart from each other (and from
// pretrain-shards' global shuffle, 0x73687566) for one seed.
constexpr uint64_t kOrderSalt = 0x6f726472ull, kMaskSalt = 0x6d61736bull;
}  // namespace

// ---- tokenization ----------------------------------------------------------------------------

std::vector<std::string> split_sentences(std::string_view text) {
  std::vector<std::string> out;
  size_t start = 0, i = 0;
  auto flush = [&](size_t end) {
    size_t b = start, e = end;
    while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
    if (e > b) out.emplace_back(text.substr(b, e - b));
    start = end;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '.' || c == '!' || c == '?') {
      size_t j = i;
      while (j < text.size() && (text[j] == '.' || text[j] == '!' || text[j] == '?')) ++j;
      if (j == text.size() || std::isspace(static_cast<unsigned char>(text[j]))) flush(j);
      i = j;
    } else {
      ++i;
    }
  }
  flush(text.size());
  return out;
}

std::vector<int32_t> encode_instruction(const WordPiece& vocab, std::string_view text, bool split, int max_length,
                                        bool* truncated) {
  std::vector<int32_t> ids{vocab.cls_id()};
  if (split) {
    for (const std::string& s : split_sentences(text)) {
      for (int32_t id : vocab.encode(s)) ids.push_back(id);
      ids.push_back(vocab.sep_id());
    }
    if (ids.size() == 1) ids.push_back(vocab.sep_id());  // an empty instruction is [CLS] [SEP]
  } else {
    for (int32_t id : vocab.encode(text)) ids.push_back(id);
    ids.push_back(vocab.sep_id());
  }
  if (truncated) *truncated = false;
  if (max_length > 0) {
    if (int(ids.size()) > max_length) {
      ids.resize(size_t(max_length));
      ids.back() = vocab.sep_id();
      if (truncated) *truncated = true;
    }
    ids.resize(size_t(max_length), vocab.pad_id());
  }
  return ids;
}

// ---- the reader ------------------------------------------------------------------------------

struct PretrainReader::Shard {
  const ShardReader* reader = nullptr;  // data_'s
  std::unique_ptr<TripletColumnsView> view;
  const uint16_t* ids16 = nullptr;
  const int32_t* ids32 = nullptr;
  const int16_t* num_tokens = nullptr;
};

PretrainReader::~PretrainReader() = default;

PretrainReader::PretrainReader(const std::string& dir, const std::string& feature_store, ReaderOptions options,
                               bool verify_hashes)
    : data_(std::make_unique<DatasetReader>(
          dir, DatasetKind{kPretrainSchema, kPretrainSchemaVersion, kPretrainSchemaVersion, "a set of pre-training shards"},
          verify_hashes)),
      options_(options) {
  const std::string& mpath = data_->manifest_path();
  std::string token_dtype;
  try {
    const nlohmann::json extra = data_->manifest().extra;
    RecordReader r(mpath, "extra", extra);
    length_ = int(r.integer_in("max_length", 1, 1 << 16));
    max_candidates_ = int(r.integer_in("max_candidates", 1, 1 << 16));
    token_dtype = r.string("token_dtype");
    vocab_size_ = r.integer_in("vocab_size", 1, INT32_MAX);
    RecordReader sp(mpath, "extra.special_ids", r.field("special_ids"));
    for (const char* k : {"pad", "unk", "cls", "sep", "mask"}) special_ids_.push_back(int32_t(sp.integer_in(k, 0, vocab_size_ - 1)));
    mask_id_ = special_ids_.back();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(mpath, "extra", std::string("incomplete description of the shards: ") + e.what());
  }
  if (options_.masking.probability < 0 || options_.masking.probability > 1)
    throw OptionError("mask_probability", "must be in [0, 1]");
  instructions_ = std::make_unique<InstructionTable>(data_->file("instructions.safetensors"));
  for (size_t k = 0; k < data_->shard_count(); ++k) {
    const int64_t records = data_->shard_records(k);
    auto s = std::make_unique<Shard>();
    s->reader = &data_->shard(k);
    s->view = std::make_unique<TripletColumnsView>(*s->reader, records, max_candidates_);
    const TensorView& ids = s->reader->tensor("input_ids");
    const TensorView& nt = s->reader->tensor("num_tokens");
    if (ids.shape != std::vector<int64_t>{records, length_} || nt.shape != std::vector<int64_t>{records} ||
        nt.dtype != DType::I16 || std::string(dtype_name(ids.dtype)) != token_dtype)
      throw InputError(s->reader->path(), "input_ids", "shape or dtype disagrees with the manifest");
    if (ids.dtype == DType::U16) s->ids16 = ids.as<uint16_t>().data();
    else s->ids32 = ids.as<int32_t>().data();
    s->num_tokens = nt.as<int16_t>().data();
    shards_.push_back(std::move(s));
  }
  if (!feature_store.empty()) {
    store_ = std::make_unique<FeatureStore>(feature_store);
    store_->require_panoramas("pre-training");
    // Rows are referenced by position: the store must be the one the triplets were made with.
    if (store_->keys() != instructions_->keys())
      throw InputError(feature_store, "", "its viewpoints are not those the triplets were made with (" +
                                              std::to_string(store_->size()) + " keys vs " +
                                              std::to_string(instructions_->keys().size()) + ")");
  }
}

std::pair<size_t, int64_t> PretrainReader::locate(int64_t i) const {
  return data_->locate(i);
}

Triplet PretrainReader::triplet(int64_t i) const {
  auto [s, r] = locate(i);
  return shards_[s]->view->get(r);
}

int PretrainReader::num_tokens(int64_t i) const {
  auto [s, r] = locate(i);
  return shards_[s]->num_tokens[r];
}

void PretrainReader::tokens(int64_t i, int32_t* out) const {
  auto [s, r] = locate(i);
  const Shard& sh = *shards_[s];
  for (int j = 0; j < length_; ++j)
    out[j] = sh.ids16 ? int32_t(sh.ids16[size_t(r) * size_t(length_) + size_t(j)])
                      : sh.ids32[size_t(r) * size_t(length_) + size_t(j)];
}

std::vector<int64_t> PretrainReader::epoch_order(int epoch) const {
  std::vector<int64_t> order(static_cast<size_t>(data_->size()));
  std::iota(order.begin(), order.end(), 0);
  if (!options_.shuffle_epochs || epoch == 0) return order;
  // Shards in the order of their keys, and each shard's rows in the order of theirs (ties by
  // index): one shard at a time, so reads stay local.
  const uint64_t epoch_key = hash_combine(hash_combine(options_.masking.seed, kOrderSalt), uint64_t(epoch));
  auto sorted = [](size_t n, auto&& key_of) {
    std::vector<std::pair<uint64_t, size_t>> keyed(n);
    for (size_t i = 0; i < n; ++i) keyed[i] = {key_of(i), i};
    std::sort(keyed.begin(), keyed.end());
    return keyed;
  };
  size_t at = 0;
  for (auto [shard_key, s] : sorted(shards_.size(), [&](size_t s) { return hash_combine(epoch_key, s); })) {
    const int64_t rows = data_->shard_records(s);
    const uint64_t key = shard_key;  // a structured binding cannot be captured before C++20 in clang 14
    for (auto [k, r] : sorted(size_t(rows), [&](size_t r) { return hash_combine(key, r); }))
      order[at++] = data_->shard_start(s) + int64_t(r);
  }
  return order;
}

void PretrainReader::batch(const std::vector<int64_t>& order, int epoch, int64_t b, int batch_size,
                           PretrainBatch* out) const {
  const int64_t begin = b * batch_size;
  if (batch_size < 1 || begin < 0 || begin >= int64_t(order.size())) throw std::out_of_range("batch index");
  const int64_t n = std::min<int64_t>(batch_size, int64_t(order.size()) - begin);
  assemble(order.data() + begin, size_t(n), epoch, out);
}

void PretrainReader::assemble(const int64_t* samples, size_t n, int epoch, PretrainBatch* out) const {
  const size_t L = size_t(length_);
  const int D = store_ ? store_->info().dim : 0;
  const size_t F = store_ ? size_t(D + kOrientationDim) : 0;
  out->size = int64_t(n);
  out->length = int64_t(L);
  out->feature_dim = int64_t(F);
  out->sample.assign(samples, samples + n);
  out->input_ids.resize(n * L);
  out->mlm_labels.resize(n * L);
  out->attention_mask.resize(n * L);
  out->teacher_action.resize(n);
  out->teacher_view.resize(n);
  const size_t K = size_t(max_candidates_);
  out->max_candidates = int64_t(K);
  out->candidate_view.resize(n * K);
  out->candidate_angles.resize(n * K * 4);
  out->visual.resize(n * size_t(kNumViews) * F);
  out->triplets = TripletColumns(int64_t(n), int(K));
  const uint64_t mask_seed = hash_combine(hash_combine(options_.masking.seed, kMaskSalt), uint64_t(epoch));
  parallel_for(n, options_.threads, [&](size_t b) {
    const int64_t i = samples[b];
    std::vector<int32_t> ids(L);
    tokens(i, ids.data());
    const int len = num_tokens(i);
    // Per token j: three draws splitmix64(base + 3j + k), k = 0 (masked?), 1 (how), 2 (random id).
    const uint64_t base = hash_combine(mask_seed, uint64_t(i));
    for (size_t j = 0; j < L; ++j) {
      int64_t id = ids[j], label = -1;
      const bool special = std::find(special_ids_.begin(), special_ids_.end(), ids[j]) != special_ids_.end();
      if (int(j) < len && !special && unit_double(splitmix64(base + 3 * j)) < options_.masking.probability) {
        label = id;
        const uint64_t how = splitmix64(base + 3 * j + 1) % 10;
        if (how < 8) id = mask_id_;
        else if (how == 8) id = int64_t(splitmix64(base + 3 * j + 2) % uint64_t(vocab_size_));
      }
      out->input_ids[b * L + j] = id;
      out->mlm_labels[b * L + j] = label;
      out->attention_mask[b * L + j] = int(j) < len ? 1 : 0;
    }
    const auto [shard, row] = locate(i);
    const TripletColumnsView& columns = *shards_[shard]->view;
    columns.copy_to(row, out->triplets, int64_t(b));
    const Triplet t = columns.get(row);
    out->teacher_action[b] = t.teacher_action;
    out->teacher_view[b] = t.teacher_view;
    for (size_t k = 0; k < K; ++k) {
      const bool real = int(k) < t.num_candidates;
      float* angles = &out->candidate_angles[(b * K + k) * 4];
      out->candidate_view[b * K + k] = real ? t.cand_view_index[k] : -1;
      angles[0] = real ? std::sin(t.cand_rel_heading[k]) : 0.f;
      angles[1] = real ? std::cos(t.cand_rel_heading[k]) : 0.f;
      angles[2] = real ? std::sin(t.cand_rel_elevation[k]) : 0.f;
      angles[3] = real ? std::cos(t.cand_rel_elevation[k]) : 0.f;
    }
    if (!store_) return;
    // [36, D] from the store, then each view's orientation relative to the step's heading.
    std::vector<float> stored(size_t(kNumViews) * size_t(D));
    store_->get(size_t(t.feature_index), stored.data());
    panorama_input(stored.data(), int(D), view_orientation_features(double(t.heading), options_.layout).data(),
                   &out->visual[b * size_t(kNumViews) * F]);
  });
}

}  // namespace navforge
