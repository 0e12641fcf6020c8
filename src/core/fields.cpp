#include "core/fields.hpp"

#include <cstdio>

namespace boms::core {

namespace {
std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
}  // namespace

bool Bound::ok(double x) const {
  if (!std::isfinite(x)) return false;
  if (integer && x != std::floor(x)) return false;
  if (lo && (lo_open ? !(x > *lo) : !(x >= *lo))) return false;
  if (hi && (hi_open ? !(x < *hi) : !(x <= *hi))) return false;
  return true;
}

std::string Bound::text() const {
  if (!expected.empty()) return expected;
  std::string t;
  if (lo && hi)
    t = std::string("in ") + (lo_open ? "(" : "[") + number_text(*lo) + ", " + number_text(*hi) +
        (hi_open ? ")" : "]");
  else if (lo)
    t = (lo_open ? "> " : ">= ") + number_text(*lo);
  else if (hi)
    t = (hi_open ? "< " : "<= ") + number_text(*hi);
  else
    t = "a finite number";
  return integer ? t + " (whole numbers)" : t;
}

Bound any_number() { return {}; }

Bound at_least(double lo) {
  Bound b;
  b.lo = lo;
  return b;
}

Bound above(double lo) {
  Bound b = at_least(lo);
  b.lo_open = true;
  return b;
}

Bound at_most(double hi) {
  Bound b;
  b.hi = hi;
  return b;
}

Bound between(double lo, double hi, const char* ends) {
  const std::string e = ends;
  require(e.size() == 2 && (e[0] == '(' || e[0] == '[') && (e[1] == ')' || e[1] == ']'), "Bound ends",
          "one of (), (], [), []", "'" + e + "'");
  Bound b;
  b.lo = lo;
  b.hi = hi;
  b.lo_open = e[0] == '(';
  b.hi_open = e[1] == ')';
  return b;
}

std::string toml_value(double x) {
  require(std::isfinite(x), "a TOML number", "finite", std::to_string(x));
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string toml_value(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(ch));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace boms::core
