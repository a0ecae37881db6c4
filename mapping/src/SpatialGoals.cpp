#include "travex/mapping/SpatialGoals.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Parallel.hpp"

namespace travex::mapping {

namespace {

constexpr int kLanes = 16;  ///< sensing cells marched at once (two AVX vectors)

/// Visits the cells of the 2-D segment from the centre of cell (0, 0) to the centre of (tx, ty)
/// in order (Amanatides–Woo with exact integer arithmetic), excluding (0, 0) and including the
/// target. A segment through a cell corner steps diagonally. `visit(cx, cy)` returns false to stop.
template <typename Visit>
void traverse(int tx, int ty, Visit&& visit) {
  const int sx = tx > 0 ? 1 : (tx < 0 ? -1 : 0);
  const int sy = ty > 0 ? 1 : (ty < 0 ? -1 : 0);
  const long ax = std::abs(tx), ay = std::abs(ty);
  long kx = 0, ky = 0;  // crossings taken along x and y
  int cx = 0, cy = 0;
  while (cx != tx || cy != ty) {
    // Next crossing parameters: t_x = (2kx+1)/(2ax), t_y = (2ky+1)/(2ay); compare cross-multiplied.
    const long lhs = ax == 0 ? -1 : (2 * kx + 1) * ay;  // ∝ t_x (−1: never)
    const long rhs = ay == 0 ? -1 : (2 * ky + 1) * ax;  // ∝ t_y
    if (rhs < 0 || (lhs >= 0 && lhs < rhs)) {
      cx += sx;
      ++kx;
    } else if (lhs < 0 || rhs < lhs) {
      cy += sy;
      ++ky;
    } else {  // through a corner
      cx += sx;
      cy += sy;
      ++kx;
      ++ky;
    }
    if (!visit(cx, cy)) return;
  }
}

// Compiled for AVX2 and baseline x86-64, chosen at load time by an ifunc resolver. CMake's
// TRAVEX_TARGET_CLONES=OFF (a ThreadSanitizer build, whose runtime is not up yet when the
// dynamic loader runs the resolver) keeps only the baseline.
#if !defined(TRAVEX_TARGET_CLONES) || TRAVEX_TARGET_CLONES
#define TRAVEX_VIEWSHED_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define TRAVEX_VIEWSHED_CLONES
#endif

using v8f = float __attribute__((vector_size(32)));
using v8i = std::int32_t __attribute__((vector_size(32)));

/// The radial viewshed for kLanes = 16 consecutive sensing cells (two vectors of eight): returns
/// per lane Σ I_cell over the observable owned cells of the ray trie. `hg` and `blk` point at the
/// first lane's cell in the padded arrays (lane l at +l); `zo` and `h0` are the lanes' sensor
/// heights and ground elevations; `stack` holds 4·8 floats per trie depth (the ray state at branch
/// nodes). `sat` (row pitch `sat_pitch`) is the summed-area table of counting cells over the padded
/// grid, (x0, y0) the first lane's padded cell and lane_span the padded columns to the last lane;
/// together with skip_end and box they let the walk skip subtrees that hold no counting cell.
TRAVEX_VIEWSHED_CLONES void viewshedLanes(
    const float* hg, const float* blk, const float* ublk, const std::int32_t* offset,
    const float* inv_far, const float* inv_near, const float* target_inv, const std::int32_t* depth,
    const std::uint8_t* branch, const std::int32_t* skip_end, const std::int32_t* box,
    const std::int32_t* sat, int sat_pitch, int x0, int y0, int lane_span, std::int32_t n_nodes,
    const float* zo_in, const float* h0_in, float* stack, float* out, float* out_count) {
  v8f zo0, zo1, h00, h01;
  std::memcpy(&zo0, zo_in, sizeof zo0);
  std::memcpy(&zo1, zo_in + 8, sizeof zo1);
  std::memcpy(&h00, h0_in, sizeof h00);
  std::memcpy(&h01, h0_in + 8, sizeof h01);
  const v8f zero = {0, 0, 0, 0, 0, 0, 0, 0};
  const float inf = std::numeric_limits<float>::infinity();
  const v8f neg_inf = {-inf, -inf, -inf, -inf, -inf, -inf, -inf, -inf};
  // Ray state: the largest blocker slope so far (m) and the last known elevation (h).
  v8f m0 = neg_inf, m1 = neg_inf, h0 = h00, h1 = h01;
  std::memcpy(stack + 0, &m0, sizeof m0);
  std::memcpy(stack + 8, &m1, sizeof m1);
  std::memcpy(stack + 16, &h0, sizeof h0);
  std::memcpy(stack + 24, &h1, sizeof h1);
  v8f acc0 = zero, acc1 = zero, cnt0 = zero, cnt1 = zero;
  const v8f one = zero + 1.0f;
  std::int32_t prev = 0;
  for (std::int32_t k = 0; k < n_nodes; ++k) {
    if (const std::int32_t e = skip_end[k]) {
      // A subtree whose cells (for every lane) hold no counting cell adds nothing: skip it. The
      // next node's parent is a branch node, so its state is on the stack.
      const std::int32_t* b = box + 4 * static_cast<std::ptrdiff_t>(k);
      const std::ptrdiff_t xa = x0 + b[0], xb = x0 + lane_span + b[1] + 1;
      const std::ptrdiff_t ya = y0 + b[2], yb = y0 + b[3] + 1;
      const std::int32_t count = sat[yb * sat_pitch + xb] - sat[ya * sat_pitch + xb] -
                                 sat[yb * sat_pitch + xa] + sat[ya * sat_pitch + xa];
      if (count == 0) {
        k = e - 1;
        prev = -2;  // force a restore at the next node
        continue;
      }
    }
    const std::int32_t d = depth[k];
    if (d != prev + 1) {  // a later child of a branch node: restore the parent's state
      const float* s = stack + 32 * (d - 1);
      std::memcpy(&m0, s + 0, sizeof m0);
      std::memcpy(&m1, s + 8, sizeof m1);
      std::memcpy(&h0, s + 16, sizeof h0);
      std::memcpy(&h1, s + 24, sizeof h1);
    }
    prev = d;
    const std::int32_t o = offset[k];
    const float if_ = inv_far[k], in_ = inv_near[k];
    const float it = target_inv[k];  // inv_dist where the node owns its cell, NaN elsewhere
    v8f g0, g1, b0, b1;
    std::memcpy(&g0, hg + o, sizeof g0);
    std::memcpy(&g1, hg + o + 8, sizeof g1);
    std::memcpy(&b0, blk + o, sizeof b0);
    std::memcpy(&b1, blk + o + 8, sizeof b1);
    v8f u0, u1;  // unknown cells beside an obstacle (unknownBlockerHeight), NaN elsewhere
    std::memcpy(&u0, ublk + o, sizeof u0);
    std::memcpy(&u1, ublk + o + 8, sizeof u1);
    const v8i known0 = b0 == b0, known1 = b1 == b1;
    // The target test comes before the cell becomes a blocker: an unknown target, assumed at the
    // lower of the last known elevation and the sensing cell's, is visible iff its slope reaches
    // the largest blocker slope (targetHeight below).
    const v8f t0 = h0 < h00 ? h0 : h00, t1 = h1 < h01 ? h1 : h01;
    const v8i vis0 = ((t0 - zo0) * it >= m0) & ~known0;
    const v8i vis1 = ((t1 - zo1) * it >= m1) & ~known1;
    acc0 += vis0 ? g0 : zero;
    acc1 += vis1 ? g1 : zero;
    cnt0 += (vis0 & (g0 > zero)) ? one : zero;
    cnt1 += (vis1 & (g1 > zero)) ? one : zero;
    // blockerSlope lane-wise: d·(far inverse) for d < 0 and d·(near inverse) for d ≥ 0 is the
    // larger of the two products, as the far inverse is the smaller. A cell is known or beside an
    // obstacle or neither, so its one blocking height is b where finite, else u (NaN: no block).
    const v8f c0 = known0 ? b0 : u0, c1 = known1 ? b1 : u1;
    const v8f d0 = c0 - zo0, d1 = c1 - zo1;
    const v8f pf0 = d0 * if_, pn0 = d0 * in_, pf1 = d1 * if_, pn1 = d1 * in_;
    const v8f s0 = pf0 > pn0 ? pf0 : pn0;  // NaN stays NaN and never blocks
    const v8f s1 = pf1 > pn1 ? pf1 : pn1;
    m0 = s0 > m0 ? s0 : m0;
    m1 = s1 > m1 ? s1 : m1;
    h0 = known0 ? g0 : h0;
    h1 = known1 ? g1 : h1;
    if (branch[k]) {
      float* s = stack + 32 * d;
      std::memcpy(s + 0, &m0, sizeof m0);
      std::memcpy(s + 8, &m1, sizeof m1);
      std::memcpy(s + 16, &h0, sizeof h0);
      std::memcpy(s + 24, &h1, sizeof h1);
    }
  }
  std::memcpy(out, &acc0, sizeof acc0);
  std::memcpy(out + 8, &acc1, sizeof acc1);
  std::memcpy(out_count, &cnt0, sizeof cnt0);
  std::memcpy(out_count + 8, &cnt1, sizeof cnt1);
}

/// The height above which a ray passes a known cell unblocked (method-notes §2): h − kσ_h, so
/// that noise on smooth ground does not hide what lies beyond; but an obstacle cell (passability
/// 0: a step above ρ_obstacle, a wall or box edge) blocks at its full height h. Decision: with the
/// tolerance, a sensor below a wall top "saw" over a 1 m wall whose near cells were mapped at
/// 1 m ± 5 mm to the unknown cells behind it (assumed at the last known elevation, 1 m), so every
/// candidate outside courtyard-large's building gained from its far wall column and rooms.
inline float blockerHeight(float h, float var, float pass, float k) {
  return pass == 0.0f ? h : h - k * std::sqrt(std::max(var, 0.0f));
}

/// The slope (height over distance) below which a ray passes a blocker of height b, from a sensor
/// at zo, given the inverse distances of the blocker cell's far and near edge. Decision: the
/// sensors see the surface of flat-topped columns (world-format.md), so a ray going down passes
/// a column where it leaves its top (far edge) and a ray going up where it meets its face (near
/// edge); with the cell centre, half a cell of every shadow was predicted visible.
inline float blockerSlope(float b, float zo, float inv_far, float inv_near) {
  const float d = b - zo;
  return d * (d < 0.0f ? inv_far : inv_near);
}

/// The height at which an unknown cell blocks rays: the highest known obstacle cell (passability
/// 0) among its 8 neighbours, NaN (no block) when it has none. Decision: method-notes §2 lets
/// unknown cells never block. But the ring maps only the faces of a wall or box that it sees
/// within about 45° of square, so a box's far part and a wall seen obliquely stay unknown, and the
/// rays that grazed a mapped corner "saw" through them: on courtyard-large a 1-cell strip along
/// every box shadow, walked to and retired. An obstacle's unknown neighbour is most likely more of
/// the same obstacle.
float unknownBlockerHeight(const ElevationGrid& grid, int ix, int iy) {
  const auto& g = grid.geometry();
  const float* h = grid.elevation().data();
  const float* pass = grid.passability().data();
  float best = std::numeric_limits<float>::quiet_NaN();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = ix + dx, y = iy + dy;
      if ((dx == 0 && dy == 0) || !g.contains(x, y)) continue;
      const int i = g.linear(x, y);
      if (std::isfinite(h[i]) && pass[i] == 0.0f && !(h[i] <= best)) best = h[i];
    }
  return best;
}

/// The height assumed for an unknown target cell (method-notes §2 allows the last known elevation
/// on the ray or the sensing cell's): the lower of the two. Decision: with the last known
/// elevation alone, the unknown ground just behind a raised patch (courtyard-large's 1.5 cm turf
/// mats, seen from the 0.3 m ring) was assumed at the patch's height and so always "visible";
/// its true shadow grows with the distance (5 % of it behind 1.5 cm), and about a hundred goals a
/// run were walked to, failed to clear and were retired.
inline float targetHeight(float last_known, float ground) { return std::min(last_known, ground); }

}  // namespace

