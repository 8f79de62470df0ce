// Levant's robust exact differentiator of arbitrary order, with the filtering extension, in
// continuous and in discrete form.
//
// Order nd estimates f, f', ..., f^(nd) of a measured signal f whose (nd+1)-th derivative is bounded
// by L (Levant 2003). With nf > 0 filtering states in front (Levant 2018, "filtering
// differentiators"), the differentiator of total order n = nd + nf also rejects large-amplitude
// high-frequency noise; nf = 0 is the classical one. In the non-recursive form, with the chain
// c = [w_1 .. w_nf, z_0 .. z_nd] (c_j, j = 0..n) and the output error
// phi = w_1 (nf > 0) or z_0 - f (nf = 0):
//
//   c_j' = -lt_{n-j} L^((j+1)/(n+1)) sig(phi)^((n-j)/(n+1)) + c_{j+1}      j < n
//   c_n' = -lt_0 L sign(phi)
//
// where c_{j+1} stands for z_0 - f at j = nf - 1 (the last filter state integrates the output
// error). The coefficients lt_k are those of the recursive form of Levant (2003) with the standard
// sequence lambda = 1.1, 1.5, 2, 3, 5, 7, 10, 12 (Levant 2018), rewritten non-recursively:
// lt_n = lambda_n, lt_k = lambda_k lt_{k+1}^(k/(k+1)). Both forms are the same system.
//
// The discrete form (Livne and Levant 2014; Levant and Livne 2018) adds to each z_i the Taylor
// terms sum_{m=1}^{nd-i} tau^m/m! z_{i+m} of the state it estimates. The step is then exact for a
// polynomial of degree nd: on one, the only error left is the band the sign term's corrections
// keep, proportional to L and independent of the polynomial (the Euler step's error grows with
// the polynomial's coefficients instead). The accuracy keeps the continuous form's asymptotics,
// |z_i - f^(i)| = O(L tau^(nd+1-i)) without noise and O(eps^((nd+1-i)/(nd+1))) under noise of
// amplitude eps. The plain Euler step is available for comparison (taylor = false).
//
// Header-only, allocation-free, float and double, no exceptions: part of the embedded core.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

/// Highest total order nd + nf supported (the standard coefficient sequence is tabulated to 7).
inline constexpr int kMaxDifferentiatorOrder = 7;

/// Levant's standard coefficient sequence lambda_0..lambda_7 of the recursive form (Levant 2018).
template <typename Scalar>
constexpr Scalar differentiator_lambda(int k) noexcept {
  constexpr double lam[kMaxDifferentiatorOrder + 1] = {1.1, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 12.0};
  return static_cast<Scalar>(lam[k]);
}

template <typename Scalar>
struct DifferentiatorParams {
  int order = 1;       ///< nd: derivatives estimated (z_1 .. z_nd)
  int filter = 0;      ///< nf: filtering order (0: the classical differentiator)
  Scalar L = Scalar(1);  ///< bound of |f^(nd+1)| (Lipschitz constant of f^(nd))
  bool taylor = true;  ///< discrete form with the Taylor terms (false: plain explicit Euler)

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::closed("order", "-", "derivatives estimated (nd)", 1, kMaxDifferentiatorOrder), s.order);
    f(field::closed("filter", "-", "filtering order nf (0: classical differentiator); order + filter <= 7", 0,
                    kMaxDifferentiatorOrder - 1),
      s.filter);
    f(field::positive("L", "signal unit / s^(order+1)", "bound of the (order+1)-th derivative of the signal"), s.L);
    f(field::flag("taylor", "discrete form with the Taylor terms (exact on polynomials of degree order)"), s.taylor);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(order + filter <= kMaxDifferentiatorOrder, "filter", "must be <= 7 - order",
                   static_cast<double>(filter));
  }
};

template <typename Scalar>
class Differentiator {
 public:
  static constexpr int max_n = kMaxDifferentiatorOrder + 1;  ///< capacity of the chain c
  using Params = DifferentiatorParams<Scalar>;
  using Chain = Vec<Scalar, max_n>;  ///< [w_1..w_nf, z_0..z_nd], the first n + 1 entries used
  static constexpr const char* name = "levant";

