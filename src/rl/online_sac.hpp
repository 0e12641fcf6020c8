// SAC trained online in the true environment (behavior policies, tests).
// Evaluates every eval_every steps with deterministic actions, writes the
// learning curve as CSV, saves the actor at every evaluation, and
// checkpoints everything (networks, optimizers, replay buffer, step count)
// so an interrupted run resumes from its last checkpoint.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "envs/task.hpp"
#include "rl/configs.hpp"
#include "rl/eval_curve.hpp"
#include "rl/sac.hpp"

namespace boms::rl {

class OnlineSacTrainer {
 public:
  // out_dir: where curve.csv, policies/step_<N>.pt and checkpoint/ go ("" = nowhere).
  OnlineSacTrainer(const envs::TaskSpec& task, OnlineSacConfig cfg, std::uint64_t seed,
                   std::string out_dir = "");
  // Trains up to total_steps (resuming if out_dir holds a checkpoint); returns the curve.
  std::vector<EvalPoint> run(
      const std::function<void(std::int64_t step, const EvalPoint* eval)>& on_step = {});
  Sac& sac() { return sac_; }
  std::int64_t step() const { return step_; }
  bool resumed() const { return resumed_; }

 private:
  EvalPoint evaluate(double wall);
  void write_checkpoint();
  bool try_resume();
  const envs::TaskSpec* task_;
  OnlineSacConfig cfg_;
  std::uint64_t seed_;
  std::string out_;
  Sac sac_;
  ReplayBuffer buffer_;
  std::vector<EvalPoint> curve_;
  std::int64_t step_ = 0;
  double wall_offset_ = 0;
  bool resumed_ = false;
};

}  // namespace boms::rl
