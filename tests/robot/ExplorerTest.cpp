#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "TestWorlds.hpp"
#include "travex/core/Format.hpp"
#include "travex/robot/Explorer.hpp"

namespace travex::robot {
namespace {

/// Median of a layer over the cells of one terrain id of the world.
double medianOver(const Layer& cost, const World& w, int terrain_id) {
  std::vector<double> v;
  const auto& ids = w.terrainIds();
  for (int iy = 0; iy < cost.cols(); ++iy)
    for (int ix = 0; ix < cost.rows(); ++ix)
      if (ids(ix, iy) == terrain_id && std::isfinite(cost(ix, iy))) v.push_back(cost(ix, iy));
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(Explorer, TinyExplorationEndsWithNoGoalsAndLearnsTurfIsCostly) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  const ExplorationResult r = e.run();
  EXPECT_TRUE(r.finished) << r.reason;
  EXPECT_EQ(r.reason, "no goals left");
  EXPECT_TRUE(e.spatialGoalCells().empty());
  EXPECT_EQ(e.costGoalCount(), 0u);
  // The whole of tiny's 2.0 m × 1.5 m bounds is mapped (3.0 m², all 1200 cells, seeds 1 and 3
  // measured); a margin of 5 %, and never more than the bounds hold.
  EXPECT_GE(r.explored_area_m2, 0.95 * 2.0 * 1.5);
  EXPECT_LE(r.explored_area_m2, 2.0 * 1.5 + 1e-9);
  // The learned fast-gait planning cost on turf (id 1) is at least 5× its cost on pavement (id 0).
  auto& models = e.models();
  const Layer fast = models.model(0).planningCost();
  const double pavement = medianOver(fast, *w, 0), turf = medianOver(fast, *w, 1);
  ASSERT_TRUE(std::isfinite(pavement) && std::isfinite(turf));
  EXPECT_GE(turf, 5.0 * pavement) << "pavement " << pavement << " turf " << turf;
}

TEST(Explorer, SpatialOnlyPlansOnItsReactiveGaitsLearnedCost) {
  const std::string dir = test::worldDir("courtyard-small");
  if (!std::filesystem::exists(dir + "/world.yaml"))
    GTEST_SKIP() << "datasets/worlds/courtyard-small is missing";
  const auto w = test::share(World::load(dir));
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::SpatialOnly), 1);
  while (e.result().replans == 0 && e.now() < 300.0 && e.step()) {
  }
  ASSERT_GT(e.result().replans, 0);
  // Gaits stay reactive (fast by default, the reflex when stuck) ...
  EXPECT_EQ(e.controller().policy(), Controller::Policy::Reactive);
  // ... and the routes use the learned cost of the gait the reactive controller walks (the
  // default gait 0), not the flat Eq. 5 and not Eq. 13's minimum over gaits it cannot choose.
  const planning::CostMap& cm = e.costMap();
  EXPECT_FALSE(cm.isFlat());
  EXPECT_EQ(cm.gaitCount(), 1);
  // Spatial-only pursues no cost goal.
  ASSERT_TRUE(e.currentGoal().has_value());
  EXPECT_FALSE(e.currentGoalGait().has_value());
  // Cell by cell, the map's best cost is gait 0's learned planning cost of that plan (the step
  // that planned updates no model after it): where the model predicts, that value; where it
  // does not (NaN) on a valid robot position, Eq. 18's c_max (fromGaitCosts fills the NaN cells
  // under a valid footprint). Returns the cells where gait 1's cost is lower, where Eq. 13's
  // minimum over both gaits would differ.
  const float c_max = static_cast<float>(p.get("cost_max"));
  const auto checkPlanCost = [&]() {
    const planning::CostMap& m = e.costMap();
    const Layer& fast = e.models().model(0).planningCostLayer();
    const Layer& tall = e.models().model(1).planningCostLayer();
    const Layer& valid = e.validPositions();
    EXPECT_EQ(m.gaitCount(), 1);
    EXPECT_EQ(m.bestGaitCost().rows(), fast.rows());
    EXPECT_EQ(m.bestGaitCost().cols(), fast.cols());
    if (m.bestGaitCost().size() != fast.size()) return 0;
    int predicted = 0, tall_cheaper = 0, wrong = 0;
    for (int iy = 0; iy < fast.cols(); ++iy)
      for (int ix = 0; ix < fast.rows(); ++ix) {
        const float best = m.bestGaitCost()(ix, iy), c = fast(ix, iy);
        if (!std::isnan(c)) {
          ++predicted;
          wrong += !(best == c);
          tall_cheaper += !std::isnan(tall(ix, iy)) && tall(ix, iy) < c;
        } else if (valid(ix, iy) > 0.5f) {
          wrong += !(best == c_max);
        } else {
          wrong += !(std::isnan(best) || best == c_max);
        }
      }
    EXPECT_GT(predicted, 0);
    EXPECT_EQ(wrong, 0) << "cells whose planning cost is not gait 0's, at " << e.now() << " s";
    return tall_cheaper;
  };
  checkPlanCost();  // the first plan: nothing measured yet, gait 0's prior everywhere
  // Every later plan until gait 0's model has learned (its cost is no longer one value).
  const auto learned = [&]() {
    const Layer& fast = e.models().model(0).planningCostLayer();
    float lo = INFINITY, hi = -INFINITY;
    for (Eigen::Index i = 0; i < fast.size(); ++i)
      if (std::isfinite(fast(i))) {
        lo = std::min(lo, fast(i));
        hi = std::max(hi, fast(i));
      }
    return hi > lo;
  };
  int plans = e.result().replans;
  while (!learned() && e.now() < 900.0 && e.step())
    if (e.result().replans != plans) {
      plans = e.result().replans;
      checkPlanCost();
    }
  ASSERT_TRUE(learned()) << "gait 0 learned nothing by " << e.now() << " s";
  EXPECT_GT(plans, 1);
  // The proposed method plans on every gait's cost.
  Explorer q(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  while (q.result().replans == 0 && q.now() < 300.0 && q.step()) {
  }
  ASSERT_GT(q.result().replans, 0);
  EXPECT_EQ(q.costMap().gaitCount(), static_cast<int>(w->gaits().size()));
}

TEST(Explorer, GoalChangeTriggersReplanning) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  // Learning (0.1 Hz) and spatial (0.33 Hz) ticks change the goal set on their own, so a twin
  // with the same seed, never marked, shows what the run does without the mark. Find in the
  // twin a 1.5 s window (more than the 1 Hz planning period) after its first plan in which it
  // neither replans nor samples a cost; the marked run is identical up to
  // the window (same seed), is marked at its start, and must replan inside it.
  const auto opts = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  const Seconds window = 1.5;
  Explorer twin(w, p, opts, 3);
  std::vector<std::pair<Seconds, int>> history;  // (time, replans) before each step
  std::optional<Seconds> t_mark;
  int before = -1;
  while (!t_mark && twin.now() < 300.0) {
    const bool quiet = !twin.controller().samplingActive() && twin.result().replans > 0;
    history.emplace_back(twin.now(), quiet ? twin.result().replans : -1);
    if (!twin.step()) break;
    // The earliest start s with the same replans (and quiet) at every step in [s, now].
    const int r = history.back().second;
    if (r < 0 || twin.result().replans != r || twin.controller().samplingActive()) continue;
    std::size_t k = history.size() - 1;
    while (k > 0 && history[k - 1].second == r) --k;
    if (twin.now() - history[k].first >= window + 0.1) {
      t_mark = history[k].first + 0.05;
      before = r;
    }
  }
  ASSERT_TRUE(t_mark.has_value()) << "the twin never held a plan for " << window << " s";
  Explorer e(w, p, opts, 3);
  while (e.now() < *t_mark && e.step()) {
  }
  ASSERT_EQ(e.result().replans, before);  // same seed, same run so far
  e.markGoalsChanged();
  while (e.now() < *t_mark + window && e.step()) {
  }
  // The twin, unmarked, held its plan through this window; the marked run replanned.
  EXPECT_GT(e.result().replans, before) << "marked at " << *t_mark << " s";
}

