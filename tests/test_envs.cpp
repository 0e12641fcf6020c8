#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "envs/env.hpp"
#include "envs/vec_env.hpp"

using namespace boms;
using namespace boms::envs;

namespace {
std::shared_ptr<const Model> model(const std::string& t) { return Model::load(task_spec(t)); }
}  // namespace

TEST(Masses, CompiledBodyMassesMatchSpec) {
  const std::map<std::string, std::map<std::string, double>> spec = {
      {"hopper", {{"torso", 3.6652}, {"thigh", 4.0579}, {"leg", 2.7814}, {"foot", 5.3156}}},
      {"walker2d",
       {{"torso", 3.6652},
        {"thigh", 4.0579},
        {"leg", 2.7814},
        {"foot", 3.1667},
        {"thigh_left", 4.0579},
        {"leg_left", 2.7814},
        {"foot_left", 3.1667}}},
      {"halfcheetah",
       {{"torso", 6.2502},
        {"bthigh", 1.5435},
        {"bshin", 1.5874},
        {"bfoot", 1.0954},
        {"fthigh", 1.4381},
        {"fshin", 1.2008},
        {"ffoot", 0.8845}}}};
  const std::map<std::string, double> totals = {
      {"hopper", 15.82}, {"walker2d", 23.677}, {"halfcheetah", 14.0}};
  for (const auto& [task, bodies] : spec) {
    auto m = model(task);
    auto names = m->body_names();
    auto masses = m->body_masses();
    ASSERT_EQ(names.size(), bodies.size()) << task;
    double total = 0;
    for (std::size_t b = 0; b < names.size(); ++b) {
      ASSERT_TRUE(bodies.count(names[b])) << task << " has unexpected body " << names[b];
      EXPECT_NEAR(masses[b], bodies.at(names[b]), 1e-3) << task << "/" << names[b];
      total += masses[b];
    }
    EXPECT_NEAR(total, totals.at(task), 1e-3) << task;
  }
}

TEST(Spec, DimsAndTimesteps) {
  Env h("hopper"), w("walker2d"), c("halfcheetah");
  EXPECT_EQ(h.obs_dim(), 11);
  EXPECT_EQ(h.act_dim(), 3);
  EXPECT_NEAR(h.dt(), 0.008, 1e-12);
  EXPECT_EQ(w.obs_dim(), 17);
  EXPECT_EQ(w.act_dim(), 6);
  EXPECT_NEAR(w.dt(), 0.008, 1e-12);
  EXPECT_EQ(c.obs_dim(), 17);
  EXPECT_NEAR(c.dt(), 0.05, 1e-12);
  EXPECT_EQ(&task_spec("half_cheetah"), &task_spec("halfcheetah"));
  EXPECT_THROW(task_spec("ant"), InputError);
}

TEST(Observation, IsQposWithoutXThenClippedQvel) {
  for (std::string task : {"hopper", "walker2d", "halfcheetah"}) {
    Env e(task);
    e.reset(1);
    std::vector<double> qpos = e.qpos(), qvel = e.qvel();
    qvel[0] = 25.0;  // beyond the clip of 10
    qvel[1] = -13.0;
    qvel[2] = 3.0;
    e.set_state(qpos, qvel);
    auto obs = e.observe();
    ASSERT_EQ(static_cast<int>(obs.size()), e.obs_dim());
    for (int i = 1; i < e.nq(); ++i) EXPECT_EQ(obs[i - 1], qpos[i]) << task;
    double clip = task == "halfcheetah" ? INFINITY : 10.0;
    for (int i = 0; i < e.nv(); ++i)
      EXPECT_EQ(obs[e.nq() - 1 + i], std::clamp(qvel[i], -clip, clip)) << task << i;
  }
}

