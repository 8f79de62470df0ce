// The CVODE wrapper: SUNDIALS objects owned by one class, every return code checked, every
// failure turned into a one-line CvodeError. Builds against SUNDIALS 6.x and 7.x.
#include "frictionctl/integrate/cvode.hpp"

#include "cvode_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#if SUNDIALS_VERSION_MAJOR >= 7
#include <sundials/sundials_logger.h>
#endif

namespace frictionctl {

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

[[noreturn]] void bad_option(const std::string& what) { throw std::invalid_argument("CVODE option " + what); }

void validate_options(int n, const CvodeOptions& o) {
  if (n < 1) bad_option("n = " + std::to_string(n) + ": the system needs at least one state");
  if (!(std::isfinite(o.rtol) && o.rtol >= 0.0)) bad_option("rtol = " + num(o.rtol) + ": must be >= 0 and finite");
  if (o.atol_vec.empty()) {
    if (!(std::isfinite(o.atol) && o.atol >= 0.0)) bad_option("atol = " + num(o.atol) + ": must be >= 0 and finite");
    if (o.rtol == 0.0 && o.atol == 0.0) bad_option("rtol = atol = 0: at least one tolerance must be > 0");
  } else {
    if (static_cast<int>(o.atol_vec.size()) != n)
      bad_option("atol has " + std::to_string(o.atol_vec.size()) + " components: the system has " +
                 std::to_string(n) + " states");
    for (std::size_t i = 0; i < o.atol_vec.size(); ++i)
      if (!(std::isfinite(o.atol_vec[i]) && o.atol_vec[i] >= 0.0))
        bad_option("atol[" + std::to_string(i) + "] = " + num(o.atol_vec[i]) + ": must be >= 0 and finite");
  }
  if (!(o.max_step > 0.0)) bad_option("max_step = " + num(o.max_step) + ": must be > 0 (inf: unbounded)");
  if (o.max_steps < 1)
    bad_option("max_steps = " + std::to_string(o.max_steps) +
               ": must be >= 1 (a budget of no steps cannot advance; CVODE itself would read it as 500)");
  if (o.init_step && !(std::isfinite(*o.init_step) && *o.init_step > 0.0))
    bad_option("init_step = " + num(*o.init_step) + ": must be > 0 and finite (unset: estimated)");
  if (o.jac_eval_frequency < 1)
    bad_option("jac_eval_frequency = " + std::to_string(o.jac_eval_frequency) + ": must be >= 1 (steps)");
  const int qmax = o.method == CvodeMethod::bdf ? 5 : 12;
  if (o.max_order && (*o.max_order < 1 || *o.max_order > qmax))
    bad_option("max_order = " + std::to_string(*o.max_order) + ": must be in [1, " + std::to_string(qmax) +
               "] (unset: " + std::to_string(qmax) + ")");
}

void check_finite_state(int n, const double* x, const char* what) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(std::string(what) + "[" + std::to_string(i) + "] = " + num(x[i]) + " is not finite");
}

}  // namespace

std::string cvode_flag_name(int flag) {
  char* s = CVodeGetReturnFlagName(static_cast<long>(flag));
  std::string out = s ? s : "CV_UNKNOWN";
  std::free(s);
  return out;
}