TEST(Explorer, ReachingACostGoalEnforcesItsGait) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  std::optional<GaitId> pursued;
  bool checked = false;
  while (e.step()) {
    if (e.controller().samplingActive()) {
      ASSERT_TRUE(pursued.has_value());
      ASSERT_TRUE(e.controller().enforcedGait().has_value());
      EXPECT_EQ(*e.controller().enforcedGait(), *pursued);
      EXPECT_EQ(e.robot().gait(), *pursued);
      checked = true;
      break;
    }
    if (e.currentGoal()) pursued = e.currentGoalGait();
  }
  EXPECT_TRUE(checked) << "the exploration never reached a cost goal";
}

TEST(Explorer, UnreachableUserGoalIsDroppedAndReported) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  // A goal in the image corner: no valid robot position (the footprint leaves the images).
  e.addUserGoal({CellIndex(0, 0)});
  EXPECT_EQ(e.userGoalCount(), 1u);
  while (e.result().dropped_sites == 0 && e.now() < 120.0 && e.step()) {
  }
  EXPECT_EQ(e.result().dropped_sites, 1);
  ASSERT_EQ(e.result().drop_reasons.size(), 1u);
  EXPECT_NE(e.result().drop_reasons.front().find("unreachable"), std::string::npos)
      << e.result().drop_reasons.front();
  // The dropped site is the user goal: it is given up (no longer held) ...
  EXPECT_EQ(e.userGoalCount(), 0u);
  // ... and the same run without it has dropped nothing by then.
  const Seconds t_drop = e.now();
  Explorer control(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  while (control.now() < t_drop && control.step()) {
  }
  EXPECT_GE(control.now(), t_drop);
  EXPECT_EQ(control.result().dropped_sites, 0);
  EXPECT_TRUE(control.result().drop_reasons.empty());
}

/// 6 m × 6 m of flat ground with a 1 m wall across it but for a 1 m gap: a robot starting at
/// (1.05, 1.05) must walk through the gap to see the far side, so spatial goals are reached.
std::shared_ptr<const World> wallWithAGap(SensorType sensor) {
  WorldSpec s = test::exampleSpec(sensor);
  s.has_start = true;
  s.start = Pose2{Position2(1.05, 1.05), 0.0};
  return test::share(test::makeWorld(s, 60, 60, 0.1, [](const Position2& p) {
    return p.y() > 3.0 && p.y() < 3.2 && p.x() < 5.0 ? 1.0 : 0.0;
  }));
}

/// A spatial-only explorer of `w` with `round_latency` = `latency`, stepped until it first
/// holds spatial goals (or its run ended).
std::unique_ptr<Explorer> untilFirstSpatialGoals(const std::shared_ptr<const World>& w,
                                                 Parameters p, double latency) {
  p.set("round_latency", latency);
  auto e = std::make_unique<Explorer>(
      w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::SpatialOnly), 1);
  while (e->step() && e->spatialGoalCells().empty()) {
  }
  return e;
}

