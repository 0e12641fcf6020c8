// What the baselines of the paper would have picked, evaluated online for the
// report (not charged to BOMS): Validation, the candidate with the lowest
// holdout MSE, and OPE, the candidate whose policy has the highest FQE value,
// each through select::ScoreRankedSelector. FQE values are cached in
// runs/NAME/fqe.json by candidate hash.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "loop/run_setup.hpp"

namespace boms::loop {

struct BaselinePicks {
  int validation = -1, ope = -1;
  double validation_return = 0, ope_return = 0;
  double validation_success = 0, ope_success = 0;  // success rates (NaN for tasks without a success rule)
  nlohmann::json fqe = nlohmann::json::object();   // candidate hash -> FQE estimate
};

BaselinePicks run_baselines(RunContext& c);

// The FQE values of fqe.json, or an empty object.
nlohmann::json read_fqe(const RunContext& c);

// Trains the policies of `need` `batch` at a time as stacked networks
// (nothing when batch is 1: they are then trained one by one as asked for).
void train_in_batches(PolicyCache& cache, const std::vector<int>& need, int batch);

}  // namespace boms::loop
