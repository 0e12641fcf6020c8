#include "select/selector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>

#include "core/error.hpp"

namespace boms::select {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
// Before any ask (single or batch): a score covariate needs its scores.
void require_scores(const BomsConfig& cfg, bool have) {
  if (cfg.score_prior > 0 && !have)
    throw InputError("BOMS with score_prior > 0",
                     "offline scores of all candidates (set_scores: preset tuned's are "
                     "minus the holdout MSEs; a bank supplies its own)",
                     "none");
}
// Returns, means and standard errors beyond this magnitude would overflow the
// GP's squares and sums (1e308 squared is inf): they are refused, not stored.
constexpr double kMaxMagnitude = 1e100;

std::string short_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}
}  // namespace

Evaluation Evaluation::from_returns(std::vector<double> returns) {
  Evaluation e;
  e.episodes = static_cast<int>(returns.size());
  BOMS_REQUIRE(!returns.empty(), "evaluation", "at least one episode return", "none");
  for (std::size_t k = 0; k < returns.size(); ++k)
    BOMS_REQUIRE(std::isfinite(returns[k]) && std::abs(returns[k]) <= kMaxMagnitude,
                 "evaluation return " + std::to_string(k), "a finite number of magnitude at most 1e100",
                 short_number(returns[k]));
  double m = std::accumulate(returns.begin(), returns.end(), 0.0) / returns.size();
  e.mean = m;
  if (returns.size() >= 2) {
    double ss = 0;
    for (double r : returns) ss += (r - m) * (r - m);
    double var = ss / (returns.size() - 1);
    e.sem = std::sqrt(var / returns.size());
  }
  e.returns = std::move(returns);
  return e;
}

Evaluation Evaluation::from_mean_sem(double mean, double sem) {
  BOMS_REQUIRE(std::isfinite(mean) && std::abs(mean) <= kMaxMagnitude, "evaluation mean",
               "a finite number of magnitude at most 1e100", short_number(mean));
  BOMS_REQUIRE(std::isfinite(sem) && sem >= 0 && sem <= kMaxMagnitude, "evaluation sem",
               "a finite number in [0, 1e100]", short_number(sem));
  Evaluation e;
  e.mean = mean;
  e.sem = sem;
  e.episodes = 1;
  return e;
}

double CandidateRecord::mean() const {
  if (all_sem_known && precision > 0 && std::isfinite(precision)) return weighted / precision;
  return episodes > 0 ? sum / episodes : NAN;
}

std::optional<double> CandidateRecord::variance() const {
  if (all_sem_known && precision > 0 && std::isfinite(precision)) return 1.0 / precision;
  return std::nullopt;
}

RecommendMode parse_recommend_mode(const std::string& s) {
  if (s == "best_observed") return RecommendMode::best_observed;
  if (s == "posterior_mean") return RecommendMode::posterior_mean;
  throw InputError("recommend", "one of best_observed, posterior_mean", "'" + s + "'");
}
std::string to_string(RecommendMode m) {
  return m == RecommendMode::best_observed ? "best_observed" : "posterior_mean";
}
LengthscaleMode parse_lengthscale_mode(const std::string& s) {
  if (s == "fixed") return LengthscaleMode::fixed;
  if (s == "median") return LengthscaleMode::median;
  if (s == "fitted") return LengthscaleMode::fitted;
  throw InputError("lengthscale", "one of fixed, median, fitted", "'" + s + "'");
}
Repeats parse_repeats(const std::string& s) {
  if (s == "merged") return Repeats::merged;
  if (s == "separate") return Repeats::separate;
  throw InputError("repeats", "merged or separate", "'" + s + "'");
}
std::string to_string(Repeats r) { return r == Repeats::merged ? "merged" : "separate"; }

DistanceSource parse_distance_source(const std::string& s) {
  if (s == "rows") return DistanceSource::rows;
  if (s == "matrix") return DistanceSource::matrix;
  throw InputError("distances", "rows or matrix", "'" + s + "'");
}
std::string to_string(DistanceSource d) { return d == DistanceSource::rows ? "rows" : "matrix"; }

