// Controllers for Python. Each Python class wraps a std::variant of the compile-time C++ types it
// stands for (Cascade: 1, 2 or 3 loops; Switcher: the supported controller pairs), so a Python user
// sees one class per concept. Both forms are exposed: the sampled reset()/step() for a user's own
// loop, and the continuous evaluate() -> (u, dxc) for a user's own ODE solver.
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "frictionctl/control.hpp"
#include "params_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::member_to_py;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;
using fc::py_bind::params_to_dict;

namespace {

using Cascade1 = fc::Cascade<double, 1>;
using Cascade2 = fc::Cascade<double, 2>;
using Cascade3 = fc::Cascade<double, 3>;
using Null1 = fc::NullController<double, 1>;
using Null2 = fc::NullController<double, 2>;
using Null3 = fc::NullController<double, 3>;
using Twisting = fc::Twisting<double, 2>;
using SuperTwisting = fc::SuperTwisting<double, 2>;
using Pid = fc::Pid<double, 2>;

/// One Python class over several C++ controller types.
template <typename... Cs>
struct Poly {
  std::variant<Cs...> c;
};

using PyCascade = Poly<Cascade1, Cascade2, Cascade3>;
using PyNull = Poly<Null1, Null2, Null3>;
using PyTwisting = Poly<Twisting>;
using PySuperTwisting = Poly<SuperTwisting>;
using PyPid = Poly<Pid>;
using PySwitcher =
    Poly<fc::Switcher<Null1, Cascade1>, fc::Switcher<Null2, Cascade2>, fc::Switcher<Null3, Cascade3>,
         fc::Switcher<Twisting, Cascade2>, fc::Switcher<SuperTwisting, Cascade2>, fc::Switcher<Pid, Cascade2>,
         fc::Switcher<Null2, Twisting>, fc::Switcher<Null2, SuperTwisting>, fc::Switcher<Null2, Pid>>;

// ---- numpy <-> fixed-size vectors ----------------------------------------------------------
template <int N>
fc::Vec<double, N> to_vec(const py::object& obj, const char* what) {
  const auto a = fc::py_bind::numeric_array(obj, what);
  if (!a || a.ndim() > 1 || a.size() != N)
    throw py::value_error(std::string(what) + ": expected " + std::to_string(N) + " values, got " +
                          std::string(py::repr(obj)));
  fc::Vec<double, N> v;
  for (int i = 0; i < N; ++i) v(i) = a.data()[i];
  return v;
}

template <int N>
py::array_t<double> to_array(const fc::Vec<double, N>& v) {
  py::array_t<double> a(N);
  for (int i = 0; i < N; ++i) a.mutable_data()[i] = v(i);
  return a;
}

// ---- outputs as dicts ----------------------------------------------------------------------
py::dict output_dict(const fc::NullOutput<double>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  return d;
}
template <int N>
py::dict output_dict(const fc::CascadeOutput<double, N>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  d["ref"] = to_array<N>(o.ref);
  d["err"] = to_array<N>(o.err);
  d["eta"] = to_array<N>(o.eta);
  d["saturated"] = o.saturated;
  return d;
}
py::dict output_dict(const fc::TwistingOutput<double>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  d["err"] = o.err;
  d["derr"] = o.derr;
  return d;
}
py::dict output_dict(const fc::SuperTwistingOutput<double>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  d["s"] = o.s;
  d["saturated"] = o.saturated;
  return d;
}
py::dict output_dict(const fc::PidOutput<double>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  d["err"] = o.err;
  d["derr"] = o.derr;
  d["saturated"] = o.saturated;
  return d;
}
template <typename A, typename B>
py::dict output_dict(const fc::SwitcherOutput<A, B>& o) {
  py::dict d;
  d["u"] = o.u;
  d["u_unsat"] = o.u_unsat;
  d["second"] = o.second;
  d["active"] = o.second ? output_dict(o.b) : output_dict(o.a);
  return d;
}

// ---- Python names and reprs of the wrapped types -----------------------------------------------
template <typename C>
struct Names;
template <int N>
struct Names<fc::Cascade<double, N>> {
  static constexpr const char* py = "Cascade";
};
template <int N>
struct Names<fc::NullController<double, N>> {
  static constexpr const char* py = "NullController";
};
template <>
struct Names<Twisting> {
  static constexpr const char* py = "Twisting";
};
template <>
struct Names<SuperTwisting> {
  static constexpr const char* py = "SuperTwisting";
};
template <>
struct Names<Pid> {
  static constexpr const char* py = "Pid";
};
template <typename A, typename B>
struct Names<fc::Switcher<A, B>> {
  static constexpr const char* py = "Switcher";
};

template <typename C>
std::string repr_of(const C& c) {
  if constexpr (std::is_same_v<C, Null1> || std::is_same_v<C, Null2> || std::is_same_v<C, Null3>) {
    return "NullController(n=" + std::to_string(C::ny) + ")";
  } else if constexpr (std::is_same_v<typename C::Params, fc::SwitcherParams<double>>) {
    std::string s = params_repr("Switcher", c.params());
    return "Switcher(first=" + repr_of(c.first()) + ", second=" + repr_of(c.second()) + ", " + s.substr(9);
  } else {
    return params_repr(Names<C>::py, c.params());
  }
}

// ---- the methods every controller class gets ----------------------------------------------------
template <typename P, typename Cls>
void def_controller_methods(Cls& cls) {
  cls.def_property_readonly("ny", [](const P& p) { return std::visit([](const auto& c) { return c.ny; }, p.c); },
                            "Number of measured chained states y = (x_1, ..., x_ny).")
      .def_property_readonly("nc", [](const P& p) { return std::visit([](const auto& c) { return c.nc; }, p.c); },
                             "Number of controller states in the continuous form.")
      .def(
          "evaluate",
          [](const P& p, double t, const py::object& xc, const py::object& y, double r, double dr) {
            return std::visit(
                [&](const auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  typename C::CState dxc;
                  const auto out = c.evaluate(t, to_vec<C::nc>(xc, "xc"), to_vec<C::ny>(y, "y"), r, dr, dxc);
                  return py::make_tuple(out.u, to_array<C::nc>(dxc));
                },
                p.c);
          },
          py::arg("t"), py::arg("xc"), py::arg("y"), py::arg("r"), py::arg("dr") = 0.0,
          "Continuous form: returns ``(u, dxc)``, the saturated input and the controller-state derivative.\n\n"
          "Parameters\n----------\nt : float\n    Time [s] (switching depends on it).\n"
          "xc : array_like, shape (nc,)\n    Controller state.\ny : array_like, shape (ny,)\n"
          "    Measured chained states.\nr, dr : float\n    Reference and its time derivative.\n\n"
          "Returns\n-------\nu : float\ndxc : numpy.ndarray, shape (nc,)")
      .def(
          "details",
          [](const P& p, double t, const py::object& xc, const py::object& y, double r, double dr) {
            return std::visit(
                [&](const auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  typename C::CState dxc;
                  py::dict d = output_dict(c.evaluate(t, to_vec<C::nc>(xc, "xc"), to_vec<C::ny>(y, "y"), r, dr, dxc));
                  d["dxc"] = to_array<C::nc>(dxc);
                  return d;
                },
                p.c);
          },
          py::arg("t"), py::arg("xc"), py::arg("y"), py::arg("r"), py::arg("dr") = 0.0,
          "Like :meth:`evaluate`, returning a dict with everything the law computes (u, u_unsat, dxc and, "
          "per controller, references, errors, observer estimates, saturation).")
      .def(
          "initial_state",
          [](const P& p, const py::object& y0, double r0) {
            return std::visit(
                [&](const auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  return to_array<C::nc>(c.initial_state(to_vec<C::ny>(y0, "y0"), r0));
                },
                p.c);
          },
          py::arg("y0"), py::arg("r0") = 0.0,
          "Controller state to start the continuous form from (integrals 0, observers at eta = 0).")
      .def(
          "reset",
          [](P& p, const py::object& y0, double r0) {
            std::visit(
                [&](auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  c.reset(to_vec<C::ny>(y0, "y0"), r0);
                },
                p.c);
          },
          py::arg("y0"), py::arg("r0") = 0.0, "Sampled form: restart at time 0 from measurement y0 and reference r0.")
      .def(
          "step",
          [](P& p, const py::object& y, double r, double dr, double dt) {
            if (!(dt > 0.0)) throw py::value_error("dt = " + fc::io::format_number(dt) + ": must be > 0");
            return std::visit(
                [&](auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  return c.step(to_vec<C::ny>(y, "y"), r, dr, dt);
                },
                p.c);
          },
          py::arg("y"), py::arg("r"), py::arg("dr") = 0.0, py::kw_only(), py::arg("dt"),
          "Sampled form: one sample. Returns the (saturated) input to hold for ``dt`` seconds.\n\n"
          "Parameters\n----------\ny : array_like, shape (ny,)\n    Measured chained states.\n"
          "r, dr : float\n    Reference and its derivative.\ndt : float, keyword-only\n    Sample period [s].")
      .def_property_readonly(
          "state",
          [](const P& p) {
            return std::visit(
                [](const auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  return to_array<C::nc>(c.state());
                },
                p.c);
          },
          "Sampled form: the controller state.")
      .def_property_readonly("time", [](const P& p) { return std::visit([](const auto& c) { return c.time(); }, p.c); },
                             "Sampled form: time counted since reset() [s].")
      .def_property_readonly(
          "last_output", [](const P& p) { return std::visit([](const auto& c) { return output_dict(c.last_output()); }, p.c); },
          "Sampled form: everything the last step() computed, as a dict.")
      .def(
          "match_output",
          [](const P& p, const py::object& xc, const py::object& y, double r, double dr, double u_target) {
            return std::visit(
                [&](const auto& c) {
                  using C = std::decay_t<decltype(c)>;
                  typename C::CState x = to_vec<C::nc>(xc, "xc");
                  const bool ok = c.match_output(x, to_vec<C::ny>(y, "y"), r, dr, u_target);
                  return py::make_tuple(ok, to_array<C::nc>(x));
                },
                p.c);
          },
          py::arg("xc"), py::arg("y"), py::arg("r"), py::arg("dr"), py::arg("u_target"),
          "Bumpless start: returns ``(matched, xc)`` with the integral states set so that the output is "
          "``u_target`` where the controller can do so.")
      .def_property_readonly(
          "params", [](const P& p) { return std::visit([](const auto& c) { return params_to_dict(c.params()); }, p.c); },
          "All parameters as a dict.")
      .def("__repr__", [](const P& p) { return std::visit([](const auto& c) { return repr_of(c); }, p.c); });
}

/// Read-only properties per parameter name (looked up in the wrapped type's params).
template <typename P, typename Params, typename Cls>
void def_param_names(Cls& cls) {
  Params proto{};
  Params::fields(proto, [&cls](const fc::Field& f, const auto&) {
    const std::string name = f.name;
    auto getter = [name](const P& p) {
      return std::visit(
          [&](const auto& c) -> py::object {
            const py::dict d = params_to_dict(c.params());
            return d[name.c_str()];
          },
          p.c);
    };
    const std::string doc =
        std::string(f.doc) + (*f.unit && std::string(f.unit) != "-" ? " [" + std::string(f.unit) + "]" : "");
    if (name == "lambda") cls.def_property_readonly("lambda_", getter, doc.c_str());  // keyword: attribute alias
    cls.def_property_readonly(f.name, getter, doc.c_str());
  });
}

template <typename C>
py::class_<Poly<C>> bind_single(py::module_& m, const char* name, const std::string& doc) {
  using P = Poly<C>;
  py::class_<P> cls(m, name, (doc + "\n\nParameters\n----------\n" + params_doc<typename C::Params>()).c_str());
  cls.def(py::init([](const py::kwargs& kw) { return P{C(params_from_kwargs<typename C::Params>(kw))}; }));
  def_controller_methods<P>(cls);
  def_param_names<P, typename C::Params>(cls);
  return cls;
}

// ---- Cascade: the number of loops from n_loops or from list-valued gains ------------------------
const char* const kPerLoop[] = {"delta1", "delta2", "lambda", "g", "p", "ff"};

bool is_per_loop(const std::string& k) {
  for (const char* n : kPerLoop)
    if (k == n) return true;
  return false;
}

template <int N>
PyCascade make_cascade(const py::kwargs& kw) {
  py::kwargs expanded;
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    py::object value = py::reinterpret_borrow<py::object>(item.second);
    // a scalar per-loop gain applies to every loop
    if (is_per_loop(key) && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
      py::list l;
      for (int i = 0; i < N; ++i) l.append(value);
      value = l;
    }
    expanded[item.first] = value;
  }
  return PyCascade{fc::Cascade<double, N>(params_from_kwargs<fc::CascadeParams<double, N>>(expanded))};
}

