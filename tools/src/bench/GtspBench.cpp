// travex bench gtsp: the GTSP solver on GTSPLIB (gap to OPTIMA.tsv, time), on generated instances
// up to 1000 nodes (defaults vs a 5x budget and the greedy baseline of the same run) and on
// exploration-sized open-path instances through GoalSequencer (time, gap to the best of ten long
// runs, greedy as the paper's baseline). Figures are recorded in docs/bench/gtsp.md.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/GoalSequencer.hpp"
#include "travex/planning/GtspSolver.hpp"

namespace travex::tools {
namespace {

using planning::GoalSequencer;
using planning::GoalSequencerOptions;
using planning::GtspInstance;
using planning::GtspMethod;
using planning::GtspSolution;
using planning::GtspSolver;
using planning::GtspSolverOptions;
using planning::SequencerGoal;
using planning::SequencerMethod;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(double v, int prec = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

/// Relative gap [%]; differences at rounding level (the same tour summed in another order) are 0.
double gapPercent(double cost, double ref) {
  const double g = 100.0 * (cost - ref) / std::max(std::abs(ref), 1e-12);
  return std::abs(g) < 1e-9 ? 0.0 : g;
}

// --- generated instances ------------------------------------------------------------------

/// Random points in a 1000 × 1000 square, rounded Euclidean weights, m sets by nearest of m random
/// centres (the GTSPLIB clustering idea).
GtspInstance euclideanInstance(int n, int m, std::uint64_t seed) {
  Rng rng = makeRng(seed, "bench-gtsp-euclid");
  std::vector<double> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = 1000.0 * uniform01(rng);
    y[static_cast<std::size_t>(i)] = 1000.0 * uniform01(rng);
  }
  std::vector<std::vector<int>> sets(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) {
    int best = 0;
    double bd = kInf;
    for (int c = 0; c < m; ++c) {  // centres: the first m points
      const double d = std::hypot(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(c)],
                                  y[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(c)]);
      if (d < bd) {
        bd = d;
        best = c;
      }
    }
    sets[static_cast<std::size_t>(best)].push_back(i);
  }
  std::vector<double> w(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      w[static_cast<std::size_t>(i) * n + j] =
          std::floor(std::hypot(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)],
                                y[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(j)]) +
                     0.5);
  return GtspInstance("euclid-n" + std::to_string(n), n, std::move(w), std::move(sets));
}

/// A terrain grid like the explorer's: per-cell cost [s/m] from Voronoi patches of four terrain
/// types (0.25 … 0.06 m/s), disc obstacles, 8-connected moves costing ‖(a, b)‖ · c(a) (Eq. 4).
struct Terrain {
  int width = 100, height = 100;
  double cell = 0.1;         ///< [m]
  std::vector<double> cost;  ///< [s/m], +inf = obstacle
  std::vector<int> type;     ///< terrain type per cell, −1 = obstacle

  explicit Terrain(Rng& rng) {
    const int n = width * height;
    cost.assign(static_cast<std::size_t>(n), 0.0);
    type.assign(static_cast<std::size_t>(n), 0);
    const double type_cost[4] = {4.0, 6.0, 10.0, 16.0};
    std::vector<std::array<double, 3>> seeds;
    for (int k = 0; k < 14; ++k)
      seeds.push_back({uniform01(rng) * width, uniform01(rng) * height,
                       static_cast<double>(uniformIndex(rng, 4))});
    std::vector<std::array<double, 3>> holes;
    for (int k = 0; k < 7; ++k)
      holes.push_back(
          {uniform01(rng) * width, uniform01(rng) * height, 3.0 + 5.0 * uniform01(rng)});
    for (int iy = 0; iy < height; ++iy)
      for (int ix = 0; ix < width; ++ix) {
        const std::size_t c = static_cast<std::size_t>(iy) * width + ix;
        double bd = kInf;
        for (const auto& s : seeds) {
          const double d = std::hypot(ix - s[0], iy - s[1]);
          if (d < bd) {
            bd = d;
            type[c] = static_cast<int>(s[2]);
          }
        }
        cost[c] = type_cost[type[c]];
        for (const auto& h : holes)
          if (std::hypot(ix - h[0], iy - h[1]) < h[2]) {
            cost[c] = kInf;
            type[c] = -1;
          }
      }
  }