/// A reached spatial goal is no goal, and is not reached again, before the next identification.
void reachedGoalsStayDone(double latency) {
  SCOPED_TRACE("round_latency " + formatNumber(latency));
  const auto w = wallWithAGap(SensorType::Ring);
  Parameters p = test::worldParameters(*w);
  // Every Algorithm 3 representative stays a goal, so that goals are reached rather than seen on
  // the way (the redundancy filter leaves few goals on this small world).
  p.set("spatial_goal_min_new_cells", 0);
  p.set("round_latency", latency);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::SpatialOnly), 1);
  const Seconds period = 1.0 / p.get("spatial_goal_rate");
  std::vector<std::pair<CellIndex, Seconds>> reached;
  std::optional<CellIndex> goal;
  int count = 0;
  const double c_radius = p.get("cluster_radius");
  Seconds mapped = e.lastInformativeGainTime();
  int dropped_checks = 0;
  while (e.step()) {
    // A round taken up (its map's time moved on) offers no goal within c_radius of a goal reached
    // after its map was copied: the look-around there saw what such a goal would.
    if (latency > 0.0 && e.lastInformativeGainTime() != mapped &&
        std::isfinite(e.lastInformativeGainTime())) {
      mapped = e.lastInformativeGainTime();
      for (const auto& [c, t] : reached)
        if (t > mapped + 1e-9) {
          ++dropped_checks;
          for (const auto& g : e.spatialGoalCells())
            EXPECT_GT((e.grid().geometry().center(g) - e.grid().geometry().center(c)).norm(),
                      c_radius - 1e-6)
                << "a goal near one reached at " << t << " s, from the map of " << mapped << " s";
        }
    }
    if (e.result().spatial_goals_reached > count) {
      count = e.result().spatial_goals_reached;
      ASSERT_TRUE(goal.has_value());
      // Done: no longer a goal, and not reached again until an identification offers it anew.
      for (const auto& c : e.spatialGoalCells()) EXPECT_FALSE((c == *goal).all());
      for (const auto& [c, t] : reached)
        EXPECT_FALSE((c == *goal).all() && e.now() - t < period) << "reached twice at " << e.now();
      reached.emplace_back(*goal, e.now());
    }
    goal = e.currentGoal();
  }
  EXPECT_TRUE(e.result().finished) << e.result().reason;
  EXPECT_GT(count, 0);
  if (latency > 2.0) EXPECT_GT(dropped_checks, 0);  // the case arises
}

TEST(Explorer, AReachedSpatialGoalIsNotPursuedAgainBeforeTheNextIdentification) {
  // Inside the step, and on a background thread: a round that began before the goal was reached
  // must not bring it back.
  for (const double latency : {0.0, 1.0, 2.5}) reachedGoalsStayDone(latency);
}

TEST(Explorer, ABackgroundSpatialRoundArrivesItsLatencyLaterAndGivesOneRunPerSeed) {
  const auto w = wallWithAGap(SensorType::Ring);
  Parameters p = test::worldParameters(*w);
  p.set("spatial_goal_min_new_cells", 0);
  // When the first spatial goals appear: the runs are the same until the first identification.
  const auto firstGoals = [&](double latency) {
    return untilFirstSpatialGoals(w, p, latency)->now();
  };
  const Seconds inline_round = firstGoals(0.0);
  EXPECT_NEAR(firstGoals(2.0), inline_round + 2.0, 1e-6);
  EXPECT_NEAR(firstGoals(0.5), inline_round + 0.5, 1e-6);

  // A whole run on background rounds ends with no goal left, and a seed gives one run on any
  // number of workers.
  const auto run = [&](int threads) {
    p.set("round_latency", 1.0);
    p.set("threads", threads);
    Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
    ExplorationResult r = e.run();
    EXPECT_TRUE(e.spatialGoalCells().empty());
    return std::make_pair(r, e.trajectory());
  };
  const auto [a, path_a] = run(1);
  const auto [b, path_b] = run(3);
  EXPECT_TRUE(a.finished) << a.reason;
  EXPECT_EQ(a.reason, "no goals left");
  EXPECT_GT(a.spatial_goals_reached, 0);
  EXPECT_EQ(a.exploration_time, b.exploration_time);
  EXPECT_EQ(a.path_length, b.path_length);
  EXPECT_EQ(a.replans, b.replans);
  EXPECT_EQ(a.spatial_goals_reached, b.spatial_goals_reached);
  EXPECT_EQ(a.cost_goals_reached, b.cost_goals_reached);
  ASSERT_EQ(path_a.size(), path_b.size());
  for (std::size_t i = 0; i < path_a.size(); ++i)
    EXPECT_TRUE(path_a[i].first == path_b[i].first) << i;
}

TEST(Explorer, ABackgroundSpatialRoundSeesTheMapOfTheStepThatStartsIt) {
  // The round's copy of the map must hold the obstacles of the step that starts it (passability,
  // which blocks the viewshed's rays), not those of an earlier plan: the first background round
  // gives the inline round's gain and goals, only later.
  for (const SensorType sensor : {SensorType::Ring, SensorType::Pinhole}) {
    SCOPED_TRACE(sensor == SensorType::Ring ? "ring" : "pinhole");
    const auto w = wallWithAGap(sensor);
    Parameters p = test::worldParameters(*w);
    p.set("spatial_goal_min_new_cells", 0);
    const auto firstRound = [&](double latency) {
      const auto e = untilFirstSpatialGoals(w, p, latency);
      return std::make_pair(Layer(e->spatialGoals().informationGain()), e->spatialGoalCells());
    };
    const auto [gain, goals] = firstRound(0.0);
    const auto [later_gain, later_goals] = firstRound(1.0);
    ASSERT_EQ(gain.rows(), later_gain.rows());
    ASSERT_EQ(gain.cols(), later_gain.cols());
    Eigen::Index differing = 0;
    for (Eigen::Index i = 0; i < gain.size(); ++i) {
      const float a = gain.data()[i], b = later_gain.data()[i];
      if (!(a == b || (std::isnan(a) && std::isnan(b)))) ++differing;
    }
    EXPECT_EQ(differing, 0) << "cells whose gain differs";
    ASSERT_EQ(goals.size(), later_goals.size());
    for (std::size_t i = 0; i < goals.size(); ++i) EXPECT_TRUE((goals[i] == later_goals[i]).all());
  }
}

