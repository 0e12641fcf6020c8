#include "select/hyperparameters.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace boms::select {

using Eigen::MatrixXd;
using Eigen::VectorXd;

double median_distance(const MatrixXd& rows, const std::vector<int>& points) {
  std::vector<double> v;
  for (int p = 0; p < rows.rows(); ++p)
    for (int j = 0; j < rows.cols(); ++j)
      if (j != points[p] && rows(p, j) > 0) v.push_back(rows(p, j));
  if (v.empty()) return 1.0;
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double LogNormalPrior::log_density(double x) const {
  double z = (std::log(x) - std::log(center)) / scale;
  return -0.5 * z * z;
}

double log_marginal_likelihood(const Kernel& k, const MatrixXd& d, const VectorXd& y, const VectorXd& noise,
                               const MatrixXd* extra) {
  MatrixXd kk = k.apply(d);
  if (extra) kk += *extra;
  kk.diagonal() += noise;
  Eigen::LLT<MatrixXd> llt(kk);
  if (llt.info() != Eigen::Success) return -INFINITY;
  MatrixXd l = llt.matrixL();
  if ((l.diagonal().array() <= 0).any()) return -INFINITY;
  VectorXd w = l.triangularView<Eigen::Lower>().solve(y);
  return -0.5 * w.squaredNorm() - l.diagonal().array().log().sum() - 0.5 * y.size() * std::log(2 * M_PI);
}

VectorXd nelder_mead_max(const std::function<double(const VectorXd&)>& f, VectorXd x0, double step,
                         int max_evals, int* evals_used) {
  const int n = static_cast<int>(x0.size());
  std::vector<VectorXd> s(n + 1, x0);
  std::vector<double> fv(n + 1);
  for (int i = 0; i < n; ++i) s[i + 1][i] += step;
  int evals = 0;
  auto eval = [&](const VectorXd& x) {
    ++evals;
    double v = f(x);
    return std::isfinite(v) ? v : -1e300;
  };
  for (int i = 0; i <= n; ++i) fv[i] = eval(s[i]);
  while (evals < max_evals) {
    std::vector<int> idx(n + 1);
    for (int i = 0; i <= n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return fv[a] > fv[b]; });  // best first
    std::vector<VectorXd> s2;
    std::vector<double> f2;
    for (int i : idx) {
      s2.push_back(s[i]);
      f2.push_back(fv[i]);
    }
    s = s2;
    fv = f2;
    if (std::abs(fv[0] - fv[n]) < 1e-10 * (1 + std::abs(fv[0])) && (s[0] - s[n]).norm() < 1e-8) break;
    VectorXd c = VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) c += s[i];
    c /= n;
    VectorXd xr = c + (c - s[n]);
    double fr = eval(xr);
    if (fr > fv[0]) {
      VectorXd xe = c + 2.0 * (c - s[n]);
      double fe = eval(xe);
      if (fe > fr) {
        s[n] = xe;
        fv[n] = fe;
      } else {
        s[n] = xr;
        fv[n] = fr;
      }
    } else if (fr > fv[n - 1]) {
      s[n] = xr;
      fv[n] = fr;
    } else {
      VectorXd xc = fr > fv[n] ? VectorXd(c + 0.5 * (xr - c)) : VectorXd(c + 0.5 * (s[n] - c));
      double fc = eval(xc);
      if (fc > std::max(fr, fv[n])) {
        s[n] = xc;
        fv[n] = fc;
      } else {
        for (int i = 1; i <= n; ++i) {
          s[i] = s[0] + 0.5 * (s[i] - s[0]);
          fv[i] = eval(s[i]);
        }
      }
    }
  }
  int b = static_cast<int>(std::max_element(fv.begin(), fv.end()) - fv.begin());
  if (evals_used) *evals_used = evals;
  return s[b];
}

FitResult fit_hyperparameters(const Kernel& start, double start_noise, const MatrixXd& d, const VectorXd& y,
                              const VectorXd& known, const FitOptions& opt, core::Rng& rng,
                              const MatrixXd* extra) {
  const int dim = opt.fit_noise ? 3 : 2;
  auto unpack = [&](const VectorXd& x, Kernel& k, double& noise) {
    k = start;
    k.lengthscale = std::exp(x[0]);
    k.outputscale = std::exp(x[1]);
    noise = opt.fit_noise ? std::exp(x[2]) : 0.0;
  };
  auto objective = [&](const VectorXd& x) {
    if ((x.array().abs() > 30).any()) return -1e300;
    Kernel k;
    double noise;
    unpack(x, k, noise);
    double v = log_marginal_likelihood(k, d, y, known.array() + noise, extra) +
               opt.lengthscale.log_density(k.lengthscale) + opt.outputscale.log_density(k.outputscale);
    if (opt.fit_noise) v += opt.noise.log_density(noise);
    return v;
  };
  VectorXd x0(dim);
  x0[0] = std::log(start.lengthscale);
  x0[1] = std::log(start.outputscale);
  if (opt.fit_noise) x0[2] = std::log(std::max(start_noise, 1e-6));
  FitResult best;
  best.objective = -INFINITY;
  for (int r = 0; r <= opt.restarts; ++r) {
    VectorXd xs = x0;
    if (r > 0)
      for (int i = 0; i < dim; ++i) xs[i] += rng.normal();
    int used = 0;
    VectorXd x = nelder_mead_max(objective, xs, 0.5, opt.max_evals, &used);
    double v = objective(x);
    best.evaluations += used;
    if (v > best.objective) {
      best.objective = v;
      unpack(x, best.kernel, best.noise);
    }
  }
  if (!std::isfinite(best.objective)) {  // every start failed: keep the starting point
    best.kernel = start;
    best.noise = start_noise;
  }
  return best;
}

}  // namespace boms::select
