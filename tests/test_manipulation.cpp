// The manipulation tasks (pen; door) against the figures of their fact sheets
// (D4RL hand_manipulation_suite/pen_v0.py, Meta-World metaworld/envs/mujoco/sawyer_xyz/v2/sawyer_door_v2.py).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/env.hpp"
#include "envs/tasks/tasks.hpp"
#include "envs/vec_env.hpp"

using namespace boms;
using namespace boms::envs;

namespace {

std::shared_ptr<const Model> model(const std::string& t) { return Model::load(task_spec(t)); }

const double* site_pos(const Env& e, mjData* d, const char* name) {
  int id = mj_name2id(e.model().raw(), mjOBJ_SITE, name);
  EXPECT_GE(id, 0) << name;
  return d->site_xpos + 3 * id;
}

std::vector<double> pen_obs(double dist, double dot, double z) {
  // A hand-set observation: the pen `dist` from eps_ball along x, its axis
  // at angle acos(dot) from the target's, its body at height z.
  std::vector<double> o(45, 0.0);
  o[26] = z;
  o[39] = dist;
  const double a = std::acos(dot);
  o[33] = std::sin(a), o[35] = std::cos(a);  // pen axis
  o[38] = 1.0;                               // target axis (0, 0, 1)
  for (int k = 0; k < 3; ++k) o[42 + k] = o[33 + k] - o[36 + k];
  return o;
}

}  // namespace

TEST(Pen, CompiledMassesAndSitesMatchTheOriginal) {
  auto m = model("pen");
  const mjModel* raw = m->raw();
  EXPECT_EQ(m->nq(), 30);
  EXPECT_EQ(raw->nu, 24);
  const int pen = mj_name2id(raw, mjOBJ_BODY, "Object");
  // The spec's check of the original XML: 0.182038 kg, inertia (2.86e-4, 2.85e-4, 2.23e-5).
  EXPECT_NEAR(raw->body_mass[pen], 0.182038, 1e-6);
  EXPECT_NEAR(raw->body_inertia[3 * pen + 0], 2.86e-4, 5e-7);
  EXPECT_NEAR(raw->body_inertia[3 * pen + 1], 2.85e-4, 5e-7);
  EXPECT_NEAR(raw->body_inertia[3 * pen + 2], 2.23e-5, 5e-8);
  // The hand's masses: wrist and palm 0.3 kg each, 24 actuated joints.
  EXPECT_NEAR(raw->body_mass[mj_name2id(raw, mjOBJ_BODY, "palm")], 0.3, 1e-12);
  EXPECT_NEAR(raw->body_mass[mj_name2id(raw, mjOBJ_BODY, "lfmetacarpal")], 0.075, 1e-12);
  Env e(m);
  e.reset(0);
  mjData* d = e.raw_data();
  // Fingertip sites at qpos = 0 (the spec's check of the original, 0.1 mm).
  const double* ff = site_pos(e, d, "S_fftip");
  const double* th = site_pos(e, d, "S_thtip");
  const double ff_ref[3] = {0.033, -0.079, 0.2005}, th_ref[3] = {0.1029, -0.1720, 0.2094};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ff[k], ff_ref[k], 1e-4) << k;
    EXPECT_NEAR(th[k], th_ref[k], 1e-4) << k;
  }
}

