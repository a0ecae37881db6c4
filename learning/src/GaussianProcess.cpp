#include "travex/learning/GaussianProcess.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

namespace {

constexpr double kTwoPiE = 17.079468445347132;  // 2πe

/// Rank-1 update (sign = +1) or downdate (sign = −1) of a lower Cholesky factor in place:
/// L Lᵀ ± x xᵀ. O(m²). @return false when a pivot is not positive (the factor is then garbage).
bool rankOneUpdate(Eigen::Ref<Eigen::MatrixXd> L, Eigen::VectorXd x, double sign) {
  const Eigen::Index m = L.rows();
  for (Eigen::Index k = 0; k < m; ++k) {
    const double lkk = L(k, k);
    const double xk = x(k);
    if (xk == 0.0) continue;  // nothing to rotate in this column
    const double r2 = lkk * lkk + sign * xk * xk;
    if (!(r2 > 0.0) || !std::isfinite(r2) || lkk == 0.0) return false;
    const double r = std::sqrt(r2);
    const double c = r / lkk;
    const double s = xk / lkk;
    L(k, k) = r;
    const Eigen::Index rest = m - k - 1;
    if (rest > 0) {
      L.col(k).tail(rest) = (L.col(k).tail(rest) + (sign * s) * x.tail(rest)) / c;
      x.tail(rest) = c * x.tail(rest) - s * L.col(k).tail(rest);
    }
  }
  return true;
}

}  // namespace

double Prediction::entropy() const {
  return 0.5 * std::log(kTwoPiE * std::max(variance, 1e-300));  // Eq. 16
}

GaussianProcessOptions GaussianProcessOptions::fromParameters(const Parameters& p) {
  GaussianProcessOptions o;
  o.output_variance = p.get("gp_output_variance");
  o.length_scale = p.get("gp_length_scale");
  o.noise_std = p.get("gp_noise");
  const double c_high = p.get("cost_high");
  o.prior_mean = c_high * std::tanh(1.0 / c_high);  // Eq. 20 at v = v_max
  return o;
}

GaussianProcess::GaussianProcess(int dimension, Options options)
    : dimension_(dimension), options_(options) {
  if (dimension <= 0) throw InvalidConfig("GaussianProcess: dimension must be positive");
  if (!(options.output_variance > 0.0) || !std::isfinite(options.output_variance))
    throw InvalidConfig("gp_output_variance: must be positive");
  if (!(options.length_scale > 0.0) || !std::isfinite(options.length_scale))
    throw InvalidConfig("gp_length_scale: must be positive");
  if (!(options.noise_std >= 0.0) || !std::isfinite(options.noise_std))
    throw InvalidConfig("gp_noise: must be non-negative");
  if (!std::isfinite(options.prior_mean))
    throw InvalidConfig("GaussianProcess: prior mean must be finite");
  X_.resize(dimension_, 0);
  Q_.resize(dimension_, 0);
}

int GaussianProcess::indexOf(Key key) const {
  const auto it = index_.find(key);
  if (it == index_.end())
    throw InvalidInput("GaussianProcess: unknown learning-pair key " + std::to_string(key));
  return it->second;
}

void GaussianProcess::checkInput(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != dimension_)
    throw InvalidInput("GaussianProcess: descriptor has " + std::to_string(x.size()) +
                       " values, expected " + std::to_string(dimension_));
  if (!x.allFinite()) throw InvalidInput("GaussianProcess: descriptor is not finite");
}

void GaussianProcess::reserve(int capacity) {
  if (capacity <= capacity_) return;
  Eigen::MatrixXd X(dimension_, capacity);
  X.leftCols(n_) = X_.leftCols(n_);
  X_.swap(X);
  auto grow = [&](Eigen::VectorXd& v) {
    Eigen::VectorXd w(capacity);
    w.head(n_) = v.head(n_);
    v.swap(w);
  };
  grow(y_);
  grow(noise_);
  grow(jitter_);
  Eigen::VectorXd z(capacity);
  z.head(z_valid_) = z_.head(z_valid_);
  z_.swap(z);
  Eigen::MatrixXd V(capacity, Q_.cols());
  V.topRows(v_valid_) = V_.topRows(v_valid_);
  V_.swap(V);
  Eigen::MatrixXd L(capacity, capacity);
  L.topLeftCorner(n_, n_).triangularView<Eigen::Lower>() =
      L_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>();
  L_.swap(L);
  capacity_ = capacity;
}

