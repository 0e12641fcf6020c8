#include "nn/serialize.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "nn/device_tensor.hpp"

namespace boms::nn {

std::map<std::string, std::string> load_module_unchecked(torch::nn::Module& m, const std::string& path);
std::map<std::string, torch::Tensor> load_tensors_unchecked(const std::string& path);

namespace {
std::string shape_str(const torch::Tensor& t) {
  std::string s = "[";
  for (int i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

void atomic_save(torch::serialize::OutputArchive& ar, const std::string& path) {
  // A per-process temporary name: processes filling one cache never share it.
  std::string tmp = path + ".tmp" + std::to_string(::getpid());
  try {
    ar.save_to(tmp);
  } catch (const c10::Error& e) {
    throw IoError(path, "a writable file", std::string("write failed: ") + e.what_without_backtrace());
  }
  core::commit_file(tmp, path);
}

torch::serialize::InputArchive open(const std::string& path) {
  if (!std::filesystem::exists(path)) throw IoError(path, "a weights file", "no such file");
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(
        path, torch::kCPU);  // files are device-independent: read to the host, copied to the module's device
  } catch (const c10::Error& e) {
    throw InputError(path, "a boms weights file (torch archive)", "unreadable or corrupted data");
  }
  return ar;
}
}  // namespace

// FNV-1a 64 over every parameter and buffer (name, then bytes): saved in the
// metadata, checked on load. The torch archive's own CRCs are not verified by
// LibTorch 1.13, so flipped bytes would otherwise load silently.
namespace {
using Named = std::vector<std::pair<std::string, torch::Tensor>>;
std::string checksum_of(const Named& tensors) {
  core::Fnv1a h;
  for (const auto& [key, t] : tensors) {
    h.add(key);
    auto c = t.detach().to(torch::kCPU).contiguous();
    h.add(c.data_ptr(), c.numel() * c.element_size());
  }
  return core::hex16(h.value());
}
}  // namespace

std::string tensor_checksum(const torch::nn::Module& m) {
  Named all;
  for (const auto& p : m.named_parameters()) all.emplace_back("p/" + p.key(), p.value());
  for (const auto& b : m.named_buffers()) all.emplace_back("b/" + b.key(), b.value());
  return checksum_of(all);
}

void save_module(const torch::nn::Module& m, const std::string& path,
                 const std::map<std::string, std::string>& meta_in) {
  auto meta = meta_in;
  meta["tensors_fnv1a"] = tensor_checksum(m);
  torch::serialize::OutputArchive ar;
  // Written from the host whatever the device: a file loads on any device.
  for (const auto& p : m.named_parameters()) ar.write("p/" + p.key(), p.value().detach().cpu());
  for (const auto& b : m.named_buffers()) ar.write("b/" + b.key(), b.value().cpu());
  std::string keys;
  for (const auto& [k, v] : meta) {
    ar.write("meta/" + k, c10::IValue(v));
    keys += k + "\n";
  }
  ar.write("meta_keys", c10::IValue(keys));
  atomic_save(ar, path);
}

namespace {
std::string first_line(const c10::Error& e) {
  std::string s = e.what_without_backtrace();
  return s.substr(0, s.find('\n'));
}
void check_finite(const torch::Tensor& t, const std::string& path, const std::string& key) {
  if (t.is_floating_point() && t.numel() > 0 && !torch::isfinite(t).all().item<bool>())
    throw InputError(path + ": tensor '" + key + "'", "finite values", "NaN or inf");
}
}  // namespace

std::map<std::string, std::string> load_module(torch::nn::Module& m, const std::string& path) {
  try {
    return load_module_unchecked(m, path);
  } catch (const c10::Error& e) {
    throw InputError(path, "a boms weights file (torch archive)", "corrupted data (" + first_line(e) + ")");
  }
}

std::map<std::string, std::string> load_module_unchecked(torch::nn::Module& m, const std::string& path) {
  auto ar = open(path);
  torch::NoGradGuard ng;
  Named loaded;  // the file's tensors (on the host), in the module's order: the checksum is theirs
  auto load_one = [&](const std::string& key, torch::Tensor& dst) {
    torch::Tensor t;
    if (!ar.try_read(key, t))
      throw InputError(path + ": tensor '" + key.substr(2) + "'", "present with shape " + shape_str(dst),
                       "missing");
    if (!t.sizes().equals(dst.sizes()))
      throw InputError(path + ": tensor '" + key.substr(2) + "'", "shape " + shape_str(dst),
                       "shape " + shape_str(t));
    check_finite(t, path, key.substr(2));
    dst.copy_(t);
    loaded.emplace_back(key, t);
  };
  for (auto& p : m.named_parameters()) load_one("p/" + p.key(), p.value());
  for (auto& b : m.named_buffers()) load_one("b/" + b.key(), b.value());
  std::map<std::string, std::string> meta;
  c10::IValue keys;
  if (ar.try_read("meta_keys", keys)) {
    std::string all = keys.toStringRef(), k;
    for (char c : all) {
      if (c == '\n') {
        c10::IValue v;
        if (ar.try_read("meta/" + k, v)) meta[k] = v.toStringRef();
        k.clear();
      } else {
        k += c;
      }
    }
  }
  const bool has_tensors = !m.named_parameters().is_empty() || !m.named_buffers().is_empty();
  if (has_tensors && meta.count("tensors_fnv1a")) {
    const std::string got = checksum_of(loaded);
    if (got != meta["tensors_fnv1a"])
      throw InputError(path, "tensors matching the file's checksum " + meta["tensors_fnv1a"],
                       "checksum " + got + " (the file is corrupted)");
  }
  return meta;
}

void save_tensors(const std::map<std::string, torch::Tensor>& t, const std::string& path) {
  torch::serialize::OutputArchive ar;
  std::string keys;
  for (const auto& [k, v] : t) {
    ar.write("t/" + k, v.detach().cpu());
    keys += k + "\n";
  }
  ar.write("keys", c10::IValue(keys));
  atomic_save(ar, path);
}

void save_adam(const torch::optim::Adam& o, const std::string& path) {
  torch::serialize::OutputArchive ar;
  o.save(ar);
  atomic_save(ar, path);
}

void load_adam(torch::optim::Adam& o, const std::string& path) {
  torch::serialize::InputArchive ar;
  ar.load_from(path, device());  // the moments where the parameters are
  o.load(ar);
}

std::map<std::string, torch::Tensor> load_tensors(const std::string& path) {
  try {
    return load_tensors_unchecked(path);
  } catch (const c10::Error& e) {
    throw InputError(path, "a boms tensor file (torch archive)", "corrupted data (" + first_line(e) + ")");
  }
}

std::map<std::string, torch::Tensor> load_tensors_unchecked(const std::string& path) {
  auto ar = open(path);
  c10::IValue keys;
  if (!ar.try_read("keys", keys)) throw InputError(path, "a boms tensor file with a key list", "no key list");
  std::map<std::string, torch::Tensor> out;
  std::string k;
  for (char c : keys.toStringRef()) {
    if (c == '\n') {
      torch::Tensor t;
      if (!ar.try_read("t/" + k, t)) throw InputError(path + ": tensor '" + k + "'", "present", "missing");
      check_finite(t, path, k);
      out[k] = t;
      k.clear();
    } else {
      k += c;
    }
  }
  return out;
}

}  // namespace boms::nn

namespace boms::nn {
std::map<std::string, std::string> read_metadata(const std::string& path) {
  torch::nn::Module empty;
  return load_module(empty, path);
}
}  // namespace boms::nn