TEST(Pen, ResetObservationLayoutAndTargetRule) {
  Env e("pen");
  for (std::uint64_t seed : {0u, 1u, 7u}) {
    auto o = e.reset(seed);
    ASSERT_EQ(o.size(), 45u);
    for (int i = 0; i < 24; ++i) EXPECT_EQ(o[i], 0.0) << i;  // hand qpos = 0
    EXPECT_NEAR(o[24], 0.0, 1e-12);                          // pen body origin
    EXPECT_NEAR(o[25], -0.2, 1e-12);
    EXPECT_NEAR(o[26], 0.25, 1e-12);
    for (int i = 27; i < 33; ++i) EXPECT_EQ(o[i], 0.0) << i;  // pen at rest
    EXPECT_NEAR(o[33], std::sin(1.57), 1e-9);                 // pen along world x (euler 0 1.57 0)
    EXPECT_NEAR(o[35], std::cos(1.57), 1e-9);
    // Target: roll r, pitch p ~ U[-1, 1] drawn in that order, axis (sin p, -sin r cos p, cos r cos p).
    core::Rng rng(seed);
    const double r = rng.uniform(-1.0, 1.0), p = rng.uniform(-1.0, 1.0);
    EXPECT_NEAR(o[36], std::sin(p), 1e-9);
    EXPECT_NEAR(o[37], -std::sin(r) * std::cos(p), 1e-9);
    EXPECT_NEAR(o[38], std::cos(r) * std::cos(p), 1e-9);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(o[39 + k], o[24 + k] - (k == 1 ? -0.2 : k == 2 ? 0.25 : 0.0), 1e-12);
      EXPECT_NEAR(o[42 + k], o[33 + k] - o[36 + k], 1e-12);
    }
  }
  // Over many resets the target angles cover [-1, 1] and stay inside it.
  double lo = 1, hi = -1;
  for (std::uint64_t s = 0; s < 300; ++s) {
    auto o = e.reset(s + 100);
    const double p = std::asin(o[36]);
    EXPECT_LE(std::abs(p), 1.0 + 1e-12);
    lo = std::min(lo, p), hi = std::max(hi, p);
  }
  EXPECT_LT(lo, -0.95);
  EXPECT_GT(hi, 0.95);
}

TEST(Pen, RewardClosedFormsOnHandSetStates) {
  const TaskHooks& h = *task_spec("pen").hooks;
  auto at = [&](double dist, double dot, double z) {
    auto o = pen_obs(dist, dot, z);
    return h.outcome(nullptr, nullptr, nullptr, o.data());
  };
  // On the goal: -0 + 1 + 10 + 50, goal achieved.
  auto g = at(0.0, 1.0, 0.25);
  EXPECT_NEAR(g.reward, 61.0, 1e-12);
  EXPECT_TRUE(g.success);
  EXPECT_FALSE(g.terminated);
  // Close, within 0.9 < dot <= 0.95: only the first bonus; no success.
  auto c = at(0.05, 0.92, 0.25);
  EXPECT_NEAR(c.reward, -0.05 + 0.92 + 10.0, 1e-12);
  EXPECT_FALSE(c.success);
  // Too far for any bonus.
  auto f = at(0.1, 0.99, 0.25);
  EXPECT_NEAR(f.reward, -0.1 + 0.99, 1e-12);
  EXPECT_FALSE(f.success);
  // Dropped: -5 and terminated (pen body below 0.075).
  auto d = at(0.2, 0.5, 0.07);
  EXPECT_NEAR(d.reward, -0.2 + 0.5 - 5.0, 1e-12);
  EXPECT_TRUE(d.terminated);
  EXPECT_TRUE(is_terminal_obs(task_spec("pen"), pen_obs(0.2, 0.5, 0.07).data(), 45));
  EXPECT_FALSE(is_terminal_obs(task_spec("pen"), pen_obs(0.2, 0.5, 0.08).data(), 45));
}

