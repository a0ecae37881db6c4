#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

#include "TestWorlds.hpp"
#include "travex/core/Random.hpp"
#include "travex/robot/Terrain.hpp"

namespace travex::robot {
namespace {

/// 2 m × 2 m at 0.05 m: ground at 0.1 m, a 0.5 m high wall at x ∈ [1.0, 1.2).
World wallWorld() {
  return test::makeWorld(test::exampleSpec(), 40, 40, 0.05, [](const Position2& p) {
    return (p.x() > 1.0 && p.x() < 1.2) ? 0.5 : 0.1;
  });
}

TEST(TerrainScene, HitsTopSquaresAndVerticalFacesAtTheRightDistance) {
  const World w = wallWorld();
  const TerrainScene scene(w);
  // Merged: three flat rectangles (ground, wall top, ground) and two runs of wall faces.
  EXPECT_EQ(scene.triangleCount(), 2u * 5);
  std::vector<RayHit> hits;
  // Straight down onto the ground at (0.51, 0.73): 1.0 m below the origin at z = 1.1.
  scene.intersect(Position3(0.51, 0.73, 1.1), {Eigen::Vector3f(0, 0, -1)}, {10.0f}, hits);
  ASSERT_TRUE(hits[0].hit());
  EXPECT_NEAR(hits[0].distance, 1.0, 1e-5);
  EXPECT_EQ(hits[0].cell, w.geometry().linear(10, 14));
  // Horizontally at z = 0.3 towards +x: the wall's face at x = 1.0, owned by the wall cell.
  scene.intersect(Position3(0.2, 0.5, 0.3), {Eigen::Vector3f(1, 0, 0)}, {10.0f}, hits);
  ASSERT_TRUE(hits[0].hit());
  EXPECT_NEAR(hits[0].distance, 0.8, 1e-5);
  EXPECT_EQ(hits[0].cell, w.geometry().linear(20, 10));
  // Above the wall: leaves the images and never comes back.
  scene.intersect(Position3(0.2, 0.5, 0.6), {Eigen::Vector3f(1, 0, 0)}, {100.0f}, hits);
  EXPECT_FALSE(hits[0].hit());
  // Beyond max_distance: no hit.
  scene.intersect(Position3(0.51, 0.73, 1.1), {Eigen::Vector3f(0, 0, -1)}, {0.9f}, hits);
  EXPECT_FALSE(hits[0].hit());
}

/// Reference first hit on the per-pixel surface (world-format.md: flat squares joined by vertical
/// faces), by walking the cells along the ray's ground projection (2-D DDA). @return (t, cell).
std::optional<std::pair<double, int>> referenceHit(const World& w, const Position3& o,
                                                   const Eigen::Vector3d& d, double tmax) {
  const GridGeometry& g = w.geometry();
  const double res = g.resolution;
  CellIndex c = g.cellOf(o.head<2>());
  if (!g.contains(c)) return std::nullopt;
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  auto boundary = [&](double p, double dir, int cell, int step, double origin) {
    if (std::abs(dir) < 1e-15) return std::numeric_limits<double>::infinity();
    const double edge = origin + (cell + (step > 0 ? 1 : 0)) * res;
    return (edge - p) / dir;
  };
  double t_in = 0.0;
  while (t_in <= tmax) {
    const double zc = w.elevation()(c.x(), c.y());
    const double z_in = o.z() + t_in * d.z();
    if (z_in < zc) return std::make_pair(t_in, g.linear(c));  // a vertical face (or start below)
    const double tx = boundary(o.x(), d.x(), c.x(), sx, g.origin.x());
    const double ty = boundary(o.y(), d.y(), c.y(), sy, g.origin.y());
    const double t_out = std::min(tx, ty);
    if (d.z() < 0) {
      const double t_top = (zc - o.z()) / d.z();
      if (t_top <= std::min(t_out, tmax)) return std::make_pair(t_top, g.linear(c));
    }
    if (tx < ty)
      c.x() += sx;
    else
      c.y() += sy;
    if (!g.contains(c)) return std::nullopt;
    t_in = t_out;
  }
  return std::nullopt;
}

TEST(TerrainScene, MergedMeshMatchesThePerPixelSurface) {
  // Blocks of random heights (so that the mesh merges runs and rectangles) plus single spikes.
  Rng rng = makeRng(11, "terrain");
  std::vector<double> blocks(25);
  for (double& b : blocks) b = 0.05 * std::floor(6 * uniform01(rng));
  const World w = test::makeWorld(test::exampleSpec(), 50, 50, 0.05, [&](const Position2& p) {
    const int bx = std::min(4, static_cast<int>(p.x() / 0.5)),
              by = std::min(4, static_cast<int>(p.y() / 0.5));
    const double spike =
        (std::lround(p.x() / 0.05) * 7 + std::lround(p.y() / 0.05) * 3) % 29 == 0 ? 0.2 : 0.0;
    return blocks[static_cast<std::size_t>(5 * by + bx)] + spike;
  });
  const TerrainScene scene(w);
  EXPECT_LT(scene.triangleCount(), 2u * 50 * 50);  // merged
  std::vector<Eigen::Vector3f> dirs;
  for (int i = 0; i < 4000; ++i)
    dirs.push_back(Eigen::Vector3f(static_cast<float>(standardNormal(rng)),
                                   static_cast<float>(standardNormal(rng)),
                                   static_cast<float>(-0.4 * std::abs(standardNormal(rng))))
                       .normalized());
  int hits = 0, compared = 0;
  for (const Position3& o : {Position3(1.23, 1.31, 0.6), Position3(0.41, 2.07, 0.45)}) {
    std::vector<RayHit> got;
    scene.intersect(o, dirs, {2.0f}, got);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const auto ref = referenceHit(w, o, dirs[i].cast<double>(), 2.0);
      EXPECT_EQ(got[i].hit(), ref.has_value()) << i;
      if (!ref || !got[i].hit()) continue;
      ++hits;
      EXPECT_NEAR(got[i].distance, ref->first, 2e-5) << i;
      // The owning cell may differ only for hits within float precision of a cell edge.
      const Position3 p = o + ref->first * dirs[i].cast<double>();
      const double fx = std::abs(p.x() / 0.05 - std::round(p.x() / 0.05));
      const double fy = std::abs(p.y() / 0.05 - std::round(p.y() / 0.05));
      if (fx > 1e-3 && fy > 1e-3) {
        ++compared;
        EXPECT_EQ(got[i].cell, ref->second) << i;
      }
    }
  }
  EXPECT_GT(hits, 3000);
  EXPECT_GT(compared, 1500);
}

TEST(TerrainScene, CastModesAgree) {
  const World w = wallWorld();
  const TerrainScene scene(w);
  Rng rng = makeRng(3, "dirs");
  std::vector<Eigen::Vector3f> dirs;
  for (int i = 0; i < 1001; ++i) {  // not a multiple of 16
    Eigen::Vector3f d(static_cast<float>(standardNormal(rng)),
                      static_cast<float>(standardNormal(rng)),
                      static_cast<float>(-std::abs(standardNormal(rng))));
    dirs.push_back(d.normalized());
  }
  const Position3 o(0.4, 1.0, 0.45);
  std::vector<RayHit> a, b, c;
  scene.intersect(o, dirs, {3.0f}, a, CastMode::Single);
  scene.intersect(o, dirs, {3.0f}, b, CastMode::Packet16);
  scene.intersect(o, dirs, {3.0f}, c, CastMode::Stream);
  int hit = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(a[i].cell, b[i].cell);
    EXPECT_EQ(a[i].cell, c[i].cell);
    if (a[i].hit()) {
      ++hit;
      EXPECT_FLOAT_EQ(a[i].distance, b[i].distance);
      EXPECT_FLOAT_EQ(a[i].distance, c[i].distance);
    }
  }
  EXPECT_GT(hit, 300);
  std::vector<std::uint8_t> oa, ob, oc;
  std::vector<float> dist(dirs.size());
  for (std::size_t i = 0; i < dirs.size(); ++i) dist[i] = 0.2f + 0.002f * static_cast<float>(i);
  scene.occluded(o, dirs, dist, oa, CastMode::Single);
  scene.occluded(o, dirs, dist, ob, CastMode::Packet16);
  scene.occluded(o, dirs, dist, oc, CastMode::Stream);
  EXPECT_EQ(oa, ob);
  EXPECT_EQ(oa, oc);
  // Occlusion agrees with intersection: blocked exactly when the first hit is closer.
  scene.intersect(o, dirs, dist, a, CastMode::Single);
  for (std::size_t i = 0; i < dirs.size(); ++i) EXPECT_EQ(oa[i] == 1, a[i].hit());
}

