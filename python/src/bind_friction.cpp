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

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::def_param_properties;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;

namespace {

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

bool is_number(const py::handle& x) { return py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x); }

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
    ((in[i] = DArray::ensure(args.obj),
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
  DArray a = DArray::ensure(x);
  if (!a || a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array");
  return a;
}

template <typename M>
std::string class_doc(const std::string& summary) {
  return summary + "\n\nParameters\n----------\n" + params_doc<typename M::Params>() +
         "\nNotes\n-----\nF is the friction force opposing motion: a plant subtracts it, m x'' = ... - F.\n"
         "Invalid values raise ValueError naming the field; unknown names raise KeyError.";
}

/// What every model has: constructor, parameters, repr, nz, name, steady_force.
template <typename M>
py::class_<M> bind_model(py::module_& m, const char* py_name, const std::string& summary) {
  py::class_<M> cls(m, py_name, class_doc<M>(summary).c_str());
  const std::string cls_name = py_name;
  cls.def(py::init([](const py::kwargs& kw) { return M(params_from_kwargs<typename M::Params>(kw)); }))
      .def_property_readonly_static("nz", [](py::object) { return M::nz; },
                                    "Number of internal states (0 for static models, 1 for Dahl and LuGre).")
      .def_property_readonly_static("name", [](py::object) { return std::string(M::name); },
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
             const double* tp = t.data();
             const double* vp = v.data();
             require_finite("z0", z0);
             require_finite("t", t);
             require_finite("v", v);
             for (py::ssize_t k = 0; k < t.size(); ++k) {
               if (k > 0 && !(tp[k] > tp[k - 1])) throw py::value_error("t must be strictly increasing");
             }
             const py::ssize_t n = t.size();
             py::array_t<double> z_out(n), F_out(n);
             double* zp = z_out.mutable_data();
             double* Fp = F_out.mutable_data();
             {
               py::gil_scoped_release release;
               State z;
               z(0) = z0;
               for (py::ssize_t k = 0; k < n; ++k) {
                 if (k > 0) {
                   const double h = (tp[k] - tp[k - 1]) / substeps;
                   for (int j = 0; j < substeps; ++j) {
                     const double a = (j + 0.5) / substeps;  // midpoint of the sub-interval
                     z = s.advance(z, (1.0 - a) * vp[k - 1] + a * vp[k], h);
                   }
                 }
                 zp[k] = z(0);
                 Fp[k] = s.force(z, vp[k]);
               }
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
                      "    F = sigma0 z + sigma1(v) dz/dt + sigma2 v,   sigma1(v) = sigma1 exp(-(v/vd)^2) (vd > 0)",
                      "the mean bristle deflection z [m]")
      .def("g", [](const LuGre& s, const py::object& v) { return broadcast1([&](double x) { return s.g(x); }, In{"v", v}); },
           py::arg("v"), "Stribeck level g(v) of eq. (23) [N].")
      .def("damping",
           [](const LuGre& s, const py::object& v) { return broadcast1([&](double x) { return s.sigma1(x); }, In{"v", v}); },
           py::arg("v"), "Velocity-dependent bristle damping sigma1(v) [N s/m] (constant sigma1 when vd = 0).");
}
