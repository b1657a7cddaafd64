#pragma once
// What the template-instruction writers share (instructions.cpp for the houses, grid.cpp for the
// grid world).
#include <cctype>
#include <string>

namespace navforge::text_detail {

// The sentence's first letter in upper case.
inline std::string capitalise(std::string s) {
  if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace navforge::text_detail
