// A synthetic candidate set for the selection demo and tests: each candidate
// has a hidden embedding z in [0,1]^dim, a smooth true return f(z) (a sum of
// Gaussian bumps scaled to [0, 3000]), Euclidean distances between
// embeddings, and noisy evaluations (episode returns f + N(0, noise^2)).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/rng.hpp"
#include "select/selector.hpp"

namespace boms::select {

struct SyntheticProblem {
  Eigen::MatrixXd embedding;    // N x dim
  Eigen::VectorXd true_return;  // f, N
  Eigen::MatrixXd distances;    // N x N Euclidean
  double episode_noise = 0.0;   // std of one episode return

  static SyntheticProblem make(int n, int dim, double episode_noise, core::Rng& rng);
  int n() const { return static_cast<int>(true_return.size()); }
  double best() const { return true_return.maxCoeff(); }
  double regret(int candidate) const { return best() - true_return[candidate]; }
  Evaluation evaluate(int candidate, int episodes, core::Rng& rng) const;
  // The same distances with the candidates relabelled at random: a valid metric
  // that carries no information about f (the control for the kernel test).
  Eigen::MatrixXd shuffled_distances(core::Rng& rng) const;
};

// Runs T ask/tell iterations; returns the regret of the recommendation after
// each iteration. `distances`: rows handed to the selector on each first tell.
std::vector<double> run_trial(Selector& selector, const SyntheticProblem& problem,
                              const Eigen::MatrixXd& distances, int iterations, int episodes, core::Rng& rng);
// Synchronous batches: each round asks q candidates (Selector::ask_batch),
// evaluates all q, then tells them; the regret of the recommendation after
// each round. q = 1 is run_trial.
std::vector<double> run_batch_trial(Selector& selector, const SyntheticProblem& problem,
                                    const Eigen::MatrixXd& distances, int rounds, int q, int episodes,
                                    core::Rng& rng);

}  // namespace boms::select
