#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "distance/model_distance.hpp"
#include "distance/variants.hpp"

using namespace boms;
using namespace boms::distance;

namespace {
std::vector<dynamics::ProbabilisticEnsemble> random_models(int n, std::uint64_t seed) {
  dynamics::EnsembleConfig c;
  c.members = 3;
  c.elites = 2;
  c.hidden = {32, 32};
  c.weight_decay = {0, 0, 0};
  std::vector<dynamics::ProbabilisticEnsemble> v;
  for (int i = 0; i < n; ++i) {
    dynamics::ProbabilisticEnsemble m(4, 2, c);
    auto g = nn::make_generator(seed + i);
    m->reset(g);
    m->set_scaler(torch::randn({6}, g) * 0.1, torch::rand({6}, g) + 0.5);
    m->set_elites(i % 2 ? std::vector<int>{2, 0} : std::vector<int>{0, 1});
    v.push_back(m);
  }
  return v;
}
}  // namespace

TEST(Distance, SelfIsZeroOthersPositiveAndBatchedRowEqualsPairLoop) {
  auto models = random_models(7, 10);
  StackedModels stacked(models);
  auto g = nn::make_generator(1);
  auto states = torch::randn({200, 4}, g);
  nn::TanhGaussianActor pi(4, 2, std::vector<int>{16});
  pi->reset(g);
  auto actions = actor_actions(pi, 5);
  for (auto kind : {DistanceKind::paper, DistanceKind::rms})
    for (int l : {1, 3}) {
      DistanceConfig cfg;
      cfg.kind = kind;
      cfg.rollout_length = l;
      cfg.chunk = 3;  // several chunks
      auto row = distance_row(stacked, 2, states, actions, cfg, 42);
      EXPECT_EQ(row[2], 0.0);
      for (int j = 0; j < 7; ++j) {
        double ref = pair_distance(models[2], models[j], states, actions, cfg, 42);
        EXPECT_NEAR(row[j], ref, 1e-4 * (1 + ref)) << "kind " << int(kind) << " l " << l << " j " << j;
        if (j != 2) {
          EXPECT_GT(row[j], 1e-3);
        }
      }
      EXPECT_NEAR(pair_distance(models[4], models[4], states, actions, cfg, 42), 0.0, 1e-12);
    }
}

TEST(Distance, AlphaWeightsTheRewardTermAndRmsIsEuclidean) {
  auto models = random_models(5, 20);
  StackedModels stacked(models);
  auto g = nn::make_generator(2);
  auto states = torch::randn({100, 4}, g);
  auto actions = uniform_actions(2, 3);
  DistanceConfig a0, a10;
  a0.alpha = 0.0;
  a10.alpha = 10.0;
  auto r0 = distance_row(stacked, 0, states, actions, a0, 1);
  auto r10 = distance_row(stacked, 0, states, actions, a10, 1);
  for (int j = 1; j < 5; ++j) EXPECT_GT(r10[j], r0[j]);
  // RMS distances of stacked predictions embed in Euclidean space: the RBF kernel matrix is PSD.
  DistanceConfig rms;
  rms.kind = DistanceKind::rms;
  Eigen::MatrixXd d(5, 5);
  for (int i = 0; i < 5; ++i) d.row(i) = distance_row(stacked, i, states, actions, rms, 1).transpose();
  EXPECT_LT((d - d.transpose()).cwiseAbs().maxCoeff(), 1e-4);  // same noise, same actions: symmetric
  for (double l : {0.1, 1.0, 10.0}) EXPECT_GT(min_kernel_eigenvalue(d, l), -1e-8);
}

