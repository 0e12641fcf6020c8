#include "loop/profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"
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

namespace {
// The profile's own tables: [data], [candidates], [policy], [distance], [run].
const core::Fields<Profile>& data_fields() {
  static const auto f = core::Fields<Profile>().add("size", &Profile::data_size, core::above(0));
  return f;
}

const core::Fields<Profile>& candidates_fields() {
  using core::above;
  static const auto f = core::Fields<Profile>()
                            .add("seeds", &Profile::seeds, above(0))
                            .add("keep_last", &Profile::keep_last, above(0));
  return f;
}

const core::Fields<Profile>& policy_fields() {
  static const auto f =
      core::Fields<Profile>()
          .one_of("method", &Profile::policy_method, rl::policy_learner_names())
          .choice(
              "seeds", &Profile::policy_seeds,
              [](const std::string& s) { return policy_seeds_from_name(s, "policy.seeds"); },
              policy_seeds_name);
  return f;
}

const core::Fields<Profile>& distance_fields() {
  using P = Profile;
  using namespace core;
  static const auto f = Fields<P>()
                            .add(
                                "states", [](P& p) -> int& { return p.distance.states; }, above(0))
                            .add(
                                "alpha", [](P& p) -> double& { return p.distance.alpha; }, at_least(0))
                            .add(
                                "multistep_states", [](P& p) -> int& { return p.distance.multistep_states; },
                                at_least(0).says("in [0, distance.states] (0: all the states)"));
  return f;
}

const core::Fields<Profile>& run_fields() {
  using P = Profile;
  using namespace core;
  static const auto f = Fields<P>()
                            .add("T", &P::iterations, above(0))
                            .add("episodes", &P::episodes, above(0))
                            .add("policy_batch", &P::policy_batch, at_least(1))
                            .add("device", &P::device)
                            .add("oracle", &P::oracle);
  return f;
}
}  // namespace

Profile load_profile(const std::string& name_or_path) {
  std::string path = profile_path(name_or_path);
  auto c = core::Config::load_file(path);
  Profile p;
  p.name = fs::path(path).stem().string();
  p.source = path;
  p = data_fields().read(c.section("data"), "data", p);
  p.dynamics = dynamics::ensemble_config_from_toml(c.section("dynamics"), p.dynamics);
  p = candidates_fields().read(c.section("candidates"), "candidates", p);
  p = policy_fields().read(c.section("policy"), "policy", p);
  p.mopo.rollout_length = 0;
  p.mopo.penalty_coef = -1;
  p.mopo = rl::mopo_config_from_toml(c.section("mopo"), p.mopo);
  p.fqe = rl::fqe_config_from_toml(c.section("fqe"), p.fqe);
  p.planner = rl::planner_config_from_toml(c.section("planner"), p.planner);
  p.finetune.tune = p.mopo;
  p.finetune = rl::finetune_config_from_toml(c.section("finetune"), p.finetune);
  p = distance_fields().read(c.section("distance"), "distance", p);
  p = run_fields().read(c.section("run"), "run", p);
  p.select = select::config_from_toml(c.section("select"));
  c.check_all_used();
  require_config(p.distance.multistep_states <= p.distance.states, path + ": distance.multistep_states",
                 "in [0, distance.states] (0: all the states)", std::to_string(p.distance.multistep_states));
  nn::set_device_default(p.device, path + ": run.device");  // unless --device chose one
  return p;
}

rl::MopoConfig mopo_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind) {
  rl::MopoConfig m = p.mopo;
  if (m.rollout_length <= 0 || m.penalty_coef < 0) {
    auto [h, lambda] = rl::mopo_defaults(task, kind);
    if (m.rollout_length <= 0) m.rollout_length = h;
    if (m.penalty_coef < 0) m.penalty_coef = lambda;
  }
  return m;
}

rl::FinetuneConfig finetune_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind) {
  rl::FinetuneConfig f = p.finetune;
  if (f.tune.rollout_length <= 0 || f.tune.penalty_coef < 0) {
    auto [h, lambda] = rl::mopo_defaults(task, kind);
    if (f.tune.rollout_length <= 0) f.tune.rollout_length = h;
    if (f.tune.penalty_coef < 0) f.tune.penalty_coef = lambda;
  }
  return f;
}

rl::RamboConfig rambo_for(const Profile& p, const envs::TaskSpec& task, const std::string& kind) {
  rl::RamboConfig cfg = rl::rambo_defaults(task, kind);
  const auto d = cfg.policy;
  cfg.policy = p.mopo;  // the profile's SAC sizes and step counts, RAMBO's rollout settings
  cfg.policy.real_ratio = d.real_ratio;
  cfg.policy.rollout_freq = d.rollout_freq;
  cfg.policy.rollout_length = d.rollout_length;
  cfg.policy.penalty_coef = 0;
  return cfg;
}

std::shared_ptr<const rl::PolicyLearner> learner_for(const Profile& p, const envs::TaskSpec& task,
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
