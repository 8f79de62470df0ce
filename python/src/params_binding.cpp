#include "params_binding.hpp"

namespace frictionctl::py_bind {

nlohmann::json to_json(const py::handle& obj, const std::string& what) {
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj) || py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::hasattr(obj, "__float__") && !py::isinstance<py::str>(obj) && !py::hasattr(obj, "__len__"))
    return obj.cast<double>();  // numpy scalars
  if (py::isinstance<py::dict>(obj)) {
    nlohmann::json o = nlohmann::json::object();
    for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
      const std::string key = py::str(item.first);
      o[key] = to_json(item.second, what + "." + key);
    }
    return o;
  }
  if (py::isinstance<py::sequence>(obj) && !py::isinstance<py::str>(obj)) {
    nlohmann::json a = nlohmann::json::array();
    for (auto item : py::reinterpret_borrow<py::sequence>(obj)) a.push_back(to_json(item, what));
    return a;
  }
  if (py::hasattr(obj, "tolist")) return to_json(obj.attr("tolist")(), what);  // numpy arrays
  throw std::invalid_argument(what + ": expected a number, got " + std::string(py::repr(obj)));
}

}  // namespace frictionctl::py_bind