std::string cvode_flag_meaning(int flag) {
  switch (flag) {
    case CV_SUCCESS: return "success";
    case CV_TSTOP_RETURN: return "reached the stop time";
    case CV_ROOT_RETURN: return "found a root";
    case CV_TOO_MUCH_WORK: return "too much work: the max_steps budget of internal steps ran out before tout";
    case CV_TOO_MUCH_ACC: return "tolerance too small: the requested accuracy is beyond double precision";
    case CV_ERR_FAILURE: return "the local error test failed repeatedly or at the minimum step (a discontinuity?)";
    case CV_CONV_FAILURE: return "the Newton iteration failed to converge repeatedly or at the minimum step";
    case CV_LINIT_FAIL: return "the linear solver failed to initialise";
    case CV_LSETUP_FAIL: return "the Jacobian evaluation or the matrix factorisation failed";
    case CV_LSOLVE_FAIL: return "the linear solve failed";
    case CV_RHSFUNC_FAIL: return "the right-hand side failed unrecoverably";
    case CV_FIRST_RHSFUNC_ERR: return "the right-hand side failed at the very first call";
    case CV_REPTD_RHSFUNC_ERR: return "the right-hand side kept failing although the step was cut";
    case CV_UNREC_RHSFUNC_ERR: return "the right-hand side failed and the solver could not recover";
    case CV_RTFUNC_FAIL: return "the root function failed";
    case CV_NLS_INIT_FAIL: return "the nonlinear solver failed to initialise";
    case CV_NLS_SETUP_FAIL: return "the nonlinear solver setup failed";
    case CV_NLS_FAIL: return "the nonlinear solver failed";
    case CV_CONSTR_FAIL: return "the inequality constraints could not be met";
    case CV_MEM_FAIL: return "out of memory";
    case CV_MEM_NULL: return "the solver memory is missing";
    case CV_ILL_INPUT: return "an input to the solver is illegal";
    case CV_NO_MALLOC: return "the solver was not initialised";
    case CV_BAD_K: return "the derivative order requested from the interpolant is out of range";
    case CV_BAD_T: return "the time requested from the interpolant lies outside the last step";
    case CV_BAD_DKY: return "the output vector for the interpolant is missing";
    case CV_TOO_CLOSE: return "tout is too close to the start time to begin integrating";
    case CV_VECTOROP_ERR: return "a vector operation failed";
    default: return "unrecognised failure";
  }
}

struct Cvode::Impl {
  int n = 0;
  Cvode::RhsFn rhs = nullptr;
  Cvode::JacFn jac = nullptr;
  Cvode::RootFn root = nullptr;
  void* user = nullptr;
  CvodeOptions opt;

  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector atol = nullptr;
  N_Vector dky = nullptr;  // dky()'s output, made on first use (an output row may ask at every row)
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;

  double t = 0.0;
  int nroots = 0;
  std::vector<int> roots_found;
  std::exception_ptr pending;
  bool nan_seen = false;
  int nan_count = 0;
  double nan_t = 0.0;
  int nan_index = -1;
  const char* nan_where = "right-hand side";
  std::string last_message;  // SUNDIALS' own text, captured instead of printed
  CvodeStats base;           // counters accumulated over earlier reinit() segments

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (atol) N_VDestroy(atol);
    if (dky) N_VDestroy(dky);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  [[noreturn]] void fail(int flag, const char* call) {
    if (pending) {
      std::exception_ptr e = pending;
      pending = nullptr;
      std::rethrow_exception(e);
    }
    std::string msg;
    const std::string name = cvode_flag_name(flag);
    // A non-finite RHS is reported whatever flag CVODE ended with: cutting the step around it
    // can also end in too much work or a convergence failure.
    if (nan_seen) {
      msg = std::string(nan_where) + " returned NaN at t=" + num(nan_t) + " (state component " +
            std::to_string(nan_index) + "); CVODE stopped with " + name + ": " + cvode_flag_meaning(flag);
    } else {
      msg = std::string(call) + " failed at t=" + num(t) + ": " + name + ": " + cvode_flag_meaning(flag);
      if (flag == CV_TOO_MUCH_WORK) msg += " (max_steps = " + std::to_string(opt.max_steps) + ")";
      if (flag == CV_TOO_MUCH_ACC) msg += " (rtol = " + num(opt.rtol) + ")";
    }
    throw CvodeError(msg, t, flag, name);
  }

  void check(int flag, const char* call) {
    if (flag < 0) fail(flag, call);
  }

  // Recoverable at first (a too-long trial step may leave the model's domain), but a NaN that
  // does not go away with smaller steps stops the solver instead of letting it grind on.
  int nan_code() noexcept { return opt.nan_recoverable && nan_count <= 25 ? 1 : -1; }

  void note_nan(double tt, int i, const char* where) {
    ++nan_count;
    nan_seen = true;
    nan_t = tt;
    nan_index = i;
    nan_where = where;
  }

