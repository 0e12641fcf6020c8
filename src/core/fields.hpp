// Table-driven TOML sections: one list maps each key of a [section] to a field
// of a config struct with the check its value must pass, and the same list
// reads the section (strict keys stay the caller's Config::check_all_used())
// and writes a config back as TOML that reads to the same values.
//
//   static const core::Fields<SacConfig> kFields = core::Fields<SacConfig>()
//       .add("gamma", &SacConfig::gamma, core::between(0, 1, "()"))
//       .add("batch_size", &SacConfig::batch_size, core::above(0));
//   SacConfig c = kFields.read(table, "sac", base);
//
// A field is a data member pointer or a callable taking C& and returning a
// reference (for nested members). Errors name "<file>: <section>.<key>".
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"

namespace boms::core {

// What a number (or each element of a list of numbers) must satisfy: an
// interval with open, closed or absent ends, always finite. `expected` is
// the text an error gives; generated from the ends unless set.
struct Bound {
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;
  bool integer = false;  // lists of layer widths: whole numbers only
  std::string expected;
  bool ok(double x) const;
  std::string text() const;
  Bound& says(std::string e) {
    expected = std::move(e);
    return *this;
  }
  Bound& whole() {
    integer = true;
    return *this;
  }
};
Bound any_number();         // finite
Bound at_least(double lo);  // ">= lo"
Bound above(double lo);     // "> lo"
Bound at_most(double hi);   // "<= hi"
// "in [lo, hi]"; ends "()" "(]" "[)" or "[]".
Bound between(double lo, double hi, const char* ends = "[]");

// TOML text of one value, as Config reads it back to the same value.
std::string toml_value(double x);
std::string toml_value(const std::string& s);

template <class C>
class Fields {
 public:
  // A number, a flag, a string or a list of numbers.
  template <class Access>
  Fields& add(std::string key, Access access, Bound bound = any_number()) {
    using V = std::remove_cvref_t<std::invoke_result_t<Access, C&>>;
    fields_.push_back({key,
                       [key, access, bound](const Config& t, C& c, const std::string& where) {
                         V& v = std::invoke(access, c);
                         read_value(t, key, v, bound, where + key);
                       },
                       [key, access](const C& c) {
                         const V& v = std::invoke(access, const_cast<C&>(c));
                         return key + " = " + write_value(v);
                       }});
    return *this;
  }
  // A string that must be one of `names` (the expected text lists them
  // unless `expected` is given).
  template <class Access>
  Fields& one_of(std::string key, Access access, std::vector<std::string> names, std::string expected = {}) {
    fields_.push_back({key,
                       [key, access, names, expected](const Config& t, C& c, const std::string& where) {
                         std::string& v = std::invoke(access, c);
                         v = t.get(key, v);
                         for (const auto& n : names)
                           if (v == n) return;
                         std::string list;
                         for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
                         throw ConfigError(where + key, expected.empty() ? "one of " + list : expected,
                                           "'" + v + "'");
                       },
                       [key, access](const C& c) {
                         return key + " = " + toml_value(std::invoke(access, const_cast<C&>(c)));
                       }});
    return *this;
  }
  // A named choice (an enum): `parse` maps a name to the value and throws a
  // boms::Error for an unknown one (rethrown naming the file and key);
  // `name` maps it back.
  template <class Access, class Parse, class Name>
  Fields& choice(std::string key, Access access, Parse parse, Name name) {
    fields_.push_back({key,
                       [key, access, parse, name](const Config& t, C& c, const std::string& where) {
                         auto& v = std::invoke(access, c);
                         const std::string s = t.get(key, name(v));
                         try {
                           v = parse(s);
                         } catch (const Error& e) {
                           throw ConfigError(where + key, e.expected(), e.found());
                         }
                       },
                       [key, access, name](const C& c) {
                         return key + " = " + toml_value(name(std::invoke(access, const_cast<C&>(c))));
                       }});
    return *this;
  }

  // Applies the keys of `table` present in the list over `base`, checking
  // each; `section` names the table in errors ("sac", "mopo.sac").
  C read(const Config& table, const std::string& section, C base) const {
    const std::string where = table.source() + ": " + section + ".";
    for (const auto& f : fields_) f.read(table, base, where);
    return base;
  }
  // Every field of `c` as TOML lines "key = value" (no table header).
  std::string toml(const C& c) const {
    std::string out;
    for (const auto& f : fields_) out += f.write(c) + "\n";
    return out;
  }
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& f : fields_) k.push_back(f.key);
    return k;
  }

 private:
  struct Field {
    std::string key;
    std::function<void(const Config&, C&, const std::string&)> read;
    std::function<std::string(const C&)> write;
  };
  std::vector<Field> fields_;

  template <class V>
  static std::string found_text(const V& v) {
    return std::to_string(v);
  }
  template <class V>
  static void read_value(const Config& t, const std::string& key, V& v, const Bound& b,
                         const std::string& where) {
    if constexpr (std::is_same_v<V, bool> || std::is_same_v<V, std::string>) {
      v = t.get(key, v);
    } else if constexpr (std::is_arithmetic_v<V>) {
      v = t.get(key, v);
      if (!b.ok(static_cast<double>(v))) throw ConfigError(where, b.text(), found_text(v));
    } else {  // std::vector of numbers
      using E = typename V::value_type;
      std::vector<double> d(v.begin(), v.end());
      d = t.get(key, d);
      V out;
      for (double x : d) {
        if (!b.ok(x)) throw ConfigError(where, b.text(), std::to_string(x));
        if constexpr (std::is_integral_v<E>)  // a cast of a value out of E's range is undefined
          if (!(x >= static_cast<double>(std::numeric_limits<E>::lowest()) &&
                x <= static_cast<double>(std::numeric_limits<E>::max())))
            throw ConfigError(where,
                              b.text() + " (within " + std::to_string(std::numeric_limits<E>::lowest()) +
                                  " .. " + std::to_string(std::numeric_limits<E>::max()) + ")",
                              std::to_string(x));
        out.push_back(static_cast<E>(x));
      }
      v = std::move(out);
    }
  }
  template <class V>
  static std::string write_value(const V& v) {
    if constexpr (std::is_same_v<V, bool>) {
      return v ? "true" : "false";
    } else if constexpr (std::is_same_v<V, std::string>) {
      return toml_value(v);
    } else if constexpr (std::is_integral_v<V>) {
      return std::to_string(v);
    } else if constexpr (std::is_floating_point_v<V>) {
      return toml_value(static_cast<double>(v));
    } else {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + write_value(v[i]);
      return s + "]";
    }
  }
};

}  // namespace boms::core
