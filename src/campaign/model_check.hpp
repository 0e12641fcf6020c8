// How well a dynamics model knows the states a policy visits: the policy is
// run in the real environment and the model's elite-mean prediction is
// compared with every real transition (one step), and with every real
// h-step window (open loop, the real actions replayed in the model). This is
// the question behind MOPO's failures ("does the model predict the falls the
// policy causes?") and behind BOMS's kernel (model error under a policy).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "dynamics/manifest.hpp"
#include "envs/task.hpp"
#include "nn/fwd.hpp"

namespace boms::campaign {

struct ModelCheck {
  int episodes = 0, horizon = 0;
  std::int64_t transitions = 0;  // real transitions of the policy
  double mean_return = 0, mean_length = 0;
  // Per output (delta obs dims, then reward): RMSE of the mean prediction
  // on the policy's transitions and on a sample of dataset transitions.
  std::vector<double> rmse_policy, rmse_data;
  double penalty_policy = 0, penalty_data = 0;  // mean MOPO penalty (max_k ||std_k||)
  double penalty_obs_policy = 0,
         penalty_obs_data = 0;               // the same over the next-state dims only (aleatoric_obs)
  double reward_real = 0, reward_model = 0;  // mean per step on the policy's transitions
  // One step: real terminal transitions, and how many of them the model's
  // predicted next state also flags; model flags on real non-terminal ones.
  std::int64_t real_terminals = 0, caught_terminals = 0, false_terminals = 0;
  // h steps open loop from each real state: windows in which the real episode
  // terminates, and how many of them the model's rollout terminates too.
  std::int64_t windows = 0, windows_real_fall = 0, windows_model_fall = 0, windows_model_fall_no_real = 0;
  // Closed loop: each episode replayed from its first state inside the model
  // (mean prediction, the policy's deterministic actions) until the
  // termination function fires or the real length + 100 steps (or the time
  // limit) is reached; the model's episode lengths and returns next to the real ones.
  std::vector<int> real_lengths, model_lengths;
  std::vector<double> real_returns, model_returns;
  // The policy in the real environment started from dataset states instead
  // of reset states (needs infos/qpos, infos/qvel): steps until termination,
  // capped at `from_data_cap`. Tells a policy that cannot start from rest
  // (rare in the data) from one that cannot keep going.
  int from_data_cap = 300;
  std::vector<int> from_data_lengths;
  std::vector<double> from_data_returns;  // summed real reward over those steps
};

ModelCheck check_model(const envs::TaskSpec& task, dynamics::ProbabilisticEnsemble& model,
                       nn::TanhGaussianActor& actor, const data::Dataset& d, int episodes, int horizon,
                       std::uint64_t seed);
// The same for candidate `index` of a set and the actor saved in `policy_file`.
ModelCheck check_candidate_policy(const dynamics::CandidateSet& set, int index,
                                  const std::string& policy_file, const data::Dataset& d, int episodes,
                                  int horizon, std::uint64_t seed);

}  // namespace boms::campaign
