// Python bindings for the integrate layer: fc.integrate(plant, x0, t, u=..., d=..., method=...).
// The loop runs in C++ on the concrete plant type; only callable inputs call back into Python.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "frictionctl/integrate/cvode.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dop853_failure.hpp"
#include "frictionctl/integrate/dopri5.hpp"
#include "frictionctl/integrate/rodas4.hpp"
#include "frictionctl/io/params_io.hpp"
#include "plant_binding.hpp"
#include "vectorize.hpp"

namespace py = pybind11;
namespace fc = frictionctl;
using fc::py_bind::visit_plant;

namespace {

using Grid = std::vector<double>;

/// u or d: a number, an array aligned with t (linearly interpolated, held constant outside),
/// or a callable fn(t, x) -> float.
struct Signal {
  enum class Kind { constant, table, callable } kind = Kind::constant;
  double value = 0.0;
  const Grid* t = nullptr;
  std::vector<double> table;
  py::object fn;
  const char* name = "u";  // for error messages
  mutable std::size_t hint = 0;

  bool depends_on_state() const { return kind == Kind::callable; }

  template <typename State>
  double operator()(double tt, const State& x) const {
    switch (kind) {
      case Kind::constant:
        return value;
      case Kind::table:
        return interpolate(tt);
      case Kind::callable:
      default: {
        py::array_t<double> xa(static_cast<py::ssize_t>(x.size()));
        std::copy(x.data(), x.data() + x.size(), xa.mutable_data());
        const py::object out = fn(tt, xa);  // a Python exception propagates as it is
        // a float, int or numpy scalar; not None, a bool, a str or a sequence
        const bool boolean = py::isinstance<py::bool_>(out) || py::isinstance(out, py::module_::import("numpy").attr("bool_"));
        if (!out.is_none() && !boolean && !py::isinstance<py::str>(out) && !py::isinstance<py::list>(out) &&
            !py::isinstance<py::tuple>(out)) {
          const double v = PyFloat_AsDouble(out.ptr());
          if (!(v == -1.0 && PyErr_Occurred())) return v;
          const bool overflow = PyErr_ExceptionMatches(PyExc_OverflowError) != 0;
          PyErr_Clear();
          if (overflow) throw py::value_error(std::string(name) + "(t, x) returned a number too large for a float");
        }
        throw py::type_error(std::string(name) + "(t, x) must return a number, got " +
                             std::string(py::str(py::type::of(out).attr("__name__"))));
      }
    }
  }

  double interpolate(double tt) const {
    const Grid& g = *t;
    if (tt <= g.front()) return table.front();
    if (tt >= g.back()) return table.back();
    // solvers move forward with small back-steps: start from the last interval
    if (hint + 1 >= g.size() || g[hint] > tt || g[hint + 1] < tt)
      hint = static_cast<std::size_t>(std::upper_bound(g.begin(), g.end(), tt) - g.begin()) - 1;
    const double a = (tt - g[hint]) / (g[hint + 1] - g[hint]);
    return (1 - a) * table[hint] + a * table[hint + 1];
  }
};

Signal make_signal(const py::object& obj, const Grid& t, const char* name) {
  Signal s;
  s.t = &t;
  s.name = name;
  if (obj.is_none()) return s;
  if (PyCallable_Check(obj.ptr())) {
    s.kind = Signal::Kind::callable;
    s.fn = obj;
    return s;
  }
  const auto a = fc::py_bind::numeric_array(obj, name);  // u=True or u="1" is no input
  if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj)) {
    s.value = obj.cast<double>();
    if (!std::isfinite(s.value)) throw py::value_error(std::string(name) + " = " + fc::io::format_number(s.value) + ": must be finite");
    return s;
  }
  if (!a) throw py::type_error(std::string(name) + " must be a number, an array aligned with t, or a callable f(t, x)");
  if (a.ndim() == 0) {
    s.value = *a.data();
    return s;
  }
  if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != t.size())
    throw py::value_error(std::string(name) + " as an array must have the shape of t (" + std::to_string(t.size()) + ",)");
  s.kind = Signal::Kind::table;
  s.table.assign(a.data(), a.data() + a.shape(0));
  for (double v : s.table)
    if (!std::isfinite(v)) throw py::value_error(std::string(name) + " contains non-finite values");
  return s;
}

