// travex's GTSP heuristic: adaptive large neighbourhood search with a queue-driven local search
// and exact node re-optimisation (docs/decisions/gtsp.md). Written for travex from the published
// descriptions of ALNS (Ropke & Pisinger 2006), GLNS (Smith & Imeson 2017) and the GTSP local
// searches of Karapetyan & Gutin (2011); no third-party code.

#include "travex/planning/GtspSolver.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Random.hpp"

namespace travex::planning {

const char* gtspMethodName(GtspMethod m) {
  switch (m) {
    case GtspMethod::Auto:
      return "auto";
    case GtspMethod::Alns:
      return "alns";
    case GtspMethod::Exact:
      return "exact";
    case GtspMethod::Greedy:
      return "greedy";
  }
  return "?";
}

GtspMethod parseGtspMethod(const std::string& name, const std::string& flag) {
  if (name == "auto") return GtspMethod::Auto;
  if (name == "alns") return GtspMethod::Alns;
  if (name == "exact") return GtspMethod::Exact;
  if (name == "greedy") return GtspMethod::Greedy;
  throw InvalidConfig(flag + ": '" + name + "' is not one of auto|alns|exact|greedy");
}

GtspSolverOptions GtspSolverOptions::fromParameters(const Parameters& p) {
  GtspSolverOptions o;
  o.iterations = static_cast<std::int64_t>(std::llround(p.get("gtsp_iterations")));
  o.time_limit_s = p.get("gtsp_time_limit");
  o.exact_max_sets = p.getInt("gtsp_exact_max_sets");
  return o;
}

std::int64_t autoIterations(int sets) {
  const std::int64_t m = std::max(sets, 1);
  // Linear for GTSPLIB-sized instances; the quadratic term gives the 100+ set instances the
  // rounds their longer tours need (docs/bench/gtsp.md).
  return 1000 + 30 * m + m * m / 5;
}

int autoTrials(int sets) {
  // Restarts make the short runs of small instances robust; large instances need one long
  // annealing run (at 200 sets three trials of a third ended 0.6–1.7 % worse, docs/bench/gtsp.md).
  if (sets <= 30) return 2;
  return sets <= 80 ? 3 : 1;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The local search looks for moves among each set's kNear nearest sets.
constexpr int kNear = 12;
/// Repair inserts a set next to one of its kNearInsert nearest sets already in the tour.
constexpr int kNearInsert = 16;
/// Auto uses the exact DP only when its work bound is below this (≈ 20 ms).
constexpr double kAutoExactWork = 3e7;

using Clock = std::chrono::steady_clock;

/// Per-instance caches shared by all trials.
struct Prepared {
  explicit Prepared(const GtspInstance& instance)
      : inst(instance),
        n(instance.nodeCount()),
        m(instance.setCount()),
        W(instance.weights().data()),
        sym(instance.symmetric()) {
    double wmax = 0.0;
    for (double x : instance.weights()) wmax = std::max(wmax, std::abs(x));
    // Integer weights: any real improvement is ≥ 1. Doubles: ignore changes at rounding level.
    eps = instance.integral() ? 0.5 : 1e-9 * std::max(wmax, 1e-300) * m;
    set_of.resize(static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) set_of[static_cast<std::size_t>(v)] = instance.setOf(v);
    const auto nm = static_cast<std::size_t>(n) * static_cast<std::size_t>(m);
    out_min.assign(nm, kInf);
    in_min.assign(nm, kInf);
    for (int u = 0; u < n; ++u)
      for (int v = 0; v < n; ++v) {
        if (set_of[static_cast<std::size_t>(u)] == set_of[static_cast<std::size_t>(v)]) continue;
        const double c = w(u, v);
        double& o = out_min[idx(set_of[static_cast<std::size_t>(v)], u)];
        if (c < o) o = c;
        double& i = in_min[idx(set_of[static_cast<std::size_t>(u)], v)];
        if (c < i) i = c;
      }
    set_dist.assign(static_cast<std::size_t>(m) * static_cast<std::size_t>(m), kInf);
    for (int u = 0; u < n; ++u)
      for (int q = 0; q < m; ++q) {
        double& d = set_dist[static_cast<std::size_t>(set_of[static_cast<std::size_t>(u)]) * m +
                             static_cast<std::size_t>(q)];
        d = std::min(d, out_min[idx(q, u)]);
      }
    near.resize(static_cast<std::size_t>(m));
    for (int p = 0; p < m; ++p) {
      auto& l = near[static_cast<std::size_t>(p)];
      for (int q = 0; q < m; ++q)
        if (q != p) l.push_back(q);
      std::stable_sort(l.begin(), l.end(),
                       [&](int a, int b) { return proximity(p, a) < proximity(p, b); });
    }
    double nn = 0.0;
    for (int p = 0; p < m && m > 1; ++p)
      nn += proximity(p, near[static_cast<std::size_t>(p)].front());
    noise = 0.5 * nn / m;
    smallest = 0;
    for (int s = 1; s < m; ++s)
      if (instance.set(s).size() < instance.set(smallest).size()) smallest = s;
  }

  [[nodiscard]] double w(int a, int b) const {
    return W[static_cast<std::size_t>(a) * static_cast<std::size_t>(n) +
             static_cast<std::size_t>(b)];
  }
  [[nodiscard]] std::size_t idx(int set, int node) const {
    return static_cast<std::size_t>(set) * static_cast<std::size_t>(n) +
           static_cast<std::size_t>(node);
  }
  /// Lower bound on inserting set s between nodes p and q: min_v w(p, v) + w(v, q).
  [[nodiscard]] double insertBound(int s, int p, int q) const {
    return out_min[idx(s, p)] + in_min[idx(s, q)];
  }
  [[nodiscard]] double setDist(int p, int q) const {
    return set_dist[static_cast<std::size_t>(p) * static_cast<std::size_t>(m) +
                    static_cast<std::size_t>(q)];
  }
  /// Symmetric closeness of two sets for neighbour lists.
  [[nodiscard]] double proximity(int p, int q) const {
    return std::min(setDist(p, q), setDist(q, p));
  }
  [[nodiscard]] const std::vector<int>& members(int s) const { return inst.set(s); }
  [[nodiscard]] int setOf(int v) const { return set_of[static_cast<std::size_t>(v)]; }

  const GtspInstance& inst;
  int n, m;
  const double* W;
  bool sym;
  double eps = 0.0;
  int smallest = 0;
  double noise = 0.0;  ///< insertion-noise amplitude: half the mean nearest-set distance
  std::vector<int> set_of;
  std::vector<double> out_min;         ///< m × n: [q][u] = min over v ∈ set q of w(u, v)
  std::vector<double> in_min;          ///< m × n: [q][u] = min over v ∈ set q of w(v, u)
  std::vector<double> set_dist;        ///< m × m: min over u ∈ p, v ∈ q of w(u, v)
  std::vector<std::vector<int>> near;  ///< per set: the other sets, closest first
};

/// Destroy operators; kDoubleBridge removes nothing and exchanges two adjacent segments instead.
enum Removal {
  kRandomRemoval,
  kSegmentRemoval,
  kDistanceRemoval,
  kWorstRemoval,
  kDoubleBridge,
  kRemovals
};
/// Repair operators: insertion order × with/without noise on the insertion costs.
enum Insertion {
  kRandomInsertion,
  kCheapestInsertion,
  kFarthestInsertion,
  kRandomNoisy,
  kCheapestNoisy,
  kFarthestNoisy,
  kInsertions
};

/// Roulette-wheel operator choice with adaptive weights (segments of kSegment rounds).
class AdaptiveWeights {
 public:
  explicit AdaptiveWeights(int count)
      : w_(static_cast<std::size_t>(count), 1.0),
        score_(static_cast<std::size_t>(count), 0.0),
        uses_(static_cast<std::size_t>(count), 0) {}
  int pick(Rng& rng) const {
    const double total = std::accumulate(w_.begin(), w_.end(), 0.0);
    double u = uniform01(rng) * total;
    for (std::size_t i = 0; i < w_.size(); ++i) {
      if (u < w_[i]) return static_cast<int>(i);
      u -= w_[i];
    }
    return static_cast<int>(w_.size()) - 1;
  }
  void reward(int op, double score) {
    score_[static_cast<std::size_t>(op)] += score;
    ++uses_[static_cast<std::size_t>(op)];
  }
  void endSegment() {
    for (std::size_t i = 0; i < w_.size(); ++i) {
      if (uses_[i] > 0)
        w_[i] = std::max(0.05, 0.7 * w_[i] + 0.3 * score_[i] / static_cast<double>(uses_[i]));
      score_[i] = 0.0;
      uses_[i] = 0;
    }
  }

 private:
  std::vector<double> w_, score_;
  std::vector<int> uses_;
};

/// One search: a current tour and the operators on it.
class Search {
 public:
  Search(const Prepared& P, Rng& rng) : P_(P), rng_(rng), m_(P.m) {
    pos_.assign(static_cast<std::size_t>(m_), -1);
    queued_.assign(static_cast<std::size_t>(m_), 0);
  }

  [[nodiscard]] const std::vector<int>& tour() const { return tour_; }
  [[nodiscard]] double cost() const { return cost_; }

  void setTour(std::vector<int> t) {
    tour_ = std::move(t);
    rebuild();
  }

  /// Builds a tour of the given (distinct) sets plus every missing set, inserting the missing
  /// sets in random order at their cheapest position and node.
  void construct(std::vector<int> start_nodes) {
    std::vector<char> have(static_cast<std::size_t>(m_), 0);
    std::vector<int> t;
    for (int v : start_nodes) {
      if (v < 0 || v >= P_.n) continue;
      const int s = P_.setOf(v);
      if (have[static_cast<std::size_t>(s)]) continue;
      have[static_cast<std::size_t>(s)] = 1;
      t.push_back(v);
    }
    std::vector<int> missing;
    for (int s = 0; s < m_; ++s)
      if (!have[static_cast<std::size_t>(s)]) missing.push_back(s);
    shuffle(missing);
    if (t.empty()) {
      const int s = missing.back();
      missing.pop_back();
      t.push_back(P_.members(s)[uniformIndex(rng_, P_.members(s).size())]);
    }
    beginPartial(t);
    for (int s : missing) insertBest(s);
    setTour(partialTour());
  }

  /// Local search to a local optimum of relocate / 2-opt / or-opt / node re-optimisation.
  /// Starts from the queued sets (all sets when `all`).
  void localSearch(bool all) {
    if (all)
      for (int s = 0; s < m_; ++s) push(s);
    while (true) {
      while (head_ < queue_.size()) {
        const int s = queue_[head_++];
        queued_[static_cast<std::size_t>(s)] = 0;
        if (relocate(s) || twoOpt(s) || orOpt(s, 2) || orOpt(s, 3)) push(s);
      }
      queue_.clear();
      head_ = 0;
      if (!reoptimize()) break;
    }
  }

  /// Destroy and repair: removes sets by `removal`, reinserts them by `insertion`.
  void perturb(int removal, int insertion, int count) {
    count = std::clamp(count, 1, m_ - 2);
    if (removal == kDoubleBridge) {
      doubleBridge(count);
      return;
    }
    removed_.clear();
    std::vector<char>& out = mark_;
    out.assign(static_cast<std::size_t>(m_), 0);
    auto take = [&](int s) {
      if (out[static_cast<std::size_t>(s)]) return false;
      out[static_cast<std::size_t>(s)] = 1;
      removed_.push_back(s);
      return true;
    };
    switch (removal) {
      case kRandomRemoval:
        while (static_cast<int>(removed_.size()) < count)
          take(static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(m_))));
        break;
      case kSegmentRemoval: {
        const int start = static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(m_)));
        for (int k = 0; k < count; ++k)
          take(P_.setOf(tour_[static_cast<std::size_t>((start + k) % m_)]));
        break;
      }
      case kDistanceRemoval: {
        take(static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(m_))));
        while (static_cast<int>(removed_.size()) < count) {
          const int from = removed_[uniformIndex(rng_, removed_.size())];
          const auto& l = P_.near[static_cast<std::size_t>(from)];
          // Skip a few of the closest at random so repeated calls differ.
          const double u = uniform01(rng_);
          std::size_t skip = static_cast<std::size_t>(u * u * u * 4.0);
          for (int q : l) {
            if (out[static_cast<std::size_t>(q)]) continue;
            if (skip > 0) {
              --skip;
              continue;
            }
            take(q);
            break;
          }
        }
        break;
      }
      case kWorstRemoval: {
        gains_.resize(static_cast<std::size_t>(m_));
        for (int i = 0; i < m_; ++i) {
          const int a = at(i - 1), x = at(i), b = at(i + 1);
          gains_[static_cast<std::size_t>(i)] = {-(P_.w(a, x) + P_.w(x, b) - P_.w(a, b)), i};
        }
        std::sort(gains_.begin(), gains_.end());
        std::vector<char> used(static_cast<std::size_t>(m_), 0);
        while (static_cast<int>(removed_.size()) < count) {
          const double u = uniform01(rng_);
          std::size_t k = static_cast<std::size_t>(u * u * u * static_cast<double>(m_));
          while (used[k]) k = (k + 1) % static_cast<std::size_t>(m_);
          used[k] = 1;
          take(P_.setOf(at(gains_[k].second)));
        }
        break;
      }
      default:
        break;
    }
    kept_.clear();
    for (int v : tour_)
      if (!out[static_cast<std::size_t>(P_.setOf(v))]) kept_.push_back(v);
    beginPartial(kept_);
    noise_ = insertion >= kRandomNoisy ? P_.noise : 0.0;
    const int order = insertion % kRandomNoisy;
    if (order == kRandomInsertion) {
      shuffle(removed_);
      for (int s : removed_) insertBest(s);
    } else {
      insertOrdered(order == kFarthestInsertion);
    }
    noise_ = 0.0;
    tour_ = partialTour();
    rebuild();
    for (int s : removed_) {
      push(s);
      const int i = pos_[static_cast<std::size_t>(s)];
      push(P_.setOf(at(i - 1)));
      push(P_.setOf(at(i + 1)));
    }
  }

  /// A B C D → A C B D for a random window of about 3·count sets: a move the local search
  /// cannot undo in one step (the classic double bridge, orientation-preserving).
  void doubleBridge(int count) {
    const int span = std::clamp(3 * count, 3, m_);
    const int start = static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(m_)));
    std::rotate(tour_.begin(), tour_.begin() + start, tour_.end());
    // Cuts 0 < c1 < c2 < span ≤ m: B = [c1, c2), C = [c2, span).
    const int c1 = 1 + static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(span - 2)));
    const int c2 =
        c1 + 1 + static_cast<int>(uniformIndex(rng_, static_cast<std::uint64_t>(span - c1 - 1)));
    std::rotate(tour_.begin() + c1, tour_.begin() + c2, tour_.begin() + span);
    rebuild();
    for (int i : {0, c1 - 1, c1, c1 + span - c2 - 1, c1 + span - c2, span - 1, span % m_})
      push(P_.setOf(at(i)));
  }

  /// Exact node choice for the current set order: layered shortest path from each node of the
  /// smallest set (the cheap rotation choice), pruned by a lower bound on the remaining layers.
  /// @return true when it improved the tour.
  bool reoptimize() {
    const int r0 = pos_[static_cast<std::size_t>(P_.smallest)];
    layer_set_.resize(static_cast<std::size_t>(m_));
    for (int l = 0; l < m_; ++l) layer_set_[static_cast<std::size_t>(l)] = P_.setOf(at(r0 + l));
    // rest_lb[l] = Σ_{k ≥ l} setDist(layer k → layer k+1), closing back to layer 0.
    rest_lb_.assign(static_cast<std::size_t>(m_) + 1, 0.0);
    for (int l = m_ - 1; l >= 0; --l)
      rest_lb_[static_cast<std::size_t>(l)] =
          rest_lb_[static_cast<std::size_t>(l) + 1] +
          P_.setDist(layer_set_[static_cast<std::size_t>(l)],
                     layer_set_[static_cast<std::size_t>((l + 1) % m_)]);
    layer_off_.resize(static_cast<std::size_t>(m_) + 1);
    layer_off_[0] = 0;
    for (int l = 0; l < m_; ++l)
      layer_off_[static_cast<std::size_t>(l) + 1] =
          layer_off_[static_cast<std::size_t>(l)] +
          static_cast<int>(P_.members(layer_set_[static_cast<std::size_t>(l)]).size());
    const auto total = static_cast<std::size_t>(layer_off_[static_cast<std::size_t>(m_)]);
    dist_.resize(total);
    pred_.resize(total);
    double best = cost_ - P_.eps;
    int best_start = -1, best_last = -1;
    std::vector<int>& keep = best_pred_;
    const auto& first = P_.members(layer_set_[0]);
    for (std::size_t si = 0; si < first.size(); ++si) {
      const int u = first[si];
      bool pruned = false;
      // Layer 1.
      {
        const auto& L = P_.members(layer_set_[1]);
        const int off = layer_off_[1];
        double lmin = kInf;
        for (std::size_t k = 0; k < L.size(); ++k) {
          const double d = P_.w(u, L[k]);
          dist_[static_cast<std::size_t>(off) + k] = d;
          pred_[static_cast<std::size_t>(off) + k] = static_cast<int>(si);
          lmin = std::min(lmin, d);
        }
        if (lmin + rest_lb_[1] >= best) pruned = true;
      }
      for (int l = 2; l < m_ && !pruned; ++l) {
        const auto& A = P_.members(layer_set_[static_cast<std::size_t>(l - 1)]);
        const auto& B = P_.members(layer_set_[static_cast<std::size_t>(l)]);
        const int oa = layer_off_[static_cast<std::size_t>(l - 1)];
        const int ob = layer_off_[static_cast<std::size_t>(l)];
        double lmin = kInf;
        for (std::size_t kb = 0; kb < B.size(); ++kb) {
          const int v = B[kb];
          double bd = kInf;
          int bp = 0;
          for (std::size_t ka = 0; ka < A.size(); ++ka) {
            const double d = dist_[static_cast<std::size_t>(oa) + ka] + P_.w(A[ka], v);
            if (d < bd) {
              bd = d;
              bp = static_cast<int>(ka);
            }
          }
          dist_[static_cast<std::size_t>(ob) + kb] = bd;
          pred_[static_cast<std::size_t>(ob) + kb] = bp;
          lmin = std::min(lmin, bd);
        }
        if (lmin + rest_lb_[static_cast<std::size_t>(l)] >= best) pruned = true;
      }
      if (pruned) continue;
      const auto& Z = P_.members(layer_set_[static_cast<std::size_t>(m_ - 1)]);
      const int oz = layer_off_[static_cast<std::size_t>(m_ - 1)];
      for (std::size_t kz = 0; kz < Z.size(); ++kz) {
        const double d = dist_[static_cast<std::size_t>(oz) + kz] + P_.w(Z[kz], u);
        if (d < best) {
          best = d;
          best_start = static_cast<int>(si);
          best_last = static_cast<int>(kz);
          keep = pred_;
        }
      }
    }
    if (best_start < 0) return false;
    std::vector<int> nodes(static_cast<std::size_t>(m_));
    nodes[0] = first[static_cast<std::size_t>(best_start)];
    int k = best_last;
    for (int l = m_ - 1; l >= 1; --l) {
      nodes[static_cast<std::size_t>(l)] =
          P_.members(layer_set_[static_cast<std::size_t>(l)])[static_cast<std::size_t>(k)];
      k = keep[static_cast<std::size_t>(layer_off_[static_cast<std::size_t>(l)] + k)];
    }
    for (int l = 0; l < m_; ++l) {
      const int i = (r0 + l) % m_;
      if (tour_[static_cast<std::size_t>(i)] != nodes[static_cast<std::size_t>(l)]) {
        tour_[static_cast<std::size_t>(i)] = nodes[static_cast<std::size_t>(l)];
        push(layer_set_[static_cast<std::size_t>(l)]);
        push(P_.setOf(at(i - 1)));
        push(P_.setOf(at(i + 1)));
      }
    }
    cost_ = P_.inst.tourCost(tour_);
    prefix_valid_ = false;
    return true;
  }

 private:
  // --- tour bookkeeping -------------------------------------------------------------------

  /// Node at cyclic position i, for i in [−m, 2m) (no division on this hot path).
  [[nodiscard]] int at(int i) const {
    assert(i >= -m_ && i < 2 * m_);
    if (i < 0)
      i += m_;
    else if (i >= m_)
      i -= m_;
    return tour_[static_cast<std::size_t>(i)];
  }
  /// Position i wrapped into [0, m) for i in [−m, 2m).
  [[nodiscard]] int wrap(int i) const { return i < 0 ? i + m_ : (i >= m_ ? i - m_ : i); }
  void rebuild() {
    for (int i = 0; i < m_; ++i)
      pos_[static_cast<std::size_t>(P_.setOf(tour_[static_cast<std::size_t>(i)]))] = i;
    cost_ = P_.inst.tourCost(tour_);
    prefix_valid_ = false;
  }
  void push(int s) {
    if (queued_[static_cast<std::size_t>(s)]) return;
    queued_[static_cast<std::size_t>(s)] = 1;
    queue_.push_back(s);
  }
  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[uniformIndex(rng_, i)]);
  }

  /// Forward/backward prefix sums along the tour for O(1) asymmetric reversal costs.
  void ensurePrefix() {
    if (prefix_valid_) return;
    fwd_.assign(static_cast<std::size_t>(m_) + 1, 0.0);
    bwd_.assign(static_cast<std::size_t>(m_) + 1, 0.0);
    for (int k = 0; k < m_; ++k) {
      const int a = at(k), b = at(k + 1);
      fwd_[static_cast<std::size_t>(k) + 1] = fwd_[static_cast<std::size_t>(k)] + P_.w(a, b);
      bwd_[static_cast<std::size_t>(k) + 1] = bwd_[static_cast<std::size_t>(k)] + P_.w(b, a);
    }
    prefix_valid_ = true;
  }
  /// Cost of the path position l → … → r (cyclic) forwards, and backwards r → … → l.
  [[nodiscard]] double pathCost(const std::vector<double>& pre, int l, int r) const {
    if (l <= r) return pre[static_cast<std::size_t>(r)] - pre[static_cast<std::size_t>(l)];
    return pre[static_cast<std::size_t>(m_)] - pre[static_cast<std::size_t>(l)] +
           pre[static_cast<std::size_t>(r)];
  }
  /// Change of cost when the path l..r (cyclic positions) is walked backwards.
  [[nodiscard]] double reversalDelta(int l, int r) {
    if (P_.sym) return 0.0;
    ensurePrefix();
    return pathCost(bwd_, l, r) - pathCost(fwd_, l, r);
  }
  /// Reverses cyclic positions l..r.
  void reverse(int l, int r) {
    int len = ((r - l) % m_ + m_) % m_ + 1;
    if (P_.sym && len > m_ / 2) {  // same tour, mirrored: reverse the shorter side
      const int nl = (r + 1) % m_, nr = ((l - 1) % m_ + m_) % m_;
      l = nl;
      r = nr;
      len = m_ - len;
    }
    for (int k = 0; k < len / 2; ++k)
      std::swap(tour_[static_cast<std::size_t>((l + k) % m_)],
                tour_[static_cast<std::size_t>(((r - k) % m_ + m_) % m_)]);
  }

  // --- insertion ------------------------------------------------------------------------

  struct Best {
    double delta = kInf;
    int after = -1;  ///< insert after this node of the partial tour
    int node = -1;
  };

  // The partial tour of the repair phase: a doubly linked cycle over nodes.
  void beginPartial(const std::vector<int>& nodes) {
    if (nxt_.empty()) {
      nxt_.assign(static_cast<std::size_t>(P_.n), -1);
      prv_.assign(static_cast<std::size_t>(P_.n), -1);
    }
    node_of_.assign(static_cast<std::size_t>(m_), -1);
    const std::size_t len = nodes.size();
    for (std::size_t k = 0; k < len; ++k) {
      const int v = nodes[k];
      nxt_[static_cast<std::size_t>(v)] = nodes[(k + 1) % len];
      prv_[static_cast<std::size_t>(v)] = nodes[(k + len - 1) % len];
      node_of_[static_cast<std::size_t>(P_.setOf(v))] = v;
    }
    partial_len_ = static_cast<int>(len);
    partial_any_ = nodes.front();
  }
  void partialInsert(int p, int v) {
    const int q = nxt_[static_cast<std::size_t>(p)];
    nxt_[static_cast<std::size_t>(p)] = v;
    prv_[static_cast<std::size_t>(v)] = p;
    nxt_[static_cast<std::size_t>(v)] = q;
    prv_[static_cast<std::size_t>(q)] = v;
    node_of_[static_cast<std::size_t>(P_.setOf(v))] = v;
    ++partial_len_;
  }
  std::vector<int> partialTour() const {
    std::vector<int> t;
    t.reserve(static_cast<std::size_t>(partial_len_));
    int v = partial_any_;
    for (int k = 0; k < partial_len_; ++k) {
      t.push_back(v);
      v = nxt_[static_cast<std::size_t>(v)];
    }
    return t;
  }
  /// Best node of set s on the edge p → q of the partial tour (a one-node tour has no arc).
  /// With noise_ > 0 the edge's costs are shifted by a uniform draw in [−noise_, noise_]
  /// (randomised repair, as in Ropke & Pisinger's ALNS).
  void evalEdge(int s, int p, int q, Best& b) {
    double wpq = p == q ? 0.0 : P_.w(p, q);
    if (noise_ > 0.0) wpq -= noise_ * (2.0 * uniform01(rng_) - 1.0);
    if (P_.insertBound(s, p, q) - wpq >= b.delta) return;
    for (int v : P_.members(s)) {
      const double d = P_.w(p, v) + P_.w(v, q) - wpq;
      if (d < b.delta) b = {d, p, v};
    }
  }
  /// Cheapest insertion of set s into the partial tour, over the edges next to its
  /// kNearInsert nearest sets that are in the tour (all edges when fewer are).
  Best bestInsertion(int s) {
    Best b;
    int found = 0;
    for (int c : P_.near[static_cast<std::size_t>(s)]) {
      const int p = node_of_[static_cast<std::size_t>(c)];
      if (p < 0) continue;
      evalEdge(s, p, nxt_[static_cast<std::size_t>(p)], b);
      evalEdge(s, prv_[static_cast<std::size_t>(p)], p, b);
      if (++found == kNearInsert) return b;
    }
    return b;  // the near list holds every other set: all present ones were seen
  }
  void insertBest(int s) {
    const Best b = bestInsertion(s);
    partialInsert(b.after, b.node);
  }
  /// Inserts removed_ one at a time, always the cheapest (or the farthest) remaining set.
  void insertOrdered(bool farthest) {
    std::vector<Best>& best = best_;
    best.resize(removed_.size());
    std::vector<char> done(removed_.size(), 0);
    for (std::size_t i = 0; i < removed_.size(); ++i) best[i] = bestInsertion(removed_[i]);
    for (std::size_t step = 0; step < removed_.size(); ++step) {
      std::size_t pick = removed_.size();
      for (std::size_t i = 0; i < removed_.size(); ++i) {
        if (done[i]) continue;
        if (pick == removed_.size() ||
            (farthest ? best[i].delta > best[pick].delta : best[i].delta < best[pick].delta))
          pick = i;
      }
      done[pick] = 1;
      const int p = best[pick].after, v = best[pick].node;
      const int q = nxt_[static_cast<std::size_t>(p)];
      partialInsert(p, v);
      // Refresh: an entry whose edge p → q vanished is recomputed; the others only need the
      // two new edges p → v and v → q.
      for (std::size_t i = 0; i < removed_.size(); ++i) {
        if (done[i]) continue;
        if (best[i].after == p) {
          best[i] = bestInsertion(removed_[i]);
          continue;
        }
        evalEdge(removed_[i], p, v, best[i]);
        evalEdge(removed_[i], v, q, best[i]);
      }
    }
  }

  // --- local search moves ---------------------------------------------------------------

  /// Removes set s and reinserts it at its best position and node among the edges next to its
  /// nearest sets (the edge it leaves included: node re-selection in place).
  bool relocate(int s) {
    if (m_ < 4) return false;
    const int i = pos_[static_cast<std::size_t>(s)];
    const int x = at(i), a = at(i - 1), b = at(i + 1);
    const double gain = P_.w(a, x) + P_.w(x, b) - P_.w(a, b);
    double best = gain - P_.eps;
    int best_p = -1, best_v = -1;
    const auto& V = P_.members(s);
    auto eval = [&](int p, int q) {
      const double wpq = P_.w(p, q);
      if (P_.insertBound(s, p, q) - wpq >= best) return;
      for (int v : V) {
        const double d = P_.w(p, v) + P_.w(v, q) - wpq;
        if (d < best) {
          best = d;
          best_p = p;
          best_v = v;
        }
      }
    };
    eval(a, b);
    const auto& near = P_.near[static_cast<std::size_t>(s)];
    const int k = std::min<int>(kNear, static_cast<int>(near.size()));
    for (int c = 0; c < k; ++c) {
      const int j = pos_[static_cast<std::size_t>(near[static_cast<std::size_t>(c)])];
      const int p = at(j);
      if (p != a) eval(p, at(j + 1) == x ? b : at(j + 1));
      if (p != b) eval(at(j - 1) == x ? a : at(j - 1), p);
    }
    if (best_p < 0) return false;
    tour_.erase(tour_.begin() + i);
    const auto it = std::find(tour_.begin(), tour_.end(), best_p);
    tour_.insert(it + 1, best_v);
    rebuild();
    push(P_.setOf(a));
    push(P_.setOf(b));
    const int ni = pos_[static_cast<std::size_t>(s)];
    push(P_.setOf(at(ni - 1)));
    push(P_.setOf(at(ni + 1)));
    return true;
  }

  /// 2-opt moves that add an arc between set s's node and a node of one of its nearest sets.
  bool twoOpt(int s) {
    if (m_ < 5) return false;
    const int i = pos_[static_cast<std::size_t>(s)];
    const int a = at(i), b = at(i + 1), pa = at(i - 1);
    const auto& near = P_.near[static_cast<std::size_t>(s)];
    const int k = std::min<int>(kNear, static_cast<int>(near.size()));
    double best = -P_.eps;
    int bl = -1, br = -1;
    // Gain criterion: the new arc at a must be cheaper than the arc it replaces; the near list is
    // sorted by a lower bound on that arc, so the scan stops once neither move can pass.
    const double w_ab = P_.w(a, b), w_paa = P_.w(pa, a);
    const double limit = std::max(w_ab, w_paa);
    for (int ci = 0; ci < k; ++ci) {
      const int cs = near[static_cast<std::size_t>(ci)];
      if (P_.proximity(s, cs) >= limit) break;
      const int j = pos_[static_cast<std::size_t>(cs)];
      const int c = at(j);
      // Successor move: (a,b),(c,d) → (a,c),(b,d), path b..c reversed.
      const int d = at(j + 1);
      if (c != b && d != a && P_.w(a, c) < w_ab) {
        const double g = P_.w(a, c) + P_.w(b, d) - w_ab - P_.w(c, d);
        if (g < best || !P_.sym) {
          const double delta = g + reversalDelta(wrap(i + 1), j);
          if (delta < best) {
            best = delta;
            bl = wrap(i + 1);
            br = j;
          }
        }
      }
      // Predecessor move: (pa,a),(pc,c) → (pc,pa),(c,a), path c..pa reversed.
      const int pc = at(j - 1);
      if (c != pa && pc != a && P_.w(c, a) < w_paa) {
        const double g = P_.w(pc, pa) + P_.w(c, a) - w_paa - P_.w(pc, c);
        if (g < best || !P_.sym) {
          const double delta = g + reversalDelta(j, wrap(i - 1));
          if (delta < best) {
            best = delta;
            bl = j;
            br = wrap(i - 1);
          }
        }
      }
    }
    if (bl < 0) return false;
    const int e1 = at(bl - 1), e2 = at(bl), e3 = at(br), e4 = at(br + 1);
    reverse(bl, br);
    rebuild();
    for (int v : {e1, e2, e3, e4}) push(P_.setOf(v));
    return true;
  }

  /// Moves the segment of `len` sets starting at set s next to a nearest set of either end,
  /// forwards or reversed.
  bool orOpt(int s, int len) {
    if (m_ < len + 3) return false;
    const int i = pos_[static_cast<std::size_t>(s)];
    const int s1 = at(i), sl = at(i + len - 1), a = at(i - 1), b = at(i + len);
    double inner_f = 0.0, inner_b = 0.0;
    for (int k = 0; k + 1 < len; ++k) {
      inner_f += P_.w(at(i + k), at(i + k + 1));
      inner_b += P_.w(at(i + k + 1), at(i + k));
    }
    const double gain = P_.w(a, s1) + P_.w(sl, b) - P_.w(a, b);
    const double rev = inner_b - inner_f;
    double best = gain - P_.eps;
    int best_p = -1;
    bool best_rev = false;
    auto inSeg = [&](int j) { return wrap(j - i) < len; };
    auto eval = [&](int p, int q) {
      const double wpq = P_.w(p, q);
      const double f = P_.w(p, s1) + P_.w(sl, q) - wpq;
      if (f < best && !(p == a && q == b)) {
        best = f;
        best_p = p;
        best_rev = false;
      }
      const double r = P_.w(p, sl) + P_.w(s1, q) - wpq + rev;
      if (r < best) {
        best = r;
        best_p = p;
        best_rev = true;
      }
    };
    for (const int end : {s1, sl}) {
      const auto& near = P_.near[static_cast<std::size_t>(P_.setOf(end))];
      const int k = std::min<int>(kNear, static_cast<int>(near.size()));
      for (int c = 0; c < k; ++c) {
        // Gain criterion: the new arc at the segment end must be cheaper than the removal gain.
        if (P_.proximity(P_.setOf(end), near[static_cast<std::size_t>(c)]) >= gain) break;
        const int j = pos_[static_cast<std::size_t>(near[static_cast<std::size_t>(c)])];
        if (inSeg(j)) continue;
        const int y = at(j);
        eval(y, y == a ? b : at(j + 1));
        eval(y == b ? a : at(j - 1), y);
      }
    }
    if (best_p < 0) return false;
    std::vector<int> seg(static_cast<std::size_t>(len));
    for (int k = 0; k < len; ++k) seg[static_cast<std::size_t>(k)] = at(i + k);
    if (best_rev) std::reverse(seg.begin(), seg.end());
    std::vector<int> rest;
    rest.reserve(static_cast<std::size_t>(m_));
    for (int k = 0; k < m_ - len; ++k) rest.push_back(at(i + len + k));
    const auto it = std::find(rest.begin(), rest.end(), best_p);
    rest.insert(it + 1, seg.begin(), seg.end());
    tour_ = std::move(rest);
    rebuild();
    push(P_.setOf(a));
    push(P_.setOf(b));
    for (int v : seg) push(P_.setOf(v));
    const int np = pos_[static_cast<std::size_t>(P_.setOf(best_p))];
    push(P_.setOf(at(np)));
    push(P_.setOf(at(np + len + 1)));
    return true;
  }

  const Prepared& P_;
  Rng& rng_;
  int m_;
  std::vector<int> tour_, pos_;
  double cost_ = 0.0;
  std::vector<int> queue_;
  std::size_t head_ = 0;
  std::vector<char> queued_, mark_;
  std::vector<int> kept_, removed_;
  std::vector<int> nxt_, prv_, node_of_;
  int partial_len_ = 0, partial_any_ = -1;
  std::vector<Best> best_;
  double noise_ = 0.0;
  std::vector<std::pair<double, int>> gains_;
  std::vector<double> fwd_, bwd_;
  bool prefix_valid_ = false;
  std::vector<int> layer_set_, layer_off_, pred_, best_pred_;
  std::vector<double> dist_, rest_lb_;
};

