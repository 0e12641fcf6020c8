// Banks and their replay: regret bookkeeping on hand-made banks whose answers
// are known, the premise statistic, and refusal of malformed bank files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "bank/anova.hpp"
#include "bank/bank.hpp"
#include "bank/tables.hpp"
#include "bank/trials.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "select/presets.hpp"

using namespace boms;
using namespace boms::bank;

namespace {

// Three candidates with true values 10, 0 and 5; Validation (lowest holdout
// MSE) picks the worst, OPE (highest FQE) the middle one; the paper distance
// is |J_i - J_j| / 10, the "flat" one is the same for every pair.
Bank three() {
  Bank b;
  b.dataset = "hand-made";
  b.task = "hopper";
  b.kind = "medium";
  b.built_with = {{"profile", "none"}, {"command", "tests/test_bank.cpp"}};
  b.candidates = {{"p0.pt", {9, 10, 11}, 0.3, 1.0, {}},
                  {"p1.pt", {-1, 0, 1}, 0.1, 2.0, {}},
                  {"p2.pt", {4, 5, 6}, 0.2, 3.0, {}}};
  Eigen::MatrixXd d(3, 3), flat = Eigen::MatrixXd::Ones(3, 3);
  const double J[3] = {10, 0, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d(i, j) = std::abs(J[i] - J[j]) / 10;
  flat.diagonal().setZero();
  b.distances = {{"paper", d}, {"flat", flat}};
  return b;
}

// N candidates with true values from a seed, a random symmetric "paper"
// distance, and per policy i a matrix that shares row i (and column i) with it
// and differs elsewhere.
Bank random_bank(int n, std::uint64_t seed, bool per_policy) {
  core::Rng rng(seed);
  Bank b;
  b.dataset = "random";
  b.task = "hopper";
  b.kind = "medium";
  auto sym = [&](double scale) {
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) d(i, j) = d(j, i) = scale * (0.1 + rng.uniform());
    return d;
  };
  for (int i = 0; i < n; ++i) {
    const double J = 100 * rng.uniform();
    b.candidates.push_back({"p.pt", {J - 5, J, J + 5}, 0.1 + rng.uniform(), rng.uniform(), {}});
  }
  b.distances["paper"] = sym(1.0);
  if (per_policy)
    for (int i = 0; i < n; ++i) {
      Eigen::MatrixXd m = sym(3.0);
      m.row(i) = b.distances["paper"].row(i);
      m.col(i) = b.distances["paper"].row(i).transpose();
      b.policy_matrices["paper"].push_back(m);
    }
  return b;
}

std::string tmp(const std::string& name) {
  auto dir = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "bank";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

}  // namespace

TEST(Bank, TrueValuesBestAndNormalization) {
  const Bank b = three();
  EXPECT_DOUBLE_EQ(b.candidates[0].true_value(), 10.0);
  EXPECT_DOUBLE_EQ(b.candidates[1].true_value(), 0.0);
  EXPECT_EQ(b.best(), 0);
  EXPECT_DOUBLE_EQ(normalized_regret(b, 0.0), 0.0);     // the best candidate
  EXPECT_DOUBLE_EQ(normalized_regret(b, 10.0), 100.0);  // a return of 0
  EXPECT_DOUBLE_EQ(normalized_regret(b, 5.0), 50.0);
}

// --normalize range: 100 is the worst candidate, so it scores banks whose
// returns are all negative (costs), where the paper's normalization is
// undefined and refused; it is invariant to shifting every return.
TEST(Bank, RangeNormalizationScoresReturnsOfAnySign) {
  Bank b = three();  // true values 10, 0, 5
  EXPECT_DOUBLE_EQ(regret_scale(b, Normalization::range), 10.0);
  EXPECT_DOUBLE_EQ(normalized_regret(b, 10.0, Normalization::range), 100.0);  // the worst
  Bank costs = three();
  for (auto& c : costs.candidates)
    for (double& r : c.returns) r -= 1000;  // true values -990, -1000, -995
  EXPECT_THROW(normalized_regret(costs, 5.0), InputError);
  EXPECT_DOUBLE_EQ(normalized_regret(costs, 5.0, Normalization::range), 50.0);
  TrialOptions o;
  o.T = 4;
  o.K = 2;
  EXPECT_THROW(regret_table_row(costs, "random", o, {1, 4}, 6, 0), InputError);
  o.normalization = Normalization::range;
  const auto shifted = regret_table_row(costs, "random", o, {1, 4}, 6, 0);
  const auto plain = regret_table_row(b, "random", o, {1, 4}, 6, 0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(shifted[k].mean, plain[k].mean, 1e-9);
    EXPECT_NEAR(shifted[k].sd, plain[k].sd, 1e-9);
  }
  EXPECT_DOUBLE_EQ(regret_table_row(costs, "validation", o, {4}, 2, 0)[0].mean, 100.0);  // the worst
  Bank same = three();
  for (auto& c : same.candidates) c.returns = {1, 2, 3};
  EXPECT_THROW(regret_scale(same, Normalization::range), InputError);
  EXPECT_EQ(normalization_from_name("range"), Normalization::range);
  EXPECT_THROW(normalization_from_name("best"), InputError);
}

TEST(BankTrials, BudgetFreeBaselinesHaveTheirKnownRegretAtEveryT) {
  const Bank b = three();
  TrialOptions o;
  o.T = 4;
  o.K = 2;
  EXPECT_EQ(run_trial(b, "validation", o, 1), std::vector<double>(4, 10.0));  // picks candidate 1
  EXPECT_EQ(run_trial(b, "ope", o, 1), std::vector<double>(4, 5.0));          // picks candidate 2
  const auto row = regret_table_row(b, "validation", o, {1, 4}, 3, 0);
  EXPECT_DOUBLE_EQ(row[0].mean, 100.0);
  EXPECT_DOUBLE_EQ(row[1].sd, 0.0);
}

TEST(BankTrials, RandomFindsTheBestOnceItHasSeenEveryCandidate) {
  // K = 3 draws all stored returns of a candidate, so each observed mean is
  // its true value and the best observed is the best candidate once all are seen.
  const Bank b = three();
  TrialOptions o;
  o.T = 3;
  o.K = 3;
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto r = run_trial(b, "random", o, s);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_DOUBLE_EQ(r[2], 0.0) << s;
    for (int t = 1; t < 3; ++t) EXPECT_LE(r[t], r[t - 1]) << s;  // best observed never gets worse here
  }
}

