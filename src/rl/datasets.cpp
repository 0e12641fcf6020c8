#include "rl/datasets.hpp"

#include "rl/replay_buffer.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/rng.hpp"
#include "core/progress.hpp"
#include "data/d4rl_hdf5.hpp"
#include "data/paths.hpp"
#include "envs/task.hpp"
#include "nn/serialize.hpp"
#include "rl/behavior.hpp"
#include "rl/collect.hpp"
#include "rl/policy.hpp"

namespace boms::rl {

namespace fs = std::filesystem;

namespace {
// The dataset protocol's version, kept in every made file's metadata. 2: the
// behavior policy's noise comes from the named stream "dataset-actions"
// (session 6); 1 (no "protocol" entry): XOR constants on the seed. A cached
// file of another version is rebuilt, so a cache never serves stale data.
constexpr const char* kProtocol = "2";
}  // namespace

std::string dataset_path(const std::string& dir, const std::string& name, std::int64_t size, std::uint64_t seed) {
  std::string suffix = size == 1000000 ? "" : "-" + std::to_string(size);
  if (seed != 0) suffix += "-s" + std::to_string(seed);
  return dir + "/" + name + suffix + ".hdf5";
}

namespace {
data::Dataset collect_with(const std::string& task, const std::string& kind, std::int64_t size, std::uint64_t seed) {
  envs::BatchPolicy policy;
  if (kind == "random") {
    policy = envs::random_policy(core::stream_seed(seed, "dataset-actions"));
  } else if (auto scripted = envs::scripted_behavior(envs::task_spec(task), kind, core::stream_seed(seed, "dataset-actions"))) {
    policy = std::move(scripted);  // a task whose behaviors are its noisy scripted controller (door)
  } else {
    auto gen = std::make_shared<torch::Generator>(nn::make_generator(core::stream_seed(seed, "dataset-actions")));
    policy = actor_policy(load_behavior_actor(task, kind), false, gen);  // stochastic, as D4RL
  }
  core::Progress progress("data " + task + "-" + kind, size, "transitions");
  auto d = collect_dataset(task, policy, size, seed, 10, [&](std::int64_t n) { progress.set(n); });
  progress.finish();
  return d;
}

}  // namespace

// Episode boundaries of a sequential single-env buffer: where next_obs[i] != obs[i+1].
data::Dataset dataset_from_replay(const ReplayBuffer& buf, std::int64_t rows, const std::string& task) {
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


data::Dataset load_or_make(const DatasetRequest& r, const std::string& kind) {
  DatasetRequest part = r;
  part.kind = kind;
  std::string path = ensure_dataset(part);
  return data::read_d4rl(path);
}

data::Dataset make_dataset(const DatasetRequest& r) {
  const auto& spec = envs::task_spec(r.task);
  struct { std::string kind; } n{r.kind};
  std::uint64_t seed = core::Rng(r.seed).derive("data-" + n.kind).seed();
  data::Dataset d;
  if (n.kind == "random" || n.kind == "medium" || n.kind == "expert") {
    d = collect_with(spec.name, n.kind, r.size, seed);
  } else if (n.kind == "human" || n.kind == "cloned" || n.kind == "mixed") {
    // Adroit's kinds: human demonstrations cannot be made here, and cloned /
    // mixed are made from the task's expert policy, which pen does not have yet.
    throw InputError("dataset " + spec.name + "-" + n.kind,
                     "a D4RL file passed with --dataset (boms makes no human demonstrations, and its cloned and "
                     "mixed protocols need the task's expert policy, assets/behavior/" + spec.name +
                         "-expert.pt, not trained yet: issue 17)",
                     "no such protocol yet");
  } else if (n.kind == "medium-expert") {
    d = load_or_make(r, "medium");
    d.append(load_or_make(r, "expert"));
  } else {  // medium-replay: the behavior run's replay buffer up to the medium checkpoint
    std::string run = r.run_dir.empty() ? "runs/behavior-" + spec.name : r.run_dir;
    std::string info = envs::asset_path("behavior/" + spec.name + ".json");
    nlohmann::json j;
    std::ifstream(info) >> j;
    std::int64_t medium_step = j.at("medium").at("step").get<std::int64_t>();
    std::string buf_path = run + "/checkpoint/buffer.pt";
    if (!fs::exists(buf_path))
      throw IoError(buf_path, "the replay buffer of the behavior run (medium-replay is rebuilt from it)",
                    "no such file; re-run: boms --seed 0 --threads 1 behavior train " + spec.name +
                        " --config configs/behavior.toml --steps " + std::to_string(medium_step) + " --out " + run);
    ReplayBuffer full = ReplayBuffer::from_file(buf_path, spec.obs_dim, spec.act_dim);
    d = dataset_from_replay(full, medium_step, spec.name);
  }
  d.metadata["task"] = spec.name;
  d.metadata["kind"] = n.kind;
  d.metadata["generator"] = "boms data make " + spec.name + "-" + n.kind;
  d.metadata["protocol"] = kProtocol;
  return d;
}

std::string ensure_dataset(const DatasetRequest& r) {
  const auto& spec = envs::task_spec(r.task);
  std::string dir = r.data_dir.empty() ? data::default_data_dir() : r.data_dir;
  fs::create_directories(dir);
  std::string path = dataset_path(dir, spec.name + "-" + r.kind, r.size, r.seed);
  if (fs::exists(path) && !r.force) {
    const auto meta = data::read_d4rl(path).metadata;
    const auto it = meta.find("protocol");
    if (it != meta.end() && it->second == kProtocol) return path;
    spdlog::warn("{}: made by dataset protocol {} (this build makes {}); rebuilding it", path,
                 it == meta.end() ? "1" : it->second, kProtocol);
  }
  auto d = make_dataset(r);
  data::write_d4rl(path, d);
  return path;
}

}  // namespace boms::rl
