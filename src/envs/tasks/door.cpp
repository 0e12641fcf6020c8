// Meta-World door-open (v2/v3 semantics; Farama-Foundation/Metaworld,
// metaworld/envs/mujoco/sawyer_xyz/v2/sawyer_door_v2.py): a Sawyer arm whose end effector follows a mocap
// target opens a door on its hinge. Model: assets/door.xml, a primitives rebuild (docs/TASKS.md).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/tasks/model_ids.hpp"
#include "envs/tasks/tasks.hpp"

namespace boms::envs::tasks {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHandLow[3] = {-0.5, 0.40, 0.05};  // mocap bounds (sawyer_door_v2 hand_low/high)
constexpr double kHandHigh[3] = {0.5, 1.0, 0.5};
constexpr double kObsHandLow[3] = {-0.525, 0.348, -0.0525};  // the observation space's hand bounds
constexpr double kObsHandHigh[3] = {0.525, 1.025, 0.7};
constexpr double kHandInit[3] = {0.0, 0.6, 0.2};
constexpr double kMocapQuat[4] = {0.70710678118654752, 0.0, 0.70710678118654752,
                                  0.0};                // (1, 0, 1, 0) normalized
constexpr double kGoalOffset[3] = {-0.3, -0.45, 0.0};  // target = door position + this
constexpr double kActionScale = 0.01;

int id_of(const mjModel* m, mjtObj type, const char* name) { return object_id(m, type, name, "door"); }

int mocap_of(const mjModel* m, const char* body) { return m->body_mocapid[id_of(m, mjOBJ_BODY, body)]; }

int door_qpos(const mjModel* m) { return m->jnt_qposadr[id_of(m, mjOBJ_JOINT, "doorjoint")]; }

// scipy's Rotation.from_matrix(...).as_quat(): (x, y, z, w), the branch of the
// largest of (m00, m11, m22, trace) taken positive.
void scipy_quat(const double* R, double* q) {
  const double tr = R[0] + R[4] + R[8];
  const double dec[4] = {R[0], R[4], R[8], tr};
  const int c = static_cast<int>(std::max_element(dec, dec + 4) - dec);
  auto at = [&](int i, int j) { return R[3 * i + j]; };
  if (c != 3) {
    const int i = c, j = (i + 1) % 3, k = (j + 1) % 3;
    q[i] = 1 - tr + 2 * at(i, i);
    q[j] = at(j, i) + at(i, j);
    q[k] = at(k, i) + at(i, k);
    q[3] = at(k, j) - at(j, k);
  } else {
    q[0] = at(2, 1) - at(1, 2);
    q[1] = at(0, 2) - at(2, 0);
    q[2] = at(1, 0) - at(0, 1);
    q[3] = 1 + tr;
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] /= n;
}

// The 18 values observed at one instant: hand position (clipped to the
// observation space), gripper opening, handle position and quaternion, zeros.
void frame(const mjModel* m, const mjData* d, double* f) {
  const double* hand = d->xpos + 3 * id_of(m, mjOBJ_BODY, "hand");
  const double* r = d->site_xpos + 3 * id_of(m, mjOBJ_SITE, "rightEndEffector");
  const double* l = d->site_xpos + 3 * id_of(m, mjOBJ_SITE, "leftEndEffector");
  const int h = id_of(m, mjOBJ_SITE, "handle");
  for (int k = 0; k < 3; ++k) f[k] = std::clamp(hand[k], kObsHandLow[k], kObsHandHigh[k]);
  const double gap = std::sqrt((r[0] - l[0]) * (r[0] - l[0]) + (r[1] - l[1]) * (r[1] - l[1]) +
                               (r[2] - l[2]) * (r[2] - l[2]));
  f[3] = std::clamp(gap / 0.1, 0.0, 1.0);
  for (int k = 0; k < 3; ++k) f[4 + k] = d->site_xpos[3 * h + k];
  scipy_quat(d->site_xmat + 9 * h, f + 7);
  for (int k = 11; k < 18; ++k) f[k] = 0.0;
}

// reset_mocap_welds: the weld holds the hand exactly at the mocap pose.
void prepare(mjModel* m) {
  if (m->neq != 1 || m->eq_type[0] != mjEQ_WELD)
    throw InputError("door model", "one weld (mocap to hand)",
                     std::to_string(m->neq) + " equality constraints");
  double* e = m->eq_data;
  for (int k = 0; k < mjNEQDATA; ++k) e[k] = 0.0;
  e[6] = 1.0;   // relquat (1, 0, 0, 0)
  e[10] = 1.0;  // torquescale
  if (m->nuserdata != 18) throw InputError("door model", "nuserdata 18", std::to_string(m->nuserdata));
}

void reset(const mjModel* m, mjData* d, core::Rng& rng) {
  // The hand: 50 times mocap to hand_init, gripper open, 5 substeps.
  const int hand = mocap_of(m, "mocap");
  for (int t = 0; t < 50; ++t) {
    for (int k = 0; k < 3; ++k) d->mocap_pos[3 * hand + k] = kHandInit[k];
    for (int k = 0; k < 4; ++k) d->mocap_quat[4 * hand + k] = kMocapQuat[k];
    d->ctrl[0] = -1.0, d->ctrl[1] = 1.0;
    for (int s = 0; s < 5; ++s) mj_step(m, d);
  }
  // The door: x ~ U[0, 0.1], y ~ U[0.85, 0.95] (drawn in that order), z 0.15; closed, at rest.
  const int door = mocap_of(m, "door");
  const double x = rng.uniform(0.0, 0.1), y = rng.uniform(0.85, 0.95);
  d->mocap_pos[3 * door + 0] = x, d->mocap_pos[3 * door + 1] = y, d->mocap_pos[3 * door + 2] = 0.15;
  const int q = door_qpos(m);
  d->qpos[q] = 0.0;
  d->qvel[m->jnt_dofadr[id_of(m, mjOBJ_JOINT, "doorjoint")]] = 0.0;
  mj_forward(m, d);
  frame(m, d, d->userdata);  // the first observation repeats its frame as the "previous" one
}

// a[0:3]: mocap += clip(a, -1, 1) * 0.01 inside the hand bounds; a[3]: ctrl (a, -a), +1 closes.
void act(const mjModel* m, mjData* d, const double* a) {
  frame(m, d, d->userdata);  // what this step's observation reports as the previous frame
  const int hand = mocap_of(m, "mocap");
  for (int k = 0; k < 3; ++k) {
    double& p = d->mocap_pos[3 * hand + k];
    p = std::clamp(p + std::clamp(a[k], -1.0, 1.0) * kActionScale, kHandLow[k], kHandHigh[k]);
  }
  for (int k = 0; k < 4; ++k) d->mocap_quat[4 * hand + k] = kMocapQuat[k];
  const double g = std::clamp(a[3], -1.0, 1.0);
  d->ctrl[0] = g, d->ctrl[1] = -g;
}

// [0:18] this frame, [18:36] the previous step's, [36:39] the goal (clipped to its space).
void observe(const mjModel* m, const mjData* d, double* o) {
  frame(m, d, o);
  for (int k = 0; k < 18; ++k) o[18 + k] = d->userdata[k];
  const double* door = d->mocap_pos + 3 * mocap_of(m, "door");
  constexpr double lo[3] = {-0.3, 0.4, 0.1499}, hi[3] = {-0.2, 0.5, 0.1501};
  for (int k = 0; k < 3; ++k) o[36 + k] = std::clamp(door[k] + kGoalOffset[k], lo[k], hi[k]);
}

// Meta-World's reward_utils.tolerance with a long-tail sigmoid, 0.1 at the margin.
double tolerance(double x, double lo, double hi, double margin) {
  if (x >= lo && x <= hi) return 1.0;
  const double dist = (x < lo ? lo - x : x - hi) / margin;
  return 1.0 / (1.0 + 9.0 * dist * dist);
}

double hamacher(double a, double b) {
  const double den = a + b - a * b;
  return den == 0.0 ? 0.0 : a * b / den;
}

}  // namespace

