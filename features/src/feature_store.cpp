#include "navforge/features/feature_store.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "navforge/formats/dataset.h"
#include "navforge/formats/error.h"
#include "navforge/formats/half.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/sharded_output.h"
#include "navforge/formats/version.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
const char* kSchema = "navforge.features";

void check_info(const FeatureStoreInfo& info) {
  if (info.views <= 0 || info.dim <= 0) throw InputError("", "options", "feature views and dim must be positive");
  if (info.dtype != DType::F32 && info.dtype != DType::F16)
    throw InputError("", "options", "a feature store holds F32 or F16");
  if (info.logits < 0) throw InputError("", "options", "the number of logits cannot be negative");
}
}  // namespace

std::string feature_shard_name(size_t i) { return numbered_shard_name("features", i); }

std::string shard_key(const TensorView& keys, int64_t row) {
  const char* p = reinterpret_cast<const char*>(keys.row(row));
  return std::string(p, strnlen(p, size_t(keys.shape[1])));
}

FeatureShardBuffer::FeatureShardBuffer(const FeatureStoreInfo& info, size_t capacity_records)
    : info_(info),
      capacity_(capacity_records),
      record_bytes_(size_t(info.views) * size_t(info.dim) * dtype_size(info.dtype)),
      logits_record_bytes_(size_t(info.views) * size_t(info.logits) * dtype_size(info.dtype)),
      data_(new unsigned char[capacity_records * record_bytes_]),  // uninitialised on purpose
      logits_(new unsigned char[capacity_records * logits_record_bytes_]) {}

namespace {
void encode_floats(const float* in, size_t count, DType dtype, unsigned char* at) {
  if (dtype == DType::F32) std::memcpy(at, in, count * 4);
  else float_to_half(in, reinterpret_cast<uint16_t*>(at), count);
}
// The reverse, for the readers: count values stored as dtype at `at`, as floats.
void decode_floats(const unsigned char* at, size_t count, DType dtype, float* out) {
  if (dtype == DType::F32) std::memcpy(out, at, count * 4);
  else half_to_float(reinterpret_cast<const uint16_t*>(at), out, count);
}
}  // namespace

void FeatureShardBuffer::add(const float* features, const float* logits) {
  if (records_ == capacity_) throw std::logic_error("feature shard buffer is full");
  if ((info_.logits > 0) != (logits != nullptr)) throw std::logic_error("feature shard: logits given to a store without them, or missing");
  encode_floats(features, size_t(info_.views) * size_t(info_.dim), info_.dtype, data_.get() + records_ * record_bytes_);
  if (logits)
    encode_floats(logits, size_t(info_.views) * size_t(info_.logits), info_.dtype,
                  logits_.get() + records_ * logits_record_bytes_);
  ++records_;
}

void write_feature_shard(const std::string& path, const FeatureStoreInfo& info, const std::vector<std::string>& keys,
                         const FeatureShardBuffer& data, const std::map<std::string, std::string>& metadata) {
  if (data.records() != keys.size()) throw std::logic_error("feature shard: keys and records disagree");
  size_t width = 0;
  for (auto& k : keys) width = std::max(width, k.size());
  std::vector<uint8_t> key_bytes(keys.size() * width, 0);
  for (size_t i = 0; i < keys.size(); ++i) std::memcpy(key_bytes.data() + i * width, keys[i].data(), keys[i].size());
  ShardWriter w;
  const int64_t n = int64_t(keys.size());
  w.add_borrowed("features", info.dtype, {n, info.views, info.dim}, data.data(), data.bytes());
  if (info.logits > 0) w.add_borrowed("logits", info.dtype, {n, info.views, info.logits}, data.logits_data(), data.logits_bytes());
  w.add("keys", {n, int64_t(width)}, key_bytes);
  for (auto& [k, v] : metadata) w.set_metadata(k, v);
  w.set_metadata("schema", kSchema);
  w.set_metadata("schema_version", std::to_string(kFeatureStoreSchemaVersion));
  w.write(path);
}

void write_feature_manifest(const std::string& dir, const FeatureStoreInfo& info, const std::vector<ShardEntry>& shards,
                            Provenance provenance, const nlohmann::ordered_json& extra) {
  Manifest m;
  m.schema = kSchema;
  m.schema_version = kFeatureStoreSchemaVersion;
  m.shards = shards;
  m.provenance = std::move(provenance);
  if (m.provenance.version.empty()) m.provenance.version = NAVFORGE_VERSION;
  m.extra["views"] = info.views;
  m.extra["dim"] = info.dim;
  m.extra["dtype"] = dtype_name(info.dtype);
  m.extra["image_w"] = info.image_w;
  m.extra["image_h"] = info.image_h;
  m.extra["vfov"] = info.vfov;
  m.extra["model"] = info.model;
  if (info.logits > 0) m.extra["logits"] = info.logits;
  m.extra["skipped"] = nlohmann::ordered_json::array();
  for (auto& [k, v] : extra.items()) m.extra[k] = v;
  write_manifest(dir, m);
}

FeatureStoreWriter::FeatureStoreWriter(std::string dir, FeatureStoreInfo info, int64_t records_per_shard)
    : out_(std::move(dir), /*run: an import does not resume*/ ""), info_(std::move(info)),
      per_shard_(records_per_shard), data_((check_info(info_), info_), per_shard_ > 0 ? size_t(per_shard_) : 1) {
  if (per_shard_ <= 0) throw InputError("", "options", "records per shard must be positive");
  out_.prepare();
}

FeatureStoreWriter::~FeatureStoreWriter() {
  if (!finished_) out_.abandon();
}

