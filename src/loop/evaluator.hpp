// Online evaluation in the true environment: K episodes of the deterministic
// policy, returns kept one by one, with the transitions they took (the
// budget is counted by the run's session).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "envs/task.hpp"
#include "envs/vec_env.hpp"
#include "nn/fwd.hpp"

namespace boms::rl {
class Policy;  // rl/policy.hpp
}

namespace boms::loop {

struct OnlineResult {
  std::vector<double> returns;
  std::int64_t transitions = 0;
  std::vector<int> successes;   // per episode 0/1, for tasks with a success rule (pen, door); empty otherwise
  double success_rate() const;  // NaN when there is no success rule
};

// Best, median (mean of the middle two for an even count) and worst of the
// true returns of a candidate set: the "spread" of oracle.json and
// `boms policies eval`. InputError for an empty set.
struct Spread {
  double best = 0, median = 0, worst = 0;
};
Spread spread_of(std::vector<double> returns);

class OnlineEvaluator {
 public:
  OnlineEvaluator(const envs::TaskSpec& task, int episodes, std::uint64_t seed);
  // Evaluation number `index` uses its own seeds (reproducible, different per call).
  // The policy acts deterministically (an actor: tanh of the mean; a planner
  // plans with its noise stream, seeded by the evaluation's seed).
  OnlineResult evaluate(std::shared_ptr<rl::Policy> policy, std::uint64_t index);
  OnlineResult evaluate(nn::TanhGaussianActor actor, std::uint64_t index);

 private:
  std::shared_ptr<const envs::Model> model_;
  int episodes_;
  std::uint64_t seed_;
};

}  // namespace boms::loop
