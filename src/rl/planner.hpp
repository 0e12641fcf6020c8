// Model-predictive control in a candidate's model (MBOP, Argenson &
// Dulac-Arnold 2021; MOPP, Zhan et al. 2022): the candidate's policy is not a
// network trained on its model but a planner that plans in it at every step,
// so its return follows its model by construction.
//
// Trained once on the data, shared by every candidate (PlannerPrior):
// - a behavior-cloning prior b(s, a_prev), as MBOP conditions on the state and
//   the previous action;
// - a value V(s) of the truncated discounted return over `value_horizon`
//   steps of the data (model-free, as MBOP's f_R).
// Per candidate (MppiPlanner): at each step, `population` trajectories of
// `horizon` steps in the candidate's ensemble. Each trajectory keeps one elite
// member (round robin, MBOP), its steps are that member's mean prediction,
// its actions are tanh(prior logit + Gaussian noise of std sigma), so a noisy
// action stays in (-1, 1) without clipping (clipping would pull the mean of a
// saturated action inwards), mixed with the previous plan shifted by one
// step (beta); it is scored by
//     sum_t (r_t - penalty * ||std_t||) + V(s_H),
// cut at the task's termination (no reward or value after a predicted fall),
// where ||std_t|| is the member's aleatoric uncertainty (MOPO's penalty for
// one member). The plan is the softmax(kappa * score)-weighted mean of the
// trajectories' actions (MPPI); its first action is executed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
#include "nn/layers.hpp"
#include "rl/configs.hpp"
#include "rl/policy.hpp"

namespace boms::rl {

struct PlannerPriorImpl : torch::nn::Module {
  PlannerPriorImpl(int obs_dim, int act_dim, std::vector<int> hidden);
  // Prior actions in (-1, 1) for observations [B, od] and previous actions
  // [B, ad]: tanh of prior_logit, the pre-squash output the planner's noise is added to.
  torch::Tensor prior_action(const torch::Tensor& obs, const torch::Tensor& prev_action);
  torch::Tensor prior_logit(const torch::Tensor& obs, const torch::Tensor& prev_action);
  // V(s) in reward units, [B].
  torch::Tensor value(const torch::Tensor& obs);
  int obs_dim, act_dim;
  std::vector<int> hidden;
  nn::Mlp bc{nullptr}, v{nullptr};
  torch::Tensor obs_mean, obs_std, value_scale;  // buffers
};
TORCH_MODULE(PlannerPrior);

struct PlannerPriorReport {
  double bc_loss = 0, value_loss = 0;  // final minibatch MSE (value: in units of value_scale^2)
  double value_scale = 1;
  std::int64_t rows = 0;
  std::int64_t bc_rows = 0;  // the rows the prior's behavior cloning drew from (prior_top)
};

// Rows whose previous row continues the same episode (next_obs[t-1] == obs[t]),
// and the truncated discounted returns sum_{k < h} gamma^k r_{t+k} within each
// episode (cut at terminals and at episode boundaries).
std::vector<char> continues_previous(const data::Dataset& d);
// Each row's previous action within its episode, clipped to [-1, 1] (what the
// prior is trained on; zeros at an episode's first row): [N, ad] on the device.
torch::Tensor previous_actions(const data::Dataset& d);
std::vector<double> truncated_returns(const data::Dataset& d, int horizon, double gamma);
// The rows of the best ceil(fraction x episodes) episodes by undiscounted return
// (episodes as continues_previous splits them; the last may be cut by the
// file's end), in row order; fraction in (0, 1], 1: every row.
std::vector<std::int64_t> top_episode_rows(const data::Dataset& d, double fraction);

// Trains the prior and the value on the dataset (its Q-learning view).
PlannerPrior train_planner_prior(const data::Dataset& d, const PlannerConfig& cfg, std::uint64_t seed,
                                 PlannerPriorReport* report = nullptr);
void save_planner_prior(PlannerPrior& p, const std::string& path, const std::string& settings);
// Loads a prior saved for obs_dim / act_dim; an InputError names a mismatch.
PlannerPrior load_planner_prior(const std::string& path, int obs_dim, int act_dim);

// What a planner plans in: trajectories of E members, M per member, stepped at once.
class PlanningModel {
 public:
  virtual ~PlanningModel() = default;
  virtual int members() const = 0;
  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
  // obs [E, M, od], act [E, M, ad] -> next obs [E, M, od], reward [E, M] and
  // the uncertainty penalized by the planner [E, M].
  virtual void step(const torch::Tensor& obs, const torch::Tensor& act, torch::Tensor& next,
                    torch::Tensor& reward, torch::Tensor& uncertainty) const = 0;
};

// A candidate's ensemble: its elites, each trajectory on one elite's mean
// prediction, uncertainty that elite's ||std|| (MOPO's aleatoric penalty of one member).
class EnsembleModel final : public PlanningModel {
 public:
  explicit EnsembleModel(dynamics::ProbabilisticEnsemble model);
  int members() const override { return static_cast<int>(weights_.size() ? weights_[0].size(0) : 0); }
  int obs_dim() const override { return model_->obs_dim; }
  int act_dim() const override { return model_->act_dim; }
  void step(const torch::Tensor& obs, const torch::Tensor& act, torch::Tensor& next, torch::Tensor& reward,
            torch::Tensor& uncertainty) const override;

