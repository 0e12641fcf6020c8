// Batch selection (q > 1): distinct candidates, pending bookkeeping, the
// kriging-believer fantasy checked against a dense closed form, and the
// journal keeping handed-out batches across processes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "select/acquisition.hpp"
#include "select/presets.hpp"
#include "select/synthetic.hpp"
#include "select_test_util.hpp"
#include "session/session.hpp"

using namespace boms;
using namespace boms::select;
using Eigen::MatrixXd;
using Eigen::VectorXd;
namespace fs = std::filesystem;

namespace {

struct Told {
  SyntheticProblem p;
  core::Rng eval{5};
};

// A BOMS selector on a synthetic problem after `tells` single asks.
Told tell_some(BomsSelector& b, int n, int tells, bool give_rows) {
  core::Rng prng(11);
  Told t{SyntheticProblem::make(n, 2, 100.0, prng)};
  for (int k = 0; k < tells; ++k) {
    const int c = b.ask();
    VectorXd row = t.p.distances.row(c).transpose();
    b.tell(c, t.p.evaluate(c, 3, t.eval), give_rows && b.needs_row(c) ? &row : nullptr);
  }
  return t;
}

bool distinct(const std::vector<int>& v) { return std::set<int>(v.begin(), v.end()).size() == v.size(); }

// UCB argmax over candidates not in `excluded`, from a mean and a variance.
int ucb_argmax(const VectorXd& mean, const VectorXd& var, double beta, const std::vector<int>& excluded) {
  int best = -1;
  for (int j = 0; j < mean.size(); ++j) {
    if (std::find(excluded.begin(), excluded.end(), j) != excluded.end()) continue;
    const double s = mean[j] + std::sqrt(beta) * std::sqrt(std::max(0.0, var[j]));
    if (best < 0 || s > mean[best] + std::sqrt(beta) * std::sqrt(std::max(0.0, var[best]))) best = j;
  }
  return best;
}

}  // namespace

TEST(Batch, DistinctCandidatesStayPendingUntilEachIsTold) {
  core::Rng prng(3);
  SyntheticProblem p = SyntheticProblem::make(30, 2, 50.0, prng);
  BomsSelector b(30, preset("paper"), core::Rng(4), p.distances);
  auto first = b.ask_batch(4);  // no tells yet: drawn at random, distinct
  ASSERT_EQ(first.size(), 4u);
  EXPECT_TRUE(distinct(first));
  EXPECT_EQ(b.ask_batch(4), first);  // asking again hands out the same batch
  EXPECT_EQ(b.ask(), first.front());
  core::Rng er(6);
  b.tell(first[2], p.evaluate(first[2], 2, er));
  std::vector<int> left = {first[0], first[1], first[3]};
  EXPECT_EQ(b.pending_list(), left);
  auto topped = b.ask_batch(4);  // the three still out, then one new
  ASSERT_EQ(topped.size(), 4u);
  EXPECT_EQ(std::vector<int>(topped.begin(), topped.begin() + 3), left);
  EXPECT_TRUE(distinct(topped));
  EXPECT_NE(topped[3], first[2]);  // the told one is not pending
  // A tell of a candidate that was not handed out leaves the batch out.
  int other = 0;
  while (std::find(topped.begin(), topped.end(), other) != topped.end()) ++other;
  b.tell(other, p.evaluate(other, 2, er));
  EXPECT_EQ(b.pending_list(), topped);
  for (int c : topped) b.tell(c, p.evaluate(c, 2, er));
  EXPECT_TRUE(b.pending_list().empty());
  EXPECT_THROW(b.ask_batch(0), InputError);
  EXPECT_THROW(b.ask_batch(31), InputError);
  EXPECT_EQ(b.ask_batch(30).size(), 30u);  // every candidate, each once
}

TEST(Batch, SizeOneIsTheSingleAsk) {
  for (int seed = 0; seed < 5; ++seed) {
    BomsSelector a(25, preset("paper"), core::Rng(seed)), b(25, preset("paper"), core::Rng(seed));
    tell_some(a, 25, 4, true);
    tell_some(b, 25, 4, true);
    EXPECT_EQ(a.ask_batch(1), std::vector<int>{b.ask()});
  }
}

