#include "travex/planning/GridPlanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Parallel.hpp"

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

/// Scratch of one or more searches on the same planner. Per node, one 16-byte record (a single
/// cache line access per relaxation): node[p].mark == open_mark: open (dist valid),
/// open_mark + 1: settled; anything else: unseen. A new epoch resets everything in O(1).
struct GridPlanner::Search {
  struct Node {
    double dist = kInf;
    std::uint32_t mark = 0;
    int parent = -1;
  };
  explicit Search(std::size_t n) : node(n) {}
  void nextEpoch() {
    open_mark += 2;
    heap.clear();
  }
  [[nodiscard]] bool settled(int p) const { return node[p].mark == open_mark + 1; }

  std::vector<Node> node;
  std::uint32_t open_mark = 0;
  Heap heap;
  std::vector<std::vector<int>> buckets;  ///< circular bucket array, allocated on first use
};

GridPlanner::GridPlanner(const CostMap& cost_map, SearchQueue queue)
    : GridPlanner(cost_map.planningCost(), cost_map.geometry(), queue) {}

GridPlanner::GridPlanner(const Layer& planning_cost, const GridGeometry& g, SearchQueue queue)
    : geometry_(g) {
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

  // Bucket queue: Δ slightly below the smallest move cost d·c_min, so that a relaxation (≥ d·c_min)
  // always moves to a strictly later bucket even after rounding; the circular array spans the
  // largest move cost √2·d·c_max.
  double max_cost_per_m = 0.0;
  for (double c : straight_cost_)
    if (c < kInf) max_cost_per_m = std::max(max_cost_per_m, c / g.resolution);
  if (queue == SearchQueue::Auto && min_cost_per_m_ > 0.0) {
    const double width = g.resolution * min_cost_per_m_ * (1.0 - 1e-6);
    const double span = kSqrt2 * g.resolution * max_cost_per_m / width;
    if (span < 4094.0) {  // bounds the empty buckets scanned per unit of cost
      bucket_count_ = 1;  // a power of two ≥ span + 2, so that the slot is a bit mask
      while (bucket_count_ < static_cast<int>(std::ceil(span)) + 2) bucket_count_ *= 2;
      inv_bucket_width_ = 1.0 / width;
    }
  }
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

template <typename Heuristic, typename Stop>
int GridPlanner::heapSearch(int source, Search& s, Heuristic h, Stop stop) const {
  using Node = Search::Node;
  s.nextEpoch();
  const std::uint32_t open_mark = s.open_mark, closed_mark = open_mark + 1;
  Node* node = s.node.data();
  node[source] = Node{0.0, open_mark, -1};
  s.heap.push(h(source), source);
  int settled = 0;
  while (!s.heap.empty()) {
    const int u = s.heap.pop().second;
    if (node[u].mark == closed_mark) continue;  // stale entry
    node[u].mark = closed_mark;
    ++settled;
    if (stop(u)) break;
    const double du = node[u].dist;
    const double step[2] = {straight_cost_[u], straight_cost_[u] * kSqrt2};  // Eq. 4
    for (unsigned m = moves_[u]; m != 0; m &= m - 1) {
      const int k = __builtin_ctz(m);
      const int v = u + offset_[k];
      Node& nv = node[v];
      if (nv.mark == closed_mark) continue;
      const double nd = du + step[k >> 2];
      if (nv.mark != open_mark || nd < nv.dist) {
        nv = Node{nd, open_mark, u};
        s.heap.push(nd + h(v), v);
      }
    }
  }
  return settled;
}

template <typename Stop>
int GridPlanner::oneToMany(int source, Search& s, Stop stop) const {
  if (bucket_count_ == 0)
    return heapSearch(
        source, s, [](int) { return 0.0; }, stop);
  using Node = Search::Node;
  s.nextEpoch();
  if (s.buckets.empty()) s.buckets.resize(static_cast<std::size_t>(bucket_count_));
  const std::uint32_t open_mark = s.open_mark, closed_mark = open_mark + 1;
  Node* node = s.node.data();
  const std::uint8_t* moves = moves_.data();
  const double* straight = straight_cost_.data();
  const double inv_width = inv_bucket_width_;
  const std::int64_t slot_mask = bucket_count_ - 1;
  node[source] = Node{0.0, open_mark, -1};
  s.buckets[0].push_back(source);
  std::int64_t pending = 1;
  int settled = 0;
  bool stopped = false;
  for (std::int64_t i = 0; pending > 0 && !stopped; ++i) {
    std::vector<int>& bucket = s.buckets[static_cast<std::size_t>(i & slot_mask)];
    // Relaxations only reach later buckets, less than bucket_count_ ahead: `bucket` cannot grow.
    for (std::size_t q = 0; q < bucket.size(); ++q) {
      const int u = bucket[q];
      --pending;
      Node& nu = node[u];
      // Settled, or stale: the node has since moved to an earlier bucket (its bucket is a pure
      // function of its distance, so a live entry always recomputes to i).
      if (nu.mark == closed_mark || static_cast<std::int64_t>(nu.dist * inv_width) != i) continue;
      nu.mark = closed_mark;
      ++settled;
      if (stop(u)) {
        stopped = true;
        break;
      }
      const double du = nu.dist;
      const double step[2] = {straight[u], straight[u] * kSqrt2};  // Eq. 4
      for (unsigned m = moves[u]; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        const int v = u + offset_[k];
        Node& nv = node[v];
        if (nv.mark == closed_mark) continue;
        const double nd = du + step[k >> 2];
        if (nv.mark != open_mark || nd < nv.dist) {
          nv.dist = nd;
          nv.mark = open_mark;
          s.buckets[static_cast<std::size_t>(static_cast<std::int64_t>(nd * inv_width) & slot_mask)]
              .push_back(v);
          ++pending;
        }
      }
    }
    bucket.clear();
  }
  if (stopped)
    for (auto& b : s.buckets) b.clear();
  return settled;
}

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
    r.expanded = heapSearch(src, s, h, stop);
  } else {
    r.expanded = heapSearch(
        src, s, [](int) { return 0.0; }, stop);
  }
  if (!s.settled(dst)) {
    r.status = PathStatus::Unreachable;
    return r;
  }
  r.status = PathStatus::Found;
  r.cost = s.node[dst].dist;
  for (int p = dst; p != -1; p = s.node[p].parent) r.cells.push_back(unpadded(p));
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
                                            const std::vector<CellIndex>& targets,
                                            int threads) const {
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(sources.size()),
                                                static_cast<Eigen::Index>(targets.size()), kInf);
  if (sources.empty() || targets.empty()) return D;
  // Distinct valid targets; a node settles once, so counting them gives the early exit.
  std::vector<std::uint8_t> is_target(straight_cost_.size(), 0);
  int distinct = 0;
  for (const CellIndex& t : targets)
    if (isValid(t) && !is_target[padded(t)]) {
      is_target[padded(t)] = 1;
      ++distinct;
    }
  if (distinct == 0) return D;
  // One search per source, each writing only its row of D; a worker reuses its search state.
  const int workers = std::min(resolveThreads(threads), static_cast<int>(sources.size()));
  std::vector<std::optional<Search>> searches(static_cast<std::size_t>(workers));
  parallelFor(sources.size(), workers, [&](std::size_t i, std::size_t worker) {
    if (!isValid(sources[i])) return;
    if (!searches[worker]) searches[worker].emplace(straight_cost_.size());
    Search& s = *searches[worker];
    int remaining = distinct;
    auto stop = [&](int p) { return is_target[p] && --remaining == 0; };
    oneToMany(padded(sources[i]), s, stop);
    for (std::size_t j = 0; j < targets.size(); ++j)
      if (isValid(targets[j]) && s.settled(padded(targets[j])))
        D(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            s.node[padded(targets[j])].dist;
  });
  return D;
}

Eigen::MatrixXd GridPlanner::distanceMatrix(const std::vector<CellIndex>& sites,
                                            int threads) const {
  return distanceMatrix(sites, sites, threads);
}

Eigen::ArrayXXd GridPlanner::costsFrom(const CellIndex& start) const {
  Eigen::ArrayXXd out = Eigen::ArrayXXd::Constant(geometry_.width, geometry_.height, kInf);
  if (!isValid(start)) return out;
  Search s(straight_cost_.size());
  oneToMany(padded(start), s, [](int) { return false; });
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix) {
      const int p = padded(CellIndex(ix, iy));
      if (s.settled(p)) out(ix, iy) = s.node[p].dist;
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
