// The MPPI planner's cost per environment step (rl/planner.hpp) on hopper's
// sizes (obs 11, act 3) with the `small` profile's ensemble (7 members, 5
// elites, 3 x 200), one core:
//
//   BM_PlanStep/N/H/B   one planning step for B states in lockstep (B
//                       episodes of an evaluation): s_per_env_step divides
//                       the time by B, the cost of one environment step
//
// N = 100, H = 4 is MOPP's hopper-medium setting; N = 1000, H = 10 MBOP's.
#include <benchmark/benchmark.h>

#include "nn/threads.hpp"
#include "rl/planner.hpp"

using namespace boms;

namespace {
constexpr int kOd = 11, kAd = 3;

dynamics::ProbabilisticEnsemble small_ensemble() {
  dynamics::EnsembleConfig cfg;
  cfg.members = 7;
  cfg.elites = 5;
  cfg.hidden = {200, 200, 200};
  cfg.weight_decay = {2.5e-5, 5e-5, 7.5e-5, 1e-4};
  dynamics::ProbabilisticEnsemble m(kOd, kAd, cfg);
  auto g = nn::make_generator(1);
  m->reset(g);
  m->set_elites({0, 1, 2, 3, 4});
  return m;
}

void BM_PlanStep(benchmark::State& state) {
  nn::set_threads(1);
  rl::PlannerConfig cfg;
  cfg.population = static_cast<int>(state.range(0));
  cfg.horizon = static_cast<int>(state.range(1));
  const int batch = static_cast<int>(state.range(2));
  rl::PlannerPrior prior(kOd, kAd, cfg.hidden);
  rl::MppiPlanner planner(envs::task_spec("hopper"), small_ensemble(), prior, cfg, 3);
  auto obs = torch::randn({batch, kOd}, nn::make_generator(2)) * 0.1;
  planner.reset(batch, 4);
  for (auto _ : state) benchmark::DoNotOptimize(planner.act(obs, true));
  // Seconds per environment step (printed with an m or u prefix: ms, us).
  state.counters["s_per_env_step"] =
      benchmark::Counter(batch, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlanStep)
    ->Args({100, 4, 1})
    ->Args({100, 4, 20})
    ->Args({100, 4, 50})
    ->Args({1000, 10, 1})
    ->Args({1000, 10, 20})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
}  // namespace

BENCHMARK_MAIN();
