// A linearly implicit one-step method for stiff systems: the Rosenbrock method RODAS of order 4
// with an embedded 3rd-order error estimate, stiffly accurate and L-stable (6 stages; 7 right-hand
// sides a step with f at its start and df/dt), as Hairer and Wanner give it in "Solving Ordinary Differential
// Equations II" (2nd ed., 1996), Sec. IV.7, in the transformed form of their
// code rodas.f (no matrix-vector products with the Jacobian).
//
// Each step solves the linear systems (I / (h gamma) - J) k_i = f(t + alpha_i h, x + sum a_ij k_j)
// + sum (c_ij / h) k_j + gamma_i h df/dt with one LU factorisation of the Jacobian J at the step's
// start: no Newton iteration, nothing that can fail to converge, and no history. That is what
// makes it the method for a sampled-data loop: the held input jumps at every sample and a
// multistep method (CVODE's BDF) restarts there at order 1 with a guessed step, while a one-step
// method goes on with the step it had. Where the right-hand side is only piecewise smooth, as
// LuGre at a velocity reversal, it rejects steps like any method of its order; it needs the exact
// Jacobian for its order (a Rosenbrock method builds J into its formula), so the system provides one.
//
// Header-only, allocation-free for fixed-size or fixed-capacity Eigen states, exception-free when the
// right-hand side and the Jacobian are, usable with float. The interface, statuses and statistics are
// DOP853's and DOPRI5's (one_step.hpp holds what the three share), so the loop runner drives all
// three alike.
// Step-size control: safety 0.9, err^(-1/4), a new step between 0.2 and 6 times the last (0.1 from
// the third rejection in a row on), no increase right after a rejection, and after a step cut short
// to end on t_stop the step proposed before the cut (a restart there goes on with it); a
// factorisation whose pivots are not all finite and non-zero halves the step, five times at most.
// For states of up to 16 components Eigen's LU is unblocked; a larger runtime size takes its
// workspace from the stack (alloca), not the heap, where the platform has it. The dense output is RODAS's own, of order 3, built from
// the stages (a Hermite interpolant through the end points' derivatives would not do on a stiff
// system: an error e in the state is an error lambda e in its derivative).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "frictionctl/integrate/one_step.hpp"  // Dop853Status, Dop853Stats, OneStepOptions, one_step_detail

