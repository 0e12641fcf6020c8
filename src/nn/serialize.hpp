// Saving and loading module weights with shape checks: a file whose tensor
// names or shapes do not match the module gets an error naming the tensor.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

namespace boms::nn {

// Writes every named parameter and buffer, plus string metadata, to `path`
// (atomically: a temporary file renamed into place).
void save_module(const torch::nn::Module& m, const std::string& path,
                 const std::map<std::string, std::string>& meta = {});
// Reads weights into `m`; returns the metadata. Throws InputError on a
// missing tensor, a shape mismatch or an unreadable file.
std::map<std::string, std::string> load_module(torch::nn::Module& m, const std::string& path);

// An Adam optimizer's state (moments, step counts), written atomically; loaded into an
// optimizer over the same parameters.
void save_adam(const torch::optim::Adam& o, const std::string& path);
void load_adam(torch::optim::Adam& o, const std::string& path);

// Named tensors (not a module): optimizer moments, log-alpha, ...
void save_tensors(const std::map<std::string, torch::Tensor>& t, const std::string& path);
std::map<std::string, torch::Tensor> load_tensors(const std::string& path);

}  // namespace boms::nn

namespace boms::nn {
// The metadata strings of a file written by save_module, without loading weights.
std::map<std::string, std::string> read_metadata(const std::string& path);
}  // namespace boms::nn