// The whole matrix under one policy holds every model's row under it: row i is
// distance_row(i) for the same seed, the diagonal is 0, the paper distance is
// symmetric (|a - b| = |b - a| on the same samples), and multi-step is refused.
TEST(Distance, MatrixUnderOnePolicyHoldsEveryRow) {
  auto models = random_models(7, 20);
  StackedModels stacked(models);
  auto g = nn::make_generator(3);
  auto states = torch::randn({150, 4}, g);
  nn::TanhGaussianActor pi(4, 2, std::vector<int>{16});
  pi->reset(g);
  auto actions = actor_actions(pi, 9);
  for (auto kind : {DistanceKind::paper, DistanceKind::rms}) {
    DistanceConfig cfg;
    cfg.kind = kind;
    cfg.alpha = 0.5;
    cfg.chunk = 3;
    const Eigen::MatrixXd m = distance_matrix(stacked, states, actions, cfg, 42);
    ASSERT_EQ(m.rows(), 7);
    for (int i = 0; i < 7; ++i) {
      EXPECT_EQ(m(i, i), 0.0);
      const Eigen::VectorXd row = distance_row(stacked, i, states, actions, cfg, 42);
      for (int j = 0; j < 7; ++j) {
        EXPECT_NEAR(m(i, j), row[j], 1e-5 * (1 + row[j])) << "kind " << int(kind) << " " << i << "," << j;
        EXPECT_NEAR(m(i, j), m(j, i), 1e-5 * (1 + m(i, j)));
        if (i != j) {
          EXPECT_GT(m(i, j), 1e-3);
        }
      }
    }
    // Another seed draws other samples: another matrix.
    EXPECT_GT((distance_matrix(stacked, states, actions, cfg, 43) - m).cwiseAbs().maxCoeff(), 1e-4);
  }
  DistanceConfig multi;
  multi.rollout_length = 3;
  EXPECT_THROW(distance_matrix(stacked, states, actions, multi, 42), InputError);
}

// One table of variants: names unique, each source's variants listed, the
// run's --distance-policy values derived from it, and every variant the table
// scripts replay (scripts/bank_tables.sh's loop) a registered one.
TEST(DistanceVariants, OneTableThatTheScriptsAndCommandsRead) {
  const auto names = distance_variant_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_EQ(names.front(), "paper");
  EXPECT_EQ(distance_variant("paper-l20", "test").config.rollout_length, 20);
  EXPECT_EQ(distance_variant("paper-alpha0.1", "test").config.alpha, 0.1);
  EXPECT_EQ(distance_variant("rms", "test").config.kind, DistanceKind::rms);
  EXPECT_EQ(distance_policies(),
            (std::vector<std::string>{"current", "weights", "model-based", "model-free", "uniform"}));
  try {
    distance_variant("paper-l7", "--kernel");
    ADD_FAILURE() << "an unknown variant was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed-uniform"), std::string::npos) << e.what();
  }
  std::ifstream script(std::string(BOMS_SOURCE_DIR) + "/scripts/bank_tables.sh");
  std::string line, loop;
  while (std::getline(script, line))
    if (line.rfind("for v in ", 0) == 0) loop = line.substr(9, line.find(';') - 9);
  ASSERT_FALSE(loop.empty()) << "no variant loop in scripts/bank_tables.sh";
  std::istringstream words(loop);
  int seen = 0;
  for (std::string w; words >> w; ++seen) EXPECT_NO_THROW(distance_variant(w, "scripts/bank_tables.sh")) << w;
  EXPECT_GE(seen, 5);
}

TEST(Distance, WeightDistance) {
  auto models = random_models(2, 30);
  EXPECT_EQ(weight_distance(models[0], models[0]), 0.0);
  EXPECT_GT(weight_distance(models[0], models[1]), 0.1);
}

// Fixed-policy ablations: states come from rollouts in M_i under the fixed
// policy, cut at termination; row i of the matrix is distance_row on them.
TEST(Distance, FixedPolicyRolloutsStopAtTerminationAndFillTheMatrix) {
  auto models = random_models(4, 30);
  StackedModels stacked(models);
  auto starts = torch::zeros({10, 4});  // healthy pendulum states (|angle| <= 0.2)
  auto actions = uniform_actions(2, 9);
  auto states = rollout_states(models[1], starts, actions, 100, envs::task_spec("inverted_pendulum"), 5);
  ASSERT_GE(states.size(0), 10);
  ASSERT_LE(states.size(0), 10 * 100);
  EXPECT_LE(states.select(1, 1).abs().max().item<double>(), 0.2);  // terminated states are never visited
  // Without a termination that random models trip (halfcheetah never terminates on finite states
  // within |x| < 100), all 10 x 100 states are visited; hopper-like termination cuts them.
  auto all = rollout_states(models[1], starts, actions, 100, envs::task_spec("halfcheetah"), 5);
  EXPECT_LE(all.size(0), 1000);
  EXPECT_GT(all.size(0), states.size(0));
  DistanceConfig cfg;
  auto d = fixed_policy_matrix(models, stacked, starts, actions, 100, envs::task_spec("inverted_pendulum"),
                               cfg, 77);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(d(i, i), 0.0);
    for (int j = 0; j < 4; ++j)
      if (j != i) {
        EXPECT_GT(d(i, j), 0.0);
      }
  }
  // Row i: candidate i's rollouts and its row, each from its own named stream of the seed.
  auto s2 = rollout_states(models[2], starts, actions, 100, envs::task_spec("inverted_pendulum"),
                           core::stream_seed(77, "fixed-policy-rollout", 2));
  auto row2 = distance_row(stacked, 2, s2, actions, cfg, core::stream_seed(77, "fixed-policy-row", 2));
  EXPECT_LT((d.row(2).transpose() - row2).cwiseAbs().maxCoeff(), 1e-12);
}

