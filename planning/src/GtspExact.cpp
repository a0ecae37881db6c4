// Exact GTSP by the Held–Karp dynamic program over (visited sets, last node), and the greedy
// myopic baseline of the paper.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "travex/core/Error.hpp"
#include "travex/planning/GtspSolver.hpp"

namespace travex::planning {

namespace {

constexpr int kMaxExactSets = 20;
constexpr double kMaxExactEntries = 16777216.0;  // 2^24 doubles = 128 MB
constexpr double kInf = std::numeric_limits<double>::infinity();

int pickStartSet(const GtspInstance& inst, int start_set) {
  if (start_set >= inst.setCount())
    throw InvalidConfig("GTSP start_set " + std::to_string(start_set) + " is outside 0.." +
                        std::to_string(inst.setCount() - 1));
  if (start_set >= 0) return start_set;
  int best = 0;
  for (int s = 1; s < inst.setCount(); ++s)
    if (inst.set(s).size() < inst.set(best).size()) best = s;
  return best;
}

/// min over i < len of a[i] + b[i]; SSE2 when available (two doubles per instruction).
inline double minPlus(const double* a, const double* b, int len) {
  if (len == 1) return a[0] + b[0];
  double best = kInf;
  int i = 0;
#if defined(__SSE2__)
  __m128d m0 = _mm_set1_pd(kInf), m1 = m0;
  for (; i + 4 <= len; i += 4) {
    m0 = _mm_min_pd(m0, _mm_add_pd(_mm_loadu_pd(a + i), _mm_loadu_pd(b + i)));
    m1 = _mm_min_pd(m1, _mm_add_pd(_mm_loadu_pd(a + i + 2), _mm_loadu_pd(b + i + 2)));
  }
  m0 = _mm_min_pd(m0, m1);
  double lanes[2];
  _mm_storeu_pd(lanes, m0);
  best = std::min(lanes[0], lanes[1]);
#endif
  for (; i < len; ++i) {
    const double c = a[i] + b[i];
    if (c < best) best = c;
  }
  return best;
}

}  // namespace

bool exactFits(const GtspInstance& inst, int start_set) {
  const int s0 = pickStartSet(inst, start_set);
  const int m1 = inst.setCount() - 1;
  if (m1 + 1 > kMaxExactSets) return false;
  const double rest =
      static_cast<double>(inst.nodeCount()) - static_cast<double>(inst.set(s0).size());
  return std::ldexp(1.0, m1) * rest <= kMaxExactEntries;
}

double exactWork(const GtspInstance& inst, int start_set) {
  const int s0 = pickStartSet(inst, start_set);
  const int m1 = inst.setCount() - 1;
  if (m1 <= 0) return 0.0;
  const double k0 = static_cast<double>(inst.set(s0).size());
  const double rest = static_cast<double>(inst.nodeCount()) - k0;
  double sum = 0.0;
  for (int s = 0; s < inst.setCount(); ++s)
    if (s != s0) {
      const double k = static_cast<double>(inst.set(s).size());
      sum += k * (rest - k);
    }
  return k0 * (std::ldexp(1.0, m1 - 2) * sum + rest);
}

GtspSolution solveExact(const GtspInstance& inst, int start_set) {
  const int m = inst.setCount();
  const int s0 = pickStartSet(inst, start_set);
  GtspSolution sol;
  sol.method = GtspMethod::Exact;
  sol.optimal = true;
  if (m == 1) {
    sol.tour = {inst.set(0).front()};
    sol.cost = 0.0;
    return sol;
  }
  if (m > kMaxExactSets)
    throw InvalidConfig("exact GTSP solver: " + std::to_string(m) + " sets exceed its limit of " +
                        std::to_string(kMaxExactSets));
  const int m1 = m - 1;
  // The other sets, their nodes laid out contiguously (block j = set order[j]).
  std::vector<int> set_index;  // j -> set id
  for (int s = 0; s < m; ++s)
    if (s != s0) set_index.push_back(s);
  std::vector<int> node_of, block_begin(static_cast<std::size_t>(m1 + 1), 0);
  for (int j = 0; j < m1; ++j) {
    block_begin[static_cast<std::size_t>(j)] = static_cast<int>(node_of.size());
    for (int v : inst.set(set_index[static_cast<std::size_t>(j)])) node_of.push_back(v);
  }
  block_begin[static_cast<std::size_t>(m1)] = static_cast<int>(node_of.size());
  const int N = static_cast<int>(node_of.size());
  const std::size_t subsets = std::size_t{1} << m1;
  if (static_cast<double>(subsets) * N > kMaxExactEntries)
    throw InvalidConfig("exact GTSP solver: the DP table of 2^" + std::to_string(m1) + " x " +
                        std::to_string(N) + " entries exceeds its limit of 2^24");
  auto block = [&](int j) { return block_begin[static_cast<std::size_t>(j)]; };

  // tr[w·N + u] = w(node_of[u] → node_of[w]): the inner loop over u is contiguous.
  std::vector<double> tr(static_cast<std::size_t>(N) * static_cast<std::size_t>(N));
  for (int w = 0; w < N; ++w)
    for (int u = 0; u < N; ++u)
      tr[static_cast<std::size_t>(w) * N + u] =
          inst.cost(node_of[static_cast<std::size_t>(u)], node_of[static_cast<std::size_t>(w)]);
  // Not initialised: dp[T][w] is written before it is read for every w in T's sets (T runs in
  // increasing order, so every S ⊂ T is done), and entries of nodes outside T are never read.
  const std::unique_ptr<double[]> dp(new double[subsets * static_cast<std::size_t>(N)]);
  auto at = [&](std::size_t S) { return dp.get() + S * static_cast<std::size_t>(N); };

  double best_cost = kInf;
  std::vector<int> best_tour;
  std::vector<std::pair<int, int>> ranges;  // node ranges of a subset's blocks
  ranges.reserve(static_cast<std::size_t>(m1));
  std::vector<int> blocks(static_cast<std::size_t>(m1));
  for (int r : inst.set(s0)) {
    for (int j = 0; j < m1; ++j)
      for (int u = block(j); u < block(j + 1); ++u)
        at(std::size_t{1} << j)[u] = inst.cost(r, node_of[static_cast<std::size_t>(u)]);
    for (std::size_t T = 1; T < subsets; ++T) {
      if ((T & (T - 1)) == 0) continue;  // singletons are initialised
      double* dT = at(T);
      int nb = 0;
      for (int p = 0; p < m1; ++p)
        if (T & (std::size_t{1} << p)) blocks[static_cast<std::size_t>(nb++)] = p;
      for (int jj = 0; jj < nb; ++jj) {
        const int j = blocks[static_cast<std::size_t>(jj)];
        const std::size_t S = T & ~(std::size_t{1} << j);
        const double* dS = at(S);
        // Node ranges of S: T's blocks without j, adjacent blocks merged.
        ranges.clear();
        for (int kk = 0; kk < nb; ++kk) {
          if (kk == jj) continue;
          const int p = blocks[static_cast<std::size_t>(kk)];
          if (!ranges.empty() && ranges.back().second == block(p))
            ranges.back().second = block(p + 1);
          else
            ranges.emplace_back(block(p), block(p + 1));
        }
        for (int w = block(j); w < block(j + 1); ++w) {
          const double* col = tr.data() + static_cast<std::size_t>(w) * N;
          double best = kInf;
          for (const auto& [b, e] : ranges) best = std::min(best, minPlus(dS + b, col + b, e - b));
          dT[w] = best;
        }
      }
    }
    const std::size_t full = subsets - 1;
    int last = -1;
    double c_best = kInf;
    for (int w = 0; w < N; ++w) {
      const double c = at(full)[w] + inst.cost(node_of[static_cast<std::size_t>(w)], r);
      if (c < c_best) {
        c_best = c;
        last = w;
      }
    }
    if (!(c_best < best_cost)) continue;
    best_cost = c_best;
    // Backtrack: recomputing the same sums gives bit-identical values.
    std::vector<int> rev;
    std::size_t T = full;
    int w = last;
    while (true) {
      rev.push_back(node_of[static_cast<std::size_t>(w)]);
      int j = 0;
      while (!(w >= block(j) && w < block(j + 1))) ++j;
      const std::size_t S = T & ~(std::size_t{1} << j);
      if (S == 0) break;
      const double target = at(T)[w];
      int prev = -1;
      for (int u = 0; u < N && prev < 0; ++u) {
        int ju = 0;
        while (!(u >= block(ju) && u < block(ju + 1))) ++ju;
        if (!(S & (std::size_t{1} << ju))) continue;
        if (at(S)[u] + tr[static_cast<std::size_t>(w) * N + u] == target) prev = u;
      }
      if (prev < 0) throw NumericalError("exact GTSP solver: backtracking failed");
      T = S;
      w = prev;
    }
    best_tour.assign(1, r);
    best_tour.insert(best_tour.end(), rev.rbegin(), rev.rend());
  }
  sol.tour = std::move(best_tour);
  sol.cost = inst.tourCost(sol.tour);
  return sol;
}

GtspSolution solveGreedy(const GtspInstance& inst, int start_set) {
  const int m = inst.setCount();
  const int n = inst.nodeCount();
  const int s0 = pickStartSet(inst, start_set);
  GtspSolution sol;
  sol.method = GtspMethod::Greedy;
  double best_cost = kInf;
  std::vector<char> visited(static_cast<std::size_t>(m));
  std::vector<int> tour;
  for (int r : inst.set(s0)) {
    std::fill(visited.begin(), visited.end(), 0);
    visited[static_cast<std::size_t>(s0)] = 1;
    tour.assign(1, r);
    int u = r;
    for (int step = 1; step < m; ++step) {
      const double* row = inst.row(u);
      int next = -1;
      double c_next = kInf;
      for (int v = 0; v < n; ++v)
        if (!visited[static_cast<std::size_t>(inst.setOf(v))] && row[v] < c_next) {
          c_next = row[v];
          next = v;
        }
      visited[static_cast<std::size_t>(inst.setOf(next))] = 1;
      tour.push_back(next);
      u = next;
    }
    const double c = inst.tourCost(tour);
    if (c < best_cost) {
      best_cost = c;
      sol.tour = tour;
    }
  }
  sol.cost = best_cost;
  return sol;
}

}  // namespace travex::planning
