#pragma once
// Cheapest paths on the 8-connected cell grid (paper Section 3, Eq. 1–4) and the site-to-site
// cost matrix D of Eq. 6.
//
// Graph: one node per cell with a finite per-metre planning cost c_plan (a valid robot position,
// CostMap::planningCost()). Moving from ν_a to an 8-neighbour ν_b costs (Eq. 4)
//   ‖(ν_a, ν_b)‖ · c_plan(ν_a),   ‖(ν_a, ν_b)‖ ∈ {d_ν, √2·d_ν},
// i.e. the per-metre cost of the cell being left, so costs are asymmetric: D(a, b) ≠ D(b, a) in
// general. Corner rule (decision, docs/decisions/planning.md): a diagonal move is allowed only when
// both cells it passes between (ν_a + (dx, 0) and ν_a + (0, dy)) are valid as well, so the centre
// never cuts the corner of an invalid cell; with the footprint erosion this keeps the disc off the
// obstacle cells that the two orthogonal neighbours' discs avoid.
//
// Search: Dijkstra and A* (octile distance × d_ν × min c_plan, admissible and consistent) over
// padded linear indices with precomputed neighbour offsets and per-cell move masks, a flat cost
// array and a binary heap with lazy deletion: O(n log n) per search, n = cells.
// The one-to-many searches (distanceMatrix, costsFrom, reachableMask) use by default an exact
// bucket queue (Dial's algorithm with bucket width Δ just below the smallest move cost): every
// relaxation lands in a strictly later bucket, so each bucket's nodes are final when it is
// reached and the result is Dijkstra's. It is O(n + D/Δ) with D the largest cost found, and is
// used only when the smallest per-metre cost is > 0 and the ratio of largest to smallest move
// cost keeps the circular bucket array ≤ 4096 buckets (c_max / c_min ≲ 2900); otherwise the
// binary heap is used.
// A GridPlanner is a value (it copies the cost layer); its const queries allocate their own
// scratch and may run concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/planning/CostMap.hpp"

namespace travex::planning {

/// Outcome of a point-to-point query.
enum class PathStatus {
  Found,         ///< a cheapest path was found
  StartInvalid,  ///< the start is outside the grid or not a valid robot position
  GoalInvalid,   ///< the goal is outside the grid or not a valid robot position
  Unreachable,   ///< both valid, but no path connects them
};
/// "found", "start invalid", "goal invalid", "unreachable".
[[nodiscard]] const char* toString(PathStatus s);

/// A cheapest path (Eq. 2) or the reason there is none.
struct PathResult {
  PathStatus status = PathStatus::Unreachable;
  std::vector<CellIndex> cells;  ///< start … goal inclusive, 8-neighbours; empty unless found()
  double cost = std::numeric_limits<double>::infinity();  ///< C(ψ) of Eq. 4; +inf unless found()
  int expanded = 0;  ///< nodes settled by the search (diagnostics)
  [[nodiscard]] bool found() const { return status == PathStatus::Found; }
};

/// Priority queue of the one-to-many searches.
enum class SearchQueue {
  Auto,        ///< the exact bucket queue where it applies, else the binary heap
  BinaryHeap,  ///< always the binary heap (the reference; used by the benchmark's baseline)
};

class GridPlanner {
 public:
  /// Plans on cost_map.planningCost().
  explicit GridPlanner(const CostMap& cost_map, SearchQueue queue = SearchQueue::Auto);
  /// Plans on a per-metre cost layer: finite values ≥ 0 are nodes, +inf and NaN are not.
  /// @throws InvalidInput for a size mismatch or a negative cost.
  GridPlanner(const Layer& planning_cost, const GridGeometry& g,
              SearchQueue queue = SearchQueue::Auto);

