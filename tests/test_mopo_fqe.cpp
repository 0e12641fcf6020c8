#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "campaign/model_check.hpp"
#include "datagen/collect.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "nn/threads.hpp"
#include "recording_policy.hpp"
#include "rl/fqe.hpp"
#include "rl/mopo.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"
#include "rl/stacked_mopo.hpp"

using namespace boms;

namespace {
struct PendulumSetup {
  data::Dataset raw, d;
  double behavior = 0;
  dynamics::ProbabilisticEnsemble model{nullptr};
};
dynamics::EnsembleConfig pendulum_ensemble() {
  dynamics::EnsembleConfig ec;
  ec.members = 5;
  ec.elites = 3;
  ec.hidden = {64, 64};
  ec.weight_decay = {2.5e-5, 5e-5, 1e-4};
  ec.max_epochs = 30;
  return ec;
}
PendulumSetup pendulum_setup() {
  PendulumSetup s;
  s.raw =
      datagen::collect_dataset(envs::task_spec("inverted_pendulum"), envs::random_policy(1), 20000, 2, 10);
  s.behavior = data::summarize(s.raw).mean_return;
  s.d = data::qlearning_view(s.raw);
  s.model = dynamics::train_ensemble(s.d, pendulum_ensemble(), 3, {});
  return s;
}
// MOPO on the pendulum: 12 x 500 updates, width 64, rollouts of 2,000 x 5 every 250.
rl::MopoConfig pendulum_mopo() {
  rl::MopoConfig mc;
  mc.sac.hidden = {64, 64};
  mc.sac.actor_lr = 3e-4;
  mc.epochs = 12;
  mc.steps_per_epoch = 500;
  mc.rollout_freq = 250;
  mc.rollout_batch = 2000;
  mc.rollout_length = 5;
  mc.penalty_coef = 1.0;
  return mc;
}
rl::RamboConfig pendulum_rambo(double adv_weight) {
  rl::RamboConfig rc = rl::rambo_defaults(envs::task_spec("inverted_pendulum"), "medium");
  rc.policy.sac.hidden = {64, 64};
  rc.policy.sac.actor_lr = 3e-4;
  rc.policy.epochs = 12;
  rc.policy.steps_per_epoch = 500;
  rc.policy.rollout_batch = 2000;
  rc.bc_epochs = 2;
  rc.adv_every = 1000;
  rc.adv_steps = 100;
  rc.adv_weight = adv_weight;
  return rc;
}
}  // namespace

TEST(Mopo, BeatsItsDatasetsBehaviorPolicyOnInvertedPendulum) {
  nn::set_threads(1);
  // Behavior: uniform random actions (the pole falls after ~5 steps).
  auto s = pendulum_setup();
  const double behavior = s.behavior;
  auto& d = s.d;
  auto model = s.model;
  rl::Mopo mopo(envs::task_spec("inverted_pendulum"), d, model, pendulum_mopo(), 4);
  mopo.train();
  auto eval = envs::run_episodes(envs::Model::load(envs::task_spec("inverted_pendulum")),
                                 rl::actor_policy(mopo.sac().actor(), true), 10, 5);
  std::printf("behavior (random) %.1f, MOPO %.1f\n", behavior, eval.mean_return());
  EXPECT_GT(eval.mean_return(), 3.0 * behavior);
}

TEST(Fqe, EstimateIsCloseToMonteCarloReturnOfTheSamePolicy) {
  nn::set_threads(1);
  nn::TanhGaussianActor actor(4, 1, std::vector<int>{32, 32});
  auto g = nn::make_generator(11);
  actor->reset(g);
  auto det = rl::actor_policy(actor, true);
  // Data from the evaluated policy with small exploration noise (coverage of its own actions).
  auto noise = std::make_shared<core::Rng>(3);
  envs::BatchPolicy behavior = [&](const envs::RowMatrix& obs, envs::RowMatrix& act) {
    det(obs, act);
    for (int i = 0; i < act.rows(); ++i) act(i, 0) = std::clamp(act(i, 0) + 0.1 * noise->normal(), -1.0, 1.0);
  };
  auto raw = datagen::collect_dataset(envs::task_spec("inverted_pendulum"), behavior, 20000, 7, 10);
  rl::FqeConfig fc;
  fc.hidden = {64, 64};
  fc.updates = 6000;
  auto est = rl::fqe_estimate(raw, actor, fc, 1);
  // Monte-Carlo discounted return of the deterministic policy from the same reset distribution.
  envs::VecEnv vec("inverted_pendulum", 200);
  auto obs = vec.reset(9);
  envs::RowMatrix act(200, 1);
  envs::VecStep s;
  std::vector<double> ret(200, 0.0), disc(200, 1.0);
  while (vec.any_active()) {
    det(obs, act);
    vec.step(act, s);
    for (int i = 0; i < 200; ++i)
      if (s.stepped[i]) {
        ret[i] += disc[i] * s.reward[i];
        disc[i] *= 0.99;
      }
    obs = s.obs;
  }
  double mc = 0;
  for (double r : ret) mc += r / 200;
  std::printf("FQE %.2f vs Monte-Carlo %.2f (%d initial states)\n", est.estimate, mc, est.initial_states);
  // 15%: FQE fits a function approximator on finite data from a noisier behavior policy.
  EXPECT_NEAR(est.estimate, mc, 0.15 * mc);
}

