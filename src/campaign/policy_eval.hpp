// `boms policies eval`: every cached policy of a candidate set evaluated
// online (the true spread of the set), as a table and its CSV.
#pragma once

#include <string>
#include <vector>

#include "dynamics/manifest.hpp"
#include "loop/evaluator.hpp"

namespace boms::loop {
class PolicyCache;  // loop/policy_cache.hpp
}

namespace boms::campaign {

struct PolicyReturn {
  int candidate = -1;
  std::vector<double> returns;
  double mean = 0;
  double eval_seconds = 0;  // the evaluation's wall time (a planner's: its planning)
};

// Candidates without a cached policy are left out (nothing is trained).
// Evaluation index 3e6 + i, as the oracle's.
std::vector<PolicyReturn> evaluate_cached_policies(loop::PolicyCache& cache,
                                                   const dynamics::CandidateSet& set,
                                                   loop::OnlineEvaluator& evaluator);
// candidate,seed,epoch,holdout_mse,mean_return,returns (space-separated)
std::string policy_returns_csv(const std::vector<PolicyReturn>& rows, const dynamics::CandidateSet& set);

}  // namespace boms::campaign
