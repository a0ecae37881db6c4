#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/mapping/SpatialGoals.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Layer;
using travex::Position2;
using travex::mapping::ElevationGrid;
using travex::mapping::kNoBounds;
using travex::mapping::SpatialGoalOptions;
using travex::mapping::SpatialGoals;

namespace {

/// A grid whose known cells are given by `height(ix, iy)` (NaN = leave unknown), one point of
/// variance 1e-4 m² per known cell.
ElevationGrid makeGrid(const GridGeometry& g, const std::function<double(int, int)>& height) {
  ElevationGrid grid(g, {});
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const double z = height(ix, iy);
      if (std::isnan(z)) continue;
      const Position2 p = g.center(ix, iy);
      (void)grid.addPoint({p.x(), p.y(), z}, 1e-4f, nullptr, 0.0);
    }
  grid.endCloud();
  return grid;
}

Layer onlyCandidate(const GridGeometry& g, int ix, int iy) {
  Layer c = Layer::Zero(g.width, g.height);
  c(ix, iy) = 1.0f;
  return c;
}

/// Known cells that are passable and whose 3×3 block is known (a stand-in for planning's valid
/// robot positions).
Layer knownCandidates(const ElevationGrid& grid) {
  const auto& g = grid.geometry();
  Layer c = Layer::Zero(g.width, g.height);
  for (int iy = 1; iy + 1 < g.height; ++iy)
    for (int ix = 1; ix + 1 < g.width; ++ix) {
      bool ok = true;
      for (int y = iy - 1; y <= iy + 1; ++y)
        for (int x = ix - 1; x <= ix + 1; ++x) ok = ok && grid.isKnown(x, y);
      if (ok) c(ix, iy) = 1.0f;
    }
  return c;
}

}  // namespace

TEST(SpatialGoals, OptionsFromParameters) {
  travex::Parameters small(travex::Profile::Small), large(travex::Profile::Large);
  const auto s = SpatialGoalOptions::fromParameters(small);
  EXPECT_DOUBLE_EQ(s.sensor_range, 2.5);
  EXPECT_DOUBLE_EQ(s.cluster_radius, 0.5);
  EXPECT_EQ(s.cluster_min_cells, 10);
  EXPECT_DOUBLE_EQ(s.camera_height, 0.30);
  const auto l = SpatialGoalOptions::fromParameters(large);
  EXPECT_DOUBLE_EQ(l.sensor_range, 10.0);
  EXPECT_DOUBLE_EQ(l.cluster_radius, 2.0);
  EXPECT_EQ(s.min_new_cells, 10);  // the redundancy filter, both profiles
  EXPECT_EQ(l.min_new_cells, 10);
  EXPECT_EQ(s.threads, 1);  // one worker unless asked (`threads`, 0 = every usable CPU)
}

TEST(SpatialGoals, CellGainOnAKnownBorder) {
  // Known for ix ≤ 3, unknown for ix ≥ 4, 1 m cells.
  const GridGeometry g{1.0, Position2::Zero(), 8, 6};
  const auto grid = makeGrid(g, [](int ix, int) { return ix <= 3 ? 0.0 : NAN; });
  const Layer cg = SpatialGoals::computeCellGain(grid, kNoBounds);
  for (int iy = 0; iy < g.height; ++iy) {
    const bool edge = iy == 0 || iy == g.height - 1;
    for (int ix = 0; ix <= 3; ++ix) EXPECT_EQ(cg(ix, iy), 0.0f);  // known cells score 0
    // Column 4: 3 known neighbours (2 on the edge rows), the rest unknown: k = 5 (k = 3).
    EXPECT_FLOAT_EQ(cg(4, iy), edge ? 4.0f / 9.0f : 6.0f / 9.0f) << iy;
    // Column 5: all neighbours unknown: k = 8 (5 on the edge rows).
    EXPECT_FLOAT_EQ(cg(5, iy), edge ? 6.0f / 9.0f : 1.0f) << iy;
    // Column 7 is the grid's last: k = 5 (3 in the corners).
    EXPECT_FLOAT_EQ(cg(7, iy), edge ? 4.0f / 9.0f : 6.0f / 9.0f) << iy;
  }
}

