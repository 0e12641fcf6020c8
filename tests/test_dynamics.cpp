#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "dynamics/candidates.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "nn/threads.hpp"

using namespace boms;
using namespace boms::dynamics;

namespace {
// s' = s + 0.1 (A s + B a) + noise, noise std 0.01 on dim 0 and 0.1 on dim 1; r = s0 + a.
data::Dataset linear_system(int n, std::uint64_t seed) {
  core::Rng rng(seed);
  data::Dataset d;
  d.obs_dim = 2;
  d.act_dim = 1;
  for (int i = 0; i < n; ++i) {
    double s0 = rng.normal(), s1 = rng.normal(), a = rng.uniform(-1, 1);
    double m0 = s0 + 0.1 * (0.5 * s0 - s1 + a), m1 = s1 + 0.1 * (s0 + 0.2 * s1 - 2 * a);
    d.observations.insert(d.observations.end(), {float(s0), float(s1)});
    d.actions.push_back(float(a));
    d.next_observations.insert(d.next_observations.end(), {float(m0 + 0.01 * rng.normal()), float(m1 + 0.1 * rng.normal())});
    d.rewards.push_back(float(s0 + a));
    d.terminals.push_back(0);
    d.timeouts.push_back(0);
  }
  return d;
}

EnsembleConfig small_config() {
  EnsembleConfig c;
  c.members = 4;
  c.elites = 2;
  c.hidden = {64, 64};
  c.weight_decay = {2.5e-5, 5e-5, 1e-4};
  c.max_epochs = 60;
  c.patience = 8;
  return c;
}
}  // namespace

TEST(Ensemble, FitsLinearSystemAndVarianceTracksNoise) {
  nn::set_threads(1);
  auto d = linear_system(6000, 1);
  int epochs = 0;
  auto m = train_ensemble(d, small_config(), 3, [&](const EpochReport& r, ProbabilisticEnsemble&) { epochs = r.epoch; });
  EXPECT_GT(epochs, 5);
  auto test = linear_system(500, 99);
  auto arrays = training_arrays(test);
  auto obs = arrays.inputs.narrow(1, 0, 2), act = arrays.inputs.narrow(1, 2, 1);
  auto st = m->mean_step(obs, act);
  // Noise-free truth for the test inputs.
  auto s0 = obs.select(1, 0), s1 = obs.select(1, 1), a = act.select(1, 0);
  auto t0 = s0 + 0.1 * (0.5 * s0 - s1 + a), t1 = s1 + 0.1 * (s0 + 0.2 * s1 - 2 * a);
  double rmse0 = (st.next_obs.select(1, 0) - t0).pow(2).mean().sqrt().item<double>();
  double rmse1 = (st.next_obs.select(1, 1) - t1).pow(2).mean().sqrt().item<double>();
  double rmse_r = (st.reward.squeeze(1) - (s0 + a)).pow(2).mean().sqrt().item<double>();
  EXPECT_LT(rmse0, 0.01);
  EXPECT_LT(rmse1, 0.05);
  EXPECT_LT(rmse_r, 0.05);
  auto [mean, logvar] = m->predict_members(obs, act);
  auto sd = (0.5 * logvar).exp().index_select(0, m->elite_index).mean(torch::IntArrayRef{0, 1});  // [out]
  double sd0 = sd[0].item<double>(), sd1 = sd[1].item<double>();
  std::printf("predicted noise std: %.4f (true 0.01), %.4f (true 0.1)\n", sd0, sd1);
  EXPECT_NEAR(sd0, 0.01, 0.005);
  EXPECT_NEAR(sd1, 0.1, 0.03);
  EXPECT_GT(sd1 / sd0, 5.0);
}

TEST(Ensemble, ElitesAreLowestHoldoutMse) {
  auto e = choose_elites({0.5, 0.1, 0.3, 0.05, 0.2}, 3);
  EXPECT_EQ(e, (std::vector<int>{3, 1, 4}));
}

TEST(Ensemble, StopRuleStopsExactlyAsSpecified) {
  // Improved = (best - current) / best > 0.01 for some member; stop after 3 epochs without.
  StopRule r(2, 0.01, 3);
  EXPECT_FALSE(r.update({1.0, 1.0}));      // first epoch always improves
  EXPECT_FALSE(r.update({0.995, 0.995}));  // 0.5%: not enough -> 1
  EXPECT_EQ(r.epochs_since_improvement(), 1);
  EXPECT_FALSE(r.update({0.98, 1.0}));     // member 0 improves by 2% -> 0
  EXPECT_EQ(r.epochs_since_improvement(), 0);
  EXPECT_FALSE(r.update({0.975, 0.9921875}));  // 0.51% and 0.78%: neither > 1% -> 1
  EXPECT_FALSE(r.update({0.975, 0.9921875}));  // -> 2
  EXPECT_TRUE(r.update({0.975, 0.9921875}));   // -> 3: stop
  EXPECT_DOUBLE_EQ(r.best()[0], 0.98);
  EXPECT_DOUBLE_EQ(r.best()[1], 1.0);
}

TEST(Ensemble, PenaltyIsMaxStdNormOverMembers) {
  EnsembleConfig c = small_config();
  ProbabilisticEnsemble m(3, 2, c);
  auto g = nn::make_generator(5);
  m->reset(g);
  auto obs = torch::randn({16, 3}, g), act = torch::rand({16, 2}, g);
  auto st = m->step(obs, act, g, true);
  auto [mean, logvar] = m->predict_members(obs, act);
  for (int i = 0; i < 16; ++i) {
    double best = 0;
    for (int k = 0; k < c.members; ++k) {
      double s = 0;
      for (int j = 0; j < 4; ++j) s += std::exp(logvar[k][i][j].item<double>());
      best = std::max(best, std::sqrt(s));
    }
    EXPECT_NEAR(st.penalty[i][0].item<double>(), best, 1e-5);
  }
}

