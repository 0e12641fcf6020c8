// The finetune policy learner (rl/finetune.hpp): a base trained once per set
// and reused from its folder, U = 0 giving the base itself, fine-tunes decided
// by the model and the seed alone, behavior cloning that fits the data's
// policy, and the critics' LayerNorm.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "loop/profile.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "nn/threads.hpp"
#include "rl/finetune.hpp"
#include "rl/policy_learner.hpp"
#include "test_util.hpp"

using namespace boms;
namespace fs = std::filesystem;

namespace {

constexpr int kOd = 11, kAd = 3;  // hopper's sizes (the fine-tune's termination function is hopper's)

dynamics::ProbabilisticEnsemble random_ensemble(std::uint64_t seed) {
  dynamics::EnsembleConfig cfg;
  cfg.members = 3;
  cfg.elites = 2;
  cfg.hidden = {16, 16};
  cfg.weight_decay = {1e-5, 1e-5, 1e-5};
  dynamics::ProbabilisticEnsemble m(kOd, kAd, cfg);
  auto gen = nn::make_generator(seed);
  m->reset(gen);
  m->set_elites({2, 0});
  return m;
}

// Rows whose actions are a fixed function of the state, tanh(0.8 * (s_0 - s_1, s_2, -s_3)):
// healthy hopper-like states (height 1.25, small angles) with noise.
data::Dataset synthetic_data(int rows, std::uint64_t seed) {
  auto gen = nn::make_generator(seed);
  auto obs = 0.1 * torch::randn({rows, kOd}, gen);
  obs.select(1, 0).add_(1.25);
  auto next = obs + 0.01 * torch::randn({rows, kOd}, gen);
  auto act = torch::tanh(
      0.8 * torch::stack({obs.select(1, 1) - obs.select(1, 2), obs.select(1, 3), -obs.select(1, 4)}, 1) * 10);
  data::Dataset d;
  d.obs_dim = kOd;
  d.act_dim = kAd;
  auto push = [](std::vector<float>& v, const torch::Tensor& t) {
    auto c = t.contiguous();
    v.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  };
  push(d.observations, obs);
  push(d.next_observations, next);
  push(d.actions, act);
  d.rewards.assign(rows, 1.0f);
  d.terminals.assign(rows, 0);
  d.timeouts.assign(rows, 0);
  return d;
}

rl::FinetuneConfig small_finetune() {
  rl::FinetuneConfig c;
  c.tune.sac.hidden = {16, 16};
  c.tune.sac.batch_size = 32;
  c.tune.sac.init_alpha = 0.1;
  c.tune.rollout_length = 2;
  c.tune.penalty_coef = 1.0;
  c.tune.rollout_batch = 40;
  c.tune.rollout_freq = 10;
  c.tune.real_ratio = 0.25;
  c.bc_epochs = 2;
  c.bc_batch = 32;
  c.base_updates = 30;
  c.updates = 0;
  return c;
}

double max_diff(const nn::TanhGaussianActor& a, const nn::TanhGaussianActor& b) {
  auto pa = a->parameters(), pb = b->parameters();
  EXPECT_EQ(pa.size(), pb.size());
  double m = 0;
  for (std::size_t k = 0; k < pa.size(); ++k) m = std::max(m, (pa[k] - pb[k]).abs().max().item<double>());
  return m;
}

nn::TanhGaussianActor base_actor(const std::string& dir, const std::vector<int>& hidden) {
  nn::TanhGaussianActor a(kOd, kAd, hidden);
  nn::load_module(*a, dir + "/actor.pt");
  return a;
}

}  // namespace

// U = 0: every candidate's policy is the base's actor, bit for bit. The base
// is trained once into the folder (renamed into place, nothing half-written
// left), and a second learner on the same folder uses that file: a base
// altered on disk comes back altered, so it was read, not retrained.
TEST(Finetune, ZeroUpdatesGiveTheBaseAndACachedBaseIsReused) {
  nn::set_threads(1);
  const std::string dir = test::tmpdir("finetune-base");
  const auto d = synthetic_data(200, 1);
  const auto cfg = small_finetune();
  rl::FinetuneLearner a(cfg);
  a.use_folder(dir);
  const auto pa = a.train(envs::task_spec("hopper"), d, random_ensemble(2), 5);
  const std::string base = a.base_for(d);
  EXPECT_EQ(fs::path(base).parent_path(), fs::path(dir));
  EXPECT_EQ(pa.artifact, fs::path(base).filename().string());
  EXPECT_EQ(max_diff(pa.actor, base_actor(base, cfg.tune.sac.hidden)), 0.0);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().string(), base) << "only the base is left in the folder";
  }
  EXPECT_EQ(entries, 1);

  // Alter the stored base, then train with a fresh learner.
  auto altered = base_actor(base, cfg.tune.sac.hidden);
  {
    torch::NoGradGuard ng;
    for (auto& p : altered->parameters()) p.add_(0.5);
  }
  nn::save_module(*altered, base + "/actor.pt");
  const auto stamp = fs::last_write_time(base + "/sac_state.pt");
  rl::FinetuneLearner b(cfg);
  b.use_folder(dir);
  const auto pb = b.train(envs::task_spec("hopper"), d, random_ensemble(3), 6);
  EXPECT_EQ(max_diff(pb.actor, altered), 0.0) << "the cached base was not the one used";
  EXPECT_EQ(fs::last_write_time(base + "/sac_state.pt"), stamp) << "the base was trained again";

  // Another dataset is another base.
  EXPECT_NE(b.base_for(synthetic_data(200, 9)), base);
}

