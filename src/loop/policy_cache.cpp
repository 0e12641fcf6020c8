#include "loop/policy_cache.hpp"

#include "core/error.hpp"

#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <filesystem>
#include <sstream>

#include "core/log.hpp"
#include "envs/task.hpp"
#include "rl/behavior.hpp"

namespace boms::loop {

namespace fs = std::filesystem;

std::string mopo_config_hash(const rl::MopoConfig& c) {
  std::ostringstream s;
  s << c.epochs << ' ' << c.steps_per_epoch << ' ' << c.rollout_freq << ' ' << c.rollout_batch << ' ' << c.rollout_length
    << ' ' << c.penalty_coef << ' ' << c.real_ratio << ' ' << c.model_retain_epochs << ' ' << c.sac.gamma << ' '
    << c.sac.tau << ' ' << c.sac.actor_lr << ' ' << c.sac.critic_lr << ' ' << c.sac.alpha_lr << ' ' << c.sac.batch_size;
  for (int h : c.sac.hidden) s << " h" << h;
  if (c.penalty_kind != "aleatoric") s << " pk " << c.penalty_kind;  // (default keeps earlier cache keys)
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : s.str()) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

PolicyCache::PolicyCache(std::string dir, const dynamics::CandidateSet& set, const data::Dataset& q, rl::MopoConfig cfg,
                         std::uint64_t seed)
    : dir_(std::move(dir)), cfg_hash_(mopo_config_hash(cfg)), set_(set), data_(q), cfg_(cfg), seed_(seed) {
  fs::create_directories(dir_);
}

std::string PolicyCache::path(int i) const {
  if (!set_.candidates.at(i).policy.empty()) return set_.policy_path(i);  // the candidate brings its policy (RAMBO)
  return dir_ + "/" + set_.candidates.at(i).hash + "-" + cfg_hash_ + ".pt";
}

bool PolicyCache::has(int i) const { return fs::exists(path(i)); }

nn::TanhGaussianActor PolicyCache::get_or_train(int i) {
  std::string p = path(i);
  if (fs::exists(p)) return rl::load_actor_file(p, set_.obs_dim, set_.act_dim);
  if (!set_.candidates.at(i).policy.empty())
    throw IoError(p, "the policy file candidate " + std::to_string(i) + " of the manifest names", "no such file");
  auto t0 = std::chrono::steady_clock::now();
  auto model = dynamics::load_model(set_, i);
  rl::Mopo mopo(set_.task, data_, model, cfg_, seed_ ^ std::hash<std::string>{}(set_.candidates[i].hash));
  mopo.train();
  mopo.sac().save_actor(p, {{"task", set_.task}, {"candidate_hash", set_.candidates[i].hash}, {"mopo_config", cfg_hash_}});
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  seconds_ += s;
  ++trained_;
  spdlog::info("candidate {} (seed {}, epoch {}): MOPO policy trained in {:.1f}s, penalty {:.3f}", i,
               set_.candidates[i].seed, set_.candidates[i].epoch, s, mopo.stats().mean_penalty);
  return mopo.sac().actor();
}

bool PolicyCache::train_unless_claimed(int i) {
  if (has(i)) return false;
  const std::string claim = path(i) + ".claim";
  const int fd = ::open(claim.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(claim, "a claim file next to the policy", std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {  // another process is training it
    ::close(fd);
    return false;
  }
  bool trained = false;
  try {
    if (!has(i)) {  // it may have finished between has() and the claim
      get_or_train(i);
      trained = true;
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  std::error_code ec;
  fs::remove(claim, ec);  // (a process that opens it now trains nothing: has() is true)
  ::close(fd);
  return trained;
}

}  // namespace boms::loop
