#pragma once
// Header-only helpers for the scenario generators: paint terrain patches (id, textured colour,
// elevation) onto a grid, then hand the layers to travex::robot::World::create. Deterministic for
// a seed (travex::makeRng). Coordinates are map-frame metres; layers are (ix, iy), iy = 0 at the
// bottom, as everywhere in travex.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iostream>
#include <queue>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Random.hpp"
#include "travex/robot/World.hpp"

namespace travex::datasets {

/// What a patch is made of.
struct Material {
  int terrain = 0;             ///< terrain id
  Rgb8 color;                  ///< mean colour
  double pixel_noise = 6.0;    ///< per-pixel, per-channel colour std (0–255 scale)
  double texture_noise = 8.0;  ///< low-frequency brightness std (0–255 scale)
  double elevation = 0.0;      ///< [m] surface height of the patch
};

class Painter {
 public:
  Painter(double resolution, int width, int height, std::uint64_t seed)
      : rng_(makeRng(seed, "painter")) {
    g_.resolution = resolution;
    g_.width = width;
    g_.height = height;
    color_.assign(static_cast<std::size_t>(width) * height, Rgb8{});
    elevation_ = g_.makeLayer(0.0f);
    terrain_ = IntLayer::Zero(width, height);
    // Low-frequency texture: value noise on a 0.3 m lattice, bilinearly interpolated.
    const double cell = 0.3;
    lw_ = static_cast<int>(std::ceil(g_.sizeX() / cell)) + 2;
    lh_ = static_cast<int>(std::ceil(g_.sizeY() / cell)) + 2;
    lattice_.resize(static_cast<std::size_t>(lw_) * lh_);
    for (double& v : lattice_) v = standardNormal(rng_);
    lattice_cell_ = cell;
  }

  [[nodiscard]] const GridGeometry& geometry() const { return g_; }

  /// Paints every cell whose centre satisfies `inside`.
  void fill(const Material& m, const std::function<bool(const Position2&)>& inside) {
    for (int iy = 0; iy < g_.height; ++iy)
      for (int ix = 0; ix < g_.width; ++ix) {
        const Position2 p = g_.center(ix, iy);
        if (inside(p)) paint(ix, iy, m);
      }
  }
  void fillAll(const Material& m) {
    fill(m, [](const Position2&) { return true; });
  }
  /// Axis-aligned rectangle [x0, x1) × [y0, y1) (cell centres).
  void rect(const Material& m, double x0, double y0, double x1, double y1) {
    fill(m, [=](const Position2& p) {
      return p.x() >= x0 && p.x() < x1 && p.y() >= y0 && p.y() < y1;
    });
  }
  /// Rectangle with rounded corners of radius `r` and an edge wobble of amplitude `wobble` [m]
  /// (a smooth function of the position, so edges look natural but stay deterministic).
  void blob(const Material& m, double x0, double y0, double x1, double y1, double r,
            double wobble) {
    const double phase = 6.283 * uniform01(rng_);
    fill(m, [=](const Position2& p) {
      const double w = wobble *
                       (std::sin(3.1 * p.x() + 2.3 * p.y() + phase) +
                        0.5 * std::sin(7.3 * p.y() - 5.1 * p.x() + 2 * phase)) /
                       1.5;
      const double qx = std::max({x0 + r - p.x(), p.x() - (x1 - r), 0.0});
      const double qy = std::max({y0 + r - p.y(), p.y() - (y1 - r), 0.0});
      return std::hypot(qx, qy) <= r + w && p.x() >= x0 - std::abs(wobble) &&
             p.x() < x1 + std::abs(wobble) && p.y() >= y0 - std::abs(wobble) &&
             p.y() < y1 + std::abs(wobble);
    });
  }
  /// A straight band of width `w` [m] from a to b.
  void line(const Material& m, const Position2& a, const Position2& b, double w) {
    const Position2 d = b - a;
    const double len2 = d.squaredNorm();
    fill(m, [=](const Position2& p) {
      const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
      return (p - (a + t * d)).norm() <= 0.5 * w;
    });
  }

  /// The world with these layers. @throws InvalidInput (World::create's validation).
  [[nodiscard]] robot::World build(robot::WorldSpec spec) const {
    spec.resolution = g_.resolution;
    spec.origin = g_.origin;
    const std::string source = spec.name;
    return robot::World::create(std::move(spec), color_, elevation_, terrain_, source);
  }

 private:
  void paint(int ix, int iy, const Material& m) {
    const Position2 p = g_.center(ix, iy);
    const double tex = m.texture_noise * textureAt(p);
    auto channel = [&](std::uint8_t base) {
      const double v = base + tex + m.pixel_noise * standardNormal(rng_);
      return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    };
    color_[static_cast<std::size_t>(g_.linear(ix, iy))] =
        Rgb8{channel(m.color.r), channel(m.color.g), channel(m.color.b)};
    elevation_(ix, iy) = static_cast<float>(m.elevation);
    terrain_(ix, iy) = m.terrain;
  }
  double textureAt(const Position2& p) const {
    const double u = (p.x() - g_.origin.x()) / lattice_cell_,
                 v = (p.y() - g_.origin.y()) / lattice_cell_;
    const int i = static_cast<int>(u), j = static_cast<int>(v);
    const double fu = u - i, fv = v - j;
    auto at = [&](int a, int b) { return lattice_[static_cast<std::size_t>(b) * lw_ + a]; };
    return (1 - fu) * (1 - fv) * at(i, j) + fu * (1 - fv) * at(i + 1, j) +
           (1 - fu) * fv * at(i, j + 1) + fu * fv * at(i + 1, j + 1);
  }

