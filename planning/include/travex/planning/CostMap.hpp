#pragma once
// Per-metre planning cost layers built from the per-gait cost predictions (paper Section 4.3,
// Eq. 12, 13 and the c_loss distance transform; method-notes.md §9) or the flat baseline (Eq. 5).
//
// Composition (method-notes §9), for the learned model:
//   ĉ(ν)      = min_g ĉ_{C^g}(ν)                               best-gait cost, Eq. 13
//   ĉ_fp(ν)   = max_{ν' ∈ δ(r_robot, ν)} ĉ(ν')                 footprint cost, Eq. 12
//   c_plan(ν) = max_{ν'} [ĉ_fp(ν') − c_loss · ‖ν − ν'‖]        distance transform (ν' = ν included)
//   c_plan(ν) = +inf where ν is not a valid robot position
// and, for walking (Algorithm 4), g_walk(ν) = argmin_g max_{ν' ∈ δ(r_robot, ν)} ĉ_{C^g}(ν') —
// a footprint max per gait, then the min, the other order than for c_plan, as the paper has it.
//
// Decisions where the paper is silent (also in docs/decisions/planning.md):
// - "Known" cells K are the cells covered by the footprint disc of some valid robot position (all
//   known and passable by construction). A cell of K with no prediction for a gait (NaN) is given
//   c_max for that gait, as Eq. 18 does for cells without a class. Cells outside K keep NaN and
//   are ignored by every max (unknown cells are not known to be costly; obstacles are handled by
//   the valid-position mask).
// - The distance transform is an exact two-pass sweep of the 5×5 chamfer metric with Euclidean
//   local weights (steps 1, √2, √5 cells). Its distance d_ch satisfies ‖Δ‖ ≤ d_ch ≤ 1.0275·‖Δ‖
//   (equality along the 16 mask directions), so c_plan is never above the exact Euclidean cone
//   value and at most 0.0275·c_loss·‖ν − ν*‖ below it (ν* the maximising source).
//   It is computed over all cells with a finite ĉ_fp, i.e. it spreads across obstacles and
//   unknown cells (the cone is a geometric margin, not a path distance).
// - c_loss = 0 switches the distance transform off (c_plan = ĉ_fp on valid cells).
// - Ties in argmin pick the smallest gait id. Gait layers hold -1 where no gait has a value.
//
// CostMap is a value type (rule of zero). Construction costs a few OpenCV dilations plus one
// two-pass sweep: O(cells · (disc + 16)), a few ms on 200 × 250 cells.

#include <cmath>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::planning {

/// Parameters of the cost-map composition (Table 3 values for the small profile as defaults).
struct CostMapOptions {
  double robot_radius = 0.25;  ///< [m] r_robot, footprint radius (Eq. 12), ≥ 0
  /// [1/m] c_loss, per-metre loss of the distance transform, ≥ 0; 0 switches the transform off
  /// (read literally, a zero loss would raise every cell to the map's maximum cost).
  double cost_loss = 10.0;
  double v_max = 0.05;     ///< [m/s] v_max, the flat baseline's speed (Eq. 5), > 0
  double cost_max = 20.0;  ///< c_max: the cost of known cells with no prediction (Eq. 18), > 0
  /// [m] radius of the footprint maximum of Eq. 12 in the planning cost; < 0 = robot_radius (the
  /// paper). The valid robot positions always use robot_radius.
  double cost_radius = -1.0;

  /// Reads robot_radius, cost_loss, v_max and cost_max. @throws InvalidConfig (see validate()).
  static CostMapOptions fromParameters(const Parameters& p);
  /// @throws InvalidConfig naming the first out-of-range option.
  void validate() const;
};

/// Planning and gait-selection layers on one grid. Invariants: every layer has the size of
/// geometry(); planningCost() is finite (> 0 when all predictions are > 0) exactly at valid robot
/// positions and +inf elsewhere.
class CostMap {
 public:
  CostMap() = default;