TEST(Batch, FantasyIsTheKrigingBelieverInClosedForm) {
  // With all rows known, member k+1 is the UCB argmax of the GP that also holds
  // the pending members observed at their posterior means (noise = noise floor).
  const int n = 40;
  BomsConfig cfg = preset("paper");
  core::Rng prng(11);
  SyntheticProblem p = SyntheticProblem::make(n, 2, 100.0, prng);
  BomsSelector b(n, cfg, core::Rng(8), p.distances);
  core::Rng er(5);
  for (int k = 0; k < 6; ++k) {
    const int c = b.ask();
    b.tell(c, p.evaluate(c, 3, er));
  }
  const auto batch = b.ask_batch(3);
  ASSERT_TRUE(distinct(batch));
  auto& gp = b.gp();
  std::vector<int> pts = gp.points();
  VectorXd y = gp.targets(), noise = gp.noise();
  MatrixXd rows = MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c) rows.row(c) = p.distances.row(c);
  for (int k = 1; k < 3; ++k) {
    std::vector<int> fpts = pts;
    VectorXd fy(pts.size() + k), fnoise(pts.size() + k);
    fy.head(pts.size()) = y;
    fnoise.head(pts.size()) = noise;
    auto before = test::dense_posterior(gp.kernel(), rows, pts, y, noise);
    for (int m = 0; m < k; ++m) {
      ASSERT_LT(gp.point_of(batch[m]), 0) << "this check assumes new candidates";
      fpts.push_back(batch[m]);
      fy[pts.size() + m] = before.mean[batch[m]];  // believed: the posterior mean
      fnoise[pts.size() + m] = cfg.noise_floor;
    }
    auto after = test::dense_posterior(gp.kernel(), rows, fpts, fy, fnoise);
    EXPECT_NEAR((after.mean - before.mean).cwiseAbs().maxCoeff(), 0.0, 1e-6)
        << "the believer leaves the mean as is";
    for (int m = 0; m < k; ++m) EXPECT_LT(after.var[batch[m]], before.var[batch[m]]);
    const double beta = ucb_beta(n, b.n_tells() + 1 + k, cfg.acquisition.delta) * cfg.acquisition.beta_scale;
    std::vector<int> excluded(batch.begin(), batch.begin() + k);
    EXPECT_EQ(batch[k], ucb_argmax(after.mean, after.var, beta, excluded)) << "member " << k;
  }
}

TEST(Batch, PendingWithoutAKnownRowIsOnlyExcluded) {
  // Rows come with tells: the pending member's row is unknown, so the second
  // member is the plain acquisition's argmax among the others.
  const int n = 30;
  BomsConfig cfg = preset("paper");
  BomsSelector b(n, cfg, core::Rng(2));
  tell_some(b, n, 5, true);
  const int first = b.ask();
  ASSERT_TRUE(b.needs_row(first));
  auto& gp = b.gp();
  const VectorXd mean = gp.mean(), var = gp.variance();
  const auto batch = b.ask_batch(2);
  ASSERT_EQ(batch.front(), first);
  const double beta = ucb_beta(n, b.n_tells() + 2, cfg.acquisition.delta) * cfg.acquisition.beta_scale;
  EXPECT_EQ(batch[1], ucb_argmax(mean, var, beta, {first}));
  // A provided row turns the exclusion into a fantasy (and serves the tell).
  BomsSelector c(n, cfg, core::Rng(2));
  Told t = tell_some(c, n, 5, true);
  ASSERT_EQ(c.ask(), first);
  c.provide_row(first, t.p.distances.row(first).transpose());
  EXPECT_FALSE(c.needs_row(first));
  EXPECT_NO_THROW(c.tell(first, t.p.evaluate(first, 2, t.eval)));
}