// The adversarial phase lowers the model's advantage-weighted log-likelihood
// (it makes high-advantage transitions less likely), which the supervised
// term alone does not do.
TEST(Rambo, AdversarialPhaseLowersTheLikelihoodOfHighAdvantageTransitions) {
  nn::set_threads(1);
  auto s = pendulum_setup();
  double change[2];
  for (int k = 0; k < 2; ++k) {
    auto model = dynamics::ProbabilisticEnsemble(s.model->obs_dim, s.model->act_dim, pendulum_ensemble());
    {  // a copy of the trained model, so both runs start equal
      torch::NoGradGuard ng;
      auto src = s.model->named_parameters(), dst = model->named_parameters();
      for (auto& p : dst) p.value().copy_(src[p.key()]);
      auto sb = s.model->named_buffers(), db = model->named_buffers();
      for (auto& b : db) b.value().copy_(sb[b.key()]);
    }
    rl::Rambo rambo(envs::task_spec("inverted_pendulum"), s.d, model, pendulum_rambo(k == 0 ? 0.0 : 10.0), 9);
    auto st = rambo.adversarial_phase();
    change[k] = st.weighted_logp_end - st.weighted_logp;
    std::printf("adv_weight %.1f: weighted log p %.4f -> %.4f, supervised loss %.3f\n", k == 0 ? 0.0 : 10.0,
                st.weighted_logp, st.weighted_logp_end, st.sl_loss);
  }
  EXPECT_LT(change[1], -0.5);             // clearly lowered with the adversarial term
  EXPECT_LT(change[1], change[0] - 0.5);  // by more than the supervised term alone moves it
}

TEST(Rambo, BeatsItsDatasetsBehaviorPolicyOnInvertedPendulum) {
  nn::set_threads(1);
  auto s = pendulum_setup();
  rl::Rambo rambo(envs::task_spec("inverted_pendulum"), s.d, s.model, pendulum_rambo(3e-4), 4);
  rambo.train();
  auto eval = envs::run_episodes(envs::Model::load(envs::task_spec("inverted_pendulum")),
                                 rl::actor_policy(rambo.sac().actor(), true), 10, 5);
  std::printf("behavior (random) %.1f, RAMBO %.1f\n", s.behavior, eval.mean_return());
  EXPECT_GT(eval.mean_return(), 3.0 * s.behavior);
}

TEST(ModelCheck, TrainedModelPredictsTheFallsItsPolicyCauses) {
  nn::set_threads(1);
  auto s = pendulum_setup();
  // An untrained actor: its deterministic actions topple the pole within a few dozen steps.
  nn::TanhGaussianActor actor(4, 1, std::vector<int>{32, 32});
  auto g = nn::make_generator(21);
  actor->reset(g);
  const int episodes = 10, horizon = 3;
  ASSERT_TRUE(s.raw.has_infos());
  auto c = campaign::check_model(envs::task_spec("inverted_pendulum"), s.model, actor, s.raw, episodes,
                                 horizon, 7);
  ASSERT_EQ(c.rmse_policy.size(), 5u);    // 4 delta obs + reward
  EXPECT_EQ(c.real_terminals, episodes);  // every episode ends by a fall, none by the 1000-step limit
  EXPECT_NEAR(c.mean_length * episodes, double(c.transitions), 1e-9);
  // Each fall lies in `horizon` windows (fewer at an episode's start).
  EXPECT_LE(c.windows_real_fall, std::int64_t(horizon) * episodes);
  EXPECT_GE(c.windows_real_fall, c.real_terminals);
  EXPECT_LE(c.windows_model_fall, c.windows_real_fall);
  // A model trained on random-action data knows where the pole falls.
  EXPECT_GE(c.caught_terminals, episodes - 1);
  EXPECT_GE(double(c.windows_model_fall), 0.8 * double(c.windows_real_fall));
  EXPECT_LE(double(c.false_terminals), 0.05 * double(c.transitions - c.real_terminals));
  // Closed loop from each first state: the model's episodes end by a fall too, near the real length.
  ASSERT_EQ(c.model_lengths.size(), std::size_t(episodes));
  for (int e = 0; e < episodes; ++e) {
    EXPECT_LT(c.model_lengths[e], c.real_lengths[e] + 100) << "episode " << e << " never fell in the model";
    EXPECT_NEAR(c.model_lengths[e], c.real_lengths[e], 0.5 * c.real_lengths[e] + 2) << "episode " << e;
  }
  // Started from dataset states (set_state from infos/qpos, qvel), the same actor also falls.
  ASSERT_EQ(c.from_data_lengths.size(), 20u);
  for (int l : c.from_data_lengths) {
    EXPECT_GE(l, 1);
    EXPECT_LT(l, c.from_data_cap);
  }
  // The same architecture untrained (same input scaling and elites) is far off.
  dynamics::ProbabilisticEnsemble fresh(4, 1, pendulum_ensemble());
  auto g2 = nn::make_generator(22);
  fresh->reset(g2);
  fresh->set_scaler(s.model->scaler_mean, s.model->scaler_std);
  fresh->set_elites(s.model->elites());
  auto u =
      campaign::check_model(envs::task_spec("inverted_pendulum"), fresh, actor, s.raw, episodes, horizon, 7);
  EXPECT_EQ(u.transitions, c.transitions);  // same seeds, same real episodes
  double trained = 0, untrained = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    trained += c.rmse_data[k];
    untrained += u.rmse_data[k];
  }
  std::printf("RMSE on data: trained %.4f, untrained %.4f; falls caught %lld/%lld\n", trained, untrained,
              (long long)c.caught_terminals, (long long)c.real_terminals);
  EXPECT_LT(5 * trained, untrained);
}

