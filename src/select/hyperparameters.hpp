// Kernel hyperparameters: the median heuristic and fitting by maximum a
// posteriori (log marginal likelihood + weak log-normal priors), in log space.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "core/rng.hpp"
#include "select/kernel.hpp"

namespace boms::select {

// Median of the off-diagonal distances between the points and all candidates
// (the entries of the observed rows, self-distances excluded); 1 when none > 0.
double median_distance(const Eigen::MatrixXd& rows, const std::vector<int>& points);

// Log-normal prior: log x ~ N(log(center), scale^2).
struct LogNormalPrior {
  double center = 1.0;
  double scale = 1.0;
  double log_density(double x) const;  // up to a constant, in log x
  bool operator==(const LogNormalPrior&) const = default;
};

struct FitOptions {
  LogNormalPrior lengthscale;  // center set from the median distance by the caller
  LogNormalPrior outputscale{1.0, 1.0};
  LogNormalPrior noise{1e-2, 2.0};  // only when fit_noise
  bool fit_noise = true;
  int restarts = 4;     // extra starts around the initial point
  int max_evals = 400;  // per start
  bool operator==(const FitOptions&) const = default;
};

struct FitResult {
  Kernel kernel;
  double noise = 0.0;      // fitted noise variance (when fit_noise)
  double objective = 0.0;  // log marginal likelihood + log priors at the optimum
  int evaluations = 0;
};

// Log marginal likelihood of y ~ N(0, K(d_tt) + extra + diag(noise)) with a
// dense solve; extra (t x t, optional) is a fixed covariance term such as the
// GP's score term.
double log_marginal_likelihood(const Kernel& k, const Eigen::MatrixXd& d_tt, const Eigen::VectorXd& y,
                               const Eigen::VectorXd& noise, const Eigen::MatrixXd* extra = nullptr);

// Maximizes LML + log priors over log lengthscale, log outputscale and (if
// fit_noise) log noise. d_tt: symmetric distances between the points; noise:
// known per-point variances (used as is when !fit_noise, added to the fitted
// noise otherwise).
FitResult fit_hyperparameters(const Kernel& start, double start_noise, const Eigen::MatrixXd& d_tt,
                              const Eigen::VectorXd& y, const Eigen::VectorXd& known_noise,
                              const FitOptions& opt, core::Rng& rng, const Eigen::MatrixXd* extra = nullptr);

// Nelder-Mead maximization of f from x0 with initial step `step`.
Eigen::VectorXd nelder_mead_max(const std::function<double(const Eigen::VectorXd&)>& f, Eigen::VectorXd x0,
                                double step, int max_evals, int* evals_used = nullptr);

}  // namespace boms::select
