// travex bench planning: cost map construction, valid robot positions and the site-to-site
// distance matrix (Eq. 6) on a 200 × 250 grid, each against a baseline measured in the same run.

#include <algorithm>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/CostMap.hpp"
#include "travex/planning/Footprint.hpp"
#include "travex/planning/GridPlanner.hpp"

namespace travex::tools {
namespace {

using planning::CostMap;
using planning::CostMapOptions;
using planning::GridPlanner;

/// A synthetic explored map: obstacle discs, an unknown band at the top, two terrains (pavement
/// and turf discs) with the small profile's two-gait costs.
struct BenchWorld {
  GridGeometry g;
  Layer passability;
  std::vector<Layer> gait_costs;
};

BenchWorld makeWorld(int width, int height, std::uint64_t seed) {
  BenchWorld w;
  w.g.resolution = 0.05;
  w.g.width = width;
  w.g.height = height;
  w.passability = w.g.makeLayer(1.0f);
  w.gait_costs = {w.g.makeLayer(1.0f), w.g.makeLayer(1.5f)};  // pavement: gait 0 fast
  auto rng = makeRng(seed, "bench-planning");
  auto disc = [&](double r_cells, auto&& paint) {
    const double cx = uniform01(rng) * width, cy = uniform01(rng) * height;
    for (int iy = 0; iy < height; ++iy)
      for (int ix = 0; ix < width; ++ix)
        if (std::hypot(ix + 0.5 - cx, iy + 0.5 - cy) <= r_cells) paint(ix, iy);
  };
  for (int k = 0; k < 30; ++k)  // turf: gait 0 is 5× slower (4.9 after Eq. 20), gait 1 copes
    disc(10 + 30 * uniform01(rng), [&](int ix, int iy) {
      w.gait_costs[0](ix, iy) = 4.9f;
      w.gait_costs[1](ix, iy) = 2.0f;
    });
  for (int k = 0; k < 25; ++k)  // obstacles
    disc(4 + 8 * uniform01(rng), [&](int ix, int iy) { w.passability(ix, iy) = 0.0f; });
  for (int iy = height - 20; iy < height; ++iy)  // not yet observed
    for (int ix = 0; ix < width; ++ix) {
      w.passability(ix, iy) = kUnknown;
      w.gait_costs[0](ix, iy) = w.gait_costs[1](ix, iy) = kUnknown;
    }
  return w;
}

/// Exact Euclidean cone by brute force over the window the cone can reach: (max − min) / c_loss.
Layer windowedCone(const Layer& f, const GridGeometry& g, double slope) {
  const float lo = f.isNaN().select(Layer::Constant(f.rows(), f.cols(), 1e30f), f).minCoeff();
  const float hi = f.isNaN().select(Layer::Constant(f.rows(), f.cols(), -1e30f), f).maxCoeff();
  const int R = static_cast<int>(std::ceil((hi - lo) / slope / g.resolution));
  Layer out = f;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      float best = -std::numeric_limits<float>::infinity();
      for (int jy = std::max(0, iy - R); jy <= std::min(g.height - 1, iy + R); ++jy)
        for (int jx = std::max(0, ix - R); jx <= std::min(g.width - 1, ix + R); ++jx) {
          const float v = f(jx, jy);
          if (v == v)
            best = std::max(
                best, v - static_cast<float>(slope * g.resolution * std::hypot(ix - jx, iy - jy)));
        }
      out(ix, iy) = best;
    }
  return out;
}

/// Valid robot positions by checking every disc cell of every centre.
Layer bruteValid(const Layer& pass, const GridGeometry& g, double r) {
  const auto offsets = planning::discOffsets(r, g.resolution);
  Layer out = g.makeLayer(0.0f);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      bool ok = true;
      for (const CellIndex& o : offsets) {
        const CellIndex q = CellIndex(ix, iy) + o;
        if (!g.contains(q) || !(pass(q.x(), q.y()) >= 0.5f)) {
          ok = false;
          break;
        }
      }
      out(ix, iy) = ok ? 1.0f : 0.0f;
    }
  return out;
}

