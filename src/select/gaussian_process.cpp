#include "select/gaussian_process.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace boms::select {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd cholesky_with_jitter(const MatrixXd& a, double* used_jitter, const char* what) {
  const double scale = a.rows() > 0 ? std::max(a.diagonal().mean(), 1e-300) : 1.0;
  const double levels[] = {0.0, 1e-8, 1e-7, 1e-6};
  for (double j : levels) {
    MatrixXd m = a;
    m.diagonal().array() += j * scale;
    Eigen::LLT<MatrixXd> llt(m);
    if (llt.info() == Eigen::Success && (llt.matrixL().toDenseMatrix().diagonal().array() > 0).all()) {
      if (used_jitter) *used_jitter = j * scale;
      return llt.matrixL();
    }
  }
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(a, Eigen::EigenvaluesOnly);
  throw NumericalError(std::string("Cholesky of the ") + std::to_string(a.rows()) + "x" +
                           std::to_string(a.cols()) + " " + what,
                       "a positive definite matrix (jitter up to 1e-6 x mean diagonal tried)",
                       "smallest eigenvalue " + std::to_string(es.eigenvalues().minCoeff()) +
                           " (a kernel on a non-Euclidean distance may not be PSD: use the RMS "
                           "distance, the matern12 kernel, or a larger noise floor)");
}

IndefiniteMode parse_indefinite_mode(const std::string& s) {
  if (s == "clip") return IndefiniteMode::clip;
  if (s == "error") return IndefiniteMode::error;
  throw InputError("indefinite", "clip or error", "'" + s + "'");
}

std::string to_string(IndefiniteMode m) { return m == IndefiniteMode::clip ? "clip" : "error"; }

NegativeVariance parse_negative_variance(const std::string& s) {
  if (s == "clamp") return NegativeVariance::clamp;
  if (s == "project") return NegativeVariance::project;
  throw InputError("negative_variance", "clamp or project", "'" + s + "'");
}

std::string to_string(NegativeVariance m) { return m == NegativeVariance::clamp ? "clamp" : "project"; }

void GaussianProcess::set_negative_variance(NegativeVariance m) {
  if (m == negative_mode_) return;
  negative_mode_ = m;
  mean_ok_ = var_ok_ = false;
}

void GaussianProcess::set_indefinite(IndefiniteMode m) {
  if (m == indefinite_) return;
  indefinite_ = m;
  factor_ok_ = false;
}

GaussianProcess::GaussianProcess(int n_candidates, Kernel kernel)
    : n_(n_candidates), kernel_(kernel), point_index_(n_candidates, -1) {
  BOMS_REQUIRE(n_candidates > 0, "GaussianProcess", "at least one candidate", std::to_string(n_candidates));
  rows_.resize(0, n_);
  dx_.resize(0, n_);
  V_.resize(0, n_);
  sq_ = VectorXd::Zero(n_);
  z_ = VectorXd::Zero(n_);
}

void GaussianProcess::set_score_term(const VectorXd& z, double tau2) {
  BOMS_REQUIRE(z.size() == n_, "GaussianProcess score term",
               std::to_string(n_) + " scores (one per candidate)", std::to_string(z.size()));
  BOMS_REQUIRE(z.allFinite(), "GaussianProcess score term", "finite scores", "NaN or inf");
  BOMS_REQUIRE(std::isfinite(tau2) && tau2 >= 0, "GaussianProcess score variance", "a finite value >= 0",
               std::to_string(tau2));
  if (tau2 == tau2_ && z == z_) return;
  z_ = z;
  tau2_ = tau2;
  factor_ok_ = false;
  mean_ok_ = var_ok_ = false;
}

MatrixXd GaussianProcess::prior_covariance(const MatrixXd& d_sym) const {
  MatrixXd k = kernel_.apply(d_sym);
  if (tau2_ > 0) k.noalias() += tau2_ * z_ * z_.transpose();
  return k;
}

MatrixXd GaussianProcess::prior_cross_used() const {
  MatrixXd kx = prior_cross();
  if (clipped_)
    for (int q = 0; q < n_points(); ++q) kx.col(points_[q]) = ktt_clipped_.col(q);
  return kx;
}

MatrixXd GaussianProcess::prior_cross() const {
  MatrixXd kx = kernel_.apply(dx_);
  if (tau2_ > 0)
    for (int p = 0; p < n_points(); ++p) kx.row(p) += tau2_ * z_[points_[p]] * z_.transpose();
  return kx;
}

int GaussianProcess::point_of(int candidate) const {
  if (candidate < 0 || candidate >= n_) return -1;
  return point_index_[candidate];
}

void GaussianProcess::set_kernel(const Kernel& k) {
  BOMS_REQUIRE(k.lengthscale > 0 && std::isfinite(k.lengthscale), "kernel lengthscale", "a finite value > 0",
               std::to_string(k.lengthscale));
  BOMS_REQUIRE(k.outputscale > 0 && std::isfinite(k.outputscale), "kernel outputscale", "a finite value > 0",
               std::to_string(k.outputscale));
  if (k == kernel_) return;
  kernel_ = k;
  factor_ok_ = false;
}

