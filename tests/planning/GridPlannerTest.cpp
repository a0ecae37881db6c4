#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/GridPlanner.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Layer;
using namespace travex::planning;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kS2 = std::sqrt(2.0);

GridGeometry grid(int w, int h, double d = 0.05) {
  GridGeometry g;
  g.resolution = d;
  g.width = w;
  g.height = h;
  return g;
}

Layer inf(const GridGeometry& g) { return g.makeLayer(std::numeric_limits<float>::infinity()); }

// A random cost layer with about 20 % invalid cells (+inf or NaN) and costs in [1, 20].
Layer randomCosts(const GridGeometry& g, std::uint64_t seed) {
  auto rng = travex::makeRng(seed, "grid-planner");
  Layer c(g.width, g.height);
  for (int i = 0; i < g.size(); ++i) {
    const double u = travex::uniform01(rng);
    c(i) = u < 0.1   ? std::numeric_limits<float>::infinity()
           : u < 0.2 ? travex::kUnknown
                     : static_cast<float>(1.0 + 19.0 * travex::uniform01(rng));
  }
  return c;
}

void expectConnected(const PathResult& r, const GridPlanner& p) {
  ASSERT_TRUE(r.found());
  for (std::size_t i = 1; i < r.cells.size(); ++i)
    ASSERT_LT(p.moveCost(r.cells[i - 1], r.cells[i]), kInf) << "step " << i;
  EXPECT_NEAR(p.pathCost(r.cells), r.cost, 1e-9 * std::max(1.0, r.cost));
}

}  // namespace

TEST(GridPlanner, StraightAndDiagonalCostsAreExact) {
  const GridGeometry g = grid(30, 30);
  const GridPlanner p(g.makeLayer(20.0f), g);
  const PathResult s = p.dijkstra({5, 5}, {15, 5});
  ASSERT_TRUE(s.found());
  EXPECT_NEAR(s.cost, 10 * 0.05 * 20.0, 1e-12);  // n · d_ν · c
  EXPECT_EQ(s.cells.size(), 11u);
  expectConnected(s, p);
  const PathResult d = p.dijkstra({5, 5}, {15, 15});
  EXPECT_NEAR(d.cost, 10 * kS2 * 0.05 * 20.0, 1e-12);  // n · √2 · d_ν · c
  EXPECT_EQ(d.cells.size(), 11u);
  const PathResult o = p.aStar({5, 5}, {15, 8});  // octile: 7 straight + 3 diagonal
  EXPECT_NEAR(o.cost, (7 + 3 * kS2) * 0.05 * 20.0, 1e-12);
  const PathResult z = p.dijkstra({4, 4}, {4, 4});
  ASSERT_TRUE(z.found());
  EXPECT_EQ(z.cost, 0.0);
  EXPECT_EQ(z.cells.size(), 1u);
}

TEST(GridPlanner, EdgeCostIsThatOfTheCellLeft) {
  // Eq. 4 with c(ν_a, ν_b) = c_plan(ν_a): the matrix is asymmetric.
  const GridGeometry g = grid(2, 1, 0.1);
  Layer c(2, 1);
  c << 1.0f, 5.0f;
  const GridPlanner p(c, g);
  EXPECT_NEAR(p.moveCost({0, 0}, {1, 0}), 0.1, 1e-12);
  EXPECT_NEAR(p.moveCost({1, 0}, {0, 0}), 0.5, 1e-12);
  const Eigen::MatrixXd D = p.distanceMatrix({CellIndex(0, 0), CellIndex(1, 0)});
  EXPECT_EQ(D(0, 0), 0.0);
  EXPECT_NEAR(D(0, 1), 0.1, 1e-12);
  EXPECT_NEAR(D(1, 0), 0.5, 1e-12);
}

TEST(GridPlanner, DetourThroughAGapWithTheCornerRule) {
  // A wall at x = 10 with a single gap at the top row y = 19.
  const GridGeometry g = grid(21, 20);
  Layer c = g.makeLayer(1.0f);
  for (int iy = 0; iy < 19; ++iy) c(10, iy) = std::numeric_limits<float>::infinity();
  const GridPlanner p(c, g);
  // The gap can only be entered from (9, 19) and left to (11, 19): diagonals past the wall's end
  // would cut its corner.
  EXPECT_EQ(p.moveCost({9, 18}, {10, 19}), kInf);
  EXPECT_LT(p.moveCost({9, 19}, {10, 19}), kInf);
  const PathResult r = p.dijkstra({5, 5}, {15, 5});
  expectConnected(r, p);
  EXPECT_NEAR(r.cost, (22 + 8 * kS2) * 0.05, 1e-12);
  EXPECT_NEAR(p.aStar({5, 5}, {15, 5}).cost, r.cost, 1e-12);
}

