// Candidate models on disk: saving one with its metadata, loading one by its
// manifest entry (hash and dims checked).
#pragma once

#include <string>

#include "dynamics/manifest.hpp"
#include "dynamics/probabilistic_ensemble.hpp"

namespace boms::dynamics {

// Loads candidate i of the set, checking its hash and the task dims.
ProbabilisticEnsemble load_model(const CandidateSet& set, int i);

// Saves a model with its training metadata.
void save_candidate(ProbabilisticEnsemble& m, const std::string& path, int seed, int epoch,
                    double holdout_mse);

}  // namespace boms::dynamics
