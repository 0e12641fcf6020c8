#include <gtest/gtest.h>

#include "core/error.hpp"
#include "select/acquisition.hpp"
#include "select_test_util.hpp"

using namespace boms;
using namespace boms::select;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct Fixture {
  MatrixXd rows;
  std::vector<int> points;
  VectorXd y, noise;
  Kernel kernel;
  GaussianProcess gp{1};
};

Fixture make(std::uint64_t seed, int n, int t, double noise, double asym = 0.05) {
  core::Rng rng(seed);
  Fixture f;
  f.rows = test::random_rows(n, rng, asym);
  auto perm = rng.permutation(n);
  f.points.assign(perm.begin(), perm.begin() + t);
  f.y.resize(t);
  for (int i = 0; i < t; ++i) f.y[i] = rng.normal();
  f.noise = VectorXd::Constant(t, noise);
  f.kernel.lengthscale = 0.3;
  f.gp = GaussianProcess(n, f.kernel);
  for (int i = 0; i < t; ++i) f.gp.add_point(f.points[i], f.rows.row(f.points[i]).transpose(), f.y[i], noise);
  return f;
}

int argmax_plain(const VectorXd& v) {
  int i;
  v.maxCoeff(&i);
  return i;
}

}  // namespace

TEST(Ucb, BetaEqualsSrinivasFormula) {
  for (int n : {10, 150})
    for (int t : {1, 5, 20})
      for (double delta : {0.1, 0.05})
        EXPECT_NEAR(ucb_beta(n, t, delta), 2.0 * std::log(n * t * t * M_PI * M_PI / (6.0 * delta)), 1e-12);
  EXPECT_NEAR(ucb_beta(150, 1, 0.1), 2.0 * std::log(150 * M_PI * M_PI / 0.6), 1e-12);
  EXPECT_THROW(ucb_beta(150, 0, 0.1), InputError);
  EXPECT_THROW(ucb_beta(150, 1, 1.5), InputError);
}

TEST(Ucb, PicksWhatBruteForcePicks) {
  for (int seed = 1; seed <= 10; ++seed) {
    Fixture f = make(seed, 50, 6, 1e-3);
    auto d = test::dense_posterior(f.kernel, f.rows, f.points, f.y, f.noise);
    core::Rng rng(seed);
    for (int t : {2, 7, 20}) {
      double sb = std::sqrt(ucb_beta(50, t, 0.1));
      VectorXd brute = d.mean + sb * d.var.cwiseMax(0).cwiseSqrt();
      AcquisitionConfig cfg;
      VectorXd s = acquisition_scores(cfg, f.gp, t, nullptr, rng);
      EXPECT_LT((s - brute).cwiseAbs().maxCoeff(), 1e-8);
      EXPECT_EQ(argmax(s, rng), argmax_plain(brute));
    }
    AcquisitionConfig c2;
    c2.type = AcquisitionType::ucb_constant;
    c2.ucb_coef = 5.0;
    VectorXd s2 = acquisition_scores(c2, f.gp, 3, nullptr, rng);
    EXPECT_EQ(argmax(s2, rng), argmax_plain(d.mean + 5.0 * d.var.cwiseMax(0).cwiseSqrt()));
  }
}

TEST(ExpectedImprovement, ClosedFormValues) {
  EXPECT_NEAR(expected_improvement(0.0, 1.0, 0.0), 1.0 / std::sqrt(2 * M_PI), 1e-12);
  EXPECT_NEAR(expected_improvement(2.0, 0.0, 1.0), 1.0, 1e-12);
  EXPECT_NEAR(expected_improvement(0.0, 0.0, 1.0), 0.0, 1e-12);
  // m - best = 1, s = 2: 1 * Phi(0.5) + 2 * phi(0.5).
  double z = 0.5, cdf = 0.5 * std::erfc(-z / std::sqrt(2.0)),
         pdf = std::exp(-z * z / 2) / std::sqrt(2 * M_PI);
  EXPECT_NEAR(expected_improvement(1.0, 4.0, 0.0), 1.0 * cdf + 2.0 * pdf, 1e-12);
}