TEST(BankTrials, BomsRegretIsBookkeptAgainstTheTrueValues) {
  const Bank b = three();
  TrialOptions o;
  o.T = 6;
  o.K = 3;
  for (const char* m : {"boms", "boms-tuned"})
    for (std::uint64_t s = 0; s < 5; ++s) {
      const auto r = run_trial(b, m, o, s);
      ASSERT_EQ(r.size(), 6u);
      for (double x : r) EXPECT_TRUE(x == 0.0 || x == 5.0 || x == 10.0) << m << " " << x;  // one of J* - J_c
      EXPECT_EQ(run_trial(b, m, o, s), r) << "deterministic for a seed";
    }
  o.variant = "missing";
  EXPECT_THROW(run_trial(b, "boms", o, 0), InputError);
  o.variant = "paper";
  o.K = 4;  // more than the 3 stored returns
  EXPECT_THROW(run_trial(b, "random", o, 0), InputError);
  EXPECT_THROW(run_trial(b, "nope", o, 0), InputError);
}

// boms-custom runs the configuration it is given: the tuned preset's
// configuration replays exactly as boms-tuned, the paper's as boms.
TEST(BankTrials, CustomConfigurationReplaysAsTheSamePreset) {
  const Bank b = three();
  TrialOptions o;
  o.T = 6;
  o.K = 3;
  EXPECT_THROW(run_trial(b, "boms-custom", o, 0), InputError);  // no configuration given
  for (const char* preset : {"paper", "tuned"}) {
    o.custom = std::make_shared<const select::BomsConfig>(select::preset(preset));
    for (std::uint64_t s = 0; s < 5; ++s)
      EXPECT_EQ(run_trial(b, "boms-custom", o, s),
                run_trial(b, std::string(preset) == "paper" ? "boms" : "boms-tuned", o, s))
          << preset << " seed " << s;
  }
}

// boms-independent ignores the distances (no covariance between distinct
// candidates): its picks are the same under any other distance matrix, while
// the paper preset's picks change on some seed; and it replays as boms-custom
// with the committed independent-arms configuration.
TEST(BankTrials, IndependentArmsIgnoreTheDistances) {
  const Bank b = random_bank(12, 7, false);
  Bank other = b;
  other.distances["paper"] = random_bank(12, 8, false).distances["paper"];
  TrialOptions o;
  o.T = 10;
  o.K = 3;
  select::BomsConfig toml = select::preset("paper");
  toml.lengthscale = 1e-6;
  int paper_differs = 0;
  for (std::uint64_t s = 0; s < 10; ++s) {
    const auto picks = run_trial_picks(b, "boms-independent", o, s);
    EXPECT_EQ(run_trial_picks(other, "boms-independent", o, s), picks) << "seed " << s;
    paper_differs += run_trial_picks(b, "boms", o, s) != run_trial_picks(other, "boms", o, s);
    o.custom = std::make_shared<const select::BomsConfig>(toml);
    EXPECT_EQ(run_trial_picks(b, "boms-custom", o, s), picks) << "seed " << s;
  }
  EXPECT_GT(paper_differs, 0) << "the paper preset does read the distances";
}

// A distance whose RBF kernel is indefinite once all three candidates are
// points (d(0,1) = d(1,2) = 0, d(0,2) = 50, lengthscale 1: eigenvalue
// 1 - sqrt(2)): clipped by default, every trial finishes and is counted as
// clipped; with indefinite = "error" every trial fails and is counted so.
TEST(BankTrials, IndefiniteKernelTrialsAreClippedOrCountedAsFailed) {
  Bank b = three();
  Eigen::MatrixXd d(3, 3);
  d << 0, 0, 50, 0, 0, 0, 50, 0, 0;
  b.distances["indefinite"] = d;
  TrialOptions o;
  o.T = 3;
  o.K = 3;
  o.variant = "indefinite";
  select::BomsConfig c = select::preset("tuned");
  c.lengthscale_mode = select::LengthscaleMode::fixed;
  c.lengthscale = 1.0;
  o.custom = std::make_shared<const select::BomsConfig>(c);
  bool clipped = false;
  const auto r = run_trial(b, "boms-custom", o, 0, &clipped);
  EXPECT_TRUE(clipped);
  EXPECT_DOUBLE_EQ(r[2], 0.0);  // no repeats: all three seen, each observed mean is its true value
  const auto cells = regret_table_row(b, "boms-custom", o, {3}, 4, 0);
  EXPECT_EQ(cells[0].trials, 4);
  EXPECT_EQ(cells[0].clipped, 4);
  EXPECT_EQ(cells[0].failed, 0);
  c.indefinite = select::IndefiniteMode::error;
  o.custom = std::make_shared<const select::BomsConfig>(c);
  const auto failed = regret_table_row(b, "boms-custom", o, {3}, 4, 0);
  EXPECT_EQ(failed[0].trials, 0);
  EXPECT_EQ(failed[0].failed, 4);
  o.variant = "paper";  // a Euclidean distance: nothing to clip
  run_trial(b, "boms-custom", o, 0, &clipped);
  EXPECT_FALSE(clipped);
}

