#include "loop/profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/config.hpp"
#include "core/error.hpp"
#include "loop/policy_cache.hpp"
#include "nn/device.hpp"
#include "rl/policy_learner.hpp"
#include "select/presets.hpp"

#ifndef BOMS_SOURCE_CONFIGS
#define BOMS_SOURCE_CONFIGS ""
#endif

namespace boms::loop {

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> config_dirs() {
  std::vector<fs::path> dirs;
  if (const char* e = std::getenv("BOMS_CONFIGS")) dirs.emplace_back(e);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / ".." / "configs");
    dirs.push_back(exe.parent_path() / ".." / "share" / "boms" / "configs");
  }
  dirs.emplace_back(BOMS_SOURCE_CONFIGS);
  return dirs;
}
}  // namespace

std::vector<std::string> profile_names() {
  std::vector<std::string> names;
  for (const auto& d : config_dirs()) {
    std::error_code ec;
    for (fs::directory_iterator it(d / "profiles", ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".toml") names.push_back(it->path().stem().string());
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string profile_path(const std::string& name) {
  if (name.find('/') != std::string::npos || name.ends_with(".toml")) return name;
  std::string tried;
  for (const auto& d : config_dirs()) {
    fs::path p = d / "profiles" / (name + ".toml");
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  std::string known;
  for (const auto& n : profile_names()) known += (known.empty() ? "" : ", ") + n;
  throw IoError("profile '" + name + "'",
                "one of " + (known.empty() ? std::string("(none found)") : known) + " (or a path to a .toml)",
                "none at: " + tried);
}

Profile load_profile(const std::string& name_or_path) {
  std::string path = profile_path(name_or_path);
  auto c = core::Config::load_file(path);
  Profile p;
  p.name = fs::path(path).stem().string();
  p.source = path;
  p.data_size = c.section("data").get("size", p.data_size);
  p.dynamics = dynamics::ensemble_config_from_toml(c.section("dynamics"), p.dynamics);
  auto cand = c.section("candidates");
  p.seeds = cand.get("seeds", p.seeds);
  p.keep_last = cand.get("keep_last", p.keep_last);
  auto pol = c.section("policy");
  p.policy_method = pol.get("method", p.policy_method);
  if (pol.has("seeds"))
    p.policy_seeds = policy_seeds_from_name(pol.get("seeds", std::string()), path + ": policy.seeds");
  p.mopo.rollout_length = 0;
  p.mopo.penalty_coef = -1;
  p.mopo = rl::mopo_config_from_toml(c.section("mopo"), p.mopo);
  p.fqe = rl::fqe_config_from_toml(c.section("fqe"), p.fqe);
  p.planner = rl::planner_config_from_toml(c.section("planner"), p.planner);
  p.finetune.tune = p.mopo;
  p.finetune = rl::finetune_config_from_toml(c.section("finetune"), p.finetune);
  auto dist = c.section("distance");
  p.distance.states = dist.get("states", p.distance.states);
  p.distance.alpha = dist.get("alpha", p.distance.alpha);
  p.distance.multistep_states = dist.get("multistep_states", p.distance.multistep_states);
  auto run = c.section("run");
  p.iterations = run.get("T", p.iterations);
  p.episodes = run.get("episodes", p.episodes);
  p.policy_batch = run.get("policy_batch", p.policy_batch);
  p.device = run.get("device", p.device);
  p.oracle = run.get("oracle", p.oracle);
  p.select = select::config_from_toml(c.section("select"));
  p.select_toml = "[select]\n" + c.section("select").toml_text() + "\n";
  c.check_all_used();
  require_config(p.data_size > 0, path + ": data.size", "> 0", std::to_string(p.data_size));
  require_config(p.seeds > 0 && p.keep_last > 0, path + ": candidates", "seeds > 0 and keep_last > 0",
                 std::to_string(p.seeds) + ", " + std::to_string(p.keep_last));
  require_config(p.iterations > 0 && p.episodes > 0, path + ": run", "T > 0 and episodes > 0",
                 std::to_string(p.iterations) + ", " + std::to_string(p.episodes));
  require_config(p.policy_batch >= 1, path + ": run.policy_batch", ">= 1", std::to_string(p.policy_batch));
  const auto methods = rl::policy_learner_names();
  require_config(
      std::find(methods.begin(), methods.end(), p.policy_method) != methods.end(), path + ": policy.method",
      "one of " +
          [&] {
            std::string s;
            for (const auto& m : methods) s += (s.empty() ? "" : ", ") + m;
            return s;
          }(),
      "'" + p.policy_method + "'");
  require_config(p.distance.states > 0, path + ": distance.states", "> 0", std::to_string(p.distance.states));
  require_config(p.distance.multistep_states >= 0 && p.distance.multistep_states <= p.distance.states,
                 path + ": distance.multistep_states", "in [0, distance.states] (0: all the states)",
                 std::to_string(p.distance.multistep_states));
  require_config(std::isfinite(p.distance.alpha) && p.distance.alpha >= 0, path + ": distance.alpha", ">= 0",
                 std::to_string(p.distance.alpha));
  nn::set_device_default(p.device, path + ": run.device");  // unless --device chose one
  return p;
}

rl::MopoConfig mopo_for(const Profile& p, const std::string& task, const std::string& kind) {
  rl::MopoConfig m = p.mopo;
  if (m.rollout_length <= 0 || m.penalty_coef < 0) {
    auto [h, lambda] = rl::mopo_defaults(task, kind);
    if (m.rollout_length <= 0) m.rollout_length = h;
    if (m.penalty_coef < 0) m.penalty_coef = lambda;
  }
  return m;
}

rl::FinetuneConfig finetune_for(const Profile& p, const std::string& task, const std::string& kind) {
  rl::FinetuneConfig f = p.finetune;
  if (f.tune.rollout_length <= 0 || f.tune.penalty_coef < 0) {
    auto [h, lambda] = rl::mopo_defaults(task, kind);
    if (f.tune.rollout_length <= 0) f.tune.rollout_length = h;
    if (f.tune.penalty_coef < 0) f.tune.penalty_coef = lambda;
  }
  return f;
}

rl::RamboConfig rambo_for(const Profile& p, const std::string& task, const std::string& kind) {
  rl::RamboConfig cfg = rl::rambo_defaults(task, kind);
  const auto d = cfg.policy;
  cfg.policy = p.mopo;  // the profile's SAC sizes and step counts, RAMBO's rollout settings
  cfg.policy.real_ratio = d.real_ratio;
  cfg.policy.rollout_freq = d.rollout_freq;
  cfg.policy.rollout_length = d.rollout_length;
  cfg.policy.penalty_coef = 0;
  return cfg;
}

std::shared_ptr<const rl::PolicyLearner> learner_for(const Profile& p, const std::string& task,
                                                     const std::string& kind) {
  // Named defaults, not temporaries: GCC 12 reads the temporaries' vectors as
  // maybe uninitialized (a false -Wmaybe-uninitialized).
  static const rl::MopoConfig kMopo;
  static const rl::RamboConfig kRambo;
  static const rl::PlannerConfig kPlanner;
  static const rl::FinetuneConfig kFinetune;
  if (p.policy_method == "rambo")
    return rl::make_policy_learner("rambo", kMopo, rambo_for(p, task, kind), kPlanner, kFinetune);
  if (p.policy_method == "planner")
    return rl::make_policy_learner("planner", kMopo, kRambo, p.planner, kFinetune);
  if (p.policy_method == "finetune")
    return rl::make_policy_learner("finetune", kMopo, kRambo, kPlanner, finetune_for(p, task, kind));
  return rl::make_policy_learner(p.policy_method, mopo_for(p, task, kind), kRambo, kPlanner, kFinetune);
}

}  // namespace boms::loop
