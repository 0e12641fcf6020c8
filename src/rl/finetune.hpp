// The "finetune" candidate policy: a base trained once per candidate set on
// the real data, then, per candidate, U updates of MOPO's penalized SAC on
// that candidate's model starting from the base's networks. With shared seeds
// every candidate's fine-tune draws the same minibatches, rollout starts and
// action noise, so candidates' policies differ through their models and
// start from the same competent policy (the issue MOPO from scratch has on
// small budgets: a policy's SAC seed outweighs its model).
#pragma once

#include <cstdint>
#include <string>

#include "data/dataset.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
#include "rl/configs.hpp"
#include "rl/mopo.hpp"
#include "rl/sac.hpp"

namespace boms::rl {

struct FinetuneBaseReport {
  std::int64_t rows = 0;
  double bc_loss = 0;      // last epoch's mean -log pi(a | s)
  double critic_loss = 0;  // last base update's
  double q_mean = 0;       // mean Q of the base actor's actions on the last batch
  double alpha = 0;        // the base's temperature
};

// ConfigError unless the settings are usable (base name, counts, ratio);
// `where` prefixes the key names.
void check_finetune_config(const FinetuneConfig& c, const std::string& where = "finetune.");

// The base (cfg.base) on the real data `dataset` (Q-learning view), seeded by
// `seed`; its whole SAC state (networks, optimizers, temperature) as a Sac.
Sac train_finetune_base(const data::Dataset& dataset, const FinetuneConfig& cfg, std::uint64_t seed,
                        FinetuneBaseReport* report = nullptr);

// One candidate's fine-tune: the base's SAC state read from base_dir
// (Sac::save_checkpoint's layout), its random stream replaced by `seed`, then
// cfg.updates penalized SAC updates with rollouts in `model` (MOPO's batches:
// real_ratio real rows, the rest model rows). updates = 0 returns the base's
// actor unchanged. stats (optional) gets the last rollout's numbers.
Sac finetune_from_base(const envs::TaskSpec& task, const data::Dataset& dataset,
                       dynamics::ProbabilisticEnsemble model, const FinetuneConfig& cfg,
                       const std::string& base_dir, std::uint64_t seed, MopoStats* stats = nullptr);

}  // namespace boms::rl
