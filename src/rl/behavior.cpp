#include "rl/behavior.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "envs/env.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "rl/online_sac.hpp"

namespace boms::rl {

BehaviorChoice choose_behavior_checkpoints(const std::vector<EvalPoint>& curve, const std::string& where) {
  require(curve.size() >= 2, where, "a learning curve with at least two evaluations",
          std::to_string(curve.size()) + " evaluations");
  std::size_t best = 0;
  for (std::size_t k = 1; k < curve.size(); ++k)
    if (curve[k].mean_return >= curve[best].mean_return) best = k;
  require(best > 0, where, "a run whose best evaluation is not its first", "the first evaluation is the best");
  double target = curve[best].mean_return / 3.0;
  std::size_t med = 0;
  for (std::size_t k = 0; k < best; ++k)
    if (std::abs(curve[k].mean_return - target) < std::abs(curve[med].mean_return - target)) med = k;
  return {curve[best], curve[med]};
}

namespace {
int meta_int(const std::string& v, const std::string& where) {
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < 1 || x > 1000000)
    throw InputError(where, "a positive integer", "'" + v + "'");
  return x;
}
}  // namespace

nn::TanhGaussianActor load_actor_file(const std::string& path, int od, int ad) {
  auto meta = nn::read_metadata(path);
  if (meta.count("obs_dim") && meta_int(meta["obs_dim"], path + ": metadata obs_dim") != od)
    throw InputError(path, "an actor for observations of width " + std::to_string(od), "width " + meta["obs_dim"]);
  if (meta.count("act_dim") && meta_int(meta["act_dim"], path + ": metadata act_dim") != ad)
    throw InputError(path, "an actor for actions of width " + std::to_string(ad), "width " + meta["act_dim"]);
  std::vector<int> hidden{256, 256};
  if (meta.count("hidden")) {
    hidden.clear();
    std::stringstream ss(meta["hidden"]);
    std::string x;
    while (std::getline(ss, x, ',')) hidden.push_back(meta_int(x, path + ": metadata hidden"));
    if (hidden.empty() || hidden.size() > 64)
      throw InputError(path + ": metadata hidden", "1 to 64 layer widths", "'" + meta["hidden"] + "'");
  }
  nn::TanhGaussianActor a(od, ad, hidden);
  nn::load_module(*a, path);
  return a;
}

nn::TanhGaussianActor load_behavior_actor(const std::string& task, const std::string& kind) {
  const auto& spec = envs::task_spec(task);
  require(kind == "medium" || kind == "expert", "behavior policy kind", "medium or expert", "'" + kind + "'");
  const std::string asset = "behavior/" + spec.name + "-" + kind + ".pt";
  std::string path;
  try {
    path = envs::asset_path(asset);
  } catch (const IoError&) {  // a task whose behavior policies are not trained yet (pen)
    throw InputError("behavior policy " + spec.name + "-" + kind,
                     "assets/" + asset + " (datasets by protocol are made with it), or a D4RL file passed with --dataset",
                     "no such file: train one with `boms behavior train " + spec.name + "` (assets/behavior/README.md)");
  }
  return load_actor_file(path, spec.obs_dim, spec.act_dim);
}

std::vector<EvalPoint> train_behavior(const std::string& task, const OnlineSacConfig& cfg, std::uint64_t seed,
                                      const std::string& out_dir,
                                      const std::function<void(std::int64_t step, const EvalPoint* eval)>& on_step) {
  OnlineSacTrainer trainer(task, cfg, seed, out_dir);
  return trainer.run(on_step);
}

double actor_max_abs_diff(const std::string& a, const std::string& b, int od, int ad) {
  auto x = load_actor_file(a, od, ad), y = load_actor_file(b, od, ad);
  auto px = x->parameters(), py = y->parameters();
  if (px.size() != py.size()) return std::numeric_limits<double>::infinity();
  double m = 0;
  for (std::size_t k = 0; k < px.size(); ++k) {
    if (!px[k].sizes().equals(py[k].sizes())) return std::numeric_limits<double>::infinity();
    m = std::max(m, (px[k] - py[k]).abs().max().item<double>());
  }
  return m;
}

void reseal_actor_file(const std::string& path) {
  auto meta = nn::read_metadata(path);
  for (const char* k : {"obs_dim", "act_dim"})
    if (!meta.count(k)) throw InputError(path, std::string("an actor file with metadata '") + k + "'", "none");
  auto actor = load_actor_file(path, std::stoi(meta["obs_dim"]), std::stoi(meta["act_dim"]));
  nn::save_module(*actor, path, meta);
}

}  // namespace boms::rl