// The shaped reward of door-open v2 from the observation, the door angle and
// the grip action; success when the handle is within 0.08 of the target in x.
StepOutcome door_outcome(const double* obs, double angle, double grip) {
  const double* hand = obs;
  const double door[3] = {obs[4] - 0.05, obs[5], obs[6]};
  const double radius = std::hypot(hand[0] - door[0], hand[1] - door[1]);
  const double floor = radius <= 0.12 ? 0.0 : 0.4 + 0.04 * std::log(radius - 0.12);
  const double above = hand[2] >= floor ? 1.0 : tolerance(floor - hand[2], 0.0, 0.01, floor / 2.0);
  const double off[3] = {hand[0] - door[0] - 0.05, hand[1] - door[1] - 0.03, hand[2] - door[2] + 0.01};
  const double in_place =
      tolerance(std::sqrt(off[0] * off[0] + off[1] * off[1] + off[2] * off[2]), 0.0, 0.06, 0.5);
  const double ready = hamacher(above, in_place);
  const double grab = (std::clamp(grip, -1.0, 1.0) + 1.0) / 2.0;
  const double opened =
      0.2 * (angle < -kPi / 90.0 ? 1.0 : 0.0) + 0.8 * tolerance(2.0 * kPi / 3.0 + angle, 0.0, 0.5, kPi / 3.0);
  StepOutcome r;
  r.success = std::abs(obs[4] - obs[36]) <= 0.08;
  r.reward = r.success ? 10.0 : 2.0 * hamacher(ready, grab) + 8.0 * opened;
  return r;
}

