// Acquisition functions on a finite candidate set. Scores are in the GP's
// (standardized) units; the selector takes the argmax.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "core/rng.hpp"
#include "select/gaussian_process.hpp"

namespace boms::select {

enum class AcquisitionType {
  ucb,           // GP-UCB with the finite-domain beta_t of Srinivas et al. (2010), Thm 1
  ucb_constant,  // mu + c * sigma with a constant c (A-OPS uses c = 5)
  noisy_ei,      // expected improvement integrated over the joint posterior of the points
  thompson,      // one posterior draw; joint when all pairwise distances are known
};

struct AcquisitionConfig {
  AcquisitionType type = AcquisitionType::ucb;
  double delta = 0.1;       // ucb: confidence parameter of beta_t
  double beta_scale = 1.0;  // ucb: beta_t multiplied by this (Srinivas' experiments: 0.2)
  double ucb_coef = 2.0;    // ucb_constant: c
  int nei_samples = 256;    // noisy_ei: Monte-Carlo draws of the points' joint posterior
  bool operator==(const AcquisitionConfig&) const = default;
};

AcquisitionType parse_acquisition_type(const std::string& name);  // ucb | ucb_constant | noisy_ei | thompson
std::string to_string(AcquisitionType t);

// beta_t = 2 log(|D| t^2 pi^2 / (6 delta)), t >= 1 the iteration being chosen.
double ucb_beta(int n_candidates, int t, double delta);
// mu + sqrt_beta * sqrt(var), elementwise.
Eigen::VectorXd ucb_scores(const Eigen::VectorXd& mean, const Eigen::VectorXd& var, double sqrt_beta);
// Closed-form EI of N(m, v) over a fixed incumbent `best`.
double expected_improvement(double m, double v, double best);
// Noisy EI for every candidate: E[max(f_j - max_p f_p, 0)] over S joint draws of
// f at the points, with f_j | f_points Gaussian (closed-form EI per draw).
Eigen::VectorXd noisy_ei_scores(GaussianProcess& gp, int samples, core::Rng& rng);
// One posterior sample of f over all candidates. With `full_distances` (N x N,
// symmetric) the draw is joint; without it each candidate is drawn from its
// marginal independently.
Eigen::VectorXd thompson_sample(GaussianProcess& gp, const Eigen::MatrixXd* full_distances, core::Rng& rng);
// Posterior covariance of all N candidates, given all pairwise distances.
Eigen::MatrixXd posterior_covariance_full(GaussianProcess& gp, const Eigen::MatrixXd& full_distances);
// Draw from N(mean, cov) using a symmetric square root with negative
// eigenvalues clipped to 0 (cov from non-Euclidean distances may be indefinite).
Eigen::VectorXd sample_mvn(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov, core::Rng& rng);

// Index of the largest score; ties (within 1e-12 relative) broken uniformly at
// random; entries with mask[j] == false are skipped (mask may be empty).
int argmax(const Eigen::VectorXd& scores, core::Rng& rng, const std::vector<bool>& allowed = {});

// Scores of every candidate for the acquisition; `iteration` is t, the index
// (1-based) of the evaluation being chosen.
Eigen::VectorXd acquisition_scores(const AcquisitionConfig& cfg, GaussianProcess& gp, int iteration,
                                   const Eigen::MatrixXd* full_distances, core::Rng& rng);

}  // namespace boms::select
