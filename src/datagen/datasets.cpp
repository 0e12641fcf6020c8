#include "datagen/datasets.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "data/paths.hpp"
#include "datagen/behavior.hpp"
#include "datagen/collect.hpp"
#include "envs/task.hpp"
#include "nn/device_tensor.hpp"
#include "nn/layers.hpp"
#include "nn/serialize.hpp"
#include "rl/actor_file.hpp"
#include "rl/bc.hpp"
#include "rl/policy.hpp"
#include "rl/replay_buffer.hpp"

namespace boms::datagen {

namespace fs = std::filesystem;

namespace {
// The dataset protocol's version, kept in every made file's metadata. 2: the
// behavior policy's noise comes from the named stream "dataset-actions";
// 1 (no "protocol" entry): XOR constants on the seed. A cached
// file of another version is rebuilt, so a cache never serves stale data.
constexpr const char* kProtocol = "2";
}  // namespace

std::string dataset_path(const std::string& dir, const std::string& name, std::int64_t size,
                         std::uint64_t seed) {
  std::string suffix = size == 1000000 ? "" : "-" + std::to_string(size);
  if (seed != 0) suffix += "-s" + std::to_string(seed);
  return dir + "/" + name + suffix + ".hdf5";
}

namespace {
data::Dataset collect_with(const envs::TaskSpec& task, const std::string& kind, std::int64_t size,
                           std::uint64_t seed) {
  envs::BatchPolicy policy;
  if (kind == "random") {
    policy = envs::random_policy(core::stream_seed(seed, core::streams::dataset_actions));
  } else if (auto scripted = envs::scripted_behavior(
                 task, kind, core::stream_seed(seed, core::streams::dataset_actions))) {
    policy = std::move(scripted);  // a task whose behaviors are its noisy scripted controller (door)
  } else {
    auto gen = std::make_shared<torch::Generator>(
        nn::make_generator(core::stream_seed(seed, core::streams::dataset_actions)));
    policy = rl::actor_policy(load_behavior_actor(task, kind), false, gen);  // stochastic, as D4RL
  }
  core::Progress progress("data " + task.name + "-" + kind, size, "transitions");
  auto d = collect_dataset(task, policy, size, seed, 10, [&](std::int64_t n) { progress.set(n); });
  progress.finish();
  return d;
}

}  // namespace

data::Dataset head_to_episode_end(const data::Dataset& d, std::int64_t rows) {
  for (std::int64_t i = std::max<std::int64_t>(rows - 1, 0); i < d.size(); ++i)
    if (d.terminals[i] || d.timeouts[i]) return d.head(i + 1);
  return d;
}

data::Dataset cloned_dataset(const envs::TaskSpec& task, const envs::BatchPolicy& demonstrator,
                             std::int64_t size, std::uint64_t seed, const ClonedProtocol& p) {
  const auto& spec = task;
  require(size >= 2, "cloned dataset size", ">= 2 transitions", std::to_string(size));
  require(p.demos >= 1, "cloned protocol demos", ">= 1", std::to_string(p.demos));
  // The demos: one env, so the first `demos` episodes are whole within demos x max steps rows.
  const std::int64_t bound = std::int64_t(p.demos) * spec.max_episode_steps;
  auto all =
      collect_dataset(task, demonstrator, bound, core::stream_seed(seed, core::streams::cloned_demos), 1);
  std::int64_t ends = 0, cut = all.size();
  for (std::int64_t i = 0; i < all.size(); ++i)
    if ((all.terminals[i] || all.timeouts[i]) && ++ends == p.demos) {
      cut = i + 1;
      break;
    }
  const data::Dataset demos = all.head(cut);
  nn::TanhGaussianActor bc(spec.obs_dim, spec.act_dim, std::vector<int>{p.hidden, p.hidden});
  auto init = nn::make_generator(core::stream_seed(seed, core::streams::cloned_bc_init));
  bc->reset(init);
  const double loss = rl::behavior_clone(bc, demos, p.bc_epochs, p.bc_batch, p.bc_lr,
                                         core::stream_seed(seed, core::streams::cloned_bc));
  spdlog::info("{}-cloned: behavior cloning on {} demo episodes ({} rows), final loss {:.3f}", spec.name,
               ends, demos.size(), loss);
  auto gen = std::make_shared<torch::Generator>(
      nn::make_generator(core::stream_seed(seed, core::streams::cloned_actions)));
  core::Progress progress("data " + spec.name + "-cloned (imitation rollouts)", size / 2, "transitions");
  auto rollouts = collect_dataset(task, rl::actor_policy(bc, false, gen), size / 2 + spec.max_episode_steps,
                                  core::stream_seed(seed, core::streams::cloned_rollouts), 10,
                                  [&](std::int64_t n) { progress.set(std::min(n, size / 2)); });
  progress.finish();
  data::Dataset d = head_to_episode_end(rollouts, size / 2);
  const std::int64_t rollout_rows = d.size();
  while (d.size() < size) d.append(demos.head(size - d.size()));
  d.metadata["task"] = spec.name;
  d.metadata["cloned_demo_episodes"] = std::to_string(ends);
  d.metadata["cloned_rollout_rows"] = std::to_string(rollout_rows);
  return d;
}

ReplayPlan read_replay_plan(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw IoError(path, "a replay plan (boms-replay-plan/1 JSON)", "cannot open the file");
  nlohmann::json j;
  try {
    f >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "a replay plan (JSON)", std::string("unparsable JSON: ") + e.what());
  }
  auto field = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key))
      throw InputError(path + ": " + key, "a field '" + std::string(key) + "'", "none");
    return j.at(key);
  };
  auto integer = [&](const nlohmann::json& v, const std::string& where) {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0)
      throw InputError(where, "a non-negative integer", v.dump());
    return v.get<std::int64_t>();
  };
  require(field("format") == "boms-replay-plan/1", path + ": format", "\"boms-replay-plan/1\"",
          field("format").dump());
  ReplayPlan p;
  p.task = field("task").is_string() ? field("task").get<std::string>() : "";
  require(!p.task.empty(), path + ": task", "a task name", field("task").dump());
  p.start_steps = integer(field("start_steps"), path + ": start_steps");
  p.total = integer(field("total"), path + ": total");
  require(p.total > p.start_steps, path + ": total",
          "more rows than start_steps (" + std::to_string(p.start_steps) + ")", std::to_string(p.total));
  const auto& pol = field("policies");
  require(pol.is_array() && !pol.empty(), path + ": policies", "a non-empty array", pol.dump().substr(0, 80));
  for (std::size_t k = 0; k < pol.size(); ++k) {
    std::string where = path + ": policies[" + std::to_string(k) + "]";
    if (!pol[k].is_object() || !pol[k].contains("from_step") || !pol[k].contains("file") ||
        !pol[k]["file"].is_string())
      throw InputError(where, "{\"from_step\": N, \"file\": \"...\"}", pol[k].dump().substr(0, 80));
    ReplayPlan::Segment s{integer(pol[k]["from_step"], where + ".from_step"),
                          pol[k]["file"].get<std::string>()};
    if (k == 0)
      require(s.from_step == p.start_steps, where + ".from_step",
              "start_steps (" + std::to_string(p.start_steps) + ")", std::to_string(s.from_step));
    else
      require(s.from_step > p.policies.back().from_step, where + ".from_step",
              "a step after " + std::to_string(p.policies.back().from_step), std::to_string(s.from_step));
    require(s.from_step < p.total, where + ".from_step",
            "a step before total (" + std::to_string(p.total) + ")", std::to_string(s.from_step));
    p.policies.push_back(std::move(s));
  }
  return p;
}

