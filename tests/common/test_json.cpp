// The JSON writer: key order, numbers (shortest round trip, null when not finite), one escaping.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "catf/common/error.h"
#include "catf/common/json.h"

namespace catf {
namespace {

TEST(JsonWriter, KeysStayInTheOrderWritten) {
  json::Writer w;
  w.begin_object().field("zeta", 1).field("alpha", 2).field("mid", 3).end_object();
  EXPECT_EQ(w.take(), R"({"zeta":1,"alpha":2,"mid":3})");
}

TEST(JsonWriter, NestedObjectsAndArrays) {
  json::Writer w;
  w.begin_object().key("a").begin_array().value(1).begin_object().field("b", true).end_object().null().end_array();
  w.array("c", std::vector<double>{0.5, 2}).key("d").begin_object().end_object().end_object();
  EXPECT_EQ(w.take(), R"({"a":[1,{"b":true},null],"c":[0.5,2],"d":{}})");
}

TEST(JsonWriter, NonFiniteNumbersAreNull) {
  json::Writer w;
  w.begin_array().value(std::nan("")).value(std::numeric_limits<double>::infinity());
  w.value(-std::numeric_limits<double>::infinity()).fixed(std::nan(""), 3).end_array();
  EXPECT_EQ(w.take(), "[null,null,null,null]");
  EXPECT_EQ(json::number(std::nan("")), "null");
}

TEST(JsonWriter, NumbersAreTheirShortestRoundTripText) {
  EXPECT_EQ(json::number(0.5), "0.5");
  EXPECT_EQ(json::number(0.0), "0");
  EXPECT_EQ(json::number(3.0), "3");
  EXPECT_EQ(json::number(0.1), "0.1");
  EXPECT_EQ(json::number(1e-07), "1e-07");
  EXPECT_EQ(json::number(-2.25), "-2.25");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300, 300), mantissa(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    EXPECT_EQ(std::stod(json::number(v)), v) << json::number(v);
  }
}

TEST(JsonWriter, IntegersAreExact) {
  json::Writer w;
  w.begin_array().value(std::uint64_t{18446744073709551615ull}).value(std::int64_t{-9223372036854775807ll} - 1);
  w.value(std::size_t{0}).value(-3).end_array();
  EXPECT_EQ(w.take(), "[18446744073709551615,-9223372036854775808,0,-3]");
}

TEST(JsonWriter, FixedRoundsToItsDecimals) {
  json::Writer w;
  w.begin_array().fixed(0.0123456, 3).fixed(2.5, 1).fixed(12.0, 0).end_array();
  EXPECT_EQ(w.take(), "[0.012,2.5,12]");
}

TEST(JsonWriter, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json::quoted("plain text"), "\"plain text\"");
  EXPECT_EQ(json::quoted("say \"hi\""), R"("say \"hi\"")");
  EXPECT_EQ(json::quoted("C:\\maps\\a.osm"), R"("C:\\maps\\a.osm")");
  EXPECT_EQ(json::quoted("a\nb\tc\rd\be\ff"), R"("a\nb\tc\rd\be\ff")");
  EXPECT_EQ(json::quoted(std::string("x\x01y\x1f", 4)), R"("x\u0001y\u001f")");
  EXPECT_EQ(json::quoted(std::string("nul\0", 4)), R"("nul\u0000")");
  EXPECT_EQ(json::quoted("café ü"), "\"café ü\"");  // valid UTF-8 is kept as it is
}

TEST(JsonWriter, ReplacesInvalidUtf8) {
  EXPECT_EQ(json::quoted("a\xff" "b"), "\"a\xEF\xBF\xBD" "b\"");
  EXPECT_EQ(json::quoted("\xC3"), "\"\xEF\xBF\xBD\"");  // a truncated sequence
  // What is written parses back, keys included.
  json::Writer w;
  w.begin_object().field("k\xfe", "v\x80\"").end_object();
  const nlohmann::json back = nlohmann::json::parse(w.take());
  EXPECT_EQ(back.begin().key(), "k\xEF\xBF\xBD");
  EXPECT_EQ(back.begin().value(), "v\xEF\xBF\xBD\"");
}

TEST(JsonWriter, RawValuesAndLineBreaks) {
  json::Writer w;
  w.begin_object().key("stored").raw(R"({"x":1})").key("list").begin_array().line_break();
  w.value(1).line_break().value(2).line_break().end_array().end_object();
  EXPECT_EQ(w.take(), "{\"stored\":{\"x\":1},\"list\":[\n1,\n2\n]}");
}

TEST(JsonWriter, RefusesMisuse) {
  json::Writer value_without_key;
  value_without_key.begin_object();
  EXPECT_THROW(value_without_key.value(1), Error);
  json::Writer key_in_array;
  key_in_array.begin_array();
  EXPECT_THROW(key_in_array.key("k"), Error);
  json::Writer wrong_close;
  wrong_close.begin_array();
  EXPECT_THROW(wrong_close.end_object(), Error);
  json::Writer open;
  open.begin_object();
  EXPECT_FALSE(open.complete());
  EXPECT_THROW(open.take(), Error);
  json::Writer two;
  two.value(1);
  EXPECT_THROW(two.value(2), Error);
}

}  // namespace
}  // namespace catf
