// Hostile input (issue 19's nine findings), one regression test each: every reader refuses with a
// named InputError (tools: exit 1, the file named) instead of crashing, wrapping or accepting.
#include <filesystem>

#include "navforge/features/feature_store.h"
#include "navforge/features/r2r_tsv.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/shard.h"
#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

std::string nested(int depth, const std::string& inner = "1") {
  return std::string(size_t(depth), '[') + inner + std::string(size_t(depth), ']');
}

// A safetensors file with the given header text (padded with `pad` to 8 bytes) and data.
void write_raw_shard(const std::string& path, std::string header, char pad = ' ', const std::string& data = "") {
  while (header.size() % 8) header += pad;
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[size_t(i)] = char((uint64_t(header.size()) >> (8 * i)) & 0xff);
  write_file_atomic(path, out + header + data);
}


const char* kR2R = R"([{"distance": 5.0, "scan": "s", "path_id": 7, "heading": 0.5, "path": ["a", "b"], "instructions": ["go"]}])";

std::string connectivity_json(const std::string& first_fields) {
  std::string pose = "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]";
  return "[{" + first_fields + "\"image_id\": \"a\", \"pose\": " + pose +
         ", \"included\": true, \"visible\": [false, true], \"unobstructed\": [false, true], \"height\": 1.5},"
         " {\"image_id\": \"b\", \"pose\": " + pose +
         ", \"included\": true, \"visible\": [true, false], \"unobstructed\": [true, false], \"height\": 1.5}]";
}

