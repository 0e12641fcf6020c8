// MOPO's probabilistic dynamics ensemble: K Gaussian MLPs trained together
// (one batched matmul per layer for all members), each on its own bootstrap
// of the training split. Inputs [obs, act] are standardized; targets are
// [next_obs - obs, reward] (reward last, as OfflineRL-Kit).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "data/dataset.hpp"
#include "dynamics/ensemble_config.hpp"
#include "nn/layers.hpp"

namespace boms::dynamics {

struct ProbabilisticEnsembleImpl : torch::nn::Module {
  ProbabilisticEnsembleImpl(int obs_dim, int act_dim, const EnsembleConfig& cfg);

  // Raw network: standardized inputs [K, B, in] or [B, in] -> mean, logvar [K, B, out].
  std::pair<torch::Tensor, torch::Tensor> forward(torch::Tensor inputs);
  // obs [B, od], act [B, ad] -> per-member mean and logvar of [delta obs, reward], [K, B, od + 1].
  std::pair<torch::Tensor, torch::Tensor> predict_members(const torch::Tensor& obs, const torch::Tensor& act);
  struct Step {
    torch::Tensor next_obs;  // [B, od]
    torch::Tensor reward;    // [B, 1]
    torch::Tensor penalty;   // [B, 1]: max over members of ||std|| (MOPO's aleatoric uncertainty)
  };
  // One sampled step: a random elite per sample, a Gaussian draw from it.
  Step step(const torch::Tensor& obs, const torch::Tensor& act, torch::Generator& gen,
            bool with_penalty = true);
  // Other uncertainty measures for the penalty (OfflineRL-Kit's uncertainty modes), from all members:
  //   "aleatoric": max_k ||std_k|| (MOPO, the default, as in step());
  //   "aleatoric_obs": the same over the next-state dims only (not the reward's std);
  //   "pairwise_diff": max over member pairs of ||mean_i - mean_j|| of the next-state prediction;
  //   "ensemble_std": sqrt(sum over next-state dims of the variance of the members' means).
  static const std::vector<std::string>& penalty_kinds();  // the names above, in that order
  static std::string penalty_kind_list();                  // "aleatoric, aleatoric_obs, ... or ensemble_std"
  static torch::Tensor penalty_of(const std::string& kind, const torch::Tensor& mean,
                                  const torch::Tensor& std, int obs_dim);
  // Mean prediction of the elites' mean, for tests and deterministic use.
  Step mean_step(const torch::Tensor& obs, const torch::Tensor& act);
  void set_scaler(const torch::Tensor& mean, const torch::Tensor& std);
  torch::Tensor standardize(const torch::Tensor& inputs) const;
  void set_elites(const std::vector<int>& e);
  std::vector<int> elites() const;
  // Weight-decay term 0.5 * sum_l wd_l ||W_l||^2.
  torch::Tensor decay_loss() const;
  void reset(torch::Generator& gen);

  int obs_dim, act_dim, members;
  std::vector<double> weight_decay;
  std::vector<nn::EnsembleLinear> layers;
  torch::Tensor max_logvar, min_logvar;                // [1, 1, out], learned soft bounds
  torch::Tensor scaler_mean, scaler_std, elite_index;  // buffers
};
TORCH_MODULE(ProbabilisticEnsemble);

struct EpochReport {
  int epoch = 0;
  double train_loss = 0;
  std::vector<double> holdout_mse;  // per member, mean prediction
  double elite_holdout_mse = 0;     // mean over the current elites
  bool stop = false;
};

// The stop rule on its own, so it can be tested on scripted losses.
class StopRule {
 public:
  StopRule(int members, double improvement, int patience);
  // Feeds one epoch of per-member holdout losses; true when training should stop.
  bool update(const std::vector<double>& losses);
  int epochs_since_improvement() const { return since_; }
  const std::vector<double>& best() const { return best_; }
  // Puts back a state read from a training checkpoint (best per member, epochs since improvement).
  void restore(const std::vector<double>& best, int since);

 private:
  std::vector<double> best_;
  double improvement_;
  int patience_, since_ = 0;
};

// Members with the lowest holdout MSE, best first.
std::vector<int> choose_elites(const std::vector<double>& holdout_mse, int elites);

// Trains an ensemble on a dataset (D4RL qlearning view). on_epoch is called
// after each epoch with the model in its post-epoch state (to save candidates).
// With a non-empty state_file, the whole training state (weights, Adam
// moments, the generator, the stop rule) is checkpointed after each epoch's
// on_epoch: STATE_FILE (JSON: the epoch, the seed, the data size) names the
// files STATE_FILE.E.{model,adam,state} of epoch E. A later call with the
// same file, data, config and seed skips the finished epochs and continues
// exactly as the uninterrupted run would; a state written for another seed,
// data size or ensemble shape is refused with an InputError.
ProbabilisticEnsemble train_ensemble(
    const data::Dataset& d, const EnsembleConfig& cfg, std::uint64_t seed,
    const std::function<void(const EpochReport&, ProbabilisticEnsemble&)>& on_epoch,
    const std::string& state_file = "");
// The last epoch checkpointed in state_file (0 when there is none).
int checkpointed_epoch(const std::string& state_file);
// Deletes state_file and the epoch files it names (after training finished).
void remove_training_state(const std::string& state_file);

// Inputs/targets of a dataset as tensors.
struct TrainingArrays {
  torch::Tensor inputs, targets;  // [N, od + ad], [N, od + 1]
};
TrainingArrays training_arrays(const data::Dataset& d);

}  // namespace boms::dynamics