TEST(BankPremise, SpearmanOnKnownOrderings) {
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  EXPECT_NEAR(spearman({1, 1, 2}, {1, 2, 3}), 0.8660254, 1e-6);  // tied ranks averaged
  const Bank b = three();
  const auto p = kernel_premise(b, "paper", 50, 0);  // d(i, j) = |dJ| / 10
  EXPECT_DOUBLE_EQ(p.spearman, 1.0);
  EXPECT_LT(p.shuffled, 1.0);
  EXPECT_EQ(p.pairs, 6);
  EXPECT_DOUBLE_EQ(kernel_premise(b, "flat", 0, 0).spearman, 0.0);  // constant distances: no ranking
}

// The local statistic by hand on J = (10, 0, 5): all-pairs mean gap 40 / 6.
// With d = |dJ| / 10 the nearest neighbours are 0 -> 2, 1 -> 2, 2 -> 0 (a tie
// with 1, broken by index): gaps 5, 5, 5, ratio 0.75. With constant distances:
// 0 -> 1, 1 -> 0, 2 -> 0, gaps 10, 10, 5, ratio 1.25. All N - 1 neighbours: 1.
TEST(BankPremise, NearestNeighbourGapRatioByHand) {
  const Bank b = three();
  EXPECT_DOUBLE_EQ(kernel_premise(b, "paper", 0, 0, 1).neighbour_gap, 0.75);
  EXPECT_DOUBLE_EQ(kernel_premise(b, "flat", 0, 0, 1).neighbour_gap, 1.25);
  EXPECT_DOUBLE_EQ(kernel_premise(b, "paper", 0, 0, 2).neighbour_gap, 1.0);
  const auto p = kernel_premise(b, "paper", 200, 3, 1);
  EXPECT_GT(p.neighbour_gap_shuffled, p.neighbour_gap);  // relabelled returns lose the local order
  EXPECT_THROW(kernel_premise(b, "paper", 0, 0, 3), InputError);
  EXPECT_THROW(kernel_premise(b, "paper", 0, 0, 0), InputError);
}

// Paired differences over the same trial seeds: the mean and standard error
// of a - b over the trials both finished; a sign only beyond 2 standard errors.
TEST(BankTables, PairedDifferencesAndTheirMarks) {
  RegretCell a, b;
  a.values = {1, 2, 3, NAN, 5};
  b.values = {2, 4, 6, 1, NAN};
  const Paired p = paired_difference(a, b);  // differences -1, -2, -3 over 3 trials
  EXPECT_EQ(p.trials, 3);
  EXPECT_DOUBLE_EQ(p.mean, -2.0);
  EXPECT_DOUBLE_EQ(p.se, 1.0 / std::sqrt(3.0));
  EXPECT_EQ(p.sign, -1);  // -2 + 2 x 0.577 < 0: a ahead
  RegretCell c;
  c.values = {1, 2, 3, 4, 5};
  RegretCell d;
  d.values = {2, 1, 4, 3, 5};  // differences -1, 1, -1, 1, 0: mean 0
  EXPECT_EQ(paired_difference(c, d).sign, 0);
  RegretCell short_cell;
  short_cell.values = {1};
  EXPECT_THROW(paired_difference(c, short_cell), InputError);

  // In a table: BOMS cells carry the marks against Random, Validation and OPE.
  BenchOptions o;
  o.methods = {"boms", "random", "validation"};
  o.trials = 20;
  o.trial.T = 2;
  o.trial.K = 3;
  o.at = {2};
  o.shuffles = 50;
  const auto t = bench_tables({three()}, o);
  EXPECT_NE(t.regret_md.find("+R / -R: ahead of / behind Random"), std::string::npos);
  const auto row = t.regret_md.substr(t.regret_md.find("| hand-made"));
  const auto boms_cell = row.substr(0, row.find('|', 2 + row.find('|', 1)));
  // Validation picks the worst candidate of three() (regret 100): BOMS is ahead of it.
  EXPECT_NE(boms_cell.find("+V"), std::string::npos) << row;
  // The premise's null: range and permutation p-value.
  const auto pr = kernel_premise(three(), "paper", 500, 1, 1);
  EXPECT_LE(pr.null_lo, pr.shuffled);
  EXPECT_GE(pr.null_hi, pr.shuffled);
  EXPECT_GT(pr.p_value, 0.0);
  EXPECT_LE(pr.p_value, 1.0);
  EXPECT_GE(pr.p_value, 1.0 / 501);
  EXPECT_NE(t.premise_md.find("| p |"), std::string::npos);
}

// A 40-trial table at T = 2 and 4 (K = 3, no premise shuffles) of these methods.
static BenchOptions four_step_options(std::vector<std::string> methods) {
  BenchOptions o;
  o.methods = std::move(methods);
  o.trials = 40;
  o.trial.T = 4;
  o.trial.K = 3;
  o.at = {2, 4};
  o.shuffles = 0;
  return o;
}