TEST(Reward, EqualsFormulaFromPositionsAndAction) {
  for (std::string task : {"hopper", "walker2d", "halfcheetah"}) {
    Env e(task);
    e.reset(3);
    core::Rng rng(4);
    const TaskSpec& s = e.spec();
    for (int t = 0; t < 20 && !e.done(); ++t) {
      std::vector<double> a(e.act_dim());
      for (double& x : a) x = rng.uniform(-1.5, 1.5);  // beyond ctrlrange: the cost uses the raw action
      double x0 = e.qpos()[0];
      StepResult r = e.step(a);
      double x1 = e.qpos()[0];
      double ctrl = 0;
      for (double x : a) ctrl += x * x;
      double vel = (x1 - x0) / e.dt();
      double expected = s.forward_weight * vel + s.healthy_reward - s.ctrl_cost_weight * ctrl;
      EXPECT_NEAR(r.reward, expected, 1e-9) << task;
      EXPECT_NEAR(r.info.x_velocity, vel, 1e-9);
      EXPECT_NEAR(r.info.reward_ctrl, -s.ctrl_cost_weight * ctrl, 1e-12);
      EXPECT_EQ(r.obs, e.observe());
    }
  }
}

TEST(Termination, HopperThresholdsAreStrict) {
  Env e("hopper");
  e.reset(0);
  auto base_q = e.qpos(), base_v = e.qvel();
  auto healthy = [&](std::vector<double> q, std::vector<double> v) {
    return is_healthy(task_spec("hopper"), q.data(), v.data(), 6, 6);
  };
  auto q = base_q;
  q[1] = 0.7 + 1e-9;
  EXPECT_TRUE(healthy(q, base_v));
  q[1] = 0.7;
  EXPECT_FALSE(healthy(q, base_v));
  q = base_q;
  q[2] = 0.2 - 1e-9;
  EXPECT_TRUE(healthy(q, base_v));
  q[2] = 0.2;
  EXPECT_FALSE(healthy(q, base_v));
  q[2] = -0.2;
  EXPECT_FALSE(healthy(q, base_v));
  auto v = base_v;
  v[3] = 100.0 - 1e-9;
  EXPECT_TRUE(healthy(base_q, v));
  v[3] = -100.0;
  EXPECT_FALSE(healthy(base_q, v));
  q = base_q;
  q[4] = 100.0;  // state-range check covers qpos[2:]
  EXPECT_FALSE(healthy(q, base_v));
  // Observation-based termination for model rollouts.
  std::vector<double> obs(11, 0.0);
  obs[0] = 1.0;
  EXPECT_FALSE(is_terminal_obs(task_spec("hopper"), obs.data(), 11));
  obs[0] = 0.7;
  EXPECT_TRUE(is_terminal_obs(task_spec("hopper"), obs.data(), 11));
  obs[0] = 1.0;
  obs[1] = 0.2;
  EXPECT_TRUE(is_terminal_obs(task_spec("hopper"), obs.data(), 11));
  obs[1] = 0.0;
  obs[7] = 100.0;
  EXPECT_TRUE(is_terminal_obs(task_spec("hopper"), obs.data(), 11));
  obs[7] = NAN;
  EXPECT_TRUE(is_terminal_obs(task_spec("hopper"), obs.data(), 11));
}

