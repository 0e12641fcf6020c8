// Gaussian process over a finite candidate set 0..N-1 whose covariances come
// from model distances. A "point" is an evaluated candidate; when a candidate
// becomes a point the caller supplies its distance row d(M_i, M_j), j = 0..N-1.
// Covariance between point p and candidate j uses row p; between two points
// it uses the symmetric value (d(i,j) + d(j,i)) / 2. Self-distance is 0.
//
// The Cholesky factor of K_tt + diag(noise) is extended in O(t^2 + tN) when a
// point is added and nothing else changed; a change of kernel or noise
// refactors in O(t^3 + t^2 N). Posterior mean and variance of all N candidates
// follow in O(tN). Everything is in double precision and in the caller's
// (standardized) units.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "select/kernel.hpp"

namespace boms::select {

// Cholesky with jitter retries: no jitter first, then jitter * mean(diag) for
// jitter = 1e-8, 1e-7, 1e-6; then NumericalError naming the smallest eigenvalue.
// Returns the lower factor and sets *used_jitter (absolute amount added).
Eigen::MatrixXd cholesky_with_jitter(const Eigen::MatrixXd& a, double* used_jitter,
                                     const char* what = "kernel matrix");

// What the factorization does when K_tt + diag(noise) stays indefinite after
// the jitter retries (a kernel on a non-Euclidean distance, e.g. rows computed
// under different policies): `clip` replaces the points' kernel block by its
// nearest positive semidefinite matrix in Frobenius norm (negative eigenvalues
// set to 0; the points' columns of the cross-covariance follow, so the
// posterior at the points stays consistent) and factors that; `error` throws
// the NumericalError of cholesky_with_jitter.
enum class IndefiniteMode { clip, error };
IndefiniteMode parse_indefinite_mode(const std::string& s);  // clip | error
std::string to_string(IndefiniteMode m);

// What the posterior does for a candidate whose variance comes out negative
// (k(0) - k_j' (K_tt + N)^-1 k_j < 0: the covariances of the points with
// candidate j, taken from the points' own distance rows, and those among the
// points, from the symmetrized rows, form no positive semidefinite joint
// matrix; rows computed under different policies do that). Either way every
// such candidate is counted (negative_variances).
// - clamp: its variance is set to 0 (boms before 0.3; UCB then ranks it by
//   its mean alone);
// - project: its joint prior matrix with the points, [[K_tt, k_j], [k_j',
//   k(0)]], is replaced by the nearest positive semidefinite one (Frobenius
//   norm, eigenvalues clipped at 0), and its posterior mean and variance are
//   those of that matrix: consistent by construction, variance >= 0 up to
//   round-off. Candidates whose joint matrix is consistent are unchanged.
enum class NegativeVariance { clamp, project };
NegativeVariance parse_negative_variance(const std::string& s);  // clamp | project
std::string to_string(NegativeVariance m);

class GaussianProcess {
 public:
  explicit GaussianProcess(int n_candidates, Kernel kernel = {});

  int n_candidates() const { return n_; }
  int n_points() const { return static_cast<int>(points_.size()); }  // t
  const std::vector<int>& points() const { return points_; }         // candidate of each point
  int point_of(int candidate) const;                                 // -1 when not a point

  // Changing the kernel or the noise invalidates the factor (refactor on next use).
  void set_kernel(const Kernel& k);
  const Kernel& kernel() const { return kernel_; }
  void set_noise(const Eigen::VectorXd& noise);  // per point, variance, same units as targets
  void set_targets(const Eigen::VectorXd& y);    // per point
  // An additive linear term of the prior covariance, tau2 * z_a * z_b, from a
  // score z known for every candidate before any evaluation (OPE, as a
  // covariate: f = g(distance) + beta * z with beta ~ N(0, tau2)). tau2 = 0
  // (the default) removes it. Changing it invalidates the factor.
  void set_score_term(const Eigen::VectorXd& z, double tau2);
  const Eigen::VectorXd& score() const { return z_; }
  double score_variance() const { return tau2_; }
  // Prior covariance of f(a) and f(b) at distance d.
  double prior_covariance(int a, int b, double d) const {
    return kernel_(d) + (tau2_ > 0 ? tau2_ * z_[a] * z_[b] : 0.0);
  }
  // Prior covariance of all pairs from a symmetric N x N distance matrix.
  Eigen::MatrixXd prior_covariance(const Eigen::MatrixXd& d_sym) const;
  const Eigen::VectorXd& noise() const { return noise_; }
  const Eigen::VectorXd& targets() const { return y_; }