SpatialGoalOptions SpatialGoalOptions::fromParameters(const Parameters& p) {
  SpatialGoalOptions o;
  o.sensor_range = p.get("sensor_range");
  o.cluster_radius = p.get("cluster_radius");
  o.cluster_min_cells = p.getInt("cluster_min_cells");
  o.camera_height = p.get("camera_height");
  o.gain_stride = p.getInt("gain_stride");
  o.min_new_cells = p.getInt("spatial_goal_min_new_cells");
  o.threads = p.getInt("threads");
  return o;
}

SpatialGoals::SpatialGoals(const SpatialGoalOptions& options) : options_(options) {}

Layer SpatialGoals::computeCellGain(const ElevationGrid& grid,
                                    const std::array<double, 4>& bounds_xyxy, int min_patch_cells) {
  const auto& g = grid.geometry();
  const int w = g.width, hgt = g.height;
  const float* h = grid.elevation().data();
  const float* unobs = grid.unobservable().data();
  Layer out = Layer::Zero(w, hgt);
  float* o = out.data();
  for (int iy = 0; iy < hgt; ++iy) {
    const double y = g.origin.y() + (iy + 0.5) * g.resolution;
    if (y < bounds_xyxy[1] || y > bounds_xyxy[3]) continue;
    for (int ix = 0; ix < w; ++ix) {
      const int i = iy * w + ix;
      if (std::isfinite(h[i]) || unobs[i] != 0.0f) continue;
      const double x = g.origin.x() + (ix + 0.5) * g.resolution;
      if (x < bounds_xyxy[0] || x > bounds_xyxy[2]) continue;
      int k = 0;  // unknown 8-neighbours inside the grid
      for (int ny = std::max(iy - 1, 0); ny <= std::min(iy + 1, hgt - 1); ++ny)
        for (int nx = std::max(ix - 1, 0); nx <= std::min(ix + 1, w - 1); ++nx)
          if ((nx != ix || ny != iy) && !std::isfinite(h[ny * w + nx])) ++k;
      o[i] = static_cast<float>(k + 1) / 9.0f;  // Eq. 10
    }
  }
  if (min_patch_cells > 1) {
    cv::Mat mask(hgt, w, CV_8U), labels, stats, centroids;
    for (int i = 0; i < w * hgt; ++i) mask.data[i] = o[i] > 0.0f ? 255 : 0;
    cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    const auto* lab = labels.ptr<std::int32_t>();
    for (int i = 0; i < w * hgt; ++i)
      if (lab[i] > 0 && stats.at<std::int32_t>(lab[i], cv::CC_STAT_AREA) < min_patch_cells)
        o[i] = 0.0f;
  }
  return out;
}

