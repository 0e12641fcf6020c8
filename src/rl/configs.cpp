// The [sac], [mopo], [rambo], [finetune], [behavior], [fqe] and [planner]
// tables: one key list per config (core::Fields), each key with its check.
#include "rl/configs.hpp"

#include "core/error.hpp"
#include "core/fields.hpp"
#include "dynamics/probabilistic_ensemble.hpp"

namespace boms::rl {

using core::above;
using core::at_least;
using core::between;
using core::Fields;

namespace {

const Fields<SacConfig>& sac_fields() {
  using C = SacConfig;
  static const Fields<C> f = Fields<C>()
                                 .add("hidden", &C::hidden, at_least(1).whole().says("positive integers"))
                                 .add("gamma", &C::gamma, between(0, 1, "()"))
                                 .add("tau", &C::tau, between(0, 1, "(]"))
                                 .add("actor_lr", &C::actor_lr, above(0))
                                 .add("critic_lr", &C::critic_lr, above(0))
                                 .add("alpha_lr", &C::alpha_lr, above(0))
                                 .add("init_alpha", &C::init_alpha, above(0))
                                 .add("auto_alpha", &C::auto_alpha)
                                 .add("target_entropy", &C::target_entropy)
                                 .add("cosine_steps", &C::cosine_steps, at_least(0))
                                 .add("batch_size", &C::batch_size, above(0))
                                 .add("n_critics", &C::n_critics, at_least(1))
                                 .add("eta", &C::eta, at_least(0))
                                 .add("critic_layer_norm", &C::critic_layer_norm);
  return f;
}

const Fields<MopoConfig>& mopo_fields() {
  using C = MopoConfig;
  static const Fields<C> f =
      Fields<C>()
          .add("epochs", &C::epochs, above(0))
          .add("steps_per_epoch", &C::steps_per_epoch, above(0))
          .add("rollout_freq", &C::rollout_freq, above(0))
          .add("rollout_batch", &C::rollout_batch, above(0))
          .add("rollout_length", &C::rollout_length, at_least(0).says(">= 0 (0: the task/kind default)"))
          .add("penalty_coef", &C::penalty_coef)  // < 0 (profiles): the task/kind default
          .one_of("penalty_kind", &C::penalty_kind, dynamics::ProbabilisticEnsembleImpl::penalty_kinds(),
                  dynamics::ProbabilisticEnsembleImpl::penalty_kind_list())
          .add("real_ratio", &C::real_ratio, between(0, 1))
          .add("model_retain_epochs", &C::model_retain_epochs, at_least(1));
  return f;
}

const Fields<RamboConfig>& rambo_fields() {
  using C = RamboConfig;
  static const Fields<C> f = Fields<C>()
                                 .add("bc_epochs", &C::bc_epochs, at_least(0))
                                 .add("bc_lr", &C::bc_lr, above(0))
                                 .add("bc_batch", &C::bc_batch, above(0))
                                 .add("adv_every", &C::adv_every, above(0))
                                 .add("adv_steps", &C::adv_steps, at_least(0))
                                 .add("adv_batch", &C::adv_batch, above(0))
                                 .add("adv_lr", &C::adv_lr, above(0))
                                 .add("adv_weight", &C::adv_weight)  // < 0: the task/kind default
                                 .add("logvar_coef", &C::logvar_coef, at_least(0));
  return f;
}

const Fields<FinetuneConfig>& finetune_fields() {
  using C = FinetuneConfig;
  static const Fields<C> f =
      Fields<C>()
          .one_of("base", &C::base, finetune_base_names())
          .add("bc_epochs", &C::bc_epochs, at_least(0))
          .add("bc_lr", &C::bc_lr, above(0))
          .add("bc_batch", &C::bc_batch, above(0))
          .add("base_updates", &C::base_updates, at_least(0))
          .add("updates", &C::updates, at_least(0).says(">= 0 (0: the base policy itself)"))
          .add("bc_weight", &C::bc_weight, at_least(0))
          .add(
              "rollout_length", [](C& c) -> int& { return c.tune.rollout_length; },
              at_least(0).says(">= 0 (0: the task/kind default)"))
          .add("penalty_coef", [](C& c) -> double& { return c.tune.penalty_coef; })
          .add(
              "real_ratio", [](C& c) -> double& { return c.tune.real_ratio; }, between(0, 1))
          .add(
              "rollout_freq", [](C& c) -> int& { return c.tune.rollout_freq; }, above(0))
          .add(
              "rollout_batch", [](C& c) -> int& { return c.tune.rollout_batch; }, above(0))
          .add(
              "model_retain_epochs", [](C& c) -> int& { return c.tune.model_retain_epochs; }, at_least(1))
          .add(
              "init_alpha", [](C& c) -> double& { return c.tune.sac.init_alpha; }, above(0))
          .add("critic_layer_norm", [](C& c) -> bool& { return c.tune.sac.critic_layer_norm; });
  return f;
}

const Fields<OnlineSacConfig>& online_sac_fields() {
  using C = OnlineSacConfig;
  static const Fields<C> f = Fields<C>()
                                 .add("total_steps", &C::total_steps, above(0))
                                 .add("start_steps", &C::start_steps, at_least(0))
                                 .add("update_after", &C::update_after, at_least(0))
                                 .add("buffer_size", &C::buffer_size, above(0))
                                 .add("eval_every", &C::eval_every, above(0))
                                 .add("eval_episodes", &C::eval_episodes, above(0))
                                 .add("checkpoint_every", &C::checkpoint_every, above(0));
  return f;
}

const Fields<FqeConfig>& fqe_fields() {
  using C = FqeConfig;
  static const Fields<C> f = Fields<C>()
                                 .add("hidden", &C::hidden, at_least(1).whole().says("positive integers"))
                                 .add("lr", &C::lr, above(0))
                                 .add("weight_decay", &C::weight_decay, at_least(0))
                                 .add("batch_size", &C::batch_size, above(0))
                                 .add("gamma", &C::gamma, between(0, 1, "()"))
                                 .add("tau", &C::tau, between(0, 1, "(]"))
                                 .add("updates", &C::updates, above(0));
  return f;
}

const Fields<PlannerConfig>& planner_fields() {
  using C = PlannerConfig;
  static const Fields<C> f =
      Fields<C>()
          .add("horizon", &C::horizon, between(1, 1000))
          .add("population", &C::population, between(1, 100000))
          .add("sigma", &C::sigma, at_least(0))
          .add("kappa", &C::kappa, at_least(0))
          .add("beta", &C::beta, between(0, 1))
          .add("penalty", &C::penalty, at_least(0))
          .add("hidden", &C::hidden, between(1, 65536).whole().says("widths in [1, 65536]"))
          .add("prior_updates", &C::prior_updates, at_least(0))
          .add("prior_batch", &C::prior_batch, at_least(1))
          .add("prior_lr", &C::prior_lr, above(0))
          .add("prior_top", &C::prior_top, between(0, 1, "(]"))
          .add("value_horizon", &C::value_horizon, at_least(1))
          .add("value_gamma", &C::value_gamma, between(0, 1, "(]"))
          .add("fqe_rows", &C::fqe_rows, at_least(1));
  return f;
}

// "<file>: <section>."
std::string where_of(const core::Config& t, const std::string& section) {
  return t.source() + ": " + section + ".";
}

SacConfig read_sac(const core::Config& t, const std::string& section, SacConfig c) {
  c = sac_fields().read(t, section, c);
  const std::string w = where_of(t, section);
  require_config(!c.hidden.empty(), w + "hidden", "at least one layer width", "[]");
  require_config(c.eta == 0 || c.n_critics >= 2, w + "eta", "0 unless n_critics >= 2",
                 std::to_string(c.eta) + " with n_critics " + std::to_string(c.n_critics));
  return c;
}

MopoConfig read_mopo(const core::Config& t, const std::string& section, MopoConfig c) {
  c.sac = read_sac(t.section("sac"), section + ".sac", c.sac);
  return mopo_fields().read(t, section, c);
}

}  // namespace

SacConfig sac_config_from_toml(const core::Config& t, SacConfig c) { return read_sac(t, "sac", c); }

MopoConfig mopo_config_from_toml(const core::Config& t, MopoConfig c) { return read_mopo(t, "mopo", c); }

RamboConfig rambo_config_from_toml(const core::Config& t, RamboConfig c) {
  c.policy = read_mopo(t, "rambo", c.policy);  // the policy's keys sit in [rambo] itself
  return rambo_fields().read(t, "rambo", c);
}

FinetuneConfig finetune_config_from_toml(const core::Config& t, FinetuneConfig c) {
  return finetune_fields().read(t, "finetune", c);
}

OnlineSacConfig online_sac_config_from_toml(const core::Config& t, OnlineSacConfig c) {
  c.sac = read_sac(t.section("sac"), "behavior.sac", c.sac);
  return online_sac_fields().read(t, "behavior", c);
}

FqeConfig fqe_config_from_toml(const core::Config& t, FqeConfig c) {
  c = fqe_fields().read(t, "fqe", c);
  require_config(!c.hidden.empty(), where_of(t, "fqe") + "hidden", "at least one layer width", "[]");
  return c;
}

PlannerConfig planner_config_from_toml(const core::Config& t, PlannerConfig c) {
  c = planner_fields().read(t, "planner", c);
  require_config(!c.hidden.empty(), where_of(t, "planner") + "hidden", "at least one layer width", "[]");
  return c;
}

}  // namespace boms::rl
