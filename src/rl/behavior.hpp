// Behavior policies: choosing expert and medium checkpoints from a learning
// curve, and loading the committed ones (assets/behavior/TASK-KIND.pt).
#pragma once

#include <string>
#include <vector>

#include "nn/layers.hpp"
#include "rl/online_sac.hpp"

namespace boms::rl {

struct BehaviorChoice {
  EvalPoint expert;  // the best evaluation of the run
  EvalPoint medium;  // before the expert, the evaluation closest to 1/3 of the expert's return
};
// Throws InputError when the curve has fewer than two evaluations.
BehaviorChoice choose_behavior_checkpoints(const std::vector<EvalPoint>& curve, const std::string& where);

// Loads assets/behavior/TASK-KIND.pt (KIND: medium or expert); hidden sizes from its metadata.
nn::TanhGaussianActor load_behavior_actor(const std::string& task, const std::string& kind);
// Loads any actor file saved by Sac::save_actor.
nn::TanhGaussianActor load_actor_file(const std::string& path, int obs_dim, int act_dim);

}  // namespace boms::rl