void SpatialGoals::prepareRays(double radius_cells, double resolution) {
  const int R = static_cast<int>(std::floor(radius_cells + 1e-9));
  const double r2 = radius_cells * radius_cells + 1e-9;
  auto inDisc = [&](int x, int y) { return double(x) * x + double(y) * y <= r2; };
  const int side = 2 * R + 1;
  auto idx = [&](int x, int y) { return (y + R) * side + (x + R); };

  // Perimeter of the disc: disc cells with a 4-neighbour outside; rays sorted by angle.
  std::vector<std::array<int, 2>> targets;
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x)
      if (inDisc(x, y) && (x != 0 || y != 0) &&
          (!inDisc(x + 1, y) || !inDisc(x - 1, y) || !inDisc(x, y + 1) || !inDisc(x, y - 1)))
        targets.push_back({x, y});
  std::sort(targets.begin(), targets.end(), [](const auto& a, const auto& b) {
    return std::atan2(double(a[1]), double(a[0])) < std::atan2(double(b[1]), double(b[0]));
  });

  // Each disc cell is owned by the traversing ray closest to its centre direction.
  std::vector<double> best(static_cast<std::size_t>(side) * side,
                           std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> owner_step(best.size(), -1);
  std::vector<std::vector<std::array<int, 2>>> ray_cells;
  auto addRay = [&](int tx, int ty) {
    const double norm = std::hypot(double(tx), double(ty));
    std::vector<std::array<int, 2>> cells;
    traverse(tx, ty, [&](int cx, int cy) {
      cells.push_back({cx, cy});
      return true;
    });
    const auto r = static_cast<std::int64_t>(ray_cells.size());
    for (std::size_t s = 0; s < cells.size(); ++s) {
      const int cx = cells[s][0], cy = cells[s][1];
      if (!inDisc(cx, cy)) continue;
      // sin of the angle between the ray and the cell's direction
      const double off = std::abs(double(tx) * cy - double(ty) * cx) / (norm * std::hypot(cx, cy));
      const auto i = static_cast<std::size_t>(idx(cx, cy));
      if (off < best[i] - 1e-12) {
        best[i] = off;
        owner_step[i] = (r << 20) | static_cast<std::int64_t>(s);
      }
    }
    ray_cells.push_back(std::move(cells));
  };
  for (const auto& t : targets) addRay(t[0], t[1]);
  // Cells no perimeter ray crosses get a ray of their own.
  for (int y = -R; y <= R; ++y)
    for (int x = -R; x <= R; ++x)
      if (inDisc(x, y) && (x != 0 || y != 0) && owner_step[static_cast<std::size_t>(idx(x, y))] < 0)
        addRay(x, y);

  // Mark the owned steps, then merge the rays (each up to its last owned cell) into a trie.
  std::vector<std::vector<std::uint8_t>> owned(ray_cells.size());
  for (std::size_t r = 0; r < ray_cells.size(); ++r) owned[r].assign(ray_cells[r].size(), 0);
  for (std::size_t i = 0; i < owner_step.size(); ++i)
    if (owner_step[i] >= 0)
      owned[static_cast<std::size_t>(owner_step[i] >> 20)]
           [static_cast<std::size_t>(owner_step[i] & ((1 << 20) - 1))] = 1;
  struct Node {
    int dx, dy;
    bool owned;
    std::vector<int> children;
  };
  std::vector<Node> nodes{{0, 0, false, {}}};
  for (std::size_t r = 0; r < ray_cells.size(); ++r) {
    std::size_t last = 0;
    bool any = false;
    for (std::size_t s = 0; s < owned[r].size(); ++s)
      if (owned[r][s]) {
        last = s;
        any = true;
      }
    if (!any) continue;
    int cur = 0;
    for (std::size_t s = 0; s <= last; ++s) {
      const int cx = ray_cells[r][s][0], cy = ray_cells[r][s][1];
      int next = -1;
      for (const int c : nodes[static_cast<std::size_t>(cur)].children)
        if (nodes[static_cast<std::size_t>(c)].dx == cx &&
            nodes[static_cast<std::size_t>(c)].dy == cy)
          next = c;
      if (next < 0) {
        next = static_cast<int>(nodes.size());
        nodes.push_back({cx, cy, false, {}});
        nodes[static_cast<std::size_t>(cur)].children.push_back(next);
      }
      if (owned[r][s]) nodes[static_cast<std::size_t>(next)].owned = true;
      cur = next;
    }
  }
  rays_ = RayTrie{};
  rays_.radius_cells = radius_cells;
  rays_.resolution = resolution;
  // Depth-first pre-order (children in ray order, i.e. by angle).
  std::vector<std::pair<int, int>> pending;  // (node, depth)
  const auto& root_children = nodes[0].children;
  for (auto it = root_children.rbegin(); it != root_children.rend(); ++it)
    pending.emplace_back(*it, 1);
  while (!pending.empty()) {
    const auto [n, d] = pending.back();
    pending.pop_back();
    const Node& node = nodes[static_cast<std::size_t>(n)];
    rays_.dx.push_back(node.dx);
    rays_.dy.push_back(node.dy);
    rays_.depth.push_back(d);
    rays_.max_depth = std::max(rays_.max_depth, d);
    const double dist = resolution * std::hypot(node.dx, node.dy);
    rays_.inv_dist.push_back(static_cast<float>(1.0 / dist));
    rays_.inv_far.push_back(static_cast<float>(1.0 / (dist + 0.5 * resolution)));
    rays_.inv_near.push_back(
        static_cast<float>(1.0 / std::max(dist - 0.5 * resolution, 0.5 * resolution)));
    rays_.owner.push_back(node.owned ? 1.0f : 0.0f);
    rays_.target_inv.push_back(node.owned ? rays_.inv_dist.back()
                                          : std::numeric_limits<float>::quiet_NaN());
    rays_.branch.push_back(node.children.size() > 1 ? 1 : 0);
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      pending.emplace_back(*it, d + 1);
  }
  // Subtree extents in pre-order: parents by depth, then boxes and ends bottom-up.
  const auto n_nodes = static_cast<std::int32_t>(rays_.dx.size());
  std::vector<std::int32_t> parent(static_cast<std::size_t>(n_nodes), -1);
  std::vector<std::int32_t> last_at_depth(static_cast<std::size_t>(rays_.max_depth) + 2, -1);
  for (std::int32_t k = 0; k < n_nodes; ++k) {
    const auto d = static_cast<std::size_t>(rays_.depth[static_cast<std::size_t>(k)]);
    parent[static_cast<std::size_t>(k)] = last_at_depth[d - 1];
    last_at_depth[d] = k;
  }
  std::vector<std::int32_t> end(static_cast<std::size_t>(n_nodes));
  rays_.box.resize(4 * static_cast<std::size_t>(n_nodes));
  for (std::int32_t k = 0; k < n_nodes; ++k) {
    auto* b = &rays_.box[4 * static_cast<std::size_t>(k)];
    b[0] = b[1] = rays_.dx[static_cast<std::size_t>(k)];
    b[2] = b[3] = rays_.dy[static_cast<std::size_t>(k)];
    end[static_cast<std::size_t>(k)] = k + 1;
  }
  for (std::int32_t k = n_nodes - 1; k >= 0; --k) {
    const std::int32_t p = parent[static_cast<std::size_t>(k)];
    if (p < 0) continue;
    auto* b = &rays_.box[4 * static_cast<std::size_t>(k)];
    auto* pb = &rays_.box[4 * static_cast<std::size_t>(p)];
    pb[0] = std::min(pb[0], b[0]);
    pb[1] = std::max(pb[1], b[1]);
    pb[2] = std::min(pb[2], b[2]);
    pb[3] = std::max(pb[3], b[3]);
    end[static_cast<std::size_t>(p)] =
        std::max(end[static_cast<std::size_t>(p)], end[static_cast<std::size_t>(k)]);
  }
  // Test subtrees that start a sibling branch (or hang off the root) and are worth skipping.
  constexpr std::int32_t kMinSkip = 16;
  rays_.skip_end.assign(static_cast<std::size_t>(n_nodes), 0);
  for (std::int32_t k = 0; k < n_nodes; ++k) {
    const std::int32_t p = parent[static_cast<std::size_t>(k)];
    const bool sibling_start = p < 0 || rays_.branch[static_cast<std::size_t>(p)];
    if (sibling_start && end[static_cast<std::size_t>(k)] - k >= kMinSkip)
      rays_.skip_end[static_cast<std::size_t>(k)] = end[static_cast<std::size_t>(k)];
  }
}

