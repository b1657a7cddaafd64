// The R2R word tokenizer and vocabulary, and BERT WordPiece, against hand-checked cases and
// against independent Python statements of the reference tokenizers.
#include <fstream>

#include <nlohmann/json.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/tokenizer.h"
#include "test_util.h"

using namespace navforge;
using Strings = std::vector<std::string>;

TEST(R2RTokenizer, SplitsLikeEnvDrop) {
  EXPECT_EQ(r2r_split_sentence("Walk down one flight of stairs and stop on the landing. "),
            (Strings{"walk", "down", "one", "flight", "of", "stairs", "and", "stop", "on", "the", "landing", "."}));
  // Punctuation runs become single characters, except runs of dots.
  EXPECT_EQ(r2r_split_sentence("Turn left, then go... Stop!?"),
            (Strings{"turn", "left", ",", "then", "go", "...", "stop", "!", "?"}));
  EXPECT_EQ(r2r_split_sentence("Don't enter the 2nd room"), (Strings{"don", "'", "t", "enter", "the", "2nd", "room"}));
  // A non-word run keeps its inner space after strip (Python's behaviour): ") (" is one token.
  EXPECT_EQ(r2r_split_sentence("left) (right"), (Strings{"left", ") (", "right"}));
  EXPECT_EQ(r2r_split_sentence("  \r\n"), Strings{});
  EXPECT_EQ(r2r_split_sentence("snake_case__x"), (Strings{"snake_case__x"}));
}

