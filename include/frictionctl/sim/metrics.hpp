// Closed-loop performance metrics, accumulated sample by sample (no storage, no heap).
//
// Fed with (t, e, u, saturated) on a time grid, over the window [t_begin, t_end]:
//   IAE = int |e| dt, ISE = int e^2 dt, ITAE = int (t - t_first) |e| dt   (trapezoidal rule)
// t_first is the first sample inside the window, not the window's requested start: the default
// window is (-inf, inf), and a weight measured from -inf would make ITAE infinite or NaN.
//   RMS = sqrt(ISE / T), max |e|
//   chattering index = sum |u_k - u_{k-1}| / T   (total variation of u per unit time)
//   control energy = int u^2 dt, saturated fraction = time with u at a limit / T
// T is the covered span of the window. Metrics depend on the grid for the chattering index, so
// compare runs on equal grids.
#pragma once

#include <cmath>

namespace frictionctl {

template <typename Scalar = double>
struct Metrics {
  Scalar iae = 0, ise = 0, itae = 0, rms = 0, max_abs_error = 0;
  Scalar chattering = 0, control_energy = 0, saturated_fraction = 0;
  Scalar t_begin = 0, t_end = 0;  ///< span actually covered
  long samples = 0;
};

template <typename Scalar = double>
class MetricsAccumulator {
 public:
  MetricsAccumulator() = default;
  MetricsAccumulator(Scalar t_begin, Scalar t_end) noexcept : w0_(t_begin), w1_(t_end) {}

  /// Whether a sample at t is inside the window (add() ignores the others).
  bool covers(Scalar t) const noexcept { return !(t < w0_ || t > w1_); }

  void add(Scalar t, Scalar e, Scalar u, bool saturated) noexcept {
    using std::abs;
    if (!covers(t)) return;
    if (n_ > 0) {
      const Scalar h = t - t_prev_;
      m_.iae += h * (abs(e) + abs(e_prev_)) / Scalar(2);
      m_.ise += h * (e * e + e_prev_ * e_prev_) / Scalar(2);
      m_.itae += h * ((t - m_.t_begin) * abs(e) + (t_prev_ - m_.t_begin) * abs(e_prev_)) / Scalar(2);
      m_.control_energy += h * (u * u + u_prev_ * u_prev_) / Scalar(2);
      tv_ += abs(u - u_prev_);
      if (sat_prev_) sat_time_ += h;
    } else {
      m_.t_begin = t;
    }
    if (abs(e) > m_.max_abs_error) m_.max_abs_error = abs(e);
    t_prev_ = t;
    e_prev_ = e;
    u_prev_ = u;
    sat_prev_ = saturated;
    m_.t_end = t;
    ++n_;
  }

  Metrics<Scalar> result() const noexcept {
    using std::sqrt;
    Metrics<Scalar> r = m_;
    r.samples = n_;
    const Scalar span = m_.t_end - m_.t_begin;
    if (span > Scalar(0)) {
      r.rms = sqrt(m_.ise / span);
      r.chattering = tv_ / span;
      r.saturated_fraction = sat_time_ / span;
    }
    return r;
  }

 private:
  Scalar w0_ = -INFINITY, w1_ = INFINITY;
  Metrics<Scalar> m_{};
  Scalar t_prev_ = 0, e_prev_ = 0, u_prev_ = 0, tv_ = 0, sat_time_ = 0;
  bool sat_prev_ = false;
  long n_ = 0;
};

}  // namespace frictionctl