std::size_t SpatialGoals::paddedIndex(int X, int Y) const {
  return (static_cast<std::size_t>(X % stride_) * padded_height_ + static_cast<std::size_t>(Y)) *
             static_cast<std::size_t>(pitch_) +
         static_cast<std::size_t>(X / stride_);
}

double SpatialGoals::radiusCells(const GridGeometry& g) const {
  // r_sensor in cells, at most the grid's diagonal (plus a margin): every cell of δ(r_sensor, ν)
  // that can count lies in the grid, so a longer radius sees the same cells, while the padding
  // below grows with its square (sensor_range = 1e4 m once asked for 10^11 floats).
  return std::min(options_.sensor_range / g.resolution,
                  std::hypot(static_cast<double>(g.width), static_cast<double>(g.height)) + 2.0);
}

void SpatialGoals::preparePadded(const ElevationGrid& grid, const Layer& cell_gain, int stride) {
  const auto& g = grid.geometry();
  const double radius_cells = radiusCells(g);
  stride_ = std::max(stride, 1);
  pad_ = (static_cast<int>(std::ceil(radius_cells)) + 2 + stride_ - 1) / stride_ * stride_;
  padded_height_ = g.height + 2 * pad_;
  const int padded_width = g.width + 2 * pad_;
  pitch_ = (padded_width + stride_ - 1) / stride_ + kLanes;
  const auto n = static_cast<std::size_t>(stride_) * padded_height_ * pitch_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pad_hg_.assign(n, 0.0f);
  pad_blk_.assign(n, nan);
  pad_ublk_.assign(n, nan);
  const float* h = grid.elevation().data();
  const float* var = grid.elevationVariance().data();
  const float* pass = grid.passability().data();
  const float* cg = cell_gain.data();
  const float* unobs = grid.unobservable().data();
  const float inf = std::numeric_limits<float>::infinity();
  const auto k = static_cast<float>(options_.blocker_sigmas);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int i = iy * g.width + ix;
      const std::size_t p = paddedIndex(ix + pad_, iy + pad_);
      if (std::isfinite(h[i])) {
        pad_hg_[p] = h[i];
        pad_blk_[p] = blockerHeight(h[i], var[i], pass[i], k);
      } else {
        pad_hg_[p] = cg[i];
        pad_ublk_[p] = unobs[i] != 0.0f ? inf : unknownBlockerHeight(grid, ix, iy);
      }
    }
  // Summed-area table of counting cells, in padded (fine) coordinates.
  const int sat_pitch = padded_width + 1;
  counting_sat_.assign(static_cast<std::size_t>(sat_pitch) * (padded_height_ + 1), 0);
  for (int Y = 0; Y < padded_height_; ++Y) {
    std::int32_t row = 0;
    const int iy = Y - pad_;
    for (int X = 0; X < padded_width; ++X) {
      const int ix = X - pad_;
      if (iy >= 0 && iy < g.height && ix >= 0 && ix < g.width &&
          !std::isfinite(h[iy * g.width + ix]) && cg[iy * g.width + ix] > 0.0f)
        ++row;
      counting_sat_[static_cast<std::size_t>(Y + 1) * sat_pitch + X + 1] =
          counting_sat_[static_cast<std::size_t>(Y) * sat_pitch + X + 1] + row;
    }
  }
  // The trie is cached for one (radius, resolution); its offsets follow the padded layout.
  if (rays_.radius_cells != radius_cells || rays_.resolution != g.resolution) {
    prepareRays(radius_cells, g.resolution);
    stack_.assign(static_cast<std::size_t>(rays_.max_depth + 1) * 32, 0.0f);
    rays_.layout = {-1, -1, -1};
  }
  const std::array<int, 3> layout{stride_, padded_height_, pitch_};
  if (rays_.layout != layout) {
    rays_.offset.resize(rays_.dx.size());
    for (std::size_t s = 0; s < rays_.dx.size(); ++s) {
      // Cell (X0 + dx, Y0 + dy) relative to a lattice cell X0 ≡ 0 (mod stride).
      const int dx = rays_.dx[s], dy = rays_.dy[s];
      const int pm = ((dx % stride_) + stride_) % stride_;
      const int fd = (dx - pm) / stride_;
      rays_.offset[s] = (pm * padded_height_ + dy) * pitch_ + fd;
    }
    rays_.layout = layout;
  }
}

