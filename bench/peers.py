"""The presets written as a Python user would without frictionctl, for `make bench`.

One set of plain-Python functions holds the equations (the plants of include/frictionctl/plants/,
the Coulomb and LuGre friction laws, the IHOSMC cascade with its observers of
include/frictionctl/control/cascade.hpp, twisting, the signals of sim/signal.hpp). The same source
serves two peers, so they cannot drift apart:

- scipy: the functions called as they are, from a ``solve_ivp`` right-hand side (every call in Python);
- numba: the functions compiled by ``numba.njit`` and wrapped in a ``numba.cfunc`` that numbalsoda's
  ``lsoda`` (LSODA in C) or ``dop853`` (explicit Dormand-Prince 8) calls with no Python in between --
  what a speed-minded user writes; and a numba-compiled RK4 with our step, for the pendulum, whose
  preset runs RK4.

Parameters come from ``fc.describe`` into one flat float64 array ``p`` (numbalsoda's ``data``
pointer), so a sweep varies a parameter without recompiling. ``p[0]`` counts right-hand-side
evaluations (numbalsoda reports no statistics); ``p[1]`` is the schedule stage in control.

Hand-overs are reproduced the way a user would: integrate up to the switch time, set the incoming
controller's integral states as our ``Cascade::match_output`` does (bumpless), restart the
integrator there. Every time our simulator stops at (hand-overs, the disturbance's amplitude step)
ends a segment here too.

A sampled preset (SAMPLED: induction-motor-encoder) runs as simulate.hpp's sampled-data loop, all
of it in one numba function (``run_sampled``): at every sample the encoder's quantiser, Levant's
differentiator, the cascade's law and its Euler step, the input held (zero-order hold); between
samples the plant alone, by numbalsoda's ``lsoda`` called from inside that function (restarted at
every sample, as CVODE is) or by RK4 with our steps. The RK4 peer repeats our arithmetic and our
trace to the bit. The LSODA peer follows CVODE to the solvers' tolerance until the first sample at
which the angle lies within their difference of a half count: there the two read different counts,
from that sample on the differentiator's speed estimate and the input differ, and the loop settles a
few counts apart. Our own run at a tenth of the tolerances parts from our default run the same way,
at the same sample: the quantised loop converges in the tolerance only up to its first such sample.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from types import SimpleNamespace
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

# ---- the layout of the parameter array p ----
P_COUNT = 0     # right-hand-side evaluations (incremented by every call)
P_STAGE = 1     # schedule stage in control (0, 1)
KMAX = 4        # sine terms per signal
SIG = 6 + 3 * KMAX
P_REF = 2
P_DIST = P_REF + SIG
P_PLANT = P_DIST + SIG          # plant and friction parameters (16 slots)
P_CTRL = P_PLANT + 16           # cascade: N, u_min, u_max, observer, anti_windup, then 8 per loop
CSTRIDE = 8
P_TWIST = P_CTRL + 5 + 3 * CSTRIDE
# the sampled form (control/sensor.hpp, differentiator.hpp): the held input, per channel a sensor
# [quantize, counts_per_unit], Levant's differentiator [on, channel, order, taylor, gain_0..7, power_0..7]
P_HELD = P_TWIST + 4
NCH = 3                         # measured channels (the longest chain)
P_SENS = P_HELD + 1
DMAX = 7                        # highest differentiator order (kMaxDifferentiatorOrder)
P_DIFF = P_SENS + 2 * NCH
NP = P_DIFF + 4 + 2 * (DMAX + 1)

SCENARIOS = ("coulomb-mass", "pendulum", "induction-motor", "maglev", "induction-motor-encoder")
# the presets whose controller is sampled (run_defaults.sample_time > 0): the peer runs the sample loop
SAMPLED = ("induction-motor-encoder",)
# chain length N (cascade loops), plant states
SIZES = {"coulomb-mass": (2, 2), "pendulum": (2, 2), "induction-motor": (3, 4), "maglev": (2, 3),
         "induction-motor-encoder": (3, 4)}


def _identity(f):
    return f


def equations(jit: Callable = _identity) -> SimpleNamespace:
    """The closed-loop right-hand sides ``rhs(t, X, dX, p)`` of the four presets and the helpers
    they use, each passed through ``jit`` (identity: plain Python for scipy; ``numba.njit``)."""

    @jit
    def signal(t, p, o):
        """sim/signal.hpp Sines (a constant is offset = value, no terms): value and derivative."""
        base = p[o]
        dbase = 0.0
        for i in range(int(p[o + 1])):
            a = p[o + 6 + 3 * i]
            w = p[o + 7 + 3 * i]
            arg = w * t + p[o + 8 + 3 * i]
            base += a * math.sin(arg)
            dbase += a * w * math.cos(arg)
        env = 1.0
        denv = 0.0
        if p[o + 2] != 0.0:
            arg = p[o + 2] * t + p[o + 3]
            env = math.sin(arg)
            denv = p[o + 2] * math.cos(arg)
        k = 1.0 + p[o + 5] if (p[o + 5] != 0.0 and t >= p[o + 4]) else 1.0
        return k * env * base, k * (denv * base + env * dbase)

    @jit
    def sign(x):
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)

    @jit
    def clamp(x, lo, hi):
        return lo if x < lo else (hi if x > hi else x)

    @jit
    def sigma_rate(e, inv_p):
        """Eq. (12)'s integrand sig(e, 1/p); sqrt for p = 2 as ihosmc.hpp."""
        if inv_p == 0.5:
            return math.copysign(math.sqrt(abs(e)), e)
        return 0.0 if e == 0.0 else sign(e) * abs(e) ** inv_p

    @jit
    def cascade(X, xo, dX, p, r, dr):
        """Cascade::evaluate, eq. (12)-(17): y_i = X[i], controller states X[xo:xo + 2N]
        ([sigma_0..sigma_N-1, w_0..w_N-1]); writes their derivatives, returns the saturated u and
        the law's unsaturated value v."""
        co = P_CTRL
        n = int(p[co])
        umin = p[co + 1]
        umax = p[co + 2]
        obs = p[co + 3] != 0.0
        ri = r
        dri = dr
        v = 0.0
        eta = 0.0
        for i in range(n):
            b = co + 5 + CSTRIDE * i
            d1 = p[b]
            d2 = p[b + 1]
            inv_g = p[b + 2]
            lam = p[b + 5]
            g = p[b + 6]
            y = X[i]
            e = y - ri
            eta = lam * (X[xo + n + i] + y) if obs else 0.0
            rate = sigma_rate(e, p[b + 3])
            dX[xo + i] = rate
            v = -inv_g * (eta - p[b + 4] * dri + d1 * e + d2 * X[xo + i])
            if i + 1 < n:
                if p[b + CSTRIDE + 4] != 0.0:  # the next loop's feed-forward: derivative-free dr estimate
                    ydot = eta + g * X[i + 1]
                    dri = -inv_g * (d1 * (ydot - dri) + d2 * rate)
                dX[xo + n + i] = -g * X[i + 1] - eta if obs else 0.0
                ri = v
        u = clamp(v, umin, umax)
        gl = p[co + 5 + CSTRIDE * (n - 1) + 6]
        dX[xo + 2 * n - 1] = -gl * u - eta if obs else 0.0
        if p[co + 4] != 0.0 and u != v:  # anti-windup (saturation.hpp): conditional integration
            for i in range(n):
                du = p[co + 5 + CSTRIDE * i + 7] * dX[xo + i]
                if (v > umax and du > 0.0) or (v < umin and du < 0.0):
                    dX[xo + i] = 0.0
        return u, v

    @jit
    def cascade_track(X, xo, dX, p, u_applied):
        """Cascade::track: integrals held, observers fed the input the plant really gets."""
        co = P_CTRL
        n = int(p[co])
        obs = p[co + 3] != 0.0
        for i in range(n):
            b = co + 5 + CSTRIDE * i
            dX[xo + i] = 0.0
            ui = X[i + 1] if i + 1 < n else u_applied
            dX[xo + n + i] = -p[b + 6] * ui - p[b + 5] * (X[xo + n + i] + X[i]) if obs else 0.0

    @jit
    def twisting(X, p, r, dr):
        e = X[0] - r
        de = X[1] - dr
        o = P_TWIST
        return clamp(-p[o] * sign(e) - p[o + 1] * sign(de), p[o + 2], p[o + 3])

    @jit
    def rhs_coulomb_mass(t, X, dX, p):
        """Eq. (18)-(19), Coulomb friction with stiction in the Karnopp band |v| <= dv; schedule
        none -> cascade."""
        p[P_COUNT] += 1.0
        r, dr = signal(t, p, P_REF)
        d, _ = signal(t, p, P_DIST)
        if p[P_STAGE] == 0.0:
            u = 0.0
            cascade_track(X, 2, dX, p, u)
        else:
            u, _ = cascade(X, 2, dX, p, r, dr)
        o = P_PLANT
        m, alpha, Fc, Fs, Fv, dv = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], p[o + 5]
        v = X[1]
        fa = u + d - alpha * X[0]
        if abs(v) <= dv:
            F = clamp(fa, -Fs, Fs)
        else:
            F = Fc * sign(v) + Fv * v
        dX[0] = v
        dX[1] = (fa - F) / m

    @jit
    def rhs_pendulum(t, X, dX, p):
        """Eq. (20); schedule twisting -> cascade (whose observers track from t = 0)."""
        p[P_COUNT] += 1.0
        r, dr = signal(t, p, P_REF)
        d, _ = signal(t, p, P_DIST)
        if p[P_STAGE] == 0.0:
            u = twisting(X, p, r, dr)
            cascade_track(X, 2, dX, p, u)
        else:
            u, _ = cascade(X, 2, dX, p, r, dr)
        o = P_PLANT
        m, l, g, v_s, p_s = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4]
        J = m * l * l
        dX[0] = X[1]
        dX[1] = -g * math.sin(X[0]) / l - (v_s * X[1] + p_s * sign(X[1])) / J + d + u / J

    @jit
    def plant_induction_motor(X, dX, p, u, d):
        """InductionMotor::deriv with LuGre: writes dX[0:4]."""
        o = P_PLANT
        J, KT, a1, a2, b = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4]
        s0, s1, s2, Fc, Fs, vs = p[o + 5], p[o + 6], p[o + 7], p[o + 8], p[o + 9], p[o + 10]
        v = X[1]
        q = v / vs
        gv = Fc + (Fs - Fc) * math.exp(-q * q)
        dz = v - s0 * abs(v) * X[3] / gv
        F = s0 * X[3] + s1 * dz + s2 * v
        dX[0] = v
        dX[1] = (KT * X[2] - d - F) / J
        dX[2] = a1 * v + a2 * X[2] + b * u
        dX[3] = dz

    @jit
    def rhs_induction_motor(t, X, dX, p):
        """Eq. (21)-(23) with LuGre (sigma1 constant: vd = inf, null in JSON), 3-loop cascade from t = 0."""
        p[P_COUNT] += 1.0
        r, dr = signal(t, p, P_REF)
        d, _ = signal(t, p, P_DIST)
        u, _ = cascade(X, 4, dX, p, r, dr)
        plant_induction_motor(X, dX, p, u, d)

    @jit
    def held_induction_motor(t, X, dX, p):
        """The plant alone under the input held at p[P_HELD] (sampled form: simulate.hpp's HeldRhs)."""
        p[P_COUNT] += 1.0
        d, _ = signal(t, p, P_DIST)
        plant_induction_motor(X, dX, p, p[P_HELD], d)

    @jit
    def rhs_maglev(t, X, dX, p):
        """Eq. (25)-(26) as maglev.hpp reads them; schedule none -> cascade."""
        p[P_COUNT] += 1.0
        r, dr = signal(t, p, P_REF)
        d, _ = signal(t, p, P_DIST)
        if p[P_STAGE] == 0.0:
            u = 0.0
            cascade_track(X, 3, dX, p, u)
        else:
            u, _ = cascade(X, 3, dX, p, r, dr)
        o = P_PLANT
        delta, gamma, F0, mu1, mu2, eps = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], p[o + 5]
        v = X[1]
        if v >= eps:
            h = mu1
        elif v <= -eps:
            h = -mu2
        else:
            h = (mu1 - mu2) / 2.0 + (mu1 + mu2) * v / (2.0 * eps)
        dX[0] = v
        dX[1] = -delta * v - X[0] + X[2] + d + u
        dX[2] = -gamma * (X[2] - F0 * math.exp(-X[0]) * (1.0 - h))

    # ---- the sampled form: sensors, Levant's differentiator, the controller's Euler step ----

    @jit
    def before(a, b):
        """simulate.hpp's `before`: times this close are one instant."""
        return b - a > 1e-10 * max(1.0, abs(b))

    @jit
    def quantise(y, counts):
        """Sensor::read without noise: round(y counts) / counts, halves away from zero as std::round;
        beyond 2^52 counts a double is already a whole count."""
        m = y * counts
        if abs(m) < 4503599627370496.0:
            a = abs(m)
            q = math.floor(a)
            if a - q >= 0.5:
                q += 1.0
            return math.copysign(q, m) / counts
        return y

    @jit
    def levant_step(c, f, tau, p, nx):
        """Differentiator::step (no filter states): takes the sample f of t_k, advances the
        estimates c[0..nd] to t_k + tau; nx is scratch."""
        o = P_DIFF
        nd = int(p[o + 2])
        taylor = p[o + 3] != 0.0
        phi = c[0] - f
        for i in range(nd + 1):
            g = p[o + 4 + i]
            if i == nd:
                corr = -g * sign(phi)
            else:
                corr = -g * (0.0 if phi == 0.0 else sign(phi) * abs(phi) ** p[o + 4 + DMAX + 1 + i])
            drift = 0.0
            if taylor:
                term = 1.0
                for m in range(1, nd - i + 1):
                    term *= tau / m
                    drift += term * c[i + m]
            elif i < nd:
                drift = tau * c[i + 1]
            nx[i] = c[i] + tau * corr + drift
        for i in range(nd + 1):
            c[i] = nx[i]

    @jit
    def measure(x, ym, c, scratch, first, tau, p):
        """MeasurementChain::reset (first) or ::sample of the true outputs x[0:ny]: sensors (the
        quantisers), then the differentiator on its channel, whose estimates replace the channels
        after it: at a sample the estimates of that sample's time, then the new reading taken in;
        at the reset the reading itself, derivative estimates 0 and no step."""
        ny = ym.shape[0]
        for i in range(ny):
            ym[i] = x[i]
            if p[P_SENS + 2 * i] != 0.0:
                ym[i] = quantise(x[i], p[P_SENS + 2 * i + 1])
        o = P_DIFF
        if p[o] != 0.0:
            ch = int(p[o + 1]) - 1
            nd = int(p[o + 2])
            if first:
                for i in range(c.shape[0]):
                    c[i] = 0.0
                c[0] = ym[ch]
            for k in range(1, nd + 1):
                ym[ch + k] = c[k]
            if not first:
                levant_step(c, ym[ch], tau, p, scratch)

    @jit
    def cascade_step(ym, xc, X, dX, p, r, dr, tau):
        """Cascade::discrete_step (explicit): the law at the measurement ym and the Euler step of
        the controller states xc ([sigma, w], 2N); X, dX: scratch of 3N. Returns (u, u_unsat)."""
        n = int(p[P_CTRL])
        for i in range(n):
            X[i] = ym[i]
        for i in range(2 * n):
            X[n + i] = xc[i]
        u, v = cascade(X, n, dX, p, r, dr)
        for i in range(2 * n):
            xc[i] += tau * dX[n + i]
        return u, v

    @jit
    def metrics_coulomb_mass(Y, t, p, w0, w1, t_on):
        """MetricsAccumulator (sim/metrics.hpp) over the rows t in [w0, w1] of the coulomb-mass's
        states Y: [iae, ise, itae, rms, max |e|, chattering, control energy, saturated fraction],
        the input from the cascade at each row (none, u = 0, before the hand-over at t_on)."""
        dX = np.empty(Y.shape[1])
        iae = ise = itae = energy = tv = sat_time = emax = 0.0
        t_first = t_prev = e_prev = u_prev = 0.0
        sat_prev = False
        n = 0
        for j in range(t.shape[0]):
            tj = t[j]
            if tj < w0 or tj > w1:
                continue
            r, dr = signal(tj, p, P_REF)
            e = Y[j, 0] - r
            u = 0.0
            v = 0.0
            if tj >= t_on:
                u, v = cascade(Y[j], 2, dX, p, r, dr)
            if n > 0:
                h = tj - t_prev
                iae += h * (abs(e) + abs(e_prev)) / 2.0
                ise += h * (e * e + e_prev * e_prev) / 2.0
                itae += h * ((tj - t_first) * abs(e) + (t_prev - t_first) * abs(e_prev)) / 2.0
                energy += h * (u * u + u_prev * u_prev) / 2.0
                tv += abs(u - u_prev)
                if sat_prev:
                    sat_time += h
            else:
                t_first = tj
            emax = max(emax, abs(e))
            t_prev, e_prev, u_prev, sat_prev = tj, e, u, u != v
            n += 1
        span = t_prev - t_first
        out = np.zeros(8)
        out[0], out[1], out[2], out[4], out[6] = iae, ise, itae, emax, energy
        if span > 0.0:
            out[3] = math.sqrt(ise / span)
            out[5] = tv / span
            out[7] = sat_time / span
        return out

    return SimpleNamespace(signal=signal, sigma_rate=sigma_rate, cascade=cascade, cascade_track=cascade_track, twisting=twisting,
                           metrics_coulomb_mass=metrics_coulomb_mass, before=before, quantise=quantise,
                           levant_step=levant_step, measure=measure, cascade_step=cascade_step,
                           rhs={"coulomb-mass": rhs_coulomb_mass, "pendulum": rhs_pendulum,
                                "induction-motor": rhs_induction_motor, "maglev": rhs_maglev,
                                "induction-motor-encoder": rhs_induction_motor},
                           held={"induction-motor-encoder": held_induction_motor})


