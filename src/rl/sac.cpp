#include "rl/sac.hpp"

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"

namespace boms::rl {

Sac::Sac(int od, int ad, SacConfig cfg, std::uint64_t seed)
    : obs_dim_(od), act_dim_(ad), cfg_(std::move(cfg)), gen_(nn::make_generator(seed)) {
  if (cfg_.target_entropy == 0) cfg_.target_entropy = -double(ad);
  actor_ = nn::TanhGaussianActor(od, ad, cfg_.hidden);
  require(cfg_.n_critics >= 1, "SAC n_critics", ">= 1", std::to_string(cfg_.n_critics));
  critic_ = nn::CriticEnsemble(od, ad, cfg_.hidden, cfg_.n_critics, cfg_.critic_layer_norm);
  critic_target_ = nn::CriticEnsemble(od, ad, cfg_.hidden, cfg_.n_critics, cfg_.critic_layer_norm);
  actor_->reset(gen_);
  critic_->reset(gen_);
  nn::hard_update(*critic_target_, *critic_);
  for (auto& p : critic_target_->parameters()) p.set_requires_grad(false);
  nn::to_device(*actor_);
  nn::to_device(*critic_);
  nn::to_device(*critic_target_);
  log_alpha_ = torch::full({1}, std::log(cfg_.init_alpha), nn::options()).set_requires_grad(true);
  actor_params_ = actor_->parameters();
  actor_opt_ = std::make_unique<torch::optim::Adam>(actor_params_, torch::optim::AdamOptions(cfg_.actor_lr));
  critic_opt_ =
      std::make_unique<torch::optim::Adam>(critic_->parameters(), torch::optim::AdamOptions(cfg_.critic_lr));
  alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_},
                                                    torch::optim::AdamOptions(cfg_.alpha_lr));
}

double Sac::alpha() const { return std::exp(log_alpha_.item<double>()); }

torch::Tensor Sac::critic_target(const Batch& b) {
  torch::NoGradGuard ng;
  auto s = actor_->sample(b.next_obs, gen_);
  auto q = critic_target_->forward(b.next_obs, s.action);  // [N, B, 1]
  auto qmin = std::get<0>(q.min(0)) - log_alpha_.exp() * s.log_prob;
  return b.rew + cfg_.gamma * (1.0 - b.done) * qmin;
}

torch::Tensor Sac::diversity_loss(const Batch& b) {
  const int n = cfg_.n_critics;
  auto act =
      b.act.detach().unsqueeze(0).expand({n, b.act.size(0), b.act.size(1)}).clone().set_requires_grad(true);
  auto q = critic_->forward_per_member(b.obs, act);  // [N, B, 1]
  auto g = torch::autograd::grad({q.sum()}, {act}, {}, /*retain_graph=*/true,
                                 /*create_graph=*/true)[0];  // [N, B, ad]
  g = g / (g.norm(2, 2, true) + 1e-10);
  auto cos = torch::einsum("nbd,mbd->bnm", {g, g});  // [B, N, N]
  auto off = cos.sum(torch::IntArrayRef{1, 2}) - cos.diagonal(0, 1, 2).sum(1);
  return off.mean() / double(n - 1);
}

SacStats Sac::update(const Batch& b) {
  SacStats st;
  // Critic: both Q networks regress onto the soft Bellman target.
  auto target = critic_target(b);
  auto q = critic_->forward(b.obs, b.act);
  auto critic_loss = (q - target.unsqueeze(0)).pow(2).mean(torch::IntArrayRef{1, 2}).sum();
  if (cfg_.eta > 0) {
    const auto div = diversity_loss(b);
    st.diversity_loss = div.item<double>();
    critic_loss = critic_loss + cfg_.eta * div;
  }
  critic_opt_->zero_grad();
  critic_loss.backward();
  critic_opt_->step();

  // Actor: maximize min Q - alpha log pi. Gradients only w.r.t. the actor.
  set_cosine_lr(*actor_opt_, cfg_.actor_lr, updates_, cfg_.cosine_steps);
  auto s = actor_->sample(b.obs, gen_);
  auto qpi = std::get<0>(critic_->forward(b.obs, s.action).min(0));
  auto alpha = log_alpha_.exp().detach();
  auto actor_loss = (alpha * s.log_prob - qpi).mean();
  if (actor_reg_) actor_loss = actor_loss + actor_reg_(qpi.detach().abs().mean());
  auto grads = torch::autograd::grad({actor_loss}, actor_params_);
  for (std::size_t i = 0; i < actor_params_.size(); ++i) actor_params_[i].mutable_grad() = grads[i];
  actor_opt_->step();

  // Temperature: keep the policy entropy near the target.
  if (cfg_.auto_alpha) {
    auto alpha_loss = -(log_alpha_ * (s.log_prob.detach() + cfg_.target_entropy)).mean();
    alpha_opt_->zero_grad();
    alpha_loss.backward();
    alpha_opt_->step();
    st.alpha_loss = alpha_loss.item<double>();
  }
  nn::soft_update(*critic_target_, *critic_, cfg_.tau);
  ++updates_;
  st.critic_loss = critic_loss.item<double>();
  st.actor_loss = actor_loss.item<double>();
  st.alpha = alpha.item<double>();
  st.q_mean = qpi.mean().item<double>();
  st.q_std = cfg_.n_critics > 1 ? q.detach().std(0).mean().item<double>() : 0.0;
  st.entropy = -s.log_prob.mean().item<double>();
  return st;
}

