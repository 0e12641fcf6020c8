// P SAC learners trained as one StackedSac against P single learners, in the
// same run, on hopper's sizes (obs 11, act 3, batch 256, twin critics).
//
//   BM_Single/W            one Sac, one core: the per-core rate of separate learners
//   BM_Stacked/P/W         one StackedSac of P learners, one core
//   BM_Processes/P/W       P separate single-learner processes started together on
//                          all cores (what running P `mopo train` jobs gives)
//   BM_StackedProcesses/P/W  one StackedSac of P/cores learners per core, one process each
//
// policy_updates_per_s counts one update of one policy; per_core divides by the
// cores the variant used. The goal (issue "Candidate policies that mean
// something"): stacked >= 3x per core at width 64 and >= 1.5x at 256.
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "bench_device.hpp"
#include "nn/device_tensor.hpp"
#include "nn/threads.hpp"
#include "rl/stacked_sac.hpp"

using namespace boms;

namespace {
constexpr int kOd = 11, kAd = 3, kRows = 10000, kBatch = 256;

rl::ReplayBuffer make_buffer() {
  rl::ReplayBuffer buf(kRows, kOd, kAd);
  auto g = nn::make_generator(2);
  buf.add_batch({torch::randn({kRows, kOd}, g), torch::rand({kRows, kAd}, g) * 2 - 1,
                 torch::randn({kRows, 1}, g), torch::randn({kRows, kOd}, g), torch::zeros({kRows, 1})});
  return buf;
}

rl::SacConfig config(int width) {
  rl::SacConfig c;
  c.hidden = {width, width};
  c.batch_size = kBatch;
  return c;
}

std::vector<std::uint64_t> seeds(int p) {
  std::vector<std::uint64_t> s(p);
  for (int i = 0; i < p; ++i) s[i] = 100 + i;
  return s;
}

void stacked_updates(rl::StackedSac& sac, const rl::ReplayBuffer& buf, int updates) {
  std::vector<rl::Batch> bs(sac.size());
  for (int u = 0; u < updates; ++u) {
    for (int p = 0; p < sac.size(); ++p) bs[p] = buf.sample(kBatch, sac.generator(p));
    benchmark::DoNotOptimize(sac.update(rl::stack_batches(bs)));
  }
}

int cores() { return std::max(1u, std::thread::hardware_concurrency()); }

// Runs `work(child)` in `children` forked processes at once; returns the wall seconds until all exit.
template <class F>
double in_processes(int children, F work) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<pid_t> pids;
  for (int c = 0; c < children; ++c) {
    pid_t pid = fork();
    if (pid == 0) {
      nn::set_threads(1);
      work(c);
      _exit(0);
    }
    pids.push_back(pid);
  }
  for (pid_t pid : pids) waitpid(pid, nullptr, 0);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

static void BM_Single(benchmark::State& state) {
  nn::set_threads(1);
  auto buf = make_buffer();
  rl::Sac sac(kOd, kAd, config(static_cast<int>(state.range(0))), 1);
  for (int i = 0; i < 10; ++i) sac.update(buf.sample(kBatch, sac.generator()));
  for (auto _ : state) benchmark::DoNotOptimize(sac.update(buf.sample(kBatch, sac.generator())));
  state.counters["policy_updates_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["per_core"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

static void BM_Stacked(benchmark::State& state) {
  nn::set_threads(1);
  const int P = static_cast<int>(state.range(0)), width = static_cast<int>(state.range(1));
  auto buf = make_buffer();
  rl::StackedSac sac(kOd, kAd, config(width), seeds(P));
  stacked_updates(sac, buf, 5);
  for (auto _ : state) stacked_updates(sac, buf, 1);
  const double n = double(state.iterations()) * P;
  state.counters["policy_updates_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["per_core"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
}

static void BM_Processes(benchmark::State& state) {
  const int P = static_cast<int>(state.range(0)), width = static_cast<int>(state.range(1)), U = 200;
  auto buf = make_buffer();
  double updates = 0;
  for (auto _ : state) {
    const double secs = in_processes(P, [&](int c) {
      rl::Sac sac(kOd, kAd, config(width), 100 + c);
      for (int u = 0; u < U; ++u) sac.update(buf.sample(kBatch, sac.generator()));
    });
    state.SetIterationTime(secs);
    updates += double(P) * U;
  }
  const int used = std::min(P, cores());
  state.counters["policy_updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["per_core"] = benchmark::Counter(updates / used, benchmark::Counter::kIsRate);
}

static void BM_StackedProcesses(benchmark::State& state) {
  const int P = static_cast<int>(state.range(0)), width = static_cast<int>(state.range(1)), U = 200;
  const int procs = std::min(P, cores());
  auto buf = make_buffer();
  double updates = 0;
  for (auto _ : state) {
    const double secs = in_processes(procs, [&](int c) {
      const int mine = P / procs + (c < P % procs ? 1 : 0);
      rl::StackedSac sac(kOd, kAd, config(width), seeds(mine));
      stacked_updates(sac, buf, U);
    });
    state.SetIterationTime(secs);
    updates += double(P) * U;
  }
  state.counters["policy_updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["per_core"] = benchmark::Counter(updates / procs, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_Single)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stacked)->ArgsProduct({{1, 4, 10, 30}, {64, 128, 256}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Processes)
    ->ArgsProduct({{4, 10, 30}, {64, 128, 256}})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StackedProcesses)
    ->ArgsProduct({{4, 10, 30}, {64, 128, 256}})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BOMS_BENCHMARK_MAIN()
