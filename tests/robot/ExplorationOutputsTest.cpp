// ExplorationOutputs: navigationModel() and what writeExplorationOutputs() writes for explorations
// of the tiny world, read back from disk. The figure panels are compared pixel by pixel with what
// docs/decisions/explorer.md ("Figures") says they show: the map block sits below the title band
// (Legend.hpp: pixel (r, c) of the map is at (r + titleHeight(), c)), upscaled by
// defaultScale() with row 0 at the largest y (Figures.hpp), unknown cells as mapping's two-gray
// checkerboard.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "TestWorlds.hpp"
#include "travex/planning/CostMap.hpp"
#include "travex/robot/ExplorationOutputs.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/Figures.hpp"
#include "travex/robot/MapEvaluation.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;
namespace fig = figures;

/// Equal as layers, NaN equal to NaN.
::testing::AssertionResult sameLayer(const Layer& a, const Layer& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure()
           << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const float x = a.data()[i], y = b.data()[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y))))
      return ::testing::AssertionFailure() << "cell " << i << ": " << x << " vs " << y;
  }
  return ::testing::AssertionSuccess();
}

/// The unknown checkerboard of a rendered cell in image row r, column c (mapping's Render).
cv::Vec3b unknownColor(int r, int c) {
  const Rgb8 u = ((r + c) & 1) ? mapping::kUnknownB : mapping::kUnknownA;
  return {u.b, u.g, u.r};
}

/// Compares the map block of a panel with `expected(ix, iy)` (a BGR colour, or nullopt to skip
/// the cell): every pixel of cell (ix, iy)'s s × s block at row titleHeight() + (H − 1 − iy)·s,
/// column ix·s. Returns the number of cells compared; counts mismatching cells into `bad` and
/// describes the first in `first`.
template <typename Expected>
int compareMap(const cv::Mat& panel, const GridGeometry& g, int s, Expected&& expected, int& bad,
               std::string& first) {
  bad = 0;
  int compared = 0;
  const int top = fig::titleHeight();
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const std::optional<cv::Vec3b> want = expected(ix, iy);
      if (!want) continue;
      ++compared;
      const int r0 = top + (g.height - 1 - iy) * s, c0 = ix * s;
      bool ok = true;
      cv::Vec3b got;
      for (int r = r0; r < r0 + s && ok; ++r)
        for (int c = c0; c < c0 + s && ok; ++c) {
          got = panel.at<cv::Vec3b>(r, c);
          ok = got == *want;
        }
      if (!ok && bad++ == 0) {
        std::ostringstream os;
        os << "cell (" << ix << ", " << iy << "): got " << got << ", want " << *want;
        first = os.str();
      }
    }
  return compared;
}

/// Reads a panel and checks it holds the map block of grid `g` at scale `s` below its title.
cv::Mat readPanel(const fs::path& png, const GridGeometry& g, int s) {
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << png;
  if (img.empty()) return img;
  EXPECT_GE(img.rows, fig::titleHeight() + g.height * s) << png;
  EXPECT_GE(img.cols, g.width * s) << png;
  if (img.rows < fig::titleHeight() + g.height * s || img.cols < g.width * s) return {};
  return img;
}

/// A short proposed exploration of tiny (the CLI's parameters, seed 1) and its outputs, shared
/// by the tests of the suite: long enough for map updates and learning rounds of both gaits.
class ExplorationOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = test::tinyWorld();
    if (!world_) return;
    const Parameters p = test::worldParameters(*world_);
    ExplorerOptions o = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
    o.max_time = 150.0;
    explorer_ = std::make_unique<Explorer>(world_, p, o, 1);
    result_ = explorer_->run();
    out_ = fs::temp_directory_path() / ("travex-outputs-" + std::to_string(::getpid()));
    fs::remove_all(out_);
    writeExplorationOutputs(*explorer_, out_);
  }
  static void TearDownTestSuite() {
    if (!out_.empty()) fs::remove_all(out_);
    explorer_.reset();
    world_.reset();
  }
  void SetUp() override {
    if (!world_) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  }

  static std::shared_ptr<const World> world_;
  static std::unique_ptr<Explorer> explorer_;
  static ExplorationResult result_;
  static fs::path out_;
};

