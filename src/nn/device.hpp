// The compute device of every network, ensemble and batched rollout: `cpu`
// (the default), or `cuda` / `cuda:N` with a CUDA build of LibTorch. Set once
// from the command line (`--device`) or a profile's `[run] device`; the
// MuJoCo simulation and the replay storage stay on the host, and every
// checkpoint is written from the host, so files load on any device.
// Torch-free: the CLI (apps/) includes it; tensors are in nn/device_tensor.hpp.
#pragma once

#include <string>

namespace boms::nn {

// Parses and selects `spec` ("cpu", "cuda", "cuda:N"). InputError naming
// `where` for another spelling, and for cuda when this LibTorch has no CUDA
// or no such device (saying what it has).
void set_device(const std::string& spec, const std::string& where = "--device");
// The selected device as written ("cpu", "cuda:0", ...).
std::string device_name();
// True once set_device ran: a profile's `[run] device` yields to `--device`.
bool device_chosen();
// The profile's device unless --device chose one already.
void set_device_default(const std::string& spec, const std::string& where);
// What this LibTorch can run on, for errors and `boms env`: "cpu" or "cpu, cuda (N devices)".
std::string devices_available();

}  // namespace boms::nn