TEST(Explorer, AnOmnidirectionalRingDoesNotLookAroundAtSpatialGoals) {
  const auto run = [](SensorType sensor, int look_around) {
    const auto w = wallWithAGap(sensor);
    Parameters p = test::worldParameters(*w);
    p.set("look_around_at_goals", look_around);
    p.set("spatial_goal_min_new_cells", 0);  // goals are reached, not seen on the way
    p.set("sim_camera_stride", 4);  // a quarter of the camera's rays per axis: a faster test
    Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::SpatialOnly), 1);
    return e.run();
  };
  const ExplorationResult ring_on = run(SensorType::Ring, 1), ring_off = run(SensorType::Ring, 0);
  ASSERT_TRUE(ring_on.finished) << ring_on.reason;
  EXPECT_GT(ring_on.spatial_goals_reached, 0);
  EXPECT_EQ(ring_on.exploration_time, ring_off.exploration_time);
  EXPECT_EQ(ring_on.path_length, ring_off.path_length);
  // A camera does turn: the same switch changes its run.
  const ExplorationResult cam_on = run(SensorType::Pinhole, 1),
                          cam_off = run(SensorType::Pinhole, 0);
  ASSERT_GT(cam_on.spatial_goals_reached, 0);
  EXPECT_NE(cam_on.exploration_time, cam_off.exploration_time);
}

TEST(Explorer, GoalCommitmentKeepsThePursuedGoalWhenTheGoalSetChanges) {
  // Flat 6 m × 6 m, a 10 m ring: the map is complete after the first look, so the user's goals
  // are the only goals. The robot sets off from (1.05, 1.05) to A = (5.05, 5.05); then B =
  // (0.55, 0.55) appears behind it. A fresh GTSP goes to B first (0.7 m + 6.4 m against
  // 5.5 m + 6.4 m); with commitment the robot keeps A, and visits B after it.
  const auto run = [](int commitment) {
    WorldSpec s = test::exampleSpec(SensorType::Ring);
    s.robot.sensor.range = 10.0;
    s.has_start = true;
    s.start = Pose2{Position2(1.05, 1.05), 0.0};
    const auto w =
        test::share(test::makeWorld(s, 60, 60, 0.1, [](const Position2&) { return 0.0; }));
    Parameters p = test::worldParameters(*w);
    p.set("goal_commitment", commitment);
    Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::SpatialOnly), 1);
    const auto cell = [&](double x, double y) { return e.grid().geometry().cellOf({x, y}); };
    const CellIndex a = cell(5.05, 5.05), b = cell(0.55, 0.55);
    e.addUserGoal({a});
    while (!(e.currentGoal() && (*e.currentGoal() == a).all()) && e.now() < 60.0 && e.step()) {
    }
    EXPECT_TRUE(e.currentGoal() && (*e.currentGoal() == a).all()) << "never set off to A";
    const Seconds t0 = e.now();
    while (e.now() < t0 + 3.0 && e.step()) {
    }
    const int replans = e.result().replans;
    e.addUserGoal({b});
    while (e.now() < t0 + 6.0 && e.step()) {
    }
    EXPECT_GT(e.result().replans, replans) << "the new goal did not trigger a plan";
    const std::optional<CellIndex> after = e.currentGoal();
    const ExplorationResult r = e.run();
    EXPECT_TRUE(r.finished) << r.reason;
    if (!after) return std::string("none");
    if ((*after == a).all()) return std::string("A");
    return (*after == b).all() ? std::string("B") : std::string("another goal");
  };
  EXPECT_EQ(run(1), "A");
  EXPECT_EQ(run(0), "B");
}

TEST(Explorer, GreedyOrdersGoalsMyopicallyWhereTheGtspLooksAhead) {
  // Flat 6 m × 6 m, a 10 m ring: the map is complete after the first look and no cost was
  // measured yet, so at the first plan the user's goals are the only goals. The robot stands at
  // x = 2.05 facing +y (the same turn to either side); goals on its line at x = 1.05, 2.85,
  // 3.65, 4.45, 5.25. Nearest first (greedy): 2.85 (0.8 m), then east, then back west: 0.8 +
  // 2.4 + 4.2 = 7.4 m. The open GTSP optimum goes west first: 1.0 + 4.2 = 5.2 m.
  WorldSpec s = test::exampleSpec(SensorType::Ring);
  s.robot.sensor.range = 10.0;
  s.has_start = true;
  s.start = Pose2{Position2(2.05, 3.05), 0.5 * M_PI};
  const auto w = test::share(test::makeWorld(s, 60, 60, 0.1, [](const Position2&) { return 0.0; }));
  const auto firstGoal = [&](ExplorationMethod method) {
    Parameters p = test::worldParameters(*w);
    // Terrain classes eroded away (100 steps on a 60-cell grid): no class cell is left to offer
    // a cost-goal site.
    p.set("erode_steps", 100);
    Explorer e(w, p, ExplorerOptions::fromParameters(p, method), 1);
    const auto cell = [&](double x) { return e.grid().geometry().cellOf({x, 3.05}); };
    for (double x : {1.05, 2.85, 3.65, 4.45, 5.25}) e.addUserGoal({cell(x)});
    while (!e.currentGoal() && e.now() < 60.0 && e.step()) {
    }
    EXPECT_EQ(e.result().replans, 1);
    EXPECT_TRUE(e.spatialGoalCells().empty());
    EXPECT_EQ(e.costGoalCount(), 0u);
    EXPECT_FALSE(e.currentGoalGait().has_value());
    if (!e.currentGoal()) return std::string("none");
    for (double x : {1.05, 2.85, 3.65, 4.45, 5.25})
      if ((*e.currentGoal() == cell(x)).all()) return formatNumber(x);
    return std::string("another goal");
  };
  EXPECT_EQ(firstGoal(ExplorationMethod::Greedy), "2.85");
  EXPECT_EQ(firstGoal(ExplorationMethod::Proposed), "1.05");
}

