// core::Fields: table-driven reading and writing of a TOML section.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"

using namespace boms;
using namespace boms::core;

namespace {

enum class Shape { round, square };
Shape parse_shape(const std::string& s) {
  if (s == "round") return Shape::round;
  if (s == "square") return Shape::square;
  throw InputError("shape", "round or square", "'" + s + "'");
}
std::string shape_name(Shape s) { return s == Shape::round ? "round" : "square"; }

struct Inner {
  double rate = 0.5;
};
struct Settings {
  int count = 3;
  std::int64_t steps = 10;
  double ratio = 0.25;
  bool on = false;
  std::string mode = "a";
  std::string label = "x";
  std::vector<int> widths{8, 8};
  std::vector<double> decay{0.1, 0.2};
  Shape shape = Shape::round;
  Inner inner;
};

const Fields<Settings>& fields() {
  using S = Settings;
  static const Fields<S> f = Fields<S>()
                                 .add("count", &S::count, at_least(1))
                                 .add("steps", &S::steps, above(0))
                                 .add("ratio", &S::ratio, between(0, 1, "(]"))
                                 .add("on", &S::on)
                                 .one_of("mode", &S::mode, {"a", "b"})
                                 .add("label", &S::label)
                                 .add("widths", &S::widths, at_least(1).whole().says("positive integers"))
                                 .add("decay", &S::decay, at_least(0))
                                 .choice("shape", &S::shape, parse_shape, shape_name)
                                 .add(
                                     "rate", [](S& s) -> double& { return s.inner.rate; }, at_most(2));
  return f;
}

Settings read_text(const std::string& text) {
  auto c = Config::parse(text, "t.toml");
  auto s = fields().read(c.section("s"), "s", Settings{});
  c.check_all_used();
  return s;
}

std::string error_of(const std::string& text) {
  try {
    read_text(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Fields, BoundTextsSayTheInterval) {
  EXPECT_EQ(at_least(0).text(), ">= 0");
  EXPECT_EQ(above(0).text(), "> 0");
  EXPECT_EQ(at_most(2.5).text(), "<= 2.5");
  EXPECT_EQ(between(0, 1, "()").text(), "in (0, 1)");
  EXPECT_EQ(between(1, 100000).text(), "in [1, 100000]");
  EXPECT_EQ(between(0, 1, "[)").text(), "in [0, 1)");
  EXPECT_EQ(any_number().text(), "a finite number");
  EXPECT_EQ(above(0).says("a rate").text(), "a rate");
  EXPECT_THROW(between(0, 1, "{}"), InputError);
}

TEST(Fields, BoundsCheckEndsFinitenessAndWholeNumbers) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(between(0, 1, "(]").ok(1));
  EXPECT_FALSE(between(0, 1, "(]").ok(0));
  EXPECT_TRUE(between(0, 1, "[)").ok(0));
  EXPECT_FALSE(between(0, 1, "[)").ok(1));
  EXPECT_FALSE(any_number().ok(inf));
  EXPECT_FALSE(any_number().ok(std::nan("")));
  EXPECT_FALSE(at_least(1).whole().ok(2.5));
  EXPECT_TRUE(at_least(1).whole().ok(2));
}

TEST(Fields, ReadsPresentKeysOverTheBase) {
  auto s = read_text(
      "[s]\ncount = 7\nratio = 1.0\non = true\nmode = \"b\"\nwidths = [4, 16]\nshape = \"square\"\n"
      "rate = -3.5\n");
  EXPECT_EQ(s.count, 7);
  EXPECT_EQ(s.steps, 10);  // absent: the base
  EXPECT_DOUBLE_EQ(s.ratio, 1.0);
  EXPECT_TRUE(s.on);
  EXPECT_EQ(s.mode, "b");
  EXPECT_EQ(s.widths, (std::vector<int>{4, 16}));
  EXPECT_EQ(s.decay, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(s.shape, Shape::square);
  EXPECT_DOUBLE_EQ(s.inner.rate, -3.5);
}

TEST(Fields, ErrorsNameTheFileTheKeyTheExpectationAndTheValue) {
  EXPECT_EQ(error_of("[s]\ncount = 0\n"), "t.toml: s.count: expected >= 1, found 0");
  EXPECT_EQ(error_of("[s]\nratio = 0.0\n"), "t.toml: s.ratio: expected in (0, 1], found 0.000000");
  EXPECT_EQ(error_of("[s]\nratio = nan\n"), "t.toml: s.ratio: expected in (0, 1], found nan");
  EXPECT_EQ(error_of("[s]\nmode = \"c\"\n"), "t.toml: s.mode: expected one of a, b, found 'c'");
  EXPECT_EQ(error_of("[s]\nshape = \"oval\"\n"), "t.toml: s.shape: expected round or square, found 'oval'");
  EXPECT_EQ(error_of("[s]\nwidths = [4, 2.5]\n"),
            "t.toml: s.widths: expected positive integers, found 2.500000");
  EXPECT_EQ(error_of("[s]\nwidths = [4, 1e300]\n"),
            "t.toml: s.widths: expected positive integers (within -2147483648 .. 2147483647), found " +
                std::to_string(1e300));
  EXPECT_EQ(error_of("[s]\nrate = 3.0\n"), "t.toml: s.rate: expected <= 2, found 3.000000");
  // An unknown key is still the caller's strict-key error.
  EXPECT_NE(error_of("[s]\ncuont = 2\n").find("s.cuont"), std::string::npos);
  // A value of the wrong type is Config's error.
  EXPECT_NE(error_of("[s]\ncount = \"two\"\n").find("s.count"), std::string::npos);
}

TEST(Fields, WrittenTomlReadsBackToTheSameValues) {
  Settings s;
  s.count = 12;
  s.steps = 1234567890123;
  s.ratio = 0.1 + 0.2;  // not a short decimal
  s.on = true;
  s.mode = "b";
  s.label = "quote \" and \\ back";
  s.widths = {3};
  s.decay = {1e-300, 2.5, 7};
  s.shape = Shape::square;
  s.inner.rate = -1.0 / 3.0;
  const std::string text = "[s]\n" + fields().toml(s);
  auto r = read_text(text);
  EXPECT_EQ(r.count, s.count);
  EXPECT_EQ(r.steps, s.steps);
  EXPECT_EQ(r.ratio, s.ratio);
  EXPECT_EQ(r.on, s.on);
  EXPECT_EQ(r.mode, s.mode);
  EXPECT_EQ(r.label, s.label);
  EXPECT_EQ(r.widths, s.widths);
  EXPECT_EQ(r.decay, s.decay);
  EXPECT_EQ(r.shape, s.shape);
  EXPECT_EQ(r.inner.rate, s.inner.rate);
  EXPECT_EQ(fields().keys().size(), 10u);
  EXPECT_EQ(toml_value(2.0), "2.0");  // a TOML float, not an integer
}