// U > 0 under one seed: the same model gives the same policy, another model
// or another seed gives another one, and each moved away from the base.
TEST(Finetune, TheModelAndTheSeedDecideTheFineTune) {
  nn::set_threads(1);
  const std::string dir = test::tmpdir("finetune-seeds");
  const auto d = synthetic_data(300, 4);
  auto cfg = small_finetune();
  cfg.updates = 25;
  rl::FinetuneLearner learner(cfg);
  learner.use_folder(dir);
  const auto base = base_actor(learner.base_for(d), cfg.tune.sac.hidden);
  const auto m1 = learner.train(envs::task_spec("hopper"), d, random_ensemble(10), 7);
  const auto m1_again = learner.train(envs::task_spec("hopper"), d, random_ensemble(10), 7);
  const auto m2 = learner.train(envs::task_spec("hopper"), d, random_ensemble(11), 7);
  const auto m1_other_seed = learner.train(envs::task_spec("hopper"), d, random_ensemble(10), 8);
  EXPECT_EQ(max_diff(m1.actor, m1_again.actor), 0.0) << "same model, same seed";
  EXPECT_GT(max_diff(m1.actor, m2.actor), 1e-6) << "another model";
  EXPECT_GT(max_diff(m1.actor, m1_other_seed.actor), 1e-6) << "another seed";
  EXPECT_GT(max_diff(m1.actor, base), 1e-6) << "the fine-tune changed nothing";
  EXPECT_GT(m1.mean_penalty, 0.0);
  EXPECT_NE(learner.settings(), rl::FinetuneLearner([&] {
                                  auto c = cfg;
                                  c.updates = 26;
                                  return c;
                                }())
                                    .settings());
}

// bc_weight pulls the fine-tuned actor toward the data: with a large weight
// its deterministic actions stay closer to the data's than without it.
TEST(Finetune, TheBcWeightKeepsTheFineTuneNearTheData) {
  nn::set_threads(1);
  const std::string dir = test::tmpdir("finetune-bc-weight");
  const auto d = synthetic_data(400, 21);
  auto cfg = small_finetune();
  cfg.bc_epochs = 20;
  cfg.updates = 150;
  cfg.tune.sac.actor_lr = 3e-3;  // a fast actor, so that the pull shows within a few updates
  const auto obs =
      torch::from_blob(const_cast<float*>(d.observations.data()), {d.size(), kOd}, torch::kFloat);
  const auto act = torch::from_blob(const_cast<float*>(d.actions.data()), {d.size(), kAd}, torch::kFloat);
  auto gap = [&](double w) {
    auto c = cfg;
    c.bc_weight = w;
    rl::FinetuneLearner learner(c);
    learner.use_folder(dir);
    auto p = learner.train(envs::task_spec("hopper"), d, random_ensemble(5), 3);
    torch::NoGradGuard ng;
    return (p.actor->deterministic(obs) - act).abs().mean().item<double>();
  };
  const double free = gap(0.0), pulled = gap(5.0);
  std::printf("fine-tune: mean |a - a_data| %.3f without the pull, %.3f with bc_weight 5\n", free, pulled);
  EXPECT_LT(pulled, 0.7 * free);
}