NoiseMode parse_noise_mode(const std::string& s) {
  if (s == "fixed") return NoiseMode::fixed;
  if (s == "known") return NoiseMode::known;
  throw InputError("noise", "one of fixed, known", "'" + s + "'");
}
std::string to_string(LengthscaleMode m) {
  return m == LengthscaleMode::fixed ? "fixed" : m == LengthscaleMode::median ? "median" : "fitted";
}
std::string to_string(NoiseMode m) { return m == NoiseMode::fixed ? "fixed" : "known"; }

// ---------------------------------------------------------------- Selector

Selector::Selector(int n) : n_(n), records_(n > 0 ? n : 0) {
  BOMS_REQUIRE(n > 0, "selector", "at least one candidate", std::to_string(n));
}

int Selector::ask() {
  if (pending_.empty()) {
    pending_ = {choose()};
    pending_is_batch_ = false;
  }
  return pending_.front();
}

std::vector<int> Selector::ask_batch(int q) {
  BOMS_REQUIRE(q >= 1 && q <= n_, "ask: batch size q",
               "1 to " + std::to_string(n_) + " (the number of candidates)", std::to_string(q));
  if (pending_.empty()) ask();
  while (static_cast<int>(pending_.size()) < q) {
    const int c = choose_batch_member(pending_);
    if (c < 0 || c >= n_ || std::find(pending_.begin(), pending_.end(), c) != pending_.end())
      throw NumericalError(name() + " batch", "a candidate not already pending", std::to_string(c));
    pending_.push_back(c);
    pending_is_batch_ = true;
  }
  return pending_;
}

int Selector::choose_batch_member(const std::vector<int>&) {
  throw InputError(name() + " selector", "batch size 1 (it has no rule for batches)", "a batch");
}

void Selector::restore_pending(int c) {
  BOMS_REQUIRE(c >= 0 && c < n_, "restore_pending: candidate", "an index in [0, " + std::to_string(n_) + ")",
               std::to_string(c));
  pending_ = {c};
  pending_is_batch_ = false;
}

void Selector::restore_pending_batch(const std::vector<int>& cs) {
  BOMS_REQUIRE(!cs.empty(), "restore_pending_batch", "at least one candidate", "none");
  for (std::size_t k = 0; k < cs.size(); ++k) {
    BOMS_REQUIRE(cs[k] >= 0 && cs[k] < n_, "restore_pending_batch: candidate",
                 "an index in [0, " + std::to_string(n_) + ")", std::to_string(cs[k]));
    BOMS_REQUIRE(std::find(cs.begin(), cs.begin() + k, cs[k]) == cs.begin() + k, "restore_pending_batch",
                 "distinct candidates", "candidate " + std::to_string(cs[k]) + " twice");
  }
  pending_ = cs;
  pending_is_batch_ = cs.size() > 1;
}

void Selector::tell(int c, const Evaluation& e, const VectorXd* row) {
  BOMS_REQUIRE(c >= 0 && c < n_, "tell: candidate", "an index in [0, " + std::to_string(n_) + ")",
               std::to_string(c));
  BOMS_REQUIRE(std::isfinite(e.mean), "tell: mean return of candidate " + std::to_string(c),
               "a finite number", std::to_string(e.mean));
  for (std::size_t k = 0; k < e.returns.size(); ++k)
    if (!std::isfinite(e.returns[k]))
      throw InputError("tell: return " + std::to_string(k) + " of candidate " + std::to_string(c),
                       "a finite number", std::to_string(e.returns[k]));
  if (e.sem)
    BOMS_REQUIRE(std::isfinite(*e.sem) && *e.sem >= 0, "tell: sem of candidate " + std::to_string(c),
                 "a finite number >= 0", std::to_string(*e.sem));
  BOMS_REQUIRE(e.episodes >= 1, "tell: episodes of candidate " + std::to_string(c), ">= 1",
               std::to_string(e.episodes));
  if (row) {
    BOMS_REQUIRE(row->size() == n_, "tell: distance row of candidate " + std::to_string(c),
                 std::to_string(n_) + " entries", std::to_string(row->size()));
    for (int j = 0; j < n_; ++j)
      if (!(std::isfinite((*row)[j]) && (*row)[j] >= 0))
        throw InputError("tell: distance row of candidate " + std::to_string(c), "finite distances >= 0",
                         "entry " + std::to_string(j) + " = " + std::to_string((*row)[j]));
  } else if (needs_row(c)) {
    throw InputError("tell: candidate " + std::to_string(c), "its distance row d(M_i, M_j) for all j",
                     "no row (first evaluation of this candidate)");
  }
  CandidateRecord& r = records_[c];
  r.tells++;
  r.episodes += e.episodes;
  r.sum += e.mean * e.episodes;
  if (e.sem && *e.sem > 0) {
    r.precision += 1.0 / (*e.sem * *e.sem);
    r.weighted += e.mean / (*e.sem * *e.sem);
  } else {
    r.all_sem_known = false;
  }
  r.returns.insert(r.returns.end(), e.returns.begin(), e.returns.end());
  r.tell_means.push_back(e.mean);
  history_.push_back(c);
  ++n_tells_;
  // A tell resolves its pending entry. A single ask is re-planned after any
  // tell; the other members of a handed-out batch stay handed out.
  if (auto it = std::find(pending_.begin(), pending_.end(), c); it != pending_.end())
    pending_.erase(it);
  else if (!pending_is_batch_)
    pending_.clear();
  if (pending_.empty()) pending_is_batch_ = false;
  on_tell(c, e, row);
}

