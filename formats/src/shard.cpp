#include "navforge/formats/shard.h"
#include "navforge/formats/json_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"

namespace navforge {
namespace {
struct DTypeInfo { DType t; const char* name; size_t size; };
constexpr DTypeInfo kDTypes[] = {
    {DType::BOOL, "BOOL", 1}, {DType::U8, "U8", 1},     {DType::I8, "I8", 1},   {DType::I16, "I16", 2},
    {DType::U16, "U16", 2},   {DType::F16, "F16", 2},   {DType::BF16, "BF16", 2}, {DType::I32, "I32", 4},
    {DType::U32, "U32", 4},   {DType::F32, "F32", 4},   {DType::I64, "I64", 8}, {DType::U64, "U64", 8},
    {DType::F64, "F64", 8}};

// A header larger than this is not a navforge shard nor any sane safetensors file.
constexpr uint64_t kMaxHeader = 100u << 20;

bool checked_numel(const std::vector<int64_t>& shape, uint64_t* out) {
  uint64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) return false;
    if (d && n > UINT64_MAX / uint64_t(d)) return false;
    n *= uint64_t(d);
  }
  *out = n;
  return true;
}
}  // namespace

size_t dtype_size(DType t) {
  for (auto& d : kDTypes) if (d.t == t) return d.size;
  return 0;
}
const char* dtype_name(DType t) {
  for (auto& d : kDTypes) if (d.t == t) return d.name;
  return "?";
}
bool dtype_from_name(const std::string& name, DType* out) {
  for (auto& d : kDTypes)
    if (name == d.name) { *out = d.t; return true; }
  return false;
}

