#include "travex/planning/CostMap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/planning/Footprint.hpp"

namespace travex::planning {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void checkSize(const Layer& layer, const GridGeometry& g, const std::string& what) {
  if (layer.rows() != g.width || layer.cols() != g.height)
    throw InvalidInput(what + ": layer is " + std::to_string(layer.rows()) + "x" +
                       std::to_string(layer.cols()) + " cells but the grid is " +
                       std::to_string(g.width) + "x" + std::to_string(g.height));
}

bool isValidCell(float v) { return v >= 0.5f; }  // NaN compares false

/// Per-cell min over gaits ignoring NaN; argmin with ties to the smallest id, -1 where all NaN.
void minOverGaits(const std::vector<Layer>& layers, Layer& best, IntLayer& arg) {
  const Eigen::Index n = layers.front().size();
  best = Layer::Constant(layers.front().rows(), layers.front().cols(), kUnknown);
  arg = IntLayer::Constant(layers.front().rows(), layers.front().cols(), -1);
  for (std::size_t gi = 0; gi < layers.size(); ++gi) {
    const float* src = layers[gi].data();
    float* b = best.data();
    int* a = arg.data();
    for (Eigen::Index i = 0; i < n; ++i)
      if (!std::isnan(src[i]) && (a[i] < 0 || src[i] < b[i])) {
        b[i] = src[i];
        a[i] = static_cast<int>(gi);
      }
  }
}

// 5×5 chamfer moves in raster-forward order (the neighbour at −m precedes the cell when the
// layer is swept with iy ascending, then ix ascending): my > 0, or my == 0 and mx > 0.
struct Move {
  int mx, my;
};
constexpr Move kForwardMoves[8] = {{1, 0},  {-1, 1}, {0, 1}, {1, 1},
                                   {-2, 1}, {-1, 2}, {1, 2}, {2, 1}};

}  // namespace

CostMapOptions CostMapOptions::fromParameters(const Parameters& p) {
  CostMapOptions o;
  o.robot_radius = p.get("robot_radius");
  o.cost_loss = p.get("cost_loss");
  o.v_max = p.get("v_max");
  o.cost_max = p.get("cost_max");
  o.cost_radius = p.get("cost_footprint_radius");
  o.validate();
  return o;
}

void CostMapOptions::validate() const {
  if (!std::isfinite(robot_radius) || robot_radius < 0.0)
    throw InvalidConfig("robot_radius: must be finite and >= 0 m, got " +
                        formatNumber(robot_radius));
  if (!std::isfinite(cost_loss) || cost_loss < 0.0)
    throw InvalidConfig("cost_loss: must be finite and >= 0 1/m, got " + formatNumber(cost_loss));
  if (!std::isfinite(v_max) || v_max <= 0.0)
    throw InvalidConfig("v_max: must be finite and > 0 m/s, got " + formatNumber(v_max));
  if (!std::isfinite(cost_max) || cost_max <= 0.0)
    throw InvalidConfig("cost_max: must be finite and > 0, got " + formatNumber(cost_max));
}

double chamferDistance(int dx, int dy, double resolution) {
  int a = std::abs(dx), b = std::abs(dy);
  if (a < b) std::swap(a, b);  // a ≥ b ≥ 0
  static const double kS5 = std::sqrt(5.0), kS2 = std::sqrt(2.0);
  // Lattice points between two adjacent mask directions are non-negative integer combinations
  // of them (both cones are unimodular): (a, b) = (a−2b)(1,0) + b(2,1) or (a−b)(2,1) + (2b−a)(1,1).
  const double steps = 2 * b <= a ? (a - 2 * b) + b * kS5 : (a - b) * kS5 + (2 * b - a) * kS2;
  return steps * resolution;
}

Layer coneDilation(const Layer& f, const GridGeometry& g, double slope) {
  checkSize(f, g, "coneDilation");
  if (!std::isfinite(slope) || slope < 0.0)
    throw InvalidConfig("cost_loss: cone slope must be finite and >= 0, got " +
                        formatNumber(slope));
  const int w = g.width, h = g.height, pad = 2, W = w + 2 * pad, H = h + 2 * pad;
  // Padded working copy, −inf = no value; the padding keeps the sweeps free of bounds checks.
  std::vector<float> a(static_cast<std::size_t>(W) * H, -kInf);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const float v = f(ix, iy);
      a[static_cast<std::size_t>(iy + pad) * W + ix + pad] = std::isnan(v) ? -kInf : v;
    }
  int off[8];
  float loss[8];
  for (int k = 0; k < 8; ++k) {
    off[k] = kForwardMoves[k].my * W + kForwardMoves[k].mx;
    loss[k] = static_cast<float>(
        slope * chamferDistance(kForwardMoves[k].mx, kForwardMoves[k].my, g.resolution));
  }
  // Forward pass: propagate along the forward moves from already-final predecessors.
  for (int iy = pad; iy < h + pad; ++iy) {
    float* p = a.data() + static_cast<std::size_t>(iy) * W;
    for (int ix = pad; ix < w + pad; ++ix) {
      float v = p[ix];
      for (int k = 0; k < 8; ++k) v = std::max(v, p[ix - off[k]] - loss[k]);
      p[ix] = v;
    }
  }
  // Backward pass: the reverse moves. A cheapest chamfer path uses two adjacent mask directions
  // in any order, so it can be split into forward moves then backward moves: two passes are exact.
  for (int iy = h + pad - 1; iy >= pad; --iy) {
    float* p = a.data() + static_cast<std::size_t>(iy) * W;
    for (int ix = w + pad - 1; ix >= pad; --ix) {
      float v = p[ix];
      for (int k = 0; k < 8; ++k) v = std::max(v, p[ix + off[k]] - loss[k]);
      p[ix] = v;
    }
  }
  Layer out(w, h);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const float v = a[static_cast<std::size_t>(iy + pad) * W + ix + pad];
      out(ix, iy) = v == -kInf ? kUnknown : v;
    }
  return out;
}

