// The policy cache: a candidate's own policy, shared seeds, waiting on another process,
// batches, resuming an interrupted batch, and the learner it is given.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "campaign/rambo_candidates.hpp"
#include "core/error.hpp"
#include "data/d4rl_hdf5.hpp"
#include "datagen/collect.hpp"
#include "datagen/datasets.hpp"
#include "dynamics/candidates.hpp"
#include "dynamics/manifest.hpp"
#include "envs/task.hpp"
#include "loop/boms_run.hpp"
#include "loop/distance_rows.hpp"
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "loop_test_util.hpp"
#include "nn/layers.hpp"
#include "nn/threads.hpp"
#include "recording_policy.hpp"
#include "rl/actor_file.hpp"
#include "rl/planner.hpp"
#include "rl/policy.hpp"
#include "rl/policy_learner.hpp"
#include "rl/stacked_mopo.hpp"
#include "session/session.hpp"

using namespace boms;
namespace fs = std::filesystem;
using nlohmann::json;
using test::records;
using test::tiny;
using test::tiny_candidates;

namespace {
[[maybe_unused]] std::string root() { return test::loop_root(); }
}  // namespace

// Candidates that bring their own policy (RAMBO) are used as they are.
TEST(PolicyCache, UsesACandidatesOwnPolicyWithoutTraining) {
  nn::set_threads(1);
  auto t = tiny_candidates("own-policy");
  auto& set = t.set;
  // Any cached policy becomes every candidate's own policy.
  std::string cached;
  for (auto& e : fs::directory_iterator(t.dir + "/policies"))
    if (e.path().extension() == ".pt") cached = e.path().string();
  ASSERT_FALSE(cached.empty());
  fs::copy_file(cached, t.dir + "/candidates/own.pt", fs::copy_options::overwrite_existing);
  for (auto& c : set.candidates) c.policy = "own.pt";
  set.save(t.dir + "/candidates/own.json");
  auto own = dynamics::CandidateSet::load(t.dir + "/candidates/own.json");
  loop::PolicyCache cache(t.dir + "/own-cache", own, t.d, t.cfg, 0);
  for (int i = 0; i < own.size(); ++i) {
    EXPECT_EQ(cache.path(i), t.dir + "/candidates/own.pt");
    EXPECT_TRUE(cache.has(i));
  }
  auto a = rl::actor_of(*cache.get_or_train(own.size() - 1), "own policy");
  EXPECT_EQ(cache.trained(), 0);
  auto b = rl::load_actor_file(cached, own.obs_dim, own.act_dim);
  auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_TRUE(torch::equal(pa[k], pb[k]));
}

// [policy] seeds: under "shared" two candidates with the same weights (files
// that differ only in their metadata, so their hashes differ) get identical
// policies; under "per-candidate" they get different ones. The two modes
// never share cache files, and per-candidate keeps the keys of boms 0.2.
TEST(PolicyCache, SharedSeedsGiveTheSameModelTheSamePolicy) {
  nn::set_threads(1);
  auto t = tiny_candidates("shared-seeds");
  auto model = dynamics::load_model(t.set, 0);
  dynamics::save_candidate(model, t.dir + "/candidates/twin.pt", 99, 99, t.set.candidates[0].holdout_mse);
  dynamics::CandidateSet twins = t.set;
  twins.candidates = {t.set.candidates[0], t.set.candidates[0]};
  twins.candidates[1].file = "twin.pt";
  twins.candidates[1].hash = dynamics::file_hash(t.dir + "/candidates/twin.pt");
  ASSERT_NE(twins.candidates[0].hash, twins.candidates[1].hash);
  twins.save(t.dir + "/candidates/twins.json");
  twins = dynamics::CandidateSet::load(t.dir + "/candidates/twins.json");

  auto max_diff = [&](loop::PolicyCache& c) {
    auto a = rl::actor_of(*c.get_or_train(0), "twin 0"), b = rl::actor_of(*c.get_or_train(1), "twin 1");
    auto pa = a->parameters(), pb = b->parameters();
    double m = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) m = std::max(m, (pa[k] - pb[k]).abs().max().item<double>());
    return m;
  };
  const std::string dir = t.dir + "/shared-seeds-cache";
  fs::remove_all(dir);
  loop::PolicyCache shared(dir, twins, t.d, t.cfg, 7, rl::PolicySeeds::shared);
  loop::PolicyCache own(dir, twins, t.d, t.cfg, 7, rl::PolicySeeds::per_candidate);
  EXPECT_EQ(shared.seed_of(0), shared.seed_of(1));
  EXPECT_NE(own.seed_of(0), own.seed_of(1));
  EXPECT_EQ(own.seed_of(0), loop::mopo_policy_seed(7, twins.candidates[0].hash)) << "the 0.2 derivation";
  EXPECT_NE(shared.path(0), own.path(0)) << "the modes are keyed apart";
  EXPECT_EQ(own.path(0), loop::PolicyCache(dir, twins, t.d, t.cfg, 7).path(0))
      << "per-candidate keeps the old keys";
  EXPECT_EQ(max_diff(shared), 0.0) << "same model, same seed streams: the same policy";
  EXPECT_GT(max_diff(own), 1e-3) << "same model, different seeds: different policies";
  EXPECT_EQ(shared.trained() + own.trained(), 4);

  // The profile setting, and a clear error for an unknown mode.
  EXPECT_EQ(loop::load_profile("tiny").policy_seeds, rl::PolicySeeds::shared);
  const std::string bad = t.dir + "/bad-seeds.toml";
  std::ofstream(bad) << "[policy]\nseeds = \"per-model\"\n";
  try {
    loop::load_profile(bad);
    ADD_FAILURE() << "an unknown seeds mode was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("policy.seeds"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shared or per-candidate"), std::string::npos) << e.what();
  }
}

