// Friction models for Python: keyword constructors, read-only parameters, and force curves
// vectorised in C++ over numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "frictionctl/friction/stribeck.hpp"
#include "params_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::def_param_properties;
using fc::py_bind::map_scalar;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;

void bind_friction(py::module_& m) {
  using S = fc::Stribeck<double>;
  py::class_<S> cls(m, "Stribeck",
                    ("Static Stribeck friction, eq. (3):\n\n"
                     "    F(v) = [Fc + (Fs - Fc) exp(-(|v|/vs)^ds)] sign(v) + Fv v\n\n"
                     "Parameters\n----------\n" + params_doc<S::Params>())
                        .c_str());
  cls.def(py::init([](const py::kwargs& kw) { return S(params_from_kwargs<S::Params>(kw)); }))
      .def_property_readonly_static("nz", [](py::object) { return S::nz; }, "Number of internal states (0).")
      .def("force", [](const S& s, const py::object& v) { return map_scalar(v, [&s](double x) { return s.force(x); }); },
           py::arg("v"),
           "Friction force at velocity v [m/s]; v may be a scalar or a numpy array of any shape.")
      .def("steady_force",
           [](const S& s, const py::object& v) { return map_scalar(v, [&s](double x) { return s.steady_force(x); }); },
           py::arg("v"),
           "Friction in steady sliding at constant velocity v (same as force for a static model).")
      .def("__repr__", [](const S& s) { return params_repr("Stribeck", s.params()); });
  def_param_properties<S::Params>(cls);
}