PLAIN = equations()


# ---- parameters from fc.describe ----

def params_of(describe: dict) -> Dict[str, dict]:
    return {sec: {q["name"]: q["value"] for q in items} for sec, items in describe["parameters"].items()}


def _pack_signal(p: np.ndarray, o: int, s: dict) -> None:
    if s["type"] == "constant":
        p[o] = s["value"]
        return
    assert s["type"] == "sines", s["type"]
    k = len(s["amplitude"])
    assert k <= KMAX
    p[o:o + 6] = [s["offset"], k, s["envelope_omega"], s["envelope_phase"], s["t_step"], s["step_fraction"]]
    for i in range(k):
        p[o + 6 + 3 * i:o + 9 + 3 * i] = [s["amplitude"][i], s["omega"][i], s["phase"][i]]


def pack(name: str, P: Dict[str, dict], **plant_overrides: float) -> np.ndarray:
    """The flat parameter array of preset `name` (P from params_of(fc.describe(name)))."""
    p = np.zeros(NP)
    _pack_signal(p, P_REF, P["reference"])
    _pack_signal(p, P_DIST, P["disturbance"])
    pl = dict(P["plant"], **plant_overrides)
    fr = P.get("friction", {})
    o = P_PLANT
    if name == "coulomb-mass":
        assert fr["model"] == "coulomb"
        p[o:o + 6] = [pl["m"], pl["alpha"], fr["Fc"], fr["Fs"], fr["Fv"], fr["dv"]]
    elif name == "pendulum":
        p[o:o + 5] = [pl["m"], pl["l"], pl["g"], pl["v_s"], pl["p_s"]]
        tw = P["twisting"]
        p[P_TWIST:P_TWIST + 4] = [tw["r1"], tw["r2"], tw["u_min"], tw["u_max"]]
    elif name in ("induction-motor", "induction-motor-encoder"):
        assert fr["model"] == "lugre" and fr["vd"] is None
        p[o:o + 11] = [pl["J"], pl["K_T"], pl["a1"], pl["a2"], pl["b"],
                       fr["sigma0"], fr["sigma1"], fr["sigma2"], fr["Fc"], fr["Fs"], fr["vs"]]
    elif name == "maglev":
        p[o:o + 6] = [pl["delta"], pl["gamma"], pl["F0"], pl["mu1"], pl["mu2"], pl["eps"]]
    else:
        raise ValueError(name)
    c = P["controller"]
    assert c["type"] == "ihosmc"
    n = len(c["delta1"])
    p[P_CTRL:P_CTRL + 5] = [n, c["u_min"], c["u_max"], float(c["observer"]), float(c["anti_windup"])]
    k = 1.0  # d u / d sigma_i through the loops below i (Cascade::configure)
    dus = [0.0] * n
    for i in reversed(range(n)):
        dus[i] = -c["delta2"][i] * (1.0 / c["g"][i]) * k
        k *= c["delta1"][i] * (1.0 / c["g"][i])
    for i in range(n):
        b = P_CTRL + 5 + CSTRIDE * i
        p[b:b + 8] = [c["delta1"][i], c["delta2"][i], 1.0 / c["g"][i], 1.0 / c["p"][i], c["ff"][i],
                      c["lambda"][i], c["g"][i], dus[i]]
    _pack_measurement(p, P)
    return p


