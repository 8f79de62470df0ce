// Friction models for Python: keyword constructors, read-only parameters, and force curves,
// state derivatives and partials vectorised in C++ over broadcast numpy arrays.
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "frictionctl/friction.hpp"
#include "frictionctl/io/params_io.hpp"
#include "params_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::def_param_properties;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;
using fc::py_bind::numeric_array;

namespace {

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

bool is_number(const py::handle& x) {  // a bool is refused by numeric_array, not read as 0 or 1
  return py::isinstance<py::float_>(x) || (py::isinstance<py::int_>(x) && !py::isinstance<py::bool_>(x));
}

/// An argument of a vectorised method, with the name its errors give.
struct In {
  const char* name;
  const py::object& obj;
};

/// A NaN or infinite input would come back as NaN silently: refused by name.
void require_finite(const char* name, double x) {
  if (!std::isfinite(x)) throw py::value_error(std::string(name) + " = " + fc::io::format_number(x) + ": must be finite");
}

void require_finite(const char* name, const DArray& a) {
  const double* p = a.data();
  for (py::ssize_t j = 0; j < a.size(); ++j)
    if (!std::isfinite(p[j]))
      throw py::value_error(std::string(name) + " must be finite: element " + std::to_string(j) + " (flat index) is " +
                            fc::io::format_number(p[j]));
}

/// A Python int or float as a double; an int beyond double range is a ValueError naming it.
double number(const In& a) {
  const double x = PyFloat_AsDouble(a.obj.ptr());
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(std::string(a.name) + ": a number too large for a float");
  }
  return x;
}

template <typename Fn, std::size_t N, std::size_t... I>
auto call_at(Fn& fn, const std::array<const double*, N>& src, py::ssize_t j, std::index_sequence<I...>) {
  return fn(src[I][j]...);
}

/// Evaluates fn(a, b, ...) -> std::array<double, K> elementwise over the numpy broadcast of the
/// arguments, in one C++ loop with the GIL released. Python numbers in, Python floats out;
/// anything array-like in, float64 arrays of the broadcast shape out.
template <std::size_t K, typename Fn, typename... Args>
std::array<py::object, K> broadcast(Fn&& fn, const Args&... args) {
  constexpr std::size_t N = sizeof...(Args);
  std::array<py::object, K> result;
  if ((is_number(args.obj) && ...)) {
    std::array<double, N> x{};
    {
      std::size_t i = 0;
      ((x[i] = number(args), require_finite(args.name, x[i]), ++i), ...);
    }
    const std::array<double, K> r = std::apply(fn, x);
    for (std::size_t k = 0; k < K; ++k) result[k] = py::float_(r[k]);
    return result;
  }
  std::array<DArray, N> in;
  {
    std::size_t i = 0;
    ((in[i] = numeric_array(args.obj, args.name),
      in[i] ? require_finite(args.name, in[i])
            : throw py::type_error(std::string(args.name) + ": expected a number or an array of numbers"),
      ++i),
     ...);
  }
  py::tuple pack(N);
  for (std::size_t i = 0; i < N; ++i) pack[i] = in[i];
  py::tuple b = py::module_::import("numpy").attr("broadcast_arrays")(*pack);
  std::array<const double*, N> src;
  std::vector<py::ssize_t> shape;
  for (std::size_t i = 0; i < N; ++i) {
    in[i] = DArray::ensure(b[i]);  // contiguous copy of the (possibly stride-0) broadcast view
    src[i] = in[i].data();
    if (i == 0) shape.assign(in[0].shape(), in[0].shape() + in[0].ndim());
  }
  const bool scalar_out = shape.empty();
  std::array<py::array_t<double>, K> out;
  std::array<double*, K> dst;
  for (std::size_t k = 0; k < K; ++k) {
    out[k] = py::array_t<double>(shape);
    dst[k] = out[k].mutable_data();
  }
  const py::ssize_t n = in[0].size();
  {
    py::gil_scoped_release release;
    for (py::ssize_t j = 0; j < n; ++j) {
      const std::array<double, K> r = call_at(fn, src, j, std::make_index_sequence<N>{});
      for (std::size_t k = 0; k < K; ++k) dst[k][j] = r[k];
    }
  }
  for (std::size_t k = 0; k < K; ++k) result[k] = scalar_out ? py::object(py::float_(*dst[k])) : py::object(out[k]);
  return result;
}

template <typename Fn, typename... Args>
py::object broadcast1(Fn&& fn, const Args&... args) {
  return broadcast<1>([&fn](auto... x) { return std::array<double, 1>{fn(x...)}; }, args...)[0];
}

/// A 0/1 float result as bool (Python bool or numpy bool array).
py::object as_bool(const py::object& x) {
  if (py::isinstance<py::float_>(x)) return py::bool_(x.cast<double>() != 0.0);
  return x.attr("astype")("bool");
}