TEST(NoisyEi, ReducesToAnalyticEiWithOneNoiselessPoint) {
  Fixture f = make(3, 30, 1, 1e-10);
  core::Rng rng(1);
  VectorXd s = noisy_ei_scores(f.gp, 64, rng);
  const VectorXd& mu = f.gp.mean();
  const VectorXd& var = f.gp.variance();
  double best = mu[f.points[0]];
  for (int j = 0; j < 30; ++j) EXPECT_NEAR(s[j], expected_improvement(mu[j], var[j], best), 1e-3);
}

TEST(NoisyEi, PicksWhatBruteForceMonteCarloPicks) {
  // Brute force: joint draws of f over every candidate from the dense posterior
  // (full distances known), improvement over the max of the points' draws.
  for (int seed = 1; seed <= 4; ++seed) {
    Fixture f = make(seed, 25, 5, 1e-2, 0.0);
    auto d = test::dense_posterior(f.kernel, f.rows, f.points, f.y, f.noise);
    core::Rng rng(100 + seed), brng(200 + seed);
    VectorXd s = noisy_ei_scores(f.gp, 4000, rng);
    const int S = 20000;
    VectorXd brute = VectorXd::Zero(25), sq = VectorXd::Zero(25);
    for (int k = 0; k < S; ++k) {
      VectorXd fs = sample_mvn(d.mean, d.cov, brng);
      double best = -INFINITY;
      for (int c : f.points) best = std::max(best, fs[c]);
      for (int j = 0; j < 25; ++j) {
        double imp = std::max(fs[j] - best, 0.0);
        brute[j] += imp;
        sq[j] += imp * imp;
      }
    }
    brute /= S;
    int pick = argmax_plain(s), bpick = argmax_plain(brute);
    double se = std::sqrt(sq[bpick] / S - brute[bpick] * brute[bpick]) / std::sqrt(double(S));
    // Our pick is the brute-force best up to Monte-Carlo error.
    EXPECT_GE(brute[pick], brute[bpick] - 4 * se - 1e-3) << "seed " << seed;
    EXPECT_LT((s - brute).cwiseAbs().maxCoeff(), 0.02 + 0.05 * brute.maxCoeff()) << "seed " << seed;
  }
}

TEST(Thompson, JointDrawEqualsDenseComputation) {
  Fixture f = make(7, 30, 6, 1e-2, 0.0);
  auto d = test::dense_posterior(f.kernel, f.rows, f.points, f.y, f.noise);
  MatrixXd cov = posterior_covariance_full(f.gp, f.rows);
  EXPECT_LT((cov - d.cov).cwiseAbs().maxCoeff(), 1e-9);
  for (int s = 0; s < 5; ++s) {
    core::Rng a(s), b(s);
    VectorXd ours = thompson_sample(f.gp, &f.rows, a);
    VectorXd brute = sample_mvn(d.mean, d.cov, b);
    EXPECT_LT((ours - brute).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_EQ(argmax_plain(ours), argmax_plain(brute));
  }
}

TEST(Thompson, MarginalDrawUsesEachMarginal) {
  Fixture f = make(8, 30, 4, 1e-2);
  auto d = test::dense_posterior(f.kernel, f.rows, f.points, f.y, f.noise);
  core::Rng a(5), b(5);
  VectorXd ours = thompson_sample(f.gp, nullptr, a);
  VectorXd brute(30);
  for (int j = 0; j < 30; ++j) brute[j] = d.mean[j] + std::sqrt(std::max(d.var[j], 0.0)) * b.normal();
  EXPECT_LT((ours - brute).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Argmax, BreaksTiesAtRandomAndRespectsMask) {
  VectorXd s = VectorXd::Zero(4);
  s[1] = s[3] = 1.0;
  core::Rng rng(1);
  int c1 = 0, c3 = 0;
  for (int k = 0; k < 200; ++k) (argmax(s, rng) == 1 ? c1 : c3)++;
  EXPECT_GT(c1, 50);
  EXPECT_GT(c3, 50);
  EXPECT_EQ(argmax(s, rng, {true, false, true, true}), 3);
  EXPECT_THROW(argmax(s, rng, {false, false, false, false}), InputError);
}
