// R2R and Matterport connectivity readers and writers, on the real files and on broken ones.
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "test_util.h"

using namespace navforge;
using navforge::test::TempDir;

namespace {
#define EXPECT_CONTAINS(hay, needle) EXPECT_NE(std::string(hay).find(needle), std::string::npos) << (hay)
}  // namespace

TEST(R2R, ReadsTheReleasedSplits) {
  NAVFORGE_NEED_SHARED();
  auto train = read_r2r(test::r2r_file("train"));
  auto val = read_r2r(test::r2r_file("val_seen"));
  size_t n_train = 0, n_val = 0;
  for (auto& p : train) n_train += p.instructions.size();
  for (auto& p : val) n_val += p.instructions.size();
  EXPECT_EQ(train.size(), 4675u);
  EXPECT_EQ(n_train, 14039u);
  EXPECT_EQ(val.size(), 340u);
  EXPECT_EQ(n_val, 1021u);
  EXPECT_EQ(train[0].scan, "VLzqgDo317F");
  EXPECT_EQ(train[0].path_id, 6250);
  EXPECT_DOUBLE_EQ(train[0].heading, 3.751);
  EXPECT_DOUBLE_EQ(train[0].distance, 11.66);
  EXPECT_EQ(train[0].path.size(), 6u);
}

TEST(R2R, WriteThenReadIsIdentity) {
  NAVFORGE_NEED_SHARED();
  TempDir dir;
  auto train = read_r2r(test::r2r_file("train"));
  write_r2r(dir.file("t.json"), train);
  auto back = read_r2r(dir.file("t.json"));
  EXPECT_EQ(r2r_to_json(back), r2r_to_json(train));
  ASSERT_EQ(back.size(), train.size());
  EXPECT_EQ(back[17].instructions, train[17].instructions);
  EXPECT_EQ(back[17].heading, train[17].heading);
}

TEST(R2R, ExtraFieldsAreKept) {
  auto paths = parse_r2r(
      R"([{"distance":1,"scan":"s","path_id":3,"path":["a"],"heading":0,"instructions":[],"instr_encodings":[[1,2]]}])",
      "x.json");
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].extra["instr_encodings"][0][1], 2);
  EXPECT_CONTAINS(r2r_to_json(paths), "\"instr_encodings\":[[1,2]]");
}

TEST(R2R, BadRecordsNameFileRecordAndField) {
  auto err = [](const std::string& text) { return test::input_error_of([&] { parse_r2r(text, "bad.json"); }); };
  const std::string ok = R"({"distance":1.5,"scan":"s","path_id":7,"path":["a","b"],"heading":0.5,"instructions":["x"]})";
  EXPECT_EQ(err("[" + ok + "]"), "(no error)");
  EXPECT_CONTAINS(err("[" + ok + ", " + ok.substr(0, 30)), "bad.json: byte");
  EXPECT_CONTAINS(err("[" + ok + ", " + ok.substr(0, 30)), "truncated");
  EXPECT_CONTAINS(err("[" + ok + ", {\"distance\": 1,, }]"), "malformed JSON");
  EXPECT_CONTAINS(err("{}"), "JSON array");
  std::string missing = R"({"distance":1.5,"scan":"s","path_id":8,"path":["a"],"instructions":[]})";
  EXPECT_CONTAINS(err("[" + ok + "," + missing + "]"), "bad.json: record 1 (path_id 8): field 'heading' is missing");
  std::string wrong = R"({"distance":"far","scan":"s","path_id":9,"path":["a"],"heading":0,"instructions":[]})";
  EXPECT_CONTAINS(err("[" + wrong + "]"), "record 0 (path_id 9): field 'distance' must be a number");
  std::string empty_path = R"({"distance":1,"scan":"s","path_id":9,"path":[],"heading":0,"instructions":[]})";
  EXPECT_CONTAINS(err("[" + empty_path + "]"), "path is empty");
  std::string bad_vp = R"({"distance":1,"scan":"s","path_id":9,"path":["a",3],"heading":0,"instructions":[]})";
  EXPECT_CONTAINS(err("[" + bad_vp + "]"), "path[1]");
  std::string float_id = R"({"distance":1,"scan":"s","path_id":9.5,"path":["a"],"heading":0,"instructions":[]})";
  EXPECT_CONTAINS(err("[" + float_id + "]"), "'path_id' must be an integer");
  EXPECT_CONTAINS(err("[" + ok + "," + ok + "]"), "record 1 (path_id 7): duplicate path_id, first used by record 0");
  EXPECT_CONTAINS(test::input_error_of([] { read_r2r("/nonexistent/R2R.json"); }), "/nonexistent/R2R.json: cannot open");
}

