// One BOMS iteration (tell + posterior + acquisition) at N = 150 candidates,
// with t points already observed. Two paths:
//   Fixed:  fixed lengthscale, fixed noise: the factor is extended in O(t^2 + tN).
//   Paper:  the `paper` preset (median lengthscale re-computed every tell,
//           which refactors in O(t^3 + t^2 N)).
//   Tuned:  the `tuned` preset (fitted lengthscale: a Nelder-Mead MAP fit with
//           5 starts on every tell; score covariate), and without the covariate.
#include <benchmark/benchmark.h>

#include "select/presets.hpp"
#include "select/synthetic.hpp"

using namespace boms;
using namespace boms::select;

namespace {

void iteration(benchmark::State& state, BomsConfig cfg) {
  const int n = 150, t = static_cast<int>(state.range(0));
  core::Rng rng(1);
  SyntheticProblem p = SyntheticProblem::make(n, 2, 300.0, rng);
  for (auto _ : state) {
    state.PauseTiming();
    BomsSelector sel(n, cfg, core::Rng(2), std::nullopt);
    if (cfg.score_prior > 0) sel.set_scores(p.true_return);  // tuned's covariate; any scores time the same
    core::Rng er(3);
    for (int k = 0; k < t - 1; ++k) {  // t - 1 earlier iterations, not timed
      int c = sel.ask();
      Eigen::VectorXd row = p.distances.row(c).transpose();
      sel.tell(c, p.evaluate(c, 5, er), sel.needs_row(c) ? &row : nullptr);
    }
    int c = sel.ask();
    Eigen::VectorXd row = p.distances.row(c).transpose();
    Evaluation e = p.evaluate(c, 5, er);
    state.ResumeTiming();
    sel.tell(c, e, sel.needs_row(c) ? &row : nullptr);  // the t-th tell
    benchmark::DoNotOptimize(sel.ask());                // posterior + acquisition
  }
}

void BM_BomsIterationFixed(benchmark::State& s) {
  BomsConfig cfg = preset("paper");
  cfg.lengthscale_mode = LengthscaleMode::fixed;
  cfg.lengthscale = 0.3;
  iteration(s, cfg);
}
void BM_BomsIterationPaper(benchmark::State& s) { iteration(s, preset("paper")); }
void BM_BomsIterationTuned(benchmark::State& s) { iteration(s, preset("tuned")); }
void BM_BomsIterationTunedNoCovariate(benchmark::State& s) {
  BomsConfig cfg = preset("tuned");
  cfg.score_prior = 0;  // the tuned preset of boms 0.2 (preset generation 1)
  iteration(s, cfg);
}

}  // namespace

BENCHMARK(BM_BomsIterationFixed)->DenseRange(1, 20, 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BomsIterationPaper)->DenseRange(1, 20, 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BomsIterationTuned)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BomsIterationTunedNoCovariate)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