void GaussianProcess::set_noise(const VectorXd& noise) {
  BOMS_REQUIRE(noise.size() == n_points(), "GaussianProcess::set_noise",
               std::to_string(n_points()) + " values (one per point)", std::to_string(noise.size()));
  BOMS_REQUIRE(noise.allFinite() && (noise.array() >= 0).all(), "GaussianProcess::set_noise",
               "finite variances >= 0", "a negative or non-finite value");
  if (noise.size() == noise_.size() && noise == noise_) return;
  noise_ = noise;
  factor_ok_ = false;
}

void GaussianProcess::set_targets(const VectorXd& y) {
  BOMS_REQUIRE(y.size() == n_points(), "GaussianProcess::set_targets",
               std::to_string(n_points()) + " values (one per point)", std::to_string(y.size()));
  BOMS_REQUIRE(y.allFinite(), "GaussianProcess::set_targets", "finite targets", "NaN or inf");
  y_ = y;
  weights_ok_ = false;
  mean_ok_ = false;
}

void GaussianProcess::add_point(int c, const VectorXd& row, double y, double noise) {
  auto where = [c] { return "distance row of candidate " + std::to_string(c); };
  BOMS_REQUIRE(c >= 0 && c < n_, "GaussianProcess::add_point",
               "a candidate index in [0, " + std::to_string(n_) + ")", std::to_string(c));
  BOMS_REQUIRE(point_index_[c] < 0, "GaussianProcess::add_point", "a candidate that is not yet a point",
               "candidate " + std::to_string(c) + " already added");
  if (row.size() != n_)
    throw InputError(where(), std::to_string(n_) + " entries", std::to_string(row.size()));
  for (int j = 0; j < n_; ++j)
    if (!(std::isfinite(row[j]) && row[j] >= 0))
      throw InputError(where(), "finite distances >= 0",
                       "entry " + std::to_string(j) + " = " + std::to_string(row[j]));
  BOMS_REQUIRE(std::isfinite(y), "GaussianProcess::add_point", "a finite target", std::to_string(y));
  BOMS_REQUIRE(std::isfinite(noise) && noise >= 0, "GaussianProcess::add_point",
               "a finite noise variance >= 0", std::to_string(noise));

  const int t = n_points();
  // Distances: the new row, made symmetric against existing points.
  VectorXd drow = row;
  drow[c] = 0.0;
  VectorXd dcol(t);  // symmetric distance between old points and c
  for (int p = 0; p < t; ++p) {
    int q = points_[p];
    double s = 0.5 * (rows_(p, c) + row[q]);
    drow[q] = s;
    dcol[p] = s;
  }
  rows_.conservativeResize(t + 1, Eigen::NoChange);
  rows_.row(t) = row.transpose();
  dx_.conservativeResize(t + 1, Eigen::NoChange);
  dx_.row(t) = drow.transpose();
  for (int p = 0; p < t; ++p) dx_(p, c) = dcol[p];
  points_.push_back(c);
  point_index_[c] = t;
  y_.conservativeResize(t + 1);
  y_[t] = y;
  noise_.conservativeResize(t + 1);
  noise_[t] = noise;
  weights_ok_ = false;
  mean_ok_ = var_ok_ = false;

  if (!factor_ok_ || t == 0 || clipped_) {
    factor_ok_ = false;
    return;
  }
  // Incremental extension of L and V.
  VectorXd b(t);
  for (int p = 0; p < t; ++p) b[p] = prior_covariance(points_[p], c, dcol[p]);
  VectorXd l = L_.triangularView<Eigen::Lower>().solve(b);
  double diag = prior_covariance(c, c, 0.0) + noise + jitter_;
  double dd = diag - l.squaredNorm();
  if (!(dd > 1e-12 * diag)) {  // numerically singular: refactor with jitter retries
    factor_ok_ = false;
    return;
  }
  double lt = std::sqrt(dd);
  L_.conservativeResize(t + 1, t + 1);
  L_.row(t).head(t) = l.transpose();
  L_.col(t).head(t).setZero();
  L_(t, t) = lt;
  // Column c of V among the old rows is L^{-1} K(old, c) = l.
  VectorXd knew = kernel_.apply(drow.transpose()).transpose();
  if (tau2_ > 0) knew += tau2_ * z_[c] * z_;
  V_.col(c) = l;
  VectorXd vnew = (knew - V_.transpose() * l) / lt;
  V_.conservativeResize(t + 1, Eigen::NoChange);
  V_.row(t) = vnew.transpose();
  sq_ += vnew.array().square().matrix();
  sq_[c] = V_.col(c).squaredNorm();
  ++extends_;
}