Layer SpatialGoals::computeInformationGain(const ElevationGrid& grid, const Layer& cell_gain,
                                           const Layer& candidates) {
  const auto& g = grid.geometry();
  const int w = g.width, hgt = g.height;
  if (candidates.rows() != w || candidates.cols() != hgt)
    throw InvalidInput("spatial goals: candidate layer is " + std::to_string(candidates.rows()) +
                       " x " + std::to_string(candidates.cols()) + ", the grid " +
                       std::to_string(w) + " x " + std::to_string(hgt));
  Layer out = Layer::Zero(w, hgt);
  visible_count_ = Layer::Zero(w, hgt);
  const int s = std::max(options_.gain_stride, 1);
  preparePadded(grid, cell_gain, s);
  const double radius_cells = radiusCells(g);

  // Only candidates within r_sensor (plus the lattice spacing) of a counting cell gain anything.
  cv::Mat counting(hgt, w, CV_8U);
  bool any_counting = false;
  const float* cg = cell_gain.data();
  for (int i = 0; i < w * hgt; ++i) {
    const bool c = cg[i] > 0.0f;
    counting.data[i] = c ? 0 : 255;
    any_counting |= c;
  }
  if (!any_counting) return out;
  cv::Mat dist;
  cv::distanceTransform(counting, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);

  const float* h = grid.elevation().data();
  const float* cand = candidates.data();
  const float* dist_p = dist.ptr<float>();
  const auto cam = static_cast<float>(options_.camera_height);
  const auto reach = static_cast<float>(radius_cells + 1.5 * (s - 1) + 1e-6);
  // Lattice block (bx, by) covers cells [bx·s, bx·s + s) × [by·s, by·s + s) and is sensed from its
  // lattice cell (bx·s, by·s); it is active when that cell is known and the block holds a
  // candidate within reach of a counting cell.
  const int bw = (w + s - 1) / s, bh = (hgt + s - 1) / s;
  auto blockActive = [&](int bx, int by) {
    const int x0 = bx * s, y0 = by * s;
    if (!std::isfinite(h[y0 * w + x0])) return false;
    for (int y = y0; y < std::min(y0 + s, hgt); ++y)
      for (int x = x0; x < std::min(x0 + s, w); ++x) {
        const int i = y * w + x;
        if (cand[i] > 0.5f && std::isfinite(h[i]) && dist_p[i] <= reach) return true;
      }
    return false;
  };
  const auto n_nodes = static_cast<std::int32_t>(rays_.dx.size());
  float* oc = visible_count_.data();
  float* o = out.data();
  // Rows of lattice blocks are independent: each writes only its own cells, and each worker
  // marches its rays on its own stack, so the gain is the same for any number of workers.
  const std::size_t stack_size = static_cast<std::size_t>(rays_.max_depth + 1) * 32;
  const int workers = std::min(resolveThreads(options_.threads), std::max(bh, 1));
  if (stack_.size() < stack_size * static_cast<std::size_t>(workers))
    stack_.assign(stack_size * static_cast<std::size_t>(workers), 0.0f);
  parallelFor(static_cast<std::size_t>(bh), workers, [&](std::size_t row, std::size_t worker) {
    const int by = static_cast<int>(row);
    float* stack = stack_.data() + stack_size * worker;
    alignas(32) float zo[kLanes], h0[kLanes], acc[kLanes], cnt[kLanes];
    std::vector<std::uint8_t> row_active(static_cast<std::size_t>(bw) + kLanes, 0);
    for (int bx = 0; bx < bw; ++bx) row_active[static_cast<std::size_t>(bx)] = blockActive(bx, by);
    const int y0 = by * s;
    int bx = 0;
    while (bx < bw) {
      if (!row_active[static_cast<std::size_t>(bx)]) {
        ++bx;
        continue;
      }
      for (int l = 0; l < kLanes; ++l) {
        const bool on = row_active[static_cast<std::size_t>(bx + l)] != 0;
        const float hl = on ? h[y0 * w + (bx + l) * s] : std::numeric_limits<float>::quiet_NaN();
        h0[l] = hl;
        zo[l] = hl + cam;
      }
      const std::size_t base = paddedIndex(bx * s + pad_, y0 + pad_);
      viewshedLanes(pad_hg_.data() + base, pad_blk_.data() + base, pad_ublk_.data() + base,
                    rays_.offset.data(), rays_.inv_far.data(), rays_.inv_near.data(),
                    rays_.target_inv.data(), rays_.depth.data(), rays_.branch.data(),
                    rays_.skip_end.data(), rays_.box.data(), counting_sat_.data(),
                    g.width + 2 * pad_ + 1, bx * s + pad_, y0 + pad_, (kLanes - 1) * s, n_nodes, zo,
                    h0, stack, acc, cnt);
      for (int l = 0; l < kLanes && bx + l < bw; ++l) {
        if (!row_active[static_cast<std::size_t>(bx + l)]) continue;
        const int x0 = (bx + l) * s;
        for (int y = y0; y < std::min(y0 + s, hgt); ++y)
          for (int x = x0; x < std::min(x0 + s, w); ++x) {
            const int i = y * w + x;
            if (cand[i] > 0.5f && std::isfinite(h[i])) {
              o[i] = acc[l];
              oc[i] = cnt[l];
            }
          }
      }
      bx += kLanes;
    }
  });
  return out;
}

