#include "travex/planning/GoalSequencer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::planning {

GoalSequencerOptions GoalSequencerOptions::fromParameters(const Parameters& p) {
  GoalSequencerOptions o;
  o.iterations = static_cast<std::int64_t>(std::llround(p.get("gtsp_iterations")));
  o.time_limit_s = p.get("gtsp_time_limit");
  o.exact_max_goals = p.getInt("gtsp_exact_max_sets");
  return o;
}

std::int64_t sequencerIterations(int goals) {
  const std::int64_t m = std::max(goals, 1);
  return 150 + 8 * m;
}

namespace {

std::string siteList(std::size_t n) {
  return n == 1 ? "its site is" : "all " + std::to_string(n) + " sites are";
}

}  // namespace

GoalSequence GoalSequencer::plan(const Eigen::Ref<const Eigen::MatrixXd>& D,
                                 const std::vector<SequencerGoal>& goals,
                                 const GoalSequence* previous) const {
  const GoalSequencerOptions& o = options_;
  if (o.iterations < 0) throw InvalidConfig("gtsp_iterations must be ≥ 0");
  if (!(o.time_limit_s >= 0.0)) throw InvalidConfig("gtsp_time_limit must be ≥ 0 s");
  if (o.exact_max_goals < 0) throw InvalidConfig("gtsp_exact_max_sets must be ≥ 0");
  if (D.rows() != D.cols() || D.rows() < 1)
    throw InvalidInput("goal sequencer: cost matrix D is " + std::to_string(D.rows()) + " x " +
                       std::to_string(D.cols()) + ", expected square (1 + sites) x (1 + sites)");
  const int S = static_cast<int>(D.rows()) - 1;
  for (int i = 0; i <= S; ++i)
    for (int j = 0; j <= S; ++j)
      if (D(i, j) < 0.0)
        throw InvalidInput("goal sequencer: D(" + std::to_string(i) + ", " + std::to_string(j) +
                           ") = " + formatNumber(D(i, j)) + " is a negative cost");
  auto reachable = [&](int site) { return std::isfinite(D(0, site)); };

  GoalSequence out;
  // Nodes: 0 = robot, then one node per (kept goal, reachable site).
  std::vector<int> node_site{0}, node_goal{-1};
  std::vector<std::vector<int>> sets{{0}};
  std::vector<int> set_goal{-1};
  for (std::size_t g = 0; g < goals.size(); ++g) {
    const auto& sites = goals[g].sites;
    if (sites.empty())
      throw InvalidInput("goal sequencer: goal " + std::to_string(goals[g].id) + " has no sites");
    std::vector<int> kept;
    for (int s : sites) {
      if (s < 1 || s > S)
        throw InvalidInput("goal sequencer: goal " + std::to_string(goals[g].id) + " lists site " +
                           std::to_string(s) + ", outside 1.." + std::to_string(S));
      if (reachable(s) && std::find(kept.begin(), kept.end(), s) == kept.end()) kept.push_back(s);
    }
    if (kept.empty()) {
      out.dropped.push_back({static_cast<int>(g), goals[g].id,
                             siteList(sites.size()) + " unreachable from the robot"});
      continue;
    }
    std::vector<int> members;
    for (int s : kept) {
      members.push_back(static_cast<int>(node_site.size()));
      node_site.push_back(s);
      node_goal.push_back(static_cast<int>(g));
    }
    sets.push_back(std::move(members));
    set_goal.push_back(static_cast<int>(g));
  }
  const int n = static_cast<int>(node_site.size());
  const int m = static_cast<int>(sets.size());
  if (m == 1) return out;

  // Weights. Arcs into the robot cost 0 (the paper's open-path transform). An arc between two
  // reachable sites without a finite path (one-way terrain) is forbidden: it costs more than any
  // tour of finite arcs, so the solver avoids it whenever an order without it exists.
  double max_finite = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double d =
          D(node_site[static_cast<std::size_t>(a)], node_site[static_cast<std::size_t>(b)]);
      if (std::isfinite(d)) max_finite = std::max(max_finite, d);
    }
  const double forbidden = (max_finite + 1.0) * (m + 1);
  std::vector<double> w(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  for (int a = 0; a < n; ++a)
    for (int b = 1; b < n; ++b) {
      if (a == b) continue;
      const int sa = node_site[static_cast<std::size_t>(a)],
                sb = node_site[static_cast<std::size_t>(b)];
      const double d = sa == sb ? 0.0 : D(sa, sb);
      w[static_cast<std::size_t>(a) * n + b] = std::isfinite(d) ? d : forbidden;
    }
  const GtspInstance inst("goals", n, std::move(w), sets);

  GtspSolution sol;
  if (o.method == SequencerMethod::Greedy) {
    sol = solveGreedy(inst, 0);
  } else if (m - 1 <= o.exact_max_goals && exactFits(inst, 0)) {
    sol = solveExact(inst, 0);
  } else {
    GtspSolverOptions so;
    so.method = GtspMethod::Alns;
    so.iterations = o.iterations > 0 ? o.iterations : sequencerIterations(m - 1);
    so.time_limit_s = o.time_limit_s;
    so.seed = o.seed;
    so.start_set = 0;
    so.removal_fraction = 0.3;  // fast mode for 1 Hz replanning (docs/decisions/gtsp.md)
    std::optional<std::vector<int>> warm;
    if (previous && !previous->order.empty()) {
      warm.emplace(1, 0);
      for (const auto& pg : previous->order)
        for (int s = 1; s < m; ++s) {
          const int g = set_goal[static_cast<std::size_t>(s)];
          if (goals[static_cast<std::size_t>(g)].id != pg.id) continue;
          int node = sets[static_cast<std::size_t>(s)].front();
          for (int v : sets[static_cast<std::size_t>(s)])
            if (node_site[static_cast<std::size_t>(v)] == pg.site) node = v;
          warm->push_back(node);
          break;
        }
    }
    sol = GtspSolver().solve(inst, so, warm);
    out.iterations = sol.iterations;
  }
  out.exact = sol.optimal;
  // Walk the open path from the robot; a forbidden arc ends the reachable part of the order.
  int prev_site = 0;
  for (std::size_t k = 1; k < sol.tour.size(); ++k) {
    const int v = sol.tour[k];
    const int g = node_goal[static_cast<std::size_t>(v)];
    const int site = node_site[static_cast<std::size_t>(v)];
    const double leg = prev_site == site ? 0.0 : D(prev_site, site);
    if (!std::isfinite(leg)) {
      out.exact = false;
      const int from = out.order.back().goal;
      for (std::size_t r = k; r < sol.tour.size(); ++r) {
        const int gr = node_goal[static_cast<std::size_t>(sol.tour[r])];
        out.dropped.push_back({gr, goals[static_cast<std::size_t>(gr)].id,
                               "no finite path to it from goal " +
                                   std::to_string(goals[static_cast<std::size_t>(from)].id) +
                                   " in the best order found (one-way reachability)"});
      }
      break;
    }
    out.cost += leg;
    out.order.push_back({g, goals[static_cast<std::size_t>(g)].id, site, leg, out.cost});
    prev_site = site;
  }
  return out;
}

}  // namespace travex::planning
