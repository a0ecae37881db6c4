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
// Tilted by θ about the camera x axis the two mix: σ_lat² sin²θ ... as Σ_k R_zk² σ_k².
TEST(NoiseModel, HeightVarianceMixesAxesByTheRotationsZRow) {
  const DepthNoiseModel m;
  Eigen::Affine3d level = Eigen::Affine3d::Identity();
  level.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical → x forward, z up
  ColoredCloud c;
  c.points.emplace_back(2.0, 0.0, 0.0);  // 2 m ahead on the axis
  EXPECT_NEAR(heightVariances(c, level, m)[0], std::pow(m.lateralSigma(2.0), 2), 1e-9);  // float
  const double theta = 0.4;
  const Eigen::Affine3d tilted = level * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d p_sensor(0.0, 0.0, 2.0);
  c.points[0] = tilted * p_sensor;
  const double s_lat = m.lateralSigma(2.0), s_z = m.axialSigma(2.0);
  const Eigen::Matrix3d R = tilted.linear();
  const double expected = R(2, 0) * R(2, 0) * s_lat * s_lat + R(2, 1) * R(2, 1) * s_lat * s_lat +
                          R(2, 2) * R(2, 2) * s_z * s_z;
  EXPECT_NEAR(heightVariances(c, tilted, m)[0], expected, 1e-9);
  EXPECT_NEAR(R(2, 2) * R(2, 2), std::sin(theta) * std::sin(theta), 1e-12);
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
