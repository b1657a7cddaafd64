#include "navforge/formats/base64.h"

#include <array>

namespace navforge {
namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string base64_encode(const void* data, size_t size) {
  auto p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    unsigned v = unsigned(p[i]) << 16 | unsigned(p[i + 1]) << 8 | p[i + 2];
    out += kAlphabet[v >> 18]; out += kAlphabet[(v >> 12) & 63]; out += kAlphabet[(v >> 6) & 63]; out += kAlphabet[v & 63];
  }
  if (size - i == 1) {
    unsigned v = unsigned(p[i]) << 16;
    out += kAlphabet[v >> 18]; out += kAlphabet[(v >> 12) & 63]; out += "==";
  } else if (size - i == 2) {
    unsigned v = unsigned(p[i]) << 16 | unsigned(p[i + 1]) << 8;
    out += kAlphabet[v >> 18]; out += kAlphabet[(v >> 12) & 63]; out += kAlphabet[(v >> 6) & 63]; out += '=';
  }
  return out;
}

bool base64_decode(std::string_view text, std::vector<unsigned char>* out) {
  static const auto table = [] {
    std::array<signed char, 256> t{};
    t.fill(-1);
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = static_cast<signed char>(i);
    return t;
  }();
  out->clear();
  if (text.size() % 4) return false;
  out->reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    int pad = 0;
    unsigned v = 0;
    for (int k = 0; k < 4; ++k) {
      unsigned char c = static_cast<unsigned char>(text[i + k]);
      if (c == '=' && i + 4 == text.size() && k >= 2) { ++pad; v <<= 6; continue; }
      if (pad || table[c] < 0) return false;
      v = v << 6 | unsigned(table[c]);
    }
    out->push_back(static_cast<unsigned char>(v >> 16));
    if (pad < 2) out->push_back(static_cast<unsigned char>(v >> 8));
    if (pad < 1) out->push_back(static_cast<unsigned char>(v));
  }
  return true;
}

}  // namespace navforge
