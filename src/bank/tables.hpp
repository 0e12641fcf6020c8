// The paper's tables from banks: normalized regret (rows: datasets; columns:
// each budgeted method at T = 5, 10, 20, then Validation and OPE; cells: mean
// +- std over trials) and the kernel's premise per bank and distance variant.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bank/bank.hpp"
#include "bank/trials.hpp"

namespace boms::bank {

struct BenchOptions {
  std::vector<std::string> methods{"boms", "random", "validation", "ope"};
  int trials = 10;
  TrialOptions trial;              // trial.T: the largest T; K; the BOMS methods' distance variant
  std::vector<int> at{5, 10, 20};  // the T columns (those above trial.T are dropped, trial.T added)
  std::uint64_t seed = 0;          // trial k uses stream ("bank-trial", k)
  int shuffles = 2000;             // relabellings for the premise's null (its mean, 5-95% range, p-value)
  // Non-empty: the "boms" cells are also compared, paired over the same trial
  // seeds, with BOMS (paper preset) under this distance variant (marks +P / -P):
  // a kernel variant against the paper distance. Not a column of its own.
  std::string against_variant;
  // > 0: the banks table adds ICC(1) of the true values by contiguous groups
  // of this many candidates (the ensembles: the profile's keep_last;
  // bank::ensemble_icc), "-" for a bank it does not divide into two or more.
  int ensemble_size = 0;
};

struct BenchTables {
  std::string regret_md, regret_csv;    // normalized regret
  std::string curves_csv;               // dataset,method,t,mean,sd: every t = 1..T (scripts/plot_regret.py)
  std::string premise_md, premise_csv;  // Spearman(d, |dJ|) per bank and variant, and shuffled
  std::string rewards_md, rewards_csv;  // D4RL normalized score of each method's pick (banks with references)
  std::string success_md,
      success_csv;  // success rate of each method's pick (banks that store successes: pen, door)
  // Per bank: the best candidate's true value and standard error, and how many
  // candidates lie within one standard error (of the difference) of it: a bank
  // whose best is not identifiable says so.
  std::string banks_md, banks_csv;
};

// Candidates whose true value is within one standard error of the best's:
// J_best - J_i <= sqrt(se_i^2 + se_best^2), se = sd / sqrt(stored returns); the best included.
// On a paired bank (paired_returns: shared evaluation seeds) the standard
// error is that of the mean of the gaps r_best,k - r_i,k.
int within_one_se_of_best(const Bank& b);

BenchTables bench_tables(const std::vector<Bank>& banks, const BenchOptions& o);
std::vector<int> table_columns(const BenchOptions& o);  // the T columns actually used

}  // namespace boms::bank