int64_t TensorView::numel() const {
  int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

const uint8_t* TensorView::row(int64_t i) const {
  if (i < 0 || i >= rows()) throw std::out_of_range("tensor '" + name + "': row " + std::to_string(i) +
                                                    " outside [0, " + std::to_string(rows()) + ")");
  return data + size_t(i) * row_bytes();
}

void TensorView::check_type(DType want, size_t align) const {
  if (want != dtype)
    throw std::invalid_argument("tensor '" + name + "' is " + dtype_name(dtype) + ", not " + dtype_name(want));
  if (reinterpret_cast<uintptr_t>(data) % align)
    throw std::invalid_argument("tensor '" + name + "' is not aligned for typed access");
}

void ShardWriter::add(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data,
                      size_t size) {
  add_entry(name, dtype, std::move(shape), data, size, true);
}

void ShardWriter::add_borrowed(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data,
                               size_t size) {
  add_entry(name, dtype, std::move(shape), data, size, false);
}

void ShardWriter::add_entry(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data,
                            size_t size, bool copy) {
  uint64_t n;
  if (name.empty() || name == "__metadata__") throw std::invalid_argument("bad tensor name '" + name + "'");
  if (!checked_numel(shape, &n) || n * dtype_size(dtype) != size)
    throw std::invalid_argument("tensor '" + name + "': shape does not match its byte size");
  Entry& e = tensors_[name];
  e = Entry{dtype, std::move(shape), {}, nullptr, size};
  if (copy) {
    e.owned.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
    e.data = e.owned.data();
  } else {
    e.data = static_cast<const uint8_t*>(data);
  }
}

std::string ShardWriter::header(std::vector<const Entry*>* order) const {
  // Wider dtypes first, then by name: with the header padded to 8 bytes every tensor starts
  // aligned to its element size, so readers can use the mapped bytes in place.
  std::vector<const std::pair<const std::string, Entry>*> sorted;
  for (auto& kv : tensors_) sorted.push_back(&kv);
  std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) {
    return dtype_size(a->second.dtype) > dtype_size(b->second.dtype);
  });
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata_.empty()) header["__metadata__"] = metadata_;
  uint64_t offset = 0;
  for (auto* kv : sorted) {
    const Entry& e = kv->second;
    header[kv->first] = {{"dtype", dtype_name(e.dtype)}, {"shape", e.shape}, {"data_offsets", {offset, offset + e.size}}};
    offset += e.size;
    order->push_back(&e);
  }
  std::string h = header.dump();
  h.append((8 - h.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  uint64_t n = h.size();
  for (int i = 0; i < 8; ++i) out[i] = char((n >> (8 * i)) & 0xff);
  return out + h;
}

std::string ShardWriter::serialize() const {
  std::vector<const Entry*> order;
  std::string out = header(&order);
  for (const Entry* e : order) out.append(reinterpret_cast<const char*>(e->data), e->size);
  return out;
}

void ShardWriter::write(const std::string& path) const {
  std::vector<const Entry*> order;
  const std::string head = header(&order);
  AtomicFile f(path);
  f.write(head);
  for (const Entry* e : order) f.write(e->data, e->size);
  f.commit();
}

ShardReader::ShardReader(const std::string& path) : path_(path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw InputError(path, "", std::string("cannot open shard: ") + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) { ::close(fd); throw InputError(path, "", "cannot stat shard"); }
  size_ = size_t(st.st_size);
  if (size_ < 8) { ::close(fd); throw InputError(path, "", "not a shard: shorter than its 8-byte header length"); }
  void* m = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (m == MAP_FAILED) throw InputError(path, "", "cannot map shard");
  base_ = static_cast<const uint8_t*>(m);

  try {
    uint64_t n = 0;
    for (int i = 0; i < 8; ++i) n |= uint64_t(base_[i]) << (8 * i);
    if (n > kMaxHeader || n > size_ - 8)
      throw InputError(path, "header", "header length " + std::to_string(n) + " does not fit in a file of " +
                                           std::to_string(size_) + " bytes (truncated or not a shard)");
    // The format pads the header with spaces; a NUL (or anything else) after the JSON is refused.
    const nlohmann::json header = parse_json_bytes(reinterpret_cast<const char*>(base_ + 8), size_t(n), path, "header");
    if (!header.is_object()) throw InputError(path, "header", "header is not a JSON object");
    const uint8_t* data = base_ + 8 + n;
    uint64_t data_size = size_ - 8 - n;
    std::vector<std::pair<uint64_t, uint64_t>> ranges;
    for (auto it = header.begin(); it != header.end(); ++it) {
      if (it.key() == "__metadata__") {
        if (!it->is_object()) throw InputError(path, "__metadata__", "must be an object of strings");
        for (auto m2 = it->begin(); m2 != it->end(); ++m2) {
          if (!m2->is_string()) throw InputError(path, "__metadata__." + m2.key(), "value must be a string");
          metadata_[m2.key()] = m2->get<std::string>();
        }
        continue;
      }
      std::string rec = "tensor '" + it.key() + "'";
      const auto& t = *it;
      if (!t.is_object() || !t.contains("dtype") || !t.contains("shape") || !t.contains("data_offsets"))
        throw InputError(path, rec, "needs dtype, shape and data_offsets");
      TensorView v;
      v.name = it.key();
      if (!t["dtype"].is_string() || !dtype_from_name(t["dtype"].get<std::string>(), &v.dtype))
        throw InputError(path, rec, "unknown dtype " + json_excerpt(t["dtype"]));
      if (!t["shape"].is_array()) throw InputError(path, rec, "shape must be an array");
      for (auto& d : t["shape"]) {
        if (!d.is_number_unsigned()) throw InputError(path, rec, "shape entries must be non-negative integers");
        v.shape.push_back(d.get<int64_t>());
      }
      const auto& off = t["data_offsets"];
      if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
        throw InputError(path, rec, "data_offsets must be two non-negative integers");
      uint64_t b = off[0].get<uint64_t>(), e = off[1].get<uint64_t>(), numel;
      if (b > e || e > data_size)
        throw InputError(path, rec, "data_offsets [" + std::to_string(b) + ", " + std::to_string(e) +
                                        "] point outside the " + std::to_string(data_size) +
                                        "-byte data section (file truncated or header corrupt)");
      if (!checked_numel(v.shape, &numel) || numel > UINT64_MAX / dtype_size(v.dtype) ||
          numel * dtype_size(v.dtype) != e - b)
        throw InputError(path, rec, "byte range of " + std::to_string(e - b) + " bytes does not match shape and dtype");
      v.data = data + b;
      v.bytes = e - b;
      ranges.push_back({b, e});
      tensors_[v.name] = std::move(v);
    }
    // The safetensors rule: the ranges tile the data section exactly, no overlap, no hole.
    std::sort(ranges.begin(), ranges.end());
    uint64_t end = 0;
    for (auto& r : ranges) {
      if (r.first < end) throw InputError(path, "data_offsets", "tensor byte ranges overlap");
      if (r.first > end) throw InputError(path, "data_offsets", "hole in the data section");
      end = r.second;
    }
    if (end != data_size)
      throw InputError(path, "data_offsets", "tensors cover " + std::to_string(end) + " of " +
                                                 std::to_string(data_size) + " data bytes (wrong size or truncated)");
  } catch (...) {
    ::munmap(const_cast<uint8_t*>(base_), size_);
    base_ = nullptr;
    throw;
  }
}

ShardReader::~ShardReader() {
  if (base_) ::munmap(const_cast<uint8_t*>(base_), size_);
}

void ShardReader::advise_random() const { ::madvise(const_cast<uint8_t*>(base_), size_, MADV_RANDOM); }

std::string ShardReader::metadata(const std::string& key) const {
  auto it = metadata_.find(key);
  return it == metadata_.end() ? "" : it->second;
}

const TensorView& ShardReader::tensor(const std::string& name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end()) throw InputError(path_, "tensor '" + name + "'", "not in this shard");
  return it->second;
}

std::vector<std::string> ShardReader::names() const {
  std::vector<std::string> out;
  for (auto& kv : tensors_) out.push_back(kv.first);
  return out;
}

}  // namespace navforge
