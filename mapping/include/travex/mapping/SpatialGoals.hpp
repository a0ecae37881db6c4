#pragma once
// Spatial exploration goals Γ_P (paper Section 4.2, Algorithm 2 lines 4–5): the cell information
// gain I_cell (Eq. 10), the expected information gain I_model of sensing from a cell (Eq. 11) with
// ray-cast visibility in the elevation map (method-notes §2), and the clustering of the gain into a
// few entropy representatives (Algorithm 3, method-notes §3).

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/mapping/ElevationGrid.hpp"

namespace travex::mapping {

/// Exploration bounds [xmin, ymin, xmax, ymax] [m] that include everything.
inline constexpr std::array<double, 4> kNoBounds{
    -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
    std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};

/// Options of the spatial goal identification (Table 3 defaults of the small profile).
struct SpatialGoalOptions {
  double sensor_range = 2.5;    ///< r_sensor [m]: radius of δ(r_sensor, ν) in Eq. 11
  double cluster_radius = 0.5;  ///< c_radius [m] (Algorithm 3)
  int cluster_min_cells = 10;   ///< c_min_cells (Algorithm 3)
  double camera_height = 0.30;  ///< [m] sensor origin above the elevation of the sensing cell
  double blocker_sigmas =
      2.0;  ///< a known cell blocks only if it rises this many σ_h above the ray
  /// I_model is evaluated once per gain_stride × gain_stride block of cells, from the block's
  /// lower-left cell, and given to every candidate of the block (1 = every cell exactly).
  int gain_stride = 1;
  /// A representative is kept only if at least this many of the counting cells it observes are
  /// observed by no higher-gain kept goal (0 keeps every representative of Algorithm 3).
  int min_new_cells = 10;
  /// Workers of computeInformationGain (0 = one per CPU this process may use); the gain does not
  /// depend on it (each sensing cell's sum is one worker's).
  int threads = 1;

  /// From sensor_range, cluster_radius, cluster_min_cells, camera_height, gain_stride,
  /// spatial_goal_min_new_cells and threads.
  static SpatialGoalOptions fromParameters(const Parameters& p);
};

/// Identifies the spatial goals of the current map. Holds the last result (gain layers, goals)
/// and the retirement count; reusable across calls (buffers and ray tables are cached).
///
/// Visibility (method-notes §2, [R]; decisions in docs/decisions/mapping.md): the sensor sits at
/// o = (x_ν, y_ν, h(ν) + camera_height); an unknown target cell is assumed at
/// H = min(last known elevation on the ray, h(ν)); an intermediate cell c of blocker height b
/// blocks the ray if b > z_o + (H − z_o)·s/S, S the target's distance and s the distance of c's
/// far edge (b below the sensor) or near edge (b above it). b = h(c) − kσ_h(c)
/// (k = blocker_sigmas) for a known cell, h(c) for an obstacle cell (passability 0 on the grid's
/// last updatePassability), the highest obstacle 8-neighbour's h for an unknown cell beside one,
/// +∞ for an unknown cell marked unobservable (retire); other unknown cells never block. A
/// candidate that sees fewer than c_min_cells counting cells gains nothing. The fast path is a
/// radial viewshed: rays from the cell to every cell on the perimeter of the r_sensor disc, marched
/// with Amanatides–Woo steps while keeping the largest blocker slope; each disc cell is evaluated
/// on the one ray that passes through it closest to its centre direction (so every cell is counted
/// once). The rays are merged into a trie, so their shared first cells are marched once, and
/// sixteen neighbouring sensing cells are marched at once (SIMD, AVX2 when the CPU has it);
/// subtrees whose cells hold no counting cell are skipped. Complexity per identify: O(active
/// candidates · ~1.3·π·R²) with R the sensor range in cells; only candidates within r_sensor of a
/// counting cell are active.
class SpatialGoals {
 public:
  explicit SpatialGoals(const SpatialGoalOptions& options = {});

  [[nodiscard]] const SpatialGoalOptions& options() const { return options_; }

