#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "envs/vec_env.hpp"
#include "nn/serialize.hpp"
#include "nn/threads.hpp"
#include "rl/online_sac.hpp"
#include "rl/policy.hpp"
#include "rl/stacked_sac.hpp"
#include "test_util.hpp"

using namespace boms;

namespace {
using test::tmpdir;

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

TEST(Sac, DeterministicForSeedAndThreads) {
  // Same seed and thread count: bit-identical weights after 30 updates, for
  // 1 and 2 intra-op threads and for a 10-critic ensemble with EDAC's term.
  auto run = [](int threads, int n_critics, double eta) {
    nn::set_threads(threads);
    rl::SacConfig c;
    c.hidden = {32, 32};
    c.n_critics = n_critics;
    c.eta = eta;
    rl::Sac sac(4, 1, c, 7);
    rl::ReplayBuffer buf(500, 4, 1);
    auto g = nn::make_generator(1);
    buf.add_batch({torch::randn({500, 4}, g), torch::rand({500, 1}, g) * 2 - 1, torch::randn({500, 1}, g),
                   torch::randn({500, 4}, g), torch::zeros({500, 1})});
    for (int i = 0; i < 30; ++i) sac.update(buf.sample(64, sac.generator()));
    return std::make_pair(sac.actor()->parameters()[0].clone(), sac.critic()->parameters()[0].clone());
  };
  for (int threads : {1, 2})
    for (auto [n, eta] : {std::pair{2, 0.0}, std::pair{10, 1.0}}) {
      auto a = run(threads, n, eta), b = run(threads, n, eta);
      EXPECT_TRUE(torch::equal(a.first, b.first)) << threads << " threads, " << n << " critics";
      EXPECT_TRUE(torch::equal(a.second, b.second)) << threads << " threads, " << n << " critics";
    }
  // Thread counts may differ in the last bits (reduction order), never by much.
  auto one = run(1, 2, 0.0), two = run(2, 2, 0.0);
  EXPECT_LT((one.first - two.first).abs().max().item<double>(), 1e-3);
  nn::set_threads(1);
}

namespace {
// Critic member k set by hand to Q_k(s, a) = c_k + w_k * relu(s_0): one hidden
// unit reading obs[0], output weight w_k, output bias c_k.
void set_affine_members(nn::CriticEnsemble& q, const std::vector<double>& c, const std::vector<double>& w) {
  torch::NoGradGuard ng;
  for (auto& p : q->parameters()) p.zero_();
  auto l0 = q->net->layers[0], l1 = q->net->layers[1];
  for (std::size_t k = 0; k < c.size(); ++k) {
    l0->weight[k][0][0] = 1.0;
    l1->weight[k][0][0] = w[k];
    l1->bias[k][0][0] = c[k];
  }
}
}  // namespace

TEST(Sac, CriticTargetIsTheMinOverTheEnsemble) {
  nn::set_threads(1);
  rl::SacConfig cfg;
  cfg.hidden = {1};
  cfg.n_critics = 4;
  cfg.init_alpha = 1e-12;  // alpha * log pi vanishes: the target is r + gamma (1 - d) min_k Q_k
  cfg.gamma = 0.9;
  rl::Sac sac(2, 1, cfg, 3);
  const std::vector<double> c{3.0, -2.0, 5.0, 1.0}, w{0.0, 4.0, -1.0, 0.5};
  set_affine_members(sac.critic_target_net(), c, w);
  // s0 = 0: member 1 (-2) is lowest; s0 = 3: member 2 (5 - 3 = 2 vs 10, 3, 2.5) is; s0 = -1 acts as 0.
  const std::vector<float> s0{0.0f, 3.0f, -1.0f, 10.0f};
  const std::vector<float> r{1.0f, 0.5f, -1.0f, 2.0f}, d{0.0f, 0.0f, 0.0f, 1.0f};
  rl::Batch b;
  b.next_obs = torch::zeros({4, 2});
  for (int i = 0; i < 4; ++i) b.next_obs[i][0] = s0[i];
  b.rew = torch::from_blob(const_cast<float*>(r.data()), {4, 1}, torch::kFloat).clone();
  b.done = torch::from_blob(const_cast<float*>(d.data()), {4, 1}, torch::kFloat).clone();
  b.obs = torch::zeros({4, 2});
  b.act = torch::zeros({4, 1});
  auto t = sac.critic_target(b);
  for (int i = 0; i < 4; ++i) {
    double x = std::max(0.0f, s0[i]), m = 1e300;
    for (int k = 0; k < 4; ++k) m = std::min(m, c[k] + w[k] * x);
    const double expect = r[i] + 0.9 * (1.0 - d[i]) * m;
    EXPECT_NEAR(t[i][0].item<double>(), expect, 1e-5) << "row " << i;
  }
  // A twin critic on the same first two members takes the min of those two only.
  rl::SacConfig two = cfg;
  two.n_critics = 2;
  rl::Sac sac2(2, 1, two, 3);
  set_affine_members(sac2.critic_target_net(), {3.0, -2.0}, {0.0, 4.0});
  auto t2 = sac2.critic_target(b);
  EXPECT_NEAR(t2[1][0].item<double>(), 0.5 + 0.9 * std::min(3.0, -2.0 + 12.0), 1e-5);
}

TEST(Sac, DiversityTermOnHandSetGradients) {
  // Q_k(s, a) = relu(u_k . a + 10): for |a| < 1 its action gradient is u_k, so
  // the term is sum_{j != k} cos(u_j, u_k) / (N - 1), averaged over the batch.
  nn::set_threads(1);
  auto term = [](const std::vector<std::vector<double>>& u) {
    rl::SacConfig cfg;
    cfg.hidden = {1};
    cfg.n_critics = static_cast<int>(u.size());
    cfg.eta = 1.0;
    const int ad = static_cast<int>(u[0].size());
    rl::Sac sac(1, ad, cfg, 1);
    {
      torch::NoGradGuard ng;
      for (auto& p : sac.critic()->parameters()) p.zero_();
      auto l0 = sac.critic()->net->layers[0], l1 = sac.critic()->net->layers[1];
      for (std::size_t k = 0; k < u.size(); ++k) {
        for (int j = 0; j < ad; ++j) l0->weight[k][1 + j][0] = u[k][j];  // input = [obs (1), act]
        l0->bias[k][0][0] = 10.0;
        l1->weight[k][0][0] = 1.0;
      }
    }
    rl::Batch b;
    auto g = nn::make_generator(2);
    b.obs = torch::randn({8, 1}, g);
    b.act = torch::rand({8, ad}, g) * 1.8 - 0.9;
    return sac.diversity_loss(b).item<double>();
  };
  EXPECT_NEAR(term({{1, 0, 0}, {1, 0, 0}, {1, 0, 0}}), 3.0, 1e-5);   // identical: N
  EXPECT_NEAR(term({{1, 0, 0}, {0, 2, 0}, {0, 0, -3}}), 0.0, 1e-5);  // orthogonal: 0
  EXPECT_NEAR(term({{1, 1}, {-2, -2}}), -2.0, 1e-5);                 // opposite: -1 per ordered pair
  EXPECT_NEAR(term({{1, 0}, {1, 1}}), 2.0 * std::sqrt(0.5), 1e-5);   // 45 degrees
}

TEST(Sac, LearnsInvertedPendulum) {
  // Random actions balance the pole for about 5 steps; a learned policy holds it
  // for the whole 1000-step episode. Threshold: the best of the last three
  // evaluations (5 deterministic episodes each) has mean return >= 900.
  nn::set_threads(1);
  rl::OnlineSacTrainer tr(envs::task_spec("inverted_pendulum"), pendulum_config(), 0);
  auto curve = tr.run();
  ASSERT_FALSE(curve.empty());
  auto random = envs::run_episodes(envs::Model::load(envs::task_spec("inverted_pendulum")),
                                   envs::random_policy(1), 10, 1);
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
    rl::OnlineSacTrainer a(envs::task_spec("inverted_pendulum"), c, 3, dir);
    a.run();
    EXPECT_EQ(a.step(), 1200);
    EXPECT_FALSE(a.resumed());
  }
  c.total_steps = 1800;
  rl::OnlineSacTrainer b(envs::task_spec("inverted_pendulum"), c, 3, dir);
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
  for (const char* bad :
       {"1200,11abc,1,20,6,3.0,1100\n", "1200,,1,20,6,3.0,1100\n", "1200,11,1,20,6,3.0\n"}) {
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

TEST(StackedSac, EqualsSingleLearnersWithTheSameSeeds) {
  // P = 3 learners stacked vs 3 Sac objects with the same seeds, 10 updates on
  // batches drawn from each learner's own generator: same weights, temperature
  // and stochastic actions to float tolerance (only matmul rounding differs),
  // with 5 critics each and EDAC's diversity term on.
  nn::set_threads(1);
  rl::SacConfig c;
  c.hidden = {32, 32};
  c.n_critics = 5;
  c.eta = 1.0;
  c.cosine_steps = 20;
  const std::vector<std::uint64_t> seeds{11, 12, 13};
  rl::ReplayBuffer buf(500, 4, 2);
  auto g = nn::make_generator(1);
  buf.add_batch({torch::randn({500, 4}, g), torch::rand({500, 2}, g) * 2 - 1, torch::randn({500, 1}, g),
                 torch::randn({500, 4}, g), (torch::rand({500, 1}, g) < 0.1).to(torch::kFloat)});
  std::vector<std::unique_ptr<rl::Sac>> single;
  for (auto s : seeds) single.push_back(std::make_unique<rl::Sac>(4, 2, c, s));
  rl::StackedSac stacked(4, 2, c, seeds);
  for (int u = 0; u < 10; ++u) {
    std::vector<rl::Batch> bs;
    for (int p = 0; p < 3; ++p) {
      single[p]->update(buf.sample(64, single[p]->generator()));
      bs.push_back(buf.sample(64, stacked.generator(p)));
    }
    stacked.update(rl::stack_batches(bs));
  }
  auto obs = torch::randn({16, 4}, g);
  for (int p = 0; p < 3; ++p) {
    auto a = single[p]->actor()->parameters(), b = stacked.actor(p)->parameters();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_LT((a[i] - b[i]).abs().max().item<double>(), 1e-5) << "learner " << p << " tensor " << i;
    EXPECT_NEAR(single[p]->alpha(), stacked.alphas()[p], 1e-6);
    auto ca = single[p]->critic()->parameters();
    auto cb = stacked.critic_member_weights(p);
    EXPECT_LT((ca[0] - cb).abs().max().item<double>(), 1e-5) << "critic of learner " << p;
    auto da = single[p]->act(obs, true), db = stacked.actor(p)->deterministic(obs);
    EXPECT_LT((da - db).abs().max().item<double>(), 1e-5);
    auto sa = single[p]->act(obs, false), sb = stacked.sample_action(p, obs);  // the generators stay in step
    EXPECT_LT((sa - sb).abs().max().item<double>(), 1e-5);
  }
  // The learners differ from one another (the test would pass trivially otherwise).
  EXPECT_GT(
      (stacked.actor(0)->parameters()[0] - stacked.actor(1)->parameters()[0]).abs().max().item<double>(),
      1e-2);
}

TEST(SacConfig, OutOfRangeAndWrongTypedValuesAreBothConfigErrors) {
  auto parse = [](const std::string& text) {
    return rl::sac_config_from_toml(core::Config::parse(text, "bad.toml"));
  };
  EXPECT_EQ(parse("n_critics = 10\neta = 1.0\n").n_critics, 10);
  for (const char* bad : {"gamma = 2.0", "gamma = \"high\"", "n_critics = 0", "n_critics = 2.5", "eta = -1.0",
                          "n_critics = 1\neta = 1.0", "hidden = [64, 0]"}) {
    try {
      parse(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << bad << ": not a ConfigError: " << e.what();
    }
  }
}

// A checkpointed replay buffer resumes in time order: a full ring loaded into
// the same capacity keeps overwriting its oldest row; loaded into a larger one
// (a run resumed with more total steps) it is unrolled, and new rows follow
// the newest instead of overwriting the oldest; a partly filled buffer
// continues after its last row.
TEST(ReplayBuffer, ResumesInTimeOrderWhateverTheNewCapacity) {
  const auto dir = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "replay-resume";
  std::filesystem::create_directories(dir);
  auto add = [](rl::ReplayBuffer& b, double r) {
    const double o[1] = {r}, a[1] = {0.0};
    b.add(o, a, r, o, false);
  };
  auto rewards = [](const rl::ReplayBuffer& b) {
    auto r = b.all().rew.flatten();
    return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
  };
  rl::ReplayBuffer ring(4, 1, 1);
  for (int k = 1; k <= 6; ++k) add(ring, k);  // rows now 5 6 3 4, oldest (3) at the cursor
  ring.save((dir / "ring.pt").string());
  rl::ReplayBuffer same(4, 1, 1);
  same.load((dir / "ring.pt").string());
  add(same, 7);  // overwrites 3, the oldest
  EXPECT_EQ(rewards(same), (std::vector<float>{5, 6, 7, 4}));
  rl::ReplayBuffer larger(10, 1, 1);
  larger.load((dir / "ring.pt").string());
  EXPECT_EQ(rewards(larger), (std::vector<float>{3, 4, 5, 6}));  // unrolled into time order
  add(larger, 7);
  EXPECT_EQ(rewards(larger), (std::vector<float>{3, 4, 5, 6, 7}));
  rl::ReplayBuffer part(10, 1, 1);
  for (int k = 1; k <= 3; ++k) add(part, k);
  part.save((dir / "part.pt").string());
  rl::ReplayBuffer resumed(20, 1, 1);
  resumed.load((dir / "part.pt").string());
  add(resumed, 4);
  EXPECT_EQ(rewards(resumed), (std::vector<float>{1, 2, 3, 4}));
}
