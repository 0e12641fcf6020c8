#include "datagen/behavior.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "envs/env.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "rl/actor_file.hpp"
#include "rl/online_sac.hpp"

namespace boms::datagen {

BehaviorChoice choose_behavior_checkpoints(const std::vector<EvalPoint>& curve, const std::string& where) {
  require(curve.size() >= 2, where, "a learning curve with at least two evaluations",
          std::to_string(curve.size()) + " evaluations");
  std::size_t best = 0;
  for (std::size_t k = 1; k < curve.size(); ++k)
    if (curve[k].mean_return >= curve[best].mean_return) best = k;
  require(best > 0, where, "a run whose best evaluation is not its first",
          "the first evaluation is the best");
  double target = curve[best].mean_return / 3.0;
  std::size_t med = 0;
  for (std::size_t k = 0; k < best; ++k)
    if (std::abs(curve[k].mean_return - target) < std::abs(curve[med].mean_return - target)) med = k;
  return {curve[best], curve[med]};
}

nn::TanhGaussianActor load_behavior_actor(const envs::TaskSpec& task, const std::string& kind) {
  const auto& spec = task;
  require(kind == "medium" || kind == "expert", "behavior policy kind", "medium or expert", "'" + kind + "'");
  const std::string asset = "behavior/" + spec.name + "-" + kind + ".pt";
  std::string path;
  try {
    path = envs::asset_path(asset);
  } catch (const IoError&) {  // a task whose behavior policies are not trained yet (pen)
    throw InputError(
        "behavior policy " + spec.name + "-" + kind,
        "assets/" + asset + " (datasets by protocol are made with it), or a D4RL file passed with --dataset",
        "no such file: train one with `boms behavior train " + spec.name + "` (assets/behavior/README.md)");
  }
  return rl::load_actor_file(path, spec.obs_dim, spec.act_dim);
}

std::vector<EvalPoint> train_behavior(
    const envs::TaskSpec& task, const rl::OnlineSacConfig& cfg, std::uint64_t seed,
    const std::string& out_dir,
    const std::function<void(std::int64_t step, const EvalPoint* eval)>& on_step) {
  rl::OnlineSacTrainer trainer(task, cfg, seed, out_dir);
  return trainer.run(on_step);
}

}  // namespace boms::datagen
