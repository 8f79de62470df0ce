// Generic glue between reflected parameter structs (core/params.hpp) and Python:
// keyword-argument constructors, read-only properties, dict views and reprs.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "frictionctl/io/params_io.hpp"

namespace frictionctl::py_bind {

namespace py = pybind11;

/// Python value -> JSON, for set_field (floats, ints, bools, sequences of numbers).
nlohmann::json to_json(const py::handle& obj, const std::string& what);

template <typename T>
py::object member_to_py(const T& member) {
  if constexpr (std::is_same_v<T, bool>) {
    return py::bool_(member);
  } else if constexpr (std::is_integral_v<T>) {
    return py::int_(member);
  } else if constexpr (std::is_arithmetic_v<T>) {
    return py::float_(static_cast<double>(member));
  } else {
    py::array_t<double> a(member.size());
    auto m = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < member.size(); ++i) m(i) = static_cast<double>(member(i));
    return std::move(a);
  }
}

/// Builds P from keyword arguments over its defaults; raises KeyError for unknown names
/// (with a suggestion) and ValueError for wrong types or values outside the allowed range.
template <typename P>
P params_from_kwargs(const py::kwargs& kw, const std::string& prefix = "") {
  P p{};
  const std::vector<std::string> names = frictionctl::io::field_names<P>();
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    try {
      // the name first: an unknown keyword is a KeyError whatever its value (fc.Pendulum(friction=fc.LuGre()))
      if (std::find(names.begin(), names.end(), key) == names.end())
        frictionctl::io::throw_unknown_key(key, prefix, names);
      frictionctl::io::set_field(p, key, to_json(item.second, prefix + key), prefix);
    } catch (const frictionctl::io::UnknownKey& e) {
      throw py::key_error(e.what());
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }
  const ParamError err = p.validate();
  if (!err.ok()) throw py::value_error(frictionctl::io::format_error(err, prefix));
  return p;
}

template <typename P>
py::dict params_to_dict(const P& p) {
  py::dict d;
  P::fields(p, [&d](const Field& f, const auto& member) { d[f.name] = member_to_py(member); });
  return d;
}

/// A member as Python source: JSON's text, but a bool as True or False and an infinity (u_max: no
/// limit) as float('inf'), where JSON would write true and null.
template <typename T>
std::string python_text(const T& member) {
  if constexpr (std::is_same_v<T, bool>) {
    return member ? "True" : "False";
  } else if constexpr (std::is_floating_point_v<T>) {
    if (std::isinf(member)) return member > 0 ? "float('inf')" : "-float('inf')";
  }
  return frictionctl::io::detail::to_json_value(member).dump();
}

template <typename P>
std::string params_repr(const std::string& cls, const P& p) {
  std::ostringstream os;
  os << cls << "(";
  bool first = true;
  P::fields(p, [&](const Field& f, const auto& member) {
    os << (first ? "" : ", ") << f.name << "=" << python_text(member);
    first = false;
  });
  os << ")";
  return os.str();
}

/// Lines "name : float, default 1.0 [N], range (0, inf)\n    doc" for a numpydoc Parameters section.
template <typename P>
std::string params_doc() {
  std::ostringstream os;
  P p{};
  P::fields(p, [&os](const Field& f, const auto& member) {
    using T = std::decay_t<decltype(member)>;
    const char* type = std::is_same_v<T, bool>    ? "bool"
                       : std::is_integral_v<T>    ? "int"
                       : std::is_arithmetic_v<T> ? "float"
                                                  : "array_like";
    os << f.name << " : " << type << ", default " << python_text(member);
    if (*f.unit && std::string(f.unit) != "-") os << " [" << f.unit << "]";
    os << "\n    " << f.doc << "; allowed " << frictionctl::io::range_text(f) << ".\n";
  });
  return os.str();
}

/// Adds a read-only property per field and `params` (a dict) to a bound class whose C++ type
/// exposes `params()`.
template <typename P, typename Cls>
void def_param_properties(Cls& cls) {
  using Model = typename Cls::type;
  P p{};
  P::fields(p, [&cls](const Field& f, const auto& member) {
    using T = std::decay_t<decltype(member)>;
    const std::string name = f.name;
    auto getter = [name](const Model& m) {
      py::object out;
      P::fields(m.params(), [&](const Field& g, const auto& value) {
        if constexpr (std::is_same_v<std::decay_t<decltype(value)>, T>)
          if (name == g.name) out = member_to_py(value);
      });
      return out;
    };
    const std::string doc = std::string(f.doc) + " [" + f.unit + "]";
    // A field named like a Python keyword (the observer's `lambda`) is reachable as attribute
    // `lambda_` too, the usual Python spelling; the original name stays for getattr and dicts.
    const bool keyword = name == "lambda";
    if (keyword) cls.def_property_readonly((name + "_").c_str(), getter, doc.c_str());
    cls.def_property_readonly(f.name, getter, doc.c_str());
  });
  cls.def_property_readonly("params", [](const Model& m) { return params_to_dict(m.params()); },
                            "All parameters as a dict.");
}

}  // namespace frictionctl::py_bind
