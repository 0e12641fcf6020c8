#include "data/paths.hpp"

#include <cstdlib>
#include <string>

#include "core/error.hpp"

namespace boms::data {

std::string default_data_dir() {
  if (const char* d = std::getenv("BOMS_DATA_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/boms/datasets";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/boms/datasets";
  return ".cache/boms/datasets";
}

DatasetName parse_dataset_name(const std::string& name) {
  // The longest matching kind, so "medium-replay" wins over "medium" (and "medium-expert" over "expert").
  std::string best, all;
  for (const char* k : kKinds) {
    const std::string suffix = std::string("-") + k;
    all += (all.empty() ? "" : ", ") + std::string(k);
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        suffix.size() > best.size() + 1)
      best = k;
  }
  if (!best.empty()) return {name.substr(0, name.size() - best.size() - 1), best};
  throw InputError("dataset name", "TASK-KIND with KIND one of " + all, "'" + name + "'");
}

}  // namespace boms::data