TEST(Connectivity, TheNinetyGraphsHaveTheReleasedCounts) {
  NAVFORGE_NEED_SHARED();
  auto scans = list_scans(test::connectivity_dir());
  ASSERT_EQ(scans.size(), 90u);
  size_t viewpoints = 0, included = 0, edges = 0;
  for (auto& s : scans) {
    auto c = read_connectivity(connectivity_file(test::connectivity_dir(), s), s);
    viewpoints += c.viewpoints.size();
    for (size_t i = 0; i < c.viewpoints.size(); ++i) {
      included += c.viewpoints[i].included;
      for (size_t j = i + 1; j < c.viewpoints.size(); ++j)
        edges += c.viewpoints[i].unobstructed[j] && c.viewpoints[i].included && c.viewpoints[j].included;
    }
  }
  EXPECT_EQ(viewpoints, 10800u);
  EXPECT_EQ(included, 10567u);
  EXPECT_EQ(edges, 21468u);
}

TEST(Connectivity, WriteThenReadIsIdentity) {
  NAVFORGE_NEED_SHARED();
  TempDir dir;
  auto c = read_connectivity(connectivity_file(test::connectivity_dir(), "17DRP5sb8fy"), "17DRP5sb8fy");
  write_connectivity(dir.file("x_connectivity.json"), c);
  auto back = read_connectivity(dir.file("x_connectivity.json"), "x");
  ASSERT_EQ(back.viewpoints.size(), c.viewpoints.size());
  for (size_t i = 0; i < c.viewpoints.size(); ++i) {
    EXPECT_EQ(back.viewpoints[i].image_id, c.viewpoints[i].image_id);
    EXPECT_EQ(back.viewpoints[i].pose, c.viewpoints[i].pose);
    EXPECT_EQ(back.viewpoints[i].unobstructed, c.viewpoints[i].unobstructed);
    EXPECT_EQ(back.viewpoints[i].visible, c.viewpoints[i].visible);
    EXPECT_EQ(back.viewpoints[i].height, c.viewpoints[i].height);
  }
}

namespace {
std::string vp(const std::string& id, const std::string& unob, const std::string& extra = "") {
  return R"({"image_id":")" + id + R"(","pose":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],"included":true,"visible":)" + unob +
         R"(,"unobstructed":)" + unob + R"(,"height":1.5)" + extra + "}";
}
}  // namespace

TEST(Connectivity, BadGraphsNameFileAndViewpoint) {
  auto err = [](const std::string& text) { return test::input_error_of([&] { parse_connectivity(text, "g.json", "g"); }); };
  EXPECT_EQ(err("[" + vp("a", "[false,true]") + "," + vp("b", "[true,false]") + "]"), "(no error)");
  EXPECT_CONTAINS(err("[" + vp("a", "[false,true]") + "," + vp("b", "[false,false]") + "]"),
                  "g.json: viewpoint 0 (a): unobstructed is not symmetric: [0][1] = true but [1][0] (b) = false");
  EXPECT_CONTAINS(err("[" + vp("a", "[false]") + "," + vp("b", "[true,false]") + "]"),
                  "viewpoint 0 (a): visible has 1 entries for 2 viewpoints");
  EXPECT_CONTAINS(err("[" + vp("a", "[false,false]") + "," + vp("a", "[false,false]") + "]"),
                  "viewpoint 1 (a): duplicate image_id");
  std::string short_pose = R"([{"image_id":"a","pose":[1,2,3],"included":true,"visible":[false],"unobstructed":[false],"height":1}])";
  EXPECT_CONTAINS(err(short_pose), "pose must have 16 numbers, has 3");
  std::string no_height = R"([{"image_id":"a","pose":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],"included":true,"visible":[false],"unobstructed":[false]}])";
  EXPECT_CONTAINS(err(no_height), "viewpoint 0 (a): field 'height' is missing");
  EXPECT_CONTAINS(err("[" + vp("a", "[false,true]")), "truncated");
}
