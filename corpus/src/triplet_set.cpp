#include "navforge/corpus/triplet_set.h"

#include <cstring>

#include "navforge/corpus/columns.h"
#include "navforge/features/feature_store.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {

// ---- columns ---------------------------------------------------------------------------------

namespace {
// A row's cell of a column: one value, or the K candidate slots starting at row * K.
template <bool per_candidate, class T>
void set_cell(std::vector<T>& col, size_t row, size_t K, const StepField<T, per_candidate>& v) {
  if constexpr (per_candidate) std::copy(v.begin(), v.end(), col.begin() + ptrdiff_t(row * K));
  else col[row] = v;
}
template <bool per_candidate, class T>
TripletField<T, per_candidate> get_cell(std::span<const T> col, size_t row, size_t K) {
  if constexpr (per_candidate) return &col[row * K];
  else return col[row];
}
template <bool per_candidate, class T>
void copy_cell(std::span<const T> src, size_t row, std::vector<T>& dst, size_t to, size_t K) {
  if constexpr (per_candidate) std::memcpy(&dst[to * K], &src[row * K], K * sizeof(T));
  else dst[to] = src[row];
}
// A column of a shard, checked for dtype and shape.
template <class T>
std::span<const T> column(const ShardReader& r, const char* name, int64_t rows, int width) {
  const TensorView& t = r.tensor(name);
  std::vector<int64_t> want{rows};
  if (width > 0) want.push_back(width);
  if (t.dtype != dtype_of<T>() || t.shape != want)
    throw InputError(r.path(), name, std::string("expected ") + dtype_name(dtype_of<T>()) + " of " +
                                         std::to_string(rows) + (width > 0 ? " x " + std::to_string(width) : "") +
                                         " elements");
  return t.as<T>();
}
}  // namespace

TripletColumns::TripletColumns(int64_t n, int K) : n_(n), k_(K) {
#define NAVFORGE_ALLOCATE(name, type, per_candidate, padding) \
  name.assign(size_t(per_candidate ? n * K : n), type(padding));
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_ALLOCATE)
#undef NAVFORGE_ALLOCATE
}

void TripletColumns::set(int64_t row, const StepRecord& s) {
  const size_t r = size_t(row), K = size_t(k_);
#define NAVFORGE_SET(name, type, per_candidate, padding) set_cell<per_candidate>(name, r, K, s.name);
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_SET)
#undef NAVFORGE_SET
}

void TripletColumns::add_to(ShardWriter& w) const {
#define NAVFORGE_ADD(name, type, per_candidate, padding)                                              \
  w.add_borrowed(#name, dtype_of<type>(),                                                             \
                 per_candidate ? std::vector<int64_t>{n_, k_} : std::vector<int64_t>{n_}, name.data(), \
                 name.size() * sizeof(type));
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_ADD)
#undef NAVFORGE_ADD
}

TripletColumnsView::TripletColumnsView(const ShardReader& r, int64_t n, int K) : k_(K) {
#define NAVFORGE_MAP(name, type, per_candidate, padding) name = column<type>(r, #name, n, per_candidate ? K : 0);
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_MAP)
#undef NAVFORGE_MAP
}

Triplet TripletColumnsView::get(int64_t row) const {
  const size_t r = size_t(row), K = size_t(k_);
  Triplet t;
#define NAVFORGE_GET(name, type, per_candidate, padding) t.name = get_cell<per_candidate>(name, r, K);
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_GET)
#undef NAVFORGE_GET
  return t;
}

void TripletColumnsView::copy_to(int64_t row, TripletColumns& dst, int64_t to) const {
  const size_t r = size_t(row), t = size_t(to), K = size_t(k_);
#define NAVFORGE_COPY(name, type, per_candidate, padding) copy_cell<per_candidate>(name, r, dst.name, t, K);
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_COPY)
#undef NAVFORGE_COPY
}

// ---- instruction table -----------------------------------------------------------------------

namespace {
// A list of strings as one zero-padded U8 [n, width] tensor (the feature store's `keys` layout).
void add_string_table(ShardWriter& w, const std::string& name, const std::vector<std::string>& v) {
  size_t width = 1;
  for (auto& s : v) width = std::max(width, s.size());
  std::vector<uint8_t> bytes(v.size() * width, 0);
  for (size_t i = 0; i < v.size(); ++i) std::memcpy(&bytes[i * width], v[i].data(), v[i].size());
  w.add(name, DType::U8, {int64_t(v.size()), int64_t(width)}, bytes.data(), bytes.size());
}

std::vector<std::string> read_string_table(const ShardReader& r, const std::string& name) {
  const TensorView& t = r.tensor(name);
  if (t.dtype != DType::U8 || t.shape.size() != 2) throw InputError(r.path(), name, "expected U8 [n, width]");
  std::vector<std::string> out;
  out.reserve(size_t(t.rows()));
  for (int64_t i = 0; i < t.rows(); ++i) out.push_back(shard_key(t, i));
  return out;
}
}  // namespace