Recommendation Selector::best_observed() const {
  Recommendation rec;
  for (int j = 0; j < n_; ++j) {
    if (records_[j].tells == 0) continue;
    double m = records_[j].mean();
    if (rec.candidate < 0 || m > rec.observed_mean) {
      rec.candidate = j;
      rec.observed_mean = m;
    }
  }
  return rec;
}

// ---------------------------------------------------------------- BOMS

BomsSelector::BomsSelector(int n, BomsConfig cfg, core::Rng rng, std::optional<MatrixXd> full)
    : Selector(n), cfg_(cfg), rng_(std::move(rng)), full_(std::move(full)), gp_(n) {
  gp_.set_indefinite(cfg_.indefinite);
  gp_.set_negative_variance(cfg_.negative_variance);
  if (cfg_.distances == DistanceSource::matrix) {
    if (!full_)
      throw InputError(
          "BOMS with [select] distances = \"matrix\" (preset authors)",
          "a whole N x N distance matrix before the first evaluation (a distance file holding one, or "
          "a bank)",
          "distance rows only");
    full_ = (0.5 * (*full_ + full_->transpose())).eval();
  }
  if (full_) {
    BOMS_REQUIRE(full_->rows() == n && full_->cols() == n, "full distance matrix",
                 std::to_string(n) + "x" + std::to_string(n),
                 std::to_string(full_->rows()) + "x" + std::to_string(full_->cols()));
    BOMS_REQUIRE(full_->allFinite() && (full_->array() >= 0).all(), "full distance matrix",
                 "finite entries >= 0", "a negative or non-finite entry");
  }
  BOMS_REQUIRE(cfg_.noise_floor >= 0 && std::isfinite(cfg_.noise_floor), "noise_floor", "a finite value >= 0",
               std::to_string(cfg_.noise_floor));
  BOMS_REQUIRE(cfg_.lengthscale > 0, "lengthscale", "> 0", std::to_string(cfg_.lengthscale));
  BOMS_REQUIRE(cfg_.outputscale > 0, "outputscale", "> 0", std::to_string(cfg_.outputscale));
  BOMS_REQUIRE(cfg_.score_prior >= 0 && std::isfinite(cfg_.score_prior), "score_prior", "a finite value >= 0",
               std::to_string(cfg_.score_prior));
}

void BomsSelector::set_scores(const VectorXd& s) {
  BOMS_REQUIRE(n_tells() == 0, "set_scores", "offline scores given before the first evaluation",
               std::to_string(n_tells()) + " evaluations told");
  BOMS_REQUIRE(s.size() == n_, "offline scores", std::to_string(n_) + " (one per candidate)",
               std::to_string(s.size()));
  for (int j = 0; j < n_; ++j)
    if (!std::isfinite(s[j]))
      throw InputError("offline score of candidate " + std::to_string(j), "a finite number",
                       std::to_string(s[j]));
  scores_ = s;
  if (cfg_.score_prior <= 0) return;
  const double m = s.mean();
  const double sd = n_ >= 2 ? std::sqrt((s.array() - m).square().sum() / (n_ - 1)) : 0.0;
  // All scores equal: the score says nothing, and the term is dropped.
  VectorXd z = sd > 1e-12 * std::max(1.0, std::abs(m)) ? VectorXd((s.array() - m) / sd) : VectorXd::Zero(n_);
  gp_.set_score_term(z, cfg_.score_prior);
}