TEST(SpatialGoals, CellGainDropsUnknownPatchesSmallerThanTheMinimum) {
  // Known 20 × 20 ground with unknown patches: a 3 × 3 speck joined by a corner to an L of 4
  // cells (8-connected: 13 cells), a 2 × 5 patch (10 cells) and a lone 3 × 3 speck (9 cells).
  const GridGeometry g{1.0, Position2::Zero(), 20, 20};
  auto unknown = [](int ix, int iy) {
    const bool speck = ix >= 2 && ix <= 4 && iy >= 2 && iy <= 4;
    const bool patch = ix >= 10 && ix <= 11 && iy >= 10 && iy <= 14;
    const bool lone = ix >= 15 && ix <= 17 && iy >= 2 && iy <= 4;  // 9 cells, alone
    const bool corner = (ix == 5 && iy == 5) || (ix >= 6 && ix <= 8 && iy == 6);
    return speck || patch || lone || corner;
  };
  const auto grid = makeGrid(g, [&](int ix, int iy) { return unknown(ix, iy) ? NAN : 0.0; });
  const Layer all = SpatialGoals::computeCellGain(grid, kNoBounds);
  const Layer cg = SpatialGoals::computeCellGain(grid, kNoBounds, 10);
  int kept = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      EXPECT_EQ(all(ix, iy) > 0.0f, unknown(ix, iy));
      const bool lone = ix >= 15 && ix <= 17 && iy >= 2 && iy <= 4;
      if (lone)
        EXPECT_EQ(cg(ix, iy), 0.0f) << ix << "," << iy;  // 9 < 10 cells
      else
        EXPECT_EQ(cg(ix, iy), all(ix, iy)) << ix << "," << iy;  // 13 and 10 cells stay
      kept += cg(ix, iy) > 0.0f;
    }
  EXPECT_EQ(kept, 13 + 10);
}

TEST(SpatialGoals, ModelGainOnAKnownBorderIsHandComputed) {
  // Flat known ground for ix ≤ 3; r_sensor = 2 cells: the disc around (3, 3) holds the unknown
  // cells (4, 2), (4, 3), (4, 4) with I_cell = 6/9 each and (5, 3) with I_cell = 1 → I_model = 3.
  const GridGeometry g{1.0, Position2::Zero(), 8, 7};
  const auto grid = makeGrid(g, [](int ix, int) { return ix <= 3 ? 0.0 : NAN; });
  SpatialGoalOptions opt;
  opt.sensor_range = 2.0;
  opt.cluster_min_cells = 1;
  SpatialGoals goals(opt);
  const auto cand = onlyCandidate(g, 3, 3);
  const auto out = goals.identify(grid, cand, kNoBounds);
  EXPECT_NEAR(goals.informationGain()(3, 3), 3.0f, 1e-5f);
  EXPECT_EQ(goals.informationGain()(2, 3), 0.0f);  // not a candidate
  const Layer naive = goals.computeInformationGainNaive(grid, goals.cellGain(), cand);
  EXPECT_NEAR(naive(3, 3), 3.0f, 1e-5f);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE((out[0] == CellIndex(3, 3)).all());
  // From (1, 3) the disc reaches only (3, y): all known → nothing to gain.
  goals.identify(grid, onlyCandidate(g, 1, 3), kNoBounds);
  EXPECT_EQ(goals.informationGain()(1, 3), 0.0f);
  EXPECT_TRUE(goals.goals().empty());
}

TEST(SpatialGoals, ModelGainSumsEveryUnknownCellInRangeOnOpenGround) {
  // A known 5 × 5 patch in an unknown 41 × 41 grid: with nothing that blocks, I_model is the sum
  // of I_cell over the whole disc (unknown cells never block).
  const GridGeometry g{0.1, Position2::Zero(), 41, 41};
  const auto grid = makeGrid(g, [](int ix, int iy) {
    return std::abs(ix - 20) <= 2 && std::abs(iy - 20) <= 2 ? 0.0 : NAN;
  });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.5;
  SpatialGoals goals(opt);
  goals.identify(grid, onlyCandidate(g, 20, 20), kNoBounds);
  double expected = 0.0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if ((ix - 20) * (ix - 20) + (iy - 20) * (iy - 20) <= 15 * 15 + 1e-9)
        expected += goals.cellGain()(ix, iy);
  EXPECT_GT(expected, 600.0);
  EXPECT_NEAR(goals.informationGain()(20, 20), expected, 1e-3 * expected);
}

TEST(SpatialGoals, ASensorRangeBeyondTheGridSeesTheWholeGrid) {
  // sensor_range is valid up to 10^4 m. Every counting cell lies in the grid, so a range beyond
  // its diagonal sees what the diagonal sees; the padding used to grow with the range's square
  // (std::bad_alloc at 10^4 m).
  const GridGeometry g{0.1, Position2::Zero(), 41, 41};
  const auto grid = makeGrid(g, [](int ix, int iy) {
    return std::abs(ix - 20) <= 2 && std::abs(iy - 20) <= 2 ? 0.0 : NAN;
  });
  SpatialGoalOptions opt;
  opt.sensor_range = 1e4;
  SpatialGoals far(opt);
  far.identify(grid, onlyCandidate(g, 20, 20), kNoBounds);
  opt.sensor_range = 6.0;  // the grid's half-diagonal is 2.9 m: every cell is in range
  SpatialGoals near(opt);
  near.identify(grid, onlyCandidate(g, 20, 20), kNoBounds);
  double all = 0.0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) all += near.cellGain()(ix, iy);
  EXPECT_GT(all, 1000.0);
  EXPECT_NEAR(near.informationGain()(20, 20), all, 1e-3 * all);
  EXPECT_EQ(far.informationGain()(20, 20), near.informationGain()(20, 20));
}

