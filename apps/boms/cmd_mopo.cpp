// `boms mopo train|check`: MOPO on one candidate with periodic online
// evaluation, and the model check of a policy (campaign/model_check.hpp).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "campaign/learning_curves.hpp"
#include "campaign/model_check.hpp"
#include "cli_common.hpp"
#include "cmd_inputs.hpp"
#include "core/error.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {

struct MopoOptions {
  std::string manifest, dataset, profile = "quick", kind = "medium", out;
  int index = 0, epochs = 0, eval_every = 5, eval_episodes = 5;
};

struct CheckOptions {
  std::string manifest, dataset, policy, cache, profile = "quick", kind = "medium";
  int index = 0, episodes = 5, horizon = 5;
  bool json = false;
};

void print_check_json(const CheckOptions* ck, const std::string& pf, const campaign::ModelCheck& r) {
  nlohmann::json j = {{"candidate", ck->index},
                      {"policy", pf},
                      {"episodes", r.episodes},
                      {"horizon", r.horizon},
                      {"mean_return", r.mean_return},
                      {"mean_length", r.mean_length},
                      {"transitions", r.transitions},
                      {"rmse_policy", r.rmse_policy},
                      {"rmse_data", r.rmse_data},
                      {"penalty_policy", r.penalty_policy},
                      {"penalty_data", r.penalty_data},
                      {"penalty_obs_policy", r.penalty_obs_policy},
                      {"penalty_obs_data", r.penalty_obs_data},
                      {"reward_real", r.reward_real},
                      {"reward_model", r.reward_model},
                      {"real_terminals", r.real_terminals},
                      {"caught_terminals", r.caught_terminals},
                      {"false_terminals", r.false_terminals},
                      {"windows", r.windows},
                      {"windows_real_fall", r.windows_real_fall},
                      {"windows_model_fall", r.windows_model_fall},
                      {"windows_model_fall_no_real", r.windows_model_fall_no_real},
                      {"real_lengths", r.real_lengths},
                      {"model_lengths", r.model_lengths},
                      {"real_returns", r.real_returns},
                      {"model_returns", r.model_returns},
                      {"from_data_cap", r.from_data_cap},
                      {"from_data_lengths", r.from_data_lengths},
                      {"from_data_returns", r.from_data_returns}};
  std::printf("%s\n", j.dump(2).c_str());
}

void print_check(const CheckOptions* ck, const std::string& pf, const campaign::ModelCheck& r) {
  std::printf("candidate %d, policy %s: %d episodes, mean return %.1f, mean length %.1f (%lld transitions)\n",
              ck->index, pf.c_str(), r.episodes, r.mean_return, r.mean_length, (long long)r.transitions);
  std::printf("%-10s %14s %14s\n", "output", "RMSE policy", "RMSE dataset");
  for (std::size_t k = 0; k < r.rmse_policy.size(); ++k) {
    std::string name = k + 1 == r.rmse_policy.size() ? "reward" : "obs[" + std::to_string(k) + "]";
    std::printf("%-10s %14.4f %14.4f\n", name.c_str(), r.rmse_policy[k], r.rmse_data[k]);
  }
  std::printf("penalty (max_k ||std_k||): policy %.4f, dataset %.4f\n", r.penalty_policy, r.penalty_data);
  std::printf("penalty over the next-state dims only (aleatoric_obs): policy %.5f, dataset %.5f\n",
              r.penalty_obs_policy, r.penalty_obs_data);
  std::printf("reward per step on the policy's transitions: real %.3f, model %.3f\n", r.reward_real,
              r.reward_model);
  std::printf("one step: %lld real terminations, %lld flagged by the model; %lld false flags\n",
              (long long)r.real_terminals, (long long)r.caught_terminals, (long long)r.false_terminals);
  std::printf(
      "%d steps open loop: %lld windows, %lld with a real termination, %lld of them also in the model; "
      "%lld model terminations without a real one\n",
      r.horizon, (long long)r.windows, (long long)r.windows_real_fall, (long long)r.windows_model_fall,
      (long long)r.windows_model_fall_no_real);
  std::printf("closed loop from each episode's first state (model length capped at real + 100):\n");
  std::printf("%8s %12s %12s %12s %12s\n", "episode", "real length", "model length", "real return",
              "model return");
  for (std::size_t e = 0; e < r.real_lengths.size(); ++e)
    std::printf("%8zu %12d %12d %12.1f %12.1f\n", e, r.real_lengths[e], r.model_lengths[e], r.real_returns[e],
                r.model_returns[e]);
  if (!r.from_data_lengths.empty()) {
    int full = 0;
    std::string ls;
    double per_step = 0, steps = 0;
    for (std::size_t k = 0; k < r.from_data_lengths.size(); ++k) {
      full += r.from_data_lengths[k] >= r.from_data_cap;
      ls += " " + std::to_string(r.from_data_lengths[k]);
      per_step += r.from_data_returns[k];
      steps += r.from_data_lengths[k];
    }
    double reset_steps = 0, reset_ret = 0;
    for (std::size_t e = 0; e < r.real_lengths.size(); ++e) {
      reset_steps += r.real_lengths[e];
      reset_ret += r.real_returns[e];
    }
    std::printf("real episodes started from %zu dataset states: %d of them reach %d steps; lengths%s\n",
                r.from_data_lengths.size(), full, r.from_data_cap, ls.c_str());
    std::printf("real reward per step: %.3f from dataset states, %.3f from reset states\n", per_step / steps,
                reset_ret / reset_steps);
  }
}

