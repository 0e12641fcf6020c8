#include "rl/stacked_mopo.hpp"

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"

namespace boms::rl {

namespace {
SacConfig with_cosine(const MopoConfig& cfg) {
  SacConfig s = cfg.sac;
  if (s.cosine_steps == 0) s.cosine_steps = static_cast<std::int64_t>(cfg.epochs) * cfg.steps_per_epoch;
  return s;
}
}  // namespace

StackedMopo::StackedMopo(const envs::TaskSpec& task, const data::Dataset& d,
                         std::vector<dynamics::ProbabilisticEnsemble> models, MopoConfig cfg,
                         const std::vector<std::uint64_t>& seeds)
    : task_(&task),
      cfg_(cfg),
      models_(std::move(models)),
      sac_(d.obs_dim, d.act_dim, with_cosine(cfg), seeds),
      real_(std::max<std::int64_t>(d.size(), 1), d.obs_dim, d.act_dim),
      stats_(seeds.size()) {
  check_mopo_inputs(d, cfg);
  require(models_.size() == seeds.size(), "StackedMopo", "one model per seed",
          std::to_string(models_.size()) + " models, " + std::to_string(seeds.size()) + " seeds");
  real_.add_batch(dataset_batch(d));
  for (auto& m : models_) {
    nn::to_device(*m);
    m->eval();
    fake_.emplace_back(model_buffer_capacity(cfg), d.obs_dim, d.act_dim);
  }
}

namespace {
constexpr const char* kDone = "/epoch.txt";  // written last: its presence makes a checkpoint complete
}  // namespace

int StackedMopo::checkpoint_epoch(const std::string& dir) {
  if (dir.empty() || !std::filesystem::exists(dir + kDone)) return 0;
  std::ifstream f(dir + kDone);
  int epoch = 0;
  if (!(f >> epoch) || epoch < 0)
    throw InputError(dir + kDone, "the number of finished epochs", "unreadable content");
  return epoch;
}

void StackedMopo::train(const std::function<void(int, const std::vector<MopoStats>&)>& on_epoch,
                        const std::string& checkpoint_dir, int checkpoint_every) {
  namespace fs = std::filesystem;
  const int P = size();
  int start = checkpoint_epoch(checkpoint_dir);
  if (start > 0) {
    require(start <= cfg_.epochs, checkpoint_dir,
            "a checkpoint of at most " + std::to_string(cfg_.epochs) + " epochs", std::to_string(start));
    sac_.load_checkpoint(checkpoint_dir);
    for (int p = 0; p < P; ++p) fake_[p].load(checkpoint_dir + "/model_buffer_" + std::to_string(p) + ".pt");
    auto t = nn::load_tensors(checkpoint_dir + "/mopo_stats.pt").at("stats");
    require(t.size(0) == P, checkpoint_dir, std::to_string(P) + " policies", std::to_string(t.size(0)));
    for (int p = 0; p < P; ++p) {
      auto a = t[p];
      stats_[p] = {a[0].item<std::int64_t>(), a[1].item<double>(), a[2].item<double>(), a[3].item<double>(),
                   a[4].item<double>(),       a[5].item<double>(), a[6].item<double>()};
    }
  }
  auto save = [&](int epoch) {
    const std::string tmp = checkpoint_dir + ".tmp";
    fs::remove_all(tmp);
    sac_.save_checkpoint(tmp);
    for (int p = 0; p < P; ++p) fake_[p].save(tmp + "/model_buffer_" + std::to_string(p) + ".pt");
    auto t = torch::zeros({P, 7}, torch::kDouble);
    for (int p = 0; p < P; ++p) {
      const auto& s = stats_[p];
      const double v[7] = {
          double(s.updates), s.mean_penalty, s.mean_model_reward, s.rollout_survival, s.q_mean,
          s.q_std,           s.alpha};
      for (int k = 0; k < 7; ++k) t[p][k] = v[k];
    }
    nn::save_tensors({{"stats", t}}, tmp + "/mopo_stats.pt");
    std::ofstream(tmp + kDone) << epoch << "\n";
    core::commit_folder(tmp, checkpoint_dir);  // whole or not at all
  };
  std::int64_t step = static_cast<std::int64_t>(start) * cfg_.steps_per_epoch;
  std::vector<Batch> batches(P);
  for (int epoch = start + 1; epoch <= cfg_.epochs; ++epoch) {
    for (int s = 0; s < cfg_.steps_per_epoch; ++s, ++step) {
      for (int p = 0; p < P; ++p) {
        auto& gen = sac_.generator(p);
        if (step % cfg_.rollout_freq == 0) {
          auto act_of = [&](const torch::Tensor& obs) { return sac_.sample_action(p, obs); };
          mopo_rollout(*task_, models_[p], cfg_, real_, fake_[p], act_of, gen, stats_[p]);
        }
        batches[p] = mopo_batch(cfg_, real_, fake_[p], gen);
      }
      const auto ss = sac_.update(stack_batches(batches));
      for (int p = 0; p < P; ++p) {
        stats_[p].q_mean = ss[p].q_mean;
        stats_[p].q_std = ss[p].q_std;
        stats_[p].alpha = ss[p].alpha;
      }
    }
    for (auto& st : stats_) st.updates = sac_.updates();
    if (on_epoch) on_epoch(epoch, stats_);
    if (!checkpoint_dir.empty() && (epoch % std::max(1, checkpoint_every) == 0 || epoch == cfg_.epochs))
      save(epoch);
  }
}

}  // namespace boms::rl
