// The MPPI planner (rl/planner.hpp): its data-trained prior and value, seeded
// and batch-independent plans, and planning that beats its own prior when
// the model is the true simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "campaign/planner_influence.hpp"
#include "core/error.hpp"
#include "datagen/collect.hpp"
#include "envs/vec_env.hpp"
#include "nn/threads.hpp"
#include "rl/planner.hpp"
#include "rl/policy_learner.hpp"

using namespace boms;
namespace fs = std::filesystem;

namespace {

dynamics::ProbabilisticEnsemble random_ensemble(int od, int ad, std::uint64_t seed) {
  dynamics::EnsembleConfig cfg;
  cfg.members = 3;
  cfg.elites = 2;
  cfg.hidden = {16, 16};
  cfg.weight_decay = {1e-5, 1e-5, 1e-5};
  dynamics::ProbabilisticEnsemble m(od, ad, cfg);
  auto gen = nn::make_generator(seed);
  m->reset(gen);
  m->set_elites({2, 0});
  return m;
}

rl::PlannerPrior random_prior(int od, int ad, std::uint64_t seed) {
  rl::PlannerPrior p(od, ad, std::vector<int>{16});
  auto gen = nn::make_generator(seed);
  p->bc->reset(gen);
  p->v->reset(gen);
  return p;
}

rl::PlannerConfig small_planner() {
  rl::PlannerConfig c;
  c.horizon = 3;
  c.population = 10;
  c.sigma = 0.3;
  c.kappa = 1.0;
  c.beta = 0.5;
  return c;
}

double max_abs(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// Two episodes of a 1-d task: rows 0-2 (terminal at 2), rows 3-4 (a timeout at 4).
data::Dataset two_episodes(std::vector<float> actions, std::vector<float> rewards) {
  data::Dataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  d.observations = {0, 1, 2, 10, 11};
  d.next_observations = {1, 2, 3, 11, 12};
  d.actions = std::move(actions);
  d.rewards = std::move(rewards);
  d.terminals = {0, 0, 1, 0, 0};
  d.timeouts = {0, 0, 0, 0, 1};
  return d;
}

}  // namespace

// The truncated returns the value fits: sums within an episode, cut at its end.
TEST(PlannerPrior, TruncatedReturnsStopAtEpisodeEnds) {
  const auto d = two_episodes({0, 0, 0, 0, 0}, {1, 2, 4, 8, 16});
  const auto cont = rl::continues_previous(d);
  EXPECT_EQ(std::vector<char>(cont.begin(), cont.end()), (std::vector<char>{0, 1, 1, 0, 1}));
  const auto g = rl::truncated_returns(d, 2, 0.5);
  const std::vector<double> want{1 + 0.5 * 2, 2 + 0.5 * 4, 4, 8 + 0.5 * 16, 16};
  ASSERT_EQ(g.size(), want.size());
  for (std::size_t k = 0; k < g.size(); ++k) EXPECT_DOUBLE_EQ(g[k], want[k]) << k;
  EXPECT_THROW(rl::truncated_returns(d, 0, 0.5), InputError);
}

// Filtered BC (prior_top): the rows of the best episodes by return, at least one episode.
TEST(PlannerPrior, TopEpisodeRowsKeepTheBestEpisodes) {
  const auto d = two_episodes({0, 0, 0, 0, 0}, {1, 2, 4, 8, 16});  // returns 7 and 24
  EXPECT_EQ(rl::top_episode_rows(d, 1.0), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(rl::top_episode_rows(d, 0.5), (std::vector<std::int64_t>{3, 4}));
  EXPECT_EQ(rl::top_episode_rows(d, 0.01), (std::vector<std::int64_t>{3, 4}));
  EXPECT_THROW(rl::top_episode_rows(d, 0.0), InputError);
  EXPECT_THROW(rl::top_episode_rows(d, 1.5), InputError);
  // The settings text (hashed into policy cache keys) names prior_top only
  // when it filters, so the planners of earlier versions keep their keys.
  rl::PlannerConfig c;
  EXPECT_EQ(rl::planner_settings(c).find("prior_top"), std::string::npos);
  c.prior_top = 0.25;
  EXPECT_NE(rl::planner_settings(c).find("prior_top=0.25"), std::string::npos);
}

// Data of two behaviors that look alike in the state: half the episodes act
// +0.8 and are paid 1 a step, half act -0.8 and are paid nothing. Cloned from
// every row, the prior's first action (no previous action to tell the modes
// apart) averages them to about 0; cloned from the better half, it acts +0.8.
TEST(PlannerPrior, FilteredBehaviorCloningFollowsTheBetterEpisodes) {
  nn::set_threads(1);
  data::Dataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  for (int e = 0; e < 20; ++e)
    for (int t = 0; t < 10; ++t) {
      d.observations.push_back(0.1f * t + 0.01f * e);
      d.next_observations.push_back(0.1f * (t + 1) + 0.01f * e);
      d.actions.push_back(e % 2 ? -0.8f : 0.8f);
      d.rewards.push_back(e % 2 ? 0.0f : 1.0f);
      d.terminals.push_back(0);
      d.timeouts.push_back(t == 9);
    }
  rl::PlannerConfig cfg;
  cfg.hidden = {32, 32};
  cfg.prior_updates = 1500;
  cfg.prior_batch = 64;
  cfg.value_horizon = 5;
  auto first_action = [&](double top) {
    cfg.prior_top = top;
    rl::PlannerPriorReport rep;
    auto p = rl::train_planner_prior(d, cfg, 7, &rep);
    EXPECT_EQ(rep.bc_rows, top < 1 ? 100 : 200);
    torch::NoGradGuard ng;
    return p->prior_action(torch::tensor({{0.05f}}), torch::zeros({1, 1})).item<double>();
  };
  EXPECT_NEAR(first_action(1.0), 0.0, 0.3);
  EXPECT_NEAR(first_action(0.5), 0.8, 0.15);
}

// Same seed, same actions; another seed, other actions; a batch plans as its
// rows one by one; act_states gives row k the same action whatever the batch.
TEST(Planner, DeterministicForASeedAndBatchIndependent) {
  nn::set_threads(1);
  const int od = 11, ad = 3;
  auto model = random_ensemble(od, ad, 1);
  auto prior = random_prior(od, ad, 2);
  auto obs = torch::randn({5, od}, nn::make_generator(3));
  auto run = [&](std::uint64_t seed) {
    rl::MppiPlanner p(envs::task_spec("hopper"), model, prior, small_planner(), seed);
    p.reset(5, 7);
    std::vector<torch::Tensor> acts;
    for (int t = 0; t < 3; ++t) acts.push_back(p.act(obs + 0.01 * t, true));
    return torch::stack(acts);
  };
  const auto a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(max_abs(a, b), 0.0);
  EXPECT_GT(max_abs(a, c), 1e-3);
  EXPECT_LE(a.abs().max().item<double>(), 1.0);

  rl::MppiPlanner p(envs::task_spec("hopper"), model, prior, small_planner(), 42);
  EXPECT_EQ(p.population(), 10);  // 2 elites x 5
  auto prev = torch::randn({5, ad}, nn::make_generator(4)).clamp(-1, 1);
  auto plan_prev = torch::randn({5, 3, ad}, nn::make_generator(5)).clamp(-1, 1);
  auto gens = p.noise(9, 5);
  const auto batched = p.plan(obs, prev, plan_prev, gens);
  ASSERT_EQ(batched.sizes(), (std::vector<std::int64_t>{5, 3, ad}));
  for (int r = 0; r < 5; ++r) {
    std::vector<torch::Generator> one{p.noise(9, 5)[r]};
    const auto single = p.plan(obs.narrow(0, r, 1), prev.narrow(0, r, 1), plan_prev.narrow(0, r, 1), one);
    EXPECT_LT(max_abs(single[0], batched[r]), 1e-5) << "row " << r;
  }
  auto many = torch::randn({300, od}, nn::make_generator(6));  // more than one chunk of 256
  const auto all = p.act_states(many, true, 11);
  const auto head = p.act_states(many.narrow(0, 0, 4), true, 11);
  EXPECT_LT(max_abs(all.narrow(0, 0, 4), head), 1e-5);
  EXPECT_EQ(max_abs(p.act_states(many, true, 11), all), 0.0);
  EXPECT_GT(max_abs(p.act_states(many, true, 12), all), 1e-3);
}

// Trained on a random policy's data of the inverted pendulum, the BC prior
// falls as the data does; the planner with the true simulator as its model
// keeps the pole up much longer in the same episodes.
TEST(Planner, WithTheTrueDynamicsItBeatsItsBcPrior) {
  nn::set_threads(1);
  const auto& task = envs::task_spec("inverted_pendulum");
  auto d = datagen::collect_dataset(task, envs::random_policy(1), 4000, 2);
  rl::PlannerConfig cfg;
  cfg.hidden = {32, 32};
  cfg.prior_updates = 1500;
  cfg.value_horizon = 20;
  cfg.horizon = 10;
  cfg.population = 32;
  cfg.sigma = 1.5;   // on the prior's pre-tanh output: the random data's prior is near 0
  cfg.kappa = 10.0;  // near the best trajectory: averaging balancing actions of both signs cancels them
  rl::PlannerPriorReport rep;
  auto prior = rl::train_planner_prior(d, cfg, 3, &rep);
  EXPECT_EQ(rep.rows, d.size());
  EXPECT_TRUE(std::isfinite(rep.bc_loss) && std::isfinite(rep.value_loss));
  auto truth = std::make_shared<rl::TrueDynamics>(task);
  // The prior alone: one trajectory, no noise, its first action.
  rl::PlannerConfig alone = cfg;
  alone.population = 1;
  alone.horizon = 1;
  alone.sigma = 0;
  auto env = envs::Model::load(task);
  auto returns = [&](const rl::PlannerConfig& c) {
    auto p = std::make_shared<rl::MppiPlanner>(task, truth, prior, c, 5);
    auto st = envs::run_episodes(env, rl::batch_policy(p, true, 6), 4, 7);
    double m = 0;
    for (double r : st.returns) m += r / st.returns.size();
    return m;
  };
  const double bc = returns(alone), planned = returns(cfg);
  std::printf("inverted_pendulum, 4 episodes: planner %.1f, its BC prior %.1f\n", planned, bc);
  EXPECT_GT(planned, 3 * bc + 20) << "planner " << planned << ", its BC prior " << bc;
  EXPECT_THROW(rl::TrueDynamics(envs::task_spec("hopper")),
               InputError);  // hopper's observation omits the x position
}

namespace {

// One episode of random observations (next_obs[t] = obs[t + 1]) and actions.
data::Dataset chain_dataset(int n, int od, int ad, std::uint64_t seed) {
  data::Dataset d;
  d.obs_dim = od;
  d.act_dim = ad;
  auto obs = torch::randn({n + 1, od}, nn::make_generator(seed));
  auto act = torch::rand({n, ad}, nn::make_generator(seed + 1)) * 2 - 1;
  auto* o = obs.data_ptr<float>();
  d.observations.assign(o, o + n * od);
  d.next_observations.assign(o + od, o + (n + 1) * od);
  d.actions.assign(act.data_ptr<float>(), act.data_ptr<float>() + n * ad);
  d.rewards.assign(n, 0.f);
  d.terminals.assign(n, 0);
  d.timeouts.assign(n, 0);
  return d;
}

}  // namespace

// With equal weights (kappa 0) the model has no say: every candidate plans
// the same action for the same draws, the equal-weight plan itself, and the
// model share is 0. With scores that count (kappa 5) two different models
// plan different actions, the same model twice does not, and the effective
// sample size falls below the population.
TEST(PlannerInfluence, TheModelActsOnlyThroughTheWeights) {
  nn::set_threads(1);
  const int od = 11, ad = 3;
  const auto d = chain_dataset(60, od, ad, 8);
  auto prior = random_prior(od, ad, 2);
  auto m1 = random_ensemble(od, ad, 1), m2 = random_ensemble(od, ad, 5);
  auto planners = [&](double kappa, bool same_model) {
    auto c = small_planner();
    c.kappa = kappa;
    const auto& task = envs::task_spec("hopper");
    return std::vector<std::shared_ptr<rl::Policy>>{
        std::make_shared<rl::MppiPlanner>(task, m1, prior, c, 42),
        std::make_shared<rl::MppiPlanner>(task, same_model ? m1 : m2, prior, c, 43)};
  };
  const std::vector<int> ids{3, 7};
  const auto flat = campaign::planner_influence(planners(0.0, false), ids, d, 40, 0);
  EXPECT_EQ(flat.states, 40);
  EXPECT_EQ(flat.population, 10);
  ASSERT_EQ(flat.candidates.size(), 2u);
  EXPECT_EQ(flat.candidates[1].candidate, 7);
  EXPECT_LT(flat.between, 1e-6);
  EXPECT_LT(flat.move, 1e-6);
  EXPECT_LT(flat.model_share, 1e-6);
  EXPECT_NEAR(flat.ess, 1.0, 1e-5);
  EXPECT_GT(flat.noise, 1e-3);          // two draws, two actions
  EXPECT_GT(flat.prior_gap, 1e-3);      // the mean of noisy tanh samples is not the prior's tanh
  EXPECT_GT(flat.zero_prev_gap, 1e-3);  // the prior reads the previous action

  const auto sharp = campaign::planner_influence(planners(5.0, false), ids, d, 40, 0);
  EXPECT_GT(sharp.between, 1e-3);
  EXPECT_GT(sharp.move, 1e-3);
  EXPECT_GT(sharp.model_share, 0.0);
  EXPECT_LT(sharp.model_share, 1.0);
  EXPECT_LT(sharp.ess, 1.0);
  EXPECT_GE(sharp.ess, 1.0 / 10);
  // Two candidates: the action distance is symmetric, 0 on the diagonal, and
  // between = distance / sqrt(2) (the unbiased variance of two values).
  ASSERT_EQ(sharp.action_distance.size(), 2u);
  EXPECT_EQ(sharp.action_distance[0][0], 0.0);
  EXPECT_DOUBLE_EQ(sharp.action_distance[0][1], sharp.action_distance[1][0]);
  EXPECT_NEAR(sharp.between, sharp.action_distance[0][1] / std::sqrt(2.0), 1e-6);
  EXPECT_LT(flat.action_distance[0][1], 1e-6);
  const auto twice = campaign::planner_influence(planners(5.0, true), ids, d, 40, 0);
  EXPECT_LT(twice.between, 1e-6);  // the noise draws are the tool's, not the policies' seeds
  EXPECT_LT(twice.action_distance[0][1], 1e-6);
  EXPECT_GT(twice.move, 1e-3);
  // More states than the data has: all of them; fewer than two planners: refused.
  EXPECT_EQ(campaign::planner_influence(planners(5.0, false), ids, d, 1000, 0).states, 59);
  EXPECT_THROW(campaign::planner_influence({planners(0.0, false)[0]}, {3}, d, 10, 0), InputError);
  // The same seed, the same numbers.
  const auto again = campaign::planner_influence(planners(5.0, false), ids, d, 40, 0);
  EXPECT_EQ(again.between, sharp.between);
  EXPECT_EQ(again.candidates[0].move, sharp.candidates[0].move);
}

// A saved prior loads back equal; a file of another kind or size is refused.
TEST(PlannerPrior, SavesAndLoadsAndRefusesMismatches) {
  const auto dir = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "planner";
  fs::create_directories(dir);
  auto p = random_prior(4, 1, 8);
  const std::string path = (dir / "prior.pt").string();
  rl::save_planner_prior(p, path, "test");
  auto q = rl::load_planner_prior(path, 4, 1);
  auto obs = torch::randn({6, 4}, nn::make_generator(9));
  auto prev = torch::zeros({6, 1});
  EXPECT_EQ(max_abs(p->prior_action(obs, prev), q->prior_action(obs, prev)), 0.0);
  EXPECT_EQ(max_abs(p->value(obs), q->value(obs)), 0.0);
  EXPECT_THROW(rl::load_planner_prior(path, 5, 1), InputError);
}

// A planner policy file that is not one, or was saved with other settings,
// or has no valid seed, is refused naming the file; a good one loads.
TEST(PlannerLearner, PolicyFilesLoadBackAndBadOnesAreRefused) {
  const auto dir = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "planner-files";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int od = 11, ad = 3;
  auto model = random_ensemble(od, ad, 1);
  rl::PlannerConfig cfg = small_planner();
  cfg.prior_updates = 0;
  rl::PlannerLearner learner(cfg);
  learner.use_folder(dir.string());
  data::Dataset d;
  d.obs_dim = od;
  d.act_dim = ad;
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < od; ++k)
      d.observations.push_back(0.1f * (r + k)), d.next_observations.push_back(0.1f * (r + k + 1));
    for (int k = 0; k < ad; ++k) d.actions.push_back(0.2f);
    d.rewards.push_back(1.0f);
    d.terminals.push_back(r == 3);
    d.timeouts.push_back(0);
  }
  const auto learned = learner.train(envs::task_spec("hopper"), d, model, 17);
  const std::string good = (dir / "c.planner.json").string();
  learner.save(learned, good, od, ad, {{"task", "hopper"}});
  auto again = rl::PlannerLearner(cfg).load(good, envs::task_spec("hopper"), od, ad, [&] { return model; });
  auto obs = torch::randn({3, od}, nn::make_generator(2));
  EXPECT_EQ(max_abs(again->act_states(obs, true, 5), learned.policy->act_states(obs, true, 5)), 0.0);