struct Request {
  Grid t;
  py::object x0;
  Signal u, d;
  std::string method;
  fc::CvodeOptions opt;
  std::string jacobian;
};

struct SignalRef {  // the system keeps references: Signals hold Python objects and a table
  const Signal* s;
  template <typename State>
  double operator()(double t, const State& x) const { return (*s)(t, x); }
};

/// RODAS's system: a PlantSystem's right-hand side and its Jacobian, the plant's analytic one or
/// (an input that reads x) forward differences of the whole right-hand side, counted in *rhs. The
/// differences start from f(t, x) of the last right-hand side when it was taken at the same point:
/// RODAS evaluates f at a step's start just before it asks for the Jacobian there.
template <typename Sys>
struct JacobianOf {
  using State = typename Sys::State;
  Sys* sys;
  bool analytic;
  long* rhs;
  double last_t = std::numeric_limits<double>::quiet_NaN();
  State last_x, last_f;  // the last call of operator(), at last_t

  JacobianOf(Sys* s, bool analytic_jacobian, long* rhs_count, const State& x0)
      : sys(s), analytic(analytic_jacobian), rhs(rhs_count), last_x(x0), last_f(x0) {}

  void operator()(double t, const State& x, State& dx) {
    (*sys)(t, x, dx);
    if (!analytic) {
      last_t = t;
      last_x = x;
      last_f = dx;
    }
  }
  template <typename Matrix>
  void jacobian(double t, const State& x, Matrix& J) {
    if (analytic) {
      sys->jacobian(t, x, J);
      return;
    }
    // Hairer's increment, sqrt(eps max(1e-5, |x_j|)), over the difference actually taken: small
    // states (LuGre's z is of order 1e-5) get a small one
    const double eps = std::numeric_limits<double>::epsilon();
    State f0(x), f1(x), xp(x);
    if (t == last_t && x == last_x) {
      f0 = last_f;
    } else {
      (*sys)(t, x, f0);
      ++*rhs;
    }
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      xp = x;
      xp(j) += std::sqrt(eps * std::max(1e-5, std::abs(x(j))));
      (*sys)(t, xp, f1);
      J.col(j) = (f1 - f0) / (xp(j) - x(j));
    }
    *rhs += x.size();
  }
};

/// Ctrl-C between output times: a run on C++-only inputs calls no Python code that would see it.
void check_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

/// CVODE root function of a friction model's element modes (GMS), on a PlantSystem's plant.
template <typename Ode>
int mode_roots(double /*t*/, const double* x, double* g, void* user) {
  const auto& plant = static_cast<Ode*>(user)->system().plant;
  using Plant = std::decay_t<decltype(plant)>;
  const Eigen::Map<const typename Plant::State> xs(x);
  fc::friction_mode_roots(plant, xs, g);
  return 0;
}