TEST(SpatialGoals, OcclusionBehindAWallIsNotCounted) {
  // Flat ground ix ≤ 9, a 1 m wall (taller than the 0.3 m camera) at ix = 10..11 across the whole
  // grid, unknown beyond; an unknown hole in front of the wall at (5..6, 12..13).
  const GridGeometry g{0.1, Position2::Zero(), 30, 30};
  auto height = [](int ix, int iy) {
    if (ix >= 5 && ix <= 6 && iy >= 12 && iy <= 13) return double(NAN);
    if (ix <= 9) return 0.0;
    if (ix <= 11) return 1.0;
    return double(NAN);
  };
  const auto grid = makeGrid(g, height);
  SpatialGoalOptions opt;
  opt.sensor_range = 1.5;
  opt.cluster_min_cells = 1;
  SpatialGoals goals(opt);
  const CellIndex from(4, 14);
  goals.identify(grid, onlyCandidate(g, from.x(), from.y()), kNoBounds);
  double in_front = 0.0, behind = 0.0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int dx = ix - from.x(), dy = iy - from.y();
      if (dx * dx + dy * dy > 15 * 15) continue;
      (ix <= 9 ? in_front : behind) += goals.cellGain()(ix, iy);
    }
  ASSERT_GT(behind, 10.0);
  EXPECT_NEAR(in_front, 4.0 * 4.0 / 9.0, 1e-5);  // the 2 × 2 hole: k = 3 unknown neighbours each
  EXPECT_NEAR(goals.informationGain()(from.x(), from.y()), in_front, 1e-4);
  int seen_behind = 0;
  goals.forEachObservable(grid, goals.cellGain(), from, [&](const CellIndex& c, float) {
    if (c.x() > 9) ++seen_behind;
  });
  EXPECT_EQ(seen_behind, 0);
  for (int iy = 0; iy < g.height; ++iy)
    EXPECT_FALSE(goals.observable(grid, from, CellIndex(13, iy))) << iy;
  EXPECT_TRUE(goals.observable(grid, from, CellIndex(5, 12)));

  // Without the wall (flat ground up to ix = 11) the cells behind count.
  const auto open = makeGrid(g, [&](int ix, int iy) {
    const double z = height(ix, iy);
    return std::isnan(z) ? z : 0.0;
  });
  goals.identify(open, onlyCandidate(g, from.x(), from.y()), kNoBounds);
  EXPECT_GT(goals.informationGain()(from.x(), from.y()), in_front + 10.0);
}

TEST(SpatialGoals, LowObstaclesAndTheTwoSigmaRule) {
  // A 0.1 m kerb below the 0.3 m camera never blocks (the ground beyond is assumed at the kerb's
  // height); a bump of 2σ above flat ground on the line of sight does not block either.
  const GridGeometry g{0.1, Position2::Zero(), 30, 5};
  SpatialGoalOptions opt;
  opt.sensor_range = 2.5;
  SpatialGoals goals(opt);
  const auto kerb = makeGrid(g, [](int ix, int) { return ix <= 9 ? 0.0 : ix <= 11 ? 0.1 : NAN; });
  EXPECT_TRUE(goals.observable(kerb, CellIndex(2, 2), CellIndex(20, 2)));
  // Tall block: 0.6 m at ix = 10..11.
  const auto tall = makeGrid(g, [](int ix, int) { return ix <= 9 ? 0.0 : ix <= 11 ? 0.6 : NAN; });
  EXPECT_FALSE(goals.observable(tall, CellIndex(2, 2), CellIndex(20, 2)));
}

