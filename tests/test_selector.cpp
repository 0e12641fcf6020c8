#include <gtest/gtest.h>

#include <numeric>
#include <set>

#include "core/config.hpp"
#include "core/error.hpp"
#include "select/presets.hpp"
#include "select/synthetic.hpp"

using namespace boms;
using namespace boms::select;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Mean regret at T over `trials` seeded synthetic problems.
double mean_regret(const std::string& who, int T, int trials, bool shuffled) {
  double total = 0;
  for (int k = 0; k < trials; ++k) {
    core::Rng root(1000 + k);
    core::Rng prng = root.derive("problem");
    SyntheticProblem p = SyntheticProblem::make(150, 2, 300.0, prng);
    core::Rng srng = root.derive("shuffle");
    MatrixXd d = shuffled ? p.shuffled_distances(srng) : p.distances;
    core::Rng er = root.derive("eval");
    std::vector<double> r;
    if (who == "boms") {
      BomsSelector s(p.n(), preset("paper"), root.derive("sel"));
      r = run_trial(s, p, d, T, 5, er);
    } else {
      RandomSelector s(p.n(), root.derive("sel"));
      r = run_trial(s, p, d, T, 5, er);
    }
    total += r.back();
  }
  return total / trials;
}

VectorXd ones(int n) { return VectorXd::Ones(n); }

}  // namespace

TEST(Boms, BeatsRandomOnSyntheticProblemAndShuffledDistancesDoNot) {
  const double margin = 100.0;  // in return units; returns span [0, 3000]
  double boms = mean_regret("boms", 10, 50, false);
  double random = mean_regret("random", 10, 50, false);
  double broken = mean_regret("boms", 10, 50, true);
  std::printf("mean regret at T=10 over 50 trials: BOMS %.1f, Random %.1f, BOMS on shuffled distances %.1f\n",
              boms, random, broken);
  EXPECT_LT(boms, random - margin);
  EXPECT_GT(broken, random - margin) << "a kernel without information must not pass the same bar";
}

TEST(Boms, FirstPickIsUniformAndAskIsStableUntilTell) {
  std::set<int> firsts;
  for (int s = 0; s < 60; ++s) {
    BomsSelector b(10, preset("paper"), core::Rng(s));
    int a = b.ask();
    EXPECT_EQ(b.ask(), a);
    firsts.insert(a);
  }
  EXPECT_GE(firsts.size(), 8u);  // 60 draws from 10 hit nearly all of them
}

TEST(Boms, RejectsBadTellsWithClearErrors) {
  BomsSelector b(5, preset("paper"), core::Rng(1));
  VectorXd row = ones(5), short_row = ones(4);
  auto e = Evaluation::from_returns({1.0, 2.0});
  EXPECT_THROW(b.tell(5, e, &row), InputError);
  EXPECT_THROW(b.tell(-1, e, &row), InputError);
  EXPECT_THROW(b.tell(0, e, &short_row), InputError);
  try {
    b.tell(0, e, nullptr);
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("distance row"), std::string::npos) << err.what();
  }
  EXPECT_THROW(Evaluation::from_returns({1.0, NAN}), InputError);
  EXPECT_THROW(Evaluation::from_returns({INFINITY}), InputError);
  EXPECT_THROW(Evaluation::from_returns({}), InputError);
  Evaluation bad;
  bad.mean = NAN;
  bad.episodes = 1;
  EXPECT_THROW(b.tell(0, bad, &row), InputError);
  VectorXd nan_row = ones(5);
  nan_row[3] = NAN;
  EXPECT_THROW(b.tell(0, e, &nan_row), InputError);
  EXPECT_EQ(b.n_tells(), 0);  // nothing was recorded by the failed tells
  EXPECT_NO_THROW(b.tell(0, e, &row));
  EXPECT_EQ(b.n_tells(), 1);
}

