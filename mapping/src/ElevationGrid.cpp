#include "travex/mapping/ElevationGrid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::mapping {

namespace {
constexpr double kLongAgo = -std::numeric_limits<double>::infinity();
constexpr std::int8_t kNoBin = -1;
constexpr std::int8_t kDirtyBin = -2;
}  // namespace

ElevationGridOptions ElevationGridOptions::fromParameters(const Parameters& p) {
  ElevationGridOptions o;
  o.gate = p.get("elevation_gate");
  o.min_variance = p.get("elevation_min_variance");
  o.max_variance = p.get("elevation_max_variance");
  o.multi_height_noise = p.get("multi_height_noise");
  o.scanning_duration = p.get("scanning_duration");
  o.color_mode = p.getChoice("color_mode") == "mean" ? ColorMode::Mean : ColorMode::First;
  if (o.min_variance > o.max_variance)
    throw InvalidConfig("parameter 'elevation_min_variance' = " + formatNumber(o.min_variance) +
                        " exceeds 'elevation_max_variance' = " + formatNumber(o.max_variance));
  return o;
}

ElevationGrid::ElevationGrid(const GridGeometry& geometry, const ElevationGridOptions& options)
    : geometry_(geometry), options_(options) {
  if (geometry.width <= 0 || geometry.height <= 0 || !(geometry.resolution > 0.0))
    throw InvalidConfig("grid: width, height and resolution must be positive (got " +
                        std::to_string(geometry.width) + " x " + std::to_string(geometry.height) +
                        " cells of " + formatNumber(geometry.resolution) + " m)");
  elevation_ = geometry.makeLayer();
  variance_ = geometry.makeLayer();
  color_r_ = geometry.makeLayer();
  color_g_ = geometry.makeLayer();
  color_b_ = geometry.makeLayer();
  observations_ = geometry.makeLayer(0.0f);
  roughness_ = geometry.makeLayer();
  passability_ = geometry.makeLayer();
  unobservable_ = geometry.makeLayer(0.0f);
  for (auto& d : descriptors_) d = geometry.makeLayer();
  const auto n = static_cast<std::size_t>(geometry.size());
  time_.assign(n, kLongAgo);
  color_count_.assign(n, 0);
  bin_.assign(n, kNoBin);
  touched_flag_.assign(n, 0);
  reinit_.assign(n, 1);
}

void ElevationGrid::touch(std::size_t i) {
  if (!touched_flag_[i]) {
    touched_flag_[i] = 1;
    touched_.push_back(static_cast<std::int32_t>(i));
  }
}

void ElevationGrid::setColor(std::size_t i, const Rgb8& c, bool reset) {
  float* r = color_r_.data();
  float* g = color_g_.data();
  float* b = color_b_.data();
  if (reset) color_count_[i] = 0;
  const std::uint32_t n = color_count_[i];
  if (n == 0) {
    r[i] = c.r;
    g[i] = c.g;
    b[i] = c.b;
    color_count_[i] = 1;
    bin_[i] = kDirtyBin;
    return;
  }
  if (options_.color_mode == ColorMode::First) return;
  // Running mean: c_n = c_{n-1} + (x − c_{n-1}) / n.
  const float w = 1.0f / static_cast<float>(n + 1);
  r[i] += (c.r - r[i]) * w;
  g[i] += (c.g - g[i]) * w;
  b[i] += (c.b - b[i]) * w;
  color_count_[i] = n + 1;
  bin_[i] = kDirtyBin;
}

