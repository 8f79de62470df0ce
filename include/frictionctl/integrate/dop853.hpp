// Dormand and Prince's explicit Runge-Kutta method of order 8 with embedded 5th- and 3rd-order
// error estimates and a dense output of order 7: DOP853 of Hairer, Norsett and Wanner, "Solving
// Ordinary Differential Equations I" (2nd ed., 1993), Sec. II.5 and II.10, and their Fortran code.
//
// For the loops that are not stiff (no LuGre bristles): on those it takes fewer and much cheaper
// steps than CVODE's BDF (no Jacobian, no Newton iteration, no LU). Header-only, allocation-free
// for fixed-size (or fixed-capacity) Eigen states, exception-free when the right-hand side is, and
// usable with float. The step-size control, the first-step guess and the stiffness test follow
// Hairer's code with its defaults (safety 0.9, step ratio in [0.333, 6], no step increase right
// after a rejection, stiffness when |h lambda| > 6.1 on 15 tested steps). The coefficients are
// the published ones (the same digits as scipy's dop853_coefficients.py).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "frictionctl/integrate/one_step.hpp"  // Dop853Status, Dop853Stats, OneStepOptions, one_step_detail

namespace frictionctl {
/// DOP853's options: those of every one-step integrator, and Hairer's stiffness test.
template <typename Scalar>
struct Dop853Options : OneStepOptions<Scalar> {
  long stiffness_test_interval = 1000; ///< test for stiffness every this many accepted steps (Hairer's NSTIFF)
  bool stop_when_stiff = true;         ///< return Dop853Status::stiff when the test fires
};

namespace dop853_detail {
template <typename S>
struct Tableau {
  static constexpr S c[16] = {S(0.0), S(0.526001519587677318785587544488e-01), S(0.789002279381515978178381316732e-01), S(0.118350341907227396726757197510), S(0.281649658092772603273242802490), S(0.333333333333333333333333333333), S(0.25), S(0.307692307692307692307692307692), S(0.651282051282051282051282051282), S(0.6), S(0.857142857142857142857142857142), S(1.0), S(1.0), S(0.1), S(0.2), S(0.777777777777777777777777777778)};
  static constexpr S a[16][15] = {
      {S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(5.26001519587677318785587544488e-2), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(1.97250569845378994544595329183e-2), S(5.91751709536136983633785987549e-2), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(2.95875854768068491816892993775e-2), S(0), S(8.87627564304205475450678981324e-2), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(2.41365134159266685502369798665e-1), S(0), S(-8.84549479328286085344864962717e-1), S(9.24834003261792003115737966543e-1), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(3.7037037037037037037037037037e-2), S(0), S(0), S(1.70828608729473871279604482173e-1), S(1.25467687566822425016691814123e-1), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(3.7109375e-2), S(0), S(0), S(1.70252211019544039314978060272e-1), S(6.02165389804559606850219397283e-2), S(-1.7578125e-2), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(3.70920001185047927108779319836e-2), S(0), S(0), S(1.70383925712239993810214054705e-1), S(1.07262030446373284651809199168e-1), S(-1.53194377486244017527936158236e-2), S(8.27378916381402288758473766002e-3), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(6.24110958716075717114429577812e-1), S(0), S(0), S(-3.36089262944694129406857109825), S(-8.68219346841726006818189891453e-1), S(2.75920996994467083049415600797e1), S(2.01540675504778934086186788979e1), S(-4.34898841810699588477366255144e1), S(0), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(4.77662536438264365890433908527e-1), S(0), S(0), S(-2.48811461997166764192642586468), S(-5.90290826836842996371446475743e-1), S(2.12300514481811942347288949897e1), S(1.52792336328824235832596922938e1), S(-3.32882109689848629194453265587e1), S(-2.03312017085086261358222928593e-2), S(0), S(0), S(0), S(0), S(0), S(0)},
      {S(-9.3714243008598732571704021658e-1), S(0), S(0), S(5.18637242884406370830023853209), S(1.09143734899672957818500254654), S(-8.14978701074692612513997267357), S(-1.85200656599969598641566180701e1), S(2.27394870993505042818970056734e1), S(2.49360555267965238987089396762), S(-3.0467644718982195003823669022), S(0), S(0), S(0), S(0), S(0)},
      {S(2.27331014751653820792359768449), S(0), S(0), S(-1.05344954667372501984066689879e1), S(-2.00087205822486249909675718444), S(-1.79589318631187989172765950534e1), S(2.79488845294199600508499808837e1), S(-2.85899827713502369474065508674), S(-8.87285693353062954433549289258), S(1.23605671757943030647266201528e1), S(6.43392746015763530355970484046e-1), S(0), S(0), S(0), S(0)},
      {S(5.42937341165687622380535766363e-2), S(0), S(0), S(0), S(0), S(4.45031289275240888144113950566), S(1.89151789931450038304281599044), S(-5.8012039600105847814672114227), S(3.1116436695781989440891606237e-1), S(-1.52160949662516078556178806805e-1), S(2.01365400804030348374776537501e-1), S(4.47106157277725905176885569043e-2), S(0), S(0), S(0)},
      {S(5.61675022830479523392909219681e-2), S(0), S(0), S(0), S(0), S(0), S(2.53500210216624811088794765333e-1), S(-2.46239037470802489917441475441e-1), S(-1.24191423263816360469010140626e-1), S(1.5329179827876569731206322685e-1), S(8.20105229563468988491666602057e-3), S(7.56789766054569976138603589584e-3), S(-8.298e-3), S(0), S(0)},
      {S(3.18346481635021405060768473261e-2), S(0), S(0), S(0), S(0), S(2.83009096723667755288322961402e-2), S(5.35419883074385676223797384372e-2), S(-5.49237485713909884646569340306e-2), S(0), S(0), S(-1.08347328697249322858509316994e-4), S(3.82571090835658412954920192323e-4), S(-3.40465008687404560802977114492e-4), S(1.41312443674632500278074618366e-1), S(0)},
      {S(-4.28896301583791923408573538692e-1), S(0), S(0), S(0), S(0), S(-4.69762141536116384314449447206), S(7.68342119606259904184240953878), S(4.06898981839711007970213554331), S(3.56727187455281109270669543021e-1), S(0), S(0), S(0), S(-1.39902416515901462129418009734e-3), S(2.9475147891527723389556272149), S(-9.15095847217987001081870187138)}};
  static constexpr S e3adj[12] = {S(0.244094488188976377952755905512), S(0), S(0), S(0), S(0), S(0), S(0), S(0), S(0.733846688281611857341361741547), S(0), S(0), S(0.220588235294117647058823529412e-1)};
  static constexpr S e5[12] = {S(0.1312004499419488073250102996e-1), S(0), S(0), S(0), S(0), S(-0.1225156446376204440720569753e+1), S(-0.4957589496572501915214079952), S(0.1664377182454986536961530415e+1), S(-0.3503288487499736816886487290), S(0.3341791187130174790297318841), S(0.8192320648511571246570742613e-1), S(-0.2235530786388629525884427845e-1)};
  static constexpr S d[4][16] = {
      {S(-0.84289382761090128651353491142e+1), S(0), S(0), S(0), S(0), S(0.56671495351937776962531783590), S(-0.30689499459498916912797304727e+1), S(0.23846676565120698287728149680e+1), S(0.21170345824450282767155149946e+1), S(-0.87139158377797299206789907490), S(0.22404374302607882758541771650e+1), S(0.63157877876946881815570249290), S(-0.88990336451333310820698117400e-1), S(0.18148505520854727256656404962e+2), S(-0.91946323924783554000451984436e+1), S(-0.44360363875948939664310572000e+1)},
      {S(0.10427508642579134603413151009e+2), S(0), S(0), S(0), S(0), S(0.24228349177525818288430175319e+3), S(0.16520045171727028198505394887e+3), S(-0.37454675472269020279518312152e+3), S(-0.22113666853125306036270938578e+2), S(0.77334326684722638389603898808e+1), S(-0.30674084731089398182061213626e+2), S(-0.93321305264302278729567221706e+1), S(0.15697238121770843886131091075e+2), S(-0.31139403219565177677282850411e+2), S(-0.93529243588444783865713862664e+1), S(0.35816841486394083752465898540e+2)},
      {S(0.19985053242002433820987653617e+2), S(0), S(0), S(0), S(0), S(-0.38703730874935176555105901742e+3), S(-0.18917813819516756882830838328e+3), S(0.52780815920542364900561016686e+3), S(-0.11573902539959630126141871134e+2), S(0.68812326946963000169666922661e+1), S(-0.10006050966910838403183860980e+1), S(0.77771377980534432092869265740), S(-0.27782057523535084065932004339e+1), S(-0.60196695231264120758267380846e+2), S(0.84320405506677161018159903784e+2), S(0.11992291136182789328035130030e+2)},
      {S(-0.25693933462703749003312586129e+2), S(0), S(0), S(0), S(0), S(-0.15418974869023643374053993627e+3), S(-0.23152937917604549567536039109e+3), S(0.35763911791061412378285349910e+3), S(0.93405324183624310003907691704e+2), S(-0.37458323136451633156875139351e+2), S(0.10409964950896230045147246184e+3), S(0.29840293426660503123344363579e+2), S(-0.43533456590011143754432175058e+2), S(0.96324553959188282948394950600e+2), S(-0.39177261675615439165231486172e+2), S(-0.14972683625798562581422125276e+3)}};


