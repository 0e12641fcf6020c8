// One SAC update (batch 256) at hidden widths 64 and 256, C++ side. The
// PyTorch-Python reference runs from bench/sac_reference.py in the same
// `make bench` run (same thread settings).
#include <benchmark/benchmark.h>

#include "bench_device.hpp"
#include "nn/device_tensor.hpp"
#include "nn/threads.hpp"
#include "rl/sac.hpp"

using namespace boms;

static void BM_SacUpdate(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  nn::set_threads(threads);
  rl::SacConfig cfg;
  cfg.hidden = {width, width};
  const int od = 17, ad = 6, n = 10000;
  rl::Sac sac(od, ad, cfg, 1);
  rl::ReplayBuffer buf(n, od, ad);
  auto g = nn::make_generator(2);
  rl::Batch all{torch::randn({n, od}, g), torch::rand({n, ad}, g) * 2 - 1, torch::randn({n, 1}, g),
                torch::randn({n, od}, g), torch::zeros({n, 1})};
  buf.add_batch(all);
  for (int i = 0; i < 20; ++i) sac.update(buf.sample(256, g));  // warm-up
  for (auto _ : state) benchmark::DoNotOptimize(sac.update(buf.sample(256, g)));
  // Forward+backward FLOPs per update: critic fwd+bwd (2 nets), target fwd (2) + actor fwd for next
  // actions, actor fwd + bwd through the critic; ~2*params MACs per sample per pass.
  state.counters["threads"] = threads;
}
BENCHMARK(BM_SacUpdate)
    ->Args({64, 1})
    ->Args({128, 1})
    ->Args({256, 1})
    ->Args({64, 2})
    ->Args({256, 2})
    ->Unit(benchmark::kMillisecond);
BOMS_BENCHMARK_MAIN()