  static int rhs_tramp(sunrealtype tt, N_Vector yv, N_Vector ydot, void* ud) {
    Impl& I = *static_cast<Impl*>(ud);
    const double* x = N_VGetArrayPointer(yv);
    double* dx = N_VGetArrayPointer(ydot);
    int r = 0;
    try {
      r = I.rhs(static_cast<double>(tt), x, dx, I.user);
    } catch (...) {
      I.pending = std::current_exception();
      return -1;
    }
    if (r != 0) return r;
    for (int i = 0; i < I.n; ++i) {
      if (!std::isfinite(dx[i])) {
        I.note_nan(static_cast<double>(tt), i, "right-hand side");
        return I.nan_code();
      }
    }
    return 0;
  }

  static int jac_tramp(sunrealtype tt, N_Vector yv, N_Vector fy, SUNMatrix Jm, void* ud, N_Vector, N_Vector,
                       N_Vector) {
    Impl& I = *static_cast<Impl*>(ud);
    double* J = SUNDenseMatrix_Data(Jm);
    int r = 0;
    try {
      r = I.jac(static_cast<double>(tt), N_VGetArrayPointer(yv), N_VGetArrayPointer(fy), J, I.user);
    } catch (...) {
      I.pending = std::current_exception();
      return -1;
    }
    if (r != 0) return r;
    for (int i = 0; i < I.n * I.n; ++i) {
      if (!std::isfinite(J[i])) {
        I.note_nan(static_cast<double>(tt), i % I.n, "Jacobian");
        return I.nan_code();
      }
    }
    return 0;
  }

  static int root_tramp(sunrealtype tt, N_Vector yv, sunrealtype* g, void* ud) {
    Impl& I = *static_cast<Impl*>(ud);
    try {
      return I.root(static_cast<double>(tt), N_VGetArrayPointer(yv), g, I.user);
    } catch (...) {
      I.pending = std::current_exception();
      return -1;
    }
  }

#if SUNDIALS_VERSION_MAJOR >= 7
  static void err_handler(int /*line*/, const char* func, const char* /*file*/, const char* msg,
                          SUNErrCode /*code*/, void* ud, SUNContext /*ctx*/) {
    static_cast<Impl*>(ud)->last_message = std::string(func ? func : "") + ": " + (msg ? msg : "");
  }
#else
  static void err_handler(int /*code*/, const char* module, const char* function, char* msg, void* ud) {
    static_cast<Impl*>(ud)->last_message =
        std::string(module ? module : "") + "/" + (function ? function : "") + ": " + (msg ? msg : "");
  }
#endif

  // One call to CVode in the given task mode, every outcome checked.
  CvodeStatus run(double tout, int task, const char* what) {
    Impl& I = *this;
    if (!std::isfinite(tout)) throw std::invalid_argument("CVODE: tout = " + num(tout) + " is not finite");
    I.nan_seen = false;
    I.nan_count = 0;
    I.pending = nullptr;
    sunrealtype tret = static_cast<sunrealtype>(I.t);
    const int flag = CVode(I.mem, static_cast<sunrealtype>(tout), I.y, &tret, task);
    I.t = static_cast<double>(tret);
    if (flag < 0) {
      sunrealtype tcur = 0;
      if (CVodeGetCurrentTime(I.mem, &tcur) == CV_SUCCESS) I.t = static_cast<double>(tcur);
      I.fail(flag, what);
    }
    if (I.pending) I.fail(CV_RHSFUNC_FAIL, what);
    if (flag == CV_ROOT_RETURN) {
      I.check(CVodeGetRootInfo(I.mem, I.roots_found.data()), "CVodeGetRootInfo");
      return CvodeStatus::root;
    }
    if (flag == CV_TSTOP_RETURN) {
      I.check(CVodeSetStopTime(I.mem, std::numeric_limits<sunrealtype>::infinity()), "CVodeSetStopTime");
      return CvodeStatus::stop_time;
    }
    return CvodeStatus::reached;
  }

