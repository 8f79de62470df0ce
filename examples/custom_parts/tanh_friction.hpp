// A smooth Coulomb law, F = Fc tanh(v / vs) + Fv v: a friction model of one's own, with the
// interface of the library's static models (friction/stribeck.hpp).
#pragma once

#include <cmath>

#include <frictionctl/core/params.hpp>
#include <frictionctl/core/types.hpp>

template <typename Scalar = double>
struct TanhFrictionParams {
  Scalar Fc = Scalar(0.3);   ///< Coulomb level [N]
  Scalar vs = Scalar(1e-3);  ///< velocity of the smooth transition [m/s]
  Scalar Fv = Scalar(0.0);   ///< viscous coefficient [N s/m]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    namespace field = frictionctl::field;
    f(field::nonneg("Fc", "N", "Coulomb level"), s.Fc);
    f(field::positive("vs", "m/s", "velocity scale of the tanh transition"), s.vs);
    f(field::nonneg("Fv", "N s/m", "viscous coefficient"), s.Fv);
  }
  frictionctl::ParamError validate() const noexcept { return frictionctl::check_fields(*this); }
};

template <typename Scalar = double>
class TanhFriction {
 public:
  using scalar_type = Scalar;
  using Params = TanhFrictionParams<Scalar>;
  static constexpr int nz = 0;
  using State = frictionctl::Vec<Scalar, nz>;
  struct Partials {
    frictionctl::Mat<Scalar, nz> ddz_dz;
    frictionctl::Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  TanhFriction() = default;
  explicit TanhFriction(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  frictionctl::ParamError validate() const noexcept { return p_.validate(); }

  Scalar force(const State&, Scalar v, Scalar = Scalar(0), Scalar = Scalar(0)) const noexcept {
    return p_.Fc * std::tanh(v / p_.vs) + p_.Fv * v;
  }
  Scalar steady_force(Scalar v) const noexcept { return force(State(), v); }
  State dz(const State&, Scalar) const noexcept { return State(); }
  Partials partials(const State&, Scalar v) const noexcept {
    Partials P;
    const Scalar c = std::cosh(v / p_.vs);
    P.dF_dv = p_.Fc / (p_.vs * c * c) + p_.Fv;
    return P;
  }

 private:
  Params p_{};
};
