#include "loop/oracle.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/files.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/dataset.hpp"
#include "distance/model_distance.hpp"
#include "loop/baselines.hpp"
#include "select/hyperparameters.hpp"
#include "select/selector.hpp"

namespace boms::loop {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct OracleFile {
  std::string path;
  json j = json::object();
  void save() const { core::write_file_atomic(path, j.dump(1) + "\n"); }
};

void evaluate_all(RunContext& c, OracleFile& f) {
  std::vector<int> need;
  for (int i = 0; i < c.n(); ++i)
    if (!f.j["returns"].contains(c.set.candidates[i].hash) && !c.cache->has(i)) need.push_back(i);
  train_in_batches(*c.cache, need, c.profile.policy_batch);
  core::Progress po("oracle: every candidate online", c.n(), "candidates");
  for (int i = 0; i < c.n(); ++i) {
    const std::string& key = c.set.candidates[i].hash;
    if (!f.j["returns"].contains(key)) {
      auto res = c.evaluator->evaluate(c.cache->get_or_train(i),
                                       core::evaluation_block::oracle + static_cast<std::uint64_t>(i));
      double m = 0;
      for (double r : res.returns) m += r / res.returns.size();
      f.j["returns"][key] = {{"candidate", i}, {"returns", res.returns}, {"mean", m}};
      f.save();
    }
    po.set(i + 1);
  }
  po.finish();
}

Eigen::MatrixXd matrix_of(const json& rows, int n) {
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d(i, j) = rows[i][j].get<double>();
  return d;
}

// Both full matrices, and the kernel's smallest eigenvalue at the median
// lengthscale the selector would use with every candidate a point (and 0.5x, 2x).
void matrices_and_psd(RunContext& c, OracleFile& f) {
  const int N = c.n();
  for (const char* kind : {"paper", "rms"}) {
    const std::string key = std::string("matrix_") + kind;
    if (!f.j.contains(key)) {
      const auto k =
          std::string(kind) == "paper" ? distance::DistanceKind::paper : distance::DistanceKind::rms;
      std::vector<std::vector<double>> m;
      for (int i = 0; i < N; ++i) {
        const std::uint64_t dseed =
            core::Rng(c.options.seed).derive(core::streams::oracle_distance, i).seed();
        Eigen::VectorXd r = c.rows->row(i, c.cache->get_or_train(i), dseed, k);
        m.emplace_back(r.data(), r.data() + r.size());
      }
      f.j[key] = m;
      f.save();
    }
    Eigen::MatrixXd D = matrix_of(f.j[key], N);
    std::vector<int> all(N);
    for (int i = 0; i < N; ++i) all[i] = i;
    const double med = select::median_distance(D, all);
    json e = {{"median_distance", med}, {"asymmetry_max", (D - D.transpose()).cwiseAbs().maxCoeff()}};
    for (double x : {0.5, 1.0, 2.0})
      e[std::to_string(x).substr(0, 3) + "x_median"] = distance::min_kernel_eigenvalue(D, x * med);
    f.j[std::string("min_kernel_eigenvalue_") + kind] = e;
  }
}

// Random with T evaluations, each the oracle's K episodes of the candidate it
// picks (so its observed means are the oracle's): the exact expectation of its
// recommendation's true return over all its draws (select::random_expected_best).
json random_baseline(const RunContext& c, const std::vector<double>& means) {
  const int T = std::min(c.T, c.n());
  return {{"T", T}, {"exact", true}, {"mean_return", select::random_expected_best(means, T)}};
}

void write_csv(const RunContext& c, const std::vector<double>& means, const json& fqe) {
  std::ostringstream csv;
  csv << "candidate,seed,epoch,holdout_mse,fqe,mean_return\n";
  for (int i = 0; i < c.n(); ++i) {
    const auto& cd = c.set.candidates[i];
    csv << i << "," << cd.seed << "," << cd.epoch << "," << cd.holdout_mse << ","
        << (fqe.contains(cd.hash) ? std::to_string(fqe[cd.hash].get<double>()) : std::string("")) << ","
        << means[i] << "\n";
  }
  core::write_file_atomic(c.dir + "/oracle.csv", csv.str());
}

}  // namespace

json run_oracle(RunContext& c, const json& fqe) {
  OracleFile f{c.dir + "/oracle.json"};
  if (fs::exists(f.path)) std::ifstream(f.path) >> f.j;
  evaluate_all(c, f);
  matrices_and_psd(c, f);
  std::vector<double> means(c.n());
  for (int i = 0; i < c.n(); ++i) means[i] = f.j["returns"][c.set.candidates[i].hash]["mean"].get<double>();
  const Spread sp = spread_of(means);
  f.j["spread"] = {{"best", sp.best},
                   {"median", sp.median},
                   {"worst", sp.worst},
                   {"dataset_mean_episode_return", data::summarize(c.raw).mean_return}};
  f.j["random"] = random_baseline(c, means);
  f.save();
  write_csv(c, means, fqe);
  return f.j;
}

}  // namespace boms::loop