  void apply_tolerances() {
    if (opt.atol_vec.empty()) {
      check(CVodeSStolerances(mem, opt.rtol, opt.atol), "CVodeSStolerances");
    } else {
      if (!atol) {
        atol = N_VNew_Serial(static_cast<sunindextype>(n), ctx);
        if (!atol) throw std::bad_alloc();
        if (opt.kernels == CvodeKernels::eigen) cvode_kernels::install_vector_ops(atol);
      }
      double* a = N_VGetArrayPointer(atol);
      for (int i = 0; i < n; ++i) a[i] = opt.atol_vec[static_cast<std::size_t>(i)];
      check(CVodeSVtolerances(mem, opt.rtol, atol), "CVodeSVtolerances");
    }
  }
};

Cvode::Cvode(int n, RhsFn rhs, void* user, double t0, const double* x0, const CvodeOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  validate_options(n, opt);
  if (!rhs) throw std::invalid_argument("CVODE: the right-hand side function is missing");
  if (!std::isfinite(t0)) throw std::invalid_argument("CVODE: t0 = " + num(t0) + " is not finite");
  check_finite_state(n, x0, "x0");
  Impl& I = *impl_;
  I.n = n;
  I.rhs = rhs;
  I.user = user;
  I.opt = opt;
  I.t = t0;

#if SUNDIALS_VERSION_MAJOR >= 7
  if (SUNContext_Create(SUN_COMM_NULL, &I.ctx) != 0 || !I.ctx) throw std::runtime_error("SUNContext_Create failed");
  // Errors come back as return codes turned into CvodeError; SUNDIALS' own printing is off.
  SUNContext_ClearErrHandlers(I.ctx);
  SUNContext_PushErrHandler(I.ctx, &Impl::err_handler, &I);
  SUNLogger logger = nullptr;
  if (SUNContext_GetLogger(I.ctx, &logger) == 0 && logger) {
    SUNLogger_SetErrorFilename(logger, "");
    SUNLogger_SetWarningFilename(logger, "");
  }
#else
  if (SUNContext_Create(nullptr, &I.ctx) != 0 || !I.ctx) throw std::runtime_error("SUNContext_Create failed");
#endif

  I.y = N_VNew_Serial(static_cast<sunindextype>(n), I.ctx);
  if (!I.y) throw std::bad_alloc();
  double* y = N_VGetArrayPointer(I.y);
  for (int i = 0; i < n; ++i) y[i] = x0[i];
  // Before CVodeInit: CVODE clones its work vectors from y, and clones inherit the ops.
  const bool eigen = opt.kernels == CvodeKernels::eigen;
  if (eigen) cvode_kernels::install_vector_ops(I.y);

  I.mem = CVodeCreate(opt.method == CvodeMethod::bdf ? CV_BDF : CV_ADAMS, I.ctx);
  if (!I.mem) throw std::bad_alloc();
#if SUNDIALS_VERSION_MAJOR < 7
  I.check(CVodeSetErrHandlerFn(I.mem, &Impl::err_handler, &I), "CVodeSetErrHandlerFn");
#endif
  I.check(CVodeInit(I.mem, &Impl::rhs_tramp, static_cast<sunrealtype>(t0), I.y), "CVodeInit");
  I.check(CVodeSetUserData(I.mem, &I), "CVodeSetUserData");
  I.apply_tolerances();
  I.check(CVodeSetMaxNumSteps(I.mem, opt.max_steps), "CVodeSetMaxNumSteps");
  if (std::isfinite(opt.max_step)) I.check(CVodeSetMaxStep(I.mem, opt.max_step), "CVodeSetMaxStep");
  if (opt.init_step) I.check(CVodeSetInitStep(I.mem, *opt.init_step), "CVodeSetInitStep");
  if (opt.max_order) I.check(CVodeSetMaxOrd(I.mem, *opt.max_order), "CVodeSetMaxOrd");
  I.check(CVodeSetMaxHnilWarns(I.mem, -1), "CVodeSetMaxHnilWarns");

  I.A = SUNDenseMatrix(static_cast<sunindextype>(n), static_cast<sunindextype>(n), I.ctx);
  if (!I.A) throw std::bad_alloc();
  if (eigen) cvode_kernels::install_matrix_ops(I.A);
  I.LS = eigen ? cvode_kernels::make_dense_lu_solver(n, I.ctx) : SUNLinSol_Dense(I.y, I.A, I.ctx);
  if (!I.LS) throw std::bad_alloc();
  I.check(CVodeSetLinearSolver(I.mem, I.LS, I.A), "CVodeSetLinearSolver");
  I.check(CVodeSetJacEvalFrequency(I.mem, opt.jac_eval_frequency), "CVodeSetJacEvalFrequency");
}

