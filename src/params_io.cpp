#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/tree.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <set>
#include <sstream>

namespace frictionctl::io {

std::string format_number(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  std::ostringstream os;
  os.precision(12);
  os << x;
  return os.str();
}

namespace {
std::string num(double x) { return format_number(x); }

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string format_error(const ParamError& e, const std::string& prefix) {
  if (e.ok()) return {};
  // A rule on a whole array names it as len(k) or sum(alpha): the prefix goes inside the brackets.
  const std::string f = e.field;
  const auto open = f.find('(');
  std::string s = open != std::string::npos && f.back() == ')'
                      ? f.substr(0, open + 1) + prefix + f.substr(open + 1)
                      : prefix + f;
  if (e.index >= 0) s += "[" + std::to_string(e.index) + "]";
  s += " = " + num(e.value) + ": " + e.rule;
  if (!std::isnan(e.bound)) s += " " + num(e.bound);
  return s;
}

std::string closest_match(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Accept a suggestion only when it is closer than rewriting most of the word.
  const std::size_t limit = std::max<std::size_t>(2, key.size() / 2);
  return best_d <= limit ? best : std::string();
}

namespace {
/// The text as a message quotes it: on one line (a control character as \n, \t or \xHH).
std::string quoted_text(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}
}  // namespace

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  while (std::isspace(static_cast<unsigned char>(*begin))) ++begin;  // as strtod skips: tabs too
  char* end = nullptr;
  errno = 0;
  // Decimal only, as JSON writes numbers (strtod would take 0x10 as 16 as well).
  const char* digits = begin + (*begin == '+' || *begin == '-');
  const bool hex = digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X');
  const double v = hex ? 0.0 : std::strtod(begin, &end);
  const bool range = errno == ERANGE;
  while (end && std::isspace(static_cast<unsigned char>(*end))) ++end;
  if (hex) throw std::invalid_argument(what + ": expected a decimal number, got '" + quoted_text(text) + "'");
  if (end == begin || *end != '\0')
    throw std::invalid_argument(what + ": expected a number, got '" + quoted_text(text) + "'");
  // ERANGE: an overflow is refused; an underflow (a subnormal, or below it: 0) is the value read.
  if (range && std::isinf(v))
    throw std::invalid_argument(what + ": '" + quoted_text(text) + "' is out of range (beyond 1.8e308)");
  return v;
}

bool parse_bool(const std::string& text, const std::string& what) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (t == "true" || t == "1" || t == "on" || t == "yes") return true;
  if (t == "false" || t == "0" || t == "off" || t == "no") return false;
  throw std::invalid_argument(what + ": expected true or false, got '" + text + "'");
}

std::string range_text(const Field& f) {
  // an infinite end is closed only where the field admits that infinity (an absent limit)
  return std::string(f.lo_open ? "(" : "[") + num(f.lo) + ", " + num(f.hi) + (f.hi_open ? ")" : "]");
}

void throw_unknown_key(const std::string& key, const std::string& prefix, const std::vector<std::string>& known) {
  std::string msg = "unknown parameter '" + prefix + key + "'";
  const std::string guess = closest_match(key, known);
  if (!guess.empty()) {
    msg += " (did you mean '" + prefix + guess + "'?)";
  } else {
    msg += "; known:";
    for (const auto& k : known) msg += " " + prefix + k;
  }
  throw UnknownKey(msg, known);
}

namespace {
/// A first pass over the text, before any DOM is built: stops at the first level nested too deep,
/// and at the first key given twice in one object (nlohmann's parser keeps the last silently).
struct StructureCheck : nlohmann::json_sax<nlohmann::json> {
  struct Frame {
    bool array;
    long index = -1;        // the element being parsed (arrays)
    std::string key;        // the key being parsed (objects)
    std::set<std::string> keys;
  };
  int max_depth;
  bool too_deep = false;
  std::string duplicate;  // the path of the key given twice, if one is
  std::vector<Frame> frames;
  explicit StructureCheck(int max) : max_depth(max) {}
  void value() {
    if (!frames.empty() && frames.back().array) ++frames.back().index;
  }
  bool open(bool array) {
    value();
    too_deep = static_cast<int>(frames.size()) + 1 > max_depth;
    if (!too_deep) frames.push_back({array, -1, {}, {}});
    return !too_deep;
  }
  bool close() {
    frames.pop_back();
    return true;
  }
  bool scalar() {
    value();
    return true;
  }
  bool null() override { return scalar(); }
  bool boolean(bool) override { return scalar(); }
  bool number_integer(number_integer_t) override { return scalar(); }
  bool number_unsigned(number_unsigned_t) override { return scalar(); }
  bool number_float(number_float_t, const string_t&) override { return scalar(); }
  bool string(string_t&) override { return scalar(); }
  bool binary(binary_t&) override { return scalar(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    Frame& f = frames.back();
    if (!f.keys.insert(k).second) {
      const auto name = [](const std::string& s) { return s.empty() ? std::string("\"\"") : s; };
      for (std::size_t i = 0; i + 1 < frames.size(); ++i)
        duplicate += frames[i].array ? "[" + std::to_string(frames[i].index) + "]"
                                     : (duplicate.empty() ? "" : ".") + name(frames[i].key);
      duplicate += (duplicate.empty() ? "" : ".") + name(k);
      return false;
    }
    f.key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }
};
}  // namespace

nlohmann::json parse_json(const std::string& text, int max_depth) {
  StructureCheck check(max_depth);
  nlohmann::json::sax_parse(text, &check);
  if (check.too_deep)
    throw JsonTooDeep("JSON nested deeper than " + std::to_string(max_depth) + " levels");
  if (!check.duplicate.empty())
    throw JsonDuplicateKey(check.duplicate + ": given twice (the keys of a JSON object must differ)");
  return nlohmann::json::parse(text);  // malformed text: the parser's own error
}

namespace detail {
std::string short_dump(const nlohmann::json& v) {
  // text from the command line may not be UTF-8: dump() would throw type_error 316 from inside an
  // error message; bad bytes become U+FFFD instead
  std::string s = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

void throw_unknown_section(const std::string& key, const std::vector<std::string>& sections,
                           const std::vector<std::string>& dotted) {
  std::string msg = "unknown parameter '" + key + "'";
  const std::string guess = closest_match(key, dotted);
  if (!guess.empty()) {
    msg += " (did you mean '" + guess + "'?)";
  } else {
    msg += "; sections:";
    for (const auto& s : sections) msg += " " + s;
  }
  throw UnknownKey(msg, dotted);
}
}  // namespace detail

}  // namespace frictionctl::io
