// One ask/tell interface for every model-selection strategy.
//
//   int i = selector.ask();                 // same answer until the next tell
//   selector.tell(i, Evaluation::from_returns({...}), &row);
//   Recommendation r = selector.recommend();
//
// Batch selection (several evaluations in parallel): ask_batch(q) hands out q
// distinct candidates; they stay pending until each is told, and a later
// ask_batch(q) tops the pending set up to q again (asynchronous batches).
//
// Candidates are indices 0..N-1. BOMS needs the distance row d(M_i, .) the
// first time candidate i is told, unless it was built with the full N x N
// distance matrix.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "select/acquisition.hpp"
#include "select/gaussian_process.hpp"
#include "select/hyperparameters.hpp"

namespace boms::select {

// The result of evaluating one candidate online.
struct Evaluation {
  std::vector<double> returns;  // episode returns one by one (may be empty when mean/sem given)
  double mean = 0.0;            // mean return
  std::optional<double> sem;    // standard error of the mean, when known
  int episodes = 0;             // episodes behind the mean

  // From K episode returns; sem = sample std / sqrt(K) when K >= 2.
  static Evaluation from_returns(std::vector<double> returns);
  // From a mean and its standard error (Ax-style); episodes counted as 1.
  static Evaluation from_mean_sem(double mean, double sem);
};

struct Recommendation {
  int candidate = -1;           // -1 before any evaluation
  double observed_mean = NAN;   // mean of all returns observed for it
  double posterior_mean = NAN;  // GP posterior mean (raw units), NaN for non-GP selectors
};

// What a selector knows about one candidate after its tells.
struct CandidateRecord {
  int tells = 0;
  int episodes = 0;
  double sum = 0.0;        // sum of episode means weighted by episodes
  double precision = 0.0;  // sum of 1/sem^2 (when all sems known)
  double weighted = 0.0;   // sum of mean/sem^2
  bool all_sem_known = true;
  std::vector<double> returns;             // every episode return seen
  std::vector<double> tell_means;          // each tell's mean, in order (repeats = "separate")
  double mean() const;                     // pooled mean
  std::optional<double> variance() const;  // variance of the pooled mean, when known
};

enum class RecommendMode { best_observed, posterior_mean };
RecommendMode parse_recommend_mode(const std::string& s);  // best_observed | posterior_mean
std::string to_string(RecommendMode m);

class Selector {
 public:
  explicit Selector(int n_candidates);
  virtual ~Selector() = default;
  virtual std::string name() const = 0;
  // The next candidate to evaluate. Asking again before a tell gives the same answer.
  int ask();
  // q distinct candidates to evaluate in parallel: the pending ones first, then
  // new ones until q are pending (1 <= q <= N). A tell resolves one of them.
  std::vector<int> ask_batch(int q);
  // Records an evaluation. Validates index, values and row before changing any state.
  void tell(int candidate, const Evaluation& e, const Eigen::VectorXd* row = nullptr);
  virtual Recommendation recommend() const = 0;
  // True when tell(candidate) must come with a distance row.
  virtual bool needs_row(int candidate) const { return false; }
  // False for selectors that choose without online evaluations (Validation, OPE).
  virtual bool spends_budget() const { return true; }

  int n_candidates() const { return n_; }
  int n_tells() const { return n_tells_; }
  const std::vector<CandidateRecord>& records() const { return records_; }
  const std::vector<int>& history() const { return history_; }  // told candidates in order
  // The first pending candidate (the answer of ask()), if any.
  std::optional<int> pending() const {
    return pending_.empty() ? std::nullopt : std::optional<int>(pending_.front());
  }
  const std::vector<int>& pending_list() const { return pending_; }  // handed out, not yet told
  // Journal replay: makes c the pending answer of ask() (as recorded earlier).
  void restore_pending(int candidate);
  // Journal replay of a batch: makes `candidates` (distinct) the pending batch.
  void restore_pending_batch(const std::vector<int>& candidates);

