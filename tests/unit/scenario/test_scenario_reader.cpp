// The scenario reader: every refusal names its path in the one syntax (a.b[2].c).
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/scenario/scenario_reader.hpp"

namespace {

using scenario::Value;

// The message a parse or a read gives, or "" if none.
template <typename F>
std::string Error(F f) {
  try {
    f();
  } catch (const scenario::Error& e) {
    return e.message;
  }
  return "";
}

std::string ParseError(const char* text) {
  return Error([&] { scenario::ParseText(text); });
}

}  // namespace

TEST_GROUP(ScenarioReader){};

TEST(ScenarioReader, DuplicateKeysAreRefusedWhereverTheyAre) {
  STRCMP_EQUAL("a: duplicate key", ParseError(R"({"a": 1, "a": 2})").c_str());
  STRCMP_EQUAL("b[1].c: duplicate key", ParseError(R"({"a": 1, "b": [{"c": 1}, {"c": 1, "c": 2}]})").c_str());
  STRCMP_EQUAL("b[2][0].x: duplicate key", ParseError(R"({"b": [1, [2], [{"x": 1, "x": 1}]]})").c_str());
  // Equal keys in different objects are fine.
  STRCMP_EQUAL("", ParseError(R"({"a": {"x": 1}, "b": {"x": 1}, "c": [{"x": 1}, {"x": 2}]})").c_str());
}

TEST(ScenarioReader, NumbersBeyondDoubleAreRefusedByPath) {
  const std::string e = ParseError(R"({"a": [0, 1, {"q": [1, 1e400]}]})");
  CHECK_TEXT(e.rfind("a[2].q[1]: number out of the range of double", 0) == 0, e.c_str());
  CHECK(ParseError("-1e400").rfind("(top level): number out of the range of double", 0) == 0);
  CHECK(ParseError("").rfind("(top level): not valid JSON", 0) == 0);
  CHECK(ParseError("{\"a\": 1} x").rfind("(top level): not valid JSON", 0) == 0);
  STRCMP_EQUAL("", ParseError("{\"a\": 1e308, \"b\": -0, \"c\": 4.9e-324}").c_str());
}

TEST(ScenarioReader, IntegersAreWholeAndInRange) {
  const nlohmann::json j = scenario::ParseText(
      R"({"a": 4294967297, "b": 2.0, "c": 2.5, "d": 1e23, "e": 18446744073709551615, "f": -3, "g": "3"})");
  const Value v(j);
  STRCMP_CONTAINS("a: 4294967297 out of range", Error([&] { v["a"].Integer(-1, 1); }).c_str());
  LONGS_EQUAL(2, v["b"].Integer(0, 9));
  STRCMP_EQUAL("c: must be an integer, got 2.5", Error([&] { v["c"].Integer(0, 9); }).c_str());
  STRCMP_CONTAINS("d: 1e+23 out of range", Error([&] { v["d"].Integer(0, INT64_MAX); }).c_str());
  STRCMP_CONTAINS("e: 18446744073709551615 out of range", Error([&] { v["e"].Integer(0, INT64_MAX); }).c_str());
  LONGS_EQUAL(-3, v["f"].Integer(-3, 0));
  STRCMP_EQUAL("g: must be an integer", Error([&] { v["g"].Integer(0, 9); }).c_str());
  LONGS_EQUAL(7, v.Integer("absent", 0, 9, 7));
}

TEST(ScenarioReader, ObjectsArraysAndScalarsNameThePath) {
  const nlohmann::json j = scenario::ParseText(R"({"x": {"v": [1, 2, "3"], "s": "up", "b": 1}, "n": -0.0})");
  const Value v(j);
  STRCMP_EQUAL("x.b: unknown key", Error([&] { v["x"].Keys({"v", "s"}); }).c_str());
  STRCMP_EQUAL("", Error([&] { v.Keys({"x", "n"}); }).c_str());
  STRCMP_EQUAL("x.q: missing", Error([&] { v["x"]["q"]; }).c_str());
  double out[3];
  STRCMP_EQUAL("x.v[2]: must be a number", Error([&] { v["x"]["v"].Numbers(3, 0, 9, out); }).c_str());
  STRCMP_EQUAL("x.v: must be an array of 2 numbers", Error([&] { v["x"]["v"].Numbers(2, 0, 9, out); }).c_str());
  STRCMP_EQUAL("x.v: must have 4 to 8 elements", Error([&] { v["x"]["v"].Size(4, 8); }).c_str());
  STRCMP_EQUAL("x.v[1]: out of range: 2 (allowed 0 .. 1)", Error([&] { v["x"]["v"][1].Number(0, 1); }).c_str());
  STRCMP_EQUAL("x.v[7]: missing", Error([&] { v["x"]["v"][7]; }).c_str());
  LONGS_EQUAL(1, v["x"]["s"].OneOf({"down", "up"}));
  STRCMP_CONTAINS("x.s: unknown value \"up\"", Error([&] { v["x"]["s"].OneOf({"left"}); }).c_str());
  STRCMP_EQUAL("x.b: must be true or false", Error([&] { v["x"]["b"].Bool(); }).c_str());
  STRCMP_EQUAL("x.b: must be a string", Error([&] { v["x"]["b"].String(); }).c_str());
  STRCMP_EQUAL("(top level): must be an array", Error([&] { v.Size(0, 1); }).c_str());
  DOUBLES_EQUAL(0.0, v["n"].Number(-1, 1), 0.0);
  STRCMP_CONTAINS("n: out of range: -0", Error([&] { v["n"].Number(0.01, 1); }).c_str());
}

TEST(ScenarioReader, OnlyRegularFilesAreRead) {
  STRCMP_EQUAL("(file): /tmp is a directory", Error([] { scenario::ReadFile("/tmp"); }).c_str());
  STRCMP_EQUAL("(file): /dev/null is not a regular file", Error([] { scenario::ReadFile("/dev/null"); }).c_str());
  STRCMP_CONTAINS("(file): cannot open", Error([] { scenario::ReadFile("/nonexistent/x.json"); }).c_str());
}
