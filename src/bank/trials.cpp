#include "bank/trials.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <numeric>
#include <thread>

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

// A BOMS selector; with score_prior > 0 it gets the bank's offline scores;
// with distances = "matrix" (preset authors) the bank's rows of `variant` as
// a whole matrix (the selector symmetrizes it). Where the bank stores the
// matrix under every candidate's policy (policy_matrices), run_trial_picks
// replaces it after the first ask by the first pick's, as the authors' code
// computes it; on banks without them the symmetrized rows approximate it.
std::unique_ptr<select::Selector> boms_selector(const Bank& b, const select::BomsConfig& cfg, core::Rng rng,
                                                const std::string& variant) {
  std::optional<Eigen::MatrixXd> full;
  if (cfg.distances == select::DistanceSource::matrix) full = b.distance(variant, "--kernel");
  auto s = std::make_unique<select::BomsSelector>(b.n(), cfg, rng.derive(core::streams::selector),
                                                  std::move(full));
  if (cfg.score_prior > 0) s->set_scores(bank_scores(b, cfg.score == "validation"));
  return s;
}

// The paper preset with a lengthscale of 1e-6 x the median distance: no
// covariance between distinct candidates (the kernel of two candidates at the
// median distance is exp(-1e12 / 2)), so GP-UCB on independent arms. Its row
// beside the paper preset's says what the model distance adds to selection.
select::BomsConfig independent_arms() {
  select::BomsConfig c = select::preset("paper");
  c.lengthscale_mode = select::LengthscaleMode::median;
  c.lengthscale = 1e-6;
  return c;
}

std::unique_ptr<select::Selector> make_selector(const Bank& b, const std::string& method,
                                                const TrialOptions& o, core::Rng rng) {
  const int n = b.n();
  if (method == "boms" || method == "boms-tuned" || method == "boms-authors")
    return boms_selector(b,
                         select::preset(method == "boms"         ? "paper"
                                        : method == "boms-tuned" ? "tuned"
                                                                 : "authors"),
                         rng, o.variant);
  if (method == "boms-independent") return boms_selector(b, independent_arms(), rng, o.variant);
  if (method == "boms-custom") {
    if (!o.custom)
      throw InputError("--methods boms-custom", "a configuration (--select FILE with a [select] table)",
                       "none");
    return boms_selector(b, *o.custom, rng, o.variant);
  }
  if (method == "random")
    return std::make_unique<select::RandomSelector>(n, rng.derive(core::streams::selector));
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
  require(K >= 1 && K <= m, "bank candidate " + std::to_string(index) + ": K",
          "in [1, " + std::to_string(m) + "] (its stored returns)", std::to_string(K));
  const auto perm = rng.permutation(m);
  std::vector<double> r;
  for (int k = 0; k < K; ++k) r.push_back(c.returns[perm[k]]);
  return select::Evaluation::from_returns(r);
}

}  // namespace

std::vector<std::string> method_names() {
  return {"boms",        "boms-tuned", "boms-authors", "boms-independent",
          "boms-custom", "random",     "validation",   "ope"};
}
bool spends_budget(const std::string& m) { return m != "validation" && m != "ope"; }

Normalization normalization_from_name(const std::string& name) {
  if (name == "paper") return Normalization::paper;
  if (name == "range") return Normalization::range;
  throw InputError("--normalize",
                   "paper (100 x regret / best true value) or range (100 x regret / (best - worst))",
                   "'" + name + "'");
}

double regret_scale(const Bank& bank, Normalization n) {
  const double best = bank.candidates[bank.best()].true_value();
  if (n == Normalization::paper) {
    require(best > 0, "bank " + bank.dataset,
            "a best candidate with a positive return (the paper's normalization: 100 is a return of 0; "
            "--normalize range scores returns of any sign)",
            std::to_string(best));
    return best;
  }
  double worst = best;
  for (const auto& c : bank.candidates) worst = std::min(worst, c.true_value());
  require(best > worst, "bank " + bank.dataset,
          "candidates whose true values differ (--normalize range: 100 is the worst candidate)",
          "every true value " + std::to_string(best));
  return best - worst;
}

double normalized_regret(const Bank& bank, double regret, Normalization n) {
  return 100.0 * regret / regret_scale(bank, n);
}