TEST(GridPlanner, CornerRuleForbidsCuttingAnInvalidCorner) {
  const GridGeometry g = grid(2, 2);
  Layer c = g.makeLayer(1.0f);
  c(1, 0) = travex::kUnknown;
  const GridPlanner p(c, g);
  EXPECT_EQ(p.moveCost({0, 0}, {1, 1}), kInf);
  const PathResult r = p.dijkstra({0, 0}, {1, 1});
  ASSERT_TRUE(r.found());
  EXPECT_NEAR(r.cost, 2 * 0.05, 1e-12);
  EXPECT_EQ(r.cells.size(), 3u);
}

TEST(GridPlanner, TakesTheCheaperLongWayAroundCostlyTerrain) {
  // A band of cost 100 at x = 18..21, y = 0..16; cost 1 elsewhere (including y = 17..20).
  const GridGeometry g = grid(40, 21);
  Layer c = g.makeLayer(1.0f);
  for (int ix = 18; ix <= 21; ++ix)
    for (int iy = 0; iy <= 16; ++iy) c(ix, iy) = 100.0f;
  const GridPlanner p(c, g);
  const PathResult r = p.dijkstra({10, 2}, {30, 2});
  expectConnected(r, p);
  // Octile to (18, 17), three straight steps across the band's top, octile down to (30, 2).
  EXPECT_NEAR(r.cost, (16 + 17 * kS2) * 0.05, 1e-12);
  for (std::size_t i = 0; i + 1 < r.cells.size(); ++i)
    EXPECT_EQ(c(r.cells[i].x(), r.cells[i].y()), 1.0f) << "leaves a costly cell";
  // Through the band the cost would be far higher.
  EXPECT_LT(r.cost, (16 + 4 * 100) * 0.05);
}

TEST(GridPlanner, UnreachableAndInvalidEndpoints) {
  const GridGeometry g = grid(20, 10);
  Layer c = g.makeLayer(2.0f);
  for (int iy = 0; iy < 10; ++iy) c(10, iy) = std::numeric_limits<float>::infinity();
  const GridPlanner p(c, g);
  EXPECT_EQ(p.dijkstra({2, 2}, {15, 2}).status, PathStatus::Unreachable);
  EXPECT_EQ(p.aStar({2, 2}, {15, 2}).status, PathStatus::Unreachable);
  EXPECT_EQ(p.dijkstra({2, 2}, {15, 2}).cost, kInf);
  EXPECT_EQ(p.dijkstra({10, 2}, {15, 2}).status, PathStatus::StartInvalid);
  EXPECT_EQ(p.dijkstra({2, 2}, {10, 2}).status, PathStatus::GoalInvalid);
  EXPECT_EQ(p.aStar({-1, 2}, {3, 2}).status, PathStatus::StartInvalid);
  EXPECT_EQ(p.aStar({2, 2}, {3, 20}).status, PathStatus::GoalInvalid);
  EXPECT_STREQ(toString(PathStatus::Unreachable), "unreachable");
  const std::vector<CellIndex> sites{{2, 2}, {15, 2}, {10, 5}, {5, 8}};
  const Eigen::MatrixXd D = p.distanceMatrix(sites);
  EXPECT_EQ(D(0, 1), kInf);
  EXPECT_EQ(D(1, 0), kInf);
  EXPECT_EQ(D(0, 2), kInf);  // invalid target
  EXPECT_EQ(D(2, 0), kInf);  // invalid source
  EXPECT_EQ(D(2, 2), kInf);
  EXPECT_LT(D(0, 3), kInf);
  EXPECT_EQ(D(1, 1), 0.0);
  const Layer reach = p.reachableMask({2, 2});
  EXPECT_EQ(reach.topRows(10).sum(), 100.0f);   // every cell with ix < 10
  EXPECT_EQ(reach.bottomRows(10).sum(), 0.0f);  // nothing with ix ≥ 10
  EXPECT_EQ(reach(10, 3), 0.0f);
  EXPECT_EQ(reach(12, 3), 0.0f);
  EXPECT_EQ(p.reachableMask({10, 3}).sum(), 0.0f);
}