  /// Algorithm 2 lines 4–5 on the current map.
  /// @param grid  the elevation map M2.5D
  /// @param candidates  1 at valid robot positions reachable from the robot (the caller's planning
  ///        module computes them), 0 or NaN elsewhere; same size as the grid
  /// @param bounds_xyxy  exploration bounds [m]: unknown cells whose centre lies outside never
  /// count
  /// @return the goal cells Γ_P, highest gain first: Algorithm 3's representatives after the
  ///         redundancy filter (dropRedundant with options().min_new_cells; 0 skips it).
  /// @throws InvalidInput when candidates' size differs from the grid; InvalidConfig for bounds
  ///         with xmin > xmax or ymin > ymax.
  std::vector<CellIndex> identify(const ElevationGrid& grid, const Layer& candidates,
                                  const std::array<double, 4>& bounds_xyxy);

  /// I_model (Eq. 11) per active candidate cell of the last identify, 0 elsewhere and where the
  /// candidate sees fewer than c_min_cells counting unknown cells.
  [[nodiscard]] const Layer& informationGain() const { return information_gain_; }
  /// How many counting unknown cells each active candidate of the last identify sees.
  [[nodiscard]] const Layer& visibleUnknownCount() const { return visible_count_; }
  /// I_cell (Eq. 10) of the last identify: (k+1)/9 on counting unknown cells, 0 elsewhere.
  [[nodiscard]] const Layer& cellGain() const { return cell_gain_; }
  /// The goals of the last identify.
  [[nodiscard]] const std::vector<CellIndex>& goals() const { return goals_; }

  /// Retires a goal that did not clear (method-notes §9, narrowed): of the unknown cells its
  /// I_model counts on the current map (with the last identify's bounds), those on a clear line
  /// (no counting unknown cell between sensor and cell) are marked unobservable in `grid`, and
  /// from then on block rays like a wall; later identify calls offer no candidate within
  /// c_radius of the goal.
  /// @return the number of cells marked.
  std::size_t retire(const CellIndex& goal, ElevationGrid& grid);
  /// The goals retired so far, in order.
  [[nodiscard]] const std::vector<CellIndex>& retiredViewpoints() const {
    return retired_viewpoints_;
  }
  /// Number of goals retired so far.
  [[nodiscard]] std::size_t retiredCount() const { return retired_viewpoints_.size(); }

  // --- building blocks (public for tests and for the benchmark's baselines) ---

  /// Eq. 10: I_cell(ν') = (k(ν')+1)/9 for unknown cells inside the bounds that are not marked
  /// unobservable, k = unknown cells among the 8 neighbours inside the grid; 0 elsewhere.
  /// Such cells in an 8-connected patch of fewer than `min_patch_cells` (noise holes, occluded
  /// specks between turf tufts) count 0 too (method-notes §3: "informative patches smaller than
  /// 10 cells are dropped"; see identify()).
  [[nodiscard]] static Layer computeCellGain(const ElevationGrid& grid,
                                             const std::array<double, 4>& bounds_xyxy,
                                             int min_patch_cells = 1);

  /// Eq. 11 by the radial viewshed for every active candidate (the fast path of identify).
  [[nodiscard]] Layer computeInformationGain(const ElevationGrid& grid, const Layer& cell_gain,
                                             const Layer& candidates);

  /// Eq. 11 by one Amanatides–Woo ray per (candidate, target) pair: the baseline, O(R³).
  [[nodiscard]] Layer computeInformationGainNaive(const ElevationGrid& grid, const Layer& cell_gain,
                                                  const Layer& candidates) const;

  /// The counting cells observable from `from` by the radial viewshed, with their I_cell;
  /// their sum is informationGain() at `from` (when gain_stride is 1, else at its sensing cell).
  void forEachObservable(const ElevationGrid& grid, const Layer& cell_gain, const CellIndex& from,
                         const std::function<void(const CellIndex&, float)>& visit);

  /// The cell a candidate's I_model is sensed from: its block's lower-left cell when that is
  /// known (gain_stride > 1), else the cell itself.
  [[nodiscard]] CellIndex sensingCell(const ElevationGrid& grid, const CellIndex& cell) const;

  /// observable(ν, ν') of Eq. 11 on the segment from `from` to `to` (one Amanatides–Woo ray).
  [[nodiscard]] bool observable(const ElevationGrid& grid, const CellIndex& from,
                                const CellIndex& to) const;

  /// Algorithm 3 (method-notes §3): cells with gain > 0 sorted by gain; the best remaining cell
  /// takes every remaining cell within `radius_cells` of it and becomes a goal if they number at
  /// least `min_cells`. Ties are broken by the smaller linear index (deterministic).
  [[nodiscard]] static std::vector<CellIndex> clusterRepresentatives(const Layer& gain,
                                                                     double radius_cells,
                                                                     int min_cells);

