#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/GoalSequencer.hpp"

using travex::InvalidInput;
using namespace travex::planning;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// D for points on a line: D(i, j) = |x_i − x_j| [s]; index 0 is the robot.
Eigen::MatrixXd lineCosts(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  Eigen::MatrixXd D(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      D(i, j) = std::abs(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)]);
  return D;
}

/// Random planar sites with an asymmetric "uphill costs more" metric.
Eigen::MatrixXd randomCosts(int sites, std::uint64_t seed) {
  travex::Rng rng = travex::makeRng(seed, "sequencer-test");
  std::vector<double> x(static_cast<std::size_t>(sites) + 1), y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 20.0 * travex::uniform01(rng);
    y[i] = 20.0 * travex::uniform01(rng);
  }
  const int n = sites + 1;
  Eigen::MatrixXd D(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = std::hypot(x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)],
                                  y[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(j)]);
      D(i, j) = 4.0 * d + 2.0 * std::max(0.0, y[static_cast<std::size_t>(j)] -
                                                  y[static_cast<std::size_t>(i)]);
    }
  return D;
}

/// Goals over sites 1..sites: the first `singles` one site each, the rest split into groups.
std::vector<SequencerGoal> makeGoals(int sites, int singles, int group) {
  std::vector<SequencerGoal> goals;
  int s = 1;
  for (; s <= singles; ++s) goals.push_back({100 + s, {s}});
  while (s <= sites) {
    SequencerGoal g{100 + s, {}};
    for (int k = 0; k < group && s <= sites; ++k) g.sites.push_back(s++);
    goals.push_back(g);
  }
  return goals;
}

void expectConsistent(const Eigen::MatrixXd& D, const GoalSequence& seq) {
  int prev = 0;
  double total = 0.0;
  for (const auto& g : seq.order) {
    EXPECT_DOUBLE_EQ(g.leg_cost, prev == g.site ? 0.0 : D(prev, g.site));
    total += g.leg_cost;
    EXPECT_DOUBLE_EQ(g.arrival, total);
    prev = g.site;
  }
  EXPECT_NEAR(seq.cost, total, 1e-9 * std::max(1.0, total));
}

}  // namespace

TEST(GoalSequencer, OpenPathBeatsTheGreedyBaseline) {
  // Robot at 0; goals at −2, 1.5, 3, 4.5, 6. Open path: west first (2), then sweep east (8) = 10.
  // Greedy goes east first and comes back: 1.5 · 4 + 8 = 14.
  const Eigen::MatrixXd D = lineCosts({0, -2, 1.5, 3, 4.5, 6});
  const std::vector<SequencerGoal> goals = {{10, {1}}, {11, {2}}, {12, {3}}, {13, {4}}, {14, {5}}};
  const GoalSequence gtsp = GoalSequencer().plan(D, goals);
  expectConsistent(D, gtsp);
  EXPECT_TRUE(gtsp.exact);
  EXPECT_DOUBLE_EQ(gtsp.cost, 10.0);
  ASSERT_EQ(gtsp.order.size(), 5u);
  EXPECT_EQ(gtsp.order.front().id, 10);  // the current exploration goal: the western one
  EXPECT_EQ(gtsp.order.back().site, 5);
  GoalSequencerOptions go;
  go.method = SequencerMethod::Greedy;
  const GoalSequence greedy = GoalSequencer(go).plan(D, goals);
  expectConsistent(D, greedy);
  EXPECT_DOUBLE_EQ(greedy.cost, 14.0);
  EXPECT_EQ(greedy.order.front().id, 11);  // the cheapest goal first
  EXPECT_FALSE(greedy.exact);
}