def _pack_measurement(p: np.ndarray, P: Dict[str, dict]) -> None:
    """The sensors (sensors.yN) and the differentiator of a sampled preset (control/sensor.hpp):
    quantisers, and Levant's coefficients as Differentiator::configure computes them."""
    for i in range(NCH):
        s = P.get(f"sensors.y{i + 1}")
        if s is None:
            continue
        # the peer has no noise generator and no delay line: the encoder preset uses neither
        assert s["noise_sd"] == 0.0 and s["delay"] == 0, s
        p[P_SENS + 2 * i:P_SENS + 2 * i + 2] = [float(s["quantize"]), s["counts_per_unit"]]
    d = P.get("differentiator")
    if d is None:
        return
    assert d["filter"] == 0 and 1 <= d["order"] <= DMAX, d  # the classical differentiator only
    n = int(d["order"])
    lam = [1.1, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 12.0]  # Levant's standard sequence
    lt = [0.0] * (n + 1)
    lt[n] = lam[n]
    for k in range(n - 1, -1, -1):
        lt[k] = lam[k] * lt[k + 1] ** (k / (k + 1))
    o = P_DIFF
    p[o:o + 4] = [1.0, d["channel"], n, float(d["taylor"])]
    for j in range(n + 1):
        p[o + 4 + j] = lt[n - j] * d["L"] ** ((j + 1) / (n + 1))
        p[o + 4 + DMAX + 1 + j] = (n - j) / (n + 1)