void run_check(const CheckOptions* ck, std::uint64_t seed) {
  auto in = load_inputs(ck->manifest, ck->dataset, ck->profile);
  auto& set = in.set;
  require(ck->index >= 0 && ck->index < set.size(), ck->manifest + ": --index",
          "in [0, " + std::to_string(set.size()) + ")", std::to_string(ck->index));
  std::string pf = ck->policy;
  if (pf.empty()) {
    if (ck->cache.empty()) throw InputError("boms mopo check", "--policy FILE or --cache DIR", "neither");
    loop::PolicyCache cache(ck->cache, set, in.q,
                            loop::learner_for(in.profile, envs::task_spec(set.task), ck->kind), seed,
                            in.profile.policy_seeds);
    if (!cache.has(ck->index))
      throw InputError(
          ck->cache,
          "a cached policy for candidate " + std::to_string(ck->index) + " (profile " + ck->profile + ")",
          "none: " + cache.path(ck->index));
    pf = cache.path(ck->index);
  }
  auto r = campaign::check_candidate_policy(set, ck->index, pf, in.raw, ck->episodes, ck->horizon, seed);
  if (ck->json) return print_check_json(ck, pf, r);
  print_check(ck, pf, r);
}

}  // namespace

void register_mopo(CLI::App& app, const GlobalOptions& g) {
  auto* m = app.add_subcommand("mopo", "MOPO policy learning on one candidate model");
  m->require_subcommand(1);
  register_mopo_curves(m);
  auto o = std::make_shared<MopoOptions>();
  auto* t = m->add_subcommand(
      "train", "Train MOPO-SAC on candidate INDEX of a manifest; evaluate online every few epochs");
  t->add_option("--candidates", o->manifest, "Candidate manifest")->required();
  t->add_option("--index", o->index, "Candidate index")->capture_default_str();
  t->add_option("--dataset", o->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  t->add_option("--profile", o->profile, "Profile for the MOPO settings")->capture_default_str();
  t->add_option("--kind", o->kind, "Dataset kind, for the (h, lambda) defaults")->capture_default_str();
  t->add_option("--epochs", o->epochs, "Override the profile's epochs")->check(CLI::NonNegativeNumber);
  t->add_option("--eval-every", o->eval_every, "Epochs between evaluations")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  t->add_option("--eval-episodes", o->eval_episodes, "Episodes per evaluation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  t->add_option("--out", o->out, "Save the final actor here");
  t->callback([o, &g] {
    campaign::CurveOptions c;
    c.manifest = o->manifest;
    c.dataset = o->dataset;
    c.profile = o->profile;
    c.kind = o->kind;
    c.epochs = o->epochs;
    c.eval_every = o->eval_every;
    c.eval_episodes = o->eval_episodes;
    std::printf(
        "epoch,updates,mean_return,mean_length,penalty,model_reward,rollout_survival,q_mean,q_std,alpha,"
        "seconds\n");
    campaign::mopo_train_curve(c, o->index, g.seed, o->out, [](const campaign::CurveRow& r) {
      std::printf("%d,%lld,%.1f,%.1f,%.4f,%.4f,%.3f,%.2f,%.3f,%.4f,%.0f\n", r.epoch, (long long)r.updates,
                  r.mean_return, r.mean_length, r.penalty, r.model_reward, r.survival, r.q_mean, r.q_std,
                  r.alpha, r.seconds);
      std::fflush(stdout);
    });
  });

  // `boms mopo check`: does candidate INDEX know the states a policy visits?
  auto ck = std::make_shared<CheckOptions>();
  auto* c = m->add_subcommand(
      "check", "Run a policy for real and compare candidate INDEX's predictions with what happened");
  c->add_option("--candidates", ck->manifest, "Candidate manifest")->required();
  c->add_option("--index", ck->index, "Candidate index")->capture_default_str();
  c->add_option("--dataset", ck->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  c->add_option("--policy", ck->policy, "Actor file (default: the candidate's policy in --cache)");
  c->add_option("--cache", ck->cache, "Policy cache folder, e.g. runs/NAME/policies");
  c->add_option("--profile", ck->profile, "Profile of the cached policy")->capture_default_str();
  c->add_option("--kind", ck->kind, "Dataset kind of the cached policy")->capture_default_str();
  c->add_option("--episodes", ck->episodes, "Real episodes")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  c->add_option("--horizon", ck->horizon, "Open-loop window (steps)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  c->add_flag("--json", ck->json, "JSON output");
  c->callback([ck, &g] { run_check(ck.get(), g.seed); });
}

}  // namespace boms::cli
