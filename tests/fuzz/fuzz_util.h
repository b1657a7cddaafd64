#pragma once
// What every fuzz target shares: a scratch folder of its own (one per process), input bytes
// written to a file there, and the rule that a reader may refuse an input only with InputError
// (the named error every tool turns into exit 1); any other exception escapes and libFuzzer
// reports it, as it reports a crash or a sanitizer finding.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <string>
#include <system_error>

#include "navforge/formats/error.h"

namespace navforge::fuzz {

// The process's scratch folder, removed when it exits normally (libFuzzer ends its runs with
// exit(0)); a crash leaves it, with the input that crashed, for a look.
class ScratchDir {
 public:
  ScratchDir() : path_((std::filesystem::temp_directory_path() / ("navforge-fuzz-" + std::to_string(::getpid()))).string()) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline const std::string& scratch_dir() {
  static const ScratchDir dir;
  return dir.path();
}

// Writes bytes to scratch_dir()/name (replacing it) and returns the path.
inline std::string scratch_file(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// An empty folder scratch_dir()/name.
inline std::string scratch_folder(const std::string& name) {
  const std::string path = scratch_dir() + "/" + name;
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
  return path;
}

template <class F> void refusals_are_input_errors(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  }
}

// Reads the input as consecutive fields: little helpers for the structured targets.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  bool empty() const { return p_ == end_; }
  uint8_t byte() { return p_ == end_ ? 0 : *p_++; }
  uint32_t u32() {
    uint32_t x = 0;
    for (int i = 0; i < 4; ++i) x |= uint32_t(byte()) << (8 * i);
    return x;
  }
  double f64() {
    uint64_t x = 0;
    for (int i = 0; i < 8; ++i) x |= uint64_t(byte()) << (8 * i);
    double d;
    std::memcpy(&d, &x, 8);
    return d;
  }
  std::string str(size_t max) {  // a length byte, then that many bytes (at most max)
    const size_t n = std::min<size_t>(byte(), max);
    std::string s;
    for (size_t i = 0; i < n && p_ != end_; ++i) s += char(*p_++);
    return s;
  }
  std::string rest() { return std::string(reinterpret_cast<const char*>(p_), size_t(end_ - p_)); }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
};

}  // namespace navforge::fuzz