 private:
  dynamics::ProbabilisticEnsemble model_;
  std::vector<torch::Tensor> weights_, biases_;  // the elites' layers, [E, in, out] / [E, 1, out]
};

// The true simulator as a planning model (one member, no uncertainty), for
// tasks whose observation is the whole state [qpos, qvel] (inverted_pendulum):
// each row is set into a MuJoCo env and stepped. A reference for tests.
class TrueDynamics final : public PlanningModel {
 public:
  explicit TrueDynamics(const envs::TaskSpec& task);
  ~TrueDynamics() override;
  int members() const override { return 1; }
  int obs_dim() const override { return od_; }
  int act_dim() const override { return ad_; }
  void step(const torch::Tensor& obs, const torch::Tensor& act, torch::Tensor& next, torch::Tensor& reward,
            torch::Tensor& uncertainty) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int od_ = 0, ad_ = 0;
};

// One generator per batch row b, each from stream "row" b of `root`: the
// noise of plan()'s rows (MppiPlanner::noise, campaign/planner_influence.hpp).
std::vector<torch::Generator> row_generators(const core::Rng& root, std::int64_t rows);

// What plan() weighs, for diagnostics (campaign/planner_influence.hpp).
struct PlanDetail {
  torch::Tensor weights;  // [B, population]: each state's softmax weights over its trajectories
  torch::Tensor uniform;  // [B, horizon, ad]: the plan with equal weights (kappa 0), the same draws:
                          // what the prior and the noise give without the model's scores
};

class MppiPlanner final : public Policy {
 public:
  // seed: the planner's noise stream (the candidate's policy seed: shared
  // seeds give every candidate the same noise draws); each reset / act_states
  // seed derives its generator from it.
  MppiPlanner(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble model, PlannerPrior prior,
              PlannerConfig cfg, std::uint64_t seed);
  MppiPlanner(const envs::TaskSpec& task, std::shared_ptr<const PlanningModel> model, PlannerPrior prior,
              PlannerConfig cfg, std::uint64_t seed);
  std::string kind() const override { return "planner"; }
  void reset(int batch, std::uint64_t seed) override;
  // One planning step per row; `deterministic` is ignored: a planner's
  // actions always come from its noise stream (the seed of reset / act_states).
  torch::Tensor act(const torch::Tensor& obs, bool deterministic) override;
  // Plans each state from scratch (no previous plan) with its previous
  // action (zeros where prev_actions is undefined), as act would mid-episode.
  using Policy::act_states;
  torch::Tensor act_states(const torch::Tensor& obs, const torch::Tensor& prev_actions, bool deterministic,
                           std::uint64_t seed) override;
  bool expensive() const override { return true; }
  // The plans [B, horizon, ad] for states [B, od] with previous actions and
  // previous plans (undefined: none). Row b draws its noise from gens[b]
  // alone, so a batch plans exactly as its rows one by one would. `detail`,
  // when given, receives the weights and the equal-weight plan.
  torch::Tensor plan(const torch::Tensor& obs, const torch::Tensor& prev_action,
                     const torch::Tensor& prev_plan, std::vector<torch::Generator>& gens,
                     PlanDetail* detail = nullptr);
  const PlannerConfig& config() const { return cfg_; }
  std::uint64_t seed() const { return seed_; }
  PlannerPrior prior() const { return prior_; }  // shares the module
  // The generators of rows 0..rows-1 of reset(rows, s) / act_states(obs, d, s).
  std::vector<torch::Generator> noise(std::uint64_t s, std::int64_t rows) const;
  int population() const { return per_member_ * elites_; }  // rounded up to a multiple of the elites

 private:
  const envs::TaskSpec* task_;
  std::shared_ptr<const PlanningModel> model_;
  PlannerPrior prior_;
  PlannerConfig cfg_;
  std::uint64_t seed_;
  int elites_ = 0, per_member_ = 0;
  // Episode state of reset / act.
  torch::Tensor prev_action_, prev_plan_;
  std::vector<torch::Generator> gens_;
};

}  // namespace boms::rl