def schedule_of(P: Dict[str, dict]) -> List[dict]:
    """[{t, controller, bumpless}] in order."""
    s = P.get("schedule", {})
    out = []
    k = 0
    while f"{k}.t" in s:
        out.append({"t": s[f"{k}.t"], "controller": s[f"{k}.controller"], "bumpless": s[f"{k}.bumpless"]})
        k += 1
    return out


def initial_state(name: str, P: Dict[str, dict]) -> np.ndarray:
    """Plant state from the preset, friction states 0, integrals 0, observers at eta_hat = 0."""
    n, nx = SIZES[name]
    pl = P["plant"]
    X0 = np.zeros(nx + 2 * n)
    for i in range(min(nx, 3)):
        key = f"x{i + 1}0"
        if key in pl:
            X0[i] = pl[key]
    X0[nx + n:nx + 2 * n] = -X0[:n]  # w = eta_hat / lambda - y with eta_hat = 0
    return X0


def events(name: str, P: Dict[str, dict], t_end: float) -> Tuple[List[float], List[float]]:
    """(hand-over times, all stop times) in (0, t_end), as our simulator stops there."""
    switches = [s["t"] for s in schedule_of(P)[1:]]
    stops = list(switches)
    for sec in ("reference", "disturbance"):
        s = P[sec]
        if s["type"] == "sines" and s["step_fraction"] != 0.0:
            stops.append(s["t_step"])
    stops = sorted({t for t in stops if 0.0 < t < t_end})
    return switches, stops


def match_output(name: str, X: np.ndarray, p: np.ndarray, t: float, u_target: float) -> None:
    """Cascade::match_output in place: the bumpless hand-over (inner references = measured next
    states, the last integral such that the law outputs u_target). Plain Python: once per run."""
    n, nx = SIZES[name]
    r, dr = PLAIN.signal(t, p, P_REF)
    co = P_CTRL
    obs = p[co + 3] != 0.0
    ri, dri = r, dr
    for i in range(n):
        b = co + 5 + CSTRIDE * i
        d1, d2, inv_g, inv_p, ff, lam, g = p[b:b + 7]
        e = X[i] - ri
        eta = lam * (X[nx + n + i] + X[i]) if obs else 0.0
        target = X[i + 1] if i + 1 < n else u_target
        X[nx + i] = (-target / inv_g - eta + ff * dri - d1 * e) / d2
        if i + 1 < n:
            if p[b + CSTRIDE + 4] != 0.0:
                ydot = eta + g * X[i + 1]
                dri = -inv_g * (d1 * (ydot - dri) + d2 * PLAIN.sigma_rate(e, inv_p))
            ri = target


def hand_over(name: str, X: np.ndarray, p: np.ndarray, t: float, stage: dict) -> None:
    """What Schedule::on_switch does at t for the incoming stage (the cascade, which tracked)."""
    prev = int(p[P_STAGE])
    if stage["bumpless"]:
        # the outgoing stage's output at t: 0 for "none"; twisting hands over with bumpless = false
        assert prev == 0 and name in ("coulomb-mass", "maglev"), "only none -> cascade is matched here"
        match_output(name, X, p, t, 0.0)
    p[P_STAGE] = prev + 1


def segments(t_grid: np.ndarray, stops: Sequence[float]) -> List[Tuple[int, int]]:
    """Index ranges [i0, i1] (inclusive) of the output grid between stops; a stop is a grid point."""
    cuts = [0]
    for ts in stops:
        k = int(np.argmin(np.abs(t_grid - ts)))
        assert abs(t_grid[k] - ts) < 1e-9, f"stop {ts} is not on the output grid"
        cuts.append(k)
    cuts.append(len(t_grid) - 1)
    return list(zip(cuts[:-1], cuts[1:]))


def drive(name: str, P: Dict[str, dict], t_grid: np.ndarray, p,
          integrate: Callable[[np.ndarray, np.ndarray], Tuple[Optional[np.ndarray], bool, str]],
          locate: bool = False) -> Tuple[np.ndarray, bool, str]:
    """Integrates segment by segment with `integrate(X0, t_seg) -> (Y [len(t_seg) x n], ok, msg)`,
    with the hand-overs in between. Returns the states on t_grid (up to a failure) and, for a
    failure, a message naming the segment or, with `locate`, the output interval where it failed
    (found by integrating the failed segment again one output interval at a time)."""
    switches, stops = events(name, P, float(t_grid[-1]))
    stages = schedule_of(P)
    X = initial_state(name, P)
    p[P_STAGE] = 0.0
    Y = np.empty((len(t_grid), len(X)))
    Y[0] = X
    for i0, i1 in segments(t_grid, stops):
        t0 = float(t_grid[i0])
        if any(abs(t0 - ts) < 1e-9 for ts in switches):
            hand_over(name, X, p, t0, stages[int(p[P_STAGE]) + 1])
        seg, ok, msg = integrate(X.copy(), t_grid[i0:i1 + 1])
        if not ok:
            where = f"in [{t0:g}, {t_grid[i1]:g}]"
            if locate:
                count = p[P_COUNT]
                for k in range(i0, i1):
                    step, ok_k, _ = integrate(X.copy(), t_grid[k:k + 2])
                    if not ok_k:
                        where = f"in [{t_grid[k]:g}, {t_grid[k + 1]:g}]"
                        break
                    X = step[-1].copy()
                p[P_COUNT] = count  # the first attempt's evaluations are what the run cost
            return Y[:i0 + 1], False, f"{msg} {where}"
        Y[i0:i1 + 1] = seg
        X = seg[-1].copy()
    return Y, True, ""