TEST(R2RTokenizer, MatchesPythonRegexOnAllOfTrain) {
  NAVFORGE_NEED_SHARED();
  test::TempDir dir;
  std::string script = dir.file("split.py");
  // EnvDrop's Tokenizer.split_sentence, verbatim in Python.
  test::write_text(script, R"(
import json, re, string, sys
R = re.compile(r'(\W+)')
def split(sentence):
    toks = []
    for word in [s.strip().lower() for s in R.split(sentence.strip()) if len(s.strip()) > 0]:
        if all(c in string.punctuation for c in word) and not all(c in '.' for c in word):
            toks += list(word)
        else:
            toks.append(word)
    return toks
out = [split(i) for p in json.load(open(sys.argv[1])) for i in p['instructions']]
json.dump(out, open(sys.argv[2], 'w'))
)");
  auto r = test::run("/usr/bin/python3 " + script + " " + test::r2r_file("train") + " " + dir.file("out.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto expected = nlohmann::json::parse(read_file(dir.file("out.json")));
  size_t k = 0, mismatches = 0;
  for (auto& p : read_r2r(test::r2r_file("train")))
    for (auto& ins : p.instructions) {
      if (r2r_split_sentence(ins) != expected[k].get<Strings>() && mismatches++ < 3)
        ADD_FAILURE() << "instruction " << k << ": " << ins;
      ++k;
    }
  EXPECT_EQ(k, 14039u);
  EXPECT_EQ(mismatches, 0u);
}

TEST(R2RVocab, ReadsTrainVocabAndEncodesLikeEnvDrop) {
  NAVFORGE_NEED_SHARED();
  auto v = R2RVocab::read(test::shared_dir() + "/data/r2r/train_vocab.txt");
  EXPECT_EQ(v.size(), 992u);  // 991 words + <BOS>
  EXPECT_EQ(v.bos(), 991);
  EXPECT_EQ(v.id("the"), 3);
  EXPECT_EQ(v.id("zzzunknown"), R2RVocab::kUnk);
  auto ids = v.encode("Walk to the zzzunknown.", 10);
  EXPECT_EQ(ids, (std::vector<int32_t>{991, v.id("walk"), v.id("to"), 3, 1, 4, 2, 0, 0, 0}));
  EXPECT_EQ(v.decode(ids), "walk to the <UNK> .");
  // Too long: cut, with EOS in the last slot.
  auto cut = v.encode("the the the the the the", 5);
  EXPECT_EQ(cut, (std::vector<int32_t>{991, 3, 3, 3, 2}));
}

TEST(R2RVocab, BuildingFromTrainGivesTheReleasedWords) {
  NAVFORGE_NEED_SHARED();
  std::vector<std::string> instructions;
  for (auto& p : read_r2r(test::r2r_file("train")))
    instructions.insert(instructions.end(), p.instructions.begin(), p.instructions.end());
  auto built = R2RVocab::build(instructions, 5);
  auto released = R2RVocab::read(test::shared_dir() + "/data/r2r/train_vocab.txt");
  std::set<std::string> a(built.words().begin(), built.words().end());
  std::set<std::string> b(released.words().begin(), released.words().end());
  // The released file was counted on an earlier R2R train: its one extra word, "tot", does
  // not occur in this release at all. Every other word agrees.
  b.erase("tot");
  EXPECT_EQ(a, b);
  EXPECT_EQ(built.words()[3], "the");
}

TEST(WordPiece, HandCheckedCases) {
  NAVFORGE_NEED_SHARED();
  auto wp = WordPiece::read(test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt");
  EXPECT_EQ(wp.size(), 30522u);
  EXPECT_EQ(wp.cls_id(), 101);
  EXPECT_EQ(wp.sep_id(), 102);
  EXPECT_EQ(wp.mask_id(), 103);
  EXPECT_EQ(wp.pad_id(), 0);
  EXPECT_EQ(wp.unk_id(), 100);
  EXPECT_EQ(wp.tokenize("Take the 2nd left (not the 1st!) -- then wait..."),
            (Strings{"take", "the", "2nd", "left", "(", "not", "the", "1st", "!", ")", "-", "-", "then", "wait", ".", ".", "."}));
  // Accents are stripped after lower-casing.
  EXPECT_EQ(wp.tokenize("CAFÉ naïve"), (Strings{"cafe", "naive"}));
  EXPECT_EQ(WordPiece::basic_tokenize("Ångström\u00a0ÜBER"), (Strings{"angstrom", "uber"}));
  // Longest match first, continuation pieces marked ##.
  EXPECT_EQ(wp.tokenize("staircases"), (Strings{"staircase", "##s"}));
  // A word over 100 characters is [UNK]; one of 100 is split normally.
  EXPECT_EQ(wp.tokenize(std::string(101, 'a')), Strings{"[UNK]"});
  EXPECT_NE(wp.tokenize(std::string(100, 'b')), Strings{"[UNK]"});
  EXPECT_EQ(wp.encode("walk"), (std::vector<int32_t>{wp.id("walk")}));
}

TEST(WordPiece, MatchesCheckedInReferenceIds) {
  NAVFORGE_NEED_SHARED();
  auto wp = WordPiece::read(test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt");
  auto cases = nlohmann::json::parse(read_file(std::string(NAVFORGE_SOURCE_DIR) + "/tests/data/wordpiece_cases.json"));
  ASSERT_GE(cases.size(), 60u);
  for (auto& c : cases)
    EXPECT_EQ(wp.encode(c["text"].get<std::string>()), c["ids"].get<std::vector<int32_t>>()) << c["text"];
}

// encode() takes a byte-level path for ASCII text; it must agree with the general (Unicode) path.
TEST(WordPiece, AsciiPathAgreesWithGeneralPath) {
  NAVFORGE_NEED_SHARED();
  auto wp = WordPiece::read(test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt");
  std::vector<std::string> texts = {"", " ", "Walk UP the stairs.", "turn\tleft\r\nthen\x0bright\x01now\x7f!",
                                    "go (2.5m) -> the 'blue' door; stop:here?", "xqzxqzjjj qwxyzzy",
                                    std::string(101, 'a') + " b", std::string(100, 'a'), "a--b,,c..d", "~`^_|{}[]@#$%&*+=<>"};
  for (auto& p : read_r2r(test::r2r_file("val_seen")))
    for (auto& t : p.instructions) texts.push_back(t);
  for (const std::string& t : texts) {
    std::vector<int32_t> general;
    for (auto& tok : wp.tokenize(t)) general.push_back(wp.id(tok));
    EXPECT_EQ(wp.encode(t), general) << t;
  }
}

TEST(WordPiece, MatchesPythonReferenceOnAllOfTrain) {
  NAVFORGE_NEED_SHARED();
  test::TempDir dir;
  auto wp = WordPiece::read(test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt");
  std::vector<std::string> texts;
  for (auto& p : read_r2r(test::r2r_file("train"))) texts.insert(texts.end(), p.instructions.begin(), p.instructions.end());
  std::string in;
  for (auto& t : texts) in += nlohmann::json(t).dump() + "\n";
  test::write_text(dir.file("in.jsonl"), in);
  auto r = test::run("/usr/bin/python3 " + std::string(NAVFORGE_SOURCE_DIR) + "/tests/reference/wordpiece_reference.py " +
                     test::shared_dir() + "/data/bert/bert-base-uncased-vocab.txt < " + dir.file("in.jsonl") + " > " +
                     dir.file("out.jsonl"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream out(dir.file("out.jsonl"));
  std::string line;
  size_t k = 0, mismatches = 0;
  while (std::getline(out, line)) {
    ASSERT_LT(k, texts.size());
    if (wp.encode(texts[k]) != nlohmann::json::parse(line).get<std::vector<int32_t>>() && mismatches++ < 3)
      ADD_FAILURE() << "instruction " << k << ": " << texts[k];
    ++k;
  }
  EXPECT_EQ(k, texts.size());
  EXPECT_EQ(mismatches, 0u);
}
