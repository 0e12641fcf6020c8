#include "rl/stacked_sac.hpp"

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"

namespace boms::rl {

Batch stack_batches(const std::vector<Batch>& bs) {
  require(!bs.empty(), "stack_batches", "at least one batch", "none");
  auto st = [&](torch::Tensor Batch::*f) {
    std::vector<torch::Tensor> v;
    for (const auto& b : bs) v.push_back(b.*f);
    return torch::stack(v);
  };
  return {st(&Batch::obs), st(&Batch::act), st(&Batch::rew), st(&Batch::next_obs), st(&Batch::done)};
}

StackedSac::StackedSac(int od, int ad, SacConfig cfg, const std::vector<std::uint64_t>& seeds)
    : p_(static_cast<int>(seeds.size())), n_(cfg.n_critics), od_(od), ad_(ad), cfg_(std::move(cfg)) {
  require(p_ >= 1, "StackedSac", "at least one learner", "none");
  require(cfg_.eta == 0 || n_ >= 2, "StackedSac eta", "0 unless n_critics >= 2", std::to_string(cfg_.eta));
  if (cfg_.target_entropy == 0) cfg_.target_entropy = -double(ad);
  actor_ = nn::EnsembleMlp(p_, od, cfg_.hidden, 2 * ad, nn::Activation::relu);
  critic_ = nn::EnsembleMlp(p_ * n_, od + ad, cfg_.hidden, 1, nn::Activation::relu, cfg_.critic_layer_norm);
  critic_target_ =
      nn::EnsembleMlp(p_ * n_, od + ad, cfg_.hidden, 1, nn::Activation::relu, cfg_.critic_layer_norm);
  nn::to_device(*actor_);
  nn::to_device(*critic_);
  nn::to_device(*critic_target_);
  {
    // Each learner starts from the weights and generator state of its single Sac.
    torch::NoGradGuard ng;
    for (int p = 0; p < p_; ++p) {
      Sac one(od, ad, cfg_, seeds[p]);
      // A fresh generator given the state (Generator::clone leaks its copy under LeakSanitizer: 2.6 KB each).
      torch::Generator g = nn::make_generator(0);
      g.set_state(one.generator().get_state());
      gens_.push_back(g);
      const auto& lin = one.actor()->trunk->linears;
      for (std::size_t l = 0; l < lin.size(); ++l) {
        actor_->layers[l]->weight[p].copy_(lin[l]->weight.t());
        actor_->layers[l]->bias[p][0].copy_(lin[l]->bias);
      }
      const auto& cl = one.critic()->net->layers;
      for (std::size_t l = 0; l < cl.size(); ++l) {
        critic_->layers[l]->weight.narrow(0, p * n_, n_).copy_(cl[l]->weight);
        critic_->layers[l]->bias.narrow(0, p * n_, n_).copy_(cl[l]->bias);
      }
    }
    nn::hard_update(*critic_target_, *critic_);
  }
  for (auto& t : critic_target_->parameters()) t.set_requires_grad(false);
  log_alpha_ = torch::full({p_, 1, 1}, std::log(cfg_.init_alpha), nn::options()).set_requires_grad(true);
  actor_params_ = actor_->parameters();
  actor_opt_ = std::make_unique<torch::optim::Adam>(actor_params_, torch::optim::AdamOptions(cfg_.actor_lr));
  critic_opt_ =
      std::make_unique<torch::optim::Adam>(critic_->parameters(), torch::optim::AdamOptions(cfg_.critic_lr));
  alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_},
                                                    torch::optim::AdamOptions(cfg_.alpha_lr));
}

StackedSac::ActorOut StackedSac::sample(const torch::Tensor& obs) {
  auto out = actor_->forward(obs);  // [P, B, 2 ad]
  auto mean = out.narrow(2, 0, ad_);
  std::vector<torch::Tensor> noise;
  for (int p = 0; p < p_; ++p) noise.push_back(nn::randn({obs.size(1), ad_}, gens_[p], mean.device()));
  auto s = nn::squashed_gaussian(mean, out.narrow(2, ad_, ad_), torch::stack(noise));
  return {s.action, s.log_prob};
}

