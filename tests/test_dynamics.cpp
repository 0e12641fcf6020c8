#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "dynamics/candidate_training.hpp"
#include "dynamics/candidates.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "envs/task.hpp"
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
    d.next_observations.insert(d.next_observations.end(),
                               {float(m0 + 0.01 * rng.normal()), float(m1 + 0.1 * rng.normal())});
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
  auto m = train_ensemble(d, small_config(), 3,
                          [&](const EpochReport& r, ProbabilisticEnsemble&) { epochs = r.epoch; });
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
  EXPECT_FALSE(r.update({0.98, 1.0}));  // member 0 improves by 2% -> 0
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
      alea_obs =
          std::max(alea_obs, std[i][b].narrow(0, 0, od).norm().item<double>());  // without the reward's std
      for (int j = 0; j < K; ++j)
        best =
            std::max(best, (mean[i][b].narrow(0, 0, od) - mean[j][b].narrow(0, 0, od)).norm().item<double>());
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

namespace {
bool same_weights(ProbabilisticEnsemble& a, ProbabilisticEnsemble& b) {
  auto pa = a->named_parameters(), pb = b->named_parameters();
  auto ba = a->named_buffers(), bb = b->named_buffers();
  if (pa.size() != pb.size() || ba.size() != bb.size()) return false;
  for (const auto& kv : pa)
    if (!torch::equal(kv.value(), pb[kv.key()])) return false;
  for (const auto& kv : ba)
    if (!torch::equal(kv.value(), bb[kv.key()])) return false;
  return true;
}
}  // namespace

// A training interrupted after epoch 2 and resumed from its checkpoint ends
// with the same weights, bit for bit, as one that ran through.
TEST(Ensemble, CheckpointedTrainingResumesToTheUninterruptedWeights) {
  nn::set_threads(1);
  namespace fs = std::filesystem;
  auto d = linear_system(1500, 2);
  auto cfg = small_config();
  cfg.max_epochs = 5;
  auto through = train_ensemble(d, cfg, 7, {});
  const auto dir = fs::temp_directory_path() / "boms-ensemble-resume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string state = (dir / "state.json").string();
  EXPECT_EQ(checkpointed_epoch(state), 0);
  EXPECT_THROW(train_ensemble(
                   d, cfg, 7,
                   [](const EpochReport& r, ProbabilisticEnsemble&) {
                     if (r.epoch == 3) throw std::runtime_error("interrupted");
                   },
                   state),
               std::runtime_error);
  EXPECT_EQ(checkpointed_epoch(state), 2);
  std::vector<int> epochs;
  auto resumed = train_ensemble(
      d, cfg, 7, [&](const EpochReport& r, ProbabilisticEnsemble&) { epochs.push_back(r.epoch); }, state);
  EXPECT_EQ(epochs, (std::vector<int>{3, 4, 5}));
  EXPECT_TRUE(same_weights(through, resumed));
  EXPECT_EQ(checkpointed_epoch(state), 5);
  EXPECT_TRUE(fs::exists(state + ".5.model"));
  EXPECT_FALSE(fs::exists(state + ".4.model"));  // only the last epoch's files are kept
  // A finished checkpoint trains nothing more and returns the final model.
  epochs.clear();
  auto again = train_ensemble(
      d, cfg, 7, [&](const EpochReport& r, ProbabilisticEnsemble&) { epochs.push_back(r.epoch); }, state);
  EXPECT_TRUE(epochs.empty());
  EXPECT_TRUE(same_weights(through, again));
  // A lower epoch cap than the checkpoint's epoch trains nothing more either.
  cfg.max_epochs = 3;
  train_ensemble(
      d, cfg, 7, [&](const EpochReport& r, ProbabilisticEnsemble&) { epochs.push_back(r.epoch); }, state);
  EXPECT_TRUE(epochs.empty());
  cfg.max_epochs = 5;
  // A checkpoint of another run is refused, not silently mixed in.
  EXPECT_THROW(train_ensemble(d, cfg, 8, {}, state), InputError);
  EXPECT_THROW(train_ensemble(linear_system(1400, 2), cfg, 7, {}, state), InputError);
  std::ofstream(dir / "bad.json") << "{\"epoch\": \"two\"}";
  EXPECT_THROW(checkpointed_epoch((dir / "bad.json").string()), InputError);
  remove_training_state(state);
  EXPECT_FALSE(fs::exists(state));
  EXPECT_FALSE(fs::exists(state + ".5.model"));
}

namespace {

// N transitions of a linear toy system with the task's dimensions (s' = s + 0.1 a_0).
data::Dataset pendulum_like(const envs::TaskSpec& spec, int n) {
  core::Rng rng(5);
  data::Dataset raw;
  raw.obs_dim = spec.obs_dim;
  raw.act_dim = spec.act_dim;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < spec.obs_dim; ++k) raw.observations.push_back(float(rng.normal()));
    for (int k = 0; k < spec.act_dim; ++k) raw.actions.push_back(float(rng.uniform(-1, 1)));
    for (int k = 0; k < spec.obs_dim; ++k)
      raw.next_observations.push_back(raw.observations[i * spec.obs_dim + k] +
                                      0.1f * raw.actions[i * spec.act_dim]);
    raw.rewards.push_back(1.0f);
    raw.terminals.push_back(0);
    raw.timeouts.push_back(i % 100 == 99);
  }
  return raw;
}

