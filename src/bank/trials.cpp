#include "bank/trials.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "select/presets.hpp"

namespace boms::bank {

namespace {

// The bank's offline scores: minus its holdout MSEs (validation) or its FQE estimates.
Eigen::VectorXd bank_scores(const Bank& b, bool validation) {
  Eigen::VectorXd score(b.n());
  for (int i = 0; i < b.n(); ++i) score[i] = validation ? -b.candidates[i].holdout_mse : b.candidates[i].fqe;
  return score;
}

// A BOMS selector; with score_prior > 0 it gets the bank's offline scores.
std::unique_ptr<select::Selector> boms_selector(const Bank& b, const select::BomsConfig& cfg, core::Rng rng) {
  auto s = std::make_unique<select::BomsSelector>(b.n(), cfg, rng.derive("selector"));
  if (cfg.score_prior > 0) s->set_scores(bank_scores(b, cfg.score == "validation"));
  return s;
}

std::unique_ptr<select::Selector> make_selector(const Bank& b, const std::string& method, const TrialOptions& o,
                                                core::Rng rng) {
  const int n = b.n();
  if (method == "boms" || method == "boms-tuned")
    return boms_selector(b, select::preset(method == "boms" ? "paper" : "tuned"), rng);
  if (method == "boms-custom") {
    if (!o.custom) throw InputError("--methods boms-custom", "a configuration (--select FILE with a [select] table)", "none");
    return boms_selector(b, *o.custom, rng);
  }
  if (method == "random") return std::make_unique<select::RandomSelector>(n, rng.derive("selector"));
  const Eigen::VectorXd score = bank_scores(b, method == "validation");
  if (method == "validation") return std::make_unique<select::ScoreRankedSelector>("Validation", score);
  if (method == "ope") return std::make_unique<select::ScoreRankedSelector>("OPE", score);
  std::string names;
  for (const auto& m : method_names()) names += (names.empty() ? "" : ", ") + m;
  throw InputError("--methods", "one of " + names, "'" + method + "'");
}

// K of candidate c's stored returns, drawn without replacement.
select::Evaluation draw(const BankCandidate& c, int K, core::Rng& rng, int index) {
  const int m = static_cast<int>(c.returns.size());
  require(K >= 1 && K <= m, "bank candidate " + std::to_string(index) + ": K", "in [1, " + std::to_string(m) +
          "] (its stored returns)", std::to_string(K));
  const auto perm = rng.permutation(m);
  std::vector<double> r;
  for (int k = 0; k < K; ++k) r.push_back(c.returns[perm[k]]);
  return select::Evaluation::from_returns(r);
}

}  // namespace

std::vector<std::string> method_names() { return {"boms", "boms-tuned", "boms-custom", "random", "validation", "ope"}; }
bool spends_budget(const std::string& m) { return m != "validation" && m != "ope"; }

double normalized_regret(const Bank& bank, double regret) {
  const double best = bank.candidates[bank.best()].true_value();
  require(best > 0, "bank " + bank.dataset, "a best candidate with a positive return (the paper's normalization: "
          "100 is a return of 0)", std::to_string(best));
  return 100.0 * regret / best;
}

std::vector<int> run_trial_picks(const Bank& bank, const std::string& method, const TrialOptions& o, std::uint64_t seed,
                                 bool* clipped) {
  if (clipped) *clipped = false;
  require(o.T >= 1, "--T", ">= 1", std::to_string(o.T));
  core::Rng rng(seed);
  auto sel = make_selector(bank, method, o, rng);
  if (!spends_budget(method)) return std::vector<int>(o.T, sel->recommend().candidate);
  const bool boms = method == "boms" || method == "boms-tuned" || method == "boms-custom";
  const Eigen::MatrixXd* d = boms ? &bank.distance(o.variant, "--kernel") : nullptr;
  core::Rng draws = rng.derive("returns");
  std::vector<int> picks;
  for (int t = 0; t < o.T; ++t) {
    const int c = sel->ask();
    const auto e = draw(bank.candidates[c], o.K, draws, c);
    if (d) {
      const Eigen::VectorXd row = d->row(c).transpose();
      sel->tell(c, e, &row);
    } else {
      sel->tell(c, e);
    }
    picks.push_back(sel->recommend().candidate);
  }
  if (auto* b = dynamic_cast<select::BomsSelector*>(sel.get()); b && clipped) *clipped = b->gp().spectrum_clips() > 0;
  return picks;
}

std::vector<double> run_trial(const Bank& bank, const std::string& method, const TrialOptions& o, std::uint64_t seed,
                              bool* clipped) {
  const double best = bank.candidates[bank.best()].true_value();
  std::vector<double> regret;
  for (int p : run_trial_picks(bank, method, o, seed, clipped)) regret.push_back(best - bank.candidates[p].true_value());
  return regret;
}

namespace {

// Mean and sd over the trials of value(pick after t evaluations) at each t in `at`.
std::vector<RegretCell> pick_cells(const Bank& bank, const std::string& method, const TrialOptions& o,
                                   const std::vector<int>& at, int trials, std::uint64_t seed,
                                   const std::function<double(int)>& value) {
  require(trials >= 1, "--trials", ">= 1", std::to_string(trials));
  TrialOptions run = o;
  run.T = *std::max_element(at.begin(), at.end());
  std::vector<std::vector<double>> by_t(at.size());
  int failed = 0, clipped = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<int> picks;
    bool clip = false;
    try {
      picks = run_trial_picks(bank, method, run, core::stream_seed(seed, "bank-trial", static_cast<std::uint64_t>(k)), &clip);
    } catch (const NumericalError&) {
      ++failed;  // e.g. the paper distance's RBF kernel is not PSD on this bank: counted, not hidden
      continue;
    }
    clipped += clip;
    for (std::size_t a = 0; a < at.size(); ++a) by_t[a].push_back(value(picks[at[a] - 1]));
  }
  std::vector<RegretCell> cells;
  for (const auto& v : by_t) {
    RegretCell c;
    c.trials = static_cast<int>(v.size());
    c.failed = failed;
    c.clipped = clipped;
    if (v.empty()) {
      c.mean = c.sd = NAN;
      cells.push_back(c);
      continue;
    }
    c.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double ss = 0;
    for (double x : v) ss += (x - c.mean) * (x - c.mean);
    c.sd = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
    cells.push_back(c);
  }
  return cells;
}

}  // namespace

