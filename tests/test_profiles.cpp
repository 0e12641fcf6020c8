// Profiles: every profile loads with strict keys.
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
#include "select/presets.hpp"
#include "session/session.hpp"

using namespace boms;
namespace fs = std::filesystem;
using nlohmann::json;
using test::records;
using test::tiny;

namespace {
[[maybe_unused]] std::string root() { return test::loop_root(); }
}  // namespace

TEST(Profiles, AllProfilesLoadWithStrictKeys) {
  for (const char* p : {"tiny", "quick", "small", "paper"}) {
    auto prof = loop::load_profile(p);
    EXPECT_GT(prof.iterations, 0) << p;
  }
  auto paper = loop::load_profile("paper");
  EXPECT_EQ(paper.seeds * paper.keep_last, 150);  // the paper's candidate set
  EXPECT_EQ(paper.dynamics.members, 7);
  EXPECT_EQ(paper.dynamics.elites, 5);
  EXPECT_EQ(loop::mopo_for(paper, envs::task_spec("hopper"), "medium").penalty_coef, 5.0);
  EXPECT_EQ(loop::mopo_for(paper, envs::task_spec("walker2d"), "medium-replay").rollout_length, 1);
  // The pilot's choice (docs/PROFILES.md): `quick` and `small` plan in each
  // candidate's model with shared seeds; `paper` and the *-mopo variants
  // train MOPO from scratch, as the authors did.
  for (const char* p : {"quick", "small"}) {
    const auto prof = loop::load_profile(p);
    EXPECT_EQ(prof.policy_method, "planner") << p;
    EXPECT_EQ(prof.policy_seeds, rl::PolicySeeds::shared) << p;
    EXPECT_EQ(prof.planner.horizon, 4) << p;
    EXPECT_EQ(prof.planner.population, 100) << p;
  }
  for (const char* p : {"paper", "quick-mopo", "small-mopo"}) {
    const auto prof = loop::load_profile(p);
    EXPECT_EQ(prof.policy_method, "mopo") << p;
    EXPECT_EQ(prof.policy_seeds, rl::PolicySeeds::shared) << p;
  }
  EXPECT_EQ(loop::load_profile("small-per-candidate").policy_seeds, rl::PolicySeeds::per_candidate);
  std::string bad = root() + "/bad.toml";
  std::ofstream(bad) << "[run]\nT = 3\nepisodez = 2\n";
  try {
    loop::load_profile(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("run.episodez"), std::string::npos) << e.what();
  }
  std::ofstream(bad) << "[distance]\nstates = 100\nmultistep_states = 101\n";
  try {
    loop::load_profile(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("distance.multistep_states"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("101"), std::string::npos) << e.what();
  }
  try {  // the error lists the profiles found by name
    loop::load_profile("nonexistent-profile");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("small-finetune"), std::string::npos) << e.what();
  }
}

// Every profile a doc or a results/ README names lives under configs/ and
// loads with strict keys: those found by name, the banks' and the sweeps'.
TEST(Profiles, EveryProfileUnderConfigsLoads) {
  const auto names = loop::profile_names();
  for (const char* p : {"tiny", "quick", "small", "paper", "quick-mopo", "small-mopo", "small-finetune"})
    EXPECT_NE(std::find(names.begin(), names.end(), p), names.end()) << p;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& n : names) EXPECT_NO_THROW(loop::load_profile(n)) << n;
  int files = 0, tables = 0;
  for (const char* sub : {"configs/banks", "configs/experiments"})
    for (const auto& e : fs::recursive_directory_iterator(fs::path(BOMS_SOURCE_DIR) / sub)) {
      if (e.path().extension() != ".toml") continue;
      if (e.path().string().find("/experiments/select/") != std::string::npos) {
        // [select] tables, not profiles: selector configurations over `paper`
        std::ifstream f(e.path());
        std::stringstream text;
        text << f.rdbuf();
        EXPECT_NO_THROW(select::config_from_text(text.str(), e.path().string())) << e.path();
        ++tables;
        continue;
      }
      EXPECT_NO_THROW(loop::load_profile(e.path().string())) << e.path();
      ++files;
    }
  EXPECT_GE(files, 25);
  EXPECT_GE(tables, 2);
}
