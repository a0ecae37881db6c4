#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/GtspSolver.hpp"

using travex::InvalidConfig;
using travex::InvalidInput;
using travex::Rng;
using namespace travex::planning;
namespace fs = std::filesystem;

namespace {

const fs::path kGtsplib = fs::path(TRAVEX_SHARED_DATA) / "gtsplib";

enum class Kind { Euclidean, Asymmetric, OpenPath, NonMetric };

/// A random instance: `sets` sets of 1..max_k nodes. Euclidean: rounded distances of random
/// points; Asymmetric: cheapest-path costs (metric closure) over uniform random integer arc
/// weights, as shortest grid paths are; OpenPath: asymmetric path-like costs (Euclidean times a
/// direction factor) with a singleton set 0 (the robot) and zero-cost arcs into it; NonMetric:
/// uniform random integer weights (no triangle inequality).
GtspInstance randomInstance(int sets, int max_k, Kind kind, std::uint64_t seed) {
  Rng rng = travex::makeRng(seed, "gtsp-test");
  std::vector<std::vector<int>> part(static_cast<std::size_t>(sets));
  int n = 0;
  for (int s = 0; s < sets; ++s) {
    const int k =
        (kind == Kind::OpenPath && s == 0)
            ? 1
            : 1 + static_cast<int>(travex::uniformIndex(rng, static_cast<std::uint64_t>(max_k)));
    for (int j = 0; j < k; ++j) part[static_cast<std::size_t>(s)].push_back(n++);
  }
  std::vector<double> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = 1000.0 * travex::uniform01(rng);
    y[static_cast<std::size_t>(i)] = 1000.0 * travex::uniform01(rng);
  }
  std::vector<double> w(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double d = std::hypot(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)],
                                  y[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(j)]);
      double c = 0.0;
      switch (kind) {
        case Kind::Euclidean:
          c = std::floor(d + 0.5);
          break;
        case Kind::Asymmetric:
        case Kind::NonMetric:  // (it fell through the switch with every weight 0: -Wswitch)
          c = static_cast<double>(travex::uniformIndex(rng, 1000));
          break;
        case Kind::OpenPath:
          // "Uphill" (towards larger y) is slower: an asymmetric, non-integer cost [s].
          c = d * (1.0 + 0.5 * std::max(0.0, (y[static_cast<std::size_t>(j)] -
                                              y[static_cast<std::size_t>(i)]) /
                                                 (d + 1e-9)));
          if (j == 0) c = 0.0;
          break;
      }
      w[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] =
          c;
    }
  if (kind == Kind::Asymmetric)  // Floyd–Warshall: the cost of the cheapest path
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto at = [n](int a, int b) { return static_cast<std::size_t>(a) * n + b; };
          w[at(i, j)] = std::min(w[at(i, j)], w[at(i, k)] + w[at(k, j)]);
        }
  return GtspInstance("random", n, std::move(w), std::move(part));
}

/// Brute force: every set order with set 0 first, every node choice.
double bruteForce(const GtspInstance& inst) {
  const int m = inst.setCount();
  std::vector<int> order(static_cast<std::size_t>(m));
  for (int s = 0; s < m; ++s) order[static_cast<std::size_t>(s)] = s;
  double best = std::numeric_limits<double>::infinity();
  do {
    std::vector<std::size_t> choice(static_cast<std::size_t>(m), 0);
    while (true) {
      std::vector<int> tour;
      for (int k = 0; k < m; ++k)
        tour.push_back(
            inst.set(order[static_cast<std::size_t>(k)])[choice[static_cast<std::size_t>(k)]]);
      best = std::min(best, inst.tourCost(tour));
      int k = 0;
      while (k < m && ++choice[static_cast<std::size_t>(k)] ==
                          inst.set(order[static_cast<std::size_t>(k)]).size()) {
        choice[static_cast<std::size_t>(k)] = 0;
        ++k;
      }
      if (k == m) break;
    }
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

void expectValid(const GtspInstance& inst, const GtspSolution& sol) {
  ASSERT_TRUE(inst.isTour(sol.tour)) << "not one node per set";
  EXPECT_EQ(inst.tourCost(sol.tour), sol.cost) << "reported cost differs from the recomputed one";
}

std::map<std::string, double> readOptima() {
  std::map<std::string, double> opt;
  std::ifstream in(kGtsplib / "OPTIMA.tsv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name;
    double v = 0;
    if (ss >> name >> v) opt[name] = v;
  }
  return opt;
}

}  // namespace

TEST(GtspSolver, ExactAgreesWithBruteForceOnTinyInstances) {
  for (Kind kind : {Kind::Euclidean, Kind::Asymmetric, Kind::OpenPath, Kind::NonMetric})
    for (int sets = 1; sets <= 6; ++sets)
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const GtspInstance inst =
            randomInstance(sets, 3, kind, seed * 31 + static_cast<std::uint64_t>(sets));
        const GtspSolution sol = solveExact(inst);
        expectValid(inst, sol);
        EXPECT_TRUE(sol.optimal);
        EXPECT_DOUBLE_EQ(sol.cost, bruteForce(inst))
            << "kind " << static_cast<int>(kind) << " sets " << sets << " seed " << seed;
      }
}