namespace frictionctl {

/// RODAS's options: those of every one-step integrator (the first step guessed by Hairer's HINIT
/// for order 4 at the start), and what a restart does with the step.
template <typename Scalar>
struct Rodas4Options : OneStepOptions<Scalar> {
  /// After reinit(): go on with the step the controller proposed before it (true), or guess anew.
  bool keep_step_on_reinit = true;
};

/// DOP853's statistics and the Jacobians and factorisations a Rosenbrock method adds.
struct Rodas4Stats : Dop853Stats {
  long jac_evals = 0;       ///< Jacobian evaluations (one per step started, rejections reuse it)
  long decompositions = 0;  ///< LU factorisations (one per attempted step)
};

namespace rodas4_detail {
// Hairer and Wanner's RODAS coefficients in the transformed form of rodas.f: A(i, j) and C(i, j)
// strictly lower triangular, stored row by row; alpha_i the stage times, gamma_i the sums of the
// gamma row, m_i the solution weights. The method is stiffly accurate: the 5th and 6th stages are
// evaluated at the solution's points, m = (a61 .. a64, 1, 1) and the error estimate is k6.
template <typename S>
struct Tableau {
  static constexpr S gamma = S(0.25);
  static constexpr S alpha[6] = {S(0.0), S(0.386), S(0.210), S(0.630), S(1.0), S(1.0)};
  static constexpr S gam[6] = {S(0.25), S(-0.1043), S(0.1035), S(-0.3620000000000023e-01), S(0.0), S(0.0)};
  static constexpr S a[15] = {S(0.1544000000000000e+01), S(0.9466785280815826),    S(0.2557011698983284),
                              S(0.3314825187068521e+01), S(0.2896124015972201e+01), S(0.9986419139977817),
                              S(0.1221224509226641e+01), S(0.6019134481288629e+01), S(0.1253708332932087e+02),
                              S(-0.6878860361058950),    S(0.1221224509226641e+01), S(0.6019134481288629e+01),
                              S(0.1253708332932087e+02), S(-0.6878860361058950),    S(1.0)};
  static constexpr S c[15] = {S(-0.5668800000000000e+01), S(-0.2430093356833875e+01), S(-0.2063599157091915),
                              S(-0.1073529058151375),     S(-0.9594562251023355e+01), S(-0.2047028614809616e+02),
                              S(0.7496443313967647e+01),  S(-0.1024680431464352e+02), S(-0.3399990352819905e+02),
                              S(0.1170890893206160e+02),  S(0.8083246795921522e+01),  S(-0.7981132988064893e+01),
                              S(-0.3152159432874371e+02), S(0.1631930543123136e+02),  S(-0.6058818238834054e+01)};
  static constexpr S m[6] = {S(0.1221224509226641e+01), S(0.6019134481288629e+01), S(0.1253708332932087e+02),
                             S(-0.6878860361058950), S(1.0), S(1.0)};
  // the dense output's two stage combinations (rodas.f's D2j and D3j)
  static constexpr S d2[5] = {S(0.1012623508344586e+02), S(-0.7487995877610167e+01), S(-0.3480091861555747e+02),
                              S(-0.7992771707568823e+01), S(0.1025137723295662e+01)};
  static constexpr S d3[5] = {S(-0.6762803392801253), S(0.6087714651680015e+01), S(0.1643084320892478e+02),
                              S(0.2476722511418386e+02), S(-0.6594389125716872e+01)};
};

template <typename Sys, typename Scalar, typename State, typename Matrix>
constexpr bool jac_nothrow_v =
    noexcept(std::declval<Sys&>().jacobian(Scalar(0), std::declval<const State&>(), std::declval<Matrix&>()));
}  // namespace rodas4_detail

/// RODAS on x' = f(t, x). System: `sys(t, x, dx)` writing dx and `sys.jacobian(t, x, J)` writing the
/// Jacobian df/dx (an Eigen matrix of the state's size and capacity). df/dt is taken by a forward
/// difference in t (one right-hand side a step). State: an Eigen column vector (fixed size, fixed
/// capacity, or dynamic: then the constructor allocates the workspace, and nothing after).
/// Per-component absolute tolerances; the error norm is the RMS of the scaled 3rd-order estimate.
template <typename System, typename State>
class Rodas4 : public one_step_detail::Core<State> {
  using Base = one_step_detail::Core<State>;
  using Base::atol_, Base::t_, Base::h_, Base::x_, Base::x_old_, Base::work_;

 public:
  using Scalar = typename State::Scalar;
  using Options = Rodas4Options<Scalar>;
  static constexpr int N = State::RowsAtCompileTime;
  static constexpr int NMax = State::MaxRowsAtCompileTime;
  using Matrix = Eigen::Matrix<Scalar, N, N, 0, NMax, NMax>;
  static constexpr bool nothrow =
      detail::rhs_nothrow_v<System, Scalar, State> && rodas4_detail::jac_nothrow_v<System, Scalar, State, Matrix>;
  static constexpr const char* name = "rodas4";
  static constexpr double stiffness_limit = 0.0;  ///< no stiffness test: the method is for stiff systems

  Rodas4(System sys, Scalar t0, const State& x0, const State& atol, const Options& opt)
      : Base(x0, atol),
        sys_(std::move(sys)),
        opt_(opt),
        fx_(x0),
        dfdt_(x0),
        tmp_(x0),
        fs_(x0),
        J_(x0.size(), x0.size()),
        E_(x0.size(), x0.size()),
        lu_(x0.size()) {
    for (State& k : K_) k = x0;
    for (State& d : D_) d = x0;
    reinit(t0, x0);
    --stats_.restarts;
  }

