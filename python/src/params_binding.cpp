#include "params_binding.hpp"

#include <cmath>

namespace frictionctl::py_bind {

namespace {

nlohmann::json to_json_at(const py::handle& obj, const std::string& what, int depth) {
  // A list that contains itself, or one nested far deeper than any parameter, would recurse
  // until the stack overflows: refuse it at the same depth as a JSON config.
  if (depth > frictionctl::io::kMaxJsonDepth)
    throw std::invalid_argument((what.size() > 60 ? what.substr(0, 60) + "..." : what) + ": nested deeper than " + std::to_string(frictionctl::io::kMaxJsonDepth) +
                                " levels (a list that contains itself?)");
  // None is JSON's null: the infinity a field admits (u_max = None: no limit, as describe() shows it);
  // a field that admits none refuses it by name
  if (obj.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj)) {
    // An int stays an integer (an order, a delay, a seed); one beyond 64 bits becomes a float.
    int overflow = 0;
    const long long i = PyLong_AsLongLongAndOverflow(obj.ptr(), &overflow);
    if (overflow == 0 && !(i == -1 && PyErr_Occurred())) return i;
    PyErr_Clear();
    const double v = PyLong_AsDouble(obj.ptr());
    if (v == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw std::invalid_argument(what + ": an integer too large for a float (beyond +-1.8e308)");
    }
    return v;
  }
  if (py::isinstance<py::float_>(obj)) return PyFloat_AS_DOUBLE(obj.ptr());
  // numpy arrays and scalars (a 0-d array included) become Python numbers and lists first
  if (py::hasattr(obj, "tolist") && py::hasattr(obj, "dtype")) return to_json_at(obj.attr("tolist")(), what, depth);
  if (py::isinstance<py::dict>(obj)) {
    nlohmann::json o = nlohmann::json::object();
    for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
      const std::string key = py::str(item.first);
      o[key] = to_json_at(item.second, what + "." + key, depth + 1);
    }
    return o;
  }
  if (py::isinstance<py::sequence>(obj) && !py::isinstance<py::str>(obj) && !py::isinstance<py::bytes>(obj)) {
    nlohmann::json a = nlohmann::json::array();
    for (auto item : py::reinterpret_borrow<py::sequence>(obj)) a.push_back(to_json_at(item, what, depth + 1));
    return a;
  }
  if (py::hasattr(obj, "__float__") && !py::isinstance<py::str>(obj)) {  // other number types
    const double v = PyFloat_AsDouble(obj.ptr());
    if (!(v == -1.0 && PyErr_Occurred())) return v;
    PyErr_Clear();
  }
  throw std::invalid_argument(what + ": expected a number, got " + std::string(py::repr(obj)).substr(0, 80));
}

}  // namespace

nlohmann::json to_json(const py::handle& obj, const std::string& what) { return to_json_at(obj, what, 0); }

}  // namespace frictionctl::py_bind
