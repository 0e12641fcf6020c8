// Building a candidate set: S training seeds, the last K epochs of each.
#pragma once

#include <cstdint>
#include <string>

#include "data/dataset.hpp"
#include "dynamics/ensemble_config.hpp"
#include "dynamics/manifest.hpp"
#include "envs/task.hpp"

namespace boms::dynamics {

// Trains `seeds` ensembles on the dataset (its qlearning view); keeps the
// last `keep_last` epochs of each; writes out/manifest.json. A seed whose
// folder has a finished marker is skipped, so an interrupted run resumes at
// seed granularity. obs/act dims of the dataset are checked against the task.
CandidateSet train_candidates(const data::Dataset& raw, const envs::TaskSpec& task,
                              const std::string& dataset_path, const EnsembleConfig& cfg, int seeds,
                              int keep_last, std::uint64_t root_seed, const std::string& out);

}  // namespace boms::dynamics