TEST(Boms, RepeatedPicksMergeIntoOnePoint) {
  BomsConfig cfg = preset("paper");
  cfg.noise_mode = NoiseMode::known;
  cfg.lengthscale_mode = LengthscaleMode::fixed;
  cfg.lengthscale = 0.1;  // candidates 0 and 1 nearly independent
  BomsSelector b(4, cfg, core::Rng(1));
  VectorXd r0(4), r1(4);
  r0 << 0, 1, 2, 3;
  r1 << 1, 0, 1, 2;
  b.tell(0, Evaluation::from_returns({10, 12}), &r0);
  b.tell(1, Evaluation::from_returns({0, 2}), &r1);
  double v_before = b.gp().noise()[0];
  b.tell(0, Evaluation::from_returns({10, 12}), nullptr);  // repeat: no row needed
  EXPECT_EQ(b.gp().n_points(), 2);
  EXPECT_EQ(b.records()[0].tells, 2);
  EXPECT_EQ(b.records()[0].episodes, 4);
  EXPECT_DOUBLE_EQ(b.records()[0].mean(), 11.0);
  EXPECT_NEAR(b.gp().noise()[0], v_before / 2, 1e-12);  // two equal-precision tells halve the variance
  auto post = b.posterior();
  EXPECT_NEAR(post.mean[0], 11.0, 0.2);
  EXPECT_NEAR(post.mean[1], 1.0, 0.2);
  EXPECT_EQ(b.recommend().candidate, 0);
}

// repeats = "separate" standardizes over every tell, "merged" over the
// evaluated candidates: with tells 0 and 2 of candidate 0 and 10 of candidate
// 1, the prior mean (the posterior mean of a candidate far from both) is the
// mean of the tells, 4, against the mean of the candidates' means, 5.5; the
// points keep their means either way.
TEST(Boms, SeparateRepeatsStandardizeOverEveryTell) {
  for (auto mode : {Repeats::merged, Repeats::separate}) {
    BomsConfig cfg = preset("paper");
    cfg.lengthscale_mode = LengthscaleMode::fixed;
    cfg.lengthscale = 0.1;
    cfg.repeats = mode;
    BomsSelector b(3, cfg, core::Rng(1));
    VectorXd r0(3), r1(3);
    r0 << 0, 1, 50;
    r1 << 1, 0, 50;
    b.tell(0, Evaluation::from_mean_sem(0.0, 0.0), &r0);
    b.tell(0, Evaluation::from_mean_sem(2.0, 0.0), nullptr);
    b.tell(1, Evaluation::from_mean_sem(10.0, 0.0), &r1);
    const auto post = b.posterior();
    EXPECT_NEAR(post.mean[2], mode == Repeats::merged ? 5.5 : 4.0, 1e-6) << to_string(mode);
    EXPECT_NEAR(post.mean[0], 1.0, 1e-2);
    EXPECT_NEAR(post.mean[1], 10.0, 1e-2);
    EXPECT_EQ(b.records()[0].tell_means, (std::vector<double>{0.0, 2.0}));
  }
  EXPECT_EQ(parse_repeats("separate"), Repeats::separate);
  EXPECT_THROW(parse_repeats("both"), InputError);
}

// The authors' implementation as a preset; its whole-matrix distances are
// symmetrized and replace any row told, and it refuses to run on rows alone.
TEST(Presets, AuthorsMatchTheirCode) {
  const BomsConfig a = preset("authors");
  EXPECT_EQ(a.kernel, KernelType::matern12);  // exp(-d / 2)
  EXPECT_EQ(a.lengthscale_mode, LengthscaleMode::fixed);
  EXPECT_DOUBLE_EQ(a.lengthscale, 2.0);
  EXPECT_DOUBLE_EQ(a.noise_floor, 1.0);
  EXPECT_EQ(a.acquisition.type, AcquisitionType::ucb_constant);
  EXPECT_DOUBLE_EQ(a.acquisition.ucb_coef, 2.5);
  EXPECT_EQ(a.repeats, Repeats::separate);
  EXPECT_EQ(a.distances, DistanceSource::matrix);
  EXPECT_THROW(BomsSelector(3, a, core::Rng(1)), InputError);
  MatrixXd full(3, 3);
  full << 0, 1, 4, 3, 0, 2, 0, 2, 0;  // asymmetric
  BomsSelector b(3, a, core::Rng(1), full);
  EXPECT_FALSE(b.needs_row(0));
  VectorXd other = VectorXd::Constant(3, 9.0);
  other[1] = 0;
  b.tell(1, Evaluation::from_mean_sem(1.0, 0.1), &other);  // the matrix's row, not this one
  EXPECT_DOUBLE_EQ(b.gp().distance(0, 0), 2.0);            // (d(1, 0) + d(0, 1)) / 2
  EXPECT_DOUBLE_EQ(b.gp().distance(0, 2), 2.0);
}