bool ElevationGrid::addPoint(const Eigen::Vector3d& p_map, float height_variance, const Rgb8* color,
                             Seconds stamp) {
  if (!p_map.allFinite() || !std::isfinite(height_variance)) return false;
  const auto cell = geometry_.cellAt(p_map.head<2>());
  if (!cell) return false;
  const auto i = static_cast<std::size_t>(geometry_.linear(*cell));
  float* h = elevation_.data();
  float* var = variance_.data();
  float* obs = observations_.data();
  const double z = p_map.z();
  // A zero variance would make the gate divide by zero before the clamp at the end of the cloud.
  const double var_p = std::max(static_cast<double>(height_variance), 1e-12);

  if (reinit_[i]) {
    // Empty cell, one only assumed known under the robot, or one whose variance outgrew the
    // maximum: (re)initialise with this measurement.
    if (!std::isfinite(h[i])) ++known_count_;
    h[i] = static_cast<float>(z);
    var[i] = static_cast<float>(var_p);
    obs[i] = 1.0f;
    reinit_[i] = 0;
    time_[i] = stamp;
    if (color) setColor(i, *color, true);
    touch(i);
    return true;
  }

  const double h_old = h[i];
  const double var_h = var[i];
  const double mahalanobis = std::abs(z - h_old) / std::sqrt(var_h);
  if (mahalanobis > options_.gate) {
    const bool same_scan = stamp - time_[i] <= options_.scanning_duration;
    if (same_scan && z < h_old) {
      // Same scan, lower: ignore, so the map keeps the top surface.
      return true;
    }
    if (same_scan) {
      // Same scan, higher: replace (elevation_mapping's increase-height alpha = 0). The old
      // colour belonged to the lower surface, so the colour restarts with this point's.
      h[i] = static_cast<float>(z);
      var[i] = static_cast<float>(var_p);
      obs[i] += 1.0f;
      if (color) {
        setColor(i, *color, true);
      } else if (color_count_[i] > 0) {
        color_count_[i] = 0;
        color_r_.data()[i] = color_g_.data()[i] = color_b_.data()[i] = kUnknown;
        bin_[i] = kNoBin;
      }
      touch(i);
      return true;
    }
    // A later scan disagrees: inflate the variance so a persistent change eventually passes.
    var[i] = static_cast<float>(var_h + options_.multi_height_noise);
    touch(i);
    return true;
  }

  // Kalman update.
  const double sum = var_h + var_p;
  h[i] = static_cast<float>((var_p * h_old + var_h * z) / sum);
  var[i] = static_cast<float>(var_h * var_p / sum);
  obs[i] += 1.0f;
  time_[i] = stamp;
  if (color) setColor(i, *color, false);
  touch(i);
  return true;
}

std::size_t ElevationGrid::addCloud(const perception::ColoredCloud& cloud_map,
                                    const std::vector<float>& height_variances) {
  if (height_variances.size() != cloud_map.size())
    throw InvalidInput("ElevationGrid::addCloud: " + std::to_string(height_variances.size()) +
                       " height variances for " + std::to_string(cloud_map.size()) + " points");
  const bool with_color = cloud_map.hasColor() && cloud_map.colors.size() == cloud_map.size();
  std::size_t inside = 0;
  const std::size_t n = cloud_map.size();
  for (std::size_t k = 0; k < n; ++k)
    inside += addPoint(cloud_map.points[k], height_variances[k],
                       with_color ? &cloud_map.colors[k] : nullptr, cloud_map.stamp);
  endCloud();
  return inside;
}

void ElevationGrid::endCloud() {
  float* var = variance_.data();
  const auto lo = static_cast<float>(options_.min_variance);
  const auto hi = static_cast<float>(options_.max_variance);
  for (const auto i : touched_) {
    // elevation_mapping's VarianceClampOperator: below the minimum → minimum; above the maximum
    // → the estimate is void (it sets +inf, which grid_map treats as an empty cell). travex keeps
    // the elevation visible at the maximum variance and lets the next measurement re-initialise
    // the cell, so a persistent change (a moved object) eventually replaces the old surface.
    if (var[i] > hi) {
      var[i] = hi;
      reinit_[static_cast<std::size_t>(i)] = 1;
    } else if (var[i] < lo) {
      var[i] = lo;
    }
    touched_flag_[static_cast<std::size_t>(i)] = 0;
  }
  touched_.clear();
}

void ElevationGrid::updatePassability(double obstacle_roughness) {
  const int w = geometry_.width, hgt = geometry_.height;
  const float* h = elevation_.data();
  float* rho = roughness_.data();
  float* pi = passability_.data();
  const auto threshold = static_cast<float>(obstacle_roughness);
  for (int iy = 0; iy < hgt; ++iy) {
    const int y0 = std::max(iy - 1, 0), y1 = std::min(iy + 1, hgt - 1);
    for (int ix = 0; ix < w; ++ix) {
      const int i = iy * w + ix;
      const float hc = h[i];
      if (!std::isfinite(hc)) {
        rho[i] = kUnknown;
        pi[i] = kUnknown;
        continue;
      }
      const int x0 = std::max(ix - 1, 0), x1 = std::min(ix + 1, w - 1);
      float r = 0.0f;  // Eq. 7 over known neighbours only; NaN comparisons are false
      for (int y = y0; y <= y1; ++y) {
        const float* row = h + y * w;
        for (int x = x0; x <= x1; ++x) {
          const float step = std::abs(row[x] - hc);  // Eq. 8
          if (step > r) r = step;
        }
      }
      rho[i] = r;
      pi[i] = r > threshold ? 0.0f : 1.0f;  // Eq. 9
    }
  }
}

