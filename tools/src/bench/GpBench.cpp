// travex bench gp: the cost learner's hot paths. For n = 500, 2000, 5000 learning pairs: adding
// one pair to the GP (bordering Cholesky append) and predicting mean and variance at every class
// prototype, against refactorising from scratch and predicting, in the same run. Plus one IGNG
// adaptation batch of n_IGNG = 5000 descriptors and the class layers of a 200 × 250 grid.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/DescriptorTable.hpp"
#include "travex/learning/GaussianProcess.hpp"
#include "travex/learning/Igng.hpp"
#include "travex/learning/TerrainClasses.hpp"

namespace travex::tools {
namespace {

using learning::DescriptorTable;
using learning::GaussianProcess;
using learning::Igng;
using learning::kDescriptorSize;
using learning::TerrainClasses;

constexpr int kPrototypes = 10;  // class prototypes queried per update (a rich terrain set)

/// A random colour histogram: Dirichlet(1) on the 8-simplex, mixed towards one of four
/// terrain colours so that the inputs cluster as real descriptors do.
Eigen::VectorXd randomDescriptor(Rng& rng) {
  Eigen::VectorXd u(kDescriptorSize);
  for (int i = 0; i < kDescriptorSize; ++i) u(i) = -std::log(1.0 - uniform01(rng));
  u /= u.sum();
  Eigen::VectorXd base = Eigen::VectorXd::Zero(kDescriptorSize);
  base(static_cast<int>(uniformIndex(rng, 4)) * 2) = 1.0;
  return 0.7 * base + 0.3 * u;
}

void benchGp(int n, double min_time, std::vector<BenchResult>& rows) {
  const Parameters params;
  GaussianProcess gp(kDescriptorSize, GaussianProcess::Options::fromParameters(params));
  Rng rng = makeRng(static_cast<std::uint64_t>(n), "bench/gp");
  std::vector<GaussianProcess::Key> keys(static_cast<std::size_t>(n));
  Eigen::MatrixXd X(kDescriptorSize, n);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    keys[static_cast<std::size_t>(i)] = i;
    X.col(i) = randomDescriptor(rng);
    y(i) = 1.0 + 19.0 * uniform01(rng);
  }
  gp.assign(keys, X, y);
  Eigen::MatrixXd P(kDescriptorSize, kPrototypes);
  for (int k = 0; k < kPrototypes; ++k) P.col(k) = randomDescriptor(rng);
  std::vector<Eigen::VectorXd> fresh;
  for (int k = 0; k < 64; ++k) fresh.push_back(randomDescriptor(rng));
  gp.setQueryPoints(P);  // the class prototypes, as GaitCostModel registers them
  Eigen::VectorXd mean, variance;
  std::size_t next = 0;
  const GaussianProcess::Key key = n + 1;
  // One new learning pair, predictions at every prototype; the pair is then removed again (the
  // last point: O(1)) so that every iteration sees n pairs.
  const double t_update = measureSeconds(
      "gp update+predict",
      [&] {
        gp.add(key, fresh[next++ % fresh.size()], 5.0);
        gp.predictQueries(mean, variance);
        gp.remove(key);
      },
      min_time);
  // The same with predictions from scratch at the prototypes (no cache), for the note.
  const double t_direct = measureSeconds(
      "gp update+predict uncached",
      [&] {
        gp.add(key, fresh[next++ % fresh.size()], 5.0);
        gp.predict(P, mean, &variance);
        gp.remove(key);
      },
      min_time);
  const double t_refactor = measureSeconds(
      "gp refactorise+predict",
      [&] {
        gp.add(key, fresh[next++ % fresh.size()], 5.0);
        gp.refactorise();
        gp.predictQueries(mean, variance);
        gp.remove(key);
      },
      min_time);
  char note[200];
  std::snprintf(note, sizeof note,
                "%d prototypes, 9-D descriptors; %.3g ms without the prototype cache%s",
                kPrototypes, 1e3 * t_direct, n == 2000 ? "; target < 20 ms on one core" : "");
  const std::string suffix = " n=" + std::to_string(n);
  rows.push_back({"update+predict" + suffix, 1e3 * t_update, "ms", "refactorise+predict" + suffix,
                  1e3 * t_refactor, note});
}

void benchClasses(double min_time, std::vector<BenchResult>& rows) {
  // A 200 × 250 grid of four noisy terrains in quadrants (50 000 described cells).
  const GridGeometry g{0.05, Position2::Zero(), 200, 250};
  Rng rng = makeRng(1, "bench/igng");
  std::vector<Layer> bins(kDescriptorSize, g.makeLayer());
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      Eigen::VectorXd u(kDescriptorSize);
      for (int i = 0; i < kDescriptorSize; ++i) u(i) = -std::log(1.0 - uniform01(rng));
      u /= u.sum();
      const int terrain = (ix < 100 ? 0 : 1) + (iy < 125 ? 0 : 2);
      for (int b = 0; b < kDescriptorSize; ++b)
        bins[static_cast<std::size_t>(b)](ix, iy) =
            static_cast<float>(0.85 * (b == 2 * terrain) + 0.15 * u(b));
    }
  const DescriptorTable table = DescriptorTable::fromLayers(g, bins);
  const Parameters params;
  Igng igng(kDescriptorSize, Igng::Options::fromParameters(params));
  igng.adaptBatch(table, rng);  // an established network, as after the first learning round
  const double t_batch = measureSeconds(
      "igng batch", [&] { igng.adaptBatch(table, rng); }, min_time);
  char note[160];
  std::snprintf(note, sizeof note, "n_IGNG = %d from %zu cells; %zu neurons, %zu classes",
                igng.options().batch, table.size(), igng.neurons().size(), igng.classes().size());
  rows.push_back({"igng batch n=5000", 1e3 * t_batch, "ms", "", 0.0, note});

  TerrainClasses tc(TerrainClasses::Options::fromParameters(params));
  const auto classes = igng.classes();
  std::map<int, double> cost;
  for (const auto& c : classes) cost[c.id] = 1.0 + c.id;
  const double t_classes = measureSeconds(
      "classes",
      [&] {
        tc.update(table, classes);
        tc.dilate(cost);
      },
      min_time);
  std::snprintf(note, sizeof note, "Eq. 17 + erode 2 + dilate 3 (5x5), %zu classes",
                classes.size());
  rows.push_back({"classes 200x250", 1e3 * t_classes, "ms", "", 0.0, note});
}

std::vector<BenchResult> runGpBench(const BenchContext& ctx) {
  const double min_time = ctx.quick ? 0.1 : 0.5;
  std::vector<BenchResult> rows;
  for (int n : {500, 2000, 5000}) benchGp(n, min_time, rows);
  benchClasses(min_time, rows);
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Gp, "gp",
                      "GP update+predict at class prototypes vs refactorisation (n = 500, 2000, "
                      "5000); IGNG batch; class layers",
                      travex::tools::runGpBench)
