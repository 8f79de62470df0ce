// Parameter structs as text and JSON: overrides by name, descriptions, error messages.
// Not part of the embedded core: uses std::string, exceptions and nlohmann/json.
#pragma once

#include <stdexcept>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/core/params.hpp"

namespace frictionctl::io {

/// A number as error messages show it: "0.001", "-1", "inf", "nan" (12 significant digits).
std::string format_number(double x);

/// One-line message for a failed validate(): "<prefix>vs = -0.001: must be > 0".
std::string format_error(const ParamError& e, const std::string& prefix = "");

/// The candidate closest to `key` by edit distance, or "" when none is reasonably close.
std::string closest_match(const std::string& key, const std::vector<std::string>& candidates);

/// Parses a whole string as a finite or non-finite double; throws std::invalid_argument naming `what`.
double parse_number(const std::string& text, const std::string& what);

/// Parses "true/false/1/0/on/off/yes/no"; throws std::invalid_argument naming `what`.
bool parse_bool(const std::string& text, const std::string& what);

/// The deepest nesting accepted in a JSON config or a Python parameter value. Parameters are at
/// most sections of arrays (depth 3-4); the bound keeps recursive copies and dumps of a hostile
/// document from overflowing the stack.
inline constexpr int kMaxJsonDepth = 64;

/// Thrown by parse_json for a well-formed document it refuses.
struct JsonRefused : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
/// ... nested deeper than the limit.
struct JsonTooDeep : JsonRefused {
  using JsonRefused::JsonRefused;
};
/// ... with a key given twice in one object ("plant.m: given twice ...").
struct JsonDuplicateKey : JsonRefused {
  using JsonRefused::JsonRefused;
};

/// Parses JSON text, refusing before any DOM is built nesting deeper than max_depth (JsonTooDeep)
/// and a key given twice in one object (JsonDuplicateKey, where json::parse would keep the last);
/// malformed text throws nlohmann::json::parse_error as json::parse does.
nlohmann::json parse_json(const std::string& text, int max_depth = kMaxJsonDepth);

/// "(0, inf)", "[0, inf)", "[1, 2]"...: the allowed range of a field, as text.
std::string range_text(const Field& f);

/// Thrown for an unknown parameter name; carries the known names.
class UnknownKey : public std::invalid_argument {
 public:
  UnknownKey(const std::string& msg, std::vector<std::string> known)
      : std::invalid_argument(msg), known_(std::move(known)) {}
  const std::vector<std::string>& known() const noexcept { return known_; }

