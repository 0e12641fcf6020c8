// RAMBO (Rigter et al. 2022): robust adversarial model-based offline RL. The
// policy is trained as in MOPO (no penalty, real_ratio 0.5), and every
// adv_every policy updates the dynamics model takes adv_steps gradient steps
// that lower the likelihood of transitions with high advantage under the
// current policy (adversarial term) while staying accurate on real data
// (supervised Gaussian NLL). The models saved along the way are candidates
// for BOMS (the paper's Table 4), each with the RAMBO policy of its epoch.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/config.hpp"
#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "rl/mopo.hpp"

namespace boms::rl {

struct RamboConfig {
  MopoConfig policy;           // SAC and rollouts (penalty_coef ignored: 0)
  int bc_epochs = 50;          // behavior-cloning pretraining of the actor
  double bc_lr = 1e-4;
  int bc_batch = 256;
  int adv_every = 1000;        // policy updates between adversarial model phases
  int adv_steps = 1000;        // model gradient steps per phase
  int adv_batch = 256;
  double adv_lr = 3e-4;
  double adv_weight = -1;      // < 0: the task/kind default (rambo_adv_weight)
  double logvar_coef = 0.001;  // weight of the learned log-variance bounds in the supervised loss
};
RamboConfig rambo_config_from_toml(const core::Config& t, RamboConfig base = {});
// RAMBO's policy defaults (real_ratio 0.5, rollouts every 250 updates, h = 5; 2 on walker2d-medium-expert).
RamboConfig rambo_defaults(const std::string& task, const std::string& kind);
// The spec's adversarial weight: 3e-4 for halfcheetah medium/medium-replay,
// hopper medium/medium-replay, walker2d medium-expert; 0 elsewhere.
double rambo_adv_weight(const std::string& task, const std::string& kind);

struct RamboAdvStats {
  double adv_loss = 0;        // adv_weight * mean(log p * normalized advantage), last step
  double sl_loss = 0;         // supervised NLL on real data, last step
  double weighted_logp = 0;   // mean(log p * normalized advantage), first step of the phase
  double weighted_logp_end = 0;  // the same after the phase (on the same batch)
};

class Rambo {
 public:
  Rambo(const std::string& task, const data::Dataset& dataset, dynamics::ProbabilisticEnsemble model,
        RamboConfig cfg, std::uint64_t seed);
  // Behavior cloning of the actor: maximizes log pi(a | s) on the dataset. Returns the last epoch's loss.
  double pretrain_bc();
  // One adversarial phase of cfg.adv_steps model updates.
  RamboAdvStats adversarial_phase();
  // BC, then policy training with adversarial phases; on_epoch after each epoch.
  void train(const std::function<void(int, const MopoStats&, const RamboAdvStats&)>& on_epoch = {});
  Sac& sac() { return mopo_.sac(); }
  dynamics::ProbabilisticEnsemble& model() { return model_; }

 private:
  std::string task_;
  RamboConfig cfg_;
  const data::Dataset& data_;
  dynamics::ProbabilisticEnsemble model_;
  Mopo mopo_;
  std::unique_ptr<torch::optim::Adam> model_opt_;
  torch::Generator gen_;
  RamboAdvStats last_;
};

}  // namespace boms::rl
