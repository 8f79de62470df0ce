// The C++ types behind the Python plant classes, shared by bind_plants.cpp (the classes) and
// bind_integrate.cpp (fc.integrate, which visits the concrete plant to integrate it in C++).
#pragma once

#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <variant>

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "frictionctl/friction.hpp"
#include "frictionctl/plants.hpp"
#include "vectorize.hpp"

namespace frictionctl::py_bind {

namespace py = pybind11;

/// A plant templated on its friction model, for every friction model bound in Python. The
/// Python class holds one of them; which one is chosen by the friction= argument.
template <template <typename, typename> class PlantT>
struct FrictionPlant {
  using Variant = std::variant<PlantT<double, LuGre<double>>, PlantT<double, Dahl<double>>,
                               PlantT<double, Coulomb<double>>, PlantT<double, Stribeck<double>>,
                               PlantT<double, StickSlip<double>>, PlantT<double, ElastoPlastic<double>>,
                               PlantT<double, MaxwellSlipN<double>>, PlantT<double, GmsN<double>>>;
  using Params = typename std::variant_alternative_t<0, Variant>::Params;
  Variant v;

  const Params& params() const {
    return std::visit([](const auto& p) -> const Params& { return p.params(); }, v);
  }
  template <typename F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), v);
  }
};

using PyMotor = FrictionPlant<InductionMotor>;
using PyMass = FrictionPlant<CoulombMass>;

/// The Jacobian of rhs(x, dx) by central differences, column k with the step 6e-6 (1 + |x_k|):
/// for right-hand sides made of opaque Python callables.
template <typename State, typename Jac, typename Rhs>
void central_jacobian(const Rhs& rhs, const State& x, Jac& J) {
  State xp = x, fp = x, fm = x;
  for (int k = 0; k < static_cast<int>(x.size()); ++k) {
    const double h = 6e-6 * (1.0 + std::abs(x(k)));
    xp(k) = x(k) + h;
    rhs(xp, fp);
    xp(k) = x(k) - h;
    rhs(xp, fm);
    xp(k) = x(k);
    J.col(k) = (fp - fm) / (2 * h);
  }
}

/// The chained form of eq. (7) with f and g written in Python; state size known at run time.
struct PyChained {
  static constexpr int nx = Eigen::Dynamic;
  using State = Eigen::VectorXd;
  int n = 0;
  int j = 0;
  py::object f;  // f(x, d) -> n drift terms
  py::object g;  // g(x) -> j chain gains
  Eigen::VectorXd x0;

  py::array_t<double> as_array(const State& x) const {
    py::array_t<double> a(n);
    std::copy(x.data(), x.data() + n, a.mutable_data());
    return a;
  }
  static Eigen::VectorXd call_vector(const py::object& fn, const py::tuple& args, int size, const char* what) {
    const py::object value = fn(*args);
    auto out = numeric_array(value, std::string("what ") + what + " returned");  // [None, 0] is no derivative
    if (!out || out.ndim() != 1 || out.shape(0) != size)
      throw py::value_error(std::string(what) + " must return a sequence of " + std::to_string(size) + " numbers");
    return Eigen::Map<const Eigen::VectorXd>(out.data(), size);
  }
  Eigen::VectorXd gains(const State& x) const { return call_vector(g, py::make_tuple(as_array(x)), j, "g(x)"); }

  void deriv(const State& x, double u, double d, State& dx) const {
    const py::array_t<double> xa = as_array(x);
    dx = call_vector(f, py::make_tuple(xa, d), n, "f(x, d)");
    const Eigen::VectorXd gx = call_vector(g, py::make_tuple(xa), j, "g(x)");
    for (int i = 0; i + 1 < j; ++i) dx(i) += gx(i) * x(i + 1);
    dx(j - 1) += gx(j - 1) * u;
  }
  /// Central differences: f and g are opaque Python callables.
  void jacobian(const State& x, double u, double d, Eigen::MatrixXd& J) const {
    J.resize(n, n);
    central_jacobian([&](const State& xx, State& dx) { deriv(xx, u, d, dx); }, x, J);
  }
  double friction_force(const State&, double, double) const { return 0.0; }
  State initial_state() const { return x0; }
  Eigen::VectorXd nominal_gains() const { return gains(x0); }
};

/// Calls fn(plant) with the concrete C++ plant behind a Python plant object; TypeError otherwise.
template <typename F>
decltype(auto) visit_plant(const py::handle& obj, F&& fn) {
  if (py::isinstance<PyMotor>(obj)) return obj.cast<const PyMotor&>().visit(std::forward<F>(fn));
  if (py::isinstance<PyMass>(obj)) return obj.cast<const PyMass&>().visit(std::forward<F>(fn));
  if (py::isinstance<Pendulum<double>>(obj)) return fn(obj.cast<const Pendulum<double>&>());
  if (py::isinstance<Maglev<double>>(obj)) return fn(obj.cast<const Maglev<double>&>());
  if (py::isinstance<PyChained>(obj)) return fn(obj.cast<const PyChained&>());
  throw py::type_error("expected a frictionctl plant (InductionMotor, CoulombMass, Pendulum, Maglev, ChainedPlant), got " +
                       std::string(py::str(py::type::of(obj).attr("__name__"))));
}

}  // namespace frictionctl::py_bind
