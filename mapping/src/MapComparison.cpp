#include "travex/mapping/MapComparison.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/mapping/Legend.hpp"
#include "travex/mapping/Render.hpp"

namespace travex::mapping {

namespace fs = std::filesystem;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool hasColor(const Layer& r, const Layer& g, const Layer& b) {
  return r.size() > 0 && g.size() > 0 && b.size() > 0;
}

/// [m] bounding box of the finite cells of `layer` on `g` (empty box when none).
Eigen::AlignedBox2d knownBox(const Layer& layer, const GridGeometry& g) {
  Eigen::AlignedBox2d box;  // empty
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (std::isfinite(layer(ix, iy))) {
        box.extend(
            Eigen::Vector2d(g.origin.x() + ix * g.resolution, g.origin.y() + iy * g.resolution));
        box.extend(Eigen::Vector2d(g.origin.x() + (ix + 1) * g.resolution,
                                   g.origin.y() + (iy + 1) * g.resolution));
      }
  return box;
}

std::string describe(const Eigen::AlignedBox2d& b) {
  return "x " + formatNumber(b.min().x()) + "…" + formatNumber(b.max().x()) + ", y " +
         formatNumber(b.min().y()) + "…" + formatNumber(b.max().y());
}

/// Eqs. 7–9 on a layer with unknown cells: 1 where the step to a known 8-neighbour exceeds
/// ρ_obstacle, 0 for other known cells, NaN for unknown cells.
Layer obstacleMask(const Layer& z, double rho) {
  const int w = static_cast<int>(z.rows()), h = static_cast<int>(z.cols());
  Layer o = Layer::Constant(w, h, kNaN);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const float v = z(ix, iy);
      if (!std::isfinite(v)) continue;
      bool obstacle = false;
      for (int dy = -1; dy <= 1 && !obstacle; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= w || jy >= h) continue;
          const float u = z(jx, jy);
          if (std::isfinite(u) && std::abs(static_cast<double>(u) - v) > rho) {
            obstacle = true;
            break;
          }
        }
      o(ix, iy) = obstacle ? 1.0f : 0.0f;
    }
  return o;
}

/// `layer` of grid `from` placed on `to` (same resolution, `to` offset by whole cells).
Layer pad(const Layer& layer, const GridGeometry& from, const GridGeometry& to) {
  if (layer.size() == 0) return Layer();
  Layer out = to.makeLayer(kNaN);
  const int ox = static_cast<int>(std::lround((from.origin.x() - to.origin.x()) / to.resolution));
  const int oy = static_cast<int>(std::lround((from.origin.y() - to.origin.y()) / to.resolution));
  for (int iy = 0; iy < from.height; ++iy)
    for (int ix = 0; ix < from.width; ++ix) out(ix + ox, iy + oy) = layer(ix, iy);
  return out;
}

bool sameResolution(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }

cv::Vec3b unknownAt(int r, int c) {
  const Rgb8 u = ((r + c) & 1) ? kUnknownB : kUnknownA;
  return cv::Vec3b(u.b, u.g, u.r);
}

/// An image of `g` (row 0 = top) from fill(ix, iy, bgr) → false for "draw unknown".
template <typename Fill>
cv::Mat paint(const GridGeometry& g, Fill&& fill) {
  cv::Mat img(g.height, g.width, CV_8UC3);
  for (int r = 0; r < g.height; ++r) {
    const int iy = g.height - 1 - r;
    auto* row = img.ptr<cv::Vec3b>(r);
    for (int ix = 0; ix < g.width; ++ix) {
      cv::Vec3b c;
      row[ix] = fill(ix, iy, c) ? c : unknownAt(r, ix);
    }
  }
  return img;
}

}  // namespace

const char* resamplingName(Resampling r) { return r == Resampling::Mean ? "mean" : "nearest"; }

MapLayers MapLayers::fromGrid(const ElevationGrid& grid) {
  MapLayers m;
  m.geometry = grid.geometry();
  m.elevation = grid.elevation();
  m.color_r = grid.colorR();
  m.color_g = grid.colorG();
  m.color_b = grid.colorB();
  m.passability = grid.passability();
  return m;
}

MapLayers MapLayers::fromLoaded(const LoadedGrid& grid) {
  MapLayers m;
  m.geometry = grid.geometry;
  m.elevation = grid.layer("elevation");
  if (grid.has("color_r") && grid.has("color_g") && grid.has("color_b")) {
    m.color_r = grid.layer("color_r");
    m.color_g = grid.layer("color_g");
    m.color_b = grid.layer("color_b");
  }
  if (grid.has("passability")) m.passability = grid.layer("passability");
  return m;
}

