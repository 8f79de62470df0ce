// Dormand and Prince's explicit Runge-Kutta method of order 5 with an embedded 4th-order error
// estimate and a dense output of order 4: DOPRI5 of Hairer, Norsett and Wanner, "Solving Ordinary
// Differential Equations I" (2nd ed., 1993), Sec. II.4-II.6, and their Fortran code.
//
// The lower-order sibling of DOP853 (dop853.hpp), with the same interface, statuses and options.
// Where the right-hand side is only piecewise smooth (the |e|^(1/2) of a sliding-mode law, a
// friction law's kinks) the local error does not fall off as the high order a method assumes,
// and DOP853 pays 11 stages for each step it rejects there; DOPRI5 pays 6, and its dense output
// needs no extra stage (DOP853's needs 3). On smooth loops at tight tolerances DOP853 needs fewer
// steps. docs/integrators.md measures both. Header-only, allocation-free for fixed-size (or
// fixed-capacity) Eigen states, exception-free when the right-hand side is, and usable with
// float. The step-size control, the first-step guess and the stiffness test follow Hairer's code
// with its defaults (safety 0.9, step ratio in [1/5, 10], the stabilised control with beta = 0.04,
// no step increase right after a rejection, stiffness when |h lambda| > 3.25 on 15 tested steps).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "frictionctl/integrate/dop853.hpp"  // Dop853Options, explicit_rk_detail::StiffnessTest (and one_step.hpp)

namespace frictionctl {

/// DOPRI5's options: DOP853's, and the beta its step-size control adds.
template <typename Scalar>
struct Dopri5Options : Dop853Options<Scalar> {
  /// beta of Hairer's stabilised step-size control (0: the classical control, as scipy's RK45).
  Scalar beta = Scalar(0.04);
};

namespace dopri5_detail {
template <typename S>
struct Tableau {
  static constexpr S c2 = S(0.2), c3 = S(0.3), c4 = S(0.8), c5 = S(8.0) / S(9.0);
  static constexpr S a21 = S(0.2);
  static constexpr S a31 = S(3.0) / S(40.0), a32 = S(9.0) / S(40.0);
  static constexpr S a41 = S(44.0) / S(45.0), a42 = S(-56.0) / S(15.0), a43 = S(32.0) / S(9.0);
  static constexpr S a51 = S(19372.0) / S(6561.0), a52 = S(-25360.0) / S(2187.0), a53 = S(64448.0) / S(6561.0),
                     a54 = S(-212.0) / S(729.0);
  static constexpr S a61 = S(9017.0) / S(3168.0), a62 = S(-355.0) / S(33.0), a63 = S(46732.0) / S(5247.0),
                     a64 = S(49.0) / S(176.0), a65 = S(-5103.0) / S(18656.0);
  // the 5th-order solution (and the argument of the FSAL stage)
  static constexpr S a71 = S(35.0) / S(384.0), a73 = S(500.0) / S(1113.0), a74 = S(125.0) / S(192.0),
                     a75 = S(-2187.0) / S(6784.0), a76 = S(11.0) / S(84.0);
  // the error estimate: the 5th-order solution minus the embedded 4th-order one
  static constexpr S e1 = S(71.0) / S(57600.0), e3 = S(-71.0) / S(16695.0), e4 = S(71.0) / S(1920.0),
                     e5 = S(-17253.0) / S(339200.0), e6 = S(22.0) / S(525.0), e7 = S(-1.0) / S(40.0);
  // the dense output (Hairer's CONTD5)
  static constexpr S d1 = S(-12715105075.0) / S(11282082432.0), d3 = S(87487479700.0) / S(32700410799.0),
                     d4 = S(-10690763975.0) / S(1880347072.0), d5 = S(701980252875.0) / S(199316789632.0),
                     d6 = S(-1453857185.0) / S(822651844.0), d7 = S(69997945.0) / S(29380423.0);
};
}  // namespace dopri5_detail

/// DOPRI5 on x' = f(t, x), f(t, x, dx) writing dx. State: an Eigen column vector (fixed size,
/// fixed capacity, or dynamic: then the constructor allocates the workspace, and nothing after).
/// Per-component absolute tolerances; the error norm is Hairer's RMS of the 4th-order estimate.
template <typename F, typename State>
class Dopri5 : public one_step_detail::Core<State> {
  using Base = one_step_detail::Core<State>;
  using Base::atol_, Base::t_, Base::h_, Base::x_, Base::x_old_, Base::work_;

 public:
  using Scalar = typename State::Scalar;
  using Options = Dopri5Options<Scalar>;
  static constexpr bool nothrow = detail::rhs_nothrow_v<F, Scalar, State>;
  static constexpr const char* name = "dopri5";
  static constexpr double stiffness_limit = 3.25;  ///< |h lambda| beyond which a tested step counts as stiff

