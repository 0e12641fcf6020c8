// `boms behavior train TASK`: SAC online in the true environment.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "core/config.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "envs/task.hpp"
#include "nn/threads.hpp"
#include "rl/online_sac.hpp"

namespace boms::cli {

namespace {

struct BehaviorOptions {
  std::string task;
  std::string out;
  std::string config;
  std::int64_t steps = 0;
  std::int64_t eval_every = 0;
  int eval_episodes = 0;
  int width = 0;
};

void behavior_train(const BehaviorOptions& o) {
  nn::set_threads(globals().threads);
  rl::OnlineSacConfig cfg;
  if (!o.config.empty()) {
    auto c = core::Config::load_file(o.config);
    cfg = rl::online_sac_config_from_toml(c.section("behavior"), cfg);
    c.check_all_used();
  }
  if (o.steps > 0) cfg.total_steps = o.steps;
  if (o.eval_every > 0) cfg.eval_every = o.eval_every;
  if (o.eval_episodes > 0) cfg.eval_episodes = o.eval_episodes;
  if (o.width > 0) cfg.sac.hidden = {o.width, o.width};
  const auto& spec = envs::task_spec(o.task);
  std::string out = o.out.empty() ? "runs/behavior-" + spec.name : o.out;
  std::filesystem::create_directories(out);
  rl::OnlineSacTrainer tr(spec.name, cfg, globals().seed, out);
  core::Progress progress("behavior " + spec.name, cfg.total_steps, "steps");
  tr.run([&](std::int64_t step, const rl::EvalPoint* e) {
    progress.set(step);
    if (e) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "eval %.1f (normalized %.1f)", e->mean_return, e->normalized);
      progress.note(buf);
      spdlog::info("{} step {}: eval return {:.1f} +- {:.1f}, normalized {:.1f}, alpha {:.3f}, {:.0f}s, critic loss {:.3f}", spec.name, step,
                   e->mean_return, e->std_return, e->normalized, e->alpha, e->wall_seconds, e->critic_loss);
    }
  });
  progress.finish();
  std::printf("done: %s, learning curve %s/curve.csv, policies %s/policies/\n", spec.name.c_str(), out.c_str(),
              out.c_str());
}

}  // namespace

void register_behavior(CLI::App& app) {
  auto* b = app.add_subcommand("behavior", "Behavior policies: SAC trained online in the true environment");
  b->require_subcommand(1);
  auto o = std::make_shared<BehaviorOptions>();
  auto* t = b->add_subcommand("train", "Train SAC online; evaluate, log a CSV curve, checkpoint, resume");
  t->add_option("task", o->task, "hopper, walker2d, halfcheetah or inverted_pendulum")->required();
  t->add_option("--out", o->out, "Output directory (default runs/behavior-TASK); an existing checkpoint resumes");
  t->add_option("--config", o->config, "TOML file with a [behavior] table (and [behavior.sac])");
  t->add_option("--steps", o->steps, "Total environment steps")->check(CLI::PositiveNumber);
  t->add_option("--eval-every", o->eval_every, "Steps between evaluations")->check(CLI::PositiveNumber);
  t->add_option("--eval-episodes", o->eval_episodes, "Deterministic episodes per evaluation")->check(CLI::PositiveNumber);
  t->add_option("--width", o->width, "Hidden width of actor and critics (2 layers)")->check(CLI::PositiveNumber);
  t->callback([o] { behavior_train(*o); });
}

}  // namespace boms::cli
