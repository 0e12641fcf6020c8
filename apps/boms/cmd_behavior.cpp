// `boms behavior train TASK`: SAC online in the true environment.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "datagen/behavior.hpp"
#include "datagen/datasets.hpp"
#include "envs/task.hpp"
#include "rl/actor_file.hpp"

namespace boms::cli {

namespace {

struct BehaviorOptions {
  std::string task;
  std::string out;
  std::string config;
  std::string run_dir;  // export: the run to read
  std::string to;       // export: destination folder
  std::int64_t steps = 0;
  std::int64_t until =
      0;  // export-replay: the last step replayed (0 = where the run reaches the medium return)
  std::int64_t eval_every = 0;
  int eval_episodes = 0;
  int width = 0;
};

void behavior_train(const BehaviorOptions& o, std::uint64_t seed) {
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
  core::Progress progress("behavior " + spec.name, cfg.total_steps, "steps");
  datagen::train_behavior(spec, cfg, seed, out, [&](std::int64_t step, const rl::EvalPoint* e) {
    progress.set(step);
    if (e) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "eval %.1f (normalized %.1f)", e->mean_return, e->normalized);
      progress.note(buf);
      spdlog::info(
          "{} step {}: eval return {:.1f} +- {:.1f}, normalized {:.1f}, alpha {:.3f}, {:.0f}s, critic "
          "loss {:.3f}",
          spec.name, step, e->mean_return, e->std_return, e->normalized, e->alpha, e->wall_seconds,
          e->critic_loss);
    }
  });
  progress.finish();
  std::printf("done: %s, learning curve %s/curve.csv, policies %s/policies/\n", spec.name.c_str(),
              out.c_str(), out.c_str());
}

void behavior_export(const BehaviorOptions& o) {
  const auto& spec = envs::task_spec(o.task);
  std::string run = o.run_dir.empty() ? "runs/behavior-" + spec.name : o.run_dir;
  auto curve = rl::read_curve_csv(run + "/curve.csv");
  auto choice = datagen::choose_behavior_checkpoints(curve, run + "/curve.csv");
  std::string to = o.to.empty() ? "assets/behavior" : o.to;
  std::filesystem::create_directories(to);
  auto copy = [&](const rl::EvalPoint& e, const std::string& kind) {
    std::string src = run + "/policies/step_" + std::to_string(e.step) + ".pt";
    std::string dst = to + "/" + spec.name + "-" + kind + ".pt";
    if (!std::filesystem::exists(src))
      throw IoError(src, "the saved policy of that evaluation", "no such file");
    std::filesystem::copy_file(src, dst, std::filesystem::copy_options::overwrite_existing);
  };
  copy(choice.expert, "expert");
  copy(choice.medium, "medium");
  std::filesystem::copy_file(run + "/curve.csv", to + "/" + spec.name + "-curve.csv",
                             std::filesystem::copy_options::overwrite_existing);
  auto point = [&](const rl::EvalPoint& e) {
    return nlohmann::json{{"step", e.step},
                          {"mean_return", e.mean_return},
                          {"std_return", e.std_return},
                          {"normalized_score", e.normalized},
                          {"wall_seconds", e.wall_seconds}};
  };
  nlohmann::json j = {{"task", spec.name},
                      {"expert", point(choice.expert)},
                      {"medium", point(choice.medium)},
                      {"trained_steps", curve.back().step},
                      {"eval_episodes_per_point", "see configs/behavior.toml"}};
  core::write_file_atomic(to + "/" + spec.name + ".json", j.dump(2) + "\n");
  std::printf(
      "%s: expert step %lld return %.1f (normalized %.1f); medium step %lld return %.1f (normalized %.1f)\n",
      spec.name.c_str(), (long long)choice.expert.step, choice.expert.mean_return, choice.expert.normalized,
      (long long)choice.medium.step, choice.medium.mean_return, choice.medium.normalized);
}

