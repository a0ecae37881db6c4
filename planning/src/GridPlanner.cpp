#include "travex/planning/GridPlanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "travex/core/Error.hpp"

namespace travex::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kSqrt2 = std::sqrt(2.0);

// The 8 moves: 0–3 straight, 4–7 diagonal (dx, dy).
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// Min-heap of (key, padded index) with lazy deletion (stale entries are skipped when popped).
class Heap {
 public:
  void clear() { items_.clear(); }
  [[nodiscard]] bool empty() const { return items_.empty(); }
  void push(double key, int node) {
    items_.emplace_back(key, node);
    std::push_heap(items_.begin(), items_.end(), std::greater<>());
  }
  std::pair<double, int> pop() {
    std::pop_heap(items_.begin(), items_.end(), std::greater<>());
    const auto top = items_.back();
    items_.pop_back();
    return top;
  }

 private:
  std::vector<std::pair<double, int>> items_;
};

}  // namespace

const char* toString(PathStatus s) {
  switch (s) {
    case PathStatus::Found:
      return "found";
    case PathStatus::StartInvalid:
      return "start invalid";
    case PathStatus::GoalInvalid:
      return "goal invalid";
    case PathStatus::Unreachable:
      return "unreachable";
  }
  return "unknown";
}

/// Scratch of one or more searches on the same planner. mark_[p] == 2·epoch: open (dist_ valid),
/// 2·epoch + 1: settled; anything else: unseen. A new epoch resets everything in O(1).
struct GridPlanner::Search {
  explicit Search(std::size_t n) : dist(n, kInf), parent(n, -1), mark(n, 0) {}
  void nextEpoch() {
    open_mark += 2;
    heap.clear();
  }
  [[nodiscard]] bool seen(int p) const { return mark[p] == open_mark || mark[p] == open_mark + 1; }
  [[nodiscard]] bool settled(int p) const { return mark[p] == open_mark + 1; }

  std::vector<double> dist;
  std::vector<int> parent;
  std::vector<std::uint32_t> mark;
  std::uint32_t open_mark = 0;
  Heap heap;
};

GridPlanner::GridPlanner(const CostMap& cost_map)
    : GridPlanner(cost_map.planningCost(), cost_map.geometry()) {}

GridPlanner::GridPlanner(const Layer& planning_cost, const GridGeometry& g) : geometry_(g) {
  if (planning_cost.rows() != g.width || planning_cost.cols() != g.height)
    throw InvalidInput("GridPlanner: planning cost layer is " +
                       std::to_string(planning_cost.rows()) + "x" +
                       std::to_string(planning_cost.cols()) + " cells but the grid is " +
                       std::to_string(g.width) + "x" + std::to_string(g.height));
  padded_width_ = g.width + 2;
  padded_height_ = g.height + 2;
  const std::size_t n = static_cast<std::size_t>(padded_width_) * padded_height_;
  straight_cost_.assign(n, kInf);
  min_cost_per_m_ = kInf;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const float c = planning_cost(ix, iy);
      if (c < 0.0f)
        throw InvalidInput("GridPlanner: cell (" + std::to_string(ix) + ", " + std::to_string(iy) +
                           ") has negative planning cost " + std::to_string(c));
      if (!std::isfinite(c)) continue;
      straight_cost_[padded(CellIndex(ix, iy))] = static_cast<double>(c) * g.resolution;
      min_cost_per_m_ = std::min(min_cost_per_m_, static_cast<double>(c));
    }
  // Allowed moves per node as a bit mask (neighbour is a node; corner rule on diagonals).
  moves_.assign(n, 0);
  for (int k = 0; k < 8; ++k) offset_[k] = kDy[k] * padded_width_ + kDx[k];
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const int p = padded(CellIndex(ix, iy));
      if (straight_cost_[p] == kInf) continue;
      std::uint8_t m = 0;
      for (int k = 0; k < 8; ++k) {
        if (straight_cost_[p + offset_[k]] == kInf) continue;
        if (k >= 4 && (straight_cost_[p + kDx[k]] == kInf ||
                       straight_cost_[p + kDy[k] * padded_width_] == kInf))
          continue;  // corner rule
        m = static_cast<std::uint8_t>(m | (1u << k));
      }
      moves_[p] = m;
    }
  if (min_cost_per_m_ == kInf) min_cost_per_m_ = 0.0;
}