CellIndex SpatialGoals::sensingCell(const ElevationGrid& grid, const CellIndex& cell) const {
  const int s = std::max(options_.gain_stride, 1);
  const CellIndex lattice((cell.x() / s) * s, (cell.y() / s) * s);
  return grid.isKnown(lattice) ? lattice : cell;
}

void SpatialGoals::forEachObservable(const ElevationGrid& grid, const Layer& cell_gain,
                                     const CellIndex& from,
                                     const std::function<void(const CellIndex&, float)>& visit) {
  walkObservable(grid, cell_gain, from,
                 [&](const CellIndex& c, float gain, bool) { visit(c, gain); });
}

void SpatialGoals::walkObservable(const ElevationGrid& grid, const Layer& cell_gain,
                                  const CellIndex& from,
                                  const std::function<void(const CellIndex&, float, bool)>& visit) {
  if (!grid.isKnown(from)) return;
  preparePadded(grid, cell_gain, 1);
  walkPrepared(grid, from, visit);
}

void SpatialGoals::walkPrepared(
    const ElevationGrid& grid, const CellIndex& from,
    const std::function<void(const CellIndex&, float, bool)>& visit) const {
  const auto& g = grid.geometry();
  if (!grid.isKnown(from)) return;
  const float h0 = grid.elevation()(from.x(), from.y());
  const float zo = h0 + static_cast<float>(options_.camera_height);
  const std::size_t base = paddedIndex(from.x() + pad_, from.y() + pad_);
  // The same trie walk as viewshedLanes, one lane.
  std::vector<float> max_slope(static_cast<std::size_t>(rays_.max_depth) + 1);
  std::vector<float> last_h(max_slope.size());
  // clear[d]: no counting unknown cell lies on the ray before depth d + 1.
  std::vector<std::uint8_t> clear(max_slope.size());
  max_slope[0] = -std::numeric_limits<float>::infinity();
  last_h[0] = h0;
  clear[0] = 1;
  for (std::size_t k = 0; k < rays_.dx.size(); ++k) {
    const auto d = static_cast<std::size_t>(rays_.depth[k]);
    const std::size_t i = base + static_cast<std::size_t>(rays_.offset[k]);
    const float is = rays_.inv_dist[k];
    const float hg = pad_hg_[i], b = pad_blk_[i];
    const bool known = b == b;
    if (!known && rays_.owner[k] != 0.0f && hg > 0.0f &&
        (targetHeight(last_h[d - 1], h0) - zo) * is >= max_slope[d - 1]) {
      const CellIndex c(from.x() + rays_.dx[k], from.y() + rays_.dy[k]);
      if (g.contains(c)) visit(c, hg, clear[d - 1] != 0);
    }
    clear[d] = clear[d - 1] != 0 && (known || !(hg > 0.0f)) ? 1 : 0;
    // One blocking height per cell, as in the kernel; NaN (no blocker) never wins a comparison.
    const float bs =
        blockerSlope(known ? b : pad_ublk_[i], zo, rays_.inv_far[k], rays_.inv_near[k]);
    max_slope[d] = bs > max_slope[d - 1] ? bs : max_slope[d - 1];
    last_h[d] = known ? hg : last_h[d - 1];
  }
}

