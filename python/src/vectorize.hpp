// Elementwise evaluation of a scalar C++ function over numpy input, in one C++ loop.
#pragma once

#include <string>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace frictionctl::py_bind {

namespace py = pybind11;

/// Refuses, by name, what numpy's cast to float64 would read as numbers though they are none: None
/// (as nan), text ("1" as 1.0), bools (True as 1.0), and lists or arrays of them. Numbers, numpy
/// numbers and numeric arrays pass; anything else is left to the caller's own check.
inline void require_numbers(const py::handle& obj, const std::string& name) {
  if (py::isinstance<py::float_>(obj) || (py::isinstance<py::int_>(obj) && !py::isinstance<py::bool_>(obj))) return;
  std::string got;
  if (obj.is_none() || py::isinstance<py::bool_>(obj) || py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj)) {
    got = py::repr(obj);
  } else if (py::array raw = py::array::ensure(obj)) {
    const char k = raw.dtype().kind();
    if (k != 'f' && k != 'i' && k != 'u') got = "an array of dtype " + std::string(py::str(raw.dtype()));
  }
  if (!got.empty()) throw py::type_error(name + ": expected a number or an array of numbers, got " + got);
}

/// Applies fn(double) -> double to a Python float (returns a float) or to any array-like
/// (returns a float64 array of the same shape). The GIL is released during the loop.
template <typename Fn>
py::object map_scalar(const py::object& x, Fn&& fn, const char* name = "x") {
  require_numbers(x, name);
  if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) return py::float_(fn(x.cast<double>()));
  auto in = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(x);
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
