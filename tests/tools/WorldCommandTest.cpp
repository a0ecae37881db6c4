// travex world end to end: worlds built from the real pcl_rgbd and E57 samples load, validate
// with ../shared/tools/validate_world.py, are explored, evaluate against their own truth and
// record their local origin (old worlds without it evaluate alike); bad rules files and inputs
// are exit 2 with one line.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "RunTravex.hpp"

namespace travex {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::runTravex;

const std::string kMilk =
    std::string(TRAVEX_SHARED_DATA) + "/pcl_rgbd/milk_cartoon_all_small_clorox.pcd";
const std::string kCube = std::string(TRAVEX_SHARED_DATA) + "/e57_samples/ColouredCubeDouble.e57";
const fs::path kValidator = fs::path(TRAVEX_SHARED_DATA) / ".." / "tools" / "validate_world.py";
// Optical frame → z-up map 1 m high, pitched down 35° so that the table of the milk-carton frame
// is level (its elevation range is then 0.27 m, objects included, against 1.07 m unpitched).
const std::string kMilkPose = "0,0,1,0.326505576,-0.627211375,0.627211375,-0.326505576";

const char* kGaitsRobot = R"(gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
robot:
  footprint_radius: 0.1
  sensor: {type: pinhole, range: 2.5, rate_hz: 5, mount_height: 0.3, hfov_deg: 87, vfov_deg: 58, width: 106, height: 60, pitch_deg: 25}
)";

const char* kTerrains = R"(terrains:
  - {id: 1, name: dark, speed: {fast: 0.3, tall: 0.8}, when: {rgb_max: [90, 90, 90]}}
  - {id: 0, name: gray, speed: {fast: 1.0, tall: 1.0}, when: {descriptor_bin: 2, min_share: 0.5}}
  - {id: 2, name: other, speed: {fast: 0.6, tall: 0.9}}
default: 2
)";

json readJson(const fs::path& p) { return json::parse(test::slurp(p)); }

/// Why validate_world.py cannot run here (empty when it can): the script or PyYAML is missing.
std::string validatorMissing() {
  if (!fs::exists(kValidator)) return "validate_world.py missing: " + kValidator.string();
  if (std::system("python3 -c 'import yaml' >/dev/null 2>&1") != 0)
    return "python3 with PyYAML missing (needed by " + kValidator.string() + ")";
  return "";
}

/// Runs validate_world.py on `world`; returns its exit code, or -2 when it did not exit.
int validate(const fs::path& world) {
  const std::string cmd =
      "python3 '" + kValidator.string() + "' '" + world.string() + "' >/dev/null 2>&1";
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -2;
}

/// Expects validate_world.py to accept `world`; when it cannot run, marks the test skipped with
/// the reason (call it last: the test's other checks have run by then and still fail it).
void expectValidWorld(const fs::path& world) {
  const std::string missing = validatorMissing();
  if (!missing.empty())
    GTEST_SKIP() << missing << " — the world's validation was not checked (other checks ran)";
  EXPECT_EQ(validate(world), 0) << "validate_world.py rejects " << world;
}