Cvode::~Cvode() = default;
Cvode::Cvode(Cvode&&) noexcept = default;
Cvode& Cvode::operator=(Cvode&&) noexcept = default;

void Cvode::set_jacobian(JacFn jac) {
  impl_->jac = jac;
  impl_->check(CVodeSetJacFn(impl_->mem, jac ? &Impl::jac_tramp : nullptr), "CVodeSetJacFn");
}

void Cvode::set_roots(int nroots, RootFn g, const int* direction) {
  Impl& I = *impl_;
  if (nroots < 0) throw std::invalid_argument("CVODE: nroots = " + std::to_string(nroots) + ": must be >= 0");
  if (nroots > 0 && !g) throw std::invalid_argument("CVODE: root function missing");
  I.root = g;
  I.nroots = nroots;
  I.roots_found.assign(static_cast<std::size_t>(nroots), 0);
  I.check(CVodeRootInit(I.mem, nroots, nroots > 0 ? &Impl::root_tramp : nullptr), "CVodeRootInit");
  if (nroots > 0) {
    if (direction) {
      std::vector<int> dir(direction, direction + nroots);
      I.check(CVodeSetRootDirection(I.mem, dir.data()), "CVodeSetRootDirection");
    }
    I.check(CVodeSetNoInactiveRootWarn(I.mem), "CVodeSetNoInactiveRootWarn");
  }
}

void Cvode::set_stop_time(double tstop) {
  if (!std::isfinite(tstop)) throw std::invalid_argument("CVODE: stop time " + num(tstop) + " is not finite");
  impl_->check(CVodeSetStopTime(impl_->mem, static_cast<sunrealtype>(tstop)), "CVodeSetStopTime");
}

// CVodeClearStopTime only exists from SUNDIALS 6.5 on; a stop time at infinity is the same.
void Cvode::clear_stop_time() {
  impl_->check(CVodeSetStopTime(impl_->mem, std::numeric_limits<sunrealtype>::infinity()), "CVodeSetStopTime");
}

void Cvode::set_tolerances(double rtol, double atol) {
  CvodeOptions o = impl_->opt;
  o.rtol = rtol;
  o.atol = atol;
  o.atol_vec.clear();
  validate_options(impl_->n, o);
  impl_->opt = o;
  impl_->apply_tolerances();
}

void Cvode::set_tolerances(double rtol, const double* atol) {
  CvodeOptions o = impl_->opt;
  o.rtol = rtol;
  o.atol_vec.assign(atol, atol + impl_->n);
  validate_options(impl_->n, o);
  impl_->opt = o;
  impl_->apply_tolerances();
}

void Cvode::set_max_step(double max_step) {
  CvodeOptions o = impl_->opt;
  o.max_step = max_step;
  validate_options(impl_->n, o);
  impl_->opt = o;
  // CVODE's own "no bound" is 0
  impl_->check(CVodeSetMaxStep(impl_->mem, std::isfinite(max_step) ? max_step : 0.0), "CVodeSetMaxStep");
}

void Cvode::set_max_steps(long max_steps) {
  CvodeOptions o = impl_->opt;
  o.max_steps = max_steps;
  validate_options(impl_->n, o);
  impl_->opt = o;
  impl_->check(CVodeSetMaxNumSteps(impl_->mem, max_steps), "CVodeSetMaxNumSteps");
}

