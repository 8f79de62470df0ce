// Parameter reflection and validation without heap or exceptions.
//
// Every parameter struct in frictionctl lists its fields once, in a static `fields(self, f)`
// function that calls `f(Field, member)` for each member. From that one list come:
//  - validate(): each value checked against the field's allowed range (plus cross-field rules
//    the struct adds itself), the first violation returned by name;
//  - the Python keyword arguments and properties, the CLI's --set keys and `describe`,
//    and the JSON sidecars (all in the non-embedded layers).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

namespace frictionctl {

/// What a field is and which values it admits. Bounds are doubles whatever the scalar type.
struct Field {
  const char* name;
  const char* unit;
  const char* doc;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // true: value must be > lo; false: >= lo (lo = -inf: -inf itself admitted)
  bool hi_open = false;  // true: value must be < hi; false: <= hi (hi = inf: inf itself admitted)

  /// The infinite value a field admits (an absent limit: u_max = inf), or NaN where it admits none
  /// or both. JSON has no inf: the field's null stands for it.
  constexpr double unbounded() const noexcept {
    const bool neg = lo == -std::numeric_limits<double>::infinity() && !lo_open;
    const bool pos = hi == std::numeric_limits<double>::infinity() && !hi_open;
    return neg == pos ? std::numeric_limits<double>::quiet_NaN()
                      : (neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity());
  }
};

namespace field {
constexpr double inf = std::numeric_limits<double>::infinity();
/// Any finite real number.
constexpr Field real(const char* n, const char* u, const char* d) { return {n, u, d, -inf, inf, true, true}; }
/// Strictly positive and finite.
constexpr Field positive(const char* n, const char* u, const char* d) { return {n, u, d, 0.0, inf, true, true}; }
/// Non-negative and finite.
constexpr Field nonneg(const char* n, const char* u, const char* d) { return {n, u, d, 0.0, inf, false, true}; }
/// Closed interval [lo, hi] (use field::inf for an open end).
constexpr Field closed(const char* n, const char* u, const char* d, double lo, double hi) {
  return {n, u, d, lo, hi, false, hi == inf};
}
/// Strictly greater than lo, finite.
constexpr Field above(const char* n, const char* u, const char* d, double lo) { return {n, u, d, lo, inf, true, true}; }
/// An actuator's lower limit: finite, or -inf for none.
constexpr Field lower_limit(const char* n, const char* u, const char* d) { return {n, u, d, -inf, inf, false, true}; }
/// An actuator's upper limit: finite, or inf for none.
constexpr Field upper_limit(const char* n, const char* u, const char* d) { return {n, u, d, -inf, inf, true, false}; }
/// Strictly positive, or inf (the limit the quantity stands for as it grows without bound).
constexpr Field positive_or_inf(const char* n, const char* u, const char* d) { return {n, u, d, 0.0, inf, true, false}; }
/// A yes/no switch (stored as bool).
constexpr Field flag(const char* n, const char* d) { return {n, "", d, 0.0, 1.0, false, false}; }
}  // namespace field

/// The outcome of validate(): ok(), or the first offending field, its rule and value.
struct ParamError {
  const char* field = nullptr;  ///< nullptr when the parameters are valid
  const char* rule = nullptr;   ///< human-readable requirement, e.g. "must be > 0"
  double value = 0.0;           ///< the rejected value (as double)
  double bound = std::numeric_limits<double>::quiet_NaN();  ///< the bound that was violated, when numeric
  int index = -1;               ///< element index for vector-valued fields, -1 otherwise

  constexpr bool ok() const noexcept { return field == nullptr; }
};

namespace detail {

inline ParamError check_value(const Field& f, double v, int index) noexcept {
  ParamError e;
  if (!std::isfinite(v) && !(std::isinf(v) && v == f.unbounded())) {
    e = {f.name, std::isnan(f.unbounded()) ? "must be finite" : (f.unbounded() > 0 ? "must be finite, or inf" : "must be finite, or -inf"), v};
  } else if (f.lo_open ? !(v > f.lo) : !(v >= f.lo)) {
    e = {f.name, f.lo_open ? "must be >" : "must be >=", v, f.lo};
  } else if (f.hi_open ? !(v < f.hi) : !(v <= f.hi)) {
    e = {f.name, f.hi_open ? "must be <" : "must be <=", v, f.hi};
  }
  if (!e.ok()) e.index = index;
  return e;
}

template <typename T>
ParamError check_member(const Field& f, const T& v) noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    return {};
  } else if constexpr (std::is_arithmetic_v<T>) {
    return check_value(f, static_cast<double>(v), -1);
  } else if constexpr (std::is_base_of_v<Eigen::EigenBase<T>, T>) {  // Eigen fixed-size vector
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      ParamError e = check_value(f, static_cast<double>(v(i)), i);
      if (!e.ok()) return e;
    }
    return {};
  } else {  // a runtime-sized container (std::vector in the non-embedded layers)
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      ParamError e = check_value(f, static_cast<double>(v[static_cast<std::size_t>(i)]), i);
      if (!e.ok()) return e;
    }
    return {};
  }
}

}  // namespace detail

/// Checks every field of a parameter struct against its declared range; first failure wins.
template <typename P>
ParamError check_fields(const P& p) noexcept {
  ParamError err;
  P::fields(p, [&err](const Field& f, const auto& value) {
    if (err.ok()) err = detail::check_member(f, value);
  });
  return err;
}

/// A cross-field rule: ok when `holds`, otherwise names `field` with `rule` (e.g. "must be >= Fc").
inline ParamError require(bool holds, const char* field, const char* rule, double value) noexcept {
  if (holds) return {};
  return {field, rule, value};
}

/// Number of reflected fields of a parameter struct.
template <typename P>
int field_count() noexcept {
  int n = 0;
  P p{};
  P::fields(p, [&n](const Field&, const auto&) { ++n; });
  return n;
}

}  // namespace frictionctl