 protected:
  virtual int choose() = 0;
  // One more member of a batch, distinct from `pending` (never empty here).
  // Selectors without a batch rule refuse batches.
  virtual int choose_batch_member(const std::vector<int>& pending);
  virtual void on_tell(int candidate, const Evaluation& e, const Eigen::VectorXd* row) {}
  Recommendation best_observed() const;
  int n_;

 private:
  std::vector<CandidateRecord> records_;
  std::vector<int> history_;
  std::vector<int> pending_;
  bool pending_is_batch_ = false;  // handed out by ask_batch: a tell of another candidate keeps them
  int n_tells_ = 0;
};

// Repeated evaluations of one candidate in the GP:
// - merged: one point at the pooled mean, noise noise_floor / tells; the
//   targets are standardized over the evaluated candidates (boms's default);
// - separate: each tell an observation of noise noise_floor, standardized over
//   all tells, as the BOMS authors' code registers them. For a Gaussian
//   likelihood, m observations of f(c) with noise s^2 give the same posterior
//   as their mean with noise s^2 / m, so the GP keeps one point at the mean of
//   the tells' means; what differs is the standardization (and the target: the
//   tells' mean, not the episode-weighted mean).
enum class Repeats { merged, separate };
Repeats parse_repeats(const std::string& s);  // merged | separate
std::string to_string(Repeats r);

// Where the GP's covariances come from:
// - rows: each evaluated candidate's own distance row (the paper's Algorithm 1);
// - matrix: a whole N x N matrix, symmetrized, before any evaluation (the
//   authors' code computes it once, under the first pick's policy); a bank
//   replay uses the bank's rows symmetrized, since the banks store no matrix
//   per policy; a session needs a full matrix in its distance file.
enum class DistanceSource { rows, matrix };
DistanceSource parse_distance_source(const std::string& s);  // rows | matrix
std::string to_string(DistanceSource d);

enum class LengthscaleMode { fixed, median, fitted };
enum class NoiseMode { fixed, known };
LengthscaleMode parse_lengthscale_mode(const std::string& s);  // fixed | median | fitted
NoiseMode parse_noise_mode(const std::string& s);              // fixed | known
std::string to_string(LengthscaleMode m);
std::string to_string(NoiseMode m);

struct BomsConfig {
  KernelType kernel = KernelType::rbf;
  LengthscaleMode lengthscale_mode = LengthscaleMode::median;
  double lengthscale = 1.0;  // fixed mode: the value; median/fitted: multiplier / prior centre factor
  double outputscale = 1.0;  // prior variance in standardized units (fitted mode: start)
  NoiseMode noise_mode = NoiseMode::fixed;
  double noise_floor = 1e-4;  // standardized units; fixed mode: noise per single tell
  AcquisitionConfig acquisition;
  RecommendMode recommend = RecommendMode::best_observed;
  bool allow_repeats = true;  // may ask for an already evaluated candidate
  FitOptions fit;             // fitted mode
  // Prior variance tau^2 of the coefficient on an offline score known for every
  // candidate (the FQE estimate), standardized over the N candidates: the
  // prior covariance gains tau^2 z_i z_j, so the GP learns from the evaluated
  // candidates how far (and in which direction) the score predicts the return.
  // 0 = off (the paper).
  double score_prior = 0.0;
  bool score_first =
      true;  // with score_prior > 0: the first pick is the top-scored candidate (else at random)
  // Which offline score a bank replay or a run supplies: "fqe" (needs every
  // candidate's policy, as A-OPS does) or "validation" (minus the holdout MSE,
  // free: no policy needed).
  std::string score = "fqe";
  // A kernel matrix of the evaluated candidates that is not PSD (rows under
  // different policies need not form a Euclidean distance): clip its spectrum
  // (the default; counted in gp().spectrum_clips()) or stop with an error.
  IndefiniteMode indefinite = IndefiniteMode::clip;
  // An unevaluated candidate whose posterior variance comes out negative (its
  // joint prior with the points is not PSD): clamp it to 0, or project the
  // joint matrix onto the PSD cone (GaussianProcess; counted either way in
  // gp().negative_variance_total()).
  NegativeVariance negative_variance = NegativeVariance::clamp;
  Repeats repeats = Repeats::merged;
  DistanceSource distances = DistanceSource::rows;
  bool operator==(const BomsConfig&) const = default;
};

// The posterior of every candidate in raw return units (index = candidate).
struct PosteriorSummary {
  Eigen::VectorXd mean, sd;  // N each
};

class BomsSelector : public Selector {
 public:
  // full_distances: optional N x N matrix; when given, rows come from it.
  BomsSelector(int n_candidates, BomsConfig cfg, core::Rng rng,
               std::optional<Eigen::MatrixXd> full_distances = std::nullopt);
  std::string name() const override { return "BOMS"; }
  Recommendation recommend() const override;
  bool needs_row(int candidate) const override;
  // A row known before the candidate's first tell (a session's distance file):
  // used for batch fantasies, and by the tell when it brings no row.
  void provide_row(int candidate, const Eigen::VectorXd& row);
  // The offline score of every candidate (e.g. FQE), used when score_prior > 0;
  // before the first tell. Required then: ask() refuses to go on without it.
  void set_scores(const Eigen::VectorXd& scores);
  bool has_scores() const { return scores_.size() > 0; }
  // Replaces the whole distance matrix before the first tell (symmetrized when
  // distances = "matrix"): the authors compute it under the first pick's
  // policy, so a replay asks first, then gives that policy's matrix.
  void set_full_distances(const Eigen::MatrixXd& full);
  PosteriorSummary posterior();  // raw units, all N
  GaussianProcess& gp() { return gp_; }
  const BomsConfig& config() const { return cfg_; }
  double y_mean() const { return y_mean_; }  // standardization of the points' means
  double y_std() const { return y_std_; }