GtspSolution finish(const GtspInstance& inst, GtspSolution sol, int start_set) {
  if (start_set >= 0 && !sol.tour.empty()) {
    const auto it = std::find_if(sol.tour.begin(), sol.tour.end(),
                                 [&](int v) { return inst.setOf(v) == start_set; });
    std::rotate(sol.tour.begin(), it, sol.tour.end());
  }
  sol.cost = inst.tourCost(sol.tour);
  return sol;
}

GtspSolution runAlns(const GtspInstance& inst, const GtspSolverOptions& o,
                     const std::optional<std::vector<int>>& warm_start) {
  const Clock::time_point t0 = Clock::now();
  const Prepared P(inst);
  const int m = P.m;
  Rng rng = makeRng(o.seed, "gtsp");
  const std::int64_t budget = o.iterations > 0 ? o.iterations : autoIterations(m);
  const int trials = static_cast<int>(
      std::clamp<std::int64_t>(o.trials > 0 ? o.trials : autoTrials(m), 1, budget));
  const int max_remove =
      std::max(2, std::min(o.max_removal, static_cast<int>(std::lround(o.removal_fraction * m))));
  GtspSolution best;
  best.method = GtspMethod::Alns;
  best.cost = kInf;
  auto timeUp = [&] {
    return o.time_limit_s > 0.0 &&
           std::chrono::duration<double>(Clock::now() - t0).count() >= o.time_limit_s;
  };
  Search search(P, rng);
  std::int64_t done = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const std::int64_t iters = budget / trials + (trial < budget % trials ? 1 : 0);
    if (trial == 0 && warm_start)
      search.construct(*warm_start);
    else
      search.construct({});
    search.localSearch(true);
    ++best.trials;
    if (search.cost() < best.cost) {
      best.cost = search.cost();
      best.tour = search.tour();
    }
    std::vector<int> trial_best = search.tour();
    double trial_best_cost = search.cost();
    AdaptiveWeights removal(kRemovals), insertion(kInsertions);
    // Simulated annealing on the relative cost change, cooled geometrically over the trial.
    const double temp_start = 0.003, temp_end = 0.00003;
    std::vector<int> current = search.tour();
    double current_cost = search.cost();
    for (std::int64_t it = 0; it < iters; ++it) {
      if (timeUp()) {
        best.stopped_by_time = true;
        break;
      }
      const int rem = removal.pick(rng), ins = insertion.pick(rng);
      const int count =
          1 + static_cast<int>(uniformIndex(rng, static_cast<std::uint64_t>(max_remove)));
      search.perturb(rem, ins, count);
      search.localSearch(false);
      ++done;
      const double c = search.cost();
      const double progress =
          static_cast<double>(it) / static_cast<double>(std::max<std::int64_t>(iters, 1));
      const double temp =
          std::abs(current_cost) * temp_start * std::pow(temp_end / temp_start, progress);
      double score = 0.0;
      if (c < trial_best_cost - P.eps) {
        trial_best_cost = c;
        trial_best = search.tour();
        score = 10.0;
      }
      if (c < current_cost - P.eps) {
        if (score == 0.0) score = 4.0;
        current = search.tour();
        current_cost = c;
      } else if (c <= current_cost + P.eps ||
                 uniform01(rng) < std::exp(-(c - current_cost) / temp)) {
        if (c > current_cost + P.eps) score = 1.0;
        current = search.tour();
        current_cost = c;
      } else {
        search.setTour(current);
      }
      removal.reward(rem, score);
      insertion.reward(ins, score);
      if ((it + 1) % 100 == 0) {
        removal.endSegment();
        insertion.endSegment();
      }
    }
    if (trial_best_cost < best.cost) {
      best.cost = trial_best_cost;
      best.tour = trial_best;
    }
    if (best.stopped_by_time) break;
  }
  best.iterations = done;
  return finish(inst, std::move(best), o.start_set);
}

}  // namespace