// The cells of the markdown row that starts with "| LABEL" (the label's cell first).
static std::vector<std::string> row_cells(const std::string& md, const std::string& label) {
  const auto row = md.substr(md.find("| " + label));
  std::vector<std::string> cells;
  for (std::size_t a = row.find('|'), z;
       (z = row.find('|', a + 1)) != std::string::npos && row[a + 1] != '\n'; a = z)
    cells.push_back(row.substr(a + 1, z - a - 1));
  return cells;
}

TEST(BankTables, AgainstKernelMarksThePairedDifferenceWithTheOtherDistance) {
  // Each "boms" cell's P mark is the sign of its paired difference with BOMS
  // under the other distance over the same trial seeds, as computed directly.
  BenchOptions o = four_step_options({"boms", "random"});
  o.trial.variant = "truth";
  o.against_variant = "paper";
  int marked = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Bank b = random_bank(12, seed, false);
    Eigen::MatrixXd truth(12, 12);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        truth(i, j) = std::abs(b.candidates[i].true_value() - b.candidates[j].true_value()) / 20;
    b.distances["truth"] = truth;
    const auto t = bench_tables({b}, o);
    EXPECT_NE(t.regret_md.find("P (in the BOMS cells): BOMS (paper preset) with the distance 'paper'"),
              std::string::npos);
    TrialOptions other = o.trial;
    other.variant = "paper";
    const auto mine = regret_table_row(b, "boms", o.trial, {2, 4}, o.trials, o.seed);
    const auto theirs = regret_table_row(b, "boms", other, {2, 4}, o.trials, o.seed);
    const auto cells = row_cells(t.regret_md, "random (N = 12)");  // the dataset, BOMS T = 2, ...
    for (int k = 0; k < 2; ++k) {
      const int sign = paired_difference(mine[k], theirs[k]).sign;
      const std::string& cell = cells[1 + k];
      EXPECT_EQ(cell.find("+P") != std::string::npos, sign < 0) << cell;
      EXPECT_EQ(cell.find("-P") != std::string::npos, sign > 0) << cell;
      marked += sign != 0;
    }
    EXPECT_EQ(cells[3].find('P'), std::string::npos) << "Random's cells carry no marks: " << cells[3];
  }
  EXPECT_GT(marked, 0) << "no bank separated the two distances: the test checks nothing";
  // The same distance on both sides: never a mark; a distance the bank lacks: a clear error.
  o.against_variant = "truth";
  Bank b = random_bank(12, 1, false);
  b.distances["truth"] = b.distances["paper"];
  const auto same = bench_tables({b}, o).regret_md;
  EXPECT_EQ(same.find("+P"), std::string::npos);
  EXPECT_EQ(same.find("-P"), std::string::npos);
  o.against_variant = "weights";
  EXPECT_THROW(bench_tables({b}, o), InputError);
}

TEST(BankTables, CustomCellsAreMarkedAgainstTheTunedPreset) {
  // With boms-tuned and boms-custom in one table, each custom cell's T mark is
  // the sign of its paired difference with the tuned preset over the same
  // trial seeds (a variant against the preset it would replace); the tuned
  // cells carry no T mark, and the preamble says what T means.
  BenchOptions o = four_step_options({"boms-tuned", "boms-custom", "random"});
  o.trial.custom = std::make_shared<const select::BomsConfig>(select::preset("paper"));
  o.trial.custom_label = "paper-as-custom";
  int marked = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Bank b = random_bank(12, seed, false);
    const auto t = bench_tables({b}, o);
    EXPECT_NE(t.regret_md.find("T: BOMS (tuned; in the custom rows)"), std::string::npos);
    const auto tuned = regret_table_row(b, "boms-tuned", o.trial, {2, 4}, o.trials, o.seed);
    const auto custom = regret_table_row(b, "boms-custom", o.trial, {2, 4}, o.trials, o.seed);
    const auto cells =
        row_cells(t.regret_md, "random (N = 12)");  // the dataset, tuned T = 2, 4, custom T = 2, 4
    for (int k = 0; k < 2; ++k) {
      const int sign = paired_difference(custom[k], tuned[k]).sign;
      EXPECT_EQ(cells[3 + k].find("+T") != std::string::npos, sign < 0) << cells[3 + k];
      EXPECT_EQ(cells[3 + k].find("-T") != std::string::npos, sign > 0) << cells[3 + k];
      EXPECT_EQ(cells[1 + k].find('T'), std::string::npos) << "a tuned cell marked against itself";
      marked += sign != 0;
    }
  }
  EXPECT_GT(marked, 0) << "no bank separated the two presets: the test checks nothing";
  o.methods = {"boms-custom", "random"};  // without the tuned preset: no T marks, no T in the preamble
  const auto t = bench_tables({random_bank(12, 1, false)}, o);
  EXPECT_EQ(t.regret_md.find("T: BOMS (tuned"), std::string::npos);
  EXPECT_EQ(t.regret_md.find("+T"), std::string::npos);
  EXPECT_EQ(t.regret_md.find("-T"), std::string::npos);
}

