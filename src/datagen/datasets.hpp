// Datasets by D4RL's protocol, cached in a data directory.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "envs/task.hpp"
#include "envs/vec_env.hpp"

namespace boms::rl {
class ReplayBuffer;  // rl/replay_buffer.hpp
}

namespace boms::datagen {

struct DatasetRequest {
  std::string task, kind;       // kind: random, medium, medium-replay, expert, medium-expert
  std::int64_t size = 1000000;  // transitions (medium-expert: per part)
  std::uint64_t seed = 0;
  std::string data_dir;  // "" = data::default_data_dir()
  std::string run_dir;  // medium-replay: a behavior run whose replay buffer to read ("" = the committed plan)
  bool force = false;   // rebuild even if cached
};

// <dir>/<task>-<kind>[-<size>][-s<seed>].hdf5 (no size suffix for the default
// 1M, no seed suffix for seed 0): the seed makes the data, so it names the file
// (a seed-3 run never reuses, or leaves behind, the seed-0 dataset).
std::string dataset_path(const std::string& dir, const std::string& name, std::int64_t size,
                         std::uint64_t seed = 0);
// Makes the dataset (random / medium / expert: collected with the stochastic
// policy; medium-replay: the behavior run's replay buffer up to the medium
// checkpoint; medium-expert: medium + expert).
data::Dataset make_dataset(const DatasetRequest& r);
// The cached file's path, making it first when missing.
std::string ensure_dataset(const DatasetRequest& r);
// medium-replay from what is committed (assets/behavior/TASK-replay.json, "boms-replay-plan/1"):
// a behavior run's actor at every evaluation step from `start_steps` up to
// the run's first evaluation at the medium level, each replayed (stochastic,
// one env, episodes in sequence) for the steps the run collected with it;
// before `start_steps`, uniform random actions, as in the run. `boms behavior
// export-replay` writes it.
struct ReplayPlan {
  std::string task;
  std::int64_t start_steps = 0;  // uniform random actions for the rows before this
  std::int64_t total = 0;        // rows: the step of the run's first evaluation at the medium level
  struct Segment {
    std::int64_t from_step;  // the actor saved at this step acts from here to the next segment
    std::string file;        // actor file (Sac::save_actor), relative to the plan's folder
  };
  std::vector<Segment> policies;  // ascending; the first from_step == start_steps
};
// Throws InputError naming the file and field on a malformed plan (missing
// fields, unsorted steps, a first segment not at start_steps, a segment at or
// after total).
ReplayPlan read_replay_plan(const std::string& path);
void write_replay_plan(const std::string& path, const ReplayPlan& plan, const std::string& made_by);
// The plan's dataset: plan.total rows; `folder` resolves the actor files
// (IoError naming a missing one before any rollout).
data::Dataset replay_dataset(const ReplayPlan& plan, const std::string& folder, std::uint64_t seed,
                             const std::function<void(std::int64_t)>& on_progress = {});

// Adroit's cloned protocol without human demonstrations (boms makes none):
// `demos` episodes of a demonstrator (the task's expert, stochastic) stand in
// for the human demos; an imitation policy (behavior cloning, 2 x `hidden`,
// on those demos) is rolled out, stochastic, up to the first episode end at or
// after size / 2 rows; the demos are then tiled until `size` rows (D4RL's
// pen-cloned: BC rollouts, then the 25 human demos repeated).
struct ClonedProtocol {
  int demos = 25;       // D4RL: hand_dapg's 25 human pen demos
  int hidden = 128;     // the BC actor's width (2 layers), as the behavior policies
  int bc_epochs = 200;  // passes over the demos (25 x 100 rows: 2,000 Adam steps at batch 256)
  int bc_batch = 256;
  double bc_lr = 1e-3;
};
data::Dataset cloned_dataset(const envs::TaskSpec& task, const envs::BatchPolicy& demonstrator,
                             std::int64_t size, std::uint64_t seed, const ClonedProtocol& p = {});
// The rows of d up to the first episode end (terminal or timeout) at or after
// row `rows` (all of d when none): D4RL's "cut at an episode end".
data::Dataset head_to_episode_end(const data::Dataset& d, std::int64_t rows);

// Rows of a sequential single-env replay buffer as a dataset; episode ends
// without a terminal (where next_obs[i] != obs[i+1]) become timeouts.
data::Dataset dataset_from_replay(const rl::ReplayBuffer& buf, std::int64_t rows, const envs::TaskSpec& task);

}  // namespace boms::datagen
