#include <gtest/gtest.h>

#include "select/acquisition.hpp"
#include "select/hyperparameters.hpp"

using namespace boms;
using namespace boms::select;
using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST(NelderMead, FindsMaximumOfQuadratic) {
  auto f = [](const VectorXd& x) { return -(x[0] - 1.0) * (x[0] - 1.0) - 3.0 * (x[1] + 2.0) * (x[1] + 2.0); };
  VectorXd x = nelder_mead_max(f, VectorXd::Zero(2), 0.5, 500);
  EXPECT_NEAR(x[0], 1.0, 1e-4);
  EXPECT_NEAR(x[1], -2.0, 1e-4);
}

TEST(MedianDistance, IgnoresSelfDistances) {
  MatrixXd rows(1, 4);
  rows << 0, 1, 2, 3;
  EXPECT_DOUBLE_EQ(median_distance(rows, {0}), 2.0);
}

TEST(Fitting, BeatsEveryGridPointAndRecoversLengthscale) {
  // Draw y from a GP with known lengthscale 0.2 on 60 random points in [0, 1].
  core::Rng rng(4);
  const int t = 60;
  VectorXd x(t);
  for (int i = 0; i < t; ++i) x[i] = rng.uniform();
  MatrixXd d(t, t);
  for (int i = 0; i < t; ++i)
    for (int j = 0; j < t; ++j) d(i, j) = std::abs(x[i] - x[j]);
  Kernel truth;
  truth.lengthscale = 0.2;
  MatrixXd k = truth.apply(d);
  k.diagonal().array() += 1e-2;
  VectorXd y = sample_mvn(VectorXd::Zero(t), k, rng);
  FitOptions opt;
  opt.lengthscale = {0.3, 1.0};
  Kernel start;
  start.lengthscale = 0.3;
  VectorXd zero = VectorXd::Zero(t);
  FitResult fr = fit_hyperparameters(start, 0.1, d, y, zero, opt, rng);
  EXPECT_GT(fr.kernel.lengthscale, 0.1);
  EXPECT_LT(fr.kernel.lengthscale, 0.4);
  for (double l : {0.05, 0.1, 0.2, 0.4, 0.8})
    for (double s : {0.3, 1.0, 3.0})
      for (double nz : {1e-3, 1e-2, 1e-1}) {
        Kernel g;
        g.lengthscale = l;
        g.outputscale = s;
        double obj = log_marginal_likelihood(g, d, y, VectorXd::Constant(t, nz)) +
                     opt.lengthscale.log_density(l) + opt.outputscale.log_density(s) +
                     opt.noise.log_density(nz);
        EXPECT_GE(fr.objective, obj - 1e-6);
      }
}