// Three members of two hidden layers of `width`, no early stop before `epochs`.
EnsembleConfig toy_ensemble(int width, int epochs) {
  EnsembleConfig cfg = small_config();
  cfg.members = 3;
  cfg.hidden = {width, width};
  cfg.patience = 100000;
  cfg.max_epochs = epochs;
  return cfg;
}

}  // namespace

// kill -9 in the middle of a candidate set's training: the rerun continues
// after the last checkpointed epoch and keeps the same candidates (same
// epochs, holdout MSEs and file hashes) as a run that was never interrupted.
TEST(Candidates, KilledTrainingContinuesAfterItsLastEpoch) {
  nn::set_threads(1);
  namespace fs = std::filesystem;
  const auto& spec = envs::task_spec("inverted_pendulum");
  const data::Dataset raw = pendulum_like(spec, 3000);
  EnsembleConfig cfg = toy_ensemble(32, 100000);  // runs until killed
  const auto base = fs::temp_directory_path() / "boms-candidates-kill";
  fs::remove_all(base);
  const std::string killed = (base / "killed").string(), fresh = (base / "fresh").string();
  const std::string state = killed + "/seed0/training-state.json";
  pid_t pid = fork();
  if (pid == 0) {
    try {
      train_candidates(raw, spec, "synthetic", cfg, 1, 3, 11, killed);
    } catch (...) {
    }
    _exit(0);
  }
  for (int i = 0; i < 3000 && checkpointed_epoch(state) < 4; ++i) usleep(20000);
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const int e = checkpointed_epoch(state);
  ASSERT_GE(e, 4) << "the child did not reach epoch 4";
  cfg.max_epochs = e + 2;  // not part of a checkpoint's identity: the rerun stops two epochs later
  std::vector<int> epochs_before;
  for (auto& f : fs::directory_iterator(killed + "/seed0"))
    if (f.path().extension() == ".pt") epochs_before.push_back(std::stoi(f.path().stem().string().substr(6)));
  EXPECT_FALSE(epochs_before.empty());
  auto a = train_candidates(raw, spec, "synthetic", cfg, 1, 3, 11, killed);
  auto b = train_candidates(raw, spec, "synthetic", cfg, 1, 3, 11, fresh);
  ASSERT_EQ(a.size(), 3);
  ASSERT_EQ(b.size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.candidates[i].epoch, e + i);
    EXPECT_EQ(a.candidates[i].epoch, b.candidates[i].epoch);
    EXPECT_EQ(a.candidates[i].holdout_mse, b.candidates[i].holdout_mse);
    EXPECT_EQ(a.candidates[i].hash, b.candidates[i].hash);
  }
  EXPECT_FALSE(fs::exists(state));  // removed once the seed finished
  EXPECT_FALSE(fs::exists(killed + "/seed0/kept.json"));
  int pt = 0;  // only the kept epochs' files remain (a write the kill cut short may leave a .tmp file)
  for (auto& f : fs::directory_iterator(killed + "/seed0")) pt += f.path().extension() == ".pt";
  EXPECT_EQ(pt, 3);
}

// Processes sharing a candidate folder (a bank's workers) train different
// seeds at once: a seed another process holds is skipped, not waited for;
// once its holder leaves it unfinished, it is trained here; the set equals
// one trained alone.
TEST(Candidates, SeedsClaimedByAnotherProcessAreSkippedThenTakenOver) {
  nn::set_threads(1);
  namespace fs = std::filesystem;
  const auto& spec = envs::task_spec("inverted_pendulum");
  const data::Dataset raw = pendulum_like(spec, 1000);
  const EnsembleConfig cfg = toy_ensemble(16, 3);
  const auto base = fs::temp_directory_path() / "boms-candidates-claims";
  fs::remove_all(base);
  const std::string shared = (base / "shared").string(), alone = (base / "alone").string();
  fs::create_directories(shared);
  auto held = std::make_unique<core::FileClaim>(shared + "/seed0.claim", /*wait=*/false);
  ASSERT_TRUE(held->held());
  CandidateSet got;
  std::exception_ptr failed;
  std::thread other([&] {
    try {
      got = train_candidates(raw, spec, "synthetic", cfg, 2, 2, 11, shared);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  for (int i = 0; i < 3000 && !fs::exists(shared + "/seed1/finished.json"); ++i) usleep(20000);
  EXPECT_TRUE(fs::exists(shared + "/seed1/finished.json")) << "seed 1 was not trained while seed 0 was held";
  EXPECT_FALSE(fs::exists(shared + "/seed0/finished.json")) << "seed 0 was trained under another's claim";
  held.reset();  // the holder leaves without finishing seed 0
  other.join();
  ASSERT_FALSE(failed);
  const auto want = train_candidates(raw, spec, "synthetic", cfg, 2, 2, 11, alone);
  ASSERT_EQ(got.size(), 4);
  ASSERT_EQ(want.size(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(got.candidates[i].seed, want.candidates[i].seed) << i;
    EXPECT_EQ(got.candidates[i].epoch, want.candidates[i].epoch) << i;
    EXPECT_EQ(got.candidates[i].hash, want.candidates[i].hash) << i;
  }
}
