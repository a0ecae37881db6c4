#pragma once
// In-memory worlds for the robot tests: analytic layouts (a plane, a wall, a step) built through
// World::create, so each test knows the exact ground truth.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "travex/robot/World.hpp"

namespace travex::robot::test {

inline std::string worldDir(const std::string& name) {
  return std::string(TRAVEX_SOURCE_DIR) + "/datasets/worlds/" + name;
}

/// The spec of world-format.md's example (Table 2 gaits, 2 terrains: 0 pavement, 1 turf).
inline WorldSpec exampleSpec(SensorType sensor = SensorType::Pinhole) {
  WorldSpec s;
  s.name = "test";
  s.gaits = {{"fast", 0.05, 1.10, 0.04, 0.5}, {"tall", 0.0125, 2.90, 0.07, 0.2}};
  s.terrains = {{0, "pavement", {1.0, 1.0}}, {1, "turf", {0.03, 0.80}}};
  s.speed_noise = 0.0;
  s.robot.footprint_radius = 0.25;
  s.robot.sensor.type = sensor;
  s.robot.sensor.range = 2.5;
  s.robot.sensor.rate_hz = 5;
  s.robot.sensor.mount_height = 0.30;
  if (sensor == SensorType::Ring) s.robot.sensor.range = 3.0;
  return s;
}

using ElevationFn = std::function<double(const Position2&)>;
using TerrainFn = std::function<int(const Position2&)>;
using ColorFn = std::function<Rgb8(int ix, int iy)>;

/// A world of W × H cells of size res with origin (0, 0).
inline World makeWorld(WorldSpec spec, int W, int H, double res, const ElevationFn& z,
                       const TerrainFn& terrain = {}, const ColorFn& color = {}) {
  spec.resolution = res;
  spec.origin = Position2::Zero();
  GridGeometry g;
  g.resolution = res;
  g.width = W;
  g.height = H;
  Layer e = g.makeLayer(0.0f);
  IntLayer t = IntLayer::Zero(W, H);
  std::vector<Rgb8> c(static_cast<std::size_t>(W) * H);
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      const Position2 p = g.center(ix, iy);
      e(ix, iy) = static_cast<float>(z(p));
      if (terrain) t(ix, iy) = terrain(p);
      c[static_cast<std::size_t>(g.linear(ix, iy))] =
          color ? color(ix, iy)
                : Rgb8{static_cast<std::uint8_t>(ix % 256), static_cast<std::uint8_t>(iy % 256),
                       static_cast<std::uint8_t>((ix * 7 + iy * 13) % 256)};
    }
  return World::create(std::move(spec), std::move(c), std::move(e), std::move(t), "test-world");
}

inline std::shared_ptr<const World> share(World w) {
  return std::make_shared<const World>(std::move(w));
}

/// datasets/worlds/tiny, or nullptr when it is missing (the caller skips).
inline std::shared_ptr<const World> tinyWorld() {
  const std::string dir = worldDir("tiny");
  if (!std::filesystem::exists(dir + "/world.yaml")) return nullptr;
  return share(World::load(dir));
}

/// The parameters a CLI run on `w` gets without flags: its profile, the values its own keys
/// imply, then its `parameters:` node (cli.md precedence).
inline Parameters worldParameters(const World& w) {
  Parameters p(w.profile());
  for (const auto& [name, value] : w.impliedParameters()) p.set(name, value, "world");
  p.applyYaml(w.parameters(), "world parameters");
  return p;
}

}  // namespace travex::robot::test