  auto refused = [&](const std::string& text, const std::string& expect, const rl::PlannerConfig& c) {
    const std::string p = (dir / "bad.planner.json").string();
    std::ofstream(p) << text;
    try {
      rl::PlannerLearner(c).load(p, envs::task_spec("hopper"), od, ad, [&] { return model; });
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  refused("not json", "bad.planner.json", cfg);
  refused(R"({"format": "boms-planner/1", "prior": 3, "seed": "1"})", "prior, seed and settings as text",
          cfg);
  std::ifstream in(good);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  rl::PlannerConfig other = cfg;
  other.horizon = 5;
  refused(text, "a planner of these settings", other);
  const auto at = text.find("\"seed\"");
  ASSERT_NE(at, std::string::npos);
  const auto q1 = text.find('"', text.find(':', at) + 1), q2 = text.find('"', q1 + 1);
  refused(text.substr(0, q1 + 1) + "-4" + text.substr(q2), "an unsigned integer as text", cfg);
}

// act_states plans each state from the previous action it is given (none: 0),
// exactly as plan() does with the same noise, across chunks of states.
TEST(Planner, ActStatesPlansFromTheGivenPreviousActions) {
  nn::set_threads(1);
  const int od = 11, ad = 3;
  rl::MppiPlanner p(envs::task_spec("hopper"), random_ensemble(od, ad, 1), random_prior(od, ad, 2),
                    small_planner(), 42);
  auto many = torch::randn({300, od}, nn::make_generator(6));  // more than one chunk of 256
  auto prev = torch::rand({300, ad}, nn::make_generator(7)) * 2 - 1;
  const auto with = p.act_states(many, prev, true, 11);
  auto gens = p.noise(11, 300);
  EXPECT_LT(max_abs(with, p.plan(many, prev, torch::Tensor(), gens).select(1, 0)), 1e-5);
  const auto none = p.act_states(many, true, 11);
  EXPECT_EQ(max_abs(p.act_states(many, torch::zeros({300, ad}), true, 11), none), 0.0);
  EXPECT_GT(max_abs(with, none), 1e-3);  // the prior reads the previous action
  EXPECT_THROW(p.act_states(many, torch::zeros({299, ad}), true, 11), InputError);
}

// The previous action of each row within its episode, clipped as the prior
// is trained on it; 0 at an episode's first row.
TEST(PlannerPrior, PreviousActionsAreEachEpisodesOwn) {
  const auto d = two_episodes({0.5f, -2.0f, 0.25f, 0.75f, 0.125f}, {0, 0, 0, 0, 0});
  const auto prev = rl::previous_actions(d).squeeze(1);
  const std::vector<float> want{0.0f, 0.5f, -1.0f, 0.0f, 0.75f};
  ASSERT_EQ(prev.size(0), 5);
  for (int k = 0; k < 5; ++k) EXPECT_FLOAT_EQ(prev[k].item<float>(), want[k]) << k;
}
