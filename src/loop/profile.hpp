// A profile: every size and step count of the pipeline, read from
// configs/profiles/<name>.toml (unknown keys are errors).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "distance/config.hpp"
#include "dynamics/ensemble_config.hpp"
#include "envs/task.hpp"
#include "rl/configs.hpp"
#include "select/selector.hpp"

namespace boms::rl {
class PolicyLearner;  // rl/policy_learner.hpp
}

namespace boms::loop {

struct Profile {
  std::string name, source;  // "quick", the file it came from
  std::int64_t data_size = 1000000;
  dynamics::EnsembleConfig dynamics;
  int seeds = 3, keep_last = 50;
  std::string policy_method = "mopo";  // [policy] method: the rl::PolicyLearner of the candidates' policies
  // [policy] seeds = "shared" | "per-candidate" (rl::PolicySeeds; loop::policy_seed).
  rl::PolicySeeds policy_seeds = rl::PolicySeeds::shared;
  rl::MopoConfig mopo;        // rollout_length 0 / penalty_coef < 0: the task/kind default
  rl::PlannerConfig planner;  // [planner]: the MPPI planner of [policy] method = "planner"
  // [finetune]: the base and fine-tune of [policy] method = "finetune"; its
  // SAC networks and rates are [mopo.sac]'s, its rollouts default to [mopo]'s.
  rl::FinetuneConfig finetune;
  rl::FqeConfig fqe;
  distance::DistanceConfig distance;  // [distance]: states, alpha, multistep_states
  int iterations = 20;                // T
  int episodes = 5;                   // K
  // [run] policy_batch: when a run needs many candidates' policies at once (the
  // OPE baseline, the oracle), train this many together as stacked networks
  // (PolicyCache::train_batch_unless_claimed). 1: one at a time.
  int policy_batch = 1;
  // [run] device: where networks train ("cpu", "cuda", "cuda:N"; nn/device.hpp);
  // empty: the CPU. The global --device wins over it.
  std::string device;
  // [run] oracle = true: `boms run` evaluates every candidate too (as
  // `--oracle`), so its report gives each pick's regret (quick: make run).
  bool oracle = false;
  select::BomsConfig select;  // [select] over the paper preset
};

// Finds configs/profiles/<name>.toml ($BOMS_CONFIGS, <exe>/../configs, the source tree).
std::string profile_path(const std::string& name);
// The profiles found by name (the .toml files of the configs folders that
// profile_path searches), sorted: "paper", "quick", "small", "tiny", ...
std::vector<std::string> profile_names();
Profile load_profile(const std::string& name_or_path);
// Fills the task/kind defaults (h, lambda) where the profile leaves them open.
rl::MopoConfig mopo_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind);
// The fine-tune's settings with the task/kind's (h, lambda) where left open.
rl::FinetuneConfig finetune_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind);
// RAMBO's settings: its task/kind defaults (rollouts, real ratio, adversarial
// weight) with the profile's SAC sizes and step counts.
rl::RamboConfig rambo_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind);
// The profile's policy learner ([policy] method) for this task and dataset kind.
std::shared_ptr<const rl::PolicyLearner> learner_for(const Profile& p, const envs::TaskSpec& task,
                                                     const std::string& kind);

}  // namespace boms::loop