TEST(Boms, FullDistanceMatrixSuppliesRows) {
  core::Rng rng(2);
  SyntheticProblem p = SyntheticProblem::make(20, 2, 0.0, rng);
  BomsConfig cfg = preset("paper");
  cfg.acquisition.type = AcquisitionType::thompson;
  BomsSelector b(20, cfg, core::Rng(3), p.distances);
  for (int t = 0; t < 5; ++t) {
    int c = b.ask();
    EXPECT_FALSE(b.needs_row(c));
    b.tell(c, p.evaluate(c, 1, rng));
  }
  EXPECT_EQ(b.n_tells(), 5);
}

TEST(Boms, PosteriorMeanRecommendationAmongEvaluated) {
  BomsConfig cfg = preset("paper");
  cfg.recommend = RecommendMode::posterior_mean;
  cfg.noise_floor = 0.5;  // heavy smoothing: the lucky single draw is discounted
  BomsSelector b(3, cfg, core::Rng(1));
  VectorXd r0(3), r1(3), r2(3);
  r0 << 0, 0.01, 5;
  r1 << 0.01, 0, 5;
  r2 << 5, 5, 0;
  b.tell(0, Evaluation::from_mean_sem(100, 1), &r0);
  b.tell(1, Evaluation::from_mean_sem(90, 1), &r1);
  b.tell(1, Evaluation::from_mean_sem(90, 1), nullptr);
  b.tell(2, Evaluation::from_mean_sem(0, 1), &r2);
  Recommendation rec = b.recommend();
  EXPECT_TRUE(rec.candidate == 0 || rec.candidate == 1);
  EXPECT_TRUE(std::isfinite(rec.posterior_mean));
  BomsSelector best(3, preset("paper"), core::Rng(1));
  best.tell(0, Evaluation::from_mean_sem(100, 1), &r0);
  best.tell(1, Evaluation::from_mean_sem(90, 1), &r1);
  EXPECT_EQ(best.recommend().candidate, 0);
  EXPECT_DOUBLE_EQ(best.recommend().observed_mean, 100.0);
}

// Random's exact expected best over all size-T subsets, against brute force
// enumeration and the RandomSelector itself.
TEST(RandomSelector, ExactExpectedBestMatchesEnumerationAndSimulation) {
  const std::vector<double> v{3.0, 10.0, -2.0, 7.0, 5.0, 1.0};
  const int n = static_cast<int>(v.size());
  for (int T = 1; T <= n; ++T) {
    double sum = 0;
    int subsets = 0;
    for (int mask = 0; mask < (1 << n); ++mask) {
      if (__builtin_popcount(mask) != T) continue;
      double best = -1e300;
      for (int i = 0; i < n; ++i)
        if (mask & (1 << i)) best = std::max(best, v[i]);
      sum += best;
      ++subsets;
    }
    EXPECT_NEAR(select::random_expected_best(v, T), sum / subsets, 1e-12) << T;
  }
  EXPECT_NEAR(select::random_expected_best(v, 1), 4.0, 1e-12);  // the plain mean
  EXPECT_DOUBLE_EQ(select::random_expected_best(v, 99), 10.0);  // T > N: sees every candidate
  double sim = 0;
  const int draws = 4000;
  for (int k = 0; k < draws; ++k) {
    select::RandomSelector r(n, core::Rng(5).derive("sim", k));
    for (int t = 0; t < 3; ++t) {
      const int i = r.ask();
      r.tell(i, select::Evaluation::from_returns({v[i]}));
    }
    sim += v[r.recommend().candidate] / draws;
  }
  EXPECT_NEAR(sim, select::random_expected_best(v, 3), 0.1);
  EXPECT_THROW(select::random_expected_best({}, 2), boms::InputError);
}

