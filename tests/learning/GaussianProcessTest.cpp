#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/GaussianProcess.hpp"

using travex::InvalidInput;
using travex::learning::GaussianProcess;
using travex::learning::Prediction;

namespace {

Eigen::VectorXd randomPoint(travex::Rng& rng, int dim) {
  Eigen::VectorXd x(dim);
  for (int d = 0; d < dim; ++d) x(d) = travex::uniform01(rng);
  return x;
}

GaussianProcess::Options paperOptions() {
  GaussianProcess::Options o;  // Table 3: σ_s² = 1, l = 0.4, σ_ε = 0.5
  o.prior_mean = 1.0;
  return o;
}

void expectSamePredictions(const GaussianProcess& a, const GaussianProcess& b, int dim,
                           double tol) {
  travex::Rng rng = travex::makeRng(7, "queries");
  for (int q = 0; q < 20; ++q) {
    const Eigen::VectorXd x = randomPoint(rng, dim);
    const Prediction pa = a.predict(x);
    const Prediction pb = b.predict(x);
    EXPECT_NEAR(pa.mean, pb.mean, tol);
    EXPECT_NEAR(pa.variance, pb.variance, tol);
  }
}

}  // namespace

TEST(GaussianProcess, ThreePointsMatchClosedFormPosterior) {
  // 1-D inputs 0, 0.3, 1 with targets 2, 3, 1.5; σ_s² = 1, l = 0.4, σ_ε² = 0.25, m = 1.
  GaussianProcess gp(1, paperOptions());
  const double xs[3] = {0.0, 0.3, 1.0};
  const double ys[3] = {2.0, 3.0, 1.5};
  for (int i = 0; i < 3; ++i) gp.add(i, Eigen::VectorXd::Constant(1, xs[i]), ys[i]);

  auto k = [](double a, double b) { return std::exp(-0.5 * (a - b) * (a - b) / 0.16); };
  // A = K + σ_ε² I, written out; its inverse by cofactors: A⁻¹ = adj(A) / det(A).
  const double a11 = k(0, 0) + 0.25, a12 = k(0, 0.3), a13 = k(0, 1.0);
  const double a22 = k(0.3, 0.3) + 0.25, a23 = k(0.3, 1.0), a33 = k(1.0, 1.0) + 0.25;
  const double det =
      a11 * (a22 * a33 - a23 * a23) - a12 * (a12 * a33 - a23 * a13) + a13 * (a12 * a23 - a22 * a13);
  const double i11 = (a22 * a33 - a23 * a23) / det;
  const double i12 = -(a12 * a33 - a13 * a23) / det;
  const double i13 = (a12 * a23 - a13 * a22) / det;
  const double i22 = (a11 * a33 - a13 * a13) / det;
  const double i23 = -(a11 * a23 - a12 * a13) / det;
  const double i33 = (a11 * a22 - a12 * a12) / det;
  const double r1 = ys[0] - 1.0, r2 = ys[1] - 1.0, r3 = ys[2] - 1.0;  // y − m
  const double al1 = i11 * r1 + i12 * r2 + i13 * r3;
  const double al2 = i12 * r1 + i22 * r2 + i23 * r3;
  const double al3 = i13 * r1 + i23 * r2 + i33 * r3;
  for (double q : {-0.2, 0.15, 0.5, 0.9, 2.0}) {
    const double k1 = k(q, 0), k2 = k(q, 0.3), k3 = k(q, 1.0);
    const double mean = 1.0 + k1 * al1 + k2 * al2 + k3 * al3;
    const double quad = k1 * (i11 * k1 + i12 * k2 + i13 * k3) +
                        k2 * (i12 * k1 + i22 * k2 + i23 * k3) +
                        k3 * (i13 * k1 + i23 * k2 + i33 * k3);
    const double var = 1.0 - quad;
    const Prediction p = gp.predict(Eigen::VectorXd::Constant(1, q));
    EXPECT_NEAR(p.mean, mean, 1e-12) << "q = " << q;
    EXPECT_NEAR(p.variance, var, 1e-12) << "q = " << q;
    EXPECT_DOUBLE_EQ(p.noise_variance, 0.25);
    EXPECT_NEAR(p.noisyVariance(), var + 0.25, 1e-12);
    EXPECT_NEAR(p.entropy(), 0.5 * std::log(2.0 * M_PI * M_E * var), 1e-9);
  }
  // Means only (α path) agree with the variance path.
  Eigen::MatrixXd Q(1, 2);
  Q << 0.15, 0.9;
  Eigen::VectorXd mean;
  gp.predict(Q, mean, nullptr);
  EXPECT_NEAR(mean(0), gp.predict(Eigen::VectorXd::Constant(1, 0.15)).mean, 1e-12);
  EXPECT_NEAR(mean(1), gp.predict(Eigen::VectorXd::Constant(1, 0.9)).mean, 1e-12);
}

