// MOPO (Yu et al. 2020): SAC on a learned model with an uncertainty-penalized
// reward r - lambda * max_k ||std_k(s, a)||. Every rollout_freq updates,
// rollout_batch start states from the data are rolled h steps with the
// current policy and stopped by the task's termination function; batches mix
// real_ratio real transitions with model transitions.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/config.hpp"
#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
#include "rl/configs.hpp"
#include "rl/sac.hpp"

namespace boms::rl {

// SAC on the dataset alone (no model): the "Model-free Policy" of the paper's
// distance ablations. `updates` SAC updates on batches of real transitions.
Sac offline_sac(const data::Dataset& dataset, SacConfig cfg, std::int64_t updates, std::uint64_t seed);

// 1 where the task's termination function ends an episode at next_obs [B, od], else 0: [B, 1].
// On the host (read there, whatever the device of next_obs).
torch::Tensor terminal_flags(const envs::TaskSpec& task, const torch::Tensor& next_obs);

struct MopoStats {
  std::int64_t updates = 0;
  double mean_penalty = 0;       // over the last rollout
  double mean_model_reward = 0;  // unpenalized, last rollout
  double rollout_survival = 0;   // fraction of rollout rows not terminated
  double q_mean = 0;  // mean Q(s, a) of the last SAC batch (diagnostic: blow-up = model exploitation)
  double q_std = 0;   // std over the critic ensemble of Q(s, a) on the last SAC batch
  double alpha = 0;   // SAC temperature after the last update
};

// One MOPO rollout: cfg.rollout_batch start states from `real`, cfg.rollout_length
// steps of act_of in `model` (a random elite per row, draws from gen), rows
// stopped by the task's termination; penalized transitions go to `fake`.
// Fills the rollout fields of `stats` (penalty, model reward, survival).
void mopo_rollout(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model, const MopoConfig& cfg,
                  const ReplayBuffer& real, ReplayBuffer& fake,
                  const std::function<torch::Tensor(const torch::Tensor&)>& act_of, torch::Generator& gen,
                  MopoStats& stats);
// One SAC batch of cfg.sac.batch_size rows: cfg.real_ratio of them from `real`,
// the rest from `fake` (all real while fake is empty).
Batch mopo_batch(const MopoConfig& cfg, const ReplayBuffer& real, const ReplayBuffer& fake,
                 torch::Generator& gen);
// InputError unless the dataset has rows and h, lambda and the rollout period are resolved and valid.
void check_mopo_inputs(const data::Dataset& d, const MopoConfig& cfg);
// The model buffer's capacity: rollout_batch * h * model_retain_epochs rows.
std::int64_t model_buffer_capacity(const MopoConfig& cfg);

class Mopo {
 public:
  // dataset: the qlearning view (timeouts dropped).
  Mopo(const envs::TaskSpec& task, const data::Dataset& dataset, dynamics::ProbabilisticEnsemble model,
       MopoConfig cfg, std::uint64_t seed);
  // Runs all epochs; on_epoch(epoch, stats) after each; before_update(step)
  // before every SAC update (RAMBO's adversarial phases hook in here).
  void train(const std::function<void(int, const MopoStats&)>& on_epoch = {},
             const std::function<void(std::int64_t)>& before_update = {});
  Sac& sac() { return sac_; }
  const MopoStats& stats() const { return stats_; }

 private:
  const envs::TaskSpec* task_;
  MopoConfig cfg_;
  dynamics::ProbabilisticEnsemble model_;
  Sac sac_;
  ReplayBuffer real_, fake_;
  MopoStats stats_;
};

}  // namespace boms::rl