torch::Tensor Sac::act(const torch::Tensor& obs, bool det) {
  torch::NoGradGuard ng;
  const auto o = nn::to_device(obs);
  return det ? actor_->deterministic(o) : actor_->sample(o, gen_).action;
}

std::vector<double> Sac::act(const std::vector<double>& obs, bool det) {
  auto t = torch::from_blob(const_cast<double*>(obs.data()), {1, (long)obs.size()}, torch::kDouble)
               .to(torch::kFloat);
  auto a = nn::host(act(t, det)).to(torch::kDouble).contiguous();
  return std::vector<double>(a.data_ptr<double>(), a.data_ptr<double>() + act_dim_);
}

void set_cosine_lr(torch::optim::Adam& opt, double base_lr, std::int64_t updates, std::int64_t cosine_steps) {
  if (cosine_steps <= 0) return;
  const double frac = std::min(1.0, double(updates) / double(cosine_steps));
  const double lr = base_lr * 0.5 * (1.0 + std::cos(M_PI * frac));
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

void save_actor_module(const nn::TanhGaussianActor& actor, int obs_dim, int act_dim,
                       const std::vector<int>& hidden, const std::string& path,
                       const std::map<std::string, std::string>& meta) {
  auto m = meta;
  m["obs_dim"] = std::to_string(obs_dim);
  m["act_dim"] = std::to_string(act_dim);
  std::string h;
  for (int x : hidden) h += (h.empty() ? "" : ",") + std::to_string(x);
  m["hidden"] = h;
  nn::save_module(*actor, path, m);
}

void Sac::save_actor(const std::string& path, const std::map<std::string, std::string>& meta) const {
  save_actor_module(actor_, obs_dim_, act_dim_, cfg_.hidden, path, meta);
}

void Sac::save_checkpoint(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  save_sac_parts(dir, *actor_, *critic_, *critic_target_, *actor_opt_, *critic_opt_, *alpha_opt_);
  nn::save_tensors({{"log_alpha", log_alpha_},
                    {"updates", torch::tensor({updates_}, torch::kLong)},
                    {"gen_state", gen_.get_state()}},
                   dir + "/sac_state.pt");
}

void Sac::load_checkpoint(const std::string& dir) {
  load_sac_parts(dir, *actor_, *critic_, *critic_target_, *actor_opt_, *critic_opt_, *alpha_opt_);
  auto t = nn::load_tensors(dir + "/sac_state.pt");
  {
    torch::NoGradGuard ng;
    log_alpha_.copy_(t.at("log_alpha"));
  }
  updates_ = t.at("updates")[0].item<std::int64_t>();
  gen_.set_state(t.at("gen_state"));
}

void save_sac_parts(const std::string& dir, const torch::nn::Module& actor, const torch::nn::Module& critic,
                    const torch::nn::Module& critic_target, const torch::optim::Adam& actor_opt,
                    const torch::optim::Adam& critic_opt, const torch::optim::Adam& alpha_opt) {
  const std::pair<const torch::nn::Module*, const char*> nets[] = {
      {&actor, "actor"}, {&critic, "critic"}, {&critic_target, "critic_target"}};
  for (const auto& [m, name] : nets) nn::save_module(*m, dir + "/" + name + ".pt");
  const std::pair<const torch::optim::Adam*, const char*> opts[] = {
      {&actor_opt, "actor_opt"}, {&critic_opt, "critic_opt"}, {&alpha_opt, "alpha_opt"}};
  for (const auto& [o, name] : opts) nn::save_adam(*o, dir + "/" + name + ".pt");
}

void load_sac_parts(const std::string& dir, torch::nn::Module& actor, torch::nn::Module& critic,
                    torch::nn::Module& critic_target, torch::optim::Adam& actor_opt,
                    torch::optim::Adam& critic_opt, torch::optim::Adam& alpha_opt) {
  nn::load_module(actor, dir + "/actor.pt");
  nn::load_module(critic, dir + "/critic.pt");
  nn::load_module(critic_target, dir + "/critic_target.pt");
  nn::load_adam(actor_opt, dir + "/actor_opt.pt");
  nn::load_adam(critic_opt, dir + "/critic_opt.pt");
  nn::load_adam(alpha_opt, dir + "/alpha_opt.pt");
}

nn::TanhGaussianActor load_actor(const std::string& path, int od, int ad, std::vector<int> hidden) {
  nn::TanhGaussianActor a(od, ad, hidden);
  nn::to_device(*a);
  nn::load_module(*a, path);
  return a;
}

}  // namespace boms::rl
