// Behavior policies: training one online, choosing its expert and medium
// checkpoints from the learning curve, and loading the committed ones
// (assets/behavior/TASK-KIND.pt).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "envs/task.hpp"
#include "envs/vec_env.hpp"
#include "nn/fwd.hpp"
#include "rl/configs.hpp"
#include "rl/eval_curve.hpp"

namespace boms::datagen {

using rl::EvalPoint;

// Trains a behavior policy online (rl::OnlineSacTrainer), resuming from
// out_dir's checkpoint; on_step sees every step and each evaluation.
std::vector<EvalPoint> train_behavior(
    const envs::TaskSpec& task, const rl::OnlineSacConfig& cfg, std::uint64_t seed,
    const std::string& out_dir, const std::function<void(std::int64_t step, const EvalPoint* eval)>& on_step);

struct BehaviorChoice {
  EvalPoint expert;  // the best evaluation of the run
  EvalPoint medium;  // before the expert, the evaluation closest to 1/3 of the expert's return
};
// Throws InputError when the curve has fewer than two evaluations.
BehaviorChoice choose_behavior_checkpoints(const std::vector<EvalPoint>& curve, const std::string& where);

// Loads assets/behavior/TASK-KIND.pt (KIND: medium or expert); hidden sizes from its metadata.
nn::TanhGaussianActor load_behavior_actor(const envs::TaskSpec& task, const std::string& kind);

}  // namespace boms::datagen
