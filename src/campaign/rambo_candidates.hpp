// `boms rambo train`: RAMBO from one candidate, saving the adversarially
// trained model and its policy every save_every epochs as the candidates of a
// new set (OUT/manifest.json; each candidate brings its own policy), so
// `boms run --candidates OUT/manifest.json` runs BOMS on RAMBO (the paper's
// Table 4). Each saved model's holdout MSE: its elites' mean prediction on
// 1,000 dataset transitions (a fixed sample).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "dynamics/manifest.hpp"
#include "rl/configs.hpp"

namespace boms::campaign {

struct RamboEpoch {
  int epoch = 0;
  std::int64_t updates = 0;
  double mean_return = 0;  // online, deterministic policy (only on evaluation epochs)
  rl::RamboAdvStats adv;
};

// on_eval: after each evaluation (every eval_every epochs and the last).
dynamics::CandidateSet train_rambo_candidates(const dynamics::CandidateSet& set, int index,
                                              const data::Dataset& q, const rl::RamboConfig& cfg,
                                              const std::string& out, int save_every, int eval_every,
                                              int eval_episodes, std::uint64_t seed,
                                              const std::function<void(const RamboEpoch&)>& on_eval);

// The epochs one start saves as candidates: every save_every epochs and the last.
std::vector<int> rambo_saved_epochs(int epochs, int save_every);

// RAMBO from several starting candidates, one after the other, each into
// OUT/start-I (I the starting candidate's index, its seed stream_seed(seed,
// "rambo-start", I)), and one manifest over all of them, OUT/manifest.json
// (paths relative to OUT), written after each start. A start whose manifest
// already lists exactly the epochs this run saves is not trained again (its
// other settings are not compared: use a new OUT for them), so an interrupted
// run repeats at most the start it was in. on_eval gets the start's index.
dynamics::CandidateSet train_rambo_candidate_starts(
    const dynamics::CandidateSet& set, const std::vector<int>& indices, const data::Dataset& q,
    const rl::RamboConfig& cfg, const std::string& out, int save_every, int eval_every, int eval_episodes,
    std::uint64_t seed, const std::function<void(int, const RamboEpoch&)>& on_eval);

}  // namespace boms::campaign
