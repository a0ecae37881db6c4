#include <gtest/gtest.h>

#include <cmath>

#include "travex/perception/NoiseModel.hpp"

namespace travex::perception {
namespace {

/// A camera at height h looking straight down: optical z = map −z, optical x = map x,
/// optical y = map −y.
Eigen::Affine3d lookingDown(double h) {
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T.translation() = Eigen::Vector3d(0, 0, h);
  return T;
}

TEST(NoiseModel, D435AxialAndLateralSigmas) {
  const DepthNoiseModel m;
  // σ_z(d) = 0.000611 + 0.003587 (d − 0.3515)², smallest at c.
  EXPECT_NEAR(m.axialSigma(0.3515), 0.000611, 1e-12);
  EXPECT_NEAR(m.axialSigma(2.5), 0.000611 + 0.003587 * 2.1485 * 2.1485, 1e-12);
  EXPECT_NEAR(m.axialSigma(2.5), 0.0172, 0.0001);  // method-notes: σ_z(2.5 m) ≈ 1.7 cm
  EXPECT_NEAR(m.lateralSigma(2.0), 0.03152, 1e-12);
  EXPECT_TRUE(m.inRange(0.2));
  EXPECT_TRUE(m.inRange(3.25));
  EXPECT_FALSE(m.inRange(0.19));
  EXPECT_FALSE(m.inRange(3.3));
}

// Straight down at 2.5 m the map height is the optical axis: σ_p² = σ_z(2.5)² ≈ (0.017 m)².
TEST(NoiseModel, D435VarianceStraightDownAtTwoAndAHalfMetres) {
  const DepthNoiseModel m;
  const Eigen::Affine3d T = lookingDown(2.5);
  ColoredCloud c;
  c.points.emplace_back(0.0, 0.0, 0.0);  // the ground below the camera, map frame
  const auto v = heightVariances(c, T, m);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(std::sqrt(v[0]), 0.01717, 0.0001);
  EXPECT_NEAR(v[0], 0.017169 * 0.017169, 2e-7);
}

// Looking horizontally, the map height is a lateral direction: σ_p² = σ_lat², whatever σ_z.
// Tilted by θ about the camera x axis the two mix. Derivation for this geometry: `level` maps
// optical x → map −y, optical y → map −z, optical z → map x, so its map-z row is (0, −1, 0);
// times R_x(θ) = [1 0 0; 0 c −s; 0 s c] that row becomes (0, −cos θ, sin θ). Hence
// σ_p² = σ_lat²·cos²θ + σ_z²·sin²θ (method-notes §1, Σ_S = diag(σ_lat², σ_lat², σ_z²)), with the
// point at depth d = 2 m: σ_lat = 0.01576·2, σ_z = 0.000611 + 0.003587·(2 − 0.3515)².
TEST(NoiseModel, HeightVarianceMixesAxesByTheRotationsZRow) {
  const DepthNoiseModel m;
  Eigen::Affine3d level = Eigen::Affine3d::Identity();
  level.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical → x forward, z up
  ColoredCloud c;
  c.points.emplace_back(2.0, 0.0, 0.0);  // 2 m ahead on the axis
  const double s_lat = 0.01576 * 2.0;
  const double s_z = 0.000611 + 0.003587 * (2.0 - 0.3515) * (2.0 - 0.3515);
  EXPECT_NEAR(heightVariances(c, level, m)[0], s_lat * s_lat, 1e-9);  // float
  for (const double theta : {0.4, 1.0, M_PI / 2}) {  // π/2: axis vertical, σ_z² only
    SCOPED_TRACE(theta);
    const Eigen::Affine3d tilted = level * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX());
    c.points[0] = tilted * Eigen::Vector3d(0.0, 0.0, 2.0);  // on the optical axis, d = 2 m
    const double cs = std::cos(theta), sn = std::sin(theta);
    const double expected = s_lat * s_lat * cs * cs + s_z * s_z * sn * sn;
    EXPECT_NEAR(heightVariances(c, tilted, m)[0], expected, 1e-9);
  }
}

TEST(NoiseModel, ConstantModelIgnoresGeometryAndNaNGetsNaN) {
  Parameters p;
  const ConstantVarianceModel m = ConstantVarianceModel::fromParameters(p);
  EXPECT_DOUBLE_EQ(m.variance(), 1.6e-5);
  ColoredCloud c;
  c.points.emplace_back(100, 200, 3);
  c.points.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  const auto v = heightVariances(c, lookingDown(1.0), m);
  EXPECT_FLOAT_EQ(v[0], 1.6e-5f);
  EXPECT_TRUE(std::isnan(v[1]));
}

}  // namespace
}  // namespace travex::perception