TEST(GtspSolver, ExactHonoursStartSetAndLimits) {
  const GtspInstance inst = randomInstance(7, 3, Kind::Asymmetric, 5);
  const GtspSolution a = solveExact(inst);
  for (int s = 0; s < inst.setCount(); ++s) {
    const GtspSolution b = solveExact(inst, s);
    EXPECT_EQ(inst.setOf(b.tour.front()), s);
    EXPECT_DOUBLE_EQ(a.cost, b.cost);  // the optimum does not depend on where the cycle starts
  }
  EXPECT_THROW((void)solveExact(randomInstance(21, 1, Kind::Euclidean, 1)), InvalidConfig);
  EXPECT_THROW((void)solveExact(inst, 7), InvalidConfig);
  EXPECT_TRUE(exactFits(inst));
  EXPECT_FALSE(exactFits(randomInstance(21, 1, Kind::Euclidean, 1)));
}

TEST(GtspSolver, HeuristicMatchesExactUpToTwelveSets) {
  GtspSolverOptions o;
  o.method = GtspMethod::Alns;
  o.iterations = 400;
  for (Kind kind : {Kind::Euclidean, Kind::Asymmetric, Kind::OpenPath})
    for (int sets = 4; sets <= 12; sets += 2)
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const GtspInstance inst =
            randomInstance(sets, 5, kind, 1000 + seed * 17 + static_cast<std::uint64_t>(sets));
        const double opt = solveExact(inst).cost;
        const GtspSolution sol = GtspSolver().solve(inst, o);
        expectValid(inst, sol);
        EXPECT_EQ(sol.method, GtspMethod::Alns);
        EXPECT_NEAR(sol.cost, opt, 1e-9 * std::max(1.0, opt))
            << "kind " << static_cast<int>(kind) << " sets " << sets << " seed " << seed;
      }
}

TEST(GtspSolver, AutoUsesExactForSmallInstances) {
  const GtspInstance inst = randomInstance(10, 4, Kind::Euclidean, 3);
  const GtspSolution sol = GtspSolver().solve(inst);
  EXPECT_EQ(sol.method, GtspMethod::Exact);
  EXPECT_TRUE(sol.optimal);
  GtspSolverOptions o;
  o.exact_max_sets = 5;
  EXPECT_EQ(GtspSolver().solve(inst, o).method, GtspMethod::Alns);
}

TEST(GtspSolver, SameSeedSameTour) {
  const GtspInstance inst = randomInstance(40, 5, Kind::Asymmetric, 9);
  GtspSolverOptions o;
  o.iterations = 300;
  o.seed = 7;
  const GtspSolution a = GtspSolver().solve(inst, o);
  const GtspSolution b = GtspSolver().solve(inst, o);
  expectValid(inst, a);
  EXPECT_EQ(a.tour, b.tour);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.iterations, 300);
}

TEST(GtspSolver, StartSetRotatesTheTour) {
  const GtspInstance inst = randomInstance(25, 4, Kind::OpenPath, 4);
  GtspSolverOptions o;
  o.iterations = 200;
  o.start_set = 0;
  const GtspSolution sol = GtspSolver().solve(inst, o);
  expectValid(inst, sol);
  EXPECT_EQ(sol.tour.front(), 0);
  o.start_set = 13;
  const GtspSolution rot = GtspSolver().solve(inst, o);
  EXPECT_EQ(inst.setOf(rot.tour.front()), 13);
  EXPECT_NEAR(rot.cost, sol.cost, 1e-9 * sol.cost);  // same search, rotated (sum order differs)
}

TEST(GtspSolver, WarmStartDropsVanishedSetsAndInsertsNewOnes) {
  const GtspInstance inst = randomInstance(30, 4, Kind::Euclidean, 12);
  GtspSolverOptions o;
  o.iterations = 2000;
  const GtspSolution ref = GtspSolver().solve(inst, o);
  // A previous tour with garbage ids, a repeated set and a missing set.
  std::vector<int> warm = ref.tour;
  warm.erase(warm.begin() + 3);
  warm.push_back(-5);
  warm.push_back(inst.nodeCount() + 2);
  warm.push_back(warm.front());
  GtspSolverOptions quick;
  quick.iterations = 1;
  quick.trials = 1;
  const GtspSolution sol = GtspSolver().solve(inst, quick, warm);
  expectValid(inst, sol);
  // One missing set reinserted and polished: close to the reference after a single round.
  EXPECT_LE(sol.cost, ref.cost * 1.02);
  // A warm start from the reference itself keeps its quality.
  EXPECT_LE(GtspSolver().solve(inst, quick, ref.tour).cost, ref.cost);
}

