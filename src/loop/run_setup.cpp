#include "loop/run_setup.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "data/d4rl_hdf5.hpp"
#include "datagen/datasets.hpp"
#include "distance/variants.hpp"
#include "dynamics/candidate_training.hpp"
#include "envs/task.hpp"
#include "nn/device_tensor.hpp"
#include "rl/actor_file.hpp"
#include "rl/mopo.hpp"
#include "rl/planner.hpp"
#include "rl/policy.hpp"

namespace boms::loop {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Fail fast: every setting is checked before the dataset, the ensembles or a policy is made.
void check_options(const RunOptions& o, const envs::TaskSpec& spec, const Profile& p) {
  const auto tasks = envs::task_names();
  if (std::find(tasks.begin(), tasks.end(), spec.name) == tasks.end())
    throw InputError("--task", "a task with datasets and behavior policies (" + envs::name_list(tasks) + ")",
                     "'" + spec.name + "' (a task for `boms env` and the tests only)");
  (void)learner_for(p, spec, o.kind);  // the learner and its task/kind defaults (MOPO: h, lambda)
  if (const auto* d = spec.defaults(o.kind))
    spdlog::info("{}-{} defaults: MOPO h = {}, lambda = {}; RAMBO h = {}, adversarial weight = {} (from {})",
                 spec.name, o.kind, d->mopo_h, d->mopo_lambda, d->rambo_h, d->rambo_adv_weight, d->source);
  const std::vector<std::string> policies = distance::distance_policies();
  if (std::find(policies.begin(), policies.end(), o.distance_policy) == policies.end())
    throw InputError("--distance-policy", "one of " + envs::name_list(policies),
                     "'" + o.distance_policy + "'");
}

std::string run_name(const RunOptions& o, const envs::TaskSpec& spec, const Profile& p) {
  std::string name = o.name.empty()
                         ? spec.name + "-" + o.kind + "-" + p.name + "-s" + std::to_string(o.seed) +
                               (o.distance_policy == "current" ? "" : "-" + o.distance_policy)
                         : o.name;
  // A run name is one folder inside the runs folder: no path separators, not "." or "..".
  require(!name.empty() && name.find('/') == std::string::npos && name != "." && name != "..", "--name",
          "a folder name without '/' (not '.' or '..')", "'" + name + "'");
  return name;
}

void make_folder(RunContext& c) {
  const std::string journal = c.session_dir() + "/journal.jsonl", old_log = c.dir + "/iterations.jsonl";
  if (fs::exists(journal) && !c.options.resume)
    throw InputError("run folder " + c.dir, "a new run (or --resume to continue it)",
                     "an existing run " + journal);
  if (!fs::exists(journal) && fs::exists(old_log) && !c.options.resume)
    throw InputError("run folder " + c.dir, "a new run (or --resume to continue it)",
                     "an existing run log " + old_log);
  fs::create_directories(c.dir);
  const RunOptions& o = c.options;
  json cfg = {{"task", c.spec->name},
              {"kind", o.kind},
              {"profile", c.profile.name},
              {"profile_file", c.profile.source},
              {"T", c.T},
              {"episodes", c.K},
              {"seed", o.seed},
              {"dataset_file", o.dataset_file},
              {"manifest", o.manifest},
              {"distance_policy", o.distance_policy}};
  core::write_file_atomic(c.dir + "/config.json", cfg.dump(2) + "\n");
  fs::copy_file(c.profile.source, c.dir + "/profile.toml", fs::copy_options::overwrite_existing);
}

// A resumed run counts the time its earlier processes spent (summary.json), so
// re-reporting a finished run keeps its stage times instead of zeroing them.
void carry_timings(RunContext& c) {
  const std::string path = c.dir + "/summary.json";
  if (!c.options.resume || !fs::exists(path)) return;
  try {
    const json s = json::parse(std::ifstream(path)).at("seconds");
    RunReport& r = c.report;
    r.seconds_dataset = s.value("dataset", 0.0);
    r.seconds_dynamics = s.value("dynamics", 0.0);
    r.seconds_policies = s.value("policies", 0.0);
    r.seconds_evaluation = s.value("evaluation", 0.0);
    r.seconds_distance = s.value("distance", 0.0);
    r.seconds_baselines = s.value("baselines", 0.0);
  } catch (const std::exception& e) {
    spdlog::warn("{}: earlier stage times not read ({}); counting this process only", path, e.what());
  }
}

void load_data(RunContext& c) {
  auto t0 = std::chrono::steady_clock::now();
  const RunOptions& o = c.options;
  c.dataset_path = o.dataset_file;
  if (c.dataset_path.empty())
    c.dataset_path =
        datagen::ensure_dataset({c.spec->name, o.kind, c.profile.data_size, o.seed, o.data_dir, "", false});
  c.raw = data::read_d4rl(c.dataset_path);
  data::check_dims(c.raw, c.spec->obs_dim, c.spec->act_dim, c.dataset_path, c.spec->name);
  c.q = data::qlearning_view(c.raw);
  c.report.seconds_dataset += core::seconds_since(t0);
  spdlog::info("dataset {}: {} transitions", c.dataset_path, c.raw.size());
}

void load_candidates(RunContext& c) {
  auto t0 = std::chrono::steady_clock::now();
  const RunOptions& o = c.options;
  const Profile& p = c.profile;
  c.set = o.manifest.empty() ? dynamics::train_candidates(c.raw, *c.spec, c.dataset_path, p.dynamics, p.seeds,
                                                          p.keep_last, o.seed, c.dir + "/candidates")
                             : dynamics::CandidateSet::load(o.manifest);
  if (c.set.obs_dim != c.spec->obs_dim || c.set.act_dim != c.spec->act_dim)
    throw InputError(o.manifest, "candidates for task " + c.spec->name,
                     "dims " + std::to_string(c.set.obs_dim) + "/" + std::to_string(c.set.act_dim));
  c.rows = std::make_unique<DistanceRows>(c.set, c.q, p.distance, o.seed);
  c.report.candidates = c.n();
  c.report.seconds_dynamics += core::seconds_since(t0);
  if (o.manifest.empty())
    spdlog::info("{} candidates ({} seeds x last {})", c.n(), p.seeds, p.keep_last);
  else  // an external set (e.g. RAMBO's starts x epochs): the profile's seeds and keep_last do not apply
    spdlog::info("{} candidates from {}", c.n(), o.manifest);
}

}  // namespace