TEST(RandomSelector, UniformWithoutReplacement) {
  RandomSelector r(20, core::Rng(9));
  std::set<int> seen;
  for (int t = 0; t < 20; ++t) {
    int c = r.ask();
    EXPECT_TRUE(seen.insert(c).second) << "repeated " << c;
    r.tell(c, Evaluation::from_returns({double(c)}));
  }
  EXPECT_EQ(r.recommend().candidate, 19);
}

TEST(ScoreRanked, PicksTopScoreAndSpendsNoBudget) {
  VectorXd s(4);
  s << 0.1, 3.0, -1.0, 2.0;
  ScoreRankedSelector v("Validation", s);
  EXPECT_EQ(v.ask(), 1);
  EXPECT_EQ(v.recommend().candidate, 1);
  EXPECT_FALSE(v.spends_budget());
  VectorXd bad = s;
  bad[2] = NAN;
  EXPECT_THROW(ScoreRankedSelector("OPE", bad), InputError);
}

TEST(Presets, PaperMatchesAlgorithm1AndTomlOverrides) {
  BomsConfig p = preset("paper");
  EXPECT_EQ(p.kernel, KernelType::rbf);
  EXPECT_EQ(p.acquisition.type, AcquisitionType::ucb);
  EXPECT_EQ(p.recommend, RecommendMode::best_observed);
  EXPECT_THROW(preset("fancy"), InputError);
  auto cfg =
      core::Config::parse("[select]\npreset = \"paper\"\nkernel = \"matern12\"\nucb_coef = 5\n", "x.toml");
  BomsConfig c = config_from_toml(cfg.section("select"));
  EXPECT_EQ(c.kernel, KernelType::matern12);
  EXPECT_DOUBLE_EQ(c.acquisition.ucb_coef, 5.0);
  EXPECT_NO_THROW(cfg.check_all_used());
  auto bad = core::Config::parse("[select]\nkernle = \"rbf\"\n", "y.toml");
  config_from_toml(bad.section("select"));
  EXPECT_THROW(bad.check_all_used(), ConfigError);
  auto badv = core::Config::parse("[select]\nacquisition = \"pi\"\n", "z.toml");
  EXPECT_THROW(config_from_toml(badv.section("select")),
               ConfigError);  // as a wrong-typed or out-of-range value
  auto badr = core::Config::parse("[select]\nlengthscale = -1.0\n", "r.toml");
  EXPECT_THROW(config_from_toml(badr.section("select")), ConfigError);
  auto bads = core::Config::parse("[select]\nscore_prior = -0.5\n", "s.toml");
  EXPECT_THROW(config_from_toml(bads.section("select")), ConfigError);
  auto badn = core::Config::parse("[select]\nscore = \"mse\"\n", "n.toml");
  EXPECT_THROW(config_from_toml(badn.section("select")), ConfigError);
  auto sp = core::Config::parse("[select]\npreset = \"tuned\"\nscore_prior = 0.5\n", "t.toml");
  EXPECT_DOUBLE_EQ(config_from_toml(sp.section("select")).score_prior, 0.5);
  EXPECT_EQ(p.indefinite, IndefiniteMode::clip);
  auto ie = core::Config::parse("[select]\nindefinite = \"error\"\n", "i.toml");
  EXPECT_EQ(config_from_toml(ie.section("select")).indefinite, IndefiniteMode::error);
  auto badi = core::Config::parse("[select]\nindefinite = \"ignore\"\n", "j.toml");
  EXPECT_THROW(config_from_toml(badi.section("select")), ConfigError);
}

