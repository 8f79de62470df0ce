// The generic chained form of eq. (7): a plant from user-supplied f and g.
//
//   x_i' = f_i(x) + g_i(x) x_{i+1}   1 <= i < j
//   x_j' = f_j(x) + g_j(x) u
//   x_k' = f_k(x)                    j < k <= n   (internal dynamics, e.g. friction states)
//
// f(x, d) returns all n drift terms (d is the disturbance, placed wherever the model wants it);
// g(x) returns the j chain gains. Eq. (8), x'' = -F(x', t) + u, is
//   make_chained<double, 2>([](const auto& x, double d) { return Vec2(0.0, -F(x(1)) + d); },
//                           [](const auto&) { return Vec2(1.0, 1.0); });
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/plants/body_friction.hpp"

namespace frictionctl {

template <typename Scalar, int N>
struct ChainedParams {
  Vec<Scalar, N> x0 = Vec<Scalar, N>::Zero();  ///< initial state

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("x0", "-", "initial state"), s.x0);
  }

  ParamError validate() const noexcept { return check_fields(*this); }
};

/// N states, the first J of them in the chain. F: Vec<S,N>(const Vec<S,N>&, S); G: Vec<S,J>(const Vec<S,N>&).
template <typename Scalar, int N, int J, typename F, typename G>
class Chained {
  static_assert(J >= 1 && J <= N, "the chain has 1 <= j <= n states");

 public:
  using scalar_type = Scalar;
  using friction_type = BuiltinFriction;
  using Params = ChainedParams<Scalar, N>;
  static constexpr int n_chain = J;
  static constexpr int nx = N;
  using State = Vec<Scalar, nx>;
  using Gains = Vec<Scalar, n_chain>;
  static constexpr const char* name = "chained";

  /// f and g are user code: the step functions are noexcept only when both are, so a throwing
  /// f or g propagates its exception instead of terminating the program.
  static constexpr bool nothrow =
      noexcept(std::declval<const F&>()(std::declval<const State&>(), std::declval<Scalar>())) &&
      noexcept(std::declval<const G&>()(std::declval<const State&>()));

  Chained(F f, G g, const Params& p = {}) noexcept(std::is_nothrow_copy_constructible_v<F> &&
                                                   std::is_nothrow_copy_constructible_v<G>)
      : f_(f), g_(g), p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// The chain has no separate friction channel; 0.
  Scalar friction_force(const State&, Scalar, Scalar) const noexcept { return Scalar(0); }

  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept(nothrow) {
    dx = f_(x, d);
    const Gains gx = g_(x);
    for (int i = 0; i + 1 < J; ++i) dx(i) += gx(i) * x(i + 1);
    dx(J - 1) += gx(J - 1) * u;
  }

  /// Central differences (f and g are opaque), step cbrt(eps) scaled by |x_k|.
  void jacobian(const State& x, Scalar u, Scalar d, Mat<Scalar, nx>& Jm) const noexcept(nothrow) {
    using std::abs;
    using std::cbrt;
    const Scalar base = cbrt(std::numeric_limits<Scalar>::epsilon());
    State xp = x, fp, fm;
    for (int k = 0; k < N; ++k) {
      const Scalar h = base * (Scalar(1) + abs(x(k)));
      xp(k) = x(k) + h;
      deriv(xp, u, d, fp);
      xp(k) = x(k) - h;
      deriv(xp, u, d, fm);
      xp(k) = x(k);
      Jm.col(k) = (fp - fm) / (Scalar(2) * h);
    }
  }

  /// g(x) at the initial state: the g_i of eq. (7) a controller designs with.
  Gains nominal_gains() const noexcept(nothrow) { return g_(p_.x0); }

  State initial_state() const noexcept { return p_.x0; }

 private:
  F f_;
  G g_;
  Params p_{};
};

/// Deduces F and G: `auto plant = make_chained<double, 2>(f, g);` (J defaults to N).
template <typename Scalar, int N, int J = N, typename F, typename G>
Chained<Scalar, N, J, F, G> make_chained(F f, G g, const Vec<Scalar, N>& x0 = Vec<Scalar, N>::Zero()) noexcept(
    std::is_nothrow_copy_constructible_v<F> && std::is_nothrow_copy_constructible_v<G>) {
  ChainedParams<Scalar, N> p;
  p.x0 = x0;
  return Chained<Scalar, N, J, F, G>(f, g, p);
}

}  // namespace frictionctl