std::unique_ptr<RunContext> prepare_run(const RunOptions& o) {
  auto c = std::make_unique<RunContext>();
  c->options = o;
  c->spec = &envs::task_spec(o.task);
  c->profile = load_profile(o.profile);
  check_options(o, *c->spec, c->profile);
  c->T = o.iterations > 0 ? o.iterations : c->profile.iterations;
  // Episodes per evaluation: --episodes, else the task's own (pen: the paper's
  // K = 20 of 100-step episodes), else the profile's.
  c->K = o.episodes > 0               ? o.episodes
         : c->spec->eval_episodes > 0 ? c->spec->eval_episodes
                                      : c->profile.episodes;
  c->name = run_name(o, *c->spec, c->profile);
  c->dir = o.runs_dir + "/" + c->name;
  c->report.dir = c->dir;
  make_folder(*c);
  carry_timings(*c);
  load_data(*c);
  load_candidates(*c);
  c->cache = std::make_unique<PolicyCache>(c->dir + "/policies", c->set, c->q,
                                           learner_for(c->profile, *c->spec, o.kind), o.seed,
                                           c->profile.policy_seeds);
  c->evaluator = std::make_unique<OnlineEvaluator>(*c->spec, c->K, o.seed);
  return c;
}

namespace {

// Actions of a fixed-policy ablation (not "weights", which needs none).
distance::ActionsOf fixed_actions(RunContext& c, std::uint64_t fseed) {
  const std::string& which = c.options.distance_policy;
  if (which == "model-based")
    return rl::state_actions(c.cache->get_or_train(c.set.lowest_holdout_mse()), false, fseed);
  if (which == "uniform") return distance::uniform_actions(c.spec->act_dim, fseed);
  // model-free: SAC on the dataset alone, trained once per run folder.
  const std::string mf = c.dir + "/policies/model-free.pt";
  if (!fs::exists(mf)) {
    rl::MopoConfig mc = mopo_for(c.profile, *c.spec, c.options.kind);
    auto sac = rl::offline_sac(c.q, mc.sac, static_cast<std::int64_t>(mc.epochs) * mc.steps_per_epoch, fseed);
    sac.save_actor(mf, {{"task", c.spec->name}, {"policy", "model-free SAC on the dataset"}});
  }
  return distance::actor_actions(rl::load_actor_file(mf, c.spec->obs_dim, c.spec->act_dim), fseed);
}

}  // namespace

std::optional<Eigen::MatrixXd> fixed_policy_distances(RunContext& c) {
  if (c.options.distance_policy == "current") return std::nullopt;
  auto t0 = std::chrono::steady_clock::now();
  const int N = c.n();
  const auto& models = c.rows->models();
  Eigen::MatrixXd full(N, N);
  if (c.options.distance_policy == "weights") {
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) full(i, j) = i == j ? 0.0 : distance::weight_distance(models[i], models[j]);
  } else {
    // States: 10 rollouts x 100 steps in each M_i from dataset starts.
    const std::uint64_t fseed = core::Rng(c.options.seed).derive(core::streams::fixed_policy_distance).seed();
    auto sgen = nn::make_generator(fseed);
    auto all = torch::from_blob(c.q.observations.data(), {c.q.size(), c.q.obs_dim}, torch::kFloat);
    const auto idx = torch::randint(c.q.size(), {10}, sgen, torch::kLong);
    auto starts = nn::to_device(all.index_select(0, idx).clone());
    const auto start_prev = rl::previous_actions(c.q).index_select(0, nn::to_device(idx));
    full = distance::fixed_policy_matrix(models, c.rows->stacked(), starts, fixed_actions(c, fseed), 100,
                                         *c.spec, c.rows->config(), fseed, start_prev);
  }
  c.report.seconds_distance += core::seconds_since(t0);
  spdlog::info("distance matrix under the fixed policy '{}' ({}x{}) in {:.1f}s", c.options.distance_policy, N,
               N, core::seconds_since(t0));
  return full;
}

}  // namespace boms::loop