TEST(TerrainScene, OcclusionBehindTheWall) {
  const World w = wallWorld();
  const TerrainScene scene(w);
  const Position3 o(0.5, 1.0, 0.4);
  auto segment = [&](const Position3& p) {
    const Eigen::Vector3d d = p - o;
    std::vector<std::uint8_t> blocked;
    scene.occluded(o, {d.normalized().cast<float>()}, {static_cast<float>(d.norm() - 1e-3)},
                   blocked);
    return blocked[0] == 1;
  };
  EXPECT_FALSE(segment(Position3(0.9, 1.0, 0.1)));  // ground in front of the wall
  EXPECT_TRUE(segment(Position3(1.5, 1.0, 0.1)));   // ground behind it
  // The top of a wall taller than the sensor is hidden behind the wall's own face.
  EXPECT_TRUE(segment(Position3(1.1, 1.0, 0.5)));
  // Seen from above (a sensor at 0.9 m) it is visible.
  const Position3 high(0.5, 1.0, 0.9);
  const Eigen::Vector3d d = Position3(1.1, 1.0, 0.5) - high;
  std::vector<std::uint8_t> blocked;
  scene.occluded(high, {d.normalized().cast<float>()}, {static_cast<float>(d.norm() - 1e-3)},
                 blocked);
  EXPECT_EQ(blocked[0], 0);
}

}  // namespace
}  // namespace travex::robot