template <typename Plant>
py::tuple run(const Plant& plant, const Request& r) {
  using State = typename Plant::State;
  int n = Plant::nx;
  if constexpr (Plant::nx == Eigen::Dynamic) n = plant.n;
  State x0 = plant.initial_state();
  if (!r.x0.is_none()) {
    const auto a = fc::py_bind::numeric_array(r.x0, "x0");
    if (!a || a.ndim() != 1 || a.shape(0) != n)
      throw py::value_error("x0 must be a 1-D array of " + std::to_string(n) + " states (the plant's nx)");
    for (int i = 0; i < n; ++i) x0(i) = a.data()[i];
  }
  const std::size_t nt = r.t.size();
  py::array_t<double> X({static_cast<py::ssize_t>(nt), static_cast<py::ssize_t>(n)});
  auto put = [&](std::size_t k, const State& x) {
    for (int i = 0; i < n; ++i) X.mutable_at(static_cast<py::ssize_t>(k), i) = x(i);
  };
  // Element modes of the friction model (GMS): settled at the start, at CVODE's roots and after
  // every RK4 step.
  constexpr bool modes = fc::has_friction_modes<Plant>::value;
  long mode_switches = 0;
  if constexpr (modes)
    if (fc::settle_friction_modes(plant, x0)) ++mode_switches;
  put(0, x0);
  py::dict stats;
  auto sys = fc::make_plant_system(plant, SignalRef{&r.u}, SignalRef{&r.d});
  // A ChainedPlant's own Jacobian is central differences of its Python f and g: 2 n right-hand
  // sides each, counted, and named as what it is.
  constexpr bool central = std::is_same_v<Plant, fc::py_bind::PyChained>;
  if (central && r.jacobian == "analytic")
    throw py::value_error("jacobian = 'analytic': a ChainedPlant has no analytic Jacobian (f and g are Python "
                          "callables); use 'auto' (central differences of f and g) or 'dq'");
  const char* plant_jacobian = central ? "central-difference" : "analytic";

  if (r.method == "cvode") {
    const bool analytic =
        r.jacobian == "analytic" || (r.jacobian == "auto" && !r.u.depends_on_state() && !r.d.depends_on_state());
    if (!r.opt.atol_vec.empty() && static_cast<int>(r.opt.atol_vec.size()) != n)
      throw py::value_error("atol has " + std::to_string(r.opt.atol_vec.size()) + " components: the plant has " +
                            std::to_string(n) + " states");
    using Ode = fc::CvodeOde<decltype(sys)>;
    Ode ode(sys, r.t.front(), x0, r.opt, analytic);
    if (nt > 1) ode.solver().set_stop_time(r.t.back());
    if constexpr (modes) {
      static const std::vector<int> falling(static_cast<std::size_t>(fc::friction_mode_root_count<Plant>()), -1);
      ode.solver().set_roots(fc::friction_mode_root_count<Plant>(), &mode_roots<Ode>, falling.data());
    }
    for (std::size_t k = 1; k < nt; ++k) {
      while (ode.advance(r.t[k]) == fc::CvodeStatus::root) {
        if constexpr (modes) {
          State xr = ode.state();
          if (fc::settle_friction_modes(plant, xr)) {
            ++mode_switches;
            ode.reinit(ode.t(), xr);
            ode.solver().set_stop_time(r.t.back());
          }
        }
      }
      put(k, ode.state());
      check_signals();
    }
    const fc::CvodeStats s = ode.stats();
    stats["method"] = r.opt.method == fc::CvodeMethod::bdf ? "cvode-bdf" : "cvode-adams";
    stats["jacobian"] = analytic ? plant_jacobian : "difference-quotient";
    stats["steps"] = s.steps;
    stats["rhs_evals"] = s.rhs_evals;
    stats["lin_rhs_evals"] = s.lin_rhs_evals;
    const long jac_rhs = central && analytic ? 2L * n * s.jac_evals : 0L;
    if (central && analytic) stats["jac_rhs_evals"] = jac_rhs;
    stats["total_rhs_evals"] = s.total_rhs_evals() + jac_rhs;
    stats["jac_evals"] = s.jac_evals;
    stats["lin_setups"] = s.lin_setups;
    stats["err_test_fails"] = s.err_test_fails;
    stats["nonlin_iters"] = s.nonlin_iters;
    stats["nonlin_conv_fails"] = s.nonlin_conv_fails;
    stats["last_step"] = s.last_step;
    stats["last_order"] = s.last_order;
  } else if (r.method == "dop853" || r.method == "dopri5" || r.method == "rodas4") {
    // Adaptive one-step methods (DOP853, DOPRI5 or RODAS), never past t[-1]; outputs from the dense output.
    // GMS's element modes are settled after every step, once the outputs it covers are written.
    State atol(x0);
    if (!r.opt.atol_vec.empty()) {
      if (static_cast<int>(r.opt.atol_vec.size()) != n)
        throw py::value_error("atol has " + std::to_string(r.opt.atol_vec.size()) + " components: the plant has " +
                              std::to_string(n) + " states");
      for (int i = 0; i < n; ++i) atol(i) = r.opt.atol_vec[static_cast<std::size_t>(i)];
    } else {
      atol.setConstant(r.opt.atol);
    }
    // What the three share, from the request; each method's options extend it.
    fc::OneStepOptions<double> o;
    o.rtol = r.opt.rtol;
    o.max_step = r.opt.max_step;  // inf: unbounded
    o.max_steps = r.opt.max_steps;
    if (r.opt.init_step) {
      o.guess_first_step = false;
      o.first_step = *r.opt.init_step;
    }
    auto f = [&sys](double tt, const State& xs, State& dx) { sys(tt, xs, dx); };
    auto run = [&](auto& ode) {
      State x = x0;
      auto settle = [&] {
        if constexpr (modes) {
          State xr = ode.state();
          if (fc::settle_friction_modes(plant, xr)) {
            ++mode_switches;
            ode.reinit(ode.t(), xr);
          }
        }
      };
      for (std::size_t k = 1; k < nt; ++k) {
        ode.reset_work();
        while (ode.t() < r.t[k]) {
          const fc::Dop853Status st = ode.step(r.t.back());
          if (st != fc::Dop853Status::ok) {
            throw fc::CvodeError(fc::dop853_failure(st, ode, r.t[k], r.opt.max_steps, "method='cvode'"), ode.t(), 0,
                                 r.method == "dop853"   ? "DOP853_FAILED"
                                 : r.method == "dopri5" ? "DOPRI5_FAILED"
                                                        : "RODAS4_FAILED");
          }
          if (ode.t() < r.t[k]) settle();
        }
        ode.interpolate(r.t[k], x);
        put(k, x);
        settle();
        check_signals();
      }
      const fc::Dop853Stats& s = ode.stats();
      stats["method"] = r.method;
      stats["steps"] = s.steps;
      stats["accepted"] = s.accepted;
      stats["rejected"] = s.rejected;
      stats["rhs_evals"] = s.rhs_evals;
      stats["total_rhs_evals"] = s.rhs_evals;
    };
    auto options = [&o](auto with) {
      static_cast<fc::OneStepOptions<double>&>(with) = o;
      return with;
    };
    if (r.method == "dop853") {
      fc::Dop853<decltype(f), State> ode(f, r.t.front(), x0, atol, options(fc::Dop853Options<double>{}));
      run(ode);
    } else if (r.method == "rodas4") {
      // The plant's Jacobian as for CVODE ('auto': analytic unless an input is a callable that may
      // read x), else forward differences of the whole right-hand side.
      const bool analytic =
          r.jacobian == "analytic" || (r.jacobian == "auto" && !r.u.depends_on_state() && !r.d.depends_on_state());
      long jac_rhs = 0;
      JacobianOf<decltype(sys)> js(&sys, analytic, &jac_rhs, x0);
      fc::Rodas4Options<double> o4 = options(fc::Rodas4Options<double>{});
      o4.keep_step_on_reinit = o.guess_first_step;  // a given init_step is the first step after a restart too
      fc::Rodas4<decltype(js), State> ode(js, r.t.front(), x0, atol, o4);
      run(ode);
      if (central && analytic) jac_rhs = 2L * n * ode.stats().jac_evals;
      stats["jacobian"] = analytic ? plant_jacobian : "difference-quotient";
      stats["jac_evals"] = ode.stats().jac_evals;
      stats["decompositions"] = ode.stats().decompositions;
      stats["jac_rhs_evals"] = jac_rhs;
      stats["total_rhs_evals"] = ode.stats().rhs_evals + jac_rhs;
    } else {
      fc::Dopri5<decltype(f), State> ode(f, r.t.front(), x0, atol, options(fc::Dopri5Options<double>{}));
      run(ode);
    }
  } else {  // rk4: each output interval split into equal steps no longer than max_step
    State x = x0;
    long steps = 0;
    // The first non-finite derivative from a finite state, kept to tell an input u or d that
    // returned NaN from a state that grew without bound over too long a step.
    double nan_t = 0.0;
    bool nan_seen = false;
    State nan_x = x0;
    auto f = [&sys, &nan_t, &nan_seen, &nan_x](double tt, const State& xs, State& dx) {
      sys(tt, xs, dx);
      if (!nan_seen && xs.allFinite() && !dx.allFinite()) {
        nan_seen = true;
        nan_t = tt;
        nan_x = xs;
      }
    };
    for (std::size_t k = 1; k < nt; ++k) {
      const double dt = r.t[k] - r.t[k - 1];
      const long m = std::isfinite(r.opt.max_step) ? std::max(1L, static_cast<long>(std::ceil(dt / r.opt.max_step - 1e-9))) : 1L;
      if constexpr (modes) {
        const double h = dt / static_cast<double>(m);
        for (long i = 0; i < m; ++i) {
          fc::rk4_integrate(f, r.t[k - 1] + i * h, i + 1 == m ? r.t[k] : r.t[k - 1] + (i + 1) * h, x, 1);
          if (fc::settle_friction_modes(plant, x)) ++mode_switches;
        }
      } else {
        fc::rk4_integrate(f, r.t[k - 1], r.t[k], x, static_cast<int>(m));
      }
      steps += m;
      if (!x.allFinite() && nan_seen) {
        for (const auto& [sig, name] : {std::pair<const Signal*, const char*>{&r.u, "u"}, {&r.d, "d"}}) {
          const double v = (*sig)(nan_t, nan_x);
          if (std::isnan(v))  // inf: more likely a state grown large over too long a step (below)
            throw fc::CvodeError(std::string(name) + " returned " + fc::io::format_number(v) + " at t=" +
                                     fc::io::format_number(nan_t) + ", at a finite state; RK4 stopped",
                                 nan_t, 0, "RK4_NONFINITE");
        }
      }
      if (!x.allFinite())
        throw fc::CvodeError("RK4 state became non-finite between t=" + fc::io::format_number(r.t[k - 1]) +
                                 " and t=" + fc::io::format_number(r.t[k]) + " (step " +
                                 fc::io::format_number(dt / static_cast<double>(m)) +
                                 " too long for this system? lower max_step or use method='cvode')",
                             r.t[k - 1], 0, "RK4_NONFINITE");
      put(k, x);
      check_signals();
    }
    stats["method"] = "rk4";
    stats["steps"] = steps;
    stats["rhs_evals"] = 4 * steps;
    stats["total_rhs_evals"] = 4 * steps;
  }
  if (modes) stats["friction_mode_switches"] = mode_switches;
  return py::make_tuple(py::array_t<double>(static_cast<py::ssize_t>(nt), r.t.data()), X, stats);
}

}  // namespace