TEST(SpatialGoals, AnObstacleTopBlocksWithoutTheTwoSigmaTolerance) {
  // A 0.15 m box (one cell, ix = 25, far edge at x = 2.6 m) mapped with σ_h ≈ 0.032 m, unknown
  // ground behind it, a 0.3 m sensor at x = 0.15 m. The ray to the unknown cell ix = 39 (x = 3.95
  // m, assumed at the ground's 0 m) passes the box's far edge at 0.3 − 0.3 · 2.45 / 3.8 ≈ 0.107 m:
  // below its top, above h − 2σ ≈ 0.087 m.
  const GridGeometry g{0.1, Position2::Zero(), 40, 5};
  ElevationGrid grid(g, {});
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix <= 25; ++ix) {
      const Position2 p = g.center(ix, iy);
      (void)grid.addPoint({p.x(), p.y(), ix == 25 ? 0.15 : 0.0}, 1e-3f, nullptr, 0.0);
    }
  grid.endCloud();
  SpatialGoalOptions opt;
  opt.sensor_range = 4.0;
  SpatialGoals goals(opt);
  const CellIndex from(1, 2), behind(39, 2);
  // Before passability is known the box is just noisy ground: the tolerance lets the ray over.
  EXPECT_TRUE(goals.observable(grid, from, behind));
  grid.updatePassability(0.1);  // the 0.15 m step makes the box an obstacle
  ASSERT_EQ(grid.passability()(25, 2), 0.0f);
  EXPECT_FALSE(goals.observable(grid, from, behind));
  // The fast path agrees: nothing behind the box counts from `from` (its shadow reaches 5.2 m).
  goals.identify(grid, onlyCandidate(g, from.x(), from.y()), kNoBounds);
  int seen_behind = 0;
  goals.forEachObservable(grid, goals.cellGain(), from, [&](const CellIndex& c, float) {
    if (c.x() > 25 && c.y() == 2) ++seen_behind;
  });
  EXPECT_EQ(seen_behind, 0);
}

TEST(SpatialGoals, ShadowsBehindARaisedPatchAreNotVisible) {
  // courtyard-large's case: a 0.3 m sensor on flat ground, a 1.5 cm turf mat at x ∈ [1.0, 3.0) m
  // mapped exactly (no tolerance), unknown ground behind it. The mat's far edge (x = 3.0 m,
  // 2.85 m from the sensor at x = 0.15 m) hides the ground up to 2.85 · 0.3 / 0.285 = 3.0 m from
  // the sensor, x < 3.15 m: cell ix = 30 (centre 3.05 m) is in the shadow, ix = 32 (3.25 m) not.
  // Assumed at the mat's height (the last known elevation) both would count as visible.
  const GridGeometry g{0.1, Position2::Zero(), 40, 5};
  const auto grid = makeGrid(g, [](int ix, int) {
    if (ix < 10) return 0.0;
    if (ix < 30) return 0.015;
    return double(NAN);
  });
  SpatialGoalOptions opt;
  opt.sensor_range = 3.8;
  opt.blocker_sigmas = 0.0;
  SpatialGoals goals(opt);
  const CellIndex from(1, 2);
  EXPECT_FALSE(goals.observable(grid, from, CellIndex(30, 2)));
  EXPECT_TRUE(goals.observable(grid, from, CellIndex(32, 2)));
  bool fast30 = false, fast32 = false;
  goals.identify(grid, onlyCandidate(g, from.x(), from.y()), kNoBounds);
  goals.forEachObservable(grid, goals.cellGain(), from, [&](const CellIndex& c, float) {
    if (c.y() == 2 && c.x() == 30) fast30 = true;
    if (c.y() == 2 && c.x() == 32) fast32 = true;
  });
  EXPECT_FALSE(fast30);
  EXPECT_TRUE(fast32);
}

TEST(SpatialGoals, ACandidateSeeingFewerThanTheMinimumCellsGainsNothing) {
  // Flat known ground ix < 30, unknown beyond: the farther a candidate stands from the border,
  // the fewer unknown cells fall within its 1.05 m range.
  const GridGeometry g{0.1, Position2::Zero(), 40, 9};
  const auto grid = makeGrid(g, [](int ix, int) { return ix < 30 ? 0.0 : NAN; });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.05;
  SpatialGoals goals(opt);  // c_min_cells = 10
  const auto cand = knownCandidates(grid);
  goals.identify(grid, cand, kNoBounds);
  int few = 0, enough = 0;
  for (int ix = 0; ix < 30; ++ix) {
    if (cand(ix, 4) == 0.0f) continue;
    const float seen = goals.visibleUnknownCount()(ix, 4);
    double sum = 0.0;
    int cells = 0;
    goals.forEachObservable(grid, goals.cellGain(), CellIndex(ix, 4),
                            [&](const CellIndex&, float v) {
                              sum += v;
                              ++cells;
                            });
    EXPECT_EQ(seen, static_cast<float>(cells)) << ix;
    if (cells > 0 && cells < 10) {
      EXPECT_EQ(goals.informationGain()(ix, 4), 0.0f) << ix << ": sees " << cells;
      ++few;
    } else if (cells >= 10) {
      EXPECT_NEAR(goals.informationGain()(ix, 4), sum, 1e-4 * sum) << ix;
      ++enough;
    }
  }
  EXPECT_GT(few, 0);
  EXPECT_GT(enough, 0);
}