# ---- the scipy peer ----

class _OverBudget(Exception):
    def __init__(self, t: float):
        self.t = t


def scipy_rhs(name: str, p: list, deadline: float = math.inf):
    """fun(t, X) for solve_ivp: the plain-Python equations on Python floats; p (a list) is shared
    with the driver, which sets the stage in it, and counts the calls. Past `deadline`
    (time.perf_counter()), checked every 4096 calls, it stops the integration."""
    import time
    f = PLAIN.rhs[name]
    n = SIZES[name][1] + 2 * SIZES[name][0]

    def fun(t, X, _f=f, _n=n, _p=p):
        dX = [0.0] * _n
        _f(t, X.tolist(), dX, _p)
        if _p[P_COUNT] % 4096.0 == 0.0 and time.perf_counter() > deadline:
            raise _OverBudget(t)
        return dX

    return fun


def run_scipy(name: str, P: Dict[str, dict], t_grid: np.ndarray, rtol: float, atol: float, method: str = "LSODA",
              max_step: float = math.inf, budget: float = math.inf) -> Tuple[np.ndarray, bool, str, int, int]:
    """scipy's solver `method` (what solve_ivp runs: its step loop, the outputs from its dense output)
    on the plain-Python right-hand side; (states on t_grid, ok, message, RHS evals, steps). A run
    that takes longer than `budget` seconds is stopped and reported with the time it reached."""
    import time
    from scipy.integrate import BDF, DOP853, LSODA, RK45, Radau
    cls = {"LSODA": LSODA, "BDF": BDF, "Radau": Radau, "DOP853": DOP853, "RK45": RK45}[method]
    pl = pack(name, P).tolist()  # a list: indexing Python floats is several times faster than a numpy array
    fun = scipy_rhs(name, pl, time.perf_counter() + budget)
    steps = [0]

    def integrate(X0, ts):
        s = cls(fun, float(ts[0]), X0, float(ts[-1]), rtol=rtol, atol=atol, max_step=max_step)
        Y = np.empty((len(ts), len(X0)))
        Y[0] = X0
        k = 1
        while s.status == "running":
            msg = s.step()
            steps[0] += 1
            if s.status == "failed":
                return None, False, msg
            if k < len(ts) and ts[k] <= s.t:
                dense = s.dense_output()
                j = int(np.searchsorted(ts, s.t, side="right"))
                Y[k:j] = dense(ts[k:j]).T
                k = j
        return Y, True, ""

    try:
        Y, ok, msg = drive(name, P, t_grid, pl, integrate)  # drive sets the stage in the same list
    except _OverBudget as e:
        return np.empty((0, 0)), False, f"stopped after {budget:g} s at t = {e.t:.4g}", int(pl[P_COUNT]), steps[0]
    return Y, ok, msg, int(pl[P_COUNT]), steps[0]


# ---- the numba peer ----

@contextlib.contextmanager
def quiet_c_output():
    """numbalsoda's C solvers print when they give up ("[lsoda] 100000 steps taken before reaching
    tout", DOP853's "the problem seems to become stiff"), thousands of lines in a sweep: file
    descriptors 1 and 2 go to /dev/null meanwhile (the failure is reported as a value anyway)."""
    import ctypes
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C's buffered stdout, before it points back
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def silence_worker() -> None:
    """Pool initializer: a worker's C output to /dev/null for good."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)


_NUMBA: Optional[SimpleNamespace] = None


def numba_peer() -> SimpleNamespace:
    """The equations compiled by numba.njit, a numba.cfunc per preset for numbalsoda, and a
    compiled RK4 driver; compiled once per process (first call: a few seconds)."""
    global _NUMBA
    if _NUMBA is not None:
        return _NUMBA
    import numba
    import numbalsoda
    from numbalsoda import lsoda_sig

    eq = equations(numba.njit)
    cfuncs = {}
    for name, f in eq.rhs.items():
        n = SIZES[name][1] + 2 * SIZES[name][0]

        def make(f=f, n=n):
            @numba.cfunc(lsoda_sig)
            def rhs_c(t, u, du, p):
                f(t, numba.carray(u, (n,)), numba.carray(du, (n,)), numba.carray(p, (NP,)))
            return rhs_c

        cfuncs[name] = make()

    @numba.njit
    def rk4_span(f, t0, t1, m, x, p, k1, k2, k3, k4, xs):
        """m classic RK4 steps of h = (t1 - t0) / m from t0, x in place; step i starts at t0 + i h,
        as rk4.hpp's rk4_integrate."""
        n = x.shape[0]
        h = (t1 - t0) / m
        for s in range(m):
            t = t0 + s * h
            f(t, x, k1, p)
            for i in range(n):
                xs[i] = x[i] + 0.5 * h * k1[i]
            f(t + 0.5 * h, xs, k2, p)
            for i in range(n):
                xs[i] = x[i] + 0.5 * h * k2[i]
            f(t + 0.5 * h, xs, k3, p)
            for i in range(n):
                xs[i] = x[i] + h * k3[i]
            f(t + h, xs, k4, p)
            for i in range(n):
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

    def make_rk4(f):
        @numba.njit
        def rk4(X, ts, dt, p):
            """Classic RK4 with steps of at most dt between consecutive output times (as ours)."""
            n = X.shape[0]
            out = np.empty((ts.shape[0], n))
            out[0] = X
            k1 = np.empty(n)
            k2 = np.empty(n)
            k3 = np.empty(n)
            k4 = np.empty(n)
            xs = np.empty(n)
            x = X.copy()
            for j in range(1, ts.shape[0]):
                m = max(1, int(math.ceil((ts[j] - ts[j - 1]) / dt - 1e-9)))
                rk4_span(f, ts[j - 1], ts[j], m, x, p, k1, k2, k3, k4, xs)
                out[j] = x
            return out
        return rk4

    rk4 = {name: make_rk4(f) for name, f in eq.rhs.items()}

    # The sampled presets: the held plant as a cfunc, and the whole sample loop in one njit function.
    held_cfuncs = {}
    for name, f in eq.held.items():
        n = SIZES[name][1]

        def make_held(f=f, n=n):
            @numba.cfunc(lsoda_sig)
            def held_c(t, u, du, p):
                f(t, numba.carray(u, (n,)), numba.carray(du, (n,)), numba.carray(p, (NP,)))
            return held_c

        held_cfuncs[name] = make_held()

    before, measure, cascade_step, signal = eq.before, eq.measure, eq.cascade_step, eq.signal
    lsoda = numbalsoda.lsoda

    def make_sampled(f):
        @numba.njit
        def sampled(x0, ts, stops, Ts, use_rk4, dt, addr, rtol, atol, mxstep, p):
            """simulate.hpp's sampled-data loop: a sample at every j Ts (measure, the controller's
            Euler step, the input held in p[P_HELD]); between breakpoints (samples, the stop times,
            outputs) the plant alone, by RK4 (use_rk4: ceil(span / dt) equal steps, as ours) or by
            numbalsoda's lsoda restarted at each breakpoint (CVODE is restarted at each sample; it
            steps through an output between samples, which this preset does not have). Rows:
            [x, the held u, the measured y] on ts (an output at a sample comes after that sample).
            Returns (rows, rows filled, status: 0 done, 1 lsoda failed, 2 a non-finite state)."""
            nx = x0.shape[0]
            ny = int(p[P_CTRL])
            n_out = ts.shape[0] - 1
            t_end = ts[n_out]
            out = np.full((n_out + 1, nx + 1 + ny), np.nan)
            x = x0.copy()
            ym = np.empty(ny)
            c = np.zeros(DMAX + 1)
            scratch = np.zeros(DMAX + 1)
            xc = np.zeros(2 * ny)
            X = np.empty(3 * ny)
            dX = np.empty(3 * ny)
            k1 = np.empty(nx)
            k2 = np.empty(nx)
            k3 = np.empty(nx)
            k4 = np.empty(nx)
            xs = np.empty(nx)
            span = np.empty(2)
            # the first sample: the chain's reset, the controller started from it (integrals 0,
            # observers at eta_hat = 0: w = -y), its step at t = 0
            measure(x, ym, c, scratch, True, Ts, p)
            if p[P_CTRL + 3] != 0.0:
                for i in range(ny):
                    xc[ny + i] = -ym[i]
            r, dr = signal(0.0, p, P_REF)
            u, _ = cascade_step(ym, xc, X, dX, p, r, dr, Ts)
            out[0, :nx] = x
            out[0, nx] = u
            out[0, nx + 1:] = ym
            t = 0.0
            j = 1
            ev = 0
            for k in range(1, n_out + 1):
                tk = ts[k]
                while before(t, tk):
                    t_break = min(j * Ts, t_end)
                    if ev < stops.shape[0] and stops[ev] < t_break:
                        t_break = stops[ev]
                    tb = tk if before(tk, t_break) else t_break
                    if before(t, tb):
                        p[P_HELD] = u
                        if use_rk4:
                            m = int(max(1.0, math.ceil((tb - t) / dt - 1e-9)))
                            rk4_span(f, t, tb, m, x, p, k1, k2, k3, k4, xs)
                        else:
                            span[0] = t
                            span[1] = tb
                            usol, ok = lsoda(addr, x, span, p, rtol, atol, mxstep)
                            if not ok:
                                return out, k, 1
                            x[:] = usol[1]
                    t = tb
                    if ev < stops.shape[0] and not before(t, stops[ev]):
                        ev += 1
                    if not before(t, j * Ts):
                        measure(x, ym, c, scratch, False, Ts, p)
                        r, dr = signal(t, p, P_REF)
                        u, _ = cascade_step(ym, xc, X, dX, p, r, dr, Ts)
                        j += 1
                for i in range(nx):
                    if not math.isfinite(x[i]):
                        return out, k, 2
                out[k, :nx] = x
                out[k, nx] = u
                out[k, nx + 1:] = ym
            return out, n_out + 1, 0
        return sampled

    sampled = {name: make_sampled(f) for name, f in eq.held.items()}
    _NUMBA = SimpleNamespace(eq=eq, cfuncs=cfuncs, address={k: c.address for k, c in cfuncs.items()}, rk4=rk4,
                             held_cfuncs=held_cfuncs, held_address={k: c.address for k, c in held_cfuncs.items()},
                             sampled=sampled)
    return _NUMBA