  GridGeometry g_;
  Rng rng_;
  std::vector<Rgb8> color_;
  Layer elevation_;
  IntLayer terrain_;
  std::vector<double> lattice_;
  int lw_ = 0, lh_ = 0;
  double lattice_cell_ = 0.3;
};

/// The small scenario's robot (paper Table 2 gaits, r_robot = 0.25 m) with the RealSense D435-like
/// pinhole camera of world-format.md's example at `width` × `height` pixels, the world's speed
/// noise and the small profile: shared by `tiny` and `courtyard-small`.
inline void smallHexapod(robot::WorldSpec& s, int width, int height) {
  s.gaits = {{"fast", 0.05, 1.10, 0.04, 0.5}, {"tall", 0.0125, 2.90, 0.07, 0.2}};
  s.speed_noise = 0.05;
  s.robot.footprint_radius = 0.25;
  robot::SensorSpec& cam = s.robot.sensor;
  cam.type = robot::SensorType::Pinhole;
  cam.range = 2.5;
  cam.rate_hz = 5;
  cam.mount_height = 0.30;
  cam.hfov_deg = 87;
  cam.vfov_deg = 58;
  cam.width = width;
  cam.height = height;
  cam.pitch_deg = 25;
  cam.depth_noise = robot::DepthNoise{0.000611, 0.003587, 0.3515};
  s.profile = "small";
}

/// Centre of the cell containing p (tour points sit on cell centres, never on cell edges).
inline Position2 snap(const GridGeometry& g, const Position2& p) { return g.center(g.cellOf(p)); }

/// `count` cell centres drawn uniformly (seeded) among the valid robot positions inside `bounds`
/// that are 8-connected to `from` through valid positions, at least `min_separation` apart.
inline std::vector<Position2> randomReachablePoints(const robot::World& w, const Position2& from,
                                                    const robot::Bounds& bounds, int count,
                                                    double min_separation, std::uint64_t seed) {
  const GridGeometry& g = w.geometry();
  const Layer& valid = w.validPositions();
  std::vector<char> seen(static_cast<std::size_t>(g.size()), 0);
  std::vector<int> reachable;
  std::queue<CellIndex> q;
  const CellIndex s = g.cellOf(from);
  q.push(s);
  seen[static_cast<std::size_t>(g.linear(s))] = 1;
  while (!q.empty()) {
    const CellIndex c = q.front();
    q.pop();
    if (bounds.contains(g.center(c))) reachable.push_back(g.linear(c));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const CellIndex n(c.x() + dx, c.y() + dy);
        if (!g.contains(n) || valid(n.x(), n.y()) < 0.5f) continue;
        auto& f = seen[static_cast<std::size_t>(g.linear(n))];
        if (f) continue;
        f = 1;
        q.push(n);
      }
  }
  std::sort(reachable.begin(), reachable.end());
  Rng rng = makeRng(seed, "tour-points");
  std::vector<Position2> out;
  for (int attempt = 0; attempt < 100000 && static_cast<int>(out.size()) < count; ++attempt) {
    const Position2 p = g.center(g.fromLinear(reachable[uniformIndex(rng, reachable.size())]));
    bool ok = true;
    for (const Position2& o : out) ok = ok && (o - p).norm() >= min_separation;
    if (ok) out.push_back(p);
  }
  return out;
}

/// Saves the world to DIR/<name>/ and the previews beside it (DIR/<name>.preview-*.png), then
/// loads it back as a check. @return 0, or 2 after printing the error.
inline int saveWorld(const robot::World& w, const std::filesystem::path& dir) {
  const std::filesystem::path folder = dir / w.name();
  w.save(folder);
  w.writeColorPreview(dir / (w.name() + ".preview-color.png"));
  w.writeTraversabilityPreview(dir / (w.name() + ".preview-traversability.png"));
  const robot::World back = robot::World::load(folder);
  std::cout << folder.string() << ": " << back.geometry().width << "x" << back.geometry().height
            << " cells, " << back.terrains().size() << " terrains, " << back.tours().size()
            << " tours; run validate_world.py on it\n";
  return 0;
}

/// Common main(): `gen_X OUT_DIR` writes OUT_DIR/<name>/ and its previews.
inline int generatorMain(int argc, char** argv, const std::function<robot::World()>& make) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " OUT_DIR   (writes OUT_DIR/<world>/ and previews)\n";
    return 2;
  }
  try {
    const robot::World w = make();
    return saveWorld(w, argv[1]);
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n";
    return 2;
  }
}

}  // namespace travex::datasets
