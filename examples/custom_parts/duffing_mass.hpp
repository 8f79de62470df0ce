// A mass on a hardening spring with friction: a plant of one's own, templated on its friction
// model like the library's CoulombMass (plants/coulomb_mass.hpp).
//
//   x1' = x2
//   x2' = (u + d - k1 x1 - k3 x1^3 - F) / m
#pragma once

#include <frictionctl/core/params.hpp>
#include <frictionctl/core/types.hpp>
#include <frictionctl/friction/coulomb.hpp>

template <typename Scalar = double>
struct DuffingMassParams {
  Scalar m = Scalar(1.0);   ///< mass [kg]
  Scalar k1 = Scalar(1.0);  ///< linear stiffness [N/m]
  Scalar k3 = Scalar(0.5);  ///< cubic stiffness [N/m^3]
  Scalar x10 = Scalar(0.0);
  Scalar x20 = Scalar(0.0);

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    namespace field = frictionctl::field;
    f(field::positive("m", "kg", "mass"), s.m);
    f(field::nonneg("k1", "N/m", "linear spring stiffness"), s.k1);
    f(field::nonneg("k3", "N/m^3", "cubic (hardening) spring stiffness"), s.k3);
    f(field::real("x10", "m", "initial position"), s.x10);
    f(field::real("x20", "m/s", "initial velocity"), s.x20);
  }
  frictionctl::ParamError validate() const noexcept { return frictionctl::check_fields(*this); }
};

template <typename Scalar = double, typename Friction = frictionctl::Coulomb<Scalar>>
class DuffingMass {
 public:
  using scalar_type = Scalar;
  using friction_type = Friction;
  using Params = DuffingMassParams<Scalar>;
  static constexpr int n_chain = 2;
  static constexpr int nz = Friction::nz;
  static constexpr int nx = n_chain + nz;
  using State = frictionctl::Vec<Scalar, nx>;

  explicit DuffingMass(const Params& p = {}, const Friction& fr = {}) noexcept : p_(p), fr_(fr) {}
  const Params& params() const noexcept { return p_; }
  const Friction& friction() const noexcept { return fr_; }
  Friction& friction() noexcept { return fr_; }

  Scalar spring(Scalar x) const noexcept { return p_.k1 * x + p_.k3 * x * x * x; }
  Scalar applied_force(const State& x, Scalar u, Scalar d) const noexcept { return u + d - spring(x(0)); }
  Scalar friction_force(const State& x, Scalar u, Scalar d) const noexcept {
    return fr_.force(z_of(x), x(1), x(0), applied_force(x, u, d));
  }
  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept {
    const Scalar fa = applied_force(x, u, d);
    dx(0) = x(1);
    dx(1) = (fa - fr_.force(z_of(x), x(1), x(0), fa)) / p_.m;
    if constexpr (nz > 0) dx.template tail<nz>() = fr_.dz(z_of(x), x(1));
  }
  void jacobian(const State& x, Scalar /*u*/, Scalar /*d*/, frictionctl::Mat<Scalar, nx>& J) const noexcept {
    const auto P = fr_.partials(z_of(x), x(1));
    J.setZero();
    J(0, 1) = Scalar(1);
    J(1, 0) = -(p_.k1 + Scalar(3) * p_.k3 * x(0) * x(0)) / p_.m;
    J(1, 1) = -P.dF_dv / p_.m;
    if constexpr (nz > 0) {
      J.template block<1, nz>(1, 2) = -P.dF_dz / p_.m;
      J.template block<nz, 1>(2, 1) = P.ddz_dv;
      J.template block<nz, nz>(2, 2) = P.ddz_dz;
    }
  }
  frictionctl::Vec<Scalar, n_chain> nominal_gains() const noexcept {
    return frictionctl::Vec<Scalar, n_chain>(Scalar(1), Scalar(1) / p_.m);
  }
  State initial_state() const noexcept {
    State x = State::Zero();
    x(0) = p_.x10;
    x(1) = p_.x20;
    return x;
  }

 private:
  typename Friction::State z_of(const State& x) const noexcept {
    if constexpr (nz > 0) return x.template tail<nz>();
    else return typename Friction::State();
  }
  Params p_{};
  Friction fr_{};
};