  Differentiator() { configure(); }
  explicit Differentiator(const Params& p) noexcept : p_(p) { configure(); }

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }
  int order() const noexcept { return nd_; }
  int filter() const noexcept { return nf_; }
  /// Number of states, nd + nf + 1.
  int size() const noexcept { return n_ + 1; }
  /// The non-recursive coefficient lt_k (k = 0..n).
  Scalar coefficient(int k) const noexcept { return lt_[k]; }

  /// Starts on f0 with every derivative estimate 0 and the filter states at rest.
  void reset(Scalar f0) noexcept {
    c_.setZero();
    c_(nf_) = f0;
  }
  /// Starts on given estimates f, f', ..., f^(nd) (derivs has nd + 1 entries), filters at rest.
  template <typename V>
  void reset_to(const V& derivs) noexcept {
    c_.setZero();
    for (int i = 0; i <= nd_; ++i) c_(nf_ + i) = derivs(i);
  }

  /// z_i, the estimate of f^(i) (i = 0..nd).
  Scalar estimate(int i) const noexcept { return c_(nf_ + i); }
  const Chain& state() const noexcept { return c_; }
  void set_state(const Chain& c) noexcept { c_ = c; }

  /// Continuous form: dc/dt of the chain c for the measured value f (the first size() entries).
  void deriv(const Chain& c, Scalar f, Chain& dc) const noexcept {
    const Scalar phi = error(c, f);
    dc.setZero();
    for (int j = 0; j <= n_; ++j) {
      Scalar next = Scalar(0);
      if (j < n_) next = (j == nf_ - 1) ? c(j + 1) - f : c(j + 1);
      dc(j) = correction(j, phi) + next;
    }
  }

  /// Discrete form: takes the sample f of time t_k and advances the estimates to t_k + tau.
  /// (Before the call, estimate(i) is the estimate at t_k, from the samples before it.)
  void step(Scalar f, Scalar tau) noexcept {
    const Scalar phi = error(c_, f);
    Chain nx = c_;
    const int nf = nf_, nd = nd_;
    for (int j = 0; j < nf; ++j) {
      const Scalar next = (j == nf - 1) ? c_(j + 1) - f : c_(j + 1);
      nx(j) = c_(j) + tau * (correction(j, phi) + next);
    }
    for (int i = 0; i <= nd; ++i) {
      const int j = nf + i;
      Scalar drift = Scalar(0);
      if (p_.taylor) {
        Scalar term = Scalar(1);
        for (int m = 1; m <= nd - i; ++m) {
          term *= tau / static_cast<Scalar>(m);
          drift += term * c_(j + m);
        }
      } else if (i < nd) {
        drift = tau * c_(j + 1);
      }
      nx(j) = c_(j) + tau * correction(j, phi) + drift;
    }
    c_ = nx;
  }

 private:
  void configure() noexcept {
    // Invalid orders (validate() names them) are clamped for indexing only: never out of bounds.
    nf_ = p_.filter < 0 ? 0 : (p_.filter > kMaxDifferentiatorOrder - 1 ? kMaxDifferentiatorOrder - 1 : p_.filter);
    nd_ = p_.order < 1 ? 1 : (p_.order > kMaxDifferentiatorOrder - nf_ ? kMaxDifferentiatorOrder - nf_ : p_.order);
    n_ = nd_ + nf_;
    using std::pow;
    lt_.setZero();
    lt_(n_) = differentiator_lambda<Scalar>(n_);
    for (int k = n_ - 1; k >= 0; --k)
      lt_(k) = differentiator_lambda<Scalar>(k) * pow(lt_(k + 1), static_cast<Scalar>(k) / static_cast<Scalar>(k + 1));
    const Scalar n1 = static_cast<Scalar>(n_ + 1);
    for (int j = 0; j <= n_; ++j) {
      gain_(j) = lt_(n_ - j) * pow(p_.L, static_cast<Scalar>(j + 1) / n1);
      power_(j) = static_cast<Scalar>(n_ - j) / n1;
    }
    reset(Scalar(0));
  }
  Scalar error(const Chain& c, Scalar f) const noexcept { return nf_ > 0 ? c(0) : c(0) - f; }
  Scalar correction(int j, Scalar phi) const noexcept {
    return j == n_ ? -gain_(j) * sign(phi) : -gain_(j) * sig(phi, power_(j));
  }

  Params p_{};
  int nd_ = 1, nf_ = 0;
  int n_ = 1;
  Chain lt_ = Chain::Zero();
  Chain gain_ = Chain::Zero();
  Chain power_ = Chain::Zero();
  Chain c_ = Chain::Zero();
};

}  // namespace frictionctl
