// Return-point memory under CVODE (the friction state integrated alone along a prescribed motion,
// to a stated tolerance), and the new models' stiff plant dynamics under CVODE with their analytic
// partials against an independent fixed-step solution.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/friction.hpp"
#include "frictionctl/integrate/cvode.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/plants/body_friction.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"

namespace fc = frictionctl;

namespace {

/// dz/dt = model.dz(z, v) with v held on each segment, the model's partials as the Jacobian.
template <typename M>
struct FrictionOde {
  using State = typename M::State;
  M model;
  double v = 0.0;
  void operator()(double, const State& z, State& dz) const { dz = model.dz(z, v); }
  void jacobian(double, const State& z, Eigen::Matrix<double, M::nz, M::nz>& J) const {
    J = model.partials(z, v).ddz_dz;
  }
};

template <typename Ode>
int gms_roots(double, const double* x, double* g, void* user) {
  auto& sys = static_cast<Ode*>(user)->system();
  using State = typename std::decay_t<decltype(sys)>::State;
  sys.model.mode_roots(Eigen::Map<const State>(x), sys.v, g);
  return 0;
}

/// The friction force along a piecewise-linear displacement through `corners` at speed `speed`,
/// integrated by CVODE (BDF, rtol) with a restart at every corner; for GMS the element modes
/// switch at the located roots. Returns F at each corner.
template <typename M>
std::vector<double> corner_forces(const M& model, const std::vector<double>& corners, double speed, double rtol) {
  using Sys = FrictionOde<M>;
  using Ode = fc::CvodeOde<Sys>;
  typename M::State z = M::State::Zero();
  fc::CvodeOptions o;
  o.rtol = rtol;
  o.atol_vec.resize(M::nz);
  const auto scale = model.state_scale();
  for (int i = 0; i < M::nz; ++i) o.atol_vec[static_cast<std::size_t>(i)] = 1e-3 * rtol * scale(i);
  o.max_steps = 1000000;
  Ode ode(Sys{model, 0.0}, 0.0, z, o);
  constexpr bool modes = fc::detail::has_friction_modes<M>::value;
  if constexpr (modes) {
    static const std::vector<int> falling(static_cast<std::size_t>(M::n_roots), -1);
    ode.solver().set_roots(M::n_roots, &gms_roots<Ode>, falling.data());
  }
  std::vector<double> F{model.force(z, 0.0)};
  double t = 0.0;
  for (std::size_t k = 1; k < corners.size(); ++k) {
    const double v = corners[k] > corners[k - 1] ? speed : -speed;
    const double t1 = t + std::abs(corners[k] - corners[k - 1]) / speed;
    ode.system().v = v;
    z = ode.state();
    if constexpr (modes) model.settle(z, v);
    ode.reinit(t, z);
    ode.solver().set_stop_time(t1);
    while (ode.t() < t1) {
      const auto status = ode.advance(t1);
      if constexpr (modes) {
        if (status == fc::CvodeStatus::root) {
          z = ode.state();
          if (model.settle(z, v)) ode.reinit(ode.t(), z);
          ode.solver().set_stop_time(t1);
        }
      } else {
        (void)status;
      }
    }
    t = t1;
    F.push_back(model.force(ode.state(), v));
  }
  return F;
}

// Major loop +-A, then the minor loop B -> C -> B inside it.
const std::vector<double> kCorners{0.0, 2e-5, -2e-5, 2e-5, 5e-6, 1.4e-5, 5e-6, -2e-5};

template <typename M>
double closure_gap(const M& m, double rtol) {
  const auto F = corner_forces(m, kCorners, 1e-5, rtol);
  const double height = F[1] - F[2];
  return std::abs(F[6] - F[4]) / height;
}

}  // namespace

TEST_CASE("memory: Maxwell-slip and GMS minor loops close at the turning point to the integration tolerance") {
  const fc::MaxwellSlip<double, 4> ms;
  const fc::Gms<double, 4> gms;
  for (const double rtol : {1e-6, 1e-8}) {
    CHECK(closure_gap(ms, rtol) < 10 * rtol);
    CHECK(closure_gap(gms, rtol) < 10 * rtol);
  }
  // LuGre's loop misses its turning point by far more than the tolerance (0.8 % of the loop).
  const fc::LuGre<double> lugre;
  const double gap = closure_gap(lugre, 1e-8);
  CHECK(gap > 5e-3);
  CHECK(gap == doctest::Approx(closure_gap(lugre, 1e-6)).epsilon(1e-3));  // a property of the model
}