std::optional<double> PassabilityConfusion::precision() const {
  if (tp + fp == 0) return std::nullopt;
  return static_cast<double>(tp) / static_cast<double>(tp + fp);
}

std::optional<double> PassabilityConfusion::recall() const {
  if (tp + fn == 0) return std::nullopt;
  return static_cast<double>(tp) / static_cast<double>(tp + fn);
}

ReferenceLayers resampleReference(const ReferenceLayers& ref, const GridGeometry& target,
                                  Resampling* used) {
  const GridGeometry& g = ref.geometry;
  const bool color = hasColor(ref.color_r, ref.color_g, ref.color_b);
  const bool pass = ref.passability.size() > 0;
  ReferenceLayers out;
  out.name = ref.name;
  out.geometry = target;
  out.footprint_box = ref.footprint_box;
  out.elevation = target.makeLayer(kNaN);
  if (color) {
    out.color_r = target.makeLayer(kNaN);
    out.color_g = target.makeLayer(kNaN);
    out.color_b = target.makeLayer(kNaN);
  }
  if (pass) out.passability = target.makeLayer(kNaN);

  const bool mean =
      target.resolution > g.resolution && !sameResolution(target.resolution, g.resolution);
  if (used) *used = mean ? Resampling::Mean : Resampling::Nearest;
  if (!mean) {
    // Nearest: the reference cell containing each target cell's centre.
    for (int iy = 0; iy < target.height; ++iy)
      for (int ix = 0; ix < target.width; ++ix) {
        const auto c = g.cellAt(target.center(ix, iy));
        if (!c) continue;
        const int sx = c->x(), sy = c->y();
        out.elevation(ix, iy) = ref.elevation(sx, sy);
        if (color) {
          out.color_r(ix, iy) = ref.color_r(sx, sy);
          out.color_g(ix, iy) = ref.color_g(sx, sy);
          out.color_b(ix, iy) = ref.color_b(sx, sy);
        }
        if (pass) out.passability(ix, iy) = ref.passability(sx, sy);
      }
    return out;
  }
  // Mean: every reference cell goes to the target cell containing its centre. A target cell is
  // known when any of its reference cells is; passable only if all its known ones are.
  const int n = target.size();
  std::vector<double> sz(n, 0.0), sr(n, 0.0), sg(n, 0.0), sb(n, 0.0);
  std::vector<int> nz(n, 0), nc(n, 0);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const auto c = target.cellAt(g.center(ix, iy));
      if (!c) continue;
      const int k = target.linear(*c);
      const float z = ref.elevation(ix, iy);
      if (std::isfinite(z)) {
        sz[k] += z;
        ++nz[k];
      }
      if (color && std::isfinite(ref.color_r(ix, iy)) && std::isfinite(ref.color_g(ix, iy)) &&
          std::isfinite(ref.color_b(ix, iy))) {
        sr[k] += ref.color_r(ix, iy);
        sg[k] += ref.color_g(ix, iy);
        sb[k] += ref.color_b(ix, iy);
        ++nc[k];
      }
      if (pass && std::isfinite(ref.passability(ix, iy))) {
        float& p = out.passability.data()[k];
        p = std::isfinite(p) ? std::min(p, ref.passability(ix, iy)) : ref.passability(ix, iy);
      }
    }
  for (int k = 0; k < n; ++k) {
    if (nz[k]) out.elevation.data()[k] = static_cast<float>(sz[k] / nz[k]);
    if (color && nc[k]) {
      out.color_r.data()[k] = static_cast<float>(sr[k] / nc[k]);
      out.color_g.data()[k] = static_cast<float>(sg[k] / nc[k]);
      out.color_b.data()[k] = static_cast<float>(sb[k] / nc[k]);
    }
  }
  return out;
}