// Behavior cloning gives the base the data's policy: its deterministic action
// is far closer to the data's actions than the untrained actor's.
TEST(Finetune, TheBaseClonesTheDataPolicy) {
  nn::set_threads(1);
  const auto d = synthetic_data(2000, 12);
  auto cfg = small_finetune();
  cfg.tune.sac.hidden = {64, 64};
  cfg.bc_epochs = 30;
  const auto obs =
      torch::from_blob(const_cast<float*>(d.observations.data()), {d.size(), kOd}, torch::kFloat);
  const auto act = torch::from_blob(const_cast<float*>(d.actions.data()), {d.size(), kAd}, torch::kFloat);
  auto error = [&](rl::Sac& s) {
    torch::NoGradGuard ng;
    return (s.actor()->deterministic(obs) - act).abs().mean().item<double>();
  };
  rl::Sac untrained(kOd, kAd, cfg.tune.sac, 0);
  rl::FinetuneBaseReport rep;
  auto base = rl::train_finetune_base(d, cfg, 0, &rep);
  const double before = error(untrained), after = error(base);
  std::printf("behavior cloning: mean |a - a_data| %.3f untrained, %.3f cloned\n", before, after);
  EXPECT_LT(after, before / 3) << before << " -> " << after;
  EXPECT_EQ(rep.rows, d.size());
  EXPECT_NEAR(rep.alpha, 0.1, 1e-6) << "base 'bc' keeps the temperature fixed";
  EXPECT_TRUE(std::isfinite(rep.critic_loss) && std::isfinite(rep.q_mean));
  // bc-sac updates the actor after cloning: the temperature moves.
  cfg.base = "bc-sac";
  cfg.bc_epochs = 1;
  auto sac_base = rl::train_finetune_base(d, cfg, 0, &rep);
  EXPECT_GT(std::abs(rep.alpha - 0.1), 1e-4) << "bc-sac: the temperature is learned";
}

// LayerNorm after each hidden layer: the same parameters as without it, and a
// first layer scaled by c > 0 leaves the output unchanged (normalization
// removes the scale); without it the output scales.
TEST(Finetune, CriticLayerNormIsScaleInvariantPerLayer) {
  const std::vector<int> hidden{8, 8};
  nn::CriticEnsemble plain(kOd, kAd, hidden, 2, false), normed(kOd, kAd, hidden, 2, true);
  EXPECT_EQ(plain->parameters().size(), normed->parameters().size());
  auto gen = nn::make_generator(3);
  normed->reset(gen);
  nn::hard_update(*plain, *normed);
  auto obs = torch::randn({5, kOd}, gen), act = torch::randn({5, kAd}, gen);
  const auto q_plain = plain->forward(obs, act), q_normed = normed->forward(obs, act);
  EXPECT_GT((q_plain - q_normed).abs().max().item<double>(), 1e-4);
  {
    torch::NoGradGuard ng;
    for (auto* net : {&plain, &normed}) {
      (*net)->net->layers[0]->weight.mul_(3.0);
      (*net)->net->layers[0]->bias.mul_(3.0);
    }
  }
  EXPECT_LT((normed->forward(obs, act) - q_normed).abs().max().item<double>(), 1e-4);
  EXPECT_GT((plain->forward(obs, act) - q_plain).abs().max().item<double>(), 1e-3);
}

// [policy] method = "finetune" in a profile: its table is read over [mopo]'s
// settings, the task's (h, lambda) fill what it leaves open, and bad values
// are refused naming the key.
TEST(Finetune, ProfileSettingsAndBadValues) {
  const std::string dir = test::tmpdir("finetune-profile");
  const std::string good = dir + "/ft.toml";
  std::ofstream(good) << "[policy]\nmethod = \"finetune\"\n[mopo.sac]\nhidden = [32, 32]\n"
                         "[finetune]\nupdates = 123\nbase = \"bc-sac\"\ncritic_layer_norm = true\n";
  const auto p = loop::load_profile(good);
  EXPECT_EQ(p.finetune.updates, 123);
  EXPECT_EQ(p.finetune.base, "bc-sac");
  EXPECT_TRUE(p.finetune.tune.sac.critic_layer_norm);
  EXPECT_EQ(p.finetune.tune.sac.hidden, (std::vector<int>{32, 32}));
  const auto f = loop::finetune_for(p, envs::task_spec("hopper"), "medium");
  EXPECT_EQ(f.tune.rollout_length, 5);  // OfflineRL-Kit's hopper-medium (h, lambda) = (5, 5)
  EXPECT_EQ(f.tune.penalty_coef, 5.0);
  auto learner = loop::learner_for(p, envs::task_spec("hopper"), "medium");
  EXPECT_EQ(learner->method(), "finetune");
  EXPECT_NE(learner->settings().find("U 123"), std::string::npos) << learner->settings();

  auto refused = [&](const std::string& table, const std::string& key, const std::string& expect) {
    const std::string bad = dir + "/bad.toml";
    std::ofstream(bad) << "[policy]\nmethod = \"finetune\"\n[finetune]\n" << table << "\n";
    try {
      loop::load_profile(bad);
      ADD_FAILURE() << "accepted: " << table;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  refused("base = \"td3\"", "finetune.base", "one of bc, bc-sac");
  refused("updates = -1", "finetune.updates", ">= 0");
  refused("real_ratio = 1.5", "finetune.real_ratio", "in [0, 1]");
  refused("bc_weight = -1", "finetune.bc_weight", ">= 0");
  refused("layers = 3", "finetune.layers", "");
}