CostMap CostMap::fromGaitCosts(const std::vector<Layer>& gait_costs, const Layer& valid,
                               const GridGeometry& g, const CostMapOptions& options) {
  options.validate();
  if (gait_costs.empty()) throw InvalidInput("gait_costs: no gait cost layers given");
  checkSize(valid, g, "valid robot positions");
  for (std::size_t gi = 0; gi < gait_costs.size(); ++gi) {
    const std::string what = "gait_costs[" + std::to_string(gi) + "]";
    checkSize(gait_costs[gi], g, what);
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        const float c = gait_costs[gi](ix, iy);
        if (!std::isnan(c) && (!std::isfinite(c) || c < 0.0f))
          throw InvalidInput(what + ": cell (" + std::to_string(ix) + ", " + std::to_string(iy) +
                             ") has cost " + std::to_string(c) + "; costs must be >= 0 or NaN");
      }
  }

  CostMap m;
  m.geometry_ = g;
  m.options_ = options;
  m.flat_ = false;
  m.gait_count_ = static_cast<int>(gait_costs.size());

  // K: cells under the footprint of some valid robot position (a disc dilation of the mask).
  const Layer valid01 = valid.unaryExpr([](float v) { return isValidCell(v) ? 1.0f : 0.0f; });
  const Layer covered = footprintMax(valid01, g, options.robot_radius);
  std::vector<Layer> filled(gait_costs.size());
  const float cmax = static_cast<float>(options.cost_max);
  for (std::size_t gi = 0; gi < gait_costs.size(); ++gi) {
    filled[gi] = gait_costs[gi];
    for (Eigen::Index i = 0; i < filled[gi].size(); ++i)
      if (std::isnan(filled[gi](i)) && covered(i) > 0.5f) filled[gi](i) = cmax;  // Eq. 18's c_max
  }

  minOverGaits(filled, m.best_gait_cost_, m.best_gait_);  // Eq. 13
  m.footprint_cost_ =
      footprintMax(m.best_gait_cost_, g,
                   options.cost_radius < 0 ? options.robot_radius : options.cost_radius);  // Eq. 12
  // c_loss distance transform. c_loss = 0 switches it off: read literally it would raise every
  // cell to the global maximum, which no setting intends (decision, docs/decisions/planning.md).
  const Layer cone = options.cost_loss > 0.0 ? coneDilation(m.footprint_cost_, g, options.cost_loss)
                                             : m.footprint_cost_;
  m.planning_cost_ = (valid01 > 0.5f).select(cone, Layer::Constant(g.width, g.height, kInf));

  // Algorithm 4: footprint max per gait, then argmin over gaits.
  std::vector<Layer> per_gait_fp(filled.size());
  for (std::size_t gi = 0; gi < filled.size(); ++gi)
    per_gait_fp[gi] = footprintMax(filled[gi], g, options.robot_radius);
  Layer walking_cost;
  minOverGaits(per_gait_fp, walking_cost, m.walking_gait_);

  m.min_planning_cost_ = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < m.planning_cost_.size(); ++i)
    if (std::isfinite(m.planning_cost_(i)))
      m.min_planning_cost_ = std::min(m.min_planning_cost_, double(m.planning_cost_(i)));
  return m;
}

CostMap CostMap::flat(const Layer& valid, const GridGeometry& g, const CostMapOptions& options) {
  options.validate();
  checkSize(valid, g, "valid robot positions");
  CostMap m;
  m.geometry_ = g;
  m.options_ = options;
  m.flat_ = true;
  m.gait_count_ = 0;
  const float c = static_cast<float>(1.0 / options.v_max);  // Eq. 5
  const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> is_valid =
      valid.unaryExpr([](float v) { return isValidCell(v); });
  m.planning_cost_ = is_valid.select(Layer::Constant(g.width, g.height, c),
                                     Layer::Constant(g.width, g.height, kInf));
  m.best_gait_cost_ = is_valid.select(Layer::Constant(g.width, g.height, c), g.makeLayer());
  m.footprint_cost_ = m.best_gait_cost_;
  m.best_gait_ = IntLayer::Constant(g.width, g.height, -1);
  m.walking_gait_ = m.best_gait_;
  m.min_planning_cost_ = is_valid.any() ? double(c) : std::numeric_limits<double>::infinity();
  return m;
}

}  // namespace travex::planning
