// `boms policies train|eval`: a candidate set's policies, cached as `boms run`
// caches them (loop/policy_cache.hpp, campaign/policy_eval.hpp).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>

#include "campaign/planner_influence.hpp"
#include "campaign/policy_eval.hpp"
#include "cli_common.hpp"
#include "cmd_inputs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "loop/evaluator.hpp"
#include "loop/policy_cache.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {

// The options of a command on a candidate set's cached policies (eval, influence).
struct CachedSet {
  std::string manifest, dataset, profile = "quick", kind = "medium", cache;
};

void add_cached_set_options(CLI::App* c, CachedSet& o, const std::string& what) {
  c->add_option("--candidates", o.manifest, "Candidate manifest")->required();
  c->add_option("--dataset", o.dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  c->add_option("--profile", o.profile, "Profile of the cached " + what)->capture_default_str();
  c->add_option("--kind", o.kind, "Dataset kind of the cached " + what)->capture_default_str();
  c->add_option("--cache", o.cache, "Policy cache folder, e.g. runs/NAME/policies")->required();
}

loop::PolicyCache open_cache(const CachedSet& o, const Inputs& in, std::uint64_t seed) {
  return loop::PolicyCache(o.cache, in.set, in.q,
                           loop::learner_for(in.profile, envs::task_spec(in.set.task), o.kind), seed,
                           in.profile.policy_seeds);
}

// `boms policies influence`: how much each planner candidate's action comes
// from its model (campaign/planner_influence.hpp), on cached policies only.
void register_policies_influence(CLI::App* pol, const GlobalOptions& g) {
  struct Options : CachedSet {
    std::string out;
    int states = 200;
  };
  auto o = std::make_shared<Options>();
  auto* c = pol->add_subcommand(
      "influence", "How much each cached planner policy's action comes from its model (against its noise)");
  add_cached_set_options(c, *o, "planner policies");
  c->add_option("--states", o->states, "Data states to plan at")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--out", o->out, "Write the result as JSON here");
  c->callback([o, &g] {
    auto in = load_inputs(o->manifest, o->dataset, o->profile);
    auto cache = open_cache(*o, in, g.seed);
    std::vector<std::shared_ptr<rl::Policy>> planners;
    std::vector<int> ids;
    for (int i = 0; i < in.set.size(); ++i)
      if (cache.has(i)) {
        planners.push_back(cache.get_or_train(i));  // cached: loaded, never trained
        ids.push_back(i);
      }
    if (planners.size() < 2)
      throw InputError(o->cache,
                       "cached policies of at least two candidates of this set and profile (`boms policies "
                       "train` makes them)",
                       std::to_string(planners.size()));
    const auto r = campaign::planner_influence(planners, ids, in.q, o->states, g.seed);
    std::printf("%s", campaign::influence_table(r).c_str());
    if (!o->out.empty()) {
      auto path = [](const std::string& p) {  // "~/" left unquoted, so a shell expands it
        const auto r = core::readable_path(p);
        return r.rfind("~/", 0) == 0 ? "~/" + shell_quote(r.substr(2)) : shell_quote(r);
      };
      const std::string command =
          "boms --seed " + std::to_string(g.seed) + " policies influence --candidates " + path(o->manifest) +
          " --dataset " + path(o->dataset) + " --profile " + path(o->profile) + " --kind " +
          shell_quote(o->kind) + " --cache " + path(o->cache) + " --states " + std::to_string(o->states);
      core::write_file_atomic(o->out, campaign::influence_json(r, command));
    }
  });
}

}  // namespace

void register_policies(CLI::App& app, const GlobalOptions& g) {
  // `boms policies train`: fill a run's policy cache ahead of time, e.g. from
  // several processes at once (each skips policies already cached), so the
  // expensive part (one MOPO policy per candidate) uses every core.
  struct CacheOptions {
    std::string manifest, dataset, profile = "quick", kind = "medium", cache;
    bool reverse = false;
    int batch = 1;
  };
  auto co = std::make_shared<CacheOptions>();
  auto* pol =
      app.add_subcommand("policies", "MOPO policies of a candidate set, cached as boms run caches them");
  pol->require_subcommand(1);
  auto* pt = pol->add_subcommand("train", "Train every candidate's MOPO policy missing from a cache folder");
  pt->add_option("--candidates", co->manifest, "Candidate manifest")->required();
  pt->add_option("--dataset", co->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  pt->add_option("--profile", co->profile, "Profile for the MOPO settings (as the run's)")
      ->capture_default_str();
  pt->add_option("--kind", co->kind, "Dataset kind, for MOPO's (h, lambda)")->capture_default_str();
  pt->add_option("--cache", co->cache, "Policy cache folder, e.g. runs/NAME/policies")->required();
  pt->add_flag("--reverse", co->reverse, "Go from the last candidate to the first (a second process)");
  pt->add_option("--batch", co->batch,
                 "Train this many policies together as stacked networks (one process, one core)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  pt->callback([co, &g] {
    auto in = load_inputs(co->manifest, co->dataset, co->profile);
    auto& set = in.set;
    auto& q = in.q;
    auto& p = in.profile;
    loop::PolicyCache cache(co->cache, set, q, loop::learner_for(p, envs::task_spec(set.task), co->kind),
                            g.seed, p.policy_seeds);
    for (int k = 0; k < set.size(); k += co->batch) {
      std::vector<int> chunk;
      for (int j = k; j < std::min(set.size(), k + co->batch); ++j)
        chunk.push_back(co->reverse ? set.size() - 1 - j : j);
      for (int i :
           cache.train_batch_unless_claimed(chunk))  // skips cached ones and those another process holds
        std::printf("candidate %d: %s\n", i, cache.path(i).c_str());
      std::fflush(stdout);
    }
  });

  struct EvalOptions : CachedSet {
    std::string out;
    int episodes = 5;
  };
  auto eo = std::make_shared<EvalOptions>();
  auto* pe =
      pol->add_subcommand("eval", "Evaluate every cached policy online: the true spread of a candidate set");
  add_cached_set_options(pe, *eo, "policies");
  pe->add_option("--episodes", eo->episodes, "Episodes per policy")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  pe->add_option("--out", eo->out, "Write the table as CSV here");
  pe->callback([eo, &g] {
    auto in = load_inputs(eo->manifest, eo->dataset, eo->profile);
    auto cache = open_cache(*eo, in, g.seed);
    loop::OnlineEvaluator ev(envs::task_spec(in.set.task), eo->episodes, g.seed);
    const auto rows = campaign::evaluate_cached_policies(cache, in.set, ev);
    const std::string csv = campaign::policy_returns_csv(rows, in.set);
    std::printf("%s", csv.c_str());
    if (!eo->out.empty()) core::write_file_atomic(eo->out, csv);
    if (rows.empty())
      throw InputError(eo->cache, "at least one cached policy of this set and profile", "none");
    std::vector<double> means;
    for (const auto& r : rows) means.push_back(r.mean);
    const auto sp = loop::spread_of(means);
    std::printf(
        "# %zu of %d candidates have a policy: best %.1f, median %.1f, worst %.1f; dataset mean episode "
        "return %.1f\n",
        means.size(), in.set.size(), sp.best, sp.median, sp.worst, data::summarize(in.raw).mean_return);
  });
  register_policies_influence(pol, g);
}

}  // namespace boms::cli
