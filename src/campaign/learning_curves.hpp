// MOPO learning curves for many (candidate, SAC seed) pairs in one process:
// every pair is one policy of a StackedMopo, evaluated online every few
// epochs. The measurement behind the bank profile: does a candidate's return
// depend on its model or on the SAC seed, and does it hold or collapse?
// (docs/PROFILES.md). Torch-free header, so the CLI stays thin.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace boms::campaign {

struct CurveOptions {
  std::string manifest, dataset, profile = "small", kind = "medium";
  std::vector<int> candidates;       // manifest indices
  std::vector<std::uint64_t> seeds;  // SAC seeds; every candidate x seed pair is one policy
  int epochs = 0;                    // > 0: override the profile's MOPO epochs
  int eval_every = 2, eval_episodes = 5;
  std::string save_dir;  // non-empty: each policy's final actor goes here
  // non-empty: the whole training state is checkpointed here at every
  // evaluation; a folder that holds one resumes from it (rows continue after
  // the checkpoint's epoch, exactly as an uninterrupted run).
  std::string state_dir;
};

struct CurveRow {
  int candidate = 0;
  std::uint64_t seed = 0;
  int epoch = 0;
  std::int64_t updates = 0;
  double mean_return = 0, std_return = 0, mean_length = 0;
  double penalty = 0, model_reward = 0, survival = 0, q_mean = 0, q_std = 0, alpha = 0;
  double seconds = 0;  // since training started (all policies together)
};

// The name of a saved final actor: candidate_<I>_seed_<S>.pt.
std::string curve_actor_name(int candidate, std::uint64_t seed);

// Trains every pair, calls on_row for each evaluation as it happens, and returns all rows.
std::vector<CurveRow> mopo_learning_curves(const CurveOptions& o,
                                           const std::function<void(const CurveRow&)>& on_row = {});

// CSV header and row (the format `boms mopo curves` prints).
// `boms mopo train`: one MOPO policy of candidate `index` (o.candidates and
// o.seeds unused), SAC seeded with `seed` itself, evaluated every eval_every
// epochs and at the end (episode seeds 1000 + epoch); `out` non-empty: the final actor.
std::vector<CurveRow> mopo_train_curve(const CurveOptions& o, int index, std::uint64_t seed,
                                       const std::string& out,
                                       const std::function<void(const CurveRow&)>& on_row = {});
// The epoch a `state_dir` checkpoint ends with (0: none).
int curve_checkpoint_epoch(const std::string& state_dir);
// The data lines of an existing curve CSV with epoch <= upto (a resumed run
// rewrites them and appends; rows of epochs after the checkpoint are redone).
std::vector<std::string> curve_rows_upto(const std::string& csv, int upto);
std::string curve_csv_header();
std::string curve_csv_row(const CurveRow& r);

}  // namespace boms::campaign