bool BomsSelector::needs_row(int c) const { return !full_ && gp_.point_of(c) < 0 && !provided_.count(c); }

void BomsSelector::provide_row(int c, const VectorXd& row) {
  BOMS_REQUIRE(c >= 0 && c < n_, "provide_row: candidate", "an index in [0, " + std::to_string(n_) + ")",
               std::to_string(c));
  BOMS_REQUIRE(row.size() == n_, "provide_row: distance row of candidate " + std::to_string(c),
               std::to_string(n_) + " entries", std::to_string(row.size()));
  for (int j = 0; j < n_; ++j)
    if (!(std::isfinite(row[j]) && row[j] >= 0))
      throw InputError("provide_row: distance row of candidate " + std::to_string(c), "finite distances >= 0",
                       "entry " + std::to_string(j) + " = " + std::to_string(row[j]));
  provided_[c] = row;
}

std::optional<VectorXd> BomsSelector::known_row(int c) const {
  if (full_) return VectorXd(full_->row(c).transpose());
  if (gp_.point_of(c) >= 0) return VectorXd(gp_.raw_rows().row(gp_.point_of(c)).transpose());
  if (auto it = provided_.find(c); it != provided_.end()) return it->second;
  return std::nullopt;
}

int BomsSelector::choose() {
  require_scores(cfg_, has_scores());
  if (n_tells() == 0) {
    if (cfg_.score_prior > 0 && cfg_.score_first)
      return argmax(scores_, rng_, {});  // the offline score's pick
    return rng_.integer(0, n_ - 1);      // Algorithm 1: first pick at random
  }
  VectorXd scores = acquisition_scores(cfg_.acquisition, gp_, n_tells() + 1, full_ ? &*full_ : nullptr, rng_);
  std::vector<bool> allowed;
  if (!cfg_.allow_repeats && gp_.n_points() < n_) {
    allowed.assign(n_, true);
    for (int c : gp_.points()) allowed[c] = false;
  }
  return argmax(scores, rng_, allowed);
}

int BomsSelector::choose_batch_member(const std::vector<int>& pending) {
  std::vector<bool> allowed(n_, true);
  for (int c : pending) allowed[c] = false;
  // Without evaluations the GP has no scale (lengthscale, standardization):
  // the first batch is drawn at random, like Algorithm 1's first pick.
  require_scores(cfg_, has_scores());
  if (n_tells() == 0 && cfg_.score_prior > 0 && cfg_.score_first)
    return argmax(scores_, rng_, allowed);  // the first batch: the top-scored free candidates
  if (n_tells() == 0) {
    std::vector<int> free;
    for (int c = 0; c < n_; ++c)
      if (allowed[c]) free.push_back(c);
    return free[rng_.integer(0, static_cast<int>(free.size()) - 1)];
  }
  GaussianProcess fantasy = gp_;
  for (int c : pending) {
    auto row = known_row(c);
    if (!row) continue;                         // exclusion only
    const double believed = fantasy.mean()[c];  // standardized posterior mean
    if (int p = fantasy.point_of(c); p >= 0) {
      if (cfg_.noise_floor <= 0) continue;  // a noiseless repeat adds nothing
      VectorXd noise = fantasy.noise();
      noise[p] = 1.0 / (1.0 / noise[p] + 1.0 / cfg_.noise_floor);
      fantasy.set_noise(noise);
    } else {
      fantasy.add_point(c, *row, believed, cfg_.noise_floor);
    }
  }
  if (!cfg_.allow_repeats) {
    std::vector<bool> fresh = allowed;
    for (int c : gp_.points()) fresh[c] = false;
    if (std::find(fresh.begin(), fresh.end(), true) != fresh.end()) allowed = fresh;
  }
  const int t = n_tells() + 1 + static_cast<int>(pending.size());
  VectorXd scores = acquisition_scores(cfg_.acquisition, fantasy, t, full_ ? &*full_ : nullptr, rng_);
  return argmax(scores, rng_, allowed);
}

