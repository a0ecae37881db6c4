#pragma once
// Summary statistics and the Mann–Whitney U test used by `travex experiment` (the paper's Table 5
// and its exploration-time comparison, Section 5.1.1).

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "travex/core/Error.hpp"

namespace travex {

struct Summary {
  double mean = 0.0;
  double std = 0.0;  ///< sample standard deviation (n − 1); 0 for n < 2
  std::size_t n = 0;
};

inline Summary summarize(const std::vector<double>& v) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

struct MannWhitneyResult {
  double U = 0.0;            ///< U statistic of the first sample (pairs where a < b, ties 1/2)
  double p_two_sided = 1.0;  ///< H1: the distributions differ
  double p_less = 1.0;       ///< H1: the first sample tends to be smaller
  bool exact = false;        ///< exact null distribution (no ties, small samples) or normal approx.
};

/// Mann–Whitney U test of samples a and b. Exact null distribution when there are no ties and
/// |a|·|b| ≤ 10⁴; otherwise the normal approximation with tie and continuity corrections.
/// @throws travex::Error (a caller's bug: every caller checks) when a sample is empty.
inline MannWhitneyResult mannWhitneyU(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) throw Error("mannWhitneyU: empty sample");
  const std::size_t n1 = a.size(), n2 = b.size();
  // U counts pairs (x in a, y in b) with x < y (ties 1/2): large U ⇔ a tends to be smaller.
  double u_less = 0.0;
  bool ties = false;
  for (double x : a)
    for (double y : b) {
      if (x < y)
        u_less += 1.0;
      else if (x == y) {
        u_less += 0.5;
        ties = true;
      }
    }
  std::vector<double> all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::sort(all.begin(), all.end());
  for (std::size_t i = 1; i < all.size(); ++i) ties = ties || all[i] == all[i - 1];

  MannWhitneyResult r;
  // Report the conventional U of sample a: number of pairs where a > b (ties 1/2).
  r.U = static_cast<double>(n1 * n2) - u_less;
  const double m = static_cast<double>(n1 * n2);
  if (!ties && n1 * n2 <= 10000) {
    // counts[k] = number of rank arrangements with U = k (classic recursion on n1, n2).
    const std::size_t max_u = n1 * n2;
    // f(i, j, k): arrangements of i a-values and j b-values with U_a>b = k.
    // f(i, j, k) = f(i-1, j, k-j) + f(i, j-1, k).
    std::vector<std::vector<std::vector<double>>> f(n1 + 1,
                                                    std::vector<std::vector<double>>(n2 + 1));
    for (std::size_t i = 0; i <= n1; ++i)
      for (std::size_t j = 0; j <= n2; ++j) {
        f[i][j].assign(i * j + 1, 0.0);
        if (i == 0 || j == 0) {
          f[i][j][0] = 1.0;
          continue;
        }
        for (std::size_t k = 0; k <= i * j; ++k) {
          double v = 0.0;
          if (k >= j && k - j < f[i - 1][j].size()) v += f[i - 1][j][k - j];
          if (k < f[i][j - 1].size()) v += f[i][j - 1][k];
          f[i][j][k] = v;
        }
      }
    const auto& dist = f[n1][n2];
    const double total = std::accumulate(dist.begin(), dist.end(), 0.0);
    const auto u_obs = static_cast<std::size_t>(std::llround(r.U));
    double cdf = 0.0, sf = 0.0;
    for (std::size_t k = 0; k <= max_u; ++k) {
      if (k <= u_obs) cdf += dist[k];
      if (k >= u_obs) sf += dist[k];
    }
    r.p_less = cdf / total;  // small U_a>b ⇔ a smaller
    r.p_two_sided = std::min(1.0, 2.0 * std::min(cdf, sf) / total);
    r.exact = true;
    return r;
  }
  // Normal approximation with tie correction.
  std::vector<double> sorted = all;
  double tie_term = 0.0;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  const double n = static_cast<double>(n1 + n2);
  const double var = m / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
  const double mu = m / 2.0;
  if (var <= 0.0) {
    r.p_less = r.p_two_sided = 1.0;
    return r;
  }
  const double sd = std::sqrt(var);
  auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  r.p_less = phi((r.U - mu + 0.5) / sd);
  const double z = (std::abs(r.U - mu) - 0.5) / sd;
  r.p_two_sided = std::min(1.0, 2.0 * (1.0 - phi(std::max(z, 0.0))));
  return r;
}

}  // namespace travex
