#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.hpp"
#include "select/gaussian_process.hpp"
#include "select_test_util.hpp"

using namespace boms;
using namespace boms::select;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct Problem {
  MatrixXd rows;
  std::vector<int> points;
  VectorXd y, noise;
  Kernel kernel;
};

Problem random_problem(std::uint64_t seed, int n, int t, KernelType type) {
  core::Rng rng(seed);
  Problem p;
  p.rows = test::random_rows(n, rng);
  auto perm = rng.permutation(n);
  p.points.assign(perm.begin(), perm.begin() + t);
  p.y.resize(t);
  p.noise.resize(t);
  for (int i = 0; i < t; ++i) {
    p.y[i] = rng.normal();
    p.noise[i] = rng.uniform(1e-3, 0.1);
  }
  p.kernel.type = type;
  p.kernel.lengthscale = rng.uniform(0.2, 0.8);
  p.kernel.outputscale = rng.uniform(0.5, 2.0);
  return p;
}

}  // namespace

class GpClosedForm : public ::testing::TestWithParam<std::tuple<int, KernelType>> {};

TEST_P(GpClosedForm, PosteriorEqualsDenseComputation) {
  auto [seed, type] = GetParam();
  Problem p = random_problem(seed, 40, 12, type);
  GaussianProcess gp(40, p.kernel);
  for (int i = 0; i < 12; ++i)
    gp.add_point(p.points[i], p.rows.row(p.points[i]).transpose(), p.y[i], p.noise[i]);
  auto d = test::dense_posterior(p.kernel, p.rows, p.points, p.y, p.noise);
  EXPECT_LT((gp.mean() - d.mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((gp.variance() - d.var).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(gp.jitter(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(RandomProblems, GpClosedForm,
                         ::testing::Combine(::testing::Range(1, 6),
                                            ::testing::Values(KernelType::rbf, KernelType::matern12)));

TEST(GaussianProcess, IncrementalUpdateEqualsRefitFromScratch) {
  Problem p = random_problem(11, 60, 20, KernelType::rbf);
  GaussianProcess inc(60, p.kernel);
  for (int i = 0; i < 20; ++i) {
    inc.add_point(p.points[i], p.rows.row(p.points[i]).transpose(), p.y[i], p.noise[i]);
    inc.set_targets(p.y.head(i + 1));
    inc.mean();  // forces the factor, so the next add extends it
    inc.variance();
  }
  EXPECT_EQ(inc.refactor_count(), 1);  // only for the first point
  EXPECT_EQ(inc.extend_count(), 19);
  GaussianProcess scratch(60, p.kernel);
  for (int i = 0; i < 20; ++i)
    scratch.add_point(p.points[i], p.rows.row(p.points[i]).transpose(), p.y[i], p.noise[i]);
  EXPECT_LT((inc.mean() - scratch.mean()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((inc.variance() - scratch.variance()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(inc.log_marginal_likelihood(), scratch.log_marginal_likelihood(), 1e-9);
  // Changing the noise refactors and still agrees with the dense formula.
  VectorXd noise2 = p.noise * 2.0;
  inc.set_noise(noise2);
  auto d = test::dense_posterior(p.kernel, p.rows, p.points, p.y, noise2);
  EXPECT_LT((inc.mean() - d.mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(inc.refactor_count(), 2);
}

TEST(GaussianProcess, SymmetrizesDistancesBetweenPoints) {
  MatrixXd rows(3, 3);
  rows << 0, 1.0, 2.0, 3.0, 0, 1.0, 2.0, 1.0, 0;
  GaussianProcess gp(3);
  gp.add_point(0, rows.row(0).transpose(), 0.0, 1e-4);
  EXPECT_DOUBLE_EQ(gp.distance(0, 1), 1.0);  // row value while 1 is not a point
  gp.add_point(1, rows.row(1).transpose(), 0.0, 1e-4);
  EXPECT_DOUBLE_EQ(gp.distance(0, 1), 2.0);  // (1 + 3) / 2
  EXPECT_DOUBLE_EQ(gp.distance(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(gp.distance(1, 1), 0.0);
}

TEST(GaussianProcess, LogMarginalLikelihoodMatchesClosedForm) {
  Problem p = random_problem(5, 20, 6, KernelType::rbf);
  GaussianProcess gp(20, p.kernel);
  for (int i = 0; i < 6; ++i)
    gp.add_point(p.points[i], p.rows.row(p.points[i]).transpose(), p.y[i], p.noise[i]);
  MatrixXd k(6, 6);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) k(a, b) = p.kernel(test::used_distance(p.rows, p.points, a, p.points[b]));
  k.diagonal() += p.noise;
  double lml = -0.5 * p.y.dot(k.inverse() * p.y) - 0.5 * std::log(k.determinant()) - 3.0 * std::log(2 * M_PI);
  EXPECT_NEAR(gp.log_marginal_likelihood(), lml, 1e-9);
}

TEST(Cholesky, JitterRescuesRankDeficientMatrix) {
  // Two identical candidates (distance 0) and no noise: K_tt is singular.
  GaussianProcess gp(3);
  VectorXd r0(3), r1(3);
  r0 << 0, 0, 1;
  r1 << 0, 0, 1;
  gp.add_point(0, r0, 1.0, 0.0);
  gp.add_point(1, r1, 1.0, 0.0);
  VectorXd noise = VectorXd::Zero(2);
  gp.set_noise(noise);
  EXPECT_NO_THROW(gp.mean());
  EXPECT_GT(gp.jitter(), 0.0);
  EXPECT_LE(gp.jitter(), 1e-6);
  EXPECT_NEAR(gp.mean()[0], 1.0, 1e-4);
}

TEST(Cholesky, ClearlyNonPsdFailsWithClearError) {
  MatrixXd a(3, 3);
  a << 1, 1, 0, 1, 1, 1, 0, 1, 1;  // smallest eigenvalue 1 - sqrt(2)
  try {
    cholesky_with_jitter(a, nullptr);
    FAIL() << "non-PSD matrix accepted";
  } catch (const NumericalError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("positive definite"), std::string::npos) << m;
    EXPECT_NE(m.find("smallest eigenvalue -0.41"), std::string::npos) << m;
  }
  // The same through the GP: distances d(0,1) = d(1,2) = 0, d(0,2) large.
  MatrixXd rows(3, 3);
  rows << 0, 0, 50, 0, 0, 0, 50, 0, 0;
  GaussianProcess gp(3);
  gp.set_indefinite(IndefiniteMode::error);
  for (int i = 0; i < 3; ++i) gp.add_point(i, rows.row(i).transpose(), 0.0, 0.0);
  EXPECT_THROW(gp.mean(), NumericalError);
}

TEST(GaussianProcess, IndefiniteKernelIsClippedToTheNearestPsdMatrix) {
  // Points 0, 1, 2 with d(0,1) = d(1,2) = 0 and d(0,2) = 50: K_tt = [[1,1,0],[1,1,1],[0,1,1]]
  // (up to exp(-1250)), eigenvalues 1 - sqrt(2), 1, 1 + sqrt(2). Candidate 3 is at
  // distance 1 from every point. The clipped GP must equal the dense formulas with
  // K+ = Q max(Lambda, 0) Q^T in place of K_tt, and the cross-covariances of
  // candidate 3 as they are.
  MatrixXd rows(3, 4);
  rows << 0, 0, 50, 1, 0, 0, 0, 1, 50, 0, 0, 1;
  VectorXd y(3), noise = VectorXd::Constant(3, 0.1);
  y << 1.0, 0.0, -1.0;
  GaussianProcess gp(4);
  EXPECT_EQ(gp.indefinite(), IndefiniteMode::clip);  // the default
  for (int i = 0; i < 3; ++i) gp.add_point(i, rows.row(i).transpose(), y[i], noise[i]);
  const VectorXd mean = gp.mean(), var = gp.variance();
  EXPECT_EQ(gp.spectrum_clips(), 1);
  EXPECT_NEAR(gp.clipped_eigenvalue(), 1.0 - std::sqrt(2.0), 1e-9);

  MatrixXd k(3, 3);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) k(a, b) = gp.kernel()(rows(a, b));
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(k);
  const MatrixXd kp =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  const MatrixXd a = kp + MatrixXd(noise.asDiagonal());
  const VectorXd alpha = a.ldlt().solve(y);
  const VectorXd k3 = VectorXd::Constant(3, gp.kernel()(1.0));
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(mean[p], kp.row(p).dot(alpha), 1e-9) << "point " << p;
    const VectorXd kpp = kp.col(p);
    EXPECT_NEAR(var[p], std::max(0.0, kp(p, p) - kpp.dot(a.ldlt().solve(kpp))), 1e-9) << "point " << p;
  }
  EXPECT_NEAR(mean[3], k3.dot(alpha), 1e-9);
  EXPECT_NEAR(var[3], std::max(0.0, gp.kernel()(0.0) - k3.dot(a.ldlt().solve(k3))), 1e-9);
  EXPECT_TRUE((var.array() >= 0).all());

  // A point added after a clip refactors (no incremental extension of a clipped factor)
  // and gives the same posterior as building the GP from scratch.
  GaussianProcess gp2(4);
  for (int i = 0; i < 3; ++i) gp2.add_point(i, rows.row(i).transpose(), y[i], noise[i]);
  gp2.mean();
  VectorXd r3(4);
  r3 << 1, 1, 1, 0;
  gp2.add_point(3, r3, 0.5, 0.1);
  GaussianProcess gp3(4);
  for (int i = 0; i < 3; ++i) gp3.add_point(i, rows.row(i).transpose(), y[i], noise[i]);
  gp3.add_point(3, r3, 0.5, 0.1);
  EXPECT_LT((gp2.mean() - gp3.mean()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((gp2.variance() - gp3.variance()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(gp2.extend_count(), 0);
}

// Rows that disagree as the RAMBO banks' do (each computed under another
// policy): points 0 and 1 are at distance 0 from each other, candidate 2 is at
// distance 0 from point 0 by point 0's row but far from point 1 by point 1's.
// No GP has that joint covariance ([[1, 1, 1], [1, 1, 0], [1, 0, 1]] is
// indefinite), and the posterior variance of candidate 2 comes out about
// -(1 - n) / (2 n) for noise n. clamp sets it to 0 and counts it; project
// gives the posterior of the nearest PSD joint matrix: its variance is >= 0
// and equals the dense formula on that matrix; consistent candidates are
// untouched, and a random problem with consistent rows counts none.
TEST(GaussianProcess, NegativeVariancesAreCountedAndProjectedConsistently) {
  MatrixXd rows(2, 4);
  rows << 0, 0, 0, 3, 0, 0, 50, 3;
  VectorXd y(2), noise = VectorXd::Constant(2, 1e-3);
  y << 1.0, 0.5;
  Kernel k;
  k.type = KernelType::matern12;
  k.lengthscale = 1.0;
  auto build = [&](NegativeVariance m) {
    GaussianProcess gp(4, k);
    gp.set_negative_variance(m);
    for (int i = 0; i < 2; ++i) gp.add_point(i, rows.row(i).transpose(), y[i], noise[i]);
    return gp;
  };
  GaussianProcess clamp = build(NegativeVariance::clamp);
  EXPECT_EQ(GaussianProcess(4).negative_variance(), NegativeVariance::clamp);  // the default
  EXPECT_EQ(clamp.variance()[2], 0.0);
  EXPECT_EQ(clamp.negative_variances(), 1);
  EXPECT_EQ(clamp.negative_variance_total(), 1);
  clamp.mean();
  EXPECT_EQ(clamp.negative_variance_total(), 1) << "a posterior is counted once";

  GaussianProcess proj = build(NegativeVariance::project);
  const VectorXd var = proj.variance(), mean = proj.mean();
  EXPECT_EQ(proj.negative_variances(), 1);
  EXPECT_GE(var[2], 0.0);
  // The dense formula on the nearest PSD joint matrix of (point 0, point 1, candidate 2).
  MatrixXd m(3, 3);
  m << k(0), k(0), k(0), k(0), k(0), k(50), k(0), k(50), k(0);
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(m);
  const MatrixXd psd =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  const MatrixXd a = psd.topLeftCorner(2, 2) + MatrixXd(noise.asDiagonal());
  const VectorXd b = psd.col(2).head(2);
  EXPECT_NEAR(mean[2], b.dot(a.ldlt().solve(y)), 1e-9);
  EXPECT_NEAR(var[2], std::max(0.0, psd(2, 2) - b.dot(a.ldlt().solve(b))), 1e-9);
  // Candidate 3 (distance 3 from both points) is consistent: the same in both modes.
  EXPECT_NEAR(var[3], clamp.variance()[3], 1e-15);
  EXPECT_NEAR(mean[3], clamp.mean()[3], 1e-15);
  EXPECT_GT(var[3], 0.0);
  // Symmetric rows from points on a line: nothing to count.
  MatrixXd line(3, 5);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 5; ++j) line(i, j) = std::abs(i - j) * 0.3;
  GaussianProcess ok(5, k);
  ok.set_negative_variance(NegativeVariance::project);
  for (int i = 0; i < 3; ++i) ok.add_point(i, line.row(i).transpose(), 0.1 * i, 1e-2);
  ok.variance();
  EXPECT_EQ(ok.negative_variance_total(), 0);
  EXPECT_EQ(parse_negative_variance("project"), NegativeVariance::project);
  EXPECT_THROW(parse_negative_variance("zero"), InputError);
}

TEST(GaussianProcess, RejectsBadInput) {
  GaussianProcess gp(4);
  VectorXd ok = VectorXd::Ones(4), short_row = VectorXd::Ones(3), nan_row = VectorXd::Ones(4);
  nan_row[2] = NAN;
  EXPECT_THROW(gp.add_point(4, ok, 0, 0), InputError);
  EXPECT_THROW(gp.add_point(-1, ok, 0, 0), InputError);
  EXPECT_THROW(gp.add_point(0, short_row, 0, 0), InputError);
  EXPECT_THROW(gp.add_point(0, nan_row, 0, 0), InputError);
  VectorXd neg = ok;
  neg[1] = -1;
  EXPECT_THROW(gp.add_point(0, neg, 0, 0), InputError);
  gp.add_point(0, ok, 0, 0);
  EXPECT_THROW(gp.add_point(0, ok, 0, 0), InputError);  // already a point
  EXPECT_THROW(gp.set_noise(VectorXd::Ones(2)), InputError);
  Kernel bad;
  bad.lengthscale = 0;
  EXPECT_THROW(gp.set_kernel(bad), InputError);
}

// The score term: prior covariance k(d_ij) + tau2 z_i z_j, checked against the
// dense formula with that covariance, incrementally and after a refactor.
TEST(GaussianProcess, ScoreTermEqualsDenseComputationWithTheRankOneCovariance) {
  Problem p = random_problem(21, 30, 9, KernelType::rbf);
  core::Rng rng(77);
  VectorXd z(30);
  for (int j = 0; j < 30; ++j) z[j] = rng.normal();
  const double tau2 = 0.7;
  GaussianProcess gp(30, p.kernel);
  gp.set_score_term(z, tau2);
  for (int i = 0; i < 9; ++i) {
    gp.add_point(p.points[i], p.rows.row(p.points[i]).transpose(), p.y[i], p.noise[i]);
    gp.mean();  // factor now, so the next point extends it
  }
  EXPECT_EQ(gp.extend_count(), 8);
  MatrixXd ktn(9, 30), ktt(9, 9);
  for (int a = 0; a < 9; ++a)
    for (int j = 0; j < 30; ++j)
      ktn(a, j) = p.kernel(test::used_distance(p.rows, p.points, a, j)) + tau2 * z[p.points[a]] * z[j];
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b) ktt(a, b) = ktn(a, p.points[b]);
  ktt.diagonal() += p.noise;
  MatrixXd inv = ktt.inverse();
  VectorXd mean = ktn.transpose() * inv * p.y;
  VectorXd var(30);
  for (int j = 0; j < 30; ++j) var[j] = p.kernel(0.0) + tau2 * z[j] * z[j] - ktn.col(j).dot(inv * ktn.col(j));
  EXPECT_LT((gp.mean() - mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((gp.variance() - var).cwiseAbs().maxCoeff(), 1e-9);
  double lml = -0.5 * p.y.dot(inv * p.y) - 0.5 * std::log(ktt.determinant()) - 4.5 * std::log(2 * M_PI);
  EXPECT_NEAR(gp.log_marginal_likelihood(), lml, 1e-9);
  // Removing the term gives the plain GP back.
  gp.set_score_term(z, 0.0);
  auto d = test::dense_posterior(p.kernel, p.rows, p.points, p.y, p.noise);
  EXPECT_LT((gp.mean() - d.mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_THROW(gp.set_score_term(VectorXd::Ones(29), 1.0), InputError);
  EXPECT_THROW(gp.set_score_term(z, -1.0), InputError);
}
