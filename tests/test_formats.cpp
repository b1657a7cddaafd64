// Atomic files, SHA-256, shards (safetensors) and manifests.
#include <fstream>

#include <nlohmann/json.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/error.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/partial_dataset.h"
#include "navforge/formats/sha256.h"
#include "navforge/formats/sharded_output.h"
#include "navforge/formats/shard.h"

#include "test_util.h"

using namespace navforge;
using navforge::test::TempDir;

// Items reach consume in order, whatever the thread count and however long each takes to
// produce; an exception on either side stops the pipeline and reaches the caller.
TEST(OrderedPipeline, ConsumesInOrderAndPassesExceptionsOn) {
  for (int threads : {1, 2, 3, 8}) {
    for (size_t n : {size_t(0), size_t(1), size_t(5), size_t(200)}) {
      std::string joined, want;
      for (size_t i = 0; i < n; ++i) want += std::to_string(i) + ",";
      ordered_pipeline(
          n, threads,
          [](size_t i, std::string& out) {
            volatile uint64_t spin = 0;  // uneven work: later items often finish first
            for (uint64_t k = 0; k < (i * 7919) % 50000; ++k) spin = spin + k;
            out += std::to_string(i) + ",";
          },
          [&](size_t i, const std::string& piece) {
            EXPECT_EQ(piece, std::to_string(i) + ",");
            joined += piece;
          });
      EXPECT_EQ(joined, want) << threads << " threads, " << n << " items";
    }
    EXPECT_THROW(ordered_pipeline(
                     100, threads, [](size_t i, std::string&) { if (i == 37) throw std::runtime_error("produce"); },
                     [](size_t, const std::string&) {}),
                 std::runtime_error);
    size_t consumed = 0;
    EXPECT_THROW(ordered_pipeline(
                     100, threads, [](size_t, std::string& out) { out = "x"; },
                     [&](size_t i, const std::string&) {
                       if (i == 10) throw std::runtime_error("consume");
                       ++consumed;
                     }),
                 std::runtime_error);
    EXPECT_EQ(consumed, 10u);
  }
}