TEST(SpatialGoals, UnknownCellsOutsideTheBoundsNeverCount) {
  const GridGeometry g{0.1, Position2::Zero(), 40, 20};
  const auto grid = makeGrid(g, [](int ix, int) { return ix <= 15 ? 0.0 : NAN; });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.0;
  SpatialGoals goals(opt);
  const std::array<double, 4> bounds{0.0, 0.0, 2.0, 2.0};  // x ≤ 2.0 m: cells ix ≤ 19
  goals.identify(grid, onlyCandidate(g, 14, 10), bounds);
  double expected = 0.0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const bool inside = g.center(ix, iy).x() <= 2.0;
      if (!inside) {
        EXPECT_EQ(goals.cellGain()(ix, iy), 0.0f) << ix;
      }
      if (inside && ix >= 16) {
        EXPECT_GT(goals.cellGain()(ix, iy), 0.0f) << ix;
      }
      if ((ix - 14) * (ix - 14) + (iy - 10) * (iy - 10) <= 100)
        expected += goals.cellGain()(ix, iy);
    }
  EXPECT_NEAR(goals.informationGain()(14, 10), expected, 1e-4);
  // Everything unknown outside the bounds: nothing to gain.
  goals.identify(grid, onlyCandidate(g, 14, 10), {0.0, 0.0, 1.6, 2.0});
  EXPECT_EQ(goals.informationGain()(14, 10), 0.0f);
  EXPECT_THROW(goals.identify(grid, onlyCandidate(g, 14, 10), {1.0, 0.0, 0.0, 1.0}),
               travex::InvalidConfig);
  EXPECT_THROW(goals.identify(grid, Layer::Zero(3, 3), kNoBounds), travex::InvalidInput);
}

TEST(SpatialGoals, RetiringAGoalMarksWhatItHadAClearLineToAndRetiresTheViewpoint) {
  const GridGeometry g{0.1, Position2::Zero(), 40, 40};
  // Known floor ix ≤ 19 with an unknown pit inside it (a hole the sensor cannot see into).
  const auto base = makeGrid(g, [](int ix, int iy) {
    if (ix >= 8 && ix <= 10 && iy >= 8 && iy <= 10) return double(NAN);
    return ix <= 19 ? 0.0 : NAN;
  });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.0;
  opt.cluster_min_cells = 1;
  opt.cluster_radius = 0.3;
  SpatialGoals goals(opt);
  auto grid = base;
  const auto cand = knownCandidates(grid);
  goals.identify(grid, cand, kNoBounds);
  const CellIndex goal(5, 5);  // sees the pit only
  const float before = goals.informationGain()(goal.x(), goal.y());
  // The 3 × 3 pit: centre 9/9, edges 6/9, corners 4/9.
  EXPECT_NEAR(before, 1.0f + 4 * 6.0f / 9.0f + 4 * 4.0f / 9.0f, 1e-5f);
  float pit = 0.0f;
  for (int iy = 8; iy <= 10; ++iy)
    for (int ix = 8; ix <= 10; ++ix) pit += goals.cellGain()(ix, iy);
  EXPECT_NEAR(before, pit, 1e-5f);
  const float diagonal_before = goals.informationGain()(2, 2);
  ASSERT_GT(diagonal_before, 1.0f);
  EXPECT_EQ(goals.retiredCount(), 0u);
  const std::size_t marked = goals.retire(goal, grid);
  EXPECT_EQ(goals.retiredCount(), 1u);
  ASSERT_EQ(goals.retiredViewpoints().size(), 1u);
  EXPECT_TRUE((goals.retiredViewpoints().front() == goal).all());
  // From (5, 5), on the pit's diagonal, only its near corner has a clear line; the rest of the
  // pit lies behind counting pit cells.
  EXPECT_EQ(marked, 1u);
  EXPECT_EQ(grid.unobservable().sum(), 1.0f);
  EXPECT_EQ(grid.unobservable()(8, 8), 1.0f);
  goals.identify(grid, cand, kNoBounds);
  // The viewpoint and its c_radius disc are no longer candidates.
  EXPECT_EQ(goals.informationGain()(goal.x(), goal.y()), 0.0f);
  EXPECT_EQ(goals.informationGain()(goal.x() + 2, goal.y() + 2), 0.0f);
  EXPECT_EQ(goals.cellGain()(8, 8), 0.0f);
  EXPECT_GT(goals.cellGain()(9, 9), 0.0f);
  // The marked corner blocks like a wall: from (2, 2), on the same diagonal and outside the
  // retired disc, the gain falls by more than the corner's own 4/9 (the centre behind it hides).
  EXPECT_LT(goals.informationGain()(2, 2), diagonal_before - 4.0f / 9.0f - 1e-3f);
  // The far side of the pit still gains, from a viewpoint across it.
  EXPECT_GT(goals.informationGain()(13, 13), 0.0f);
  // Cells near the frontier still gain.
  EXPECT_GT(goals.informationGain()(17, 20), 0.0f);
}