bool GridPlanner::isValid(const CellIndex& c) const {
  return geometry_.contains(c) && straight_cost_[padded(c)] < kInf;
}

double GridPlanner::moveCost(const CellIndex& a, const CellIndex& b) const {
  if (!isValid(a) || !isValid(b)) return kInf;
  const CellIndex d = b - a;
  if (d.x() == 0 && d.y() == 0) return 0.0;
  for (int k = 0; k < 8; ++k)
    if (kDx[k] == d.x() && kDy[k] == d.y()) {
      const int p = padded(a);
      if (!(moves_[p] & (1u << k))) return kInf;
      return straight_cost_[p] * (k < 4 ? 1.0 : kSqrt2);  // Eq. 4
    }
  return kInf;
}

double GridPlanner::pathCost(const std::vector<CellIndex>& cells) const {
  if (cells.empty() || !isValid(cells.front())) return kInf;
  double total = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i) total += moveCost(cells[i - 1], cells[i]);
  return total;
}

namespace {

/// One search from `source`: Dijkstra (h ≡ 0) or A* (consistent h). Stops when `stop(p)` returns
/// true for a settled node p. Returns the number of settled nodes.
template <typename Heuristic, typename Stop>
int runSearch(const std::vector<double>& straight_cost, const std::vector<std::uint8_t>& moves,
              const int (&offset)[8], std::vector<double>& dist, std::vector<int>& parent,
              std::vector<std::uint32_t>& mark, std::uint32_t open_mark, Heap& heap, int source,
              Heuristic h, Stop stop) {
  const std::uint32_t closed_mark = open_mark + 1;
  dist[source] = 0.0;
  parent[source] = -1;
  mark[source] = open_mark;
  heap.push(h(source), source);
  int settled = 0;
  while (!heap.empty()) {
    const auto [key, u] = heap.pop();
    if (mark[u] == closed_mark) continue;  // stale entry
    mark[u] = closed_mark;
    ++settled;
    if (stop(u)) break;
    const double du = dist[u];
    const double cu = straight_cost[u];
    const double step[2] = {cu, cu * kSqrt2};  // Eq. 4: ‖(ν_a, ν_b)‖ · c_plan(ν_a)
    for (unsigned m = moves[u]; m != 0; m &= m - 1) {
      const int k = __builtin_ctz(m);
      const int v = u + offset[k];
      if (mark[v] == closed_mark) continue;
      const double nd = du + step[k >> 2];
      if (mark[v] != open_mark || nd < dist[v]) {
        dist[v] = nd;
        parent[v] = u;
        mark[v] = open_mark;
        heap.push(nd + h(v), v);
      }
    }
    (void)key;
  }
  return settled;
}

}  // namespace

PathResult GridPlanner::pointToPoint(const CellIndex& start, const CellIndex& goal,
                                     bool use_heuristic) const {
  PathResult r;
  if (!isValid(start)) {
    r.status = PathStatus::StartInvalid;
    return r;
  }
  if (!isValid(goal)) {
    r.status = PathStatus::GoalInvalid;
    return r;
  }
  Search s(straight_cost_.size());
  s.nextEpoch();
  const int src = padded(start), dst = padded(goal);
  const int gx = dst % padded_width_, gy = dst / padded_width_;
  const double scale = geometry_.resolution * min_cost_per_m_;
  const int pw = padded_width_;
  auto stop = [dst](int p) { return p == dst; };
  if (use_heuristic) {
    auto h = [gx, gy, pw, scale](int p) {
      const int dx = std::abs(p % pw - gx), dy = std::abs(p / pw - gy);
      const int lo = std::min(dx, dy), hi = std::max(dx, dy);
      return scale * ((hi - lo) + kSqrt2 * lo);  // octile distance × min cost: admissible
    };
    r.expanded = runSearch(straight_cost_, moves_, offset_, s.dist, s.parent, s.mark, s.open_mark,
                           s.heap, src, h, stop);
  } else {
    r.expanded = runSearch(
        straight_cost_, moves_, offset_, s.dist, s.parent, s.mark, s.open_mark, s.heap, src,
        [](int) { return 0.0; }, stop);
  }
  if (!s.settled(dst)) {
    r.status = PathStatus::Unreachable;
    return r;
  }
  r.status = PathStatus::Found;
  r.cost = s.dist[dst];
  for (int p = dst; p != -1; p = s.parent[p]) r.cells.push_back(unpadded(p));
  std::reverse(r.cells.begin(), r.cells.end());
  return r;
}

