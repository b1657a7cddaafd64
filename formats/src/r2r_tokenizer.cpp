#include <algorithm>
#include <cctype>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/tokenizer.h"

namespace navforge {
namespace {
// Python's \w on ASCII, plus every byte of a multi-byte UTF-8 character.
bool is_word_byte(unsigned char c) { return std::isalnum(c) || c == '_' || c >= 0x80; }
// What Python's str.strip() removes in ASCII.
bool is_strip_space(unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r') || (c >= 0x1c && c <= 0x1f); }
bool is_python_punct(unsigned char c) { return c < 0x80 && std::ispunct(c); }  // string.punctuation

std::string_view strip(std::string_view s) {
  while (!s.empty() && is_strip_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_strip_space(s.back())) s.remove_suffix(1);
  return s;
}
}  // namespace

std::vector<std::string> r2r_split_sentence(std::string_view sentence) {
  std::vector<std::string> toks;
  sentence = strip(sentence);
  // re.split(r'(\W+)') alternates runs of word and non-word characters; each run is then
  // stripped and lower-cased, and empty ones dropped.
  for (size_t i = 0; i < sentence.size();) {
    bool word = is_word_byte(sentence[i]);
    size_t j = i;
    while (j < sentence.size() && is_word_byte(sentence[j]) == word) ++j;
    std::string_view run = strip(sentence.substr(i, j - i));
    i = j;
    if (run.empty()) continue;
    std::string tok(run);
    for (auto& c : tok) c = char(std::tolower(static_cast<unsigned char>(c)));
    bool all_punct = std::all_of(tok.begin(), tok.end(), [](char c) { return is_python_punct(c); });
    bool all_dots = std::all_of(tok.begin(), tok.end(), [](char c) { return c == '.'; });
    if (all_punct && !all_dots)
      for (char c : tok) toks.emplace_back(1, c);
    else
      toks.push_back(std::move(tok));
  }
  return toks;
}

R2RVocab::R2RVocab(std::vector<std::string> words) : words_(std::move(words)) {
  if (words_.size() < 3 || words_[0] != "<PAD>" || words_[1] != "<UNK>" || words_[2] != "<EOS>")
    throw InputError("", "", "a vocabulary must start with <PAD>, <UNK>, <EOS>");
  if (std::find(words_.begin(), words_.end(), "<BOS>") == words_.end()) words_.push_back("<BOS>");
  for (size_t i = 0; i < words_.size(); ++i)
    if (!index_.emplace(words_[i], int(i)).second)
      throw InputError("", "word " + std::to_string(i), "'" + words_[i] + "' appears twice in the vocabulary");
  bos_ = index_.at("<BOS>");
}

R2RVocab R2RVocab::read(const std::string& file) {
  std::vector<std::string> words = read_lines(file);
  for (size_t i = 0; i < words.size(); ++i) {
    if (!words[i].empty() && words[i].back() == '\r') words[i].pop_back();
    if (words[i].empty()) throw InputError(file, "line " + std::to_string(i + 1), "empty word");
  }
  try {
    return R2RVocab(std::move(words));
  } catch (const InputError& e) {
    throw InputError(file, e.record(), e.what());
  }
}

R2RVocab R2RVocab::build(const std::vector<std::string>& instructions, int min_count) {
  std::unordered_map<std::string, std::pair<int64_t, size_t>> count;  // word -> (count, first seen)
  for (auto& s : instructions)
    for (auto& w : r2r_split_sentence(s)) {
      auto it = count.try_emplace(w, 0, count.size()).first;
      ++it->second.first;
    }
  std::vector<std::pair<std::string, std::pair<int64_t, size_t>>> order(count.begin(), count.end());
  std::sort(order.begin(), order.end(), [](auto& a, auto& b) {
    return a.second.first != b.second.first ? a.second.first > b.second.first : a.second.second < b.second.second;
  });
  std::vector<std::string> words = {"<PAD>", "<UNK>", "<EOS>"};
  for (auto& [w, c] : order) {
    if (c.first < min_count) break;
    if (w != "<PAD>" && w != "<UNK>" && w != "<EOS>" && w != "<BOS>") words.push_back(w);
  }
  return R2RVocab(std::move(words));
}

int R2RVocab::id(const std::string& word) const {
  auto it = index_.find(word);
  return it == index_.end() ? kUnk : it->second;
}

std::vector<int32_t> R2RVocab::encode(std::string_view sentence, size_t max_length) const {
  std::vector<int32_t> ids = {bos_};
  for (auto& w : r2r_split_sentence(sentence)) ids.push_back(id(w));
  ids.push_back(kEos);
  if (ids.size() > max_length) {
    ids.resize(max_length);
    if (max_length) ids.back() = kEos;
  }
  ids.resize(max_length, kPad);
  return ids;
}

std::string R2RVocab::decode(const std::vector<int32_t>& ids) const {
  std::string out;
  for (int32_t i : ids) {
    if (i == kEos || i == kPad) break;
    if (i == bos_) continue;
    if (!out.empty()) out += ' ';
    out += (i >= 0 && size_t(i) < words_.size()) ? words_[size_t(i)] : "<UNK>";
  }
  return out;
}

std::string R2RVocab::to_text() const {
  std::string out;
  for (auto& w : words_)
    if (w != "<BOS>") out += w + "\n";
  return out;
}

}  // namespace navforge
