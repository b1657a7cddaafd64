#pragma once
// Seeded randomness that does not depend on the standard library's distributions, the thread
// count or the order work is done in: every random choice is a pure function of (seed, what
// it is about), so sharded and threaded runs make the same choices.
#include <cstdint>
#include <utility>
#include <vector>
#include <string_view>

namespace navforge {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// FNV-1a, then mixed: a stable 64-bit hash of a string.
inline uint64_t hash_string(std::string_view s, uint64_t seed = 0) {
  uint64_t h = 0xcbf29ce484222325ull ^ splitmix64(seed);
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return splitmix64(h);
}

inline uint64_t hash_combine(uint64_t a, uint64_t b) { return splitmix64(a ^ splitmix64(b)); }

// [0, 1) from the top 53 bits.
inline double unit_double(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }

// A small generator for sequences of draws inside one item.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitmix64(state_++); }
  double uniform() { return unit_double(next()); }
  // Uniform in [0, n), n > 0 (Lemire's multiply-shift; the tiny bias is irrelevant here).
  uint64_t below(uint64_t n) { return uint64_t((unsigned __int128)next() * n >> 64); }

 private:
  uint64_t state_;
};

// Fisher–Yates with rng: the order every seeded shuffle of navforge draws (epoch orders, the
// pre-training shuffle, the house generator's choices), so the same seed gives the same order.
template <class T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
}

}  // namespace navforge
