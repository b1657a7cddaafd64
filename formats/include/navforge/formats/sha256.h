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
  void blocks(const uint8_t* p, size_t n);  // the CPU's SHA instructions where it has them
  void block(const uint8_t* p);             // portable
  uint32_t h_[8];
  uint8_t buf_[64];
  size_t buf_len_ = 0;
  uint64_t total_ = 0;
};

std::string sha256_hex(std::string_view data);
// Whether the x86 SHA extensions are used; tests switch them off to compare with the portable code.
bool sha256_hardware_available();
void sha256_force_portable(bool on);
// Streams the file; InputError naming it when unreadable.
std::string sha256_file(const std::string& path);

}  // namespace navforge