  // err3 = sum_j (b_j - e3adj_j) k_j (the 3rd-order estimate; e3adj: Hairer's bhh1..3)
};
}  // namespace dop853_detail

namespace explicit_rk_detail {
/// Hairer's stiffness test (DOP853's and DOPRI5's): |h lambda| estimated from two evaluations at
/// t + h; 15 estimates above the method's limit, without 6 below in between, mean the step is held
/// by stability, not by accuracy.
template <typename Scalar>
struct StiffnessTest {
  int iasti = 0, nonsti = 0;
  bool stiff = false;
  Scalar t = 0, hlamb = 0;  // where it fired; the last estimate

  /// After an accepted step h from t0 (the accepted_count-th): f at the new point minus f at y1
  /// (squared norm stnum) against the new point minus y1 (stden), tested every `interval` steps
  /// and on every step once an estimate was above `limit`.
  template <typename S>
  void after_step(long accepted_count, long interval, S t0, S h, S stnum, S stden, double limit) noexcept {
    using std::abs;
    using std::sqrt;
    if (!(accepted_count % interval == 0 || iasti > 0)) return;
    if (stden > S(0)) hlamb = abs(h) * sqrt(stnum / stden);
    if (hlamb > S(limit)) {
      nonsti = 0;
      if (++iasti == 15 && !stiff) {
        stiff = true;
        t = t0 + h;
      }
    } else if (++nonsti == 6) {
      iasti = 0;
    }
  }
  void restart() noexcept { iasti = nonsti = 0; }
};

}  // namespace explicit_rk_detail

/// DOP853 on x' = f(t, x), f(t, x, dx) writing dx. State: an Eigen column vector (fixed size,
/// fixed capacity, or dynamic: then the constructor allocates the workspace, and nothing after).
/// Per-component absolute tolerances; the error norm is Hairer's (an RMS of the 5th-order estimate
/// corrected by the 3rd-order one).
template <typename F, typename State>
class Dop853 : public one_step_detail::Core<State> {
  using Base = one_step_detail::Core<State>;
  using Base::atol_, Base::t_, Base::t_old_, Base::h_, Base::h_last_, Base::x_, Base::x_old_, Base::work_;