  Dopri5(F f, Scalar t0, const State& x0, const State& atol, const Options& opt)
      : Base(x0, atol), f_(std::move(f)), opt_(opt), fx_(x0), tmp_(x0), ysti_(x0) {
    for (State& k : K_) k = x0;
    for (State& d : D_) d = x0;
    reinit(t0, x0);
    --stats_.restarts;
  }

  /// Restarts at (t0, x0): a new derivative and first step; the dense output is dropped.
  void reinit(Scalar t0, const State& x0) noexcept(nothrow) {
    this->start(t0, x0);
    f_(t_, x_, fx_);
    ++stats_.rhs_evals;
    if (opt_.guess_first_step) {
      h_ = one_step_detail::initial_step(f_, t_, x_, fx_, atol_, opt_.rtol, opt_.max_step, Scalar(5), tmp_, K_[1]);
      ++stats_.rhs_evals;
    } else {
      h_ = opt_.first_step;
    }
    facold_ = Scalar(1e-4);
    stiffness_.restart();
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
    using T = dopri5_detail::Tableau<Scalar>;
    const Eigen::Index n = x_.size();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    const Scalar expo1 = Scalar(0.2) - opt_.beta * Scalar(0.75);
    bool rejected = false, nan_seen = false;
    State &k1 = K_[0], &k2 = K_[1], &k3 = K_[2], &k4 = K_[3], &k5 = K_[4], &k6 = K_[5], &k7 = K_[6];
    for (;;) {
      if (work_ >= opt_.max_steps) return Dop853Status::too_much_work;
      Scalar h = min(h_, opt_.max_step);
      bool last = false;
      if (t_ + Scalar(1.01) * h >= t_stop) {
        h = t_stop - t_;
        last = true;
      }
      if (Scalar(0.1) * abs(h) <= abs(t_) * eps || !(h > Scalar(0)))
        return nan_seen ? Dop853Status::non_finite : Dop853Status::step_too_small;
      ++work_;
      ++stats_.steps;
      k1 = fx_;
      // The stages' data are read anew after every call of f: a right-hand side may move-assign
      // its output (a dynamic Eigen vector then takes another buffer).
      const Scalar* x = x_.data();
      Scalar* y = tmp_.data();
      {
        const Scalar* p1 = k1.data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = x[i] + h * (T::a21 * p1[i]);
      }
      f_(t_ + T::c2 * h, tmp_, k2);
      y = tmp_.data();
      {
        const Scalar *p1 = k1.data(), *p2 = k2.data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = x[i] + h * (T::a31 * p1[i] + T::a32 * p2[i]);
      }
      f_(t_ + T::c3 * h, tmp_, k3);
      y = tmp_.data();
      {
        const Scalar *p1 = k1.data(), *p2 = k2.data(), *p3 = k3.data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = x[i] + h * (T::a41 * p1[i] + T::a42 * p2[i] + T::a43 * p3[i]);
      }
      f_(t_ + T::c4 * h, tmp_, k4);
      y = tmp_.data();
      {
        const Scalar *p1 = k1.data(), *p2 = k2.data(), *p3 = k3.data(), *p4 = k4.data();
        for (Eigen::Index i = 0; i < n; ++i)
          y[i] = x[i] + h * (T::a51 * p1[i] + T::a52 * p2[i] + T::a53 * p3[i] + T::a54 * p4[i]);
      }
      f_(t_ + T::c5 * h, tmp_, k5);
      y = tmp_.data();
      {
        const Scalar *p1 = k1.data(), *p2 = k2.data(), *p3 = k3.data(), *p4 = k4.data(), *p5 = k5.data();
        for (Eigen::Index i = 0; i < n; ++i)
          y[i] = x[i] + h * (T::a61 * p1[i] + T::a62 * p2[i] + T::a63 * p3[i] + T::a64 * p4[i] + T::a65 * p5[i]);
      }
      ysti_ = tmp_;  // the argument of the stage at c = 1, for the stiffness test
      f_(t_ + h, tmp_, k6);
      y = tmp_.data();
      {
        const Scalar *p1 = k1.data(), *p3 = k3.data(), *p4 = k4.data(), *p5 = k5.data(), *p6 = k6.data();
        for (Eigen::Index i = 0; i < n; ++i)
          y[i] = x[i] + h * (T::a71 * p1[i] + T::a73 * p3[i] + T::a74 * p4[i] + T::a75 * p5[i] + T::a76 * p6[i]);
      }
      // tmp_ holds x_new; its derivative (the first stage of the next step) is the 7th stage
      f_(t_ + h, tmp_, k7);
      y = tmp_.data();
      stats_.rhs_evals += 6;
      Scalar err = 0;
      {
        const Scalar *p1 = k1.data(), *p3 = k3.data(), *p4 = k4.data(), *p5 = k5.data(), *p6 = k6.data(),
                     *p7 = k7.data();
        for (Eigen::Index i = 0; i < n; ++i) {
          const Scalar e = h * (T::e1 * p1[i] + T::e3 * p3[i] + T::e4 * p4[i] + T::e5 * p5[i] + T::e6 * p6[i] +
                                T::e7 * p7[i]);
          const Scalar sk = atol_(i) + opt_.rtol * max(abs(x[i]), abs(y[i]));
          err += (e / sk) * (e / sk);
        }
      }
      err = sqrt(err / static_cast<Scalar>(n));
      bool accept = err <= Scalar(1);
      if (!(err == err) || !(err < std::numeric_limits<Scalar>::infinity()) || !k7.allFinite()) {
        nan_seen = true;
        accept = false;
        err = std::numeric_limits<Scalar>::infinity();
      }
      // Hairer: fac11 = err^expo1, fac = fac11 / facold^beta, clamped so that h_new / h is in
      // [1 / fac1, 1 / fac2] = [0.2, 10], with the safety factor 0.9
      const Scalar fac11 = pow(err, expo1);
      if (!accept) {
        h_ = h / min(Scalar(1) / Scalar(0.2), fac11 / Scalar(0.9));
        if (stats_.accepted >= 1) ++stats_.rejected;
        rejected = true;
        continue;
      }
      ++stats_.accepted;
      // the step is accepted either way; the caller decides on a stiff status (the two
      // evaluations at t + h: f(x_new) - f(ysti) against x_new - ysti)
      stiffness_.after_step(stats_.accepted, opt_.stiffness_test_interval, t_, h, (k7 - k6).squaredNorm(),
                            (tmp_ - ysti_).squaredNorm(), stiffness_limit);
      Scalar fac = fac11 / pow(facold_, opt_.beta);
      fac = max(Scalar(1) / Scalar(10), min(Scalar(1) / Scalar(0.2), fac / Scalar(0.9)));
      Scalar hnew = h / fac;
      facold_ = max(err, Scalar(1e-4));
      build_dense(h);
      this->commit_step(last ? t_stop : t_ + h, tmp_);
      fx_ = k7;
      hnew = min(hnew, opt_.max_step);
      if (rejected) hnew = min(hnew, h);
      h_ = hnew;
      if (stiffness_.stiff && opt_.stop_when_stiff) return Dop853Status::stiff;
      return Dop853Status::ok;
    }
  }