  /// Cheapest path cost [s] from `source` to every cell (Dijkstra).
  [[nodiscard]] std::vector<double> costsFrom(int source) const {
    const int n = width * height;
    std::vector<double> dist(static_cast<std::size_t>(n), kInf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    dist[static_cast<std::size_t>(source)] = 0.0;
    q.push({0.0, source});
    const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    while (!q.empty()) {
      const auto [d, c] = q.top();
      q.pop();
      if (d > dist[static_cast<std::size_t>(c)]) continue;
      const int cx = c % width, cy = c / width;
      const double cc = cost[static_cast<std::size_t>(c)];
      for (int k = 0; k < 8; ++k) {
        const int nx = cx + dx[k], ny = cy + dy[k];
        if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
        const int nc = ny * width + nx;
        if (!std::isfinite(cost[static_cast<std::size_t>(nc)])) continue;
        const double nd = d + (k < 4 ? 1.0 : std::sqrt(2.0)) * cell * cc;  // Eq. 4
        if (nd < dist[static_cast<std::size_t>(nc)]) {
          dist[static_cast<std::size_t>(nc)] = nd;
          q.push({nd, nc});
        }
      }
    }
    return dist;
  }
};

/// An exploration-like sequencing problem: the robot, `goals` goals of which up to 12 are cost
/// goals (sites sampled on one terrain type) and the rest spatial goals (one site each), about
/// `sites` sites in all; D from grid Dijkstra (asymmetric: Eq. 4 charges the source cell).
struct ExplorationCase {
  Eigen::MatrixXd D;
  std::vector<SequencerGoal> goals;
};

ExplorationCase explorationCase(int goals, int sites, std::uint64_t seed) {
  Rng rng = makeRng(seed, "bench-gtsp-exploration");
  const Terrain t(rng);
  const int cells = t.width * t.height;
  auto freeCell = [&](int type) {
    while (true) {
      const int c = static_cast<int>(uniformIndex(rng, static_cast<std::uint64_t>(cells)));
      if (t.type[static_cast<std::size_t>(c)] >= 0 &&
          (type < 0 || t.type[static_cast<std::size_t>(c)] == type))
        return c;
    }
  };
  const int cost_goals = std::min(12, std::max(1, goals / 4));
  const int spatial = goals - cost_goals;
  const int per_cost_goal = std::max(1, (sites - spatial) / cost_goals);
  std::vector<int> site_cells{freeCell(-1)};  // index 0: the robot
  ExplorationCase ec;
  for (int g = 0; g < spatial; ++g) {
    site_cells.push_back(freeCell(-1));
    ec.goals.push_back({g, {static_cast<int>(site_cells.size()) - 1}});
  }
  for (int g = 0; g < cost_goals; ++g) {
    SequencerGoal goal{spatial + g, {}};
    const int type = g % 4;
    for (int k = 0; k < per_cost_goal; ++k) {
      site_cells.push_back(freeCell(type));
      goal.sites.push_back(static_cast<int>(site_cells.size()) - 1);
    }
    ec.goals.push_back(std::move(goal));
  }
  const int S = static_cast<int>(site_cells.size());
  ec.D.resize(S, S);
  for (int i = 0; i < S; ++i) {
    const auto dist = t.costsFrom(site_cells[static_cast<std::size_t>(i)]);
    for (int j = 0; j < S; ++j)
      ec.D(i, j) = dist[static_cast<std::size_t>(site_cells[static_cast<std::size_t>(j)])];
  }
  return ec;
}

/// The open-path GTSP of an exploration case, built as GoalSequencer builds it.
GtspInstance openPathInstance(const ExplorationCase& ec, const std::string& name) {
  std::vector<int> site{0};
  std::vector<std::vector<int>> sets{{0}};
  for (const auto& g : ec.goals) {
    std::vector<int> members;
    for (int s : g.sites)
      if (std::isfinite(ec.D(0, s))) {
        members.push_back(static_cast<int>(site.size()));
        site.push_back(s);
      }
    if (!members.empty()) sets.push_back(std::move(members));
  }
  const int n = static_cast<int>(site.size());
  std::vector<double> w(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  double big = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (std::isfinite(ec.D(site[static_cast<std::size_t>(a)], site[static_cast<std::size_t>(b)])))
        big = std::max(big,
                       ec.D(site[static_cast<std::size_t>(a)], site[static_cast<std::size_t>(b)]));
  for (int a = 0; a < n; ++a)
    for (int b = 1; b < n; ++b) {
      if (a == b) continue;
      const double d = ec.D(site[static_cast<std::size_t>(a)], site[static_cast<std::size_t>(b)]);
      w[static_cast<std::size_t>(a) * n + b] = std::isfinite(d) ? d : (big + 1.0) * n;
    }
  return GtspInstance(name, n, std::move(w), std::move(sets));
}

// --- sections -----------------------------------------------------------------------------

void gtsplibSection(const BenchContext& ctx, std::vector<BenchResult>& rows) {
  const std::filesystem::path dir = std::filesystem::path(ctx.shared_data) / "gtsplib";
  std::ifstream in(dir / "OPTIMA.tsv");
  if (!in) {
    rows.push_back(
        {"gtsplib", 0.0, "-", "", 0.0, "skipped: " + (dir / "OPTIMA.tsv").string() + " missing"});
    return;
  }
  std::string line;
  std::getline(in, line);
  double sum_gap = 0.0, max_gap = 0.0, sum_time = 0.0, sum_greedy_gap = 0.0;
  int count = 0;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name;
    double opt = 0.0;
    if (!(ss >> name >> opt)) continue;
    const GtspInstance inst = planning::readGtsplib(dir / "instances" / (name + ".gtsp"));
    if (ctx.quick && inst.nodeCount() > 320) continue;
    const GtspSolution sol = GtspSolver().solve(inst);
    const GtspSolution greedy = planning::solveGreedy(inst);
    const double t = measureSeconds(
        "gtsp " + name, [&] { (void)GtspSolver().solve(inst); }, ctx.quick ? 0.05 : 0.3);
    const double tg = measureSeconds(
        "greedy " + name, [&] { (void)planning::solveGreedy(inst); }, 0.05);
    const double gap = gapPercent(sol.cost, opt);
    const double ggap = gapPercent(greedy.cost, opt);
    rows.push_back({"gtsplib " + name + " gap", gap, "%", "greedy", ggap,
                    "cost " + fmt(sol.cost, 0) + " vs optimum " + fmt(opt, 0) + " (" +
                        planning::gtspMethodName(sol.method) + ")"});
    rows.push_back({"gtsplib " + name + " time", 1e3 * t, "ms", "greedy", 1e3 * tg,
                    std::to_string(inst.setCount()) + " sets, " + std::to_string(inst.nodeCount()) +
                        " nodes"});
    sum_gap += gap;
    sum_greedy_gap += ggap;
    max_gap = std::max(max_gap, gap);
    sum_time += t;
    ++count;
  }
  rows.push_back({"gtsplib mean gap", sum_gap / count, "%", "greedy mean gap",
                  sum_greedy_gap / count, std::to_string(count) + " instances; target <= 0.05 %"});
  rows.push_back({"gtsplib max gap", max_gap, "%", "", 0.0, ""});
  rows.push_back({"gtsplib total time", sum_time, "s", "", 0.0, "solver only, one core"});
}

void generatedSection(const BenchContext& ctx, std::vector<BenchResult>& rows) {
  const std::vector<int> sizes =
      ctx.quick ? std::vector<int>{200} : std::vector<int>{200, 500, 1000};
  for (int n : sizes) {
    // Euclidean, 5 nodes per set on average.
    const GtspInstance e = euclideanInstance(n, n / 5, 7);
    GtspSolverOptions def;
    const GtspSolution sol = GtspSolver().solve(e, def);
    GtspSolverOptions longer;
    longer.iterations = 5 * planning::autoIterations(e.setCount());
    const GtspSolution ref = GtspSolver().solve(e, longer);
    const GtspSolution greedy = planning::solveGreedy(e);
    const double t = measureSeconds(
        "euclid", [&] { (void)GtspSolver().solve(e, def); }, 0.05);
    const double best = std::min(sol.cost, ref.cost);
    rows.push_back({"euclid n=" + std::to_string(n) + " gap to 5x budget",
                    gapPercent(sol.cost, best), "%", "greedy", gapPercent(greedy.cost, best),
                    std::to_string(e.setCount()) + " sets; time " + fmt(1e3 * t, 1) + " ms"});
    // Exploration-like asymmetric open path: n sites on a 100 x 100 terrain grid.
    const ExplorationCase ec = explorationCase(n / 5, n, 11);
    const GtspInstance o = openPathInstance(ec, "open-n" + std::to_string(n));
    GtspSolverOptions odef;
    odef.start_set = 0;
    const GtspSolution osol = GtspSolver().solve(o, odef);
    GtspSolverOptions olong = odef;
    olong.iterations = 5 * planning::autoIterations(o.setCount());
    const GtspSolution oref = GtspSolver().solve(o, olong);
    const GtspSolution ogreedy = planning::solveGreedy(o, 0);
    const double ot = measureSeconds(
        "open", [&] { (void)GtspSolver().solve(o, odef); }, 0.05);
    const double obest = std::min(osol.cost, oref.cost);
    rows.push_back({"open path n=" + std::to_string(o.nodeCount()) + " gap to 5x budget",
                    gapPercent(osol.cost, obest), "%", "greedy", gapPercent(ogreedy.cost, obest),
                    std::to_string(o.setCount()) + " sets; time " + fmt(1e3 * ot, 1) + " ms"});
  }
}

void explorationSection(const BenchContext& ctx, std::vector<BenchResult>& rows) {
  const std::vector<int> goal_counts =
      ctx.quick ? std::vector<int>{12, 60} : std::vector<int>{8, 12, 20, 30, 45, 60};
  const int cases = ctx.quick ? 2 : 5;
  for (int goals : goal_counts) {
    double max_time = 0.0, sum_time = 0.0, max_gap = 0.0, sum_gap = 0.0, sum_greedy = 0.0;
    int sites = 0;
    bool exact = true;
    for (int c = 0; c < cases; ++c) {
      const ExplorationCase ec = explorationCase(goals, std::min(300, 5 * goals), 100 + c);
      sites = static_cast<int>(ec.D.rows()) - 1;
      const GoalSequencer seq;  // the explorer's defaults
      const auto plan = seq.plan(ec.D, ec.goals);
      exact = exact && plan.exact;
      double best = plan.cost;
      if (!plan.exact) {
        for (std::uint64_t s = 1; s <= 10; ++s) {
          GoalSequencerOptions lo;
          lo.seed = s;
          lo.iterations = 10 * planning::sequencerIterations(goals);
          best = std::min(best, GoalSequencer(lo).plan(ec.D, ec.goals).cost);
        }
      }
      GoalSequencerOptions go;
      go.method = SequencerMethod::Greedy;
      const double greedy = GoalSequencer(go).plan(ec.D, ec.goals).cost;
      const double t = measureSeconds(
          "sequencer", [&] { (void)seq.plan(ec.D, ec.goals); }, 0.05);
      const double gap = gapPercent(plan.cost, best);
      max_time = std::max(max_time, t);
      sum_time += t;
      max_gap = std::max(max_gap, gap);
      sum_gap += gap;
      sum_greedy += gapPercent(greedy, best);
    }
    const std::string name = "exploration " + std::to_string(goals) + " goals";
    rows.push_back({name + " time", 1e3 * sum_time / cases, "ms", "", 0.0,
                    "max " + fmt(1e3 * max_time, 2) + " ms over " + std::to_string(cases) +
                        " cases, ~" + std::to_string(sites) + " sites; target < 20 ms"});
    rows.push_back({name + " gap", sum_gap / cases, "%", "greedy", sum_greedy / cases,
                    exact ? "exact DP (<= 12 goals)"
                          : "to best of 10 runs at 10x budget; max " + fmt(max_gap, 3) +
                                " %; target <= 0.1 %"});
  }
}

std::vector<BenchResult> runGtspBench(const BenchContext& ctx) {
  std::vector<BenchResult> rows;
  gtsplibSection(ctx, rows);
  generatedSection(ctx, rows);
  explorationSection(ctx, rows);
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Gtsp, "gtsp",
                      "GTSP solver: GTSPLIB gaps and times, generated instances to 1000 nodes, "
                      "exploration-sized open paths (vs greedy)",
                      travex::tools::runGtspBench)
