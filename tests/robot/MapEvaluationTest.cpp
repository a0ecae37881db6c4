// MapEvaluation: a map against the world it was made from (the tiny world, in simulation), hand
// counts of coverage, a known bias, learned costs against true ones, and the gait the model
// finds cheapest per terrain against the world's.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "TestWorlds.hpp"
#include "travex/core/Error.hpp"
#include "travex/robot/ExplorationOutputs.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/MapEvaluation.hpp"
#include "travex/robot/Tour.hpp"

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
  // And it takes fast on pavement, tall on turf, as the world has it.
  ASSERT_TRUE(e.gait_choice.has_value());
  ASSERT_TRUE(e.gait_choice->agreement.has_value());
  EXPECT_DOUBLE_EQ(*e.gait_choice->agreement, 1.0);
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

/// A flat world of 10-column bands (0.5 m at 0.05 m), band k of terrain index k: 200 cells each.
World bandWorld(const WorldSpec& spec) {
  const int bands = static_cast<int>(spec.terrains.size());
  return test::makeWorld(
      spec, 10 * bands, 20, 0.05, [](const Position2&) { return 0.0; },
      [](const Position2& p) { return static_cast<int>(p.x() / 0.5); });
}

const TerrainGaitChoice* choiceOf(const GaitChoiceAgreement& c, const std::string& terrain) {
  for (const auto& t : c.terrains)
    if (t.name == terrain) return &t;
  return nullptr;
}

using Names = std::vector<std::string>;

TEST(MapEvaluation, GaitChoiceOfTheTrueModelAgreesOnEveryWalkableTerrain) {
  // Pavement (fast 1, tall 1 of 0.05 and 0.0125 m/s), turf (0.03, 0.8) and a wall nobody walks.
  // True costs: pavement fast 20 < tall 80 s/m, turf tall 100 < fast 666.7 s/m. The oracle's
  // model (Eq. 20 of v_max / v) orders the gaits so; the wall has no cost, so it is not listed.
  WorldSpec spec = test::exampleSpec();
  spec.terrains.push_back({2, "wall", {0.0, 0.0}});
  const World w = bandWorld(spec);
  const NavigationModel truth = trueNavigationModel(w, test::worldParameters(w));
  const auto cost = compareCosts(truth, w, "m");
  const auto c = compareGaitChoice(truth, w, cost, "m");
  ASSERT_TRUE(c.has_value());
  ASSERT_EQ(c->terrains.size(), 2u);
  EXPECT_EQ(c->terrains[0].name, "pavement");
  EXPECT_EQ(c->terrains[0].model_cheapest, Names{"fast"});
  EXPECT_EQ(c->terrains[0].true_cheapest, Names{"fast"});
  EXPECT_EQ(c->terrains[1].name, "turf");
  EXPECT_EQ(c->terrains[1].model_cheapest, Names{"tall"});
  EXPECT_EQ(c->terrains[1].true_cheapest, Names{"tall"});
  EXPECT_EQ(c->terrains[1].cells, 200u);
  ASSERT_TRUE(c->agreement.has_value());
  EXPECT_DOUBLE_EQ(*c->agreement, 1.0);
  ASSERT_TRUE(c->agreement_cells.has_value());
  EXPECT_DOUBLE_EQ(*c->agreement_cells, 1.0);
}

