// The live BOMS loop (Algorithm 1) end to end: dataset -> candidates ->
// for t = 1..T: ask, train the candidate's MOPO policy (cached), evaluate it
// online for K episodes, compute its distance row, tell -> recommendation,
// and what Validation and OPE would have picked (evaluated for the report,
// not charged to BOMS). Everything lands in runs/<name>/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace boms::loop {

struct RunOptions {
  std::string task = "hopper";
  std::string kind = "medium";
  std::string profile = "quick";
  int iterations = 0;  // T; 0: the profile's
  int episodes = 0;    // K; 0: the profile's
  std::uint64_t seed = 0;
  std::string dataset_file;  // a D4RL .hdf5 instead of making one
  std::string manifest;      // bring your own candidates
  std::string name;          // run folder name (default TASK-KIND-PROFILE-sSEED)
  std::string runs_dir = "runs";
  std::string data_dir;
  bool resume = false;
  bool baselines = true;  // Validation and OPE picks for the report
  // Actions (and states) of the distance: "current" = pi_t, the paper's BOMS;
  // fixed-policy ablations, each a full N x N matrix up front: "model-based"
  // (the MOPO policy of the lowest-holdout-MSE candidate), "model-free" (SAC on
  // the dataset alone), "uniform" (random actions), on 10 rollouts x 100 steps
  // in each M_i; and "weights" (weight/bias distance).
  std::string distance_policy = "current";
  bool oracle = false;     // also evaluate every candidate online and compute the full
                           // distance matrices (oracle.json/.csv: true spread, regret, PSD check)
  bool no_oracle = false;  // not even when the profile asks for it ([run] oracle)
};

struct RunReport {
  std::string dir;
  int candidates = 0, iterations = 0;
  int chosen = -1;
  double chosen_return = 0, chosen_normalized = 0;
  // Success rates (tasks with a success rule: pen, door; NaN otherwise): over
  // the chosen candidate's evaluations, and of the baselines' picks.
  double chosen_success = 0, validation_success = 0, ope_success = 0;
  std::int64_t budget_transitions = 0;
  double budget_percent = 0;
  int validation_pick = -1, ope_pick = -1;
  double validation_return = 0, ope_return = 0;
  double seconds_dataset = 0, seconds_dynamics = 0, seconds_policies = 0, seconds_evaluation = 0,
         seconds_distance = 0, seconds_baselines = 0, seconds_oracle = 0;
  // With the oracle (every candidate evaluated, not charged): the candidates'
  // K-episode means, and each pick's regret against the best of them (BOMS's
  // and the baselines' picks at their oracle means; Random's exact
  // expectation with the same T).
  bool has_oracle = false;
  double oracle_best = 0, oracle_median = 0, oracle_worst = 0;
  double regret_boms = 0, regret_random = 0, regret_validation = 0, regret_ope = 0;
  int random_T = 0;
};

RunReport run_boms(const RunOptions& o);

// The paper's normalized regret of a pick, 100 x regret / best (0 at the best
// candidate, 100 at a return of 0), with one decimal; "n/a" where the best
// return is <= 0, since the normalization is undefined there.
std::string paper_normalized_text(double regret, double best);

// The command line that reruns `o` (every option that changes the result;
// arguments with shell metacharacters single-quoted), for report.md.
std::string reproduce_command(const RunOptions& o, const std::string& task, const std::string& profile, int T,
                              int K);

}  // namespace boms::loop