std::vector<int> run_trial_picks(const Bank& bank, const std::string& method, const TrialOptions& o,
                                 std::uint64_t seed, bool* clipped, long long* negatives) {
  if (clipped) *clipped = false;
  if (negatives) *negatives = 0;
  require(o.T >= 1, "--T", ">= 1", std::to_string(o.T));
  core::Rng rng(seed);
  auto sel = make_selector(bank, method, o, rng);
  if (!spends_budget(method)) return std::vector<int>(o.T, sel->recommend().candidate);
  const bool boms = method.rfind("boms", 0) == 0;
  const Eigen::MatrixXd* d = boms ? &bank.distance(o.variant, "--kernel") : nullptr;
  core::Rng draws = rng.derive(core::streams::returns);
  std::vector<int> picks;
  auto* boms_sel = dynamic_cast<select::BomsSelector*>(sel.get());
  const auto per_policy = bank.policy_matrices.find(o.variant);
  const bool first_pick_matrix = boms_sel && boms_sel->config().distances == select::DistanceSource::matrix &&
                                 per_policy != bank.policy_matrices.end();
  for (int t = 0; t < o.T; ++t) {
    const int c = sel->ask();
    if (t == 0 && first_pick_matrix) boms_sel->set_full_distances(per_policy->second[c]);
    const auto e = draw(bank.candidates[c], o.K, draws, c);
    if (d) {
      const Eigen::VectorXd row = d->row(c).transpose();
      sel->tell(c, e, &row);
    } else {
      sel->tell(c, e);
    }
    picks.push_back(sel->recommend().candidate);
  }
  if (auto* b = dynamic_cast<select::BomsSelector*>(sel.get())) {
    if (clipped) *clipped = b->gp().spectrum_clips() > 0;
    if (negatives) *negatives = b->gp().negative_variance_total();
  }
  return picks;
}

std::vector<double> run_trial(const Bank& bank, const std::string& method, const TrialOptions& o,
                              std::uint64_t seed, bool* clipped) {
  const double best = bank.candidates[bank.best()].true_value();
  std::vector<double> regret;
  for (int p : run_trial_picks(bank, method, o, seed, clipped))
    regret.push_back(best - bank.candidates[p].true_value());
  return regret;
}

namespace {

// Mean and sd over the trials of value(pick after t evaluations) at each t in `at`.
struct TrialOutcome {
  std::vector<int> picks;
  bool clip = false, failed = false;
  long long neg = 0;
  std::exception_ptr error;  // anything but a NumericalError: rethrown after the workers finish
};

// The trials are independent (each has its own seed): run on every core,
// then read in trial order, so the cells do not depend on the thread count.
std::vector<TrialOutcome> run_trials_in_parallel(const Bank& bank, const std::string& method,
                                                 const TrialOptions& run, int trials, std::uint64_t seed) {
  std::vector<TrialOutcome> out(trials);
  auto run_range = [&](int from, int to) {
    for (int k = from; k < to; ++k) {
      try {
        out[k].picks =
            run_trial_picks(bank, method, run,
                            core::stream_seed(seed, core::streams::bank_trial, static_cast<std::uint64_t>(k)),
                            &out[k].clip, &out[k].neg);
      } catch (const NumericalError&) {
        // e.g. the paper distance's RBF kernel is not PSD on this bank: counted, not hidden
        out[k].failed = true;
      } catch (...) {
        out[k].error = std::current_exception();
        return;
      }
    }
  };
  const int workers =
      std::max(1, std::min<int>(trials, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w)
    pool.emplace_back(run_range, trials * w / workers, trials * (w + 1) / workers);
  run_range(0, trials / workers);
  for (auto& t : pool) t.join();
  for (const auto& o : out)
    if (o.error) std::rethrow_exception(o.error);
  return out;
}

std::vector<RegretCell> pick_cells(const Bank& bank, const std::string& method, const TrialOptions& o,
                                   const std::vector<int>& at, int trials, std::uint64_t seed,
                                   const std::function<double(int)>& value) {
  require(trials >= 1, "--trials", ">= 1", std::to_string(trials));
  TrialOptions run = o;
  run.T = *std::max_element(at.begin(), at.end());
  std::vector<std::vector<double>> by_t(at.size());
  std::vector<std::vector<double>> per_trial(at.size(), std::vector<double>(trials, NAN));
  int failed = 0, clipped = 0, negative = 0;
  long long negatives = 0;
  const auto out = run_trials_in_parallel(bank, method, run, trials, seed);
  for (int k = 0; k < trials; ++k) {
    if (out[k].failed) {
      ++failed;
      continue;
    }
    const std::vector<int>& picks = out[k].picks;
    const bool clip = out[k].clip;
    const long long neg = out[k].neg;
    clipped += clip;
    negative += neg > 0;
    negatives += neg;
    for (std::size_t a = 0; a < at.size(); ++a) {
      by_t[a].push_back(value(picks[at[a] - 1]));
      per_trial[a][k] = by_t[a].back();
    }
  }
  std::vector<RegretCell> cells;
  for (std::size_t a = 0; a < at.size(); ++a) {
    const auto& v = by_t[a];
    RegretCell c;
    c.values = std::move(per_trial[a]);
    c.trials = static_cast<int>(v.size());
    c.failed = failed;
    c.clipped = clipped;
    c.negative = negative;
    c.negatives = negatives;
    if (v.empty()) {
      c.mean = c.sd = NAN;
      cells.push_back(c);
      continue;
    }
    c.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double ss = 0;
    for (double x : v) ss += (x - c.mean) * (x - c.mean);
    c.sd = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
    c.se = c.sd / std::sqrt(double(v.size()));
    cells.push_back(c);
  }
  return cells;
}

}  // namespace

std::vector<RegretCell> regret_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                         const std::vector<int>& at, int trials, std::uint64_t seed) {
  const double best = bank.candidates[bank.best()].true_value();
  const double scale = regret_scale(bank, o.normalization);
  return pick_cells(bank, method, o, at, trials, seed,
                    [&](int p) { return 100.0 * (best - bank.candidates[p].true_value()) / scale; });
}