def warm_up() -> float:
    """Compiles the numba peer (every preset's cfunc, njit kernels, the RK4 driver and the sampled
    loop with both integrators) and runs each once on a short grid; returns the seconds it took
    (what a user waits once per process)."""
    import time
    import frictionctl as fc
    t0 = time.perf_counter()
    nb = numba_peer()
    for name in SCENARIOS:
        P = params_of(fc.describe(name))
        ts = np.linspace(0.0, 0.01, 3)
        run_numba(name, P, ts, 1e-6, 1e-8, nb=nb)
        if name not in SAMPLED:
            run_numba(name, P, ts, 1e-6, 1e-8, method="dop853", nb=nb)
        run_numba_rk4(name, P, ts, 1e-3, nb=nb)
    return time.perf_counter() - t0


def run_numba(name: str, P: Dict[str, dict], t_grid: np.ndarray, rtol: float, atol: float,
              method: str = "lsoda", mxstep: int = 100000, p: Optional[np.ndarray] = None,
              nb: Optional[SimpleNamespace] = None, locate: bool = False) -> Tuple[np.ndarray, bool, str, int]:
    """numbalsoda's lsoda (or dop853, its explicit Dormand-Prince 8(5,3)) on the numba cfunc;
    (states on t_grid, ok, message, RHS evals). mxstep: internal steps per output interval."""
    import numbalsoda
    nb = nb or numba_peer()
    if p is None:
        p = pack(name, P)
    if name in SAMPLED:
        assert method == "lsoda", "the sampled peer integrates by lsoda (or RK4: run_numba_rk4)"
        return run_sampled(name, P, t_grid, rtol=rtol, atol=atol, mxstep=mxstep, p=p, nb=nb)
    addr = nb.address[name]
    solver = {"lsoda": numbalsoda.lsoda, "dop853": numbalsoda.dop853}[method]

    def integrate(X0, ts):
        usol, ok = solver(addr, X0, np.ascontiguousarray(ts), data=p, rtol=rtol, atol=atol, mxstep=mxstep)
        return usol, ok, f"{method} stopped (mxstep = {mxstep} per output interval)"

    Y, ok, msg = drive(name, P, t_grid, p, integrate, locate=locate)
    return Y, ok, msg, int(p[P_COUNT])


def run_numba_rk4(name: str, P: Dict[str, dict], t_grid: np.ndarray, dt: float,
                  nb: Optional[SimpleNamespace] = None) -> Tuple[np.ndarray, bool, str, int]:
    """The numba-compiled RK4 of the same equations, step dt (the pendulum's default integrator)."""
    nb = nb or numba_peer()
    p = pack(name, P)
    if name in SAMPLED:
        return run_sampled(name, P, t_grid, dt=dt, p=p, nb=nb)
    f = nb.rk4[name]

    def integrate(X0, ts):
        Y = f(X0, np.ascontiguousarray(ts), dt, p)
        return Y, bool(np.all(np.isfinite(Y[-1]))), "non-finite state"

    Y, ok, msg = drive(name, P, t_grid, p, integrate)
    return Y, ok, msg, int(p[P_COUNT])


def sample_time_of(name: str) -> float:
    """The preset's sample time (run_defaults, as fc.run takes it)."""
    import frictionctl as fc
    return float(fc.describe(name)["run_defaults"]["sample_time"])


