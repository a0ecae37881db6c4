// MapEvaluation: a map against the world it was made from (the tiny world, in simulation), hand
// counts of coverage, a known bias, and learned costs against true ones.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "TestWorlds.hpp"
#include "travex/core/Error.hpp"
#include "travex/robot/ExplorationOutputs.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/MapEvaluation.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;

/// A map on the world's own grid holding the true elevation where `known(ix, iy)`.
template <typename Known>
mapping::MapLayers truthMap(const World& w, Known&& known, float offset = 0.0f) {
  mapping::MapLayers m;
  m.geometry = w.geometry();
  m.elevation = w.geometry().makeLayer();
  m.passability = w.geometry().makeLayer();
  for (int iy = 0; iy < w.geometry().height; ++iy)
    for (int ix = 0; ix < w.geometry().width; ++ix)
      if (known(ix, iy)) {
        m.elevation(ix, iy) = w.elevation()(ix, iy) + offset;
        m.passability(ix, iy) = w.passability()(ix, iy);
      }
  return m;
}

TEST(MapEvaluation, CoverageOnTinyIsAHandCount) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  // tiny: 50 x 40 cells of 0.05 m, bounds [0.25, 2.25] x [0.25, 1.75]. Cell centres inside the
  // bounds: x 0.275…2.225 (ix 5..44, 40 columns), y 0.275…1.725 (iy 5..34, 30 rows): 1200 cells.
  // The map knows the columns ix < 20 (x < 1.0 m): ix 5..19 inside = 15 columns x 30 = 450.
  ASSERT_EQ(w->geometry().width, 50);
  ASSERT_EQ(w->geometry().height, 40);
  const auto map = truthMap(*w, [](int ix, int) { return ix < 20; });
  const MapEvaluation e = evaluateAgainstWorld(map, *w, w->obstacleRoughness());
  EXPECT_EQ(e.comparison.footprint_cells, 1200u);
  EXPECT_EQ(e.comparison.covered_cells, 450u);
  EXPECT_DOUBLE_EQ(e.comparison.coverage, 450.0 / 1200.0);
  EXPECT_EQ(e.comparison.overlap_cells, 20u * 40u);
  EXPECT_LT(e.comparison.elevation.rmse, 1e-6);
  EXPECT_EQ(e.comparison.passability.fp + e.comparison.passability.fn, 0u);
}

TEST(MapEvaluation, AShiftedMapShowsItsBias) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const auto map = truthMap(
      *w, [](int, int) { return true; }, 0.07f);
  const MapEvaluation e = evaluateAgainstWorld(map, *w, w->obstacleRoughness());
  EXPECT_NEAR(e.comparison.elevation.mean, 0.07, 1e-5);
  EXPECT_NEAR(e.comparison.elevation.rmse, 0.07, 1e-5);
  EXPECT_NEAR(e.comparison.elevation.p95, 0.07, 1e-5);
  EXPECT_LT(e.comparison.elevation.std, 1e-5);
}

TEST(MapEvaluation, TheExplorersMapOfTinyIsWithinTwoCentimetres) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  Explorer explorer(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  const ExplorationResult r = explorer.run();
  ASSERT_TRUE(r.finished) << r.reason;
  const NavigationModel nav = navigationModel(explorer);
  const MapEvaluation e = evaluateAgainstWorld(mapping::MapLayers::fromGrid(explorer.grid()), *w,
                                               p.get("obstacle_roughness"), &nav, "explorer model");
  const auto& c = e.comparison;
  EXPECT_GT(c.elevation.cells, 1000u);
  EXPECT_LT(c.elevation.rmse, 0.02);
  EXPECT_LT(std::abs(c.elevation.mean), 0.01);
  // Coverage counts the same cells as the explorer's explored area (known cells in the bounds).
  EXPECT_NEAR(c.coverage * 1200 * 0.05 * 0.05, r.explored_area_m2, 1e-9);
  ASSERT_TRUE(c.color_error_mean.has_value());
  EXPECT_LT(*c.color_error_mean, 30.0);
  // The learned fast gait ranks turf above pavement, as the world does (1/0.0015 vs 1/0.05).
  ASSERT_EQ(e.cost.size(), 2u);
  EXPECT_EQ(e.cost[0].gait, "fast");
  ASSERT_TRUE(e.cost[0].rank_agreement.has_value());
  EXPECT_DOUBLE_EQ(*e.cost[0].rank_agreement, 1.0);
  ASSERT_TRUE(e.cost[0].ratio_error.has_value());
  EXPECT_LT(*e.cost[0].ratio_error, std::log(2.0));

  // writeExplorationOutputs writes the same figures into evaluation/.
  const fs::path out = fs::temp_directory_path() / ("travex-mapeval-" + std::to_string(::getpid()));
  writeExplorationOutputs(explorer, out);
  std::ifstream in(out / "evaluation" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["coverage"].get<double>(), c.coverage);
  EXPECT_DOUBLE_EQ(j["elevation_error"]["rmse"].get<double>(), c.elevation.rmse);
  EXPECT_TRUE(j["cost"].contains("tall"));
  for (const char* png :
       {"elevation_error.png", "passability_disagreement.png", "unknown_cells.png"})
    EXPECT_TRUE(fs::exists(out / "evaluation" / png)) << png;
  fs::remove_all(out);
}

