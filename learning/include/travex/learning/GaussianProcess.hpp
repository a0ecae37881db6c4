#pragma once
// Gaussian-process regressor of the traversal cost from the terrain descriptor (paper Section
// 4.3.2, Eqs. 14-16 and 21) with fixed hyperparameters and incremental Cholesky updates.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "travex/core/Types.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// Normal predictive distribution N(μ̂_c, σ̂_c²) at one descriptor (Eq. 14).
struct Prediction {
  double mean = 0.0;            ///< μ̂_c, the cost prediction (Eq. 15) [cost after Eq. 20]
  double variance = 0.0;        ///< σ̂_c² of the latent cost function (no observation noise)
  double noise_variance = 0.0;  ///< σ_ε², added for the distribution of a new measurement
  /// Variance of a new noisy measurement at the descriptor: σ̂_c² + σ_ε².
  [[nodiscard]] double noisyVariance() const { return variance + noise_variance; }
  /// Differential entropy of the latent prediction (Eq. 16): ½ ln(2πe σ̂_c²).
  [[nodiscard]] double entropy() const;
};

/// Fixed hyperparameters of the GP (paper Table 3; fixed as in Karolj et al. 2020).
struct GaussianProcessOptions {
  double output_variance = 1.0;  ///< σ_s² (gp_output_variance), Eq. 21
  double length_scale = 0.4;     ///< l (gp_length_scale), Eq. 21
  double noise_std = 0.5;        ///< σ_ε (gp_noise), a standard deviation: σ_ε² = 0.25
  /// Constant mean function m. Default: the Eq. 20 cost of ideal terrain, c_high·tanh(1/c_high)
  /// with c_high = 20, i.e. the uninformed flat-cost baseline of Eq. 5
  /// (docs/decisions/learning.md).
  double prior_mean = 0.9991669;
  double initial_jitter = 1e-8;  ///< first jitter, relative to σ_s²
  double max_jitter = 1e-1;      ///< largest jitter tried, relative to σ_s²
  /// Options from parameters: gp_output_variance, gp_length_scale, gp_noise, cost_high.
  static GaussianProcessOptions fromParameters(const Parameters& p);
};

/// GP regression y = f(x) + ε with a constant mean m, the squared-exponential kernel of Eq. 21
/// k(x, x') = σ_s² exp(−‖x − x'‖² / 2l²) and Gaussian noise of a per-point variance (σ_ε² by
/// default; σ_ε²/k for a point that merges k identical inputs).
///
/// Points are addressed by caller-chosen keys. The model keeps the lower Cholesky factor L of
/// K + diag(noise) and z = L⁻¹(y − m):
/// - add(): bordering append, O(n²);
/// - setTarget(): re-solve of z from the changed row on, O(n²), done lazily before a prediction;
/// - setNoiseVariance(): rank-1 update or downdate of the trailing factor, O(n²);
/// - remove(): rank-1 update of the trailing factor and a shift, O(n²) (O(1) for the last point);
/// - refactorise() / assign(): from scratch, O(n³/3).
/// Numerical failure never throws: an append whose pivot is not positive gets a small jitter on
/// its own diagonal, a failed downdate falls back to refactorisation, and a refactorisation that
/// fails adds a growing jitter to the whole diagonal; status() reports what happened. Only if even
/// the largest jitter fails (non-finite data cannot get in) do predictions fall back to the prior.
///
/// Predictions at m points cost O(n² m) with variances (v = L⁻¹k*, μ̂ = m + vᵀz,
/// σ̂² = k(x*, x*) − vᵀv) and O(n m) for means only (μ̂ = m + k*ᵀα, α = L⁻ᵀz).
/// Not thread-safe: const predictions update lazily computed caches.
class GaussianProcess {
 public:
  using Key = std::int64_t;

  using Options = GaussianProcessOptions;

  /// What the numerical safeguards have done.
  struct Status {
    bool ok = true;                    ///< false only while even the maximum jitter fails
    std::size_t jittered_points = 0;   ///< points whose diagonal currently carries jitter
    double max_jitter = 0.0;           ///< largest jitter currently on a diagonal [cost²]
    std::size_t refactorisations = 0;  ///< full factorisations so far (explicit and fallback)
    std::size_t fallbacks = 0;         ///< incremental updates that fell back to refactorisation
  };

  /// @param dimension size of the input vectors (9 for the colour-histogram descriptor).
  /// @throws InvalidConfig for a non-positive dimension, variance or length scale.
  explicit GaussianProcess(int dimension = kDescriptorBins, Options options = {});

