// Forward declarations of the network modules, for headers that only name
// them (references, declared parameters and return types) and so stay free of
// LibTorch: the CLI (apps/) includes only such headers (test Layers.AppsAreTorchFree).
#pragma once

namespace boms::nn {
class TanhGaussianActor;  // nn/layers.hpp
}  // namespace boms::nn

namespace boms::dynamics {
class ProbabilisticEnsemble;  // dynamics/probabilistic_ensemble.hpp
}  // namespace boms::dynamics