void write_instruction_table(const std::string& file, const InstructionRows& rows, const std::string& schema) {
  const int64_t n = int64_t(rows.path_id.size());
  ShardWriter w;
  w.add("path_id", DType::I64, {n}, rows.path_id.data(), size_t(n) * 8);
  w.add("first_triplet", DType::I64, {n}, rows.first_triplet.data(), size_t(n) * 8);
  w.add("text_offsets", DType::I64, {n + 1}, rows.text_offsets.data(), size_t(n + 1) * 8);
  w.add("heading", DType::F64, {n}, rows.heading.data(), size_t(n) * 8);
  w.add("distance", DType::F64, {n}, rows.distance.data(), size_t(n) * 8);
  w.add("number", DType::I32, {n}, rows.number.data(), size_t(n) * 4);
  w.add("scan_index", DType::I32, {n}, rows.scan_index.data(), size_t(n) * 4);
  w.add("num_steps", DType::I32, {n}, rows.num_steps.data(), size_t(n) * 4);
  w.add("text", DType::U8, {int64_t(rows.text.size())}, rows.text.data(), rows.text.size());
  add_string_table(w, "scans", rows.scans);
  add_string_table(w, "keys", rows.keys);
  w.set_metadata("schema", schema);
  w.set_metadata("table", "instructions");
  w.write(file);
}

InstructionTable::InstructionTable(const std::string& file) : file_(file), shard_(std::make_unique<ShardReader>(file)) {
  const ShardReader& r = *shard_;
  if (r.metadata("table") != "instructions") throw InputError(file, "", "not an instruction table");
  const int64_t n = r.tensor("path_id").rows();
  path_id_ = column<int64_t>(r, "path_id", n, 0);
  first_triplet_ = column<int64_t>(r, "first_triplet", n, 0);
  text_offsets_ = column<int64_t>(r, "text_offsets", n + 1, 0);
  heading_ = column<double>(r, "heading", n, 0);
  distance_ = column<double>(r, "distance", n, 0);
  number_ = column<int32_t>(r, "number", n, 0);
  scan_index_ = column<int32_t>(r, "scan_index", n, 0);
  num_steps_ = column<int32_t>(r, "num_steps", n, 0);
  text_ = r.tensor("text").as<uint8_t>();
  scans_ = read_string_table(r, "scans");
  keys_ = read_string_table(r, "keys");
  for (int64_t i = 0; i < n; ++i) {
    const size_t k = size_t(i);
    if (scan_index_[k] < 0 || size_t(scan_index_[k]) >= scans_.size() || text_offsets_[k] > text_offsets_[k + 1] ||
        text_offsets_[k + 1] > int64_t(text_.size()) || num_steps_[k] < 1)
      throw InputError(file, "instruction " + std::to_string(i), "inconsistent instruction table");
  }
}

std::string_view InstructionTable::text(size_t i) const {
  return {reinterpret_cast<const char*>(text_.data()) + text_offsets_[i],
          size_t(text_offsets_[i + 1] - text_offsets_[i])};
}

std::string InstructionTable::viewpoint(int32_t feature_index) const {
  const std::string& key = keys_.at(size_t(feature_index));
  std::string scan, viewpoint;
  return split_feature_key(key, &scan, &viewpoint) ? viewpoint : key;
}

// ---- triplet sets ----------------------------------------------------------------------------

TripletSet::~TripletSet() = default;

TripletSet::TripletSet(const std::string& dir, bool verify_hashes)
    : data_(std::make_unique<DatasetReader>(dir, DatasetKind{kTripletSchema, kTripletSchemaVersion, kTripletSchemaVersion,
                                                             "a triplet set"},
                                            verify_hashes)) {
  const std::string& mpath = data_->manifest_path();
  try {
    const nlohmann::json extra = data_->manifest().extra;
    max_candidates_ = int(RecordReader(mpath, "extra", extra).integer_in("max_candidates", 1, 1 << 16));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(mpath, "extra.max_candidates", e.what());
  }
  instructions_ = std::make_unique<InstructionTable>(data_->file("instructions.safetensors"));
  for (size_t s = 0; s < data_->shard_count(); ++s)
    views_.push_back(std::make_unique<TripletColumnsView>(data_->shard(s), data_->shard_records(s), max_candidates_));
}

void TripletSet::copy_to(size_t shard, int64_t row, TripletColumns& dst, int64_t to) const {
  views_.at(shard)->copy_to(row, dst, to);
}

Triplet TripletSet::get(int64_t i) const {
  const auto [s, row] = data_->locate(i);
  return views_[s]->get(row);
}

}  // namespace navforge