std::vector<RegretCell> regret_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                         const std::vector<int>& at, int trials, std::uint64_t seed) {
  const double best = bank.candidates[bank.best()].true_value();
  return pick_cells(bank, method, o, at, trials, seed,
                    [&](int p) { return normalized_regret(bank, best - bank.candidates[p].true_value()); });
}

std::vector<RegretCell> success_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                          const std::vector<int>& at, int trials, std::uint64_t seed) {
  require(bank.has_successes(), "bank " + bank.dataset + ": success rates",
          "every candidate's episode successes (a task with a success rule, bank built since session 15)",
          "candidates without them");
  return pick_cells(bank, method, o, at, trials, seed,
                    [&](int p) { return 100.0 * bank.candidates[p].success_rate(); });
}

namespace {
std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<int> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && x[idx[j + 1]] == x[idx[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * (i + j) + 1;  // average rank of a tie
    i = j + 1;
  }
  return r;
}
}  // namespace

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  require(x.size() == y.size() && x.size() >= 2, "spearman", "two samples of the same size >= 2",
          std::to_string(x.size()) + " and " + std::to_string(y.size()));
  const auto rx = ranks(x), ry = ranks(y);
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / rx.size();
  const double my = std::accumulate(ry.begin(), ry.end(), 0.0) / ry.size();
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

Premise kernel_premise(const Bank& bank, const std::string& variant, int shuffles, std::uint64_t seed,
                       int neighbours) {
  const Eigen::MatrixXd& d = bank.distance(variant, "premise");
  const int n = bank.n();
  if (neighbours == -1) neighbours = std::min(3, n - 1);
  require(neighbours >= 1 && neighbours < n, "premise neighbours", "in [1, N - 1] (N = " + std::to_string(n) + ")",
          std::to_string(neighbours));
  // Each candidate's nearest others by its own row (ties by index).
  std::vector<std::vector<int>> near(n);
  for (int i = 0; i < n; ++i) {
    std::vector<int> o;
    for (int j = 0; j < n; ++j)
      if (j != i) o.push_back(j);
    std::stable_sort(o.begin(), o.end(), [&](int a, int b) { return d(i, a) < d(i, b); });
    near[i].assign(o.begin(), o.begin() + neighbours);
  }
  std::vector<double> J(n);
  for (int i = 0; i < n; ++i) J[i] = bank.candidates[i].true_value();
  // The all-pairs mean gap is the same under any relabelling of J: computed once.
  double all = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (j != i) all += std::abs(J[i] - J[j]) / (double(n) * (n - 1));
  auto gap_ratio = [&](const std::vector<double>& v) {
    double local = 0;
    for (int i = 0; i < n; ++i)
      for (int j : near[i]) local += std::abs(v[i] - v[j]) / (double(n) * neighbours);
    return all > 0 ? local / all : 1.0;
  };
  auto statistic = [&](const std::vector<double>& v) {
    std::vector<double> dist, gap;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) {
          dist.push_back(d(i, j));
          gap.push_back(std::abs(v[i] - v[j]));
        }
    return spearman(dist, gap);
  };
  Premise p;
  p.pairs = n * (n - 1);
  p.spearman = statistic(J);
  p.neighbours = neighbours;
  p.neighbour_gap = gap_ratio(J);
  core::Rng rng = core::Rng(seed).derive("premise-shuffle");
  double sum = 0, gsum = 0;
  for (int s = 0; s < shuffles; ++s) {
    const auto perm = rng.permutation(n);
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) v[i] = J[perm[i]];
    sum += statistic(v);
    gsum += gap_ratio(v);
  }
  p.shuffled = shuffles > 0 ? sum / shuffles : 0.0;
  p.neighbour_gap_shuffled = shuffles > 0 ? gsum / shuffles : 1.0;
  return p;
}

}  // namespace boms::bank
