// Properties every friction model must have, checked over all models through the common interface.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/friction.hpp"

namespace fc = frictionctl;
using fc::Vec;

namespace {

// Each tag names a model template and a few parameter sets (defaults first) in any scalar type.
struct CoulombTag {
  template <class S> using M = fc::Coulomb<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::CoulombParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.Fv = S(0.3);
    p.dv = S(1e-4);
    out.emplace_back(p);
    return out;
  }
};
struct StribeckTag {
  template <class S> using M = fc::Stribeck<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::StribeckParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.ds = S(0.7);
    out.emplace_back(p);
    p.ds = S(1.0);
    p.Fs = S(1.0);
    out.emplace_back(p);
    return out;
  }
};
struct StickSlipTag {
  template <class S> using M = fc::StickSlip<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::StickSlipParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.T0 = S(30.0);
    p.beta1 = S(0.9);
    p.beta3 = S(1.0);
    out.emplace_back(p);
    return out;
  }
};
struct DahlTag {
  template <class S> using M = fc::Dahl<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::DahlParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.delta = S(2.0);
    out.emplace_back(p);
    p.delta = S(0.6);
    p.sigma0 = S(3e3);
    out.emplace_back(p);
    return out;
  }
  static constexpr double z_scale = 1.0;  // state is a force [N]
};
struct LuGreTag {
  template <class S> using M = fc::LuGre<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::LuGreParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.vd = S(1.5e-3);
    out.emplace_back(p);
    p.sigma0 = S(1e3);
    p.sigma1 = S(2.0);
    p.vs = S(0.05);
    out.emplace_back(p);
    return out;
  }
  static constexpr double z_scale = 1e-5;  // bristle deflection [m]
};

struct ElastoPlasticTag {
  template <class S> using M = fc::ElastoPlastic<S>;
  template <class S> static std::vector<M<S>> variants() {
    fc::ElastoPlasticParams<S> p;
    std::vector<M<S>> out{M<S>(p)};
    p.z_ba = S(0.0);  // no elastic range: the transition band starts at z = 0
    out.emplace_back(p);
    p.sigma0 = S(1e3);
    p.sigma1 = S(2.0);
    p.vs = S(0.05);
    p.z_ba = S(4e-4);
    out.emplace_back(p);
    return out;
  }
  // bristle deflection [m]; 1.1e-5 keeps the sample points off the default z_ba = 9e-6, where
  // alpha's second derivative jumps and a central difference is off by O(h)
  static constexpr double z_scale = 1.1e-5;
};

const double kVelocities[] = {-3.0, -0.2, -0.011, -2.3e-3, -6e-4, -1e-4, 2e-5, 3e-4, 1.1e-3, 0.04, 0.7, 12.0};

}  // namespace

#define ALL_MODELS CoulombTag, StribeckTag, StickSlipTag, DahlTag, LuGreTag, ElastoPlasticTag
#define DYNAMIC_MODELS DahlTag, LuGreTag, ElastoPlasticTag

TEST_CASE_TEMPLATE("friction: steady sliding friction opposes motion and vanishes at v = 0", T, ALL_MODELS) {
  for (const auto& m : T::template variants<double>()) {
    REQUIRE(m.validate().ok());
    CHECK(m.steady_force(0.0) == 0.0);
    for (const double v : kVelocities) CHECK(m.steady_force(v) * v > 0.0);
  }
}

TEST_CASE_TEMPLATE("friction: static models are odd in v", T, CoulombTag, StribeckTag, StickSlipTag) {
  for (const auto& m : T::template variants<double>()) {
    const typename T::template M<double>::State z;
    for (const double v : kVelocities) {
      if (std::abs(v) <= 1e-4) continue;  // inside a Karnopp band the force follows f_applied
      for (const double q : {0.0, 0.4, -2.0}) CHECK(m.force(z, -v, q) == -m.force(z, v, q));
      CHECK(m.steady_force(-v) == -m.steady_force(v));
    }
  }
}

