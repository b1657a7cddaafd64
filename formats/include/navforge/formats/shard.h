#pragma once
// Shards: safetensors files (https://github.com/huggingface/safetensors, format described in
// docs/formats.md). 8-byte little-endian header length N, N bytes of JSON header
// {name: {dtype, shape, data_offsets: [begin, end]}, "__metadata__": {str: str}}, then the
// tensors' raw little-endian bytes, contiguous, without holes.
//
// ShardReader maps the file and validates the whole header before handing out a view, so a
// corrupt file is an InputError, never a crash. Rows of a tensor are reached in O(1).
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace navforge {

enum class DType { BOOL, U8, I8, I16, U16, F16, BF16, I32, U32, F32, I64, U64, F64 };

size_t dtype_size(DType t);
const char* dtype_name(DType t);           // the safetensors spelling: "F32", "I64", ...
bool dtype_from_name(const std::string& name, DType* out);

template <class T> constexpr DType dtype_of();
template <> constexpr DType dtype_of<uint8_t>() { return DType::U8; }
template <> constexpr DType dtype_of<int8_t>() { return DType::I8; }
template <> constexpr DType dtype_of<int16_t>() { return DType::I16; }
template <> constexpr DType dtype_of<uint16_t>() { return DType::U16; }
template <> constexpr DType dtype_of<int32_t>() { return DType::I32; }
template <> constexpr DType dtype_of<uint32_t>() { return DType::U32; }
template <> constexpr DType dtype_of<float>() { return DType::F32; }
template <> constexpr DType dtype_of<int64_t>() { return DType::I64; }
template <> constexpr DType dtype_of<uint64_t>() { return DType::U64; }
template <> constexpr DType dtype_of<double>() { return DType::F64; }

struct TensorView {
  std::string name;
  DType dtype;
  std::vector<int64_t> shape;
  const uint8_t* data = nullptr;
  size_t bytes = 0;

  int64_t numel() const;
  int64_t rows() const { return shape.empty() ? 1 : shape[0]; }
  size_t row_bytes() const { return rows() ? bytes / size_t(rows()) : 0; }
  // Row i of the leading dimension; std::out_of_range past the end.
  const uint8_t* row(int64_t i) const;
  // The elements as T; std::invalid_argument if T is not the tensor's dtype.
  template <class T> std::span<const T> as() const {
    check_type(dtype_of<T>(), alignof(T));
    return {reinterpret_cast<const T*>(data), bytes / sizeof(T)};
  }

 private:
  void check_type(DType want, size_t align) const;
};

class ShardWriter {
 public:
  // Copies the bytes; shape's product times the dtype size must equal size.
  void add(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data, size_t size);
  template <class T> void add(const std::string& name, std::vector<int64_t> shape, const std::vector<T>& v) {
    add(name, dtype_of<T>(), std::move(shape), v.data(), v.size() * sizeof(T));
  }
  // Like add, without the copy: data must stay alive and unchanged until write() (for large
  // tensors the caller already holds, such as a feature shard's hundreds of megabytes).
  void add_borrowed(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data, size_t size);
  void set_metadata(const std::string& key, const std::string& value) { metadata_[key] = value; }
  // Atomic: the file appears whole or not at all. Deterministic bytes for the same content.
  // Streams the header and then each tensor's bytes, without assembling the file in memory.
  void write(const std::string& path) const;
  std::string serialize() const;

 private:
  struct Entry {
    DType dtype;
    std::vector<int64_t> shape;
    std::vector<uint8_t> owned;    // the copy add() makes; empty for add_borrowed
    const uint8_t* data = nullptr;  // owned.data() or the caller's bytes
    size_t size = 0;
  };
  void add_entry(const std::string& name, DType dtype, std::vector<int64_t> shape, const void* data, size_t size,
                 bool copy);
  // The 8-byte length, the padded JSON header, and the tensors in file order.
  std::string header(std::vector<const Entry*>* order) const;
  std::map<std::string, Entry> tensors_;
  std::map<std::string, std::string> metadata_;
};

class ShardReader {
 public:
  // Maps and validates; InputError naming the file and the tensor on any inconsistency.
  explicit ShardReader(const std::string& path);
  ~ShardReader();
  ShardReader(const ShardReader&) = delete;
  ShardReader& operator=(const ShardReader&) = delete;

  const std::string& path() const { return path_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  // "" when absent.
  std::string metadata(const std::string& key) const;
  bool has(const std::string& name) const { return tensors_.count(name) != 0; }
  const TensorView& tensor(const std::string& name) const;  // InputError when absent
  std::vector<std::string> names() const;
  size_t file_size() const { return size_; }
  // Tells the kernel reads will be scattered (no read-ahead), so memory follows what is
  // touched; for stores read by random lookup.
  void advise_random() const;

 private:
  std::string path_;
  const uint8_t* base_ = nullptr;
  size_t size_ = 0;
  std::map<std::string, TensorView> tensors_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace navforge