double GaussianProcess::kernel(const Eigen::Ref<const Eigen::VectorXd>& a,
                               const Eigen::Ref<const Eigen::VectorXd>& b) const {
  const double l2 = options_.length_scale * options_.length_scale;
  return options_.output_variance * std::exp(-0.5 * (a - b).squaredNorm() / l2);  // Eq. 21
}

void GaussianProcess::kernelColumn(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   Eigen::Ref<Eigen::VectorXd> out) const {
  const double scale = -0.5 / (options_.length_scale * options_.length_scale);
  out =
      ((X_.leftCols(n_).colwise() - x).colwise().squaredNorm().transpose().array() * scale).exp() *
      options_.output_variance;
}

void GaussianProcess::add(Key key, const Eigen::Ref<const Eigen::VectorXd>& x, double y,
                          double noise_variance) {
  checkInput(x);
  if (!std::isfinite(y)) throw InvalidInput("GaussianProcess: target is not finite");
  if (noise_variance < 0.0) noise_variance = noiseVariance();
  if (!std::isfinite(noise_variance))
    throw InvalidInput("GaussianProcess: noise variance is not finite");
  if (contains(key))
    throw InvalidInput("GaussianProcess: duplicate learning-pair key " + std::to_string(key));
  if (n_ == capacity_) reserve(n_ + std::max(32, n_ / 4));
  const int n = n_;
  X_.col(n) = x;
  y_(n) = y;
  noise_(n) = noise_variance;
  jitter_(n) = 0.0;
  keys_.push_back(key);
  index_[key] = n;
  alpha_valid_ = false;
  if (!factor_ok_) {
    n_ = n + 1;
    factorise();
    return;
  }
  // Bordering step: l = L⁻¹ k_new, λ² = k(x, x) + σ² − lᵀl.
  Eigen::VectorXd l(n);
  kernelColumn(x, l);
  L_.topLeftCorner(n, n).triangularView<Eigen::Lower>().solveInPlace(l);
  const double tol = options_.initial_jitter * options_.output_variance;
  double lambda2 = options_.output_variance + noise_variance - l.squaredNorm();
  if (!(lambda2 > tol)) {
    // Non-positive pivot (a duplicate input with ~zero noise, or round-off): jitter this point.
    const double jitter = std::max(tol, 2.0 * (tol - lambda2));
    if (!std::isfinite(jitter) || jitter > options_.max_jitter * options_.output_variance) {
      n_ = n + 1;
      ++status_.fallbacks;
      factorise();
      return;
    }
    jitter_(n) = jitter;
    lambda2 += jitter;
  }
  const double lambda = std::sqrt(lambda2);
  L_.row(n).head(n) = l.transpose();
  L_(n, n) = lambda;
  if (z_valid_ == n) {
    z_(n) = (y - options_.prior_mean - l.dot(z_.head(n))) / lambda;
    z_valid_ = n + 1;
  }
  if (v_valid_ == n && Q_.cols() > 0) {
    // New row of V = L⁻¹K*: (k(x, Q) − lᵀ V) / λ.
    const double scale = -0.5 / (options_.length_scale * options_.length_scale);
    const Eigen::RowVectorXd kq =
        ((Q_.colwise() - x).colwise().squaredNorm().array() * scale).exp() *
        options_.output_variance;
    V_.row(n) = (kq - l.transpose() * V_.topRows(n)) / lambda;
    v_valid_ = n + 1;
  }
  n_ = n + 1;
  recountJitter();
}

void GaussianProcess::setTarget(Key key, double y) {
  if (!std::isfinite(y)) throw InvalidInput("GaussianProcess: target is not finite");
  const int i = indexOf(key);
  if (y_(i) == y) return;
  y_(i) = y;
  z_valid_ = std::min(z_valid_, i);
  alpha_valid_ = false;
}

