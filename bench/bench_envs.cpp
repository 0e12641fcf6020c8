// Env steps per second for each task, next to raw mj_step x frame_skip with no
// task logic, on the same schedule of actions and resets (recorded from a
// random-policy run), so the difference is the cost of the task logic and
// wrappers (validation, observation, reward, health check).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include "envs/env.hpp"
#include "envs/vec_env.hpp"

using namespace boms;
using namespace boms::envs;

namespace {

struct Schedule {
  std::vector<std::vector<double>> actions;
  std::vector<char> reset_before;
};

Schedule record(const std::string& task, int steps) {
  Env e(task);
  core::Rng rng(1);
  Schedule s;
  bool need_reset = true;
  for (int t = 0; t < steps; ++t) {
    std::vector<double> a(e.act_dim());
    for (double& x : a) x = rng.uniform(-1, 1);
    s.reset_before.push_back(need_reset);
    if (need_reset) e.reset(t);
    auto r = e.step(a);
    need_reset = r.terminated || r.truncated;
    s.actions.push_back(a);
  }
  return s;
}

void BM_EnvStep(benchmark::State& state, const std::string& task) {
  Schedule s = record(task, 4000);
  Env e(task);
  std::size_t t = 0;
  StepResult r;
  for (auto _ : state) {
    if (s.reset_before[t] || e.done()) e.reset(t);
    e.step_into(s.actions[t], r);
    benchmark::DoNotOptimize(r.reward);
    t = (t + 1) % s.actions.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_RawMjStep(benchmark::State& state, const std::string& task) {
  Schedule s = record(task, 4000);
  auto model = Model::load(task_spec(task));
  const mjModel* m = model->raw();
  mjData* d = mj_makeData(m);
  const int skip = task_spec(task).frame_skip;
  std::size_t t = 0;
  for (auto _ : state) {
    if (s.reset_before[t]) {
      core::Rng rng(t);  // same reset work as Env::reset: noise + mj_forward
      mj_resetData(m, d);
      for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i] + rng.uniform(-0.005, 0.005);
      for (int i = 0; i < m->nv; ++i) d->qvel[i] = rng.uniform(-0.005, 0.005);
      mj_forward(m, d);
    }
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = s.actions[t][i];
    for (int k = 0; k < skip; ++k) mj_step(m, d);
    benchmark::DoNotOptimize(d->qpos[0]);
    t = (t + 1) % s.actions.size();
  }
  mj_deleteData(d);
  state.SetItemsProcessed(state.iterations());
}

// 16 envs in lockstep; one iteration = one batched step (16 env steps).
void BM_VecEnvStep(benchmark::State& state, const std::string& task) {
  const int n = 16;
  VecEnv vec(task, n);
  vec.reset(1);
  RowMatrix act(n, vec.spec().act_dim);
  core::Rng rng(2);
  VecStep s;
  std::uint64_t episode = 100;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < act.cols(); ++j) act(i, j) = rng.uniform(-1, 1);
    vec.step(act, s);
    for (int i = 0; i < n; ++i)
      if (!vec.active(i)) vec.env(i).reset(episode++);
  }
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace

BENCHMARK_CAPTURE(BM_RawMjStep, hopper, std::string("hopper"));
BENCHMARK_CAPTURE(BM_EnvStep, hopper, std::string("hopper"));
BENCHMARK_CAPTURE(BM_VecEnvStep, hopper, std::string("hopper"));
BENCHMARK_CAPTURE(BM_RawMjStep, walker2d, std::string("walker2d"));
BENCHMARK_CAPTURE(BM_EnvStep, walker2d, std::string("walker2d"));
BENCHMARK_CAPTURE(BM_VecEnvStep, walker2d, std::string("walker2d"));
BENCHMARK_CAPTURE(BM_RawMjStep, halfcheetah, std::string("halfcheetah"));
BENCHMARK_CAPTURE(BM_EnvStep, halfcheetah, std::string("halfcheetah"));
BENCHMARK_CAPTURE(BM_VecEnvStep, halfcheetah, std::string("halfcheetah"));
// The manipulation tasks: their hooks (reset, action map, observation, outcome) are the task logic.
BENCHMARK_CAPTURE(BM_RawMjStep, pen, std::string("pen"));
BENCHMARK_CAPTURE(BM_EnvStep, pen, std::string("pen"));
BENCHMARK_CAPTURE(BM_RawMjStep, door, std::string("door"));
BENCHMARK_CAPTURE(BM_EnvStep, door, std::string("door"));
BENCHMARK_MAIN();