/// Builds, explores and evaluates a world from `args` into tmp/world; returns its summary.
json buildAndExplore(const test::TempDir& tmp, const std::vector<std::string>& from) {
  const fs::path rules = tmp.path() / "rules.yaml";
  test::writeFile(rules, std::string(kGaitsRobot) + kTerrains);
  const fs::path world = tmp.path() / "world";
  std::vector<std::string> args = {"world", "--terrain-rules", rules.string(),
                                   "--out", world.string(),    "--from"};
  args.insert(args.end(), from.begin(), from.end());
  auto r = runTravex(args);
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return json();
  for (const char* f : {"world.yaml", "color.png", "elevation.png", "terrain.png"})
    EXPECT_TRUE(fs::exists(world / f)) << f;
  const json s = readJson(world / "summary.json");
  for (const char* key : {"terrains", "cells_filled", "cells_measured", "cells_obstacle",
                          "resolution", "size", "start", "parameters"})
    EXPECT_TRUE(s.contains(key)) << key;
  std::size_t total = 0;
  for (const auto& t : s["terrains"]) total += t["cells"].get<std::size_t>();
  EXPECT_EQ(total, s["size"][0].get<std::size_t>() * s["size"][1].get<std::size_t>());
  // The previews: the colour as color.png holds it, and a gray per cell's relative
  // traversability, upscaled like the shipped worlds' (at least 1 px per cell).
  EXPECT_EQ(s["previews"], json::array({"preview-color.png", "preview-traversability.png"}));
  const cv::Mat color = cv::imread((world / "color.png").string(), cv::IMREAD_COLOR);
  const cv::Mat preview = cv::imread((world / "preview-color.png").string(), cv::IMREAD_COLOR);
  const cv::Mat trav =
      cv::imread((world / "preview-traversability.png").string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(color.empty() || preview.empty() || trav.empty());
  if (!color.empty() && !preview.empty() && !trav.empty()) {
    EXPECT_EQ(cv::norm(color, preview, cv::NORM_INF), 0.0);
    EXPECT_EQ(trav.cols % color.cols, 0);
    EXPECT_EQ(trav.rows * color.cols, trav.cols * color.rows);
  }
  // validate_world.py runs at the end of each test (expectValidWorld).

  // It loads and is explored like any other world; explore evaluates its map against it.
  const fs::path ex = tmp.path() / "explore";
  r = runTravex({"explore", "--world", world.string(), "--max-time", "600", "--out", ex.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  const json e = readJson(ex / "summary.json");
  EXPECT_GT(e["explored_area_m2"].get<double>(), 0.5);
  const json ev = readJson(ex / "evaluation" / "summary.json");
  EXPECT_GT(ev["coverage"].get<double>(), 0.5);
  EXPECT_LT(ev["elevation_error"]["rmse"].get<double>(), 0.03);
  return s;
}

TEST(WorldCommand, AWorldFromARealRgbdFrameLoadsAndIsExplored) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const json s = buildAndExplore(tmp, {kMilk, "--pose", kMilkPose, "--bounds", "1.3,-1.0,2.2,0.5"});
  ASSERT_FALSE(s.is_null());
  EXPECT_DOUBLE_EQ(s["resolution"].get<double>(), 0.05);
  EXPECT_GT(s["cells_measured"].get<int>(), 400);  // of 18 x 30 cells in the crop
  EXPECT_GT(s["cells_filled"].get<int>(), 0);      // the frame's small shadows
  // The dark rule and the default both find cells in this scene.
  EXPECT_GT(s["terrains"][0]["cells"].get<int>(), 0);
  EXPECT_GT(s["terrains"][2]["cells"].get<int>(), 0);
  expectValidWorld(tmp.path() / "world");
}

/// `travex map` and `travex world` of the milk frame under kMilkPose and one --bounds crop, into
/// `map` and `world` (rules in tmp); whether both succeeded (a failure is reported).
bool mapAndWorldOfACrop(const test::TempDir& tmp, const std::string& map,
                        const std::string& world) {
  const fs::path rules = tmp.path() / "rules.yaml";
  test::writeFile(rules, std::string(kGaitsRobot) + kTerrains);
  const std::string crop = "0.52,-0.93,1.93,0.91";
  auto r = runTravex({"map", kMilk, "--pose", kMilkPose, "--bounds", crop, "--out", map});
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return false;
  r = runTravex({"world", "--from", kMilk, "--pose", kMilkPose, "--bounds", crop, "--terrain-rules",
                 rules.string(), "--out", world});
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0;
}

// world --from grids as `travex map` does, --bounds included (a crop of the points, not only of
// the grid): under the same pose and crop, the world's measured cells are the map's, up to half
// the elevation PNG's step (elevation_scale). Before, points outside the crop in its edge cells
// were fused too (2 mm RMSE, 47 mm at worst, colour 0.5 off in this case).
TEST(WorldCommand, AWorldIsGriddedAsTheMapUnderTheSamePoseAndCrop) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const std::string map = tmp.file("map"), world = tmp.file("world"), ev = tmp.file("evaluate");
  ASSERT_TRUE(mapAndWorldOfACrop(tmp, map, world));
  const auto r = runTravex({"evaluate", "--map", map, "--world", world, "--out", ev});
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = readJson(fs::path(map) / "summary.json");
  const json w = readJson(fs::path(world) / "summary.json");
  const json e = readJson(fs::path(ev) / "summary.json");
  EXPECT_EQ(w["cells_measured"], m["cells_known"]);
  EXPECT_EQ(w["noise_model"], m["noise_model"]);
  EXPECT_GT(e["elevation_error"]["cells"].get<int>(), 500);
  const double step = w["elevation_scale"].get<double>();
  EXPECT_LE(e["elevation_error"]["max_abs"].get<double>(), 0.5 * step + 1e-6);
  EXPECT_LT(e["color_error_mean"].get<double>(), 0.01);
}

// world.yaml always records extra.local_origin, zeros when the clouds were not shifted (it was
// written only for shifted ones); evaluate reads a world without it, as written before, as one
// at the zero origin.
TEST(WorldCommand, AnUnshiftedWorldRecordsAZeroLocalOriginAndOldWorldsEvaluateAlike) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const std::string map = tmp.file("map"), world = tmp.file("world"), old = tmp.file("old");
  ASSERT_TRUE(mapAndWorldOfACrop(tmp, map, world));
  const YAML::Node y = YAML::LoadFile(world + "/world.yaml");
  ASSERT_TRUE(y["extra"] && y["extra"]["local_origin"]) << test::slurp(world + "/world.yaml");
  EXPECT_EQ(y["extra"]["local_origin"].as<std::vector<double>>(), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(readJson(fs::path(world) / "summary.json")["local_origin"], json({0.0, 0.0, 0.0}));

  // The same world as an older travex wrote it: no extra: at all.
  fs::copy(world, old, fs::copy_options::recursive);
  std::istringstream lines(test::slurp(world + "/world.yaml"));
  std::string without, line;
  while (std::getline(lines, line))
    if (line.rfind("extra:", 0) != 0) without += line + "\n";
  test::writeFile(old + "/world.yaml", without);
  ASSERT_FALSE(YAML::LoadFile(old + "/world.yaml")["extra"]);
  json e[2];
  for (int k = 0; k < 2; ++k) {
    const std::string ev = tmp.file("evaluate-" + std::to_string(k));
    const auto r = runTravex({"evaluate", "--map", map, "--world", k ? old : world, "--out", ev});
    ASSERT_EQ(r.code, 0) << r.err;
    e[k] = readJson(fs::path(ev) / "summary.json");
  }
  EXPECT_GT(e[0]["elevation_error"]["cells"].get<int>(), 500);
  for (const char* key :
       {"coverage", "overlap_cells", "elevation_error", "passability", "color_error_mean"})
    EXPECT_EQ(e[0][key], e[1][key]) << key;
  expectValidWorld(world);
}

TEST(WorldCommand, AWorldFromAnE57ScanLoadsAndIsExplored) {
  if (!fs::exists(kCube)) GTEST_SKIP() << "test data missing: " << kCube;
  test::TempDir tmp;
  const json s = buildAndExplore(tmp, {kCube, "--resolution", "0.05"});
  ASSERT_FALSE(s.is_null());
  // The 1 m cube seen from above: 21 x 21 cells of 0.05 m.
  EXPECT_EQ(s["size"], json({21, 21}));
  expectValidWorld(tmp.path() / "world");
}

TEST(WorldCommand, TheShippedRulesFileBuildsAWorldThatIsExplored) {
  // datasets/terrain-rules/hexapod-courtyard.yaml, the example the README points to: the paper's
  // hexapod with the full D435-sized camera. In the milk-carton frame the brown wooden table is
  // "ground", not turf (cli.md's example green box would take it).
  const fs::path rules =
      fs::path(TRAVEX_SOURCE_DIR) / "datasets" / "terrain-rules" / "hexapod-courtyard.yaml";
  ASSERT_TRUE(fs::exists(rules)) << rules;
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  test::TempDir tmp;
  const fs::path world = tmp.path() / "world";
  auto r = runTravex({"world", "--from", kMilk, "--pose", kMilkPose, "--terrain-rules",
                      rules.string(), "--out", world.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = readJson(world / "summary.json");
  int turf = -1, ground = -1;
  for (const auto& t : s["terrains"]) {
    if (t["name"] == "turf-green") turf = t["cells"].get<int>();
    if (t["name"] == "ground") ground = t["cells"].get<int>();
  }
  EXPECT_GE(turf, 0);
  EXPECT_LT(turf, s["cells_measured"].get<int>() / 10) << "the table is not turf";
  EXPECT_GT(ground, 0);
  r = runTravex({"explore", "--world", world.string(), "--out", (tmp.path() / "ex").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  expectValidWorld(world);
}

TEST(WorldCommand, BadRulesAndInputsAreExitTwoWithOneLine) {
  if (!fs::exists(kCube)) GTEST_SKIP() << "test data missing: " << kCube;
  test::TempDir tmp;
  const std::string head(kGaitsRobot);
  struct Case {
    std::string name, rules, mentions;
  };
  const std::vector<Case> cases = {
      {"malformed", head + "terrains: [unclosed\n", "malformed YAML"},
      {"unknown-gait",
       head + "terrains:\n  - {id: 0, name: a, speed: {fast: 1, tall: 1, crawl: 1}}\ndefault: 0\n",
       "'crawl'"},
      {"duplicate-id",
       head + "terrains:\n  - {id: 3, name: a, speed: {fast: 1, tall: 1}}\n"
              "  - {id: 3, name: b, speed: {fast: 1, tall: 1}}\ndefault: 3\n",
       "already used by terrains[0] (a)"},
      {"no-default", head + "terrains:\n  - {id: 0, name: a, speed: {fast: 1, tall: 1}}\n",
       "missing required key 'default'"},
  };
  for (const auto& c : cases) {
    const fs::path rules = tmp.path() / (c.name + ".yaml");
    test::writeFile(rules, c.rules);
    const fs::path out = tmp.path() / c.name;
    const auto r = runTravex(
        {"world", "--from", kCube, "--terrain-rules", rules.string(), "--out", out.string()});
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(rules.string()), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(test::lineCount(r.err), 1u) << r.err;
    EXPECT_FALSE(fs::exists(out / "world.yaml")) << c.name;
  }
  // A missing rules file, a missing cloud, a bad flag.
  const fs::path good = tmp.path() / "good.yaml";
  test::writeFile(good, head + kTerrains);
  const std::string out = (tmp.path() / "x").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> more = {
      {{"world", "--from", kCube, "--terrain-rules", (tmp.path() / "none.yaml").string(), "--out",
        out},
       "none.yaml"},
      // A folder was an internal error (exit 1) from the stream read.
      {{"world", "--from", kCube, "--terrain-rules", tmp.path().string(), "--out", out},
       "is a folder, not a terrain rules file"},
      {{"world", "--from", "/no/such.pcd", "--terrain-rules", good.string(), "--out", out},
       "/no/such.pcd"},
      {{"world", "--from", kCube, "--terrain-rules", good.string(), "--resolution", "-1", "--out",
        out},
       "--resolution"},
      {{"world", "--from", kCube, "--terrain-rules", good.string(), "--bounds", "5,5,6,6", "--out",
        out},
       "--bounds"},
  };
  for (const auto& [args, mentions] : more) {
    const auto r = runTravex(args);
    EXPECT_EQ(r.code, 2) << mentions << ": " << r.err;
    EXPECT_NE(r.err.find(mentions), std::string::npos) << r.err;
    EXPECT_EQ(test::lineCount(r.err), 1u) << r.err;
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "world.yaml"));
}

}  // namespace
}  // namespace travex