void FeatureStoreWriter::add(const std::string& scan, const std::string& viewpoint, const float* features,
                             const float* logits) {
  // Keys split back into (scan, viewpoint) at their first '_' (TSV export), as HAMT/DUET keys do.
  if (!valid_scan_id(scan))
    throw InputError(out_.dir(), feature_key(scan, viewpoint), "a scan id must be non-empty and without '_'");
  std::string key = feature_key(scan, viewpoint);
  if (!seen_.insert(key).second) throw InputError(out_.dir(), key, "the same viewpoint was added twice");
  data_.add(features, logits);
  keys_.push_back(std::move(key));
  if (int64_t(keys_.size()) == per_shard_) flush();
}

void FeatureStoreWriter::flush() {
  if (keys_.empty()) return;
  std::string name = feature_shard_name(shards_.size());
  write_feature_shard((fs::path(out_.tmp()) / name).string(), info_, keys_, data_);
  shards_.push_back(describe_shard(out_.tmp(), name, int64_t(keys_.size())));
  keys_.clear();
  data_.clear();
}

void FeatureStoreWriter::finish(Provenance provenance) {
  flush();
  std::vector<std::string> names;
  for (auto& s : shards_) names.push_back(s.file);
  out_.finish(names, [&](const std::string& tmp) { write_feature_manifest(tmp, info_, shards_, std::move(provenance)); });
  finished_ = true;
}

FeatureStore::FeatureStore(const std::string& dir, bool verify_hashes)
    : dir_(dir),
      data_(std::make_unique<DatasetReader>(dir, DatasetKind{kSchema, 1, kFeatureStoreSchemaVersion, "a feature store"},
                                            verify_hashes)) {
  const Manifest& m = data_->manifest();
  const std::string& mpath = data_->manifest_path();
  try {
    // Every number checked for its type and range: no silent narrowing (4294967332 views read as 36).
    const nlohmann::json extra = m.extra;
    RecordReader r(mpath, "extra", extra);
    info_.views = int(r.integer_in("views", 1, 1 << 16));
    info_.dim = int(r.integer_in("dim", 1, 1 << 24));
    if (!dtype_from_name(r.string("dtype"), &info_.dtype)) r.fail("dtype '" + r.string("dtype") + "' is unknown");
    info_.image_w = int(r.integer_in("image_w", 1, 1 << 16));
    info_.image_h = int(r.integer_in("image_h", 1, 1 << 16));
    info_.vfov = r.number_in("vfov", 1e-3, 179.9);
    info_.model = r.string("model");
    if (r.has("skipped")) skipped_ = m.extra.at("skipped");
    if (r.has("logits")) info_.logits = int(r.integer_in("logits", 0, 1 << 24));
    check_info(info_);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(mpath, "extra", std::string("feature store description is incomplete or wrong: ") + e.what());
  }
  for (uint32_t s = 0; s < data_->shard_count(); ++s) {
    const ShardReader& r = data_->shard(s);
    const TensorView& f = r.tensor("features");
    const TensorView& k = r.tensor("keys");
    const int64_t n = data_->shard_records(s);
    if (f.dtype != info_.dtype || f.shape != std::vector<int64_t>{n, info_.views, info_.dim} || k.dtype != DType::U8 ||
        k.shape.size() != 2 || k.shape[0] != n)
      throw InputError(r.path(), "features", "shape or dtype disagrees with the manifest");
    const TensorView* l = nullptr;
    if (info_.logits > 0) {
      l = &r.tensor("logits");
      if (l->dtype != info_.dtype || l->shape != std::vector<int64_t>{n, info_.views, info_.logits})
        throw InputError(r.path(), "logits", "shape or dtype disagrees with the manifest");
    }
    for (int64_t i = 0; i < n; ++i) {
      std::string key = shard_key(k, i);
      if (!index_.emplace(key, uint32_t(keys_.size())).second)
        throw InputError(r.path(), key, "key appears twice in the store");
      keys_.push_back(std::move(key));
      location_.emplace_back(s, uint32_t(i));
    }
    r.advise_random();
    features_.push_back(&f);
    logits_.push_back(l);
  }
}

size_t FeatureStore::index_of(const std::string& key) const {
  auto it = index_.find(key);
  if (it == index_.end()) throw InputError(dir_, key, "no features for this viewpoint");
  return it->second;
}

void FeatureStore::get(const std::string& key, float* out) const { get(index_of(key), out); }

int64_t FeatureStore::find(const std::string& key) const {
  auto it = index_.find(key);
  return it == index_.end() ? -1 : int64_t(it->second);
}

void FeatureStore::get(size_t index, float* out) const {
  const auto [shard, row_index] = location_.at(index);
  const size_t n = size_t(info_.views) * size_t(info_.dim);
  decode_floats(features_[shard]->row(row_index), n, info_.dtype, out);
}

void FeatureStore::get_view(size_t index, int view, float* out) const {
  if (view < 0 || view >= info_.views) throw std::out_of_range("feature store view index");
  const auto [shard, row_index] = location_.at(index);
  const size_t n = size_t(info_.dim);
  decode_floats(features_[shard]->row(row_index) + size_t(view) * n * dtype_size(info_.dtype), n, info_.dtype, out);
}

void FeatureStore::get_logits(size_t index, float* out) const {
  if (info_.logits == 0) throw InputError(dir_, "logits", "the store keeps no logits (featurize --logits makes them)");
  const auto [shard, row_index] = location_.at(index);
  decode_floats(logits_[shard]->row(row_index), size_t(info_.views) * size_t(info_.logits), info_.dtype, out);
}

std::vector<float> FeatureStore::get(const std::string& key) const {
  std::vector<float> out(size_t(info_.views) * size_t(info_.dim));
  get(key, out.data());
  return out;
}

}  // namespace navforge