TEST_CASE_TEMPLATE("friction: dynamic models have steady_force at an attracting rest point of dz", T,
                   DYNAMIC_MODELS) {
  for (const auto& m : T::template variants<double>()) {
    for (const double v : kVelocities) {
      const auto zs = m.steady_state(v);
      CHECK(std::abs(m.dz(zs, v)(0)) <= 1e-14 * std::abs(v) * T::z_scale * 1e5);  // relative to its terms
      CHECK(m.force(zs, v) == doctest::Approx(m.steady_force(v)).epsilon(1e-12));
      for (const double e : {-0.5, -1e-3, 1e-3, 0.5}) {  // dz points back towards zs from both sides
        Vec<double, 1> z = zs;
        z(0) += e * T::z_scale;
        CHECK(m.dz(z, v)(0) * e < 0.0);
      }
    }
  }
}

TEST_CASE_TEMPLATE("friction: float and double agree to float precision", T, ALL_MODELS) {
  const auto md = T::template variants<double>();
  const auto mf = T::template variants<float>();
  for (std::size_t k = 0; k < md.size(); ++k) {
    REQUIRE(mf[k].validate().ok());
    for (const double v : kVelocities) {
      const auto vf = static_cast<float>(v);
      const double fd = md[k].steady_force(v);
      CHECK(static_cast<double>(mf[k].steady_force(vf)) == doctest::Approx(fd).epsilon(2e-6).scale(std::abs(fd)));
      if constexpr (T::template M<double>::nz == 1) {
        for (const double zr : {-1.2, -0.3, 0.5, 0.95}) {
          Vec<double, 1> zd;
          zd(0) = zr * T::z_scale;
          Vec<float, 1> zf = zd.template cast<float>();
          const double Fd = md[k].force(zd, v), dzd = md[k].dz(zd, v)(0);
          CHECK(static_cast<double>(mf[k].force(zf, vf)) == doctest::Approx(Fd).epsilon(1e-5).scale(1.0));
          CHECK(static_cast<double>(mf[k].dz(zf, vf)(0)) ==
                doctest::Approx(dzd).epsilon(1e-5).scale(std::abs(v) * (T::z_scale * 1e5)));
        }
      } else {
        const typename T::template M<float>::State zf;
        const typename T::template M<double>::State zd;
        CHECK(static_cast<double>(mf[k].force(zf, vf, 0.3f, 0.5f)) ==
              doctest::Approx(md[k].force(zd, v, 0.3, 0.5)).epsilon(2e-6));
      }
    }
  }
}

TEST_CASE_TEMPLATE("friction: partials agree with central finite differences", T, ALL_MODELS) {
  constexpr int nz = T::template M<double>::nz;
  for (const auto& m : T::template variants<double>()) {
    for (const double v : kVelocities) {
      if (std::abs(v) <= 1.1e-4) continue;  // keep both difference points out of any Karnopp band
      for (const double zr : {-0.9, 0.2, 0.7, 1.3}) {
        Vec<double, nz> z;
        if constexpr (nz == 1) z(0) = zr * T::z_scale;
        const auto P = m.partials(z, v);
        const double hv = 1e-6 * std::abs(v);
        auto F = [&](const Vec<double, nz>& zz, double vv) { return m.force(zz, vv); };
        const double dF_dv = (F(z, v + hv) - F(z, v - hv)) / (2.0 * hv);
        const double Fscale = std::abs(m.steady_force(v)) + std::abs(dF_dv * v);
        CHECK(P.dF_dv * v == doctest::Approx(dF_dv * v).epsilon(1e-6).scale(Fscale));
        if constexpr (nz == 1) {
          const double hz = 1e-6 * T::z_scale;
          Vec<double, 1> zp = z, zm = z;
          zp(0) += hz;
          zm(0) -= hz;
          const double ddz_dz = (m.dz(zp, v)(0) - m.dz(zm, v)(0)) / (2.0 * hz);
          const double ddz_dv = (m.dz(z, v + hv)(0) - m.dz(z, v - hv)(0)) / (2.0 * hv);
          const double dF_dz = (F(zp, v) - F(zm, v)) / (2.0 * hz);
          const double dzscale = std::abs(m.dz(z, v)(0)) + std::abs(ddz_dv * v) + std::abs(v);
          CHECK(P.ddz_dz(0, 0) * T::z_scale == doctest::Approx(ddz_dz * T::z_scale).epsilon(1e-6).scale(dzscale));
          CHECK(P.ddz_dv(0) * v == doctest::Approx(ddz_dv * v).epsilon(1e-6).scale(dzscale));
          CHECK(P.dF_dz(0, 0) * T::z_scale == doctest::Approx(dF_dz * T::z_scale).epsilon(1e-6).scale(Fscale));
        }
      }
    }
  }
}