TEST(GtspSolver, TimeCapStopsTheSearchWithAValidTour) {
  const GtspInstance inst = randomInstance(60, 4, Kind::Euclidean, 2);
  GtspSolverOptions o;
  o.iterations = 100000000;
  o.time_limit_s = 1e-9;
  const GtspSolution sol = GtspSolver().solve(inst, o);
  expectValid(inst, sol);
  EXPECT_TRUE(sol.stopped_by_time);
  EXPECT_LT(sol.iterations, o.iterations);
}

TEST(GtspSolver, RejectsBadOptions) {
  const GtspInstance inst = randomInstance(8, 2, Kind::Euclidean, 1);
  GtspSolverOptions o;
  o.iterations = -1;
  EXPECT_THROW((void)GtspSolver().solve(inst, o), InvalidConfig);
  o = {};
  o.time_limit_s = -1.0;
  EXPECT_THROW((void)GtspSolver().solve(inst, o), InvalidConfig);
  o = {};
  o.start_set = 8;
  EXPECT_THROW((void)GtspSolver().solve(inst, o), InvalidConfig);
  EXPECT_THROW((void)GtspSolver().solve(GtspInstance()), InvalidInput);
  EXPECT_THROW((void)parseGtspMethod("lkh", "--method"), InvalidConfig);
  EXPECT_EQ(parseGtspMethod("greedy", "--method"), GtspMethod::Greedy);
}

TEST(GtspSolver, TrivialInstances) {
  const GtspInstance one("one", 2, {0, 4, 6, 0}, {{0, 1}});
  const GtspSolution a = GtspSolver().solve(one);
  expectValid(one, a);
  EXPECT_EQ(a.cost, 0.0);
  const GtspInstance two("two", 3, {0, 4, 1, 6, 0, 9, 2, 9, 0}, {{0}, {1, 2}});
  GtspSolverOptions o;
  o.method = GtspMethod::Alns;  // falls back to the DP below four sets
  const GtspSolution b = GtspSolver().solve(two, o);
  expectValid(two, b);
  EXPECT_EQ(b.cost, 3.0);  // 0 → 2 → 0
}

TEST(GtspSolver, GreedyIsTheMyopicBaseline) {
  // Points on a line: start 0 at x = 0, sets at x = −2, 1.5, 3, 4.5, 6; open path (return = 0).
  const std::vector<double> xs = {0, -2, 1.5, 3, 4.5, 6};
  const int n = 6;
  std::vector<double> w(n * n, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 1; j < n; ++j) w[i * n + j] = std::abs(xs[i] - xs[j]);
  const GtspInstance inst("line", n, w, {{0}, {1}, {2}, {3}, {4}, {5}});
  const GtspSolution g = solveGreedy(inst, 0);
  expectValid(inst, g);
  EXPECT_EQ(g.tour, (std::vector<int>{0, 2, 3, 4, 5, 1}));  // always the nearest next
  EXPECT_DOUBLE_EQ(g.cost, 1.5 + 1.5 + 1.5 + 1.5 + 8.0);
  const GtspSolution e = solveExact(inst, 0);
  EXPECT_EQ(e.tour, (std::vector<int>{0, 1, 2, 3, 4, 5}));  // west first, then sweep east
  EXPECT_DOUBLE_EQ(e.cost, 2.0 + 3.5 + 4.5);
  GtspSolverOptions o;
  o.method = GtspMethod::Greedy;
  EXPECT_EQ(GtspSolver().solve(inst, o).method, GtspMethod::Greedy);
}

TEST(GtspSolver, GtsplibUpTo150NodesSolvedToOptimumAtDefaults) {
  const fs::path dir = kGtsplib / "instances";
  if (!fs::is_directory(dir) || !fs::is_regular_file(kGtsplib / "OPTIMA.tsv"))
    GTEST_SKIP() << "GTSPLIB data missing: " << kGtsplib;
  // The data is there: a parse that yields fewer rows is a failure, not missing data.
  // OPTIMA.tsv lists 29 instances (11eil51 … 207si1032) under its header.
  const auto optima = readOptima();
  ASSERT_EQ(optima.size(), 29u);
  ASSERT_EQ(optima.count("11eil51"), 1u);
  EXPECT_EQ(optima.at("11eil51"), 174.0);
  EXPECT_EQ(optima.at("207si1032"), 22306.0);
  int solved = 0;
  for (const auto& [name, opt] : optima) {
    const GtspInstance inst = readGtsplib(dir / (name + ".gtsp"));
    if (inst.nodeCount() > 150 || name.find("si") != std::string::npos) continue;
    const GtspSolution sol = GtspSolver().solve(inst);
    expectValid(inst, sol);
    EXPECT_EQ(sol.cost, opt) << name;
    ++solved;
  }
  EXPECT_EQ(solved, 17);  // 11eil51 … 30kroB150
}