TEST(SpatialGoals, RetiringAViewpointOutsideAnUnmappedWallKeepsTheRoomForItsDoor) {
  // Known floor ix ≤ 19; an unmapped wall column ix = 20 (the sensor never sees its top) with a
  // known door gap at iy 18..22; the room ix ≥ 21 is unknown.
  const GridGeometry g{0.1, Position2::Zero(), 40, 40};
  auto grid = makeGrid(g, [](int ix, int iy) {
    if (ix <= 19) return 0.0;
    if (ix == 20 && iy >= 18 && iy <= 22) return 0.0;
    return double(NAN);
  });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.5;
  opt.cluster_min_cells = 1;
  opt.cluster_radius = 0.3;
  SpatialGoals goals(opt);
  const auto cand = knownCandidates(grid);
  goals.identify(grid, cand, kNoBounds);
  const CellIndex outside(17, 5), door(19, 20), beside(17, 9);
  const float door_before = goals.informationGain()(door.x(), door.y());
  ASSERT_GT(goals.informationGain()(outside.x(), outside.y()), 0.0f);
  ASSERT_GT(goals.informationGain()(beside.x(), beside.y()), 0.0f);
  ASSERT_GT(door_before, 0.0f);
  goals.retire(outside, grid);
  // Only wall cells are marked: the room behind was counted through unknown wall cells.
  int wall = 0, room = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 20; ix < g.width; ++ix)
      if (grid.unobservable()(ix, iy) != 0.0f) (ix == 20 ? wall : room) += 1;
  EXPECT_GT(wall, 0);
  EXPECT_EQ(room, 0);
  goals.identify(grid, cand, kNoBounds);
  // The marked wall now hides the room from the next viewpoint along it ...
  EXPECT_LT(goals.informationGain()(beside.x(), beside.y()), 0.5f * door_before);
  // ... but the door still sees into it.
  EXPECT_GT(goals.informationGain()(door.x(), door.y()), 0.9f * door_before);
  // The one-ray-per-target baseline treats the marked cells the same way.
  const Layer naive = goals.computeInformationGainNaive(grid, goals.cellGain(),
                                                        onlyCandidate(g, beside.x(), beside.y()));
  EXPECT_NEAR(naive(beside.x(), beside.y()), goals.informationGain()(beside.x(), beside.y()),
              0.1f * (1.0f + naive(beside.x(), beside.y())));
}

TEST(SpatialGoals, ClusterRepresentativesAlgorithm3) {
  Layer gain = Layer::Zero(30, 20);
  // Blob A: 5 × 5 cells around (5, 5) peaking at (6, 5); blob B: 4 × 4 around (20, 10) peaking at
  // (21, 11); blob C: 2 cells (below c_min_cells = 10).
  for (int iy = 3; iy <= 7; ++iy)
    for (int ix = 3; ix <= 7; ++ix) gain(ix, iy) = 1.0f;
  gain(6, 5) = 3.0f;
  for (int iy = 9; iy <= 12; ++iy)
    for (int ix = 19; ix <= 22; ++ix) gain(ix, iy) = 2.0f;
  gain(21, 11) = 2.5f;
  gain(27, 2) = 5.0f;
  gain(27, 3) = 5.0f;
  const auto goals = SpatialGoals::clusterRepresentatives(gain, 4.0, 10);
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_TRUE((goals[0] == CellIndex(6, 5)).all());
  EXPECT_TRUE((goals[1] == CellIndex(21, 11)).all());
  // A small radius splits blob A: every representative is ≥ radius from the others.
  const auto many = SpatialGoals::clusterRepresentatives(gain, 1.5, 1);
  EXPECT_GT(many.size(), 4u);
  for (std::size_t a = 0; a < many.size(); ++a)
    for (std::size_t b = a + 1; b < many.size(); ++b)
      EXPECT_GT((many[a] - many[b]).cast<double>().matrix().norm(), 1.5);
  EXPECT_TRUE(SpatialGoals::clusterRepresentatives(Layer::Zero(5, 5), 2.0, 1).empty());
}

