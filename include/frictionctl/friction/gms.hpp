// Generalized Maxwell-slip friction, GMS (Al-Bender, Lampaert, Swevers 2005): n Maxwell-slip
// elements whose slip level follows a Stribeck curve and whose force relaxes towards it in slip.
//
//   s(v)    = Fc + (Fs - Fc) exp(-(|v|/vs)^ds)                 (the Stribeck curve)
//   stick:  dF_i/dt = k_i v,  until sign(v) F_i reaches alpha_i s(v); then the element slips
//   slip:   dF_i/dt = C (m_i alpha_i - F_i / s(v)),  m_i = the sign of v when the slip began,
//           until the velocity goes through zero; then the element sticks again
//   F       = sum_i F_i + (sigma1 / K) sum_i dF_i/dt + sigma2 v,   K = sum_i k_i
//
// alpha_i > 0 with sum alpha_i = 1, so that steady sliding gives F = s(v) sign(v) + sigma2 v.
// The papers write the slip law for v > 0 as sign(v) C (alpha_i - F_i / s(v)); with m_i in place
// of sign(v) inside the bracket it is the same law made odd in v (for v < 0 the element force
// approaches -alpha_i s(v)), and it stays smooth while a root finder locates the velocity reversal.
// sigma1 / K is the element damping sigma_i / k_i of the paper taken equal for all elements, so
// that sigma1 is the total damping of the fully stuck contact (as LuGre's sigma1).
//
// The stick/slip mode of each element is part of the state: z = [F_1, m_1, F_2, m_2, ...] with
// m_i in {-1, 0, +1} (0: sticking), read as the nearest of the three (an integrator may carry a
// mode as 1e-40 instead of 0). The modes change only at events, never by integration
// (their derivative is 0): whoever integrates the state calls settle(z, v) after each step, or at
// the roots of mode_roots(z, v), which is what frictionctl's simulators do; advance() does it
// itself. N is the capacity; elements n..N-1 (beyond the parameters' length) stay at zero.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/friction/maxwell_slip.hpp"

namespace frictionctl {

template <typename Scalar = double, int N = 4>
struct GmsParams {
  static_assert(N >= 1, "at least one element");
  static constexpr int capacity = N;
  using Array = BoundedVec<Scalar, N>;
  Array k = friction_detail::default_stiffness<Scalar, N>();  ///< element stiffnesses [N/m]
  Array alpha = friction_detail::default_share<Scalar, N>();  ///< element shares of s(v) [-], sum 1
  Scalar C = Scalar(20.0);     ///< attraction parameter of the slip law [N/s]
  Scalar Fc = Scalar(1.0);     ///< Coulomb level of the Stribeck curve [N]
  Scalar Fs = Scalar(1.5);     ///< static level of the Stribeck curve [N], Fs >= Fc
  Scalar vs = Scalar(1e-3);    ///< Stribeck velocity [m/s]
  Scalar ds = Scalar(2.0);     ///< Stribeck exponent [-]
  Scalar sigma1 = Scalar(0.0); ///< damping of the stuck contact [N s/m]
  Scalar sigma2 = Scalar(0.4); ///< viscous coefficient [N s/m]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("k", "N/m", "element stiffnesses k_i (1 to the capacity, as many as alpha)"), s.k);
    f(field::positive("alpha", "-", "element shares alpha_i of the Stribeck curve, summing to 1"), s.alpha);
    f(field::positive("C", "N/s", "attraction parameter: rate of the slip law (frictional lag s(v)/C)"), s.C);
    f(field::positive("Fc", "N", "Coulomb level of the Stribeck curve"), s.Fc);
    f(field::positive("Fs", "N", "static level of the Stribeck curve, >= Fc"), s.Fs);
    f(field::positive("vs", "m/s", "Stribeck velocity"), s.vs);
    f(field::positive("ds", "-", "Stribeck exponent"), s.ds);
    f(field::nonneg("sigma1", "N s/m", "damping of the stuck contact, shared by the elements as k_i/K"), s.sigma1);
    f(field::nonneg("sigma2", "N s/m", "viscous friction coefficient"), s.sigma2);
  }

  ParamError validate() const noexcept {
    using std::abs;
    ParamError e = friction_detail::element_sizes(k, alpha, "len(alpha)");
    if (!e.ok()) return e;
    e = check_fields(*this);
    if (!e.ok()) return e;
    e = require(Fs >= Fc, "Fs", "must be >= Fc", static_cast<double>(Fs));
    if (!e.ok()) return e;
    const double sum = static_cast<double>(alpha.sum());
    if (!(abs(sum - 1.0) <= 1e-6)) return {"sum(alpha)", "must be 1 (within 1e-6)", sum};
    return {};
  }
};

