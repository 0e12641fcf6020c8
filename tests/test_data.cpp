#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "data/d4rl_hdf5.hpp"
#include "data/paths.hpp"
#include "datagen/collect.hpp"
#include "datagen/datasets.hpp"
#include "envs/vec_env.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"

using namespace boms;
using namespace boms::data;

namespace {
std::string tmp(const std::string& name) {
  auto dir = std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "data";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

Dataset small(int n, bool infos = true) {
  Dataset d;
  d.obs_dim = 3;
  d.act_dim = 2;
  core::Rng rng(1);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      d.observations.push_back(float(rng.normal()));
      d.next_observations.push_back(float(rng.normal()));
    }
    for (int k = 0; k < 2; ++k) d.actions.push_back(float(rng.uniform(-1, 1)));
    d.rewards.push_back(float(i));
    d.terminals.push_back(i % 7 == 6);
    d.timeouts.push_back(i % 5 == 4 && i % 7 != 6);
  }
  if (infos) {
    d.nq = 4;
    d.nv = 3;
    for (int i = 0; i < n * 4; ++i) d.qpos.push_back(float(i));
    for (int i = 0; i < n * 3; ++i) d.qvel.push_back(float(-i));
  }
  d.metadata["task"] = "hopper";
  return d;
}

// The script file is named after the running test: CTest runs the tests of
// this program in parallel processes, and a shared make.py was overwritten by
// one test while another ran it.
int python(const std::string& script) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string path = tmp(std::string("make-") + (info ? info->name() : "none") + ".py");
  std::ofstream(path) << script;
  return std::system(("/usr/bin/python3 " + path).c_str());
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    read_d4rl(path);
    FAIL() << "accepted " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(D4rlHdf5, RoundTripIsExact) {
  Dataset d = small(50);
  std::string p = tmp("roundtrip.hdf5");
  write_d4rl(p, d);
  Dataset r = read_d4rl(p);
  EXPECT_EQ(r.obs_dim, 3);
  EXPECT_EQ(r.act_dim, 2);
  EXPECT_EQ(r.observations, d.observations);
  EXPECT_EQ(r.next_observations, d.next_observations);
  EXPECT_EQ(r.actions, d.actions);
  EXPECT_EQ(r.rewards, d.rewards);
  EXPECT_EQ(r.terminals, d.terminals);
  EXPECT_EQ(r.timeouts, d.timeouts);
  EXPECT_EQ(r.qpos, d.qpos);
  EXPECT_EQ(r.qvel, d.qvel);
  EXPECT_EQ(r.metadata.at("task"), "hopper");
}

TEST(D4rlHdf5, ReadsFileWrittenByH5pyInD4rlLayout) {
  std::string p = tmp("h5py.hdf5");
  int rc = python(
      "import h5py, numpy as np\n"
      "n = 1000\n"
      "rng = np.random.default_rng(0)\n"
      "with h5py.File('" +
      p +
      "', 'w') as f:\n"
      "  f['observations'] = rng.normal(size=(n, 11)).astype(np.float32)\n"
      "  f['next_observations'] = rng.normal(size=(n, 11)).astype(np.float32)\n"
      "  f['actions'] = rng.uniform(-1, 1, size=(n, 3)).astype(np.float32)\n"
      "  f['rewards'] = np.ones((n, 1), dtype=np.float32)\n"  // [N, 1] as some D4RL files
      "  t = np.zeros(n, dtype=bool); t[99] = True; t[499] = True\n"
      "  o = np.zeros(n, dtype=bool); o[299] = True; o[799] = True; o[999] = True\n"
      "  f['terminals'] = t\n"
      "  f['timeouts'] = o\n"
      "  f['infos/qpos'] = np.zeros((n, 6), dtype=np.float32)\n"
      "  f['infos/qvel'] = np.zeros((n, 6), dtype=np.float32)\n"
      "  f['metadata/algorithm'] = 'SAC'\n"
      "  f['metadata/iteration'] = np.int64(42)\n"
      "  f['metadata/policy/nonlinearity'] = 'relu'\n"
      "  f['metadata/policy/fc0/weight'] = np.zeros((4, 4), np.float32)\n");
  ASSERT_EQ(rc, 0) << "python3-h5py must be installed (scripts/install-deps.sh)";
  Dataset d = read_d4rl(p);
  EXPECT_EQ(d.size(), 1000);
  EXPECT_EQ(d.obs_dim, 11);
  EXPECT_EQ(d.act_dim, 3);
  EXPECT_EQ(d.nq, 6);
  // Real D4RL files keep metadata as datasets: scalars are read, arrays skipped.
  EXPECT_EQ(d.metadata["algorithm"], "SAC");
  EXPECT_EQ(d.metadata["iteration"], "42");
  EXPECT_EQ(d.metadata["policy/nonlinearity"], "relu");
  EXPECT_EQ(d.metadata.count("policy/fc0/weight"), 0u);
  int terms = 0, outs = 0;
  for (auto t : d.terminals) terms += t;
  for (auto t : d.timeouts) outs += t;
  EXPECT_EQ(terms, 2);
  EXPECT_EQ(outs, 3);
  EXPECT_NO_THROW(check_dims(d, 11, 3, p, "hopper"));
  EXPECT_THROW(check_dims(d, 17, 6, p, "walker2d"), InputError);
  auto s = summarize(d);
  EXPECT_EQ(s.episodes, 5);
  EXPECT_EQ(s.terminated, 2);
  Dataset q = qlearning_view(d);
  EXPECT_EQ(q.size(), 997);  // the three timeout transitions dropped
  int qterms = 0;
  for (auto t : q.terminals) qterms += t;
  EXPECT_EQ(qterms, 2);  // terminals kept
}

