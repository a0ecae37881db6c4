// travex evaluate end to end: a tiny exploration's map against its world, a real cloud against
// itself shifted by a known transform, real frames against themselves under pitched poses (the
// reference gridded exactly as `travex map` grids it, with its --noise-model, --max-range and
// --sensor-origin), and bad input.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "RunTravex.hpp"

namespace travex {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::runTravex;

const fs::path kTiny = fs::path(TRAVEX_SOURCE_DIR) / "datasets" / "worlds" / "tiny";
const std::string kCloud = std::string(TRAVEX_SHARED_DATA) + "/pcl_rgbd/colored_cloud.pcd";
const std::string kMilk =
    std::string(TRAVEX_SHARED_DATA) + "/pcl_rgbd/milk_cartoon_all_small_clorox.pcd";

const std::string kBag =
    std::string(TRAVEX_SHARED_DATA) + "/realsense_bag/single_depth_color_640x480.bag";

json readJson(const fs::path& p) { return json::parse(test::slurp(p)); }

TEST(EvaluateCommand, AnExploredMapAgainstItsWorldAndModel) {
  if (!fs::exists(kTiny / "world.yaml")) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  test::TempDir tmp;
  const std::string ex = tmp.file("explore"), ev = tmp.file("evaluate");
  auto r = runTravex({"explore", "--world", kTiny.string(), "--seed", "3", "--out", ex});
  ASSERT_EQ(r.code, 0) << r.err;
  r = runTravex({"evaluate", "--map", ex + "/map", "--world", kTiny.string(), "--model",
                 ex + "/model", "--out", ev});
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = readJson(fs::path(ev) / "summary.json");
  for (const char* key :
       {"map", "against", "resolution", "coverage", "overlap_cells", "elevation_error",
        "passability", "color_error_mean", "cost", "gait_choice", "resampling", "parameters"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const char* key : {"mean", "rmse", "p95"}) EXPECT_TRUE(s["elevation_error"].contains(key));
  for (const char* key : {"tp", "fp", "tn", "fn", "precision", "recall"})
    EXPECT_TRUE(s["passability"].contains(key)) << key;
  for (const char* gait : {"fast", "tall"}) {
    EXPECT_TRUE(s["cost"][gait].contains("rank_agreement")) << gait;
    EXPECT_TRUE(s["cost"][gait].contains("ratio_error")) << gait;
  }
  EXPECT_EQ(s["against"], "world");
  EXPECT_EQ(s["resampling"], "nearest");
  EXPECT_DOUBLE_EQ(s["resolution"].get<double>(), 0.05);
  EXPECT_LT(s["elevation_error"]["rmse"].get<double>(), 0.02);
  // The full exploration of tiny maps all of its bounds (coverage 1.0 measured, seeds 1 and 3).
  EXPECT_GE(s["coverage"].get<double>(), 0.95);
  EXPECT_LE(s["coverage"].get<double>(), 1.0);
  for (const char* png :
       {"elevation_error.png", "passability_disagreement.png", "unknown_cells.png"})
    EXPECT_TRUE(fs::exists(fs::path(ev) / png)) << png;

  // explore wrote the same figures for its own final map.
  const json own = readJson(fs::path(ex) / "evaluation" / "summary.json");
  EXPECT_EQ(own["coverage"], s["coverage"]);
  EXPECT_EQ(own["elevation_error"], s["elevation_error"]);
  EXPECT_EQ(own["passability"], s["passability"]);
  EXPECT_EQ(own["cost"], s["cost"]);
  ASSERT_TRUE(own.contains("gait_choice") && s.contains("gait_choice"));
  EXPECT_EQ(own["gait_choice"], s["gait_choice"]);
  // tiny: fast on pavement, tall on turf, for the explored model as for the world.
  ASSERT_TRUE(s["gait_choice"]["agreement"].is_number()) << s["gait_choice"].dump();
  EXPECT_DOUBLE_EQ(s["gait_choice"]["agreement"].get<double>(), 1.0) << s["gait_choice"].dump();
  // explored_area_m2 of explore is the covered area.
  const json es = readJson(fs::path(ex) / "summary.json");
  EXPECT_NEAR(s["covered_cells"].get<double>() * 0.0025, es["explored_area_m2"].get<double>(),
              1e-9);
}

TEST(EvaluateCommand, AMapAtACoarserResolutionIsComparedByTheMean) {
  if (!fs::exists(kTiny / "world.yaml")) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  test::TempDir tmp;
  const std::string ex = tmp.file("explore"), ev = tmp.file("evaluate");
  auto r = runTravex({"explore", "--world", kTiny.string(), "--set", "cell_size=0.1", "--out", ex});
  ASSERT_EQ(r.code, 0) << r.err;
  r = runTravex({"evaluate", "--map", ex + "/map", "--world", kTiny.string(), "--out", ev});
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = readJson(fs::path(ev) / "summary.json");
  EXPECT_EQ(s["resampling"], "mean");
  EXPECT_DOUBLE_EQ(s["resolution"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(s["reference_resolution"].get<double>(), 0.05);
  EXPECT_LT(s["elevation_error"]["rmse"].get<double>(), 0.02);
  EXPECT_FALSE(s.contains("cost"));
}

TEST(EvaluateCommand, AShiftedReferenceGivesTheShiftAsBias) {
  if (!fs::exists(kCloud)) GTEST_SKIP() << "test data missing: " << kCloud;
  test::TempDir tmp;
  const std::string map = tmp.file("map");
  auto r = runTravex({"map", kCloud, "--out", map});
  ASSERT_EQ(r.code, 0) << r.err;
  // The same cloud as reference: gridded by the same rules on the same cells, so it is the map.
  r = runTravex({"evaluate", "--map", map, "--reference", kCloud, "--out", tmp.file("same")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json same = readJson(tmp.path() / "same" / "summary.json");
  EXPECT_EQ(same["against"], "reference");
  EXPECT_DOUBLE_EQ(same["coverage"].get<double>(), 1.0);
  EXPECT_LT(same["elevation_error"]["rmse"].get<double>(), 1e-6);
  EXPECT_GT(same["overlap_cells"].get<int>(), 20);
  // Raised by 0.1 m: map − reference = −0.1 m on every compared cell.
  r = runTravex({"evaluate", "--map", map, "--reference", kCloud, "--transform", "0,0,0.1,1,0,0,0",
                 "--out", tmp.file("up")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json up = readJson(tmp.path() / "up" / "summary.json");
  EXPECT_NEAR(up["elevation_error"]["mean"].get<double>(), -0.1, 1e-5);
  EXPECT_NEAR(up["elevation_error"]["rmse"].get<double>(), 0.1, 1e-5);
  EXPECT_NEAR(up["elevation_error"]["p95"].get<double>(), 0.1, 1e-5);
  // Moved 1 km east: no overlap, exit 2 with one line.
  r = runTravex({"evaluate", "--map", map, "--reference", kCloud, "--transform", "1000,0,0,1,0,0,0",
                 "--out", tmp.file("far")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("do not overlap"), std::string::npos) << r.err;
  EXPECT_EQ(test::lineCount(r.err), 1u) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "far" / "summary.json"));
}

TEST(EvaluateCommand, ARealFrameAgainstItselfRaisedGivesTheRaiseAsBias) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  // Optical frame → z-up map 1 m high (as MapCommandTest); the reference gets the same pose
  // through --transform, so it is gridded as the map was; then 0.05 m higher.
  const std::string pose = "0,0,1,0.5,-0.5,0.5,-0.5", raised = "0,0,1.05,0.5,-0.5,0.5,-0.5";
  const std::string map = tmp.file("map");
  auto r = runTravex({"map", kMilk, "--pose", pose, "--out", map});
  ASSERT_EQ(r.code, 0) << r.err;
  r = runTravex({"evaluate", "--map", map, "--reference", kMilk, "--transform", pose, "--out",
                 tmp.file("a")});
  ASSERT_EQ(r.code, 0) << r.err;
  r = runTravex({"evaluate", "--map", map, "--reference", kMilk, "--transform", raised, "--out",
                 tmp.file("b")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = readJson(tmp.path() / "a" / "summary.json");
  const json b = readJson(tmp.path() / "b" / "summary.json");
  EXPECT_LT(a["elevation_error"]["rmse"].get<double>(), 1e-6);
  EXPECT_GT(a["elevation_error"]["cells"].get<int>(), 500);
  EXPECT_NEAR(b["elevation_error"]["mean"].get<double>(), -0.05, 1e-5);
  EXPECT_NEAR(b["elevation_error"]["rmse"].get<double>(), 0.05, 1e-5);
}

/// Maps `cloud` under `pose` (with `map_flags`), evaluates the map against the same cloud
/// under the same pose as --transform (with `evaluate_flags`); returns both summaries and
/// evaluate's stderr.
struct SelfComparison {
  json map, evaluation;
  std::string err;
};
SelfComparison compareWithItself(const test::TempDir& tmp, const std::string& name,
                                 const std::string& cloud, const std::string& pose,
                                 const std::vector<std::string>& map_flags = {},
                                 const std::vector<std::string>& evaluate_flags = {}) {
  const std::string map = tmp.file(name + "-map"), ev = tmp.file(name + "-evaluate");
  std::vector<std::string> args = {"map", cloud, "--pose", pose, "--out", map};
  args.insert(args.end(), map_flags.begin(), map_flags.end());
  auto r = runTravex(args);
  EXPECT_EQ(r.code, 0) << r.err;
  args = {"evaluate", "--map", map, "--reference", cloud, "--transform", pose, "--out", ev};
  args.insert(args.end(), evaluate_flags.begin(), evaluate_flags.end());
  r = runTravex(args);
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return {};
  return {readJson(fs::path(map) / "summary.json"), readJson(fs::path(ev) / "summary.json"), r.err};
}

/// The map and the reference are the same cells with the same values.
void expectIdentical(const SelfComparison& c, const std::string& what) {
  ASSERT_FALSE(c.evaluation.is_null()) << what;
  const json& e = c.evaluation["elevation_error"];
  EXPECT_LT(e["rmse"].get<double>(), 1e-6) << what;
  EXPECT_LT(e["max_abs"].get<double>(), 1e-6) << what;
  EXPECT_LT(c.evaluation["color_error_mean"].get<double>(), 1e-6) << what;
  EXPECT_EQ(c.evaluation["footprint_cells"], c.map["cells_known"]) << what;
  EXPECT_EQ(c.evaluation["overlap_cells"], c.map["cells_known"]) << what;
  EXPECT_GT(c.map["cells_known"].get<int>(), 200) << what;
}

// cli.md: the reference is gridded "with the same rules as map". Under a pose that pitches or
// rolls the camera, the reference was voxelised before --transform rotated it and its depth
// noise taken along the camera's axis: 7.2 mm RMSE (max 0.19 m, 979 of 996 cells) for README's
// pose, 9.7 mm for 90° about x, before the transform reached the points where map's pose does.
TEST(EvaluateCommand, ARealFrameUnderAPitchedPoseAgainstItselfIsExact) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const std::string readme = "0,0,1,0.326505576,-0.627211375,0.627211375,-0.326505576";
  const std::string about_x = "0,0,0,0.7071067811865476,0.7071067811865476,0,0";
  const std::string yaw45 = "0,0,1,0.9238795325112867,0,0,0.3826834323650898";
  expectIdentical(compareWithItself(tmp, "readme", kMilk, readme), "README's pose");
  expectIdentical(compareWithItself(tmp, "x", kMilk, about_x), "90 degrees about x");
  expectIdentical(compareWithItself(tmp, "yaw", kMilk, yaw45), "45 degrees of yaw");
  // --noise-model as map's: a constant-noise map equals its constant-noise reference; against
  // the default (depth for an organised frame) it differs, and evaluate says why.
  const SelfComparison constant = compareWithItself(
      tmp, "constant", kMilk, readme, {"--noise-model", "constant"}, {"--noise-model", "constant"});
  expectIdentical(constant, "--noise-model constant");
  EXPECT_EQ(constant.evaluation["reference_noise_model"], "constant");
  const SelfComparison mixed =
      compareWithItself(tmp, "mixed", kMilk, readme, {"--noise-model", "constant"});
  ASSERT_FALSE(mixed.evaluation.is_null());
  EXPECT_EQ(mixed.evaluation["reference_noise_model"], "depth");
  EXPECT_GT(mixed.evaluation["elevation_error"]["rmse"].get<double>(), 1e-4);
  EXPECT_NE(mixed.err.find("--noise-model constant"), std::string::npos) << mixed.err;
  // --max-range as map's: a range-cropped map equals its range-cropped reference; the whole
  // reference has a footprint the map lacks.
  const SelfComparison ranged = compareWithItself(tmp, "ranged", kMilk, readme,
                                                  {"--max-range", "1.5"}, {"--max-range", "1.5"});
  expectIdentical(ranged, "--max-range 1.5");
  EXPECT_EQ(ranged.evaluation["reference_max_range_m"], 1.5);
  const SelfComparison uncropped =
      compareWithItself(tmp, "uncropped", kMilk, readme, {"--max-range", "1.5"});
  ASSERT_FALSE(uncropped.evaluation.is_null());
  EXPECT_GT(uncropped.evaluation["footprint_cells"].get<int>(),
            uncropped.map["cells_known"].get<int>());
}

// --sensor-origin as map's: the reference's ray origin, in the map's frame (after --transform,
// before the local shift). It moves nothing but the --max-range crop (the reference is gridded
// without an octree), so a map made with --sensor-origin and --max-range equals its own cloud
// gridded with both; with the cloud's recorded origin (the camera, 1 m up) the crop is another
// sphere. Until --sensor-origin was added, evaluate refused the flag and such a map could not be
// compared with its own reference gridded the same way.
TEST(EvaluateCommand, ARangeCroppedMapFromASensorOriginAgainstItselfIsExact) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const std::string readme = "0,0,1,0.326505576,-0.627211375,0.627211375,-0.326505576";
  const std::vector<std::string> flags = {"--max-range", "1.5", "--sensor-origin", "0.5,0.3,1.2"};
  const SelfComparison same = compareWithItself(tmp, "origin", kMilk, readme, flags, flags);
  expectIdentical(same, "--max-range 1.5 --sensor-origin 0.5,0.3,1.2");
  EXPECT_EQ(same.evaluation["reference_sensor_origin"], "--sensor-origin");
  EXPECT_EQ(same.evaluation["reference_sensor_origin_m"], json({0.5, 0.3, 1.2}));
  // The same crop from the recorded origin: other cells, other elevations.
  const SelfComparison recorded =
      compareWithItself(tmp, "recorded", kMilk, readme, flags, {"--max-range", "1.5"});
  ASSERT_FALSE(recorded.evaluation.is_null());
  EXPECT_EQ(recorded.evaluation["reference_sensor_origin"], "recorded");
  EXPECT_NE(recorded.evaluation["footprint_cells"], recorded.map["cells_known"]);
  EXPECT_GT(recorded.evaluation["elevation_error"]["max_abs"].get<double>(), 1e-4);
  // Without --max-range the origin changes nothing in the reference.
  const SelfComparison unranged =
      compareWithItself(tmp, "unranged", kMilk, readme, {}, {"--sensor-origin", "0.5,0.3,1.2"});
  expectIdentical(unranged, "--sensor-origin without --max-range");
}

TEST(EvaluateCommand, ARealSenseFrameUnderARotatedPoseAgainstItselfIsExact) {
  if (!fs::exists(kBag)) GTEST_SKIP() << "test data missing: " << kBag;
  test::TempDir tmp;
  // 90° about x: 12 mm RMSE before the fix.
  expectIdentical(
      compareWithItself(tmp, "bag", kBag, "0,0,0,0.7071067811865476,0.7071067811865476,0,0"),
      "the D435 frame, 90 degrees about x");
}

TEST(EvaluateCommand, BadInputIsExitTwoWithOneLine) {
  test::TempDir tmp;
  const std::string out = tmp.file("out");
  struct Case {
    std::vector<std::string> args;
    std::string mentions;
  };
  const std::vector<Case> cases = {
      {{"evaluate", "--map", "/no/such/map", "--world", kTiny.string(), "--out", out}, "--map"},
      {{"evaluate", "--map", tmp.path().string(), "--world", kTiny.string(), "--out", out},
       "--map"},
      {{"evaluate", "--map", tmp.path().string(), "--out", out}, "--reference"},
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--model", "m", "--out",
        out},
       "--model"},
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--transform", "1,2,3",
        "--out", out},
       "--transform"},
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--noise-model",
        "gaussian", "--out", out},
       "--noise-model"},
      {{"evaluate", "--map", tmp.path().string(), "--world", kTiny.string(), "--noise-model",
        "depth", "--out", out},
       "--noise-model"},
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--max-range", "-1",
        "--out", out},
       "--max-range: must be a positive"},
      {{"evaluate", "--map", tmp.path().string(), "--world", kTiny.string(), "--max-range", "3",
        "--out", out},
       "--max-range: applies to --reference"},
      // --sensor-origin is parsed and refused as map's, naming the flag.
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--sensor-origin", "1,2",
        "--out", out},
       "--sensor-origin: expected 3 comma-separated numbers, got 2"},
      {{"evaluate", "--map", tmp.path().string(), "--reference", kCloud, "--sensor-origin",
        "0,inf,0", "--out", out},
       "--sensor-origin: 'inf' is not finite"},
      {{"evaluate", "--map", tmp.path().string(), "--world", kTiny.string(), "--sensor-origin",
        "0,0,1", "--out", out},
       "--sensor-origin: applies to --reference"},
  };
  for (const auto& c : cases) {
    const auto r = runTravex(c.args);
    EXPECT_EQ(r.code, 2) << c.args[2] << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << r.err;
    EXPECT_EQ(test::lineCount(r.err), 1u) << r.err;
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "summary.json"));
}

}  // namespace
}  // namespace travex
