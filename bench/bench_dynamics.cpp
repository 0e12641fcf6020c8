// Ensemble training throughput (samples per second: one Adam step on a batch
// of 256 for all 7 members), MOPO-style model step on 50,000 states, and one
// distance row for N = 150 candidates on 1000 states. The PyTorch-Python
// reference of the ensemble step is bench/ensemble_reference.py.
#include <benchmark/benchmark.h>

#include "distance/model_distance.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "nn/threads.hpp"

using namespace boms;

static void BM_EnsembleTrainStep(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(0)));
  dynamics::EnsembleConfig cfg;  // 7 members, 4 x 200 swish (the spec)
  const int od = 17, ad = 6, b = 256;
  dynamics::ProbabilisticEnsemble m(od, ad, cfg);
  auto g = nn::make_generator(1);
  m->reset(g);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  auto x = torch::randn({cfg.members, b, od + ad}, g), y = torch::randn({cfg.members, b, od + 1}, g);
  for (auto _ : state) {
    auto [mean, logvar] = m->forward(x);
    auto loss = (((mean - y).pow(2) * (-logvar).exp()).mean(torch::IntArrayRef{1, 2}) + logvar.mean(torch::IntArrayRef{1, 2}))
                    .sum() +
                0.01 * (m->max_logvar.sum() - m->min_logvar.sum()) + m->decay_loss();
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  state.SetItemsProcessed(state.iterations() * b);  // samples (each seen by all 7 members)
}
BENCHMARK(BM_EnsembleTrainStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

static void BM_DistanceRow(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(1)));
  const int n = static_cast<int>(state.range(0)), od = 11, ad = 3, s = 1000;
  dynamics::EnsembleConfig cfg;
  std::vector<dynamics::ProbabilisticEnsemble> models;
  for (int i = 0; i < n; ++i) {
    dynamics::ProbabilisticEnsemble m(od, ad, cfg);
    auto g = nn::make_generator(i);
    m->reset(g);
    models.push_back(m);
  }
  distance::StackedModels stacked(models);
  auto g = nn::make_generator(7);
  auto states = torch::randn({s, od}, g);
  nn::TanhGaussianActor pi(od, ad, std::vector<int>{256, 256});
  pi->reset(g);
  auto actions = distance::actor_actions(pi, 3);
  distance::DistanceConfig dc;
  for (auto _ : state) benchmark::DoNotOptimize(distance::distance_row(stacked, 0, states, actions, dc, 1));
  // Forward FLOPs: N models x 7 members x 1000 states x 2 x MACs per member.
  double macs = (od + ad) * 200.0 + 3 * 200.0 * 200.0 + 200.0 * 2 * (od + 1);
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * macs * cfg.members * s * (n + 1) * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceRow)->Args({150, 1})->Args({150, 2})->Unit(benchmark::kMillisecond);

// Peak single-precision matmul of this machine (the ceiling for the figures above).
static void BM_Sgemm(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(1)));
  const int n = static_cast<int>(state.range(0));
  auto a = torch::randn({n, n}), b = torch::randn({n, n});
  for (auto _ : state) benchmark::DoNotOptimize(torch::mm(a, b));
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * n * n * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sgemm)->Args({256, 1})->Args({1024, 1})->Args({1024, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
