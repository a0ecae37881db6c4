#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/CostMap.hpp"
#include "travex/planning/Footprint.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::IntLayer;
using travex::Layer;
using namespace travex::planning;

namespace {

GridGeometry grid(int w, int h, double d = 0.05) {
  GridGeometry g;
  g.resolution = d;
  g.width = w;
  g.height = h;
  return g;
}

CostMapOptions opts(double r, double loss) {
  CostMapOptions o;
  o.robot_radius = r;
  o.cost_loss = loss;
  return o;
}

// max over sources ν' of f(ν') − slope · dist(ν, ν'), by brute force over all pairs.
template <typename Dist>
Layer bruteCone(const Layer& f, const GridGeometry& g, double slope, Dist dist) {
  Layer out = g.makeLayer();
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      double best = -std::numeric_limits<double>::infinity();
      for (int jy = 0; jy < g.height; ++jy)
        for (int jx = 0; jx < g.width; ++jx)
          if (!std::isnan(f(jx, jy)))
            best = std::max(best, f(jx, jy) - slope * dist(ix - jx, iy - jy));
      if (std::isfinite(best)) out(ix, iy) = static_cast<float>(best);
    }
  return out;
}

}  // namespace

TEST(CostMap, ChamferDistanceIsExactAlongMaskDirectionsAndBounded) {
  const double d = 0.05;
  EXPECT_DOUBLE_EQ(chamferDistance(7, 0, d), 7 * d);
  EXPECT_DOUBLE_EQ(chamferDistance(0, -4, d), 4 * d);
  EXPECT_NEAR(chamferDistance(5, 5, d), 5 * std::sqrt(2.0) * d, 1e-12);
  EXPECT_NEAR(chamferDistance(-6, 3, d), std::hypot(6, 3) * d, 1e-12);
  EXPECT_NEAR(chamferDistance(2, 4, d), std::hypot(2, 4) * d, 1e-12);
  for (int dx = -30; dx <= 30; ++dx)
    for (int dy = -30; dy <= 30; ++dy) {
      const double e = std::hypot(dx, dy) * d, c = chamferDistance(dx, dy, d);
      EXPECT_GE(c, e - 1e-12);
      EXPECT_LE(c, 1.0275 * e + 1e-12);
    }
}

TEST(CostMap, ConeDilationEqualsBruteForceOverAllPairs) {
  const GridGeometry g = grid(23, 17);
  auto rng = travex::makeRng(11, "cone");
  Layer f(g.width, g.height);
  for (int i = 0; i < g.size(); ++i) {
    const double u = travex::uniform01(rng);
    f(i) = u < 0.3 ? travex::kUnknown : static_cast<float>(1.0 + 19.0 * travex::uniform01(rng));
  }
  for (double slope : {0.0, 2.5, 10.0, 60.0}) {
    const Layer cone = coneDilation(f, g, slope);
    const Layer chamfer = bruteCone(
        f, g, slope, [&](int dx, int dy) { return chamferDistance(dx, dy, g.resolution); });
    const Layer euclid =
        bruteCone(f, g, slope, [&](int dx, int dy) { return std::hypot(dx, dy) * g.resolution; });
    const Layer bound = bruteCone(
        f, g, 1.0275 * slope, [&](int dx, int dy) { return std::hypot(dx, dy) * g.resolution; });
    for (int i = 0; i < g.size(); ++i) {
      ASSERT_NEAR(cone(i), chamfer(i), 1e-4) << "slope " << slope << " cell " << i;
      ASSERT_LE(cone(i), euclid(i) + 1e-4);  // never above the exact Euclidean cone
      ASSERT_GE(cone(i), bound(i) - 1e-4);   // documented error bound
      ASSERT_GE(cone(i), std::isnan(f(i)) ? -1e30f : f(i));
    }
  }
  EXPECT_TRUE(coneDilation(g.makeLayer(), g, 10.0).isNaN().all());
}

TEST(CostMap, ConeSingleSourceAlongAxesAndDiagonal) {
  const GridGeometry g = grid(41, 41);
  Layer f = g.makeLayer();
  f(20, 20) = 20.0f;
  const Layer cone = coneDilation(f, g, 10.0);
  for (int k = 0; k <= 20; ++k) {
    EXPECT_NEAR(cone(20 + k, 20), 20.0 - 10.0 * 0.05 * k, 1e-4);
    EXPECT_NEAR(cone(20, 20 - k), 20.0 - 10.0 * 0.05 * k, 1e-4);
    if (k <= 10) {
      EXPECT_NEAR(cone(20 - k, 20 - k), 20.0 - 10.0 * 0.05 * std::sqrt(2.0) * k, 1e-4);
      EXPECT_NEAR(cone(20 + 2 * k, 20 + k), 20.0 - 10.0 * 0.05 * std::sqrt(5.0) * k, 1e-4);
    }
  }
}

