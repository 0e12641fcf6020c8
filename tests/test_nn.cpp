// nn/: layers, the actor, the critic ensemble and weight files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "test_util.hpp"

using namespace boms;

namespace {
using test::tmpdir;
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

TEST(CriticEnsemble, MembersAreIndependentNetworks) {
  // Member k of a 5-critic ensemble equals a plain MLP with member k's weights,
  // and forward_per_member gives each member its own actions.
  const int n = 5, od = 3, ad = 2;
  nn::CriticEnsemble c(od, ad, std::vector<int>{8}, n);
  auto g = nn::make_generator(4);
  c->reset(g);
  auto obs = torch::randn({6, od}, g);
  auto act = torch::rand({n, 6, ad}, g) * 2 - 1;
  auto shared = c->forward(obs, act[0]);
  auto own = c->forward_per_member(obs, act);
  ASSERT_EQ(shared.sizes(), (std::vector<int64_t>{n, 6, 1}));
  for (int k = 0; k < n; ++k) {
    auto l0 = c->net->layers[0], l1 = c->net->layers[1];
    auto x = torch::cat({obs, act[k]}, 1);
    auto qk = torch::relu(x.matmul(l0->weight[k]) + l0->bias[k]).matmul(l1->weight[k]) + l1->bias[k];
    EXPECT_LT((own[k] - qk).abs().max().item<double>(), 1e-5) << "member " << k;
  }
  EXPECT_LT((shared[0] - own[0]).abs().max().item<double>(), 1e-6);
  EXPECT_THROW(nn::CriticEnsemble(od, ad, std::vector<int>{8}, 0), c10::Error);
}

TEST(Serialize, RoundTripAndShapeMismatchNamesTensor) {
  auto dir = tmpdir("serialize");
  nn::TanhGaussianActor a(4, 2, std::vector<int>{16, 16}), b(4, 2, std::vector<int>{16, 16}),
      wrong(4, 2, std::vector<int>{8, 16});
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

TEST(Serialize, CriticEnsembleOfAnotherSizeIsRefused) {
  auto dir = tmpdir("serialize-critic");
  nn::CriticEnsemble ten(3, 1, std::vector<int>{8}, 10), two(3, 1, std::vector<int>{8}, 2);
  auto g = nn::make_generator(5);
  ten->reset(g);
  nn::save_module(*ten, dir + "/c.pt");
  EXPECT_THROW(nn::load_module(*two, dir + "/c.pt"), InputError);
}
