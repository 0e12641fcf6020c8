#include "loop/baselines.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/files.hpp"
#include "core/progress.hpp"
#include "core/streams.hpp"
#include "rl/fqe.hpp"
#include "select/selector.hpp"

namespace boms::loop {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

// FQE of every candidate's policy, cached in fqe.json (one write per value).
Eigen::VectorXd fqe_scores(RunContext& c, json& fqe) {
  const std::string path = c.dir + "/fqe.json";
  std::vector<int> need;  // candidates whose policy FQE still needs
  for (int i = 0; i < c.n(); ++i)
    if (!fqe.contains(c.set.candidates[i].hash) && !c.cache->has(i)) need.push_back(i);
  train_in_batches(*c.cache, need, c.profile.policy_batch);
  Eigen::VectorXd scores(c.n());
  core::Progress pb("OPE (FQE) over candidates", c.n(), "candidates");
  for (int i = 0; i < c.n(); ++i) {
    const std::string& key = c.set.candidates[i].hash;
    if (!fqe.contains(key)) {
      fqe[key] = rl::fqe_estimate(c.q, c.cache->get_or_train(i), c.profile.fqe, c.options.seed,
                                  c.profile.planner.fqe_rows)
                     .estimate;
      core::write_file_atomic(path, fqe.dump(2) + "\n");  // each estimate kept as it lands
    }
    scores[i] = fqe[key].get<double>();
    pb.set(i + 1);
  }
  pb.finish();
  return scores;
}

}  // namespace

json read_fqe(const RunContext& c) {
  json fqe = json::object();
  const std::string path = c.dir + "/fqe.json";
  if (fs::exists(path)) std::ifstream(path) >> fqe;
  return fqe;
}

void train_in_batches(PolicyCache& cache, const std::vector<int>& need, int batch) {
  if (batch <= 1 || need.size() < 2) return;
  core::Progress pp("MOPO policies, " + std::to_string(batch) + " at a time", static_cast<int>(need.size()),
                    "policies");
  for (std::size_t k = 0; k < need.size(); k += batch) {
    std::vector<int> chunk(need.begin() + k, need.begin() + std::min(need.size(), k + batch));
    cache.train_batch_unless_claimed(chunk);
    pp.set(static_cast<int>(std::min(need.size(), k + batch)));
  }
  pp.finish();
}

BaselinePicks run_baselines(RunContext& c) {
  auto t0 = std::chrono::steady_clock::now();
  BaselinePicks b;
  const std::vector<double> neg_mse = c.set.validation_scores();
  b.validation =
      select::ScoreRankedSelector("Validation", Eigen::Map<const Eigen::VectorXd>(neg_mse.data(), c.n()))
          .recommend()
          .candidate;
  // Evaluation blocks of their own (core/streams.hpp), apart from the loop's t = 1, 2, ...
  const OnlineResult v =
      c.evaluator->evaluate(c.cache->get_or_train(b.validation), core::evaluation_block::validation);
  b.validation_return = mean_of(v.returns);
  b.validation_success = v.success_rate();
  b.fqe = read_fqe(c);
  b.ope = select::ScoreRankedSelector("OPE", fqe_scores(c, b.fqe)).recommend().candidate;
  const OnlineResult o = c.evaluator->evaluate(c.cache->get_or_train(b.ope), core::evaluation_block::ope);
  b.ope_return = mean_of(o.returns);
  b.ope_success = o.success_rate();
  c.report.seconds_baselines += core::seconds_since(t0);
  return b;
}

}  // namespace boms::loop