 protected:
  int choose() override;
  // Kriging believer: each pending candidate whose row is known joins a copy of
  // the GP as a point observed at its posterior mean (the mean is unchanged,
  // the variance near it shrinks), then the acquisition picks among the rest.
  // A pending candidate without a known row is only excluded.
  int choose_batch_member(const std::vector<int>& pending) override;
  void on_tell(int candidate, const Evaluation& e, const Eigen::VectorXd* row) override;

 private:
  void update_model();
  std::optional<Eigen::VectorXd> known_row(int candidate) const;  // full matrix or provided row
  BomsConfig cfg_;
  core::Rng rng_;
  std::optional<Eigen::MatrixXd> full_;
  std::map<int, Eigen::VectorXd> provided_;
  // Every positive off-self entry of the points' raw rows, sorted: the median
  // lengthscale is its middle element (median_distance, without re-sorting).
  std::vector<double> sorted_distances_;
  GaussianProcess gp_;
  double y_mean_ = 0.0, y_std_ = 1.0;
  Eigen::VectorXd scores_;  // raw offline scores (empty when not given)
};

// Uniform random choice without replacement; recommends the best observed.
class RandomSelector : public Selector {
 public:
  RandomSelector(int n_candidates, core::Rng rng);
  std::string name() const override { return "Random"; }
  Recommendation recommend() const override { return best_observed(); }

 protected:
  int choose() override;
  int choose_batch_member(const std::vector<int>& pending) override;

 private:
  core::Rng rng_;
  std::vector<int> order_;
};

// Picks by a supplied score (validation: -holdout MSE; OPE: FQE value) and
// spends no online budget: ask and recommend both give the top-scored candidate.
// Random's expected recommendation when each evaluation returns a candidate's
// value exactly: the mean over all size-T subsets (drawn without repeats, as
// RandomSelector does for T <= N) of the best value in the subset. With the
// values sorted best first, candidate k (1-based) is the subset's best with
// probability C(N - k, T - 1) / C(N, T). T > N counts as N.
double random_expected_best(std::vector<double> values, int T);

class ScoreRankedSelector : public Selector {
 public:
  ScoreRankedSelector(std::string name, Eigen::VectorXd scores);
  std::string name() const override { return name_; }
  Recommendation recommend() const override;
  bool spends_budget() const override { return false; }

 protected:
  int choose() override { return top_; }

 private:
  std::string name_;
  Eigen::VectorXd scores_;
  int top_;
};

}  // namespace boms::select
