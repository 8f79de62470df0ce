"""The induction-motor scenario written as a Python user would without frictionctl: the same
equations (eq. 21-23 with LuGre, the 3-loop IHOSMC cascade with observers, eq. 12-17), the same
parameters (read from fc.describe), as a numpy right-hand side for scipy's solve_ivp."""

from __future__ import annotations

import math

import numpy as np


def params_of(describe: dict) -> dict:
    return {sec: {p["name"]: p["value"] for p in items} for sec, items in describe["parameters"].items()}


def make_rhs(P: dict):
    m, fr, c = P["plant"], P["friction"], P["controller"]
    ref, dist = P["reference"], P["disturbance"]
    J, KT, a1, a2, b = m["J"], m["K_T"], m["a1"], m["a2"], m["b"]
    s0, s1, s2, Fc, Fs, vs = fr["sigma0"], fr["sigma1"], fr["sigma2"], fr["Fc"], fr["Fs"], fr["vs"]
    d1, d2, lam, g, p, ff = (np.asarray(c[k], float) for k in ("delta1", "delta2", "lambda", "g", "p", "ff"))
    umin, umax = c["u_min"], c["u_max"]
    A, w = ref["amplitude"][0], ref["omega"][0]
    we = ref["envelope_omega"]
    load = dist["value"]  # the preset's constant load term
    assert vs > 0 and fr["vd"] == 0.0 and c["observer"]

    def rhs(t, X):
        x1, x2, x3, z = X[0], X[1], X[2], X[3]
        sig, wob = X[4:7], X[7:10]
        # reference (eq. 24) and its derivative
        r = A * math.sin(w * t) * math.sin(we * t)
        dr = A * (w * math.cos(w * t) * math.sin(we * t) + we * math.sin(w * t) * math.cos(we * t))
        y = (x1, x2, x3)
        ri, dri = r, dr
        dX = np.empty(10)
        u = 0.0
        for i in range(3):
            e = y[i] - ri
            eta = lam[i] * (wob[i] + y[i])
            rate = math.copysign(abs(e) ** (1.0 / p[i]), e)
            v = -(eta - ff[i] * dri + d1[i] * e + d2[i] * sig[i]) / g[i]
            dX[4 + i] = rate
            if i < 2:
                ydot = eta + g[i] * y[i + 1]
                dri = -(d1[i] * (ydot - dri) + d2[i] * rate) / g[i]
                dX[7 + i] = -g[i] * y[i + 1] - eta
                ri = v
            else:
                u = min(max(v, umin), umax)
                dX[7 + i] = -g[i] * u - eta
        # LuGre (eq. 22-23) and the motor (eq. 21)
        gv = Fc + (Fs - Fc) * math.exp(-((x2 / vs) ** 2))
        dz = x2 - s0 * abs(x2) * z / gv
        F = s0 * z + s1 * dz + s2 * x2
        dX[0] = x2
        dX[1] = (KT * x3 - load - F) / J
        dX[2] = a1 * x2 + a2 * x3 + b * u
        dX[3] = dz
        return dX

    return rhs


def initial_state(P: dict) -> np.ndarray:
    m, c = P["plant"], P["controller"]
    y0 = np.array([m["x10"], m["x20"], m["x30"]])
    lam = np.asarray(c["lambda"], float)
    X0 = np.zeros(10)
    X0[:3] = y0
    X0[7:10] = -y0  # observers started at eta_hat = 0: w = eta/lambda - y
    return X0