TEST(MapEvaluation, GaitChoiceFlagsGaitsSwappedOnATerrainThatRatioErrorCannotSee) {
  // Each gait's costs are right up to its own scale (ratio error 0, τ = 1): fast 1 : 33.3 as
  // 20 : 666.7 s/m, tall 40 : 50 as 80 : 100 s/m. But tall is priced 40× fast on pavement (the
  // truth: 4×), so on turf the model takes fast at 33.3 over tall at 50, where tall is 6.7×
  // cheaper. Pavement is one band (200 cells), turf two (400).
  const World w = test::makeWorld(
      test::exampleSpec(), 30, 20, 0.05, [](const Position2&) { return 0.0; },
      [](const Position2& p) { return p.x() < 0.5 ? 0 : 1; });
  const NavigationModel m = constantModel(w, {{1.0f, 100.0f / 3.0f}, {40.0f, 50.0f}});
  const auto cost = compareCosts(m, w, "m");
  for (const auto& a : cost) {
    ASSERT_TRUE(a.ratio_error.has_value()) << a.gait;
    EXPECT_NEAR(*a.ratio_error, 0.0, 1e-6) << a.gait;
    ASSERT_TRUE(a.rank_agreement.has_value()) << a.gait;
    EXPECT_DOUBLE_EQ(*a.rank_agreement, 1.0) << a.gait;
  }
  const auto c = compareGaitChoice(m, w, cost, "m");
  ASSERT_TRUE(c.has_value());
  ASSERT_EQ(c->terrains.size(), 2u);
  const TerrainGaitChoice* turf = choiceOf(*c, "turf");
  ASSERT_NE(turf, nullptr);
  EXPECT_EQ(turf->model_cheapest, Names{"fast"});
  EXPECT_EQ(turf->true_cheapest, Names{"tall"});
  EXPECT_FALSE(turf->agree);
  EXPECT_EQ(turf->cells, 400u);
  ASSERT_TRUE(c->agreement.has_value());
  EXPECT_DOUBLE_EQ(*c->agreement, 0.5);
  ASSERT_TRUE(c->agreement_cells.has_value());
  EXPECT_DOUBLE_EQ(*c->agreement_cells, 200.0 / 600.0);
  const auto j = gaitChoiceJson(*c);
  EXPECT_EQ(j["terrains"]["turf"]["model"], "fast");
  EXPECT_EQ(j["terrains"]["turf"]["true"], "tall");
  EXPECT_EQ(j["terrains"]["turf"]["agree"], false);
  EXPECT_EQ(j["terrains"]["turf"]["cells"], 400);
  EXPECT_EQ(j["terrains"]["pavement"]["model"], "fast");
  EXPECT_EQ(j["terrains"]["pavement"]["agree"], true);
  EXPECT_DOUBLE_EQ(j["agreement"].get<double>(), 0.5);
}

TEST(MapEvaluation, GaitChoiceTiesAgreeOnlyWhenEveryTiedModelGaitIsTrulyCheapest) {
  // tall's top speed 0.02 m/s. Pavement: fast 20 < tall 50 s/m. Mud and sand (0.1, 0.25): both
  // 1/0.005 = 200 s/m, which double arithmetic misses by an ulp (0.05·0.1 ≠ 0.02·0.25). Turf:
  // tall 62.5 < fast 666.7 s/m.
  WorldSpec spec = test::exampleSpec();
  spec.gaits[1].max_speed = 0.02;
  spec.terrains = {{0, "pavement", {1.0, 1.0}},
                   {1, "mud", {0.1, 0.25}},
                   {2, "sand", {0.1, 0.25}},
                   {3, "turf", {0.03, 0.8}}};
  const World w = bandWorld(spec);
  // The model ties on pavement (it cannot tell: Eq. 13 would take fast by its order, right by
  // luck) and on sand, prefers tall on mud and, wrongly, fast on turf.
  const NavigationModel m =
      constantModel(w, {{2.0f, 5.0f, 3.0f, 10.0f}, {2.0f, 4.0f, 3.0f, 12.0f}});
  const auto c = compareGaitChoice(m, w, compareCosts(m, w, "m"), "m");
  ASSERT_TRUE(c.has_value());
  ASSERT_EQ(c->terrains.size(), 4u);
  const Names both{"fast", "tall"};
  EXPECT_EQ(c->terrains[0].model_cheapest, both);
  EXPECT_EQ(c->terrains[0].true_cheapest, Names{"fast"});
  EXPECT_FALSE(c->terrains[0].agree);
  EXPECT_EQ(c->terrains[1].model_cheapest, Names{"tall"});
  EXPECT_EQ(c->terrains[1].true_cheapest, both);
  EXPECT_TRUE(c->terrains[1].agree);
  EXPECT_EQ(c->terrains[2].model_cheapest, both);
  EXPECT_EQ(c->terrains[2].true_cheapest, both);
  EXPECT_TRUE(c->terrains[2].agree);
  EXPECT_FALSE(c->terrains[3].agree);
  EXPECT_DOUBLE_EQ(*c->agreement, 0.5);
  // A tie is null in `model` / `true`; the lists name the tied gaits.
  const auto j = gaitChoiceJson(*c);
  EXPECT_TRUE(j["terrains"]["pavement"]["model"].is_null());
  EXPECT_EQ(j["terrains"]["pavement"]["true"], "fast");
  EXPECT_EQ(j["terrains"]["mud"]["model"], "tall");
  EXPECT_TRUE(j["terrains"]["mud"]["true"].is_null());
  EXPECT_EQ(j["terrains"]["sand"]["model_cheapest"], nlohmann::json(both));
  EXPECT_EQ(j["terrains"]["sand"]["true_cheapest"], nlohmann::json(both));
}