TEST(Sha256, MatchesPublishedVectors) {
  // FIPS 180-4 examples.
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 h;  // one million 'a', fed in uneven pieces to exercise the buffering
  std::string chunk(997, 'a');
  size_t left = 1000000;
  while (left) {
    size_t k = std::min(left, chunk.size());
    h.update(chunk.data(), k);
    left -= k;
  }
  EXPECT_EQ(h.hex_digest(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, HardwareAndPortableCodeAgree) {
  if (!sha256_hardware_available()) GTEST_SKIP() << "this CPU has no SHA extensions";
  std::string data;
  uint64_t x = 1;
  for (int i = 0; i < 5000; ++i) data += char((x = x * 6364136223846793005ull + 1442695040888963407ull) >> 56);
  for (size_t len : {0, 1, 55, 56, 63, 64, 65, 127, 128, 1000, 5000}) {
    const std::string hw = sha256_hex(std::string_view(data).substr(0, len));
    sha256_force_portable(true);
    const std::string portable = sha256_hex(std::string_view(data).substr(0, len));
    sha256_force_portable(false);
    EXPECT_EQ(hw, portable) << len;
  }
}

TEST(Sha256, FileAgreesWithCoreutils) {
  TempDir dir;
  std::string text;
  for (int i = 0; i < 100000; ++i) text += char('a' + i % 26);
  test::write_text(dir.file("f"), text);
  auto r = test::run("sha256sum " + dir.file("f"));
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(sha256_file(dir.file("f")), r.output.substr(0, 64));
}

TEST(AtomicFile, CommitRenamesAndAbandonLeavesNothing) {
  TempDir dir;
  {
    AtomicFile f(dir.file("out.txt"));
    f.write("half");
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.txt")));
  }  // destroyed without commit
  EXPECT_EQ(test::count_files(dir.path()), 0);
  write_file_atomic(dir.file("out.txt"), "whole");
  EXPECT_EQ(read_file(dir.file("out.txt")), "whole");
  EXPECT_EQ(test::count_files(dir.path()), 1);
}

TEST(AtomicFile, UnwritableDirectoryIsAnInputError) {
  EXPECT_THROW(write_file_atomic("/nonexistent-dir/x.json", "x"), InputError);
}

namespace {
ShardWriter sample_shard() {
  ShardWriter w;
  std::vector<float> f(6);
  for (int i = 0; i < 6; ++i) f[size_t(i)] = 0.5f * float(i);
  std::vector<int64_t> ids = {7, -1, 1LL << 40};
  std::vector<uint8_t> flags = {1, 0, 1, 1, 0};
  std::vector<int16_t> small = {-3, 4};
  w.add("features", {3, 2}, f);
  w.add("ids", {3}, ids);
  w.add("flags", {5}, flags);
  w.add("small", {2}, small);
  w.set_metadata("schema", "navforge.test");
  w.set_metadata("schema_version", "1");
  return w;
}
}  // namespace

TEST(Shard, RoundTripsWithRowAccess) {
  TempDir dir;
  std::string p = dir.file("a.safetensors");
  sample_shard().write(p);
  ShardReader r(p);
  EXPECT_EQ(r.metadata("schema"), "navforge.test");
  auto f = r.tensor("features").as<float>();
  ASSERT_EQ(f.size(), 6u);
  EXPECT_FLOAT_EQ(f[5], 2.5f);
  const auto& t = r.tensor("features");
  EXPECT_EQ(t.rows(), 3);
  EXPECT_EQ(t.row_bytes(), 8u);
  EXPECT_FLOAT_EQ(reinterpret_cast<const float*>(t.row(2))[1], 2.5f);
  EXPECT_THROW(t.row(3), std::out_of_range);
  EXPECT_EQ(r.tensor("ids").as<int64_t>()[2], 1LL << 40);
  EXPECT_EQ(r.tensor("small").as<int16_t>()[0], -3);
  EXPECT_THROW(r.tensor("ids").as<float>(), std::invalid_argument);
  EXPECT_THROW(r.tensor("missing"), InputError);
  // Same content, same bytes.
  EXPECT_EQ(read_file(p), sample_shard().serialize());
}

TEST(Shard, ReadableByNumpyAlone) {
  // The documented layout, parsed by an independent reader: Python with numpy only.
  TempDir dir;
  std::string p = dir.file("a.safetensors");
  sample_shard().write(p);
  std::string script = dir.file("read.py");
  test::write_text(script, R"(
import json, struct, sys
import numpy as np
raw = open(sys.argv[1], 'rb').read()
n = struct.unpack('<Q', raw[:8])[0]
header = json.loads(raw[8:8 + n])
assert header['__metadata__']['schema'] == 'navforge.test'
types = {'F32': '<f4', 'I64': '<i8', 'U8': 'u1', 'I16': '<i2'}
t = {}
for k, v in header.items():
    if k == '__metadata__': continue
    b, e = v['data_offsets']
    t[k] = np.frombuffer(raw[8 + n + b:8 + n + e], dtype=types[v['dtype']]).reshape(v['shape'])
print(t['features'][2, 1], t['ids'].tolist(), t['flags'].tolist(), t['small'].tolist())
)");
  auto r = test::run("/usr/bin/python3 " + script + " " + p);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "2.5 [7, -1, 1099511627776] [1, 0, 1, 1, 0] [-3, 4]\n");
}

namespace {
// Rewrites a valid shard's header with `edit` applied, keeping the data bytes.
std::string with_header(const std::string& shard, const std::function<void(nlohmann::json&)>& edit) {
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= uint64_t(uint8_t(shard[size_t(i)])) << (8 * i);
  auto h = nlohmann::json::parse(shard.substr(8, n));
  edit(h);
  std::string hs = h.dump();
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[size_t(i)] = char((hs.size() >> (8 * i)) & 0xff);
  return out + hs + shard.substr(8 + n);
}

std::string shard_error(const std::string& path, const std::string& bytes) {
  test::write_text(path, bytes);
  try {
    ShardReader r(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Shard, CorruptFilesAreClearErrors) {
  TempDir dir;
  const std::string good = sample_shard().serialize();
  const std::string p = dir.file("bad.safetensors");
  auto expect_error = [&](const std::string& bytes, const std::string& needle) {
    std::string msg = shard_error(p, bytes);
    EXPECT_NE(msg.find(p), std::string::npos) << "message must name the file: " << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << "expected '" << needle << "' in: " << msg;
  };
  expect_error("", "shorter than");
  expect_error(good.substr(0, good.size() - 3), "truncated");
  std::string huge = good;
  huge[6] = 1;  // header length far past the end
  expect_error(huge, "does not fit");
  expect_error(good.substr(0, 8) + std::string(good.size() - 8, 'x'), "malformed JSON");
  expect_error(with_header(good, [](auto& h) { h["ids"]["data_offsets"][1] = 1 << 20; }), "outside");
  expect_error(with_header(good, [](auto& h) { h["ids"]["dtype"] = "F128"; }), "unknown dtype");
  expect_error(with_header(good, [](auto& h) { h["ids"]["dtype"] = "F32"; }), "does not match shape and dtype");
  expect_error(with_header(good, [](auto& h) { h["ids"]["shape"] = {-3}; }), "non-negative");
  expect_error(with_header(good, [](auto& h) {
                 // Point "small" into "ids": same length, overlapping range.
                 auto b = h["ids"]["data_offsets"][0].template get<int>();
                 h["small"]["data_offsets"] = {b, b + 4};
               }),
               "overlap");
  expect_error(with_header(good, [](auto& h) { h["__metadata__"]["schema"] = 3; }), "must be a string");
  EXPECT_EQ(test::count_files(dir.path()), 1);
}

TEST(Manifest, RoundTripsAndVerifiesShards) {
  TempDir dir;
  sample_shard().write(dir.file("shard-00000.safetensors"));
  Manifest m;
  m.schema = "navforge.test";
  m.schema_version = 1;
  m.shards.push_back(describe_shard(dir.path().string(), "shard-00000.safetensors", 3));
  m.provenance.tool = "test";
  m.provenance.version = "0";
  m.provenance.seed = 42;
  m.provenance.arguments["min_edges"] = 4;
  write_manifest(dir.path().string(), m);
  Manifest back = read_manifest(dir.path().string());
  EXPECT_EQ(manifest_to_json(back), manifest_to_json(m));
  EXPECT_EQ(back.total_records(), 3);
  EXPECT_EQ(back.shards[0].sha256, sha256_file(dir.file("shard-00000.safetensors")));
  verify_shard(dir.path().string(), back.shards[0], true);

  // A changed shard of the same size fails the hash check; a shorter one the size check.
  std::string bytes = read_file(dir.file("shard-00000.safetensors"));
  bytes.back() ^= 1;
  test::write_text(dir.file("shard-00000.safetensors"), bytes);
  verify_shard(dir.path().string(), back.shards[0], false);
  EXPECT_THROW(verify_shard(dir.path().string(), back.shards[0], true), InputError);
  test::write_text(dir.file("shard-00000.safetensors"), bytes.substr(1));
  EXPECT_THROW(verify_shard(dir.path().string(), back.shards[0], false), InputError);

  // A manifest whose totals disagree is rejected.
  std::string text = read_file(manifest_path(dir.path().string()));
  auto pos = text.find("\"total_records\": 3");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 18, "\"total_records\": 4");
  test::write_text(manifest_path(dir.path().string()), text);
  EXPECT_THROW(read_manifest(dir.path().string()), InputError);
}

// The core every typed dataset reader stands on: schema and version checked, shards verified,
// rows of all shards indexed as one sequence (an empty shard holds no row).
TEST(DatasetReader, ChecksSchemaAndVersionAndIndexesRowsAcrossShards) {
  TempDir dir;
  Manifest m;
  m.schema = "navforge.test";
  m.schema_version = 2;
  m.provenance.tool = "test";
  m.provenance.version = "0";
  for (int64_t rows : {2, 0, 3}) {
    ShardWriter w;
    w.add<int32_t>("x", {rows}, std::vector<int32_t>(size_t(rows), int32_t(rows)));
    const std::string name = "shard-" + std::to_string(m.shards.size()) + ".safetensors";
    w.write(dir.file(name));
    m.shards.push_back(describe_shard(dir.path().string(), name, rows));
  }
  write_manifest(dir.path().string(), m);
  const std::string d = dir.path().string();
  const DatasetReader r(d, DatasetKind{"navforge.test", 1, 2, "a test set"}, true);
  EXPECT_EQ(r.size(), 5);
  EXPECT_EQ(r.shard_count(), 3u);
  EXPECT_EQ(r.locate(0), (std::pair<size_t, int64_t>{0, 0}));
  EXPECT_EQ(r.locate(1), (std::pair<size_t, int64_t>{0, 1}));
  EXPECT_EQ(r.locate(2), (std::pair<size_t, int64_t>{2, 0}));  // past the empty shard
  EXPECT_EQ(r.locate(4), (std::pair<size_t, int64_t>{2, 2}));
  EXPECT_THROW(r.locate(5), std::out_of_range);
  EXPECT_THROW(r.locate(-1), std::out_of_range);
  EXPECT_EQ(r.shard(2).tensor("x").shape, (std::vector<int64_t>{3}));
  EXPECT_EQ(r.file("a.bin"), d + "/a.bin");
  std::string msg = test::input_error_of([&] { DatasetReader(d, DatasetKind{"navforge.other", 1, 2, "another set"}); });
  EXPECT_NE(msg.find("'navforge.test' is not another set"), std::string::npos) << msg;
  msg = test::input_error_of([&] { DatasetReader(d, DatasetKind{"navforge.test", 3, 4, "a test set"}); });
  EXPECT_NE(msg.find("version 2 is not supported"), std::string::npos) << msg;
  EXPECT_NE(msg.find(manifest_path(d)), std::string::npos) << msg;
  // A shard changed after the manifest was written: named when hashes are checked.
  std::string bytes = read_file(dir.file("shard-2.safetensors"));
  bytes.back() ^= 1;
  test::write_text(dir.file("shard-2.safetensors"), bytes);
  EXPECT_NO_THROW(DatasetReader(d, DatasetKind{"navforge.test", 1, 2, "a test set"}, false));
  msg = test::input_error_of([&] { DatasetReader(d, DatasetKind{"navforge.test", 1, 2, "a test set"}, true); });
  EXPECT_NE(msg.find("shard-2.safetensors"), std::string::npos) << msg;
}

TEST(AtomicFile, StaleTemporariesOfKilledWritersAreRemoved) {
  navforge::test::TempDir dir;
  navforge::write_file_atomic(dir.file("keep.safetensors"), "a");
  navforge::write_file_atomic(dir.file("keep.tmp-notapid"), "b");  // not AtomicFile's pattern
  navforge::write_file_atomic(dir.file("shard-00001.safetensors.tmp-12345"), "c");
  EXPECT_EQ(navforge::remove_stale_temporaries(dir.path().string()), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir.file("keep.safetensors")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("keep.tmp-notapid")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("shard-00001.safetensors.tmp-12345")));
}

TEST(PartialDataset, KeepsItsRunsShardsRefusesOthersAndAppearsWhole) {
  navforge::test::TempDir dir;
  const std::string out = dir.file("set");
  auto shard = [&](const std::string& name, const std::string& run) {
    ShardWriter w;
    const int32_t x[2] = {1, 2};
    w.add_borrowed("x", DType::I32, {2}, x, sizeof x);
    w.set_metadata("run", run);
    w.write(out + ".partial/" + name);
  };
  {
    PartialDataset p(out, "run-a", 0, 2);
    EXPECT_TRUE(p.mine(0));
    EXPECT_FALSE(p.mine(1));
    EXPECT_FALSE(std::filesystem::exists(p.tmp())) << "nothing is created before prepare()";
    p.prepare();
    shard("s0.safetensors", "run-a");
    EXPECT_TRUE(p.have("s0.safetensors"));
    EXPECT_FALSE(p.have("s1.safetensors"));
    EXPECT_FALSE(p.finish({"s0.safetensors", "s1.safetensors"}, [](const std::string&) { FAIL(); }));
  }
  shard("s1.safetensors", "run-b");  // another run's shard
  EXPECT_THROW(PartialDataset(out, "run-a"), InputError);
  shard("s1.safetensors", "run-a");
  PartialDataset p(out, "run-a");
  write_file_atomic(p.tmp() + "/s2.safetensors.tmp-999", "half");  // a killed writer's leftover
  EXPECT_TRUE(p.finish({"s0.safetensors", "s1.safetensors"},
                       [](const std::string& tmp) { write_file_atomic(tmp + "/manifest.json", "{}"); }));
  EXPECT_TRUE(std::filesystem::exists(out + "/manifest.json"));
  EXPECT_FALSE(std::filesystem::exists(out + "/s2.safetensors.tmp-999"));
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  EXPECT_THROW(PartialDataset(out, "run-a"), InputError);  // finished: the folder exists
}

// A finished dataset whose manifest names its run (a feature store) is this run's: nothing to do;
// another run's is refused by name. A writer without a run (an import) starts from an empty
// .partial and removes it when it fails.
TEST(PartialDataset, KnowsItsFinishedRunAndAnEmptyRunStartsFresh) {
  navforge::test::TempDir dir;
  const std::string out = dir.file("store");
  std::filesystem::create_directories(out);
  Manifest m;
  m.schema = "navforge.features";
  m.schema_version = 3;
  m.extra["run"] = "run-a";
  write_manifest(out, m);
  EXPECT_TRUE(PartialDataset(out, "run-a").finished());
  try {
    PartialDataset(out, "run-b");
    ADD_FAILURE() << "another run's finished dataset was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other options or inputs"), std::string::npos) << e.what();
  }
  const std::string import = dir.file("import");
  std::filesystem::create_directories(import + ".partial");
  write_file_atomic(import + ".partial/features-00007.safetensors", "a killed import's shard");
  PartialDataset fresh(import, "");
  EXPECT_FALSE(fresh.finished());
  fresh.prepare();
  EXPECT_TRUE(std::filesystem::is_directory(fresh.tmp()));
  EXPECT_FALSE(std::filesystem::exists(fresh.tmp() + "/features-00007.safetensors"));
  fresh.abandon();
  EXPECT_FALSE(std::filesystem::exists(fresh.tmp()));
}