void GaussianProcess::setNoiseVariance(Key key, double noise_variance) {
  if (!(noise_variance >= 0.0) || !std::isfinite(noise_variance))
    throw InvalidInput("GaussianProcess: noise variance must be finite and non-negative");
  const int i = indexOf(key);
  const double delta = noise_variance - noise_(i);
  if (delta == 0.0) return;
  noise_(i) = noise_variance;
  invalidateFrom(i);
  if (!factor_ok_) {
    factorise();
    return;
  }
  const int m = n_ - i;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  x(0) = std::sqrt(std::abs(delta));
  // K' = K + δ e_i e_iᵀ touches only the trailing block from row/column i.
  if (!rankOneUpdate(L_.block(i, i, m, m), x, delta > 0.0 ? 1.0 : -1.0) ||
      !(L_(i, i) * L_(i, i) > options_.initial_jitter * options_.output_variance)) {
    ++status_.fallbacks;
    factorise();
  }
}

void GaussianProcess::remove(Key key) {
  const int i = indexOf(key);
  const int n = n_;
  const int m = n - i - 1;
  bool ok = factor_ok_;
  if (ok && m > 0) {
    // Removing row/column i: the trailing factor absorbs the removed column, L₃₃' L₃₃'ᵀ =
    // L₃₃ L₃₃ᵀ + l₃₂ l₃₂ᵀ.
    const Eigen::VectorXd x = L_.col(i).segment(i + 1, m);
    ok = rankOneUpdate(L_.block(i + 1, i + 1, m, m), x, 1.0);
  }
  // Delete row and column i of the lower triangle (column-major, capacity_ rows per column).
  double* L = L_.data();
  const auto cap = static_cast<std::ptrdiff_t>(capacity_);
  for (int c = 0; c < i; ++c) {
    double* col = L + c * cap;
    std::copy(col + i + 1, col + n, col + i);
  }
  for (int c = i; c < n - 1; ++c) {
    const double* src = L + (c + 1) * cap;
    double* dst = L + c * cap;
    std::copy(src + c + 1, src + n, dst + c);
  }
  for (int c = i; c < n - 1; ++c) {
    X_.col(c) = X_.col(c + 1);
    y_(c) = y_(c + 1);
    noise_(c) = noise_(c + 1);
    jitter_(c) = jitter_(c + 1);
  }
  keys_.erase(keys_.begin() + i);
  index_.erase(key);
  for (int c = i; c < n - 1; ++c) index_[keys_[static_cast<std::size_t>(c)]] = c;
  n_ = n - 1;
  invalidateFrom(i);
  if (!ok) {
    ++status_.fallbacks;
    factorise();
  }
  recountJitter();
}

void GaussianProcess::clear() {
  n_ = 0;
  keys_.clear();
  index_.clear();
  factor_ok_ = true;
  invalidateFrom(0);
  status_.ok = true;
  recountJitter();
}

void GaussianProcess::assign(const std::vector<Key>& keys,
                             const Eigen::Ref<const Eigen::MatrixXd>& X,
                             const Eigen::Ref<const Eigen::VectorXd>& y,
                             const Eigen::Ref<const Eigen::VectorXd>& noise_variances) {
  const auto n = static_cast<Eigen::Index>(keys.size());
  if (X.rows() != dimension_ || X.cols() != n || y.size() != n ||
      (noise_variances.size() != 0 && noise_variances.size() != n))
    throw InvalidInput("GaussianProcess: learning set arrays have inconsistent sizes");
  if (!X.allFinite() || !y.allFinite() || !noise_variances.allFinite())
    throw InvalidInput("GaussianProcess: learning set is not finite");
  if (noise_variances.size() != 0 && (noise_variances.array() < 0.0).any())
    throw InvalidInput("GaussianProcess: negative noise variance");
  std::unordered_map<Key, int> index;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!index.emplace(keys[static_cast<std::size_t>(i)], static_cast<int>(i)).second)
      throw InvalidInput("GaussianProcess: duplicate learning-pair key " +
                         std::to_string(keys[static_cast<std::size_t>(i)]));
  clear();
  reserve(static_cast<int>(n) + 32);
  X_.leftCols(n) = X;
  y_.head(n) = y;
  if (noise_variances.size() == 0)
    noise_.head(n).setConstant(noiseVariance());
  else
    noise_.head(n) = noise_variances;
  keys_ = keys;
  index_ = std::move(index);
  n_ = static_cast<int>(n);
  factorise();
}