std::shared_ptr<const World> ExplorationOutputs::world_;
std::unique_ptr<Explorer> ExplorationOutputs::explorer_;
ExplorationResult ExplorationOutputs::result_;
fs::path ExplorationOutputs::out_;

TEST_F(ExplorationOutputs, NavigationModelIsTheGridsPassabilityAndEachGaitsPlanningCost) {
  Explorer& e = *explorer_;
  const NavigationModel nav = navigationModel(e);
  const GridGeometry& g = e.grid().geometry();
  EXPECT_EQ(nav.geometry.width, g.width);
  EXPECT_EQ(nav.geometry.height, g.height);
  EXPECT_DOUBLE_EQ(nav.geometry.resolution, g.resolution);
  EXPECT_EQ(nav.geometry.origin, g.origin);
  EXPECT_TRUE(sameLayer(nav.passability, e.grid().passability()));
  EXPECT_EQ(nav.world, "tiny");
  ASSERT_EQ(nav.gaits, (std::vector<std::string>{"fast", "tall"}));
  ASSERT_EQ(nav.gait_costs.size(), 2u);
  for (GaitId gi = 0; gi < 2; ++gi) {
    const Layer cost = e.models().model(gi).planningCost();
    EXPECT_TRUE(sameLayer(nav.gait_costs[static_cast<std::size_t>(gi)], cost)) << "gait " << gi;
    EXPECT_GT((cost.array() == cost.array()).count(), 100) << "gait " << gi << " predicts nothing";
  }
  // The two gaits' layers differ: the model does not hand one gait's costs out for both.
  EXPECT_FALSE(sameLayer(nav.gait_costs[0], nav.gait_costs[1]));

  // model/ is what `travex tour --model` loads: the same model, its world recorded.
  const NavigationModel saved = NavigationModel::load(out_ / "model");
  EXPECT_EQ(saved.world, "tiny");
  EXPECT_EQ(saved.gaits, nav.gaits);
  EXPECT_TRUE(sameLayer(saved.passability, nav.passability));
  std::ifstream in(out_ / "model" / "navigation.yaml");
  std::stringstream yaml;
  yaml << in.rdbuf();
  EXPECT_NE(yaml.str().find("world: tiny"), std::string::npos) << yaml.str();
}

TEST_F(ExplorationOutputs, SelectedGaitPanelIsTheFinalModelsCheapestGaitPerCell) {
  // Eq. 13 over every gait's model: where both gaits predict a cost, the panel shows
  // CostModelSet::bestGait() in gaitColor(). Where a gait has no prediction, CostMap gives it
  // c_max on cells under a valid robot position (Eq. 18): a valid cell without any prediction
  // shows gait 0 (the tie's lower id); a cell without any prediction far from every valid
  // position shows "no prediction" gray. Cells in between are not compared.
  Explorer& e = *explorer_;
  const GridGeometry& g = e.grid().geometry();
  const int s = fig::defaultScale(g);
  auto& models = e.models();
  const IntLayer best = models.bestGait();
  const Layer fast = models.model(0).planningCost(), tall = models.model(1).planningCost();
  const Layer& valid = e.validPositions();
  ASSERT_EQ(valid.rows(), g.width);
  ASSERT_EQ(valid.cols(), g.height);
  const double reach = e.parameters().get("robot_radius") + 1.5 * g.resolution;
  const auto nearValid = [&](int ix, int iy) {
    for (int jy = 0; jy < g.height; ++jy)
      for (int jx = 0; jx < g.width; ++jx)
        if (valid(jx, jy) >= 0.5f && (g.center(jx, jy) - g.center(ix, iy)).norm() <= reach)
          return true;
    return false;
  };
  int both = 0, fast_cells = 0, tall_cells = 0;
  const auto expected = [&](int ix, int iy) -> std::optional<cv::Vec3b> {
    const bool f = std::isfinite(fast(ix, iy)), t = std::isfinite(tall(ix, iy));
    if (f && t) {
      ++both;
      (best(ix, iy) == 0 ? fast_cells : tall_cells)++;
      return fig::gaitColor(best(ix, iy));
    }
    if (!f && !t) {
      if (valid(ix, iy) >= 0.5f) return fig::gaitColor(0);
      if (!nearValid(ix, iy)) return fig::gaitColor(-1);
    }
    return std::nullopt;
  };
  const cv::Mat panel = readPanel(out_ / "figures" / "selected_gait.png", g, s);
  ASSERT_FALSE(panel.empty());
  int bad = 0;
  std::string first;
  compareMap(panel, g, s, expected, bad, first);
  EXPECT_EQ(bad, 0) << first;
  // The comparison covers the mapped area and cells of both gaits (after 150 s every cell of
  // tiny's grid is mapped and predicted by both gaits: fast on pavement, tall on turf).
  EXPECT_GT(both, 500);
  EXPECT_GT(fast_cells, 50);
  EXPECT_GT(tall_cells, 50);
  EXPECT_NE(fig::gaitColor(0), fig::gaitColor(1));
}