void write_replay_plan(const std::string& path, const ReplayPlan& p, const std::string& made_by) {
  nlohmann::json pol = nlohmann::json::array();
  for (const auto& s : p.policies) pol.push_back({{"from_step", s.from_step}, {"file", s.file}});
  nlohmann::json j = {{"format", "boms-replay-plan/1"},
                      {"task", p.task},
                      {"start_steps", p.start_steps},
                      {"total", p.total},
                      {"policies", pol},
                      {"made_by", made_by}};
  core::write_file_atomic(path, j.dump(2) + "\n");
}

data::Dataset replay_dataset(const ReplayPlan& plan, const std::string& folder, std::uint64_t seed,
                             const std::function<void(std::int64_t)>& on_progress) {
  const auto& spec = envs::task_spec(plan.task);
  std::vector<envs::BatchPolicy> actors;
  auto gen = std::make_shared<torch::Generator>(
      nn::make_generator(core::stream_seed(seed, core::streams::replay_actions)));
  for (const auto& s : plan.policies) {
    std::string file = (fs::path(folder) / s.file).string();
    if (!fs::exists(file))
      throw IoError(file, "the actor the replay plan names for step " + std::to_string(s.from_step),
                    "no such file");
    actors.push_back(rl::actor_policy(rl::load_actor_file(file, spec.obs_dim, spec.act_dim), false, gen));
  }
  envs::BatchPolicy uniform = envs::random_policy(core::stream_seed(seed, core::streams::replay_uniform));
  // One env, so the k-th call acts at the run's step k: the actor in force is
  // the last segment starting at or before k (the run's own actor moved every
  // step; each segment replays its first snapshot).
  auto step = std::make_shared<std::int64_t>(0);
  auto seg = std::make_shared<std::size_t>(0);
  envs::BatchPolicy policy = [&plan, actors, uniform, step, seg](const envs::RowMatrix& obs,
                                                                 envs::RowMatrix& act) {
    if (*step < plan.start_steps) {
      uniform(obs, act);
    } else {
      while (*seg + 1 < plan.policies.size() && plan.policies[*seg + 1].from_step <= *step) ++*seg;
      actors[*seg](obs, act);
    }
    *step += obs.rows();
  };
  auto d = collect_dataset(spec, policy, plan.total, seed, 1, on_progress);
  d.metadata["replay_segments"] = std::to_string(plan.policies.size());
  return d;
}