TEST(BankTables, RegretTableHasTheRequestedColumnsAndKnownCells) {
  BenchOptions o;
  o.methods = {"random", "validation", "ope"};
  o.trials = 4;
  o.trial.T = 3;
  o.trial.K = 3;
  o.at = {1, 3, 20};  // 20 > T is dropped
  EXPECT_EQ(table_columns(o), (std::vector<int>{1, 3}));
  Bank a = three(), b = three();
  b.dataset = "second";
  const auto t = bench_tables({a, b}, o);
  EXPECT_NE(t.regret_md.find("| dataset | Random T = 1 | Random T = 3 | Validation | OPE |"),
            std::string::npos);
  EXPECT_NE(t.regret_md.find("| hand-made (N = 3) |"), std::string::npos);
  EXPECT_NE(t.regret_md.find("| 100.0 +- 0.0 | 50.0 +- 0.0 |"), std::string::npos);  // Validation, OPE
  EXPECT_NE(t.regret_md.find("mean over datasets"), std::string::npos);
  EXPECT_NE(t.regret_csv.find("hand-made,random,3,0.0000,0.0000,0.0000,4,0,0,0,0"), std::string::npos)
      << t.regret_csv;
  EXPECT_NE(t.premise_csv.find("hand-made,paper,1.0000,"), std::string::npos);
  // Rewards: only banks with D4RL references; scores of the known picks.
  EXPECT_EQ(t.rewards_csv, "dataset,method,T,mean,sd,trials\n");  // three() has none
  Bank r = three();
  r.d4rl_random = 0;
  r.d4rl_expert = 20;  // score = 5 J
  const auto rt = bench_tables({r}, o);
  EXPECT_NE(rt.rewards_csv.find("hand-made,validation,3,0.0000,0.0000,4"), std::string::npos)
      << rt.rewards_csv;
  EXPECT_NE(rt.rewards_csv.find("hand-made,ope,3,25.0000,0.0000,4"), std::string::npos);
  EXPECT_NE(rt.rewards_csv.find("hand-made,random,3,50.0000,0.0000,4"), std::string::npos);
  EXPECT_NE(rt.rewards_csv.find("hand-made,best,0,50.0000"), std::string::npos);
  // The same picks' scores under --normalize range: the rewards do not depend on it.
  BenchOptions ro = o;
  ro.trial.normalization = Normalization::range;
  const auto rr = bench_tables({r}, ro);
  EXPECT_EQ(rr.rewards_csv, rt.rewards_csv);
  EXPECT_NE(rr.regret_md.find("Range-normalized regret"), std::string::npos);
  EXPECT_EQ(rt.regret_md.find("Range-normalized"), std::string::npos);
  // Curves: every t = 1..T for every bank and method.
  EXPECT_EQ(std::count(t.curves_csv.begin(), t.curves_csv.end(), '\n'), 1 + 2 * 3 * 3);
  EXPECT_NE(t.curves_csv.find("hand-made,validation,2,100.0000,0.0000"), std::string::npos);
  EXPECT_NE(t.curves_csv.find("second,random,3,0.0000,0.0000"), std::string::npos);
}

TEST(BankTables, SuccessTableScoresTheSameTrialsPicksByTheirSuccessRate) {
  // Success rates 2/3, 0 and 1/3: Validation picks candidate 1 (0 %), OPE
  // candidate 2 (33.3 %), Random with K = 3 the best-return candidate 0 once it
  // has seen all three (66.7 %), as in its regret (0 at T = 3).
  BenchOptions o;
  o.methods = {"random", "validation", "ope"};
  o.trials = 4;
  o.trial.T = 3;
  o.trial.K = 3;
  o.at = {3};
  Bank b = three();
  EXPECT_FALSE(b.has_successes());
  EXPECT_TRUE(std::isnan(b.candidates[0].success_rate()));
  EXPECT_THROW(success_table_row(b, "ope", o.trial, {3}, 2, 0), InputError);
  EXPECT_EQ(bench_tables({b}, o).success_csv, "dataset,method,T,mean,sd,trials\n");  // no successes, no rows
  b.candidates[0].successes = {1, 1, 0};
  b.candidates[1].successes = {0, 0, 0};
  EXPECT_FALSE(b.has_successes());  // candidate 2 has none: the bank has no success table
  b.candidates[2].successes = {0, 1, 0};
  ASSERT_TRUE(b.has_successes());
  EXPECT_NEAR(success_table_row(b, "ope", o.trial, {1, 3}, 2, 0)[1].mean, 100.0 / 3, 1e-9);
  const auto t = bench_tables({b}, o);
  EXPECT_NE(t.success_csv.find("hand-made,validation,3,0.0000,0.0000,4"), std::string::npos) << t.success_csv;
  EXPECT_NE(t.success_csv.find("hand-made,ope,3,33.3333,0.0000,4"), std::string::npos);
  EXPECT_NE(t.success_csv.find("hand-made,random,3,66.6667,0.0000,4"), std::string::npos);
  EXPECT_NE(t.success_csv.find("hand-made,best,0,66.6667"), std::string::npos);
  EXPECT_NE(t.success_csv.find("hand-made,max,0,66.6667"), std::string::npos);
  EXPECT_NE(t.success_md.find("| 66.7 | 66.7 |"), std::string::npos) << t.success_md;
  // The picks behind both tables are the same: regret 0 where the success rate is candidate 0's.
  EXPECT_EQ(run_trial_picks(b, "validation", o.trial, 1), std::vector<int>(3, 1));
}

TEST(BankFile, SameDatasetBanksGetDistinctLabels) {
  std::vector<Bank> v(4, three());
  v[0].built_with["profile"] = "small";
  v[1].built_with["profile"] = "configs/banks/hopper/small-h50.toml";
  v[2].built_with["profile"] = "small";
  v[2].built_with["seed"] = "1";
  v[3].dataset = "other";
  v[0].built_with["seed"] = "0";
  disambiguate_labels(v);
  EXPECT_EQ(v[0].dataset, "hand-made-small-s0");
  EXPECT_EQ(v[1].dataset, "hand-made-small-h50");
  EXPECT_EQ(v[2].dataset, "hand-made-small-s1");
  EXPECT_EQ(v[3].dataset, "other");  // unique labels stay as they are
  std::vector<Bank> same(2, three());
  disambiguate_labels(same);
  EXPECT_NE(same[0].dataset, same[1].dataset);
}

