// `boms mopo train`: MOPO on one candidate, with periodic online evaluation.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

#include "cli_common.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidates.hpp"
#include "envs/vec_env.hpp"
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"
#include "nn/threads.hpp"
#include "rl/model_check.hpp"
#include "rl/mopo.hpp"
#include "rl/behavior.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

namespace boms::cli {

namespace {
struct MopoOptions {
  std::string manifest, dataset, profile = "quick", kind = "medium", out;
  int index = 0, epochs = 0, eval_every = 5, eval_episodes = 5;
  int save_every = 0, adv_every = 0, adv_steps = -1, bc_epochs = -1;
};

// What every command here starts from: the candidate set, its dataset (dims
// checked, raw and the qlearning view) and a profile.
struct Inputs {
  dynamics::CandidateSet set;
  data::Dataset raw, q;
  loop::Profile profile;
};
Inputs load_inputs(const std::string& manifest, const std::string& dataset, const std::string& profile) {
  nn::set_threads(globals().threads);
  Inputs in;
  in.set = dynamics::CandidateSet::load(manifest);
  in.raw = data::read_d4rl(dataset);
  data::check_dims(in.raw, in.set.obs_dim, in.set.act_dim, dataset, in.set.task);
  in.q = data::qlearning_view(in.raw);
  in.profile = loop::load_profile(profile);
  return in;
}

// `boms rambo train`: RAMBO from one candidate; the adversarially trained
// model and its policy are saved every --save-every epochs as candidates of a
// new manifest (OUT/manifest.json), so `boms run --candidates` runs BOMS on RAMBO.
void rambo_train(const MopoOptions& o) {
  namespace fs = std::filesystem;
  require(!o.out.empty(), "rambo train --out", "a folder for the candidates", "none");
  auto in = load_inputs(o.manifest, o.dataset, o.profile);
  auto& set = in.set;
  auto& q = in.q;
  auto& p = in.profile;
  rl::RamboConfig cfg = loop::rambo_for(p, set.task, o.kind);
  if (o.epochs > 0) cfg.policy.epochs = o.epochs;
  if (o.adv_every > 0) cfg.adv_every = o.adv_every;
  if (o.adv_steps >= 0) cfg.adv_steps = o.adv_steps;
  if (o.bc_epochs >= 0) cfg.bc_epochs = o.bc_epochs;
  const int save_every = o.save_every > 0 ? o.save_every : std::max(1, cfg.policy.epochs / 10);
  auto model = dynamics::load_model(set, o.index);
  rl::Rambo rambo(set.task, q, model, cfg, globals().seed);
  fs::create_directories(o.out);
  dynamics::CandidateSet out;
  out.task = set.task;
  out.dataset = set.dataset.empty() ? o.dataset : set.dataset;
  out.obs_dim = set.obs_dim;
  out.act_dim = set.act_dim;
  out.model = set.model;
  auto env = envs::Model::load(envs::task_spec(set.task));
  // Holdout MSE of a saved model: its elites' mean prediction on 1000 dataset transitions.
  auto gen = nn::make_generator(globals().seed ^ 0x77);
  auto idx = torch::randint(q.size(), {std::min<std::int64_t>(1000, q.size())}, gen, torch::kLong);
  auto take = [&](const std::vector<float>& v, int w) {
    return torch::from_blob(const_cast<float*>(v.data()), {q.size(), w}, torch::kFloat).index_select(0, idx);
  };
  auto ho = take(q.observations, q.obs_dim), ha = take(q.actions, q.act_dim), hn = take(q.next_observations, q.obs_dim);
  auto hr = torch::from_blob(q.rewards.data(), {q.size(), 1}, torch::kFloat).index_select(0, idx);
  std::printf("epoch,updates,mean_return,adv_loss,sl_loss,weighted_logp_change\n");
  rambo.train([&](int epoch, const rl::MopoStats& st, const rl::RamboAdvStats& a) {
    if (epoch % save_every == 0 || epoch == cfg.policy.epochs) {
      char name[64];
      std::snprintf(name, sizeof name, "epoch_%04d.pt", epoch);
      char pol[64];
      std::snprintf(pol, sizeof pol, "policy_%04d.pt", epoch);
      double mse;
      {
        torch::NoGradGuard ng;
        auto s = rambo.model()->mean_step(ho, ha);
        mse = torch::cat({s.next_obs - hn, s.reward - hr}, 1).pow(2).mean().item<double>();
      }
      dynamics::save_candidate(rambo.model(), (fs::path(o.out) / name).string(), set.candidates[o.index].seed, epoch, mse);
      rambo.sac().save_actor((fs::path(o.out) / pol).string(), {{"task", set.task}, {"rambo_epoch", std::to_string(epoch)}});
      dynamics::Candidate c;
      c.seed = set.candidates[o.index].seed;
      c.epoch = epoch;
      c.holdout_mse = mse;
      c.file = name;
      c.hash = dynamics::file_hash((fs::path(o.out) / name).string());
      c.policy = pol;
      out.candidates.push_back(c);
      out.save((fs::path(o.out) / "manifest.json").string());
    }
    if (epoch % o.eval_every && epoch != cfg.policy.epochs) return;
    auto ev = envs::run_episodes(env, rl::actor_policy(rambo.sac().actor(), true), o.eval_episodes, 1000 + epoch);
    std::printf("%d,%lld,%.1f,%.3g,%.4f,%.4f\n", epoch, (long long)st.updates, ev.mean_return(), a.adv_loss, a.sl_loss,
                a.weighted_logp_end - a.weighted_logp);
    std::fflush(stdout);
  });
  spdlog::info("{} RAMBO candidates in {}/manifest.json", out.size(), o.out);
}
}  // namespace

void register_mopo(CLI::App& app) {
  auto* m = app.add_subcommand("mopo", "MOPO policy learning on one candidate model");
  m->require_subcommand(1);
  register_mopo_curves(m);
  auto o = std::make_shared<MopoOptions>();
  auto* t = m->add_subcommand("train", "Train MOPO-SAC on candidate INDEX of a manifest; evaluate online every few epochs");
  t->add_option("--candidates", o->manifest, "Candidate manifest")->required();
  t->add_option("--index", o->index, "Candidate index")->capture_default_str();
  t->add_option("--dataset", o->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  t->add_option("--profile", o->profile, "Profile for the MOPO settings")->capture_default_str();
  t->add_option("--kind", o->kind, "Dataset kind, for the (h, lambda) defaults")->capture_default_str();
  t->add_option("--epochs", o->epochs, "Override the profile's epochs")->check(CLI::NonNegativeNumber);
  t->add_option("--eval-every", o->eval_every, "Epochs between evaluations")->check(CLI::PositiveNumber)->capture_default_str();
  t->add_option("--eval-episodes", o->eval_episodes, "Episodes per evaluation")->check(CLI::PositiveNumber)->capture_default_str();
  t->add_option("--out", o->out, "Save the final actor here");
  t->callback([o] {
    auto in = load_inputs(o->manifest, o->dataset, o->profile);
    auto& set = in.set;
    auto& q = in.q;
    auto& p = in.profile;
    auto cfg = loop::mopo_for(p, set.task, o->kind);
    if (o->epochs > 0) cfg.epochs = o->epochs;
    rl::Mopo mopo(set.task, q, dynamics::load_model(set, o->index), cfg, globals().seed);
    auto model = envs::Model::load(envs::task_spec(set.task));
    std::printf("epoch,updates,mean_return,mean_length,penalty,model_reward,rollout_survival,q_mean,q_std,alpha,seconds\n");
    const auto t0 = std::chrono::steady_clock::now();
    mopo.train([&](int epoch, const rl::MopoStats& st) {
      if (epoch % o->eval_every && epoch != cfg.epochs) return;
      auto ev = envs::run_episodes(model, rl::actor_policy(mopo.sac().actor(), true), o->eval_episodes, 1000 + epoch);
      double len = 0;
      for (int l : ev.lengths) len += double(l) / ev.lengths.size();
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%d,%lld,%.1f,%.1f,%.4f,%.4f,%.3f,%.2f,%.3f,%.4f,%.0f\n", epoch, (long long)st.updates, ev.mean_return(),
                  len, st.mean_penalty, st.mean_model_reward, st.rollout_survival, st.q_mean, st.q_std, st.alpha, secs);
      std::fflush(stdout);
    });
    if (!o->out.empty()) mopo.sac().save_actor(o->out, {{"task", set.task}});
  });

  // `boms mopo check`: does candidate INDEX know the states a policy visits?
  struct CheckOptions {
    std::string manifest, dataset, policy, cache, profile = "quick", kind = "medium";
    int index = 0, episodes = 5, horizon = 5;
    bool json = false;
  };
  auto ck = std::make_shared<CheckOptions>();
  auto* c = m->add_subcommand("check", "Run a policy for real and compare candidate INDEX's predictions with what happened");
  c->add_option("--candidates", ck->manifest, "Candidate manifest")->required();
  c->add_option("--index", ck->index, "Candidate index")->capture_default_str();
  c->add_option("--dataset", ck->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  c->add_option("--policy", ck->policy, "Actor file (default: the candidate's policy in --cache)");
  c->add_option("--cache", ck->cache, "Policy cache folder, e.g. runs/NAME/policies");
  c->add_option("--profile", ck->profile, "Profile of the cached policy")->capture_default_str();
  c->add_option("--kind", ck->kind, "Dataset kind of the cached policy")->capture_default_str();
  c->add_option("--episodes", ck->episodes, "Real episodes")->check(CLI::Range(1, 1000))->capture_default_str();
  c->add_option("--horizon", ck->horizon, "Open-loop window (steps)")->check(CLI::Range(1, 1000))->capture_default_str();
  c->add_flag("--json", ck->json, "JSON output");
  c->callback([ck] {
    auto in = load_inputs(ck->manifest, ck->dataset, ck->profile);
    auto& set = in.set;
    require(ck->index >= 0 && ck->index < set.size(), ck->manifest + ": --index", "in [0, " + std::to_string(set.size()) + ")",
            std::to_string(ck->index));
    std::string pf = ck->policy;
    if (pf.empty()) {
      if (ck->cache.empty()) throw InputError("boms mopo check", "--policy FILE or --cache DIR", "neither");
      loop::PolicyCache cache(ck->cache, set, in.q, loop::learner_for(in.profile, set.task, ck->kind), globals().seed);
      if (!cache.has(ck->index))
        throw InputError(ck->cache, "a cached policy for candidate " + std::to_string(ck->index) + " (profile " +
                                        ck->profile + ")", "none: " + cache.path(ck->index));
      pf = cache.path(ck->index);
    }
    auto actor = rl::load_actor_file(pf, set.obs_dim, set.act_dim);
    auto model = dynamics::load_model(set, ck->index);
    auto r = rl::check_model(set.task, model, actor, in.raw, ck->episodes, ck->horizon, globals().seed);
    if (ck->json) {
      nlohmann::json j = {{"candidate", ck->index}, {"policy", pf}, {"episodes", r.episodes}, {"horizon", r.horizon},
                          {"mean_return", r.mean_return}, {"mean_length", r.mean_length},
                          {"transitions", r.transitions}, {"rmse_policy", r.rmse_policy}, {"rmse_data", r.rmse_data},
                          {"penalty_policy", r.penalty_policy}, {"penalty_data", r.penalty_data},
                          {"reward_real", r.reward_real}, {"reward_model", r.reward_model},
                          {"real_terminals", r.real_terminals}, {"caught_terminals", r.caught_terminals},
                          {"false_terminals", r.false_terminals}, {"windows", r.windows},
                          {"windows_real_fall", r.windows_real_fall}, {"windows_model_fall", r.windows_model_fall},
                          {"windows_model_fall_no_real", r.windows_model_fall_no_real},
                          {"real_lengths", r.real_lengths}, {"model_lengths", r.model_lengths},
                          {"real_returns", r.real_returns}, {"model_returns", r.model_returns},
                          {"from_data_cap", r.from_data_cap}, {"from_data_lengths", r.from_data_lengths},
                          {"from_data_returns", r.from_data_returns}};
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("candidate %d, policy %s: %d episodes, mean return %.1f, mean length %.1f (%lld transitions)\n",
                ck->index, pf.c_str(), r.episodes, r.mean_return, r.mean_length, (long long)r.transitions);
    std::printf("%-10s %14s %14s\n", "output", "RMSE policy", "RMSE dataset");
    for (std::size_t k = 0; k < r.rmse_policy.size(); ++k) {
      std::string name = k + 1 == r.rmse_policy.size() ? "reward" : "obs[" + std::to_string(k) + "]";
      std::printf("%-10s %14.4f %14.4f\n", name.c_str(), r.rmse_policy[k], r.rmse_data[k]);
    }
    std::printf("penalty (max_k ||std_k||): policy %.4f, dataset %.4f\n", r.penalty_policy, r.penalty_data);
    std::printf("reward per step on the policy's transitions: real %.3f, model %.3f\n", r.reward_real, r.reward_model);
    std::printf("one step: %lld real terminations, %lld flagged by the model; %lld false flags\n",
                (long long)r.real_terminals, (long long)r.caught_terminals, (long long)r.false_terminals);
    std::printf("%d steps open loop: %lld windows, %lld with a real termination, %lld of them also in the model; "
                "%lld model terminations without a real one\n",
                r.horizon, (long long)r.windows, (long long)r.windows_real_fall, (long long)r.windows_model_fall,
                (long long)r.windows_model_fall_no_real);
    std::printf("closed loop from each episode's first state (model length capped at real + 100):\n");
    std::printf("%8s %12s %12s %12s %12s\n", "episode", "real length", "model length", "real return", "model return");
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
  });

  // `boms policies train`: fill a run's policy cache ahead of time, e.g. from
  // several processes at once (each skips policies already cached), so the
  // expensive part (one MOPO policy per candidate) uses every core.
  struct CacheOptions {
    std::string manifest, dataset, profile = "quick", kind = "medium", cache;
    bool reverse = false;
    int batch = 1;
  };
  auto co = std::make_shared<CacheOptions>();
  auto* pol = app.add_subcommand("policies", "MOPO policies of a candidate set, cached as boms run caches them");
  pol->require_subcommand(1);
  auto* pt = pol->add_subcommand("train", "Train every candidate's MOPO policy missing from a cache folder");
  pt->add_option("--candidates", co->manifest, "Candidate manifest")->required();
  pt->add_option("--dataset", co->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  pt->add_option("--profile", co->profile, "Profile for the MOPO settings (as the run's)")->capture_default_str();
  pt->add_option("--kind", co->kind, "Dataset kind, for MOPO's (h, lambda)")->capture_default_str();
  pt->add_option("--cache", co->cache, "Policy cache folder, e.g. runs/NAME/policies")->required();
  pt->add_flag("--reverse", co->reverse, "Go from the last candidate to the first (a second process)");
  pt->add_option("--batch", co->batch, "Train this many policies together as stacked networks (one process, one core)")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  pt->callback([co] {
    auto in = load_inputs(co->manifest, co->dataset, co->profile);
    auto& set = in.set;
    auto& q = in.q;
    auto& p = in.profile;
    loop::PolicyCache cache(co->cache, set, q, loop::learner_for(p, set.task, co->kind), globals().seed);
    for (int k = 0; k < set.size(); k += co->batch) {
      std::vector<int> chunk;
      for (int j = k; j < std::min(set.size(), k + co->batch); ++j) chunk.push_back(co->reverse ? set.size() - 1 - j : j);
      for (int i : cache.train_batch_unless_claimed(chunk))  // skips cached ones and those another process holds
        std::printf("candidate %d: %s\n", i, cache.path(i).c_str());
      std::fflush(stdout);
    }
  });

  struct EvalOptions {
    std::string manifest, dataset, profile = "quick", kind = "medium", cache, out;
    int episodes = 5;
  };
  auto eo = std::make_shared<EvalOptions>();
  auto* pe = pol->add_subcommand("eval", "Evaluate every cached policy online: the true spread of a candidate set");
  pe->add_option("--candidates", eo->manifest, "Candidate manifest")->required();
  pe->add_option("--dataset", eo->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  pe->add_option("--profile", eo->profile, "Profile of the cached MOPO policies")->capture_default_str();
  pe->add_option("--kind", eo->kind, "Dataset kind of the cached MOPO policies")->capture_default_str();
  pe->add_option("--cache", eo->cache, "Policy cache folder, e.g. runs/NAME/policies")->required();
  pe->add_option("--episodes", eo->episodes, "Episodes per policy")->check(CLI::Range(1, 10000))->capture_default_str();
  pe->add_option("--out", eo->out, "Write the table as CSV here");
  pe->callback([eo] {
    auto in = load_inputs(eo->manifest, eo->dataset, eo->profile);
    auto& set = in.set;
    auto& raw = in.raw;
    auto& q = in.q;
    auto& p = in.profile;
    loop::PolicyCache cache(eo->cache, set, q, loop::learner_for(p, set.task, eo->kind), globals().seed);
    loop::OnlineEvaluator ev(set.task, eo->episodes, globals().seed);
    std::string csv = "candidate,seed,epoch,holdout_mse,mean_return,returns\n";
    std::vector<double> means;
    for (int i = 0; i < set.size(); ++i) {
      if (!cache.has(i)) continue;
      auto r = ev.evaluate(cache.get_or_train(i), 3000000 + static_cast<std::uint64_t>(i));
      double m = 0;
      std::string rs;
      for (double x : r.returns) {
        m += x / r.returns.size();
        rs += (rs.empty() ? "" : " ") + std::to_string(x);
      }
      means.push_back(m);
      char line[256];
      std::snprintf(line, sizeof line, "%d,%d,%d,%.6g,%.2f,%s\n", i, set.candidates[i].seed, set.candidates[i].epoch,
                    set.candidates[i].holdout_mse, m, rs.c_str());
      csv += line;
    }
    std::printf("%s", csv.c_str());
    if (!eo->out.empty()) std::ofstream(eo->out) << csv;
    if (means.empty()) throw InputError(eo->cache, "at least one cached policy of this set and profile", "none");
    const auto sp = loop::spread_of(means);
    std::printf("# %zu of %d candidates have a policy: best %.1f, median %.1f, worst %.1f; dataset mean episode "
                "return %.1f\n",
                means.size(), set.size(), sp.best, sp.median, sp.worst, data::summarize(raw).mean_return);
  });

  auto* r = app.add_subcommand("rambo", "RAMBO: adversarial model training; its saved models are BOMS candidates");
  r->require_subcommand(1);
  auto ro = std::make_shared<MopoOptions>();
  auto* rt = r->add_subcommand("train", "RAMBO from candidate INDEX; saves model + policy pairs as a new candidate set");
  rt->add_option("--candidates", ro->manifest, "Manifest of the pretrained ensemble(s)")->required();
  rt->add_option("--index", ro->index, "Candidate to start from")->capture_default_str();
  rt->add_option("--dataset", ro->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  rt->add_option("--profile", ro->profile, "Profile for SAC sizes and step counts")->capture_default_str();
  rt->add_option("--kind", ro->kind, "Dataset kind, for RAMBO's adversarial weight")->capture_default_str();
  rt->add_option("--epochs", ro->epochs, "Override the profile's epochs")->check(CLI::NonNegativeNumber);
  rt->add_option("--save-every", ro->save_every, "Epochs between saved candidates (default: epochs / 10)")
      ->check(CLI::PositiveNumber);
  rt->add_option("--adv-every", ro->adv_every, "Policy updates between adversarial phases (default 1000)")
      ->check(CLI::PositiveNumber);
  rt->add_option("--adv-steps", ro->adv_steps, "Model steps per adversarial phase (default 1000)")
      ->check(CLI::NonNegativeNumber);
  rt->add_option("--bc-epochs", ro->bc_epochs, "Behavior-cloning epochs before training (default 50)")
      ->check(CLI::NonNegativeNumber);
  rt->add_option("--eval-every", ro->eval_every, "Epochs between evaluations")->check(CLI::PositiveNumber)->capture_default_str();
  rt->add_option("--eval-episodes", ro->eval_episodes, "Episodes per evaluation")->check(CLI::PositiveNumber)->capture_default_str();
  rt->add_option("--out", ro->out, "Folder for the RAMBO candidates (manifest.json, epoch_*.pt, policy_*.pt)")->required();
  rt->callback([ro] { rambo_train(*ro); });
}

}  // namespace boms::cli