TEST(CostMap, TurfRaisesPavementCostWithinTheLossDistance) {
  // method-notes §9: turf at 4.9 next to pavement at 1 raises pavement within (4.9 − 1)/c_loss.
  const GridGeometry g = grid(40, 10);
  Layer cost = g.makeLayer(1.0f);
  for (int ix = 20; ix < 40; ++ix) cost.row(ix).setConstant(4.9f);
  const Layer valid = g.makeLayer(1.0f);
  const CostMap m = CostMap::fromGaitCosts({cost}, valid, g, opts(0.0, 10.0));
  for (int k = 1; k <= 12; ++k) {
    const double expected = std::max(1.0, 4.9 - 10.0 * 0.05 * k);
    EXPECT_NEAR(m.planningCost()(20 - k, 5), expected, 1e-5) << k;
  }
  EXPECT_NEAR(m.planningCost()(25, 5), 4.9, 1e-6);
  EXPECT_DOUBLE_EQ(m.minPlanningCost(), 1.0);
}

TEST(CostMap, BestGaitAndArgmin) {
  const GridGeometry g = grid(4, 3);
  Layer g0 = g.makeLayer(2.0f), g1 = g.makeLayer(3.0f), g2 = g.makeLayer(5.0f);
  g1(1, 1) = 1.0f;
  g2(2, 2) = 0.5f;
  g0(3, 0) = travex::kUnknown;  // gait 0 has no prediction here: the others decide
  g1(0, 0) = 2.0f;              // tie with gait 0: the smaller id wins
  const CostMap m = CostMap::fromGaitCosts({g0, g1, g2}, g.makeLayer(1.0f), g, opts(0.0, 0.0));
  EXPECT_EQ(m.gaitCount(), 3);
  EXPECT_EQ(m.bestGait()(1, 1), 1);
  EXPECT_FLOAT_EQ(m.bestGaitCost()(1, 1), 1.0f);
  EXPECT_EQ(m.bestGait()(2, 2), 2);
  EXPECT_FLOAT_EQ(m.bestGaitCost()(2, 2), 0.5f);
  EXPECT_EQ(m.bestGait()(3, 0), 1);
  EXPECT_FLOAT_EQ(m.bestGaitCost()(3, 0), 3.0f);
  EXPECT_EQ(m.bestGait()(0, 0), 0);
  EXPECT_EQ(m.bestGait()(3, 2), 0);
  // r = 0, c_loss = 0: the planning cost is the best-gait cost itself.
  for (int i = 0; i < g.size(); ++i) EXPECT_FLOAT_EQ(m.planningCost()(i), m.bestGaitCost()(i));
}

TEST(CostMap, FootprintCostNextToACostlyCell) {
  const GridGeometry g = grid(21, 21);
  Layer c = g.makeLayer(1.0f);
  c(10, 10) = 8.0f;
  const CostMap m = CostMap::fromGaitCosts({c}, g.makeLayer(1.0f), g, opts(0.10, 0.0));
  EXPECT_FLOAT_EQ(m.footprintCost()(12, 10), 8.0f);  // within 2 cells
  EXPECT_FLOAT_EQ(m.footprintCost()(13, 10), 1.0f);
  EXPECT_FLOAT_EQ(m.footprintCost()(11, 11), 8.0f);
  EXPECT_FLOAT_EQ(m.footprintCost()(12, 11), 1.0f);
  EXPECT_FLOAT_EQ(m.planningCost()(12, 10), 8.0f);  // c_loss = 0: no spreading
  EXPECT_FLOAT_EQ(m.planningCost()(13, 10), 1.0f);
  // With c_loss the footprint cost spreads further, by the cone.
  const CostMap s = CostMap::fromGaitCosts({c}, g.makeLayer(1.0f), g, opts(0.10, 20.0));
  EXPECT_NEAR(s.planningCost()(13, 10), 8.0 - 20.0 * 0.05, 1e-5);
  EXPECT_NEAR(s.planningCost()(19, 10), 8.0 - 20.0 * 0.05 * 7, 1e-5);
  EXPECT_NEAR(s.planningCost()(20, 10), 1.0, 1e-5);
}

TEST(CostMap, WalkingGaitTakesTheFootprintMaxFirst) {
  // Gait 0 is cheap except on one cell; gait 1 is uniformly moderate. Next to that cell the
  // per-cell best gait is 0, but the footprint max of gait 0 is high, so the robot walks gait 1.
  const GridGeometry g = grid(15, 15);
  Layer g0 = g.makeLayer(1.0f), g1 = g.makeLayer(3.0f);
  g0(7, 7) = 10.0f;
  const CostMap m = CostMap::fromGaitCosts({g0, g1}, g.makeLayer(1.0f), g, opts(0.10, 0.0));
  EXPECT_EQ(m.bestGait()(8, 7), 0);
  EXPECT_EQ(m.walkingGait()(8, 7), 1);
  EXPECT_EQ(m.bestGait()(7, 7), 1);
  EXPECT_EQ(m.walkingGait()(7, 7), 1);
  EXPECT_EQ(m.walkingGait()(10, 7), 0);  // disc no longer covers the costly cell
  // The planning cost uses the footprint max of the per-cell min: 3 (gait 1's value at 7,7).
  EXPECT_FLOAT_EQ(m.planningCost()(8, 7), 3.0f);
  EXPECT_FLOAT_EQ(m.planningCost()(10, 7), 1.0f);
}

