// SUNDIALS CVODE behind one RAII class, for the stiff plants (LuGre's bristles, eq. 22).
//
// Not part of the embedded core: defined in src/cvode.cpp (target frictionctl::sim), it allocates
// and throws. The compiled class is type-erased (C function pointers with a void* user pointer);
// CvodeOde<System> below adapts a C++ functor on fixed-size Eigen states, and PlantSystem turns a
// plant plus input and disturbance signals into such a functor.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace frictionctl {

/// A CVODE failure: what() is one line naming the time, the CVODE flag and what it means.
class CvodeError : public std::runtime_error {
 public:
  CvodeError(const std::string& msg, double t, int flag, std::string flag_name)
      : std::runtime_error(msg), t_(t), flag_(flag), flag_name_(std::move(flag_name)) {}
  double t() const noexcept { return t_; }                       ///< time the solver had reached
  int flag() const noexcept { return flag_; }                    ///< CVODE return code (negative)
  const std::string& flag_name() const noexcept { return flag_name_; }  ///< e.g. "CV_TOO_MUCH_WORK"

 private:
  double t_;
  int flag_;
  std::string flag_name_;
};

enum class CvodeMethod { bdf, adams };

/// Who does CVODE's vector arithmetic and dense linear algebra. `eigen` (the default): Eigen
/// expressions and Eigen::PartialPivLU, compiled with frictionctl's flags and specialised for up to
/// 16 states. `sundials`: SUNDIALS' own serial vector and dense solver, as linked (the Debian
/// build is unoptimised: 2.4 to 3.3 times slower on the scenarios here). Both solve the same equations; results
/// differ only by rounding. See docs/integrators.md.
enum class CvodeKernels { eigen, sundials };

/// Solver settings. Bad values are rejected by the Cvode constructor (std::invalid_argument
/// naming the option), never silently replaced by CVODE's defaults.
struct CvodeOptions {
  CvodeMethod method = CvodeMethod::bdf;  ///< BDF + dense Newton (stiff) or Adams + dense Newton
  double rtol = 1e-6;                     ///< relative tolerance, >= 0
  double atol = 1e-9;                     ///< scalar absolute tolerance, >= 0 (used if atol_vec empty)
  std::vector<double> atol_vec;           ///< per-component absolute tolerances (size n), optional
  double max_step = std::numeric_limits<double>::infinity();  ///< largest step, > 0; inf: unbounded
  long max_steps = 100000;                ///< internal steps allowed per advance()/step() call, >= 1
  std::optional<double> init_step;        ///< first step, > 0; unset: CVODE estimates it
  std::optional<int> max_order;           ///< in [1, 5] for BDF, [1, 12] for Adams; unset: the method's maximum
  bool nan_recoverable = true;            ///< non-finite RHS: let CVODE retry with a smaller step
  /// Largest number of steps a Jacobian is reused for, >= 1 (CVodeSetJacEvalFrequency; CVODE's
  /// default is 51). CVODE only re-evaluates it when it sets up the linear solver (at most 20
  /// steps apart, or after a failure), so this is an upper bound. Friction laws change the
  /// Jacobian by orders of magnitude within a velocity reversal; 10 cut the motor's steps by 17 %
  /// with the other scenarios unchanged (docs/benchmarks.md).
  long jac_eval_frequency = 10;
  CvodeKernels kernels = CvodeKernels::eigen;  ///< vector / dense LU implementation
};