def run_sampled(name: str, P: Dict[str, dict], t_grid: np.ndarray, dt: Optional[float] = None,
                rtol: float = 1e-6, atol: float = 1e-9, mxstep: int = 100000, sample_time: Optional[float] = None,
                p: Optional[np.ndarray] = None, nb: Optional[SimpleNamespace] = None
                ) -> Tuple[np.ndarray, bool, str, int]:
    """A sampled preset (SAMPLED): the whole sample loop in one numba function (nb.sampled), the
    plant between breakpoints by numbalsoda's lsoda called from inside it (dt None) or by RK4 of
    step at most dt. t_grid: our output times (k dt_out, the last t_end). Returns (rows on t_grid:
    the plant states, then the held u and the measured y1..yN, ok, message, RHS evals)."""
    nb = nb or numba_peer()
    if p is None:
        p = pack(name, P)
    assert len(schedule_of(P)) == 1, "the sampled peer has no hand-overs"
    Ts = sample_time_of(name) if sample_time is None else sample_time
    t_grid = np.ascontiguousarray(t_grid, dtype=np.float64)
    _, stops = events(name, P, float(t_grid[-1]))
    x0 = initial_state(name, P)[:SIZES[name][1]]
    p[P_COUNT] = 0.0
    p[P_STAGE] = 0.0
    use_rk4 = dt is not None
    Y, filled, status = nb.sampled[name](x0, t_grid, np.array(stops, dtype=np.float64), Ts, use_rk4,
                                         dt if use_rk4 else 0.0, nb.held_address[name], rtol, atol, mxstep, p)
    ok, msg = status == 0, ""
    if not ok:
        where = f"in [{t_grid[filled - 1]:g}, {t_grid[filled]:g}]"
        msg = (f"lsoda stopped (mxstep = {mxstep} between two samples) {where}" if status == 1
               else f"state became non-finite {where}")
        Y = Y[:filled]
    return Y, ok, msg, int(p[P_COUNT])


def output_scale(name: str, P: Dict[str, dict], y_ours: np.ndarray) -> Tuple[float, str]:
    """What a deviation is divided by: the reference amplitude, or (a constant reference, the
    maglev's) the largest |x1| of our trace."""
    ref = P["reference"]
    if ref["type"] == "sines" and ref["amplitude"]:
        a = float(sum(abs(x) for x in ref["amplitude"]))
        return a, f"reference amplitude {a:g}"
    a = float(np.max(np.abs(y_ours)))
    return a, f"max |x1| of our trace, {a:.3g}"


# ---- the sweep peer (issue #16): one run of the coulomb-mass with a given mass ----

_SWEEP: Dict[str, object] = {}


def sweep_setup(name: str, P: Dict[str, dict], t_grid: np.ndarray, rtol: float, atol: float,
                window: Tuple[float, float], method: str, every_metric: bool = False) -> None:
    """Compiles (in the parent, before the pool forks, so the workers inherit the machine code)
    and stores what each run needs. every_metric: each run computes the eight metrics of a
    sweep's row (the input from the cascade at every row of the window), not only max |e|."""
    assert not every_metric or name == "coulomb-mass", "every_metric: the coulomb-mass only"
    t_on = schedule_of(P)[1]["t"] if every_metric else math.inf
    _SWEEP.update(name=name, P=P, t_grid=t_grid, rtol=rtol, atol=atol, window=window, method=method,
                  nb=numba_peer(), every_metric=every_metric, t_on=t_on)


def sweep_one(m: float) -> Tuple[float, float, bool, float, Optional[np.ndarray]]:
    """(m, max |e| over the window, ok, CPU seconds, the eight metrics or None): one peer run of
    the swept loop (what a pool worker does)."""
    import time
    c0 = time.process_time()
    S = _SWEEP
    name, P, t = S["name"], S["P"], S["t_grid"]
    p = pack(name, P, m=m)
    Y, ok, _, _ = run_numba(name, P, t, S["rtol"], S["atol"], method=S["method"], p=p, nb=S["nb"])
    if not ok:
        return m, math.nan, False, time.process_time() - c0, None
    w0, w1 = S["window"]
    if S["every_metric"]:
        mt = S["nb"].eq.metrics_coulomb_mass(Y, t, p, w0, w1, S["t_on"])
        return m, float(mt[4]), True, time.process_time() - c0, mt
    r = _reference(p, t)
    sel = (t >= w0) & (t <= w1)
    return m, float(np.max(np.abs(Y[sel, 0] - r[sel]))), True, time.process_time() - c0, None


