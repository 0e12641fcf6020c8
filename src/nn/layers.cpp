#include "nn/layers.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>

#include "nn/device_tensor.hpp"

namespace boms::nn {

torch::Generator make_generator(std::uint64_t seed) { return at::detail::createCPUGenerator(seed); }

torch::Tensor activate(const torch::Tensor& x, Activation a) {
  return a == Activation::relu ? torch::relu(x) : torch::silu(x);
}

// ------------------------------------------------------------ EnsembleLinear

EnsembleLinearImpl::EnsembleLinearImpl(int k, int i, int o) : members(k), in(i), out(o) {
  weight = register_parameter("weight", torch::empty({k, i, o}, options()));
  bias = register_parameter("bias", torch::empty({k, 1, o}, options()));
  auto g = make_generator(0);
  reset(g);
}

torch::Tensor EnsembleLinearImpl::forward(const torch::Tensor& x) { return torch::baddbmm(bias, x, weight); }

void EnsembleLinearImpl::reset(torch::Generator& gen) {
  torch::NoGradGuard ng;
  double b = 1.0 / std::sqrt(double(in));
  nn::uniform_(weight, -b, b, gen);
  nn::uniform_(bias, -b, b, gen);
}

void EnsembleLinearImpl::reset_truncated_normal(torch::Generator& gen) {
  torch::NoGradGuard ng;
  double std = 1.0 / (2.0 * std::sqrt(double(in)));
  nn::normal_(weight, 0.0, std, gen);
  // Resample entries beyond two standard deviations (truncated normal).
  for (int it = 0; it < 20; ++it) {
    auto bad = weight.abs() > 2 * std;
    if (!truth(bad.any())) break;
    auto fresh = torch::empty_like(weight);
    nn::normal_(fresh, 0.0, std, gen);
    weight.copy_(torch::where(bad, fresh, weight));
  }
  weight.clamp_(-2 * std, 2 * std);
  bias.zero_();
}

// ------------------------------------------------------------ EnsembleMlp

EnsembleMlpImpl::EnsembleMlpImpl(int k, int in, std::vector<int> hidden, int out, Activation act, bool ln)
    : activation(act), members(k), layer_norm(ln) {
  int prev = in;
  hidden.push_back(out);
  for (std::size_t l = 0; l < hidden.size(); ++l) {
    std::string name = "l";  // appended, not "l" + ...: GCC 12 warns falsely (stringop-overflow) on the sum
    name += std::to_string(l);
    layers.push_back(register_module(name, EnsembleLinear(k, prev, hidden[l])));
    prev = hidden[l];
  }
}

torch::Tensor EnsembleMlpImpl::forward(torch::Tensor x) {
  if (x.dim() == 2) x = x.unsqueeze(0).expand({members, x.size(0), x.size(1)});
  for (std::size_t l = 0; l < layers.size(); ++l) {
    x = layers[l]->forward(x);
    if (l + 1 < layers.size()) {
      if (layer_norm) x = torch::layer_norm(x, {x.size(-1)});
      x = activate(x, activation);
    }
  }
  return x;
}

void EnsembleMlpImpl::reset(torch::Generator& gen) {
  for (auto& l : layers) l->reset(gen);
}

// ------------------------------------------------------------ Linear

LinearImpl::LinearImpl(int in, int out) {
  weight = register_parameter("weight", torch::empty({out, in}, options()));
  bias = register_parameter("bias", torch::empty({out}, options()));
  auto g = make_generator(0);
  const double b = 1.0 / std::sqrt(double(in));
  nn::uniform_(weight, -b, b, g);
  nn::uniform_(bias, -b, b, g);
}

torch::Tensor LinearImpl::forward(const torch::Tensor& x) { return torch::linear(x, weight, bias); }

// ------------------------------------------------------------ Mlp

MlpImpl::MlpImpl(int in, std::vector<int> hidden, int out, Activation act) : activation(act) {
  layers = register_module("layers", torch::nn::ModuleList());
  int prev = in;
  hidden.push_back(out);
  for (int h : hidden) {
    auto lin = Linear(prev, h);
    layers->push_back(lin);
    linears.push_back(lin);
    prev = h;
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t l = 0; l < linears.size(); ++l) {
    x = linears[l]->forward(x);
    if (l + 1 < linears.size()) x = activate(x, activation);
  }
  return x;
}

void MlpImpl::reset(torch::Generator& gen) {
  torch::NoGradGuard ng;
  for (auto& l : linears) {
    double b = 1.0 / std::sqrt(double(l->weight.size(1)));
    nn::uniform_(l->weight, -b, b, gen);
    nn::uniform_(l->bias, -b, b, gen);
  }
}

// ------------------------------------------------------------ Actor

TanhGaussianActorImpl::TanhGaussianActorImpl(int obs_dim, int ad, std::vector<int> hidden) : act_dim(ad) {
  trunk = register_module("trunk", Mlp(obs_dim, hidden, 2 * ad));
}

void TanhGaussianActorImpl::reset(torch::Generator& gen) { trunk->reset(gen); }

namespace {
// log(1 - tanh(u)^2) computed stably: 2 (log 2 - u - softplus(-2u)).
torch::Tensor log_one_minus_tanh_sq(const torch::Tensor& u) {
  return 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
}
const double kLogSqrt2Pi = 0.5 * std::log(2.0 * M_PI);
}  // namespace

TanhGaussianActorImpl::Sample squashed_gaussian(const torch::Tensor& mean, const torch::Tensor& raw_log_std,
                                                const torch::Tensor& eps) {
  auto log_std = raw_log_std.clamp(-5.0, 2.0);
  auto u = mean + log_std.exp() * eps;
  TanhGaussianActorImpl::Sample s;
  s.action = torch::tanh(u);
  auto lp = -0.5 * eps.pow(2) - log_std - kLogSqrt2Pi - log_one_minus_tanh_sq(u);
  s.log_prob = lp.sum(-1, true);
  return s;
}

TanhGaussianActorImpl::Sample TanhGaussianActorImpl::sample(const torch::Tensor& obs, torch::Generator& gen) {
  auto out = trunk->forward(obs);
  auto mean = out.narrow(1, 0, act_dim);
  auto eps = nn::randn(mean.sizes(), gen, mean.device());
  return squashed_gaussian(mean, out.narrow(1, act_dim, act_dim), eps);
}

torch::Tensor TanhGaussianActorImpl::deterministic(const torch::Tensor& obs) {
  return torch::tanh(trunk->forward(obs).narrow(1, 0, act_dim));
}

torch::Tensor TanhGaussianActorImpl::log_prob(const torch::Tensor& obs, const torch::Tensor& action) {
  auto out = trunk->forward(obs);
  auto mean = out.narrow(1, 0, act_dim);
  auto log_std = out.narrow(1, act_dim, act_dim).clamp(-5.0, 2.0);
  auto a = action.clamp(-1.0 + 1e-6, 1.0 - 1e-6);
  auto u = torch::atanh(a);
  auto z = (u - mean) / log_std.exp();
  auto lp = -0.5 * z.pow(2) - log_std - kLogSqrt2Pi - log_one_minus_tanh_sq(u);
  return lp.sum(1, true);
}

// ------------------------------------------------------------ Critic

CriticEnsembleImpl::CriticEnsembleImpl(int obs_dim, int act_dim, std::vector<int> hidden, int n, bool ln)
    : members(n) {
  TORCH_CHECK(n >= 1, "critic ensemble: expected at least 1 member, found ", n);
  net = register_module("net", EnsembleMlp(n, obs_dim + act_dim, hidden, 1, Activation::relu, ln));
}

torch::Tensor CriticEnsembleImpl::forward(const torch::Tensor& obs, const torch::Tensor& act) {
  return net->forward(torch::cat({obs, act}, 1));
}

torch::Tensor CriticEnsembleImpl::forward_per_member(const torch::Tensor& obs, const torch::Tensor& act) {
  return net->forward(torch::cat({obs.unsqueeze(0).expand({members, obs.size(0), obs.size(1)}), act}, 2));
}

void CriticEnsembleImpl::reset(torch::Generator& gen) { net->reset(gen); }

// ------------------------------------------------------------ updates

void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard ng;
  auto t = target.parameters();
  auto s = source.parameters();
  for (std::size_t i = 0; i < t.size(); ++i) t[i].mul_(1.0 - tau).add_(s[i], tau);
}

void hard_update(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard ng;
  auto t = target.parameters();
  auto s = source.parameters();
  for (std::size_t i = 0; i < t.size(); ++i) t[i].copy_(s[i]);
}

}  // namespace boms::nn