MapComparison compareMaps(const MapLayers& map, const ReferenceLayers& ref,
                          const ComparisonOptions& options) {
  const GridGeometry& mg = map.geometry;
  auto sized = [](const Layer& l, const GridGeometry& g) {
    return l.size() == 0 || (l.rows() == g.width && l.cols() == g.height);
  };
  if (!sized(map.elevation, mg) || map.elevation.size() == 0 || !sized(map.color_r, mg) ||
      !sized(map.color_g, mg) || !sized(map.color_b, mg) || !sized(map.passability, mg))
    throw InvalidInput("map: a layer does not have the grid's size");
  if (!sized(ref.elevation, ref.geometry) || ref.elevation.size() == 0 ||
      !sized(ref.color_r, ref.geometry) || !sized(ref.color_g, ref.geometry) ||
      !sized(ref.color_b, ref.geometry) || !sized(ref.passability, ref.geometry))
    throw InvalidInput(ref.name + ": a reference layer does not have the grid's size");

  // 1. Extents: the known parts of both must overlap before anything is resampled.
  const Eigen::AlignedBox2d map_box = knownBox(map.elevation, mg);
  const Eigen::AlignedBox2d ref_box = knownBox(ref.elevation, ref.geometry);
  if (map_box.isEmpty()) throw InvalidInput("map: it has no known cell, nothing to evaluate");
  if (ref_box.isEmpty()) throw InvalidInput(ref.name + ": the reference has no known cell");
  const Eigen::AlignedBox2d both = map_box.intersection(ref_box);
  if (both.isEmpty() || both.volume() <= 0.0)
    throw InvalidInput("map and reference " + ref.name +
                       " do not overlap: the map's known cells span " + describe(map_box) +
                       ", the reference's " + describe(ref_box) + " [m]");

  // 2. The comparison grid: the map's grid grown on its own cell lattice over the reference.
  const double d = mg.resolution;
  const double kx0 = std::min(0.0, std::floor((ref_box.min().x() - mg.origin.x()) / d + 1e-9));
  const double ky0 = std::min(0.0, std::floor((ref_box.min().y() - mg.origin.y()) / d + 1e-9));
  const double kx1 =
      std::max<double>(mg.width, std::ceil((ref_box.max().x() - mg.origin.x()) / d - 1e-9));
  const double ky1 =
      std::max<double>(mg.height, std::ceil((ref_box.max().y() - mg.origin.y()) / d - 1e-9));
  if ((kx1 - kx0) * (ky1 - ky0) > options.max_cells)
    throw InvalidInput(ref.name + ": comparing needs a grid of " + formatNumber(kx1 - kx0) + " x " +
                       formatNumber(ky1 - ky0) + " cells at the map's " + formatNumber(d) +
                       " m, more than the limit of " + formatNumber(options.max_cells));
  MapComparison c;
  c.map_geometry = mg;
  c.reference_resolution = ref.geometry.resolution;
  GridGeometry& G = c.geometry;
  G.resolution = d;
  G.origin = mg.origin + d * Position2(kx0, ky0);
  G.width = static_cast<int>(kx1 - kx0);
  G.height = static_cast<int>(ky1 - ky0);

  const Layer mz = pad(map.elevation, mg, G);
  const bool map_color = hasColor(map.color_r, map.color_g, map.color_b);
  const Layer mr = pad(map.color_r, mg, G), mgr = pad(map.color_g, mg, G),
              mb = pad(map.color_b, mg, G);
  const Layer mp = map.passability.size() ? pad(map.passability, mg, G)
                                          : obstacleMask(mz, options.obstacle_roughness);
  const bool map_pass_is_obstacle = map.passability.size() == 0;  // mp then holds obstacles

  // 3. The reference at the comparison cells, and its obstacle cells: a step above ρ_obstacle at
  // the map's resolution, or (mean resampling) any obstacle cell of the reference's own grid.
  const ReferenceLayers R = resampleReference(ref, G, &c.resampling);
  Layer obstacle = obstacleMask(R.elevation, options.obstacle_roughness);
  if (c.resampling == Resampling::Mean) {
    ReferenceLayers fine;
    fine.geometry = ref.geometry;
    fine.elevation = ref.elevation;
    const Layer o = obstacleMask(ref.elevation, options.obstacle_roughness);
    fine.passability = 1.0f - o;  // NaN stays NaN
    const ReferenceLayers coarse = resampleReference(fine, G);
    for (int i = 0; i < obstacle.size(); ++i)
      if (coarse.passability.data()[i] == 0.0f) obstacle.data()[i] = 1.0f;
  }
  const bool ref_color = hasColor(R.color_r, R.color_g, R.color_b);

  // 4. Per cell.
  c.elevation_error = G.makeLayer(kNaN);
  c.passability_agreement = G.makeLayer(kNaN);
  c.unknown = G.makeLayer(kNaN);
  c.reference_elevation = R.elevation;
  std::vector<double> errors;
  double color_sum = 0.0;
  for (int iy = 0; iy < G.height; ++iy)
    for (int ix = 0; ix < G.width; ++ix) {
      const float zr = R.elevation(ix, iy), zm = mz(ix, iy);
      const bool ref_known = std::isfinite(zr), map_known = std::isfinite(zm);
      bool in_footprint = ref_known;
      if (ref.footprint_box)
        in_footprint = ref_known && ref.footprint_box->contains(G.center(ix, iy));
      if (in_footprint) {
        ++c.footprint_cells;
        c.covered_cells += map_known;
        c.unknown(ix, iy) = map_known ? 0.0f : 1.0f;
      }
      if (!(ref_known && map_known)) continue;
      ++c.overlap_cells;
      const bool ref_obstacle = obstacle(ix, iy) == 1.0f;
      if (ref_obstacle) {
        ++c.obstacle_cells;
      } else {
        const double e = static_cast<double>(zm) - zr;
        errors.push_back(e);
        c.elevation_error(ix, iy) = static_cast<float>(e);
      }
      // Passability: truth from the reference (given, else its geometry); map from its layer.
      const float tp = R.passability.size() ? R.passability(ix, iy) : 1.0f - obstacle(ix, iy);
      float pm = mp(ix, iy);
      if (map_pass_is_obstacle && std::isfinite(pm)) pm = 1.0f - pm;
      if (std::isfinite(tp) && std::isfinite(pm)) {
        const bool truth = tp >= 0.5f, said = pm >= 0.5f;
        int code;
        if (truth && said) {
          ++c.passability.tp;
          code = kAgreePassable;
        } else if (!truth && !said) {
          ++c.passability.tn;
          code = kAgreeObstacle;
        } else if (said) {
          ++c.passability.fp;
          code = kFalsePassable;
        } else {
          ++c.passability.fn;
          code = kFalseObstacle;
        }
        c.passability_agreement(ix, iy) = static_cast<float>(code);
      }
      if (map_color && ref_color) {
        const float a[3] = {mr(ix, iy), mgr(ix, iy), mb(ix, iy)};
        const float b[3] = {R.color_r(ix, iy), R.color_g(ix, iy), R.color_b(ix, iy)};
        bool ok = true;
        double s = 0.0;
        for (int k = 0; k < 3; ++k) {
          ok = ok && std::isfinite(a[k]) && std::isfinite(b[k]);
          s += (static_cast<double>(a[k]) - b[k]) * (static_cast<double>(a[k]) - b[k]);
        }
        if (ok) {
          color_sum += std::sqrt(s);
          ++c.color_cells;
        }
      }
    }
  if (c.overlap_cells == 0)
    throw InvalidInput("map and reference " + ref.name +
                       " do not overlap: no cell is known in both (the map's known cells span " +
                       describe(map_box) + ", the reference's " + describe(ref_box) + " [m])");
  c.coverage = c.footprint_cells
                   ? static_cast<double>(c.covered_cells) / static_cast<double>(c.footprint_cells)
                   : 0.0;
  if (c.color_cells) c.color_error_mean = color_sum / static_cast<double>(c.color_cells);

  ElevationErrorStats& s = c.elevation;
  s.cells = errors.size();
  if (!errors.empty()) {
    double sum = 0.0, sum2 = 0.0;
    std::vector<double> abs_err;
    abs_err.reserve(errors.size());
    for (double e : errors) {
      sum += e;
      sum2 += e * e;
      abs_err.push_back(std::abs(e));
    }
    const double n = static_cast<double>(errors.size());
    s.mean = sum / n;
    s.rmse = std::sqrt(sum2 / n);
    s.std = std::sqrt(std::max(0.0, sum2 / n - s.mean * s.mean));
    std::sort(abs_err.begin(), abs_err.end());
    // Nearest rank: the smallest |e| with at least 95 % of the cells at or below it.
    const auto rank = static_cast<std::size_t>(std::ceil(0.95 * n));
    s.p95 = abs_err[std::max<std::size_t>(rank, 1) - 1];
    s.max_abs = abs_err.back();
  }
  return c;
}

