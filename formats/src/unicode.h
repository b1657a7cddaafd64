#pragma once
// UTF-8 and the few Unicode properties BERT's BasicTokenizer uses. Internal to formats/.
#include <string>
#include <string_view>

namespace navforge::unicode {

// Invalid bytes decode to U+FFFD, as Python's errors="replace" would.
std::u32string decode_utf8(std::string_view s);
void append_utf8(std::string& out, char32_t cp);
std::string encode_utf8(std::u32string_view s);

bool is_punctuation(char32_t cp);   // BERT: ASCII symbol ranges or category P*
bool is_control(char32_t cp);       // BERT: category C*, except \t \n \r
bool is_whitespace(char32_t cp);    // BERT: space, \t \n \r or category Zs
bool is_python_space(char32_t cp);  // str.isspace(), what str.split() splits on
bool is_cjk(char32_t cp);           // BERT's CJK ideograph blocks
// Python's str.lower() of one character (without the Final_Sigma context rule).
void append_lower(std::u32string& out, char32_t cp);
// NFD, then drop category Mn: what BERT's _run_strip_accents does per character.
void append_stripped(std::u32string& out, char32_t cp);

}  // namespace navforge::unicode
