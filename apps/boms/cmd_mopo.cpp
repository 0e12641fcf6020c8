// `boms mopo train`: MOPO on one candidate, with periodic online evaluation.
#include <cstdio>
#include <memory>

#include "cli_common.hpp"
#include "core/log.hpp"
#include "data/d4rl_hdf5.hpp"
#include "dynamics/candidates.hpp"
#include "envs/vec_env.hpp"
#include "loop/profile.hpp"
#include "nn/threads.hpp"
#include "rl/mopo.hpp"
#include "rl/policy.hpp"

namespace boms::cli {

namespace {
struct MopoOptions {
  std::string manifest, dataset, profile = "quick", kind = "medium", out;
  int index = 0, epochs = 0, eval_every = 5, eval_episodes = 5;
};
}  // namespace

void register_mopo(CLI::App& app) {
  auto* m = app.add_subcommand("mopo", "MOPO policy learning on one candidate model");
  m->require_subcommand(1);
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
    nn::set_threads(globals().threads);
    auto set = dynamics::CandidateSet::load(o->manifest);
    auto raw = data::read_d4rl(o->dataset);
    data::check_dims(raw, set.obs_dim, set.act_dim, o->dataset, set.task);
    auto q = data::qlearning_view(raw);
    auto p = loop::load_profile(o->profile);
    auto cfg = loop::mopo_for(p, set.task, o->kind);
    if (o->epochs > 0) cfg.epochs = o->epochs;
    rl::Mopo mopo(set.task, q, dynamics::load_model(set, o->index), cfg, globals().seed);
    auto model = envs::Model::load(envs::task_spec(set.task));
    std::printf("epoch,updates,mean_return,penalty,rollout_survival\n");
    mopo.train([&](int epoch, const rl::MopoStats& st) {
      if (epoch % o->eval_every && epoch != cfg.epochs) return;
      auto ev = envs::run_episodes(model, rl::actor_policy(mopo.sac().actor(), true), o->eval_episodes, 1000 + epoch);
      std::printf("%d,%lld,%.1f,%.4f,%.3f\n", epoch, (long long)st.updates, ev.mean_return(), st.mean_penalty,
                  st.rollout_survival);
      std::fflush(stdout);
    });
    if (!o->out.empty()) mopo.sac().save_actor(o->out, {{"task", set.task}});
  });
}

}  // namespace boms::cli
