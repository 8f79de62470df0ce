// Compiled with -fno-exceptions -fno-rtti: every header of the embedded core must build here,
// instantiated for float. Every friction model is exercised through the whole common interface;
// the program returns non-zero if a float evaluation disagrees with double.
#include <cmath>

#include "frictionctl/frictionctl.hpp"

namespace {

bool close(float f, double d, double tol) { return std::abs(static_cast<double>(f) - d) <= tol * (1.0 + std::abs(d)); }

// Static or dynamic, one loop: steady_force, force, dz, partials and (for nz = 1) advance.
template <template <class> class Model>
int check_model(int code) {
  const Model<float> mf;
  const Model<double> md;
  if (!mf.validate().ok() || !md.validate().ok()) return code;
  constexpr int nz = Model<float>::nz;
  static_assert(nz == Model<double>::nz, "nz depends only on the model");
  for (int i = -100; i <= 100; ++i) {
    const double v = 2.3e-4 * i;
    const auto vf = static_cast<float>(v);
    if (!close(mf.steady_force(vf), md.steady_force(v), 1e-5)) return code + 1;
    typename Model<float>::State zf;
    typename Model<double>::State zd;
    if constexpr (nz == 1) {
      zd = md.steady_state(0.5 * v);
      zf = zd.template cast<float>();
    }
    if (!close(mf.force(zf, vf, 0.2f, 0.7f), md.force(zd, v, 0.2, 0.7), 1e-5)) return code + 2;
    const auto Pf = mf.partials(zf, vf);
    const auto Pd = md.partials(zd, v);
    if (!close(Pf.dF_dv, Pd.dF_dv, 1e-4)) return code + 3;
    if constexpr (nz == 1) {
      const double dz_scale = std::abs(v) * (1.0 + std::abs(Pd.ddz_dz(0, 0)) * std::abs(zd(0)));
      if (std::abs(static_cast<double>(mf.dz(zf, vf)(0)) - md.dz(zd, v)(0)) > 1e-5 * (dz_scale + 1e-12))
        return code + 4;
      const double za = md.advance(zd, v, 1e-3)(0);
      if (std::abs(static_cast<double>(mf.advance(zf, vf, 1e-3f)(0)) - za) > 1e-5 * (std::abs(za) + 1e-9))
        return code + 5;
    }
  }
  return 0;
}

template <class S>
using MaxwellSlip4 = frictionctl::MaxwellSlip<S, 4>;
template <class S>
using Gms3 = frictionctl::Gms<S, 3>;

// The multi-element models along a velocity history: advance (with GMS's mode switches), dz,
// force and partials in float against double.
template <template <class> class Model>
int check_elements(int code) {
  const Model<float> mf;
  const Model<double> md;
  if (!mf.validate().ok() || !md.validate().ok()) return code;
  typename Model<float>::State zf = Model<float>::State::Zero();
  typename Model<double>::State zd = Model<double>::State::Zero();
  for (int i = 0; i < 400; ++i) {
    const double v = 2e-3 * std::sin(0.05 * i) + 1e-4;
    const auto vf = static_cast<float>(v);
    zd = md.advance(zd, v, 1e-3);
    zf = mf.advance(zf, vf, 1e-3f);
    if (!close(mf.force(zf, vf), md.force(zd, v), 2e-3)) return code + 1;
    const auto Pf = mf.partials(zf, vf);
    const auto Pd = md.partials(zd, v);
    if (!close(Pf.dF_dv, Pd.dF_dv, 1e-3)) return code + 2;
    if (!close(mf.dz(zf, vf).sum(), md.dz(zd, v).sum(), 1e-2)) return code + 3;
  }
  if (!close(mf.steady_force(1e-3f), md.steady_force(1e-3), 1e-5)) return code + 4;
  return 0;
}

}  // namespace

int main() {
  if (int e = check_model<frictionctl::Stribeck>(10)) return e;
  if (int e = check_model<frictionctl::Coulomb>(20)) return e;
  if (int e = check_model<frictionctl::StickSlip>(30)) return e;
  if (int e = check_model<frictionctl::Dahl>(40)) return e;
  if (int e = check_model<frictionctl::LuGre>(50)) return e;
  if (int e = check_model<frictionctl::ElastoPlastic>(70)) return e;
  if (int e = check_elements<MaxwellSlip4>(80)) return e;
  if (int e = check_elements<Gms3>(90)) return e;
  if (!frictionctl::Coulomb<float>().sticks(0.0f, 1.2f)) return 60;
  if (frictionctl::StickSlip<float>().sticks(0.0f, 0.0f, 2.0f)) return 61;
  return 0;
}
