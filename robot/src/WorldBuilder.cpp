#include "travex/robot/WorldBuilder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::robot {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kDirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};

std::uint8_t u8(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

}  // namespace

World buildWorld(const mapping::ElevationGrid& grid, const TerrainRules& rules,
                 const WorldBuildOptions& options, WorldBuildReport* report) {
  const GridGeometry& g = grid.geometry();
  const int W = g.width, H = g.height;
  const double d = g.resolution;
  const Layer& z0 = grid.elevation();
  WorldBuildReport rep;
  rep.terrain_cells.assign(rules.rules.size(), 0);
  for (int i = 0; i < z0.size(); ++i) rep.cells_measured += std::isfinite(z0.data()[i]);
  if (rep.cells_measured == 0)
    throw InvalidInput(rules.source + ": the clouds left no measured cell to build a world from");
  auto colored = [&](const Layer& r, const Layer& gg, const Layer& b, int ix, int iy) {
    return std::isfinite(r(ix, iy)) && std::isfinite(gg(ix, iy)) && std::isfinite(b(ix, iy));
  };

  // 1. Bounded interpolation of holes from the measured cells only (see the header).
  Layer z = z0, cr = grid.colorR(), cg = grid.colorG(), cb = grid.colorB();
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      if (std::isfinite(z0(ix, iy))) continue;
      std::array<bool, 8> met{};
      double wz = 0, sz = 0, wc = 0, sr = 0, sg = 0, sb = 0;
      for (int k = 0; k < 8; ++k) {
        const double step = (kDirs[k][0] && kDirs[k][1]) ? std::sqrt(2.0) * d : d;
        // A ray leaves the grid within max(W, H) steps; the bound also keeps a huge
        // fill_distance from overflowing the int.
        const int steps = static_cast<int>(std::min(std::floor(options.fill_distance / step + 1e-9),
                                                    static_cast<double>(std::max(W, H))));
        for (int s = 1; s <= steps; ++s) {
          const int jx = ix + s * kDirs[k][0], jy = iy + s * kDirs[k][1];
          if (!g.contains(jx, jy)) break;
          if (!std::isfinite(z0(jx, jy))) continue;
          met[static_cast<std::size_t>(k)] = true;
          const double w = 1.0 / (s * step);
          wz += w;
          sz += w * z0(jx, jy);
          if (colored(grid.colorR(), grid.colorG(), grid.colorB(), jx, jy)) {
            wc += w;
            sr += w * grid.colorR()(jx, jy);
            sg += w * grid.colorG()(jx, jy);
            sb += w * grid.colorB()(jx, jy);
          }
          break;
        }
      }
      bool between = false;
      for (int k = 0; k < 4; ++k)
        between =
            between || (met[static_cast<std::size_t>(k)] && met[static_cast<std::size_t>(k + 4)]);
      if (!between) continue;
      z(ix, iy) = static_cast<float>(sz / wz);
      if (wc > 0) {
        cr(ix, iy) = static_cast<float>(sr / wc);
        cg(ix, iy) = static_cast<float>(sg / wc);
        cb(ix, iy) = static_cast<float>(sb / wc);
      }
      ++rep.cells_filled;
    }

  // 2. Descriptors ta(ν) of the filled surface (the rules may read them).
  mapping::ElevationGridLayers L;
  L.elevation = z;
  L.elevation_variance = g.makeLayer(static_cast<float>(grid.options().min_variance));
  L.color_r = cr;
  L.color_g = cg;
  L.color_b = cb;
  L.observations = g.makeLayer(1.0f);
  L.roughness = g.makeLayer(kNaN);
  L.passability = g.makeLayer(kNaN);
  for (auto& desc : L.descriptors) desc = g.makeLayer(kNaN);
  for (int i = 0; i < z.size(); ++i)
    if (!std::isfinite(z.data()[i])) {
      L.elevation_variance.data()[i] = kNaN;
      L.observations.data()[i] = 0.0f;
    }
  mapping::ElevationGrid described = mapping::ElevationGrid::fromLayers(g, grid.options(), L);
  described.updateDescriptors(options.hist_radius);

  // 3. Terrain per cell, colours, and the holes beyond the bound as obstacles.
  float zmax = -std::numeric_limits<float>::infinity();
  for (int i = 0; i < z.size(); ++i)
    if (std::isfinite(z.data()[i])) zmax = std::max(zmax, z.data()[i]);
  // The wall step must exceed the built world's own ρ_obstacle (its profile and parameters).
  Parameters p(parseProfile(rules.profile ? *rules.profile : "small"));
  p.applyYaml(rules.parameters, rules.source + " parameters");
  const double rho = std::max(options.obstacle_roughness, p.get("obstacle_roughness"));
  std::vector<Rgb8> colors(static_cast<std::size_t>(g.size()));
  IntLayer terrain(W, H);
  const std::size_t def = rules.defaultIndex();
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      const auto k = static_cast<std::size_t>(g.linear(ix, iy));
      std::size_t rule = def;
      if (!std::isfinite(z(ix, iy))) {
        z(ix, iy) = static_cast<float>(zmax + 2.0 * rho + (((ix + iy) & 1) ? 2.0 * rho : 0.0));
        colors[k] = kHoleColor;
        ++rep.cells_obstacle;
      } else {
        std::array<float, mapping::kDescriptorBins> desc{};
        for (int b = 0; b < mapping::kDescriptorBins; ++b)
          desc[static_cast<std::size_t>(b)] = described.descriptor(b)(ix, iy);
        const bool has = colored(cr, cg, cb, ix, iy);
        Rgb8 c = kColorlessColor;
        if (has)
          c = Rgb8{u8(cr(ix, iy)), u8(cg(ix, iy)), u8(cb(ix, iy))};
        else
          ++rep.cells_colorless;
        colors[k] = c;
        rule = rules.classify(has ? &c : nullptr, desc.data());
      }
      terrain(ix, iy) = rules.rules[rule].terrain.id;
      ++rep.terrain_cells[rule];
    }

  // 4. elevation.png units: 1 mm unless the range needs more than 16 bits.
  float zmin = std::numeric_limits<float>::infinity(), ztop = -zmin;
  for (int i = 0; i < z.size(); ++i) {
    zmin = std::min(zmin, z.data()[i]);
    ztop = std::max(ztop, z.data()[i]);
  }
  rep.elevation_offset = std::floor(static_cast<double>(zmin) * 1000.0) / 1000.0;
  rep.elevation_scale = 0.001;
  const double range = static_cast<double>(ztop) - rep.elevation_offset;
  if (range / rep.elevation_scale > 65535.0)
    rep.elevation_scale = std::ceil(range / 65535.0 * 1e4) / 1e4;
  for (int i = 0; i < z.size(); ++i) {
    const double units =
        std::round((static_cast<double>(z.data()[i]) - rep.elevation_offset) / rep.elevation_scale);
    z.data()[i] = static_cast<float>(rep.elevation_offset + units * rep.elevation_scale);
  }

  WorldSpec s;
  s.name = rules.name ? *rules.name : options.name;
  s.resolution = d;
  s.origin = g.origin;
  s.elevation_scale = rep.elevation_scale;
  s.elevation_offset = rep.elevation_offset;
  s.gaits = rules.gaits;
  for (const auto& r : rules.rules) s.terrains.push_back(r.terrain);
  s.speed_noise = rules.speed_noise;
  s.robot = rules.robot;
  s.profile = rules.profile ? *rules.profile : "small";
  s.parameters = rules.parameters;
  // Always recorded, zeros for an unshifted frame (as `travex map` records its local_origin), so
  // a world says which frame it is in rather than leaving readers to assume one.
  s.extra = YAML::Node(YAML::NodeType::Map);
  YAML::Node lo(YAML::NodeType::Sequence);
  for (int k = 0; k < 3; ++k) lo.push_back(options.local_origin[k]);
  s.extra["local_origin"] = lo;
  try {
    World w = World::create(std::move(s), std::move(colors), std::move(z), std::move(terrain),
                            rules.source);
    if (report) *report = rep;
    return w;
  } catch (const NoValidRobotPosition&) {
    // A world without room for the robot is the clouds' doing (too sparse for the cell size, or
    // holes wider than the filling's reach), not the rules file's: say what was built.
    throw InvalidInput(
        "the world built with " + rules.source + " has no valid robot position: of " +
        std::to_string(g.size()) + " cells, " + std::to_string(rep.cells_measured) + " measured, " +
        std::to_string(rep.cells_filled) + " filled, " + std::to_string(rep.cells_obstacle) +
        " holes made obstacles (footprint " + formatNumber(rules.robot.footprint_radius, 12) +
        " m); try a --resolution near the "
        "points' spacing or a larger --fill-distance");
  }
}

}  // namespace travex::robot