// The sharded-stage driver: two processes of one run split four shards (s % 2); the second to
// finish writes the manifest with every entry in shard order, its own as written and the other's
// hashed again; a rerun after a torn shard makes only that one and says it was damaged.
TEST(ShardedOutput, SplitsShardsResumesAndFinishesWithEveryEntryInOrder) {
  navforge::test::TempDir dir;
  const std::string out = dir.file("set");
  auto name = [](size_t s) { return "part-" + std::to_string(s) + ".safetensors"; };
  auto write = [](ShardedOutput& o, size_t s) {
    o.write_shard(s, int64_t(s) + 1, [&](const std::string& path) {
      ShardWriter w;
      std::vector<int32_t> x(s + 1, int32_t(s));
      w.add_borrowed("x", DType::I32, {int64_t(x.size())}, x.data(), x.size() * 4);
      w.set_metadata("run", o.run());
      w.write(path);
    });
  };
  std::vector<ShardEntry> seen;
  auto fill = [&](const std::string& tmp, const std::vector<ShardEntry>& entries) {
    seen = entries;
    write_file_atomic(tmp + "/manifest.json", "{}");
  };
  auto records = [](size_t s, const std::string&) { return int64_t(s) + 1; };
  {
    ShardedOutput first(out, "run-a", 0, 2, 4, name);
    EXPECT_EQ(first.todo(), (std::vector<size_t>{0, 2}));
    EXPECT_FALSE(std::filesystem::exists(out + ".partial")) << "nothing is created before the first shard";
    parallel_for(first.todo().size(), 2, [&](size_t k) { write(first, first.todo()[k]); });
    EXPECT_FALSE(first.finish(2, records, fill)) << "shards 1 and 3 are still to come";
  }
  ShardedOutput second(out, "run-a", 1, 2, 4, name);
  EXPECT_EQ(second.todo(), (std::vector<size_t>{1, 3}));
  EXPECT_EQ(second.reused(), 0);
  write(second, 1);
  std::filesystem::resize_file(out + ".partial/part-1.safetensors", 10);  // torn
  ShardedOutput again(out, "run-a", 1, 2, 4, name);
  EXPECT_EQ(again.todo(), (std::vector<size_t>{1, 3}));
  EXPECT_EQ(again.damaged(), (std::vector<size_t>{1}));
  write(again, 1);
  write(again, 3);
  ASSERT_TRUE(again.finish(2, records, fill));
  ASSERT_EQ(seen.size(), 4u);
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_EQ(seen[s].file, name(s));
    EXPECT_EQ(seen[s].records, int64_t(s) + 1);
    EXPECT_EQ(seen[s].sha256, sha256_file(out + "/" + name(s))) << name(s);
  }
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
}