TEST(Pen, ActionsMapToCtrlRangesAndStepsAgreeWithTheRewardRule) {
  Env e("pen");
  e.reset(3);
  const mjModel* m = e.model().raw();
  // a = +2 is clipped to +1: ctrl at the top of each ctrlrange; a = -1: the bottom.
  auto r = e.step(std::vector<double>(24, 2.0));
  for (int i = 0; i < 24; ++i)
    EXPECT_NEAR(e.raw_data()->ctrl[i], m->actuator_ctrlrange[2 * i + 1], 1e-12) << i;
  e.step(std::vector<double>(24, -1.0));
  for (int i = 0; i < 24; ++i) EXPECT_NEAR(e.raw_data()->ctrl[i], m->actuator_ctrlrange[2 * i], 1e-12) << i;
  // THJ4's ctrlrange is the class default (-1, 1), not its joint range.
  EXPECT_EQ(m->actuator_ctrlrange[2 * 19], -1.0);
  // Each step's reward and termination are the rule applied to its observation.
  core::Rng rng(5);
  e.reset(5);
  for (int t = 0; t < 100 && !e.done(); ++t) {
    std::vector<double> a(24);
    for (double& x : a) x = rng.uniform(-1.0, 1.0);
    r = e.step(a);
    auto o = task_spec("pen").hooks->outcome(nullptr, nullptr, nullptr, r.obs.data());
    EXPECT_EQ(r.reward, o.reward);
    EXPECT_EQ(r.terminated, r.obs[26] < 0.075);
    EXPECT_EQ(r.truncated, !r.terminated && e.elapsed_steps() == 100);
  }
}

TEST(Pen, RandomPolicyMatchesTheSpecWithinItsNoise) {
  // The spec's check: 3000 uniform-random episodes of the original have mean
  // return 64, 95% dropped, mean length 54. Here 600 episodes.
  const int n = 600;
  auto st = run_episodes(model("pen"), random_policy(11), n, 11);
  const double mean = st.mean_return();
  double var = 0;
  for (double r : st.returns) var += (r - mean) * (r - mean);
  const double se = std::sqrt(var / (n - 1) / n);
  const double se_ref = 228.0 / std::sqrt(3000.0);  // 3000 episodes, sd 228 in our own 3000-episode run
  EXPECT_LT(std::abs(mean - 64.0), 3.0 * std::hypot(se, se_ref)) << "mean " << mean << " se " << se;
  const double dropped = std::accumulate(st.terminated.begin(), st.terminated.end(), 0.0) / n;
  EXPECT_NEAR(dropped, 0.95, 0.03);
  const double len = std::accumulate(st.lengths.begin(), st.lengths.end(), 0.0) / n;
  EXPECT_NEAR(len, 54.0, 4.0);
  EXPECT_LT(st.success_rate(), 0.05);  // random hands rarely hold the pen on target
}

TEST(Door, CompiledMassesHandleFrameAndWeld) {
  auto m = model("door");
  const mjModel* raw = m->raw();
  EXPECT_EQ(m->nq(), 10);
  EXPECT_EQ(raw->nu, 2);
  const int panel = mj_name2id(raw, mjOBJ_BODY, "door_link");
  // The spec's check of the original: door panel 2.2298 kg (density 1000), COM (0.2237, -0.0204, 0) from the
  // hinge.
  EXPECT_NEAR(raw->body_mass[panel], 2.2298, 1e-4);
  EXPECT_NEAR(raw->body_ipos[3 * panel + 0], 0.2237, 1e-4);
  EXPECT_NEAR(raw->body_ipos[3 * panel + 1], -0.0204, 1e-4);
  // Claws 0.0162 kg each (box 0.09 x 0.006 x 0.03 at density 1000); pads massless.
  EXPECT_NEAR(raw->body_mass[mj_name2id(raw, mjOBJ_BODY, "rightclaw")], 0.0162, 1e-9);
  EXPECT_EQ(raw->body_mass[mj_name2id(raw, mjOBJ_BODY, "rightpad")], 0.0);
  EXPECT_NEAR(raw->body_mass[mj_name2id(raw, mjOBJ_BODY, "right_l0")], 5.3213, 1e-9);
  // reset_mocap_welds: no offset between the mocap body and the hand.
  for (int k = 0; k < 6; ++k) EXPECT_EQ(raw->eq_data[k], 0.0);
  EXPECT_EQ(raw->eq_data[6], 1.0);
}

