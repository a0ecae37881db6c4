// Solves a GTSP instance whose optimum is known through an installed travex::planning alone.
// Nodes lie on a line at x = 0, 100 | 3, 50 | 7, 60 (three sets of two), w(i, j) = |x_i − x_j|:
// the best closed tour takes 0, 3 and 7 and costs 2 · 7 = 14; any other choice passes x ≥ 50.

#include <cmath>
#include <cstddef>
#include <exception>
#include <iostream>
#include <vector>

#include "travex/planning/GtspInstance.hpp"
#include "travex/planning/GtspSolver.hpp"

int main() try {
  const std::vector<double> x = {0, 100, 3, 50, 7, 60};
  const int n = static_cast<int>(x.size());
  std::vector<double> w(static_cast<std::size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) w[static_cast<std::size_t>(i * n + j)] = std::abs(x[i] - x[j]);
  const travex::planning::GtspInstance instance("line", n, w, {{0, 1}, {2, 3}, {4, 5}});
  const travex::planning::GtspSolution exact = travex::planning::solveExact(instance);
  travex::planning::GtspSolverOptions options;
  options.method = travex::planning::GtspMethod::Alns;
  const travex::planning::GtspSolution alns =
      travex::planning::GtspSolver().solve(instance, options);
  std::cout << "exact_cost " << exact.cost << "\n"
            << "alns_cost " << alns.cost << "\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "solve_gtsp: " << e.what() << "\n";
  return 1;
}
