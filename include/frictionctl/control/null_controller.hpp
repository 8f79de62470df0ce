// The controller that does nothing (u = 0): the "before control is switched on" phase of the
// chapter's examples, as Switcher<NullController, Cascade>.
#pragma once

#include "frictionctl/control/sampled.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar>
struct NullParams {
  template <typename Self, typename F>
  static void fields(Self&, F&&) {}
  ParamError validate() const noexcept { return {}; }
};

template <typename Scalar>
struct NullOutput {
  Scalar u = Scalar(0);
  Scalar u_unsat = Scalar(0);
};

template <typename Scalar, int N = 2>
class NullController : public SampledForm<NullController<Scalar, N>, Scalar, N, 0, NullOutput<Scalar>> {
 public:
  using scalar_type = Scalar;
  using Params = NullParams<Scalar>;
  using Output = NullOutput<Scalar>;
  static constexpr int ny = N;
  static constexpr int nc = 0;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "null";
  static constexpr bool can_match_output = false;

  NullController() = default;
  explicit NullController(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return {}; }

  Output evaluate(Scalar, const CState&, const Measurement&, Scalar, Scalar, CState&) const noexcept { return {}; }
  CState initial_state(const Measurement&, Scalar) const noexcept { return CState(); }
  /// u is always 0: only a target of 0 is matched.
  bool match_output(CState&, const Measurement&, Scalar, Scalar, Scalar u_target) const noexcept {
    return u_target == Scalar(0);
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
