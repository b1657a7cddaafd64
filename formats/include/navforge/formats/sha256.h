#pragma once
// SHA-256 (FIPS 180-4), for manifests and provenance. Small enough to carry rather than
// pull in a crypto library for one hash.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace navforge {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  std::array<uint8_t, 32> digest();  // finishes; the object must not be updated after
  std::string hex_digest();

 private:
  void block(const uint8_t* p);
  uint32_t h_[8];
  uint8_t buf_[64];
  size_t buf_len_ = 0;
  uint64_t total_ = 0;
};

std::string sha256_hex(std::string_view data);
// Streams the file; InputError naming it when unreadable.
std::string sha256_file(const std::string& path);

}  // namespace navforge
