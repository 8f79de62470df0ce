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
