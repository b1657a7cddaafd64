// The pipeline library's pure parts: sentence splitting, the PREVALENT encoding, the reader's
// masking rule, the triplet column table against its documentation. (The stages end to end, their files and the Python reader are checked by
// tests/python/test_pipeline.py.)
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>

#include "navforge/formats/random.h"
#include "navforge/formats/shard.h"
#include "navforge/pipeline/pretrain.h"
#include "navforge/corpus/triplet_columns.h"
#include "test_util.h"

using namespace navforge;
using Strings = std::vector<std::string>;

TEST(Pipeline, SplitSentences) {
  EXPECT_EQ(split_sentences("Walk past the bed. Turn left!  Stop?"), (Strings{"Walk past the bed.", "Turn left!", "Stop?"}));
  EXPECT_EQ(split_sentences("walk 2.5 metres. stop"), (Strings{"walk 2.5 metres.", "stop"}));
  EXPECT_EQ(split_sentences("go on... and stop."), (Strings{"go on...", "and stop."}));
  EXPECT_EQ(split_sentences("  no end  "), (Strings{"no end"}));
  EXPECT_EQ(split_sentences(" . "), (Strings{"."}));
  EXPECT_TRUE(split_sentences("   ").empty());
}

TEST(Pipeline, EncodeInstructionSentencesTruncationPadding) {
  NAVFORGE_NEED_SHARED();
  const WordPiece wp = WordPiece::read(test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt");
  const int cls = wp.cls_id(), sep = wp.sep_id();
  const int walk = wp.id("walk"), stop = wp.id("stop"), dot = wp.id(".");
  bool cut = true;
  EXPECT_EQ(encode_instruction(wp, "Walk. Stop.", true, 0, &cut), (std::vector<int32_t>{cls, walk, dot, sep, stop, dot, sep}));
  EXPECT_FALSE(cut);
  EXPECT_EQ(encode_instruction(wp, "Walk. Stop.", false, 0), (std::vector<int32_t>{cls, walk, dot, stop, dot, sep}));
  EXPECT_EQ(encode_instruction(wp, "Walk. Stop.", true, 9), (std::vector<int32_t>{cls, walk, dot, sep, stop, dot, sep, 0, 0}));
  // Cut: the last slot stays [SEP].
  EXPECT_EQ(encode_instruction(wp, "Walk. Stop.", true, 5, &cut), (std::vector<int32_t>{cls, walk, dot, sep, sep}));
  EXPECT_TRUE(cut);
  EXPECT_EQ(encode_instruction(wp, "", true, 4), (std::vector<int32_t>{cls, sep, 0, 0}));
}

// The documented rule (docs/formats.md) restated: the draws are splitmix64 of consecutive
// counters, so token j of a record does not depend on the others or on the batch it is in.
TEST(Pipeline, MaskDrawsAreCounterBased) {
  const uint64_t base = hash_combine(hash_combine(hash_combine(5, 0x6d61736bull), 2), 17);
  int masked = 0;
  for (uint64_t j = 0; j < 100000; ++j) masked += unit_double(splitmix64(base + 3 * j)) < 0.15;
  EXPECT_NEAR(masked / 100000.0, 0.15, 0.005);
}

// docs/formats.md's table of the triplet shard's tensors names exactly the columns of
// NAVFORGE_TRIPLET_COLUMNS, with their dtypes and shapes: the documentation cannot drift from the
// one description the writer and the readers are generated from.
TEST(Pipeline, TripletColumnsAreTheDocumentedOnes) {
  std::map<std::string, std::string> table;  // name -> "I32 [n, K]"
#define NAVFORGE_DESCRIBE(name, type, per_candidate, padding) \
  table[#name] = std::string(dtype_name(dtype_of<type>())) + (per_candidate ? " [n, K]" : " [n]");
  NAVFORGE_TRIPLET_COLUMNS(NAVFORGE_DESCRIBE)
#undef NAVFORGE_DESCRIBE
  std::ifstream in(std::string(NAVFORGE_SOURCE_DIR) + "/docs/formats.md");
  ASSERT_TRUE(in) << "docs/formats.md";
  std::string line;
  while (std::getline(in, line) && line.find("`triplets-NNNNN.safetensors`") == std::string::npos) {
  }
  ASSERT_TRUE(in) << "docs/formats.md has no triplet shard section";
  std::map<std::string, std::string> documented;
  const std::regex row(R"(^\| ([^|]+) \| (\w+) \| (\[[^\]]+\]) \|)"), name("`(\\w+)`");
  bool in_table = false;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, row)) {
      if (in_table && line.rfind("|", 0) != 0) break;  // the table ended
      continue;
    }
    in_table = true;
    const std::string names = m[1], described = m[2].str() + " " + m[3].str();
    for (std::sregex_iterator it(names.begin(), names.end(), name), end; it != end; ++it)
      documented[(*it)[1]] = described;
  }
  EXPECT_EQ(documented, table);
}
