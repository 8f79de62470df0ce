// Python bindings for the integrate layer.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_integrate(py::module_& /*m*/) {}
