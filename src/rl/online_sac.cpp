#include "rl/online_sac.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "envs/env.hpp"
#include "rl/policy.hpp"

namespace boms::rl {

namespace fs = std::filesystem;

void write_curve_csv(const std::string& path, const std::vector<EvalPoint>& curve) {
  std::ostringstream f;
  f << "step,mean_return,std_return,normalized_score,wall_seconds,alpha,critic_loss\n";
  for (const auto& e : curve)
    f << e.step << "," << e.mean_return << "," << e.std_return << "," << e.normalized << "," << e.wall_seconds
      << "," << e.alpha << "," << e.critic_loss << "\n";
  core::write_file_atomic(path, f.str());
}

std::vector<EvalPoint> read_curve_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw IoError(path, "a learning-curve CSV", "cannot open");
  std::string line;
  std::getline(f, line);
  std::vector<EvalPoint> out;
  int lineno = 1;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) {
      if (!cell.empty() && cell.back() == '\r') cell.pop_back();
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(cell, &used);
      } catch (...) {
        used = 0;
      }
      if (used == 0 || used != cell.size())  // "12abc" is not a number either
        throw InputError(path + ":" + std::to_string(lineno), "numbers", "'" + cell + "'");
      v.push_back(x);
    }
    if (v.size() != 7)
      throw InputError(path + ":" + std::to_string(lineno), "7 columns", std::to_string(v.size()));
    out.push_back({static_cast<std::int64_t>(v[0]), v[1], v[2], v[3], v[4], v[5], v[6]});
  }
  return out;
}

OnlineSacTrainer::OnlineSacTrainer(const envs::TaskSpec& task, OnlineSacConfig cfg, std::uint64_t seed,
                                   std::string out)
    : task_(&task),
      cfg_(cfg),
      seed_(seed),
      out_(std::move(out)),
      sac_(task.obs_dim, task.act_dim, cfg.sac, seed),
      buffer_(std::min(cfg.buffer_size, cfg.total_steps), task.obs_dim, task.act_dim) {}

EvalPoint OnlineSacTrainer::evaluate(double wall) {
  auto model = envs::Model::load(*task_);
  auto st = envs::run_episodes(model, actor_policy(sac_.actor(), true), cfg_.eval_episodes,
                               core::Rng(seed_).derive(core::streams::eval, step_).seed());
  EvalPoint e;
  e.step = step_;
  e.mean_return = st.mean_return();
  double ss = 0;
  for (double r : st.returns) ss += (r - e.mean_return) * (r - e.mean_return);
  e.std_return = std::sqrt(ss / st.returns.size());
  e.normalized = envs::normalized_score(*task_, e.mean_return);
  e.wall_seconds = wall;
  e.alpha = sac_.alpha();
  return e;
}

void OnlineSacTrainer::write_checkpoint() {
  if (out_.empty()) return;
  std::string dir = out_ + "/checkpoint", tmp = out_ + "/checkpoint.tmp";
  fs::remove_all(tmp);
  sac_.save_checkpoint(tmp);
  buffer_.save(tmp + "/buffer.pt");
  {
    std::ofstream f(tmp + "/step.txt");
    f << step_ << " " << (curve_.empty() ? 0.0 : curve_.back().wall_seconds) << "\n";
  }
  write_curve_csv(tmp + "/curve.csv", curve_);
  core::commit_folder(tmp, dir);  // the checkpoint appears whole or not at all
}

bool OnlineSacTrainer::try_resume() {
  if (out_.empty() || !fs::exists(out_ + "/checkpoint/step.txt")) return false;
  std::string dir = out_ + "/checkpoint";
  sac_.load_checkpoint(dir);
  buffer_.load(dir + "/buffer.pt");
  std::ifstream f(dir + "/step.txt");
  f >> step_ >> wall_offset_;
  if (!f) throw InputError(dir + "/step.txt", "'<step> <seconds>'", "unreadable content");
  curve_ = read_curve_csv(dir + "/curve.csv");
  resumed_ = true;
  spdlog::info("resumed {} SAC from step {} ({})", task_->name, step_, dir);
  return true;
}

std::vector<EvalPoint> OnlineSacTrainer::run(
    const std::function<void(std::int64_t, const EvalPoint*)>& on_step) {
  if (!out_.empty()) fs::create_directories(out_ + "/policies");
  try_resume();
  envs::Env env(*task_);
  core::Rng rng = core::Rng(seed_).derive(core::streams::online, step_);
  std::uint64_t episode = static_cast<std::uint64_t>(step_);
  core::Rng first = rng.derive(core::streams::episode, episode++);
  auto obs = env.reset(first);
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] {
    return wall_offset_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<double> act(env.act_dim());
  envs::StepResult r;
  SacStats last;
  while (step_ < cfg_.total_steps) {
    if (step_ < cfg_.start_steps) {
      for (double& a : act) a = rng.uniform(-1.0, 1.0);
    } else {
      act = sac_.act(obs, false);
    }
    env.step_into(act, r);
    buffer_.add(obs.data(), act.data(), r.reward, r.obs.data(), r.terminated);  // truncation bootstraps
    obs = r.obs;
    if (r.terminated || r.truncated) {
      core::Rng er = rng.derive(core::streams::episode, episode++);
      obs = env.reset(er);
    }
    ++step_;
    if (step_ >= cfg_.update_after) last = sac_.update(buffer_.sample(cfg_.sac.batch_size, sac_.generator()));
    const EvalPoint* ep = nullptr;
    if (step_ % cfg_.eval_every == 0 || step_ == cfg_.total_steps) {
      EvalPoint e = evaluate(wall());
      e.critic_loss = last.critic_loss;
      curve_.push_back(e);
      ep = &curve_.back();
      if (!out_.empty()) {
        sac_.save_actor(out_ + "/policies/step_" + std::to_string(step_) + ".pt",
                        {{"task", task_->name},
                         {"step", std::to_string(step_)},
                         {"mean_return", std::to_string(e.mean_return)}});
        write_curve_csv(out_ + "/curve.csv", curve_);
      }
    }
    if (on_step) on_step(step_, ep);
    if (cfg_.checkpoint_every > 0 && step_ % cfg_.checkpoint_every == 0) write_checkpoint();
  }
  write_checkpoint();
  return curve_;
}

}  // namespace boms::rl