// The committed behavior choice (boms behavior export): its medium checkpoint's step is required.
nlohmann::json read_behavior_choice(const std::string& info) {
  nlohmann::json j;
  std::ifstream in(info);
  if (!in)
    throw IoError(info, "the committed behavior choice (boms behavior export)", "cannot open the file");
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(info, "the committed behavior choice (JSON)",
                     std::string("unparsable JSON: ") + e.what());
  }
  if (!j.contains("medium") || !j["medium"].contains("step") || !j["medium"]["step"].is_number_integer())
    throw InputError(info + ": medium.step", "the medium checkpoint's step", "none");
  return j;
}

// The first evaluation of the run at or above `medium_return`: where medium-replay's buffer ends.
std::int64_t replay_end(const std::vector<rl::EvalPoint>& curve, double medium_return, const std::string& run,
                        const std::string& info, const std::string& task) {
  for (const auto& e : curve)
    if (e.mean_return >= medium_return) return e.step;
  double best = curve.empty() ? 0.0 : curve.front().mean_return;
  for (const auto& e : curve) best = std::max(best, e.mean_return);
  throw InputError(
      run + "/curve.csv",
      "an evaluation at or above the medium return " + std::to_string(medium_return) + " (" + info + ")",
      "best " + std::to_string(best) + ": train the run longer (boms behavior train " + task +
          " --steps N --out " + run + " resumes), or pass --until STEP");
}

// The run's actors from start_steps up to its first evaluation at the medium
// level, copied next to the committed behavior policies with the plan that
// replays them (medium-replay).
void behavior_export_replay(const BehaviorOptions& o) {
  const auto& spec = envs::task_spec(o.task);
  std::string run = o.run_dir.empty() ? "runs/behavior-" + spec.name : o.run_dir;
  std::string to = o.to.empty() ? "assets/behavior" : o.to;
  rl::OnlineSacConfig cfg;
  if (!o.config.empty()) {
    auto c = core::Config::load_file(o.config);
    cfg = rl::online_sac_config_from_toml(c.section("behavior"), cfg);
    c.check_all_used();
  }
  const std::string info = to + "/" + spec.name + ".json";
  const nlohmann::json j = read_behavior_choice(info);
  datagen::ReplayPlan plan;
  plan.task = spec.name;
  plan.start_steps = cfg.start_steps;
  // D4RL's medium-replay: the buffer until the run reaches the medium level. By
  // default the first evaluation of this run at or above the committed medium
  // policy's return (a rerun does not retrace the run that made it).
  const double medium_return = j["medium"].value("mean_return", 0.0);
  const auto curve = o.until > 0 && !std::filesystem::exists(run + "/curve.csv")
                         ? std::vector<rl::EvalPoint>{}
                         : rl::read_curve_csv(run + "/curve.csv");
  plan.total = o.until > 0 ? o.until : replay_end(curve, medium_return, run, info, spec.name);
  std::string sub = "replay/" + spec.name;
  std::filesystem::create_directories(to + "/" + sub);
  for (std::int64_t s = plan.start_steps; s < plan.total; s += cfg.eval_every) {
    std::string src = run + "/policies/step_" + std::to_string(s) + ".pt";
    if (!std::filesystem::exists(src))
      throw IoError(src,
                    "the run's actor at step " + std::to_string(s) +
                        " (one every eval_every = " + std::to_string(cfg.eval_every) +
                        " steps from start_steps = " + std::to_string(plan.start_steps) + ")",
                    "no such file");
    std::string file = sub + "/step_" + std::to_string(s) + ".pt";
    std::filesystem::copy_file(src, to + "/" + file, std::filesystem::copy_options::overwrite_existing);
    plan.policies.push_back({s, file});
  }
  datagen::write_replay_plan(to + "/" + spec.name + "-replay.json", plan,
                             "boms behavior export-replay " + spec.name + " --run " + run + " --to " + to +
                                 (o.config.empty() ? "" : " --config " + o.config) +
                                 (o.until > 0 ? " --until " + std::to_string(o.until) : ""));
  std::printf("%s: %zu actors (steps %lld to %lld) and %s/%s-replay.json\n", spec.name.c_str(),
              plan.policies.size(), (long long)plan.start_steps, (long long)plan.policies.back().from_step,
              to.c_str(), spec.name.c_str());
  for (const auto& e : curve)
    if (e.step == plan.total)
      std::printf(
          "the run's evaluation at step %lld: %.1f (the committed medium policy: %.1f at step %lld)\n",
          (long long)e.step, e.mean_return, medium_return,
          (long long)j["medium"]["step"].get<std::int64_t>());
  std::string mine = run + "/policies/step_" + std::to_string(plan.total) + ".pt";
  std::string committed = to + "/" + spec.name + "-medium.pt";
  if (std::filesystem::exists(mine) && std::filesystem::exists(committed)) {
    double d = rl::actor_max_abs_diff(mine, committed, spec.obs_dim, spec.act_dim);
    std::printf("the run's actor at the medium step %s the committed %s (largest parameter difference %g)\n",
                d == 0 ? "equals" : "differs from", committed.c_str(), d);
  }
}

}  // namespace

