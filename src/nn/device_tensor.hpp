// Tensors on the selected device (nn/device.hpp). Code creates tensors with
// options(), moves host data with to_device(), reads results with host() or
// scalar(), and draws random numbers on the host with its CPU generator (the
// streams are the same on every device) before moving them.
#pragma once

#include <torch/torch.h>

#include "nn/device.hpp"

namespace boms::nn {

torch::Device device();
// Float32 (or `dtype`) on the device.
torch::TensorOptions options(torch::ScalarType dtype = torch::kFloat);
// `t` on the device (no copy when it is there already).
torch::Tensor to_device(const torch::Tensor& t);
// `t` on the host, for reading. A tensor on the meta device (the device audit
// of the tests: shapes without data) reads as zeros of its shape.
torch::Tensor host(const torch::Tensor& t);
double scalar(const torch::Tensor& t);
bool truth(const torch::Tensor& t);
// Random draws with a host generator, moved to `on` (the streams, and so the
// numbers, are those of the same call on the host).
torch::Tensor randn(at::IntArrayRef sizes, torch::Generator& gen, torch::Device on = device());
torch::Tensor rand(at::IntArrayRef sizes, torch::Generator& gen, torch::Device on = device());
torch::Tensor randint(std::int64_t high, at::IntArrayRef sizes, torch::Generator& gen,
                      torch::Device on = device());
torch::Tensor randperm(std::int64_t n, torch::Generator& gen, torch::Device on = device());
// In place, drawn on the host: t ~ U(lo, hi) or N(mean, std) elementwise.
void uniform_(torch::Tensor& t, double lo, double hi, torch::Generator& gen);
void normal_(torch::Tensor& t, double mean, double std, torch::Generator& gen);
// A module's parameters and buffers onto the device.
void to_device(torch::nn::Module& m);

// Tests only: select a device LibTorch has without data (torch::kMeta), so
// that a tensor made on the host where the device was asked for fails the
// first operation that mixes the two.
void set_device_for_tests(torch::Device d);

}  // namespace boms::nn
