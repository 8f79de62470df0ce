// Elementwise evaluation of a scalar C++ function over numpy input, in one C++ loop.
#pragma once

#include <string>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace frictionctl::py_bind {

namespace py = pybind11;

/// `obj` as a C-contiguous float64 array (empty where numpy cannot read it as an array: the
/// caller's own message then), refusing by name what numpy's cast would read as numbers though
/// they are none: None (as nan), text ("1" as 1.0), bools (True as 1.0), and lists or arrays of
/// them. Numbers, numpy numbers, numeric arrays and object arrays of real numbers (10**20,
/// Fraction, Decimal) pass. One conversion: a list of floats becomes its array once.
inline py::array_t<double, py::array::c_style | py::array::forcecast> numeric_array(const py::handle& obj,
                                                                                  const std::string& name) {
  using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const auto beyond = [&] { return py::value_error(name + ": a number beyond the range of float64 (about 1.8e308)"); };
  if (py::isinstance<py::float_>(obj) || (py::isinstance<py::int_>(obj) && !py::isinstance<py::bool_>(obj))) {
    DArray out = DArray::ensure(obj);
    if (!out) throw beyond();  // an int such as 10**400
    return out;
  }
  // a real number that is not a bool (no static handles: they would outlive the interpreter)
  const auto real = [](const py::handle& x) {
    if (py::isinstance<py::bool_>(x)) return false;
    if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) return true;
    const py::module_ numbers = py::module_::import("numbers");
    if (py::isinstance(x, py::module_::import("numpy").attr("bool_"))) return false;
    return py::isinstance(x, numbers.attr("Real")) ||
           (py::isinstance(x, numbers.attr("Number")) && !py::isinstance(x, numbers.attr("Complex")));
  };
  std::string got;
  py::array raw;
  if (obj.is_none() || py::isinstance<py::bool_>(obj) || py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj)) {
    got = py::repr(obj);
    if (got.size() > 40) got = got.substr(0, 36) + " ...";  // a long text stays a one-line message
  } else if ((raw = py::array::ensure(obj))) {
    const char k = raw.dtype().kind();
    bool ok = k == 'f' || k == 'i' || k == 'u';
    if (k == 'O') {  // objects: numbers that numpy keeps as objects pass, one by one
      ok = true;
      for (const py::handle x : raw.attr("ravel")()) ok = ok && real(x);
    }
    if (!ok) {
      got = raw.ndim() == 0 ? std::string(py::repr(obj)) : "an array of dtype " + std::string(py::str(raw.dtype()));
      if (got.size() > 40) got = got.substr(0, 36) + " ...";
    }
  } else {
    return DArray();
  }
  if (!got.empty()) throw py::type_error(name + ": expected a number or an array of numbers, got " + got);
  DArray out = DArray::ensure(raw);
  if (!out) throw beyond();  // numbers all, so what float64 cannot hold is too large (10**400)
  return out;
}

/// Applies fn(double) -> double to a Python float (returns a float) or to any array-like
/// (returns a float64 array of the same shape). The GIL is released during the loop.
template <typename Fn>
py::object map_scalar(const py::object& x, Fn&& fn, const char* name = "x") {
  const auto in = numeric_array(x, name);
  if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) return py::float_(fn(x.cast<double>()));
  if (!in) throw py::type_error("expected a number or an array of numbers");
  if (in.ndim() == 0) return py::float_(fn(*in.data()));
  py::array_t<double> out(std::vector<py::ssize_t>(in.shape(), in.shape() + in.ndim()));
  const double* src = in.data();
  double* dst = out.mutable_data();
  const py::ssize_t n = in.size();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) dst[i] = fn(src[i]);
  }
  return std::move(out);
}

}  // namespace frictionctl::py_bind