TEST(GaussianProcess, EmptyModelPredictsThePrior) {
  GaussianProcess gp(9, paperOptions());
  const Prediction p = gp.predict(Eigen::VectorXd::Zero(9));
  EXPECT_DOUBLE_EQ(p.mean, 1.0);
  EXPECT_DOUBLE_EQ(p.variance, 1.0);
}

TEST(GaussianProcess, VarianceNeverGrowsWhenAPointIsAdded) {
  GaussianProcess gp(9, paperOptions());
  travex::Rng rng = travex::makeRng(3, "gp");
  std::vector<Eigen::VectorXd> queries;
  for (int q = 0; q < 10; ++q) queries.push_back(randomPoint(rng, 9));
  std::vector<double> last(queries.size(), 1.0);
  for (int i = 0; i < 80; ++i) {
    // Include exact repeats of earlier inputs: they must not raise the variance either.
    const Eigen::VectorXd x = i % 7 == 6 ? gp.inputs().col(0).eval() : randomPoint(rng, 9);
    gp.add(i, x, 1.0 + 5.0 * travex::uniform01(rng));
    for (std::size_t q = 0; q < queries.size(); ++q) {
      const double v = gp.predict(queries[q]).variance;
      EXPECT_LE(v, last[q] + 1e-12) << "after point " << i;
      last[q] = v;
    }
  }
}

TEST(GaussianProcess, IncrementalUpdatesAgreeWithRefactorisation) {
  const int dim = 9;
  GaussianProcess inc(dim, paperOptions());
  travex::Rng rng = travex::makeRng(11, "gp");
  for (int i = 0; i < 120; ++i)
    inc.add(i, randomPoint(rng, dim), 1.0 + 10.0 * travex::uniform01(rng));
  auto scratch = [&]() {
    GaussianProcess s(dim, paperOptions());
    s.assign(inc.keys(), inc.inputs(), inc.targets(), inc.noiseVariances());
    return s;
  };
  {
    SCOPED_TRACE("append");
    const GaussianProcess s = scratch();
    EXPECT_LT((inc.factor() - s.factor()).cwiseAbs().maxCoeff(), 1e-9);
    expectSamePredictions(inc, s, dim, 1e-9);
  }
  {
    SCOPED_TRACE("change y");
    inc.setTarget(0, 7.5);
    inc.setTarget(57, 0.5);
    inc.setTarget(119, 3.25);
    expectSamePredictions(inc, scratch(), dim, 1e-9);
  }
  {
    SCOPED_TRACE("change noise");
    inc.setNoiseVariance(10, 0.25 / 4.0);  // downdate: a merged pair of 4 identical inputs
    inc.setNoiseVariance(80, 1.0);         // update
    const GaussianProcess s = scratch();
    EXPECT_LT((inc.factor() - s.factor()).cwiseAbs().maxCoeff(), 1e-9);
    expectSamePredictions(inc, s, dim, 1e-9);
  }
  {
    SCOPED_TRACE("remove");
    inc.remove(0);    // first
    inc.remove(64);   // middle
    inc.remove(119);  // last
    EXPECT_EQ(inc.size(), 117u);
    EXPECT_FALSE(inc.contains(64));
    const GaussianProcess s = scratch();
    EXPECT_LT((inc.factor() - s.factor()).cwiseAbs().maxCoeff(), 1e-9);
    expectSamePredictions(inc, s, dim, 1e-9);
  }
  {
    SCOPED_TRACE("mixed");
    inc.add(1000, randomPoint(rng, dim), 4.0);
    inc.setTarget(1000, 5.0);
    inc.remove(30);
    inc.add(1001, randomPoint(rng, dim), 2.0, 0.1);
    expectSamePredictions(inc, scratch(), dim, 1e-9);
  }
  EXPECT_TRUE(inc.status().ok);
  EXPECT_EQ(inc.status().jittered_points, 0u);
  EXPECT_EQ(inc.status().fallbacks, 0u);
}