TEST(D4rlHdf5, AcceptsFloatFlagsAndMissingTimeouts) {
  std::string p = tmp("float_flags.hdf5");
  ASSERT_EQ(python("import h5py, numpy as np\n"
                   "with h5py.File('" +
                   p +
                   "', 'w') as f:\n"
                   "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                   "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                   "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                   "  f['rewards'] = np.zeros(10, np.float64)\n"
                   "  f['terminals'] = np.array([0,0,1,0,0,0,0,0,0,1], np.float32)\n"),
            0);
  Dataset d = read_d4rl(p);
  EXPECT_EQ(d.terminals[2], 1);
  EXPECT_EQ(d.terminals[9], 1);
  EXPECT_EQ(d.timeouts.size(), 10u);
  EXPECT_FALSE(d.has_infos());
}

// A D4RL v0/v1 file without next_observations: each row's next observation is
// the next row's within its episode; the rows that end an episode (a
// terminal, a timeout, the last row) are dropped with their infos.
TEST(D4rlHdf5, DerivesNextObservationsFromTheNextRow) {
  std::string p = tmp("no_next.hdf5");
  ASSERT_EQ(python("import h5py, numpy as np\n"
                   "with h5py.File('" +
                   p +
                   "', 'w') as f:\n"
                   "  f['observations'] = np.arange(20, dtype=np.float32).reshape(10, 2)\n"
                   "  f['actions'] = np.arange(10, dtype=np.float32).reshape(10, 1) / 10\n"
                   "  f['rewards'] = np.arange(10, dtype=np.float32)\n"
                   "  f['terminals'] = np.array([0,0,1,0,0,0,0,0,0,0], bool)\n"
                   "  f['timeouts'] = np.array([0,0,0,0,0,1,0,0,0,0], bool)\n"
                   "  f['infos/qpos'] = np.arange(10, dtype=np.float32).reshape(10, 1)\n"
                   "  f['infos/qvel'] = np.arange(10, dtype=np.float32).reshape(10, 1)\n"),
            0);
  Dataset d = read_d4rl(p);
  // Rows 2 (terminal), 5 (timeout) and 9 (last) are dropped: 0, 1, 3, 4, 6, 7, 8 remain.
  const std::vector<float> rewards = {0, 1, 3, 4, 6, 7, 8};
  ASSERT_EQ(d.size(), 7);
  EXPECT_EQ(d.rewards, rewards);
  for (int i = 0; i < d.size(); ++i) {
    const float row = rewards[i];
    EXPECT_EQ(d.observations[2 * i], 2 * row);
    EXPECT_EQ(d.next_observations[2 * i], 2 * (row + 1)) << "row " << row;
    EXPECT_EQ(d.next_observations[2 * i + 1], 2 * (row + 1) + 1);
    EXPECT_EQ(d.qpos[i], row);
    EXPECT_EQ(d.actions[i], row / 10);
  }
}

