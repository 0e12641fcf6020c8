// Behavior cloning: an actor fitted to a dataset's actions by maximum
// likelihood (RAMBO's pretraining; the imitation policy of Adroit's cloned datasets).
#pragma once

#include <cstdint>

#include "data/dataset.hpp"
#include "nn/fwd.hpp"

namespace boms::rl {

// `epochs` passes over the dataset in shuffled minibatches of `batch` rows,
// Adam at `lr`, minimizing -log pi(a | s) (actions clamped inside (-1, 1)).
// The minibatch order draws from `seed`. Returns the last epoch's mean loss.
double behavior_clone(nn::TanhGaussianActor& actor, const data::Dataset& d, int epochs, int batch, double lr,
                      std::uint64_t seed);

}  // namespace boms::rl