void bind_integrate(py::module_& m) {
  auto exc = py::register_exception<fc::CvodeError>(m, "IntegrationError", PyExc_RuntimeError);
  exc.doc() = "An integration failed; the message names the time, the solver flag and what it means.";

  m.def(
      "integrate",
      [](const py::object& plant, const py::object& x0, const py::object& t, const py::object& u, const py::object& d,
         const std::string& method, const py::object& rtol, const py::object& atol, const py::object& max_step,
         const py::object& max_steps, const py::object& lmm, const py::object& jacobian, const py::object& init_step,
         const py::object& kernels, const py::object& jac_eval_frequency) {
        Request r;
        const auto ta = fc::py_bind::numeric_array(t, "t");
        if (!ta || ta.ndim() != 1 || ta.shape(0) < 1) throw py::value_error("t must be a 1-D array of output times");
        r.t.assign(ta.data(), ta.data() + ta.shape(0));
        for (std::size_t k = 0; k < r.t.size(); ++k) {
          if (!std::isfinite(r.t[k])) throw py::value_error("t contains non-finite values");
          if (k > 0 && !(r.t[k] > r.t[k - 1])) throw py::value_error("t must be strictly increasing");
        }
        if (method != "cvode" && method != "rk4" && method != "dop853" && method != "dopri5" && method != "rodas4")
          throw py::value_error("method = '" + method + "': must be 'cvode', 'dop853', 'dopri5', 'rodas4' or 'rk4'");
        const bool adaptive = method != "rk4";
        // An option the method does not use is refused, never ignored; None takes the method's default.
        auto refuse_unless = [&method](const py::object& v, bool used, const char* name, const char* users) {
          if (!v.is_none() && !used)
            throw py::value_error(std::string(name) + " applies to method = " + users + " only, not method = '" +
                                  method + "'; drop it");
        };
        refuse_unless(rtol, adaptive, "rtol", "'cvode', 'dop853', 'dopri5' or 'rodas4' (rk4 has no tolerances)");
        refuse_unless(atol, adaptive, "atol", "'cvode', 'dop853', 'dopri5' or 'rodas4' (rk4 has no tolerances)");
        refuse_unless(max_steps, adaptive, "max_steps", "'cvode', 'dop853', 'dopri5' or 'rodas4'");
        refuse_unless(init_step, adaptive, "init_step", "'cvode', 'dop853', 'dopri5' or 'rodas4'");
        refuse_unless(lmm, method == "cvode", "lmm", "'cvode'");
        refuse_unless(jacobian, method == "cvode" || method == "rodas4", "jacobian", "'cvode' or 'rodas4'");
        refuse_unless(kernels, method == "cvode", "kernels", "'cvode'");
        refuse_unless(jac_eval_frequency, method == "cvode", "jac_eval_frequency", "'cvode'");
        auto number = [](const py::object& v, const char* name) {
          if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v) ||
                                                 py::hasattr(v, "__float__")))
            throw py::type_error(std::string(name) + ": expected a number or None, got " +
                                 std::string(py::str(py::type::of(v).attr("__name__"))));
          return v.cast<double>();
        };
        auto integer = [](const py::object& v, const char* name) {
          if (py::isinstance<py::bool_>(v) || !py::hasattr(v, "__index__"))
            throw py::type_error(std::string(name) + ": expected an integer or None, got " +
                                 std::string(py::str(py::type::of(v).attr("__name__"))));
          return v.cast<long>();
        };
        auto text = [](const py::object& v, const char* name, const char* fallback) {
          if (v.is_none()) return std::string(fallback);
          if (!py::isinstance<py::str>(v))
            throw py::type_error(std::string(name) + ": expected a string or None, got " +
                                 std::string(py::str(py::type::of(v).attr("__name__"))));
          return v.cast<std::string>();
        };
        const std::string lmm_s = text(lmm, "lmm", "bdf"), jac_s = text(jacobian, "jacobian", "auto"),
                          kernels_s = text(kernels, "kernels", "eigen");
        if (lmm_s != "bdf" && lmm_s != "adams") throw py::value_error("lmm = '" + lmm_s + "': must be 'bdf' or 'adams'");
        if (jac_s != "auto" && jac_s != "analytic" && jac_s != "dq")
          throw py::value_error("jacobian = '" + jac_s + "': must be 'auto', 'analytic' or 'dq'");
        if (kernels_s != "eigen" && kernels_s != "sundials")
          throw py::value_error("kernels = '" + kernels_s + "': must be 'eigen' or 'sundials'");
        r.opt.max_step = std::numeric_limits<double>::infinity();  // unbounded, as every method reads it
        if (!max_step.is_none()) {
          const double h = number(max_step, "max_step");
          if (!(h > 0.0))
            throw py::value_error("max_step = " + fc::io::format_number(h) + ": must be a number > 0 (None or inf: " +
                                  (adaptive ? "unbounded)" : "one RK4 step per output interval)"));
          r.opt.max_step = h;
        }
        if (!init_step.is_none()) {
          const double h = number(init_step, "init_step");
          if (!(std::isfinite(h) && h > 0.0))
            throw py::value_error("init_step = " + fc::io::format_number(h) +
                                  ": must be a finite number > 0 (None: the solver estimates it)");
          r.opt.init_step = h;
        }
        if (!max_steps.is_none()) {
          const long m = integer(max_steps, "max_steps");
          if (m < 1) throw py::value_error("max_steps = " + std::to_string(m) + ": must be >= 1");
          r.opt.max_steps = m;
        }
        if (!jac_eval_frequency.is_none()) {
          const long m = integer(jac_eval_frequency, "jac_eval_frequency");
          if (m < 1) throw py::value_error("jac_eval_frequency = " + std::to_string(m) + ": must be >= 1");
          r.opt.jac_eval_frequency = m;
        }
        r.x0 = x0;
        r.u = make_signal(u, r.t, "u");
        r.d = make_signal(d, r.t, "d");
        r.method = method;
        r.jacobian = jac_s;
        if (!rtol.is_none()) r.opt.rtol = number(rtol, "rtol");
        if (!(std::isfinite(r.opt.rtol) && r.opt.rtol >= 0.0 && r.opt.rtol < 1.0))
          throw py::value_error("rtol = " + fc::io::format_number(r.opt.rtol) + ": must be in [0, 1)");
        r.opt.method = lmm_s == "bdf" ? fc::CvodeMethod::bdf : fc::CvodeMethod::adams;
        r.opt.kernels = kernels_s == "eigen" ? fc::CvodeKernels::eigen : fc::CvodeKernels::sundials;
        if (atol.is_none()) {
        } else if (const auto aa = fc::py_bind::numeric_array(atol, "atol");  // atol=True is no tolerance
                   py::isinstance<py::float_>(atol) || py::isinstance<py::int_>(atol)) {
          r.opt.atol = atol.cast<double>();
        } else {
          if (!aa || aa.ndim() != 1 || aa.shape(0) == 0)
            throw py::value_error("atol must be a number or a 1-D array (one per state)");
          r.opt.atol_vec.assign(aa.data(), aa.data() + aa.shape(0));
        }
        // atol = 0 would divide a state's error by 0 wherever the state is 0 (at the start, often)
        if (!atol.is_none() && r.opt.atol_vec.empty() && !(std::isfinite(r.opt.atol) && r.opt.atol > 0.0))
          throw py::value_error("atol = " + fc::io::format_number(r.opt.atol) +
                                ": must be a finite number > 0 (or an array of them, one per state)");
        for (std::size_t i = 0; i < r.opt.atol_vec.size(); ++i)
          if (!(std::isfinite(r.opt.atol_vec[i]) && r.opt.atol_vec[i] > 0.0))
            throw py::value_error("atol[" + std::to_string(i) + "] = " + fc::io::format_number(r.opt.atol_vec[i]) +
                                  ": must be a finite number > 0");
        // RK4 takes ceil(interval / max_step) steps in each output interval: bound their total as
        // fc.run bounds dt, so that a tiny max_step is refused instead of running for days.
        if (method == "rk4" && std::isfinite(r.opt.max_step)) {
          double total = 0.0;
          double most = 0.0;  // the steps of one output interval are counted in an int
          for (std::size_t k = 1; k < r.t.size(); ++k) {
            const double m = std::ceil((r.t[k] - r.t[k - 1]) / r.opt.max_step - 1e-9);
            total += m;
            most = std::max(most, m);
          }
          if (total > 1e10)
            throw py::value_error("max_step = " + fc::io::format_number(r.opt.max_step) + ": " +
                                  fc::io::format_number(total) + " RK4 steps over t; must be >= (t[-1] - t[0]) / 1e10 "
                                  "(at most 1e10 steps)");
          if (most > 2147483647.0)
            throw py::value_error("max_step = " + fc::io::format_number(r.opt.max_step) + ": " +
                                  fc::io::format_number(most) + " RK4 steps in one interval of t; at most 2^31 - 1 "
                                  "(raise max_step, or give t more points)");
        }
        // What the run used, beside its statistics.
        py::dict used;
        used["method"] = method;
        if (adaptive) {
          used["rtol"] = r.opt.rtol;
          if (r.opt.atol_vec.empty())
            used["atol"] = r.opt.atol;
          else
            used["atol"] = py::cast(r.opt.atol_vec);
          used["max_steps"] = r.opt.max_steps;
          used["init_step"] = r.opt.init_step ? py::object(py::float_(*r.opt.init_step)) : py::object(py::none());
        }
        used["max_step"] = std::isfinite(r.opt.max_step) ? py::object(py::float_(r.opt.max_step)) : py::object(py::none());
        if (method == "cvode") {
          used["lmm"] = lmm_s;
          used["jacobian"] = jac_s;
          used["kernels"] = kernels_s;
          used["jac_eval_frequency"] = r.opt.jac_eval_frequency;
        }
        if (method == "rodas4") used["jacobian"] = jac_s;
        py::tuple out = visit_plant(plant, [&r](const auto& p) -> py::object { return run(p, r); });
        out[2].cast<py::dict>()["settings"] = used;
        return out;
      },
      py::arg("plant"), py::arg("x0").none(true), py::arg("t"), py::arg("u") = 0.0, py::arg("d") = 0.0,
      py::arg("method") = "cvode", py::arg("rtol") = py::none(), py::arg("atol") = py::none(),
      py::arg("max_step") = py::none(), py::arg("max_steps") = py::none(), py::arg("lmm") = py::none(),
      py::arg("jacobian") = py::none(), py::arg("init_step") = py::none(), py::arg("kernels") = py::none(),
      py::arg("jac_eval_frequency") = py::none(),
      R"doc(Integrate a plant's open-loop ODE x' = deriv(x, u, d) over the output times t.