void BomsSelector::set_full_distances(const MatrixXd& full) {
  BOMS_REQUIRE(n_tells() == 0, "set_full_distances", "no tell yet", std::to_string(n_tells()) + " tells");
  BOMS_REQUIRE(full.rows() == n_ && full.cols() == n_ && full.allFinite() && (full.array() >= 0).all(),
               "full distance matrix",
               std::to_string(n_) + "x" + std::to_string(n_) + ", finite entries >= 0",
               std::to_string(full.rows()) + "x" + std::to_string(full.cols()));
  full_ = cfg_.distances == DistanceSource::matrix ? MatrixXd(0.5 * (full + full.transpose())) : full;
}

void BomsSelector::on_tell(int c, const Evaluation&, const VectorXd* row) {
  if (gp_.point_of(c) < 0) {
    const bool matrix = cfg_.distances == DistanceSource::matrix;
    VectorXd r = matrix               ? VectorXd(full_->row(c).transpose())
                 : row                ? *row
                 : provided_.count(c) ? provided_.at(c)
                                      : VectorXd(full_->row(c).transpose());
    // Targets and noise are set right after in update_model.
    gp_.add_point(c, r, 0.0, cfg_.noise_floor);
    std::vector<double> fresh;
    fresh.reserve(r.size());
    for (int j = 0; j < n_; ++j)
      if (j != c && r[j] > 0) fresh.push_back(r[j]);
    std::sort(fresh.begin(), fresh.end());
    const auto mid = static_cast<std::ptrdiff_t>(sorted_distances_.size());
    sorted_distances_.insert(sorted_distances_.end(), fresh.begin(), fresh.end());
    std::inplace_merge(sorted_distances_.begin(), sorted_distances_.begin() + mid, sorted_distances_.end());
  }
  update_model();
}

void BomsSelector::update_model() {
  const auto& pts = gp_.points();
  const int t = static_cast<int>(pts.size());
  VectorXd m(t);
  if (cfg_.repeats == Repeats::separate) {
    // Every tell an observation: standardized over all tells; a point's target is its tells' mean.
    std::vector<double> all;
    for (int p = 0; p < t; ++p) {
      const auto& tm = records()[pts[p]].tell_means;
      all.insert(all.end(), tm.begin(), tm.end());
      m[p] = std::accumulate(tm.begin(), tm.end(), 0.0) / tm.size();
    }
    y_mean_ = std::accumulate(all.begin(), all.end(), 0.0) / all.size();
    y_std_ = 1.0;
    if (all.size() >= 2) {
      double ss = 0;
      for (double x : all) ss += (x - y_mean_) * (x - y_mean_);
      const double sd = std::sqrt(ss / (all.size() - 1));
      if (sd >= 1e-8) y_std_ = sd;
    }
  } else {
    for (int p = 0; p < t; ++p) m[p] = records()[pts[p]].mean();
    y_mean_ = m.mean();
    y_std_ = 1.0;
    if (t >= 2) {
      double sd = std::sqrt((m.array() - y_mean_).square().sum() / (t - 1));
      if (sd >= 1e-8) y_std_ = sd;
    }
  }
  VectorXd y = (m.array() - y_mean_) / y_std_;
  VectorXd noise(t);
  for (int p = 0; p < t; ++p) {
    const CandidateRecord& r = records()[pts[p]];
    auto v = r.variance();
    if (cfg_.noise_mode == NoiseMode::known && v)
      noise[p] = std::max(cfg_.noise_floor, *v / (y_std_ * y_std_));
    else
      noise[p] = cfg_.noise_floor / r.tells;
  }
  Kernel k;
  k.type = cfg_.kernel;
  k.outputscale = cfg_.outputscale;
  k.lengthscale = cfg_.lengthscale;
  if (cfg_.lengthscale_mode != LengthscaleMode::fixed) {
    // = median_distance(gp_.raw_rows(), pts), kept sorted as points arrive
    const double med = sorted_distances_.empty() ? 1.0 : sorted_distances_[sorted_distances_.size() / 2];
    k.lengthscale = cfg_.lengthscale * med;
  }
  if (cfg_.lengthscale_mode == LengthscaleMode::fitted && t >= 3) {
    MatrixXd dtt(t, t);
    for (int q = 0; q < t; ++q) dtt.col(q) = gp_.distances().col(pts[q]);
    FitOptions opt = cfg_.fit;
    opt.lengthscale.center = k.lengthscale;
    opt.fit_noise = cfg_.noise_mode == NoiseMode::fixed;
    VectorXd known = opt.fit_noise ? VectorXd::Zero(t) : noise;
    core::Rng fit_rng = rng_.derive(core::streams::fit, n_tells());
    MatrixXd extra;
    if (gp_.score_variance() > 0) {
      VectorXd zt(t);
      for (int p = 0; p < t; ++p) zt[p] = gp_.score()[pts[p]];
      extra = gp_.score_variance() * zt * zt.transpose();
    }
    FitResult fr = fit_hyperparameters(k, cfg_.noise_floor, dtt, y, known, opt, fit_rng,
                                       extra.size() ? &extra : nullptr);
    k = fr.kernel;
    if (opt.fit_noise) noise.setConstant(std::max(fr.noise, cfg_.noise_floor));
  }
  gp_.set_kernel(k);
  gp_.set_noise(noise);
  gp_.set_targets(y);
}