void GaussianProcess::refactorise() { factorise(); }

void GaussianProcess::factorise() {
  ++status_.refactorisations;
  invalidateFrom(0);
  const int n = n_;
  jitter_.head(n).setZero();
  if (n == 0) {
    factor_ok_ = true;
    status_.ok = true;
    recountJitter();
    return;
  }
  const double scale = -0.5 / (options_.length_scale * options_.length_scale);
  const Eigen::VectorXd sq = X_.leftCols(n).colwise().squaredNorm().transpose();
  auto build = [&](double global_jitter) {
    auto K = L_.topLeftCorner(n, n);
    K.noalias() = X_.leftCols(n).transpose() * X_.leftCols(n);
    for (int c = 0; c < n; ++c)
      for (int r = c; r < n; ++r) {
        const double d2 = std::max(0.0, sq(r) + sq(c) - 2.0 * K(r, c));
        K(r, c) = options_.output_variance * std::exp(scale * d2);
      }
    for (int i = 0; i < n; ++i) K(i, i) = options_.output_variance + noise_(i) + global_jitter;
  };
  double jitter = 0.0;
  for (;;) {
    build(jitter);
    Eigen::Ref<Eigen::MatrixXd> block = L_.topLeftCorner(n, n);
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(block);
    bool ok = llt.info() == Eigen::Success;
    if (ok) {
      // LLT succeeds on tiny positive pivots; require the same margin as the bordering step.
      const double tol = options_.initial_jitter * options_.output_variance;
      for (int i = 0; i < n && ok; ++i) ok = L_(i, i) * L_(i, i) > tol && std::isfinite(L_(i, i));
    }
    if (ok) {
      jitter_.head(n).setConstant(jitter);
      factor_ok_ = true;
      status_.ok = true;
      break;
    }
    jitter =
        jitter == 0.0 ? 10.0 * options_.initial_jitter * options_.output_variance : jitter * 10.0;
    if (jitter > options_.max_jitter * options_.output_variance * (1.0 + 1e-9)) {
      factor_ok_ = false;
      status_.ok = false;
      break;
    }
  }
  recountJitter();
}

void GaussianProcess::recountJitter() {
  status_.jittered_points = 0;
  status_.max_jitter = 0.0;
  for (int i = 0; i < n_; ++i)
    if (jitter_(i) > 0.0) {
      ++status_.jittered_points;
      status_.max_jitter = std::max(status_.max_jitter, jitter_(i));
    }
}

void GaussianProcess::ensureSolved() const {
  const int n = n_;
  const int k = z_valid_;
  if (k >= n) return;
  const int m = n - k;
  Eigen::Ref<Eigen::VectorXd> tail = z_.segment(k, m);  // a view, not an expression
  tail = y_.segment(k, m).array() - options_.prior_mean;
  if (k > 0) tail.noalias() -= L_.block(k, 0, m, k) * z_.head(k);
  L_.block(k, k, m, m).triangularView<Eigen::Lower>().solveInPlace(tail);
  z_valid_ = n;
}

void GaussianProcess::ensureAlpha() const {
  if (alpha_valid_) return;
  ensureSolved();
  alpha_ = z_.head(n_);
  L_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>().adjoint().solveInPlace(alpha_);
  alpha_valid_ = true;
}

void GaussianProcess::invalidateFrom(int row) {
  z_valid_ = std::min(z_valid_, row);
  v_valid_ = std::min(v_valid_, row);
  alpha_valid_ = false;
}

