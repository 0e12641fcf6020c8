// TOML configuration with strict keys. A Config reads values by key; every key
// of the file must be read by someone before check_all_used(), otherwise the
// file has a typo or a stale key and loading fails with its name and place.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace boms::core {

class Config {
 public:
  // Parses a TOML file; throws IoError when unreadable, ConfigError on syntax.
  static Config load_file(const std::string& path);
  // Parses TOML text; `source` names it in errors.
  static Config parse(const std::string& text, const std::string& source);
  Config();  // empty: every get returns its default

  bool has(const std::string& key) const;
  // Typed getters; a present value of the wrong type is a ConfigError.
  double get(const std::string& key, double fallback) const;
  std::int64_t get(const std::string& key, std::int64_t fallback) const;
  int get(const std::string& key, int fallback) const;
  bool get(const std::string& key, bool fallback) const;
  std::string get(const std::string& key, const std::string& fallback) const;
  std::string get(const std::string& key, const char* fallback) const;
  std::vector<double> get(const std::string& key, const std::vector<double>& fallback) const;
  // The sub-table [key] (empty Config when absent).
  Config section(const std::string& key) const;
  // This table as TOML text (its keys only; marks nothing as used).
  std::string toml_text() const;
  // Throws ConfigError naming the first key that nobody read.
  void check_all_used() const;
  const std::string& source() const { return source_; }

 private:
  struct Shared;
  Config(std::shared_ptr<Shared> shared, const toml::table* table, std::string prefix);
  std::string path_of(const std::string& key) const;
  void mark(const std::string& key) const;
  std::shared_ptr<Shared> shared_;
  const toml::table* table_ = nullptr;
  std::string prefix_;  // "sac." for [sac]
  std::string source_;
};

}  // namespace boms::core
