// Analytic plant Jacobians against central finite differences of deriv() (the truth here is
// deriv itself: a Jacobian that disagrees with its own right-hand side is wrong).
#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/friction.hpp"
#include "frictionctl/plants.hpp"

namespace fc = frictionctl;

namespace {

template <typename Plant>
double jacobian_mismatch(const Plant& p, typename Plant::State x, double u, double d) {
  constexpr int n = Plant::nx;
  fc::Mat<double, n> J, Jfd;
  p.jacobian(x, u, d, J);
  for (int k = 0; k < n; ++k) {
    const double h = 1e-6 * (1.0 + std::abs(x(k)));
    typename Plant::State xp = x, xm = x, fp, fm;
    xp(k) += h;
    xm(k) -= h;
    p.deriv(xp, u, d, fp);
    p.deriv(xm, u, d, fm);
    Jfd.col(k) = (fp - fm) / (2 * h);
  }
  // relative to the largest entry of the row, so stiff rows and slow rows weigh alike
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const double scale = 1.0 + Jfd.row(i).cwiseAbs().maxCoeff();
    worst = std::max(worst, (J.row(i) - Jfd.row(i)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace

TEST_CASE("plants: induction motor with stiff LuGre, analytic Jacobian matches finite differences") {
  fc::InductionMotor<double> m;
  for (double v : {-2.0, -0.01, 0.003, 0.5, 3.0}) {
    for (double zs : {-0.7, 0.0, 0.9}) {
      fc::InductionMotor<double>::State x;
      // z as a fraction of the steady deflection g/sigma0, where the stiffness bites
      x << 0.3, v, 1.7, zs * 1.5e-5;
      CHECK(jacobian_mismatch(m, x, 2.0, 0.8) < 1e-6);
    }
  }
}

TEST_CASE("plants: motor and mass with Coulomb friction, Jacobian sliding and stuck") {
  fc::CoulombParams<double> cp;
  cp.Fv = 0.3;
  cp.dv = 1e-3;
  fc::InductionMotor<double, fc::Coulomb<double>> motor({}, fc::Coulomb<double>(cp));
  fc::CoulombMass<double> mass({}, fc::Coulomb<double>(cp));
  for (double v : {-1.0, 0.5, 0.0}) {
    fc::InductionMotor<double, fc::Coulomb<double>>::State xm(0.1, v, 0.4);
    CHECK(jacobian_mismatch(motor, xm, 1.0, 0.1) < 1e-6);
    fc::CoulombMass<double>::State xs(0.2, v);
    CHECK(jacobian_mismatch(mass, xs, 0.3, 0.1) < 1e-6);  // |f_applied| < Fs: stuck when v = 0
  }
}

TEST_CASE("plants: pendulum and maglev Jacobians, maglev inside and outside its hysteresis band") {
  fc::Pendulum<double> p;
  CHECK(jacobian_mismatch(p, fc::Pendulum<double>::State(0.4, 1.2), 1.0, 0.2) < 1e-6);
  CHECK(jacobian_mismatch(p, fc::Pendulum<double>::State(-2.0, -0.3), -1.0, 0.0) < 1e-6);
  fc::Maglev<double> g;
  for (double v : {-0.5, -0.004, 0.0, 0.006, 0.3})
    CHECK(jacobian_mismatch(g, fc::Maglev<double>::State(0.8, v, 1.1), 0.2, 0.1) < 1e-6);
}

TEST_CASE("plants: the motor with Dahl, Stribeck or stick-slip friction (a one-line change), Jacobian") {
  fc::InductionMotor<double, fc::Dahl<double>> dahl;
  fc::InductionMotor<double, fc::Stribeck<double>> stribeck;
  fc::InductionMotor<double, fc::StickSlip<double>> stick_slip;
  static_assert(decltype(dahl)::nx == 4 && decltype(stribeck)::nx == 3, "friction states join the plant state");
  for (double v : {-0.8, 0.002, 1.5}) {
    CHECK(jacobian_mismatch(dahl, fc::Vec<double, 4>(0.2, v, 1.1, 0.3), 1.0, 0.2) < 1e-6);
    CHECK(jacobian_mismatch(stribeck, fc::Vec<double, 3>(0.2, 5 * v, 1.1), 1.0, 0.2) < 1e-6);  // FD needs |v| >> vs
    CHECK(jacobian_mismatch(stick_slip, fc::Vec<double, 3>(0.7, v, 1.1), 1.0, 0.2) < 1e-6);
  }
  fc::StickSlipParams<double> sp;
  sp.dv = 1e-3;
  fc::CoulombMass<double, fc::StickSlip<double>> mass({}, fc::StickSlip<double>(sp));
  CHECK(jacobian_mismatch(mass, fc::Vec<double, 2>(0.7, 0.3), 0.5, 0.0) < 1e-6);
  CHECK(jacobian_mismatch(mass, fc::Vec<double, 2>(0.7, 0.0), 0.01, 0.0) < 1e-6);  // stuck: |f| < Fb(q)
}