TEST(MapEvaluation, GaitChoiceComparesOnlyWalkableGaitsOnTerrainsEveryGaitModels) {
  // Pavement: tall has no model median, so it is not compared. Gravel (fast cannot walk it): the
  // model, which does not learn obstacles, prices fast lower, but only tall can be truly cheapest.
  // A wall nobody walks is not compared, although both gaits have a median on its top.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  WorldSpec spec = test::exampleSpec();
  spec.terrains.push_back({2, "gravel", {0.0, 0.5}});
  spec.terrains.push_back({3, "wall", {0.0, 0.0}});
  const World w = bandWorld(spec);
  const NavigationModel m = constantModel(w, {{1.0f, 33.0f, 2.0f, 3.0f}, {nan, 5.0f, 8.0f, 4.0f}});
  const auto c = compareGaitChoice(m, w, compareCosts(m, w, "m"), "m");
  ASSERT_TRUE(c.has_value());
  ASSERT_EQ(c->terrains.size(), 2u);
  EXPECT_EQ(c->terrains[0].name, "turf");
  EXPECT_TRUE(c->terrains[0].agree);
  EXPECT_EQ(c->terrains[1].name, "gravel");
  EXPECT_EQ(c->terrains[1].model_cheapest, Names{"fast"});
  EXPECT_EQ(c->terrains[1].true_cheapest, Names{"tall"});
  EXPECT_FALSE(c->terrains[1].agree);
  EXPECT_DOUBLE_EQ(*c->agreement, 0.5);

  // A gait without any median: nothing to compare, agreement null (not 0 or 1).
  const NavigationModel none = constantModel(w, {{1.0f, 33.0f, 2.0f, 3.0f}, {nan, nan, nan, nan}});
  const auto empty = compareGaitChoice(none, w, compareCosts(none, w, "m"), "m");
  ASSERT_TRUE(empty.has_value());
  EXPECT_TRUE(empty->terrains.empty());
  EXPECT_FALSE(empty->agreement.has_value());
  EXPECT_FALSE(empty->agreement_cells.has_value());
  EXPECT_TRUE(gaitChoiceJson(*empty)["agreement"].is_null());
}

TEST(MapEvaluation, GaitChoiceIsLeftOutOfASingleGaitWorldsSummary) {
  WorldSpec one = test::exampleSpec();
  one.gaits.resize(1);
  for (auto& t : one.terrains) t.speed.resize(1);
  const World w1 = bandWorld(one);
  const World w2 = bandWorld(test::exampleSpec());
  const auto map = [](const World& w) { return truthMap(w, [](int, int) { return true; }); };
  const fs::path out =
      fs::temp_directory_path() / ("travex-gaitchoice-" + std::to_string(::getpid()));
  const NavigationModel m1 = constantModel(w1, {{1.0f, 33.0f}});
  const MapEvaluation e1 = evaluateAgainstWorld(map(w1), w1, w1.obstacleRoughness(), &m1, "m");
  EXPECT_EQ(e1.cost.size(), 1u);
  EXPECT_FALSE(e1.gait_choice.has_value());
  EXPECT_FALSE(writeEvaluation(e1, out / "one", nlohmann::json::object()).contains("gait_choice"));
  const NavigationModel m2 = constantModel(w2, {{1.0f, 33.0f}, {4.0f, 5.0f}});
  const MapEvaluation e2 = evaluateAgainstWorld(map(w2), w2, w2.obstacleRoughness(), &m2, "m");
  ASSERT_TRUE(e2.gait_choice.has_value());
  const nlohmann::json j = writeEvaluation(e2, out / "two", nlohmann::json::object());
  ASSERT_TRUE(j.contains("gait_choice"));
  EXPECT_DOUBLE_EQ(j["gait_choice"]["agreement"].get<double>(), 1.0);
  std::ifstream in(out / "two" / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in)["gait_choice"], j["gait_choice"]);
  fs::remove_all(out);
}

TEST(MapEvaluation, TerrainsOfOneNameKeepAnEntryEach) {
  // world-format.md does not make terrain names unique: the second of a name is keyed with its id
  // (the JSON used to merge them into one entry).
  CostAgreement a;
  a.gait = "fast";
  a.terrains = {{0, "turf", 10, 1.0, 1.0}, {3, "turf", 20, 5.0, 6.0}, {4, "pavement", 5, 1.0, 1.0}};
  const auto j = costJson({a});
  const auto& t = j["fast"]["terrains"];
  ASSERT_EQ(t.size(), 3u) << t.dump();
  EXPECT_EQ(t["turf"]["id"], 0);
  EXPECT_EQ(t["turf (id 3)"]["id"], 3);
  EXPECT_EQ(t["turf (id 3)"]["cells"], 20);
}

}  // namespace
}  // namespace travex::robot