// Episode boundaries of a sequential single-env buffer: where next_obs[i] != obs[i+1].
data::Dataset dataset_from_replay(const rl::ReplayBuffer& buf, std::int64_t rows,
                                  const envs::TaskSpec& task) {
  auto b = buf.all();
  rows = std::min<std::int64_t>(rows, b.obs.size(0));
  data::Dataset d;
  d.obs_dim = buf.obs_dim();
  d.act_dim = buf.act_dim();
  auto rows_of = [&](const torch::Tensor& t) { return nn::host(t.narrow(0, 0, rows)).contiguous(); };
  auto obs = rows_of(b.obs), nobs = rows_of(b.next_obs), act = rows_of(b.act), rew = rows_of(b.rew);
  auto done = rows_of(b.done);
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
        if (nobs.data_ptr<float>()[i * d.obs_dim + k] != obs.data_ptr<float>()[(i + 1) * d.obs_dim + k])
          boundary = true;
    }
    d.timeouts[i] = boundary && !d.terminals[i];
  }
  d.metadata["task"] = task.name;
  return d;
}

namespace {
// What a medium-replay file was made from ("" for the other kinds), kept in
// its metadata so a cached file from another source is rebuilt.
std::string replay_source(const DatasetRequest& r) {
  if (r.kind != "medium-replay") return "";
  return r.run_dir.empty() ? "the committed replay plan" : "the replay buffer of " + r.run_dir;
}
}  // namespace

data::Dataset load_or_make(const DatasetRequest& r, const std::string& kind) {
  DatasetRequest part = r;
  part.kind = kind;
  std::string path = ensure_dataset(part);
  return data::read_d4rl(path);
}

