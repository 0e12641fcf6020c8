// Network building blocks: MLPs, batched ensemble layers, the SAC actor and
// twin critic. Shapes: batches are [B, dim]; ensembles are [K, B, dim].
#pragma once

#include <torch/torch.h>

#include <vector>

namespace boms::nn {

enum class Activation { relu, swish };

// K independent linear layers applied in one batched matmul:
// y[k] = x[k] @ W[k] + b[k], W: [K, in, out], b: [K, 1, out].
struct EnsembleLinearImpl : torch::nn::Module {
  EnsembleLinearImpl(int members, int in, int out);
  torch::Tensor forward(const torch::Tensor& x);  // [K, B, in] -> [K, B, out]
  // Uniform(-1/sqrt(in), 1/sqrt(in)) for weight and bias (torch.nn.Linear's bound).
  void reset(torch::Generator& gen);
  // Truncated normal with std 1/(2 sqrt(in)) for weights, zero bias (MBPO/MOPO).
  void reset_truncated_normal(torch::Generator& gen);
  int members, in, out;
  torch::Tensor weight, bias;
};
TORCH_MODULE(EnsembleLinear);

// K MLPs in lockstep: hidden layers with an activation, a linear output layer.
// layer_norm: each hidden layer's output is normalized over its units (no
// learned scale or shift, so the parameters are those without it) before the
// activation, as the critics of RLPD and of many offline fine-tuning methods.
struct EnsembleMlpImpl : torch::nn::Module {
  EnsembleMlpImpl(int members, int in, std::vector<int> hidden, int out, Activation act,
                  bool layer_norm = false);
  // x: [K, B, in], or [B, in] (shared by all members).
  torch::Tensor forward(torch::Tensor x);
  void reset(torch::Generator& gen);
  std::vector<EnsembleLinear> layers;
  Activation activation;
  int members;
  bool layer_norm = false;
};
TORCH_MODULE(EnsembleMlp);

// y = x W^T + b (torch::nn::Linear's layout and parameter names), its
// parameters made on the device of nn/device.hpp and initialized by reset().
struct LinearImpl : torch::nn::Module {
  LinearImpl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight, bias;  // [out, in], [out]
};
TORCH_MODULE(Linear);

// A plain MLP (one member), for actors and value functions.
struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, std::vector<int> hidden, int out, Activation act = Activation::relu);
  torch::Tensor forward(torch::Tensor x);
  void reset(torch::Generator& gen);
  torch::nn::ModuleList layers;
  std::vector<Linear> linears;
  Activation activation;
};
TORCH_MODULE(Mlp);

// Tanh-squashed Gaussian policy with state-dependent log-std in [-5, 2].
struct TanhGaussianActorImpl : torch::nn::Module {
  TanhGaussianActorImpl(int obs_dim, int act_dim, std::vector<int> hidden);
  struct Sample {
    torch::Tensor action;    // [B, act_dim] in (-1, 1)
    torch::Tensor log_prob;  // [B, 1], with the tanh change of variables
  };
  Sample sample(const torch::Tensor& obs, torch::Generator& gen);
  torch::Tensor deterministic(const torch::Tensor& obs);  // tanh(mean)
  // Log-probability of given actions (in (-1, 1)) under the policy, [B, 1].
  torch::Tensor log_prob(const torch::Tensor& obs, const torch::Tensor& action);
  void reset(torch::Generator& gen);
  Mlp trunk{nullptr};
  int act_dim;
};
TORCH_MODULE(TanhGaussianActor);

// The tanh-squashed Gaussian sample from raw network outputs: log-std clamped
// to [-5, 2], u = mean + std * eps, action = tanh(u), log-prob with the tanh
// change of variables summed over the last dim (kept). Any leading dims.
TanhGaussianActorImpl::Sample squashed_gaussian(const torch::Tensor& mean, const torch::Tensor& raw_log_std,
                                                const torch::Tensor& eps);

// N Q networks Q_k(s, a) evaluated in one batched pass (N = 2: SAC's twin
// critics; N = 10: the critic ensemble of RAVL / EDAC / Unifloral's MOPO).
struct CriticEnsembleImpl : torch::nn::Module {
  CriticEnsembleImpl(int obs_dim, int act_dim, std::vector<int> hidden, int members = 2,
                     bool layer_norm = false);
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& act);  // [N, B, 1]
  // Each member on its own actions: act [N, B, act_dim] -> [N, B, 1].
  torch::Tensor forward_per_member(const torch::Tensor& obs, const torch::Tensor& act);
  void reset(torch::Generator& gen);
  EnsembleMlp net{nullptr};
  int members;
};
TORCH_MODULE(CriticEnsemble);

torch::Tensor activate(const torch::Tensor& x, Activation a);

// target <- (1 - tau) target + tau source, parameter by parameter.
void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);
void hard_update(torch::nn::Module& target, const torch::nn::Module& source);

// A CPU generator seeded from a 64-bit seed.
torch::Generator make_generator(std::uint64_t seed);

}  // namespace boms::nn