/// GMS model with up to N elements; state [F_1, m_1, ..., F_N, m_N] (element forces [N], modes).
template <typename Scalar = double, int N = 4>
class Gms {
 public:
  using scalar_type = Scalar;
  using Params = GmsParams<Scalar, N>;
  static constexpr int capacity = N;
  static constexpr int nz = 2 * N;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "gms";
  /// Trace names of the states: F1, m1, F2, m2, ...
  static constexpr int states_per_element = 2;
  static constexpr const char* element_states[2] = {"F", "m"};
  /// Root functions of mode_roots(): one per element.
  static constexpr int n_roots = N;

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  Gms() = default;
  explicit Gms(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  int elements() const noexcept { return static_cast<int>(p_.k.size()); }
  int active_states() const noexcept { return 2 * elements(); }

  /// The mode a state component stands for: -1, 0 (sticking) or +1, the nearest of the three.
  static Scalar mode_of(Scalar m) noexcept {
    return m > Scalar(0.5) ? Scalar(1) : (m < Scalar(-0.5) ? Scalar(-1) : Scalar(0));
  }

  /// The Stribeck curve s(v) > 0.
  Scalar s(Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    using std::pow;
    return p_.Fc + (p_.Fs - p_.Fc) * exp(-pow(abs(v) / p_.vs, p_.ds));
  }

  /// ds/dv; 0 at v = 0 (where it is infinite for ds < 1).
  Scalar ds_dv(Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    using std::pow;
    if (v == Scalar(0)) return Scalar(0);
    const Scalar r = abs(v) / p_.vs;
    return -(p_.Fs - p_.Fc) * exp(-pow(r, p_.ds)) * p_.ds * pow(r, p_.ds - Scalar(1)) * sign(v) / p_.vs;
  }

  State dz(const State& z, Scalar v) const noexcept {
    State d = State::Zero();
    const Scalar sv = s(v);
    for (int i = 0; i < elements(); ++i) d(2 * i) = rate(i, z(2 * i), z(2 * i + 1), v, sv);
    return d;
  }

  Scalar force(const State& z, Scalar v, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    const Scalar sv = s(v);
    Scalar F = p_.sigma2 * v, dsum = Scalar(0);
    for (int i = 0; i < elements(); ++i) {
      F += z(2 * i);
      dsum += rate(i, z(2 * i), z(2 * i + 1), v, sv);
    }
    return F + damping_per_rate() * dsum;
  }

  /// The force with dz/dt given instead of evaluated from z: what the simulator writes to the
  /// trace, with the integrator's interpolated rate at the output time. Evaluated from z, sigma1
  /// dz/dt would amplify z's relative error by about sigma0 |v| / g(v) (1e8 and more at speed on
  /// the motor's defaults); the interpolated rate carries only the solver's error (docs/friction.md).
  Scalar force_at_rate(const State& z, const State& dz, Scalar v) const noexcept {
    Scalar F = p_.sigma2 * v, dsum = Scalar(0);
    for (int i = 0; i < elements(); ++i) {
      F += z(2 * i);
      dsum += dz(2 * i);
    }
    return F + damping_per_rate() * dsum;
  }

  /// Steady sliding: every element slips at alpha_i s(v), F = s(v) sign(v) + sigma2 v.
  Scalar steady_force(Scalar v) const noexcept { return s(v) * sign(v) + p_.sigma2 * v; }

  State steady_state(Scalar v) const noexcept {
    State z = State::Zero();
    for (int i = 0; i < elements(); ++i) {
      z(2 * i) = p_.alpha(i) * s(v) * sign(v);
      z(2 * i + 1) = sign(v);
    }
    return z;
  }

  /// Element forces range over alpha_i Fs; modes and unused states 1.
  State state_scale() const noexcept {
    State sc = State::Ones();
    for (int i = 0; i < elements(); ++i) sc(2 * i) = p_.alpha(i) * p_.Fs;
    return sc;
  }

  /// g_i crossing zero downwards at element i's next mode change: a sticking element reaching
  /// its slip level (alpha_i s(v) - |F_i|), a slipping one at the velocity reversal (m_i v).
  void mode_roots(const State& z, Scalar v, Scalar* g) const noexcept {
    using std::abs;
    const Scalar sv = s(v);
    for (int i = 0; i < N; ++i) {
      if (i >= elements()) {
        g[i] = Scalar(1);
      } else if (mode_of(z(2 * i + 1)) == Scalar(0)) {
        g[i] = p_.alpha(i) * sv - abs(z(2 * i));
      } else {
        g[i] = mode_of(z(2 * i + 1)) * v;
      }
    }
  }

  /// Re-decides the modes at (z, v): a slipping element whose velocity has reversed sticks; a
  /// sticking one whose force has reached its slip level in the direction of motion slips, with
  /// its force set to that level (where the transition happens; a fixed-step integrator
  /// overshoots it by up to one step). Returns whether any mode changed.
  bool settle(State& z, Scalar v) const noexcept {
    const Scalar sgn = sign(v);
    bool changed = false;
    for (int i = 0; i < elements(); ++i) {
      Scalar& F = z(2 * i);
      Scalar& m = z(2 * i + 1);
      const Scalar m0 = mode_of(m);
      Scalar mode = m0;
      if (mode != Scalar(0) && mode * sgn < Scalar(0)) mode = Scalar(0);
      if (mode == Scalar(0) && sgn != Scalar(0)) {
        const Scalar level = p_.alpha(i) * s(v);
        if (sgn * F >= level * (Scalar(1) - Scalar(16) * Eigen::NumTraits<Scalar>::epsilon())) {
          mode = sgn;
          F = sgn * level;
        }
      }
      changed = changed || mode != m0;
      m = mode;
    }
    return changed;
  }

  /// Exact after time h at constant v, modes included: a sticking element moves linearly until it
  /// reaches its slip level, a slipping one relaxes exponentially towards m_i alpha_i s(v) at the
  /// rate C / s(v), a reversal makes it stick first.
  State advance(const State& z, Scalar v, Scalar h) const noexcept {
    using std::abs;
    using std::exp;
    State out = z;
    settle(out, v);
    if (!(h > Scalar(0))) return out;  // (settle wrote every mode as exactly -1, 0 or +1)
    const Scalar sgn = sign(v), sv = s(v);
    for (int i = 0; i < elements(); ++i) {
      Scalar& F = out(2 * i);
      Scalar& m = out(2 * i + 1);
      if (m == Scalar(0)) {
        if (sgn == Scalar(0)) continue;
        const Scalar level = p_.alpha(i) * sv;
        const Scalar tau = (level - sgn * F) / (p_.k(i) * abs(v));
        if (tau >= h) {
          F += p_.k(i) * v * h;
        } else {  // slips for the rest of the step, at its fixed point alpha_i s(v)
          F = sgn * level;
          m = sgn;
        }
      } else {
        const Scalar target = m * p_.alpha(i) * sv;
        F = target + (F - target) * exp(-p_.C * h / sv);
      }
    }
    return out;
  }

  /// Derivatives within the current modes (the modes are constant between events: their rows and
  /// columns are 0).
  Partials partials(const State& z, Scalar v) const noexcept {
    Partials P;
    P.ddz_dz.setZero();
    P.ddz_dv.setZero();
    P.dF_dz.setZero();
    const Scalar sv = s(v), dsv = ds_dv(v), beta = damping_per_rate();
    Scalar drate_dv = Scalar(0);
    for (int i = 0; i < elements(); ++i) {
      const int j = 2 * i;
      if (mode_of(z(j + 1)) == Scalar(0)) {
        P.ddz_dv(j) = p_.k(i);
      } else {
        P.ddz_dz(j, j) = -p_.C / sv;
        P.ddz_dv(j) = p_.C * z(j) * dsv / (sv * sv);
      }
      P.dF_dz(0, j) = Scalar(1) + beta * P.ddz_dz(j, j);
      drate_dv += P.ddz_dv(j);
    }
    P.dF_dv = p_.sigma2 + beta * drate_dv;
    return P;
  }

 private:
  Scalar rate(int i, Scalar F, Scalar m, Scalar v, Scalar sv) const noexcept {
    const Scalar mode = mode_of(m);
    if (mode == Scalar(0)) return p_.k(i) * v;
    return p_.C * (mode * p_.alpha(i) - F / sv);
  }

  /// sigma1 / K: the damping force per unit of sum dF_i/dt.
  Scalar damping_per_rate() const noexcept {
    if (!(p_.sigma1 > Scalar(0))) return Scalar(0);
    return p_.sigma1 / p_.k.sum();
  }

  Params p_{};
};

/// GMS with the run-time element count of loop descriptions and Python (up to kElementCapacity).
template <typename Scalar = double>
using GmsN = Gms<Scalar, kElementCapacity>;

}  // namespace frictionctl