TEST_F(ExplorationOutputs, PlanningCostPanelIsTheFinalModelsMergedCostOnValidPositions) {
  // Eq. 12-13 over every gait's model on the last valid robot positions (explorer.md "Figures"),
  // colour-mapped over [1, cost_max]; cells where the robot's centre may not stand show the
  // unknown checkerboard.
  Explorer& e = *explorer_;
  const GridGeometry& g = e.grid().geometry();
  const int s = fig::defaultScale(g);
  auto& models = e.models();
  const std::vector<Layer> costs{models.model(0).planningCost(), models.model(1).planningCost()};
  const Layer& valid = e.validPositions();
  const planning::CostMap cm = planning::CostMap::fromGaitCosts(
      costs, valid, g, planning::CostMapOptions::fromParameters(e.parameters()));
  const float cmax = static_cast<float>(e.parameters().get("cost_max"));
  const cv::Mat colors = fig::colorize(cm.planningCost(), 1.f, cmax);
  const Layer best_cost = models.bestCost();
  int valid_cells = 0, invalid_cells = 0;
  const auto expected = [&](int ix, int iy) -> std::optional<cv::Vec3b> {
    const int r = g.height - 1 - iy;
    if (!(valid(ix, iy) >= 0.5f)) {
      ++invalid_cells;
      return unknownColor(r, ix);
    }
    ++valid_cells;
    // Eq. 12's footprint max (and the c_loss cone) never lowers a cell below its own Eq. 13 cost.
    if (std::isfinite(best_cost(ix, iy))) {
      EXPECT_GE(cm.planningCost()(ix, iy), best_cost(ix, iy)) << ix << ", " << iy;
    }
    return colors.at<cv::Vec3b>(r, ix);
  };
  const cv::Mat panel = readPanel(out_ / "figures" / "planning_cost.png", g, s);
  ASSERT_FALSE(panel.empty());
  int bad = 0;
  std::string first;
  compareMap(panel, g, s, expected, bad, first);
  EXPECT_EQ(bad, 0) << first;
  EXPECT_GT(valid_cells, 200);
  EXPECT_GT(invalid_cells, 200);
  // Not one flat colour: the merged cost is higher on turf than on pavement somewhere.
  const auto [lo, hi] = fig::finiteRange(cm.planningCost());
  EXPECT_GT(hi, lo + 0.5f);
}

TEST_F(ExplorationOutputs, EvaluationIsTheMapEvaluationOfTheFinalMapAndModel) {
  // writeExplorationOutputs writes the same figures into evaluation/.
  Explorer& explorer = *explorer_;
  const Parameters& p = explorer.parameters();
  const NavigationModel nav = navigationModel(explorer);
  const MapEvaluation e = evaluateAgainstWorld(mapping::MapLayers::fromGrid(explorer.grid()),
                                               *world_, p.get("obstacle_roughness"), &nav, "model");
  const auto& c = e.comparison;
  const fs::path& out = out_;
  std::ifstream in(out / "evaluation" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["coverage"].get<double>(), c.coverage);
  EXPECT_DOUBLE_EQ(j["elevation_error"]["rmse"].get<double>(), c.elevation.rmse);
  EXPECT_TRUE(j["cost"].contains("tall"));
  EXPECT_TRUE(j.contains("gait_choice"));
  for (const char* png :
       {"elevation_error.png", "passability_disagreement.png", "unknown_cells.png"})
    EXPECT_TRUE(fs::exists(out / "evaluation" / png)) << png;
  EXPECT_EQ(j["world"], "tiny");
}