DArray one_d(const py::object& x, const char* name) {
  DArray a = numeric_array(x, name);
  if (!a || a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array");
  return a;
}

template <typename M>
std::string class_doc(const std::string& summary) {
  return summary + "\n\nParameters\n----------\n" + params_doc<typename M::Params>() +
         "\nNotes\n-----\nF is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.\n"
         "Invalid values raise ValueError naming the field; unknown names raise KeyError.";
}

/// What every model has: constructor, parameters, repr, nz, name, steady_force. The
/// multi-element models (static_nz = false) give nz per instance: it depends on their parameters.
template <typename M>
py::class_<M> bind_model(py::module_& m, const char* py_name, const std::string& summary, bool static_nz = true) {
  py::class_<M> cls(m, py_name, class_doc<M>(summary).c_str());
  const std::string cls_name = py_name;
  cls.def(py::init([](const py::kwargs& kw) { return M(params_from_kwargs<typename M::Params>(kw)); }));
  if (static_nz)
    cls.def_property_readonly_static("nz", [](py::object) { return M::nz; },
                                     "Number of internal states (0 for static models, 1 for Dahl, LuGre and "
                                     "ElastoPlastic).");
  cls.def_property_readonly_static("name", [](py::object) { return std::string(M::name); },
                                    "Model name as used by the command line (``frictionctl curve NAME``).")
      .def("steady_force",
           [](const M& s, const py::object& v) { return broadcast1([&s](double x) { return s.steady_force(x); }, In{"v", v}); },
           py::arg("v"),
           "Friction in steady sliding at constant velocity.\n\n"
           "Parameters\n----------\nv : float or array_like\n    Velocity [m/s].\n\n"
           "Returns\n-------\nfloat or ndarray\n    Steady friction force [N], same shape as `v`.")
      .def("__repr__", [cls_name](const M& s) { return params_repr(cls_name, s.params()); });
  def_param_properties<typename M::Params>(cls);
  return cls;
}

/// Static models: force(v, q=0, f_applied=0) and the one partial dF/dv.
template <typename M>
py::class_<M> bind_static(py::module_& m, const char* py_name, const std::string& summary) {
  auto cls = bind_model<M>(m, py_name, summary);
  const typename M::State z0;
  cls.def("force",
          [z0](const M& s, const py::object& v, const py::object& q, const py::object& f) {
            return broadcast1([&](double vv, double qq, double ff) { return s.force(z0, vv, qq, ff); }, In{"v", v}, In{"q", q}, In{"f_applied", f});
          },
          py::arg("v"), py::arg("q") = 0.0, py::arg("f_applied") = 0.0,
          "Friction force; all arguments broadcast against each other.\n\n"
          "Parameters\n----------\nv : float or array_like\n    Velocity [m/s].\n"
          "q : float or array_like, default 0\n    Position [m] (used by position-dependent models).\n"
          "f_applied : float or array_like, default 0\n    Sum of the non-friction forces on the body [N]; "
          "models with stiction balance it at rest.\n\n"
          "Returns\n-------\nfloat or ndarray\n    Friction force [N].")
      .def("partials",
           [z0](const M& s, const py::object& v) {
             py::dict d;
             d["dF_dv"] = broadcast1([&](double vv) { return s.partials(z0, vv).dF_dv; }, In{"v", v});
             return d;
           },
           py::arg("v"),
           "Derivative of the friction force with respect to velocity (0 across sign jumps).\n\n"
           "Returns\n-------\ndict\n    ``{'dF_dv': float or ndarray}``.");
  return cls;
}

/// t and v (or x) of response() checked: 1-D, same length, finite, t strictly increasing.
void check_history(const DArray& t, const DArray& v, const char* vname) {
  if (t.size() != v.size()) throw py::value_error(std::string("t and ") + vname + " must have the same length");
  if (t.size() < 1) throw py::value_error("t must not be empty");
  require_finite("t", t);
  require_finite(vname, v);
  const double* tp = t.data();
  for (py::ssize_t k = 1; k < t.size(); ++k)
    if (!(tp[k] > tp[k - 1])) throw py::value_error("t must be strictly increasing");
}

/// The state along a velocity history, piecewise linear between samples: `substeps` exact steps
/// per interval, each with v at its midpoint. out(k, z, v_k) records sample k.
template <typename M, typename Out>
void integrate_history(const M& s, const double* tp, const double* vp, py::ssize_t n, int substeps,
                       typename M::State z, Out&& out) {
  for (py::ssize_t k = 0; k < n; ++k) {
    if (k > 0) {
      const double h = (tp[k] - tp[k - 1]) / substeps;
      for (int j = 0; j < substeps; ++j) {
        const double a = (j + 0.5) / substeps;  // midpoint of the sub-interval
        z = s.advance(z, (1.0 - a) * vp[k - 1] + a * vp[k], h);
      }
    }
    out(k, z, vp[k]);
  }
}

/// The state along a displacement history x(t), piecewise linear between samples: the velocity
/// is constant on each interval, so one exact step per interval. The force at sample k uses the
/// velocity of the interval that ends there (of the first interval at k = 0).
template <typename M, typename Out>
void integrate_path(const M& s, const double* tp, const double* xp, py::ssize_t n, typename M::State z, Out&& out) {
  auto vel = [&](py::ssize_t k) { return n < 2 ? 0.0 : (xp[k] - xp[k - 1]) / (tp[k] - tp[k - 1]); };
  for (py::ssize_t k = 0; k < n; ++k) {
    const double v = vel(k == 0 ? 1 : k);
    if (k > 0) z = s.advance(z, v, tp[k] - tp[k - 1]);
    out(k, z, v);
  }
}

/// t for displacement_response: given, or 0, 1, 2, ... (what rate-independent models need).
DArray path_times(const py::object& t_obj, py::ssize_t n) {
  if (!t_obj.is_none()) return one_d(t_obj, "t");
  DArray t(n);
  double* p = t.mutable_data();
  for (py::ssize_t k = 0; k < n; ++k) p[k] = static_cast<double>(k);
  return t;
}

const char* kResponseDoc =
    "The velocity is taken piecewise linear between samples. Each step solves the state equation\n"
    "with the velocity frozen at the step's midpoint (an exponential-midpoint scheme; exact steps\n"
    "for LuGre, Dahl, Maxwell-slip and GMS, see docs/friction.md for the elasto-plastic band):\n"
    "unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for\n"
    "constant velocity, and second order in the step for smoothly varying velocity.\n\n";

const char* kPathDoc =
    "Internal state and friction force along a prescribed displacement history (position-driven\n"
    "hysteresis).\n\n"
    "The displacement is taken piecewise linear between samples, so the velocity is constant on\n"
    "each interval and every interval is one exact step. The force at a sample uses the velocity\n"
    "of the interval ending there.\n\n"
    "Parameters\n----------\nx : array_like, shape (n,)\n    Displacement samples [m].\n"
    "t : array_like, shape (n,), optional\n    Strictly increasing sample times [s]; default 0, 1, 2, ...\n"
    "    (rate-independent models such as MaxwellSlip do not depend on it).\n";

/// Dynamic models (nz = 1): force(z, v), dz(z, v), partials(z, v), steady_state(v), response().
template <typename M>
py::class_<M> bind_dynamic(py::module_& m, const char* py_name, const std::string& summary, const char* z_meaning) {
  static_assert(M::nz == 1, "bound dynamic models have one internal state");
  auto cls = bind_model<M>(m, py_name, summary);
  using State = typename M::State;
  auto st = [](double z) {
    State s;
    s(0) = z;
    return s;
  };
  const std::string zdoc = std::string("z : float or array_like\n    Internal state: ") + z_meaning + ".\n";
  cls.def("force",
          [st](const M& s, const py::object& z, const py::object& v) {
            return broadcast1([&](double zz, double vv) { return s.force(st(zz), vv); }, In{"z", z}, In{"v", v});
          },
          py::arg("z"), py::arg("v"),
          ("Friction force for internal state z at velocity v (broadcast).\n\nParameters\n----------\n" + zdoc +
           "v : float or array_like\n    Velocity [m/s].\n\nReturns\n-------\nfloat or ndarray\n    Friction force [N].")
              .c_str())
      .def("dz",
           [st](const M& s, const py::object& z, const py::object& v) {
             return broadcast1([&](double zz, double vv) { return s.dz(st(zz), vv)(0); }, In{"z", z}, In{"v", v});
           },
           py::arg("z"), py::arg("v"),
           ("Time derivative of the internal state, for use with any ODE solver (e.g. scipy's solve_ivp).\n\n"
            "Parameters\n----------\n" + zdoc +
            "v : float or array_like\n    Velocity [m/s].\n\nReturns\n-------\nfloat or ndarray\n    dz/dt.")
               .c_str())
      .def("partials",
           [st](const M& s, const py::object& z, const py::object& v) {
             auto r = broadcast<4>(
                 [&](double zz, double vv) {
                   const auto P = s.partials(st(zz), vv);
                   return std::array<double, 4>{P.ddz_dz(0, 0), P.ddz_dv(0), P.dF_dz(0, 0), P.dF_dv};
                 },
                 In{"z", z}, In{"v", v});
             py::dict d;
             d["ddz_dz"] = r[0];
             d["ddz_dv"] = r[1];
             d["dF_dz"] = r[2];
             d["dF_dv"] = r[3];
             return d;
           },
           py::arg("z"), py::arg("v"),
           "Partial derivatives of dz/dt and F (a Jacobian for implicit solvers; 0 across sign jumps).\n\n"
           "Returns\n-------\ndict\n    Keys ``ddz_dz``, ``ddz_dv``, ``dF_dz``, ``dF_dv``, each float or ndarray.")
      .def("steady_state",
           [](const M& s, const py::object& v) { return broadcast1([&](double vv) { return s.steady_state(vv)(0); }, In{"v", v}); },
           py::arg("v"), "Internal state reached in steady sliding at constant velocity v.")
      .def("response",
           [](const M& s, const py::object& t_obj, const py::object& v_obj, double z0, int substeps) {
             const DArray t = one_d(t_obj, "t"), v = one_d(v_obj, "v");
             if (t.size() != v.size()) throw py::value_error("t and v must have the same length");
             if (t.size() < 1) throw py::value_error("t must not be empty");
             if (substeps < 1) throw py::value_error("substeps must be >= 1");
             require_finite("z0", z0);
             check_history(t, v, "v");
             const py::ssize_t n = t.size();
             py::array_t<double> z_out(n), F_out(n);
             double* zp = z_out.mutable_data();
             double* Fp = F_out.mutable_data();
             {
               py::gil_scoped_release release;
               State z;
               z(0) = z0;
               integrate_history(s, t.data(), v.data(), n, substeps, z, [&](py::ssize_t k, const State& zk, double vk) {
                 zp[k] = zk(0);
                 Fp[k] = s.force(zk, vk);
               });
             }
             return py::make_tuple(z_out, F_out);
           },
           py::arg("t"), py::arg("v"), py::arg("z0") = 0.0, py::arg("substeps") = 1,
           ("Internal state and friction force along a prescribed velocity history.\n\n"
            "The velocity is taken piecewise linear between samples. Each step solves the state equation\n"
            "exactly with the velocity frozen at the step's midpoint (an exponential-midpoint scheme):\n"
            "unconditionally stable however stiff the model (sigma0 = 1e5 is fine at any step), exact for\n"
            "constant velocity, and second order in the step for smoothly varying velocity.\n\n"
            "Parameters\n----------\nt : array_like, shape (n,)\n    Strictly increasing sample times [s].\n"
            "v : array_like, shape (n,)\n    Velocity at those times [m/s].\nz0 : float, default 0\n"
            "    Initial internal state (" + std::string(z_meaning) + ").\n"
            "substeps : int, default 1\n    Exact steps per sample interval (more for coarse sampling).\n\n"
            "Returns\n-------\nz : ndarray, shape (n,)\n    Internal state at the sample times.\n"
            "F : ndarray, shape (n,)\n    Friction force at the sample times [N].")
               .c_str())
      .def("displacement_response",
           [](const M& s, const py::object& x_obj, const py::object& t_obj, double z0) {
             const DArray x = one_d(x_obj, "x");
             const DArray t = path_times(t_obj, x.size());
             require_finite("z0", z0);
             check_history(t, x, "x");
             const py::ssize_t n = t.size();
             py::array_t<double> z_out(n), F_out(n);
             double* zp = z_out.mutable_data();
             double* Fp = F_out.mutable_data();
             {
               py::gil_scoped_release release;
               State z;
               z(0) = z0;
               integrate_path(s, t.data(), x.data(), n, z, [&](py::ssize_t k, const State& zk, double vk) {
                 zp[k] = zk(0);
                 Fp[k] = s.force(zk, vk);
               });
             }
             return py::make_tuple(z_out, F_out);
           },
           py::arg("x"), py::arg("t") = py::none(), py::arg("z0") = 0.0,
           (std::string(kPathDoc) + "z0 : float, default 0\n    Initial internal state (" + z_meaning + ").\n\n"
            "Returns\n-------\nz : ndarray, shape (n,)\n    Internal state at the samples.\n"
            "F : ndarray, shape (n,)\n    Friction force at the samples [N].")
               .c_str());
  return cls;
}

/// States of a multi-element model as numpy sees them: the last axis holds the ns = m.nz states
/// in use, the other axes broadcast against v.
template <typename M>
struct Batch {
  DArray z, v;
  std::vector<py::ssize_t> lead;  // broadcast shape of z[..., 0] and v
  py::ssize_t count = 0;
  int ns = 0;
};

template <typename M>
Batch<M> make_batch(const M& mdl, const py::object& z_obj, const py::object& v_obj) {
  Batch<M> b;
  b.ns = mdl.active_states();
  DArray z = numeric_array(z_obj, "z"), v = numeric_array(v_obj, "v");
  if (!z) throw py::type_error("z: expected an array of numbers");
  if (!v) throw py::type_error("v: expected a number or an array of numbers");
  if (z.ndim() < 1 || z.shape(z.ndim() - 1) != b.ns)
    throw py::value_error("z must have shape (..., " + std::to_string(b.ns) + "): its last axis holds the model's " +
                          std::to_string(b.ns) + " internal states (nz)");
  require_finite("z", z);
  require_finite("v", v);
  auto np = py::module_::import("numpy");
  py::tuple zs = z.attr("shape");
  py::tuple zlead(zs.size() - 1);
  for (std::size_t i = 0; i + 1 < zs.size(); ++i) zlead[i] = zs[i];
  py::tuple lead = np.attr("broadcast_shapes")(zlead, v.attr("shape"));
  for (auto d : lead) b.lead.push_back(d.cast<py::ssize_t>());
  py::tuple zfull(lead.size() + 1);
  for (std::size_t i = 0; i < lead.size(); ++i) zfull[i] = lead[i];
  zfull[lead.size()] = b.ns;
  b.z = DArray::ensure(np.attr("ascontiguousarray")(np.attr("broadcast_to")(z, zfull)));
  b.v = DArray::ensure(np.attr("ascontiguousarray")(np.attr("broadcast_to")(v, lead)));
  b.count = b.v.size();
  return b;
}

template <typename M>
typename M::State state_at(const Batch<M>& b, py::ssize_t j) {
  typename M::State z = M::State::Zero();
  const double* p = b.z.data() + j * b.ns;
  for (int i = 0; i < b.ns; ++i) z(i) = p[i];
  return z;
}

/// An output array of shape lead + extra (a Python float when that is ()).
std::vector<py::ssize_t> with_tail(std::vector<py::ssize_t> lead, std::initializer_list<py::ssize_t> extra) {
  for (auto e : extra) lead.push_back(e);
  return lead;
}
py::object scalar_or(py::array_t<double>& a) {
  if (a.ndim() == 0) return py::float_(*a.data());
  return std::move(a);
}

/// The initial state of a response: z0 = None (zeros) or shape (nz,).
template <typename M>
typename M::State initial_of(const M& mdl, const py::object& z0) {
  typename M::State z = M::State::Zero();
  if (z0.is_none()) return z;
  const DArray a = numeric_array(z0, "z0");
  const int ns = mdl.active_states();
  if (!a || a.ndim() != 1 || a.shape(0) != ns)
    throw py::value_error("z0 must be None or an array of " + std::to_string(ns) + " states (nz)");
  require_finite("z0", a);
  for (int i = 0; i < ns; ++i) z(i) = a.data()[i];
  return z;
}

/// Multi-element models (MaxwellSlip, Gms): the states of the elements in use, nz per instance.
template <typename M>
py::class_<M> bind_elements(py::module_& m, const char* py_name, const std::string& summary) {
  auto cls = bind_model<M>(m, py_name, summary + "\n\nAt most " + std::to_string(M::capacity) +
                                               " elements (the capacity of this build).", false);
  using State = typename M::State;
  cls.def_property_readonly("nz", &M::active_states,
                            "Number of internal states in use (per element: the force, and for Gms its mode).")
      .def_property_readonly("elements", &M::elements, "Number of elements n.")
      .def_property_readonly_static("capacity", [](py::object) { return M::capacity; },
                                    "Most elements this build holds (plants carry states for all of them).")
      .def_property_readonly(
          "state_names",
          [](const M& s) {
            std::vector<std::string> names;
            for (int i = 0; i < s.elements(); ++i)
              for (int j = 0; j < M::states_per_element; ++j)
                names.push_back(std::string(M::element_states[j]) + std::to_string(i + 1));
            return names;
          },
          "Names of the internal states, in order (as the trace columns of a simulation).")
      .def("force",
           [](const M& s, const py::object& z, const py::object& v) {
             const Batch<M> b = make_batch(s, z, v);
             py::array_t<double> F(b.lead);
             double* Fp = F.mutable_data();
             {
               py::gil_scoped_release release;
               for (py::ssize_t j = 0; j < b.count; ++j) Fp[j] = s.force(state_at(b, j), b.v.data()[j]);
             }
             return scalar_or(F);
           },
           py::arg("z"), py::arg("v"),
           "Friction force for internal states z at velocity v.\n\nParameters\n----------\n"
           "z : array_like, shape (..., nz)\n    Internal states (see state_names); the leading axes broadcast "
           "against v.\nv : float or array_like\n    Velocity [m/s].\n\nReturns\n-------\nfloat or ndarray\n"
           "    Friction force [N], shape of the broadcast.")
      .def("dz",
           [](const M& s, const py::object& z, const py::object& v) {
             const Batch<M> b = make_batch(s, z, v);
             py::array_t<double> d(with_tail(b.lead, {b.ns}));
             double* dp = d.mutable_data();
             {
               py::gil_scoped_release release;
               for (py::ssize_t j = 0; j < b.count; ++j) {
                 const State dz = s.dz(state_at(b, j), b.v.data()[j]);
                 for (int i = 0; i < b.ns; ++i) dp[j * b.ns + i] = dz(i);
               }
             }
             return d;
           },
           py::arg("z"), py::arg("v"),
           "Time derivative of the internal states (shape (..., nz)), for use with any ODE solver.")
      .def("partials",
           [](const M& s, const py::object& z, const py::object& v) {
             const Batch<M> b = make_batch(s, z, v);
             const py::ssize_t n = b.ns;
             py::array_t<double> A(with_tail(b.lead, {n, n})), Bv(with_tail(b.lead, {n})),
                 C(with_tail(b.lead, {n})), D(b.lead);
             double *ap = A.mutable_data(), *bp = Bv.mutable_data(), *cp = C.mutable_data(), *dp = D.mutable_data();
             {
               py::gil_scoped_release release;
               for (py::ssize_t j = 0; j < b.count; ++j) {
                 const auto P = s.partials(state_at(b, j), b.v.data()[j]);
                 for (py::ssize_t r = 0; r < n; ++r) {
                   for (py::ssize_t c = 0; c < n; ++c) ap[(j * n + r) * n + c] = P.ddz_dz(r, c);
                   bp[j * n + r] = P.ddz_dv(r);
                   cp[j * n + r] = P.dF_dz(0, r);
                 }
                 dp[j] = P.dF_dv;
               }
             }
             py::dict d;
             d["ddz_dz"] = A;
             d["ddz_dv"] = Bv;
             d["dF_dz"] = C;
             d["dF_dv"] = scalar_or(D);
             return d;
           },
           py::arg("z"), py::arg("v"),
           "Partial derivatives of dz/dt and F within the current element modes.\n\nReturns\n-------\ndict\n"
           "    ``ddz_dz`` (..., nz, nz), ``ddz_dv`` (..., nz), ``dF_dz`` (..., nz), ``dF_dv`` (...).")
      .def("steady_state",
           [](const M& s, const py::object& v) {
             const DArray va = numeric_array(v, "v");
             if (!va) throw py::type_error("v: expected a number or an array of numbers");
             require_finite("v", va);
             const int ns = s.active_states();
             std::vector<py::ssize_t> lead(va.shape(), va.shape() + va.ndim());
             py::array_t<double> out(with_tail(lead, {ns}));
             double* op = out.mutable_data();
             for (py::ssize_t j = 0; j < va.size(); ++j) {
               const State z = s.steady_state(va.data()[j]);
               for (int i = 0; i < ns; ++i) op[j * ns + i] = z(i);
             }
             return out;
           },
           py::arg("v"), "Internal states reached in steady sliding at constant velocity v (shape (..., nz)).")
      .def("response",
           [](const M& s, const py::object& t_obj, const py::object& v_obj, const py::object& z0, int substeps) {
             const DArray t = one_d(t_obj, "t"), v = one_d(v_obj, "v");
             if (substeps < 1) throw py::value_error("substeps must be >= 1");
             check_history(t, v, "v");
             const State zi = initial_of(s, z0);
             const py::ssize_t n = t.size();
             const int ns = s.active_states();
             py::array_t<double> z_out({n, static_cast<py::ssize_t>(ns)}), F_out(n);
             double* zp = z_out.mutable_data();
             double* Fp = F_out.mutable_data();
             {
               py::gil_scoped_release release;
               integrate_history(s, t.data(), v.data(), n, substeps, zi, [&](py::ssize_t k, const State& zk, double vk) {
                 for (int i = 0; i < ns; ++i) zp[k * ns + i] = zk(i);
                 Fp[k] = s.force(zk, vk);
               });
             }
             return py::make_tuple(z_out, F_out);
           },
           py::arg("t"), py::arg("v"), py::arg("z0") = py::none(), py::arg("substeps") = 1,
           (std::string("Internal states and friction force along a prescribed velocity history.\n\n") +
            kResponseDoc +
            "Parameters\n----------\nt : array_like, shape (n,)\n    Strictly increasing sample times [s].\n"
            "v : array_like, shape (n,)\n    Velocity at those times [m/s].\nz0 : array_like, shape (nz,), optional\n"
            "    Initial internal states; default all zero (unloaded, every element sticking).\n"
            "substeps : int, default 1\n    Exact steps per sample interval.\n\n"
            "Returns\n-------\nz : ndarray, shape (n, nz)\n    Internal states at the sample times.\n"
            "F : ndarray, shape (n,)\n    Friction force at the sample times [N].")
               .c_str())
      .def("displacement_response",
           [](const M& s, const py::object& x_obj, const py::object& t_obj, const py::object& z0) {
             const DArray x = one_d(x_obj, "x");
             const DArray t = path_times(t_obj, x.size());
             check_history(t, x, "x");
             const State zi = initial_of(s, z0);
             const py::ssize_t n = t.size();
             const int ns = s.active_states();
             py::array_t<double> z_out({n, static_cast<py::ssize_t>(ns)}), F_out(n);
             double* zp = z_out.mutable_data();
             double* Fp = F_out.mutable_data();
             {
               py::gil_scoped_release release;
               integrate_path(s, t.data(), x.data(), n, zi, [&](py::ssize_t k, const State& zk, double vk) {
                 for (int i = 0; i < ns; ++i) zp[k * ns + i] = zk(i);
                 Fp[k] = s.force(zk, vk);
               });
             }
             return py::make_tuple(z_out, F_out);
           },
           py::arg("x"), py::arg("t") = py::none(), py::arg("z0") = py::none(),
           (std::string(kPathDoc) +
            "z0 : array_like, shape (nz,), optional\n    Initial internal states; default all zero.\n\n"
            "Returns\n-------\nz : ndarray, shape (n, nz)\n    Internal states at the samples.\n"
            "F : ndarray, shape (n,)\n    Friction force at the samples [N].")
               .c_str());
  return cls;
}

}  // namespace