TEST(Door, ResetPutsTheHandAtItsStartAndTheDoorInItsRange) {
  Env e("door");
  const mjModel* raw = e.model().raw();
  double xlo = 1, xhi = -1, ylo = 2, yhi = -1;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    auto o = e.reset(seed);
    ASSERT_EQ(o.size(), 39u);
    mjData* d = e.raw_data();
    if (seed == 0) {
      // The spec's check of the original after the 50 reset steps (4 decimals): hand (0.0062, 0.6002, 0.1943)
      // and the arm's 7 joints.
      const double hand[3] = {0.0062, 0.6002, 0.1943};
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(o[k], hand[k], 1.5e-4) << k;
      const double arm[7] = {1.8826, -0.5935, -0.9595, 1.6483, 0.9233, 1.0269, 2.3234};
      for (int k = 0; k < 7; ++k) EXPECT_NEAR(d->qpos[k], arm[k], 1.5e-4) << "arm joint " << k;
    }
    // Door position from obs: the handle at angle 0 is door + (0.1907, -0.2071, 0).
    const double dx = o[4] - 0.1907, dy = o[5] + 0.2071;
    EXPECT_NEAR(o[6], 0.15, 1e-4);
    xlo = std::min(xlo, dx), xhi = std::max(xhi, dx), ylo = std::min(ylo, dy), yhi = std::max(yhi, dy);
    // Goal = door + (-0.3, -0.45, 0); the previous frame repeats the first one.
    EXPECT_NEAR(o[36], dx - 0.3, 1e-3);
    EXPECT_NEAR(o[37], dy - 0.45, 1e-3);
    for (int k = 0; k < 18; ++k) EXPECT_EQ(o[18 + k], o[k]) << k;
    // The handle quaternion at angle 0, in scipy's (x, y, z, w) order.
    const double q[4] = {0.6908, -0.1506, 0.6909, 0.1512};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(o[7 + k], q[k], 2e-4) << k;
    EXPECT_EQ(d->qpos[raw->jnt_qposadr[mj_name2id(raw, mjOBJ_JOINT, "doorjoint")]], 0.0);
    // The door is a mocap body, welded to the world like a static one: its frame
    // resting on the table makes no contacts (the hand hangs free at reset).
    EXPECT_EQ(d->ncon, 0);
  }
  EXPECT_GE(xlo, -1e-4);
  EXPECT_LE(xhi, 0.1 + 1e-4);
  EXPECT_GE(ylo, 0.85 - 1e-4);
  EXPECT_LE(yhi, 0.95 + 1e-4);
  EXPECT_GT(xhi - xlo, 0.07);
  EXPECT_GT(yhi - ylo, 0.07);
}

namespace {

// Meta-World's long-tail tolerance, written out again for the closed forms.
double tol(double x, double lo, double hi, double margin) {
  if (x >= lo && x <= hi) return 1.0;
  const double d = (x < lo ? lo - x : x - hi) / margin;
  return 1.0 / (1.0 + 9.0 * d * d);
}

std::vector<double> door_obs(const double hand[3], const double handle[3], double goal_x) {
  std::vector<double> o(39, 0.0);
  for (int k = 0; k < 3; ++k) o[k] = hand[k], o[4 + k] = handle[k];
  o[36] = goal_x, o[37] = 0.45, o[38] = 0.15;
  return o;
}

}  // namespace

