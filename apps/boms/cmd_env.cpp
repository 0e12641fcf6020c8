// `boms env ...`: the MuJoCo tasks.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "core/rng.hpp"
#include "envs/env.hpp"
#include "envs/vec_env.hpp"
#include "rl/actor_file.hpp"

namespace boms::cli {

namespace {

struct EnvOptions {
  std::string task = "hopper";
  std::string policy = "random";
  int episodes = 10;
  double noise = 0.0, epsilon = 0.0;
  bool json = false, stochastic = false;
};

void env_info(const EnvOptions& o) {
  const auto& spec = envs::task_spec(o.task);
  auto model = envs::Model::load(spec);
  auto names = model->body_names();
  auto masses = model->body_masses();
  double total = 0;
  for (double m : masses) total += m;
  if (o.json) {
    nlohmann::json j = {{"task", spec.name},
                        {"obs_dim", spec.obs_dim},
                        {"act_dim", spec.act_dim},
                        {"dt", model->dt()},
                        {"frame_skip", spec.frame_skip},
                        {"nq", model->nq()},
                        {"nv", model->nv()},
                        {"max_episode_steps", spec.max_episode_steps},
                        {"total_mass", total},
                        {"asset", envs::asset_path(spec.asset)},
                        {"dataset_kinds", spec.kinds()}};
    for (std::size_t b = 0; b < names.size(); ++b) j["body_mass"][names[b]] = masses[b];
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("task %s (%s)\n", spec.name.c_str(), envs::asset_path(spec.asset).c_str());
  std::printf("obs_dim %d  act_dim %d  nq %d  nv %d\n", spec.obs_dim, spec.act_dim, model->nq(), model->nv());
  std::printf("dt %.4f s (timestep %.4f x frame_skip %d), episodes truncated at %d steps\n", model->dt(),
              model->dt() / spec.frame_skip, spec.frame_skip, spec.max_episode_steps);
  const std::string kinds = envs::name_list(spec.kinds());
  std::printf("dataset kinds: %s\n", kinds.empty() ? "none (no datasets)" : kinds.c_str());
  std::printf("compiled body masses (kg):\n");
  for (std::size_t b = 0; b < names.size(); ++b) std::printf("  %-12s %8.4f\n", names[b].c_str(), masses[b]);
  std::printf("  %-12s %8.4f\n", "total", total);
}

void env_rollout(const EnvOptions& o, std::uint64_t seed) {
  const auto& spec = envs::task_spec(o.task);
  auto model = envs::Model::load(spec);
  envs::BatchPolicy policy;
  if (o.policy == "random") {
    policy = envs::random_policy(core::stream_seed(seed, core::streams::env_random_policy));
  } else if (o.policy == "scripted") {
    policy = envs::scripted_policy(spec);
  } else {
    policy = rl::actor_file_policy(o.policy, spec.obs_dim, spec.act_dim, /*deterministic=*/!o.stochastic,
                                   core::stream_seed(seed, core::streams::env_policy_noise));
  }
  if (o.noise > 0 || o.epsilon > 0)
    policy = envs::noisy_policy(std::move(policy), o.noise,
                                core::stream_seed(seed, core::streams::env_action_noise), o.epsilon);
  envs::EpisodeStats st = envs::run_episodes(model, policy, o.episodes, seed);
  if (o.json) {
    nlohmann::json j = {
        {"task", spec.name},     {"policy", o.policy},    {"stochastic", o.stochastic},     {"seed", seed},
        {"returns", st.returns}, {"lengths", st.lengths}, {"mean_return", st.mean_return()}};
    if (spec.hooks) {
      j["successes"] = st.successes;
      j["success_rate"] = st.success_rate();
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s, policy %s, %d episodes, seed %llu\n", spec.name.c_str(), o.policy.c_str(), o.episodes,
              (unsigned long long)seed);
  std::printf("%8s  %12s  %8s  %-11s%s\n", "episode", "return", "length", "ended by",
              spec.hooks ? "  success" : "");
  for (int k = 0; k < o.episodes; ++k)
    std::printf("%8d  %12.2f  %8d  %-11s%s\n", k, st.returns[k], st.lengths[k],
                st.terminated[k] ? "termination" : "truncation",
                spec.hooks ? (st.successes[k] ? "  yes" : "  no") : "");
  std::printf("mean return %.2f (%s %.2f)\n", st.mean_return(), spec.score_name,
              envs::normalized_score(spec, st.mean_return()));
  if (spec.hooks) std::printf("success rate %.3f\n", st.success_rate());
}

}  // namespace

void register_env(CLI::App& app, const GlobalOptions& g) {
  auto* env = app.add_subcommand("env", "MuJoCo tasks: " + envs::name_list(envs::all_task_names()));
  env->require_subcommand(1);
  auto o = std::make_shared<EnvOptions>();
  auto* info = env->add_subcommand("info", "Dimensions, dt and compiled masses of a task");
  info->add_option("task", o->task, "hopper, walker2d or halfcheetah")->required();
  info->add_flag("--json", o->json, "Print JSON");
  info->callback([o] { env_info(*o); });
  auto* roll = env->add_subcommand("rollout", "Run episodes with a policy; print returns and lengths");
  roll->add_option("task", o->task, envs::name_list(envs::all_task_names()))->required();
  roll->add_option("--policy", o->policy,
                   "Policy to run: random, scripted (door), or an actor file (.pt) saved by boms "
                   "(deterministic unless --stochastic)")
      ->capture_default_str();
  roll->add_option("--episodes,-n", o->episodes, "Episodes")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  roll->add_option("--noise", o->noise, "Add N(0, noise^2) to every action value (clipped to [-1, 1])")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  roll->add_option("--epsilon", o->epsilon, "Replace an action by a uniform random one with this probability")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  roll->add_flag("--stochastic", o->stochastic, "Sample the actor's actions instead of tanh(mean)");
  roll->add_flag("--json", o->json, "Print JSON");
  roll->callback([o, &g] { env_rollout(*o, g.seed); });
}

}  // namespace boms::cli
