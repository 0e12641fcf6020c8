#include "loop/evaluator.hpp"

#include <algorithm>
#include <limits>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "rl/policy.hpp"

namespace boms::loop {

Spread spread_of(std::vector<double> r) {
  require(!r.empty(), "spread of returns", "at least one return", "none");
  std::sort(r.begin(), r.end());
  const std::size_t n = r.size();
  return {r.back(), n % 2 ? r[n / 2] : 0.5 * (r[n / 2 - 1] + r[n / 2]), r.front()};
}

OnlineEvaluator::OnlineEvaluator(const envs::TaskSpec& task, int episodes, std::uint64_t seed)
    : model_(envs::Model::load(task)), episodes_(episodes), seed_(seed) {}

OnlineResult OnlineEvaluator::evaluate(nn::TanhGaussianActor actor, std::uint64_t index) {
  return evaluate(rl::make_actor_policy(std::move(actor)), index);
}

OnlineResult OnlineEvaluator::evaluate(std::shared_ptr<rl::Policy> policy, std::uint64_t index) {
  const std::uint64_t seed = core::Rng(seed_).derive(core::streams::evaluation, index).seed();
  auto st = envs::run_episodes(model_, rl::batch_policy(std::move(policy), true, seed), episodes_, seed);
  OnlineResult r;
  r.returns = st.returns;
  for (int l : st.lengths) r.transitions += l;
  if (model_->spec().hooks) r.successes.assign(st.successes.begin(), st.successes.end());
  return r;
}

double OnlineResult::success_rate() const {
  if (successes.empty()) return std::numeric_limits<double>::quiet_NaN();
  double n = 0;
  for (int s : successes) n += s;
  return n / successes.size();
}

}  // namespace boms::loop
