#pragma once
// Per-cell measured traversal cost of one gait: the Kalman filter of Eq. 22 applied to the
// measured cell and its 8-neighbourhood, and the novelty rule that decides what is stored.

#include <cstddef>
#include <optional>

#include "travex/core/Grid.hpp"
#include "travex/learning/GaussianProcess.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// Options of CostStore (Table 3).
struct CostStoreOptions {
  double sense_variance = 0.10;   ///< σ²_sense (sense_variance), a variance
  double initial_variance = 1.0;  ///< σ_0² (initial_variance)
  /// sense_variance, initial_variance.
  static CostStoreOptions fromParameters(const Parameters& p);
};

/// Measured cost c(ν) with variance per cell for one gait. NaN = no measurement.
///
/// The first measurement z_0 of a cell initialises c = z_0, σ² = σ_0²; every later one applies
/// Eq. 22: c_k = (σ²_sense c_{k−1} + σ²_{k−1} z_k) / (σ²_sense + σ²_{k−1}),
/// σ²_k = σ²_sense σ²_{k−1} / (σ²_sense + σ²_{k−1}). O(9) per measurement. Value type.
class CostStore {
 public:
  using Options = CostStoreOptions;

  /// @throws InvalidConfig for a non-positive variance.
  CostStore(const GridGeometry& geometry, Options options);

  /// Stores z at `cell` and its 8-neighbourhood (cells inside the grid), Eq. 22 per cell.
  /// @return number of cells updated (0 when `cell` is outside the grid).
  /// @throws InvalidInput for a non-finite z.
  int insert(const CellIndex& cell, double z);
  /// Eq. 22 on one cell. @return false when the cell is outside the grid.
  /// @throws InvalidInput for a non-finite z.
  [[nodiscard]] bool updateCell(const CellIndex& cell, double z);

  /// Algorithm 5 line 3, "insertIfNovel": a measurement is novel when there is no regressor yet,
  /// when it lies outside the approximate 95 % band of the prediction,
  /// |μ̂_c − z| > 2 σ̂ with σ̂² the predictive variance of a measurement (latent + σ_ε²), or when
  /// the cell's learning class still has information gain I_C(T(ν)) > 0.
  /// @param prediction the GP prediction at ta(ν); nullopt when no GP exists (or ν has no
  ///        descriptor yet, so no prediction can be checked).
  [[nodiscard]] static bool isNovel(double z, const std::optional<Prediction>& prediction,
                                    double information_gain);

  [[nodiscard]] bool has(const CellIndex& c) const {
    return geometry_.contains(c) && counts_(c.x(), c.y()) > 0;
  }
  [[nodiscard]] bool has(int linear) const { return counts_.data()[linear] > 0; }
  /// Measured cost c(ν) (NaN where none).
  [[nodiscard]] const Layer& costLayer() const { return cost_; }
  /// Filter variance σ² (NaN where none).
  [[nodiscard]] const Layer& varianceLayer() const { return variance_; }
  /// Number of filter updates per cell.
  [[nodiscard]] const IntLayer& counts() const { return counts_; }
  /// Cost at a cell as double (filter state is kept in double precision).
  [[nodiscard]] double cost(int linear) const { return cost_d_[static_cast<std::size_t>(linear)]; }
  [[nodiscard]] std::size_t measuredCells() const { return measured_; }
  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const Options& options() const { return options_; }
  /// Version counter, incremented by every update (lets a learner skip unchanged stores).
  [[nodiscard]] std::size_t version() const { return version_; }

  /// Restores a store from its double-precision state (model loading).
  /// @throws InvalidInput when sizes disagree or values are inconsistent (count > 0 with a
  ///         non-finite cost or a non-positive variance).
  static CostStore fromState(const GridGeometry& geometry, Options options,
                             const std::vector<double>& cost, const std::vector<double>& variance,
                             const std::vector<int>& counts);
  [[nodiscard]] const std::vector<double>& costState() const { return cost_d_; }
  [[nodiscard]] const std::vector<double>& varianceState() const { return variance_d_; }

 private:
  GridGeometry geometry_;
  Options options_;
  Layer cost_, variance_;
  IntLayer counts_;
  std::vector<double> cost_d_, variance_d_;
  std::size_t measured_ = 0;
  std::size_t version_ = 0;
};

}  // namespace travex::learning
