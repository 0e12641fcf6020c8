// `boms rambo train`: RAMBO from one candidate (or several, one after the
// other, each into OUT/start-I with one manifest over all); the adversarially
// trained model and its policy are saved every --save-every epochs as
// candidates of a new manifest (campaign/rambo_candidates.hpp).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "campaign/rambo_candidates.hpp"
#include "cli_common.hpp"
#include "cmd_inputs.hpp"
#include "core/error.hpp"
#include "loop/profile.hpp"

namespace boms::cli {

namespace {

struct RamboOptions {
  std::string manifest, dataset, profile = "quick", kind = "medium", out;
  std::vector<int> indices{0};
  int epochs = 0, eval_every = 5, eval_episodes = 5;
  int save_every = 0, adv_every = 0, adv_steps = -1, bc_epochs = -1;
};

void rambo_train(const RamboOptions& o, std::uint64_t seed) {
  require(!o.out.empty(), "rambo train --out", "a folder for the candidates", "none");
  auto in = load_inputs(o.manifest, o.dataset, o.profile);
  for (int index : o.indices)
    require(index >= 0 && index < in.set.size(), o.manifest + ": --index",
            "in [0, " + std::to_string(in.set.size()) + ")", std::to_string(index));
  rl::RamboConfig cfg = loop::rambo_for(in.profile, envs::task_spec(in.set.task), o.kind);
  if (o.epochs > 0) cfg.policy.epochs = o.epochs;
  if (o.adv_every > 0) cfg.adv_every = o.adv_every;
  if (o.adv_steps >= 0) cfg.adv_steps = o.adv_steps;
  if (o.bc_epochs >= 0) cfg.bc_epochs = o.bc_epochs;
  const int save_every = o.save_every > 0 ? o.save_every : std::max(1, cfg.policy.epochs / 10);
  const bool starts = o.indices.size() > 1;
  std::printf("%sepoch,updates,mean_return,adv_loss,sl_loss,weighted_logp_change\n", starts ? "start," : "");
  auto print = [starts](int index, const campaign::RamboEpoch& e) {
    if (starts) std::printf("%d,", index);
    std::printf("%d,%lld,%.1f,%.3g,%.4f,%.4f\n", e.epoch, (long long)e.updates, e.mean_return, e.adv.adv_loss,
                e.adv.sl_loss, e.adv.weighted_logp_end - e.adv.weighted_logp);
    std::fflush(stdout);
  };
  if (!starts) {
    const int index = o.indices[0];
    campaign::train_rambo_candidates(in.set, index, in.q, cfg, o.out, save_every, o.eval_every,
                                     o.eval_episodes, seed,
                                     [&](const campaign::RamboEpoch& e) { print(index, e); });
    return;
  }
  campaign::train_rambo_candidate_starts(in.set, o.indices, in.q, cfg, o.out, save_every, o.eval_every,
                                         o.eval_episodes, seed, print);
}

}  // namespace

void register_rambo(CLI::App& app, const GlobalOptions& g) {
  auto* r =
      app.add_subcommand("rambo", "RAMBO: adversarial model training; its saved models are BOMS candidates");
  r->require_subcommand(1);
  auto ro = std::make_shared<RamboOptions>();
  auto* rt = r->add_subcommand(
      "train", "RAMBO from candidate INDEX; saves model + policy pairs as a new candidate set");
  rt->add_option("--candidates", ro->manifest, "Manifest of the pretrained ensemble(s)")->required();
  rt->add_option("--index", ro->indices,
                 "Candidate(s) to start from; several (0,10,20) train one after the other into OUT/start-I, "
                 "with one manifest over all, and a rerun skips the finished starts")
      ->delimiter(',')
      ->capture_default_str();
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
  rt->add_option("--eval-every", ro->eval_every, "Epochs between evaluations")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  rt->add_option("--eval-episodes", ro->eval_episodes, "Episodes per evaluation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  rt->add_option("--out", ro->out, "Folder for the RAMBO candidates (manifest.json, epoch_*.pt, policy_*.pt)")
      ->required();
  rt->callback([ro, &g] { rambo_train(*ro, g.seed); });
}

}  // namespace boms::cli
