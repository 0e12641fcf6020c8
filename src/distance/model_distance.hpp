// Model-induced distances (the paper's eq. (distance)):
//   d(M_t, M) = mean over states s of ||s1' - s2'|| + alpha |r_t(s, a) - r(s, a)|,
// s from the offline data, a ~ pi_t(s), s1' ~ M_t(s, a), s2' ~ M(s, a).
// One-step samples use common random numbers: every model draws its elite
// from the same uniform number and its Gaussian sample from the same normal
// numbers, so d(M, M) = 0 exactly and differences come from the models alone.
#pragma once

#include <torch/torch.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "distance/config.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
#include "nn/layers.hpp"

namespace boms::distance {

// pi_t's actions [S, ad] at states [S, od] whose previous actions are `prev`
// [S, ad] (undefined: not known, as at an episode's first state). A planner's
// prior b(s, a_prev) reads them (rl::Policy::act_states); an actor ignores them.
using ActionsOf = std::function<torch::Tensor(const torch::Tensor& states, const torch::Tensor& prev)>;

// All candidates' networks stacked into one ensemble of N * K members, so a
// distance row is a few batched passes instead of N separate ones.
class StackedModels {
 public:
  explicit StackedModels(const std::vector<dynamics::ProbabilisticEnsemble>& models);
  int size() const { return n_; }
  int members() const { return k_; }
  // Predictions of models [first, first + count) at (obs, act) [S, od], [S, ad]:
  // mean and logvar [count, K, S, od + 1].
  std::pair<torch::Tensor, torch::Tensor> predict(int first, int count, const torch::Tensor& obs,
                                                  const torch::Tensor& act) const;
  const torch::Tensor& elites() const { return elites_; }  // [N, E]

 private:
  int n_, k_, od_, ad_;
  std::vector<torch::Tensor> w_, b_;  // per layer [N*K, in, out], [N*K, 1, out]
  torch::Tensor max_lv_, min_lv_;     // [N, 1, 1, out]
  torch::Tensor mean_, std_;          // [N, 1, in]
  torch::Tensor elites_;              // [N, E]
};

// Shared random numbers for one row: u [S] uniform (elite choice), eps [S, od + 1].
struct CommonNoise {
  torch::Tensor u, eps;
  static CommonNoise draw(int states, int out_dim, torch::Generator& gen);
};

// One sampled step of models [first, first+count) with common noise:
// next obs [count, S, od] and reward [count, S].
std::pair<torch::Tensor, torch::Tensor> sample_step(const StackedModels& m, int first, int count,
                                                    const torch::Tensor& obs, const torch::Tensor& act,
                                                    const CommonNoise& noise);

// The row d(M_selected, M_j) for all j. `actions_of` maps states to pi_t's
// actions; `prev` [S, ad] holds the states' previous actions (the data's;
// undefined: not known). Over a multi-step rollout each model's previous
// action is the one pi_t took at its step before.
Eigen::VectorXd distance_row(const StackedModels& models, int selected, const torch::Tensor& states,
                             const ActionsOf& actions_of, const DistanceConfig& cfg, std::uint64_t seed,
                             const torch::Tensor& prev = {});

// The whole N x N matrix under one policy: entry (j, k) is d(M_j, M_k) on the
// states with pi_t's actions, one-step (cfg.rollout_length must be 1), with
// the same common noise as distance_row for that seed, so row `i` of it is
// distance_row(i) (to float round-off) and the diagonal is 0. It needs no
// more model predictions than one row: N samples, then every pair of them.
// The authors' code computes this matrix under the first pick's policy.
Eigen::MatrixXd distance_matrix(const StackedModels& models, const torch::Tensor& states,
                                const ActionsOf& actions_of, const DistanceConfig& cfg, std::uint64_t seed,
                                const torch::Tensor& prev = {});

// The same distance between two single models, without stacking (reference
// for tests and for callers with only two models).
double pair_distance(dynamics::ProbabilisticEnsemble a, dynamics::ProbabilisticEnsemble b,
                     const torch::Tensor& states, const ActionsOf& actions_of, const DistanceConfig& cfg,
                     std::uint64_t seed, const torch::Tensor& prev = {});

// Weight/bias distance (the paper's "Weight Bias" ablation): L2 norm of the
// difference of all flattened parameters.
double weight_distance(const dynamics::ProbabilisticEnsemble& a, const dynamics::ProbabilisticEnsemble& b);

// Actions from an actor: stochastic draws (pi_t(s), the paper) with a fixed generator.
ActionsOf actor_actions(nn::TanhGaussianActor actor, std::uint64_t seed);
// Uniform random actions in [-1, 1] (the "Exploratory Policy" ablation).
ActionsOf uniform_actions(int act_dim, std::uint64_t seed);

// States visited by starts.size(0) trajectories of up to `steps` steps in model
// m (sampled steps, a random elite per row) under actions_of, each trajectory
// stopped by the task's termination: the "10 trajectories x 100 steps" of the
// paper's fixed-policy ablations. Returns [<= trajectories * steps, od].
// start_prev: the starts' previous actions (undefined: not known);
// visited_prev, when given, receives each returned state's previous action.
torch::Tensor rollout_states(const dynamics::ProbabilisticEnsemble& m, const torch::Tensor& starts,
                             const ActionsOf& actions_of, int steps, const envs::TaskSpec& task,
                             std::uint64_t seed, const torch::Tensor& start_prev = {},
                             torch::Tensor* visited_prev = nullptr);

// The full N x N matrix under one fixed policy (Model-based / Model-free /
// Exploratory Policy ablations): row i compares every model with M_i on the
// states of rollouts in M_i under that policy.
Eigen::MatrixXd fixed_policy_matrix(const std::vector<dynamics::ProbabilisticEnsemble>& models,
                                    const StackedModels& stacked, const torch::Tensor& starts,
                                    const ActionsOf& actions_of, int steps, const envs::TaskSpec& task,
                                    const DistanceConfig& cfg, std::uint64_t seed,
                                    const torch::Tensor& start_prev = {});

// The smallest eigenvalue of the RBF kernel matrix exp(-D^2 / 2 l^2) of a
// distance matrix, symmetrized as (D + D^T) / 2 (negative = not PSD).
double min_kernel_eigenvalue(const Eigen::MatrixXd& distances, double lengthscale);

}  // namespace boms::distance