/// A model on tiny's grid with the cost `cost[terrain index]` everywhere.
NavigationModel constantModel(const World& w, const std::vector<std::vector<float>>& per_gait) {
  NavigationModel m;
  m.geometry = w.geometry();
  m.passability = w.passability();
  for (std::size_t g = 0; g < w.gaits().size(); ++g) {
    m.gaits.push_back(w.gaits()[g].name);
    Layer c = w.geometry().makeLayer();
    for (int iy = 0; iy < w.geometry().height; ++iy)
      for (int ix = 0; ix < w.geometry().width; ++ix)
        c(ix, iy) = per_gait[g][static_cast<std::size_t>(w.terrainIndex()(ix, iy))];
    m.gait_costs.push_back(c);
  }
  return m;
}

TEST(MapEvaluation, CostAgreementOfHandMadeModels) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  // tiny: pavement (index 0) speeds fast 1, tall 1; turf fast 0.03, tall 0.8. True relative
  // costs: fast 20 and 666.7 s/m (ratio 33.3), tall 80 and 100 (ratio 1.25).
  {
    const auto c = compareCosts(constantModel(*w, {{1.0f, 100.0f / 3.0f}, {2.0f, 2.5f}}), *w, "m");
    ASSERT_EQ(c.size(), 2u);
    EXPECT_DOUBLE_EQ(*c[0].rank_agreement, 1.0);
    EXPECT_NEAR(*c[0].ratio_error, 0.0, 1e-6);
    EXPECT_NEAR(*c[1].ratio_error, 0.0, 1e-6);
    EXPECT_NEAR(c[0].terrains[1].true_relative, 1.0 / (0.05 * 0.03), 1e-9);
    EXPECT_GT(c[0].terrains[0].cells, 0u);
  }
  {
    // Inverted fast costs: τ = −1; scaled ratios 1 vs 33.3 → mean |log| = log(33.3) / 2.
    const auto c = compareCosts(constantModel(*w, {{5.0f, 1.0f}, {1.0f, 1.0f}}), *w, "m");
    EXPECT_DOUBLE_EQ(*c[0].rank_agreement, -1.0);
    EXPECT_NEAR(*c[0].ratio_error, 0.5 * (std::log(5.0) + std::log(100.0 / 3.0)), 1e-5);
    // Constant model costs: no rank (τ undefined), ratio |log(1/1.25)| / 2.
    EXPECT_FALSE(c[1].rank_agreement.has_value());
    EXPECT_NEAR(*c[1].ratio_error, 0.5 * std::log(1.25), 1e-6);
    const auto j = costJson(c);
    EXPECT_TRUE(j["tall"]["rank_agreement"].is_null());
  }
  NavigationModel missing = constantModel(*w, {{1.0f, 1.0f}, {1.0f, 1.0f}});
  missing.gaits[1] = "crawl";
  EXPECT_THROW((void)compareCosts(missing, *w, "m"), InvalidInput);
}

TEST(MapEvaluation, RankAgreementLeavesOutTerrainsTheGaitCannotWalk) {
  // Pavement (x < 0.5 m), turf (0.5–1 m) and a wall terrain of speed 0 (x ≥ 1 m). A cost model
  // does not learn obstacles (passability does), so its cost on the wall is whatever class the
  // wall's top looks like. Counting the wall's infinite true cost in τ made a model that ranks
  // every walkable terrain right score τ = 0.15 on courtyard-large.
  WorldSpec spec = test::exampleSpec();
  spec.terrains.push_back({2, "wall", {0.0, 0.0}});
  const World w = test::makeWorld(
      spec, 30, 20, 0.05, [](const Position2&) { return 0.0; },
      [](const Position2& p) { return p.x() < 0.5 ? 0 : (p.x() < 1.0 ? 1 : 2); });
  const auto c = compareCosts(constantModel(w, {{1.0f, 33.0f, 1.0f}, {4.0f, 5.0f, 4.0f}}), w, "m");
  ASSERT_EQ(c.size(), 2u);
  ASSERT_EQ(c[0].terrains.size(), 3u);
  EXPECT_GT(c[0].terrains[2].cells, 0u);  // the wall has a model median, and no rank
  ASSERT_TRUE(c[0].rank_agreement.has_value());
  EXPECT_DOUBLE_EQ(*c[0].rank_agreement, 1.0);
  ASSERT_TRUE(c[1].rank_agreement.has_value());
  EXPECT_DOUBLE_EQ(*c[1].rank_agreement, 1.0);
}

}  // namespace
}  // namespace travex::robot