TEST(Explorer, EveryPlanCostsTheCellsMappedSinceTheLastLearningRound) {
  // Learning runs at 0.1 Hz, planning at 1 Hz. With classify_new_cells every plan sees each known
  // cell in a terrain class; without it, the cells mapped since the last round are undescribed
  // for the models (NaN, c_max to the planner) at some plan.
  // Flat 6 m × 6 m seen by a 2 m ring, so the robot maps new cells as it walks.
  WorldSpec s = test::exampleSpec(SensorType::Ring);
  s.robot.sensor.range = 2.0;
  s.has_start = true;
  s.start = Pose2{Position2(1.05, 1.05), 0.0};
  const auto w = test::share(test::makeWorld(s, 60, 60, 0.1, [](const Position2&) { return 0.0; }));
  const auto unclassedAtPlans = [&](int classify) {
    Parameters p = test::worldParameters(*w);
    p.set("classify_new_cells", classify);
    Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
    int plans = 0, worst = 0;
    while (e.step()) {
      if (e.result().replans == plans) continue;
      plans = e.result().replans;
      const auto& grid = e.grid();
      const Layer& cost = e.models().model(0).planningCostLayer();
      int unclassed = 0;
      for (int iy = 0; iy < grid.geometry().height; ++iy)
        for (int ix = 0; ix < grid.geometry().width; ++ix)
          if (grid.isKnown(ix, iy) && std::isnan(cost(ix, iy))) ++unclassed;
      worst = std::max(worst, unclassed);
    }
    EXPECT_TRUE(e.result().finished) << e.result().reason;
    EXPECT_GT(plans, 1);
    return worst;
  };
  EXPECT_EQ(unclassedAtPlans(1), 0);
  EXPECT_GT(unclassedAtPlans(0), 0);
}

TEST(Explorer, EachGaitsModelStartsAtItsIdealTerrainCost) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  Parameters p = test::worldParameters(*w);
  const Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  const std::vector<double> priors = e.models().priorMeans();
  ASSERT_EQ(priors.size(), w->gaits().size());
  const double c_high = p.get("cost_high");
  for (std::size_t g = 0; g < priors.size(); ++g)  // Eq. 20 of v_max / max_speed
    EXPECT_NEAR(priors[g], c_high * std::tanh(p.get("v_max") / w->gaits()[g].max_speed / c_high),
                1e-12);
  EXPECT_GT(priors.back(), 1.5 * priors.front());  // tiny's tall gait is slower than its fast one
  p.set("gait_prior", 0);
  const Explorer shared(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  for (double prior : shared.models().priorMeans()) EXPECT_DOUBLE_EQ(prior, priors.front());
}

TEST(Explorer, TheLastUpdatesWithAnyGainAreKeptForTheFigures) {
  // A finished run's last updates gain nothing anywhere; information_gain.png and
  // cost_information_gain_<gait>.png show the last ones that did. Early in courtyard-small there
  // is spatial gain, so that is the latest update itself.
  const std::string dir = test::worldDir("courtyard-small");
  if (!std::filesystem::exists(dir + "/world.yaml"))
    GTEST_SKIP() << "datasets/worlds/courtyard-small is missing";
  const auto w = test::share(World::load(dir));
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  EXPECT_EQ(e.lastInformativeGain().size(), 0);
  EXPECT_TRUE(std::isnan(e.lastInformativeGainTime()));
  EXPECT_EQ(e.lastInformativeCostGain(0).size(), 0);
  EXPECT_TRUE(std::isnan(e.lastInformativeCostGainTime(0)));
  while (e.now() < 20.0 && e.step()) {
  }
  const Layer& kept = e.lastInformativeGain();
  ASSERT_EQ(kept.rows(), e.grid().geometry().width);
  ASSERT_EQ(kept.cols(), e.grid().geometry().height);
  EXPECT_GT(kept.maxCoeff(), 0.0f);
  EXPECT_TRUE((kept == e.spatialGoals().informationGain()).all());
  EXPECT_GT(e.lastInformativeGainTime(), 0.0);
  EXPECT_LE(e.lastInformativeGainTime(), e.now());
  // The cost models' gain likewise, once the first terrain classes exist.
  const Layer& cost = e.lastInformativeCostGain(0);
  ASSERT_EQ(cost.rows(), e.grid().geometry().width);
  EXPECT_GT(cost.maxCoeff(), 0.0f);
  EXPECT_GT(e.lastInformativeCostGainTime(0), 0.0);
  EXPECT_EQ(e.lastInformativeCostGain(7).size(), 0);  // no such gait
}

TEST(Explorer, APursuedSpatialSiteThatStillSeesUnknownCellsIsKept) {
  // courtyard-small seed 2 ends with one spatial goal whose representative jumps by more than
  // c_radius at every identification: without keep_informative_site the robot abandoned a site
  // that still had information gain and walked back and forth (1132 s of exploration instead
  // of 772 s). Counted here: switches from a spatial site A to a spatial site B farther than
  // c_radius, before A was reached, while A's own gain was still positive.
  const std::string dir = test::worldDir("courtyard-small");
  if (!std::filesystem::exists(dir + "/world.yaml"))
    GTEST_SKIP() << "datasets/worlds/courtyard-small is missing";
  const auto w = test::share(World::load(dir));
  const auto abandoned = [&](int keep, std::uint64_t seed) {
    Parameters p = test::worldParameters(*w);
    p.set("keep_informative_site", keep);
    Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), seed);
    const double r = e.options().commitment_radius / e.grid().geometry().resolution;
    std::optional<CellIndex> last;
    bool last_spatial = false;
    int count = 0;
    while (e.now() < 700.0 && e.step()) {
      const std::optional<CellIndex> now = e.currentGoal();
      const bool spatial = now.has_value() && !e.currentGoalGait().has_value();
      if (now && last && last_spatial && spatial && !(*now == *last).all()) {
        const CellIndex d = *now - *last;
        const float gain = e.spatialGoals().informationGain()(last->x(), last->y());
        const bool reached = (e.grid().geometry().cellOf(e.robot().pose().position) == *last).all();
        if (double(d.x()) * d.x() + double(d.y()) * d.y() > r * r && std::isfinite(gain) &&
            gain > 0.0f && !reached)
          ++count;
      }
      if (now) {
        last = now;
        last_spatial = spatial;
      }
    }
    return count;
  };
  // Seed 2 showed it until goal sites were limited to the bounds (2026-12-22); of seeds 1–10,
  // seeds 1 and 6 now abandon six informative sites each without keep_informative_site.
  EXPECT_EQ(abandoned(1, 1), 0);
  EXPECT_GT(abandoned(0, 1), 0);
}

