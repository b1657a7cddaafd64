#pragma once
// The two tokenizers of VLN data.
//
// R2RVocab: the word tokenizer of the R2R/EnvDrop speakers and followers. Splits on the regex
// (\W+), lower-cases, splits punctuation runs into single characters except runs of '.'.
// Specials <PAD>=0, <UNK>=1, <EOS>=2, and <BOS> appended after the vocabulary file's words.
//
// WordPiece: bert-base-uncased's tokenizer (BasicTokenizer with lower-casing and accent
// stripping, then greedy longest-match-first WordPiece; a word over 100 characters is [UNK]).
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace navforge {

// EnvDrop's Tokenizer.split_sentence. Bytes >= 0x80 count as word characters (R2R is ASCII;
// Python's \w would also take non-ASCII letters).
std::vector<std::string> r2r_split_sentence(std::string_view sentence);

class R2RVocab {
 public:
  static constexpr int kPad = 0, kUnk = 1, kEos = 2;
  // One word per line; the first three must be <PAD>, <UNK>, <EOS>. <BOS> is appended when absent.
  static R2RVocab read(const std::string& file);
  // EnvDrop's build_vocab: the specials, then every word with count >= min_count, most common
  // first, ties in order of first appearance.
  static R2RVocab build(const std::vector<std::string>& instructions, int min_count = 5);
  explicit R2RVocab(std::vector<std::string> words);

  int bos() const { return bos_; }
  size_t size() const { return words_.size(); }
  const std::vector<std::string>& words() const { return words_; }
  int id(const std::string& word) const;  // kUnk when absent
  // BOS + ids + EOS; padded with PAD to max_length, or cut with EOS in the last slot.
  std::vector<int32_t> encode(std::string_view sentence, size_t max_length = 80) const;
  // Words up to the first EOS, without BOS and PAD, joined by spaces.
  std::string decode(const std::vector<int32_t>& ids) const;
  // The words, one per line, without the appended <BOS> (the format of train_vocab.txt).
  std::string to_text() const;

 private:
  std::vector<std::string> words_;
  std::unordered_map<std::string, int> index_;
  int bos_ = -1;
};

class WordPiece {
 public:
  static WordPiece read(const std::string& vocab_file);  // one token per line, id = line number
  explicit WordPiece(std::vector<std::string> tokens, const std::string& file_for_errors = "vocabulary");

  std::vector<std::string> tokenize(std::string_view text) const;
  std::vector<int32_t> encode(std::string_view text) const;  // ids of tokenize(), no specials
  int32_t id(const std::string& token) const;                // [UNK]'s id when absent
  const std::string& token(int32_t id) const { return tokens_.at(size_t(id)); }
  size_t size() const { return tokens_.size(); }
  const std::vector<std::string>& tokens() const { return tokens_; }
  int32_t pad_id() const { return pad_; }
  int32_t unk_id() const { return unk_; }
  int32_t cls_id() const { return cls_; }
  int32_t sep_id() const { return sep_; }
  int32_t mask_id() const { return mask_; }

  // BERT's BasicTokenizer alone: the words WordPiece then splits.
  static std::vector<std::string> basic_tokenize(std::string_view text);

 private:
  void wordpiece(const std::u32string& word, std::vector<std::string>* out) const;
  void encode_ascii(std::string_view text, std::vector<int32_t>* ids) const;
  std::vector<std::string> tokens_;
  std::unordered_map<std::string, int32_t> index_;
  int32_t pad_ = -1, unk_ = -1, cls_ = -1, sep_ = -1, mask_ = -1;
};

}  // namespace navforge