TEST(BankFile, RoundTripsThroughJson) {
  const Bank b = three();
  write_bank(tmp("three.json"), b);
  const Bank r = read_bank(tmp("three.json"));
  EXPECT_EQ(r.dataset, b.dataset);
  EXPECT_EQ(r.built_with, b.built_with);
  ASSERT_EQ(r.n(), 3);
  EXPECT_EQ(r.candidates[2].returns, b.candidates[2].returns);
  EXPECT_EQ(r.candidates[1].holdout_mse, 0.1);
  EXPECT_EQ(r.distances.at("paper"), b.distances.at("paper"));
  EXPECT_FALSE(r.has_d4rl_scores());
  Bank s = three();
  s.d4rl_random = -20.272305;
  s.d4rl_expert = 3234.3;
  write_bank(tmp("scores.json"), s);
  const Bank rs = read_bank(tmp("scores.json"));
  EXPECT_EQ(rs.d4rl_random, s.d4rl_random);
  EXPECT_EQ(rs.d4rl_expert, s.d4rl_expert);
  EXPECT_TRUE(rs.candidates[0].successes.empty());  // optional: absent stays absent
  s.candidates[0].successes = {1, 0, 1};
  write_bank(tmp("successes.json"), s);
  EXPECT_EQ(read_bank(tmp("successes.json")).candidates[0].successes, (std::vector<int>{1, 0, 1}));
}

// The matrices under every policy survive the file; one that does not hold its
// candidate's row, or a list of the wrong length, is refused naming it.
TEST(BankFile, PolicyMatricesRoundTripAndAreChecked) {
  const Bank b = random_bank(5, 3, true);
  write_bank(tmp("matrices.json"), b);
  const Bank r = read_bank(tmp("matrices.json"));
  ASSERT_EQ(r.policy_matrices.at("paper").size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.policy_matrices.at("paper")[i], b.policy_matrices.at("paper")[i]);
  EXPECT_TRUE(read_bank(tmp("three.json")).policy_matrices.empty());  // optional: banks before 0.3 have none
  Bank bad = b;
  bad.policy_matrices["paper"][2](2, 4) += 0.5;
  try {
    parse_bank(bank_json(bad), "bank B.json");
    ADD_FAILURE() << "a matrix that does not hold its candidate's row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("policy_matrices.paper[2][2]"), std::string::npos) << e.what();
  }
  bad = b;
  bad.policy_matrices["paper"].pop_back();
  EXPECT_THROW(parse_bank(bank_json(bad), "bank B.json"), InputError);
  bad = b;
  bad.policy_matrices["flat"] = b.policy_matrices.at("paper");  // no such distance variant
  EXPECT_THROW(parse_bank(bank_json(bad), "bank B.json"), InputError);
}

// The authors' preset replays with the matrix under the first pick's policy:
// each trial equals the trial on a bank whose distances are that matrix; a
// bank whose matrices are all its distances replays as one without them.
TEST(BankTrials, AuthorsReplayUsesTheFirstPicksMatrix) {
  TrialOptions o;
  o.T = 8;
  o.K = 2;
  const Bank with = random_bank(12, 7, true);
  Bank rows_only = with;
  rows_only.policy_matrices.clear();
  int differ = 0;
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto picks = run_trial_picks(with, "boms-authors", o, s);
    Bank first = rows_only;
    first.distances["paper"] = with.policy_matrices.at("paper")[picks[0]];
    EXPECT_EQ(run_trial_picks(first, "boms-authors", o, s), picks) << "seed " << s;
    differ += run_trial_picks(rows_only, "boms-authors", o, s) != picks;
    EXPECT_EQ(run_trial_picks(with, "boms", o, s),
              run_trial_picks(rows_only, "boms", o, s))  // rows: unchanged
        << "seed " << s;
  }
  EXPECT_GT(differ, 0) << "the per-policy matrices changed no trial: the test would pass trivially";
  Bank same = rows_only;
  for (int i = 0; i < 12; ++i) same.policy_matrices["paper"].push_back(rows_only.distances["paper"]);
  for (std::uint64_t s = 0; s < 5; ++s)
    EXPECT_EQ(run_trial_picks(same, "boms-authors", o, s), run_trial_picks(rows_only, "boms-authors", o, s));
}

// Bench options that replay next to nothing: for the banks table alone.
static BenchOptions banks_table_only() {
  BenchOptions o;
  o.methods = {"random"};
  o.trials = 2;
  o.trial.T = 2;
  o.trial.K = 2;
  o.shuffles = 0;
  return o;
}

// How many candidates the stored returns cannot tell from the best: by hand on
// three candidates, then with a second one within one standard error.
TEST(BankTables, BanksTableSaysWhetherTheBestIsIdentifiable) {
  Bank b = three();  // true values 10, 0, 5; standard errors 1 / sqrt(3)
  EXPECT_EQ(within_one_se_of_best(b), 1);
  BenchOptions o = banks_table_only();
  auto t = bench_tables({b}, o);
  // F = 75 (between mean square 150 / 2, within 6 / 6): p = (1 + 2 * 75 / 6)^-3, reliability 1 - 1/75
  EXPECT_NE(
      t.banks_md.find("| hand-made | 3 | 3 | 0: 10.0 +- 0.6 | 5.0 | 1 | yes | 75.00, p < 0.001 | +0.99 |"),
      std::string::npos)
      << t.banks_md;
  b.candidates[2].returns = {9, 9.5, 10};  // 9.5 +- 0.29: 0.5 below the best, within sqrt(1/3 + 1/12) = 0.65
  EXPECT_EQ(within_one_se_of_best(b), 2);
  t = bench_tables({b}, o);
  EXPECT_NE(t.banks_md.find("| 2 | no |"), std::string::npos) << t.banks_md;
  EXPECT_NE(t.banks_csv.find("hand-made,3,3,3,0,10.0000,0.5774,9.5000,2"), std::string::npos) << t.banks_csv;
}