TEST(Door, RewardClosedFormsOnHandSetStates) {
  const double pi = 3.14159265358979323846;
  const double handle[3] = {0.25, 0.70, 0.15};  // door point = handle - (0.05, 0, 0) = (0.20, 0.70, 0.15)
  const double goal_x = -0.25;
  // The hand at the in-place point door + (0.05, 0.03, -0.01): radius 0.058 <= 0.12, so
  // above = in_place = ready = 1; with a closed grip (+1) the grab term is 1.
  const double at[3] = {0.25, 0.73, 0.14};
  const double opened0 =
      0.8 * tol(2 * pi / 3, 0, 0.5, pi / 3);  // closed door: only the tail of the tolerance
  auto r = tasks::door_outcome(door_obs(at, handle, goal_x).data(), 0.0, 1.0);
  EXPECT_NEAR(r.reward, 2.0 + 8.0 * opened0, 1e-12);
  EXPECT_NEAR(opened0, 0.8 / (1 + 9 * std::pow((2 * pi / 3 - 0.5) / (pi / 3), 2)), 1e-15);
  EXPECT_FALSE(r.success);
  // An open grip (-1) gives grab 0, and hamacher(ready, 0) = 0.
  r = tasks::door_outcome(door_obs(at, handle, goal_x).data(), 0.0, -1.0);
  EXPECT_NEAR(r.reward, 8.0 * opened0, 1e-12);
  // Half grip: hamacher(1, 0.5) = 0.5 / (1 + 0.5 - 0.5) = 0.5.
  r = tasks::door_outcome(door_obs(at, handle, goal_x).data(), 0.0, 0.0);
  EXPECT_NEAR(r.reward, 2.0 * 0.5 + 8.0 * opened0, 1e-12);
  // Door at 2pi/3 - 0.25 open (inside [0, 0.5] of the tolerance, past pi/90): opened = 1.
  r = tasks::door_outcome(door_obs(at, handle, goal_x).data(), -(2 * pi / 3 - 0.25), 1.0);
  EXPECT_NEAR(r.reward, 2.0 + 8.0, 1e-12);
  // A hand far away and low: radius 0.5 puts the floor at 0.4 + 0.04 ln(0.38).
  const double far[3] = {0.20 + 0.3, 0.70 + 0.4, 0.10};
  const double floor = 0.4 + 0.04 * std::log(0.5 - 0.12);
  const double above = tol(floor - 0.10, 0, 0.01, floor / 2);
  const double dist = std::sqrt(0.25 * 0.25 + 0.37 * 0.37 + 0.04 * 0.04);  // from door + (0.05, 0.03, -0.01)
  const double in_place = tol(dist, 0, 0.06, 0.5);
  const double ready = above * in_place / (above + in_place - above * in_place);
  r = tasks::door_outcome(door_obs(far, handle, goal_x).data(), 0.0, 1.0);
  EXPECT_NEAR(r.reward, 2.0 * ready / (ready + 1 - ready) + 8.0 * opened0, 1e-12);
  // Success: the handle within 0.08 of the goal in x gives the flat 10.
  const double near_goal[3] = {goal_x + 0.079, 0.45, 0.15};
  r = tasks::door_outcome(door_obs(far, near_goal, goal_x).data(), -1.5, -1.0);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.reward, 10.0);
  const double past[3] = {goal_x - 0.081, 0.45, 0.15};
  EXPECT_FALSE(tasks::door_outcome(door_obs(far, past, goal_x).data(), -1.9, -1.0).success);
  EXPECT_FALSE(is_terminal_obs(task_spec("door"), door_obs(far, past, goal_x).data(), 39));
}

TEST(Door, MocapActionsGripAndTheEpisodeRule) {
  Env e("door");
  auto o = e.reset(2);
  const mjModel* m = e.model().raw();
  mjData* d = e.raw_data();
  const int mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "mocap")];
  const double p0[3] = {d->mocap_pos[3 * mocap], d->mocap_pos[3 * mocap + 1], d->mocap_pos[3 * mocap + 2]};
  // a[0:3] clipped to [-1, 1] and scaled by 0.01; a[3] = +1 closes: ctrl (1, -1).
  auto r = e.step(std::vector<double>{5.0, -0.5, 0.25, 1.0});
  EXPECT_NEAR(d->mocap_pos[3 * mocap + 0], p0[0] + 0.01, 1e-12);
  EXPECT_NEAR(d->mocap_pos[3 * mocap + 1], p0[1] - 0.005, 1e-12);
  EXPECT_NEAR(d->mocap_pos[3 * mocap + 2], p0[2] + 0.0025, 1e-12);
  EXPECT_EQ(d->ctrl[0], 1.0);
  EXPECT_EQ(d->ctrl[1], -1.0);
  // The previous frame in the observation is the one observed before the step.
  for (int k = 0; k < 18; ++k) EXPECT_NEAR(r.obs[18 + k], o[k], 1e-12) << k;
  // The mocap stays inside the hand bounds: 60 steps up stop at z 0.5.
  for (int t = 0; t < 60; ++t) e.step(std::vector<double>{0, 0, 1, -1});
  EXPECT_NEAR(d->mocap_pos[3 * mocap + 2], 0.5, 1e-12);
  // Never terminated; truncated at 500 steps.
  e.reset(4);
  int steps = 0;
  while (!e.done()) {
    r = e.step(std::vector<double>{0.3, -0.2, 0.1, 0.0});
    ++steps;
    EXPECT_FALSE(r.terminated);
  }
  EXPECT_EQ(steps, 500);
  EXPECT_TRUE(r.truncated);
}

