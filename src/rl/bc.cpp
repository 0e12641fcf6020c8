#include "rl/bc.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "nn/layers.hpp"

namespace boms::rl {

double behavior_clone(nn::TanhGaussianActor& actor, const data::Dataset& d, int epochs, int batch, double lr,
                      std::uint64_t seed) {
  require(d.size() > 0, "behavior cloning", "a non-empty dataset", "0 rows");
  require(
      batch > 0 && epochs >= 0 && lr > 0, "behavior cloning", "batch > 0, epochs >= 0, lr > 0",
      "batch " + std::to_string(batch) + ", epochs " + std::to_string(epochs) + ", lr " + std::to_string(lr));
  auto gen = nn::make_generator(seed);
  nn::to_device(*actor);
  torch::optim::Adam opt(actor->parameters(), torch::optim::AdamOptions(lr));
  const auto n = d.size();
  auto obs = nn::to_device(
      torch::from_blob(const_cast<float*>(d.observations.data()), {n, d.obs_dim}, torch::kFloat));
  auto act =
      nn::to_device(torch::from_blob(const_cast<float*>(d.actions.data()), {n, d.act_dim}, torch::kFloat))
          .clamp(-1 + 1e-4, 1 - 1e-4);
  double last = 0;
  for (int e = 0; e < epochs; ++e) {
    auto perm = nn::randperm(n, gen, obs.device());
    double sum = 0;
    int batches = 0;
    for (std::int64_t s = 0; s < n; s += batch) {
      auto idx = perm.narrow(0, s, std::min<std::int64_t>(batch, n - s));
      auto loss = -actor->log_prob(obs.index_select(0, idx), act.index_select(0, idx)).mean();
      opt.zero_grad();
      loss.backward();
      opt.step();
      sum += loss.item<double>();
      ++batches;
    }
    last = sum / std::max(batches, 1);
  }
  return last;
}

}  // namespace boms::rl
