// `boms data make TASK-KIND` and `boms data info FILE`.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "data/d4rl_hdf5.hpp"
#include "data/paths.hpp"
#include "datagen/datasets.hpp"
#include "envs/task.hpp"

namespace boms::cli {

namespace fs = std::filesystem;

namespace {

struct DataOptions {
  std::string name, file, data_dir, run, task;
  std::int64_t size = 1000000;
  bool force = false, json = false, strict = false;
  bool size_given = false;  // --size on the command line
};

void data_make(const DataOptions& o, std::uint64_t seed) {
  auto n = data::parse_dataset_name(o.name);
  const auto& spec = envs::task_spec(n.task);
  if (n.kind == "medium-replay" && o.size_given)
    throw InputError("data make " + o.name + " --size",
                     "no --size: a medium-replay dataset holds its replay plan's transitions "
                     "(assets/behavior/TASK-replay.json, or --run's buffer)",
                     std::to_string(o.size));
  std::string dir = o.data_dir.empty() ? data::default_data_dir() : o.data_dir;
  fs::create_directories(dir);
  std::string path = datagen::dataset_path(dir, spec.name + "-" + n.kind, o.size, seed);
  if (fs::exists(path) && !o.force) {
    std::printf("%s (cached; --force rebuilds)\n", path.c_str());
    return;
  }
  datagen::DatasetRequest req{spec.name, n.kind, o.size, seed, dir, o.run, o.force};
  auto d = datagen::make_dataset(req);
  data::write_d4rl(path, d);
  auto s = data::summarize(d);
  std::printf("%s: %lld transitions, %d episodes, mean return %.1f (normalized %.1f)\n", path.c_str(),
              (long long)s.transitions, s.episodes, s.mean_return,
              envs::normalized_score(spec, s.mean_return));
}

void data_info(const DataOptions& o) {
  auto d = data::read_d4rl(o.file);
  if (d.size() == 0) throw InputError(o.file, "a dataset with at least one transition", "0 rows");
  if (!o.task.empty()) {
    const auto& spec = envs::task_spec(o.task);
    data::check_dims(d, spec.obs_dim, spec.act_dim, o.file, spec.name);
  }
  auto s = data::summarize(d);
  std::string task = !o.task.empty() ? o.task : d.metadata.count("task") ? d.metadata.at("task") : "";
  std::int64_t timeouts = 0, outside = 0;
  for (auto t : d.timeouts) timeouts += t;
  float amin = 0, amax = 0;
  for (std::size_t i = 0; i < d.actions.size(); ++i) {
    const float a = d.actions[i];
    if (i == 0 || a < amin) amin = a;
    if (i == 0 || a > amax) amax = a;
    outside += !(a >= -1.0f && a <= 1.0f);  // every task's control range, as the policies' tanh output
  }
  const std::int64_t training = d.size() - timeouts;  // qlearning_view drops exactly the timeout rows
  if (outside > 0) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "%lld action entries outside the control range [-1, 1] (actions span [%g, %g])",
                  (long long)outside, amin, amax);
    if (o.strict) throw InputError(o.file + ": actions", "every entry in [-1, 1] (--strict)", msg);
    spdlog::warn("{}: {}", o.file, msg);
  }
  double norm = NAN;  // of complete episodes' returns only: none, no score
  if (!task.empty() && s.episodes > 0) {
    try {
      norm = envs::normalized_score(envs::task_spec(task), s.mean_return);
    } catch (const InputError&) {
    }
  }
  if (o.json) {
    nlohmann::json j = {{"file", o.file},
                        {"transitions", s.transitions},
                        {"obs_dim", d.obs_dim},
                        {"act_dim", d.act_dim},
                        {"episodes", s.episodes},
                        {"terminated_episodes", s.terminated},
                        {"mean_return", s.mean_return},
                        {"std_return", s.std_return},
                        {"min_return", s.min_return},
                        {"max_return", s.max_return},
                        {"mean_length", s.mean_length},
                        {"has_infos", d.has_infos()},
                        {"timeouts", timeouts},
                        {"training_transitions", training},
                        {"actions_outside_range", outside},
                        {"action_min", amin},
                        {"action_max", amax},
                        {"metadata", d.metadata}};
    if (std::isfinite(norm)) j["normalized_score"] = norm;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s\n", o.file.c_str());
  std::printf("  transitions %lld, obs_dim %d, act_dim %d, infos %s\n", (long long)s.transitions, d.obs_dim,
              d.act_dim, d.has_infos() ? "qpos/qvel" : "none");
  std::printf("  episodes %d (%d by termination), mean length %.1f\n", s.episodes, s.terminated,
              s.mean_length);
  std::printf(
      "  timeouts %lld; training view (timeout transitions dropped, as D4RL's qlearning_dataset) %lld "
      "transitions\n",
      (long long)timeouts, (long long)training);
  std::printf("  actions in [%g, %g]%s\n", amin, amax,
              outside ? (", " + std::to_string(outside) + " entries outside [-1, 1]").c_str() : "");
  if (s.episodes > 0)
    std::printf("  return mean %.1f std %.1f min %.1f max %.1f\n", s.mean_return, s.std_return, s.min_return,
                s.max_return);
  else
    std::printf("  returns: none (no complete episode: no row ends in a terminal or a timeout)\n");
  if (std::isfinite(norm))
    std::printf("  %s score (%s) %.1f\n", envs::task_spec(task).score_name, task.c_str(), norm);
  for (const auto& [k, v] : d.metadata) std::printf("  metadata/%s = %s\n", k.c_str(), v.c_str());
}

// Every dataset kind of the task registry, in first-seen order.
std::string kind_list() {
  std::vector<std::string> kinds;
  for (const auto& t : envs::task_names())
    for (const auto& k : envs::task_spec(t).kinds())
      if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  return envs::name_list(kinds);
}

}  // namespace

void register_data(CLI::App& app, const GlobalOptions& g) {
  auto* data = app.add_subcommand("data", "D4RL-style datasets: make by protocol, inspect");
  data->require_subcommand(1);
  auto o = std::make_shared<DataOptions>();
  auto* make = data->add_subcommand("make", "Make TASK-KIND (kinds: " + kind_list() +
                                                "; tasks: " + envs::name_list(envs::task_names()) + ")");
  make->add_option("name", o->name, "e.g. hopper-medium")->required();
  auto* size = make->add_option("--size", o->size,
                                "Transitions (medium-expert: per part; medium-replay: refused, "
                                "its replay plan decides)")
                   ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 40))
                   ->capture_default_str();
  make->add_option("--data-dir", o->data_dir, "Cache directory (default " + data::default_data_dir() + ")");
  make->add_option("--run", o->run,
                   "medium-replay from this behavior run's own replay buffer (default: the committed replay "
                   "plan, assets/behavior/TASK-replay.json)");
  make->add_flag("--force", o->force, "Rebuild even if cached");
  make->callback([o, size, &g] {
    o->size_given = size->count() > 0;
    data_make(*o, g.seed);
  });
  auto* info =
      data->add_subcommand("info", "Sizes, episodes, return statistics and normalized score of a file");
  info->add_option("file", o->file, "A D4RL-format .hdf5 file")->required();
  info->add_option("--task", o->task,
                   "Check the file's dims against this task (" + envs::name_list(envs::task_names()) + ")");
  info->add_flag("--json", o->json, "Print JSON");
  info->add_flag("--strict", o->strict,
                 "Refuse actions outside the control range [-1, 1] (default: a warning)");
  info->callback([o] { data_info(*o); });
}

}  // namespace boms::cli
