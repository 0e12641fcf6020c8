// RAMBO candidate sets: several starts make one resumable set.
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
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "loop_test_util.hpp"
#include "nn/layers.hpp"
#include "nn/threads.hpp"
#include "rl/actor_file.hpp"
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

// RAMBO from several starts (the candidate set of a RAMBO bank): one folder per
// start, one manifest over all whose candidates bring their policies; a rerun
// trains nothing, and a start cut short is trained again, alone.
TEST(RamboCandidates, SeveralStartsMakeOneResumableSet) {
  nn::set_threads(1);
  auto t = tiny_candidates("rambo-starts");
  ASSERT_GE(t.set.size(), 2);
  rl::RamboConfig cfg = loop::rambo_for(loop::load_profile("tiny"), envs::task_spec(t.set.task), "medium");
  cfg.policy.epochs = 2;
  cfg.bc_epochs = 0;
  cfg.adv_steps = 5;
  const std::string out = t.dir + "/rambo-starts";
  fs::remove_all(out);
  const std::vector<int> starts{t.set.size() - 1, 0};
  std::vector<int> trained;
  auto on_eval = [&](int start, const campaign::RamboEpoch& e) {
    if (e.epoch == cfg.policy.epochs) trained.push_back(start);
  };
  EXPECT_EQ(campaign::rambo_saved_epochs(2, 1), (std::vector<int>{1, 2}));
  EXPECT_EQ(campaign::rambo_saved_epochs(5, 2), (std::vector<int>{2, 4, 5}));
  auto all = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, starts);
  ASSERT_EQ(all.size(), 4);
  auto loaded = dynamics::CandidateSet::load(out + "/manifest.json");
  ASSERT_EQ(loaded.size(), 4);
  for (int k = 0; k < 2; ++k) {
    auto sub = dynamics::CandidateSet::load(out + "/start-" + std::to_string(starts[k]) + "/manifest.json");
    ASSERT_EQ(sub.size(), 2);
    for (int e = 0; e < 2; ++e) {
      const int i = 2 * k + e;
      EXPECT_EQ(loaded.candidates[i].hash, sub.candidates[e].hash);
      EXPECT_EQ(loaded.candidates[i].epoch, e + 1);
      EXPECT_EQ(fs::canonical(loaded.path(i)), fs::canonical(sub.path(e)));
      EXPECT_TRUE(fs::exists(loaded.policy_path(i))) << loaded.policy_path(i);
    }
  }
  EXPECT_NE(loaded.candidates[0].hash, loaded.candidates[2].hash) << "two starts, two models";
  loop::PolicyCache cache(t.dir + "/rambo-starts-cache", loaded, t.d, t.cfg, 0);
  for (int i = 0; i < loaded.size(); ++i)
    EXPECT_TRUE(cache.has(i)) << "candidate " << i << " brings its policy";

  trained.clear();
  auto again = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_TRUE(trained.empty()) << "a rerun trains nothing";
  ASSERT_EQ(again.size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(again.candidates[i].hash, loaded.candidates[i].hash);

  // The second start interrupted after its first saved epoch: only it is trained again.
  const std::string cut = out + "/start-0/manifest.json";
  auto partial = dynamics::CandidateSet::load(cut);
  partial.candidates.resize(1);
  partial.save(cut);
  trained.clear();
  auto resumed = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 1, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, std::vector<int>{0});
  EXPECT_EQ(resumed.size(), 4);
  EXPECT_EQ(resumed.candidates[0].hash, loaded.candidates[0].hash);

  // Another --save-every: the saved epochs differ, so both starts are trained again.
  trained.clear();
  auto every2 = campaign::train_rambo_candidate_starts(t.set, starts, t.d, cfg, out, 2, 100, 1, 3, on_eval);
  EXPECT_EQ(trained, starts);
  EXPECT_EQ(every2.size(), 2);

  EXPECT_THROW(campaign::train_rambo_candidate_starts(t.set, {0, 0}, t.d, cfg, out, 1, 100, 1, 3, on_eval),
               InputError);
  EXPECT_THROW(
      campaign::train_rambo_candidate_starts(t.set, {t.set.size()}, t.d, cfg, out, 1, 100, 1, 3, on_eval),
      InputError);
}