TEST(StackedMopo, EqualsSingleMopoRunsWithTheSameSeeds) {
  // Two policies on two different models, stacked, against two Mopo runs with
  // the same models and seeds: the same rollouts (same random streams), the
  // same SAC updates, hence the same actors, to float tolerance, after 10
  // updates with a rollout every 5.
  nn::set_threads(1);
  auto s = pendulum_setup();
  auto ec = pendulum_ensemble();
  ec.max_epochs = 3;
  auto other = dynamics::train_ensemble(s.d, ec, 9, {});
  rl::MopoConfig mc = pendulum_mopo();  // shortened: 2 x 5 updates, a rollout of 200 x 3 every 5
  mc.sac.hidden = {32, 32};
  mc.sac.n_critics = 4;
  mc.epochs = 2;
  mc.steps_per_epoch = 5;
  mc.rollout_freq = 5;
  mc.rollout_batch = 200;
  mc.rollout_length = 3;
  const std::vector<std::uint64_t> seeds{21, 22};
  std::vector<dynamics::ProbabilisticEnsemble> models{s.model, other};
  rl::StackedMopo stacked(envs::task_spec("inverted_pendulum"), s.d, models, mc, seeds);
  stacked.train();
  auto obs = torch::from_blob(s.d.observations.data(), {50, s.d.obs_dim}, torch::kFloat).clone();
  for (int p = 0; p < 2; ++p) {
    rl::Mopo one(envs::task_spec("inverted_pendulum"), s.d, models[p], mc, seeds[p]);
    one.train();
    EXPECT_NEAR(one.stats().mean_penalty, stacked.stats()[p].mean_penalty,
                1e-5 * (1 + one.stats().mean_penalty));
    EXPECT_NEAR(one.stats().rollout_survival, stacked.stats()[p].rollout_survival, 1e-9);
    auto a = one.sac().actor()->parameters(), b = stacked.sac().actor(p)->parameters();
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_LT((a[i] - b[i]).abs().max().item<double>(), 1e-5) << "policy " << p << " tensor " << i;
    auto da = one.sac().act(obs, true), db = stacked.sac().actor(p)->deterministic(obs);
    EXPECT_LT((da - db).abs().max().item<double>(), 1e-5) << "policy " << p;
  }
  EXPECT_NE(stacked.stats()[0].mean_penalty, stacked.stats()[1].mean_penalty);  // the models differ
}

