// Benchmark banks: everything a selection method can observe about a candidate
// set, computed once, so that selection can be replayed many times without
// training or running a policy. One JSON file per dataset ("boms-bank/1"):
// per candidate its policy reference, its evaluation-episode returns one by
// one (and for tasks with a success rule whether each succeeded), its holdout
// MSE and FQE estimate, and N x N distance matrices, one per
// kernel variant, row i computed under candidate i's own policy (and, in
// banks from 0.3 on, the whole matrix under each candidate's policy).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace boms::bank {

struct BankCandidate {
  std::string policy;           // the policy file the returns came from (relative to the bank)
  std::vector<double> returns;  // evaluation episodes, one by one
  double holdout_mse = 0;       // the Validation baseline's score (lower is better)
  double fqe = 0;               // the OPE baseline's estimate (higher is better)
  // Per episode 1 if it met the task's success rule (pen, door), one per
  // stored return; empty for tasks without one (optional in the file).
  std::vector<int> successes;
  double true_value() const;    // mean of all stored returns
  double success_rate() const;  // mean of `successes`; NaN when there are none
};

struct Bank {
  std::string dataset;  // label, e.g. "hopper-medium"
  std::string task, kind;
  std::map<std::string, std::string> built_with;  // profile, code version, command, ...
  std::vector<BankCandidate> candidates;
  std::map<std::string, Eigen::MatrixXd> distances;  // kernel variant -> N x N
  // Optional ("policy_matrices"): per kernel variant, for each candidate i the
  // whole N x N matrix under i's policy (its row i is distances[variant]'s row
  // i). A replay of the authors' preset uses the first pick's; banks built
  // before 0.3 have none, and such a replay symmetrizes the rows instead.
  std::map<std::string, std::vector<Eigen::MatrixXd>> policy_matrices;
  // D4RL's reference returns of the task (normalized score = 100 (J - random) /
  // (expert - random)); optional in the file ("d4rl_scores"), NaN when absent.
  double d4rl_random = NAN, d4rl_expert = NAN;
  bool has_d4rl_scores() const {
    return std::isfinite(d4rl_random) && std::isfinite(d4rl_expert) && d4rl_expert != d4rl_random;
  }
  double d4rl_score(double J) const { return 100.0 * (J - d4rl_random) / (d4rl_expert - d4rl_random); }
  int n() const { return static_cast<int>(candidates.size()); }
  int best() const;            // the candidate with the highest true value
  bool has_successes() const;  // every candidate stores its episodes' successes
  const Eigen::MatrixXd& distance(const std::string& variant, const std::string& where) const;
};

// Strict reader: a missing or malformed field is an InputError naming the file
// and the field (e.g. "bank B.json: candidates[3].returns").
Bank read_bank(const std::string& path);
Bank parse_bank(const std::string& text, const std::string& where);
std::string bank_json(const Bank& b);                     // the file's text (read_bank(write) == b)
void write_bank(const std::string& path, const Bank& b);  // atomic: temporary file, then rename

// Table labels: banks of the same dataset (e.g. two profiles on one candidate
// set) get "-PROFILE" appended (the profile file's stem), then "-sSEED", then
// "-K" (their order), until every label is distinct. Others keep the dataset.
void disambiguate_labels(std::vector<Bank>& banks);

}  // namespace boms::bank