double kendallTau(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  // τ_b = (n_c − n_d) / sqrt((n_0 − n_1)(n_0 − n_2)), n_1/n_2 the pairs tied in a/b.
  double concordant = 0, discordant = 0, ties_a = 0, ties_b = 0, pairs = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      ++pairs;
      const int sa = (a[i] < a[j]) ? -1 : (a[i] > a[j] ? 1 : 0);
      const int sb = (b[i] < b[j]) ? -1 : (b[i] > b[j] ? 1 : 0);
      if (sa == 0) ++ties_a;
      if (sb == 0) ++ties_b;
      if (sa != 0 && sb != 0) (sa == sb ? concordant : discordant) += 1;
    }
  const double denom = std::sqrt((pairs - ties_a) * (pairs - ties_b));
  if (!(denom > 0)) return std::numeric_limits<double>::quiet_NaN();
  return (concordant - discordant) / denom;
}

nlohmann::json comparisonJson(const MapComparison& c) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  const ElevationErrorStats& e = c.elevation;
  json j;
  j["resolution"] = c.map_geometry.resolution;
  j["coverage"] = c.coverage;
  j["overlap_cells"] = c.overlap_cells;
  j["elevation_error"] = {{"mean", e.mean},
                          {"rmse", e.rmse},
                          {"p95", e.p95},
                          {"std", e.std},
                          {"max_abs", e.max_abs},
                          {"cells", e.cells},
                          {"obstacle_cells_excluded", c.obstacle_cells}};
  const PassabilityConfusion& p = c.passability;
  j["passability"] = {{"tp", p.tp},
                      {"fp", p.fp},
                      {"tn", p.tn},
                      {"fn", p.fn},
                      {"precision", opt(p.precision())},
                      {"recall", opt(p.recall())}};
  j["color_error_mean"] = opt(c.color_error_mean);
  j["color_cells"] = c.color_cells;
  j["resampling"] = resamplingName(c.resampling);
  j["reference_resolution"] = c.reference_resolution;
  j["footprint_cells"] = c.footprint_cells;
  j["covered_cells"] = c.covered_cells;
  j["grid"] = {{"origin", {c.geometry.origin.x(), c.geometry.origin.y()}},
               {"size", {c.geometry.width, c.geometry.height}}};
  return j;
}

