#include "unicode.h"

#include <algorithm>

namespace navforge::unicode {
namespace {
struct CodeRange { char32_t lo, hi; };
struct CodeMap { char32_t cp; char32_t out[4]; };
#include "unicode_tables.inc"

template <size_t N> bool in_ranges(const CodeRange (&r)[N], char32_t cp) {
  auto it = std::upper_bound(std::begin(r), std::end(r), cp, [](char32_t c, const CodeRange& x) { return c < x.lo; });
  return it != std::begin(r) && cp <= (it - 1)->hi;
}

template <size_t N> const CodeMap* find_map(const CodeMap (&m)[N], char32_t cp) {
  auto it = std::lower_bound(std::begin(m), std::end(m), cp, [](const CodeMap& x, char32_t c) { return x.cp < c; });
  return it != std::end(m) && it->cp == cp ? it : nullptr;
}
}  // namespace

std::u32string decode_utf8(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    unsigned char c = s[i];
    if (c < 0x80) { out += c; ++i; continue; }
    int len = c >= 0xF0 && c < 0xF5 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    if (c >= 0xF5) len = 0;
    char32_t cp = len == 2 ? c & 0x1F : len == 3 ? c & 0x0F : c & 0x07;
    bool ok = len > 0 && i + len <= s.size();
    for (int k = 1; ok && k < len; ++k) {
      unsigned char d = s[i + k];
      if ((d & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if (ok && ((len == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF))))
      ok = false;
    if (!ok) { out += 0xFFFD; ++i; continue; }
    out += cp;
    i += len;
  }
  return out;
}

void append_utf8(std::string& out, char32_t cp) {
  if (cp < 0x80) out += char(cp);
  else if (cp < 0x800) { out += char(0xC0 | (cp >> 6)); out += char(0x80 | (cp & 0x3F)); }
  else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12)); out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18)); out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
  }
}

std::string encode_utf8(std::u32string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char32_t c : s) append_utf8(out, c);
  return out;
}

bool is_punctuation(char32_t cp) {
  if ((cp >= 33 && cp <= 47) || (cp >= 58 && cp <= 64) || (cp >= 91 && cp <= 96) || (cp >= 123 && cp <= 126))
    return true;
  return cp >= 0x80 && in_ranges(kPunctuation, cp);
}

bool is_control(char32_t cp) {
  if (cp == '\t' || cp == '\n' || cp == '\r') return false;
  return in_ranges(kControl, cp);
}

bool is_whitespace(char32_t cp) {
  return cp == ' ' || cp == '\t' || cp == '\n' || cp == '\r' || in_ranges(kSpaceSeparator, cp);
}

bool is_python_space(char32_t cp) { return in_ranges(kPythonSpace, cp); }

bool is_cjk(char32_t cp) {
  return (cp >= 0x4E00 && cp <= 0x9FFF) || (cp >= 0x3400 && cp <= 0x4DBF) || (cp >= 0x20000 && cp <= 0x2A6DF) ||
         (cp >= 0x2A700 && cp <= 0x2B73F) || (cp >= 0x2B740 && cp <= 0x2B81F) || (cp >= 0x2B820 && cp <= 0x2CEAF) ||
         (cp >= 0xF900 && cp <= 0xFAFF) || (cp >= 0x2F800 && cp <= 0x2FA1F);
}

void append_lower(std::u32string& out, char32_t cp) {
  if (cp < 0x80) { out += (cp >= 'A' && cp <= 'Z') ? cp + 32 : cp; return; }
  if (const CodeMap* m = find_map(kLowerMap, cp)) {
    for (int k = 0; k < 4 && m->out[k]; ++k) out += m->out[k];
    return;
  }
  out += cp;
}

void append_stripped(std::u32string& out, char32_t cp) {
  if (cp < 0x80) { out += cp; return; }
  if (cp >= 0xAC00 && cp <= 0xD7A3) {  // Hangul syllable: L V (T) jamo, none of them Mn
    char32_t s = cp - 0xAC00;
    out += 0x1100 + s / (21 * 28);
    out += 0x1161 + (s % (21 * 28)) / 28;
    if (s % 28) out += 0x11A7 + s % 28;
    return;
  }
  if (in_ranges(kNonspacingMark, cp)) return;
  if (const CodeMap* m = find_map(kStripMap, cp)) {
    for (int k = 0; k < 4 && m->out[k]; ++k) out += m->out[k];
    return;
  }
  out += cp;
}

}  // namespace navforge::unicode