// tuned = paper + posterior-mean recommendation, no repeats, fitted
// lengthscale, validation covariate (weight 0.25, first pick at random): it
// refuses to ask before the scores are set, and with scores its first pick
// is not forced to the top-scored candidate.
TEST(Presets, TunedCarriesTheValidationCovariate) {
  const BomsConfig t = preset("tuned");
  EXPECT_EQ(t.recommend, RecommendMode::posterior_mean);
  EXPECT_FALSE(t.allow_repeats);
  EXPECT_EQ(t.lengthscale_mode, LengthscaleMode::fitted);
  EXPECT_DOUBLE_EQ(t.score_prior, 0.25);
  EXPECT_EQ(t.score, "validation");
  EXPECT_FALSE(t.score_first);
  const BomsConfig g1 = preset("tuned", 1);  // generation 1: the same without the covariate
  EXPECT_DOUBLE_EQ(g1.score_prior, 0.0);
  EXPECT_EQ(g1.lengthscale_mode, LengthscaleMode::fitted);
  EXPECT_THROW(preset("tuned", 0), InputError);
  EXPECT_THROW(preset("tuned", kPresetGeneration + 1), InputError);
  const int n = 20;
  core::Rng rng(8);
  SyntheticProblem p = SyntheticProblem::make(n, 2, 100.0, rng);
  BomsSelector none(n, t, core::Rng(1), p.distances);
  EXPECT_THROW(none.ask(), InputError);
  VectorXd score = VectorXd::LinSpaced(n, 0.0, 1.0);  // candidate n - 1 on top
  std::set<int> firsts;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    BomsSelector s(n, t, core::Rng(seed), p.distances);
    s.set_scores(score);
    firsts.insert(s.ask());
  }
  EXPECT_GT(firsts.size(), 3u) << "the first pick is at random, not the score's";
  auto off = core::Config::parse("[select]\npreset = \"tuned\"\nscore_prior = 0\n", "o.toml");
  BomsSelector plain(n, config_from_toml(off.section("select")), core::Rng(1), p.distances);
  EXPECT_NO_THROW(plain.ask());  // without the covariate no scores are needed
}

TEST(Boms, MedianLengthscaleIsTheMedianOfTheToldRows) {
  // The selector keeps the rows' entries sorted as points arrive; the result
  // must be median_distance() over the raw rows at every step.
  core::Rng rng(21);
  SyntheticProblem p = SyntheticProblem::make(60, 3, 100.0, rng);
  BomsConfig cfg = preset("paper");
  cfg.lengthscale = 1.5;  // the multiplier
  BomsSelector b(60, cfg, core::Rng(4));
  for (int t = 0; t < 15; ++t) {
    const int c = b.ask();
    VectorXd row = p.distances.row(c).transpose();
    b.tell(c, p.evaluate(c, 2, rng), b.needs_row(c) ? &row : nullptr);
    EXPECT_DOUBLE_EQ(b.gp().kernel().lengthscale, 1.5 * median_distance(b.gp().raw_rows(), b.gp().points()))
        << "after tell " << t;
  }
}