TEST(GoalSequencer, ChoosesTheBestSitePerGoal) {
  // One goal with sites at 5 and −1, one at 2: visit −1 (1), then 2 (3) = 4.
  const Eigen::MatrixXd D = lineCosts({0, 5, -1, 2});
  const GoalSequence seq = GoalSequencer().plan(D, {{1, {1, 2}}, {2, {3}}});
  expectConsistent(D, seq);
  EXPECT_DOUBLE_EQ(seq.cost, 4.0);
  ASSERT_EQ(seq.order.size(), 2u);
  EXPECT_EQ(seq.order[0].site, 2);
  EXPECT_EQ(seq.order[0].goal, 0);
}

TEST(GoalSequencer, DropsUnreachableSitesAndGoalsWithAReason) {
  Eigen::MatrixXd D = lineCosts({0, 1, 2, 3, 4});
  for (int s : {3, 4}) {  // sites 3 and 4 cannot be reached from the robot
    D(0, s) = kInf;
    for (int i = 1; i <= 2; ++i) D(i, s) = kInf;
  }
  D(0, 2) = std::numeric_limits<double>::quiet_NaN();  // "absent" counts as no path
  const GoalSequence seq = GoalSequencer().plan(D, {{7, {1, 4}}, {8, {3}}, {9, {2, 3}}});
  expectConsistent(D, seq);
  ASSERT_EQ(seq.order.size(), 1u);
  EXPECT_EQ(seq.order[0].id, 7);
  EXPECT_EQ(seq.order[0].site, 1);  // its reachable site
  ASSERT_EQ(seq.dropped.size(), 2u);
  EXPECT_EQ(seq.dropped[0].id, 8);
  EXPECT_NE(seq.dropped[0].reason.find("unreachable from the robot"), std::string::npos);
  EXPECT_EQ(seq.dropped[1].id, 9);
  EXPECT_NE(seq.dropped[1].reason.find("all 2 sites are unreachable"), std::string::npos);
  // Nothing reachable: an empty order, every goal dropped.
  Eigen::MatrixXd none = D;
  none(0, 1) = kInf;
  const GoalSequence empty = GoalSequencer().plan(none, {{7, {1, 4}}});
  EXPECT_TRUE(empty.order.empty());
  EXPECT_EQ(empty.dropped.size(), 1u);
}

TEST(GoalSequencer, AvoidsOneWayArcsAndReportsTheImpossible) {
  // Sites 1 and 2 both reachable from the robot; 1 → 2 has no path, 2 → 1 has.
  Eigen::MatrixXd D = lineCosts({0, 1, 2});
  D(1, 2) = kInf;
  const GoalSequence seq = GoalSequencer().plan(D, {{1, {1}}, {2, {2}}});
  expectConsistent(D, seq);
  ASSERT_EQ(seq.order.size(), 2u);
  EXPECT_EQ(seq.order[0].site, 2);  // 0 → 2 → 1 (cost 3) instead of the impossible 0 → 1 → 2
  EXPECT_DOUBLE_EQ(seq.cost, 3.0);
  // Neither direction possible: one goal is reported, never a made-up cost.
  D(2, 1) = kInf;
  const GoalSequence cut = GoalSequencer().plan(D, {{1, {1}}, {2, {2}}});
  expectConsistent(D, cut);
  ASSERT_EQ(cut.order.size(), 1u);
  ASSERT_EQ(cut.dropped.size(), 1u);
  EXPECT_NE(cut.dropped[0].reason.find("no finite path"), std::string::npos);
  EXPECT_TRUE(std::isfinite(cut.cost));
}

TEST(GoalSequencer, SharedSiteBecomesTwoNodes) {
  // Site 2 belongs to both goals: visiting it once serves both, at zero extra cost.
  const Eigen::MatrixXd D = lineCosts({0, 10, 3});
  const GoalSequence seq = GoalSequencer().plan(D, {{1, {1, 2}}, {2, {2}}});
  expectConsistent(D, seq);
  EXPECT_DOUBLE_EQ(seq.cost, 3.0);
  ASSERT_EQ(seq.order.size(), 2u);
  EXPECT_EQ(seq.order[0].site, 2);
  EXPECT_EQ(seq.order[1].site, 2);
  EXPECT_DOUBLE_EQ(seq.order[1].leg_cost, 0.0);
}