  /// Restarts at (t0, x0) (the system may have changed there: a held input, a friction mode): the
  /// step the controller proposed is kept (keep_step_on_reinit) unless there is none; the dense
  /// output is dropped. The derivative at t0 is evaluated by the next step (or here, for a guess).
  void reinit(Scalar t0, const State& x0) noexcept(nothrow) {
    this->start(t0, x0);
    fx_valid_ = false;
    if (!(opt_.keep_step_on_reinit && h_ > Scalar(0))) {
      if (opt_.guess_first_step) {
        sys_(t_, x_, fx_);
        fx_valid_ = true;
        h_ = one_step_detail::initial_step(sys_, t_, x_, fx_, atol_, opt_.rtol, opt_.max_step, Scalar(4), tmp_, fs_);
        stats_.rhs_evals += 2;
      } else {
        h_ = opt_.first_step;
      }
    }
    ++stats_.restarts;
  }

  /// One accepted step from t() towards t_stop (> t()), never beyond it; a step that would end
  /// within 1 % of its length before t_stop ends at t_stop exactly.
  Dop853Status step(Scalar t_stop) noexcept(nothrow) {
    using std::abs;
    using std::max;
    using std::min;
    using std::pow;
    using std::sqrt;
    using T = rodas4_detail::Tableau<Scalar>;
    const Eigen::Index n = x_.size();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    bool rejected = false, rejected_twice = false;
    int singular = 0;
    if (work_ >= opt_.max_steps) return Dop853Status::too_much_work;
    // the first attempt's step, tested before anything is evaluated for it
    auto attempt = [&](bool& last) {
      Scalar h = min(h_, opt_.max_step);
      last = false;
      if (t_ + Scalar(1.01) * h >= t_stop) {
        h = t_stop - t_;
        last = true;
      }
      return h;
    };
    auto too_small = [&](Scalar h) { return Scalar(0.1) * abs(h) <= abs(t_) * eps || !(h > Scalar(0)); };
    bool last = false;
    Scalar h = attempt(last);
    if (too_small(h)) return Dop853Status::step_too_small;
    // f, the Jacobian and df/dt at the step's start, kept for its repeated attempts: none depends on
    // the step, so a non-finite one ends the step at once.
    if (!fx_valid_) {
      sys_(t_, x_, fx_);
      ++stats_.rhs_evals;
      fx_valid_ = true;
    }
    sys_.jacobian(t_, x_, J_);
    ++stats_.jac_evals;
    {
      // rodas.f's increment, sqrt(eps max(1e-5, |t|)), and the difference of t actually taken
      const Scalar tp = t_ + sqrt(eps * max(Scalar(1e-5), abs(t_)));
      if (!(tp > t_)) return Dop853Status::step_too_small;  // t beyond about 4 / eps
      sys_(tp, x_, dfdt_);
      ++stats_.rhs_evals;
      dfdt_ = (dfdt_ - fx_) / (tp - t_);
    }
    if (!fx_.allFinite() || !J_.allFinite() || !dfdt_.allFinite()) return Dop853Status::non_finite;
    bool nan_seen = false;
    for (;; h = attempt(last)) {  // h_ is the step proposed after a rejection
      if (work_ >= opt_.max_steps) return Dop853Status::too_much_work;
      const Scalar h_proposed = min(h_, opt_.max_step);
      if (too_small(h)) return nan_seen ? Dop853Status::non_finite : Dop853Status::step_too_small;
      ++work_;
      ++stats_.steps;
      // E = I / (h gamma) - J, factorised; a singular or non-finite one halves the step.
      E_ = -J_;
      E_.diagonal().array() += Scalar(1) / (h * T::gamma);
      lu_.compute(E_);
      ++stats_.decompositions;
      if (!factorisation_ok()) {
        if (++singular > 5) return Dop853Status::step_too_small;
        h_ = h * Scalar(0.5);
        rejected = true;
        if (stats_.accepted >= 1) ++stats_.rejected;
        continue;
      }
      // The stages: k_i = E^-1 (f(t + alpha_i h, x + sum_j a_ij k_j) + sum_j c_ij / h k_j + gamma_i h df/dt).
      for (int i = 0; i < 6; ++i) {
        const int ij = i * (i - 1) / 2;  // (i, 0) in the row-by-row triangles
        if (i == 0) {
          fs_ = fx_;
        } else {
          tmp_ = x_;
          for (int j = 0; j < i; ++j) tmp_ += T::a[ij + j] * K_[j];
          sys_(t_ + T::alpha[i] * h, tmp_, fs_);
        }
        for (int j = 0; j < i; ++j) fs_ += (T::c[ij + j] / h) * K_[j];
        if (T::gam[i] != Scalar(0)) fs_ += (T::gam[i] * h) * dfdt_;
        K_[i] = lu_.solve(fs_);
      }
      stats_.rhs_evals += 5;
      // The solution: x + sum m_i k_i = the 6th stage's argument + k6; the estimate is k6.
      tmp_ = x_;
      for (int j = 0; j < 6; ++j) tmp_ += T::m[j] * K_[j];
      Scalar err = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Scalar sk = atol_(i) + opt_.rtol * max(abs(x_(i)), abs(tmp_(i)));
        const Scalar q = K_[5](i) / sk;
        err += q * q;
      }
      err = sqrt(err / static_cast<Scalar>(n));
      if (!(err == err) || !(err < std::numeric_limits<Scalar>::infinity()) || !tmp_.allFinite()) {
        nan_seen = true;
        err = std::numeric_limits<Scalar>::infinity();
      }
      const Scalar fac = min(Scalar(6), max(Scalar(0.2), Scalar(0.9) / pow(max(err, Scalar(1e-10)), Scalar(0.25))));
      if (!(err <= Scalar(1))) {
        h_ = (rejected_twice ? Scalar(0.1) : fac) * h;
        rejected_twice = rejected;
        rejected = true;
        if (stats_.accepted >= 1) ++stats_.rejected;
        continue;
      }
      ++stats_.accepted;
      for (int r = 0; r < 2; ++r) {
        const Scalar* d = r == 0 ? T::d2 : T::d3;
        D_[r] = d[0] * K_[0];
        for (int j = 1; j < 5; ++j) D_[r] += d[j] * K_[j];
      }
      this->commit_step(last ? t_stop : t_ + h, tmp_);
      fx_valid_ = false;  // the next step's first stage, unless a restart comes first
      Scalar hnew = fac * h;
      if (last && h < h_proposed) hnew = max(hnew, h_proposed);  // cut short to end on t_stop
      hnew = min(hnew, opt_.max_step);
      if (rejected) hnew = min(hnew, h);
      h_ = hnew;
      return Dop853Status::ok;
    }
  }