  /// The redundancy filter of identify: walks `goals` (highest gain first) and keeps a goal when
  /// at least `min_new_cells` of the counting cells it observes (forEachObservable from its
  /// sensing cell) are observed by no goal kept before it.
  [[nodiscard]] std::vector<CellIndex> dropRedundant(const ElevationGrid& grid,
                                                     const Layer& cell_gain,
                                                     const std::vector<CellIndex>& goals,
                                                     int min_new_cells);

 private:
  /// The radial viewshed's rays for one sensor radius, merged into a trie (rays share their first
  /// cells, and the ray state there is the same) and stored in depth-first pre-order.
  struct RayTrie {
    double radius_cells = -1.0;
    double resolution = -1.0;          ///< [m] the inverse distances depend on it
    std::vector<std::int32_t> dx, dy;  ///< node cells relative to the sensing cell
    std::vector<std::int32_t> depth;   ///< steps from the sensing cell (≥ 1)
    std::vector<float> inv_dist;       ///< 1 / horizontal distance of the node's cell [1/m]
    /// 1 / distance of the node cell's far and near edge, D ± d_ν/2 [1/m]: a blocker below the
    /// sensor hides most where the ray leaves its top, one above it where the ray meets it.
    std::vector<float> inv_far, inv_near;
    std::vector<float> owner;          ///< 1 when the cell is evaluated at this node
    std::vector<std::uint8_t> branch;  ///< 1 when the node has more than one child
    /// Where a large sibling subtree may be skipped: the pre-order index after the subtree (0 =
    /// never tested) and the subtree's cell bounding box (dx_min, dx_max, dy_min, dy_max).
    std::vector<std::int32_t> skip_end, box;
    std::vector<float> target_inv;     ///< inv_dist where the node owns its cell, NaN elsewhere
    std::vector<std::int32_t> offset;  ///< index offset in the padded layout `layout`
    std::int32_t max_depth = 0;
    std::array<int, 3> layout{-1, -1, -1};  ///< (stride, padded height, pitch) of `offset`
  };
  /// forEachObservable, also telling each cell whether its ray crossed no counting unknown cell.
  void walkObservable(const ElevationGrid& grid, const Layer& cell_gain, const CellIndex& from,
                      const std::function<void(const CellIndex&, float, bool)>& visit);
  /// walkObservable on the padded copies of the last preparePadded(grid, cell_gain, 1): reads
  /// only, so several walks may run at once.
  void walkPrepared(const ElevationGrid& grid, const CellIndex& from,
                    const std::function<void(const CellIndex&, float, bool)>& visit) const;
  void prepareRays(double radius_cells, double resolution);
  void preparePadded(const ElevationGrid& grid, const Layer& cell_gain, int stride);
  /// r_sensor in cells, bounded by the grid's diagonal.
  [[nodiscard]] double radiusCells(const GridGeometry& g) const;
  /// Index of padded cell (X, Y) in the layout of `stride` column-decimated copies: copy X mod s
  /// holds the columns X ≡ (X mod s), so s-spaced sensing cells are adjacent SIMD lanes.
  [[nodiscard]] std::size_t paddedIndex(int X, int Y) const;

  SpatialGoalOptions options_;
  Layer information_gain_, cell_gain_, visible_count_;
  std::vector<CellIndex> goals_;
  std::array<double, 4> bounds_ = kNoBounds;
  std::vector<CellIndex> retired_viewpoints_;

  RayTrie rays_;
  // Padded copies of the grid: pad_hg_ holds the elevation of known cells and I_cell of unknown
  // ones (0 outside the grid); pad_blk_ holds h − kσ_h of known cells and NaN elsewhere;
  // pad_ublk_ the blocking height of unknown cells beside an obstacle, NaN elsewhere.
  std::vector<float> pad_hg_, pad_blk_, pad_ublk_, stack_;
  /// Summed-area table of the counting cells over the padded grid ((W+2·pad+1) × (H+2·pad+1)).
  std::vector<std::int32_t> counting_sat_;
  int pad_ = 0, pitch_ = 0, padded_height_ = 0, stride_ = 1;
};

}  // namespace travex::mapping
