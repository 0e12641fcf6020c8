#include "select/acquisition.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.hpp"

namespace boms::select {

using Eigen::MatrixXd;
using Eigen::VectorXd;

AcquisitionType parse_acquisition_type(const std::string& name) {
  if (name == "ucb") return AcquisitionType::ucb;
  if (name == "ucb_constant") return AcquisitionType::ucb_constant;
  if (name == "noisy_ei") return AcquisitionType::noisy_ei;
  if (name == "thompson") return AcquisitionType::thompson;
  throw InputError("acquisition", "one of ucb, ucb_constant, noisy_ei, thompson", "'" + name + "'");
}

std::string to_string(AcquisitionType t) {
  switch (t) {
    case AcquisitionType::ucb:
      return "ucb";
    case AcquisitionType::ucb_constant:
      return "ucb_constant";
    case AcquisitionType::noisy_ei:
      return "noisy_ei";
    case AcquisitionType::thompson:
      return "thompson";
  }
  return "?";
}

double ucb_beta(int n_candidates, int t, double delta) {
  require(
      n_candidates > 0 && t >= 1 && delta > 0 && delta < 1, "ucb_beta", "N > 0, t >= 1 and 0 < delta < 1",
      "N=" + std::to_string(n_candidates) + " t=" + std::to_string(t) + " delta=" + std::to_string(delta));
  return 2.0 * std::log(n_candidates * double(t) * t * M_PI * M_PI / (6.0 * delta));
}

VectorXd ucb_scores(const VectorXd& mean, const VectorXd& var, double sqrt_beta) {
  return mean + sqrt_beta * var.cwiseMax(0.0).cwiseSqrt();
}

double expected_improvement(double m, double v, double best) {
  double s = std::sqrt(std::max(v, 0.0));
  double imp = m - best;
  if (s < 1e-12) return std::max(imp, 0.0);
  double z = imp / s;
  double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
  double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
  return imp * cdf + s * pdf;
}

VectorXd sample_mvn(const VectorXd& mean, const MatrixXd& cov, core::Rng& rng) {
  const int n = static_cast<int>(mean.size());
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (cov + cov.transpose()));
  VectorXd z(n);
  for (int i = 0; i < n; ++i) z[i] = rng.normal();
  VectorXd root = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return mean + es.eigenvectors() * (root.asDiagonal() * z);
}

VectorXd noisy_ei_scores(GaussianProcess& gp, int samples, core::Rng& rng) {
  const int n = gp.n_candidates(), t = gp.n_points();
  require(samples > 0, "noisy_ei samples", "> 0", std::to_string(samples));
  const VectorXd& mu = gp.mean();
  const VectorXd& var = gp.variance();
  if (t == 0) {
    VectorXd s(n);
    for (int j = 0; j < n; ++j) s[j] = expected_improvement(mu[j], var[j], 0.0);
    return s;
  }
  MatrixXd c = gp.cross_covariance();  // t x N posterior cov(points, j)
  MatrixXd spp(t, t);
  VectorXd mp(t);
  for (int q = 0; q < t; ++q) {
    spp.col(q) = c.col(gp.points()[q]);
    mp[q] = mu[gp.points()[q]];
  }
  spp = 0.5 * (spp + spp.transpose());
  // Conditioning f_j on f_points: A = S_pp^+ C (t x N), pseudo-inverse through eigh
  // because the points' posterior covariance is near-singular when noise is tiny.
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(spp);
  VectorXd ev = es.eigenvalues();
  double cut = 1e-10 * std::max(ev.maxCoeff(), 1e-300);
  VectorXd inv = ev.unaryExpr([cut](double x) { return x > cut ? 1.0 / x : 0.0; });
  MatrixXd a = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * c;
  VectorXd cond_var = (var.array() - (c.array() * a.array()).colwise().sum().transpose()).max(0.0);
  VectorXd total = VectorXd::Zero(n);
  for (int s = 0; s < samples; ++s) {
    VectorXd fp = sample_mvn(mp, spp, rng);
    double best = fp.maxCoeff();
    VectorXd cm = mu + a.transpose() * (fp - mp);
    for (int j = 0; j < n; ++j) total[j] += expected_improvement(cm[j], cond_var[j], best);
  }
  return total / samples;
}

MatrixXd posterior_covariance_full(GaussianProcess& gp, const MatrixXd& d) {
  const int n = gp.n_candidates();
  require(d.rows() == n && d.cols() == n, "full distance matrix", std::to_string(n) + "x" + std::to_string(n),
          std::to_string(d.rows()) + "x" + std::to_string(d.cols()));
  MatrixXd sym = 0.5 * (d + d.transpose());
  sym.diagonal().setZero();
  MatrixXd k = gp.prior_covariance(sym);
  if (gp.n_points() == 0) return k;
  const MatrixXd& v = gp.whitened_cross();
  return k - v.transpose() * v;
}

VectorXd thompson_sample(GaussianProcess& gp, const MatrixXd* full, core::Rng& rng) {
  const VectorXd& mu = gp.mean();
  if (full) return sample_mvn(mu, posterior_covariance_full(gp, *full), rng);
  const VectorXd& var = gp.variance();
  VectorXd f(mu.size());
  for (int j = 0; j < mu.size(); ++j) f[j] = mu[j] + std::sqrt(var[j]) * rng.normal();
  return f;
}

int argmax(const VectorXd& scores, core::Rng& rng, const std::vector<bool>& allowed) {
  int best = -1;
  double bv = -INFINITY;
  for (int j = 0; j < scores.size(); ++j) {
    if (!allowed.empty() && !allowed[j]) continue;
    if (best < 0 || scores[j] > bv) {
      best = j;
      bv = scores[j];
    }
  }
  if (best < 0) throw InputError("argmax", "at least one allowed candidate", "none");
  double tol = 1e-12 * std::max(1.0, std::abs(bv));
  std::vector<int> ties;
  for (int j = 0; j < scores.size(); ++j)
    if ((allowed.empty() || allowed[j]) && scores[j] >= bv - tol) ties.push_back(j);
  return ties.size() == 1 ? ties[0] : ties[rng.integer(0, static_cast<int>(ties.size()) - 1)];
}

VectorXd acquisition_scores(const AcquisitionConfig& cfg, GaussianProcess& gp, int iteration,
                            const MatrixXd* full, core::Rng& rng) {
  switch (cfg.type) {
    case AcquisitionType::ucb: {
      double beta = cfg.beta_scale * ucb_beta(gp.n_candidates(), iteration, cfg.delta);
      return ucb_scores(gp.mean(), gp.variance(), std::sqrt(std::max(beta, 0.0)));
    }
    case AcquisitionType::ucb_constant:
      return ucb_scores(gp.mean(), gp.variance(), cfg.ucb_coef);
    case AcquisitionType::noisy_ei:
      return noisy_ei_scores(gp, cfg.nei_samples, rng);
    case AcquisitionType::thompson:
      return thompson_sample(gp, full, rng);
  }
  return {};
}

}  // namespace boms::select