TEST(SpatialGoals, AGoalThatSeesOnlyWhatABetterGoalSeesIsDropped) {
  // A known corridor between two unknown ends (x < 5 and x > 55) on flat ground, range 1.5 m:
  // from (9, 10) the west end shows a subset of what (8, 10) shows (nothing blocks, and every
  // such cell is nearer to (8, 10)); (52, 10) sees the east end, which no other goal sees.
  const GridGeometry g{0.1, Position2::Zero(), 61, 21};
  const auto grid = makeGrid(g, [](int ix, int) { return ix < 5 || ix > 55 ? NAN : 0.0; });
  SpatialGoalOptions opt;
  opt.sensor_range = 1.5;
  SpatialGoals goals(opt);
  goals.identify(grid, knownCandidates(grid), kNoBounds);
  const Layer& cell_gain = goals.cellGain();
  const std::vector<CellIndex> in{CellIndex(8, 10), CellIndex(9, 10), CellIndex(52, 10)};
  const auto kept = goals.dropRedundant(grid, cell_gain, in, 10);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_TRUE((kept[0] == in[0]).all());
  EXPECT_TRUE((kept[1] == in[2]).all());
  // 0 keeps every goal; a threshold no goal meets keeps the best one, so exploration goes on.
  EXPECT_EQ(goals.dropRedundant(grid, cell_gain, in, 0).size(), 3u);
  const auto best = goals.dropRedundant(grid, cell_gain, in, 1000000);
  ASSERT_EQ(best.size(), 1u);
  EXPECT_TRUE((best[0] == in[0]).all());
  // In identify: the filter leaves a subset of Algorithm 3's representatives, the best first,
  // and every dropped representative sees fewer than 10 cells that no kept goal sees.
  opt.cluster_radius = 0.3;
  opt.min_new_cells = 0;
  SpatialGoals all(opt);
  const auto every = all.identify(grid, knownCandidates(grid), kNoBounds);
  opt.min_new_cells = 10;
  SpatialGoals filtered(opt);
  const auto fewer = filtered.identify(grid, knownCandidates(grid), kNoBounds);
  ASSERT_FALSE(fewer.empty());
  EXPECT_LT(fewer.size(), every.size());
  EXPECT_TRUE((fewer.front() == every.front()).all());
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(g.width) * g.height, 0);
  for (const auto& c : fewer)
    filtered.forEachObservable(grid, filtered.cellGain(), c, [&](const CellIndex& v, float) {
      seen[static_cast<std::size_t>(g.linear(v))] = 1;
    });
  for (const auto& c : every) {
    if (std::any_of(fewer.begin(), fewer.end(), [&](const CellIndex& k) { return (k == c).all(); }))
      continue;
    int fresh = 0;
    filtered.forEachObservable(grid, filtered.cellGain(), c, [&](const CellIndex& v, float) {
      fresh += seen[static_cast<std::size_t>(g.linear(v))] ? 0 : 1;
    });
    EXPECT_LT(fresh, 10) << c.transpose();
  }
}

namespace {

/// Random rough terrain with posts, walls and holes on 60 × 50 cells of 0.1 m.
ElevationGrid roughTerrainWithWalls(std::uint64_t seed) {
  const GridGeometry g{0.1, Position2::Zero(), 60, 50};
  auto rng = travex::makeRng(seed, "spatial-test");
  std::vector<double> z(static_cast<std::size_t>(g.size()));
  for (int i = 0; i < g.size(); ++i) {
    const auto c = g.fromLinear(i);
    const double u = travex::uniform01(rng);
    double h = 0.05 * std::sin(0.3 * c.x()) + 0.04 * std::cos(0.2 * c.y());
    if (u < 0.03) h += 0.6;  // posts
    if ((c.x() == 30 && c.y() > 10 && c.y() < 35) || (c.y() == 12 && c.x() > 35)) h = 1.0;
    const bool unknown = c.x() > 45 || c.y() > 40 || u > 0.93 || (c.x() < 12 && c.y() < 8);
    z[static_cast<std::size_t>(i)] = unknown ? NAN : h;
  }
  return makeGrid(g, [&](int ix, int iy) { return z[static_cast<std::size_t>(g.linear(ix, iy))]; });
}

}  // namespace

TEST(SpatialGoals, FastPathMatchesItsScalarFormAndTracksTheNaiveRays) {
  // Random rough terrain with walls and holes; every known cell a candidate.
  const auto grid = roughTerrainWithWalls(7);
  const GridGeometry& g = grid.geometry();
  SpatialGoalOptions opt;
  opt.sensor_range = 1.2;
  opt.cluster_min_cells = 1;  // every candidate that sees an unknown cell keeps its gain
  SpatialGoals goals(opt);
  const auto cand = knownCandidates(grid);
  goals.identify(grid, cand, kNoBounds);
  const Layer& fast = goals.informationGain();
  const Layer naive = goals.computeInformationGainNaive(grid, goals.cellGain(), cand);
  double sum_fast = 0, sum_naive = 0, sum_abs_diff = 0;
  int n = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      if (cand(ix, iy) == 0.0f) continue;
      double scalar = 0.0;
      goals.forEachObservable(grid, goals.cellGain(), CellIndex(ix, iy),
                              [&](const CellIndex&, float v) { scalar += v; });
      // The eight-lane path and its scalar form evaluate the same rays.
      ASSERT_NEAR(fast(ix, iy), scalar, 1e-4 * (1.0 + scalar)) << ix << "," << iy;
      sum_fast += fast(ix, iy);
      sum_naive += naive(ix, iy);
      sum_abs_diff += std::abs(fast(ix, iy) - naive(ix, iy));
      ++n;
    }
  std::printf("fast/naive: candidates %d, sum %.1f vs %.1f, mean |diff| / mean gain %.4f\n", n,
              sum_fast, sum_naive, sum_abs_diff / sum_naive);
  ASSERT_GT(n, 500);
  ASSERT_GT(sum_naive, 1000.0);
  // The radial viewshed evaluates a cell on a ray through it, not on the ray to its centre: the
  // two agree up to a few per cent of the gain.
  EXPECT_LT(sum_abs_diff / sum_naive, 0.05);
  EXPECT_NEAR(sum_fast / sum_naive, 1.0, 0.03);
}