TEST(Termination, WalkerThresholdsAndCheetahNever) {
  std::vector<double> q(9, 0.0), v(9, 0.0);
  auto h = [&] { return is_healthy(task_spec("walker2d"), q.data(), v.data(), 9, 9); };
  q[1] = 1.25;
  EXPECT_TRUE(h());
  q[1] = 0.8;
  EXPECT_FALSE(h());
  q[1] = 0.8 + 1e-9;
  EXPECT_TRUE(h());
  q[1] = 2.0;
  EXPECT_FALSE(h());
  q[1] = 2.0 - 1e-9;
  EXPECT_TRUE(h());
  q[1] = 1.25;
  q[2] = 1.0;
  EXPECT_FALSE(h());
  q[2] = -1.0 + 1e-9;
  EXPECT_TRUE(h());
  v[0] = 1000;  // walker has no state-range check
  EXPECT_TRUE(h());
  std::vector<double> obs(17, 0.0);
  obs[0] = 1.25;
  EXPECT_FALSE(is_terminal_obs(task_spec("walker2d"), obs.data(), 17));
  obs[1] = -1.0;
  EXPECT_TRUE(is_terminal_obs(task_spec("walker2d"), obs.data(), 17));
  // Halfcheetah: never unhealthy, even upside down.
  q.assign(9, 0.0);
  q[1] = -5;
  q[2] = 3.14;
  EXPECT_TRUE(is_healthy(task_spec("halfcheetah"), q.data(), v.data(), 9, 9));
  std::vector<double> co(17, 5.0);
  EXPECT_FALSE(is_terminal_obs(task_spec("halfcheetah"), co.data(), 17));
  co[3] = 100.0;
  EXPECT_TRUE(is_terminal_obs(task_spec("halfcheetah"), co.data(), 17));
}

TEST(Termination, StepTerminatesFromAnUnhealthyStateAndMatchesHealth) {
  Env e("hopper");
  e.reset(0);
  auto q = e.qpos(), v = e.qvel();
  q[1] = 0.5;  // torso far too low
  e.set_state(q, v);
  StepResult r = e.step(std::vector<double>(3, 0.0));
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_THROW(e.step(std::vector<double>(3, 0.0)), InputError);  // must reset first
  e.reset(1);
  for (int t = 0; t < 50 && !e.done(); ++t) {
    StepResult s = e.step(std::vector<double>(3, 0.1));
    auto qq = e.qpos(), vv = e.qvel();
    EXPECT_EQ(s.terminated, !is_healthy(task_spec("hopper"), qq.data(), vv.data(), 6, 6));
  }
}

TEST(Truncation, HalfcheetahRandomRunsExactly1000Steps) {
  auto st = run_episodes(model("halfcheetah"), random_policy(1), 2, 7);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(st.lengths[k], 1000);
    EXPECT_FALSE(st.terminated[k]);
  }
  Env e("halfcheetah");
  e.reset(2);
  StepResult r;
  for (int t = 0; t < 1000; ++t) {
    r = e.step(std::vector<double>(6, 0.0));
    if (t < 999) {
      EXPECT_FALSE(r.truncated) << t;
    }
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
}

TEST(Random, HopperTerminatesEarly) {
  auto st = run_episodes(model("hopper"), random_policy(1), 5, 3);
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT(st.lengths[k], 1000);
    EXPECT_TRUE(st.terminated[k]);
  }
}

TEST(Determinism, SameSeedBitIdenticalDifferentSeedsDiffer) {
  auto roll = [](std::uint64_t seed) {
    Env e("walker2d");
    std::vector<double> all = e.reset(seed);
    core::Rng rng(99);
    for (int t = 0; t < 30 && !e.done(); ++t) {
      std::vector<double> a(6);
      for (double& x : a) x = rng.uniform(-1, 1);
      auto r = e.step(a);
      all.insert(all.end(), r.obs.begin(), r.obs.end());
      all.push_back(r.reward);
    }
    return all;
  };
  EXPECT_EQ(roll(5), roll(5));
  EXPECT_NE(roll(5), roll(6));
}

