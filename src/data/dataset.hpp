// Offline transition datasets in D4RL's layout (float32 arrays, row-major).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace boms::data {

struct Dataset {
  int obs_dim = 0, act_dim = 0;
  std::vector<float> observations;       // N x obs_dim
  std::vector<float> actions;            // N x act_dim
  std::vector<float> next_observations;  // N x obs_dim
  std::vector<float> rewards;            // N
  std::vector<std::uint8_t> terminals;   // N: 1 = the episode ended by termination
  std::vector<std::uint8_t> timeouts;    // N: 1 = the episode was truncated here
  int nq = 0, nv = 0;                    // infos/qpos, infos/qvel (optional; empty when absent)
  std::vector<float> qpos, qvel;         // N x nq, N x nv
  // infos/mocap (optional, boms's own key): per row the mocap bodies' poses,
  // pos (3) then quat (4) for each, N x 7 nmocap. The state outside qpos of
  // the manipulation tasks (pen's target; door's end effector and door).
  int nmocap = 0;
  std::vector<float> mocap;
  bool has_mocap() const { return !mocap.empty(); }
  std::map<std::string, std::string> metadata;  // metadata/* string attributes

  std::int64_t size() const { return static_cast<std::int64_t>(rewards.size()); }
  bool has_infos() const { return !qpos.empty(); }
  // Appends the rows of `other` (same dims).
  void append(const Dataset& other);
  // The first n rows.
  Dataset head(std::int64_t n) const;
  // Throws InputError if array lengths disagree or any value is NaN/inf; `where` names the source.
  void validate(const std::string& where) const;
};

struct EpisodeSummary {
  std::int64_t transitions = 0;
  int episodes = 0;  // complete episodes (ended by a terminal or a timeout)
  double mean_return = 0, std_return = 0, min_return = 0, max_return = 0;
  double mean_length = 0;
  int terminated = 0;  // episodes that ended by termination
};

// Episodes are split at terminals and timeouts; a trailing partial episode is not counted.
EpisodeSummary summarize(const Dataset& d);

// D4RL's qlearning_dataset: drops the transition at each timeout (whose next
// observation belongs to a reset); keeps terminals. Infos are dropped too.
Dataset qlearning_view(const Dataset& d);

}  // namespace boms::data