PosteriorSummary BomsSelector::posterior() {
  PosteriorSummary s;
  s.mean = (gp_.mean().array() * y_std_ + y_mean_).matrix();
  s.sd = (gp_.variance().array().sqrt() * y_std_).matrix();
  return s;
}

Recommendation BomsSelector::recommend() const {
  Recommendation rec = best_observed();
  if (rec.candidate < 0) return rec;
  auto& gp = const_cast<GaussianProcess&>(gp_);  // lazily cached posterior
  const VectorXd& mu = gp.mean();
  if (cfg_.recommend == RecommendMode::posterior_mean) {
    int best = -1;
    for (int c : gp.points())
      if (best < 0 || mu[c] > mu[best]) best = c;
    rec.candidate = best;
    rec.observed_mean = records()[best].mean();
  }
  rec.posterior_mean = mu[rec.candidate] * y_std_ + y_mean_;
  return rec;
}

// ---------------------------------------------------------------- Random

RandomSelector::RandomSelector(int n, core::Rng rng) : Selector(n), rng_(std::move(rng)) {
  order_ = rng_.permutation(n);
}

int RandomSelector::choose() {
  for (int c : order_)
    if (records()[c].tells == 0) return c;
  return order_[rng_.integer(0, n_ - 1)];  // all evaluated: repeat uniformly
}

int RandomSelector::choose_batch_member(const std::vector<int>& pending) {
  auto is_pending = [&](int c) { return std::find(pending.begin(), pending.end(), c) != pending.end(); };
  for (int c : order_)
    if (records()[c].tells == 0 && !is_pending(c)) return c;
  std::vector<int> free;
  for (int c : order_)
    if (!is_pending(c)) free.push_back(c);
  return free[rng_.integer(0, static_cast<int>(free.size()) - 1)];
}

double random_expected_best(std::vector<double> v, int T) {
  const int n = static_cast<int>(v.size());
  BOMS_REQUIRE(n >= 1 && T >= 1, "random_expected_best", "at least one value and T >= 1",
               std::to_string(n) + " values, T = " + std::to_string(T));
  T = std::min(T, n);
  std::sort(v.begin(), v.end(), std::greater<double>());
  auto lchoose = [](int a, int b) {
    return std::lgamma(a + 1.0) - std::lgamma(b + 1.0) - std::lgamma(a - b + 1.0);
  };
  const double all = lchoose(n, T);
  double e = 0;
  for (int k = 1; k <= n - T + 1; ++k) e += v[k - 1] * std::exp(lchoose(n - k, T - 1) - all);
  return e;
}

// ---------------------------------------------------------------- ScoreRanked

ScoreRankedSelector::ScoreRankedSelector(std::string name, VectorXd scores)
    : Selector(static_cast<int>(scores.size())), name_(std::move(name)), scores_(std::move(scores)) {
  for (int j = 0; j < scores_.size(); ++j)
    BOMS_REQUIRE(std::isfinite(scores_[j]), name_ + " score of candidate " + std::to_string(j),
                 "a finite number", std::to_string(scores_[j]));
  scores_.maxCoeff(&top_);
}

Recommendation ScoreRankedSelector::recommend() const {
  Recommendation rec;
  rec.candidate = top_;
  if (records()[top_].tells > 0) rec.observed_mean = records()[top_].mean();
  return rec;
}

}  // namespace boms::select
