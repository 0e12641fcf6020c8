// Set-up of a `boms run`: options checked before any work, the run folder,
// the dataset, the candidate set with its distance rows, the policy cache and
// the online evaluator; and the full distance matrix of the fixed-policy
// ablations. run_boms (boms_run.cpp) composes these with the iteration
// (run_session.hpp), the baselines, the oracle and the report.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "data/dataset.hpp"
#include "dynamics/candidates.hpp"
#include "envs/task.hpp"
#include "loop/boms_run.hpp"
#include "loop/distance_rows.hpp"
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"

namespace boms::loop {

// Everything a run works on. Built in place (the cache refers to the set and
// the data), so it is held by unique_ptr.
struct RunContext {
  RunOptions options;
  const envs::TaskSpec* spec = nullptr;
  Profile profile;
  int T = 0, K = 0;
  std::string name, dir;
  std::string dataset_path;
  data::Dataset raw, q;  // the file as read, and its Q-learning view
  dynamics::CandidateSet set;
  std::unique_ptr<DistanceRows> rows;
  std::unique_ptr<PolicyCache> cache;
  std::unique_ptr<OnlineEvaluator> evaluator;
  RunReport report;  // timings are filled in as the stages run

  int n() const { return set.size(); }
  std::string session_dir() const { return dir + "/session"; }
};

// Checks the options, makes the folder (config.json, profile.toml), then the
// dataset, the candidates and everything that depends on them.
std::unique_ptr<RunContext> prepare_run(const RunOptions& o);

// The N x N matrix of a fixed-policy ablation (distance_policy other than
// "current"), none for the paper's BOMS.
std::optional<Eigen::MatrixXd> fixed_policy_distances(RunContext& ctx);

}  // namespace boms::loop
