// Benchmark tours: the navigators on tiny, determinism, the physical speed bound, a learned model
// beating the baseline where the turf lies on the way, and waypoints a map did not fully cover.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "TestWorlds.hpp"
#include "travex/core/Error.hpp"
#include "travex/planning/Footprint.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::robot {
namespace {

/// A model that knows the world exactly: its passability, and per-gait costs 1/speed relative
/// to v_max (fast 1 on pavement, 1/0.03 on turf, capped at c_max = 20; tall 4 and 5).
NavigationModel exactModel(const World& w) {
  NavigationModel m;
  m.geometry = w.geometry();
  m.passability = w.passability();
  for (std::size_t g = 0; g < w.gaits().size(); ++g) {
    m.gaits.push_back(w.gaits()[g].name);
    Layer c = m.geometry.makeLayer(0.0f);
    for (int iy = 0; iy < m.geometry.height; ++iy)
      for (int ix = 0; ix < m.geometry.width; ++ix) {
        const double v = w.speedAt(static_cast<GaitId>(g), m.geometry.center(ix, iy));
        c(ix, iy) = static_cast<float>(v > 0 ? std::min(0.05 / v, 20.0) : 20.0);
      }
    m.gait_costs.push_back(c);
  }
  return m;
}

TEST(Tour, NavigatorsReachTinysTourNoFasterThanTheSpeedBound) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const Tour& tour = w->tours().front();
  const NavigationModel model = exactModel(*w);
  const TourResult base = driveTour(w, tour, Navigator::Baseline, nullptr, p, 3);
  const TourResult learned = driveTour(w, tour, Navigator::Learned, &model, p, 3);
  const TourResult gaits = driveTour(w, tour, Navigator::GaitSelection, &model, p, 3);
  for (const TourResult* r : {&base, &learned, &gaits}) {
    ASSERT_TRUE(r->reached) << r->reason;
    EXPECT_EQ(r->segments.size(), tour.points.size() - 1);
    EXPECT_GE(r->total, r->path_length / (0.05 * (1 + 3 * 0.05)) - 1e-6);
    double sum = 0.0;  // the segments partition the tour's time
    for (Seconds t : r->segments) sum += t;
    EXPECT_NEAR(sum, r->total, 1e-9);
  }
  // Gait selection follows the baseline's flat-cost route (the same path to within a cell) but
  // walks the model's gaits: the tall gait on the turf where segment 1 ends, where the baseline
  // gets stuck in the fast gait, so it is never stuck and is faster.
  EXPECT_NEAR(gaits.path_length, base.path_length, w->geometry().resolution);
  EXPECT_EQ(gaits.stuck_events, 0);
  EXPECT_LT(gaits.total, base.total);
  int on_turf = 0, tall_on_turf = 0;
  for (const auto& [q, gait] : gaits.trajectory) {
    const CellIndex c = w->geometry().cellOf(q);
    if (!w->geometry().contains(c) || w->terrainIds()(c.x(), c.y()) != 1) continue;
    ++on_turf;
    tall_on_turf += gait == 1;
  }
  EXPECT_GT(on_turf, 0) << "the route never crosses turf";
  EXPECT_EQ(tall_on_turf, on_turf) << "the fast gait on turf";
  // Segment 1 ends on turf: the model switches to the tall gait where the turf begins, the
  // baseline only after a cost window stuck in the fast gait.
  EXPECT_LT(learned.total, base.total);
  EXPECT_EQ(base.stuck_events > 0, true);
  // Deterministic for a seed.
  const TourResult again = driveTour(w, tour, Navigator::Learned, &model, p, 3);
  EXPECT_EQ(again.total, learned.total);
  EXPECT_EQ(again.path_length, learned.path_length);
}

TEST(Tour, AWaypointWhoseFootprintTheMapMissedIsStillReached) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const Tour& tour = w->tours().front();
  NavigationModel model = exactModel(*w);
  // Unknown: the cells of the last waypoint's footprint on the side away from the others (as
  // when an exploration left the cells just outside its bounds unmapped).
  const GridGeometry& g = model.geometry;
  const Position2 last = tour.points.back();
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const Position2 c = g.center(ix, iy);
      if ((c - last).norm() <= 0.25 && c.x() < last.x() - 0.1) model.passability(ix, iy) = kUnknown;
    }
  // Without its footprint counted as known the waypoint is not a valid position of this map.
  const CellIndex wp = g.cellOf(last);
  ASSERT_EQ(planning::validRobotPositions(model.passability, g, 0.25)(wp.x(), wp.y()), 0.0f);
  const TourResult r = driveTour(w, tour, Navigator::Learned, &model, p, 1);
  EXPECT_TRUE(r.reached) << r.reason;
}