Parameters
----------
plant : InductionMotor, CoulombMass, Pendulum, Maglev or ChainedPlant
    The plant.
x0 : array_like, shape (nx,) or None
    Initial state; None takes plant.initial_state().
t : array_like, shape (nt,)
    Strictly increasing output times; t[0] is the start time.
u, d : float, array_like of shape (nt,), or callable, default 0
    Input and disturbance: a constant, samples aligned with t (linearly interpolated), or a
    callable f(t, x) -> float (called from the solver, so slower).
method : {'cvode', 'dop853', 'dopri5', 'rodas4', 'rk4'}, default 'cvode'
    CVODE (variable step, BDF or Adams with dense Newton), DOP853 or DOPRI5 (adaptive explicit
    order 8 or 5 with dense output, for non-stiff plants; a stiff one stops with "became stiff"),
    RODAS (the Rosenbrock method of order 4, L-stable, for stiff plants; one LU a step, no Newton
    iteration) or classical fixed-step RK4.
rtol : float or None, default None (1e-6)
    The adaptive methods' relative tolerance, in [0, 1). Refused with 'rk4'.
atol : float, array_like of shape (nx,) or None, default None (1e-9)
    The adaptive methods' absolute tolerance, a number > 0 or one per state. Refused with 'rk4'.