TEST(GaussianProcess, JitterFallbackOnDuplicateInputs) {
  GaussianProcess::Options o = paperOptions();
  o.noise_std = 0.0;  // noise-free: two identical inputs make K singular
  GaussianProcess gp(2, o);
  const Eigen::Vector2d x(0.2, 0.7);
  gp.add(1, x, 2.0);
  gp.add(2, Eigen::Vector2d(0.9, 0.1), 5.0);
  gp.add(3, x, 4.0);  // duplicate of key 1: zero pivot
  EXPECT_TRUE(gp.status().ok);
  EXPECT_EQ(gp.status().jittered_points, 1u);
  EXPECT_GT(gp.status().max_jitter, 0.0);
  Prediction p = gp.predict(x);
  EXPECT_TRUE(std::isfinite(p.mean));
  EXPECT_TRUE(std::isfinite(p.variance));
  EXPECT_GE(p.variance, 0.0);
  EXPECT_LT(p.variance, 1e-6);
  EXPECT_GE(p.mean, 2.0 - 1e-6);  // between the two targets
  EXPECT_LE(p.mean, 4.0 + 1e-6);

  // From scratch the whole diagonal gets the same jitter: the duplicate pair is averaged.
  gp.refactorise();
  EXPECT_TRUE(gp.status().ok);
  EXPECT_EQ(gp.status().jittered_points, 3u);
  p = gp.predict(x);
  EXPECT_NEAR(p.mean, 3.0, 1e-4);
  EXPECT_TRUE(std::isfinite(gp.predict(Eigen::Vector2d(0.5, 0.5)).mean));

  // Removing the duplicate and refactorising clears the jitter.
  gp.remove(3);
  gp.refactorise();
  EXPECT_EQ(gp.status().jittered_points, 0u);
  EXPECT_NEAR(gp.predict(x).mean, 2.0, 1e-9);
}

TEST(GaussianProcess, BadInputThrowsAndKeepsTheModelUsable) {
  GaussianProcess gp(9, paperOptions());
  gp.add(1, Eigen::VectorXd::Constant(9, 0.1), 2.0);
  const Prediction before = gp.predict(Eigen::VectorXd::Constant(9, 0.1));
  EXPECT_THROW(gp.add(2, Eigen::VectorXd::Zero(8), 1.0), InvalidInput);
  EXPECT_THROW(gp.add(2, Eigen::VectorXd::Zero(9), std::numeric_limits<double>::quiet_NaN()),
               InvalidInput);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(9);
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(gp.add(2, bad, 1.0), InvalidInput);
  EXPECT_THROW(gp.add(1, Eigen::VectorXd::Zero(9), 1.0), InvalidInput);  // duplicate key
  EXPECT_THROW(gp.setTarget(99, 1.0), InvalidInput);
  EXPECT_THROW(gp.remove(99), InvalidInput);
  EXPECT_THROW((void)gp.predict(Eigen::VectorXd::Zero(3)), InvalidInput);
  EXPECT_EQ(gp.size(), 1u);
  const Prediction after = gp.predict(Eigen::VectorXd::Constant(9, 0.1));
  EXPECT_DOUBLE_EQ(before.mean, after.mean);
  EXPECT_DOUBLE_EQ(before.variance, after.variance);
}

TEST(GaussianProcess, QueryPointCacheFollowsEveryUpdate) {
  const int dim = 9;
  GaussianProcess gp(dim, paperOptions());
  travex::Rng rng = travex::makeRng(21, "gp");
  Eigen::MatrixXd Q(dim, 6);
  for (int j = 0; j < 6; ++j) Q.col(j) = randomPoint(rng, dim);
  gp.setQueryPoints(Q);
  auto check = [&](const char* what) {
    SCOPED_TRACE(what);
    Eigen::VectorXd m1, v1, m2, v2;
    gp.predictQueries(m1, v1);
    gp.predict(Q, m2, &v2);
    EXPECT_LT((m1 - m2).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((v1 - v2).cwiseAbs().maxCoeff(), 1e-10);
  };
  check("empty");
  for (int i = 0; i < 50; ++i) gp.add(i, randomPoint(rng, dim), 1.0 + 5.0 * travex::uniform01(rng));
  check("appends");
  gp.setTarget(3, 9.0);
  check("target");
  gp.setNoiseVariance(10, 0.05);
  check("noise");
  gp.remove(20);
  check("remove middle");
  gp.remove(49);
  gp.add(100, randomPoint(rng, dim), 2.0);
  check("remove last, append");
  gp.refactorise();
  gp.add(101, randomPoint(rng, dim), 3.0);
  check("refactorise, append");
  Q.col(0) = randomPoint(rng, dim);
  gp.setQueryPoints(Q);
  check("new query points");
  EXPECT_THROW(gp.setQueryPoints(Eigen::MatrixXd::Zero(3, 2)), InvalidInput);
}