  /// Steps until t() >= tout (never beyond t_stop >= tout) and writes x(tout) into xout, from the
  /// dense output when the last step went past tout. Resets the work budget first.
  Dop853Status advance(Scalar tout, Scalar t_stop, State& xout) noexcept(nothrow) {
    return one_step_detail::advance(*this, tout, t_stop, xout);
  }

  /// x(t) for t in [t_old(), t()] from the 3rd-order dense output of the last step (no extra
  /// right-hand side); x itself at t().
  void interpolate(Scalar t, State& out) const noexcept {
    Scalar s;
    if (this->end_point(t, out, s)) return;
    const Scalar s1 = Scalar(1) - s;
    out = s1 * x_old_ + s * (x_ + s1 * (D_[0] + s * D_[1]));
  }

  const Rodas4Stats& stats() const noexcept { return stats_; }
  bool stiff() const noexcept { return false; }
  Scalar stiff_time() const noexcept { return t_; }
  Scalar stiffness_estimate() const noexcept { return Scalar(0); }

 private:
  bool factorisation_ok() const noexcept {
    using std::abs;
    const auto& lu = lu_.matrixLU();
    for (Eigen::Index i = 0; i < lu.rows(); ++i) {
      const Scalar p = lu(i, i);
      if (!(abs(p) > Scalar(0)) || !(abs(p) < std::numeric_limits<Scalar>::infinity())) return false;
    }
    return true;
  }

  System sys_;
  Options opt_;
  State fx_, dfdt_, tmp_, fs_;
  State K_[6];
  State D_[2];  // the dense output's stage combinations of the last step
  bool fx_valid_ = false;  // fx_ = f(t_, x_)
  Matrix J_, E_;
  Eigen::PartialPivLU<Matrix> lu_;
  Rodas4Stats stats_;
};

}  // namespace frictionctl
