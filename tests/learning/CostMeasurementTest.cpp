#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/learning/CostMeasurement.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Position2;
using travex::learning::CostMeasurement;
using travex::learning::CostObservation;
using travex::learning::CostSample;

namespace {

GridGeometry grid() { return GridGeometry{0.05, Position2(0.0, 0.0), 200, 40}; }

CostMeasurement::Options smallProfile() {
  CostMeasurement::Options o;  // Table 3, small: Δt = 5 s, v_max = 0.05 m/s, c_high = 20
  return o;
}

}  // namespace

TEST(CostMeasurement, Eq20AtKnownInputs) {
  // c = c_high tanh(v⁻¹ / (c_high v_max⁻¹)); tanh values to 16 digits.
  EXPECT_NEAR(CostMeasurement::transform(1.0, 20.0), 20.0 * 0.04995837495787998, 1e-12);
  EXPECT_NEAR(CostMeasurement::transform(5.0, 20.0), 20.0 * 0.24491866240370913, 1e-12);
  EXPECT_NEAR(CostMeasurement::transform(20.0, 20.0), 20.0 * 0.7615941559557649, 1e-12);
  EXPECT_NEAR(CostMeasurement::transform(1.0 / 0.03, 20.0), 18.6, 0.05);  // turf with the fast gait
  EXPECT_DOUBLE_EQ(CostMeasurement::transform(std::numeric_limits<double>::infinity(), 20.0), 20.0);
  EXPECT_DOUBLE_EQ(CostMeasurement::transform(0.0, 20.0), 0.0);
  // Bounded and monotone.
  double last = 0.0;
  for (double r = 0.5; r < 100.0; r *= 1.5) {
    const double c = CostMeasurement::transform(r, 20.0);
    EXPECT_GT(c, last);
    EXPECT_LT(c, 20.0 + 1e-12);
    last = c;
  }
}

TEST(CostMeasurement, ConstantSpeedStraightPathGivesVmaxOverVAtTheMidpointCell) {
  CostMeasurement m(grid(), smallProfile());
  const double v = 0.02;                // [m/s]
  const Position2 start(0.5125, 1.01);  // midpoints never fall on a cell edge
  std::vector<CostObservation> obs;
  for (int i = 0; i <= 20 * 30; ++i) {
    const double t = 0.05 * i;
    CostSample s;
    s.time = t;
    s.p_map = start + Position2(v * t, 0.0);
    s.gait = 1;
    if (auto o = m.addSample(s)) {
      // The first measurement needs 2Δt of walking: Δt for Eq. 19 and Δt for the moving average.
      EXPECT_GE(t, 10.0 - 1e-9);
      obs.push_back(*o);
    }
    if (t >= 5.0 - 1e-9) {
      ASSERT_TRUE(m.meanWalkingSpeed().has_value());
      EXPECT_NEAR(*m.meanWalkingSpeed(), v, 1e-9);
    } else {
      EXPECT_FALSE(m.meanWalkingSpeed().has_value());
    }
  }
  ASSERT_EQ(obs.size(), 20u * 20u + 1u);  // every sample from t = 10 s to 30 s
  for (const auto& o : obs) {
    EXPECT_NEAR(o.per_meter_cost, 1.0 / v, 1e-6);  // Eq. 19: Δt / ‖ψ_s‖
    EXPECT_NEAR(o.relative_cost, 0.05 / v, 1e-9);  // v_max / v
    EXPECT_NEAR(o.cost, 20.0 * std::tanh(2.5 / 20.0), 1e-9);
    EXPECT_EQ(o.gait, 1);
    // Midpoint of the path walked in (t − 2Δt, t]: the position at t − Δt.
    const Position2 mid = start + Position2(v * (o.time - 5.0), 0.0);
    EXPECT_NEAR(o.p_map.x(), mid.x(), 1e-9);
    EXPECT_NEAR(o.p_map.y(), mid.y(), 1e-9);
    EXPECT_TRUE((o.cell == grid().cellOf(mid)).all());
  }
  EXPECT_TRUE((obs.front().cell == CellIndex(12, 20)).all());  // x = 0.5 + 0.1 m
}