// 1. A shard whose dtype is a deeply nested value: the message must not recurse through it.
TEST(HostileInput, DeeplyNestedShardHeaderIsNamed) {
  test::TempDir dir;
  const std::string f = dir.file("deep.safetensors");
  write_raw_shard(f, "{\"x\": {\"dtype\": " + nested(100000) + ", \"shape\": [1], \"data_offsets\": [0, 4]}}", ' ', "abcd");
  const auto r = test::run(test::tool("shard-info") + " " + f);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("deep.safetensors"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nested deeper"), std::string::npos) << r.output;
  // An unknown dtype's message quotes a bounded excerpt.
  write_raw_shard(f, "{\"x\": {\"dtype\": \"" + std::string(5000, 'Q') + "\", \"shape\": [1], \"data_offsets\": [0, 4]}}", ' ',
                  "abcd");
  const std::string msg = test::input_error_of([&] { ShardReader s(f); });
  EXPECT_NE(msg.find("unknown dtype"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 400u);
}

// 2. An R2R file with a deeply nested unknown field (the reader keeps unknown fields).
TEST(HostileInput, DeeplyNestedR2RFieldIsNamed) {
  const std::string text = R"([{"distance": 5.0, "scan": "s", "path_id": 7, "heading": 0.5, "path": ["a"], "instructions": [], "x": )" +
                           nested(100000) + "}]";
  const std::string msg = test::input_error_of([&] { parse_r2r(text, "deep_r2r.json"); });
  EXPECT_NE(msg.find("deep_r2r.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nested deeper"), std::string::npos) << msg;
  // Nesting within the limit is kept, as before.
  const std::string ok = R"([{"distance": 5.0, "scan": "s", "path_id": 7, "heading": 0.5, "path": ["a"], "instructions": [], "x": )" +
                         nested(20) + "}]";
  EXPECT_EQ(parse_r2r(ok, "ok.json").at(0).extra.size(), 1u);
}

// A dataset folder with one shard of `rows` rows, its manifest written from `m` after the shard.
std::string make_dataset(const test::TempDir& dir, const std::string& name, int64_t rows, Manifest* m) {
  const std::string d = dir.file(name);
  fs::create_directories(d);
  ShardWriter w;
  std::vector<int32_t> v(size_t(rows), 3);
  w.add("column", {rows}, v);
  w.write(d + "/part-0.safetensors");
  m->schema = "navforge.test";
  m->schema_version = 1;
  m->shards = {describe_shard(d, "part-0.safetensors", rows)};
  m->provenance.tool = "test";
  m->provenance.version = "0";
  return d;
}

// A one-field dataset whose manifest.json has `from` replaced by `to`: shard-info --dataset must
// refuse it with exit 1, naming the manifest.
void expect_edited_manifest_refused(const test::TempDir& dir, const std::string& from, const std::string& to) {
  Manifest m;
  const std::string d = make_dataset(dir, "ds", 4, &m);
  write_manifest(d, m);
  std::string text = read_file(manifest_path(d));
  ASSERT_NE(text.find(from), std::string::npos) << from;
  text.replace(text.find(from), from.size(), to);
  write_file_atomic(manifest_path(d), text);
  const auto r = test::run(test::tool("shard-info") + " --dataset " + d);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;
}

// 3. A manifest with a deeply nested provenance.arguments or extra.
TEST(HostileInput, DeeplyNestedManifestIsNamed) {
  test::TempDir dir;
  expect_edited_manifest_refused(dir, "\"arguments\": {}", "\"arguments\": " + nested(100000));
}

// 4. A number out of double range is an input error naming the file, not an internal error.
TEST(HostileInput, NumberOutOfRangeIsNamed) {
  test::TempDir dir;
  std::string c = connectivity_json("");
  c.replace(c.find("\"height\": 1.5"), 13, "\"height\": 1e999");
  EXPECT_NE(test::input_error_of([&] { parse_connectivity(c, "big_conn.json", "s"); }).find("big_conn.json"), std::string::npos);
  std::string r2r = kR2R;
  r2r.replace(r2r.find("5.0"), 3, "1e999");
  EXPECT_NE(test::input_error_of([&] { parse_r2r(r2r, "big_r2r.json"); }).find("big_r2r.json"), std::string::npos);
  expect_edited_manifest_refused(dir, "\"seed\": 0", "\"seed\": 1e999");
}

// 5. Record counts whose sum overflows are refused, not wrapped.
TEST(HostileInput, RecordSumOverflowIsRefused) {
  test::TempDir dir;
  Manifest m;
  const std::string d = make_dataset(dir, "ds", 4, &m);
  m.shards.push_back(m.shards[0]);
  m.shards[1].file = "part-1.safetensors";
  m.shards[0].records = m.shards[1].records = int64_t(1) << 62;
  std::string text = "{\"manifest_version\": 1, \"schema\": \"navforge.test\", \"schema_version\": 1, \"shards\": [";
  for (int i = 0; i < 2; ++i)
    text += std::string(i ? "," : "") + "{\"file\": \"part-" + std::to_string(i) + ".safetensors\", \"records\": " +
            std::to_string(int64_t(1) << 62) + ", \"bytes\": 8, \"sha256\": \"" + std::string(64, '0') + "\"}";
  text += "], \"provenance\": {\"tool\": \"t\", \"version\": \"0\", \"arguments\": {}, \"seed\": 0, \"inputs\": []}}";
  write_file_atomic(manifest_path(d), text);
  const std::string msg = test::input_error_of([&] { read_manifest(d); });
  EXPECT_NE(msg.find("records"), std::string::npos) << msg;
  const auto r = test::run(test::tool("shard-info") + " --dataset " + d + " --hash");
  EXPECT_EQ(r.exit_code, 1) << r.output;
}

// 6. A NUL byte ends nothing: trailing garbage after one, and NUL padding, are refused.
TEST(HostileInput, NulBytesAreRefused) {
  test::TempDir dir;
  const std::string f = dir.file("nul.safetensors");
  const std::string header = "{\"x\": {\"dtype\": \"I32\", \"shape\": [1], \"data_offsets\": [0, 4]}}";
  write_raw_shard(f, header, ' ', "abcd");
  EXPECT_NO_THROW(ShardReader s(f));  // space padding is the format's
  write_raw_shard(f, header + std::string(1, '\0') + "garbage", ' ', "abcd");
  EXPECT_NE(test::input_error_of([&] { ShardReader s(f); }).find("NUL"), std::string::npos);
  write_raw_shard(f, header + std::string(1, '\0'), '\0', "abcd");
  EXPECT_NE(test::input_error_of([&] { ShardReader s(f); }).find("NUL"), std::string::npos);
  const std::string r2r = std::string(kR2R) + std::string(1, '\0') + "garbage";
  EXPECT_NE(test::input_error_of([&] { parse_r2r(r2r, "nul_r2r.json"); }).find("NUL"), std::string::npos);
}

// 7. A duplicate key means what it means to Python's json (the last value), on both of the
// connectivity parser's paths.
TEST(HostileInput, DuplicateKeysTakeTheLastValueEverywhere) {
  // The fast path reads a clean file; a duplicate sends it to the careful path.
  const Connectivity clean = parse_connectivity(connectivity_json(""), "c.json", "s");
  EXPECT_TRUE(clean.viewpoints[0].included);
  const Connectivity dup = parse_connectivity(connectivity_json("\"included\": false, "), "d.json", "s");
  EXPECT_TRUE(dup.viewpoints[0].included) << "the last 'included' (true) must win";
  const Connectivity dup2 = parse_connectivity(connectivity_json("\"height\": 9.0, "), "d.json", "s");
  EXPECT_EQ(dup2.viewpoints[0].height, 1.5);
  std::string text = connectivity_json("");
  text.replace(text.find("\"included\": true"), 16, "\"included\": true, \"included\": false");
  EXPECT_FALSE(parse_connectivity(text, "d.json", "s").viewpoints[0].included);
  // The same rule in every other reader (one parser: parse_json_text).
  EXPECT_EQ(parse_json_text(R"({"a": 1, "a": 2})", "x.json")["a"].get<int>(), 2);
}

// 8. Integers and floats are range-checked, never narrowed.
TEST(HostileInput, NumbersAreCheckedNotNarrowed) {
  test::TempDir dir;
  FeatureStoreInfo info;
  info.views = 36;
  info.dim = 4;
  info.dtype = DType::F32;
  const std::string d = dir.file("store");
  {
    FeatureStoreWriter w(d, info, 8);
    std::vector<float> f(36 * 4, 0.5f);
    w.add("s", "a", f.data());
    w.finish({});
  }
  const std::string good = read_file(manifest_path(d));
  ASSERT_NO_THROW(FeatureStore s(d));
  for (auto [from, to] : std::vector<std::pair<std::string, std::string>>{{"\"views\": 36", "\"views\": 4294967332"},
                                                                          {"\"views\": 36", "\"views\": 36.7"},
                                                                          {"\"image_w\": 640", "\"image_w\": 1e308"},
                                                                          {"\"image_h\": 480", "\"image_h\": 0"},
                                                                          {"\"vfov\": 60", "\"vfov\": -60"}}) {
    std::string text = good;
    ASSERT_NE(text.find(from), std::string::npos) << from << " in " << text;
    text.replace(text.find(from), from.size(), to);
    write_file_atomic(manifest_path(d), text);
    const std::string msg = test::input_error_of([&] { FeatureStore s(d); });
    EXPECT_NE(msg.find("manifest.json"), std::string::npos) << to << ": " << msg;
    EXPECT_NE(msg.find(from.substr(1, from.find('"', 1) - 1)), std::string::npos) << to << ": " << msg;
  }
  // Found by fuzz_tsv: a TSV row's image size past int (6e40) was narrowed.
  const std::string tsv = dir.file("big.tsv");
  write_file_atomic(tsv, "s\ta\t6e40\t480\t60\tAAAAAAAAAAA=\r\n");
  const std::string tsv_msg = test::input_error_of([&] { import_r2r_tsv(tsv, dir.file("tsv_store"), DType::F32, "x", 2); });
  EXPECT_NE(tsv_msg.find("line 1"), std::string::npos) << tsv_msg;
  EXPECT_NE(tsv_msg.find("image_w"), std::string::npos) << tsv_msg;
  EXPECT_FALSE(fs::exists(dir.file("tsv_store")));
  std::string r2r = kR2R;
  r2r.replace(r2r.find("\"path_id\": 7"), 12, "\"path_id\": 9223372036854775808");
  EXPECT_NE(test::input_error_of([&] { parse_r2r(r2r, "id.json"); }).find("path_id"), std::string::npos);
  std::string c = connectivity_json("");
  c.replace(c.find("[1,0,0,0"), 8, "[1e308,0,0,0");
  EXPECT_NE(test::input_error_of([&] { parse_connectivity(c, "pose.json", "s"); }).find("pose"), std::string::npos);
}

// 9. Dataset verification covers every file the manifest names, rows against records,
// duplicates, schema and version.
TEST(HostileInput, DatasetVerificationCoversEverything) {
  test::TempDir dir;
  auto check = [&](const std::string& d, const std::string& want) {
    const auto r = test::run(test::tool("shard-info") + " --dataset " + d + " --hash");
    EXPECT_EQ(r.exit_code, 1) << want << ": " << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << r.output;
  };
  Manifest m;
  // A side file named in extra (the triplet set's instruction table), then corrupted.
  std::string d = make_dataset(dir, "table", 4, &m);
  write_file_atomic(d + "/instructions.safetensors", "0123456789");
  const ShardEntry t = describe_shard(d, "instructions.safetensors", 0);
  m.extra["instruction_table"] = {{"file", t.file}, {"bytes", t.bytes}, {"sha256", t.sha256}};
  write_manifest(d, m);
  auto r = test::run(test::tool("shard-info") + " --dataset " + d + " --hash");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  write_file_atomic(d + "/instructions.safetensors", "0123456780");
  check(d, "instructions.safetensors");
  // Records that are not the shard's rows.
  d = make_dataset(dir, "rows", 4, &m);
  m.shards[0].records = 5;
  write_manifest(d, m);
  check(d, "rows");
  // A shard listed twice.
  d = make_dataset(dir, "twice", 4, &m);
  m.shards.push_back(m.shards[0]);
  write_manifest(d, m);
  check(d, "listed twice");
  // A negative version, an empty schema.
  d = make_dataset(dir, "version", 4, &m);
  m.schema_version = -1;
  write_manifest(d, m);
  check(d, "schema_version");
  d = make_dataset(dir, "schema", 4, &m);
  m.schema = "";
  write_manifest(d, m);
  check(d, "schema");
}

}  // namespace
}  // namespace navforge
