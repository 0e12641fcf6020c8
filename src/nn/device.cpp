#include "nn/device.hpp"

#include <torch/torch.h>

#include <regex>

#include "core/error.hpp"
#include "nn/device_tensor.hpp"

namespace boms::nn {

namespace {
struct State {
  torch::Device device{torch::kCPU};
  bool chosen = false;
};
State& state() {
  static State s;
  return s;
}
}  // namespace

std::string devices_available() {
  const bool cuda = torch::cuda::is_available();
  if (!cuda) return "cpu";
  return "cpu, cuda (" + std::to_string(torch::cuda::device_count()) + " device(s))";
}

void set_device(const std::string& spec, const std::string& where) {
  static const std::regex form("cpu|cuda(:[0-9]{1,3})?");
  if (!std::regex_match(spec, form)) throw InputError(where, "cpu, cuda or cuda:N", "'" + spec + "'");
  torch::Device d(spec);
  if (d.is_cuda()) {
    if (!torch::cuda::is_available())
      throw InputError(where, "a device this LibTorch can run on (" + devices_available() + ")",
                       "'" + spec +
                           "', but this LibTorch " TORCH_VERSION
                           " has no CUDA (a CPU-only build, or no GPU "
                           "visible); build against a CUDA LibTorch (docs/GUIDE.md, 'Training on a GPU')");
    const int n = static_cast<int>(torch::cuda::device_count());
    if (d.has_index() && d.index() >= n)
      throw InputError(where, "a CUDA device index below " + std::to_string(n), "'" + spec + "'");
    if (!d.has_index()) d = torch::Device(torch::kCUDA, 0);
  }
  state().device = d;
  state().chosen = true;
}

void set_device_default(const std::string& spec, const std::string& where) {
  if (!state().chosen && !spec.empty()) set_device(spec, where);
}

std::string device_name() { return state().device.str(); }
bool device_chosen() { return state().chosen; }

torch::Device device() { return state().device; }
torch::TensorOptions options(torch::ScalarType dtype) {
  return torch::TensorOptions().dtype(dtype).device(device());
}
torch::Tensor to_device(const torch::Tensor& t) { return t.device() == device() ? t : t.to(device()); }

torch::Tensor host(const torch::Tensor& t) {
  if (t.is_meta()) return torch::zeros(t.sizes(), t.options().device(torch::kCPU));
  return t.device().is_cpu() ? t : t.cpu();
}
double scalar(const torch::Tensor& t) { return host(t).item<double>(); }
bool truth(const torch::Tensor& t) { return host(t).item<bool>(); }

void to_device(torch::nn::Module& m) {
  bool there = true;
  for (const auto& p : m.parameters()) there = there && p.device() == device();
  for (const auto& b : m.buffers()) there = there && b.device() == device();
  // (A module made elsewhere; modules of boms make their tensors on the device.)
  if (!there) m.to(device());
}

torch::Tensor randn(at::IntArrayRef sizes, torch::Generator& gen, torch::Device on) {
  return torch::randn(sizes, gen).to(on);
}
torch::Tensor rand(at::IntArrayRef sizes, torch::Generator& gen, torch::Device on) {
  return torch::rand(sizes, gen).to(on);
}
torch::Tensor randint(std::int64_t high, at::IntArrayRef sizes, torch::Generator& gen, torch::Device on) {
  return torch::randint(high, sizes, gen, torch::kLong).to(on);
}
torch::Tensor randperm(std::int64_t n, torch::Generator& gen, torch::Device on) {
  return torch::randperm(n, gen, torch::kLong).to(on);
}
void uniform_(torch::Tensor& t, double lo, double hi, torch::Generator& gen) {
  torch::NoGradGuard ng;
  if (t.is_cpu()) {
    t.uniform_(lo, hi, gen);
  } else {
    t.copy_(torch::empty(t.sizes(), t.options().device(torch::kCPU)).uniform_(lo, hi, gen));
  }
}
void normal_(torch::Tensor& t, double mean, double std, torch::Generator& gen) {
  torch::NoGradGuard ng;
  if (t.is_cpu()) {
    t.normal_(mean, std, gen);
  } else {
    t.copy_(torch::empty(t.sizes(), t.options().device(torch::kCPU)).normal_(mean, std, gen));
  }
}

void set_device_for_tests(torch::Device d) {
  state().device = d;
  state().chosen = true;
}

}  // namespace boms::nn