std::vector<BenchResult> runPlanningBench(const BenchContext& ctx) {
  const double min_time = ctx.quick ? 0.1 : 0.5;
  const BenchWorld w = makeWorld(200, 250, 1);
  CostMapOptions o;  // small profile: r_robot 0.25 m, c_loss 10 /m
  std::vector<BenchResult> rows;
  const std::string size = std::to_string(w.g.width) + "x" + std::to_string(w.g.height);

  Layer valid;
  const double t_valid = measureSeconds(
      "valid", [&] { valid = planning::validRobotPositions(w.passability, w.g, 0.25); }, min_time);
  const double t_valid_brute = measureSeconds(
      "valid-brute", [&] { (void)bruteValid(w.passability, w.g, 0.25); }, min_time);
  rows.push_back({"validRobotPositions " + size + " r=0.25 m", t_valid * 1e3, "ms",
                  "per-cell disc check", t_valid_brute * 1e3, "OpenCV disc dilation"});

  CostMap map;
  const double t_map = measureSeconds(
      "costmap", [&] { map = CostMap::fromGaitCosts(w.gait_costs, valid, w.g, o); }, min_time);
  const double t_cone = measureSeconds(
      "cone", [&] { (void)planning::coneDilation(map.footprintCost(), w.g, o.cost_loss); },
      min_time);
  const double t_cone_brute = measureSeconds(
      "cone-brute", [&] { (void)windowedCone(map.footprintCost(), w.g, o.cost_loss); }, min_time);
  rows.push_back({"CostMap::fromGaitCosts " + size + " 2 gaits", t_map * 1e3, "ms", "", 0.0,
                  "Eq. 12/13, cone, walking gait"});
  rows.push_back({"c_loss cone, 5x5 chamfer sweep " + size, t_cone * 1e3, "ms",
                  "windowed exact Euclidean brute force", t_cone_brute * 1e3, "c_loss = 10 /m"});

  const GridPlanner planner(map);
  // The robot near the centre, then 100 goal sites drawn among the cells it can reach.
  CellIndex robot(w.g.width / 2, w.g.height / 2);
  auto rng = makeRng(2, "bench-planning-sites");
  while (!planner.isValid(robot))
    robot = CellIndex(static_cast<int>(uniformIndex(rng, w.g.width)),
                      static_cast<int>(uniformIndex(rng, w.g.height)));
  const Layer reach = planner.reachableMask(robot);
  std::vector<CellIndex> sites{robot};
  while (sites.size() < 101) {
    const CellIndex c(static_cast<int>(uniformIndex(rng, w.g.width)),
                      static_cast<int>(uniformIndex(rng, w.g.height)));
    if (reach(c.x(), c.y()) > 0.5f) sites.push_back(c);
  }
  const GridPlanner heap_planner(map, planning::SearchQueue::BinaryHeap);
  const double t_matrix = measureSeconds(
      "matrix", [&] { (void)planner.distanceMatrix(sites); }, min_time);
  const double t_matrix_heap = measureSeconds(
      "matrix-heap", [&] { (void)heap_planner.distanceMatrix(sites); }, min_time);
  const double t_full = measureSeconds(
      "full-dijkstra",
      [&] {
        for (const CellIndex& s : sites) (void)heap_planner.costsFrom(s);
      },
      min_time);
  const std::string reachable = std::to_string(static_cast<int>(reach.sum())) + " reachable cells";
  rows.push_back({"distanceMatrix 101x101 " + size + ", bucket queue", t_matrix * 1e3, "ms",
                  "101 full binary-heap Dijkstra runs, no early exit", t_full * 1e3,
                  "robot + 100 sites; target < 100 ms; " + reachable});
  rows.push_back({"distanceMatrix 101x101 " + size + ", binary heap", t_matrix_heap * 1e3, "ms",
                  "101 full binary-heap Dijkstra runs, no early exit", t_full * 1e3,
                  "same matrix, early exit only"});
  // The machine is shared: wall time includes waiting for a core. Process CPU time of the same
  // calls (single-threaded) is the one-core figure the < 100 ms target refers to.
  auto cpuSeconds = [](const std::function<void()>& fn, int repeats) {
    const std::clock_t c0 = std::clock();
    for (int k = 0; k < repeats; ++k) fn();
    return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / repeats;
  };
  const int repeats = ctx.quick ? 2 : 5;
  const double c_matrix = cpuSeconds([&] { (void)planner.distanceMatrix(sites); }, repeats);
  const double c_matrix_heap =
      cpuSeconds([&] { (void)heap_planner.distanceMatrix(sites); }, repeats);
  rows.push_back({"distanceMatrix 101x101 " + size + ", bucket queue, CPU", c_matrix * 1e3, "ms",
                  "binary heap, CPU", c_matrix_heap * 1e3,
                  "process CPU time (std::clock), mean of " + std::to_string(repeats)});

  // Point-to-point: A* against Dijkstra on the same 100 pairs (robot → each site).
  const double t_astar = measureSeconds(
      "astar",
      [&] {
        for (std::size_t j = 1; j < sites.size(); ++j) (void)planner.aStar(robot, sites[j]);
      },
      min_time);
  const double t_dijkstra = measureSeconds(
      "dijkstra",
      [&] {
        for (std::size_t j = 1; j < sites.size(); ++j) (void)planner.dijkstra(robot, sites[j]);
      },
      min_time);
  rows.push_back({"A* robot -> site, mean of 100", t_astar * 1e3 / 100, "ms",
                  "Dijkstra robot -> site (stops at the goal)", t_dijkstra * 1e3 / 100, ""});
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Planning, "planning",
                      "cost map, valid positions and the Eq. 6 distance matrix on 200x250 cells",
                      ::travex::tools::runPlanningBench)