PathResult GridPlanner::dijkstra(const CellIndex& start, const CellIndex& goal) const {
  return pointToPoint(start, goal, false);
}

PathResult GridPlanner::aStar(const CellIndex& start, const CellIndex& goal) const {
  return pointToPoint(start, goal, true);
}

Eigen::MatrixXd GridPlanner::distanceMatrix(const std::vector<CellIndex>& sources,
                                            const std::vector<CellIndex>& targets) const {
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(sources.size()),
                                                static_cast<Eigen::Index>(targets.size()), kInf);
  if (sources.empty() || targets.empty()) return D;
  Search s(straight_cost_.size());
  // Distinct valid targets; a node settles once, so counting them gives the early exit.
  std::vector<std::uint8_t> is_target(straight_cost_.size(), 0);
  int distinct = 0;
  for (const CellIndex& t : targets)
    if (isValid(t) && !is_target[padded(t)]) {
      is_target[padded(t)] = 1;
      ++distinct;
    }
  if (distinct == 0) return D;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (!isValid(sources[i])) continue;
    s.nextEpoch();
    int remaining = distinct;
    auto stop = [&](int p) { return is_target[p] && --remaining == 0; };
    runSearch(
        straight_cost_, moves_, offset_, s.dist, s.parent, s.mark, s.open_mark, s.heap,
        padded(sources[i]), [](int) { return 0.0; }, stop);
    for (std::size_t j = 0; j < targets.size(); ++j)
      if (isValid(targets[j]) && s.settled(padded(targets[j])))
        D(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = s.dist[padded(targets[j])];
  }
  return D;
}

Eigen::MatrixXd GridPlanner::distanceMatrix(const std::vector<CellIndex>& sites) const {
  return distanceMatrix(sites, sites);
}

Eigen::ArrayXXd GridPlanner::costsFrom(const CellIndex& start) const {
  Eigen::ArrayXXd out = Eigen::ArrayXXd::Constant(geometry_.width, geometry_.height, kInf);
  if (!isValid(start)) return out;
  Search s(straight_cost_.size());
  s.nextEpoch();
  runSearch(
      straight_cost_, moves_, offset_, s.dist, s.parent, s.mark, s.open_mark, s.heap, padded(start),
      [](int) { return 0.0; }, [](int) { return false; });
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix) {
      const int p = padded(CellIndex(ix, iy));
      if (s.settled(p)) out(ix, iy) = s.dist[p];
    }
  return out;
}

Layer GridPlanner::reachableMask(const CellIndex& start) const {
  const Eigen::ArrayXXd c = costsFrom(start);
  return (c < kInf).cast<float>();
}

std::vector<CellIndex> GridPlanner::straightSegments(const std::vector<CellIndex>& path) {
  if (path.size() <= 2) return path;
  std::vector<CellIndex> out{path.front()};
  for (std::size_t i = 1; i + 1 < path.size(); ++i)
    if (((path[i + 1] - path[i]) != (path[i] - path[i - 1])).any()) out.push_back(path[i]);
  out.push_back(path.back());
  return out;
}

}  // namespace travex::planning