TEST(CostMeasurement, GaitChangeInsideTheWindowSuppressesTheMeasurement) {
  CostMeasurement m(grid(), smallProfile());
  const double v0 = 0.05, v1 = 0.0125;
  double x = 0.2;
  int before = 0, after = 0, flushed = 0;
  for (int i = 0; i <= 20 * 40; ++i) {
    const double t = 0.05 * i;
    const int gait = t <= 12.0 + 1e-9 ? 0 : 1;  // intervals after t = 12 s use gait 1
    if (i > 0) x += 0.05 * (gait == 0 ? v0 : v1);
    CostSample s;
    s.time = t;
    s.p_map = Position2(x, 1.0);
    s.gait = gait;
    const auto o = m.addSample(s);
    if (std::abs(t - 12.05) < 1e-9) {
      // The first sample of the new gait ends the old one: its last raw value (Eq. 19 over
      // (7, 12] s, unsmoothed) is emitted for gait 0 at the midpoint of that Δt of path.
      ASSERT_TRUE(o.has_value());
      EXPECT_EQ(o->gait, 0);
      EXPECT_NEAR(o->relative_cost, 1.0, 1e-9);
      EXPECT_NEAR(o->p_map.x(), 0.2 + v0 * 9.5, 1e-9);
      ++flushed;
      continue;
    }
    // The average of the last Δt of raw values reaches back to the raw window ending at
    // τ − Δt + one sample, i.e. to t = 12 s at t = 21.95 s.
    if (t > 12.0 + 1e-9 && t < 21.95 - 1e-9) {
      EXPECT_FALSE(o.has_value()) << "t = " << t;  // gait changed within the averaged path
    }
    if (!o) continue;
    if (o->gait == 0) {
      ++before;
      EXPECT_NEAR(o->relative_cost, 1.0, 1e-9);
    } else {
      ++after;
      EXPECT_GE(t, 21.95 - 1e-9);
      EXPECT_NEAR(o->relative_cost, v0 / v1, 1e-9);
    }
  }
  EXPECT_EQ(before, 41);  // t = 10 .. 12 s
  EXPECT_EQ(flushed, 1);
  EXPECT_GT(after, 300);
  // The stuck window ignores gaits: speed is known throughout.
  EXPECT_TRUE(m.meanWalkingSpeed().has_value());
}

TEST(CostMeasurement, TurningInPlacePausesTheMeasurement) {
  CostMeasurement m(grid(), smallProfile());
  const double v = 0.04;
  double x = 0.3, walked = 0.0;
  int count = 0;
  double first = -1.0;
  for (int i = 0; i <= 20 * 30; ++i) {
    const double t = 0.05 * i;
    const bool turning = t > 6.0 + 1e-9 && t <= 10.0 + 1e-9;  // 4 s turning in place
    if (i > 0 && !turning) {
      x += 0.05 * v;
      walked += 0.05;
    }
    CostSample s;
    s.time = t;
    s.p_map = Position2(x, 1.0);
    s.walking = !turning;
    if (const auto o = m.addSample(s)) {
      if (first < 0.0) first = t;
      ++count;
      EXPECT_NEAR(o->relative_cost, 0.05 / v, 1e-9);  // no spike from the pause
    }
  }
  EXPECT_NEAR(first, 14.0, 1e-9);  // 10 s of walking, reached 4 s late
  EXPECT_GT(count, 300);
}

TEST(CostMeasurement, StuckRobotCostsCHighAndIsBelowTheStuckSpeed) {
  CostMeasurement m(grid(), smallProfile());
  std::optional<CostObservation> last;
  for (int i = 0; i <= 20 * 12; ++i) {
    CostSample s;
    s.time = 0.05 * i;
    s.p_map = Position2(1.0, 1.0);  // walking, but not moving
    if (auto o = m.addSample(s)) last = o;
  }
  ASSERT_TRUE(last.has_value());
  EXPECT_TRUE(std::isinf(last->per_meter_cost));
  EXPECT_DOUBLE_EQ(last->cost, 20.0);
  ASSERT_TRUE(m.meanWalkingSpeed().has_value());
  EXPECT_LT(*m.meanWalkingSpeed(), 0.05 / 20.0);  // stuck: v < v_max / c_max
}

