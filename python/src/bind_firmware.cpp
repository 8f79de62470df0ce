// Firmware parts: Levant's differentiator and a sensor (noise, quantisation, delay), for use on
// recorded or simulated signals from Python. The loop description uses the same classes
// (its "sensors" and "differentiator" sections).
#include <cmath>
#include <cstdint>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "frictionctl/control/differentiator.hpp"
#include "frictionctl/control/sensor.hpp"
#include "frictionctl/io/params_io.hpp"
#include "params_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::def_param_properties;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;

namespace {

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Diff = fc::Differentiator<double>;
using Sensor = fc::Sensor<double>;

DArray samples(const py::object& x, const char* name) {
  DArray a = fc::py_bind::numeric_array(x, name);
  if (!a || a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array");
  const double* p = a.data();
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(p[k])) throw py::value_error(std::string(name) + "[" + std::to_string(k) + "] is not finite");
  return a;
}

py::array_t<double> chain_of(const Diff& d) {
  py::array_t<double> a(d.size());
  for (int j = 0; j < d.size(); ++j) a.mutable_at(j) = d.state()(j);
  return a;
}

}  // namespace

void bind_firmware(py::module_& m) {
  py::class_<Diff> dcls(
      m, "Differentiator",
      ("Levant's robust exact differentiator of arbitrary order (Levant 2003), with the filtering version of\n"
       "Levant (2018) and the discrete form with Taylor terms (Livne and Levant 2014). It estimates f, f', ...,\n"
       "f^(order) of a sampled signal whose derivative of order `order + 1` is bounded by L.\n\n"
       "Parameters\n----------\n" + params_doc<Diff::Params>() +
       "\nNotes\n-----\n``run(t, f)`` differentiates a whole record; ``reset``/``step`` run it sample by sample as\n"
       "firmware would; ``deriv`` is the continuous form for your own ODE solver. See docs/control.md.")
          .c_str());
  dcls.def(py::init([](const py::kwargs& kw) {
        auto p = params_from_kwargs<Diff::Params>(kw);
        return Diff(p);
      }))
      .def("__repr__", [](const Diff& d) { return params_repr("Differentiator", d.params()); })
      .def_property_readonly("size", &Diff::size, "Number of states, order + filter + 1.")
      .def_property_readonly("coefficients",
                             [](const Diff& d) {
                               py::array_t<double> a(d.size());
                               for (int k = 0; k < d.size(); ++k) a.mutable_at(k) = d.coefficient(k);
                               return a;
                             },
                             "The non-recursive coefficients lambda~_0 .. lambda~_n (n = order + filter).")
      .def("reset", &Diff::reset, py::arg("f0"), "Starts on the value f0, derivative estimates 0, filters at rest.")
      .def(
          "reset_to",
          [](Diff& d, const py::object& derivs) {
            const DArray a = samples(derivs, "derivs");
            if (a.size() != d.order() + 1)
              throw py::value_error("derivs: expected order + 1 = " + std::to_string(d.order() + 1) + " values, got " +
                                    std::to_string(a.size()));
            Diff::Chain c = Diff::Chain::Zero();
            for (int i = 0; i <= d.order(); ++i) c(i) = a.at(i);
            d.reset_to(c);
          },
          py::arg("derivs"), "Starts on given estimates [f, f', ..., f^(order)], filters at rest.")
      .def(
          "step",
          [](Diff& d, double f, double tau) {
            if (!std::isfinite(f)) throw py::value_error("f must be finite");
            if (!(tau > 0.0) || !std::isfinite(tau))
              throw py::value_error("tau = " + fc::io::format_number(tau) + ": must be > 0 and finite");
            d.step(f, tau);
          },
          py::arg("f"), py::arg("tau"),
          "Takes the sample f (of the current time) and advances the estimates by tau to the next sample time.")
      .def_property_readonly("estimates",
                             [](const Diff& d) {
                               py::array_t<double> a(d.order() + 1);
                               for (int i = 0; i <= d.order(); ++i) a.mutable_at(i) = d.estimate(i);
                               return a;
                             },
                             "[f, f', ..., f^(order)] estimated for the current sample time.")
      .def_property_readonly("state", &chain_of, "The whole chain [w_1 .. w_filter, z_0 .. z_order].")
      .def(
          "deriv",
          [](const Diff& d, const py::object& c_obj, double f) {
            const DArray c = samples(c_obj, "c");
            if (c.size() != d.size())
              throw py::value_error("c: expected size = " + std::to_string(d.size()) + " values, got " + std::to_string(c.size()));
            Diff::Chain x = Diff::Chain::Zero(), dx;
            for (int j = 0; j < d.size(); ++j) x(j) = c.at(j);
            d.deriv(x, f, dx);
            py::array_t<double> out(d.size());
            for (int j = 0; j < d.size(); ++j) out.mutable_at(j) = dx(j);
            return out;
          },
          py::arg("c"), py::arg("f"),
          "Continuous form: dc/dt of the chain c (as ``state``) for the measured value f (discontinuous: "
          "integrate with a fixed small step, or sampled).")
      .def(
          "run",
          [](const Diff& proto, const py::object& t_obj, const py::object& f_obj) {
            const DArray t = samples(t_obj, "t"), f = samples(f_obj, "f");
            if (t.size() != f.size()) throw py::value_error("t and f must have the same length");
            if (t.size() < 2) throw py::value_error("t: at least 2 samples are needed");
            const double* tp = t.data();
            const double* fp = f.data();
            for (py::ssize_t k = 1; k < t.size(); ++k)
              if (!(tp[k] > tp[k - 1])) throw py::value_error("t must be strictly increasing (t[" + std::to_string(k) + "])");
            const int cols = proto.order() + 1;
            py::array_t<double> out({t.size(), static_cast<py::ssize_t>(cols)});
            auto o = out.mutable_unchecked<2>();
            Diff d = proto;
            {
              py::gil_scoped_release release;
              d.reset(fp[0]);
              for (py::ssize_t k = 0; k < t.size(); ++k) {
                for (int i = 0; i < cols; ++i) o(k, i) = d.estimate(i);
                const double tau = k + 1 < t.size() ? tp[k + 1] - tp[k] : tp[k] - tp[k - 1];
                d.step(fp[k], tau);
              }
            }
            return out;
          },
          py::arg("t"), py::arg("f"),
          "Differentiates a record: column i of the result is the estimate of f^(i) at each sample time\n"
          "(from the samples before it), starting on f[0] with derivatives 0. The object itself is not changed.");
  def_param_properties<Diff::Params>(dcls);

  py::class_<Sensor> scls(
      m, "Sensor",
      ("What a sensor reports of a true signal each sample: Gaussian white noise (seeded), rounding to whole\n"
       "counts, and a transport delay of whole samples (in that order).\n\nParameters\n----------\n" +
       params_doc<Sensor::Params>())
          .c_str());
  scls.def(py::init([](const py::kwargs& kw) {
        py::kwargs k = kw;
        // giving a resolution turns the quantiser on, as in a loop description's sensors section
        if (k.contains("counts_per_unit") && !k.contains("quantize")) k["quantize"] = true;
        return Sensor(params_from_kwargs<Sensor::Params>(k));
      }))
      .def("__repr__", [](const Sensor& s) { return params_repr("Sensor", s.params()); })
      .def(
          "measure",
          [](const Sensor& proto, const py::object& y_obj) {
            const DArray y = samples(y_obj, "y");
            if (y.size() < 1) throw py::value_error("y must not be empty");
            py::array_t<double> out(y.size());
            double* o = out.mutable_data();
            const double* yp = y.data();
            Sensor s = proto;
            {
              py::gil_scoped_release release;
              s.reset(yp[0]);
              for (py::ssize_t k = 0; k < y.size(); ++k) o[k] = s.sample(yp[k]);
            }
            return out;
          },
          py::arg("y"),
          "The readings of a sampled true signal y (one per sample), the delay line starting full of y[0]'s "
          "reading. The object itself is not changed (each call starts the noise stream from its seed).");
  def_param_properties<Sensor::Params>(scls);
}
