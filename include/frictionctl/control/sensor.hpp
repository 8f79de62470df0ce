// What a firmware loop measures instead of the plant's true outputs: per channel a sensor
// (white noise, quantisation, a transport delay of whole samples) and, for position-only
// feedback, Levant's differentiator standing in for the derivatives of one channel.
//
// Per sample and channel: measured = quantise(true + noise), then the value measured `delay`
// samples earlier is what the controller sees. Quantisation rounds to the nearest count (an ideal
// uniform quantiser of step 1/counts_per_unit); the noise is Gaussian with standard deviation
// noise_sd, from a generator seeded per channel, so runs repeat exactly. A differentiator on
// channel c of order k replaces channels c+1 .. c+k by its estimates of the derivatives of what
// channel c measures (valid where y_{c+i} is the i-th derivative of y_c, as for a position and
// its velocity). At each sample the controller gets the estimates for that sample's time (from
// the samples before it); the new sample then advances the differentiator to the next one.
//
// Header-only, allocation-free (fixed-capacity delay lines), float and double, no exceptions.
#pragma once

#include <cmath>
#include <cstdint>

#include "frictionctl/control/differentiator.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

/// Longest transport delay a sensor can hold, in samples.
inline constexpr int kMaxSensorDelay = 64;

template <typename Scalar>
struct SensorParams {
  bool quantize = false;                 ///< round to whole counts
  Scalar counts_per_unit = Scalar(1);    ///< counts per unit of the channel (4096 / (2 pi) for a 4096-count encoder on radians)
  Scalar noise_sd = Scalar(0);           ///< standard deviation of the additive white noise
  int delay = 0;                         ///< transport delay in whole samples
  std::uint64_t seed = 1;                ///< seed of the noise generator

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::flag("quantize", "round the measurement to whole counts"), s.quantize);
    f(field::positive("counts_per_unit", "counts / unit", "quantiser resolution (used when quantize is on)"), s.counts_per_unit);
    f(field::nonneg("noise_sd", "unit", "standard deviation of the additive Gaussian white noise"), s.noise_sd);
    f(field::closed("delay", "samples", "transport delay in whole samples", 0, kMaxSensorDelay), s.delay);
    f(field::nonneg("seed", "-", "seed of the noise generator (an integer)"), s.seed);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
};

/// A small, fast, well-tested generator (splitmix64, Steele, Lea and Flood 2014) and the
/// Box-Muller transform: the same numbers on every platform and standard library.
class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed = 1) noexcept : s_(seed) {}
  void seed(std::uint64_t s) noexcept {
    s_ = s;
    have_ = false;
  }
  std::uint64_t next() noexcept {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform on (0, 1].
  double uniform() noexcept { return (static_cast<double>(next() >> 11) + 1.0) * (1.0 / 9007199254740992.0); }
  /// Standard normal.
  double normal() noexcept {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double a = 6.283185307179586 * uniform();
    spare_ = r * std::sin(a);
    have_ = true;
    return r * std::cos(a);
  }

 private:
  std::uint64_t s_;
  double spare_ = 0.0;
  bool have_ = false;
};

template <typename Scalar>
class Sensor {
 public:
  using Params = SensorParams<Scalar>;
  Sensor() noexcept { reset(Scalar(0)); }
  explicit Sensor(const Params& p) noexcept : p_(p) { reset(Scalar(0)); }
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Restarts the noise stream and fills the delay line with the reading of y0.
  void reset(Scalar y0) noexcept {
    noise_.seed(p_.seed);
    head_ = 0;
    const Scalar m = read(y0);
    for (int k = 0; k <= kMaxSensorDelay; ++k) line_[k] = m;
  }
  /// One sample of the true value y: what the controller receives now.
  Scalar sample(Scalar y) noexcept {
    head_ = (head_ + 1) % (kMaxSensorDelay + 1);
    line_[head_] = read(y);
    const int d = p_.delay < 0 ? 0 : (p_.delay > kMaxSensorDelay ? kMaxSensorDelay : p_.delay);  // validate() names a bad one
    return line_[(head_ + kMaxSensorDelay + 1 - d) % (kMaxSensorDelay + 1)];
  }
  /// The reading of y without delay (noise drawn, counts rounded).
  Scalar read(Scalar y) noexcept {
    using std::round;
    Scalar m = y;
    if (p_.noise_sd > Scalar(0)) m += p_.noise_sd * static_cast<Scalar>(noise_.normal());
    using std::abs;
    // beyond 2^52 counts a double is already a whole count: rounding would only overflow
    if (p_.quantize && abs(m * p_.counts_per_unit) < Scalar(4503599627370496.0))
      m = round(m * p_.counts_per_unit) / p_.counts_per_unit;
    return m;
  }

