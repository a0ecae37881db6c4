#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "TestWorlds.hpp"
#include "travex/robot/RgbdCamera.hpp"

namespace travex::robot {
namespace {

constexpr double kWallX = 2.0, kWallTop = 2.0;

/// 5 m × 4 m flat ground (z = 0) with a 2 m high wall at x ∈ [2.0, 2.2) across the whole world,
/// the camera of world-format.md's example (424 × 240, 87° × 58°, pitch 25°, 0.30 m, 2.5 m).
std::shared_ptr<const World> wallWorld(bool noise, bool wall = true) {
  WorldSpec s = test::exampleSpec();
  s.robot.sensor.hfov_deg = 87;
  s.robot.sensor.vfov_deg = 58;
  s.robot.sensor.width = 424;
  s.robot.sensor.height = 240;
  s.robot.sensor.pitch_deg = 25;
  if (noise) s.robot.sensor.depth_noise = DepthNoise{0.000611, 0.003587, 0.3515};
  return test::share(test::makeWorld(s, 100, 80, 0.05, [wall](const Position2& p) {
    return wall && p.x() > kWallX && p.x() < kWallX + 0.2 ? kWallTop : 0.0;
  }));
}

/// The analytic first hit of a ray on the ground plane z = 0 (inside the images) or the wall's
/// front face x = 2.0 (0 ≤ z ≤ 2), within range; the cell that owns it.
std::optional<std::pair<Position3, CellIndex>> analyticHit(const World& w, const Position3& o,
                                                           const Eigen::Vector3d& d, bool wall) {
  const GridGeometry& g = w.geometry();
  std::optional<std::pair<Position3, CellIndex>> best;
  double best_t = w.sensor().range;
  if (d.z() < 0) {
    const double t = -o.z() / d.z();
    const Position3 p = o + t * d;
    const bool in = p.x() > 0 && p.y() > 0 && p.x() < g.sizeX() && p.y() < g.sizeY();
    if (t <= best_t && in && (!wall || p.x() < kWallX)) {
      best_t = t;
      best = {{p, g.cellOf(p.head<2>())}};
    }
  }
  if (wall && d.x() > 0) {
    const double t = (kWallX - o.x()) / d.x();
    const Position3 p = o + t * d;
    if (t <= best_t && p.z() >= 0 && p.z() <= kWallTop && p.y() > 0 && p.y() < g.sizeY())
      best = {{p, CellIndex(40, static_cast<int>(std::floor(p.y() / 0.05)))}};
  }
  return best;
}

TEST(RgbdCamera, SeesTheWallAtTheRightDistanceAndNothingBehindIt) {
  const auto w = wallWorld(false);
  RgbdCamera cam(w, std::make_shared<const TerrainScene>(*w), 1);
  const Pose2 pose{Position2(0.5, 2.0), 0.0};
  const perception::ColoredCloud cloud = cam.sense(pose, 12.5);
  const Position3 o = cam.origin(pose);
  EXPECT_NEAR(o.z(), 0.30, 1e-12);
  EXPECT_EQ(cloud.sensor_origin, o);
  EXPECT_DOUBLE_EQ(cloud.stamp, 12.5);
  EXPECT_EQ(cloud.frame, "map");
  ASSERT_EQ(cloud.colors.size(), cloud.points.size());
  // Compare with the analytic hit of every pixel, in pixel order.
  std::size_t k = 0, wall_points = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 424; ++u) {
      const Eigen::Vector3d d = cam.pixelDirection(u, v).cast<double>();
      const auto h = analyticHit(*w, o, d, true);
      if (!h) continue;
      ASSERT_LT(k, cloud.size());
      EXPECT_LT((cloud.points[k] - h->first).norm(), 2e-4) << u << "," << v;
      EXPECT_EQ(cloud.colors[k], w->color(h->second.x(), h->second.y())) << u << "," << v;
      wall_points += h->first.z() > 1e-3;
      ++k;
    }
  EXPECT_EQ(k, cloud.size());
  EXPECT_GT(wall_points, 20000u);
  for (const Position3& p : cloud.points) {
    EXPECT_LE(p.x(), kWallX + 1e-4);        // nothing behind (or on top of) the wall
    EXPECT_LE((p - o).norm(), 2.5 + 1e-4);  // nothing beyond range
    const auto px = cam.project(pose, p);   // nothing outside the field of view
    ASSERT_TRUE(px.has_value());
    EXPECT_GE(px->x(), -1e-3);
    EXPECT_LE(px->x(), 424 + 1e-3);
    EXPECT_GE(px->y(), -1e-3);
    EXPECT_LE(px->y(), 240 + 1e-3);
  }
}

TEST(RgbdCamera, RangeFieldOfViewAndNearField) {
  const auto w = wallWorld(false, false);
  RgbdCamera cam(w, std::make_shared<const TerrainScene>(*w), 1);
  const Pose2 pose{Position2(1.0, 2.0), 0.7};
  const perception::ColoredCloud cloud = cam.sense(pose, 0);
  const Position3 o = cam.origin(pose);
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::size_t expected = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 424; ++u)
      expected +=
          analyticHit(*w, o, yaw * cam.pixelDirection(u, v).cast<double>(), false).has_value();
  EXPECT_EQ(cloud.size(), expected);
  EXPECT_LT(cloud.size(), 424u * 240u);  // the top rows look beyond range
  double nearest = 1e9;
  for (const Position3& p : cloud.points) {
    EXPECT_LE((p - o).norm(), 2.5 + 1e-4);
    nearest = std::min(nearest, (p.head<2>() - pose.position).norm());
  }
  // The near field under the robot is out of view: the lowest ray is 25° + 29° below the horizon.
  EXPECT_NEAR(nearest, 0.30 / std::tan((25.0 + 29.0) * M_PI / 180.0), 0.03);
  // Rotating the robot by 180° makes it look the other way.
  const perception::ColoredCloud back = cam.sense(Pose2{pose.position, pose.yaw + M_PI}, 0);
  const Eigen::Vector2d fwd(std::cos(pose.yaw), std::sin(pose.yaw));
  for (const Position3& p : back.points) EXPECT_LT((p.head<2>() - pose.position).dot(fwd), 1e-9);
}