double writeComparisonPngs(const MapComparison& c, const fs::path& dir, double range_m, int scale) {
  const GridGeometry& g = c.geometry;
  const double range = range_m > 0.0 ? range_m : std::max(c.elevation.p95, 0.01);
  const cv::Mat err = paint(g, [&](int ix, int iy, cv::Vec3b& px) {
    const float e = c.elevation_error(ix, iy);
    if (!std::isfinite(e)) return false;
    const double t = std::clamp(e / range, -1.0, 1.0);
    const double a = std::abs(t);
    // White at 0, towards blue (map too low) or red (map too high); BGR.
    const auto w = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - a)));
    px = t < 0 ? cv::Vec3b(255, w, w) : cv::Vec3b(w, w, 255);
    return true;
  });
  std::ostringstream r, h;
  r << std::setprecision(3) << range;
  h << std::setprecision(3) << 0.5 * range;
  const auto half = static_cast<std::uint8_t>(128);
  writePng(annotate(upscale(err, scale), {"Elevation error, map - reference [m]",
                                          {},
                                          {{cv::Vec3b(255, 0, 0), "-" + r.str() + " or lower"},
                                           {cv::Vec3b(255, half, half), "-" + h.str()},
                                           {cv::Vec3b(255, 255, 255), "0"},
                                           {cv::Vec3b(half, half, 255), "+" + h.str()},
                                           {cv::Vec3b(0, 0, 255), "+" + r.str() + " or higher"},
                                           unknownSwatch("not compared")}}),
           dir / "elevation_error.png");
  const cv::Mat pass = paint(g, [&](int ix, int iy, cv::Vec3b& px) {
    const float v = c.passability_agreement(ix, iy);
    if (!std::isfinite(v)) return false;
    switch (static_cast<int>(v)) {
      case kAgreePassable:
        px = cv::Vec3b(255, 255, 255);
        break;
      case kAgreeObstacle:
        px = cv::Vec3b(0, 0, 0);
        break;
      case kFalsePassable:
        px = cv::Vec3b(0, 0, 230);
        break;  // red
      default:
        px = cv::Vec3b(230, 80, 0);
        break;  // blue
    }
    return true;
  });
  writePng(annotate(upscale(pass, scale), {"Passability, map against reference",
                                           {},
                                           {{cv::Vec3b(255, 255, 255), "both passable"},
                                            {cv::Vec3b(0, 0, 0), "both obstacle"},
                                            {cv::Vec3b(0, 0, 230), "map passable, truly obstacle"},
                                            {cv::Vec3b(230, 80, 0), "map obstacle, truly passable"},
                                            unknownSwatch("not compared")}}),
           dir / "passability_disagreement.png");
  const cv::Mat unk = paint(g, [&](int ix, int iy, cv::Vec3b& px) {
    const float v = c.unknown(ix, iy);
    if (!std::isfinite(v)) return false;
    px = v > 0.5f ? cv::Vec3b(40, 40, 220) : cv::Vec3b(170, 230, 170);
    return true;
  });
  writePng(annotate(upscale(unk, scale), {"Coverage of the reference footprint",
                                          {},
                                          {{cv::Vec3b(170, 230, 170), "known in the map"},
                                           {cv::Vec3b(40, 40, 220), "unknown in the map"},
                                           unknownSwatch("outside the footprint")}}),
           dir / "unknown_cells.png");
  return range;
}

}  // namespace travex::mapping
