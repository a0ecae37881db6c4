#pragma once
// The explorer's goal order (paper Section 4.1, method-notes §7): an open GTSP over the robot and
// the goals' sites. Input is the site-to-site cost matrix D of Eq. 6 over [robot, site_1 … site_S]
// and the goals, each a set of site indices; the transform D(i, robot) = 0 makes the tour an open
// path from the robot, the first goal of the returned sequence is the current exploration goal.
//
// Sites the robot cannot reach (D(robot, s) = +inf or NaN) are dropped, and goals left without a
// site are dropped with a reason; no cost is ever made up. A site listed by two goals becomes two
// GTSP nodes (method-notes §7). Up to exact_max_goals goals the order is optimal (Held–Karp DP);
// above, GtspSolver's heuristic on an iteration budget, so the same inputs and seed give the same
// order.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/planning/GtspSolver.hpp"

namespace travex::planning {

/// How the goals are ordered (cli.md `travex explore --method`).
enum class SequencerMethod {
  Gtsp,    ///< the paper's proposed non-myopic order: open GTSP
  Greedy,  ///< the paper's myopic baseline: always the cheapest goal next
};

struct GoalSequencerOptions {
  SequencerMethod method = SequencerMethod::Gtsp;
  /// GtspSolver iterations above exact_max_goals; 0 = the solver's automatic rule for
  /// exploration (sequencerIterations()).
  std::int64_t iterations = 0;
  /// [s] wall-clock cap of one solve; 0 = none. A cap only: runs that hit it are not reproducible.
  double time_limit_s = 0.0;
  /// Up to this many goals the order is exact (Held–Karp DP).
  int exact_max_goals = 12;
  std::uint64_t seed = 1;

  /// gtsp_iterations, gtsp_time_limit, gtsp_exact_max_sets (Planning.inc).
  [[nodiscard]] static GoalSequencerOptions fromParameters(const Parameters& p);
};

/// One goal of the input: a stable id (kept across replanning for the warm start) and its sites.
struct SequencerGoal {
  std::int64_t id = 0;     ///< caller's id; the warm start matches goals by it
  std::vector<int> sites;  ///< indices into D, each in 1..S (0 is the robot)
};

struct SequencedGoal {
  int goal = 0;           ///< index into the input goals
  std::int64_t id = 0;    ///< the goal's id
  int site = 0;           ///< the chosen site (index into D)
  double leg_cost = 0.0;  ///< [s] D(previous site or robot, site)
  double arrival = 0.0;   ///< [s] cumulative cost from the robot to this site
};

struct DroppedGoal {
  int goal = 0;
  std::int64_t id = 0;
  std::string reason;  ///< e.g. "all 3 sites unreachable from the robot"
};

struct GoalSequence {
  std::vector<SequencedGoal> order;  ///< visiting order; order.front() is the current goal
  std::vector<DroppedGoal> dropped;  ///< goals that cannot be sequenced, with the reason
  double cost = 0.0;                 ///< [s] open-path cost Σ leg_cost
  bool exact = false;                ///< the order is proven optimal
  std::int64_t iterations = 0;       ///< heuristic iterations done (0 when exact or greedy)
};

/// Orders exploration goals. Stateless; see the file comment for the model.
class GoalSequencer {
 public:
  explicit GoalSequencer(GoalSequencerOptions options = {}) : options_(options) {}

  /// @param D        (1 + S) × (1 + S) costs [s], D(i, j) from i to j; row/column 0 is the robot;
  ///                 +inf or NaN = no path. D(i, 0) is ignored (set to 0: open path).
  /// @param goals    the goals; a goal may list a site another goal lists too
  /// @param previous the previous plan (warm start): its goals still present, matched by id, seed
  ///                 the first trial in their previous order (at the previous site index when
  ///                 the goal still lists it, else its first site; node choice is re-optimised
  ///                 anyway); new goals are inserted cheapest. Used above exact_max_goals only.
  /// @return the sequence; empty order when no goal is reachable (then dropped says why)
  /// @throws InvalidInput when D is not square, holds a negative cost, or a goal lists a site
  ///         outside 1..S or has no sites; InvalidConfig for bad options.
  [[nodiscard]] GoalSequence plan(const Eigen::Ref<const Eigen::MatrixXd>& D,
                                  const std::vector<SequencerGoal>& goals,
                                  const GoalSequence* previous = nullptr) const;

  [[nodiscard]] const GoalSequencerOptions& options() const { return options_; }

 private:
  GoalSequencerOptions options_;
};

/// The automatic iteration budget of GoalSequencer for m goals (sized for 1 Hz replanning:
/// < 20 ms for 60 goals and 300 sites, docs/bench/gtsp.md).
[[nodiscard]] std::int64_t sequencerIterations(int goals);

}  // namespace travex::planning