TEST(Reset, NoiseStaysInsideItsRange) {
  for (std::string task : {"hopper", "walker2d"}) {
    Env e(task);
    const double* q0 = nullptr;
    (void)q0;
    Env ref(task);
    ref.reset(0);
    double maxdq = 0, maxdv = 0;
    std::vector<double> init_q;
    for (int s = 0; s < 200; ++s) {
      e.reset(s);
      auto q = e.qpos(), v = e.qvel();
      // qpos0: rootz has ref 1.25 so qpos0 = (0, 1.25, 0, 0, ...).
      for (int i = 0; i < e.nq(); ++i) maxdq = std::max(maxdq, std::abs(q[i] - (i == 1 ? 1.25 : 0.0)));
      for (int i = 0; i < e.nv(); ++i) maxdv = std::max(maxdv, std::abs(v[i]));
    }
    EXPECT_LE(maxdq, 0.005) << task;
    EXPECT_LE(maxdv, 0.005) << task;
    EXPECT_GT(maxdq, 0.004) << task;  // the noise is really there
  }
  Env c("halfcheetah");
  double maxdq = 0, sumsq = 0;
  for (int s = 0; s < 200; ++s) {
    c.reset(s);
    for (double x : c.qpos()) maxdq = std::max(maxdq, std::abs(x));
    for (double v : c.qvel()) sumsq += v * v;
  }
  EXPECT_LE(maxdq, 0.1);
  EXPECT_GT(maxdq, 0.09);
  EXPECT_NEAR(std::sqrt(sumsq / (200 * 9)), 0.1, 0.01);  // qvel ~ 0.1 N(0, 1)
}

TEST(BadInput, ActionsOfWrongSizeOrNonFinite) {
  Env e("hopper");
  e.reset(0);
  try {
    e.step(std::vector<double>(2, 0.0));
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("expected 3 values, found 2 values"), std::string::npos)
        << err.what();
  }
  std::vector<double> a(3, 0.0);
  a[1] = NAN;
  EXPECT_THROW(e.step(a), InputError);
  a[1] = INFINITY;
  EXPECT_THROW(e.step(a), InputError);
  EXPECT_EQ(e.elapsed_steps(), 0);  // nothing was stepped
  EXPECT_THROW(e.set_state(std::vector<double>(5), std::vector<double>(6)), InputError);
}

TEST(BadInput, MissingOrMalformedAssetNamesThePath) {
  try {
    Model::load_file(task_spec("hopper"), "/nonexistent/hopper.xml");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/hopper.xml"), std::string::npos);
  }
  std::string bad = std::string(BOMS_BINARY_DIR) + "/bad_model.xml";
  std::ofstream(bad)
      << "<mujoco><worldbody><body><geom type='capsule' size='x'/></body></worldbody></mujoco>";
  try {
    Model::load_file(task_spec("hopper"), bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("MuJoCo error"), std::string::npos) << e.what();
  }
  // A valid model of the wrong task is refused by its dimensions.
  EXPECT_THROW(Model::load_file(task_spec("hopper"), asset_path("walker2d.xml")), InputError);
}

TEST(VecEnv, LockstepEqualsSingleEnvs) {
  auto m = model("hopper");
  VecEnv vec(m, 3);
  RowMatrix obs = vec.reset(11);
  std::vector<std::unique_ptr<Env>> singles;
  core::Rng root(11);
  for (int i = 0; i < 3; ++i) {
    singles.push_back(std::make_unique<Env>(m));
    core::Rng r = root.derive("episode", i);
    auto o = singles[i]->reset(r);
    for (int k = 0; k < 11; ++k) EXPECT_EQ(obs(i, k), o[k]);
  }
  RowMatrix act(3, 3);
  core::Rng ar(1);
  VecStep s;
  for (int t = 0; t < 40; ++t) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) act(i, j) = ar.uniform(-1, 1);
    vec.step(act, s);
    for (int i = 0; i < 3; ++i) {
      if (singles[i]->done()) {
        EXPECT_FALSE(s.stepped[i]);
        continue;
      }
      auto r = singles[i]->step(std::vector<double>(act.row(i).data(), act.row(i).data() + 3));
      EXPECT_TRUE(s.stepped[i]);
      EXPECT_EQ(s.reward[i], r.reward);
      EXPECT_EQ(bool(s.terminated[i]), r.terminated);
      for (int k = 0; k < 11; ++k) EXPECT_EQ(s.obs(i, k), r.obs[k]);
    }
  }
}