TEST(Tour, TheTrueModelCostsEachTerrainByItsSpeedThroughEq20) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const NavigationModel m = trueNavigationModel(*w, p);
  ASSERT_EQ(m.gaits.size(), 2u);
  EXPECT_EQ(m.gaits[0], "fast");
  const GridGeometry& g = m.geometry;
  // Eq. 20 with c_high = 20 of v_max / v: fast on pavement 1, tall 4 (0.0125 of 0.05 m/s); on
  // turf fast 1/0.03, tall 1/(0.25·0.8) = 5.
  const auto eq20 = [](double relative) { return 20.0 * std::tanh(relative / 20.0); };
  int pavement = 0, turf = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int id = w->terrainIds()(ix, iy);
      const double fast = m.gait_costs[0](ix, iy), tall = m.gait_costs[1](ix, iy);
      if (id == 0) {
        ++pavement;
        EXPECT_NEAR(fast, eq20(1.0), 1e-5);
        EXPECT_NEAR(tall, eq20(4.0), 1e-5);
      } else if (id == 1) {
        ++turf;
        EXPECT_NEAR(fast, eq20(1.0 / 0.03), 1e-4);
        EXPECT_NEAR(tall, eq20(5.0), 1e-5);
      }
    }
  EXPECT_GT(pavement, 0);
  EXPECT_GT(turf, 0);
}

TEST(Tour, TheOracleUsesTheTallGaitOnTurfAndBeatsTheBaseline) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const Tour& tour = w->tours().front();
  const TourResult base = driveTour(w, tour, Navigator::Baseline, nullptr, p, 3);
  const TourResult oracle = driveTour(w, tour, Navigator::Oracle, nullptr, p, 3);
  ASSERT_TRUE(oracle.reached) << oracle.reason;
  EXPECT_LT(oracle.total, base.total);
  // Segment 1 ends on turf: the oracle walks it with the tall gait and is never stuck.
  EXPECT_EQ(oracle.stuck_events, 0);
  bool tall = false;
  for (const auto& [q, gait] : oracle.trajectory) tall = tall || gait == 1;
  EXPECT_TRUE(tall);
  const NavigationModel model = exactModel(*w);
  EXPECT_THROW((void)driveTour(w, tour, Navigator::Oracle, &model, p, 3), InvalidConfig);
  EXPECT_EQ(parseNavigator("oracle"), Navigator::Oracle);
  EXPECT_STREQ(navigatorName(Navigator::Oracle), "oracle");
}

TEST(Tour, ANavigationModelSavedIsLoadedBackWithItsWorldAndAMissingLayerIsNamed) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  NavigationModel m = exactModel(*w);
  m.world = "tiny";
  m.passability(3, 4) = std::numeric_limits<float>::quiet_NaN();
  const auto dir =
      std::filesystem::temp_directory_path() / ("travex-navmodel-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  m.save(dir);
  const NavigationModel back = NavigationModel::load(dir);
  EXPECT_EQ(back.world, "tiny");
  EXPECT_EQ(back.gaits, m.gaits);
  EXPECT_TRUE(std::isnan(back.passability(3, 4)));
  EXPECT_EQ(back.passability(5, 5), m.passability(5, 5));
  ASSERT_EQ(back.gait_costs.size(), 2u);
  EXPECT_EQ((back.gait_costs[1] - m.gait_costs[1]).cwiseAbs().maxCoeff(), 0.0f);
  std::filesystem::remove(dir / "cost_tall.tif");
  try {
    (void)NavigationModel::load(dir);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("cost_tall.tif: missing"), std::string::npos) << e.what();
  }
  // A repeated key in navigation.yaml: yaml-cpp reads the first, so the second was ignored.
  m.save(dir);
  std::ofstream(dir / "navigation.yaml", std::ios::app) << "world: other\n";
  try {
    (void)NavigationModel::load(dir);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("navigation.yaml: key 'world' appears twice"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Tour, ModelNavigatorsNeedAModel) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  EXPECT_THROW((void)driveTour(w, w->tours().front(), Navigator::Learned, nullptr, p, 1),
               InvalidConfig);
  EXPECT_THROW((void)parseNavigator("teleport"), InvalidConfig);
  // A model whose map does not hold the tour (learned on another world) is refused, not driven
  // into "not reached" segments.
  NavigationModel small = exactModel(*w);
  small.geometry.width /= 4;
  small.geometry.height /= 4;
  small.passability = small.geometry.makeLayer(1.0f);
  for (auto& c : small.gait_costs) c = small.geometry.makeLayer(1.0f);
  try {
    (void)driveTour(w, w->tours().front(), Navigator::Learned, &small, p, 1);
    ADD_FAILURE() << "a model whose map misses the tour was driven";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("another world"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseNavigator("gait-selection"), Navigator::GaitSelection);
}

}  // namespace
}  // namespace travex::robot