TEST(Ensemble, LogVarianceStaysInsideItsSoftBounds) {
  EnsembleConfig c = small_config();
  ProbabilisticEnsemble m(3, 2, c);
  auto g = nn::make_generator(6);
  m->reset(g);
  auto [mean, logvar] = m->forward(torch::randn({50, 5}, g) * 100);
  EXPECT_LE(logvar.max().item<double>(), 0.5 + 1e-4);  // soft: min + softplus(max - min) exceeds max by 3e-5
  EXPECT_GE(logvar.min().item<double>(), -10.0 - 1e-4);
}

TEST(Candidates, ManifestRoundTripHashAndDimsChecked) {
  auto dir = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "candidates";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  EnsembleConfig c = small_config();
  ProbabilisticEnsemble m(3, 2, c);
  save_candidate(m, (dir / "a.pt").string(), 0, 7, 0.25);
  CandidateSet s;
  s.task = "test";
  s.obs_dim = 3;
  s.act_dim = 2;
  s.model = c;
  s.candidates.push_back({0, 7, 0.25, "a.pt", file_hash((dir / "a.pt").string()), ""});
  s.save((dir / "manifest.json").string());
  auto r = CandidateSet::load((dir / "manifest.json").string());
  ASSERT_EQ(r.size(), 1);
  EXPECT_EQ(r.candidates[0].epoch, 7);
  EXPECT_NO_THROW(load_model(r, 0));
  EXPECT_THROW(load_model(r, 1), InputError);
  // A changed file is refused by its hash.
  {
    std::ofstream f((dir / "a.pt").string(), std::ios::app | std::ios::binary);
    f << "x";
  }
  try {
    load_model(r, 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("content hash"), std::string::npos) << e.what();
  }
  std::ofstream((dir / "bad.json").string()) << "{\"task\": \"x\", \"obs_dim\": 3}";
  EXPECT_THROW(CandidateSet::load((dir / "bad.json").string()), InputError);
  std::ofstream((dir / "junk.json").string()) << "{not json";
  EXPECT_THROW(CandidateSet::load((dir / "junk.json").string()), InputError);
}

// The upper log-variance bound: learned (the spec) it drifts down under the
// bound term; with learn_max_logvar = false it stays at its initial 0.5 while
// the rest trains as before.
TEST(Ensemble, UpperLogVarianceBoundCanBeHeldFixed) {
  nn::set_threads(1);
  auto d = linear_system(3000, 4);
  auto cfg = small_config();
  cfg.max_epochs = 15;
  cfg.min_epochs = 15;
  auto learned = train_ensemble(d, cfg, 5, {});
  cfg.learn_max_logvar = false;
  auto fixed = train_ensemble(d, cfg, 5, {});
  EXPECT_LT(learned->max_logvar.max().item<double>(), 0.5 - 0.02);  // ~1e-3 (Adam lr) per step
  EXPECT_EQ(fixed->max_logvar.min().item<double>(), 0.5);
  EXPECT_EQ(fixed->max_logvar.max().item<double>(), 0.5);
  EXPECT_NE(fixed->min_logvar.max().item<double>(), -10.0);  // the lower bound still learns
}

// The other uncertainty measures, against a loop over members by hand.
TEST(Ensemble, PairwiseDiffEnsembleStdAndObsOnlyPenaltiesByHand) {
  auto g = nn::make_generator(3);
  const int K = 4, B = 5, od = 3;
  auto mean = torch::randn({K, B, od + 1}, g), std = torch::rand({K, B, od + 1}, g);
  auto pd = ProbabilisticEnsembleImpl::penalty_of("pairwise_diff", mean, std, od);
  auto es = ProbabilisticEnsembleImpl::penalty_of("ensemble_std", mean, std, od);
  auto al = ProbabilisticEnsembleImpl::penalty_of("aleatoric", mean, std, od);
  auto ao = ProbabilisticEnsembleImpl::penalty_of("aleatoric_obs", mean, std, od);
  for (int b = 0; b < B; ++b) {
    double best = 0, alea = 0, alea_obs = 0;
    for (int i = 0; i < K; ++i) {
      alea = std::max(alea, std[i][b].norm().item<double>());
      alea_obs = std::max(alea_obs, std[i][b].narrow(0, 0, od).norm().item<double>());  // without the reward's std
      for (int j = 0; j < K; ++j)
        best = std::max(best, (mean[i][b].narrow(0, 0, od) - mean[j][b].narrow(0, 0, od)).norm().item<double>());
    }
    double var = 0;
    for (int d = 0; d < od; ++d) {
      double m = 0, s = 0;
      for (int i = 0; i < K; ++i) m += mean[i][b][d].item<double>() / K;
      for (int i = 0; i < K; ++i) s += std::pow(mean[i][b][d].item<double>() - m, 2) / K;
      var += s;
    }
    EXPECT_NEAR(pd[b][0].item<double>(), best, 1e-5);
    EXPECT_NEAR(es[b][0].item<double>(), std::sqrt(var), 1e-5);
    EXPECT_NEAR(al[b][0].item<double>(), alea, 1e-5);
    EXPECT_NEAR(ao[b][0].item<double>(), alea_obs, 1e-5);
    EXPECT_LT(ao[b][0].item<double>(), al[b][0].item<double>() + 1e-7);
  }
  EXPECT_THROW(ProbabilisticEnsembleImpl::penalty_of("epistemic", mean, std, od), InputError);
}