data::Dataset make_dataset(const DatasetRequest& r) {
  const auto& spec = envs::task_spec(r.task);
  struct {
    std::string kind;
  } n{r.kind};
  std::uint64_t seed = core::Rng(r.seed).derive(core::streams::data, n.kind).seed();
  data::Dataset d;
  if (n.kind == "random" || n.kind == "medium" || n.kind == "expert") {
    d = collect_with(spec, n.kind, r.size, seed);
  } else if (n.kind == "human") {
    throw InputError("dataset " + spec.name + "-human",
                     "a D4RL file passed with --dataset (boms makes no human demonstrations)",
                     "no such protocol");
  } else if (n.kind == "cloned") {
    auto gen = std::make_shared<torch::Generator>(
        nn::make_generator(core::stream_seed(seed, core::streams::demonstrator)));
    d = cloned_dataset(spec, rl::actor_policy(load_behavior_actor(spec, "expert"), false, gen), r.size, seed);
  } else if (n.kind ==
             "mixed") {  // the BOMS paper's pen-mixed: half cloned, half expert, cut at episode ends
    d = head_to_episode_end(load_or_make(r, "cloned"), r.size / 2);
    d.append(head_to_episode_end(load_or_make(r, "expert"), r.size - d.size()));
  } else if (n.kind == "medium-expert") {
    d = load_or_make(r, "medium");
    d.append(load_or_make(r, "expert"));
  } else if (r.run_dir.empty()) {  // medium-replay from the committed replay plan
    std::string plan_path;
    try {
      plan_path = envs::asset_path("behavior/" + spec.name + "-replay.json");
    } catch (const IoError&) {
      throw InputError("dataset " + spec.name + "-medium-replay",
                       "a committed replay plan, assets/behavior/" + spec.name +
                           "-replay.json (or --run DIR: a behavior "
                           "run whose replay buffer to read)",
                       "none: make it with scripts/replay-runs.sh build/bin/boms " + spec.name);
    }
    ReplayPlan plan = read_replay_plan(plan_path);
    require(plan.task == spec.name, plan_path + ": task", spec.name, plan.task);
    core::Progress progress("data " + spec.name + "-medium-replay", plan.total, "transitions");
    d = replay_dataset(plan, fs::path(plan_path).parent_path().string(), seed,
                       [&](std::int64_t n) { progress.set(n); });
    progress.finish();
  } else {  // medium-replay: a behavior run's own replay buffer up to the medium checkpoint
    std::string run = r.run_dir;
    std::string info = envs::asset_path("behavior/" + spec.name + ".json");
    nlohmann::json j;
    std::ifstream(info) >> j;
    std::int64_t medium_step = j.at("medium").at("step").get<std::int64_t>();
    std::string buf_path = run + "/checkpoint/buffer.pt";
    if (!fs::exists(buf_path))
      throw IoError(buf_path, "the replay buffer of the behavior run (medium-replay is rebuilt from it)",
                    "no such file; re-run: boms --seed 0 --threads 1 behavior train " + spec.name +
                        " --config configs/behavior.toml --steps " + std::to_string(medium_step) + " --out " +
                        run);
    rl::ReplayBuffer full = rl::ReplayBuffer::from_file(buf_path, spec.obs_dim, spec.act_dim);
    d = dataset_from_replay(full, medium_step, spec);
  }
  d.metadata["task"] = spec.name;
  d.metadata["kind"] = n.kind;
  d.metadata["generator"] = "boms data make " + spec.name + "-" + n.kind;
  d.metadata["protocol"] = kProtocol;
  if (n.kind == "medium-replay") d.metadata["source"] = replay_source(r);
  return d;
}

namespace {

// Whether the dataset at `path` exists and was made by this protocol from
// this request's source; `warn`: say why one that exists gets rebuilt.
bool usable(const std::string& path, const DatasetRequest& r, bool warn) {
  if (!fs::exists(path)) return false;
  const auto meta = data::read_d4rl(path).metadata;
  const auto it = meta.find("protocol");
  const auto src = meta.find("source");
  const std::string want = replay_source(r), have = src == meta.end() ? "" : src->second;
  if (it != meta.end() && it->second == kProtocol && have == want) return true;
  if (!warn) return false;
  if (have != want)
    spdlog::warn("{}: made from {} (this request: {}); rebuilding it", path,
                 have.empty() ? "a run's buffer" : have, want);
  else
    spdlog::warn("{}: made by dataset protocol {} (this build makes {}); rebuilding it", path,
                 it == meta.end() ? "1" : it->second, kProtocol);
  return false;
}

}  // namespace

std::string ensure_dataset(const DatasetRequest& r) {
  const auto& spec = envs::task_spec(r.task);
  std::string dir = r.data_dir.empty() ? data::default_data_dir() : r.data_dir;
  fs::create_directories(dir);
  std::string path = dataset_path(dir, spec.name + "-" + r.kind, r.size, r.seed);
  if (!r.force && usable(path, r, false)) return path;  // no claim: a read-only cache serves
  // Processes that want the same dataset (a bank's workers) make it once: the
  // others wait here, then read it.
  core::FileClaim claim(path + ".claim", /*wait=*/true);
  if (!r.force && usable(path, r, true)) return path;
  auto d = make_dataset(r);
  data::write_d4rl(path, d);
  return path;
}

}  // namespace boms::datagen
