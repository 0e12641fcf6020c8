// Replaying selection on banks (`boms bench --bank`): a trial runs a method for
// T evaluations, each drawing K of the candidate's stored returns without
// replacement; a candidate's true value is the mean of all its stored returns.
// Regret after t evaluations = best true value - true value of the method's
// recommendation then; normalized as in the paper: 0 is the best candidate,
// 100 a return of 0 (100 * regret / best true value), or, opt-in, by the
// candidates' range (Normalization::range).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bank/bank.hpp"
#include "select/selector.hpp"

namespace boms::bank {

// Methods: "boms" (preset paper), "boms-tuned" (preset tuned), "boms-authors"
// (preset authors), "boms-independent" (preset paper on independent arms:
// lengthscale 1e-6 x the median), "boms-custom" (TrialOptions::custom), "random",
// "validation" (lowest holdout MSE) and "ope" (highest FQE estimate); the last
// two spend no budget, so their regret is the same at every t.
std::vector<std::string> method_names();
bool spends_budget(const std::string& method);

// How regret is normalized. paper: 100 * regret / best true value (0 the best
// candidate, 100 a return of 0; the paper's tables; needs a positive best).
// range: 100 * regret / (best - worst true value) (0 the best, 100 the worst
// candidate; defined for returns of any sign, such as costs; needs candidates
// that differ). Range numbers are not comparable with the paper's.
enum class Normalization { paper, range };
Normalization normalization_from_name(
    const std::string& name);  // "paper" / "range"; InputError naming --normalize

struct TrialOptions {
  int T = 20;                     // evaluations
  int K = 5;                      // stored returns drawn per evaluation
  std::string variant = "paper";  // distance matrix of the bank used by the BOMS methods
  // "boms-custom": BOMS with this configuration (`boms bench --select FILE`), labelled BOMS (custom_label).
  std::shared_ptr<const select::BomsConfig> custom;
  std::string custom_label = "custom";
  Normalization normalization = Normalization::paper;  // of the regret cells (regret_table_row)
};

// Regret after each of the T evaluations (t = 1..T), raw units.
// clipped (optional): set to whether BOMS's GP had to clip the spectrum of an
// indefinite kernel matrix in this trial (select::IndefiniteMode::clip).
std::vector<double> run_trial(const Bank& bank, const std::string& method, const TrialOptions& o,
                              std::uint64_t seed, bool* clipped = nullptr);

// The candidate each method recommends after each of the T evaluations.
// negatives (optional): the BOMS GP's negative posterior variances, summed over the trial's posteriors.
std::vector<int> run_trial_picks(const Bank& bank, const std::string& method, const TrialOptions& o,
                                 std::uint64_t seed, bool* clipped = nullptr, long long* negatives = nullptr);

// The raw regret that normalizes to 100: the best true value (paper; InputError
// unless it is > 0) or best - worst (range; InputError unless it is > 0).
double regret_scale(const Bank& bank, Normalization n = Normalization::paper);
// 100 * regret / regret_scale(bank, n).
double normalized_regret(const Bank& bank, double regret, Normalization n = Normalization::paper);

struct RegretCell {
  double mean = 0, sd = 0;  // over the trials that finished, normalized (success_table_row: in percent)
  double se = 0;            // standard error of the mean: sd / sqrt(trials)
  std::vector<double>
      values;      // per trial k (NaN where it failed), for paired comparisons over the same seeds
  int trials = 0;  // trials that finished
  int failed =
      0;  // trials stopped by a NumericalError (a kernel matrix that is not PSD, indefinite = "error")
  int clipped = 0;   // finished trials whose GP clipped an indefinite kernel matrix's spectrum
  int negative = 0;  // finished trials in which some candidate's posterior variance came out negative
  long long negatives =
      0;  // those variances, summed over the trials' posteriors ([select] negative_variance)
};
// Normalized regret at each T in `at` (or the budget-free value), over
// `trials` trials with seeds derived from `seed` (stream ("bank-trial", k)).
std::vector<RegretCell> regret_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                         const std::vector<int>& at, int trials, std::uint64_t seed);
// The same trials' recommended candidates scored by their success rate, in
// percent (the paper's door table); the bank must store successes (InputError otherwise).
std::vector<RegretCell> success_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                          const std::vector<int>& at, int trials, std::uint64_t seed);

// The kernel's premise for one distance variant: Spearman's rank correlation
// between d(i, j) and |J_i - J_j| over all ordered pairs i != j, and the mean
// of the same statistic over `shuffles` random relabellings of J.
// Locally: the mean return gap |J_i - J_j| between each candidate and its
// `neighbours` nearest candidates by d(i, .), divided by the mean gap over all
// pairs (1: near models are no more alike in return than any two; below 1:
// they are), and the same ratio's mean over the relabellings. What a GP with a
// short lengthscale relies on, which the all-pairs statistic can miss.
struct Premise {
  double spearman = 0, shuffled = 0;
  // The relabelling null: its 5% and 95% quantiles, and the one-sided
  // permutation (Mantel) p-value (1 + #{null >= spearman}) / (1 + shuffles).
  double null_lo = 0, null_hi = 0, p_value = 1;
  int pairs = 0;
  int neighbours = 0;
  double neighbour_gap = 0, neighbour_gap_shuffled = 0;
};
Premise kernel_premise(const Bank& bank, const std::string& variant, int shuffles, std::uint64_t seed,
                       int neighbours = -1);  // -1: min(3, N - 1)

// A paired comparison of two methods' cells over the same trial seeds (the
// trials both finished): the mean of a - b and its standard error; `ahead`
// is -1 when a's value is below b's by more than 2 standard errors (lower
// regret: a ahead of b), +1 when above by more, 0 otherwise.
struct Paired {
  double mean = 0, se = 0;
  int trials = 0;
  int sign = 0;
};
Paired paired_difference(const RegretCell& a, const RegretCell& b);
double spearman(const std::vector<double>& x, const std::vector<double>& y);  // average ranks for ties

}  // namespace boms::bank
