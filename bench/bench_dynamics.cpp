// Ensemble training throughput (samples per second: one Adam step on a batch
// of 256 for all 7 members), MOPO-style model step on 50,000 states, and one
// distance row for N = 150 candidates on 1000 states. The PyTorch-Python
// reference of the ensemble step is bench/ensemble_reference.py.
#include <benchmark/benchmark.h>

#include "bench_device.hpp"
#include "distance/model_distance.hpp"
#include "dynamics/probabilistic_ensemble.hpp"
#include "nn/device_tensor.hpp"
#include "nn/threads.hpp"
#include "rl/mopo.hpp"
#include "rl/rambo.hpp"

using namespace boms;

static void BM_EnsembleTrainStep(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(0)));
  dynamics::EnsembleConfig cfg;  // 7 members, 4 x 200 swish (the spec)
  const int od = 17, ad = 6, b = 256;
  dynamics::ProbabilisticEnsemble m(od, ad, cfg);
  auto g = nn::make_generator(1);
  m->reset(g);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  auto x = nn::to_device(torch::randn({cfg.members, b, od + ad}, g));
  auto y = nn::to_device(torch::randn({cfg.members, b, od + 1}, g));
  for (auto _ : state) {
    auto [mean, logvar] = m->forward(x);
    auto loss = (((mean - y).pow(2) * (-logvar).exp()).mean(torch::IntArrayRef{1, 2}) +
                 logvar.mean(torch::IntArrayRef{1, 2}))
                    .sum() +
                0.01 * (m->max_logvar.sum() - m->min_logvar.sum()) + m->decay_loss();
    opt.zero_grad();
    loss.backward();
    opt.step();
    if (!nn::device().is_cpu()) (void)nn::scalar(loss);  // a GPU runs ahead: wait for the step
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
  auto states = nn::to_device(torch::randn({s, od}, g));
  nn::TanhGaussianActor pi(od, ad, std::vector<int>{256, 256});
  pi->reset(g);
  auto actions = distance::actor_actions(pi, 3);
  distance::DistanceConfig dc;
  for (auto _ : state) benchmark::DoNotOptimize(distance::distance_row(stacked, 0, states, actions, dc, 1));
  // Forward FLOPs: N models x 7 members x 1000 states x 2 x MACs per member.
  double macs = (od + ad) * 200.0 + 3 * 200.0 * 200.0 + 200.0 * 2 * (od + 1);
  state.counters["GFLOP/s"] = benchmark::Counter(
      2.0 * macs * cfg.members * s * (n + 1) * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceRow)->Args({150, 1})->Args({150, 2})->Unit(benchmark::kMillisecond);

// Peak single-precision matmul of this machine (the ceiling for the figures above).
static void BM_Sgemm(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(1)));
  const int n = static_cast<int>(state.range(0));
  auto a = nn::to_device(torch::randn({n, n})), b = nn::to_device(torch::randn({n, n}));
  for (auto _ : state) {
    auto c = torch::mm(a, b);
    if (!nn::device().is_cpu()) (void)nn::scalar(c[0][0]);
    benchmark::DoNotOptimize(c);
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * n * n * n * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sgemm)->Args({256, 1})->Args({1024, 1})->Args({1024, 2})->Unit(benchmark::kMillisecond);
// MOPO policy training, updates per second including its model rollouts
// (amortized): hopper dims, a 7 x 3 x 200 ensemble, 50,000 dataset states.
// Args: SAC width, rollout_freq, rollout_batch, threads; (128, 250, 10000) is
// the `small` profile, (256, 1000, 50000) the paper's. RAMBO (arg 4 = 1) adds
// its adversarial phases (1000 model steps every 1000 updates).
static void BM_OfflinePolicyTraining(benchmark::State& state) {
  nn::set_threads(static_cast<int>(state.range(3)));
  const int od = 11, ad = 3, n = 50000, updates = 1000;
  auto g = nn::make_generator(5);
  data::Dataset d;
  d.obs_dim = od;
  d.act_dim = ad;
  auto rnd = [&](int w) {
    auto t = torch::randn({n, w}, g).contiguous();
    return std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  };
  d.observations = rnd(od);
  d.next_observations = rnd(od);
  d.actions = rnd(ad);
  for (auto& a : d.actions) a = std::tanh(a);
  d.rewards = rnd(1);
  d.terminals.assign(n, 0);
  d.timeouts.assign(n, 0);
  for (auto& o : d.observations) o = 0.1f * o;  // healthy hopper-like states: z near 1.25 below
  for (int i = 0; i < n; ++i) d.observations[i * od] += 1.25f;
  dynamics::EnsembleConfig ec;
  ec.hidden = {200, 200, 200};
  ec.weight_decay = {2.5e-5, 5e-5, 7.5e-5, 1e-4};
  dynamics::ProbabilisticEnsemble model(od, ad, ec);
  model->reset(g);
  rl::MopoConfig mc;
  mc.sac.hidden = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))};
  mc.epochs = 1;
  mc.steps_per_epoch = updates;
  mc.rollout_freq = static_cast<int>(state.range(1));
  mc.rollout_batch = static_cast<int>(state.range(2));
  mc.rollout_length = 5;
  mc.penalty_coef = 1.0;
  const bool rambo = state.range(4) != 0;
  for (auto _ : state) {
    if (rambo) {
      rl::RamboConfig rc;
      rc.policy = mc;
      rc.policy.real_ratio = 0.5;
      rc.bc_epochs = 0;
      rc.adv_weight = 3e-4;
      rl::Rambo r(envs::task_spec("hopper"), d, model, rc, 1);
      r.train();
      r.adversarial_phase();  // the phase that falls on update 1000
    } else {
      rl::Mopo m(envs::task_spec("hopper"), d, model, mc, 1);
      m.train();
    }
  }
  state.SetItemsProcessed(state.iterations() * updates);  // policy updates
}
BENCHMARK(BM_OfflinePolicyTraining)
    ->ArgNames({"width", "rollout_freq", "rollout_batch", "threads", "rambo"})
    ->Args({128, 250, 10000, 1, 0})
    ->Args({256, 1000, 50000, 1, 0})
    ->Args({256, 1000, 50000, 2, 0})
    ->Args({256, 1000, 50000, 1, 1})
    ->Iterations(2)
    ->Unit(benchmark::kSecond);

BOMS_BENCHMARK_MAIN()