bool SpatialGoals::observable(const ElevationGrid& grid, const CellIndex& from,
                              const CellIndex& to) const {
  const auto& g = grid.geometry();
  if (!grid.isKnown(from) || !g.contains(to)) return false;
  const float* h = grid.elevation().data();
  const float* var = grid.elevationVariance().data();
  const float* pass = grid.passability().data();
  const float h0 = h[g.linear(from)];
  const float zo = h0 + static_cast<float>(options_.camera_height);
  const auto k = static_cast<float>(options_.blocker_sigmas);
  const int tx = to.x() - from.x(), ty = to.y() - from.y();
  if (tx == 0 && ty == 0) return true;
  float max_slope = -std::numeric_limits<float>::infinity();
  float last_h = h0;
  bool visible = false;
  traverse(tx, ty, [&](int cx, int cy) {
    const int x = from.x() + cx, y = from.y() + cy;
    const double dist = g.resolution * std::hypot(cx, cy);
    const auto is = static_cast<float>(1.0 / dist);
    if (cx == tx && cy == ty) {
      visible = (targetHeight(last_h, h0) - zo) * is >= max_slope;
      return false;
    }
    if (!g.contains(x, y)) return true;  // outside the grid: unknown, does not block
    const int i = g.linear(x, y);
    const auto inv_far = static_cast<float>(1.0 / (dist + 0.5 * g.resolution));
    const auto inv_near =
        static_cast<float>(1.0 / std::max(dist - 0.5 * g.resolution, 0.5 * g.resolution));
    const bool known = std::isfinite(h[i]);
    const float b = known                               ? blockerHeight(h[i], var[i], pass[i], k)
                    : grid.unobservable()(x, y) != 0.0f ? std::numeric_limits<float>::infinity()
                                                        : unknownBlockerHeight(grid, x, y);
    const float bs = blockerSlope(b, zo, inv_far, inv_near);
    if (bs > max_slope) max_slope = bs;  // NaN (no blocker) never wins
    if (known) last_h = h[i];
    return true;
  });
  return visible;
}

Layer SpatialGoals::computeInformationGainNaive(const ElevationGrid& grid, const Layer& cell_gain,
                                                const Layer& candidates) const {
  const auto& g = grid.geometry();
  const int w = g.width, hgt = g.height;
  Layer out = Layer::Zero(w, hgt);
  const double rc = options_.sensor_range / g.resolution;
  const int R = static_cast<int>(std::floor(rc + 1e-9));
  const double r2 = rc * rc + 1e-9;
  const float* h = grid.elevation().data();
  const float* cand = candidates.data();
  for (int iy = 0; iy < hgt; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      if (!(cand[iy * w + ix] > 0.5f) || !std::isfinite(h[iy * w + ix])) continue;
      float sum = 0.0f;
      for (int y = std::max(iy - R, 0); y <= std::min(iy + R, hgt - 1); ++y)
        for (int x = std::max(ix - R, 0); x <= std::min(ix + R, w - 1); ++x) {
          const double dx = x - ix, dy = y - iy;
          if (dx * dx + dy * dy > r2) continue;
          const float gv = cell_gain(x, y);
          if (gv > 0.0f && observable(grid, CellIndex(ix, iy), CellIndex(x, y))) sum += gv;
        }
      out(ix, iy) = sum;
    }
  return out;
}

std::vector<CellIndex> SpatialGoals::clusterRepresentatives(const Layer& gain, double radius_cells,
                                                            int min_cells) {
  const int w = static_cast<int>(gain.rows()), hgt = static_cast<int>(gain.cols());
  const float* gv = gain.data();
  std::vector<std::int32_t> order;
  for (int i = 0; i < w * hgt; ++i)
    if (gv[i] > 0.0f) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return gv[a] > gv[b] || (gv[a] == gv[b] && a < b);
  });
  std::vector<std::uint8_t> in_e(static_cast<std::size_t>(w) * hgt, 0);
  for (const auto i : order) in_e[static_cast<std::size_t>(i)] = 1;
  const int R = static_cast<int>(std::floor(std::max(radius_cells, 0.0) + 1e-9));
  const double r2 = radius_cells * radius_cells + 1e-9;
  std::vector<CellIndex> goals;
  for (const auto i : order) {
    if (!in_e[static_cast<std::size_t>(i)]) continue;
    const int cx = i % w, cy = i / w;
    int members = 0;
    for (int y = std::max(cy - R, 0); y <= std::min(cy + R, hgt - 1); ++y)
      for (int x = std::max(cx - R, 0); x <= std::min(cx + R, w - 1); ++x) {
        const double dx = x - cx, dy = y - cy;
        auto& flag = in_e[static_cast<std::size_t>(y) * w + x];
        if (flag && dx * dx + dy * dy <= r2) {
          flag = 0;
          ++members;
        }
      }
    if (members >= min_cells) goals.emplace_back(cx, cy);
  }
  return goals;
}

