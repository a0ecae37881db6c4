#pragma once
// Synthetic descriptor grids for the learning tests.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/DescriptorTable.hpp"

namespace travex::learning::test {

/// Histogram with all mass in one bin.
inline Eigen::VectorXf pureBin(int bin) {
  Eigen::VectorXf d = Eigen::VectorXf::Zero(kDescriptorSize);
  d(bin) = 1.0f;
  return d;
}

/// (1 − a)·base + a·u with u uniform on the simplex (Dirichlet(1)): a noisy histogram near base.
inline Eigen::VectorXf noisyHistogram(const Eigen::VectorXf& base, double a, Rng& rng) {
  Eigen::VectorXf u(base.size());
  for (int i = 0; i < base.size(); ++i) u(i) = static_cast<float>(-std::log(1.0 - uniform01(rng)));
  u /= u.sum();
  return (1.0f - static_cast<float>(a)) * base + static_cast<float>(a) * u;
}

/// Nine descriptor layers filled by f(ix, iy); a returned vector of size 0 = undescribed (NaN).
inline std::vector<Layer> makeDescriptorLayers(const GridGeometry& g,
                                               const std::function<Eigen::VectorXf(int, int)>& f) {
  std::vector<Layer> bins(kDescriptorSize, g.makeLayer());
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const Eigen::VectorXf d = f(ix, iy);
      if (d.size() == 0) continue;
      for (int b = 0; b < kDescriptorSize; ++b) bins[static_cast<std::size_t>(b)](ix, iy) = d(b);
    }
  return bins;
}

}  // namespace travex::learning::test

namespace travex::learning::test {

/// A 4 m × 3 m grid (80 × 60 cells of 5 cm): gray pavement (bin 0) on the left, green turf
/// (bin 2) on the right, and a two-cell blended boundary at columns 39–40.
inline GridGeometry twoTerrainGrid() { return GridGeometry{0.05, Position2(1.0, -0.5), 80, 60}; }
inline bool isGray(int ix) { return ix < 39; }
inline bool isGreen(int ix) { return ix > 40; }
inline DescriptorTable twoTerrainTable() {
  const GridGeometry g = twoTerrainGrid();
  return DescriptorTable::fromLayers(
      g, makeDescriptorLayers(g, [](int ix, int) {
        if (isGray(ix)) return pureBin(0);
        if (isGreen(ix)) return pureBin(2);
        return Eigen::VectorXf(0.5f * pureBin(0) + 0.5f * pureBin(2));
      }));
}

/// Eq. 20 cost of walking at `fraction` of v_max (v_max = 0.05, c_high = 20).
inline double transformedCost(double fraction) { return 20.0 * std::tanh(1.0 / fraction / 20.0); }

}  // namespace travex::learning::test