TEST(GoalSequencer, HeuristicAboveTwelveGoalsMatchesTheExactOrder) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Eigen::MatrixXd D = randomCosts(40, seed);
    const auto goals = makeGoals(40, 10, 6);  // 10 spatial + 5 cost goals = 15 goals
    ASSERT_EQ(goals.size(), 15u);
    const GoalSequence heuristic = GoalSequencer().plan(D, goals);
    expectConsistent(D, heuristic);
    EXPECT_FALSE(heuristic.exact);
    EXPECT_GT(heuristic.iterations, 0);
    GoalSequencerOptions eo;
    eo.exact_max_goals = 15;
    const GoalSequence exact = GoalSequencer(eo).plan(D, goals);
    EXPECT_TRUE(exact.exact);
    EXPECT_NEAR(heuristic.cost, exact.cost, 1e-9 * exact.cost) << "seed " << seed;
    GoalSequencerOptions go;
    go.method = SequencerMethod::Greedy;
    EXPECT_GE(GoalSequencer(go).plan(D, goals).cost, exact.cost - 1e-9);
  }
}

TEST(GoalSequencer, DeterministicAndWarmStarted) {
  const Eigen::MatrixXd D = randomCosts(120, 4);
  const auto goals = makeGoals(120, 30, 9);  // 30 spatial + 10 cost goals
  GoalSequencerOptions o;
  o.seed = 3;
  const GoalSequence a = GoalSequencer(o).plan(D, goals);
  const GoalSequence b = GoalSequencer(o).plan(D, goals);
  expectConsistent(D, a);
  ASSERT_EQ(a.order.size(), goals.size());
  for (std::size_t k = 0; k < a.order.size(); ++k) {
    EXPECT_EQ(a.order[k].id, b.order[k].id);
    EXPECT_EQ(a.order[k].site, b.order[k].site);
  }
  // Replanning after a small change: one goal reached (removed), one new goal added.
  std::vector<SequencerGoal> next(goals.begin() + 1, goals.end());
  next.push_back({999, {goals.front().sites.front()}});
  GoalSequencerOptions quick = o;
  quick.iterations = 20;
  const GoalSequence warm = GoalSequencer(quick).plan(D, next, &a);
  expectConsistent(D, warm);
  EXPECT_EQ(warm.order.size(), next.size());
  // The warm start carries the previous quality: within 1 % of a full solve of the new goals.
  const GoalSequence full = GoalSequencer(o).plan(D, next);
  EXPECT_LE(warm.cost, full.cost * 1.01);
}

TEST(GoalSequencer, RejectsBadInput) {
  const Eigen::MatrixXd D = lineCosts({0, 1, 2});
  EXPECT_THROW((void)GoalSequencer().plan(Eigen::MatrixXd(2, 3), {{1, {1}}}), InvalidInput);
  EXPECT_THROW((void)GoalSequencer().plan(D, {{1, {3}}}), InvalidInput);
  EXPECT_THROW((void)GoalSequencer().plan(D, {{1, {0}}}), InvalidInput);
  EXPECT_THROW((void)GoalSequencer().plan(D, {{1, {}}}), InvalidInput);
  Eigen::MatrixXd neg = D;
  neg(1, 2) = -1.0;
  EXPECT_THROW((void)GoalSequencer().plan(neg, {{1, {1}}}), InvalidInput);
  EXPECT_TRUE(GoalSequencer().plan(D, {}).order.empty());
}

TEST(GoalSequencer, OptionsFromParameters) {
  travex::Parameters p;
  p.set("gtsp_iterations", 77);
  p.set("gtsp_exact_max_sets", 5);
  const auto o = GoalSequencerOptions::fromParameters(p);
  EXPECT_EQ(o.iterations, 77);
  EXPECT_EQ(o.exact_max_goals, 5);
  EXPECT_EQ(o.time_limit_s, 0.0);
}