TEST(SpatialGoals, TheGainIsTheSameOnAnyNumberOfWorkers) {
  // Rows of sensing cells are shared out among the workers; each lane's sum is one worker's, so
  // the gain, the visible counts and the goals are bit for bit those of one worker.
  const auto grid = roughTerrainWithWalls(11);
  const GridGeometry& g = grid.geometry();
  const auto cand = knownCandidates(grid);
  for (int stride : {1, 2}) {
    SpatialGoalOptions opt;
    opt.sensor_range = 1.5;
    opt.cluster_min_cells = 1;
    opt.gain_stride = stride;
    SpatialGoals one(opt);
    const auto goals_one = one.identify(grid, cand, kNoBounds);
    int gaining = 0;
    for (int i = 0; i < g.size(); ++i) gaining += one.informationGain()(i) > 0.0f;
    ASSERT_GT(gaining, 500) << "stride " << stride;
    ASSERT_GT(goals_one.size(), 3u);
    for (int threads : {2, 3, 7, 0}) {
      opt.threads = threads;
      SpatialGoals many(opt);
      const auto goals_many = many.identify(grid, cand, kNoBounds);
      for (int i = 0; i < g.size(); ++i)
        ASSERT_EQ(many.informationGain()(i), one.informationGain()(i))
            << "stride " << stride << ", threads " << threads << ", cell " << i;
      ASSERT_EQ(goals_many.size(), goals_one.size());
      for (std::size_t k = 0; k < goals_one.size(); ++k)
        EXPECT_TRUE((goals_many[k] == goals_one[k]).all()) << k;
      // A second round on the same object reuses its per-worker ray stacks.
      many.identify(grid, cand, kNoBounds);
      for (int i = 0; i < g.size(); ++i)
        ASSERT_EQ(many.informationGain()(i), one.informationGain()(i));
    }
  }
}

TEST(SpatialGoals, GainStrideEvaluatesOncePerBlock) {
  const GridGeometry g{0.1, Position2::Zero(), 50, 40};
  const auto grid = makeGrid(g, [](int ix, int iy) {
    if (ix >= 20 && ix <= 21 && iy >= 5 && iy <= 30) return 0.8;  // a wall
    return ix <= 30 && iy <= 32 ? 0.0 : double(NAN);
  });
  const auto cand = knownCandidates(grid);
  SpatialGoalOptions exact_opt;
  exact_opt.sensor_range = 1.2;
  exact_opt.cluster_min_cells = 1;
  SpatialGoalOptions block_opt = exact_opt;
  block_opt.gain_stride = 2;
  SpatialGoals exact(exact_opt), block(block_opt);
  exact.identify(grid, cand, kNoBounds);
  block.identify(grid, cand, kNoBounds);
  int compared = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      if (cand(ix, iy) == 0.0f) {
        EXPECT_EQ(block.informationGain()(ix, iy), 0.0f);
        continue;
      }
      const CellIndex s = block.sensingCell(grid, CellIndex(ix, iy));
      EXPECT_EQ(s.x() % 2, 0);
      EXPECT_EQ(s.y() % 2, 0);
      // Every candidate of a block carries the exact gain of the block's sensing cell.
      double at_s = 0.0;
      exact.forEachObservable(grid, exact.cellGain(), s,
                              [&](const CellIndex&, float v) { at_s += v; });
      EXPECT_NEAR(block.informationGain()(ix, iy), at_s, 1e-4 * (1.0 + at_s)) << ix << "," << iy;
      if (cand(s.x(), s.y()) > 0.0f) {
        EXPECT_NEAR(block.informationGain()(ix, iy), exact.informationGain()(s.x(), s.y()),
                    1e-4 * (1.0 + at_s));
        ++compared;
      }
    }
  EXPECT_GT(compared, 300);
  // Retiring a goal under the stride clears the gain of its whole block.
  auto retired = grid;
  ASSERT_FALSE(block.goals().empty());
  const CellIndex goal = block.goals().front();
  block.retire(goal, retired);
  block.identify(retired, cand, kNoBounds);
  EXPECT_EQ(block.informationGain()(goal.x(), goal.y()), 0.0f);
  travex::Parameters large(travex::Profile::Large);
  EXPECT_EQ(SpatialGoalOptions::fromParameters(large).gain_stride, 2);
  EXPECT_EQ(SpatialGoalOptions::fromParameters(travex::Parameters()).gain_stride, 1);
}