/// Counters since construction (reinit() does not reset them; CVODE's own counters are summed).
struct CvodeStats {
  long steps = 0;              ///< internal steps taken
  long rhs_evals = 0;          ///< RHS calls by the integrator (Newton iterations included)
  long lin_rhs_evals = 0;      ///< RHS calls made for difference-quotient Jacobians
  long jac_evals = 0;          ///< Jacobian evaluations (user or difference quotient)
  long lin_setups = 0;         ///< linear solver setups (Newton matrix factorisations)
  long err_test_fails = 0;     ///< local error test failures
  long nonlin_iters = 0;       ///< nonlinear (Newton) iterations
  long nonlin_conv_fails = 0;  ///< nonlinear convergence failures
  long root_evals = 0;         ///< root function evaluations
  long reinits = 0;            ///< calls to reinit()
  double last_step = 0.0;      ///< size of the last successful step
  int last_order = 0;          ///< method order of the last step
  double t = 0.0;              ///< time reached
  /// All RHS evaluations, the cost measure to compare solvers by.
  long total_rhs_evals() const noexcept { return rhs_evals + lin_rhs_evals; }
};

/// Why advance()/step() returned.
enum class CvodeStatus { reached, stop_time, root };

class Cvode {
 public:
  /// dx = f(t, x); return 0 on success, > 0 for a recoverable failure (CVODE retries with a
  /// smaller step), < 0 to stop. May throw: the exception is caught before it reaches SUNDIALS
  /// and rethrown from advance()/step().
  using RhsFn = int (*)(double t, const double* x, double* dx, void* user);
  /// J = df/dx at (t, x), written column-major into an n x n array; fx = f(t, x). Same return codes.
  using JacFn = int (*)(double t, const double* x, const double* fx, double* J, void* user);
  /// nroots values g_i(t, x) whose sign changes CVODE locates.
  using RootFn = int (*)(double t, const double* x, double* g, void* user);

  Cvode(int n, RhsFn rhs, void* user, double t0, const double* x0, const CvodeOptions& opt = {});
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
  Cvode(Cvode&&) noexcept;
  Cvode& operator=(Cvode&&) noexcept;

  /// A user Jacobian, or nullptr for CVODE's difference quotients (the default).
  void set_jacobian(JacFn jac);
  /// Root functions (nroots = 0 removes them). direction[i]: +1 rising only, -1 falling only, 0 both.
  void set_roots(int nroots, RootFn g, const int* direction = nullptr);
  /// Never step past tstop; advance() returns CvodeStatus::stop_time there. Cleared by reaching it.
  void set_stop_time(double tstop);
  void clear_stop_time();
  void set_tolerances(double rtol, double atol);
  void set_tolerances(double rtol, const double* atol);
  void set_max_step(double max_step);
  void set_max_steps(long max_steps);

  /// Restart from (t0, x0) with a fresh history, e.g. after a discontinuity in the input.
  void reinit(double t0, const double* x0);

  /// Normal mode: integrate to tout (or a root / the stop time before it).
  CvodeStatus advance(double tout);
  /// One-step mode: one internal step towards tout (the solver may pass tout; see dky()).
  CvodeStatus step(double tout);
  /// k-th derivative of the interpolating polynomial at t within the last step (k = 0: state).
  void dky(double t, int k, double* out) const;

  int size() const noexcept;
  double t() const noexcept;
  const double* x() const noexcept;  ///< state at t()
  /// After CvodeStatus::root: per root function, +1/-1 if it crossed rising/falling, else 0.
  const std::vector<int>& roots_found() const noexcept;
  CvodeStats stats() const;
  const CvodeOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "CV_TOO_MUCH_WORK" etc. for a CVODE return code.
std::string cvode_flag_name(int flag);
/// What a CVODE return code means, in words.
std::string cvode_flag_meaning(int flag);

namespace detail {
template <typename S, typename = void>
struct has_jacobian : std::false_type {};
template <typename S>
struct has_jacobian<S, std::void_t<decltype(&S::jacobian)>> : std::true_type {};
}  // namespace detail

/// CVODE on a C++ system. System provides `using State = Eigen vector;`,
/// `void operator()(double t, const State& x, State& dx)` and, optionally,
/// `void jacobian(double t, const State& x, Eigen::Matrix<double, nx, nx>& J)` (used unless
/// use_jacobian = false). State may be fixed-size, runtime-sized with a fixed capacity
/// (Eigen::Matrix<double, Dynamic, 1, 0, Max, 1>) or Eigen::VectorXd (size from x0).
template <typename System>
class CvodeOde {
 public:
  using State = typename System::State;
  static constexpr int N = State::RowsAtCompileTime;
  static constexpr int NMax = State::MaxRowsAtCompileTime;
  /// Fixed-size, runtime-sized with a fixed capacity (no heap), or dynamic, as State is.
  using Jacobian = Eigen::Matrix<double, N, N, 0, NMax, NMax>;