namespace {
// [P, B, d] -> [P * N, B, d]: learner p's rows for each of its N critics.
torch::Tensor repeat_for_critics(const torch::Tensor& x, int n) {
  return x.unsqueeze(1)
      .expand({x.size(0), n, x.size(1), x.size(2)})
      .reshape({x.size(0) * n, x.size(1), x.size(2)});
}
}  // namespace

torch::Tensor StackedSac::min_q(nn::EnsembleMlp& q, const torch::Tensor& obs, const torch::Tensor& act) {
  auto all = q->forward(repeat_for_critics(torch::cat({obs, act}, 2), n_));  // [P N, B, 1]
  return std::get<0>(all.view({p_, n_, obs.size(1), 1}).min(1));
}

std::vector<SacStats> StackedSac::update(const Batch& b) {
  require(b.obs.dim() == 3 && b.obs.size(0) == p_, "StackedSac::update batch",
          "[" + std::to_string(p_) + ", B, obs_dim]",
          "a tensor of " + std::to_string(b.obs.dim()) + " dims, first " + std::to_string(b.obs.size(0)));
  const auto B = b.obs.size(1);
  torch::Tensor target;
  {
    torch::NoGradGuard ng;
    auto s = sample(b.next_obs);
    auto q = min_q(critic_target_, b.next_obs, s.action) - log_alpha_.exp() * s.log_prob;
    target = b.rew + cfg_.gamma * (1.0 - b.done) * q;  // [P, B, 1]
  }
  auto q = critic_->forward(repeat_for_critics(torch::cat({b.obs, b.act}, 2), n_));  // [P N, B, 1]
  auto critic_loss = (q - repeat_for_critics(target, n_)).pow(2).mean(torch::IntArrayRef{1, 2}).sum();
  torch::Tensor diversity;
  if (cfg_.eta > 0) {
    diversity = diversity_loss(b);  // [P]
    critic_loss = critic_loss + cfg_.eta * diversity.sum();
  }
  critic_opt_->zero_grad();
  critic_loss.backward();
  critic_opt_->step();

  set_cosine_lr(*actor_opt_, cfg_.actor_lr, updates_, cfg_.cosine_steps);
  auto s = sample(b.obs);
  auto qpi = min_q(critic_, b.obs, s.action);
  auto alpha = log_alpha_.exp().detach();
  auto per_actor = (alpha * s.log_prob - qpi).mean(torch::IntArrayRef{1, 2});  // [P]
  auto grads = torch::autograd::grad({per_actor.sum()}, actor_params_);
  for (std::size_t i = 0; i < actor_params_.size(); ++i) actor_params_[i].mutable_grad() = grads[i];
  actor_opt_->step();

  torch::Tensor per_alpha;
  if (cfg_.auto_alpha) {
    per_alpha = -(log_alpha_ * (s.log_prob.detach() + cfg_.target_entropy)).mean(torch::IntArrayRef{1, 2});
    alpha_opt_->zero_grad();
    per_alpha.sum().backward();
    alpha_opt_->step();
  }
  nn::soft_update(*critic_target_, *critic_, cfg_.tau);
  ++updates_;

  // Per-learner statistics as one [8, P] tensor, read once (not 8 P item() calls).
  torch::NoGradGuard ng;
  auto zeros = torch::zeros({p_}, nn::options());
  auto all = nn::host(torch::stack({(q - repeat_for_critics(target, n_))
                                        .pow(2)
                                        .mean(torch::IntArrayRef{1, 2})
                                        .view({p_, n_})
                                        .sum(1),
                                    per_actor.detach(), alpha.view({p_}),
                                    per_alpha.defined() ? per_alpha.detach() : zeros,
                                    qpi.detach().mean(torch::IntArrayRef{1, 2}),
                                    n_ > 1 ? q.detach().view({p_, n_, B}).std(1).mean(1) : zeros,
                                    -s.log_prob.detach().mean(torch::IntArrayRef{1, 2}),
                                    diversity.defined() ? diversity.detach() : zeros})
                          .to(torch::kDouble))
                 .contiguous();
  auto a = all.accessor<double, 2>();
  std::vector<SacStats> out(p_);
  for (int p = 0; p < p_; ++p) {
    out[p].critic_loss = a[0][p];
    out[p].actor_loss = a[1][p];
    out[p].alpha = a[2][p];
    out[p].alpha_loss = a[3][p];
    out[p].q_mean = a[4][p];
    out[p].q_std = a[5][p];
    out[p].entropy = a[6][p];
    out[p].diversity_loss = a[7][p];
  }
  return out;
}