  /// Steps until t() >= tout (never beyond t_stop >= tout) and writes x(tout) into xout, from the
  /// dense output when the last step went past tout. Resets the work budget first.
  Dop853Status advance(Scalar tout, Scalar t_stop, State& xout) noexcept(nothrow) {
    return one_step_detail::advance(*this, tout, t_stop, xout);
  }

  /// x(t) for t in [t_old(), t()] from the 4th-order dense output of the last step (no extra
  /// right-hand side); x itself at t().
  void interpolate(Scalar t, State& out) const noexcept {
    Scalar th;
    if (this->end_point(t, out, th)) return;
    const Scalar th1 = Scalar(1) - th;
    const Eigen::Index n = x_.size();
    for (Eigen::Index i = 0; i < n; ++i)
      out(i) = x_old_(i) + th * (D_[0](i) + th1 * (D_[1](i) + th * (D_[2](i) + th1 * D_[3](i))));
  }

  const State& derivative() const noexcept { return fx_; }  ///< f(t(), state())
  const Dop853Stats& stats() const noexcept { return stats_; }  ///< dense_steps stays 0: its dense output is free
  bool stiff() const noexcept { return stiffness_.stiff; }        ///< the stiffness test has fired
  Scalar stiff_time() const noexcept { return stiffness_.t; }      ///< where it fired
  Scalar stiffness_estimate() const noexcept { return stiffness_.hlamb; }  ///< the last |h lambda| measured

 private:
  // Hairer's CONTD5 coefficients of the step just accepted (x_ still the old state, tmp_ the new).
  void build_dense(Scalar h) noexcept {
    using T = dopri5_detail::Tableau<Scalar>;
    const Eigen::Index n = x_.size();
    const Scalar *p1 = K_[0].data(), *p3 = K_[2].data(), *p4 = K_[3].data(), *p5 = K_[4].data(),
                 *p6 = K_[5].data(), *p7 = K_[6].data();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar dx = tmp_(i) - x_(i);
      const Scalar bspl = h * p1[i] - dx;
      D_[0](i) = dx;
      D_[1](i) = bspl;
      D_[2](i) = dx - h * p7[i] - bspl;
      D_[3](i) = h * (T::d1 * p1[i] + T::d3 * p3[i] + T::d4 * p4[i] + T::d5 * p5[i] + T::d6 * p6[i] + T::d7 * p7[i]);
    }
  }

  F f_;
  Options opt_;
  Scalar facold_ = Scalar(1e-4);
  State fx_, tmp_, ysti_;
  State K_[7];  // the stages of the last step; K_[6] = f(t + h, x_new)
  State D_[4];  // the dense output's coefficients
  explicit_rk_detail::StiffnessTest<Scalar> stiffness_;
  Dop853Stats stats_;
};

}  // namespace frictionctl
