// Maxwell-slip friction (Lampaert, Al-Bender, Swevers 2003): n elasto-slide elements in parallel.
// Element i is a spring of stiffness k_i holding a block that slips when the spring force reaches
// its saturation level W_i. The state is the element forces F_i:
//
//   dF_i/dt = k_i v     while sign(v) F_i < W_i      (the block sticks, the spring deforms)
//   dF_i/dt = 0         while sign(v) F_i >= W_i     (the block slips at |F_i| = W_i)
//   F       = sum_i F_i + sigma2 v
//
// The law is rate independent (time enters only through the displacement), and its hysteresis has
// non-local memory: a minor loop closes where it began (return-point memory) and the force then
// continues on the branch it left. Which elements slip follows from the state alone, so the
// right-hand side needs no mode bookkeeping.
//
// N is the capacity (the plant state holds N forces); the parameters hold n <= N elements, the
// states of elements n..N-1 stay at zero.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

namespace friction_detail {
/// The default element set of the multi-element models: n = min(N, 4) elements sharing the total
/// level 1.5 N equally, element i (from 1) saturating at a displacement of i/n * 3e-5 m, i.e.
/// k_i = 5e4 / i N/m. The initial stiffness sum k_i is then about 1e5 N/m (for n = 4: 1.04e5),
/// LuGre's default sigma0, and every element slips beyond 3e-5 m = 2 Fs / sigma0.
template <typename Scalar, int N>
BoundedVec<Scalar, N> default_stiffness() noexcept {
  constexpr int n = N < 4 ? N : 4;
  BoundedVec<Scalar, N> k(n);
  for (int i = 0; i < n; ++i) k(i) = Scalar(5e4) / Scalar(i + 1);
  return k;
}
template <typename Scalar, int N>
BoundedVec<Scalar, N> default_share() noexcept {
  constexpr int n = N < 4 ? N : 4;
  return BoundedVec<Scalar, N>::Constant(n, Scalar(1) / Scalar(n));
}

/// The size rules every element array shares: at least one element, the same count as `k`.
template <typename A, typename B>
ParamError element_sizes(const A& k, const B& other, const char* other_len) noexcept {
  if (k.size() < 1) return {"len(k)", "must be >=", 0.0, 1.0};
  if (other.size() != k.size())
    return {other_len, "must equal len(k) =", static_cast<double>(other.size()), static_cast<double>(k.size())};
  return {};
}
}  // namespace friction_detail

template <typename Scalar = double, int N = 4>
struct MaxwellSlipParams {
  static_assert(N >= 1, "at least one element");
  static constexpr int capacity = N;
  using Array = BoundedVec<Scalar, N>;
  Array k = friction_detail::default_stiffness<Scalar, N>();  ///< element stiffnesses [N/m]
  Array W = friction_detail::default_share<Scalar, N>() * Scalar(1.5);  ///< saturation levels [N]
  Scalar sigma2 = Scalar(0.0);  ///< viscous coefficient [N s/m]; 0 keeps the law rate independent

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("k", "N/m", "element stiffnesses k_i (1 to the capacity, as many as W)"), s.k);
    f(field::positive("W", "N", "element saturation (slip) forces W_i"), s.W);
    f(field::nonneg("sigma2", "N s/m", "viscous friction coefficient"), s.sigma2);
  }

  ParamError validate() const noexcept {
    ParamError e = friction_detail::element_sizes(k, W, "len(W)");
    return e.ok() ? check_fields(*this) : e;
  }
};

/// Maxwell-slip model with up to N elements; the state is the element forces [N].
template <typename Scalar = double, int N = 4>
class MaxwellSlip {
 public:
  using scalar_type = Scalar;
  using Params = MaxwellSlipParams<Scalar, N>;
  static constexpr int capacity = N;
  static constexpr int nz = N;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "maxwell-slip";
  /// Trace names of the states: F1, F2, ... (one per element).
  static constexpr int states_per_element = 1;
  static constexpr const char* element_states[1] = {"F"};

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  MaxwellSlip() = default;
  explicit MaxwellSlip(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Number of elements n (the parameters' length).
  int elements() const noexcept { return static_cast<int>(p_.k.size()); }
  /// States in use: the first n of the N.
  int active_states() const noexcept { return elements(); }

  /// Total saturation sum W_i: the level of steady sliding and the largest force in pre-sliding.
  Scalar total_level() const noexcept { return p_.W.sum(); }

  State dz(const State& z, Scalar v) const noexcept {
    State d = State::Zero();
    const Scalar s = sign(v);
    for (int i = 0; i < elements(); ++i)
      if (s * z(i) < p_.W(i)) d(i) = p_.k(i) * v;
    return d;
  }

  Scalar force(const State& z, Scalar v, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    return z.head(elements()).sum() + p_.sigma2 * v;
  }

  /// In steady sliding every element slips: F = sum W_i sign(v) + sigma2 v.
  Scalar steady_force(Scalar v) const noexcept { return total_level() * sign(v) + p_.sigma2 * v; }

  State steady_state(Scalar v) const noexcept {
    State z = State::Zero();
    for (int i = 0; i < elements(); ++i) z(i) = p_.W(i) * sign(v);
    return z;
  }

  /// Element i's force ranges over [-W_i, W_i]; unused states 1 (they stay exactly 0).
  State state_scale() const noexcept {
    State s = State::Ones();
    for (int i = 0; i < elements(); ++i) s(i) = p_.W(i);
    return s;
  }

  /// Exact after time h at constant v: each sticking element's force moves by k_i v h, up to W_i.
  State advance(const State& z, Scalar v, Scalar h) const noexcept {
    State out = z;
    const Scalar s = sign(v);
    if (s == Scalar(0)) return out;
    for (int i = 0; i < elements(); ++i) {
      if (s * z(i) >= p_.W(i)) continue;
      const Scalar f = s * z(i) + p_.k(i) * v * s * h;  // the force in the direction of motion
      out(i) = s * (f < p_.W(i) ? f : p_.W(i));
    }
    return out;
  }

  /// Exact away from the saturation switch and v = 0.
  Partials partials(const State& z, Scalar v) const noexcept {
    Partials P;
    P.ddz_dz.setZero();
    P.ddz_dv.setZero();
    P.dF_dz.setZero();
    const Scalar s = sign(v);
    for (int i = 0; i < elements(); ++i) {
      P.dF_dz(0, i) = Scalar(1);
      if (s * z(i) < p_.W(i)) P.ddz_dv(i) = p_.k(i);
    }
    P.dF_dv = p_.sigma2;
    return P;
  }

 private:
  Params p_{};
};

/// The element capacity of the multi-element models as loop descriptions, the CLI and Python
/// build them (MaxwellSlipN, GmsN): up to this many elements, chosen at run time. C++ code
/// instantiates MaxwellSlip<Scalar, N> with the N it needs.
inline constexpr int kElementCapacity = 8;

template <typename Scalar = double>
using MaxwellSlipN = MaxwellSlip<Scalar, kElementCapacity>;

}  // namespace frictionctl
