// N environments of one task stepped in lockstep with one batch of actions,
// for policy evaluation and data collection. Envs whose episode ended stay
// finished (their rows are ignored) until reset, or are reset automatically
// with a fresh seed when autoreset is on.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "envs/env.hpp"

namespace boms::envs {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct VecStep {
  RowMatrix obs;                 // n x obs_dim: observation after the step (before any autoreset)
  Eigen::VectorXd reward;        // n
  std::vector<char> terminated;  // n
  std::vector<char> truncated;   // n
  std::vector<char> stepped;     // n: 1 if env i was active and stepped
  Eigen::VectorXd x_velocity;    // n
  std::vector<char> success;     // n: the step's success test (tasks with hooks)
};

class VecEnv {
 public:
  VecEnv(std::shared_ptr<const Model> model, int n);
  VecEnv(const std::string& task, int n);
  int size() const { return static_cast<int>(envs_.size()); }
  const TaskSpec& spec() const { return envs_[0]->spec(); }
  Env& env(int i) { return *envs_[i]; }

  // Resets every env; env i uses the stream rng.derive("episode", base + i).
  RowMatrix reset(std::uint64_t seed);
  // Steps every active env with its row of `actions` (n x act_dim).
  void step(const RowMatrix& actions, VecStep& out);
  bool any_active() const;
  bool active(int i) const { return !envs_[i]->done(); }
  // Current observations (n x obs_dim).
  RowMatrix observe() const;

 private:
  std::vector<std::unique_ptr<Env>> envs_;
};

// A policy acting on a batch: fills actions (n x act_dim) from obs (n x obs_dim).
using BatchPolicy = std::function<void(const RowMatrix& obs, RowMatrix& actions)>;

struct EpisodeStats {
  std::vector<double> returns;   // undiscounted, one per episode
  std::vector<int> lengths;      // steps
  std::vector<char> terminated;  // 1 if the episode ended by termination, 0 by truncation
  std::vector<char>
      successes;  // 1 if the episode succeeded (TaskHooks::success_steps; always 0 for locomotion)
  double mean_return() const;
  double success_rate() const;  // fraction of successful episodes
};

// Runs `episodes` episodes in lockstep; episode k is seeded from (seed, k).
EpisodeStats run_episodes(std::shared_ptr<const Model> model, const BatchPolicy& policy, int episodes,
                          std::uint64_t seed);

// Uniform random actions in [-1, 1].
BatchPolicy random_policy(std::uint64_t seed);

// The task's scripted controller (TaskHooks::scripted; door); InputError for
// a task without one.
BatchPolicy scripted_policy(const TaskSpec& task);

// `base` with N(0, noise^2) added to every action value, clipped to [-1, 1];
// with probability `epsilon` a row is replaced by a uniform random action.
BatchPolicy noisy_policy(BatchPolicy base, double noise, std::uint64_t seed, double epsilon = 0.0);

// The scripted behavior policy of a dataset kind (TaskHooks::scripted_behaviors),
// or an empty function when the task has none for that kind.
BatchPolicy scripted_behavior(const TaskSpec& task, const std::string& kind, std::uint64_t seed);

}  // namespace boms::envs