 private:
  std::vector<std::string> known_;
};

template <typename P>
std::vector<std::string> field_names() {
  std::vector<std::string> names;
  P p{};
  P::fields(p, [&names](const Field& f, const auto&) { names.emplace_back(f.name); });
  return names;
}

/// Throws std::invalid_argument with the formatted message when p.validate() fails.
template <typename P>
void throw_if_invalid(const P& p, const std::string& prefix = "") {
  const ParamError e = p.validate();
  if (!e.ok()) throw std::invalid_argument(format_error(e, prefix));
}

[[noreturn]] void throw_unknown_key(const std::string& key, const std::string& prefix,
                                    const std::vector<std::string>& known);

namespace detail {
template <typename T>
struct is_std_vector : std::false_type {};
template <typename T, typename A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};

/// A JSON value for an error message, cut to a readable length.
std::string short_dump(const nlohmann::json& v);

template <typename T>
void assign_json(T& member, const nlohmann::json& v, const std::string& what) {
  if constexpr (std::is_same_v<T, bool>) {
    // The command line's rule everywhere: true/false, 1/0, and the words parse_bool takes.
    if (v.is_boolean()) member = v.get<bool>();
    else if (v.is_number_integer() && (v.get<long long>() == 0 || v.get<long long>() == 1)) member = v.get<long long>() == 1;
    else if (v.is_string()) member = parse_bool(v.get<std::string>(), what);
    else throw std::invalid_argument(what + ": expected true or false, got " + short_dump(v));
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (!v.is_number()) throw std::invalid_argument(what + ": expected a number, got " + short_dump(v));
    if constexpr (std::is_integral_v<T>) {
      // An integer field takes an integer, or a float with an integral value (a sweep's grid, a
      // JSON 2.0), within the type's range; anything else is refused, never rounded or wrapped.
      const auto lo = static_cast<long double>(std::numeric_limits<T>::min());
      const auto hi = static_cast<long double>(std::numeric_limits<T>::max());
      long double x;
      if (v.is_number_unsigned()) x = static_cast<long double>(v.get<unsigned long long>());
      else if (v.is_number_integer()) x = static_cast<long double>(v.get<long long>());
      else {
        const double d = v.get<double>();
        if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9007199254740992.0)
          throw std::invalid_argument(what + ": expected an integer, got " + short_dump(v));
        x = static_cast<long double>(d);
      }
      if (x < lo || x > hi)
        throw std::invalid_argument(what + " = " + short_dump(v) + ": must be an integer in [" +
                                    std::to_string(std::numeric_limits<T>::min()) + ", " +
                                    std::to_string(std::numeric_limits<T>::max()) + "]");
      if (v.is_number_unsigned()) member = static_cast<T>(v.get<unsigned long long>());
      else if (v.is_number_integer()) member = static_cast<T>(v.get<long long>());
      else member = static_cast<T>(x);
    } else {
      member = static_cast<T>(v.get<double>());
    }
  } else if constexpr (is_std_vector<T>::value) {  // runtime length: any JSON array of numbers
    if (!v.is_array()) throw std::invalid_argument(what + ": expected an array of numbers, got " + short_dump(v));
    T out;
    out.reserve(v.size());
    for (const auto& x : v) {
      if (!x.is_number()) throw std::invalid_argument(what + ": expected numbers, got " + short_dump(v));
      out.push_back(static_cast<typename T::value_type>(x.get<double>()));
    }
    member = std::move(out);
  } else if constexpr (T::RowsAtCompileTime == Eigen::Dynamic) {
    // Eigen vector of run-time length with a fixed capacity (BoundedVec): 1 to capacity numbers
    constexpr int cap = T::MaxRowsAtCompileTime;
    if (!v.is_array() || v.empty() || v.size() > static_cast<std::size_t>(cap))
      throw std::invalid_argument(what + ": expected an array of 1 to " + std::to_string(cap) + " numbers, got " +
                                  short_dump(v));
    T out(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number()) throw std::invalid_argument(what + ": expected numbers, got " + short_dump(v));
      out(static_cast<Eigen::Index>(i)) = static_cast<typename T::Scalar>(v[i].get<double>());
    }
    member = out;
  } else {  // Eigen fixed-size vector: a JSON array of the same length, or one number for every entry
    const auto n = static_cast<std::size_t>(member.size());
    if (v.is_number()) {
      for (std::size_t i = 0; i < n; ++i) member(static_cast<Eigen::Index>(i)) = static_cast<typename T::Scalar>(v.get<double>());
      return;
    }
    if (!v.is_array() || v.size() != n)
      throw std::invalid_argument(what + ": expected an array of " + std::to_string(n) + " numbers, got " + short_dump(v));
    for (std::size_t i = 0; i < n; ++i) {
      if (!v[i].is_number()) throw std::invalid_argument(what + ": expected numbers, got " + short_dump(v));
      member(static_cast<Eigen::Index>(i)) = static_cast<typename T::Scalar>(v[i].get<double>());
    }
  }
}

/// JSON has no inf. A field that admits one (Field::unbounded: u_max = inf, no limit) reads it
/// as null, which is how the library writes it, or as the text "inf" / "-inf" (how the Python
/// layer passes an infinity it was given). Returns false where `v` is neither (a number: the
/// caller assigns it); throws where it names an infinity the field does not admit.
template <typename T>
bool assign_unbounded(T& member, const Field& f, const nlohmann::json& v, const std::string& what) {
  const double none = f.unbounded();
  double asked;
  if (v.is_null()) {
    if (std::isnan(none)) return false;  // refused by assign_json as not a number
    asked = none;
  } else if (v.is_string() && (v == "inf" || v == "+inf" || v == "-inf")) {
    asked = v == "-inf" ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  } else {
    return false;
  }
  if (asked != none)
    throw std::invalid_argument(what + " = " + (asked > 0 ? "inf" : "-inf") + ": must be finite" +
                                (std::isnan(none) ? std::string() : none > 0 ? ", or inf" : ", or -inf"));
  member = static_cast<T>(asked);
  return true;
}

