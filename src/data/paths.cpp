#include "data/paths.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace boms::data {

std::string default_data_dir() {
  if (const char* d = std::getenv("BOMS_DATA_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/boms/datasets";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/boms/datasets";
  return ".cache/boms/datasets";
}

DatasetName parse_dataset_name(const std::string& name) {
  // Longest kind first so "medium-replay" wins over "medium".
  for (const char* k : {"medium-replay", "medium-expert", "random", "medium", "expert", "human", "cloned", "mixed"}) {
    std::string suffix = std::string("-") + k;
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return {name.substr(0, name.size() - suffix.size()), k};
  }
  throw InputError("dataset name",
                   "TASK-KIND with KIND one of random, medium, medium-replay, expert, medium-expert, human, cloned, mixed",
                   "'" + name + "'");
}

}  // namespace boms::data
