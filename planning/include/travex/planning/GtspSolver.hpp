#pragma once
// Solvers for the GTSP (paper Section 4.1, method-notes §7): travex's own adaptive large
// neighbourhood search with local search (the default), an exact Held–Karp dynamic program for
// small instances, and the paper's greedy myopic baseline. No third-party solver code is used
// (design in docs/decisions/gtsp.md).
//
// Open paths: the explorer's tour starts at the robot and need not return; it is expressed, as in
// the paper, by zero-cost arcs back to the robot's node (w(i, robot) = 0), so the closed-tour
// optimum is the open-path optimum. `start_set` rotates the returned tour to begin at the robot.

#include <cstdint>
#include <optional>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/planning/GtspInstance.hpp"

namespace travex::planning {

enum class GtspMethod {
  Auto,    ///< Exact when setCount() ≤ exact_max_sets and the DP is small, else Alns
  Alns,    ///< adaptive large neighbourhood search + local search (heuristic)
  Exact,   ///< Held–Karp DP over sets × last node (optimal; small instances only)
  Greedy,  ///< myopic baseline: always go to the cheapest node of a not-yet-visited set
};

/// "auto", "alns", "exact", "greedy".
[[nodiscard]] const char* gtspMethodName(GtspMethod m);
/// @throws InvalidConfig naming `flag` for an unknown name.
[[nodiscard]] GtspMethod parseGtspMethod(const std::string& name, const std::string& flag);

/// Options of GtspSolver::solve. Defaults are the solver's own stopping rule (sized so that
/// GTSPLIB instances up to 200 nodes take well under 0.3 s; see docs/bench/gtsp.md).
struct GtspSolverOptions {
  GtspMethod method = GtspMethod::Auto;
  /// Search iterations over all trials (one destroy–repair–local-search round each); 0 = the
  /// automatic rule, autoIterations(). Runs on an iteration budget are reproducible for a seed.
  std::int64_t iterations = 0;
  /// [s] wall-clock cap; 0 = none. Only a cap: a run that hits it is not reproducible.
  double time_limit_s = 0.0;
  std::uint64_t seed = 1;
  /// Independent cold starts the iterations are split over; 0 = automatic (autoTrials()).
  int trials = 0;
  /// The returned tour begins with this set's node (the robot's set); −1 = no rotation.
  int start_set = -1;
  /// Auto runs the exact DP up to this many sets (when its work bound is small enough).
  int exact_max_sets = 12;
  /// Each round removes 1..r sets, r = max(2, min(max_removal, round(removal_fraction · m))).
  double removal_fraction = 0.5;
  int max_removal = 60;

  /// gtsp_iterations, gtsp_time_limit and gtsp_exact_max_sets from Planning.inc.
  [[nodiscard]] static GtspSolverOptions fromParameters(const Parameters& p);
};

/// A tour and how it was found.
struct GtspSolution {
  std::vector<int> tour;  ///< 0-based node ids, exactly one per set, in visiting order
  double cost = 0.0;      ///< closed-tour cost in the instance's weights (exact for integers)
  GtspMethod method = GtspMethod::Alns;  ///< the method that produced the tour
  bool optimal = false;                  ///< proven optimal (exact DP)
  bool stopped_by_time = false;          ///< the time cap cut the search short
  std::int64_t iterations = 0;           ///< search iterations done
  int trials = 0;                        ///< cold starts done
};

/// Solves GTSP instances. Stateless and thread-compatible; one instance may be solved from
/// several threads with separate calls.
///
/// Alns (docs/decisions/gtsp.md): per trial a random-insertion start, then rounds of
/// (remove 1..r sets by a random / segment / distance / worst heuristic, or a double bridge;
/// reinsert them by cheapest, random-order or farthest-first insertion, optionally with noise,
/// each at its best position and node next to its nearest sets; queue-driven local search: set
/// relocation with node re-selection, 2-opt with exact asymmetric reversal costs, or-opt of 2–3
/// sets; exact node re-optimisation for the set order by a layered shortest path), operators
/// chosen by adaptive weights, simulated-annealing acceptance. Time per round ≈ O(r·K·k + local
/// search) for r removed sets, K = 16 neighbour sets, k nodes per set.
class GtspSolver {
 public:
  /// @param instance   the instance
  /// @param options    method, budget, seed, start set
  /// @param warm_start a previous tour as node ids in visiting order: ids out of range and
  ///                   repeated sets are dropped, missing sets inserted cheapest; the first
  ///                   trial starts from it.
  /// @return a tour of exactly one node per set; rotated to begin at options.start_set if ≥ 0.
  /// @throws InvalidConfig for a bad option (negative budget, start_set out of range, Exact on
  ///         an instance too large for the DP); InvalidInput for an empty instance.
  [[nodiscard]] GtspSolution solve(const GtspInstance& instance,
                                   const GtspSolverOptions& options = {},
                                   const std::optional<std::vector<int>>& warm_start = {}) const;
};

/// Exact Held–Karp DP over (visited sets, last node), started from each node of `start_set`
/// (−1: the smallest set). Time O(k₀ · 2^(m−2) · Σ_j k_j (n − k₀ − k_j)), memory 2^(m−1) · n
/// doubles.
/// @throws InvalidConfig when m > 20 or the table would exceed 2^24 entries.
[[nodiscard]] GtspSolution solveExact(const GtspInstance& instance, int start_set = -1);

/// True when solveExact accepts the instance (m ≤ 20 sets, table ≤ 2^24 entries).
[[nodiscard]] bool exactFits(const GtspInstance& instance, int start_set = -1);

/// The number of DP transitions solveExact would do (its time bound above).
[[nodiscard]] double exactWork(const GtspInstance& instance, int start_set = -1);

/// The paper's greedy myopic baseline: from each node of `start_set` (−1: the smallest set)
/// repeatedly go to the cheapest node of a not-yet-visited set (ties: lowest id); the best
/// closed tour over the start nodes. Deterministic, O(k₀ · m · n).
[[nodiscard]] GtspSolution solveGreedy(const GtspInstance& instance, int start_set = -1);

/// Iterations of the automatic stopping rule for an instance of m sets.
[[nodiscard]] std::int64_t autoIterations(int sets);
/// Trials of the automatic rule for an instance of m sets.
[[nodiscard]] int autoTrials(int sets);

}  // namespace travex::planning
