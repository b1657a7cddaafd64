#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/tokenizer.h"
#include "unicode.h"

namespace navforge {
namespace {
constexpr size_t kMaxWordChars = 100;  // BERT's max_input_chars_per_word

// str.split(): runs of non-space code points.
void split_python_space(const std::u32string& s, std::vector<std::u32string>* out) {
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && unicode::is_python_space(s[i])) ++i;
    size_t j = i;
    while (j < s.size() && !unicode::is_python_space(s[j])) ++j;
    if (j > i) out->push_back(s.substr(i, j - i));
    i = j;
  }
}

std::vector<std::u32string> basic_words(std::string_view text) {
  // _clean_text and _tokenize_chinese_chars
  std::u32string cleaned;
  for (char32_t cp : unicode::decode_utf8(text)) {
    if (cp == 0 || cp == 0xFFFD || unicode::is_control(cp)) continue;
    if (unicode::is_cjk(cp)) { cleaned += ' '; cleaned += cp; cleaned += ' '; }
    else cleaned += unicode::is_whitespace(cp) ? char32_t(' ') : cp;
  }
  std::vector<std::u32string> tokens, out;
  split_python_space(cleaned, &tokens);
  for (auto& tok : tokens) {
    std::u32string lower, stripped;
    for (char32_t cp : tok) unicode::append_lower(lower, cp);
    for (char32_t cp : lower) unicode::append_stripped(stripped, cp);
    // _run_split_on_punc: every punctuation character stands alone.
    std::u32string piece;
    for (char32_t cp : stripped) {
      if (unicode::is_punctuation(cp)) {
        if (!piece.empty()) split_python_space(piece, &out), piece.clear();
        out.push_back(std::u32string(1, cp));
      } else {
        piece += cp;
      }
    }
    if (!piece.empty()) split_python_space(piece, &out);
  }
  return out;
}
}  // namespace

WordPiece::WordPiece(std::vector<std::string> tokens, const std::string& file) : tokens_(std::move(tokens)) {
  for (size_t i = 0; i < tokens_.size(); ++i) index_.emplace(tokens_[i], int32_t(i));
  auto find = [&](const char* t) { auto it = index_.find(t); return it == index_.end() ? -1 : it->second; };
  pad_ = find("[PAD]"); unk_ = find("[UNK]"); cls_ = find("[CLS]"); sep_ = find("[SEP]"); mask_ = find("[MASK]");
  if (unk_ < 0 || cls_ < 0 || sep_ < 0 || pad_ < 0 || mask_ < 0)
    throw InputError(file, "", "a WordPiece vocabulary needs [PAD], [UNK], [CLS], [SEP] and [MASK]");
}

WordPiece WordPiece::read(const std::string& vocab_file) {
  return WordPiece(read_lines(vocab_file), vocab_file);
}

std::vector<std::string> WordPiece::basic_tokenize(std::string_view text) {
  std::vector<std::string> out;
  for (auto& w : basic_words(text)) out.push_back(unicode::encode_utf8(w));
  return out;
}

void WordPiece::wordpiece(const std::u32string& word, std::vector<std::string>* out) const {
  if (word.size() > kMaxWordChars) { out->push_back("[UNK]"); return; }
  std::vector<std::string> pieces;
  for (size_t start = 0; start < word.size();) {
    size_t end = word.size();
    std::string found;
    for (; end > start; --end) {
      std::string sub = start ? "##" : "";
      sub += unicode::encode_utf8(std::u32string_view(word).substr(start, end - start));
      if (index_.count(sub)) { found = std::move(sub); break; }
    }
    if (found.empty()) { out->push_back("[UNK]"); return; }
    pieces.push_back(std::move(found));
    start = end;
  }
  out->insert(out->end(), pieces.begin(), pieces.end());
}

std::vector<std::string> WordPiece::tokenize(std::string_view text) const {
  std::vector<std::string> out;
  for (auto& w : basic_words(text)) wordpiece(w, &out);
  return out;
}

std::vector<int32_t> WordPiece::encode(std::string_view text) const {
  std::vector<int32_t> ids;
  bool ascii = true;
  for (unsigned char c : text) ascii &= c < 0x80;
  if (ascii) {
    encode_ascii(text, &ids);
    return ids;
  }
  for (auto& t : tokenize(text)) ids.push_back(id(t));
  return ids;
}

// What basic_words + wordpiece do, restricted to ASCII (all of R2R and of what speakers write),
// without the UTF-32 round trips: a control byte other than \t \n \r is dropped, those and ' '
// separate words, A-Z are lowered, and every ASCII punctuation character (BERT's _is_punctuation:
// 33-47, 58-64, 91-96, 123-126) is a word of its own. Tested equal to the general path.
void WordPiece::encode_ascii(std::string_view text, std::vector<int32_t>* ids) const {
  std::string word, sub;
  auto flush = [&] {
    if (word.empty()) return;
    if (word.size() > kMaxWordChars) {
      ids->push_back(unk_);
      word.clear();
      return;
    }
    const size_t first = ids->size();
    for (size_t start = 0; start < word.size();) {
      size_t end = word.size();
      int32_t found = -1;
      for (; end > start; --end) {
        sub.assign(start ? "##" : "");
        sub.append(word, start, end - start);
        auto it = index_.find(sub);
        if (it != index_.end()) { found = it->second; break; }
      }
      if (found < 0) {  // the whole word is [UNK]
        ids->resize(first);
        ids->push_back(unk_);
        break;
      }
      ids->push_back(found);
      start = end;
    }
    word.clear();
  };
  for (unsigned char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      flush();
    } else if (c < 0x20 || c == 0x7f) {
      continue;
    } else if ((c >= 33 && c <= 47) || (c >= 58 && c <= 64) || (c >= 91 && c <= 96) || (c >= 123 && c <= 126)) {
      flush();
      word.assign(1, char(c));
      flush();
    } else {
      word += (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : char(c);
    }
  }
  flush();
}

int32_t WordPiece::id(const std::string& token) const {
  auto it = index_.find(token);
  return it == index_.end() ? unk_ : it->second;
}

}  // namespace navforge
