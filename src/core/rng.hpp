// One seeded source of randomness. The `--seed` of the CLI makes a root Rng;
// every component derives its own stream by name, so adding a component does
// not shift the random numbers of the others.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "core/streams.hpp"

namespace boms::core {

class Rng {
 public:
  using Engine = std::mt19937_64;
  explicit Rng(std::uint64_t seed = 0);

  std::uint64_t seed() const { return seed_; }  // the seed this stream was made from
  // A child stream whose seed depends only on this seed and the name.
  Rng derive(std::string_view name) const;
  // A child stream for the index-th member of a family (trial k, worker k, ...).
  Rng derive(std::string_view name, std::uint64_t index) const;
  // The same by a registered stream (core/streams.hpp), in its form: plain,
  // indexed or suffixed (the name plus the suffix). A form that does not
  // match the stream's is a std::logic_error.
  Rng derive(const Stream& stream) const;
  Rng derive(const Stream& stream, std::uint64_t index) const;
  Rng derive(const Stream& stream, std::string_view suffix) const;

  double uniform();                       // in [0, 1)
  double uniform(double lo, double hi);   // in [lo, hi)
  double normal();                        // standard normal
  int integer(int lo, int hi_inclusive);  // uniform integer in [lo, hi]
  std::vector<int> permutation(int n);    // uniform random permutation of 0..n-1
  std::uint64_t next_u64() { return engine_(); }
  Engine& engine() { return engine_; }

 private:
  std::uint64_t seed_;
  Engine engine_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// The seed of a named child stream: Rng(seed).derive(name[, index]).seed().
// Every component that hands a seed to another library (a torch generator, an
// environment reset) takes it from here, never from arithmetic on the seed.
std::uint64_t stream_seed(std::uint64_t seed, std::string_view name);
std::uint64_t stream_seed(std::uint64_t seed, std::string_view name, std::uint64_t index);
std::uint64_t stream_seed(std::uint64_t seed, const Stream& stream);
std::uint64_t stream_seed(std::uint64_t seed, const Stream& stream, std::uint64_t index);

// SplitMix64 finalizer: a well-mixed 64-bit hash of x.
std::uint64_t mix64(std::uint64_t x);

}  // namespace boms::core
