// `boms data make TASK-KIND` and `boms data info FILE`.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "data/d4rl_hdf5.hpp"
#include "data/paths.hpp"
#include "envs/task.hpp"
#include "nn/serialize.hpp"
#include "nn/threads.hpp"
#include "rl/behavior.hpp"
#include "rl/collect.hpp"
#include "rl/policy.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::cli {

namespace fs = std::filesystem;

namespace {

struct DataOptions {
  std::string name, file, data_dir, run;
  std::int64_t size = 1000000;
  bool force = false, json = false;
};

std::string dataset_path(const std::string& dir, const std::string& name, std::int64_t size) {
  std::string suffix = size == 1000000 ? "" : "-" + std::to_string(size);
  return dir + "/" + name + suffix + ".hdf5";
}

data::Dataset collect_with(const std::string& task, const std::string& kind, std::int64_t size, std::uint64_t seed) {
  envs::BatchPolicy policy;
  if (kind == "random") {
    policy = envs::random_policy(seed ^ 0xabcdefULL);
  } else {
    auto gen = std::make_shared<torch::Generator>(nn::make_generator(seed ^ 0x1234ULL));
    policy = rl::actor_policy(rl::load_behavior_actor(task, kind), false, gen);  // stochastic, as D4RL
  }
  core::Progress progress("data " + task + "-" + kind, size, "transitions");
  auto d = rl::collect_dataset(task, policy, size, seed, 10, [&](std::int64_t n) { progress.set(n); });
  progress.finish();
  return d;
}

// Episode boundaries of a sequential single-env buffer: where next_obs[i] != obs[i+1].
data::Dataset from_replay(const rl::ReplayBuffer& buf, std::int64_t rows, const std::string& task) {
  auto b = buf.all();
  rows = std::min<std::int64_t>(rows, b.obs.size(0));
  data::Dataset d;
  d.obs_dim = buf.obs_dim();
  d.act_dim = buf.act_dim();
  auto obs = b.obs.narrow(0, 0, rows).contiguous(), nobs = b.next_obs.narrow(0, 0, rows).contiguous();
  auto act = b.act.narrow(0, 0, rows).contiguous(), rew = b.rew.narrow(0, 0, rows).contiguous();
  auto done = b.done.narrow(0, 0, rows).contiguous();
  d.observations.assign(obs.data_ptr<float>(), obs.data_ptr<float>() + obs.numel());
  d.next_observations.assign(nobs.data_ptr<float>(), nobs.data_ptr<float>() + nobs.numel());
  d.actions.assign(act.data_ptr<float>(), act.data_ptr<float>() + act.numel());
  d.rewards.assign(rew.data_ptr<float>(), rew.data_ptr<float>() + rew.numel());
  d.terminals.resize(rows);
  d.timeouts.resize(rows);
  for (std::int64_t i = 0; i < rows; ++i) {
    d.terminals[i] = done.data_ptr<float>()[i] > 0.5f;
    bool boundary = true;
    if (i + 1 < rows) {
      boundary = false;
      for (int k = 0; k < d.obs_dim; ++k)
        if (nobs.data_ptr<float>()[i * d.obs_dim + k] != obs.data_ptr<float>()[(i + 1) * d.obs_dim + k]) boundary = true;
    }
    d.timeouts[i] = boundary && !d.terminals[i];
  }
  d.metadata["task"] = task;
  return d;
}

data::Dataset make_dataset(const DataOptions& o, const data::DatasetName& n, const std::string& dir);

data::Dataset load_or_make(const DataOptions& o, const std::string& task, const std::string& kind,
                           const std::string& dir) {
  std::string path = dataset_path(dir, task + "-" + kind, o.size);
  if (!o.force && fs::exists(path)) return data::read_d4rl(path);
  auto d = make_dataset(o, {task, kind}, dir);
  data::write_d4rl(path, d);
  return d;
}

data::Dataset make_dataset(const DataOptions& o, const data::DatasetName& n, const std::string& dir) {
  const auto& spec = envs::task_spec(n.task);
  std::uint64_t seed = core::Rng(globals().seed).derive("data-" + n.kind).seed();
  data::Dataset d;
  if (n.kind == "random" || n.kind == "medium" || n.kind == "expert") {
    d = collect_with(spec.name, n.kind, o.size, seed);
  } else if (n.kind == "medium-expert") {
    d = load_or_make(o, spec.name, "medium", dir);
    d.append(load_or_make(o, spec.name, "expert", dir));
  } else {  // medium-replay: the behavior run's replay buffer up to the medium checkpoint
    std::string run = o.run.empty() ? "runs/behavior-" + spec.name : o.run;
    std::string info = envs::asset_path("behavior/" + spec.name + ".json");
    nlohmann::json j;
    std::ifstream(info) >> j;
    std::int64_t medium_step = j.at("medium").at("step").get<std::int64_t>();
    std::string buf_path = run + "/checkpoint/buffer.pt";
    if (!fs::exists(buf_path))
      throw IoError(buf_path, "the replay buffer of the behavior run (medium-replay is rebuilt from it)",
                    "no such file; re-run: boms --seed 0 --threads 1 behavior train " + spec.name +
                        " --config configs/behavior.toml --steps " + std::to_string(medium_step) + " --out " + run);
    auto t = nn::load_tensors(buf_path);
    rl::ReplayBuffer full(std::max<std::int64_t>(t.at("obs").size(0), 1), spec.obs_dim, spec.act_dim);
    full.load(buf_path);
    d = from_replay(full, medium_step, spec.name);
  }
  d.metadata["task"] = spec.name;
  d.metadata["kind"] = n.kind;
  d.metadata["generator"] = "boms data make " + spec.name + "-" + n.kind;
  return d;
}

void data_make(const DataOptions& o) {
  nn::set_threads(globals().threads);
  auto n = data::parse_dataset_name(o.name);
  const auto& spec = envs::task_spec(n.task);
  std::string dir = o.data_dir.empty() ? data::default_data_dir() : o.data_dir;
  fs::create_directories(dir);
  std::string path = dataset_path(dir, spec.name + "-" + n.kind, o.size);
  if (fs::exists(path) && !o.force) {
    std::printf("%s (cached; --force rebuilds)\n", path.c_str());
    return;
  }
  auto d = make_dataset(o, {spec.name, n.kind}, dir);
  data::write_d4rl(path, d);
  auto s = data::summarize(d);
  std::printf("%s: %lld transitions, %d episodes, mean return %.1f (normalized %.1f)\n", path.c_str(),
              (long long)s.transitions, s.episodes, s.mean_return, envs::normalized_score(spec.id, s.mean_return));
}

void data_info(const DataOptions& o) {
  auto d = data::read_d4rl(o.file);
  auto s = data::summarize(d);
  std::string task = d.metadata.count("task") ? d.metadata.at("task") : "";
  double norm = NAN;
  if (!task.empty()) {
    try {
      norm = envs::normalized_score(envs::task_spec(task).id, s.mean_return);
    } catch (const InputError&) {
    }
  }
  if (o.json) {
    nlohmann::json j = {{"file", o.file}, {"transitions", s.transitions}, {"obs_dim", d.obs_dim},
                        {"act_dim", d.act_dim}, {"episodes", s.episodes}, {"terminated_episodes", s.terminated},
                        {"mean_return", s.mean_return}, {"std_return", s.std_return}, {"min_return", s.min_return},
                        {"max_return", s.max_return}, {"mean_length", s.mean_length}, {"has_infos", d.has_infos()},
                        {"metadata", d.metadata}};
    if (std::isfinite(norm)) j["normalized_score"] = norm;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s\n", o.file.c_str());
  std::printf("  transitions %lld, obs_dim %d, act_dim %d, infos %s\n", (long long)s.transitions, d.obs_dim, d.act_dim,
              d.has_infos() ? "qpos/qvel" : "none");
  std::printf("  episodes %d (%d by termination), mean length %.1f\n", s.episodes, s.terminated, s.mean_length);
  std::printf("  return mean %.1f std %.1f min %.1f max %.1f\n", s.mean_return, s.std_return, s.min_return,
              s.max_return);
  if (std::isfinite(norm)) std::printf("  D4RL normalized score (%s) %.1f\n", task.c_str(), norm);
  for (const auto& [k, v] : d.metadata) std::printf("  metadata/%s = %s\n", k.c_str(), v.c_str());
}

}  // namespace

void register_data(CLI::App& app) {
  auto* data = app.add_subcommand("data", "D4RL-style datasets: make by protocol, inspect");
  data->require_subcommand(1);
  auto o = std::make_shared<DataOptions>();
  auto* make = data->add_subcommand("make", "Make TASK-KIND (random, medium, medium-replay, expert, medium-expert)");
  make->add_option("name", o->name, "e.g. hopper-medium")->required();
  make->add_option("--size", o->size, "Transitions (medium-expert: per part)")->check(CLI::PositiveNumber)
      ->capture_default_str();
  make->add_option("--data-dir", o->data_dir, "Cache directory (default " + data::default_data_dir() + ")");
  make->add_option("--run", o->run, "Behavior run whose replay buffer gives medium-replay (default runs/behavior-TASK)");
  make->add_flag("--force", o->force, "Rebuild even if cached");
  make->callback([o] { data_make(*o); });
  auto* info = data->add_subcommand("info", "Sizes, episodes, return statistics and normalized score of a file");
  info->add_option("file", o->file, "A D4RL-format .hdf5 file")->required();
  info->add_flag("--json", o->json, "Print JSON");
  info->callback([o] { data_info(*o); });
}

}  // namespace boms::cli