max_step : float or None, default None
    CVODE, DOP853, DOPRI5, RODAS: largest step (None or inf: unbounded). RK4: each output interval is
    split into equal steps no longer than max_step (None or inf: one step per interval). A number > 0.
max_steps : int or None, default None (100000)
    CVODE, DOP853, DOPRI5, RODAS: internal steps allowed between two output times (>= 1). Refused with 'rk4'.
lmm : {'bdf', 'adams'} or None, default None ('bdf')
    CVODE's linear multistep method. CVODE only.
jacobian : {'auto', 'analytic', 'dq'} or None, default None ('auto')
    The plant's analytic Jacobian, or difference quotients (CVODE's own; for RODAS forward
    differences of the right-hand side). 'auto' uses the analytic one unless u or d is a callable
    (which may depend on x). A ChainedPlant has none: 'auto' takes its central differences of f
    and g (stats jacobian 'central-difference', 2 nx calls each in jac_rhs_evals), 'analytic' is
    refused. CVODE and RODAS only. 'analytic' with a callable that reads x leaves
    du/dx out of J: CVODE's Newton iteration then only converges more slowly, but RODAS builds J
    into its steps and its error estimate, and loses accuracy without a sign; keep 'auto' there.
init_step : float or None, default None
    The first step (also after a restart of a friction model's modes), > 0; None lets the solver
    estimate it (CVODE's own estimate, Hairer's for DOP853, DOPRI5 and RODAS). Refused with 'rk4'.
kernels : {'eigen', 'sundials'} or None, default None ('eigen')
    CVODE's vector arithmetic and dense LU: Eigen code compiled with frictionctl, or the linked
    SUNDIALS library's own (same equations; differs by rounding, slower with Debian's build).
    CVODE only.