// A process that finds another one training the same policy (its claim held)
// waits, then uses that policy instead of training its own; if the other one
// dies without a result, it trains the policy itself.
TEST(PolicyCache, WaitsForAnotherProcessTrainingTheSamePolicy) {
  nn::set_threads(1);
  auto t = tiny_candidates("claims");
  auto& set = t.set;
  auto& d = t.d;
  auto& cfg = t.cfg;
  const std::string dir = t.dir + "/claims-cache";
  // The run's own cache holds the policy of the candidate it evaluated: the donor.
  loop::PolicyCache donor(t.dir + "/policies", set, d, cfg, 0, loop::load_profile("tiny").policy_seeds);
  int k = 0;
  while (k < set.size() && !donor.has(k)) ++k;
  ASSERT_LT(k, set.size());

  for (bool holder_delivers : {true, false}) {
    fs::remove_all(dir);
    loop::PolicyCache cache(dir, set, d, cfg, 0);
    const std::string claim = cache.path(k) + ".claim", target = cache.path(k), tmp = target + ".tmp-child";
    std::ifstream in(donor.path(k), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(bytes.empty());
    // The "other process": a child that takes the claim, holds it 1.5 s, then
    // either puts the donor's policy in place (write + rename, as a save does)
    // or dies without one. Only system calls after fork.
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int fd = ::open(claim.c_str(), O_CREAT | O_RDWR, 0644);
      if (fd < 0 || ::flock(fd, LOCK_EX) != 0) ::_exit(1);
      if (::write(ready[1], "x", 1) != 1) ::_exit(1);
      ::usleep(1500 * 1000);
      if (holder_delivers) {
        int out = ::open(tmp.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
        if (out < 0 || ::write(out, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size()))
          ::_exit(1);
        ::close(out);
        if (::rename(tmp.c_str(), target.c_str()) != 0) ::_exit(1);
      }
      ::_exit(0);  // the kernel releases the lock
    }
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ::close(ready[0]);
    ::close(ready[1]);
    EXPECT_FALSE(cache.train_unless_claimed(k));  // claimed: skipped, not waited for
    EXPECT_EQ(cache.trained(), 0);
    auto t0 = std::chrono::steady_clock::now();
    cache.get_or_train(k);  // waits for the claim
    double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_GE(waited, 1.0) << "did not wait for the claim";
    EXPECT_EQ(cache.trained(), holder_delivers ? 0 : 1);
    EXPECT_TRUE(cache.has(k));
    EXPECT_FALSE(cache.train_unless_claimed(k));  // cached now
  }
}

// Training several candidates' policies together gives each the policy its
// single training gives (same seed, float tolerance), skips cached and claimed
// candidates, and leaves no claim behind.
TEST(PolicyCache, BatchTrainingEqualsSingleTrainingAndSkipsClaimed) {
  nn::set_threads(1);
  auto t = tiny_candidates("batch");
  ASSERT_GE(t.set.size(), 4);
  const std::string single_dir = t.dir + "/single-cache", batch_dir = t.dir + "/batch-cache";
  fs::remove_all(single_dir);
  fs::remove_all(batch_dir);
  loop::PolicyCache single(single_dir, t.set, t.d, t.cfg, 5), batch(batch_dir, t.set, t.d, t.cfg, 5);
  for (int i : {0, 2, 3}) single.get_or_train(i);
  // Candidate 3 is already cached in the batch cache; candidate 1 is claimed by "another process".
  fs::create_directories(batch_dir);
  fs::copy_file(single.path(3), batch.path(3));
  int fd = ::open((batch.path(1) + ".claim").c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(fd, 0);
  pid_t pid = ::fork();
  if (pid == 0) {  // holds the claim in a separate open file description until killed
    int cfd = ::open((batch.path(1) + ".claim").c_str(), O_RDWR);
    if (cfd < 0 || ::flock(cfd, LOCK_EX) != 0) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  while (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // wait until the child holds it
    ::flock(fd, LOCK_UN);
    ::usleep(10000);
  }
  auto trained = batch.train_batch_unless_claimed({0, 1, 2, 3});
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ::close(fd);
  EXPECT_EQ(trained, (std::vector<int>{0, 2}));
  EXPECT_EQ(batch.trained(), 2);
  EXPECT_FALSE(batch.has(1));
  for (int i : {0, 2}) {
    auto a = rl::load_actor_file(single.path(i), t.set.obs_dim, t.set.act_dim);
    auto b = rl::load_actor_file(batch.path(i), t.set.obs_dim, t.set.act_dim);
    auto pa = a->parameters(), pb = b->parameters();
    for (std::size_t k = 0; k < pa.size(); ++k)
      EXPECT_LT((pa[k] - pb[k]).abs().max().item<double>(), 1e-4) << "candidate " << i << " tensor " << k;
  }
  for (auto& e : fs::directory_iterator(batch_dir))  // only the other process's claim file is left
    if (e.path().extension() == ".claim") {
      EXPECT_EQ(e.path().string(), batch.path(1) + ".claim");
    }
}

// A stacked batch interrupted after an epoch resumes from the state the cache
// keeps for it (batch_state_dir) and saves the policies an uninterrupted batch
// saves; the state is removed once they are saved, and an unreadable state is
// refused with the file named.
TEST(PolicyCache, AnInterruptedBatchResumesFromItsState) {
  nn::set_threads(1);
  auto t = tiny_candidates("batch-resume");
  ASSERT_GE(t.set.size(), 2);
  ASSERT_EQ(t.cfg.epochs, 2);
  const std::string whole_dir = t.dir + "/whole-cache", resumed_dir = t.dir + "/resumed-cache",
                    bad_dir = t.dir + "/bad-cache";
  for (const auto& d : {whole_dir, resumed_dir, bad_dir}) fs::remove_all(d);
  loop::PolicyCache whole(whole_dir, t.set, t.d, t.cfg, 5), resumed(resumed_dir, t.set, t.d, t.cfg, 5),
      bad(bad_dir, t.set, t.d, t.cfg, 5);
  EXPECT_EQ(whole.train_batch_unless_claimed({0, 1}), (std::vector<int>{0, 1}));
  EXPECT_FALSE(fs::exists(whole.batch_state_dir({0, 1})));

  // The interruption: the same stacked training, stopped during epoch 2's report.
  std::vector<dynamics::ProbabilisticEnsemble> models;
  std::vector<std::uint64_t> seeds;
  for (int i : {0, 1}) {
    models.push_back(dynamics::load_model(t.set, i));
    seeds.push_back(loop::mopo_policy_seed(5, t.set.candidates[i].hash));
  }
  const std::string state = resumed.batch_state_dir({0, 1});
  EXPECT_NE(state, resumed.batch_state_dir({0, 2}));
  EXPECT_EQ(state.rfind(resumed_dir + "/", 0), 0u);
  struct Stop {};
  try {
    rl::StackedMopo(envs::task_spec(t.set.task), t.d, models, t.cfg, seeds)
        .train(
            [](int epoch, const std::vector<rl::MopoStats>&) {
              if (epoch == 2) throw Stop{};
            },
            state);
    FAIL() << "not interrupted";
  } catch (const Stop&) {
  }
  ASSERT_EQ(rl::StackedMopo::checkpoint_epoch(state), 1);
  fs::copy(state, bad.batch_state_dir({0, 1}), fs::copy_options::recursive);
  std::ofstream(bad.batch_state_dir({0, 1}) + "/epoch.txt") << "one\n";

  EXPECT_EQ(resumed.train_batch_unless_claimed({0, 1}), (std::vector<int>{0, 1}));
  EXPECT_FALSE(fs::exists(state));
  for (int i : {0, 1}) {
    auto a = rl::load_actor_file(whole.path(i), t.set.obs_dim, t.set.act_dim);
    auto b = rl::load_actor_file(resumed.path(i), t.set.obs_dim, t.set.act_dim);
    auto pa = a->parameters(), pb = b->parameters();
    for (std::size_t k = 0; k < pa.size(); ++k)
      EXPECT_TRUE(torch::equal(pa[k], pb[k])) << "candidate " << i << " tensor " << k;
  }
  try {
    bad.train_batch_unless_claimed({0, 1});
    FAIL() << "an unreadable batch state was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("epoch.txt"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(bad.has(0));
}

// The policy-learner seam: the cache trains through whatever learner it is
// given, keys files by the learner's settings, and loads them back untrained.
TEST(PolicyCache, TrainsThroughTheLearnerItIsGivenAndKeysByItsSettings) {
  nn::set_threads(1);
  auto t = tiny_candidates("learner");
  auto prof = loop::load_profile("tiny");
  auto mopo = loop::learner_for(prof, envs::task_spec(t.set.task), "medium");
  prof.policy_method = "rambo";
  auto rambo = loop::learner_for(prof, envs::task_spec(t.set.task), "medium");
  EXPECT_EQ(mopo->method(), "mopo");
  EXPECT_EQ(rambo->method(), "rambo");
  const std::string dir = t.dir + "/learner-cache";
  fs::remove_all(dir);
  loop::PolicyCache by_mopo(dir, t.set, t.d, mopo, 5), by_rambo(dir, t.set, t.d, rambo, 5);
  EXPECT_NE(by_mopo.path(0), by_rambo.path(0)) << "different learners, different cache keys";
  // The MOPO learner keeps the cache keys of the MopoConfig constructor (earlier caches stay valid).
  EXPECT_EQ(by_mopo.path(0), loop::PolicyCache(dir, t.set, t.d, t.cfg, 5).path(0));
  by_rambo.get_or_train(0);
  EXPECT_EQ(by_rambo.trained(), 1);
  EXPECT_FALSE(by_mopo.has(0));
  loop::PolicyCache again(dir, t.set, t.d, rambo, 5);
  auto a = rl::actor_of(*again.get_or_train(0), "rambo policy");
  EXPECT_EQ(again.trained(), 0) << "loaded, not trained";
  EXPECT_TRUE(a->parameters().size() > 0);
  prof.policy_method = "cql";
  EXPECT_THROW(loop::learner_for(prof, envs::task_spec(t.set.task), "medium"), ConfigError);
}

// The distance rows ask pi_c at each sampled data state with that state's
// previous action in the data (what its planner plans from in an episode).
TEST(DistanceRows, AskThePolicyWithEachStatesPreviousActionInTheData) {
  nn::set_threads(1);
  auto t = tiny_candidates("distance-prev");
  const auto profile = loop::load_profile("tiny");
  loop::DistanceRows rows(t.set, t.d, profile.distance, 3);
  auto rec = std::make_shared<test::RecordingPolicy>(t.d.act_dim, true);
  (void)rows.iteration_row(0, rec, 1);
  ASSERT_FALSE(rec->calls.empty());
  const auto& [obs, prev] = rec->calls[0];
  ASSERT_TRUE(prev.defined());
  ASSERT_EQ(prev.size(0), obs.size(0));
  EXPECT_GT(prev.abs().sum().item<double>(), 0.0);  // most states continue an episode
  const auto n = t.d.size();
  const auto all = torch::from_blob(t.d.observations.data(), {n, t.d.obs_dim}, torch::kFloat);
  const auto all_prev = rl::previous_actions(t.d);
  // Every asked (state, previous action) is a data row's.
  const auto same_obs = (obs.unsqueeze(1) - all.unsqueeze(0)).abs().sum(2) == 0;
  const auto same_prev = (prev.unsqueeze(1) - all_prev.unsqueeze(0)).abs().sum(2) == 0;
  EXPECT_TRUE((same_obs & same_prev).any(1).all().item<bool>());
}
