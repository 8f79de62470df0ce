// The chapter's section 4 as data: each scenario is a loop description (sim/loop.hpp), printed by
// `frictionctl new NAME`. Parameter choices and their sources are in docs/scenarios.md.
#include "presets.hpp"

#include <stdexcept>

namespace frictionctl::presets {

namespace {

struct Preset {
  const char* name;
  const char* json;
};

// Sec. 4.1. The friction levels are phi mu_k and phi mu_s of eq. (19); lambda stays below the
// open-loop frequency sqrt(alpha/m) = 1; g = [1, 1/m] is the nominal chain of eq. (7).
const char* const kCoulombMass = R"json({
  "name": "coulomb-mass",
  "summary": "Sec. 4.1: mass-spring with Coulomb friction and stiction, eq. (18)-(19); 2-loop IHOSMC on at t = 50 tracks 0.3 sin(0.5 t) under A sin(1.25 t), A +20 % at t = 75, |u| <= 10",
  "plant": {"type": "coulomb-mass", "m": 1.0, "alpha": 1.0, "x10": 0.0, "x20": 0.0},
  "friction": {"model": "coulomb", "Fc": 0.3, "Fs": 0.45, "Fv": 0.0, "dv": 1e-4},
  "controller": {"type": "ihosmc", "delta1": [25.0, 10.0], "delta2": [2.3, 1.0], "lambda": [0.5, 0.5],
                 "g": [1.0, 1.0], "p": [2.0, 2.0], "ff": [1.0, 0.0], "u_min": -10.0, "u_max": 10.0,
                 "observer": true, "anti_windup": true},
  "schedule": [{"t": 0.0, "controller": "none"}, {"t": 50.0, "controller": "controller", "bumpless": true}],
  "reference": {"type": "sines", "amplitude": [0.3], "omega": [0.5], "phase": [0.0]},
  "disturbance": {"type": "sines", "amplitude": [1.0], "omega": [1.25], "phase": [0.0],
                  "t_step": 75.0, "step_fraction": 0.2},
  "options": {"t_end": 100.0, "integrator": "cvode", "rtol": 1e-6, "atol": 1e-8, "dt": 1e-3, "dt_out": 0.01,
              "sample_time": 0.0, "max_step": 0.01, "max_steps": 100000, "kernels": "eigen",
              "stick_slip": "band", "saturation": "switch", "window": [50.0, null]}
})json";

// Sec. 4.2. Twisting: r1 - r2 must exceed the worst-case drift |g/l sin x1| + |tau_d| + ... ~ 12.5.
// The cascade's observers have tracked the plant since t = 0, so it takes over from its own law
// (bumpless = false: matching twisting's momentary +-(r1 + r2) would inject a transient).
const char* const kPendulum = R"json({
  "name": "pendulum",
  "summary": "Sec. 4.2: pendulum with viscous and Coulomb friction, eq. (20), tracking sin(t) under 0.5 sin(2t) + 0.5 cos(5t); twisting for t < 15, 2-loop IHOSMC from t = 15",
  "plant": {"type": "pendulum", "m": 1.0, "l": 1.0, "g": 9.81, "v_s": 0.2, "p_s": 0.5, "x10": 0.0, "x20": 0.0},
  "twisting": {"type": "twisting", "r1": 30.0, "r2": 15.0, "u_min": -50.0, "u_max": 50.0},
  "controller": {"type": "ihosmc", "delta1": [12.0, 7.0], "delta2": [1.0, 0.5], "lambda": [2.0, 10.0],
                 "g": [1.0, 1.0], "p": [2.0, 2.0], "ff": [1.0, 0.0], "u_min": -50.0, "u_max": 50.0,
                 "observer": true, "anti_windup": true},
  "schedule": [{"t": 0.0, "controller": "twisting"}, {"t": 15.0, "controller": "controller", "bumpless": false}],
  "reference": {"type": "sines", "amplitude": [1.0], "omega": [1.0], "phase": [0.0]},
  "disturbance": {"type": "sines", "amplitude": [0.5, 0.5], "omega": [2.0, 5.0], "phase": [0.0, 1.5707963267948966]},
  "options": {"t_end": 30.0, "integrator": "rk4", "rtol": 1e-6, "atol": 1e-8, "dt": 1e-4, "dt_out": 0.001,
              "sample_time": 0.0, "max_step": 0.001, "max_steps": 100000, "kernels": "eigen",
              "stick_slip": "band", "saturation": "switch"}
})json";