torch::Tensor StackedSac::diversity_loss(const Batch& b) {
  // As Sac::diversity_loss, per learner: each critic member gets its own copy of
  // the batch's actions, so dQ_k/da is member k's own gradient.
  auto act = repeat_for_critics(b.act.detach(), n_).clone().set_requires_grad(true);  // [P N, B, ad]
  auto q = critic_->forward(torch::cat({repeat_for_critics(b.obs, n_), act}, 2));
  auto g = torch::autograd::grad({q.sum()}, {act}, {}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  g = (g / (g.norm(2, 2, true) + 1e-10)).view({p_, n_, b.act.size(1), ad_});
  auto cos = torch::einsum("pnbd,pmbd->pbnm", {g, g});                          // [P, B, N, N]
  auto off = cos.sum(torch::IntArrayRef{2, 3}) - cos.diagonal(0, 2, 3).sum(2);  // [P, B]
  return off.mean(1) / double(n_ - 1);
}

torch::Tensor StackedSac::sample_action(int p, const torch::Tensor& obs) {
  torch::NoGradGuard ng;
  auto x = obs;
  const auto& ls = actor_->layers;
  for (std::size_t l = 0; l < ls.size(); ++l) {
    x = torch::addmm(ls[l]->bias[p], x, ls[l]->weight[p]);
    if (l + 1 < ls.size()) x = torch::relu(x);
  }
  auto mean = x.narrow(1, 0, ad_);
  auto eps = nn::randn(mean.sizes(), gens_[p], mean.device());
  return nn::squashed_gaussian(mean, x.narrow(1, ad_, ad_), eps).action;
}

nn::TanhGaussianActor StackedSac::actor(int p) const {
  nn::TanhGaussianActor a(od_, ad_, cfg_.hidden);
  nn::to_device(*a);
  torch::NoGradGuard ng;
  auto& lin = a->trunk->linears;
  for (std::size_t l = 0; l < lin.size(); ++l) {
    lin[l]->weight.copy_(actor_->layers[l]->weight[p].t());
    lin[l]->bias.copy_(actor_->layers[l]->bias[p][0]);
  }
  return a;
}

void StackedSac::save_actor(int p, const std::string& path,
                            const std::map<std::string, std::string>& meta) const {
  save_actor_module(actor(p), od_, ad_, cfg_.hidden, path, meta);
}

std::vector<double> StackedSac::alphas() const {
  auto a = nn::host(log_alpha_.detach().exp().view({p_}));
  std::vector<double> v(p_);
  for (int p = 0; p < p_; ++p) v[p] = a[p].item<double>();
  return v;
}

void StackedSac::save_checkpoint(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  save_sac_parts(dir, *actor_, *critic_, *critic_target_, *actor_opt_, *critic_opt_, *alpha_opt_);
  std::map<std::string, torch::Tensor> t = {{"log_alpha", log_alpha_.detach()},
                                            {"updates", torch::tensor({updates_}, torch::kLong)}};
  for (int p = 0; p < p_; ++p) t["gen_state_" + std::to_string(p)] = gens_[p].get_state();
  nn::save_tensors(t, dir + "/sac_state.pt");
}

void StackedSac::load_checkpoint(const std::string& dir) {
  load_sac_parts(dir, *actor_, *critic_, *critic_target_, *actor_opt_, *critic_opt_, *alpha_opt_);
  auto t = nn::load_tensors(dir + "/sac_state.pt");
  for (int p = 0; p < p_; ++p) {
    const std::string k = "gen_state_" + std::to_string(p);
    if (!t.count(k))
      throw InputError(dir + "/sac_state.pt", "generator states for " + std::to_string(p_) + " learners",
                       "none for learner " + std::to_string(p));
    gens_[p].set_state(t.at(k));
  }
  {
    torch::NoGradGuard ng;
    log_alpha_.copy_(t.at("log_alpha"));
  }
  updates_ = t.at("updates")[0].item<std::int64_t>();
}

}  // namespace boms::rl