namespace {

template <typename Fr>
using Mass = fc::CoulombMass<double, Fr>;

/// The mass under u(t) = 2 sin(t) (it breaks away, slides both ways and sticks at the reversals)
/// by CVODE with the plant's analytic Jacobian, element modes at roots.
template <typename Fr>
typename Mass<Fr>::State cvode_run(const Mass<Fr>& plant, double T, double rtol, fc::CvodeStats* stats) {
  using P = Mass<Fr>;
  auto sys = fc::make_plant_system(plant, [](double t, const typename P::State&) { return 2.0 * std::sin(t); },
                                   [](double, const typename P::State&) { return 0.0; });
  using Ode = fc::CvodeOde<decltype(sys)>;
  typename P::State x = plant.initial_state();
  fc::CvodeOptions o;
  o.rtol = rtol;
  o.atol_vec.assign(P::nx, 1e-12);
  const auto scale = plant.friction().state_scale();
  for (int i = 0; i < Fr::nz; ++i) o.atol_vec[static_cast<std::size_t>(2 + i)] = 1e-12 * std::min(1.0, double(scale(i)));
  o.max_steps = 1000000;
  Ode ode(sys, 0.0, x, o, true);
  ode.solver().set_stop_time(T);
  constexpr int nr = fc::friction_mode_root_count<P>();
  if constexpr (nr > 0) {
    static const std::vector<int> falling(nr, -1);
    ode.solver().set_roots(nr, +[](double, const double* y, double* g, void* user) {
      const auto& p = static_cast<Ode*>(user)->system().plant;
      fc::friction_mode_roots(p, Eigen::Map<const typename P::State>(y), g);
      return 0;
    }, falling.data());
  }
  while (ode.t() < T) {
    if (ode.advance(T) == fc::CvodeStatus::root) {
      x = ode.state();
      if (fc::settle_friction_modes(plant, x)) ode.reinit(ode.t(), x);
      ode.solver().set_stop_time(T);
    }
  }
  if (stats) *stats = ode.stats();
  return ode.state();
}

/// The same by RK4 at a fixed step far below the stiff time scale (modes settled after each step).
template <typename Fr>
typename Mass<Fr>::State rk4_run(const Mass<Fr>& plant, double T, int steps) {
  using P = Mass<Fr>;
  typename P::State x = plant.initial_state();
  auto f = [&](double t, const typename P::State& xx, typename P::State& dx) { plant.deriv(xx, 2.0 * std::sin(t), 0.0, dx); };
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) {
    fc::rk4_integrate(f, i * h, (i + 1) * h, x, 1);
    fc::settle_friction_modes(plant, x);
  }
  return x;
}

template <typename Plant>
double jacobian_mismatch(const Plant& p, typename Plant::State x, double u) {
  constexpr int n = Plant::nx;
  fc::Mat<double, n> J, Jfd;
  p.jacobian(x, u, 0.0, J);
  for (int k = 0; k < n; ++k) {
    // position and velocity: relative steps well above rounding; friction states: small steps (the
    // elasto-plastic band is a micro-metre wide)
    const double h = k < 2 ? 1e-6 * (1e-3 + std::abs(x(k))) : 1e-7 * (1e-5 + std::abs(x(k)));
    typename Plant::State xp = x, xm = x, fp, fm;
    xp(k) += h;
    xm(k) -= h;
    p.deriv(xp, u, 0.0, fp);
    p.deriv(xm, u, 0.0, fm);
    Jfd.col(k) = (fp - fm) / (2 * h);
  }
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const double scale = 1.0 + Jfd.row(i).cwiseAbs().maxCoeff();
    worst = std::max(worst, (J.row(i) - Jfd.row(i)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace

TEST_CASE_TEMPLATE("memory: stiff mass with the new models under CVODE, analytic Jacobian, against RK4", Fr,
                   fc::ElastoPlastic<double>, fc::MaxwellSlip<double, 4>, fc::Gms<double, 4>) {
  const Mass<Fr> plant;
  // the analytic plant Jacobian agrees with finite differences of deriv, stuck and sliding
  for (const double v : {-0.2, -1e-3, 3e-4, 0.05}) {
    typename Mass<Fr>::State x = Mass<Fr>::State::Zero();
    x(0) = 0.1;
    x(1) = v;
    if constexpr (Fr::nz == 1) x(2) = 0.5e-5;
    else x.template tail<Fr::nz>() = plant.friction().steady_state(v) * 0.6;  // modes 0.6 read as slipping
    if constexpr (Fr::nz == 8) x.template tail<Fr::nz>() = plant.friction().steady_state(v);
    CHECK(jacobian_mismatch(plant, x, 0.7) < 1e-6);
  }
  fc::CvodeStats st;
  const double T = 8.0;
  const auto xc = cvode_run(plant, T, 1e-9, &st);
  const auto xr = rk4_run(plant, T, 4000000);
  CHECK(st.jac_evals > 0);
  CHECK(st.lin_rhs_evals == 0);  // every Jacobian was the analytic one
  // RK4 converges only to first order across Maxwell-slip's saturation kinks (2.2e-5 at this step,
  // 7e-6 at half of it, towards CVODE's solution): the bound allows for that.
  CHECK(std::abs(xc(0) - xr(0)) < 5e-5 * (1.0 + std::abs(xr(0))));
  CHECK(std::abs(xc(1) - xr(1)) < 5e-5 * (1.0 + std::abs(xr(1))));
}
