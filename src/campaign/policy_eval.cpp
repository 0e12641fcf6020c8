#include "campaign/policy_eval.hpp"

#include <chrono>
#include <cstdio>

#include "core/streams.hpp"
#include "loop/policy_cache.hpp"
#include "nn/layers.hpp"

namespace boms::campaign {

std::vector<PolicyReturn> evaluate_cached_policies(loop::PolicyCache& cache,
                                                   const dynamics::CandidateSet& set,
                                                   loop::OnlineEvaluator& evaluator) {
  std::vector<PolicyReturn> rows;
  for (int i = 0; i < set.size(); ++i) {
    if (!cache.has(i)) continue;
    PolicyReturn r;
    r.candidate = i;
    const auto t0 = std::chrono::steady_clock::now();
    r.returns =
        evaluator
            .evaluate(cache.get_or_train(i), core::evaluation_block::oracle + static_cast<std::uint64_t>(i))
            .returns;
    r.eval_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (double x : r.returns) r.mean += x / r.returns.size();
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string policy_returns_csv(const std::vector<PolicyReturn>& rows, const dynamics::CandidateSet& set) {
  std::string csv = "candidate,seed,epoch,holdout_mse,mean_return,eval_seconds,returns\n";
  for (const auto& r : rows) {
    std::string rs;
    for (double x : r.returns) rs += (rs.empty() ? "" : " ") + std::to_string(x);
    const auto& c = set.candidates[r.candidate];
    char line[256];
    std::snprintf(line, sizeof line, "%d,%d,%d,%.6g,%.2f,%.2f,", r.candidate, c.seed, c.epoch, c.holdout_mse,
                  r.mean, r.eval_seconds);
    csv += line + rs + "\n";
  }
  return csv;
}

}  // namespace boms::campaign