void GaussianProcess::refactor() {
  const int t = n_points();
  MatrixXd kx = prior_cross();
  MatrixXd ktt(t, t);
  for (int q = 0; q < t; ++q) ktt.col(q) = kx.col(points_[q]);
  ktt = 0.5 * (ktt + ktt.transpose());
  clipped_ = false;
  try {
    L_ = cholesky_with_jitter(ktt + MatrixXd(noise_.asDiagonal()), &jitter_);
  } catch (const NumericalError&) {
    if (indefinite_ == IndefiniteMode::error) throw;
    // Nearest PSD matrix of the kernel block (Frobenius norm): clip its
    // negative eigenvalues, then the points' columns of kx follow.
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(ktt);
    VectorXd ev = es.eigenvalues();
    clipped_eig_ = std::min(clipped_eig_, ev.minCoeff());
    ktt = es.eigenvectors() * ev.cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
    ktt = 0.5 * (ktt + ktt.transpose());
    ktt_clipped_ = ktt;
    clipped_ = true;
    for (int q = 0; q < t; ++q) kx.col(points_[q]) = ktt.col(q);  // as prior_cross_used() gives them
    L_ = cholesky_with_jitter(ktt + MatrixXd(noise_.asDiagonal()), &jitter_, "clipped kernel matrix");
    ++clips_;
  }
  V_ = L_.triangularView<Eigen::Lower>().solve(kx);
  sq_ = V_.colwise().squaredNorm().transpose();
  factor_ok_ = true;
  weights_ok_ = false;
  ++refactors_;
}

void GaussianProcess::ensure_factor() {
  if (!factor_ok_) {
    refactor();
    mean_ok_ = var_ok_ = false;
  }
}

void GaussianProcess::ensure_weights() {
  ensure_factor();
  if (!weights_ok_) {
    w_ = n_points() ? VectorXd(L_.triangularView<Eigen::Lower>().solve(y_)) : VectorXd();
    weights_ok_ = true;
    mean_ok_ = false;
  }
}

const VectorXd& GaussianProcess::mean() {
  ensure_posterior();
  return mean_;
}

const VectorXd& GaussianProcess::variance() {
  ensure_posterior();
  return var_;
}

void GaussianProcess::ensure_posterior() {
  ensure_weights();
  if (mean_ok_ && var_ok_) return;
  const int t = n_points();
  mean_ = t ? VectorXd(V_.transpose() * w_) : VectorXd::Zero(n_);
  VectorXd prior = VectorXd::Constant(n_, kernel_(0.0));
  if (tau2_ > 0) prior += tau2_ * z_.array().square().matrix();
  if (clipped_)
    for (int q = 0; q < t; ++q) prior[points_[q]] = ktt_clipped_(q, q);
  var_ = t ? VectorXd(prior - sq_) : prior;
  negatives_ = 0;
  Eigen::MatrixXd kx;  // the prior cross-covariances, only when a candidate is projected
  for (int j = 0; j < n_; ++j) {
    if (!(var_[j] < -1e-9 * std::max(prior[j], 1e-300))) {
      var_[j] = std::max(var_[j], 0.0);
      continue;
    }
    ++negatives_;
    if (negative_mode_ == NegativeVariance::project && point_index_[j] < 0) {
      if (kx.size() == 0) kx = prior_cross_used();
      project_candidate(j, prior[j], kx);
    } else {
      var_[j] = 0.0;
    }
  }
  negatives_total_ += negatives_;
  mean_ok_ = var_ok_ = true;
}

void GaussianProcess::project_candidate(int j, double prior_var, const MatrixXd& kx) {
  const int t = n_points();
  MatrixXd m(t + 1, t + 1);
  for (int q = 0; q < t; ++q) m.col(q).head(t) = kx.col(points_[q]);
  m.topLeftCorner(t, t) = 0.5 * (m.topLeftCorner(t, t) + m.topLeftCorner(t, t).transpose()).eval();
  m.col(t).head(t) = kx.col(j);
  m.row(t).head(t) = kx.col(j).transpose();
  m(t, t) = prior_var;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(m);
  MatrixXd psd =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  psd = 0.5 * (psd + psd.transpose());
  MatrixXd a = psd.topLeftCorner(t, t);
  a.diagonal() += noise_;
  double jitter = 0;
  const MatrixXd l = cholesky_with_jitter(a, &jitter, "projected kernel matrix");
  const VectorXd b = l.triangularView<Eigen::Lower>().solve(VectorXd(psd.col(t).head(t)));
  const VectorXd w = l.triangularView<Eigen::Lower>().solve(y_);
  mean_[j] = b.dot(w);
  var_[j] = std::max(psd(t, t) - b.squaredNorm(), 0.0);
}

const MatrixXd& GaussianProcess::whitened_cross() {
  ensure_factor();
  return V_;
}

MatrixXd GaussianProcess::cross_covariance() {
  ensure_factor();
  const int t = n_points();
  MatrixXd kx = prior_cross_used();
  MatrixXd vp(t, t);
  for (int q = 0; q < t; ++q) vp.col(q) = V_.col(points_[q]);
  return kx - vp.transpose() * V_;
}

double GaussianProcess::log_marginal_likelihood() {
  ensure_weights();
  const int t = n_points();
  if (t == 0) return 0.0;
  return -0.5 * w_.squaredNorm() - L_.diagonal().array().log().sum() - 0.5 * t * std::log(2 * M_PI);
}

}  // namespace boms::select