void Cvode::reinit(double t0, const double* x0) {
  Impl& I = *impl_;
  if (!std::isfinite(t0)) throw std::invalid_argument("CVODE: t0 = " + num(t0) + " is not finite");
  check_finite_state(I.n, x0, "x0");
  const CvodeStats s = stats();
  I.base = s;
  I.base.reinits = s.reinits + 1;
  double* y = N_VGetArrayPointer(I.y);
  for (int i = 0; i < I.n; ++i) y[i] = x0[i];
  I.check(CVodeReInit(I.mem, static_cast<sunrealtype>(t0), I.y), "CVodeReInit");
  I.t = t0;
}

CvodeStatus Cvode::advance(double tout) { return impl_->run(tout, CV_NORMAL, "CVode"); }
CvodeStatus Cvode::step(double tout) { return impl_->run(tout, CV_ONE_STEP, "CVode (one step)"); }

void Cvode::dky(double t, int k, double* out) const {
  Impl& I = *impl_;
  if (!I.dky) {
    I.dky = N_VNew_Serial(static_cast<sunindextype>(I.n), I.ctx);
    if (!I.dky) throw std::bad_alloc();
    // CVodeGetDky sums the history into the vector with its own linear-combination op.
    if (I.opt.kernels == CvodeKernels::eigen) cvode_kernels::install_vector_ops(I.dky);
  }
  const int flag = CVodeGetDky(I.mem, static_cast<sunrealtype>(t), k, I.dky);
  if (flag < 0) {
    throw CvodeError("CVodeGetDky(t=" + num(t) + ", k=" + std::to_string(k) + ") failed: " + cvode_flag_name(flag) +
                         ": " + cvode_flag_meaning(flag),
                     I.t, flag, cvode_flag_name(flag));
  }
  const double* d = N_VGetArrayPointer(I.dky);
  std::copy(d, d + I.n, out);
}

int Cvode::size() const noexcept { return impl_->n; }
double Cvode::t() const noexcept { return impl_->t; }
const double* Cvode::x() const noexcept { return N_VGetArrayPointer(impl_->y); }
const std::vector<int>& Cvode::roots_found() const noexcept { return impl_->roots_found; }
const CvodeOptions& Cvode::options() const noexcept { return impl_->opt; }

CvodeStats Cvode::stats() const {
  Impl& I = *impl_;
  CvodeStats s = I.base;
  long v = 0;
  auto add = [&I](int flag, const char* call) { I.check(flag, call); };
  add(CVodeGetNumSteps(I.mem, &v), "CVodeGetNumSteps");
  s.steps += v;
  add(CVodeGetNumRhsEvals(I.mem, &v), "CVodeGetNumRhsEvals");
  s.rhs_evals += v;
  add(CVodeGetNumLinRhsEvals(I.mem, &v), "CVodeGetNumLinRhsEvals");
  s.lin_rhs_evals += v;
  add(CVodeGetNumJacEvals(I.mem, &v), "CVodeGetNumJacEvals");
  s.jac_evals += v;
  add(CVodeGetNumLinSolvSetups(I.mem, &v), "CVodeGetNumLinSolvSetups");
  s.lin_setups += v;
  add(CVodeGetNumErrTestFails(I.mem, &v), "CVodeGetNumErrTestFails");
  s.err_test_fails += v;
  add(CVodeGetNumNonlinSolvIters(I.mem, &v), "CVodeGetNumNonlinSolvIters");
  s.nonlin_iters += v;
  add(CVodeGetNumNonlinSolvConvFails(I.mem, &v), "CVodeGetNumNonlinSolvConvFails");
  s.nonlin_conv_fails += v;
  if (I.nroots > 0) {
    add(CVodeGetNumGEvals(I.mem, &v), "CVodeGetNumGEvals");
    s.root_evals += v;
  }
  sunrealtype h = 0;
  add(CVodeGetLastStep(I.mem, &h), "CVodeGetLastStep");
  s.last_step = static_cast<double>(h);
  int q = 0;
  add(CVodeGetLastOrder(I.mem, &q), "CVodeGetLastOrder");
  s.last_order = q;
  s.t = I.t;
  return s;
}

}  // namespace frictionctl