PyCascade cascade_from_kwargs(py::object n_loops, const py::kwargs& kw) {
  std::optional<int> given;  // unset: the length of a list-valued gain, else 2
  if (!n_loops.is_none()) {
    const bool integer = (py::isinstance<py::int_>(n_loops) && !py::isinstance<py::bool_>(n_loops)) ||
                         py::isinstance(n_loops, py::module_::import("numpy").attr("integer"));
    if (!integer)
      throw py::type_error("n_loops: expected an integer 1, 2 or 3 (or None), got " +
                           std::string(py::repr(n_loops)).substr(0, 40));
    int overflow = 0;  // a huge one is out of range too
    const long long v = PyLong_AsLongLongAndOverflow(py::int_(n_loops).ptr(), &overflow);
    if (overflow != 0 || v < 1 || v > 3) throw py::value_error("n_loops = " + std::string(py::str(n_loops)) + ": must be 1, 2 or 3");
    given = static_cast<int>(v);
  }
  std::optional<int> n = given;
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    if (!is_per_loop(key) || !py::hasattr(item.second, "__len__") || py::isinstance<py::str>(item.second)) continue;
    const int len = static_cast<int>(py::len(item.second));
    if (!n) n = len;
    if (len != *n)
      throw py::value_error(key + ": expected " + std::to_string(*n) + " values (one per loop), got " +
                            std::to_string(len));
  }
  switch (n.value_or(2)) {
    case 1: return make_cascade<1>(kw);
    case 2: return make_cascade<2>(kw);
    case 3: return make_cascade<3>(kw);
    default: throw py::value_error("the gains give " + std::to_string(*n) + " loops: a cascade has 1, 2 or 3");
  }
}