// A run interrupted after epoch 2 and resumed from its checkpoint ends with
// exactly the state of an uninterrupted run: networks, temperatures, stats.
TEST(StackedMopo, ResumedFromACheckpointEqualsAnUninterruptedRun) {
  nn::set_threads(1);
  auto s = pendulum_setup();
  rl::MopoConfig mc = pendulum_mopo();
  mc.sac.hidden = {32, 32};
  mc.epochs = 4;
  mc.steps_per_epoch = 5;
  mc.rollout_freq = 3;  // rollouts straddle the epoch boundaries
  mc.rollout_batch = 100;
  mc.rollout_length = 3;
  const std::vector<std::uint64_t> seeds{5, 6};
  std::vector<dynamics::ProbabilisticEnsemble> models{s.model, s.model};
  rl::StackedMopo full(envs::task_spec("inverted_pendulum"), s.d, models, mc, seeds);
  full.train();

  const auto dir = (std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "stacked_mopo_state").string();
  std::filesystem::remove_all(dir);
  EXPECT_EQ(rl::StackedMopo::checkpoint_epoch(dir), 0);
  struct Stop {};
  {
    rl::StackedMopo first(envs::task_spec("inverted_pendulum"), s.d, models, mc, seeds);
    try {
      first.train(
          [](int epoch, const std::vector<rl::MopoStats>&) {
            if (epoch == 3) throw Stop{};  // dies during epoch 3's report: the checkpoint holds epoch 2
          },
          dir, 1);
      FAIL() << "not interrupted";
    } catch (const Stop&) {
    }
  }
  EXPECT_EQ(rl::StackedMopo::checkpoint_epoch(dir), 2);
  std::vector<int> seen;
  rl::StackedMopo resumed(envs::task_spec("inverted_pendulum"), s.d, models, mc, seeds);
  resumed.train([&](int epoch, const std::vector<rl::MopoStats>&) { seen.push_back(epoch); }, dir, 1);
  EXPECT_EQ(seen, (std::vector<int>{3, 4}));
  EXPECT_EQ(rl::StackedMopo::checkpoint_epoch(dir), 4);
  for (int p = 0; p < 2; ++p) {
    auto a = full.sac().actor(p)->parameters(), b = resumed.sac().actor(p)->parameters();
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_TRUE(torch::equal(a[i], b[i])) << "policy " << p << " tensor " << i;
    EXPECT_EQ(full.stats()[p].updates, resumed.stats()[p].updates);
    EXPECT_EQ(full.stats()[p].mean_penalty, resumed.stats()[p].mean_penalty);
    EXPECT_EQ(full.stats()[p].q_mean, resumed.stats()[p].q_mean);
  }
  EXPECT_EQ(full.sac().alphas(), resumed.sac().alphas());
}

TEST(StackedMopo, BothPoliciesOfACriticEnsembleRunBeatRandomOnInvertedPendulum) {
  // The batched learner with a 10-critic ensemble, two policies on two SAC
  // seeds of the same model, 6,000 updates: each balances the pole far longer
  // than the random behavior policy that made the data.
  nn::set_threads(1);
  auto s = pendulum_setup();
  rl::MopoConfig mc = pendulum_mopo();
  mc.sac.n_critics = 10;
  rl::StackedMopo mopo(envs::task_spec("inverted_pendulum"), s.d, {s.model, s.model}, mc, {4, 5});
  mopo.train();
  auto env = envs::Model::load(envs::task_spec("inverted_pendulum"));
  for (int p = 0; p < 2; ++p) {
    auto eval = envs::run_episodes(env, rl::actor_policy(mopo.sac().actor(p), true), 10, 5);
    std::printf("behavior (random) %.1f, stacked MOPO policy %d: %.1f\n", s.behavior, p, eval.mean_return());
    EXPECT_GT(eval.mean_return(), 3.0 * s.behavior) << "policy " << p;
  }
}

// FQE asks the policy at each kept next state s' with the transition's own
// action as s''s previous action (a planner's prior reads it), and at the
// initial states with none; for a cheap policy and an expensive one alike.
TEST(Fqe, AsksThePolicyWithEachNextStatesPreviousAction) {
  data::Dataset d;
  d.obs_dim = 2;
  d.act_dim = 1;
  auto g = nn::make_generator(4);
  const int n = 40;
  auto obs = torch::randn({n + 1, 2}, g), act = torch::rand({n, 1}, g) * 3 - 1.5;  // some beyond [-1, 1]
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      d.observations.push_back(obs[i][k].item<float>());
      d.next_observations.push_back(obs[i + 1][k].item<float>());
    }
    d.actions.push_back(act[i][0].item<float>());
    d.rewards.push_back(1.0f);
    d.terminals.push_back(i == 19 || i == n - 1);
    d.timeouts.push_back(0);
  }
  rl::FqeConfig fc;
  fc.hidden = {8};
  fc.batch_size = 8;
  fc.updates = 2;
  for (bool expensive : {false, true}) {
    test::RecordingPolicy p(1, expensive);
    (void)rl::fqe_estimate(d, p, fc, 3, 1000);
    ASSERT_EQ(p.calls.size(), 2u);
    const auto& [next, prev] = p.calls[0];
    ASSERT_TRUE(prev.defined());
    EXPECT_EQ((next - obs.narrow(0, 1, n)).abs().max().item<double>(), 0.0);
    EXPECT_EQ((prev - act.clamp(-1, 1)).abs().max().item<double>(), 0.0);
    EXPECT_EQ(p.calls[1].first.size(0), 2);  // the two episodes' first states
    EXPECT_FALSE(p.calls[1].second.defined());
  }
}
