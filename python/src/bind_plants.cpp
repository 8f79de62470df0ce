// Python bindings for the plants layer.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_plants(py::module_& /*m*/) {}