TEST(Door, RandomAndScriptedPoliciesMatchTheSpec) {
  // The spec's check of the original: uniform random about 301 with no success
  // (50 episodes); its scripted policy succeeds on 48 of 50.
  const int n = 60;
  auto random = run_episodes(model("door"), random_policy(3), n, 3);
  double var = 0;
  for (double r : random.returns) var += (r - random.mean_return()) * (r - random.mean_return());
  const double se = std::sqrt(var / (n - 1) / n);
  EXPECT_LT(std::abs(random.mean_return() - 301.2), 3.0 * std::hypot(se, 88.0 / std::sqrt(50.0)))
      << random.mean_return();
  EXPECT_EQ(random.success_rate(), 0.0);
  // Our own scripted controller: every episode succeeds and earns far more.
  auto scripted = run_episodes(model("door"), scripted_policy(task_spec("door")), 20, 5);
  EXPECT_GE(scripted.success_rate(), 0.95);
  EXPECT_GT(scripted.mean_return(), 10 * random.mean_return());
  EXPECT_THROW(scripted_policy(task_spec("pen")), InputError);
}

TEST(Policies, NoisyPolicyClipsAndReplacesRowsWithRandomActions) {
  // A base policy at 0.9 everywhere: noise is clipped at 1, epsilon = 1 gives uniform rows.
  BatchPolicy base = [](const RowMatrix&, RowMatrix& a) { a.setConstant(0.9); };
  RowMatrix obs(200, 3), act(200, 4);
  auto noisy = noisy_policy(base, 0.5, 1);
  noisy(obs, act);
  double mean = 0;
  for (int i = 0; i < act.rows(); ++i)
    for (int j = 0; j < act.cols(); ++j) {
      EXPECT_LE(act(i, j), 1.0);
      EXPECT_GE(act(i, j), -1.0);
      mean += act(i, j) / act.size();
    }
  EXPECT_LT(mean, 0.9);  // clipping at 1 pulls the mean below the base action
  EXPECT_GT(mean, 0.5);
  auto random = noisy_policy(base, 0.0, 2, 1.0);
  random(obs, act);
  EXPECT_NEAR(act.mean(), 0.0, 0.1);  // uniform on [-1, 1]
  auto none = noisy_policy(base, 0.0, 3, 0.0);
  none(obs, act);
  EXPECT_EQ(act.minCoeff(), 0.9);
  EXPECT_EQ(act.maxCoeff(), 0.9);
  EXPECT_THROW(noisy_policy(base, -1.0, 1), InputError);
  EXPECT_THROW(noisy_policy(base, 0.1, 1, 1.5), InputError);
  // Behaviors exist only where the task lists them.
  EXPECT_TRUE(scripted_behavior(task_spec("door"), "medium", 1));
  EXPECT_FALSE(scripted_behavior(task_spec("door"), "random", 1));
  EXPECT_FALSE(scripted_behavior(task_spec("hopper"), "medium", 1));
}
