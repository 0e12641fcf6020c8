#include "nn/serialize.hpp"

#include <filesystem>

#include "core/error.hpp"

namespace boms::nn {

namespace {
std::string shape_str(const torch::Tensor& t) {
  std::string s = "[";
  for (int i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

void atomic_save(torch::serialize::OutputArchive& ar, const std::string& path) {
  std::string tmp = path + ".tmp";
  try {
    ar.save_to(tmp);
  } catch (const c10::Error& e) {
    throw IoError(path, "a writable file", std::string("write failed: ") + e.what_without_backtrace());
  }
  std::filesystem::rename(tmp, path);
}

torch::serialize::InputArchive open(const std::string& path) {
  if (!std::filesystem::exists(path)) throw IoError(path, "a weights file", "no such file");
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path);
  } catch (const c10::Error& e) {
    throw InputError(path, "a boms weights file (torch archive)", "unreadable or corrupted data");
  }
  return ar;
}
}  // namespace

void save_module(const torch::nn::Module& m, const std::string& path, const std::map<std::string, std::string>& meta) {
  torch::serialize::OutputArchive ar;
  for (const auto& p : m.named_parameters()) ar.write("p/" + p.key(), p.value().detach());
  for (const auto& b : m.named_buffers()) ar.write("b/" + b.key(), b.value());
  std::string keys;
  for (const auto& [k, v] : meta) {
    ar.write("meta/" + k, c10::IValue(v));
    keys += k + "\n";
  }
  ar.write("meta_keys", c10::IValue(keys));
  atomic_save(ar, path);
}

std::map<std::string, std::string> load_module(torch::nn::Module& m, const std::string& path) {
  auto ar = open(path);
  torch::NoGradGuard ng;
  auto load_one = [&](const std::string& key, torch::Tensor& dst) {
    torch::Tensor t;
    if (!ar.try_read(key, t))
      throw InputError(path + ": tensor '" + key.substr(2) + "'", "present with shape " + shape_str(dst), "missing");
    if (!t.sizes().equals(dst.sizes()))
      throw InputError(path + ": tensor '" + key.substr(2) + "'", "shape " + shape_str(dst), "shape " + shape_str(t));
    dst.copy_(t);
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
  return meta;
}

void save_tensors(const std::map<std::string, torch::Tensor>& t, const std::string& path) {
  torch::serialize::OutputArchive ar;
  std::string keys;
  for (const auto& [k, v] : t) {
    ar.write("t/" + k, v.detach());
    keys += k + "\n";
  }
  ar.write("keys", c10::IValue(keys));
  atomic_save(ar, path);
}

std::map<std::string, torch::Tensor> load_tensors(const std::string& path) {
  auto ar = open(path);
  c10::IValue keys;
  if (!ar.try_read("keys", keys)) throw InputError(path, "a boms tensor file with a key list", "no key list");
  std::map<std::string, torch::Tensor> out;
  std::string k;
  for (char c : keys.toStringRef()) {
    if (c == '\n') {
      torch::Tensor t;
      if (!ar.try_read("t/" + k, t)) throw InputError(path + ": tensor '" + k + "'", "present", "missing");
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
