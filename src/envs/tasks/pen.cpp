// Adroit pen (D4RL pen-v0/v1; Farama-Foundation/D4RL, d4rl/hand_manipulation_suite/pen_v0.py): a 24-DoF hand
// turns a pen to a random target orientation. Model: assets/pen.xml, a
// primitives rebuild (docs/TASKS.md says what differs and how it was checked).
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

constexpr int kHand = 24;            // hand joints = actuators = action values
constexpr double kPenLength = 0.13;  // object_top to object_bottom (and the target's)
constexpr double kDropZ = 0.075;     // pen body below this height: dropped

int id_of(const mjModel* m, mjtObj type, const char* name) { return object_id(m, type, name, "pen"); }

const double* site(const mjModel* m, const mjData* d, const char* name) {
  return d->site_xpos + 3 * id_of(m, mjOBJ_SITE, name);
}

// D4RL's euler2quat for (roll, pitch, 0): qx(roll) * qy(pitch).
void target_quat(double roll, double pitch, double* q) {
  const double qx[4] = {std::cos(roll / 2), std::sin(roll / 2), 0, 0};
  const double qy[4] = {std::cos(pitch / 2), 0, std::sin(pitch / 2), 0};
  mju_mulQuat(q, qx, qy);
}

void reset(const mjModel* m, mjData* d, core::Rng& rng) {
  // qpos = qvel = 0 (mj_resetData: qpos0 is 0 for every joint); the target's
  // roll and pitch ~ U[-1, 1] rad, roll drawn first as in D4RL.
  const double roll = rng.uniform(-1.0, 1.0);
  const double pitch = rng.uniform(-1.0, 1.0);
  const int mocap = m->body_mocapid[id_of(m, mjOBJ_BODY, "target")];
  target_quat(roll, pitch, d->mocap_quat + 4 * mocap);
}

// ctrl = mid + a * half-range of each actuator's ctrlrange, a clipped to [-1, 1].
void act(const mjModel* m, mjData* d, const double* a) {
  for (int i = 0; i < m->nu; ++i) {
    const double lo = m->actuator_ctrlrange[2 * i], hi = m->actuator_ctrlrange[2 * i + 1];
    d->ctrl[i] = 0.5 * (lo + hi) + std::clamp(a[i], -1.0, 1.0) * 0.5 * (hi - lo);
  }
}

// [0:24] hand qpos, [24:27] pen body origin, [27:33] pen qvel, [33:36] pen
// axis, [36:39] target axis, [39:42] pen - eps_ball, [42:45] pen axis - target axis.
void observe(const mjModel* m, const mjData* d, double* o) {
  for (int i = 0; i < kHand; ++i) o[i] = d->qpos[i];
  const double* pen = d->xpos + 3 * id_of(m, mjOBJ_BODY, "Object");
  const double *top = site(m, d, "object_top"), *bot = site(m, d, "object_bottom");
  const double *ttop = site(m, d, "target_top"), *tbot = site(m, d, "target_bottom");
  const double* ball = site(m, d, "eps_ball");
  for (int k = 0; k < 3; ++k) {
    o[24 + k] = pen[k];
    o[33 + k] = (top[k] - bot[k]) / kPenLength;
    o[36 + k] = (ttop[k] - tbot[k]) / kPenLength;
    o[39 + k] = pen[k] - ball[k];
    o[42 + k] = o[33 + k] - o[36 + k];
  }
  for (int k = 0; k < 6; ++k) o[27 + k] = d->qvel[kHand + k];
}

// D4RL's dense reward from the observation alone: -dist + dot, +10 when
// dist < 0.075 and dot > 0.9, +50 more when dot > 0.95, -5 when the pen dropped.
StepOutcome outcome_of_obs(const double* o) {
  const double dist = std::sqrt(o[39] * o[39] + o[40] * o[40] + o[41] * o[41]);
  const double dot = o[33] * o[36] + o[34] * o[37] + o[35] * o[38];
  StepOutcome r;
  r.reward = -dist + dot;
  if (dist < 0.075 && dot > 0.9) r.reward += 10;
  if (dist < 0.075 && dot > 0.95) r.reward += 50;
  r.terminated = o[26] < kDropZ;
  if (r.terminated) r.reward -= 5;
  r.success = dist < 0.075 && dot > 0.95;
  return r;
}

StepOutcome outcome(const mjModel*, const mjData*, const double*, const double* obs) {
  return outcome_of_obs(obs);
}

bool terminal_obs(const double* obs, int) { return obs[26] < kDropZ; }

}  // namespace

const TaskSpec& pen() {
  static const TaskHooks hooks = [] {
    TaskHooks h;
    h.nq = 30;
    h.nu = kHand;
    h.reset = reset;
    h.act = act;
    h.observe = observe;
    h.outcome = outcome;
    h.success_steps = 21;          // D4RL evaluate_success: goal_achieved on more than 20 steps
    h.forward_after_step = false;  // mujoco-py: positions one substep behind
    return h;
  }();
  static const TaskSpec t = [] {
    // frame_skip 5, obs 45, act 24, 100-step episodes; D4RL pen references
    // (d4rl/infos.py: random 96.262799, expert 3076.8331017826877).
    TaskSpec s{"pen", "pen.xml", 5,   45, kHand, 0.0,       0.0,
               0.0,   0.0,       100, 0,  0.0,   96.262799, 3076.8331017826877};
    s.terminal_obs = terminal_obs;
    s.hooks = &hooks;
    s.eval_episodes = 20;  // the paper's K for pen (100-step episodes)
    // MOPO / RAMBO (h, lambda) for pen, h = 5 throughout (results/pen/README.md).
    // pen-expert: lambda = 5, ahead of 0.1 and 1 by 1-2 standard errors at 10k
    // and 30k updates. pen-mixed: lambda = 5, ahead of 1 by 1.7 standard errors
    // over 10 candidates at 10k updates. pen-cloned: 1 and 5 level at 10-30k
    // updates, so 1 stays. pen-human: not measured.
    constexpr const char* kExpert = "measured on pen-expert: lambda 5 over 0.1 and 1 (results/pen/README.md)";
    constexpr const char* kMixed =
        "measured on pen-mixed: lambda 5 over 1, 10 candidates (results/pen/README.md)";
    constexpr const char* kCloned =
        "measured on pen-cloned: lambda 1 and 5 level, 1 kept (results/pen/README.md)";
    constexpr const char* kProvisional = "provisional: h 5, lambda 1, not yet measured for this pen dataset";
    s.offline = {{"cloned", 5, 1.0, 5, 0.0, kCloned},
                 {"expert", 5, 5.0, 5, 0.0, kExpert},
                 {"mixed", 5, 5.0, 5, 0.0, kMixed},
                 {"human", 5, 1.0, 5, 0.0, kProvisional}};
    return s;
  }();
  return t;
}

}  // namespace boms::envs::tasks