 private:
  Params p_{};
  NoiseSource noise_{};
  Scalar line_[kMaxSensorDelay + 1] = {};
  int head_ = 0;
};

/// Which channels a firmware loop senses and which it differentiates. Channels are 1-based as in
/// the chapter (y1 .. yN); a channel without a sensor reads the true value.
template <typename Scalar, int N>
struct MeasurementParams {
  bool sensed[N] = {};
  SensorParams<Scalar> sensor[N] = {};
  bool differentiate = false;   ///< a differentiator replaces channels channel+1 .. channel+order
  int channel = 1;              ///< the differentiated channel
  DifferentiatorParams<Scalar> differentiator{};

  ParamError validate() const noexcept {
    for (int i = 0; i < N; ++i)
      if (sensed[i]) {
        const ParamError e = sensor[i].validate();
        if (!e.ok()) return e;
      }
    if (!differentiate) return {};
    const ParamError e = differentiator.validate();
    if (!e.ok()) return e;
    if (channel < 1 || channel > N - 1) return {"channel", "must be a channel with a derivative channel after it", double(channel)};
    return require(channel + differentiator.order <= N, "order", "must be <= the channels after the differentiated one",
                   static_cast<double>(differentiator.order));
  }
};

/// The measurement chain of a sampled loop: sensors, then the differentiator.
template <typename Scalar, int N>
class MeasurementChain {
 public:
  using Params = MeasurementParams<Scalar, N>;
  using Values = Vec<Scalar, N>;
  MeasurementChain() noexcept = default;
  explicit MeasurementChain(const Params& p) noexcept : p_(p) {
    for (int i = 0; i < N; ++i) sensor_[i] = Sensor<Scalar>(p_.sensor[i]);
    diff_ = Differentiator<Scalar>(p_.differentiator);
  }
  const Params& params() const noexcept { return p_; }
  /// True when anything stands between the plant and the controller.
  bool active() const noexcept {
    if (p_.differentiate) return true;
    for (int i = 0; i < N; ++i)
      if (p_.sensed[i]) return true;
    return false;
  }

  /// Starts from the true outputs y0 (the differentiator on the first reading, derivatives 0). That
  /// state is a fixed point of a step with the first reading (its output error is 0), so the
  /// estimates the first sample returns are these whether or not the chain steps at t = 0.
  Values reset(const Values& y0) noexcept {
    Values m = y0;
    for (int i = 0; i < N; ++i)
      if (p_.sensed[i]) {
        sensor_[i].reset(y0(i));
        m(i) = sensor_[i].sample(y0(i));
      }
    if (differentiates()) {
      const int c = p_.channel - 1;
      diff_.reset(m(c));
      for (int k = 1; k <= p_.differentiator.order; ++k) m(c + k) = diff_.estimate(k);
    }
    last_ = m;
    return m;
  }
  /// One sample of the true outputs y, tau after the previous one: what the controller sees.
  Values sample(const Values& y, Scalar tau) noexcept {
    Values m = y;
    for (int i = 0; i < N; ++i)
      if (p_.sensed[i]) m(i) = sensor_[i].sample(y(i));
    if (differentiates()) {  // the estimates of this sample's time, then the sample taken in
      const int c = p_.channel - 1;
      for (int k = 1; k <= p_.differentiator.order; ++k) m(c + k) = diff_.estimate(k);
      diff_.step(m(c), tau);
    }
    last_ = m;
    return m;
  }
  const Values& last() const noexcept { return last_; }
  /// A differentiator is configured and its channels fit the chain (validate() names a bad one).
  bool differentiates() const noexcept {
    return p_.differentiate && p_.channel >= 1 && p_.differentiator.order >= 1 &&
           p_.channel + p_.differentiator.order <= N && p_.differentiator.order <= diff_.order();
  }
  const Differentiator<Scalar>& differentiator() const noexcept { return diff_; }

 private:
  Params p_{};
  Sensor<Scalar> sensor_[N];
  Differentiator<Scalar> diff_{};
  Values last_ = Values::Zero();
};

}  // namespace frictionctl
