#include "travex/learning/CostStore.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

CostStoreOptions CostStoreOptions::fromParameters(const Parameters& p) {
  CostStoreOptions o;
  o.sense_variance = p.get("sense_variance");
  o.initial_variance = p.get("initial_variance");
  return o;
}

CostStore::CostStore(const GridGeometry& geometry, Options options)
    : geometry_(geometry), options_(options) {
  if (!(options_.sense_variance > 0.0)) throw InvalidConfig("sense_variance: must be positive");
  if (!(options_.initial_variance > 0.0)) throw InvalidConfig("initial_variance: must be positive");
  cost_ = geometry.makeLayer();
  variance_ = geometry.makeLayer();
  counts_ = IntLayer::Zero(geometry.width, geometry.height);
  const auto n = static_cast<std::size_t>(geometry.size());
  cost_d_.assign(n, std::numeric_limits<double>::quiet_NaN());
  variance_d_.assign(n, std::numeric_limits<double>::quiet_NaN());
}

bool CostStore::updateCell(const CellIndex& cell, double z) {
  if (!std::isfinite(z))
    throw InvalidInput("cost measurement at cell (" + std::to_string(cell.x()) + ", " +
                       formatNumber(cell.y()) + "): z = " + formatNumber(z) + " is not finite");
  if (!geometry_.contains(cell)) return false;
  const int i = geometry_.linear(cell);
  const auto u = static_cast<std::size_t>(i);
  int& count = counts_.data()[i];
  if (count == 0) {
    cost_d_[u] = z;  // initialised by the first observation z_0 with variance σ_0²
    variance_d_[u] = options_.initial_variance;
    ++measured_;
  } else {
    const double s2 = options_.sense_variance;
    const double p2 = variance_d_[u];
    cost_d_[u] = (s2 * cost_d_[u] + p2 * z) / (s2 + p2);  // Eq. 22
    variance_d_[u] = s2 * p2 / (s2 + p2);
  }
  ++count;
  cost_.data()[i] = static_cast<float>(cost_d_[u]);
  variance_.data()[i] = static_cast<float>(variance_d_[u]);
  ++version_;
  return true;
}

int CostStore::insert(const CellIndex& cell, double z) {
  if (!std::isfinite(z))
    throw InvalidInput("cost measurement at cell (" + std::to_string(cell.x()) + ", " +
                       formatNumber(cell.y()) + "): z = " + formatNumber(z) + " is not finite");
  if (!geometry_.contains(cell)) return 0;
  int updated = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) updated += updateCell(cell + CellIndex(dx, dy), z) ? 1 : 0;
  return updated;
}

bool CostStore::isNovel(double z, const std::optional<Prediction>& prediction,
                        double information_gain) {
  if (!prediction) return true;             // no regressor yet: everything is new
  if (information_gain > 0.0) return true;  // uncertain prediction (I_C(T(ν)) > 0)
  const double sigma = std::sqrt(prediction->noisyVariance());
  return std::abs(prediction->mean - z) > 2.0 * sigma;  // erroneous prediction
}

CostStore CostStore::fromState(const GridGeometry& geometry, Options options,
                               const std::vector<double>& cost, const std::vector<double>& variance,
                               const std::vector<int>& counts) {
  CostStore s(geometry, options);
  const auto n = static_cast<std::size_t>(geometry.size());
  if (cost.size() != n || variance.size() != n || counts.size() != n)
    throw InvalidInput("cost store: layer sizes do not match the grid");
  for (std::size_t i = 0; i < n; ++i) {
    if (counts[i] < 0) throw InvalidInput("cost store: negative measurement count");
    if (counts[i] == 0) continue;
    if (!std::isfinite(cost[i]) || !(variance[i] > 0.0) || !std::isfinite(variance[i]))
      throw InvalidInput("cost store: measured cell without a finite cost and positive variance");
    s.cost_d_[i] = cost[i];
    s.variance_d_[i] = variance[i];
    s.counts_.data()[i] = counts[i];
    s.cost_.data()[i] = static_cast<float>(cost[i]);
    s.variance_.data()[i] = static_cast<float>(variance[i]);
    ++s.measured_;
  }
  return s;
}

}  // namespace travex::learning