TEST(Explorer, RobotStuckForeverEndsTheRunWithAReason) {
  // Every terrain stops both gaits: the robot can turn but never walk.
  WorldSpec s = test::exampleSpec();
  s.terrains = {{0, "glue", {0.0, 0.0}}};
  const auto w =
      test::share(test::makeWorld(s, 60, 60, 0.05, [](const Position2&) { return 0.0; }));
  Parameters p = test::worldParameters(*w);
  p.set("no_progress_timeout", 120.0);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  const ExplorationResult r = e.run();
  EXPECT_FALSE(r.finished);
  EXPECT_NE(r.reason.find("no progress"), std::string::npos) << r.reason;
  // It ends when the timeout runs out after the start look-around (2π at the fast gait's
  // 0.5 rad/s: 12.57 s; the robot makes no progress during it either), not long after.
  const double look_around = 2.0 * M_PI / w->gaits().front().turn_rate;
  EXPECT_NEAR(look_around, 4.0 * M_PI, 1e-12);
  EXPECT_GE(r.exploration_time, 120.0);
  EXPECT_LE(r.exploration_time, 120.0 + look_around + 1.0);
}

/// A robot driver that is not the Simulator: it forwards every RobotInterface call to a
/// simulator it owns, as a real robot's driver forwards them to the hardware, and counts the
/// control periods it was given.
class ForwardingRobot : public RobotInterface {
 public:
  ForwardingRobot(std::shared_ptr<const World> w, std::uint64_t seed, const Parameters& p)
      : sim_(std::move(w), seed, SimulatorOptions::fromParameters(p)) {}
  void advance() override {
    ++periods_;
    sim_.advance();
    // A real follower's tolerance: it drops the rest of the path near the last point.
    if (stop_within > 0.0 && sim_.remainingPathPoints() > 0 &&
        (sim_.pose().position + offset_ - last_point_).norm() < stop_within)
      sim_.command({}, sim_.gait());
    // A relocalisation: from the first walking period after jump_after, the localisation (and
    // with it every frame, path and contact) is offset by jump_by.
    if (jump_after >= 0.0 && !jumped_ && sim_.now() >= jump_after &&
        sim_.motionState() == MotionState::Walking) {
      jumped_ = true;
      offset_ = jump_by;
      jump_stamp_ = sim_.lastMotion().stamp;
    }
  }
  Seconds now() const override { return sim_.now() + clock_offset; }
  Pose2 pose() const override {
    Pose2 q = sim_.pose();
    q.position += offset_;
    return q;
  }
  const std::vector<Gait>& gaits() const override { return sim_.gaits(); }
  double footprintRadius() const override { return sim_.footprintRadius(); }
  double groundElevation() const override { return sim_.groundElevation(); }
  void command(const std::vector<Position2>& path, GaitId g) override {
    if (!path.empty()) last_point_ = path.back();
    std::vector<Position2> shifted = path;
    for (auto& q : shifted) q -= offset_;
    sim_.command(shifted, g);
  }
  void setGait(GaitId g) override { sim_.setGait(g); }
  void turnInPlace(double angle) override { sim_.turnInPlace(angle); }
  bool turningInPlace() const override { return sim_.turningInPlace(); }
  GaitId gait() const override { return sim_.gait(); }
  std::size_t remainingPathPoints() const override { return sim_.remainingPathPoints(); }
  MotionState motionState() const override { return sim_.motionState(); }
  const MotionSample& lastMotion() const override {
    motion_ = sim_.lastMotion();
    motion_.relocalised = flag_jump && jumped_ && motion_.stamp == jump_stamp_;
    motion_.pose.position += offset_;
    motion_.stamp = freeze_stamp ? 0.0 : motion_.stamp + clock_offset;
    return motion_;
  }
  std::vector<Position2> contacts() const override {
    std::vector<Position2> c = sim_.contacts();
    for (auto& q : c) q += offset_;
    return c;
  }
  bool sensorDue() const override { return sim_.sensorDue(); }
  perception::ColoredCloud sense() override {
    perception::ColoredCloud c = sim_.sense();
    const Eigen::Vector3d d(offset_.x(), offset_.y(), 0.0);
    for (auto& q : c.points) q += d;
    c.sensor_origin += d;
    if (!frame.empty()) c.frame = frame;
    if (strip_colours) c.colors.clear();
    return c;
  }
  [[nodiscard]] std::int64_t periods() const { return periods_; }

  Seconds clock_offset = 0.0;  ///< [s] added to the simulator's clock (an epoch or uptime clock)
  Meters stop_within = 0.0;    ///< [m] > 0: the path ends this close to its last point
  std::string frame;           ///< non-empty: the frames' `frame`
  bool strip_colours = false;  ///< frames without colour
  bool freeze_stamp = false;   ///< lastMotion().stamp stays 0
  Seconds jump_after = -1.0;   ///< [s] >= 0: the localisation jumps by jump_by once, walking
  Position2 jump_by = Position2::Zero();
  bool flag_jump = false;  ///< the jump's period says relocalised

 private:
  Simulator sim_;
  std::int64_t periods_ = 0;
  Position2 last_point_ = Position2::Zero();
  bool jumped_ = false;
  Position2 offset_ = Position2::Zero();
  Seconds jump_stamp_ = -1.0;
  mutable MotionSample motion_;
};