TEST(RgbdCamera, PixelRaysFollowThePinholeModelAndThePitch) {
  // Closed forms, independent of pixelDirection(): pixel centres at u + ½, v + ½, focal lengths
  // f_x = (W/2)/tan(hfov/2), f_y = (H/2)/tan(vfov/2) (RgbdCamera.hpp). Two rays through
  // normalized image points (x₁, y) and (x₂, y) meet at cos θ = (1 + x₁x₂ + y²) / (|·||·|).
  const auto w = wallWorld(false, false);
  RgbdCamera cam(w, std::make_shared<const TerrainScene>(*w), 1);
  const double W = 424, H = 240, deg = M_PI / 180;
  const double fx = (W / 2) / std::tan(87.0 / 2 * deg), fy = (H / 2) / std::tan(58.0 / 2 * deg);
  const auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  const auto closedForm = [](double x1, double y1, double x2, double y2) {
    const Eigen::Vector3d a(x1, y1, 1), b(x2, y2, 1);
    return std::acos(a.dot(b) / (a.norm() * b.norm()));
  };
  const auto dir = [&](int u, int v) { return cam.pixelDirection(u, v).cast<double>(); };
  // Horizontally across the image at row vc = H/2 (y = ½/f_y): from the first to the last
  // pixel centre, x = ∓(W/2 − ½)/f_x, nearly the full 87°.
  const int vc = 120, uc = 212;
  const double xe = (W / 2 - 0.5) / fx, ye = (H / 2 - 0.5) / fy;
  const double yc = 0.5 / fy, xc = 0.5 / fx;
  EXPECT_NEAR(angle(dir(0, vc), dir(423, vc)), closedForm(-xe, yc, xe, yc), 1e-6);
  EXPECT_NEAR(angle(dir(0, vc), dir(423, vc)), 87.0 * deg, 0.5 * deg);
  // Vertically at column uc = W/2.
  EXPECT_NEAR(angle(dir(uc, 0), dir(uc, 239)), closedForm(xc, -ye, xc, ye), 1e-6);
  EXPECT_NEAR(angle(dir(uc, 0), dir(uc, 239)), 58.0 * deg, 0.5 * deg);
  // A ray off the axis: pixel (0, 0) against the centre-right pixel (uc, vc).
  EXPECT_NEAR(angle(dir(0, 0), dir(uc, vc)), closedForm(-xe, -ye, xc, yc), 1e-6);
  // The optical axis is the mean of the four central pixels' rays (symmetric about it): level in
  // y, pitched 25° down; image right is the robot's −y, image top looks up.
  const Eigen::Vector3d axis =
      (dir(211, 119) + dir(212, 119) + dir(211, 120) + dir(212, 120)).normalized();
  EXPECT_NEAR(axis.x(), std::cos(25 * deg), 1e-6);
  EXPECT_NEAR(axis.y(), 0.0, 1e-6);
  EXPECT_NEAR(axis.z(), -std::sin(25 * deg), 1e-6);
  EXPECT_LT(dir(423, vc).y(), 0.0);
  EXPECT_GT(dir(0, vc).y(), 0.0);
  EXPECT_GT(dir(uc, 0).z(), dir(uc, 239).z());
  // The top row's ray (x_c, −y_e): in the pitched vertical plane at atan(y_e) above the axis,
  // so sin(depression) = sin(25° − atan y_e) · √(1 + y_e²) / √(1 + x_c² + y_e²) (3.9° up).
  EXPECT_NEAR(std::asin(-dir(uc, 0).z()),
              std::asin(std::sin(25 * deg - std::atan(ye)) * std::sqrt(1 + ye * ye) /
                        std::sqrt(1 + xc * xc + ye * ye)),
              1e-6);
}