// An offline score as a covariate: with uninformative distances and a score
// that is exactly minus the true value, the GP learns the negative slope from
// a few evaluations and ranks the unevaluated candidates by the true value.
TEST(Boms, ScorePriorLearnsTheScoresDirectionFromEvaluations) {
  const int n = 30;
  core::Rng rng(5);
  VectorXd value(n), score(n);
  for (int j = 0; j < n; ++j) {
    value[j] = 1000.0 + 300.0 * rng.normal();
    score[j] = -0.01 * value[j] + 3.0;  // another scale, the wrong sign
  }
  MatrixXd d = MatrixXd::Constant(n, n, 1.0);  // every pair equally far: the kernel carries nothing
  d.diagonal().setZero();
  BomsConfig cfg = preset("paper");
  cfg.lengthscale_mode = LengthscaleMode::fixed;
  cfg.lengthscale = 0.1;
  cfg.score_prior = 1.0;
  BomsSelector s(n, cfg, core::Rng(1), d);
  EXPECT_THROW(s.ask(), InputError);  // score_prior without scores
  EXPECT_THROW(s.set_scores(VectorXd::Ones(n - 1)), InputError);
  s.set_scores(score);
  int top;
  score.maxCoeff(&top);
  EXPECT_EQ(s.ask(), top);  // first pick: the score's pick
  {
    BomsSelector b(n, cfg, core::Rng(2), d);
    EXPECT_THROW(b.ask_batch(3), InputError);  // a batch needs the scores too
    b.set_scores(score);
    std::vector<int> batch = b.ask_batch(3), want(n);
    std::iota(want.begin(), want.end(), 0);
    std::sort(want.begin(), want.end(), [&](int x, int y) { return score[x] > score[y]; });
    std::sort(batch.begin(), batch.end());
    want.resize(3);
    std::sort(want.begin(), want.end());
    EXPECT_EQ(batch, want) << "the first batch: the three top-scored candidates";
  }
  for (int c : {top, 3, 17, 8}) s.tell(c, Evaluation::from_mean_sem(value[c], 1.0));
  EXPECT_THROW(s.set_scores(score), InputError);  // only before the first tell
  const VectorXd mu = s.posterior().mean;
  std::vector<double> a, b;
  for (int j = 0; j < n; ++j)
    if (s.records()[j].tells == 0) {
      a.push_back(mu[j]);
      b.push_back(value[j]);
    }
  const VectorXd va = Eigen::Map<VectorXd>(a.data(), a.size()), vb = Eigen::Map<VectorXd>(b.data(), b.size());
  const double corr =
      ((va.array() - va.mean()) * (vb.array() - vb.mean())).sum() /
      std::sqrt((va.array() - va.mean()).square().sum() * (vb.array() - vb.mean()).square().sum());
  EXPECT_GT(corr, 0.99) << "the posterior mean of unevaluated candidates follows -score";
  // Without the score term, the posterior of unevaluated candidates is flat.
  BomsConfig off = cfg;
  off.score_prior = 0.0;
  BomsSelector plain(n, off, core::Rng(1), d);
  for (int c : {top, 3, 17, 8}) plain.tell(c, Evaluation::from_mean_sem(value[c], 1.0));
  const VectorXd mp = plain.posterior().mean;
  double lo = INFINITY, hi = -INFINITY;
  for (int j = 0; j < n; ++j)
    if (plain.records()[j].tells == 0) lo = std::min(lo, mp[j]), hi = std::max(hi, mp[j]);
  EXPECT_LT(hi - lo, 1e-6);
}

// The one [select] reader also writes: every preset of every generation, and
// a config that differs from all of them, round-trip through the TOML that a
// session journal stores, whatever base preset reads it back.
TEST(Presets, ResolvedConfigRoundTripsThroughItsToml) {
  std::vector<BomsConfig> configs;
  for (int g = 1; g <= kPresetGeneration; ++g)
    for (const auto& name : preset_names()) configs.push_back(preset(name, g));
  BomsConfig odd = preset("paper");
  odd.kernel = KernelType::matern12;
  odd.lengthscale = 0.1 + 0.2;
  odd.acquisition.type = AcquisitionType::noisy_ei;
  odd.acquisition.nei_samples = 33;
  odd.fit.restarts = 9;
  odd.score = "validation";
  odd.score_prior = 1.0 / 3.0;
  odd.negative_variance = NegativeVariance::project;
  odd.distances = DistanceSource::matrix;
  configs.push_back(odd);
  for (const auto& c : configs) {
    const std::string text = config_to_toml(c);
    for (const auto& base : preset_names()) {
      EXPECT_EQ(config_from_text(text, "journal", base), c) << text;
      EXPECT_EQ(config_from_text(text, "journal", base, 1), c) << "generation 1 base\n" << text;
    }
  }
  EXPECT_EQ(config_from_text("", "none", "tuned"), preset("tuned"));
  EXPECT_THROW(config_from_text("[select]\nlengthscale = 0.0\n", "bad"), ConfigError);
  EXPECT_THROW(config_from_text("[other]\nx = 1\n", "stray"), ConfigError);  // only [select]
}
