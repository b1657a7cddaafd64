// The two tokenizers on arbitrary bytes (invalid UTF-8 included): EnvDrop's R2R word tokenizer
// with its decode, BERT's WordPiece (the real bert-base-uncased vocabulary) and PREVALENT's
// instruction encoding with sentence splitting.
#include <cstdlib>

#include "fuzz_util.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/corpus/pretrain_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  static const R2RVocab r2r = R2RVocab::build({"walk past the table and stop at the door", "turn left , then wait ."}, 1);
  static const WordPiece bert = WordPiece::read(NAVFORGE_BERT_VOCAB);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::vector<int32_t> ids = r2r.encode(text, 80);
  if (ids.size() != 80) std::abort();
  (void)r2r.decode(ids);
  for (int32_t id : bert.encode(text))
    if (id < 0 || size_t(id) >= bert.size()) std::abort();
  for (bool split : {false, true}) {
    const std::vector<int32_t> e = encode_instruction(bert, text, split, 80);
    if (e.size() != 80) std::abort();
  }
  return 0;
}