TEST(Explorer, RunsOnAnyRobotInterfaceAsOnItsWorldsSimulator) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  Explorer simulated(w, p, options, 3);
  const ExplorationResult a = simulated.run();

  // The same robot behind the interface, on a site that names no world: the same run, step for
  // step, and one control period of the robot's per explorer step.
  ForwardingRobot robot(w, 3, p);
  ExplorationSite site = ExplorationSite::of(*w);
  site.name = "field";
  Explorer onRobot(robot, site, p, options, 3);
  EXPECT_FALSE(onRobot.hasWorld());
  EXPECT_THROW((void)onRobot.world(), Error);
  std::int64_t steps = 0;
  while (onRobot.step()) ++steps;
  const ExplorationResult& b = onRobot.result();
  ASSERT_TRUE(a.finished) << a.reason;
  EXPECT_EQ(b.finished, a.finished);
  EXPECT_EQ(b.reason, a.reason);
  EXPECT_EQ(b.exploration_time, a.exploration_time);
  EXPECT_EQ(b.path_length, a.path_length);
  EXPECT_EQ(b.cost_goals_reached, a.cost_goals_reached);
  EXPECT_EQ(b.spatial_goals_reached, a.spatial_goals_reached);
  EXPECT_EQ(b.frames, a.frames);
  EXPECT_EQ(b.explored_area_m2, a.explored_area_m2);
  ASSERT_EQ(onRobot.trajectory().size(), simulated.trajectory().size());
  for (std::size_t i = 0; i < simulated.trajectory().size(); ++i) {
    EXPECT_TRUE(onRobot.trajectory()[i].first == simulated.trajectory()[i].first) << i;
    EXPECT_EQ(onRobot.trajectory()[i].second, simulated.trajectory()[i].second) << i;
  }
  // Every step but the last (which ends the run before the robot moves) lets one period pass.
  EXPECT_EQ(robot.periods(), steps);
  EXPECT_NEAR(robot.now(), static_cast<double>(steps) * RobotInterface::kControlPeriod, 1e-9);
}

TEST(Explorer, ARobotsSiteIsCheckedBeforeTheRun) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  Simulator robot(w, 1, SimulatorOptions::fromParameters(p));
  const auto message = [&](const ExplorationSite& site) -> std::string {
    try {
      Explorer e(robot, site, p, options, 1);
    } catch (const Error& e) {  // InvalidConfig or InvalidInput
      return e.what();
    }
    return "accepted";
  };
  ExplorationSite site = ExplorationSite::of(*w);
  site.name = "field";
  EXPECT_EQ(message(site), "accepted");
  ExplorationSite no_area = site;
  no_area.extent.width = 0;
  EXPECT_EQ(message(no_area), "exploration site 'field': its extent has no area");
  ExplorationSite no_bounds = site;
  no_bounds.bounds.xmax = no_bounds.bounds.xmin;
  EXPECT_NE(message(no_bounds).find("its bounds are empty"), std::string::npos);
  ExplorationSite elsewhere = site;
  elsewhere.extent.origin += Position2(100.0, 0.0);
  elsewhere.bounds.xmin += 100.0;
  elsewhere.bounds.xmax += 100.0;
  EXPECT_NE(message(elsewhere).find("lies outside its extent"), std::string::npos)
      << message(elsewhere);
  ExplorationSite missed = site;
  missed.bounds.xmin += 100.0;
  missed.bounds.xmax += 100.0;
  EXPECT_NE(message(missed).find("its bounds miss its extent"), std::string::npos)
      << message(missed);
  ExplorationSite blind = site;
  blind.sensor.range = 0.0;
  EXPECT_NE(message(blind).find("its sensor's range must be > 0 m"), std::string::npos)
      << message(blind);
  ExplorationSite noisy = site;
  noisy.sensor.depth_noise = DepthNoise{-0.001, 0.003, 0.35};
  EXPECT_NE(message(noisy).find("depth_noise a, b, c must be finite and >= 0"), std::string::npos)
      << message(noisy);
}

TEST(Explorer, ARobotsParametersMayNotContradictTheRobot) {
  // A world gives robot_radius, sensor_range and v_max to the parameters; a robot's driver sets
  // them from impliedParameters, and the constructor refuses a value that contradicts them.
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  Simulator robot(w, 1, SimulatorOptions::fromParameters(p));
  const ExplorationSite site = ExplorationSite::of(*w);
  const auto implied = impliedParameters(robot, site);
  ASSERT_EQ(implied.size(), 3u);
  for (const auto& [name, value] : implied) EXPECT_EQ(p.get(name), value) << name;
  const auto message = [&](const std::string& name, double value) -> std::string {
    Parameters q = p;
    q.set(name, value);
    try {
      Explorer e(robot, site, q, options, 1);
    } catch (const InvalidConfig& e) {
      return e.what();
    }
    return "accepted";
  };
  const double r = robot.footprintRadius(), range = site.sensor.range;
  EXPECT_NE(message("robot_radius", 0.5 * r).find("parameter robot_radius"), std::string::npos);
  EXPECT_EQ(message("robot_radius", 1.5 * r), "accepted");  // a safety margin
  EXPECT_NE(message("sensor_range", 2.0 * range).find("contradicts the robot's"),
            std::string::npos);
  EXPECT_EQ(message("sensor_range", 0.5 * range), "accepted");
  EXPECT_NE(message("v_max", 2.0 * p.get("v_max")).find("parameter v_max"), std::string::npos);
}

TEST(Explorer, ARobotsClockMayStartAnywhere) {
  // An epoch clock: before, max_time and the no-progress timeout compared its absolute time,
  // and the run ended at its first step.
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  ForwardingRobot robot(w, 3, p);
  robot.clock_offset = 1.7e9;
  Explorer e(robot, ExplorationSite::of(*w), p, options, 3);
  EXPECT_NEAR(e.now(), 0.0, 1e-6);
  const ExplorationResult r = e.run();
  EXPECT_TRUE(r.finished) << r.reason;
  EXPECT_GT(r.exploration_time, 60.0);
  EXPECT_LT(r.exploration_time, 1000.0);
}

