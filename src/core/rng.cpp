#include "core/rng.hpp"

#include <numeric>

#include "core/hash.hpp"

namespace boms::core {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

namespace {
std::uint64_t hash_name(std::string_view s) { return fnv1a(s); }  // stable across platforms
}  // namespace

Rng::Rng(std::uint64_t seed) : seed_(seed), engine_(mix64(seed)) {}

Rng Rng::derive(std::string_view name) const { return Rng(mix64(seed_ ^ hash_name(name))); }

Rng Rng::derive(std::string_view name, std::uint64_t index) const {
  return Rng(mix64(mix64(seed_ ^ hash_name(name)) + index));
}

std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) { return Rng(seed).derive(name).seed(); }
std::uint64_t stream_seed(std::uint64_t seed, std::string_view name, std::uint64_t index) {
  return Rng(seed).derive(name, index).seed();
}

double Rng::uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(engine_); }
double Rng::uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
double Rng::normal() { return normal_(engine_); }
int Rng::integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }

std::vector<int> Rng::permutation(int n) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(p[i], p[integer(0, i)]);
  return p;
}

}  // namespace boms::core