TEST(GridPlanner, DijkstraMatchesBellmanFordOnARandomGrid) {
  const GridGeometry g = grid(17, 13);
  const GridPlanner p(randomCosts(g, 5), g);
  CellIndex start(8, 6);
  while (!p.isValid(start)) start.x() += 1;
  // Bellman–Ford with the planner's own move costs (brute force, |V| rounds).
  Eigen::ArrayXXd bf = Eigen::ArrayXXd::Constant(g.width, g.height, kInf);
  bf(start.x(), start.y()) = 0.0;
  for (int round = 0; round < g.size(); ++round) {
    bool changed = false;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        if (bf(ix, iy) == kInf) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const CellIndex b(ix + dx, iy + dy);
            const double nd = bf(ix, iy) + p.moveCost({ix, iy}, b);
            if (nd < kInf && nd < bf(b.x(), b.y()) - 1e-12) {
              bf(b.x(), b.y()) = nd;
              changed = true;
            }
          }
      }
    if (!changed) break;
  }
  const GridPlanner heap(randomCosts(g, 5), g, SearchQueue::BinaryHeap);
  for (const GridPlanner* q : {&p, &heap}) {
    const Eigen::ArrayXXd dj = q->costsFrom(start);
    for (int i = 0; i < g.size(); ++i) {
      if (bf(i) == kInf)
        EXPECT_EQ(dj(i), kInf);
      else
        EXPECT_NEAR(dj(i), bf(i), 1e-9);
    }
  }
  const Layer reach = p.reachableMask(start);
  for (int i = 0; i < g.size(); ++i) EXPECT_EQ(reach(i), bf(i) < kInf ? 1.0f : 0.0f);
}

TEST(GridPlanner, AStarEqualsDijkstra) {
  const GridGeometry g = grid(60, 45);
  const GridPlanner p(randomCosts(g, 9), g);
  auto rng = travex::makeRng(2, "pairs");
  int found = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const CellIndex a(static_cast<int>(travex::uniformIndex(rng, g.width)),
                      static_cast<int>(travex::uniformIndex(rng, g.height)));
    const CellIndex b(static_cast<int>(travex::uniformIndex(rng, g.width)),
                      static_cast<int>(travex::uniformIndex(rng, g.height)));
    const PathResult d = p.dijkstra(a, b), s = p.aStar(a, b);
    ASSERT_EQ(d.status, s.status);
    if (!d.found()) continue;
    ++found;
    EXPECT_NEAR(s.cost, d.cost, 1e-9 * d.cost);
    EXPECT_LE(s.expanded, d.expanded);
    expectConnected(s, p);
    expectConnected(d, p);
  }
  EXPECT_GT(found, 20);
}

TEST(GridPlanner, DistanceMatrixEqualsPointToPointDijkstra) {
  const GridGeometry g = grid(50, 40);
  const GridPlanner p(randomCosts(g, 13), g);
  ASSERT_TRUE(p.usesBucketQueue());
  const GridPlanner heap(randomCosts(g, 13), g, SearchQueue::BinaryHeap);
  ASSERT_FALSE(heap.usesBucketQueue());
  auto rng = travex::makeRng(4, "sites");
  std::vector<CellIndex> sites;
  while (sites.size() < 12) {
    const CellIndex c(static_cast<int>(travex::uniformIndex(rng, g.width)),
                      static_cast<int>(travex::uniformIndex(rng, g.height)));
    if (p.isValid(c) || sites.size() == 5) sites.push_back(c);  // one may be invalid
  }
  sites.push_back(sites[2]);  // a duplicate target
  const Eigen::MatrixXd D = p.distanceMatrix(sites);
  int finite = 0;
  for (std::size_t i = 0; i < sites.size(); ++i)
    for (std::size_t j = 0; j < sites.size(); ++j) {
      const PathResult r = p.dijkstra(sites[i], sites[j]);
      if (r.found()) {
        EXPECT_NEAR(D(i, j), r.cost, 1e-9 * std::max(1.0, r.cost));
        ++finite;
      } else {
        EXPECT_EQ(D(i, j), kInf) << i << "," << j;
      }
    }
  EXPECT_GT(finite, 50);
  // The binary-heap queue gives the same matrix.
  const Eigen::MatrixXd H = heap.distanceMatrix(sites);
  for (Eigen::Index i = 0; i < D.size(); ++i)
    EXPECT_TRUE(H(i) == D(i) || std::abs(H(i) - D(i)) <= 1e-9 * D(i));
  // Rectangular form: robot → sites.
  const Eigen::MatrixXd R = p.distanceMatrix({sites[0]}, sites);
  for (std::size_t j = 0; j < sites.size(); ++j) EXPECT_EQ(R(0, j), D(0, j));
}

