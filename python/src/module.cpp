// frictionctl._core: the compiled core behind the frictionctl Python package.
// One bind_<concept>.cpp per concept; this file only calls them.
#include <pybind11/pybind11.h>

#include "frictionctl/io/build_info.hpp"

namespace py = pybind11;

void bind_friction(py::module_& m);
void bind_plants(py::module_& m);
void bind_integrate(py::module_& m);
void bind_control(py::module_& m);
void bind_sim(py::module_& m);
void bind_firmware(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "Compiled core of frictionctl (friction models, plants, controllers, integrators).";
  m.attr("__version__") = frictionctl::io::version();
  m.attr("sundials_version") = frictionctl::io::sundials_version();
  bind_friction(m);
  bind_plants(m);
  bind_integrate(m);
  bind_control(m);
  bind_sim(m);
  bind_firmware(m);
}