TEST(Explorer, AFollowerThatStopsNearTheLastPointReachesItsGoals) {
  // A real path follower ends a path within its tolerance of the last point, possibly in the
  // next cell: the goal is reached within goal_tolerance.
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  Parameters p = test::worldParameters(*w);
  p.set("max_time", 3000.0);
  p.set("no_progress_timeout", 300.0);
  const auto run = [&](const ExplorerOptions& options) {
    ForwardingRobot robot(w, 3, p);
    robot.stop_within = 0.095;  // two cells (0.05 m), within the default goal_tolerance
    Explorer e(robot, ExplorationSite::of(*w), p, options, 3);
    return e.run();
  };
  auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  ASSERT_DOUBLE_EQ(options.goal_tolerance, 0.1);
  const ExplorationResult r = run(options);
  EXPECT_TRUE(r.finished) << r.reason;
  EXPECT_GT(r.cost_goals_reached[0] + r.cost_goals_reached[1], 0);
  // Without the tolerance a goal whose path ends in the next cell is not reached: the explorer
  // plans the same goal again and again (on tiny the goal set moves on in the end; in the driver
  // audit's run the robot stood until the no-progress timeout). Measured: 215 s and 12 replans
  // with the tolerance, 531 s and 334 replans without.
  options.goal_tolerance = 0.0;
  const ExplorationResult exact = run(options);
  EXPECT_GT(exact.replans, 10 * r.replans) << exact.replans << " vs " << r.replans;
  EXPECT_GT(exact.exploration_time, 1.5 * r.exploration_time);
}

TEST(Explorer, ARobotsFramesAndMotionAreChecked) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  const auto failure = [&](const std::function<void(ForwardingRobot&)>& spoil) -> std::string {
    ForwardingRobot robot(w, 3, p);
    spoil(robot);
    Explorer e(robot, ExplorationSite::of(*w), p, options, 3);
    try {
      for (int k = 0; k < 200 && e.step(); ++k) {
      }
    } catch (const InvalidInput& x) {
      return x.what();
    }
    return "accepted";
  };
  EXPECT_NE(failure([](ForwardingRobot& r) {
              r.frame = "base_link";
            }).find("in frame 'base_link'; the explorer needs them in the map frame"),
            std::string::npos);
  EXPECT_NE(failure([](ForwardingRobot& r) { r.strip_colours = true; }).find("has no colours"),
            std::string::npos);
  EXPECT_NE(failure([](ForwardingRobot& r) {
              r.freeze_stamp = true;
            }).find("lastMotion().stamp 0 s is not after the previous step's"),
            std::string::npos);
  EXPECT_EQ(failure([](ForwardingRobot&) {}), "accepted");
}

TEST(Explorer, ALocalisationJumpRestartsTheCostMeasurement) {
  // Eq. 19 divides a window's time by the path between its poses: a relocalisation that moves
  // the pose by 0.3 m while the robot walks 0.25 m in the 5 s window would measure about half the
  // true cost. The driver's flag or, for a jump of over two cells, the pose itself restarts it.
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  const auto options = ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed);
  // The lowest measured cost of any gait relative to what that gait costs at best (its speed
  // noise is clamped at 1 + 3 · 0.05, so an honest measurement is at least 1 / 1.15 = 0.87 of it).
  const auto run = [&](Meters jump, bool flag) {
    ForwardingRobot robot(w, 3, p);
    if (jump > 0.0) {
      robot.jump_after = 40.0;
      robot.jump_by = Position2(jump, 0.0);
      robot.flag_jump = flag;
    }
    Explorer e(robot, ExplorationSite::of(*w), p, options, 3);
    while (e.step() && e.now() < 120.0) {
    }
    e.stop("test");
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < e.models().size(); ++g) {
      const Layer& c = e.models().model(static_cast<GaitId>(g)).measuredCost();
      const double ideal =
          learning::idealGaitCost(p.get("v_max"), w->gaits()[g].max_speed, p.get("cost_high"));
      for (Eigen::Index i = 0; i < c.size(); ++i)
        if (std::isfinite(c.data()[i])) lowest = std::min(lowest, c.data()[i] / ideal);
    }
    return std::make_pair(e.result().relocalisations, lowest);
  };
  const auto [none, honest] = run(0.0, false);
  EXPECT_EQ(none, 0);
  EXPECT_GT(honest, 0.85);
  const auto [seen, after_jump] = run(0.3, false);  // six cells: the pose shows it
  EXPECT_EQ(seen, 1);
  EXPECT_GT(after_jump, 0.85);
  const auto [told, after_flag] = run(0.08, true);  // under two cells: the driver says so
  EXPECT_EQ(told, 1);
  EXPECT_GT(after_flag, 0.85);
}

TEST(Explorer, SimulatedLocalisationNoiseIsNoJump) {
  // The simulator's localisation noise is independent per step, so two poses differ by about
  // sqrt(2) localization_noise per axis: at half a cell, "more than two cells beyond the distance
  // walked" was passed every 55 steps, and the restarts left no 5 s window to measure a cost.
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  Parameters p = test::worldParameters(*w);
  p.set("localization_noise", 0.5 * p.get("cell_size"));
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 3);
  while (e.step() && e.now() < 150.0) {
  }
  e.stop("test");
  EXPECT_EQ(e.result().relocalisations, 0);
  std::size_t measured = 0;
  for (std::size_t g = 0; g < e.models().size(); ++g) {
    const Layer& c = e.models().model(static_cast<GaitId>(g)).measuredCost();
    measured += static_cast<std::size_t>(c.isFinite().count());
  }
  EXPECT_GT(measured, 0u) << "no cost was measured";
}

TEST(Explorer, StopEndsTheRunAndFillsTheResult) {
  const auto w = test::tinyWorld();
  if (!w) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  const Parameters p = test::worldParameters(*w);
  Explorer e(w, p, ExplorerOptions::fromParameters(p, ExplorationMethod::Proposed), 1);
  for (int k = 0; k < 600; ++k) ASSERT_TRUE(e.step());
  EXPECT_EQ(e.result().exploration_time, 0.0);  // filled when the run ends
  e.stop("operator's stop");
  EXPECT_FALSE(e.step());
  const ExplorationResult& r = e.result();
  EXPECT_FALSE(r.finished);
  EXPECT_EQ(r.reason, "operator's stop");
  EXPECT_NEAR(r.exploration_time, 30.0, 1e-6);
  EXPECT_GT(r.explored_area_m2, 0.0);
  e.stop("again");  // no effect once ended
  EXPECT_EQ(e.result().reason, "operator's stop");
}

}  // namespace
}  // namespace travex::robot