// ---- Switcher: the supported pairs -------------------------------------------------------------
template <typename T>
struct Tag {
  using type = T;
};

template <typename Sw>
bool try_switcher(PySwitcher& out, const py::object& first, const py::object& second,
                  const fc::SwitcherParams<double>& sp) {
  using A = typename Sw::First;
  using B = typename Sw::Second;
  auto pick = [](const py::object& o, auto tag, auto*& ptr) {
    using T = typename decltype(tag)::type;
    using Holder = std::conditional_t<std::is_same_v<T, Cascade1> || std::is_same_v<T, Cascade2> ||
                                          std::is_same_v<T, Cascade3>,
                                      PyCascade,
                                      std::conditional_t<std::is_same_v<T, Null1> || std::is_same_v<T, Null2> ||
                                                             std::is_same_v<T, Null3>,
                                                         PyNull, Poly<T>>>;
    if (!py::isinstance<Holder>(o)) return false;
    const Holder& h = o.cast<const Holder&>();
    if (!std::holds_alternative<T>(h.c)) return false;
    ptr = &std::get<T>(h.c);
    return true;
  };
  const A* a = nullptr;
  const B* b = nullptr;
  if (!pick(first, Tag<A>{}, a) || !pick(second, Tag<B>{}, b)) return false;
  out = PySwitcher{Sw(*a, *b, sp)};
  return true;
}

