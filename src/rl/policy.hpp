// Turning a torch actor into a batch policy for the environments.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "envs/vec_env.hpp"
#include "nn/layers.hpp"

namespace boms::rl {

// Deterministic (tanh of the mean) or stochastic actions from `actor`.
// The generator is shared so repeated calls continue one random stream.
envs::BatchPolicy actor_policy(nn::TanhGaussianActor actor, bool deterministic,
                               std::shared_ptr<torch::Generator> gen = nullptr);

// actor_file_policy (an actor file as a batch policy) is declared in rl/actor_file.hpp.

// Row-major double matrix <-> float tensor.
torch::Tensor to_tensor(const envs::RowMatrix& m);
void from_tensor(const torch::Tensor& t, envs::RowMatrix& m);

}  // namespace boms::rl