GtspSolution GtspSolver::solve(const GtspInstance& inst, const GtspSolverOptions& o,
                               const std::optional<std::vector<int>>& warm_start) const {
  if (o.iterations < 0)
    throw InvalidConfig("GTSP iterations must be ≥ 0, got " + std::to_string(o.iterations));
  if (!(o.time_limit_s >= 0.0))
    throw InvalidConfig("GTSP time limit must be ≥ 0 s, got " + formatNumber(o.time_limit_s));
  if (o.trials < 0) throw InvalidConfig("GTSP trials must be ≥ 0");
  if (!(o.removal_fraction > 0.0 && o.removal_fraction <= 1.0) || o.max_removal < 1)
    throw InvalidConfig("GTSP removal_fraction must be in (0, 1] and max_removal ≥ 1");
  if (o.start_set >= inst.setCount() || o.start_set < -1)
    throw InvalidConfig("GTSP start_set " + std::to_string(o.start_set) + " is outside 0.." +
                        std::to_string(inst.setCount() - 1));
  if (inst.setCount() == 0) throw InvalidInput("GTSP instance '" + inst.name() + "' is empty");
  GtspMethod method = o.method;
  if (method == GtspMethod::Auto)
    method = inst.setCount() <= o.exact_max_sets && exactFits(inst, o.start_set) &&
                     exactWork(inst, o.start_set) <= kAutoExactWork
                 ? GtspMethod::Exact
                 : GtspMethod::Alns;
  // Three sets or fewer: the DP is trivial and the local search moves need four.
  if (method == GtspMethod::Alns && inst.setCount() <= 3) method = GtspMethod::Exact;
  GtspSolution sol;
  switch (method) {
    case GtspMethod::Exact:
      sol = finish(inst, solveExact(inst, o.start_set), o.start_set);
      break;
    case GtspMethod::Greedy:
      sol = finish(inst, solveGreedy(inst, o.start_set), o.start_set);
      break;
    default:
      sol = runAlns(inst, o, warm_start);
      break;
  }
  return sol;
}

}  // namespace travex::planning