// Sec. 4.3. Outer loop: the chapter's 25 / 2.3; each inner loop faster than the loop it serves
// (docs/scenarios.md); g = [1, K_T/J, b] is the nominal chain. RK4 (if chosen) needs dt <= ~3e-6.
const char* const kInductionMotor = R"json({
  "name": "induction-motor",
  "summary": "Sec. 4.3: field-oriented induction motor with LuGre friction, eq. (21)-(23), 0.8 N m load; 3-loop IHOSMC tracks 5.6 sin(0.4 pi t) sin(0.02 pi t), eq. (24)",
  "plant": {"type": "induction-motor", "J": 0.01, "K_T": 1.0, "a1": -50.0, "a2": -100.0, "b": 50.0,
            "x10": 0.0, "x20": 0.0, "x30": 0.0},
  "friction": {"model": "lugre", "sigma0": 1e5, "sigma1": 316.22776601683796, "sigma2": 0.4, "Fc": 1.0, "Fs": 1.5,
               "vs": 1e-3, "vd": null},
  "controller": {"type": "ihosmc", "delta1": [25.0, 100.0, 500.0], "delta2": [2.3, 10.0, 50.0],
                 "lambda": [5.0, 20.0, 50.0], "g": [1.0, 100.0, 50.0], "p": [2.0, 2.0, 2.0], "ff": [1.0, 0.0, 0.0],
                 "u_min": -100.0, "u_max": 100.0, "observer": true, "anti_windup": true},
  "reference": {"type": "sines", "amplitude": [5.6], "omega": [1.2566370614359172], "phase": [0.0],
                "envelope_omega": 0.06283185307179587},
  "disturbance": {"type": "constant", "value": 0.8},
  "options": {"t_end": 100.0, "integrator": "cvode", "rtol": 1e-6, "atol": 1e-9, "dt": 2e-6, "dt_out": 0.01,
              "sample_time": 0.0, "max_step": null, "max_steps": 100000, "kernels": "eigen",
              "stick_slip": "band", "saturation": "switch"}
})json";

// Sec. 4.4. Holding the gap at 0 takes u ~ -F0 = -2, so the limits +-3 exceed it and the input
// saturates only while the oscillation is caught. saturation = events: about 0.9 s after the
// hand-over the anti-windup holds the state on u = u_min for 0.03 s (a sliding motion), which only
// the located limit crossings with their Filippov mode resolve as the tolerance tightens.
const char* const kMaglev = R"json({
  "name": "maglev",
  "summary": "Sec. 4.4: superconducting levitation with hysteresis, eq. (25)-(26), periodic excitation; 2-loop IHOSMC on at t = 100 regulates the gap to 0, saturating early",
  "plant": {"type": "maglev", "delta": 0.2, "gamma": 10.0, "F0": 2.0, "mu1": 0.2, "mu2": 0.2, "eps": 0.01,
            "x10": 0.0, "x20": 0.0, "x30": 0.0},
  "controller": {"type": "ihosmc", "delta1": [25.0, 10.0], "delta2": [2.3, 1.0], "lambda": [0.5, 0.5],
                 "g": [1.0, 1.0], "p": [2.0, 2.0], "ff": [1.0, 0.0], "u_min": -3.0, "u_max": 3.0,
                 "observer": true, "anti_windup": true},
  "schedule": [{"t": 0.0, "controller": "none"}, {"t": 100.0, "controller": "controller", "bumpless": true}],
  "reference": {"type": "constant", "value": 0.0},
  "disturbance": {"type": "sines", "amplitude": [0.5], "omega": [1.2], "phase": [0.0]},
  "options": {"t_end": 200.0, "integrator": "cvode", "rtol": 1e-6, "atol": 1e-8, "dt": 1e-3, "dt_out": 0.01,
              "sample_time": 0.0, "max_step": 0.01, "max_steps": 100000, "kernels": "eigen",
              "stick_slip": "band", "saturation": "events", "window": [100.0, null]}
})json";

// The motor of section 4.3 as firmware would run it (issue 19), as a JSON merge patch (RFC 7386) of
// the motor preset: a 4096-count encoder on the angle, the speed from Levant's first-order
// differentiator of the encoder reading, the current measured, the cascade sampled at 1 kHz. Between
// the samples the plant runs under RODAS (integrator = rodas4): a one-step method goes on across the
// held input's jumps where CVODE's BDF restarts at order 1 at every sample (docs/integrators.md).
const char* const kInductionMotorEncoderPatch = R"json({
  "name": "induction-motor-encoder",
  "summary": "Sec. 4.3 motor with position-only feedback: 4096-count encoder on the angle, speed from Levant's differentiator (L = 50), 3-loop IHOSMC sampled at 1 kHz",
  "sensors": {"y1": {"counts_per_unit": 651.8986469044033}},
  "differentiator": {"channel": 1, "order": 1, "filter": 0, "L": 50.0, "taylor": true},
  "options": {"sample_time": 1e-3, "integrator": "rodas4", "window": [10.0, null]}
})json";

const Preset kPresets[] = {
    {"coulomb-mass", kCoulombMass},
    {"pendulum", kPendulum},
    {"induction-motor", kInductionMotor},
    {"maglev", kMaglev},
};

struct DerivedPreset {
  const char* name;
  const char* base;
  const char* patch;
};

const DerivedPreset kDerived[] = {
    {"induction-motor-encoder", "induction-motor", kInductionMotorEncoderPatch},
};

}  // namespace

std::vector<std::string> names() {
  std::vector<std::string> n;
  for (const auto& p : kPresets) n.emplace_back(p.name);
  for (const auto& p : kDerived) n.emplace_back(p.name);
  return n;
}

nlohmann::json description(const std::string& name) {
  for (const auto& p : kPresets)
    if (name == p.name) return nlohmann::json::parse(p.json);
  for (const auto& p : kDerived)
    if (name == p.name) {
      nlohmann::json d = description(p.base);
      d.merge_patch(nlohmann::json::parse(p.patch));
      return d;
    }
  std::string known;
  for (const auto& n : names()) known += std::string(known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown scenario '" + name + "'; known: " + known);
}

}  // namespace frictionctl::presets
