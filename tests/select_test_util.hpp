// Dense closed-form GP computations that the tests compare against.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "core/rng.hpp"
#include "select/kernel.hpp"

namespace boms::test {

// Random asymmetric distance rows: Euclidean distances of a random embedding
// plus a small positive perturbation, so symmetrization matters.
inline Eigen::MatrixXd random_rows(int n, core::Rng& rng, double asym = 0.05) {
  Eigen::MatrixXd z(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) z(i, k) = rng.uniform();
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      d(i, j) = (z.row(i) - z.row(j)).norm() + (i == j ? 0.0 : asym * rng.uniform());
  return d;
}

// Distance used between points[p] and candidate j, as the GP defines it.
inline double used_distance(const Eigen::MatrixXd& rows, const std::vector<int>& points, int p, int j) {
  int i = points[p];
  if (i == j) return 0.0;
  for (int q : points)
    if (q == j) return 0.5 * (rows(i, j) + rows(j, i));
  return rows(i, j);
}

struct DensePosterior {
  Eigen::VectorXd mean, var;
  Eigen::MatrixXd cov;  // N x N (only meaningful with a full matrix)
};

// mu = K_Nt (K_tt + diag(noise))^{-1} y, var = k(0) - diag(K_Nt (..)^{-1} K_tN),
// cov = K_NN - K_Nt (..)^{-1} K_tN with K_NN from the symmetrized full matrix.
inline DensePosterior dense_posterior(const select::Kernel& k, const Eigen::MatrixXd& rows,
                                      const std::vector<int>& points, const Eigen::VectorXd& y,
                                      const Eigen::VectorXd& noise) {
  const int n = static_cast<int>(rows.rows()), t = static_cast<int>(points.size());
  Eigen::MatrixXd ktn(t, n), ktt(t, t);
  for (int p = 0; p < t; ++p)
    for (int j = 0; j < n; ++j) ktn(p, j) = k(used_distance(rows, points, p, j));
  for (int p = 0; p < t; ++p)
    for (int q = 0; q < t; ++q) ktt(p, q) = ktn(p, points[q]);
  ktt.diagonal() += noise;
  Eigen::MatrixXd inv = ktt.inverse();
  Eigen::MatrixXd sym = 0.5 * (rows + rows.transpose());
  sym.diagonal().setZero();
  DensePosterior d;
  d.mean = ktn.transpose() * inv * y;
  d.cov = k.apply(sym) - ktn.transpose() * inv * ktn;
  d.var = Eigen::VectorXd(n);
  for (int j = 0; j < n; ++j) d.var[j] = std::max(0.0, k(0.0) - ktn.col(j).dot(inv * ktn.col(j)));
  return d;
}

}  // namespace boms::test
