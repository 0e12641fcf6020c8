#include "bank/tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "bank/anova.hpp"
#include "core/error.hpp"

namespace boms::bank {

namespace {

std::string fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// "mean +- standard error", with the failed, clipped and negative-variance
// trials named; "n/a" when none finished.
std::string cell_text(const RegretCell& c) {
  if (c.trials == 0) return "n/a (" + std::to_string(c.failed) + " trials failed: kernel not PSD)";
  std::string s = fmt("%.1f +- %.1f", c.mean, c.se);
  if (c.failed > 0) s += " (" + std::to_string(c.failed) + " failed)";
  if (c.clipped > 0) s += " (" + std::to_string(c.clipped) + " clipped)";
  if (c.negative > 0) s += " (" + std::to_string(c.negative) + " neg. var.)";
  return s;
}

bool is_boms(const std::string& m) { return m.rfind("boms", 0) == 0; }

// The hidden cells of BOMS (paper preset) under BenchOptions::against_variant.
const char* const kAgainst = "boms@against";

// Marks of a BOMS cell against the baselines in the same table: "+R" when its
// regret is below Random's at the same T by more than 2 standard errors of the
// paired difference over the same trial seeds, "-R" when above; V for
// Validation and O for OPE (their one pick, at every T); B for the paper
// preset (in the cells of the other BOMS variants); T for the tuned preset (in
// the boms-custom cells: a variant against the preset it would replace); P for
// the paper preset under BenchOptions::against_variant (in the "boms" cells).
std::string marks(const std::string& m, int T,
                  const std::map<std::string, std::map<int, RegretCell>>& cells) {
  if (!is_boms(m)) return "";
  std::string out;
  struct Base {
    const char* name;
    const char* tag;
    const char* only_in;  // the one BOMS method whose cells carry this mark; nullptr: every other one
  };
  const Base base[] = {{"boms", "B", nullptr},   {"boms-tuned", "T", "boms-custom"},
                       {"random", "R", nullptr}, {"validation", "V", nullptr},
                       {"ope", "O", nullptr},    {kAgainst, "P", "boms"}};
  for (const auto& [name, tag, only_in] : base) {
    if (m == name || (only_in && m != only_in)) continue;
    auto it = cells.find(name);
    if (it == cells.end() || it->second.empty()) continue;
    const RegretCell& b = it->second.count(T) ? it->second.at(T) : it->second.rbegin()->second;
    const Paired p = paired_difference(cells.at(m).at(T), b);
    if (p.sign < 0) out += std::string(" +") + tag;
    if (p.sign > 0) out += std::string(" -") + tag;
  }
  return out;
}

std::string method_label(const std::string& m, const BenchOptions& o) {
  if (m == "boms") return "BOMS";
  if (m == "boms-custom") return "BOMS (" + o.trial.custom_label + ")";
  if (m == "boms-tuned") return "BOMS (tuned)";
  if (m == "boms-authors") return "BOMS (authors)";
  if (m == "boms-independent") return "BOMS (independent arms)";
  if (m == "random") return "Random";
  if (m == "validation") return "Validation";
  if (m == "ope") return "OPE";
  return m;
}

using RowFn = std::vector<RegretCell> (*)(const Bank&, const std::string&, const TrialOptions&,
                                          const std::vector<int>&, int, std::uint64_t);

// Every cell of one bank's row, method by method: a budgeted method at each T
// of `at`, a budget-free one once (at the largest T).
void each_cell(const Bank& b, const BenchOptions& o, const std::vector<int>& at, RowFn row,
               const std::function<void(const std::string& method, int T, const RegretCell&)>& f) {
  for (const auto& m : o.methods) {
    const std::vector<int> cols = spends_budget(m) ? at : std::vector<int>{at.back()};
    const auto cells = row(b, m, o.trial, cols, o.trials, o.seed);
    for (std::size_t k = 0; k < cols.size(); ++k) f(m, cols[k], cells[k]);
  }
}

// Every bank's regret cells, computed once per method for every t = 1..T (a
// budget-free method: at T only) and shared by the regret table, the curves
// and the rewards table.
using Cells = std::vector<std::map<std::string, std::map<int, RegretCell>>>;  // bank -> method -> t -> cell

Cells regret_cells(const std::vector<Bank>& banks, const BenchOptions& o) {
  Cells all(banks.size());
  std::vector<int> every(o.trial.T);
  for (int k = 0; k < o.trial.T; ++k) every[k] = k + 1;
  for (std::size_t b = 0; b < banks.size(); ++b)
    for (const auto& m : o.methods) {
      const std::vector<int> cols = spends_budget(m) ? every : std::vector<int>{o.trial.T};
      const auto cells = regret_table_row(banks[b], m, o.trial, cols, o.trials, o.seed);
      for (std::size_t k = 0; k < cols.size(); ++k) all[b][m][cols[k]] = cells[k];
    }
  if (!o.against_variant.empty()) {
    TrialOptions against = o.trial;
    against.variant = o.against_variant;
    for (std::size_t b = 0; b < banks.size(); ++b) {
      banks[b].distance(o.against_variant, "--against-kernel");  // a clear error where the bank lacks it
      const auto cells = regret_table_row(banks[b], "boms", against, every, o.trials, o.seed);
      for (std::size_t k = 0; k < every.size(); ++k) all[b][kAgainst][every[k]] = cells[k];
    }
  }
  return all;
}

// The cells of one bank's table row, method by method, at the columns `at`
// (a budget-free method once).
void each_cached(const std::map<std::string, std::map<int, RegretCell>>& cells, const BenchOptions& o,
                 const std::vector<int>& at,
                 const std::function<void(const std::string& method, int T, const RegretCell&)>& f) {
  for (const auto& m : o.methods) {
    const auto& by_t = cells.at(m);
    if (!spends_budget(m)) {
      f(m, at.back(), by_t.rbegin()->second);
      continue;
    }
    for (int T : at) f(m, T, by_t.at(T));
  }
}

}  // namespace

std::vector<int> table_columns(const BenchOptions& o) {
  std::vector<int> at;
  for (int t : o.at)
    if (t >= 1 && t <= o.trial.T) at.push_back(t);
  if (std::find(at.begin(), at.end(), o.trial.T) == at.end()) at.push_back(o.trial.T);
  std::sort(at.begin(), at.end());
  return at;
}

// The normalized-reward table (banks with D4RL references), from the same cells as the regret table.
static void rewards_part(const std::vector<Bank>& banks, const BenchOptions& o, const std::vector<int>& at,
                         const Cells& all, const std::string& head, const std::string& rule, BenchTables& t) {
  // D4RL normalized scores of the picks: linear in the raw regret, so from the same cells.
  t.rewards_md =
      "D4RL normalized score of the recommended candidate's true value (100 (J - random) / (expert - "
      "random)), "
      "mean +- standard error over " +
      std::to_string(o.trials) + " trials; 'best' is the bank's best candidate.\n\n" +
      head.substr(0, head.size()) + " best |\n" + rule + "---|\n";
  t.rewards_csv = "dataset,method,T,mean,sd,trials\n";
  for (std::size_t bi = 0; bi < banks.size(); ++bi) {
    const Bank& b = banks[bi];
    if (!b.has_d4rl_scores()) continue;
    const double best = b.candidates[b.best()].true_value();
    const double scale = regret_scale(b, o.trial.normalization);  // raw regret of a cell of 100
    std::string line = "| " + b.dataset + " (N = " + std::to_string(b.n()) + ") |";
    each_cached(all[bi], o, at, [&](const std::string& m, int T, const RegretCell& cell) {
      RegretCell score = cell;
      score.mean = b.d4rl_score(best - cell.mean * scale / 100);
      score.sd = cell.sd * scale / 100 * 100 / (b.d4rl_expert - b.d4rl_random);
      score.se = cell.se * scale / 100 * 100 / (b.d4rl_expert - b.d4rl_random);
      line += " " + cell_text(score) + " |";
      t.rewards_csv += b.dataset + "," + m + "," + std::to_string(T) + "," + fmt("%.4f", score.mean) + "," +
                       fmt("%.4f", score.sd) + "," + std::to_string(cell.trials) + "\n";
    });
    t.rewards_md += line + " " + fmt("%.1f", b.d4rl_score(best)) + " |\n";
    t.rewards_csv += b.dataset + ",best,0," + fmt("%.4f", b.d4rl_score(best)) + ",0.0000,0\n";
  }
}

// The success-rate table (banks storing episode successes), from the same trials as the regret table.
static void success_part(const std::vector<Bank>& banks, const BenchOptions& o, const std::vector<int>& at,
                         const std::string& head, const std::string& rule, BenchTables& t) {
  t.success_md =
      "Success rate (%) of the recommended candidate (the fraction of its stored episodes that met the "
      "task's "
      "success rule), mean +- standard error over " +
      std::to_string(o.trials) +
      " trials, the same trials as the regret "
      "table; 'best' is the success rate of the bank's best candidate by return, 'max' the highest in the "
      "bank.\n\n" +
      head + " best | max |\n" + rule + "---|---|\n";
  t.success_csv = "dataset,method,T,mean,sd,trials\n";
  for (const Bank& b : banks) {
    if (!b.has_successes()) continue;
    std::string line = "| " + b.dataset + " (N = " + std::to_string(b.n()) + ") |";
    each_cell(b, o, at, success_table_row, [&](const std::string& m, int T, const RegretCell& cell) {
      line += " " + cell_text(cell) + " |";
      t.success_csv += b.dataset + "," + m + "," + std::to_string(T) + "," + fmt("%.4f", cell.mean) + "," +
                       fmt("%.4f", cell.sd) + "," + std::to_string(cell.trials) + "\n";
    });
    double top = 0;
    for (const auto& c : b.candidates) top = std::max(top, 100.0 * c.success_rate());
    const double best = 100.0 * b.candidates[b.best()].success_rate();
    t.success_md += line + " " + fmt("%.1f", best) + " | " + fmt("%.1f", top) + " |\n";
    t.success_csv += b.dataset + ",best,0," + fmt("%.4f", best) + ",0.0000,0\n";
    t.success_csv += b.dataset + ",max,0," + fmt("%.4f", top) + ",0.0000,0\n";
  }
}

// The kernel premise per bank and distance variant.
static void premise_part(const std::vector<Bank>& banks, const BenchOptions& o, BenchTables& t) {
  t.premise_md =
      "Kernel premise: Spearman's rank correlation between d(i, j) (row i under candidate i's policy) and "
      "|J_i - J_j| over all ordered pairs, next to its mean over " +
      std::to_string(o.shuffles) +
      " random relabellings of J, the relabellings' 5-95% range, and the one-sided permutation (Mantel) "
      "p-value "
      "(1 + #{relabelled >= observed}) / (1 + relabellings); and locally, the mean return gap to each "
      "candidate's 3 nearest candidates over the mean gap of all pairs (below 1: near models have closer "
      "returns), with the same relabellings.\n\n| dataset | distance | Spearman | shuffled | null 5-95% | p "
      "| pairs | 3-NN gap ratio | shuffled |\n|---|---|---|---|---|---|---|---|---|\n";
  t.premise_csv =
      "dataset,variant,spearman,shuffled,null_lo,null_hi,p_value,pairs,nn_gap_ratio,nn_gap_ratio_shuffled\n";
  for (const Bank& b : banks)
    for (const auto& [variant, d] : b.distances) {
      const auto p = kernel_premise(b, variant, o.shuffles, o.seed);
      t.premise_md += "| " + b.dataset + " | " + variant + " | " + fmt("%+.3f", p.spearman) + " | " +
                      fmt("%+.3f", p.shuffled) + " | " + fmt("[%+.2f, ", p.null_lo) +
                      fmt("%+.2f]", p.null_hi) + " | " + fmt("%.4f", p.p_value) + " | " +
                      std::to_string(p.pairs) + " | " + fmt("%.2f", p.neighbour_gap) + " | " +
                      fmt("%.2f", p.neighbour_gap_shuffled) + " |\n";
      t.premise_csv += b.dataset + "," + variant + "," + fmt("%.4f", p.spearman) + "," +
                       fmt("%.4f", p.shuffled) + "," + fmt("%.4f", p.null_lo) + "," + fmt("%.4f", p.null_hi) +
                       "," + fmt("%.5f", p.p_value) + "," + std::to_string(p.pairs) + "," +
                       fmt("%.4f", p.neighbour_gap) + "," + fmt("%.4f", p.neighbour_gap_shuffled) + "\n";
    }
}

// Which distances the authors' preset gets on each bank: the matrix under the
// first pick's policy where the bank stores one per policy, else its rows.
std::string authors_note(const std::vector<Bank>& banks, const BenchOptions& o) {
  if (std::find(o.methods.begin(), o.methods.end(), "boms-authors") == o.methods.end()) return "";
  std::string with, without;
  for (const auto& b : banks)
    (b.policy_matrices.count(o.trial.variant) ? with : without) += (b.dataset + ", ");
  auto list = [](std::string s) { return s.empty() ? std::string("none") : s.substr(0, s.size() - 2); };
  return "BOMS (authors) gets one whole distance matrix before its first evaluation, symmetrized: the matrix "
         "under "
         "the first pick's policy on the banks that store one per policy (" +
         list(with) + "), else the bank's rows, each under its own policy, as an approximation (" +
         list(without) + ").\n\n";
}

namespace {
double stored_se(const BankCandidate& c) {
  const double n = static_cast<double>(c.returns.size()), m = c.true_value();
  if (n < 2) return 0.0;
  double ss = 0;
  for (double r : c.returns) ss += (r - m) * (r - m);
  return std::sqrt(ss / (n - 1) / n);
}

// The banks table's ICC(1) cell and CSV fields (with the group size) of one bank.
std::string icc_cell(const std::optional<GroupIcc>& r) {
  if (!r) return "-";
  return fmt("%+.2f", r->icc) + " [" + fmt("%+.2f", r->lo) + ", " + fmt("%+.2f", r->hi) + "], " +
         (r->p < 0.001 ? std::string("p < 0.001") : fmt("p = %.3f", r->p));
}

std::string icc_csv(const std::optional<GroupIcc>& r, int size) {
  return "," + std::to_string(size) + "," +
         (r ? fmt("%.4f", r->icc) + "," + fmt("%.4f", r->lo) + "," + fmt("%.4f", r->hi) + "," +
                  fmt("%.4g", r->p)
            : std::string(",,,"));
}

void banks_table(const std::vector<Bank>& banks, int ensemble_size, BenchTables& t) {
  t.banks_md =
      "The banks' true values: each candidate's is the mean of its stored returns, with the standard error "
      "of that mean. 'within 1 SE': candidates whose true value is within one standard error of the "
      "difference from the best's (the best included; on a paired bank, one of shared evaluation seeds, the "
      "standard error of the mean episode-by-episode gap); more than one means the best is not identifiable "
      "from the stored returns, and regret below the gaps between them is noise. 'candidates differ': a "
      "one-way analysis of variance of the stored returns by candidate, F (between over within mean square) "
      "and its p-value (paired: a bank built with shared evaluation seeds, whose episode k is the same start "
      "and noise for every candidate, is tested two-way, the episodes' effect taken out); 'reliability' of "
      "the true values is 1 - 1/F, the share of their variance that is not "
      "episode noise (at or below 0: the candidates differ no more than noise alone would make them, so no "
      "method can rank them from this bank)." +
      (ensemble_size > 0 ? " 'ICC(1) by ensemble': the share of the true values' variance between "
                           "ensembles (the candidates in contiguous groups of " +
                               std::to_string(ensemble_size) +
                               ", as a bank lists them ensemble by ensemble), with its 95% interval "
                               "(Shrout and Fleiss, 1979) and the F test's one-sided p: does a "
                               "candidate's return follow its model's ensemble?"
                         : std::string()) +
      "\n\n| dataset | N | returns per candidate | best (candidate: true value +- SE) | median | "
      "within 1 SE of the best | best identifiable | candidates differ: F, p | reliability of the true "
      "values |" +
      (ensemble_size > 0 ? " ICC(1) by ensemble [95%], p |\n|---|---|---|---|---|---|---|---|---|---|\n"
                         : "\n|---|---|---|---|---|---|---|---|---|\n");
  t.banks_csv =
      "dataset,n,returns_min,returns_max,best,best_value,best_se,median_value,within_one_se,anova_f,anova_p,"
      "reliability" +
      std::string(ensemble_size > 0 ? ",ensemble_size,icc,icc_lo,icc_hi,icc_p\n" : "\n");
  for (const auto& b : banks) {
    const int best = b.best(), k = within_one_se_of_best(b);
    const auto a = candidate_anova(b);
    const auto icc = ensemble_icc(b, ensemble_size);  // nullopt when ensemble_size is 0
    const std::string differ = !a ? "-"
                                  : fmt("%.2f, ", a->f) +
                                        (a->p < 0.001 ? std::string("p < 0.001") : fmt("p = %.3f", a->p)) +
                                        (a->paired ? " (paired)" : "");
    std::vector<double> J;
    std::size_t lo = b.candidates[0].returns.size(), hi = lo;
    for (const auto& c : b.candidates) {
      J.push_back(c.true_value());
      lo = std::min(lo, c.returns.size());
      hi = std::max(hi, c.returns.size());
    }
    std::sort(J.begin(), J.end());
    const double median = J.size() % 2 ? J[J.size() / 2] : 0.5 * (J[J.size() / 2 - 1] + J[J.size() / 2]);
    const auto& c = b.candidates[best];
    const std::string per = lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
    t.banks_md += "| " + b.dataset + " | " + std::to_string(b.n()) + " | " + per + " | " +
                  std::to_string(best) + ": " + fmt("%.1f", c.true_value()) + " +- " +
                  fmt("%.1f", stored_se(c)) + " | " + fmt("%.1f", median) + " | " + std::to_string(k) +
                  " | " + (k == 1 ? "yes" : "no") + " | " + differ + " | " +
                  (a ? fmt("%+.2f", a->reliability) : "-") + " |" +
                  (ensemble_size > 0 ? " " + icc_cell(icc) + " |\n" : "\n");
    t.banks_csv += b.dataset + "," + std::to_string(b.n()) + "," + std::to_string(lo) + "," +
                   std::to_string(hi) + "," + std::to_string(best) + "," + fmt("%.4f", c.true_value()) + "," +
                   fmt("%.4f", stored_se(c)) + "," + fmt("%.4f", median) + "," + std::to_string(k) + "," +
                   (a ? fmt("%.4f", a->f) + "," + fmt("%.4g", a->p) + "," + fmt("%.4f", a->reliability)
                      : std::string(",,")) +
                   (ensemble_size > 0 ? icc_csv(icc, ensemble_size) : std::string()) + "\n";
  }
}
}  // namespace

int within_one_se_of_best(const Bank& b) {
  const auto& best = b.candidates[b.best()];
  const double jb = best.true_value(), sb = stored_se(best);
  const bool paired = paired_returns(b);
  int k = 0;
  for (const auto& c : b.candidates) {
    double se = 0;
    if (paired) {  // the standard error of the mean of the episode-by-episode gaps
      BankCandidate gap;
      for (std::size_t e = 0; e < c.returns.size(); ++e)
        gap.returns.push_back(best.returns[e] - c.returns[e]);
      se = stored_se(gap);
    } else {
      const double s = stored_se(c);
      se = std::sqrt(s * s + sb * sb);
    }
    k += jb - c.true_value() <= se ? 1 : 0;
  }
  return k;
}

// The regret table's opening paragraph: what the cells and their marks mean.
static std::string regret_preamble(const BenchOptions& o) {
  const bool paper = o.trial.normalization == Normalization::paper;
  return std::string(paper ? "Normalized regret (0: the best candidate; 100: a return of 0)"
                           : "Range-normalized regret (0: the best candidate; 100: the worst; --normalize "
                             "range, not comparable with the paper's normalized regret)") +
         ", mean +- standard error over " + std::to_string(o.trials) + " trials (trial seeds from --seed " +
         std::to_string(o.seed) + "), K = " + std::to_string(o.trial.K) + ", BOMS distance '" +
         o.trial.variant +
         "'. In BOMS cells, +R / -R: ahead of / behind Random at the same T (lower / higher regret by more "
         "than 2 standard errors of the paired difference over the same trial seeds); V: Validation, O: OPE, "
         "B: BOMS (paper preset; in the other BOMS rows)" +
         (std::count(o.methods.begin(), o.methods.end(), "boms-custom") &&
                  std::count(o.methods.begin(), o.methods.end(), "boms-tuned")
              ? std::string(", T: BOMS (tuned; in the custom rows). ")
              : std::string(". ")) +
         (o.against_variant.empty() ? std::string()
                                    : "P (in the BOMS cells): BOMS (paper preset) with the distance '" +
                                          o.against_variant + "' instead, over the same trial seeds. ") +
         "'neg. var.': trials in which some posterior variance came out negative.\n\n";
}

BenchTables bench_tables(const std::vector<Bank>& banks, const BenchOptions& o) {
  require(!banks.empty(), "boms bench", "at least one --bank", "none");
  require(!o.methods.empty(), "--methods", "at least one method", "none");
  const auto at = table_columns(o);
  BenchTables t;
  // Header: budgeted methods x T, then the budget-free ones.
  std::string head = "| dataset |", rule = "|---|";
  for (const auto& m : o.methods) {
    if (spends_budget(m)) {
      for (int T : at) {
        head += " " + method_label(m, o) + " T = " + std::to_string(T) + " |";
        rule += "---|";
      }
    } else {
      head += " " + method_label(m, o) + " |";
      rule += "---|";
    }
  }
  t.regret_md = regret_preamble(o) + authors_note(banks, o) + head + "\n" + rule + "\n";
  t.regret_csv = "dataset,method,T,mean,sd,se,trials,failed,clipped,negative_trials,negative_variances\n";
  std::map<std::string, std::vector<double>> column_means;  // column key -> means over datasets
  std::vector<std::string> keys;
  const Cells all = regret_cells(banks, o);
  for (std::size_t bi = 0; bi < banks.size(); ++bi) {
    const Bank& b = banks[bi];
    std::map<std::string, std::map<int, RegretCell>> cells;  // method -> T -> cell, at the table's columns
    each_cached(all[bi], o, at,
                [&](const std::string& m, int T, const RegretCell& cell) { cells[m][T] = cell; });
    if (auto it = all[bi].find(kAgainst); it != all[bi].end())
      for (int T : at) cells[kAgainst][T] = it->second.at(T);
    std::string line = "| " + b.dataset + " (N = " + std::to_string(b.n()) + ") |";
    for (const auto& m : o.methods)
      for (const auto& [T, cell] : cells[m]) {
        line += " " + cell_text(cell) + marks(m, T, cells) + " |";
        t.regret_csv += b.dataset + "," + m + "," + std::to_string(T) + "," + fmt("%.4f", cell.mean) + "," +
                        fmt("%.4f", cell.sd) + "," + fmt("%.4f", cell.se) + "," +
                        std::to_string(cell.trials) + "," + std::to_string(cell.failed) + "," +
                        std::to_string(cell.clipped) + "," + std::to_string(cell.negative) + "," +
                        std::to_string(cell.negatives) + "\n";
        const std::string key = m + "/" + std::to_string(T);
        if (!column_means.count(key)) keys.push_back(key);
        if (cell.trials > 0) column_means[key].push_back(cell.mean);
      }
    t.regret_md += line + "\n";
  }
  t.curves_csv = "dataset,method,t,mean,sd\n";
  for (std::size_t bi = 0; bi < banks.size(); ++bi)
    for (const auto& m : o.methods) {
      const auto& by_t = all[bi].at(m);
      for (int k = 1; k <= o.trial.T; ++k) {
        const RegretCell& c = spends_budget(m) ? by_t.at(k) : by_t.rbegin()->second;
        t.curves_csv += banks[bi].dataset + "," + m + "," + std::to_string(k) + "," + fmt("%.4f", c.mean) +
                        "," + fmt("%.4f", c.sd) + "\n";
      }
    }
  if (banks.size() > 1) {
    std::string line = "| mean over datasets |";
    for (const auto& k : keys) {
      const auto& v = column_means[k];
      double s = 0;
      for (double x : v) s += x;
      line += " " + (v.empty() ? std::string("n/a") : fmt("%.1f", s / v.size())) + " |";
    }
    t.regret_md += line + "\n";
  }
  rewards_part(banks, o, at, all, head, rule, t);
  success_part(banks, o, at, head, rule, t);
  premise_part(banks, o, t);
  banks_table(banks, o.ensemble_size, t);
  return t;
}

}  // namespace boms::bank