TEST(CostMap, InvalidCellsAreInfiniteAndUnpredictedKnownCellsCostCmax) {
  const GridGeometry g = grid(20, 20);
  Layer pass = g.makeLayer(1.0f);
  for (int iy = 0; iy < 20; ++iy) pass(15, iy) = 0.0f;  // a wall
  for (int ix = 16; ix < 20; ++ix)
    for (int iy = 0; iy < 20; ++iy) pass(ix, iy) = travex::kUnknown;
  const Layer valid = validRobotPositions(pass, g, 0.10);
  Layer cost = g.makeLayer(1.0f);
  for (int ix = 15; ix < 20; ++ix)
    for (int iy = 0; iy < 20; ++iy) cost(ix, iy) = travex::kUnknown;  // no prediction there
  cost(5, 5) = travex::kUnknown;  // a known cell without prediction inside K
  CostMapOptions o = opts(0.10, 0.0);
  o.cost_max = 20.0;
  const CostMap m = CostMap::fromGaitCosts({cost}, valid, g, o);
  for (int i = 0; i < g.size(); ++i) {
    if (valid(i) > 0.5f)
      EXPECT_TRUE(std::isfinite(m.planningCost()(i)));
    else
      EXPECT_EQ(m.planningCost()(i), std::numeric_limits<float>::infinity());
  }
  EXPECT_FALSE(m.isValid(CellIndex(13, 5)));
  EXPECT_TRUE(m.isValid(CellIndex(12, 5)));
  EXPECT_FALSE(m.isValid(CellIndex(-1, 5)));
  EXPECT_FLOAT_EQ(m.bestGaitCost()(5, 5), 20.0f);  // Eq. 18's c_max inside K
  EXPECT_FLOAT_EQ(m.planningCost()(6, 6), 20.0f);
  EXPECT_FLOAT_EQ(m.planningCost()(8, 5), 1.0f);
  EXPECT_TRUE(std::isnan(m.bestGaitCost()(17, 5)));  // unknown, outside every footprint
  EXPECT_EQ(m.bestGait()(17, 5), -1);
}

TEST(CostMap, FlatBaseline) {
  const GridGeometry g = grid(10, 10);
  Layer valid = g.makeLayer(1.0f);
  valid(3, 3) = 0.0f;
  CostMapOptions o;
  o.v_max = 0.05;
  const CostMap m = CostMap::flat(valid, g, o);
  EXPECT_TRUE(m.isFlat());
  EXPECT_FLOAT_EQ(m.planningCost()(0, 0), 20.0f);  // Eq. 5: 1 / v_max
  EXPECT_EQ(m.planningCost()(3, 3), std::numeric_limits<float>::infinity());
  EXPECT_EQ(m.walkingGait()(0, 0), -1);
  EXPECT_DOUBLE_EQ(m.minPlanningCost(), 20.0);
}

TEST(CostMap, OptionsFromParametersAndBadInput) {
  travex::Parameters p(travex::Profile::Large);
  const CostMapOptions o = CostMapOptions::fromParameters(p);
  EXPECT_DOUBLE_EQ(o.robot_radius, 0.40);
  EXPECT_DOUBLE_EQ(o.cost_loss, 7.5);
  EXPECT_DOUBLE_EQ(o.v_max, 0.25);
  EXPECT_DOUBLE_EQ(o.cost_max, 20.0);
  CostMapOptions bad;
  bad.v_max = 0.0;
  EXPECT_THROW(bad.validate(), travex::InvalidConfig);
  const GridGeometry g = grid(5, 5);
  const Layer valid = g.makeLayer(1.0f);
  EXPECT_THROW(CostMap::fromGaitCosts({}, valid, g, CostMapOptions{}), travex::InvalidInput);
  Layer neg = g.makeLayer(1.0f);
  neg(2, 2) = -1.0f;
  EXPECT_THROW(CostMap::fromGaitCosts({neg}, valid, g, CostMapOptions{}), travex::InvalidInput);
  EXPECT_THROW(CostMap::fromGaitCosts({Layer::Ones(4, 5)}, valid, g, CostMapOptions{}),
               travex::InvalidInput);
  EXPECT_THROW(CostMap::flat(Layer::Ones(4, 5), g, CostMapOptions{}), travex::InvalidInput);
}