jac_eval_frequency : int or None, default None (10)
    CVODE: the most steps a Jacobian is reused for (CVODE's default is 51). It is re-evaluated
    only when the Newton matrix is set up (at most 20 steps apart, or after a failure). CVODE only.

An option the chosen method does not use is refused with a ValueError naming it, not ignored.

Returns
-------
t : ndarray, shape (nt,)
x : ndarray, shape (nt, nx)
    States at the output times.
stats : dict
    Solver statistics: steps, rhs_evals, lin_rhs_evals (RHS calls for difference-quotient
    Jacobians), total_rhs_evals, jac_evals, lin_setups, err_test_fails, nonlin_iters,
    nonlin_conv_fails, last_step, last_order, method, jacobian, and for a ChainedPlant
    jac_rhs_evals (DOP853, DOPRI5: method, steps, accepted, rejected, rhs_evals, total_rhs_evals;
    RODAS adds jac_evals, decompositions, jacobian and jac_rhs_evals, the calls of its difference
    or central-difference Jacobian, with total_rhs_evals = rhs_evals + jac_rhs_evals); with a Gms friction model also friction_mode_switches (its element modes
    switch at CVODE's roots, or after every step of the other methods);
    and settings: the options the run used (None where the solver chose: max_step unbounded,
    init_step estimated).

Raises
------
IntegrationError
    The solver failed; the message names the time, the solver's status (CVODE's flag) and what it
    means.
ValueError
    Bad arguments (the message names the option).
)doc");
}