void ElevationGrid::updateDescriptors(double hist_radius) {
  const int w = geometry_.width, hgt = geometry_.height;
  const auto n = static_cast<std::size_t>(geometry_.size());
  const float* h = elevation_.data();
  const float* r = color_r_.data();
  const float* g = color_g_.data();
  const float* b = color_b_.data();
  // Quantize the cells whose colour changed since the last call.
  for (std::size_t i = 0; i < n; ++i) {
    if (bin_[i] == kDirtyBin) {
      const Rgb8 c{static_cast<std::uint8_t>(std::lround(r[i])),
                   static_cast<std::uint8_t>(std::lround(g[i])),
                   static_cast<std::uint8_t>(std::lround(b[i]))};
      bin_[i] = static_cast<std::int8_t>(ColorQuantizer::quantize(c));
    }
  }
  // Half-widths of the disc's rows: cell centres within r_hist.
  const double rc = std::max(hist_radius, 0.0) / geometry_.resolution;
  const int R = static_cast<int>(std::floor(rc + 1e-9));
  std::vector<int> half(static_cast<std::size_t>(R) + 1);
  for (int dy = 0; dy <= R; ++dy)
    half[static_cast<std::size_t>(dy)] =
        static_cast<int>(std::floor(std::sqrt(std::max(rc * rc - dy * dy, 0.0)) + 1e-9));

  // Per-row prefix sums of the 9 one-hot bin layers over coloured known cells, in a ring of
  // 2R+1 rows: prefix[row][x][bin] = count of bin among cells 0..x-1 of the row.
  constexpr int B = kDescriptorBins;
  const int ring = 2 * R + 1;
  const std::size_t row_stride = static_cast<std::size_t>(w + 1) * B;
  std::vector<std::int32_t> prefix(static_cast<std::size_t>(ring) * row_stride);
  auto fillRow = [&](int iy) {
    std::int32_t* p = prefix.data() + static_cast<std::size_t>(iy % ring) * row_stride;
    std::fill(p, p + B, 0);
    for (int ix = 0; ix < w; ++ix) {
      const std::int32_t* prev = p + static_cast<std::size_t>(ix) * B;
      std::int32_t* cur = p + static_cast<std::size_t>(ix + 1) * B;
      for (int k = 0; k < B; ++k) cur[k] = prev[k];
      const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
      const int bin = bin_[i];
      if (bin >= 0 && std::isfinite(h[i])) ++cur[bin];
    }
  };
  std::array<float*, B> out{};
  for (int k = 0; k < B; ++k)
    out[static_cast<std::size_t>(k)] = descriptors_[static_cast<std::size_t>(k)].data();

  int filled = -1;  // highest row whose prefix is in the ring
  for (int iy = 0; iy < hgt; ++iy) {
    const int need = std::min(iy + R, hgt - 1);
    while (filled < need) fillRow(++filled);
    const int ylo = std::max(iy - R, 0), yhi = std::min(iy + R, hgt - 1);
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
      if (!std::isfinite(h[i])) {
        for (int k = 0; k < B; ++k) out[static_cast<std::size_t>(k)][i] = kUnknown;
        continue;
      }
      std::int32_t count[B] = {0};
      for (int y = ylo; y <= yhi; ++y) {
        const int hw = half[static_cast<std::size_t>(std::abs(y - iy))];
        const int x0 = std::max(ix - hw, 0), x1 = std::min(ix + hw, w - 1);
        const std::int32_t* p = prefix.data() + static_cast<std::size_t>(y % ring) * row_stride;
        const std::int32_t* hi = p + static_cast<std::size_t>(x1 + 1) * B;
        const std::int32_t* lo = p + static_cast<std::size_t>(x0) * B;
        for (int k = 0; k < B; ++k) count[k] += hi[k] - lo[k];
      }
      std::int32_t total = 0;
      for (int k = 0; k < B; ++k) total += count[k];
      if (total == 0) {
        for (int k = 0; k < B; ++k) out[static_cast<std::size_t>(k)][i] = kUnknown;
        continue;
      }
      const auto t = static_cast<float>(total);
      for (int k = 0; k < B; ++k)
        out[static_cast<std::size_t>(k)][i] = static_cast<float>(count[k]) / t;
    }
  }
}

void ElevationGrid::assumeKnown(const CellIndex& c, float elevation) {
  if (!geometry_.contains(c) || !std::isfinite(elevation)) return;
  const auto i = static_cast<std::size_t>(geometry_.linear(c));
  if (std::isfinite(elevation_.data()[i])) return;
  elevation_.data()[i] = elevation;
  variance_.data()[i] = static_cast<float>(options_.max_variance);
  reinit_[i] = 1;
  ++known_count_;
}

void ElevationGrid::markUnobservable(const CellIndex& c) {
  if (!geometry_.contains(c)) return;
  unobservable_(c.x(), c.y()) = 1.0f;
}

Layer ElevationGrid::colorCountLayer() const {
  Layer out(geometry_.width, geometry_.height);
  float* o = out.data();
  for (std::size_t i = 0; i < color_count_.size(); ++i) o[i] = static_cast<float>(color_count_[i]);
  return out;
}

