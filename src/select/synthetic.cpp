#include "select/synthetic.hpp"

#include <cmath>

namespace boms::select {

using Eigen::MatrixXd;
using Eigen::VectorXd;

SyntheticProblem SyntheticProblem::make(int n, int dim, double noise, core::Rng& rng) {
  SyntheticProblem p;
  p.episode_noise = noise;
  p.embedding.resize(n, dim);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < dim; ++k) p.embedding(i, k) = rng.uniform();
  const int bumps = 4;
  MatrixXd centers(bumps, dim);
  VectorXd height(bumps);
  for (int b = 0; b < bumps; ++b) {
    for (int k = 0; k < dim; ++k) centers(b, k) = rng.uniform();
    height[b] = rng.uniform(0.3, 1.0);
  }
  const double width = 0.25;
  VectorXd f(n);
  for (int i = 0; i < n; ++i) {
    double v = 0;
    for (int b = 0; b < bumps; ++b)
      v += height[b] * std::exp(-(p.embedding.row(i) - centers.row(b)).squaredNorm() / (2 * width * width));
    f[i] = v;
  }
  double lo = f.minCoeff(), hi = f.maxCoeff();
  p.true_return = ((f.array() - lo) / std::max(hi - lo, 1e-12) * 3000.0).matrix();
  p.distances.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p.distances(i, j) = (p.embedding.row(i) - p.embedding.row(j)).norm();
  return p;
}

Evaluation SyntheticProblem::evaluate(int c, int episodes, core::Rng& rng) const {
  std::vector<double> r(episodes);
  for (double& x : r) x = true_return[c] + episode_noise * rng.normal();
  return Evaluation::from_returns(r);
}

MatrixXd SyntheticProblem::shuffled_distances(core::Rng& rng) const {
  const int N = n();
  std::vector<int> perm = rng.permutation(N);
  MatrixXd d(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) d(i, j) = distances(perm[i], perm[j]);
  return d;
}

std::vector<double> run_trial(Selector& sel, const SyntheticProblem& p, const MatrixXd& d, int iterations,
                              int episodes, core::Rng& rng) {
  std::vector<double> regret;
  for (int t = 0; t < iterations; ++t) {
    int c = sel.ask();
    Evaluation e = p.evaluate(c, episodes, rng);
    VectorXd row = d.row(c).transpose();
    sel.tell(c, e, sel.needs_row(c) ? &row : nullptr);
    regret.push_back(p.regret(sel.recommend().candidate));
  }
  return regret;
}

std::vector<double> run_batch_trial(Selector& sel, const SyntheticProblem& p, const MatrixXd& d, int rounds,
                                    int q, int episodes, core::Rng& rng) {
  if (q == 1) return run_trial(sel, p, d, rounds, episodes, rng);
  std::vector<double> regret;
  for (int t = 0; t < rounds; ++t) {
    const std::vector<int> batch = sel.ask_batch(q);
    std::vector<Evaluation> results;
    for (int c : batch) results.push_back(p.evaluate(c, episodes, rng));  // "in parallel"
    for (std::size_t k = 0; k < batch.size(); ++k) {
      VectorXd row = d.row(batch[k]).transpose();
      sel.tell(batch[k], results[k], sel.needs_row(batch[k]) ? &row : nullptr);
    }
    regret.push_back(p.regret(sel.recommend().candidate));
  }
  return regret;
}

}  // namespace boms::select