TEST(CostMeasurement, TheStuckWindowIsMeasuredOnTheTerrainThatStoppedTheRobot) {
  // The fast gait walks 20 s of pavement at v_max, then turf at 3 % of it; after Δt on turf the
  // stuck reflex (world-format.md) switches to the tall gait. The smoothed measurements put
  // their midpoint on the approach; the unsmoothed Δt window at the change must land on the
  // turf with the turf's cost, v_max / v_turf.
  CostMeasurement m(grid(), smallProfile());
  const double v_fast = 0.05, v_turf = 0.0015, v_tall = 0.01;
  const double turf_x = 1.2125;
  std::optional<CostObservation> at_change;
  double max_before = 0.0;
  for (int i = 0; i <= 20 * 40; ++i) {
    const double t = 0.05 * i;
    const int gait = t <= 25.0 + 1e-9 ? 0 : 1;
    // On the turf edge at t = 20 s; tall from t = 25 s.
    const double x = turf_x - v_fast * std::max(20.0 - t, 0.0) +
                     v_turf * std::clamp(t - 20.0, 0.0, 5.0) + v_tall * std::max(t - 25.0, 0.0);
    CostSample s;
    s.time = t;
    s.p_map = Position2(x, 1.0);
    s.gait = gait;
    const auto o = m.addSample(s);
    if (t <= 25.0 + 1e-9) {
      if (t >= 20.0 + 1e-9 && t < 25.0 - 1e-9) {
        // The last Δt = 5 s: (25 − t) s of pavement at v_fast, (t − 20) s of turf at v_turf.
        ASSERT_TRUE(m.meanWalkingSpeed().has_value());
        EXPECT_NEAR(*m.meanWalkingSpeed(), (v_fast * (25.0 - t) + v_turf * (t - 20.0)) / 5.0, 1e-9)
            << "t = " << t;
      }
      if (o) max_before = std::max(max_before, o->relative_cost);
    } else if (std::abs(t - 25.05) < 1e-9) {
      at_change = o;
    }
  }
  // Bookkeeping still runs across the gait change: the last Δt (35–40 s) is tall at v_tall.
  ASSERT_TRUE(m.meanWalkingSpeed().has_value());
  EXPECT_NEAR(*m.meanWalkingSpeed(), v_tall, 1e-9);
  ASSERT_TRUE(at_change.has_value());
  EXPECT_EQ(at_change->gait, 0);
  EXPECT_NEAR(at_change->relative_cost, v_fast / v_turf, 0.05 * v_fast / v_turf);
  EXPECT_GE(at_change->p_map.x(), turf_x);  // on the turf, not on the approach
  EXPECT_TRUE((at_change->cell == grid().cellOf(Position2(turf_x + 0.001, 1.0))).all());
  // The smoothed values of the same walk never reached the turf's cost.
  EXPECT_LT(max_before, 0.75 * v_fast / v_turf);
}

TEST(CostMeasurement, PluggableCostSignal) {
  CostMeasurement::Options o = smallProfile();
  const double power = 12.0;                 // [W]
  o.ideal_per_meter_cost = power / o.v_max;  // [J/m] at v_max
  CostMeasurement m(grid(), o);
  const double v = 0.025;
  std::optional<CostObservation> last;
  for (int i = 0; i <= 20 * 15; ++i) {
    const double t = 0.05 * i;
    CostSample s;
    s.time = t;
    s.p_map = Position2(0.2 + v * t, 1.0);
    s.accumulated_cost = 100.0 + power * t;  // energy meter reading [J]
    if (auto obs = m.addSample(s)) last = obs;
  }
  ASSERT_TRUE(last.has_value());
  EXPECT_NEAR(last->per_meter_cost, power / v, 1e-6);  // J/m
  EXPECT_NEAR(last->relative_cost, 0.05 / v, 1e-9);
}

TEST(CostMeasurement, BadSamplesThrow) {
  CostMeasurement m(grid(), smallProfile());
  CostSample s;
  s.time = 1.0;
  (void)m.addSample(s);
  s.time = 0.5;
  EXPECT_THROW(m.addSample(s), travex::InvalidInput);
  s.time = 2.0;
  s.p_map.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(m.addSample(s), travex::InvalidInput);
  s.p_map.x() = 0.0;
  EXPECT_NO_THROW(m.addSample(s));  // still usable
  CostMeasurement::Options bad = smallProfile();
  bad.window = 0.0;
  EXPECT_THROW(CostMeasurement(grid(), bad), travex::InvalidConfig);
}
