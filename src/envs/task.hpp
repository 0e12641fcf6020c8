// The locomotion tasks (Gymnasium v4 semantics): what is observed, rewarded
// and terminated, and the termination function that model rollouts use.
#pragma once

#include <string>
#include <vector>

namespace boms::envs {

enum class TaskId { hopper, walker2d, halfcheetah, inverted_pendulum };

struct TaskSpec {
  TaskId id;
  std::string name;          // "hopper"
  std::string asset;         // "hopper.xml"
  int frame_skip;            // mj_step calls per env step
  int obs_dim;               // qpos[1:] + qvel
  int act_dim;               // actuators, each in [-1, 1]
  double forward_weight;     // reward = w_f * x_vel + healthy - w_c * |a|^2
  double ctrl_cost_weight;
  double healthy_reward;     // 0 for halfcheetah
  double qvel_clip;          // 0: no clipping in the observation
  int max_episode_steps;     // truncation (not termination)
  int obs_qpos_skip;         // leading qpos entries left out of the observation (x position)
  double reset_noise;        // uniform(-r, r) on qpos and qvel (halfcheetah: its own rule)
  double d4rl_random_score;  // references of the D4RL normalized score
  double d4rl_expert_score;
};

// The spec of a task by name ("hopper", "walker2d", "halfcheetah", also
// "half_cheetah"; "inverted_pendulum", a small task for tests); an unknown
// name is an InputError listing the known ones.
const TaskSpec& task_spec(const std::string& name);
const TaskSpec& task_spec(TaskId id);
std::vector<std::string> task_names();

// Health of the true state (qpos, qvel), checked after each step. Unhealthy
// terminates the episode (hopper, walker2d); halfcheetah is always healthy.
bool is_healthy(TaskId id, const double* qpos, const double* qvel, int nq, int nv);

// Termination from an observation alone, for rollouts in learned models.
bool is_terminal_obs(TaskId id, const double* obs, int obs_dim);

// D4RL normalized score: 100 * (R - random) / (expert - random).
double normalized_score(TaskId id, double episode_return);

}  // namespace boms::envs
