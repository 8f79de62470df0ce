#include <string>

#include <doctest/doctest.h>

#include "frictionctl/io/params_io.hpp"

namespace io = frictionctl::io;

namespace {
std::string nested(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + "1" + std::string(static_cast<std::size_t>(depth), ']'); }
}  // namespace

TEST_CASE("io.parse_json: nesting is bounded before a DOM is built, the parser's own errors stay") {
  CHECK(io::parse_json(nested(io::kMaxJsonDepth)).is_array());
  CHECK_THROWS_WITH_AS(io::parse_json(nested(io::kMaxJsonDepth + 1)), "JSON nested deeper than 64 levels", io::JsonTooDeep);
  // far deeper than the stack could take in a recursive copy or dump()
  std::string deep;
  for (int i = 0; i < 200000; ++i) deep += "{\"a\":";
  deep += "1" + std::string(200000, '}');
  CHECK_THROWS_AS(io::parse_json(deep), io::JsonTooDeep);
  CHECK_THROWS_AS(io::parse_json(deep.substr(0, deep.size() - 1)), io::JsonTooDeep);  // also when malformed later
  CHECK_THROWS_AS(io::parse_json("{ not json"), nlohmann::json::parse_error);
  CHECK_THROWS_AS(io::parse_json("{\"t_end\": 1e400}"), nlohmann::json::out_of_range);
  CHECK(io::parse_json("{\"a\": [1, {\"b\": 2}]}")["a"][1]["b"] == 2);
  CHECK(io::parse_json(nested(3), 3).is_array());
  CHECK_THROWS_AS(io::parse_json(nested(4), 3), io::JsonTooDeep);
}

TEST_CASE("io.parse_json: a key given twice in one object is refused by its path") {
  const auto refused = [](const std::string& text) {
    try {
      io::parse_json(text);
    } catch (const io::JsonDuplicateKey& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string rule = ": given twice (the keys of a JSON object must differ)";
  CHECK(refused(R"({"plant": {"type": "a"}, "plant": {"type": "b"}})") == "plant" + rule);
  CHECK(refused(R"({"plant": {"m": 1, "c": 2, "m": 3}})") == "plant.m" + rule);
  // arrays count their elements, scalars and containers alike
  CHECK(refused(R"({"schedule": [1, {"t": 1}, [], {"t": 2, "t": 3}]})") == "schedule[3].t" + rule);
  CHECK(refused(R"([[0], {"a": {"b": [{"c": 1, "c": 1}]}}])") == "[1].a.b[0].c" + rule);
  CHECK(refused(R"({"": {"": 1, "": 2}})") == "\"\".\"\"" + rule);  // an empty key, shown as ""

  // the same key in different objects, and keys after a closed object, are not duplicates
  CHECK(refused(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})") == "accepted");
  CHECK(refused(R"({"a": {"a": {"a": 1}}})") == "accepted");
  CHECK_THROWS_AS(io::parse_json(R"({"k": 1, "k": 1})"), io::JsonRefused);
  CHECK_THROWS_AS(io::parse_json(R"({"k": 1, "k": 1})"), std::invalid_argument);
}