// The incomplete beta function against its closed forms, I_x(1, b) = 1 -
// (1 - x)^b, I_x(a, 1) = x^a and the symmetry I_x(a, b) = 1 - I_{1-x}(b, a);
// the F tail with d1 = 2 against (1 + 2 f / d2)^(-d2 / 2).
TEST(BankAnova, IncompleteBetaAndTheFTailMatchTheirClosedForms) {
  for (double x : {0.01, 0.2, 0.5, 0.9, 0.999}) {
    EXPECT_NEAR(incomplete_beta(1, 3.5, x), 1 - std::pow(1 - x, 3.5), 1e-12) << x;
    EXPECT_NEAR(incomplete_beta(4.2, 1, x), std::pow(x, 4.2), 1e-12) << x;
    EXPECT_NEAR(incomplete_beta(2.5, 7.3, x), 1 - incomplete_beta(7.3, 2.5, 1 - x), 1e-12) << x;
  }
  for (double d2 : {3.0, 30.0, 1470.0})
    for (double f : {0.1, 1.0, 4.0, 27.0})
      EXPECT_NEAR(f_upper_tail(f, 2, d2), std::pow(1 + 2 * f / d2, -d2 / 2), 1e-12) << f << " " << d2;
  EXPECT_EQ(f_upper_tail(0, 5, 5), 1.0);
  EXPECT_LT(f_upper_tail(1e6, 29, 1470), 1e-12);
  EXPECT_THROW(incomplete_beta(0, 1, 0.5), InputError);
  EXPECT_THROW(incomplete_beta(1, 1, 1.5), InputError);
}

// Candidates that differ (returns 1-3, 4-6, 7-9: F = 27 on 2 and 6 degrees of
// freedom, p = 0.001) and candidates that do not (the same returns in every
// candidate: F = 0, reliability -inf); undefined without repeated returns.
TEST(BankAnova, CandidatesThatDifferAndCandidatesThatDoNot) {
  Bank b = three();
  b.candidates = {{"a", {1, 2, 3}, 0, 0, {}}, {"b", {4, 5, 6}, 0, 0, {}}, {"c", {7, 8, 9}, 0, 0, {}}};
  auto a = candidate_anova(b);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->df1, 2);
  EXPECT_EQ(a->df2, 6);
  EXPECT_NEAR(a->f, 27.0, 1e-12);
  EXPECT_NEAR(a->p, 0.001, 1e-12);
  EXPECT_NEAR(a->reliability, 1 - 1 / 27.0, 1e-12);
  for (auto& c : b.candidates) c.returns = {1, 5, 9};
  a = candidate_anova(b);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->f, 0.0);
  EXPECT_EQ(a->p, 1.0);
  for (auto& c : b.candidates) c.returns = {3};
  EXPECT_FALSE(candidate_anova(b));  // one return each: no within-candidate spread to compare with
}

// Shared evaluation seeds pair episode k of every candidate: returns 100 k + i
// (plus a small interaction) differ by candidate far beyond the residual once
// the episodes' effect is taken out, and not at all against the episodes'
// spread when the bank says nothing of its seeds.
TEST(BankAnova, SharedEvaluationSeedsAreTestedPaired) {
  Bank b = three();
  for (int i = 0; i < 3; ++i) {
    b.candidates[i].returns.clear();
    for (int k = 0; k < 6; ++k)
      b.candidates[i].returns.push_back(100.0 * k + i + 0.1 * ((i * 7 + k * 3) % 5 - 2));
  }
  const auto independent = candidate_anova(b);
  ASSERT_TRUE(independent);
  EXPECT_FALSE(independent->paired);
  EXPECT_LT(independent->f, 0.1);
  EXPECT_EQ(independent->df2, 15);
  EXPECT_EQ(within_one_se_of_best(b), 3);  // gaps of 1 and 2 against standard errors of about 76
  b.built_with["evaluation_seeds"] = "shared";
  EXPECT_EQ(within_one_se_of_best(b), 1);  // the episode-by-episode gaps vary by 0.1 or so
  const auto paired = candidate_anova(b);
  ASSERT_TRUE(paired);
  EXPECT_TRUE(paired->paired);
  EXPECT_EQ(paired->df2, 10);
  EXPECT_GT(paired->f, 100);
  EXPECT_LT(paired->p, 1e-6);
  b.candidates[2].returns.pop_back();  // unequal counts: no pairing
  EXPECT_FALSE(candidate_anova(b)->paired);
}