std::vector<CellIndex> SpatialGoals::identify(const ElevationGrid& grid, const Layer& candidates,
                                              const std::array<double, 4>& bounds_xyxy) {
  if (bounds_xyxy[0] > bounds_xyxy[2] || bounds_xyxy[1] > bounds_xyxy[3])
    throw InvalidConfig("bounds: xmin > xmax or ymin > ymax (" + formatNumber(bounds_xyxy[0]) +
                        ", " + formatNumber(bounds_xyxy[1]) + ", " + formatNumber(bounds_xyxy[2]) +
                        ", " + formatNumber(bounds_xyxy[3]) + ")");
  bounds_ = bounds_xyxy;
  // Decision: method-notes §3 drops informative patches under c_min_cells by clustering the
  // candidate cells, which works for a 2.5 m sensor; with the large scenario's 10 m ring, one
  // unknown speck gives hundreds of candidates gain, so a robot chased specks between turf tufts
  // for 2500 s of one run. The rule is applied to the unknown cells themselves, with the same
  // c_min_cells.
  cell_gain_ = computeCellGain(grid, bounds_xyxy, options_.cluster_min_cells);
  if (retired_viewpoints_.empty()) {
    information_gain_ = computeInformationGain(grid, cell_gain_, candidates);
  } else {
    // Retired viewpoints (retire): no candidate within c_radius of one becomes a goal again.
    Layer open = candidates;
    const auto& g = grid.geometry();
    const double rc = options_.cluster_radius / g.resolution;
    const int R = static_cast<int>(std::floor(rc + 1e-9));
    const double r2 = rc * rc + 1e-9;
    for (const auto& v : retired_viewpoints_)
      for (int y = std::max(v.y() - R, 0); y <= std::min(v.y() + R, g.height - 1); ++y)
        for (int x = std::max(v.x() - R, 0); x <= std::min(v.x() + R, g.width - 1); ++x) {
          const double dx = x - v.x(), dy = y - v.y();
          if (dx * dx + dy * dy <= r2) open(x, y) = 0.0f;
        }
    information_gain_ = computeInformationGain(grid, cell_gain_, open);
  }
  // Decision: a candidate that would see fewer than c_min_cells unknown cells gains nothing —
  // Algorithm 3's "informative patches smaller than c_min_cells are noise" applied to what a
  // viewpoint sees. Without it, on courtyard-large, 69 of a run's 119 retired goals expected to
  // see one to five cells (a box's far corner, the end of a turf shadow), and each cost a walk and
  // a look-around before its retirement.
  const float min_seen = static_cast<float>(options_.cluster_min_cells);
  for (Eigen::Index i = 0; i < information_gain_.size(); ++i)
    if (visible_count_.data()[i] < min_seen) information_gain_.data()[i] = 0.0f;
  goals_ = clusterRepresentatives(information_gain_,
                                  options_.cluster_radius / grid.geometry().resolution,
                                  options_.cluster_min_cells);
  // Decision (the paper is silent; docs/decisions/mapping.md, "Redundant goals"): Algorithm 3
  // puts a representative every c_radius wherever a candidate sees unknown cells, and with the
  // large scenario's 10 m ring that is everywhere within 10 m of the unknown. The GTSP then
  // toured every 2 m of the known area: on courtyard-large (seed 1, spatial-only) 26–44 goals at
  // a time, most of them seeing only cells that a better goal sees too, and the robot crept
  // through the brown-green turf from one to the next for 600 s. On courtyard-small the 0.5 m
  // representatives overlapped too, and the GTSP walked to goals the next frames would clear.
  // A goal now has to add cells.
  if (options_.min_new_cells > 0)
    goals_ = dropRedundant(grid, cell_gain_, goals_, options_.min_new_cells);
  return goals_;
}

std::vector<CellIndex> SpatialGoals::dropRedundant(const ElevationGrid& grid,
                                                   const Layer& cell_gain,
                                                   const std::vector<CellIndex>& goals,
                                                   int min_new_cells) {
  if (goals.empty()) return goals;
  const GridGeometry& g = grid.geometry();
  // The goals' observable cells, walked on `threads` workers from one preparation of the padded
  // copies (each walk only reads them); then, in the goals' order, the cells no kept goal saw.
  preparePadded(grid, cell_gain, 1);
  std::vector<std::vector<std::size_t>> seen(goals.size());
  parallelFor(goals.size(), options_.threads, [&](std::size_t k, std::size_t) {
    walkPrepared(grid, sensingCell(grid, goals[k]), [&](const CellIndex& c, float, bool) {
      seen[k].push_back(static_cast<std::size_t>(g.linear(c)));
    });
  });
  std::vector<std::uint8_t> covered(static_cast<std::size_t>(g.width) * g.height, 0);
  std::vector<std::size_t> fresh;
  std::vector<CellIndex> kept;
  for (std::size_t k = 0; k < goals.size(); ++k) {
    fresh.clear();
    for (const std::size_t i : seen[k])
      if (!covered[i]) fresh.push_back(i);
    // The best goal always stays, so a filter stricter than c_min_cells cannot end exploration.
    if (!kept.empty() && static_cast<int>(fresh.size()) < min_new_cells) continue;
    for (const auto i : fresh) covered[i] = 1;
    kept.push_back(goals[k]);
  }
  return kept;
}

std::size_t SpatialGoals::retire(const CellIndex& goal, ElevationGrid& grid) {
  // Decision (method-notes §9 marks every cell the goal counted): only the cells the sensor had a
  // clear line to are marked, those whose ray crossed no counting unknown cell on the way. On
  // courtyard-large, viewpoints outside the building counted ~1000 room cells through the
  // unmapped cells of its wall (the ring maps a wall's top only where it sees the face nearly
  // square, unknownBlockerHeight); marking them all left 1453 cells of a room unexplored in one
  // run, and no later goal, not even at its door, gained from them. A cell seen along a clear line
  // that returned nothing most likely stands taller than the sensor (a wall or box top), so marked
  // cells block rays (preparePadded, observable): the room behind such a wall stops counting for
  // viewpoints outside it, and stays counting for viewpoints that see it through the door. The
  // viewpoint itself is retired too (identify), so a goal whose remaining cells hide behind
  // unmarked unknown cells is not chosen again and exploration still ends.
  const Layer gain = computeCellGain(grid, bounds_, options_.cluster_min_cells);
  std::vector<CellIndex> cells;
  walkObservable(grid, gain, sensingCell(grid, goal), [&](const CellIndex& c, float, bool clear) {
    if (clear) cells.push_back(c);
  });
  for (const auto& c : cells) grid.markUnobservable(c);
  retired_viewpoints_.push_back(goal);
  return cells.size();
}

}  // namespace travex::mapping
