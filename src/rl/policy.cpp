#include "rl/policy.hpp"


namespace boms::rl {

torch::Tensor to_tensor(const envs::RowMatrix& m) {
  return torch::from_blob(const_cast<double*>(m.data()), {m.rows(), m.cols()}, torch::kDouble).to(torch::kFloat);
}

void from_tensor(const torch::Tensor& t, envs::RowMatrix& m) {
  auto d = t.to(torch::kDouble).contiguous();
  m.resize(d.size(0), d.size(1));
  std::copy(d.data_ptr<double>(), d.data_ptr<double>() + d.numel(), m.data());
}

envs::BatchPolicy actor_policy(nn::TanhGaussianActor actor, bool det, std::shared_ptr<torch::Generator> gen) {
  if (!det && !gen) gen = std::make_shared<torch::Generator>(nn::make_generator(0));
  return [actor, det, gen](const envs::RowMatrix& obs, envs::RowMatrix& act) mutable {
    torch::NoGradGuard ng;
    auto o = to_tensor(obs);
    auto a = det ? actor->deterministic(o) : actor->sample(o, *gen).action;
    from_tensor(a, act);
  };
}

}  // namespace boms::rl