TEST(Batch, RandomBatchesAreDistinctAndScoreRankedRefuses) {
  RandomSelector r(12, core::Rng(1));
  auto b = r.ask_batch(5);
  EXPECT_TRUE(distinct(b));
  for (int c : b) r.tell(c, Evaluation::from_returns({double(c)}));
  auto b2 = r.ask_batch(7);
  EXPECT_TRUE(distinct(b2));
  for (int c : b2) EXPECT_EQ(std::count(b.begin(), b.end(), c), 0) << "unevaluated first";
  VectorXd s(3);
  s << 1, 2, 3;
  ScoreRankedSelector v("Validation", s);
  EXPECT_EQ(v.ask_batch(1), std::vector<int>{2});
  EXPECT_THROW(v.ask_batch(2), InputError);
}

TEST(Batch, BatchesReachLowRegretInFewerRounds) {
  // Regret after R rounds of q = 4 against q = 1 on the same problems: more
  // evaluations per round must buy lower regret at equal rounds.
  double one = 0, four = 0;
  const int trials = 30, rounds = 5;
  for (int k = 0; k < trials; ++k) {
    core::Rng root(500 + k), prng = root.derive("problem");
    SyntheticProblem p = SyntheticProblem::make(150, 2, 300.0, prng);
    BomsSelector a(p.n(), preset("paper"), root.derive("sel")), b(p.n(), preset("paper"), root.derive("sel"));
    core::Rng ea = root.derive("eval"), eb = root.derive("eval");
    one += run_batch_trial(a, p, p.distances, rounds, 1, 5, ea).back() / trials;
    four += run_batch_trial(b, p, p.distances, rounds, 4, 5, eb).back() / trials;
  }
  std::printf("mean regret after %d rounds: q = 1 %.1f, q = 4 %.1f\n", rounds, one, four);
  EXPECT_LT(four, one);
}

TEST(BatchSession, HandedOutBatchSurvivesReopenAndEachTellResolvesOne) {
  const int n = 20;
  auto dir = (fs::temp_directory_path() / ("boms-batch-" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  session::SessionSpec spec;
  spec.n = n;
  spec.seed = 3;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      spec.distances_text += (j ? " " : "") + std::to_string(std::abs(i - j) / double(n));
    spec.distances_text += "\n";
  }
  spec.distances = session::parse_distances(spec.distances_text, "test", n);
  session::Session::create(dir, spec);
  auto tell = [](session::Session& s, int c) {
    session::TellInput in;
    in.candidate = c;
    in.evaluation =
        Evaluation::from_returns({100.0 - std::abs(c - 13) * 10.0, 101.0 - std::abs(c - 13) * 10.0});
    s.tell(in);
  };
  std::vector<int> batch;
  {
    auto s = session::Session::open(dir, session::Journal::Mode::write);
    tell(s, s.next());
    tell(s, s.next());
    batch = s.next_batch(4);
  }  // "crash": the process ends with four evaluations out
  std::vector<int> rest;
  {
    auto s = session::Session::open(dir, session::Journal::Mode::write);
    EXPECT_EQ(s.selector().pending_list(), batch);
    EXPECT_EQ(s.next_batch(4), batch);
    tell(s, batch[1]);
    rest = s.selector().pending_list();
    EXPECT_EQ(rest, (std::vector<int>{batch[0], batch[2], batch[3]}));
  }
  {
    auto s = session::Session::open(dir, session::Journal::Mode::read);
    EXPECT_EQ(s.selector().pending_list(), rest);
    auto j = s.summary();
    EXPECT_EQ(j["pending_all"].get<std::vector<int>>(), rest);
    EXPECT_EQ(j["tells"].get<int>(), 3);
  }
  {
    auto s = session::Session::open(dir, session::Journal::Mode::write);
    auto topped = s.next_batch(4);
    EXPECT_EQ(std::vector<int>(topped.begin(), topped.begin() + 3), rest);
    EXPECT_TRUE(distinct(topped));
    for (int c : topped) tell(s, c);
    EXPECT_TRUE(s.selector().pending_list().empty());
  }
  auto s = session::Session::open(dir, session::Journal::Mode::read);
  EXPECT_EQ(s.selector().n_tells(), 7);
  fs::remove_all(dir);
}