TEST(D4rlHdf5, MalformedFilesGetClearErrors) {
  auto make = [&](const std::string& name, const std::string& body) {
    std::string p = tmp(name);
    std::string script = "import h5py, numpy as np\nwith h5py.File('" + p + "', 'w') as f:\n" + body;
    EXPECT_EQ(python(script), 0) << name;
    return p;
  };
  const std::string ok =
      "  f['observations'] = np.zeros((10, 3), np.float32)\n"
      "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
      "  f['actions'] = np.zeros((10, 2), np.float32)\n"
      "  f['terminals'] = np.zeros(10, bool)\n";
  expect_error(make("no_rewards.hdf5", ok), "dataset 'rewards'");
  expect_error(make("short_actions.hdf5",
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((9, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  f['terminals'] = np.zeros(10, bool)\n"),
               "actions: expected 10 rows (as many as observations), found 9 rows");
  expect_error(make("short_rewards.hdf5",  // the short array is named, not observations
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(3, np.float32)\n"
                    "  f['terminals'] = np.zeros(10, bool)\n"),
               "rewards: expected 10 rows (as many as observations), found 3 rows");
  expect_error(make("nan.hdf5", ok + "  r = np.zeros(10, np.float32); r[4] = np.nan\n  f['rewards'] = r\n"),
               "rewards row 4");
  expect_error(make("inf_obs.hdf5",
                    "  o = np.zeros((10, 3), np.float32); o[2, 1] = np.inf\n"
                    "  f['observations'] = o\n"
                    "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  f['terminals'] = np.zeros(10, bool)\n"),
               "observations row 2 column 1");
  expect_error(make("rewards_2d.hdf5", ok + "  f['rewards'] = np.zeros((10, 2), np.float32)\n"),
               "shape [N] or [N, 1]");
  expect_error(make("bad_terminal.hdf5",
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  f['terminals'] = np.full(10, 0.5, np.float32)\n"),
               "expected 0 or 1");
  expect_error(make("next_dims.hdf5",
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['next_observations'] = np.zeros((10, 4), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  f['terminals'] = np.zeros(10, bool)\n"),
               "next_observations: expected 3 columns");
  expect_error(make("int_terminal_2.hdf5",  // an integer flag of 2 is not "true"
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['next_observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  t = np.zeros(10, np.int64); t[3] = 2\n  f['terminals'] = t\n"),
               "terminals row 3: expected 0 or 1, found 2");
  expect_error(make("no_next_no_timeouts.hdf5",
                    "  f['observations'] = np.zeros((10, 3), np.float32)\n"
                    "  f['actions'] = np.zeros((10, 2), np.float32)\n"
                    "  f['rewards'] = np.zeros(10, np.float32)\n"
                    "  f['terminals'] = np.zeros(10, bool)\n"),
               "'timeouts' to derive them");
  std::string notes = tmp("not_hdf5.hdf5");
  std::ofstream(notes) << "hello";
  expect_error(notes, "expected an HDF5 file");
  // A truncated copy of a good file.
  std::string good = tmp("good_big.hdf5");
  write_d4rl(good, small(5000));
  std::string cut = tmp("truncated.hdf5");
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_THROW(read_d4rl(cut), Error);
  expect_error(tmp("does_not_exist.hdf5"), "no such file");
}

TEST(Dataset, SummaryAndNames) {
  Dataset d = small(35, false);
  auto s = summarize(d);
  // Ends at i = 4, 6, 9, 13, 14(timeout), 19, 20, 24, 27, 29, 34: terminals every 7th, timeouts every 5th.
  EXPECT_EQ(s.terminated, 5);
  EXPECT_GT(s.episodes, s.terminated);
  EXPECT_EQ(parse_dataset_name("hopper-medium-replay").kind, "medium-replay");
  EXPECT_EQ(parse_dataset_name("hopper-medium-replay").task, "hopper");
  EXPECT_EQ(parse_dataset_name("walker2d-medium").kind, "medium");
  EXPECT_EQ(parse_dataset_name("halfcheetah-medium-expert").kind, "medium-expert");
  EXPECT_EQ(parse_dataset_name("halfcheetah-medium-expert").task, "halfcheetah");
  EXPECT_EQ(parse_dataset_name("pen-cloned").kind, "cloned");  // Adroit's kinds
  EXPECT_EQ(parse_dataset_name("door-expert").task, "door");
  EXPECT_THROW(parse_dataset_name("hopper-bad"), InputError);
}

TEST(Collect, EpisodesAreContiguousWithInfosAndTimeouts) {
  auto d = datagen::collect_dataset(envs::task_spec("hopper"), envs::random_policy(3), 3000, 5, 4);
  ASSERT_EQ(d.size(), 3000);
  ASSERT_TRUE(d.has_infos());
  d.validate("collected");
  int boundaries = 0;
  for (std::int64_t i = 0; i + 1 < d.size(); ++i) {
    bool end = d.terminals[i] || d.timeouts[i];
    bool chained = true;
    for (int k = 0; k < 11; ++k)
      chained &= d.next_observations[i * 11 + k] == d.observations[(i + 1) * 11 + k];
    if (!end) {
      EXPECT_TRUE(chained) << "row " << i;  // within an episode, s'_i = s_{i+1}
    }
    boundaries += end;
    // The observation is qpos[1:] of the recorded state.
    for (int k = 0; k < 5; ++k) EXPECT_EQ(d.observations[i * 11 + k], d.qpos[i * 6 + k + 1]);
  }
  EXPECT_GT(boundaries, 50);  // random hopper episodes last ~20 steps
  std::string p = tmp("collected.hdf5");
  write_d4rl(p, d);
  EXPECT_EQ(read_d4rl(p).size(), 3000);
}

// The seed makes a dataset, so it is part of the cached file's name: runs
// with other seeds neither reuse nor overwrite the seed-0 file.
TEST(Datasets, CachedFileIsNamedBySizeAndSeed) {
  EXPECT_EQ(datagen::dataset_path("d", "hopper-medium", 1000000), "d/hopper-medium.hdf5");
  EXPECT_EQ(datagen::dataset_path("d", "hopper-medium", 100000, 0), "d/hopper-medium-100000.hdf5");
  EXPECT_EQ(datagen::dataset_path("d", "hopper-medium", 100000, 3), "d/hopper-medium-100000-s3.hdf5");
  const auto dir = (std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "dataset-seeds").string();
  std::filesystem::remove_all(dir);
  const auto a = datagen::ensure_dataset({"hopper", "random", 500, 0, dir, "", false});
  const auto b = datagen::ensure_dataset({"hopper", "random", 500, 1, dir, "", false});
  EXPECT_NE(a, b);
  auto da = data::read_d4rl(a), db = data::read_d4rl(b);
  EXPECT_NE(da.actions, db.actions);  // different seeds, different data
  EXPECT_EQ(datagen::ensure_dataset({"hopper", "random", 500, 0, dir, "", false}), a);  // cached
  EXPECT_EQ(data::read_d4rl(a).actions, da.actions);
  EXPECT_EQ(da.metadata.at("protocol"), "2");
  // A cached file of an older protocol (no "protocol" entry) is rebuilt, not served.
  auto old = da;
  old.metadata.erase("protocol");
  old.actions.assign(old.actions.size(), 0.25f);
  data::write_d4rl(a, old);
  EXPECT_EQ(datagen::ensure_dataset({"hopper", "random", 500, 0, dir, "", false}), a);
  const auto rebuilt = data::read_d4rl(a);
  EXPECT_EQ(rebuilt.actions, da.actions);
  EXPECT_EQ(rebuilt.metadata.at("protocol"), "2");
}

// door's datasets come from its noisy scripted behaviors: 500-step episodes,
// never terminated, a timeout on each last step, the expert far above the medium.
TEST(Datasets, DoorMediumAndExpertFromScriptedBehaviors) {
  const auto dir = (std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "door-datasets").string();
  std::filesystem::remove_all(dir);
  const auto medium = data::read_d4rl(datagen::ensure_dataset({"door", "medium", 5000, 0, dir, "", false}));
  const auto expert = data::read_d4rl(datagen::ensure_dataset({"door", "expert", 5000, 0, dir, "", false}));
  for (const auto* d : {&medium, &expert}) {
    ASSERT_EQ(d->size(), 5000);
    EXPECT_EQ(d->obs_dim, 39);
    EXPECT_EQ(d->nq, 10);
    for (std::int64_t i = 0; i < d->size(); ++i) {
      EXPECT_EQ(d->terminals[i], 0);
      EXPECT_EQ(d->timeouts[i], (i + 1) % 500 == 0) << i;
    }
  }
  const auto m = data::summarize(medium), e = data::summarize(expert);
  EXPECT_EQ(m.episodes, 10);
  EXPECT_GT(e.mean_return, 2.0 * m.mean_return);  // measured: 4417.6 against 1541.8 (docs/TASKS.md)
}

// The manipulation tasks' state outside qpos (mocap poses) travels with the
// data: collected per row, written as infos/mocap, read back, and it restores
// the observation the row was recorded with.
TEST(Datasets, MocapPosesAreRecordedAndRestoreTheState) {
  auto d = datagen::collect_dataset(envs::task_spec("door"), envs::scripted_policy(envs::task_spec("door")),
                                    1200, 3, 2);
  ASSERT_EQ(d.nmocap, 2);  // door: the end-effector mocap and the door
  ASSERT_EQ(d.mocap.size(), 1200u * 14);
  d.validate("door data");
  const std::string p = tmp("door-mocap.hdf5");
  write_d4rl(p, d);
  const auto back = read_d4rl(p);
  EXPECT_EQ(back.nmocap, 2);
  EXPECT_EQ(back.mocap, d.mocap);
  EXPECT_EQ(back.head(10).mocap.size(), 140u);
  // Row 700 (inside an episode): qpos, qvel and mocap give back its observation's hand, handle and goal.
  envs::Env env("door");
  env.reset(0);
  const std::int64_t i = 700;
  std::vector<double> q(d.qpos.begin() + i * 10, d.qpos.begin() + (i + 1) * 10);
  std::vector<double> v(d.qvel.begin() + i * 10, d.qvel.begin() + (i + 1) * 10);
  std::vector<double> m(d.mocap.begin() + i * 14, d.mocap.begin() + (i + 1) * 14);
  env.set_state(q, v);
  env.set_mocap(m);
  const auto o = env.observe();
  for (int k : {0, 1, 2, 4, 5, 6, 36, 37, 38}) EXPECT_NEAR(o[k], d.observations[i * 39 + k], 1e-5) << k;
  EXPECT_THROW(env.set_mocap(std::vector<double>(13)), InputError);
}

namespace {
// An actor whose every action is ~sign (tanh(3 sign), std e^-5), whatever the state.
void constant_actor(const std::string& path, float sign) {
  nn::TanhGaussianActor a(11, 3, std::vector<int>{8});
  torch::NoGradGuard ng;
  for (auto& p : a->parameters()) p.zero_();
  auto bias = a->parameters().back();
  ASSERT_EQ(bias.numel(), 6);
  bias.narrow(0, 0, 3).fill_(3.0f * sign);
  bias.narrow(0, 3, 3).fill_(-5.0f);
  nn::save_module(*a, path, {{"obs_dim", "11"}, {"act_dim", "3"}, {"hidden", "8"}});
}

datagen::ReplayPlan two_segment_plan(const std::string& dir) {
  constant_actor(dir + "/plus.pt", 1.0f);
  constant_actor(dir + "/minus.pt", -1.0f);
  datagen::ReplayPlan p;
  p.task = "hopper";
  p.start_steps = 300;
  p.total = 1000;
  p.policies = {{300, "plus.pt"}, {600, "minus.pt"}};
  return p;
}
}  // namespace

// medium-replay from committed actors: uniform actions before start_steps,
// then each segment's actor for exactly its steps (one env, in order), the
// rows chained within episodes, and the same seed giving the same data.
TEST(Datasets, ReplayPlanReplaysEachSegmentWithItsActor) {
  const auto dir = (std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "replay-plan").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto plan = two_segment_plan(dir);
  datagen::write_replay_plan(dir + "/hopper-replay.json", plan, "test");
  auto read = datagen::read_replay_plan(dir + "/hopper-replay.json");
  ASSERT_EQ(read.policies.size(), 2u);
  EXPECT_EQ(read.policies[1].from_step, 600);
  EXPECT_EQ(read.policies[1].file, "minus.pt");
  auto d = datagen::replay_dataset(read, dir, 7);
  ASSERT_EQ(d.size(), 1000);
  double uniform_abs = 0;
  for (std::int64_t i = 0; i < d.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      float a = d.actions[i * 3 + k];
      if (i < 300) {
        uniform_abs += std::abs(a) / (300 * 3);
      } else {
        EXPECT_NEAR(a, i < 600 ? std::tanh(3.0) : -std::tanh(3.0), 0.01) << "row " << i;
      }
    }
  EXPECT_NEAR(uniform_abs, 0.5, 0.05);  // E|U(-1, 1)| = 1/2
  for (std::int64_t i = 0; i + 1 < d.size(); ++i)
    if (!d.terminals[i] && !d.timeouts[i]) {
      for (int k = 0; k < 11; ++k)
        ASSERT_EQ(d.next_observations[i * 11 + k], d.observations[(i + 1) * 11 + k]) << i;
    }
  EXPECT_EQ(datagen::replay_dataset(read, dir, 7).actions, d.actions);
  EXPECT_NE(datagen::replay_dataset(read, dir, 8).actions, d.actions);
}

TEST(Datasets, MalformedReplayPlansAreRefusedNamingTheField) {
  const auto dir = (std::filesystem::path(BOMS_BINARY_DIR) / "test_tmp" / "replay-plan-bad").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto plan = two_segment_plan(dir);
  auto expect_refused = [&](const std::string& text, const std::string& fragment) {
    std::ofstream(dir + "/p.json") << text;
    try {
      datagen::read_replay_plan(dir + "/p.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string head =
      R"({"format": "boms-replay-plan/1", "task": "hopper", "start_steps": 300, "total": 1000, )";
  expect_refused(head + R"("policies": [{"from_step": 200, "file": "plus.pt"}]})", "policies[0].from_step");
  expect_refused(
      head +
          R"("policies": [{"from_step": 300, "file": "plus.pt"}, {"from_step": 300, "file": "minus.pt"}]})",
      "policies[1].from_step");
  expect_refused(
      head +
          R"("policies": [{"from_step": 300, "file": "plus.pt"}, {"from_step": 1000, "file": "minus.pt"}]})",
      "before total");
  expect_refused(head + R"("policies": [{"from_step": 300}]})", "policies[0]");
  expect_refused(head + R"("policies": []})", "policies");
  expect_refused(R"({"format": "boms-replay-plan/1", "task": "hopper", "start_steps": 300, "policies": []})",
                 "total");
  expect_refused(R"({"format": "other", "task": "hopper"})", "format");
  expect_refused("{not json", "unparsable JSON");
  // A plan naming an actor file that is not there fails before any rollout.
  plan.policies[1].file = "gone.pt";
  EXPECT_THROW(datagen::replay_dataset(plan, dir, 1), IoError);
}

// Adroit's cloned protocol with a stand-in demonstrator: the imitation
// policy learns the demonstrator's actions (its rollouts are near them, which
// an untrained actor's are not), the rollouts end at an episode end at or
// after half the rows, and the rest is the demos tiled.
TEST(Datasets, ClonedProtocolImitatesTheDemosThenTilesThem) {
  const std::vector<double> target = {0.5, -0.4, 0.3};
  auto rng = std::make_shared<core::Rng>(11);
  envs::BatchPolicy demonstrator = [target, rng](const envs::RowMatrix& obs, envs::RowMatrix& act) {
    for (int i = 0; i < act.rows(); ++i)
      for (int j = 0; j < act.cols(); ++j) act(i, j) = target[j % 3] + 0.05 * rng->normal();
  };
  datagen::ClonedProtocol p;
  p.demos = 5;
  p.bc_epochs = 150;
  const std::int64_t size = 3000;
  const auto d = datagen::cloned_dataset(envs::task_spec("pen"), demonstrator, size, 4, p);
  ASSERT_EQ(d.size(), size);
  EXPECT_EQ(d.metadata.at("cloned_demo_episodes"), "5");
  const std::int64_t rollout = std::stoll(d.metadata.at("cloned_rollout_rows"));
  ASSERT_GE(rollout, size / 2);
  EXPECT_TRUE(d.terminals[rollout - 1] || d.timeouts[rollout - 1]);
  // The rollouts act like the demonstrator: mean action per dimension near the target.
  const int ad = d.act_dim;
  for (int j = 0; j < 3; ++j) {
    double m = 0;
    for (std::int64_t i = 0; i < rollout; ++i) m += d.actions[i * ad + j] / rollout;
    EXPECT_NEAR(m, target[j], 0.1) << "action " << j;
  }
  // The tail is the demos, repeated: a period equal to the demos' rows.
  std::int64_t period = 0;
  for (std::int64_t i = rollout, ends = 0; i < d.size(); ++i)
    if ((d.terminals[i] || d.timeouts[i]) && ++ends == 5) {
      period = i + 1 - rollout;
      break;
    }
  ASSERT_GT(period, 0);
  ASSERT_LT(rollout + period, d.size());
  for (std::int64_t i = rollout + period; i < d.size(); ++i)
    ASSERT_EQ(d.observations[i * d.obs_dim], d.observations[(i - period) * d.obs_dim]) << i;
  // head_to_episode_end: the first end at or after the row.
  const auto h = datagen::head_to_episode_end(d, 10);
  EXPECT_GE(h.size(), 10);
  EXPECT_TRUE(h.terminals.back() || h.timeouts.back());
}