void GaussianProcess::setQueryPoints(const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  if (Q.rows() != dimension_)
    throw InvalidInput("GaussianProcess: query points have " + std::to_string(Q.rows()) +
                       " values, expected " + std::to_string(dimension_));
  if (!Q.allFinite()) throw InvalidInput("GaussianProcess: query points are not finite");
  Q_ = Q;
  V_.resize(capacity_, Q_.cols());
  v_valid_ = 0;
}

void GaussianProcess::ensureQueries() const {
  const int n = n_;
  const int k = v_valid_;
  if (k >= n) return;
  const int rows = n - k;
  Eigen::Ref<Eigen::MatrixXd> tail = V_.middleRows(k, rows);
  const double scale = -0.5 / (options_.length_scale * options_.length_scale);
  for (Eigen::Index j = 0; j < Q_.cols(); ++j)
    tail.col(j) = ((X_.middleCols(k, rows).colwise() - Q_.col(j))
                       .colwise()
                       .squaredNorm()
                       .transpose()
                       .array() *
                   scale)
                      .exp() *
                  options_.output_variance;
  if (k > 0) tail.noalias() -= L_.block(k, 0, rows, k) * V_.topRows(k);
  L_.block(k, k, rows, rows).triangularView<Eigen::Lower>().solveInPlace(tail);
  v_valid_ = n;
}

void GaussianProcess::predictQueries(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const {
  const Eigen::Index m = Q_.cols();
  if (n_ == 0 || !factor_ok_) {
    mean = Eigen::VectorXd::Constant(m, options_.prior_mean);
    variance = Eigen::VectorXd::Constant(m, options_.output_variance);
    return;
  }
  ensureSolved();
  ensureQueries();
  mean = (V_.topRows(n_).transpose() * z_.head(n_)).array() + options_.prior_mean;
  variance = (options_.output_variance - V_.topRows(n_).colwise().squaredNorm().transpose().array())
                 .max(0.0);
}

Prediction GaussianProcess::predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != dimension_)
    throw InvalidInput("GaussianProcess: query descriptor has " + std::to_string(x.size()) +
                       " values, expected " + std::to_string(dimension_));
  Eigen::VectorXd mean, variance;
  predict(x, mean, &variance);
  return Prediction{mean(0), variance(0), noiseVariance()};
}

void GaussianProcess::predict(const Eigen::Ref<const Eigen::MatrixXd>& Xs, Eigen::VectorXd& mean,
                              Eigen::VectorXd* variance) const {
  if (Xs.rows() != dimension_)
    throw InvalidInput("GaussianProcess: query descriptors have " + std::to_string(Xs.rows()) +
                       " values, expected " + std::to_string(dimension_));
  const Eigen::Index m = Xs.cols();
  mean.resize(m);
  if (variance) variance->resize(m);
  if (n_ == 0 || !factor_ok_) {
    mean.setConstant(options_.prior_mean);
    if (variance) variance->setConstant(options_.output_variance);
    return;
  }
  const int n = n_;
  constexpr Eigen::Index kChunk = 256;  // bounds the n × chunk kernel block
  if (!variance) {
    ensureAlpha();
    Eigen::VectorXd k(n);
    for (Eigen::Index j = 0; j < m; ++j) {
      kernelColumn(Xs.col(j), k);
      mean(j) = options_.prior_mean + k.dot(alpha_);
    }
    return;
  }
  ensureSolved();
  Eigen::MatrixXd V;
  for (Eigen::Index j0 = 0; j0 < m; j0 += kChunk) {
    const Eigen::Index w = std::min(kChunk, m - j0);
    V.resize(n, w);
    for (Eigen::Index j = 0; j < w; ++j) kernelColumn(Xs.col(j0 + j), V.col(j));
    L_.topLeftCorner(n, n).triangularView<Eigen::Lower>().solveInPlace(V);
    mean.segment(j0, w) = (V.transpose() * z_.head(n)).array() + options_.prior_mean;
    variance->segment(j0, w) =
        (options_.output_variance - V.colwise().squaredNorm().transpose().array()).max(0.0);
  }
}

Eigen::MatrixXd GaussianProcess::factor() const {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n_, n_);
  L.triangularView<Eigen::Lower>() = L_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>();
  return L;
}

}  // namespace travex::learning