def _reference(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The sines reference on a grid, vectorised (numpy), for the error metric."""
    o = P_REF
    base = np.full_like(t, p[o])
    for i in range(int(p[o + 1])):
        base += p[o + 6 + 3 * i] * np.sin(p[o + 7 + 3 * i] * t + p[o + 8 + 3 * i])
    env = np.sin(p[o + 2] * t + p[o + 3]) if p[o + 2] != 0.0 else 1.0
    k = np.where((p[o + 5] != 0.0) & (t >= p[o + 4]), 1.0 + p[o + 5], 1.0)
    return k * env * base


# ---- the peers' equations against ours ----

def our_parts(name: str, P: Dict[str, dict]):
    """Our plant, and our controller for each stage (fc.Switcher of the schedule's two stages), as
    the bindings expose them: what the peer's right-hand side is compared with."""
    import frictionctl as fc
    n, _ = SIZES[name]
    c = P["controller"]
    casc = fc.Cascade(n_loops=n, **{k: c[k] for k in ("delta1", "delta2", "lambda", "g", "p", "ff", "u_min", "u_max",
                                                       "observer", "anti_windup")})
    pl = {k: v for k, v in P["plant"].items() if k != "type"}
    fr = {k: v for k, v in P.get("friction", {}).items() if k != "model"}
    plant = {"coulomb-mass": lambda: fc.CoulombMass(friction=fc.Coulomb(**fr), **pl),
             "induction-motor": lambda: fc.InductionMotor(friction=fc.LuGre(**fr), **pl),
             "induction-motor-encoder": lambda: fc.InductionMotor(friction=fc.LuGre(**fr), **pl),
             "pendulum": lambda: fc.Pendulum(**pl), "maglev": lambda: fc.Maglev(**pl)}[name]()
    stages = schedule_of(P)
    if len(stages) == 1:
        return plant, casc, None
    first = (fc.Twisting(**{k: v for k, v in P["twisting"].items() if k != "type"})
             if stages[0]["controller"] == "twisting" else fc.NullController(n))
    return plant, casc, fc.Switcher(first, casc, t_switch=stages[1]["t"], bumpless=stages[1]["bumpless"])


def compare_with_ours(name: str, P: Dict[str, dict], n_states: int = 200, seed: int = 1) -> Dict[str, float]:
    """The plain-Python right-hand side against ours (plant.deriv of the bound plant at the input of
    the bound controller, fc.Switcher before and after the hand-over, our signals) at random
    states, including saturated inputs and velocities inside the friction bands; and the bumpless
    hand-over against Switcher.on_switch. Returns the largest relative differences and how many
    evaluations saturated."""
    import json
    import frictionctl as fc
    rng = np.random.default_rng(seed)
    n, nx = SIZES[name]
    p = pack(name, P)
    plant, casc, sw = our_parts(name, P)
    stages = schedule_of(P)
    t_sw = stages[-1]["t"]
    ref, dist = json.dumps(P["reference"]), json.dumps(P["disturbance"])
    worst, saturated, evals = 0.0, 0, 0
    c = P["controller"]
    for k in range(n_states):
        t = float(rng.uniform(0.0, 2.0 * max(t_sw, 50.0)))
        X = rng.normal(size=nx + 2 * n) * (0.5 if k % 2 else 5.0)  # large states saturate
        if name.startswith("induction-motor"):
            X[3] *= 1e-5
            X[1] *= rng.choice([1e-4, 1e-2, 1.0])
        if k % 3 == 0 and name in ("coulomb-mass", "maglev"):  # inside the Karnopp band / the linear band
            X[1] = rng.uniform(-1.0, 1.0) * (P["friction"]["dv"] if name == "coulomb-mass" else P["plant"]["eps"])
        r, dr = (float(a[0]) for a in fc._core._signal(ref, np.array([t]))[:2])
        d = float(fc._core._signal(dist, np.array([t]))[0][0])
        for st in ([0, 1] if sw is not None else [0]):
            p[P_STAGE] = st
            dX = np.zeros_like(X)
            PLAIN.rhs[name](t, X, dX, p)
            if sw is not None:  # the Switcher decides by its own clock; the signals are taken at t
                u, dxc = sw.evaluate(t_sw - 1.0 if st == 0 else t_sw + 1.0, X[nx:], X[:n], r, dr)
            else:
                u, dxc = casc.evaluate(t, X[nx:], X[:n], r, dr)
            ours = np.concatenate([plant.deriv(X[:nx], u, d), dxc])
            worst = max(worst, float(np.max(np.abs(dX - ours) / (1.0 + np.abs(ours)))))
            saturated += int(u in (c["u_min"], c["u_max"]) or abs(u) == P.get("twisting", {}).get("u_max", np.nan))
            evals += 1
    hand = math.nan
    if sw is not None and stages[-1]["bumpless"]:
        hand = 0.0
        for _ in range(20):
            X = rng.normal(size=nx + 2 * n)
            r, dr = (float(a[0]) for a in fc._core._signal(ref, np.array([t_sw]))[:2])
            _, xc = sw.on_switch(t_sw, X[nx:], X[:n], r, dr)
            p[P_STAGE] = 0.0
            hand_over(name, X, p, t_sw, stages[-1])
            hand = max(hand, float(np.max(np.abs(X[nx:] - xc) / (1.0 + np.abs(xc)))))
    return {"rhs": worst, "hand_over": hand, "evaluations": evals, "saturated": saturated}


def compare_sampled_parts(name: str, P: Dict[str, dict], n: int = 2000, seed: int = 1) -> Dict[str, float]:
    """The sampled form's parts of the plain-Python peer against ours: the encoder's quantiser
    against fc.Sensor.measure (random angles and angles on and next to half counts), and the
    differentiator's step against fc.Differentiator.step along a random quantised record.
    Returns the largest absolute differences (in units of the channel and of its estimates)."""
    import frictionctl as fc
    rng = np.random.default_rng(seed)
    p = pack(name, P)
    out = {}
    for i in range(NCH):
        s = P.get(f"sensors.y{i + 1}")
        if s is None or not s["quantize"]:
            continue
        cpu = s["counts_per_unit"]
        k = rng.integers(-5000, 5000, n)
        y = np.concatenate([rng.normal(size=n) * 10.0, (k + 0.5) / cpu, np.nextafter((k + 0.5) / cpu, 0.0),
                            np.nextafter((k + 0.5) / cpu, np.inf), [0.0, -0.0, 1e300]])
        ours = fc.Sensor(**{q: s[q] for q in ("quantize", "counts_per_unit", "noise_sd", "delay", "seed")}).measure(y)
        peer = np.array([PLAIN.quantise(float(v), p[P_SENS + 2 * i + 1]) for v in y])
        out[f"sensor y{i + 1}"] = float(np.max(np.abs(peer - ours)))
    d = P.get("differentiator")
    if d is not None:
        ours = fc.Differentiator(**{q: d[q] for q in ("order", "filter", "L", "taylor")})
        tau = sample_time_of(name)
        t = np.arange(n) * tau
        f = np.round(np.sin(3.0 * t) * 500.0 + rng.normal(size=n)) / 500.0
        ours.reset(f[0])
        c = np.zeros(DMAX + 1)
        c[0] = f[0]
        scratch = np.zeros(DMAX + 1)
        worst = 0.0
        for fk in f[1:]:
            ours.step(fk, tau)
            PLAIN.levant_step(c, fk, tau, p, scratch)
            worst = max(worst, float(np.max(np.abs(c[:d["order"] + 1] - ours.estimates))))
        out["differentiator"] = worst
    return out


def numba_rhs_seconds(name: str, n: int = 1_000_000) -> float:
    """Seconds per call of the numba right-hand side alone (a compiled loop of n calls at states
    near the start, after the hand-over): how much of a numba peer's time is the model. A sampled
    preset's is the plant's alone under the held input (what its integrator calls)."""
    import numba
    nb = numba_peer()
    f = nb.eq.held[name] if name in SAMPLED else nb.eq.rhs[name]

    @numba.njit
    def loop(X, dX, p, n):
        s = 0.0
        for k in range(n):
            X[0] += 1e-9
            f(k * 1e-6, X, dX, p)
            s += dX[0]
        return s

    import frictionctl as fc
    import time
    P = params_of(fc.describe(name))
    p = pack(name, P)
    p[P_STAGE] = float(len(schedule_of(P)) - 1)
    X = initial_state(name, P) + 0.01
    if name in SAMPLED:
        X = X[:SIZES[name][1]].copy()
        p[P_HELD] = 1.0
    dX = np.zeros_like(X)
    loop(X, dX, p, 10)
    t0 = time.perf_counter()
    loop(X, dX, p, n)
    return (time.perf_counter() - t0) / n


# ---- the maglev as fc.ChainedPlant (issue #12: a plant of Python callables in the compiled loop) ----

def chained_maglev(P: Dict[str, dict]):
    """Eq. (25)-(26) as f(x, d) and g(x) in plain Python (math, lists: the fastest form for scalar
    code), for fc.ChainedPlant: x1' = x2, x2' = -delta x2 - x1 + x3 + d + u, x3' = -gamma (x3 - F)."""
    import frictionctl as fc
    q = P["plant"]
    F0, delta, eps, gamma, mu1, mu2 = (float(q[k]) for k in ("F0", "delta", "eps", "gamma", "mu1", "mu2"))
    exp = math.exp

    def f(x, d):
        x1, x2, x3 = float(x[0]), float(x[1]), float(x[2])
        h = mu1 if x2 >= eps else -mu2 if x2 <= -eps else (mu1 - mu2) / 2.0 + (mu1 + mu2) * x2 / (2.0 * eps)
        return [0.0, -delta * x2 - x1 + x3 + d, -gamma * (x3 - F0 * exp(-x1) * (1.0 - h))]

    gains = [1.0, 1.0]
    return fc.ChainedPlant(f, lambda x: gains, n=3, j=2, x0=[q["x10"], q["x20"], q["x30"]])