// ICC(1) by ensemble on six candidates in three ensembles of two, true values
// {0, 1}, {10, 11}, {20, 21}: between mean square 200 (df 2), within 0.5
// (df 3), F = 400, ICC = 199.5 / 200.5, p = (1 + 2 F / 3)^(-3/2) (d1 = 2), and
// the interval from the F quantiles, whose d1 = 2 closed form is
// d2 / 2 (q^(-2 / d2) - 1); undefined where the groups do not split the
// candidates, or the true values do not vary within an ensemble.
TEST(BankAnova, EnsembleIccMatchesItsClosedForm) {
  Bank b = three();
  b.candidates.clear();
  for (double j : {0.0, 1.0, 10.0, 11.0, 20.0, 21.0})
    b.candidates.push_back({"p.pt", {j - 1, j, j + 1}, 0, 0, {}});
  const auto r = ensemble_icc(b, 2);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->groups, 3);
  EXPECT_NEAR(r->f, 400.0, 1e-9);
  EXPECT_NEAR(r->icc, 199.5 / 200.5, 1e-12);
  EXPECT_NEAR(r->p, std::pow(1 + 2 * 400.0 / 3, -1.5), 1e-12);
  const auto q2 = [](double q, double d2) { return d2 / 2 * (std::pow(q, -2 / d2) - 1); };
  EXPECT_NEAR(f_upper_quantile(0.025, 2, 3), q2(0.025, 3), 1e-9);
  EXPECT_NEAR(f_upper_tail(f_upper_quantile(0.025, 3, 2), 3, 2), 0.025, 1e-10);
  const double fl = 400 / q2(0.025, 3), fu = 400 * f_upper_quantile(0.025, 3, 2);
  EXPECT_NEAR(r->lo, (fl - 1) / (fl + 1), 1e-9);
  EXPECT_NEAR(r->hi, (fu - 1) / (fu + 1), 1e-9);
  EXPECT_LT(r->lo, r->icc);
  EXPECT_GT(r->hi, r->icc);
  EXPECT_FALSE(ensemble_icc(b, 4));  // 6 candidates do not split into groups of 4
  EXPECT_FALSE(ensemble_icc(b, 6));  // one group
  EXPECT_FALSE(ensemble_icc(b, 1));  // no within-ensemble spread to compare with
  EXPECT_THROW(f_upper_quantile(0, 2, 3), InputError);
  Bank flat = b;
  for (int i = 0; i < 6; ++i) flat.candidates[i].returns = {10.0 * (i / 2)};  // equal within each ensemble
  EXPECT_FALSE(ensemble_icc(flat, 2));
  // In the banks table: a column and CSV fields only when asked for, "-" where undefined.
  BenchOptions o = banks_table_only();
  b.distances.clear();
  EXPECT_EQ(bench_tables({b}, o).banks_csv.find("icc"), std::string::npos);
  o.ensemble_size = 2;
  auto t = bench_tables({b}, o);
  EXPECT_NE(t.banks_md.find("| +1.00 [+0.92, +1.00], p < 0.001 |"), std::string::npos) << t.banks_md;
  EXPECT_NE(t.banks_csv.find(",ensemble_size,icc,icc_lo,icc_hi,icc_p\n"), std::string::npos) << t.banks_csv;
  EXPECT_NE(t.banks_csv.find(",2,0.9950,"), std::string::npos) << t.banks_csv;
  o.ensemble_size = 4;
  t = bench_tables({b}, o);
  EXPECT_NE(t.banks_md.find("| - |\n"), std::string::npos) << t.banks_md;
  EXPECT_NE(t.banks_csv.find(",4,,,,\n"), std::string::npos) << t.banks_csv;
}

TEST(BankFile, MissingOrMalformedFieldsAreRefusedNamingTheField) {
  const std::string good = bank_json(three());
  auto refused = [&](const std::string& from, const std::string& to, const std::string& names) {
    std::string text = good;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    try {
      parse_bank(text, "bank B.json");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  refused("\"boms-bank/1\"", "\"boms-bank/9\"", "bank B.json.format");
  refused("\"returns\"", "\"retrns\"", "candidates[0].returns");
  refused("\"holdout_mse\": 0.1", "\"holdout_mse\": \"low\"", "candidates[1].holdout_mse");
  refused("\"holdout_mse\": 0.1", "\"holdout_mse\": -0.1", "candidates[1].holdout_mse");
  refused("\"fqe\": 3.0", "\"fqe\": null", "candidates[2].fqe");
  refused("\"policy\": \"p0.pt\"", "\"policy\": 7", "candidates[0].policy");
  refused("\"dataset\"", "\"set\"", "bank B.json.dataset");
  EXPECT_THROW(parse_bank("{not json", "bank B.json"), InputError);
  EXPECT_THROW(parse_bank("[]", "bank B.json"), InputError);
  EXPECT_THROW(read_bank(tmp("no-such-bank.json")), InputError);
  // A distance matrix of the wrong size, a negative or a non-zero diagonal entry.
  Bank b = three();
  b.distances["paper"] = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_THROW(parse_bank(bank_json(b), "bank B.json"), InputError);
  b = three();
  b.distances["paper"](0, 1) = -1;
  EXPECT_THROW(parse_bank(bank_json(b), "bank B.json"), InputError);
  b = three();
  b.distances["paper"](1, 1) = 0.5;
  EXPECT_THROW(parse_bank(bank_json(b), "bank B.json"), InputError);
  b = three();
  b.candidates[0].returns.clear();
  EXPECT_THROW(parse_bank(bank_json(b), "bank B.json"), InputError);
  // Successes: one 0/1 per stored return.
  b = three();
  b.candidates[1].successes = {1, 0};
  try {
    parse_bank(bank_json(b), "bank B.json");
    ADD_FAILURE() << "accepted 2 successes for 3 returns";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("candidates[1].successes"), std::string::npos) << e.what();
  }
  b.candidates[1].successes = {1, 2, 0};
  EXPECT_THROW(parse_bank(bank_json(b), "bank B.json"), InputError);
}