int ElevationGrid::colorBin(int ix, int iy) const {
  if (!geometry_.contains(ix, iy)) return -1;
  const int b = bin_[static_cast<std::size_t>(geometry_.linear(ix, iy))];
  return b >= 0 ? b : -1;
}

ElevationGridStats ElevationGrid::stats() const {
  ElevationGridStats st;
  const float* h = elevation_.data();
  const float* pi = passability_.data();
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  std::size_t passable = 0;
  for (int i = 0; i < geometry_.size(); ++i) {
    if (!std::isfinite(h[i])) continue;
    ++st.cells_known;
    lo = std::min(lo, h[i]);
    hi = std::max(hi, h[i]);
    passable += pi[i] == 1.0f;
  }
  st.area_known_m2 =
      static_cast<double>(st.cells_known) * geometry_.resolution * geometry_.resolution;
  if (st.cells_known > 0) {
    st.elevation_min = lo;
    st.elevation_max = hi;
    st.passable_fraction = static_cast<double>(passable) / static_cast<double>(st.cells_known);
  }
  return st;
}

ElevationGridLayers ElevationGrid::layers() const {
  ElevationGridLayers l;
  l.elevation = elevation_;
  l.elevation_variance = variance_;
  l.color_r = color_r_;
  l.color_g = color_g_;
  l.color_b = color_b_;
  l.observations = observations_;
  l.roughness = roughness_;
  l.passability = passability_;
  l.descriptors = descriptors_;
  l.color_count = colorCountLayer();
  l.unobservable = unobservable_;
  return l;
}

ElevationGrid ElevationGrid::fromLayers(const GridGeometry& geometry,
                                        const ElevationGridOptions& options,
                                        const ElevationGridLayers& layers) {
  ElevationGrid grid(geometry, options);
  auto check = [&](const Layer& l, const char* name, bool optional) {
    if (optional && l.size() == 0) return false;
    if (l.rows() != geometry.width || l.cols() != geometry.height)
      throw InvalidInput(std::string("grid layer '") + name + "' is " + std::to_string(l.rows()) +
                         " x " + std::to_string(l.cols()) + ", expected " +
                         std::to_string(geometry.width) + " x " + std::to_string(geometry.height));
    return true;
  };
  check(layers.elevation, "elevation", false);
  check(layers.elevation_variance, "elevation_variance", false);
  check(layers.color_r, "color_r", false);
  check(layers.color_g, "color_g", false);
  check(layers.color_b, "color_b", false);
  check(layers.observations, "observations", false);
  check(layers.roughness, "roughness", false);
  check(layers.passability, "passability", false);
  for (int k = 0; k < kDescriptorBins; ++k)
    check(layers.descriptors[static_cast<std::size_t>(k)],
          ("descriptor_" + std::to_string(k)).c_str(), false);
  const bool has_count = check(layers.color_count, "color_count", true);
  const bool has_unobs = check(layers.unobservable, "unobservable", true);

  grid.elevation_ = layers.elevation;
  grid.variance_ = layers.elevation_variance;
  grid.color_r_ = layers.color_r;
  grid.color_g_ = layers.color_g;
  grid.color_b_ = layers.color_b;
  grid.observations_ = layers.observations;
  grid.roughness_ = layers.roughness;
  grid.passability_ = layers.passability;
  grid.descriptors_ = layers.descriptors;
  if (has_unobs) grid.unobservable_ = layers.unobservable;
  const auto n = static_cast<std::size_t>(geometry.size());
  grid.known_count_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float h = grid.elevation_.data()[i];
    if (std::isfinite(h)) {
      ++grid.known_count_;
      grid.reinit_[i] = grid.observations_.data()[i] > 0.0f ? 0 : 1;
    } else {
      grid.observations_.data()[i] = 0.0f;
    }
    if (!std::isfinite(grid.observations_.data()[i])) grid.observations_.data()[i] = 0.0f;
    const bool colored = std::isfinite(grid.color_r_.data()[i]) &&
                         std::isfinite(grid.color_g_.data()[i]) &&
                         std::isfinite(grid.color_b_.data()[i]);
    if (colored) {
      const float c = has_count ? layers.color_count.data()[i] : 1.0f;
      grid.color_count_[i] =
          std::isfinite(c) && c >= 1.0f ? static_cast<std::uint32_t>(std::lround(c)) : 1u;
      grid.bin_[i] = kDirtyBin;
    } else {
      grid.color_count_[i] = 0;
      grid.color_r_.data()[i] = grid.color_g_.data()[i] = grid.color_b_.data()[i] = kUnknown;
    }
  }
  return grid;
}

}  // namespace travex::mapping
