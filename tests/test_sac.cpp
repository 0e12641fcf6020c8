#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "envs/vec_env.hpp"
#include "nn/serialize.hpp"
#include "nn/threads.hpp"
#include "rl/online_sac.hpp"
#include "rl/policy.hpp"

using namespace boms;

namespace {
std::string tmpdir(const std::string& name) {
  auto p = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

rl::OnlineSacConfig pendulum_config() {
  rl::OnlineSacConfig c;
  c.sac.hidden = {64, 64};
  c.sac.actor_lr = 3e-4;
  c.sac.critic_lr = 3e-4;
  c.sac.alpha_lr = 3e-4;
  c.total_steps = 24000;
  c.start_steps = 1000;
  c.update_after = 1000;
  c.eval_every = 2000;
  c.eval_episodes = 5;
  c.checkpoint_every = 0;
  return c;
}
}  // namespace

TEST(Actor, LogProbMatchesSampleAndTanhBounds) {
  nn::TanhGaussianActor a(4, 2, std::vector<int>{32, 32});
  auto g = nn::make_generator(1);
  a->reset(g);
  auto obs = torch::randn({64, 4}, g);
  auto s = a->sample(obs, g);
  EXPECT_TRUE((s.action.abs() < 1).all().item<bool>());
  auto lp = a->log_prob(obs, s.action);
  // log_prob of the sampled action recomputed from the action equals the sample's (away from the tanh edges).
  auto ok = (s.action.abs() < 0.99).all(1);
  auto diff = (lp - s.log_prob).abs().squeeze(1).masked_select(ok);
  EXPECT_LT(diff.max().item<double>(), 1e-3);
}

TEST(EnsembleLinear, EqualsPerMemberMatmul) {
  nn::EnsembleLinear l(3, 5, 4);
  auto g = nn::make_generator(2);
  l->reset(g);
  auto x = torch::randn({3, 7, 5}, g);
  auto y = l->forward(x);
  for (int k = 0; k < 3; ++k) {
    auto yk = torch::matmul(x[k], l->weight[k]) + l->bias[k];
    EXPECT_LT((y[k] - yk).abs().max().item<double>(), 1e-5);
  }
}

TEST(Serialize, RoundTripAndShapeMismatchNamesTensor) {
  auto dir = tmpdir("serialize");
  nn::TanhGaussianActor a(4, 2, std::vector<int>{16, 16}), b(4, 2, std::vector<int>{16, 16}), wrong(4, 2, std::vector<int>{8, 16});
  auto g = nn::make_generator(3);
  a->reset(g);
  nn::save_module(*a, dir + "/a.pt", {{"task", "x"}});
  auto meta = nn::load_module(*b, dir + "/a.pt");
  EXPECT_EQ(meta["task"], "x");
  auto pa = a->parameters(), pb = b->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
  try {
    nn::load_module(*wrong, dir + "/a.pt");
    FAIL();
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("trunk.layers.0.weight"), std::string::npos) << m;
    EXPECT_NE(m.find("shape [8, 4]"), std::string::npos) << m;
  }
  std::ofstream(dir + "/junk.pt") << "not a torch archive";
  EXPECT_THROW(nn::load_module(*b, dir + "/junk.pt"), InputError);
  EXPECT_THROW(nn::load_module(*b, dir + "/missing.pt"), IoError);
}

TEST(Sac, DeterministicForSeedAndThreads) {
  nn::set_threads(1);
  auto run = [] {
    rl::SacConfig c;
    c.hidden = {32, 32};
    rl::Sac sac(4, 1, c, 7);
    rl::ReplayBuffer buf(500, 4, 1);
    auto g = nn::make_generator(1);
    buf.add_batch({torch::randn({500, 4}, g), torch::rand({500, 1}, g) * 2 - 1, torch::randn({500, 1}, g),
                   torch::randn({500, 4}, g), torch::zeros({500, 1})});
    for (int i = 0; i < 30; ++i) sac.update(buf.sample(64, sac.generator()));
    return sac.actor()->parameters()[0].clone();
  };
  EXPECT_TRUE(torch::equal(run(), run()));
}

TEST(Sac, LearnsInvertedPendulum) {
  // Random actions balance the pole for about 5 steps; a learned policy holds it
  // for the whole 1000-step episode. Threshold: the best of the last three
  // evaluations (5 deterministic episodes each) has mean return >= 900.
  nn::set_threads(1);
  rl::OnlineSacTrainer tr("inverted_pendulum", pendulum_config(), 0);
  auto curve = tr.run();
  ASSERT_FALSE(curve.empty());
  auto random = envs::run_episodes(envs::Model::load(envs::task_spec("inverted_pendulum")), envs::random_policy(1), 10, 1);
  std::printf("inverted pendulum: random %.1f, SAC after %lld steps %.1f\n", random.mean_return(),
              (long long)curve.back().step, curve.back().mean_return);
  EXPECT_LT(random.mean_return(), 50);
  double best = 0;
  for (std::size_t k = curve.size() - 3; k < curve.size(); ++k) best = std::max(best, curve[k].mean_return);
  EXPECT_GE(best, 900.0);
}

TEST(OnlineSac, ResumesFromCheckpointWithoutLosingSteps) {
  nn::set_threads(1);
  auto dir = tmpdir("resume");
  auto c = pendulum_config();
  c.total_steps = 1200;
  c.start_steps = 1000;
  c.update_after = 500;
  c.eval_every = 600;
  c.checkpoint_every = 600;
  c.eval_episodes = 1;
  {
    rl::OnlineSacTrainer a("inverted_pendulum", c, 3, dir);
    a.run();
    EXPECT_EQ(a.step(), 1200);
    EXPECT_FALSE(a.resumed());
  }
  c.total_steps = 1800;
  rl::OnlineSacTrainer b("inverted_pendulum", c, 3, dir);
  auto curve = b.run();
  EXPECT_TRUE(b.resumed());
  EXPECT_EQ(b.step(), 1800);
  ASSERT_EQ(curve.size(), 3u);  // evaluations at 600, 1200 (kept) and 1800 (new)
  EXPECT_EQ(curve[0].step, 600);
  EXPECT_EQ(curve[2].step, 1800);
  EXPECT_GE(b.sac().updates(), 1800 - c.update_after);
  EXPECT_TRUE(std::filesystem::exists(dir + "/policies/step_1800.pt"));
  auto reread = rl::read_curve_csv(dir + "/curve.csv");
  EXPECT_EQ(reread.size(), 3u);
}

TEST(OnlineSac, CurveCsvWithBadCellsIsRejectedWithItsLine) {
  const std::string dir = std::filesystem::temp_directory_path().string() + "/boms-curve-csv";
  std::filesystem::create_directories(dir);
  const std::string header = "step,mean_return,std_return,mean_length,episodes_done,seconds,updates\n";
  const std::string good = "600,10.5,1.0,20,3,1.5,500\n";
  {
    std::ofstream(dir + "/ok.csv") << header << good << "1200,11,1,20,6,3.0,1100\r\n";
    auto c = rl::read_curve_csv(dir + "/ok.csv");
    ASSERT_EQ(c.size(), 2u);  // a CRLF line end is fine
    EXPECT_EQ(c[1].step, 1200);
  }
  for (const char* bad : {"1200,11abc,1,20,6,3.0,1100\n", "1200,,1,20,6,3.0,1100\n", "1200,11,1,20,6,3.0\n"}) {
    std::ofstream(dir + "/bad.csv") << header << good << bad;
    try {
      rl::read_curve_csv(dir + "/bad.csv");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}