std::vector<RegretCell> success_table_row(const Bank& bank, const std::string& method, const TrialOptions& o,
                                          const std::vector<int>& at, int trials, std::uint64_t seed) {
  require(bank.has_successes(), "bank " + bank.dataset + ": success rates",
          "every candidate's episode successes (a task with a success rule; banks built before successes "
          "were stored lack them)",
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

Paired paired_difference(const RegretCell& a, const RegretCell& b) {
  require(a.values.size() == b.values.size(), "paired comparison", "cells of the same trials",
          std::to_string(a.values.size()) + " and " + std::to_string(b.values.size()) + " trials");
  std::vector<double> d;
  for (std::size_t k = 0; k < a.values.size(); ++k)
    if (std::isfinite(a.values[k]) && std::isfinite(b.values[k])) d.push_back(a.values[k] - b.values[k]);
  Paired p;
  p.trials = static_cast<int>(d.size());
  if (d.empty()) return p;
  p.mean = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
  double ss = 0;
  for (double x : d) ss += (x - p.mean) * (x - p.mean);
  p.se = d.size() > 1 ? std::sqrt(ss / (d.size() - 1) / d.size()) : 0.0;
  if (p.mean + 2 * p.se < 0) p.sign = -1;
  if (p.mean - 2 * p.se > 0) p.sign = +1;
  return p;
}

Premise kernel_premise(const Bank& bank, const std::string& variant, int shuffles, std::uint64_t seed,
                       int neighbours) {
  const Eigen::MatrixXd& d = bank.distance(variant, "premise");
  const int n = bank.n();
  if (neighbours == -1) neighbours = std::min(3, n - 1);
  require(neighbours >= 1 && neighbours < n, "premise neighbours",
          "in [1, N - 1] (N = " + std::to_string(n) + ")", std::to_string(neighbours));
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
  core::Rng rng = core::Rng(seed).derive(core::streams::premise_shuffle);
  double sum = 0, gsum = 0;
  std::vector<double> null;
  int above = 0;
  for (int s = 0; s < shuffles; ++s) {
    const auto perm = rng.permutation(n);
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) v[i] = J[perm[i]];
    null.push_back(statistic(v));
    sum += null.back();
    above += null.back() >= p.spearman;
    gsum += gap_ratio(v);
  }
  p.shuffled = shuffles > 0 ? sum / shuffles : 0.0;
  p.p_value = (1.0 + above) / (1.0 + shuffles);
  if (!null.empty()) {
    std::sort(null.begin(), null.end());
    auto quantile = [&](double q) {
      return null[static_cast<std::size_t>(std::floor(q * (null.size() - 1)))];
    };
    p.null_lo = quantile(0.05);
    p.null_hi = quantile(0.95);
  }
  p.neighbour_gap_shuffled = shuffles > 0 ? gsum / shuffles : 1.0;
  return p;
}

}  // namespace boms::bank
