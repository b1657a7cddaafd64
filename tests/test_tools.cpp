// The executables as users call them: exit codes, messages, outputs, nothing left on failure; and
// the option helpers they share.
#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/shard.h"
#include "test_util.h"

using namespace navforge;
using navforge::test::run;
using navforge::test::TempDir;

namespace {
std::string sample_paths() { return test::tool("sample-paths"); }

// A world of grid houses to break in various ways.
std::string make_world(const TempDir& dir) {
  auto r = run(test::tool("make-grid-world") + " --houses 2 --min-side 4 --max-side 5 -o " + dir.file("world"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir.file("world");
}

// Runs a command that must fail with exit 1, a message containing each needle, and no output.
void expect_input_error(const TempDir& dir, const std::string& args, const std::vector<std::string>& needles) {
  auto r = run(sample_paths() + " " + args + " -o " + dir.file("out/paths.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (auto& n : needles) EXPECT_NE(r.output.find(n), std::string::npos) << "expected '" << n << "' in: " << r.output;
  EXPECT_EQ(test::count_files(dir.path() / "out"), 0) << "a failed run left output behind";
}
}  // namespace

TEST(SamplePathsTool, HelpVersionAndUsage) {
  EXPECT_EQ(run(sample_paths() + " --help").exit_code, 0);
  auto v = run(sample_paths() + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.output.find("navforge"), std::string::npos);
  EXPECT_EQ(run(sample_paths() + " --no-such-flag").exit_code, 1);
  EXPECT_EQ(run(sample_paths()).exit_code, 1);  // required options missing
}

TEST(SamplePathsTool, OutputIsByteIdenticalAcrossThreadsAndShards) {
  TempDir dir;
  std::string world = make_world(dir);
  std::string base = sample_paths() + " --connectivity " + world + " --min-edges 2 --max-edges 5 --min-distance 3 -n 200 --seed 9";
  ASSERT_EQ(run(base + " --threads 1 -o " + dir.file("a.json")).exit_code, 0);
  ASSERT_EQ(run(base + " --threads 2 -o " + dir.file("b.json")).exit_code, 0);
  EXPECT_EQ(read_file(dir.file("a.json")), read_file(dir.file("b.json")));
  std::vector<R2RPath> joined;
  for (int s = 0; s < 4; ++s) {
    std::string f = dir.file("s" + std::to_string(s) + ".json");
    ASSERT_EQ(run(base + " --shard " + std::to_string(s) + " --num-shards 4 -o " + f).exit_code, 0);
    auto part = read_r2r(f);
    joined.insert(joined.end(), part.begin(), part.end());
  }
  EXPECT_EQ(r2r_to_json(joined), read_file(dir.file("a.json")));
  auto paths = read_r2r(dir.file("a.json"));
  EXPECT_EQ(paths.size(), 200u);
  EXPECT_EQ(paths.front().path_id, 1'000'000);
  EXPECT_EQ(paths.back().path_id, 1'000'199);
}

TEST(SamplePathsTool, StatsReportAndFixedHeading) {
  TempDir dir;
  std::string world = make_world(dir);
  auto r = run(sample_paths() + " --connectivity " + world + " --min-edges 2 --min-distance 0 --all --heading 1.5 --stats -o " +
               dir.file("p.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mean edges"), std::string::npos);
  for (auto& p : read_r2r(dir.file("p.json"))) ASSERT_EQ(p.heading, 1.5);
}

TEST(SamplePathsTool, MalformedConnectivityIsNamed) {
  TempDir dir;
  std::string world = make_world(dir);
  std::string f = world + "/grid001_connectivity.json";
  std::string text = read_file(f);
  test::write_text(f, text.substr(0, text.size() / 2));
  std::filesystem::create_directories(dir.path() / "out");
  expect_input_error(dir, "--connectivity " + world + " -n 5", {"grid001_connectivity.json", "byte", "truncated"});
}

TEST(SamplePathsTool, AsymmetricGraphIsNamed) {
  TempDir dir;
  std::string world = make_world(dir);
  std::string f = world + "/grid000_connectivity.json";
  std::string text = read_file(f);
  // The first viewpoint's first "true" in unobstructed becomes false; its twin stays true.
  size_t at = text.find("\"unobstructed\":[");
  size_t t = text.find("true", at);
  text.replace(t, 4, "false");
  test::write_text(f, text);
  std::filesystem::create_directories(dir.path() / "out");
  expect_input_error(dir, "--connectivity " + world + " -n 5",
                     {"grid000_connectivity.json", "viewpoint 0 (grid000_r00_c00)", "not symmetric"});
}

TEST(SamplePathsTool, UnknownViewpointInExcludedPairsIsNamed) {
  TempDir dir;
  std::string world = make_world(dir);
  test::write_text(dir.file("r2r.json"),
                   R"([{"distance":2,"scan":"grid000","path_id":1,"path":["grid000_r00_c00","grid000_r00_c01"],"heading":0,"instructions":[]},
{"distance":2,"scan":"grid000","path_id":2,"path":["grid000_r00_c00","nowhere"],"heading":0,"instructions":[]}])");
  std::filesystem::create_directories(dir.path() / "out");
  expect_input_error(dir, "--connectivity " + world + " -n 5 --exclude-pairs " + dir.file("r2r.json"),
                     {"r2r.json", "record 1 (path_id 2)", "'nowhere'", "not in scan grid000"});
  test::write_text(dir.file("trunc.json"), R"([{"distance":2,"scan":"grid000","path_id":1,"pa)");
  expect_input_error(dir, "--connectivity " + world + " -n 5 --exclude-pairs " + dir.file("trunc.json"),
                     {"trunc.json", "truncated"});
}

TEST(SamplePathsTool, ImpossibleConstraintsAndMissingScans) {
  TempDir dir;
  std::string world = make_world(dir);
  std::filesystem::create_directories(dir.path() / "out");
  expect_input_error(dir, "--connectivity " + world + " -n 5 --min-edges 5 --max-edges 4", {"--max-edges"});
  expect_input_error(dir, "--connectivity " + world + " -n 100000", {"only", "pairs meet the constraints"});
  expect_input_error(dir, "--connectivity " + world + " -n 5 --scans nosuchscan", {"nosuchscan_connectivity.json", "cannot open"});
  expect_input_error(dir, "--connectivity " + world + " -n 5 --heading north", {"--heading", "north"});
  expect_input_error(dir, "--connectivity " + dir.file("nowhere") + " -n 5", {"nowhere", "not a connectivity folder"});
}

TEST(ShardInfoTool, DescribesGoodShardsAndNamesCorruptOnes) {
  TempDir dir;
  ShardWriter w;
  w.add("ids", {4}, std::vector<int64_t>{1, 2, 3, 4});
  w.set_metadata("schema", "navforge.test");
  w.write(dir.file("good.safetensors"));
  auto ok = run(test::tool("shard-info") + " " + dir.file("good.safetensors"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("tensor ids I64 [4] 32 bytes"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("metadata schema = navforge.test"), std::string::npos) << ok.output;

  std::string bytes = read_file(dir.file("good.safetensors"));
  test::write_text(dir.file("cut.safetensors"), bytes.substr(0, bytes.size() - 5));
  auto bad = run(test::tool("shard-info") + " " + dir.file("cut.safetensors"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("cut.safetensors: tensor 'ids'"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("truncated"), std::string::npos) << bad.output;

  // A dataset whose shard changed after its manifest was written.
  std::filesystem::create_directories(dir.path() / "ds");
  w.write(dir.file("ds/shard-00000.safetensors"));
  Manifest m;
  m.schema = "navforge.test";
  m.schema_version = 1;
  m.shards.push_back(describe_shard(dir.file("ds"), "shard-00000.safetensors", 4));
  write_manifest(dir.file("ds"), m);
  EXPECT_EQ(run(test::tool("shard-info") + " --dataset " + dir.file("ds") + " --hash").exit_code, 0);
  bytes = read_file(dir.file("ds/shard-00000.safetensors"));
  bytes.back() ^= 1;
  test::write_text(dir.file("ds/shard-00000.safetensors"), bytes);
  auto changed = run(test::tool("shard-info") + " --dataset " + dir.file("ds") + " --hash");
  EXPECT_EQ(changed.exit_code, 1);
  EXPECT_NE(changed.output.find("sha256 differs"), std::string::npos) << changed.output;
}

TEST(GridInstructionsTool, TurnsAndWallsFollowTheGeometry) {
  // An L-shaped path in a 3x3 grid house (spacing 2 m): two steps north, then two east.
  TempDir dir;
  auto r = run(test::tool("make-grid-world") + " --houses 1 --min-side 3 --max-side 3 --skyboxes 8 -o " + dir.file("w"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rooms = nlohmann::json::parse(read_file(dir.file("w/rooms.json")));
  const std::string north = rooms["grid000"]["walls"]["north"], east = rooms["grid000"]["walls"]["east"];
  R2RPath p;
  p.scan = "grid000";
  p.path_id = 7;
  p.path = {"grid000_r00_c00", "grid000_r01_c00", "grid000_r02_c00", "grid000_r02_c01", "grid000_r02_c02"};
  p.heading = 0;  // facing north (+y) already
  write_r2r(dir.file("p.json"), {p});
  r = run(test::tool("make-grid-instructions") + " --world " + dir.file("w") + " --paths " + dir.file("p.json") +
          " -k 5 -o " + dir.file("i.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<R2RPath> got = read_r2r(dir.file("i.json"));
  ASSERT_EQ(got[0].instructions.size(), 5u);
  for (const std::string& text : got[0].instructions) {
    // Straight ahead toward the north wall, then a right turn toward the east one, 4 m; the end,
    // (4, 4), is 0.8 m from both the east and the north wall, so the stop may name either.
    EXPECT_EQ(text.find("Turn"), text.find("Turn right")) << text;
    EXPECT_EQ(text.find("Turn left"), std::string::npos) << text;
    EXPECT_EQ(text.find("Turn around"), std::string::npos) << text;
    EXPECT_NE(text.find(". Turn right"), std::string::npos) << text;
    if (text.find(" wall. Turn") != std::string::npos) {
      EXPECT_NE(text.find(north + " wall. Turn"), std::string::npos) << text;
    }
    EXPECT_TRUE(text.ends_with(east + " wall.") || text.ends_with(north + " wall.")) << text;
    EXPECT_EQ(text.find("meter", text.find("Turn right")) == std::string::npos ||
                  text.find("4 meters", text.find("Turn right")) != std::string::npos,
              true)
        << text;
  }
  // The same seed, the same instructions.
  r = run(test::tool("make-grid-instructions") + " --world " + dir.file("w") + " --paths " + dir.file("p.json") +
          " -k 5 -o " + dir.file("again.json"));
  EXPECT_EQ(read_file(dir.file("i.json")), read_file(dir.file("again.json")));
}

TEST(ExportCandviewsTool, EveryNeighbourOfTheNinetyGraphsCheckedInPython) {
  NAVFORGE_NEED_SHARED();
  TempDir dir;
  auto r = run(test::tool("export-candviews") + " --connectivity " + test::connectivity_dir() + " -o " + dir.file("c.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // An independent reading: every included viewpoint's unobstructed, included neighbours, each in
  // the view whose 30-degree heading is nearest its direction (MatterSim: heading from +y, right positive).
  test::write_text(dir.file("check.py"), R"(
import glob, json, math, os, sys
cand = json.load(open(sys.argv[1]))
entries = bad = 0
for f in sorted(glob.glob(os.path.join(sys.argv[2], '*_connectivity.json'))):
    scan = os.path.basename(f)[:-len('_connectivity.json')]
    vps = json.load(open(f))
    for i, v in enumerate(vps):
        if not v['included']:
            continue
        got = cand[scan + '_' + v['image_id']]
        want = {vps[j]['image_id'] for j, u in enumerate(v['unobstructed']) if u and vps[j]['included'] and j != i}
        if set(got) != want:
            bad += 1
        for n, (ix, dist, rh, re) in got.items():
            w = next(x for x in vps if x['image_id'] == n)
            dx, dy = w['pose'][3] - v['pose'][3], w['pose'][7] - v['pose'][7]
            d = math.atan2(dx, dy) - (ix % 12) * math.pi / 6
            d = (d + math.pi) % (2 * math.pi) - math.pi
            if not (0 <= ix < 36 and abs(d) <= math.pi / 12 + 1e-9 and abs(math.hypot(rh, re) - dist) < 1e-9):
                bad += 1
            entries += 1
print(len(cand), entries, bad)
)");
  r = run("/usr/bin/python3 " + dir.file("check.py") + " " + dir.file("c.json") + " " + test::connectivity_dir());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "10567 42936 0\n");
}

// A library names an impossible option by its own name ("face_size", "min_side"); the tool names
// its flag instead: by the rule ("--min-side") or by its own mapping where the flag is spelt
// otherwise (make-grid-world's --skyboxes sets face_size).
TEST(ToolErrors, LibraryOptionErrorsNameTheToolsFlags) {
  TempDir dir;
  auto expect_flag = [&](const std::string& args, const std::string& message) {
    auto r = run(test::tool("make-grid-world") + " " + args + " -o " + dir.file("w"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("make-grid-world: error: " + message), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("w")));
  };
  expect_flag("--houses 1 --min-side 0", "--min-side: must be positive");
  expect_flag("--houses 1 --min-side 4 --max-side 3", "--max-side: is below the minimum side");
  expect_flag("--houses 1 --skyboxes 1", "--skyboxes: a face is at least 2 texels");
  expect_flag("--houses 1 --skyboxes 8 --skybox-layout cube", "--skybox-layout: 'cube' is unknown");
}

// A stage's provenance is its recorded options: named by their long names ('-' as '_'), in the
// order declared, with the values parsed (or the defaults), derived arguments computed when the
// provenance is taken, and execution-only options (here --threads) left out.
TEST(ProvenanceOptions, RecordsTheDeclaredOptionsByNameInOrder) {
  CLI::App app{"a stage", "some-stage"};
  std::vector<std::string> inputs;
  std::string conn;
  int threads = 1, per_path = 7;
  bool unique = false, recorded_path = false;
  double lr = 0.5;
  ProvenanceOptions recorded(app);
  recorded.add_option("--inputs", inputs, "files")->expected(1, -1);
  recorded.record(add_connectivity_option(app, &conn), conn);
  add_threads_option(app, &threads);
  app.add_flag("--recorded-path", recorded_path, "walk the records' paths");
  recorded.derived("trajectory", [&] { return recorded_path ? "recorded" : "shortest"; });
  recorded.add_flag("--unique", unique, "one instruction a path");
  recorded.add_option("-k,--per-path", per_path, "instructions a path");
  recorded.add_option("--lr", lr, "learning rate");
  const char* argv[] = {"some-stage", "-k", "9", "--inputs", "a", "b", "--connectivity", "g", "--threads", "4", "--recorded-path"};
  app.parse(int(std::size(argv)), argv);
  const Provenance p = recorded.provenance();
  EXPECT_EQ(p.tool, "some-stage");
  EXPECT_EQ(p.arguments.dump(),
            R"({"inputs":["a","b"],"connectivity":"g","trajectory":"recorded","unique":false,"per_path":9,"lr":0.5})");
  EXPECT_THROW(recorded.derived("unique", [] { return true; }), std::logic_error);
}