void bind_friction(py::module_& m) {
  using Stribeck = fc::Stribeck<double>;
  using Coulomb = fc::Coulomb<double>;
  using StickSlip = fc::StickSlip<double>;
  using Dahl = fc::Dahl<double>;
  using LuGre = fc::LuGre<double>;

  bind_static<Stribeck>(m, "Stribeck",
                        "Static Stribeck friction, eq. (3):\n\n"
                        "    F(v) = [Fc + (Fs - Fc) exp(-(|v|/vs)^ds)] sign(v) + Fv v")
      .def("stribeck_level",
           [](const Stribeck& s, const py::object& v) {
             return broadcast1([&](double x) { return s.stribeck_level(x); }, In{"v", v});
           },
           py::arg("v"), "Rate-independent magnitude Fc + (Fs - Fc) exp(-(|v|/vs)^ds) [N].");

  bind_static<Coulomb>(m, "Coulomb",
                       "Coulomb friction with viscous term and stiction, eq. (1):\n\n"
                       "    F = Fc sign(v) + Fv v           while sliding (|v| > dv)\n"
                       "    F = clamp(f_applied, -Fs, Fs)   at rest (|v| <= dv, Karnopp band)")
      .def("sticks",
           [](const Coulomb& s, const py::object& v, const py::object& f) {
             return as_bool(broadcast1([&](double vv, double ff) { return s.sticks(vv, ff) ? 1.0 : 0.0; }, In{"v", v}, In{"f_applied", f}));
           },
           py::arg("v"), py::arg("f_applied"),
           "Whether a body at velocity v (within the rest band) under force f_applied stays stuck (|f| <= Fs).");

  bind_static<StickSlip>(m, "StickSlip",
                         "Composite stick-slip friction, eq. (5)-(6):\n\n"
                         "    F = [tau_st - tau_c (1 - exp(-T0 |v|)) + tau_pm(q)] sign(v) + k_vis v   (sliding)\n"
                         "    F = clamp(f_applied, -Fb(q), Fb(q)),  Fb(q) = tau_st + tau_pm(q)       (at rest)\n"
                         "    tau_pm(q) = beta1 sin(beta2 q + beta3)\n\n"
                         "steady_force(v) averages tau_pm over position (its mean is zero).")
      .def("tau_pm",
           [](const StickSlip& s, const py::object& q) { return broadcast1([&](double x) { return s.tau_pm(x); }, In{"q", q}); },
           py::arg("q"), "Position-dependent friction of eq. (6) [N].")
      .def("breakaway",
           [](const StickSlip& s, const py::object& q) { return broadcast1([&](double x) { return s.breakaway(x); }, In{"q", q}); },
           py::arg("q"), "Breakaway level at position q, tau_st + tau_pm(q) [N].")
      .def("sticks",
           [](const StickSlip& s, const py::object& v, const py::object& q, const py::object& f) {
             return as_bool(broadcast1(
                 [&](double vv, double qq, double ff) { return s.sticks(vv, qq, ff) ? 1.0 : 0.0; }, In{"v", v}, In{"q", q},
                 In{"f_applied", f}));
           },
           py::arg("v"), py::arg("q"), py::arg("f_applied"),
           "Whether a body at rest at position q under force f_applied stays stuck.")
      .def("dforce_dq",
           [](const StickSlip& s, const py::object& v, const py::object& q) {
             return broadcast1([&](double vv, double qq) { return s.dforce_dq(vv, qq); }, In{"v", v}, In{"q", q});
           },
           py::arg("v"), py::arg("q"), "Derivative of the sliding friction force with respect to position.");

  bind_dynamic<Dahl>(m, "Dahl",
                     "Dahl dynamic friction, eq. (2); the internal state is the friction force itself:\n\n"
                     "    dF/dt = sigma0 |u|^delta sign(u) v,   u = 1 - (F/Fc) sign(v)",
                     "the friction force F [N]");

  bind_dynamic<LuGre>(m, "LuGre",
                      "LuGre dynamic friction, eq. (4)/(22)-(23) (Canudas de Wit et al. 1995):\n\n"
                      "    dz/dt = v - sigma0 |v| z / g(v),   g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2)\n"
                      "    F = sigma0 z + sigma1(v) dz/dt + sigma2 v,   sigma1(v) = sigma1 exp(-(v/vd)^2) (vd = inf: sigma1)",
                      "the mean bristle deflection z [m]")
      .def("g", [](const LuGre& s, const py::object& v) { return broadcast1([&](double x) { return s.g(x); }, In{"v", v}); },
           py::arg("v"), "Stribeck level g(v) of eq. (23) [N].")
      .def("damping",
           [](const LuGre& s, const py::object& v) { return broadcast1([&](double x) { return s.sigma1(x); }, In{"v", v}); },
           py::arg("v"), "Velocity-dependent bristle damping sigma1(v) [N s/m] (constant sigma1 when vd = inf).");

  using EP = fc::ElastoPlastic<double>;
  bind_dynamic<EP>(m, "ElastoPlastic",
                   "Elasto-plastic friction (Dupont, Hayward, Armstrong-Helouvry, Altpeter 2002): LuGre's\n"
                   "bristle, purely elastic below the break-away deflection z_ba, so that forces below\n"
                   "sigma0 z_ba cause no drift:\n\n"
                   "    dz/dt = v - alpha(z, v) |v| z / z_ss(v),   z_ss(v) = g(v) / sigma0\n"
                   "    F = sigma0 z + sigma1 dz/dt + sigma2 v\n"
                   "    alpha = 0 for |z| <= z_ba or sign(z) != sign(v), 1 for |z| >= z_ss, a half sine between",
                   "the mean bristle deflection z [m]")
      .def("g", [](const EP& s, const py::object& v) { return broadcast1([&](double x) { return s.g(x); }, In{"v", v}); },
           py::arg("v"), "Stribeck level g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2) [N].")
      .def("z_ss", [](const EP& s, const py::object& v) { return broadcast1([&](double x) { return s.z_ss(x); }, In{"v", v}); },
           py::arg("v"), "Steady deflection z_ss(v) = g(v) / sigma0 [m].")
      .def("alpha",
           [](const EP& s, const py::object& z, const py::object& v) {
             return broadcast1([&](double zz, double vv) { return s.alpha(zz, vv); }, In{"z", z}, In{"v", v});
           },
           py::arg("z"), py::arg("v"), "The switch alpha(z, v) in [0, 1] (0: purely elastic).");

  using MS = fc::MaxwellSlipN<double>;
  bind_elements<MS>(m, "MaxwellSlip",
                    "Maxwell-slip friction (Lampaert, Al-Bender, Swevers 2003): n elasto-slide elements in\n"
                    "parallel, each a spring k_i whose block slips at the force W_i. Rate-independent hysteresis\n"
                    "with return-point memory; the states are the element forces F_i:\n\n"
                    "    dF_i/dt = k_i v while sign(v) F_i < W_i, else 0\n"
                    "    F = sum F_i + sigma2 v")
      .def_property_readonly("total_level", &MS::total_level, "sum W_i, the steady sliding level [N].");

  using G = fc::GmsN<double>;
  bind_elements<G>(m, "Gms",
                   "Generalized Maxwell-slip friction, GMS (Al-Bender, Lampaert, Swevers 2005): n Maxwell-slip\n"
                   "elements whose slip levels follow a Stribeck curve s(v), with a slip law that makes the\n"
                   "force lag the curve. States per element: the force F_i and its mode m_i (0 stick, +-1 slip):\n\n"
                   "    s(v) = Fc + (Fs - Fc) exp(-(|v|/vs)^ds)\n"
                   "    stick: dF_i/dt = k_i v until sign(v) F_i reaches alpha_i s(v)\n"
                   "    slip:  dF_i/dt = C (m_i alpha_i - F_i / s(v)) until v goes through zero\n"
                   "    F = sum F_i + (sigma1 / sum k_i) sum dF_i/dt + sigma2 v\n\n"
                   "The modes change only at events: response() switches them itself; to integrate dz\n"
                   "yourself, call settle(z, v) after every step (or at the roots of mode_roots).")
      .def("s", [](const G& g, const py::object& v) { return broadcast1([&](double x) { return g.s(x); }, In{"v", v}); },
           py::arg("v"), "The Stribeck curve s(v) [N].")
      .def("settle",
           [](const G& g, const py::object& z, const py::object& v) {
             const Batch<G> b = make_batch(g, z, v);
             py::array_t<double> out(with_tail(b.lead, {b.ns}));
             double* op = out.mutable_data();
             for (py::ssize_t j = 0; j < b.count; ++j) {
               typename G::State zz = state_at(b, j);
               g.settle(zz, b.v.data()[j]);
               for (int i = 0; i < b.ns; ++i) op[j * b.ns + i] = zz(i);
             }
             return out;
           },
           py::arg("z"), py::arg("v"),
           "States with the element modes re-decided at velocity v: a slipping element whose velocity\n"
           "has reversed sticks, a sticking one at its slip level slips (its force set to the level).")
      .def("mode_roots",
           [](const G& g, const py::object& z, const py::object& v) {
             const Batch<G> b = make_batch(g, z, v);
             const int n = g.elements();
             py::array_t<double> out(with_tail(b.lead, {n}));
             double* op = out.mutable_data();
             double r[G::n_roots];
             for (py::ssize_t j = 0; j < b.count; ++j) {
               g.mode_roots(state_at(b, j), b.v.data()[j], r);
               for (int i = 0; i < n; ++i) op[j * n + i] = r[i];
             }
             return out;
           },
           py::arg("z"), py::arg("v"),
           "One function per element that crosses zero downwards at its next mode change (for an ODE\n"
           "solver's event location): alpha_i s(v) - |F_i| while sticking, m_i v while slipping.");
}