 public:
  using Scalar = typename State::Scalar;
  static constexpr bool nothrow = detail::rhs_nothrow_v<F, Scalar, State>;
  static constexpr const char* name = "dop853";
  static constexpr double stiffness_limit = 6.1;  ///< |h lambda| beyond which a tested step counts as stiff

  Dop853(F f, Scalar t0, const State& x0, const State& atol, const Dop853Options<Scalar>& opt)
      : Base(x0, atol), f_(std::move(f)), opt_(opt), fx_(x0), tmp_(x0), y11_(x0) {
    for (State& k : K_) k = x0;
    for (State& d : D_) d = x0;
    reinit(t0, x0);
    --stats_.restarts;
  }

  /// Restarts at (t0, x0): a new derivative and first-step guess; the dense output is dropped.
  void reinit(Scalar t0, const State& x0) noexcept(nothrow) {
    this->start(t0, x0);
    f_(t_, x_, fx_);
    ++stats_.rhs_evals;
    if (opt_.guess_first_step) {
      h_ = one_step_detail::initial_step(f_, t_, x_, fx_, atol_, opt_.rtol, opt_.max_step, Scalar(8), tmp_, K_[1]);
      ++stats_.rhs_evals;
    } else {
      h_ = opt_.first_step;
    }
    dense_ready_ = false;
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
    using T = dop853_detail::Tableau<Scalar>;
    const Eigen::Index n = x_.size();
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    bool rejected = false, nan_seen = false;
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
      K_[0] = fx_;
      for (int st = 1; st < 12; ++st) {
        stage_argument(st, x_, h);
        f_(t_ + T::c[st] * h, tmp_, K_[st]);
      }
      stats_.rhs_evals += 11;
      y11_ = tmp_;  // the argument of the last stage (c = 1), for the stiffness test
      // x_new into tmp_, and the two error estimates, in one pass
      Scalar err5 = 0, err3 = 0;
      {
        const Scalar *k0 = K_[0].data(), *k5 = K_[5].data(), *k6 = K_[6].data(), *k7 = K_[7].data(),
                     *k8 = K_[8].data(), *k9 = K_[9].data(), *k10 = K_[10].data(), *k11 = K_[11].data();
        for (Eigen::Index i = 0; i < n; ++i) {
          const Scalar inc8 = T::a[12][0] * k0[i] + T::a[12][5] * k5[i] + T::a[12][6] * k6[i] + T::a[12][7] * k7[i] +
                              T::a[12][8] * k8[i] + T::a[12][9] * k9[i] + T::a[12][10] * k10[i] +
                              T::a[12][11] * k11[i];
          const Scalar e5 = T::e5[0] * k0[i] + T::e5[5] * k5[i] + T::e5[6] * k6[i] + T::e5[7] * k7[i] +
                            T::e5[8] * k8[i] + T::e5[9] * k9[i] + T::e5[10] * k10[i] + T::e5[11] * k11[i];
          const Scalar e3 = inc8 - T::e3adj[0] * k0[i] - T::e3adj[8] * k8[i] - T::e3adj[11] * k11[i];
          const Scalar xn = x_(i) + h * inc8;
          tmp_(i) = xn;
          const Scalar sk = atol_(i) + opt_.rtol * max(abs(x_(i)), abs(xn));
          err5 += (e5 / sk) * (e5 / sk);
          err3 += (e3 / sk) * (e3 / sk);
        }
      }
      Scalar deno = err5 + Scalar(0.01) * err3;
      if (!(deno > Scalar(0))) deno = Scalar(1);
      Scalar err = abs(h) * err5 * sqrt(Scalar(1) / (static_cast<Scalar>(n) * deno));
      bool accept = err <= Scalar(1);
      if (!(err == err) || !(err < std::numeric_limits<Scalar>::infinity())) {  // NaN or inf
        nan_seen = true;
        accept = false;
        err = std::numeric_limits<Scalar>::infinity();
      }
      const Scalar fac11 = pow(err, Scalar(0.125));
      if (accept) {
        f_(t_ + h, tmp_, K_[12]);  // the derivative at the new point (first stage of the next step)
        ++stats_.rhs_evals;
        if (!K_[12].allFinite()) {
          nan_seen = true;
          accept = false;
        }
      }
      if (!accept) {
        // Hairer: h_new = h / min(1 / fac1, fac11 / safe), fac1 = 0.333
        h_ = h / min(Scalar(1) / Scalar(0.333), fac11 / Scalar(0.9));
        if (stats_.accepted >= 1) ++stats_.rejected;
        rejected = true;
        continue;
      }
      ++stats_.accepted;
      // the step is accepted either way; the caller decides on a stiff status (the last two
      // evaluations at t + h: f(x_new) - f(y11) against x_new - y11)
      stiffness_.after_step(stats_.accepted, opt_.stiffness_test_interval, t_, h, (K_[12] - K_[11]).squaredNorm(),
                            (tmp_ - y11_).squaredNorm(), stiffness_limit);
      this->commit_step(last ? t_stop : t_ + h, tmp_);
      fx_ = K_[12];
      dense_ready_ = false;
      // h_new = h / clamp(fac11 / safe, 1 / fac2, 1 / fac1), fac2 = 6
      Scalar hnew = h / max(Scalar(1) / Scalar(6), min(Scalar(1) / Scalar(0.333), fac11 / Scalar(0.9)));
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

  /// x(t) for t in [t_old(), t()] from the 7th-order dense output of the last step (3 more
  /// right-hand sides the first time it is asked for within a step); x itself at t().
  void interpolate(Scalar t, State& out) noexcept(nothrow) {
    Scalar th;
    if (this->end_point(t, out, th)) return;
    if (!dense_ready_) build_dense();
    const Scalar th1 = Scalar(1) - th;
    const Eigen::Index n = x_.size();
    for (Eigen::Index i = 0; i < n; ++i)
      out(i) = x_old_(i) +
               th * (D_[0](i) + th1 * (D_[1](i) + th * (D_[2](i) + th1 * (D_[3](i) +
                                                                         th * (D_[4](i) + th1 * (D_[5](i) + th * D_[6](i)))))));
  }

  const State& derivative() const noexcept { return fx_; }  ///< f(t(), state())
  const Dop853Stats& stats() const noexcept { return stats_; }
  bool stiff() const noexcept { return stiffness_.stiff; }        ///< the stiffness test has fired
  Scalar stiff_time() const noexcept { return stiffness_.t; }      ///< where it fired
  Scalar stiffness_estimate() const noexcept { return stiffness_.hlamb; }  ///< the last |h lambda| measured

 private:
  // tmp_ = base + h sum_j a[s][j] k_j over the nonzero a[s][j] only, one pass over the components
  // (written out per stage so that each component's sum is one expression the compiler pipelines).
  void stage_argument(int s, const State& base, Scalar h) noexcept {
    using T = dop853_detail::Tableau<Scalar>;
    const Eigen::Index n = base.size();
    const Scalar* b = base.data();
    Scalar* y = tmp_.data();
    switch (s) {
      case 1: {
        const Scalar* k0 = K_[0].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[1][0] * k0[i]);
        break;
      }
      case 2: {
        const Scalar* k0 = K_[0].data(); const Scalar* k1 = K_[1].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[2][0] * k0[i] + T::a[2][1] * k1[i]);
        break;
      }
      case 3: {
        const Scalar* k0 = K_[0].data(); const Scalar* k2 = K_[2].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[3][0] * k0[i] + T::a[3][2] * k2[i]);
        break;
      }
      case 4: {
        const Scalar* k0 = K_[0].data(); const Scalar* k2 = K_[2].data(); const Scalar* k3 = K_[3].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[4][0] * k0[i] + T::a[4][2] * k2[i] + T::a[4][3] * k3[i]);
        break;
      }
      case 5: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[5][0] * k0[i] + T::a[5][3] * k3[i] + T::a[5][4] * k4[i]);
        break;
      }
      case 6: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[6][0] * k0[i] + T::a[6][3] * k3[i] + T::a[6][4] * k4[i] + T::a[6][5] * k5[i]);
        break;
      }
      case 7: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[7][0] * k0[i] + T::a[7][3] * k3[i] + T::a[7][4] * k4[i] + T::a[7][5] * k5[i] + T::a[7][6] * k6[i]);
        break;
      }
      case 8: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[8][0] * k0[i] + T::a[8][3] * k3[i] + T::a[8][4] * k4[i] + T::a[8][5] * k5[i] + T::a[8][6] * k6[i] + T::a[8][7] * k7[i]);
        break;
      }
      case 9: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k8 = K_[8].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[9][0] * k0[i] + T::a[9][3] * k3[i] + T::a[9][4] * k4[i] + T::a[9][5] * k5[i] + T::a[9][6] * k6[i] + T::a[9][7] * k7[i] + T::a[9][8] * k8[i]);
        break;
      }
      case 10: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k8 = K_[8].data(); const Scalar* k9 = K_[9].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[10][0] * k0[i] + T::a[10][3] * k3[i] + T::a[10][4] * k4[i] + T::a[10][5] * k5[i] + T::a[10][6] * k6[i] + T::a[10][7] * k7[i] + T::a[10][8] * k8[i] + T::a[10][9] * k9[i]);
        break;
      }
      case 11: {
        const Scalar* k0 = K_[0].data(); const Scalar* k3 = K_[3].data(); const Scalar* k4 = K_[4].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k8 = K_[8].data(); const Scalar* k9 = K_[9].data(); const Scalar* k10 = K_[10].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[11][0] * k0[i] + T::a[11][3] * k3[i] + T::a[11][4] * k4[i] + T::a[11][5] * k5[i] + T::a[11][6] * k6[i] + T::a[11][7] * k7[i] + T::a[11][8] * k8[i] + T::a[11][9] * k9[i] + T::a[11][10] * k10[i]);
        break;
      }
      case 13: {
        const Scalar* k0 = K_[0].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k8 = K_[8].data(); const Scalar* k9 = K_[9].data(); const Scalar* k10 = K_[10].data(); const Scalar* k11 = K_[11].data(); const Scalar* k12 = K_[12].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[13][0] * k0[i] + T::a[13][6] * k6[i] + T::a[13][7] * k7[i] + T::a[13][8] * k8[i] + T::a[13][9] * k9[i] + T::a[13][10] * k10[i] + T::a[13][11] * k11[i] + T::a[13][12] * k12[i]);
        break;
      }
      case 14: {
        const Scalar* k0 = K_[0].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k10 = K_[10].data(); const Scalar* k11 = K_[11].data(); const Scalar* k12 = K_[12].data(); const Scalar* k13 = K_[13].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[14][0] * k0[i] + T::a[14][5] * k5[i] + T::a[14][6] * k6[i] + T::a[14][7] * k7[i] + T::a[14][10] * k10[i] + T::a[14][11] * k11[i] + T::a[14][12] * k12[i] + T::a[14][13] * k13[i]);
        break;
      }
      case 15: {
        const Scalar* k0 = K_[0].data(); const Scalar* k5 = K_[5].data(); const Scalar* k6 = K_[6].data(); const Scalar* k7 = K_[7].data(); const Scalar* k8 = K_[8].data(); const Scalar* k12 = K_[12].data(); const Scalar* k13 = K_[13].data(); const Scalar* k14 = K_[14].data();
        for (Eigen::Index i = 0; i < n; ++i) y[i] = b[i] + h * (T::a[15][0] * k0[i] + T::a[15][5] * k5[i] + T::a[15][6] * k6[i] + T::a[15][7] * k7[i] + T::a[15][8] * k8[i] + T::a[15][12] * k12[i] + T::a[15][13] * k13[i] + T::a[15][14] * k14[i]);
        break;
      }
      default: break;
    }
  }

  void build_dense() noexcept(nothrow) {
    using T = dop853_detail::Tableau<Scalar>;
    const Scalar h = h_last_;
    for (int st = 13; st < 16; ++st) {
      stage_argument(st, x_old_, h);
      f_(t_old_ + T::c[st] * h, tmp_, K_[st]);
    }
    stats_.rhs_evals += 3;
    ++stats_.dense_steps;
    const Eigen::Index n = x_.size();
    const Scalar *k0 = K_[0].data(), *k5 = K_[5].data(), *k6 = K_[6].data(), *k7 = K_[7].data(), *k8 = K_[8].data(),
                 *k9 = K_[9].data(), *k10 = K_[10].data(), *k11 = K_[11].data(), *k12 = K_[12].data(),
                 *k13 = K_[13].data(), *k14 = K_[14].data(), *k15 = K_[15].data();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar dx = x_(i) - x_old_(i);
      D_[0](i) = dx;
      D_[1](i) = h * k0[i] - dx;
      D_[2](i) = Scalar(2) * dx - h * (k12[i] + k0[i]);
      for (int r = 0; r < 4; ++r) {
        const Scalar* d = T::d[r];
        D_[3 + r](i) = h * (d[0] * k0[i] + d[5] * k5[i] + d[6] * k6[i] + d[7] * k7[i] + d[8] * k8[i] + d[9] * k9[i] +
                            d[10] * k10[i] + d[11] * k11[i] + d[12] * k12[i] + d[13] * k13[i] + d[14] * k14[i] +
                            d[15] * k15[i]);
      }
    }
    dense_ready_ = true;
  }

  F f_;
  Dop853Options<Scalar> opt_;
  State fx_, tmp_, y11_;
  State K_[16];  // the stages of the last step: 0-11 the method's, 12 f(t + h, x_new), 13-15 the dense output's
  State D_[7];   // the dense output's coefficients
  bool dense_ready_ = false;
  explicit_rk_detail::StiffnessTest<Scalar> stiffness_;
  Dop853Stats stats_;
};

}  // namespace frictionctl
