#include "core/config.hpp"

#include <toml++/toml.h>

#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace boms::core {

struct Config::Shared {
  toml::table root;
  std::string source;
  std::set<std::string> used;  // dotted keys read so far
};

Config::Config() : shared_(std::make_shared<Shared>()), table_(&shared_->root) {}

Config::Config(std::shared_ptr<Shared> shared, const toml::table* table, std::string prefix)
    : shared_(std::move(shared)), table_(table), prefix_(std::move(prefix)), source_(shared_->source) {}

Config Config::parse(const std::string& text, const std::string& source) {
  auto shared = std::make_shared<Shared>();
  shared->source = source;
  try {
    shared->root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << source << ":" << e.source().begin.line << ":" << e.source().begin.column;
    throw ConfigError(where.str(), "valid TOML", std::string(e.description()));
  }
  Config c(shared, &shared->root, "");
  return c;
}

Config Config::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path, "a readable TOML file", "no such file or no permission");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

std::string Config::path_of(const std::string& key) const {
  return (source_.empty() ? std::string("config") : source_) + ": key '" + prefix_ + key + "'";
}

void Config::mark(const std::string& key) const { shared_->used.insert(prefix_ + key); }

bool Config::has(const std::string& key) const { return table_ && table_->contains(key); }

std::string Config::toml_text() const {
  if (!table_) return "";
  std::ostringstream out;
  out << toml::toml_formatter(*table_);
  return out.str();
}

namespace {
const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}
}  // namespace

double Config::get(const std::string& key, double fallback) const {
  if (!has(key)) return fallback;
  mark(key);
  const toml::node& n = *table_->get(key);
  if (auto v = n.value_exact<double>()) return *v;
  if (auto v = n.value_exact<std::int64_t>()) return static_cast<double>(*v);
  throw ConfigError(path_of(key), "a number", type_name(n));
}

std::int64_t Config::get(const std::string& key, std::int64_t fallback) const {
  if (!has(key)) return fallback;
  mark(key);
  const toml::node& n = *table_->get(key);
  if (auto v = n.value_exact<std::int64_t>()) return *v;
  throw ConfigError(path_of(key), "an integer", type_name(n));
}

int Config::get(const std::string& key, int fallback) const {
  std::int64_t v = get(key, static_cast<std::int64_t>(fallback));
  if (v < INT32_MIN || v > INT32_MAX) throw ConfigError(path_of(key), "a 32-bit integer", std::to_string(v));
  return static_cast<int>(v);
}

bool Config::get(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  mark(key);
  const toml::node& n = *table_->get(key);
  if (auto v = n.value_exact<bool>()) return *v;
  throw ConfigError(path_of(key), "a boolean (true or false)", type_name(n));
}

std::string Config::get(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  mark(key);
  const toml::node& n = *table_->get(key);
  if (auto v = n.value_exact<std::string>()) return *v;
  throw ConfigError(path_of(key), "a string", type_name(n));
}

std::string Config::get(const std::string& key, const char* fallback) const {
  return get(key, std::string(fallback));
}

std::vector<double> Config::get(const std::string& key, const std::vector<double>& fallback) const {
  if (!has(key)) return fallback;
  mark(key);
  const toml::node& n = *table_->get(key);
  const toml::array* arr = n.as_array();
  if (!arr) throw ConfigError(path_of(key), "an array of numbers", type_name(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    if (auto v = e.value_exact<double>())
      out.push_back(*v);
    else if (auto w = e.value_exact<std::int64_t>())
      out.push_back(static_cast<double>(*w));
    else
      throw ConfigError(path_of(key) + "[" + std::to_string(i) + "]", "a number", type_name(e));
  }
  return out;
}

Config Config::section(const std::string& key) const {
  if (!has(key)) return Config(shared_, nullptr, prefix_ + key + ".");
  const toml::node& n = *table_->get(key);
  const toml::table* t = n.as_table();
  if (!t) throw ConfigError(path_of(key), "a table [" + prefix_ + key + "]", type_name(n));
  mark(key);
  return Config(shared_, t, prefix_ + key + ".");
}

namespace {
void first_unused(const toml::table& t, const std::string& prefix, const std::set<std::string>& used,
                  std::string& out) {
  for (auto&& [k, v] : t) {
    if (!out.empty()) return;
    std::string full = prefix + std::string(k.str());
    if (!used.count(full)) {
      out = full;
      return;
    }
    if (auto sub = v.as_table()) first_unused(*sub, full + ".", used, out);
  }
}
}  // namespace

void Config::check_all_used() const {
  if (!table_) return;
  std::string unused;
  first_unused(*table_, prefix_, shared_->used, unused);
  if (!unused.empty())
    throw ConfigError((source_.empty() ? std::string("config") : source_) + ": key '" + unused + "'",
                      "only known keys", "an unknown key (a typo, or a key this version does not use)");
}

}  // namespace boms::core
