// Compiled with -fno-exceptions -fno-rtti: the plants layer instantiated for float. Returns
// non-zero when a float right-hand side, Jacobian or RK4 trajectory departs from double.
#include <cmath>

#include "frictionctl/frictionctl.hpp"

namespace fc = frictionctl;

template <template <typename> class PlantT>
int compare(const typename PlantT<double>::State& xd, double u, double d, double tol) {
  PlantT<float> pf;
  PlantT<double> pd;
  if (!pf.validate().ok() || !pd.validate().ok()) return 1;
  constexpr int n = PlantT<double>::nx;
  typename PlantT<float>::State xf = xd.template cast<float>(), dxf;
  typename PlantT<double>::State dxd;
  pf.deriv(xf, static_cast<float>(u), static_cast<float>(d), dxf);
  pd.deriv(xd, u, d, dxd);
  for (int i = 0; i < n; ++i)
    if (std::abs(static_cast<double>(dxf(i)) - dxd(i)) > tol * (1.0 + std::abs(dxd(i)))) return 2;
  fc::Mat<float, n> Jf;
  fc::Mat<double, n> Jd;
  pf.jacobian(xf, static_cast<float>(u), static_cast<float>(d), Jf);
  pd.jacobian(xd, u, d, Jd);
  if ((Jf.template cast<double>() - Jd).cwiseAbs().maxCoeff() > tol * (1.0 + Jd.cwiseAbs().maxCoeff())) return 3;
  if (pf.nominal_gains().template cast<double>().isApprox(pd.nominal_gains(), 1e-6) == false) return 4;
  return 0;
}

template <typename S>
using MotorLuGre = fc::InductionMotor<S>;
template <typename S>
using MassCoulomb = fc::CoulombMass<S>;

int main() {
  if (int r = compare<fc::Pendulum>(fc::Pendulum<double>::State(0.3, -0.8), 0.5, 0.1, 1e-5)) return 10 + r;
  if (int r = compare<fc::Maglev>(fc::Maglev<double>::State(0.7, 0.004, 1.0), 0.2, 0.0, 1e-5)) return 20 + r;
  if (int r = compare<MassCoulomb>(fc::CoulombMass<double>::State(0.1, 0.5), 0.2, 0.1, 1e-5)) return 30 + r;
  // the LuGre z equation differences a large sigma0 z against v: float keeps ~1e-3 of it
  if (int r = compare<MotorLuGre>(fc::InductionMotor<double>::State(0.1, 0.5, 1.0, 1e-5), 1.0, 0.8, 1e-3))
    return 40 + r;

  // A float pendulum under RK4 tracks the double one.
  fc::Pendulum<float> pf;
  fc::Pendulum<double> pd;
  fc::Pendulum<float>::State xf(1.0f, 0.0f);
  fc::Pendulum<double>::State xd(1.0, 0.0);
  auto ff = [&pf](float, const fc::Pendulum<float>::State& x, fc::Pendulum<float>::State& dx) noexcept { pf.deriv(x, 0.0f, 0.0f, dx); };
  auto fd = [&pd](double, const fc::Pendulum<double>::State& x, fc::Pendulum<double>::State& dx) noexcept { pd.deriv(x, 0.0, 0.0, dx); };
  fc::rk4_integrate(ff, 0.0f, 5.0f, xf, 5000);
  fc::rk4_integrate(fd, 0.0, 5.0, xd, 5000);
  static_assert(noexcept(fc::rk4_integrate(ff, 0.0f, 5.0f, xf, 5000)), "no-throw plant: no-throw RK4");
  if ((xf.cast<double>() - xd).cwiseAbs().maxCoeff() > 1e-3) return 50;

  // The chained form reproduces the pendulum from its f and g.
  using V2f = fc::Vec<float, 2>;
  auto chain = fc::make_chained<float, 2>(
      [&pf](const V2f& x, float d) noexcept { return V2f(0.0f, -pf.params().g * std::sin(x(0)) / pf.params().l - pf.friction_force(x) / pf.inertia() + d); },
      [&pf](const V2f&) noexcept { return V2f(1.0f, 1.0f / pf.inertia()); });
  V2f x(0.2f, 0.7f), a, b;
  chain.deriv(x, 0.3f, 0.1f, a);
  static_assert(noexcept(chain.deriv(x, 0.3f, 0.1f, a)), "no-throw f and g: no-throw chained plant");
  pf.deriv(x, 0.3f, 0.1f, b);
  if ((a - b).cwiseAbs().maxCoeff() > 1e-6f) return 60;
  return 0;
}
