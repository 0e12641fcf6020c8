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
#include "envs/task.hpp"
#include "rl/configs.hpp"
#include "rl/mopo.hpp"

namespace boms::rl {

class Rambo {
 public:
  Rambo(const envs::TaskSpec& task, const data::Dataset& dataset, dynamics::ProbabilisticEnsemble model,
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
  const envs::TaskSpec* task_;
  RamboConfig cfg_;
  const data::Dataset& data_;
  dynamics::ProbabilisticEnsemble model_;
  Mopo mopo_;
  std::unique_ptr<torch::optim::Adam> model_opt_;
  torch::Generator gen_;
  RamboAdvStats last_;
};

}  // namespace boms::rl