namespace {

StepOutcome outcome(const mjModel* m, const mjData* d, const double* a, const double* obs) {
  return door_outcome(obs, d->qpos[door_qpos(m)], a[3]);
}

bool never_terminal(const double*, int) { return false; }

// Our scripted expert, from the geometry. The hand closes its claws into a
// fist (grip +1), comes down 0.2 above a point just behind the grip bar
// (handle + (0.01, 0.02, 0): between bar and panel), drops to the bar's
// height and then pushes toward the hinge side (-x) from wherever the handle
// has swung to, which pulls the door open. Once the handle reaches the goal's
// x it holds still: success is a window, pushing on leaves it. The phase
// tests use a loose 0.12 radius so the swinging handle does not send the hand
// back up. P-control, gain 25.
void scripted(const double* o, double* a) {
  const double* hand = o;
  const double* handle = o + 4;
  const double behind[3] = {handle[0] + 0.01, handle[1] + 0.02, handle[2]};
  double target[3];
  if (std::hypot(hand[0] - behind[0], hand[1] - behind[1]) > 0.12) {  // above the bar
    target[0] = behind[0], target[1] = behind[1], target[2] = behind[2] + 0.2;
  } else if (std::abs(hand[2] - behind[2]) > 0.04) {  // drop behind it
    target[0] = behind[0], target[1] = behind[1], target[2] = behind[2];
  } else if (handle[0] > o[36]) {  // push toward the hinge side
    target[0] = handle[0] - 0.05, target[1] = handle[1], target[2] = handle[2];
  } else {  // open: hold
    target[0] = hand[0], target[1] = hand[1], target[2] = hand[2];
  }
  for (int k = 0; k < 3; ++k) a[k] = std::clamp(25.0 * (target[k] - hand[k]), -1.0, 1.0);
  a[3] = 1.0;
}

}  // namespace

const TaskSpec& door() {
  static const TaskHooks hooks = [] {
    TaskHooks h;
    h.nq = 10;  // 7 arm hinges, 2 claw slides, the door hinge
    h.nu = 2;
    h.prepare = prepare;
    h.reset = reset;
    h.act = act;
    h.observe = observe;
    h.outcome = outcome;
    h.scripted = scripted;
    // Behavior policies of the datasets (docs/TASKS.md, measured with `boms env
    // rollout door --policy scripted --episodes 50 --noise N --epsilon E`):
    // expert 4417.6 (30 episodes), 100% success; medium 1541.8, 54% success,
    // about a third of the expert's return as D4RL's medium policies are.
    h.scripted_behaviors = {{"expert", 0.1, 0.0}, {"medium", 0.3, 0.82}};
    h.success_steps = 1;          // Meta-World counts an episode a success if any step succeeded
    h.forward_after_step = true;  // Meta-World v3 (and 2024 v2): mj_forward after the substeps
    return h;
  }();
  static const TaskSpec t = [] {
    // frame_skip 5 (0.0125 s per step), obs 39, act 4, horizon 500, never terminated.
    // No D4RL score references exist for this task: normalized scores use the
    // spec's measurements on the original model, uniform random 301.2 and the
    // scripted policy 4365.42 (50 episodes each).
    TaskSpec s{"door", "door.xml", 5, 39, 4, 0.0, 0.0, 0.0, 0.0, 500, 0, 0.0, 301.2, 4365.42};
    s.terminal_obs = never_terminal;
    s.score_name = "normalized (random 301.2, scripted 4365.4)";
    s.hooks = &hooks;
    // MOPO / RAMBO (h, lambda). medium-expert: lambda = 50, h = 5, measured
    // against 5 and 20 (results/door/README.md, "The door bank": 10k-update
    // curves, 2 candidates x 2 SAC seeds; 50 is the only one above a random
    // policy, peaking at 5k updates). The other kinds keep the locomotion
    // medium-expert default of OfflineRL-Kit's hopper until measured.
    constexpr const char* kMeasured =
        "measured on door-medium-expert: lambda 50 over 5 and 20 (results/door/README.md)";
    constexpr const char* kProvisional = "provisional: hopper-medium-expert's row, not yet measured for door";
    s.offline = {{"medium-expert", 5, 50.0, 5, 0.0, kMeasured},
                 {"medium", 5, 5.0, 5, 3e-4, kProvisional},
                 {"expert", 5, 5.0, 5, 0.0, kProvisional}};
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