template <typename T>
nlohmann::json to_json_value(const T& member) {
  if constexpr (std::is_arithmetic_v<T>) {
    return member;
  } else if constexpr (is_std_vector<T>::value) {
    return nlohmann::json(member);
  } else {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < member.size(); ++i) a.push_back(static_cast<double>(member(i)));
    return a;
  }
}

/// Text form of an override: numbers, booleans, or comma-separated lists "25,10" / "[25,10]".
template <typename T>
nlohmann::json text_to_json(const std::string& text, const std::string& what) {
  if constexpr (std::is_same_v<T, bool>) {
    return parse_bool(text, what);
  } else if constexpr (std::is_arithmetic_v<T>) {
    return parse_number(text, what);
  } else {
    std::string body = text;
    if (!body.empty() && body.front() == '[' && body.back() == ']') body = body.substr(1, body.size() - 2);
    nlohmann::json a = nlohmann::json::array();
    std::size_t start = 0;
    while (start <= body.size()) {
      const std::size_t comma = body.find(',', start);
      const std::string item = body.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      a.push_back(parse_number(item, what));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return a;
  }
}
}  // namespace detail

/// Sets field `key` of p from a JSON value; throws UnknownKey or std::invalid_argument.
template <typename P>
void set_field(P& p, const std::string& key, const nlohmann::json& value, const std::string& prefix = "") {
  bool found = false;
  P::fields(p, [&](const Field& f, auto& member) {
    if (found || key != f.name) return;
    found = true;
    using T = std::decay_t<decltype(member)>;
    if constexpr (std::is_floating_point_v<T>) {
      if (detail::assign_unbounded(member, f, value, prefix + key)) return;
    }
    detail::assign_json(member, value, prefix + key);
  });
  if (!found) throw_unknown_key(key, prefix, field_names<P>());
}

/// Sets field `key` of p from command-line text ("0.3", "true", "25,10").
template <typename P>
void set_field_text(P& p, const std::string& key, const std::string& text, const std::string& prefix = "") {
  bool found = false;
  nlohmann::json value;
  P::fields(p, [&](const Field& f, auto& member) {
    if (found || key != f.name) return;
    found = true;
    value = detail::text_to_json<std::decay_t<decltype(member)>>(text, prefix + key);
  });
  if (!found) throw_unknown_key(key, prefix, field_names<P>());
  set_field(p, key, value, prefix);
}

/// Applies every member of a JSON object as an override; unknown keys are errors.
template <typename P>
void update_from_json(P& p, const nlohmann::json& obj, const std::string& prefix = "") {
  if (!obj.is_object()) throw std::invalid_argument((prefix.empty() ? std::string("parameters") : prefix) +
                                                    ": expected a JSON object, got " + detail::short_dump(obj));
  for (auto it = obj.begin(); it != obj.end(); ++it) set_field(p, it.key(), it.value(), prefix);
}

/// {"Fc": 1.0, ...}: the values of every field.
template <typename P>
nlohmann::json to_json(const P& p) {
  nlohmann::json j = nlohmann::json::object();
  P::fields(p, [&j](const Field& f, const auto& member) { j[f.name] = detail::to_json_value(member); });
  return j;
}

/// [{"name", "value", "unit", "doc", "range"}...]: what `describe` prints for a struct.
template <typename P>
nlohmann::json describe(const P& p) {
  nlohmann::json a = nlohmann::json::array();
  P::fields(p, [&a](const Field& f, const auto& member) {
    a.push_back({{"name", f.name}, {"value", detail::to_json_value(member)}, {"unit", f.unit},
                 {"doc", f.doc}, {"range", std::is_same_v<std::decay_t<decltype(member)>, bool>
                                               ? std::string("true|false") : range_text(f)}});
  });
  return a;
}

}  // namespace frictionctl::io
