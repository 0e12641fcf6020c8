// Behavior policies: choosing expert and medium checkpoints from a learning
// curve, and loading the committed ones (assets/behavior/TASK-KIND.pt).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "envs/vec_env.hpp"
#include "nn/fwd.hpp"
#include "rl/configs.hpp"

namespace boms::rl {

// One evaluation of a behavior run's learning curve (curve.csv).
struct EvalPoint {
  std::int64_t step = 0;
  double mean_return = 0, std_return = 0, normalized = 0;
  double wall_seconds = 0;
  double alpha = 0, critic_loss = 0;
};
std::vector<EvalPoint> read_curve_csv(const std::string& path);
void write_curve_csv(const std::string& path, const std::vector<EvalPoint>& curve);

// Trains a behavior policy online (rl::OnlineSacTrainer), resuming from
// out_dir's checkpoint; on_step sees every step and each evaluation.
std::vector<EvalPoint> train_behavior(const std::string& task, const OnlineSacConfig& cfg, std::uint64_t seed,
                                      const std::string& out_dir,
                                      const std::function<void(std::int64_t step, const EvalPoint* eval)>& on_step);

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
// The actor saved in `path` (Sac::save_actor) as a batch policy for
// envs::run_episodes; stochastic actions draw from a generator seeded with `seed`.
envs::BatchPolicy actor_file_policy(const std::string& path, int obs_dim, int act_dim, bool deterministic,
                                    std::uint64_t seed);
// The largest absolute difference between the parameters of two actor files
// (0: the same policy); +inf when their shapes differ.
double actor_max_abs_diff(const std::string& a, const std::string& b, int obs_dim, int act_dim);
// Re-saves an actor file with a tensor checksum (files written before boms 0.2); its metadata kept.
void reseal_actor_file(const std::string& path);

}  // namespace boms::rl