void register_behavior(CLI::App& app, const GlobalOptions& g) {
  auto* b = app.add_subcommand("behavior", "Behavior policies: SAC trained online in the true environment");
  b->require_subcommand(1);
  auto o = std::make_shared<BehaviorOptions>();
  auto* t = b->add_subcommand("train", "Train SAC online; evaluate, log a CSV curve, checkpoint, resume");
  t->add_option("task", o->task, envs::name_list(envs::all_task_names()))->required();
  t->add_option("--out", o->out,
                "Output directory (default runs/behavior-TASK); an existing checkpoint resumes");
  t->add_option("--config", o->config, "TOML file with a [behavior] table (and [behavior.sac])");
  t->add_option("--steps", o->steps, "Total environment steps")->check(CLI::PositiveNumber);
  t->add_option("--eval-every", o->eval_every, "Steps between evaluations")->check(CLI::PositiveNumber);
  t->add_option("--eval-episodes", o->eval_episodes, "Deterministic episodes per evaluation")
      ->check(CLI::PositiveNumber);
  t->add_option("--width", o->width, "Hidden width of actor and critics (2 layers)")
      ->check(CLI::PositiveNumber);
  t->callback([o, &g] { behavior_train(*o, g.seed); });
  auto* e = b->add_subcommand("export",
                              "Pick expert (best evaluation) and medium (closest to 1/3 of it) from a run");
  e->add_option("task", o->task, "Task of the run")->required();
  e->add_option("--run", o->run_dir, "Run directory (default runs/behavior-TASK)");
  e->add_option("--to", o->to, "Destination (default assets/behavior)");
  e->callback([o] { behavior_export(*o); });

  auto* er = b->add_subcommand(
      "export-replay",
      "Commit a run's actors up to the medium step and the plan that replays them (medium-replay)");
  er->add_option("task", o->task, "Task of the run")->required();
  er->add_option("--run", o->run_dir, "Run directory (default runs/behavior-TASK)");
  er->add_option("--to", o->to, "Destination (default assets/behavior; its TASK.json gives the medium step)");
  er->add_option("--config", o->config, "The run's TOML config (start_steps, eval_every)");
  er->add_option("--until", o->until,
                 "Replay up to this step (default: the run's first evaluation at or above the "
                 "committed medium policy's return)")
      ->check(CLI::PositiveNumber);
  er->callback([o] { behavior_export_replay(*o); });

  auto files = std::make_shared<std::vector<std::string>>();
  auto* rs = b->add_subcommand("reseal",
                               "Re-save actor files with a tensor checksum (files written before boms 0.2)");
  rs->add_option("files", *files, "Actor files (.pt)")->required();
  rs->callback([files] {
    for (const auto& f : *files) {
      rl::reseal_actor_file(f);
      std::printf("resealed %s\n", f.c_str());
    }
  });
}

}  // namespace boms::cli