  CvodeOde(System sys, double t0, const State& x0, const CvodeOptions& opt = {}, bool use_jacobian = true)
      : sys_(std::move(sys)),
        n_(static_cast<int>(x0.size())),
        xs_(x0),
        dxs_(x0),
        solver_(n_, &CvodeOde::rhs, this, t0, x0.data(), opt) {
    if constexpr (detail::has_jacobian<System>::value) {
      if (use_jacobian) {
        J_.resize(n_, n_);
        solver_.set_jacobian(&CvodeOde::jac);
      }
    }
  }
  // The solver holds `this` as its user pointer.
  CvodeOde(const CvodeOde&) = delete;
  CvodeOde& operator=(const CvodeOde&) = delete;

  Cvode& solver() noexcept { return solver_; }
  const Cvode& solver() const noexcept { return solver_; }
  System& system() noexcept { return sys_; }

  CvodeStatus advance(double tout) { return solver_.advance(tout); }
  CvodeStatus step(double tout) { return solver_.step(tout); }
  void reinit(double t0, const State& x0) { solver_.reinit(t0, x0.data()); }
  double t() const noexcept { return solver_.t(); }
  State state() const { return Eigen::Map<const State>(solver_.x(), n_); }
  State dky(double t, int k = 0) const {
    State out(xs_);
    solver_.dky(t, k, out.data());
    return out;
  }
  CvodeStats stats() const { return solver_.stats(); }

 private:
  static int rhs(double t, const double* x, double* dx, void* user) {
    auto& self = *static_cast<CvodeOde*>(user);
    self.xs_ = Eigen::Map<const State>(x, self.n_);
    self.sys_(t, self.xs_, self.dxs_);
    Eigen::Map<State>(dx, self.n_) = self.dxs_;
    return 0;
  }
  static int jac(double t, const double* x, const double* /*fx*/, double* J, void* user) {
    auto& self = *static_cast<CvodeOde*>(user);
    if constexpr (detail::has_jacobian<System>::value) {
      self.xs_ = Eigen::Map<const State>(x, self.n_);
      self.sys_.jacobian(t, self.xs_, self.J_);
      Eigen::Map<Jacobian>(J, self.n_, self.n_) = self.J_;
    }
    return 0;
  }

  System sys_;
  int n_;
  State xs_, dxs_;
  Jacobian J_;
  Cvode solver_;
};

/// A plant (plants layer) driven by u(t, x) and d(t, x): the ODE x' = plant.deriv(x, u, d).
/// The Jacobian is the plant's, taken at the current u and d (exact when they do not depend on x).
template <typename Plant, typename U, typename D>
struct PlantSystem {
  using State = Eigen::Matrix<double, Plant::nx, 1>;
  Plant plant;
  U u;
  D d;
  void operator()(double t, const State& x, State& dx) { plant.deriv(x, u(t, x), d(t, x), dx); }
  void jacobian(double t, const State& x, Eigen::Matrix<double, Plant::nx, Plant::nx>& J) {
    plant.jacobian(x, u(t, x), d(t, x), J);
  }
};

template <typename Plant, typename U, typename D>
PlantSystem<Plant, U, D> make_plant_system(const Plant& plant, U u, D d) {
  return PlantSystem<Plant, U, D>{plant, std::move(u), std::move(d)};
}

}  // namespace frictionctl