  [[nodiscard]] int dimension() const { return dimension_; }
  [[nodiscard]] const Options& options() const { return options_; }
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(n_); }
  [[nodiscard]] bool empty() const { return n_ == 0; }
  [[nodiscard]] bool contains(Key key) const { return index_.count(key) != 0; }
  [[nodiscard]] const Status& status() const { return status_; }

  /// Default per-point noise variance σ_ε².
  [[nodiscard]] double noiseVariance() const { return options_.noise_std * options_.noise_std; }

  /// Appends a point (bordering Cholesky step, O(n²)).
  /// @param noise_variance the point's noise variance; negative = σ_ε².
  /// @throws InvalidInput for a duplicate key, a wrong-size or non-finite x, a non-finite y or a
  ///         non-finite noise variance.
  void add(Key key, const Eigen::Ref<const Eigen::VectorXd>& x, double y,
           double noise_variance = -1.0);
  /// Changes a point's target (K is unchanged: O(n²) re-solve, deferred to the next prediction).
  /// @throws InvalidInput for an unknown key or a non-finite y.
  void setTarget(Key key, double y);
  /// Changes a point's noise variance (rank-1 update/downdate of the factor, O(n²)).
  /// @throws InvalidInput for an unknown key or a negative or non-finite variance.
  void setNoiseVariance(Key key, double noise_variance);
  /// Removes a point (rank-1 update of the trailing factor, O(n²); O(1) for the last point).
  /// @throws InvalidInput for an unknown key.
  void remove(Key key);
  /// Removes every point.
  void clear();
  /// Replaces all points at once and factorises from scratch (O(n³/3)).
  /// @param X dimension × n inputs; @param noise_variances n values, empty = σ_ε² for all.
  /// @throws InvalidInput for mismatched sizes, duplicate keys or non-finite values.
  void assign(const std::vector<Key>& keys, const Eigen::Ref<const Eigen::MatrixXd>& X,
              const Eigen::Ref<const Eigen::VectorXd>& y,
              const Eigen::Ref<const Eigen::VectorXd>& noise_variances = Eigen::VectorXd());
  /// Rebuilds the factor from scratch from the current points (drops accumulated jitter first).
  void refactorise();

  /// Prediction at x (O(n²) for the variance). The prior when the model is empty.
  /// @throws InvalidInput for a wrong-size x.
  [[nodiscard]] Prediction predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Predictions at the columns of Xs (dimension × m). `variance` (latent) is filled only when
  /// non-null; without it the cost is O(n m).
  /// @throws InvalidInput for a wrong number of rows.
  void predict(const Eigen::Ref<const Eigen::MatrixXd>& Xs, Eigen::VectorXd& mean,
               Eigen::VectorXd* variance) const;

  /// Registers query points (dimension × m), e.g. the class prototypes, whose predictions are kept
  /// up to date incrementally: V = L⁻¹K* is, like z, unchanged in its first rows by an append (one
  /// new row, O(n m)) or a target change, so predictQueries() costs O(n m) after those instead of
  /// O(n² m). Other updates invalidate V from the changed row on.
  /// @throws InvalidInput for a wrong number of rows or non-finite values.
  void setQueryPoints(const Eigen::Ref<const Eigen::MatrixXd>& Q);
  [[nodiscard]] const Eigen::MatrixXd& queryPoints() const { return Q_; }
  /// Predictions at the registered query points (latent variances); equal to predict(Q, …).
  void predictQueries(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const;

  /// Kernel of Eq. 21.
  [[nodiscard]] double kernel(const Eigen::Ref<const Eigen::VectorXd>& a,
                              const Eigen::Ref<const Eigen::VectorXd>& b) const;

  // Read access to the learning set (for saving and tests), in internal order.
  [[nodiscard]] const std::vector<Key>& keys() const { return keys_; }
  [[nodiscard]] Eigen::MatrixXd inputs() const { return X_.leftCols(n_); }
  [[nodiscard]] Eigen::VectorXd targets() const { return y_.head(n_); }
  [[nodiscard]] Eigen::VectorXd noiseVariances() const { return noise_.head(n_); }
  /// Lower Cholesky factor of K + diag(noise + jitter) (for tests).
  [[nodiscard]] Eigen::MatrixXd factor() const;

 private:
  [[nodiscard]] int indexOf(Key key) const;
  void reserve(int capacity);
  void checkInput(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Kernel column k(X_i, x) for i < n_, into out (size n_).
  void kernelColumn(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> out) const;
  void factorise();              ///< full Cholesky with jitter escalation
  void ensureSolved() const;     ///< completes z_ (forward solve from z_valid_)
  void ensureAlpha() const;      ///< α = L⁻ᵀ z
  void ensureQueries() const;    ///< completes V_ (forward solve from v_valid_)
  void invalidateFrom(int row);  ///< z_ and V_ rows from `row` on are stale
  void recountJitter();

  int dimension_;
  Options options_;
  int n_ = 0;
  int capacity_ = 0;
  Eigen::MatrixXd X_;       ///< dimension × capacity inputs
  Eigen::VectorXd y_;       ///< targets
  Eigen::VectorXd noise_;   ///< per-point noise variance
  Eigen::VectorXd jitter_;  ///< per-point jitter currently on the diagonal
  Eigen::MatrixXd L_;       ///< capacity × capacity; the lower triangle of the leading n×n block
  std::vector<Key> keys_;
  std::unordered_map<Key, int> index_;
  bool factor_ok_ = true;
  mutable Eigen::VectorXd z_;  ///< L⁻¹(y − m), valid for the first z_valid_ entries
  mutable int z_valid_ = 0;
  Eigen::MatrixXd Q_;          ///< dimension × m registered query points
  mutable Eigen::MatrixXd V_;  ///< capacity × m, L⁻¹ K(X, Q), valid for the first v_valid_ rows
  mutable int v_valid_ = 0;
  mutable Eigen::VectorXd alpha_;
  mutable bool alpha_valid_ = false;
  Status status_;
};

}  // namespace travex::learning