TEST(TaskRegistry, EveryTaskIsOneEntryWithItsRulesAndOfflineDefaults) {
  // Every file in src/envs/tasks/ is one registry entry (by name), with its own rules.
  for (const char* name : {"halfcheetah", "hopper", "inverted_pendulum", "walker2d"}) {
    const TaskSpec& t = task_spec(name);
    EXPECT_EQ(t.name, name);
    EXPECT_EQ(&task_spec(t.name), &t);
    EXPECT_NE(t.healthy, nullptr) << t.name;
    EXPECT_NE(t.terminal_obs, nullptr) << t.name;
  }
  // Every task, manipulation too, has a termination rule for model rollouts.
  for (const auto& name : all_task_names()) EXPECT_NE(task_spec(name).terminal_obs, nullptr) << name;
  // The tasks with datasets are those with offline defaults; the test task has none.
  EXPECT_EQ(task_names(), (std::vector<std::string>{"door", "halfcheetah", "hopper", "pen", "walker2d"}));
  EXPECT_TRUE(task_spec("inverted_pendulum").offline.empty());
  // pen's kinds are Adroit's (D4RL files for now: its protocol waits for our pen expert).
  EXPECT_EQ(task_spec("pen").kinds(), (std::vector<std::string>{"cloned", "expert", "mixed", "human"}));
  EXPECT_EQ(task_spec("pen").eval_episodes, 20);  // the paper's K for pen; others use their profile's
  EXPECT_EQ(task_spec("hopper").eval_episodes, 0);
  // door's kinds are made by its scripted behaviors (no medium-replay, no random).
  EXPECT_EQ(task_spec("door").kinds(), (std::vector<std::string>{"medium-expert", "medium", "expert"}));
  for (const char* name : {"halfcheetah", "hopper", "walker2d"})
    for (const char* kind : {"medium", "medium-replay", "medium-expert", "random", "expert"})
      EXPECT_NE(task_spec(name).defaults(kind), nullptr) << name << "-" << kind;
  // OfflineRL-Kit's suggested (h, lambda) table, read from the entries.
  EXPECT_EQ(task_spec("hopper").defaults("medium")->mopo_lambda, 5.0);
  EXPECT_EQ(task_spec("walker2d").defaults("medium-replay")->mopo_h, 1);
  EXPECT_EQ(task_spec("halfcheetah").defaults("medium-expert")->mopo_lambda, 2.5);
  EXPECT_EQ(task_spec("walker2d").defaults("medium-expert")->rambo_h, 2);
  // random: the MOPO authors' configs; expert: the medium-expert row, and each says so.
  EXPECT_EQ(task_spec("walker2d").defaults("random")->mopo_h, 1);
  EXPECT_EQ(task_spec("halfcheetah").defaults("random")->mopo_lambda, 0.5);
  EXPECT_EQ(task_spec("hopper").defaults("random")->mopo_lambda, 1.0);
  for (const char* name : {"halfcheetah", "hopper", "walker2d"}) {
    const auto* e = task_spec(name).defaults("expert");
    const auto* me = task_spec(name).defaults("medium-expert");
    EXPECT_EQ(e->mopo_h, me->mopo_h) << name;
    EXPECT_EQ(e->mopo_lambda, me->mopo_lambda) << name;
    EXPECT_EQ(e->rambo_h, me->rambo_h) << name;
    EXPECT_EQ(e->rambo_adv_weight, me->rambo_adv_weight) << name;
    EXPECT_NE(std::string(e->source).find("medium-expert"), std::string::npos) << name;
    EXPECT_NE(std::string(task_spec(name).defaults("random")->source).find("mopo"), std::string::npos)
        << name;
  }
  EXPECT_EQ(task_spec("hopper").defaults("medium-replay-v2"), nullptr);
  EXPECT_EQ(task_spec("half_cheetah").name, "halfcheetah");
}