TEST_F(ExplorationOutputs, InformationGainBeforeTheFirstSpatialUpdateIsTheUnknownCheckerboard) {
  // no_progress_timeout = 1 s ends the run before the first spatial goal identification
  // (0.33 Hz, Table 4): there is no gain to show, and the panel is the unknown checkerboard.
  const auto& w = world_;
  const Parameters p = test::worldParameters(*w);
  ExplorerOptions o = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  o.no_progress_timeout = 1.0;
  Explorer e(w, p, o, 1);
  const ExplorationResult r = e.run();
  ASSERT_FALSE(r.finished);
  const GridGeometry& g = e.grid().geometry();
  const auto fits = [&](const Layer& l) { return l.rows() == g.width && l.cols() == g.height; };
  ASSERT_FALSE(fits(e.spatialGoals().informationGain())) << "a spatial update ran";
  ASSERT_FALSE(fits(e.lastInformativeGain()));
  const fs::path out =
      fs::temp_directory_path() / ("travex-outputs-short-" + std::to_string(::getpid()));
  fs::remove_all(out);
  writeExplorationOutputs(e, out);
  const int s = fig::defaultScale(g);
  const cv::Mat panel = readPanel(out / "figures" / "information_gain.png", g, s);
  ASSERT_FALSE(panel.empty());
  int bad = 0;
  std::string first;
  const int compared = compareMap(
      panel, g, s,
      [&](int ix, int iy) -> std::optional<cv::Vec3b> {
        return unknownColor(g.height - 1 - iy, ix);
      },
      bad, first);
  EXPECT_EQ(compared, g.width * g.height);
  EXPECT_EQ(bad, 0) << first;
  // The model it writes records its world like a finished run's.
  EXPECT_EQ(NavigationModel::load(out / "model").world, "tiny");
  fs::remove_all(out);
}

TEST_F(ExplorationOutputs, ARobotsRunNamesItsSiteAndSkipsTheEvaluation) {
  // An explorer on a robot (here the world's simulator, driven from outside) has no ground
  // truth: the outputs name its site and sensor, and evaluation/ says why it is empty.
  const Parameters p = test::worldParameters(*world_);
  ExplorerOptions o = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  o.max_time = 20.0;
  Simulator robot(world_, 1, SimulatorOptions::fromParameters(p));
  ExplorationSite site = ExplorationSite::of(*world_);
  site.name = "field";
  Explorer e(robot, site, p, o, 1);
  (void)e.run();
  const fs::path out =
      fs::temp_directory_path() / ("travex-outputs-robot-" + std::to_string(::getpid()));
  fs::remove_all(out);
  writeExplorationOutputs(e, out);
  std::ifstream ev(out / "evaluation" / "summary.json");
  const auto j = nlohmann::json::parse(ev);
  EXPECT_EQ(j["world"], "field");
  ASSERT_TRUE(j.contains("skipped"));
  EXPECT_NE(j["skipped"].get<std::string>().find("no world"), std::string::npos) << j["skipped"];
  EXPECT_FALSE(j.contains("coverage"));
  std::ifstream map(out / "map" / "summary.json");
  const auto m = nlohmann::json::parse(map);
  EXPECT_EQ(m["inputs"][0], "robot's pinhole camera, site field");
  EXPECT_GT(m["frames"].get<int>(), 0);
  EXPECT_EQ(NavigationModel::load(out / "model").world, "field");
  fs::remove_all(out);
}

}  // namespace
}  // namespace travex::robot