  /// Learned cost map from per-gait cost predictions ĉ_{C^g} (NaN = no prediction).
  /// @param gait_costs one Layer per gait (index = GaitId), per-metre costs ≥ 0 or NaN; ≥ 1 gait
  /// @param valid      valid robot positions (1/0), e.g. from validRobotPositions()
  /// @param g          grid geometry of all layers
  /// @param options    composition parameters
  /// @throws InvalidInput for no gaits, a layer size that differs from g, or a negative or
  ///         infinite cost; InvalidConfig for bad options.
  static CostMap fromGaitCosts(const std::vector<Layer>& gait_costs, const Layer& valid,
                               const GridGeometry& g, const CostMapOptions& options);

  /// Flat baseline (Eq. 5): c = 1/v_max at every valid robot position, +inf elsewhere. No gait
  /// layers (the baseline's gait is reactive): bestGait() and walkingGait() hold -1, the cost
  /// layers 1/v_max on valid cells and NaN elsewhere.
  /// @throws InvalidInput for a size mismatch; InvalidConfig for bad options.
  static CostMap flat(const Layer& valid, const GridGeometry& g, const CostMapOptions& options);

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const CostMapOptions& options() const { return options_; }
  [[nodiscard]] bool isFlat() const { return flat_; }
  [[nodiscard]] int gaitCount() const { return gait_count_; }

  /// c_plan [per metre, e.g. s/m]: the per-metre cost of leaving a cell (Eq. 4); +inf where the
  /// robot's centre may not go.
  [[nodiscard]] const Layer& planningCost() const { return planning_cost_; }
  /// ĉ(ν) = min_g ĉ_{C^g}(ν) (Eq. 13), with c_max for unpredicted cells of K; NaN outside K.
  [[nodiscard]] const Layer& bestGaitCost() const { return best_gait_cost_; }
  /// argmin of Eq. 13 per cell (-1 where no gait has a value).
  [[nodiscard]] const IntLayer& bestGait() const { return best_gait_; }
  /// ĉ_fp (Eq. 12): footprint max of bestGaitCost() (NaN where the disc holds no value).
  [[nodiscard]] const Layer& footprintCost() const { return footprint_cost_; }
  /// Gait for walking (Algorithm 4): argmin_g of the footprint max of ĉ_{C^g} (-1 where none).
  [[nodiscard]] const IntLayer& walkingGait() const { return walking_gait_; }
  /// The smallest finite planningCost() (+inf when no cell is valid): A*'s heuristic scale.
  [[nodiscard]] double minPlanningCost() const { return min_planning_cost_; }
  /// Whether the robot's centre may stand at c (inside the grid and planningCost finite).
  [[nodiscard]] bool isValid(const CellIndex& c) const {
    return geometry_.contains(c) && std::isfinite(planning_cost_(c.x(), c.y()));
  }

 private:
  GridGeometry geometry_;
  CostMapOptions options_;
  bool flat_ = false;
  int gait_count_ = 0;
  Layer planning_cost_, best_gait_cost_, footprint_cost_;
  IntLayer best_gait_, walking_gait_;
  double min_planning_cost_ = 0.0;
};

/// Max-plus distance transform: out(ν) = max_{ν'} [f(ν') − slope · d_ch(ν, ν')] with d_ch the
/// 5×5 chamfer distance in metres (see the file comment for its error bound), computed by an exact
/// two-pass raster sweep. NaN cells of f are not sources (they receive values from sources; cells
/// that no source reaches, i.e. all of f NaN, stay NaN).
/// @param f         per-cell values, size (g.width, g.height)
/// @param g         grid geometry
/// @param slope     [value per metre] c_loss ≥ 0
/// @throws InvalidInput for a size mismatch; InvalidConfig for a negative slope.
[[nodiscard]] Layer coneDilation(const Layer& f, const GridGeometry& g, double slope);

/// The 5×5 chamfer distance [m] between cells offset by (dx, dy) on cells of size `resolution`:
/// the length of the cheapest path of steps (±1,0),(0,±1),(±1,±1),(±2,±1),(±1,±2) weighted by
/// their Euclidean length. Used by coneDilation() and its tests.
[[nodiscard]] double chamferDistance(int dx, int dy, double resolution);

}  // namespace travex::planning
