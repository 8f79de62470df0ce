// Python bindings for the plants layer: keyword constructors over the reflected parameters,
// a friction= argument taking the bound friction models, and numpy deriv/jacobian.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "params_binding.hpp"
#include "plant_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::def_param_properties;
using fc::py_bind::FrictionPlant;
using fc::py_bind::map_scalar;
using fc::py_bind::params_doc;
using fc::py_bind::params_from_kwargs;
using fc::py_bind::params_repr;
using fc::py_bind::PyChained;
using fc::py_bind::PyMass;
using fc::py_bind::PyMotor;
using fc::py_bind::visit_plant;

namespace {

template <typename Plant>
int state_size(const Plant& p) {
  if constexpr (Plant::nx == Eigen::Dynamic) {
    return p.n;
  } else {
    (void)p;
    return Plant::nx;
  }
}

template <typename Plant>
typename Plant::State to_state(const Plant& p, const py::object& x) {
  const int n = state_size(p);
  const auto a = fc::py_bind::numeric_array(x, "x");
  if (!a || a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error("x must be a 1-D array of " + std::to_string(n) + " states");
  typename Plant::State s(n);
  for (int i = 0; i < n; ++i) s(i) = a.data()[i];
  return s;
}

template <typename V>
py::array_t<double> to_array(const V& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_data()[i] = v(i);
  return a;
}

/// A Python subclass of a bound friction model that overrides its methods (force, dz, ...) would
/// be ignored by the compiled plant, which runs the library's own equations: refuse it by name.
void refuse_python_override(const py::object& obj) {
  const py::tuple mro = py::type::of(obj).attr("__mro__");
  py::object core;
  for (const auto& cls : mro) {
    if (py::str(cls.attr("__module__")).cast<std::string>() == "frictionctl._core") {
      core = py::reinterpret_borrow<py::object>(cls);
      break;
    }
  }
  if (!core || core.is(py::type::of(obj))) return;
  std::string over;
  for (const auto& cls : mro) {
    if (cls.is(core)) break;
    for (const auto& item : py::dict(cls.attr("__dict__"))) {
      const std::string k = py::str(item.first);
      if (k.rfind("__", 0) == 0 || !py::hasattr(core, k.c_str())) continue;
      over += (over.empty() ? "" : ", ") + k;
    }
  }
  if (over.empty()) return;
  const std::string sub = py::str(py::type::of(obj).attr("__name__")), base = py::str(core.attr("__name__"));
  throw py::type_error("friction: " + sub + " overrides " + base + "." + over + "; the compiled plant runs fc." + base +
                       "'s own equations and would ignore the override. Pass an fc." + base +
                       ", or add the model in C++ (docs/scenarios.md, 'Your own parts')");
}

/// friction=None -> the plant's default model; otherwise one of the bound friction classes.
template <template <typename, typename> class PlantT, typename Default>
FrictionPlant<PlantT> make_friction_plant(const py::object& fr, const typename FrictionPlant<PlantT>::Params& p) {
  if (fr.is_none()) return {PlantT<double, Default>(p, Default{})};
  refuse_python_override(fr);
  if (py::isinstance<fc::LuGre<double>>(fr)) return {PlantT<double, fc::LuGre<double>>(p, fr.cast<fc::LuGre<double>>())};
  if (py::isinstance<fc::Dahl<double>>(fr)) return {PlantT<double, fc::Dahl<double>>(p, fr.cast<fc::Dahl<double>>())};
  if (py::isinstance<fc::Coulomb<double>>(fr))
    return {PlantT<double, fc::Coulomb<double>>(p, fr.cast<fc::Coulomb<double>>())};
  if (py::isinstance<fc::Stribeck<double>>(fr))
    return {PlantT<double, fc::Stribeck<double>>(p, fr.cast<fc::Stribeck<double>>())};
  if (py::isinstance<fc::StickSlip<double>>(fr))
    return {PlantT<double, fc::StickSlip<double>>(p, fr.cast<fc::StickSlip<double>>())};
  if (py::isinstance<fc::ElastoPlastic<double>>(fr))
    return {PlantT<double, fc::ElastoPlastic<double>>(p, fr.cast<fc::ElastoPlastic<double>>())};
  if (py::isinstance<fc::MaxwellSlipN<double>>(fr))
    return {PlantT<double, fc::MaxwellSlipN<double>>(p, fr.cast<fc::MaxwellSlipN<double>>())};
  if (py::isinstance<fc::GmsN<double>>(fr)) return {PlantT<double, fc::GmsN<double>>(p, fr.cast<fc::GmsN<double>>())};
  throw py::type_error(
      "friction must be a frictionctl friction model (LuGre, Dahl, Coulomb, Stribeck, StickSlip, ElastoPlastic, "
      "MaxwellSlip, Gms), got " +
      std::string(py::str(py::type::of(fr).attr("__name__"))));
}

const char* kStateDoc =
    "x : array_like, shape (nx,)\n    Plant state (chained states first, then the friction model's internal states).\n"
    "u : float, default 0\n    Control input.\n"
    "d : float, default 0\n    Disturbance, where the chapter puts it (load torque, tau_l, tau_d).\n";

/// Methods every plant class shares; they dispatch on the concrete C++ plant.
template <typename Cls>
void def_plant_common(Cls& cls) {
  cls.def(
         "deriv",
         [](const py::object& self, const py::object& x, double u, double d) {
           return visit_plant(self, [&](const auto& p) -> py::object {
             auto s = to_state(p, x);
             auto dx = s;
             p.deriv(s, u, d, dx);
             return to_array(dx);
           });
         },
         py::arg("x"), py::arg("u") = 0.0, py::arg("d") = 0.0,
         (std::string("Right-hand side dx/dt of the plant ODE.\n\nParameters\n----------\n") + kStateDoc +
          "\nReturns\n-------\nndarray, shape (nx,)")
             .c_str())
      .def(
          "jacobian",
          [](const py::object& self, const py::object& x, double u, double d) {
            return visit_plant(self, [&](const auto& p) -> py::object {
              using P = std::decay_t<decltype(p)>;
              auto s = to_state(p, x);
              const int n = state_size(p);
              Eigen::Matrix<double, P::nx, P::nx> J(n, n);
              p.jacobian(s, u, d, J);
              py::array_t<double> out({n, n});
              for (int i = 0; i < n; ++i)
                for (int k = 0; k < n; ++k) out.mutable_at(i, k) = J(i, k);
              return std::move(out);
            });
          },
          py::arg("x"), py::arg("u") = 0.0, py::arg("d") = 0.0,
          (std::string("Jacobian d(dx/dt)/dx (analytic; central differences for ChainedPlant).\n\n"
                       "Parameters\n----------\n") +
           kStateDoc + "\nReturns\n-------\nndarray, shape (nx, nx)")
              .c_str())
      .def(
          "friction_force",
          [](const py::object& self, const py::object& x, double u, double d) {
            return visit_plant(self, [&](const auto& p) -> py::object {
              return py::float_(p.friction_force(to_state(p, x), u, d));
            });
          },
          py::arg("x"), py::arg("u") = 0.0, py::arg("d") = 0.0,
          (std::string("Friction force (or torque) opposing the motion at this state.\n\nParameters\n----------\n") +
           kStateDoc + "\nReturns\n-------\nfloat")
              .c_str())
      .def(
          "nominal_gains",
          [](const py::object& self) {
            return visit_plant(self, [](const auto& p) -> py::object { return to_array(p.nominal_gains()); });
          },
          "The g_i of eq. (7) at nominal parameters (x_i' = f_i + g_i x_{i+1}; the last multiplies u).\n\n"
          "Returns\n-------\nndarray, shape (n_chain,)")
      .def(
          "initial_state",
          [](const py::object& self) {
            return visit_plant(self, [](const auto& p) -> py::object { return to_array(p.initial_state()); });
          },
          "Initial state from the parameters (friction states start at zero).\n\nReturns\n-------\nndarray, shape (nx,)")
      .def_property_readonly(
          "nx",
          [](const py::object& self) {
            return visit_plant(self, [](const auto& p) -> py::object { return py::int_(state_size(p)); });
          },
          "Number of states (chained states plus friction states).")
      .def_property_readonly(
          "n_chain",
          [](const py::object& self) {
            return visit_plant(self, [](const auto& p) -> py::object {
              using P = std::decay_t<decltype(p)>;
              if constexpr (P::nx == Eigen::Dynamic) return py::int_(p.j);
              else return py::int_(P::n_chain);
            });
          },
          "Number of chained states x_1..x_j a controller measures (eq. 7's j).");
}

template <template <typename, typename> class PlantT, typename Default>
void bind_friction_plant(py::module_& m, const char* py_name, const char* cli_name, const std::string& summary,
                         const char* default_friction) {
  using W = FrictionPlant<PlantT>;
  using P = typename W::Params;
  const std::string doc = summary +
                          "\n\nParameters\n----------\n"
                          "friction : LuGre, Dahl, Coulomb, Stribeck, StickSlip, ElastoPlastic, MaxwellSlip or Gms, "
                          "optional\n"
                          "    Friction model acting on the velocity state; default " +
                          default_friction +
                          " with its default parameters. The state holds the\n"
                          "    friction model's states last: for MaxwellSlip and Gms room for all of their capacity\n"
                          "    (unused element states stay 0).\n" +
                          params_doc<P>();
  py::class_<W> cls(m, py_name, doc.c_str());
  cls.def(py::init([](const py::object& friction, const py::kwargs& kw) {
            return make_friction_plant<PlantT, Default>(friction, params_from_kwargs<P>(kw));
          }),
          py::arg("friction") = py::none())
      .def_property_readonly(
          "friction", [](const W& w) { return w.visit([](const auto& p) -> py::object { return py::cast(p.friction()); }); },
          "The friction model (a copy).")
      .def_property_readonly(
          "nz", [](const W& w) { return w.visit([](const auto& p) { return std::decay_t<decltype(p)>::nz; }); },
          "Number of friction states at the end of the state vector.")
      .def("__repr__", [py_name](const W& w) {
        std::string r = params_repr(py_name, w.params());
        const std::string fr = py::repr(w.visit([](const auto& p) -> py::object { return py::cast(p.friction()); }));
        r.insert(r.size() - 1, ", friction=" + fr);
        return r;
      });
  cls.attr("name") = cli_name;
  def_plant_common(cls);
  def_param_properties<P>(cls);
}

}  // namespace

void bind_plants(py::module_& m) {
  bind_friction_plant<fc::InductionMotor, fc::LuGre<double>>(
      m, "InductionMotor", "induction-motor",
      "Field-oriented induction motor with friction, eq. (21)-(23):\n\n"
      "    x1' = x2,  x2' = (K_T x3 - F - tau_l)/J,  x3' = a1 x2 + a2 x3 + b u\n\n"
      "State [angle, speed, current, friction states...]; d is the load torque tau_l.",
      "LuGre");
  bind_friction_plant<fc::CoulombMass, fc::Coulomb<double>>(
      m, "CoulombMass", "coulomb-mass",
      "Mass on a spring with dry friction, eq. (18)-(19) (dimensionless):\n\n"
      "    x1' = x2,  x2' = (-F - alpha x1 + tau_l + u)/m\n\n"
      "F is evaluated at the velocity x2, with f_applied = u + tau_l - alpha x1 for stiction; d is tau_l.",
      "Coulomb (with stiction)");

  {
    using P = fc::Pendulum<double>;
    py::class_<P> cls(m, "Pendulum",
                      ("Pendulum with viscous and Coulomb friction, eq. (20):\n\n"
                       "    x1' = x2,  x2' = -g sin(x1)/l - v_s x2/J - p_s sign(x2)/J + tau_d + u/J,  J = m l^2\n\n"
                       "d is tau_d (an angular acceleration, as printed).\n\nParameters\n----------\n" +
                       params_doc<P::Params>())
                          .c_str());
    cls.def(py::init([](const py::kwargs& kw) { return P(params_from_kwargs<P::Params>(kw)); }))
        .def_property_readonly("inertia", &P::inertia, "Moment of inertia J = m l^2 [kg m^2].")
        .def("__repr__", [](const P& p) { return params_repr("Pendulum", p.params()); });
    cls.attr("name") = P::name;
    def_plant_common(cls);
    def_param_properties<P::Params>(cls);
  }
  {
    using P = fc::Maglev<double>;
    py::class_<P> cls(m, "Maglev",
                      ("Magnet levitated over a superconductor with hysteresis, eq. (25)-(26):\n\n"
                       "    x1' = x2,  x2' = -delta x2 - x1 + x3 + tau_l + u,  x3' = -gamma (x3 - F(x1, x2))\n"
                       "    F = F0 exp(-x1) (1 - h(x2)),  h = mu1 (x2 >= eps), -mu2 (x2 <= -eps), linear between\n\n"
                       "d is tau_l. See docs/scenarios.md for the reading of the printed (26).\n\n"
                       "Parameters\n----------\n" +
                       params_doc<P::Params>())
                          .c_str());
    cls.def(py::init([](const py::kwargs& kw) { return P(params_from_kwargs<P::Params>(kw)); }))
        .def(
            "hysteresis",
            [](const P& p, const py::object& v) { return map_scalar(v, [&p](double x) { return p.hysteresis(x); }, "v"); },
            py::arg("v"),
            "Velocity-direction switch h(v) of eq. (26).\n\nParameters\n----------\nv : float or array_like\n"
            "    Velocity x2.\n\nReturns\n-------\nfloat or ndarray")
        .def(
            "levitation_force",
            [](const P& p, double x1, const py::object& x2) {
              return map_scalar(x2, [&p, x1](double v) { return p.levitation_force(x1, v); }, "x2");
            },
            py::arg("x1"), py::arg("x2"),
            "Target force F(x1, x2) = F0 exp(-x1) (1 - h(x2)).\n\nParameters\n----------\nx1 : float\n    Gap.\n"
            "x2 : float or array_like\n    Velocity.\n\nReturns\n-------\nfloat or ndarray")
        .def("__repr__", [](const P& p) { return params_repr("Maglev", p.params()); });
    cls.attr("name") = P::name;
    def_plant_common(cls);
    def_param_properties<P::Params>(cls);
  }
  {
    py::class_<PyChained> cls(
        m, "ChainedPlant",
        "A plant in the chained form of eq. (7), defined by Python callables:\n\n"
        "    x_i' = f_i(x) + g_i(x) x_{i+1}  (i < j),   x_j' = f_j(x) + g_j(x) u,   x_k' = f_k(x)  (k > j)\n\n"
        "Parameters\n----------\n"
        "f : callable\n    f(x, d) -> array of n drift terms (d is the disturbance).\n"
        "g : callable\n    g(x) -> array of j chain gains.\n"
        "n : int\n    Number of states.\n"
        "j : int, optional\n    Number of chained states (default n).\n"
        "x0 : array_like, optional\n    Initial state (default zeros).\n\n"
        "Examples\n--------\n"
        ">>> plant = fc.ChainedPlant(lambda x, d: [0.0, -0.4 * x[1] + d], lambda x: [1.0, 1.0], n=2)");
    cls.def(py::init([](py::object f, py::object g, int n, std::optional<int> j, const py::object& x0) {
              if (!PyCallable_Check(f.ptr())) throw py::type_error("f must be callable: f(x, d) -> n values");
              if (!PyCallable_Check(g.ptr())) throw py::type_error("g must be callable: g(x) -> j values");
              if (n < 1) throw py::value_error("n = " + std::to_string(n) + ": must be >= 1");
              const int jj = j.value_or(n);
              if (jj < 1 || jj > n) throw py::value_error("j = " + std::to_string(jj) + ": must be in [1, n] = [1, " + std::to_string(n) + "]");
              PyChained c;
              c.n = n;
              c.j = jj;
              c.f = std::move(f);
              c.g = std::move(g);
              c.x0 = Eigen::VectorXd::Zero(n);
              if (!x0.is_none()) c.x0 = to_state(c, x0);
              return c;
            }),
            py::arg("f"), py::arg("g"), py::arg("n"), py::arg("j") = py::none(), py::arg("x0") = py::none())
        .def_readonly("f", &PyChained::f, "Drift terms f(x, d).")
        .def_readonly("g", &PyChained::g, "Chain gains g(x).")
        .def("__repr__", [](const PyChained& c) {
          return "ChainedPlant(n=" + std::to_string(c.n) + ", j=" + std::to_string(c.j) +
                 ", x0=" + std::string(py::repr(to_array(c.x0))) + ")";
        });
    cls.attr("name") = "chained";
    def_plant_common(cls);
  }
}