TEST(RgbdCamera, SameSeedSameCloudAndDepthNoiseFollowsTheModel) {
  const auto w = wallWorld(true, false);
  auto scene = std::make_shared<const TerrainScene>(*w);
  RgbdCamera a(w, scene, 42), b(w, scene, 42), c(w, scene, 43);
  const Pose2 pose{Position2(1.0, 2.0), 0.0};
  const auto ca = a.sense(pose, 0), cb = b.sense(pose, 0), cc = c.sense(pose, 0);
  ASSERT_EQ(ca.size(), cb.size());
  bool all_equal = true, any_differs = false;
  for (std::size_t i = 0; i < ca.size(); ++i) {
    all_equal = all_equal && ca.points[i] == cb.points[i] && ca.colors[i] == cb.colors[i];
    any_differs = any_differs || (i < cc.size() && ca.points[i] != cc.points[i]);
  }
  EXPECT_TRUE(all_equal);
  EXPECT_TRUE(any_differs);
  // Noise is along the ray: each point stays on its ray; its depth error / σ_z(d) is ~N(0, 1).
  RgbdCamera exact_cam(wallWorld(false, false), scene, 1);  // same geometry
  const auto exact = exact_cam.sense(pose, 0);
  ASSERT_EQ(exact.size(), ca.size());
  const Position3 o = a.origin(pose);
  const Eigen::Vector3d axis(std::cos(25 * M_PI / 180), 0, -std::sin(25 * M_PI / 180));
  const DepthNoise n{0.000611, 0.003587, 0.3515};
  double sum = 0, sum2 = 0, beyond2 = 0, beyond3 = 0;
  for (std::size_t i = 0; i < ca.size(); ++i) {
    const Eigen::Vector3d de = exact.points[i] - o, dn = ca.points[i] - o;
    EXPECT_LT(de.normalized().cross(dn.normalized()).norm(), 1e-6);  // same ray
    const double depth = de.dot(axis), noisy = dn.dot(axis);
    const double zscore = (noisy - depth) / n.sigma(depth);
    sum += zscore;
    sum2 += zscore * zscore;
    beyond2 += std::abs(zscore) > 2;
    beyond3 += std::abs(zscore) > 3;
  }
  const double m = sum / ca.size(), sd = std::sqrt(sum2 / ca.size() - m * m);
  EXPECT_NEAR(m, 0.0, 0.02);
  EXPECT_NEAR(sd, 1.0, 0.02);
  // Gaussian tails: P(|z| > 2) = 4.55 %, P(|z| > 3) = 0.27 %.
  EXPECT_NEAR(beyond2 / ca.size(), 0.0455, 0.004);
  EXPECT_NEAR(beyond3 / ca.size(), 0.0027, 0.0008);
}

TEST(RgbdCamera, StrideCastsASubsetOfTheSamePixels) {
  const auto w = wallWorld(false);
  auto scene = std::make_shared<const TerrainScene>(*w);
  RgbdCamera full(w, scene, 1), third(w, scene, 1, 3);
  EXPECT_EQ(third.raysPerFrame(), 141u * 80u);  // u = 1, 4, …, 421; v = 1, 4, …, 238
  const Pose2 pose{Position2(0.5, 2.0), 0.0};
  const auto a = full.sense(pose, 0), b = third.sense(pose, 0);
  // Every strided point is the full camera's point of pixel (3i + 1, 3j + 1).
  const Position3 o = full.origin(pose);
  std::size_t k = 0;
  for (int v = 1; v < 240; v += 3)
    for (int u = 1; u < 424; u += 3) {
      const auto h = analyticHit(*w, o, full.pixelDirection(u, v).cast<double>(), true);
      if (!h) continue;
      ASSERT_LT(k, b.size());
      EXPECT_LT((b.points[k] - h->first).norm(), 2e-4);
      ++k;
    }
  EXPECT_EQ(k, b.size());
  EXPECT_LT(b.size() * 8, a.size());
  EXPECT_THROW(RgbdCamera(w, scene, 1, 0), InvalidConfig);
}

TEST(RgbdCamera, RejectsARingWorld) {
  const auto w = test::share(test::makeWorld(test::exampleSpec(SensorType::Ring), 10, 10, 0.1,
                                             [](const Position2&) { return 0.0; }));
  EXPECT_THROW(RgbdCamera(w, std::make_shared<const TerrainScene>(*w), 1), InvalidInput);
}

}  // namespace
}  // namespace travex::robot