  // Makes `candidate` a point. row: d(candidate, j) for all j (finite, >= 0).
  void add_point(int candidate, const Eigen::VectorXd& row, double y, double noise);

  // Distance used for the covariance between point p and candidate j.
  double distance(int p, int j) const { return dx_(p, j); }
  const Eigen::MatrixXd& distances() const { return dx_; }   // t x N
  const Eigen::MatrixXd& raw_rows() const { return rows_; }  // t x N, as supplied

  const Eigen::VectorXd& mean();      // posterior mean of f for all N
  const Eigen::VectorXd& variance();  // posterior variance of f for all N (>= 0)
  // Posterior covariance between the points and all candidates (t x N).
  Eigen::MatrixXd cross_covariance();
  // L^{-1} K(points, all), t x N: the prior-to-posterior reduction factors.
  const Eigen::MatrixXd& whitened_cross();
  // Log marginal likelihood of the targets under the current kernel and noise.
  double log_marginal_likelihood();

  void set_negative_variance(NegativeVariance m);
  NegativeVariance negative_variance() const { return negative_mode_; }
  // Candidates whose posterior variance came out below -1e-9 x its prior
  // variance in the latest posterior (before clamp or project), and the sum
  // of those counts over every posterior computed so far.
  int negative_variances() const { return negatives_; }
  long long negative_variance_total() const { return negatives_total_; }

  void set_indefinite(IndefiniteMode m);
  IndefiniteMode indefinite() const { return indefinite_; }
  // Factorizations that clipped the spectrum so far, and the most negative
  // eigenvalue they removed (0 when none).
  int spectrum_clips() const { return clips_; }
  bool clipped() const { return clipped_; }  // the current factor is of a clipped matrix
  double clipped_eigenvalue() const { return clipped_eig_; }

  double jitter() const { return jitter_; }          // absolute jitter in the current factor
  int refactor_count() const { return refactors_; }  // full factorizations so far
  int extend_count() const { return extends_; }      // incremental extensions so far

 private:
  void ensure_factor();
  void refactor();
  void ensure_weights();
  void ensure_posterior();  // mean_ and var_ together (project needs both)
  // mean_[j], var_[j] from the nearest PSD joint matrix; kx: prior_cross_used(), computed once per posterior.
  void project_candidate(int j, double prior_var, const Eigen::MatrixXd& kx);
  Eigen::MatrixXd prior_cross() const;       // t x N prior covariances of the points with all candidates
  Eigen::MatrixXd prior_cross_used() const;  // the same, the points' columns clipped when clipped_

  int n_;
  Kernel kernel_;
  std::vector<int> points_;
  std::vector<int> point_index_;  // candidate -> point or -1
  Eigen::MatrixXd rows_;          // t x N raw rows
  Eigen::MatrixXd dx_;            // t x N distances used (symmetric among points)
  Eigen::VectorXd y_, noise_;
  Eigen::VectorXd z_;  // N scores (zeros without a score term)
  double tau2_ = 0.0;
  Eigen::MatrixXd L_;   // t x t lower factor of K_tt + diag(noise) + jitter I
  Eigen::MatrixXd V_;   // t x N, L^{-1} K_tN
  Eigen::VectorXd sq_;  // N, column squared norms of V
  Eigen::VectorXd w_;   // t, L^{-1} y
  Eigen::VectorXd mean_, var_;
  bool factor_ok_ = true, weights_ok_ = true, mean_ok_ = false, var_ok_ = false;
  double jitter_ = 0.0;
  int refactors_ = 0, extends_ = 0;
  IndefiniteMode indefinite_ = IndefiniteMode::clip;
  NegativeVariance negative_mode_ = NegativeVariance::clamp;
  int negatives_ = 0;
  long long negatives_total_ = 0;
  bool clipped_ = false;  // the current factor is of a clipped matrix: extend by refactoring
  int clips_ = 0;
  double clipped_eig_ = 0.0;
  Eigen::MatrixXd ktt_clipped_;  // t x t clipped prior block of the points (when clipped_)
};

}  // namespace boms::select