template <typename... Sws>
PySwitcher make_switcher(std::variant<Sws...>*, const py::object& first, const py::object& second,
                         const fc::SwitcherParams<double>& sp) {
  PySwitcher out;
  const bool found = (try_switcher<Sws>(out, first, second, sp) || ...);
  if (!found)
    throw py::type_error("Switcher: unsupported pair " + std::string(py::repr(first)) + " -> " +
                         std::string(py::repr(second)) +
                         "; supported: NullController(n) -> Cascade with n loops, Twisting/SuperTwisting/Pid -> "
                         "2-loop Cascade, NullController(2) -> Twisting/SuperTwisting/Pid");
  return out;
}

}  // namespace

void bind_control(py::module_& m) {
  // Cascade
  py::class_<PyCascade> cas(
      m, "Cascade",
      ("Recursive IHOSMC cascade (Fig. 1) with one reduced-order uncertainty observer per loop.\n\n"
       "Loop i regulates the chained state y_i to r_i with eq. (17) (inverse nominal gain):\n\n"
       "    u_i = -(1/g_i) [eta_i - ff_i dr_i + delta1_i e_i + delta2_i sigma_i],  "
       "sigma_i' = sign(e_i)|e_i|^(1/p_i)\n\n"
       "and its output is the reference of loop i+1; the last loop drives the (saturated) actuator. "
       "The observer eq. (16) estimates eta_i with the first-order lag 1/lambda_i.\n\n"
       "Parameters\n----------\nn_loops : int, optional\n    1, 2 or 3; by default the length of any "
       "list-valued gain, else 2. A scalar per-loop gain applies to every loop.\n" +
       params_doc<fc::CascadeParams<double, 2>>() + "\nExamples\n--------\n>>> c = Cascade(delta1=[25, 10], "
       "delta2=[2.3, 1], u_min=-10, u_max=10)\n>>> c.reset([0.0, 0.0], 0.0)\n>>> u = c.step([0.01, 0.0], 0.0, dt=1e-3)\n")
          .c_str());
  cas.def(py::init([](py::object n_loops, const py::kwargs& kw) { return cascade_from_kwargs(n_loops, kw); }),
          py::arg("n_loops") = py::none())
      .def_property_readonly(
          "n_loops", [](const PyCascade& p) { return std::visit([](const auto& c) { return c.loops; }, p.c); },
          "Number of loops of the cascade.");
  def_controller_methods<PyCascade>(cas);
  def_param_names<PyCascade, fc::CascadeParams<double, 2>>(cas);

  // Null
  py::class_<PyNull> nul(m, "NullController",
                         "The controller that outputs u = 0 (control off), e.g. before a Switcher turns control on.\n\n"
                         "Parameters\n----------\nn : int, default 2\n    Number of measured states (1, 2 or 3), "
                         "to match the controller that takes over.");
  nul.def(py::init([](int n) {
            switch (n) {
              case 1: return PyNull{Null1()};
              case 2: return PyNull{Null2()};
              case 3: return PyNull{Null3()};
              default: throw py::value_error("n = " + std::to_string(n) + ": must be 1, 2 or 3");
            }
          }),
          py::arg("n") = 2);
  def_controller_methods<PyNull>(nul);

  bind_single<Twisting>(m, "Twisting",
                        "Twisting controller u = -r1 sign(e) - r2 sign(de/dt), e = y_0 - r, de/dt = y_1 - dr.\n\n"
                        "Memoryless second-order sliding mode; the chapter's baseline before IHOSMC (section 4.2).");
  bind_single<SuperTwisting>(m, "SuperTwisting",
                             "Super-twisting controller on s = de/dt + c e:  u = -k1 |s|^(1/2) sign(s) + v,  "
                             "v' = -k2 sign(s), with saturation and conditional-integration anti-windup.");
  bind_single<Pid>(m, "Pid",
                   "PID controller u = -(kp e + ki int(e) + kd de/dt), the derivative from the measured y_1 - dr, "
                   "with saturation and conditional-integration anti-windup.");

  // Switcher
  py::class_<PySwitcher> sw(
      m, "Switcher",
      ("Hands control from ``first`` to ``second`` at ``t_switch`` (the chapter switches on at t = 50, 15, 100).\n\n"
       "With ``bumpless`` the second controller's integral states are set at the switch so that u is "
       "continuous (possible when it has integral states: Cascade, Pid, SuperTwisting). In the continuous form "
       "stop the integrator at ``switch_time`` and call :meth:`on_switch`; the sampled form switches by itself.\n\n"
       "Parameters\n----------\nfirst, second : controller\n    Supported pairs: NullController(n) -> "
       "Cascade with n loops; Twisting, SuperTwisting or Pid -> 2-loop Cascade; NullController(2) -> Twisting, "
       "SuperTwisting or Pid.\n" +
       params_doc<fc::SwitcherParams<double>>())
          .c_str());
  sw.def(py::init([](const py::object& first, const py::object& second, const py::kwargs& kw) {
           const auto sp = params_from_kwargs<fc::SwitcherParams<double>>(kw);
           return make_switcher(static_cast<decltype(PySwitcher::c)*>(nullptr), first, second, sp);
         }),
         py::arg("first"), py::arg("second"))
      .def_property_readonly(
          "switch_time", [](const PySwitcher& p) { return std::visit([](const auto& s) { return s.switch_time(); }, p.c); },
          "The time the simulator must stop at and call on_switch() [s].")
      .def(
          "on_switch",
          [](const PySwitcher& p, double t, const py::object& xc, const py::object& y, double r, double dr) {
            return std::visit(
                [&](const auto& s) {
                  using S = std::decay_t<decltype(s)>;
                  typename S::CState x = to_vec<S::nc>(xc, "xc");
                  const bool ok = s.on_switch(t, x, to_vec<S::ny>(y, "y"), r, dr);
                  return py::make_tuple(ok, to_array<S::nc>(x));
                },
                p.c);
          },
          py::arg("t"), py::arg("xc"), py::arg("y"), py::arg("r"), py::arg("dr") = 0.0,
          "Continuous form, at t = switch_time: returns ``(bumpless, xc)`` with the second controller started.")
      .def_property_readonly(
          "switched", [](const PySwitcher& p) { return std::visit([](const auto& s) { return s.switched(); }, p.c); },
          "Sampled form: whether the second controller has taken over.")
      .def_property_readonly(
          "last_switch_bumpless",
          [](const PySwitcher& p) { return std::visit([](const auto& s) { return s.last_switch_bumpless(); }, p.c); },
          "Sampled form: whether the hand-over kept u continuous.");
  def_controller_methods<PySwitcher>(sw);
  def_param_names<PySwitcher, fc::SwitcherParams<double>>(sw);
}