// Each state's previous action reaches pi_t: at the states it is the one
// given, along a multi-step rollout the action pi_t took the step before (an
// echo policy keeps the given actions; a drifting one agrees with the
// independent pair loop), and rollout_states reports each visited state's.
TEST(Distance, PreviousActionsFollowTheRollout) {
  auto models = random_models(5, 30);
  StackedModels stacked(models);
  auto g = nn::make_generator(2);
  auto states = torch::randn({64, 4}, g);
  auto prev = torch::rand({64, 2}, g) * 2 - 1;
  const ActionsOf echo = [](const torch::Tensor&, const torch::Tensor& p) { return p.clone(); };
  const ActionsOf fixed = [prev](const torch::Tensor&, const torch::Tensor&) { return prev.clone(); };
  const ActionsOf drift = [](const torch::Tensor& o, const torch::Tensor& p) {
    const auto last = p.defined() ? p : torch::zeros({o.size(0), 2});
    return (0.5 * last + 0.3 * torch::tanh(o.narrow(1, 0, 2))).clamp(-1, 1);
  };
  for (int l : {1, 3}) {
    DistanceConfig cfg;
    cfg.rollout_length = l;
    cfg.chunk = 2;
    const Eigen::VectorXd a = distance_row(stacked, 1, states, echo, cfg, 7, prev);
    const Eigen::VectorXd b = distance_row(stacked, 1, states, fixed, cfg, 7);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9) << "l " << l;
    const Eigen::VectorXd d = distance_row(stacked, 1, states, drift, cfg, 7, prev);
    for (int j : {0, 3}) {
      const double ref = pair_distance(models[1], models[j], states, drift, cfg, 7, prev);
      EXPECT_NEAR(d[j], ref, 1e-4 * (1 + ref)) << "l " << l << " j " << j;
    }
    if (l > 1) {
      EXPECT_GT((d - distance_row(stacked, 1, states, drift, cfg, 7)).cwiseAbs().maxCoeff(), 1e-4);
    }
  }
  const DistanceConfig one;
  EXPECT_LT(
      (distance_matrix(stacked, states, echo, one, 7, prev) - distance_matrix(stacked, states, fixed, one, 7))
          .cwiseAbs()
          .maxCoeff(),
      1e-9);

  const ActionsOf from_state = [](const torch::Tensor& o, const torch::Tensor&) {
    return torch::tanh(o.narrow(1, 0, 2));
  };
  torch::Tensor vp;
  const auto visited = rollout_states(models[0], states.narrow(0, 0, 6), from_state, 4,
                                      envs::task_spec("halfcheetah"), 5, prev.narrow(0, 0, 6), &vp);
  ASSERT_EQ(visited.size(0), 24);  // halfcheetah never terminates
  ASSERT_EQ(vp.size(0), 24);
  EXPECT_EQ((vp.narrow(0, 0, 6) - prev.narrow(0, 0, 6)).abs().max().item<double>(), 0.0);
  for (int t = 1; t < 4; ++t)
    EXPECT_LT((vp.narrow(0, 6 * t, 6) - from_state(visited.narrow(0, 6 * (t - 1), 6), {}))
                  .abs()
                  .max()
                  .item<double>(),
              1e-6)
        << "step " << t;
}