TEST(GridPlanner, DistanceMatrixIsTheSameOnAnyNumberOfWorkers) {
  // Each source's search is one worker's: the matrix cannot depend on the workers' count or
  // timing. More sources than workers, so every worker runs several searches on its state.
  const GridGeometry g = grid(60, 45);
  const GridPlanner p(randomCosts(g, 29), g);
  auto rng = travex::makeRng(8, "sites");
  std::vector<CellIndex> sites;
  while (sites.size() < 40) {
    const CellIndex c(static_cast<int>(travex::uniformIndex(rng, g.width)),
                      static_cast<int>(travex::uniformIndex(rng, g.height)));
    if (p.isValid(c) || sites.size() == 7) sites.push_back(c);  // one invalid source
  }
  const Eigen::MatrixXd one = p.distanceMatrix(sites, 1);
  int finite = 0;
  for (Eigen::Index i = 0; i < one.size(); ++i) finite += one(i) < kInf;
  ASSERT_GT(finite, 1000);
  for (int threads : {2, 3, 8, 0}) {
    const Eigen::MatrixXd many = p.distanceMatrix(sites, threads);
    ASSERT_EQ(many.rows(), one.rows());
    for (Eigen::Index i = 0; i < one.size(); ++i)
      ASSERT_EQ(many(i), one(i)) << "threads " << threads << ", entry " << i;
  }
}

TEST(GridPlanner, ZeroCostCellsFallBackToTheHeap) {
  const GridGeometry g = grid(10, 3);
  Layer c = g.makeLayer(1.0f);
  for (int ix = 2; ix < 8; ++ix) c(ix, 1) = 0.0f;  // free corridor
  const GridPlanner p(c, g);
  EXPECT_FALSE(p.usesBucketQueue());
  const Eigen::MatrixXd D = p.distanceMatrix({CellIndex(0, 1)}, {CellIndex(9, 1)});
  EXPECT_NEAR(D(0, 0), (2 + 0 + 1) * 0.05, 1e-12);  // leaves (0,1), (1,1) at 1 and (8,1) at 1
  EXPECT_NEAR(p.aStar({0, 1}, {9, 1}).cost, D(0, 0), 1e-12);
}

TEST(GridPlanner, WideCostRangeStillExact) {
  // Costs spanning 1e-3 … 20: the circular bucket array would exceed its cap, so the heap is used;
  // a moderate range keeps the bucket queue. Both agree with point-to-point A*.
  const GridGeometry g = grid(30, 30);
  for (float lo : {1e-3f, 0.5f}) {
    Layer c = randomCosts(g, 21);
    c(3, 3) = lo;
    c(4, 3) = lo;
    const GridPlanner p(c, g);
    EXPECT_EQ(p.usesBucketQueue(), lo > 0.1f);
    const std::vector<CellIndex> sites{{3, 3}, {25, 25}, {4, 20}, {22, 6}};
    const Eigen::MatrixXd D = p.distanceMatrix(sites);
    for (std::size_t i = 0; i < sites.size(); ++i)
      for (std::size_t j = 0; j < sites.size(); ++j) {
        const PathResult r = p.aStar(sites[i], sites[j]);
        if (r.found())
          EXPECT_NEAR(D(i, j), r.cost, 1e-9 * std::max(1.0, r.cost));
        else
          EXPECT_EQ(D(i, j), kInf);
      }
  }
}

TEST(GridPlanner, PlansOnACostMap) {
  const GridGeometry g = grid(20, 20);
  const CostMap m = CostMap::flat(g.makeLayer(1.0f), g, CostMapOptions{});
  const GridPlanner p(m);
  EXPECT_NEAR(p.dijkstra({0, 0}, {0, 10}).cost, 10 * 0.05 * 20.0, 1e-12);  // 1/v_max = 20
}

TEST(GridPlanner, StraightSegments) {
  const std::vector<CellIndex> path{{0, 0}, {1, 0}, {2, 0}, {3, 1}, {4, 2}, {4, 3}, {4, 4}};
  const std::vector<CellIndex> s = GridPlanner::straightSegments(path);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_TRUE((s[0] == CellIndex(0, 0)).all());
  EXPECT_TRUE((s[1] == CellIndex(2, 0)).all());
  EXPECT_TRUE((s[2] == CellIndex(4, 2)).all());
  EXPECT_TRUE((s[3] == CellIndex(4, 4)).all());
  EXPECT_EQ(GridPlanner::straightSegments({{1, 1}}).size(), 1u);
}

TEST(GridPlanner, BadInput) {
  const GridGeometry g = grid(5, 5);
  EXPECT_THROW(GridPlanner(Layer::Ones(4, 5), g), travex::InvalidInput);
  Layer neg = g.makeLayer(1.0f);
  neg(1, 1) = -2.0f;
  EXPECT_THROW(GridPlanner(neg, g), travex::InvalidInput);
  const GridPlanner none(inf(g), g);
  EXPECT_EQ(none.dijkstra({1, 1}, {2, 2}).status, PathStatus::StartInvalid);
  EXPECT_EQ(none.distanceMatrix({CellIndex(1, 1)}).size(), 1);
}
