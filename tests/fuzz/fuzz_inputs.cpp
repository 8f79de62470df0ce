// A bounded random-input driver (no clang/libFuzzer needed) for the parsers that read user input:
// the JSON config reader with its depth bound plus the parameter tree it feeds, `--set` texts,
// and the trace CSV reader. Each case must either succeed with its invariants holding or throw the
// documented exception; a crash, a hang or another exception fails the run (which names the seed
// and the case). ctest runs a few seconds' worth; `fuzz_inputs --iterations 1000000 --seed N` for longer.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/sim/scenario.hpp"

namespace fc = frictionctl;
namespace io = frictionctl::io;

namespace {

std::mt19937_64 rng;
std::uint64_t seed = 1;
std::string current;      // the case being run, for the failure report
std::string last_config;  // the config applied before a --set case (same scenario object)

[[noreturn]] void fail(const std::string& what) {
  std::cerr << "fuzz_inputs: FAILED (seed " << seed << "): " << what << "\n  case: "
            << current.substr(0, 400) << (current.size() > 400 ? "..." : "") << '\n';
  std::exit(1);
}

std::size_t pick(std::size_t n) { return static_cast<std::size_t>(rng() % n); }
bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

const char* const kNumbers[] = {"0", "1", "-1", "1.5", "1e400", "-1e400", "1e-320", "nan", "inf", "-inf", "2.5e-3",
                                "12", "7", "0.5", "1e308", "-0", "00", "1e", ".5", "5.", "0x10", "1,2", "25,10"};
const char* const kJsonNumbers[] = {"0", "1", "-1", "1.5", "1e-320", "2.5e-3", "12", "7", "0.5", "1e308", "-0", "1E3",
                                    "-2.5e+2", "25", "10"};
const char* const kKeys[] = {"plant", "controller", "disturbance", "reference", "friction", "m", "l", "delta1",
                             "delta2", "lambda", "u_min", "u_max", "observer", "amplitude", "x10", "sigma0", "t_end",
                             "scenario", "parameters", "options", "", "\xff", "a.b"};
// keys a well-formed document may hold (valid UTF-8)
const char* const kJsonKeys[] = {"plant", "controller", "disturbance", "reference", "friction", "m", "delta1", "lambda",
                                 "u_max", "observer", "amplitude", "sigma0", "parameters", "", "a.b", "\u00e9"};

std::string random_scalar() {
  switch (pick(5)) {
    case 0: return kJsonNumbers[pick(std::size(kJsonNumbers))];
    case 1: return chance(0.5) ? "true" : "false";
    case 2: return "null";
    case 3: return "\"" + std::string(kJsonKeys[pick(std::size(kJsonKeys))]) + "\"";
    default: return std::to_string(std::uniform_real_distribution<double>(-100, 100)(rng));
  }
}

/// Random JSON-like text of nesting about `depth` (sometimes far deeper); *max_depth gets the
/// deepest nesting generated when the text is well formed.
std::string random_json(int depth, int& max_depth, int level = 0) {
  if (level > max_depth) max_depth = level;
  if (depth <= 0 || chance(0.25)) return random_scalar();
  std::string s;
  if (chance(0.5)) {
    s = "{";
    const std::size_t n = pick(4);
    for (std::size_t i = 0; i < n; ++i)
      s += (i ? "," : "") + std::string("\"") + kJsonKeys[pick(std::size(kJsonKeys))] + "\":" +
           random_json(depth - 1, max_depth, level + 1);
    s += "}";
  } else {
    s = "[";
    const std::size_t n = pick(4);
    for (std::size_t i = 0; i < n; ++i) s += (i ? "," : "") + random_json(depth - 1, max_depth, level + 1);
    s += "]";
  }
  if (level + 1 > max_depth) max_depth = level + 1;
  return s;
}

std::string mutate(std::string s) {
  const std::size_t edits = pick(4);
  for (std::size_t e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = pick(s.size());
    switch (pick(3)) {
      case 0: s.erase(at, 1); break;
      case 1: s.insert(at, 1, "{}[],:\"\\0\xff\n"[pick(12)]); break;
      default: s[at] = static_cast<char>(rng() & 0xff); break;
    }
  }
  return s;
}

/// Depth of a parsed document without recursion (the thing the bound protects).
int depth_of(const nlohmann::json& j) {
  int deepest = 0;
  std::vector<std::pair<const nlohmann::json*, int>> stack{{&j, 0}};
  while (!stack.empty()) {
    auto [node, d] = stack.back();
    stack.pop_back();
    if (!node->is_structured()) continue;
    deepest = std::max(deepest, d + 1);
    for (const auto& child : *node) stack.push_back({&child, d + 1});
  }
  return deepest;
}

void fuzz_config(fc::Scenario& s) {
  int generated = 0;
  std::string text;
  if (chance(0.1)) {  // a long chain, deep enough to overflow a recursive copy without the bound
    const int n = static_cast<int>(pick(3)) == 0 ? 100000 : 60 + static_cast<int>(pick(10));
    const bool obj = chance(0.5);
    for (int i = 0; i < n; ++i) text += obj ? "{\"plant\":" : "[";
    text += "1";
    for (int i = 0; i < n; ++i) text += obj ? "}" : "]";
    generated = n;
  } else {
    text = random_json(1 + static_cast<int>(pick(8)), generated);
  }
  const bool mutated = chance(0.3);
  if (mutated) text = mutate(text);
  current = text;
  last_config = "(not applied)";
  nlohmann::json j;
  try {
    j = io::parse_json(text);
  } catch (const io::JsonTooDeep&) {
    if (!mutated && generated <= io::kMaxJsonDepth) fail("JsonTooDeep for a document within the limit");
    return;
  } catch (const io::JsonDuplicateKey& e) {  // the generator draws keys from a short list
    const std::string what = e.what();
    if (what.rfind(": given twice (the keys of a JSON object must differ)") == std::string::npos)
      fail("a duplicate key's message of another form: " + what);
    return;
  } catch (const nlohmann::json::exception&) {
    if (!mutated) fail("a generated well-formed document did not parse");
    return;
  }
  if (depth_of(j) > io::kMaxJsonDepth) fail("parse_json returned a document deeper than the limit");
  if (!mutated && generated > io::kMaxJsonDepth) fail("a document deeper than the limit was accepted");
  (void)j.dump();  // what error messages do with a value
  if (!j.is_object()) return;
  last_config = text;
  try {
    s.update(j.contains("parameters") ? j["parameters"] : j);
    s.validate();
  } catch (const std::invalid_argument&) {
  }
}

void fuzz_set(fc::Scenario& s) {
  std::string key = kKeys[pick(std::size(kKeys))];
  if (chance(0.8)) key += std::string(".") + kKeys[pick(std::size(kKeys))];
  std::string value;
  const std::size_t parts = 1 + pick(3);
  for (std::size_t i = 0; i < parts; ++i) value += (i ? "," : "") + std::string(kNumbers[pick(std::size(kNumbers))]);
  if (chance(0.2)) value = "[" + value + "]";
  if (chance(0.2)) value = mutate(value);
  current = s.name() + ": --set " + key + "=" + value + " after the config " + last_config;
  try {
    s.set(key, value);
    s.validate();
  } catch (const std::invalid_argument&) {
  }
}

void fuzz_csv(const std::string& path) {
  std::string text;
  if (chance(0.05)) text += "\xEF\xBB\xBF";
  const std::size_t cols = pick(6);
  const char* const names[] = {"t", "x1", "x2", "u", "r", "", "x1", "\xff", "\xce\xb8", " t"};
  for (std::size_t j = 0; j < cols; ++j) text += (j ? "," : "") + std::string(names[pick(std::size(names))]);
  const bool crlf = chance(0.3);
  text += crlf ? "\r\n" : "\n";
  const std::size_t rows = pick(20);
  for (std::size_t i = 0; i < rows; ++i) {
    const std::size_t n = chance(0.9) ? cols : pick(cols + 2);
    for (std::size_t j = 0; j < n; ++j) text += (j ? "," : "") + std::string(kNumbers[pick(std::size(kNumbers))]);
    text += crlf ? "\r\n" : "\n";
  }
  if (chance(0.3)) text = mutate(text);
  current = text;
  std::ofstream(path, std::ios::binary) << text;
  try {
    const io::Trace tr = io::read_csv(path);
    for (std::size_t j = 0; j < tr.cols(); ++j) {
      const std::string& name = tr.names()[j];
      if (name.empty() || name.find('\r') != std::string::npos) fail("accepted the column name '" + name + "'");
      for (std::size_t k = 0; k < j; ++k)
        if (tr.names()[k] == name) fail("accepted a duplicate column name");
      if (tr.column(j).size() != tr.rows()) fail("columns of different lengths");
      if (!tr.has(name)) fail("a column is not found by its own name");
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) fail(std::string("error does not name the file: ") + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  long iterations = 3000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--iterations") iterations = std::atol(argv[i + 1]);
    else if (a == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  rng.seed(seed);
  const std::string csv = "fuzz_inputs-" + std::to_string(static_cast<long>(::getpid())) + ".csv";
  try {
    const auto names = fc::scenario_names();
    for (long k = 0; k < iterations; ++k) {
      const std::string name = names[pick(names.size())];
      auto s = fc::make_scenario(name);
      current = name;
      fuzz_config(*s);
      fuzz_set(*s);
      fuzz_csv(csv);
    }
  } catch (const std::exception& e) {
    std::remove(csv.c_str());
    fail(std::string("unexpected exception: ") + e.what());
  }
  std::remove(csv.c_str());
  std::cout << "fuzz_inputs: " << iterations << " cases each of config, --set and CSV, seed " << seed << ": ok\n";
  return 0;
}