  /// Whether the one-to-many searches run on the bucket queue.
  [[nodiscard]] bool usesBucketQueue() const { return bucket_count_ > 0; }

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  /// Whether c is inside the grid and a node (finite planning cost).
  [[nodiscard]] bool isValid(const CellIndex& c) const;
  /// Eq. 4 cost of one move a → b: +inf unless b is an allowed 8-neighbour move from a (both
  /// valid, corner rule for diagonals). 0 for a == b when a is valid.
  [[nodiscard]] double moveCost(const CellIndex& a, const CellIndex& b) const;
  /// Eq. 4 cost of a cell sequence: the sum of moveCost over consecutive cells (+inf if any move is
  /// not allowed; 0 for a single valid cell; +inf for an empty path).
  [[nodiscard]] double pathCost(const std::vector<CellIndex>& cells) const;

  /// Cheapest path by Dijkstra's algorithm (stops when the goal is settled).
  [[nodiscard]] PathResult dijkstra(const CellIndex& start, const CellIndex& goal) const;
  /// Cheapest path by A* with the octile heuristic; same cost as dijkstra(), fewer expansions.
  [[nodiscard]] PathResult aStar(const CellIndex& start, const CellIndex& goal) const;

  /// D(i, j) = cost of the cheapest path sources[i] → targets[j] (Eq. 6): one Dijkstra per source
  /// that stops once every target is settled. +inf when targets[j] cannot be reached or either
  /// end is invalid (never a made-up cost); 0 when sources[i] == targets[j] is valid. The
  /// sources' searches run on `threads` workers (0 = one per CPU this process may use); the matrix
  /// does not depend on their number.
  [[nodiscard]] Eigen::MatrixXd distanceMatrix(const std::vector<CellIndex>& sources,
                                               const std::vector<CellIndex>& targets,
                                               int threads = 1) const;
  /// Square matrix among `sites` (sources = targets), e.g. the robot followed by the goal sites.
  [[nodiscard]] Eigen::MatrixXd distanceMatrix(const std::vector<CellIndex>& sites,
                                               int threads = 1) const;

  /// Cheapest cost from `start` to every cell (full Dijkstra, no early exit), size (width,
  /// height); +inf where unreachable or invalid, all +inf for an invalid start.
  [[nodiscard]] Eigen::ArrayXXd costsFrom(const CellIndex& start) const;
  /// 1 at cells reachable from `start` (start included when valid), else 0.
  [[nodiscard]] Layer reachableMask(const CellIndex& start) const;

  /// The cells of `path` where its direction changes, plus both ends: consecutive kept cells are
  /// joined by straight runs of identical 8-neighbour moves (lossless; expand with the same moves).
  [[nodiscard]] static std::vector<CellIndex> straightSegments(const std::vector<CellIndex>& path);

 private:
  struct Search;
  [[nodiscard]] int padded(const CellIndex& c) const {
    return (c.y() + 1) * padded_width_ + c.x() + 1;
  }
  [[nodiscard]] CellIndex unpadded(int p) const {
    return CellIndex(p % padded_width_ - 1, p / padded_width_ - 1);
  }
  [[nodiscard]] PathResult pointToPoint(const CellIndex& start, const CellIndex& goal,
                                        bool use_heuristic) const;
  /// Dijkstra from padded index `source` on s until `stop(p)` is true for a settled p
  /// (stop == nullptr: never). Distances only (no parents). Returns the settled count.
  template <typename Stop>
  int oneToMany(int source, Search& s, Stop stop) const;
  /// Binary-heap Dijkstra (h ≡ 0) or A* (consistent h) from padded `source`, with parents.
  template <typename Heuristic, typename Stop>
  int heapSearch(int source, Search& s, Heuristic h, Stop stop) const;

  GridGeometry geometry_;
  int padded_width_ = 0, padded_height_ = 0;
  /// Per padded cell: c_plan · d_ν [cost of a straight move out of it]; +inf = not a node
  /// (including the one-cell border ring).
  std::vector<double> straight_cost_;
  std::vector<std::uint8_t> moves_;  ///< per padded cell: bit k set when move k is allowed
  int offset_[8] = {};               ///< padded linear offset of move k
  double min_cost_per_m_ = 0.0;      ///< smallest finite c_plan, A*'s heuristic scale
  int bucket_count_ = 0;             ///< circular bucket array size; 0 = use the binary heap
  double inv_bucket_width_ = 0.0;    ///< 1 / Δ [1/cost]
};

}  // namespace travex::planning
