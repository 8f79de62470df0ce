"""Open-loop induction motor with stiff LuGre friction (sigma0 = 1e5), 100 s: CVODE through
fc.integrate against scipy's solve_ivp (LSODA and BDF) on the same model written in numpy, at the
same tolerances, in one run. Prints a table and rewrites the section
"## Open-loop motor: CVODE vs scipy" of docs/benchmarks.md.

    PYTHONPATH=build-dev/python python bench/bench_motor_open_loop.py [--repeats 3] [--no-write]

The voltage is a 6 V, 0.1 Hz sine sampled every 10 ms; both sides interpolate the same samples
linearly, so they integrate the same ODE. The load torque is the 0.8 N m of section 4.3.
"""
import argparse
import platform
import re
import statistics
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

import frictionctl as fc

T_END = 100.0
RTOL, ATOL = 1e-6, 1e-9
LOAD = 0.8


def numpy_motor(p, fr, t_u, u_samples):
    J, KT, a1, a2, b = p["J"], p["K_T"], p["a1"], p["a2"], p["b"]
    s0, s1, s2, Fc, Fs, vs = fr["sigma0"], fr["sigma1"], fr["sigma2"], fr["Fc"], fr["Fs"], fr["vs"]

    def f(t, x):
        u = np.interp(t, t_u, u_samples)
        v, z = x[1], x[3]
        g = Fc + (Fs - Fc) * np.exp(-((v / vs) ** 2))
        zdot = v - s0 * abs(v) * z / g
        F = s0 * z + s1 * zdot + s2 * v
        return np.array([v, (KT * x[2] - F - LOAD) / J, a1 * v + a2 * x[2] + b * u, zdot])

    return f


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-write", action="store_true", help="print only; leave docs/benchmarks.md alone")
    args = ap.parse_args()

    motor = fc.InductionMotor(friction=fc.LuGre(sigma0=1e5))
    t = np.linspace(0.0, T_END, 10001)
    u = 6.0 * np.sin(2 * np.pi * 0.1 * t)
    x0 = motor.initial_state()
    f = numpy_motor(motor.params, motor.friction.params, t, u)

    rows = []
    results = {}
    for label, kw in [("CVODE BDF, analytic Jacobian (fc.integrate)", dict(jacobian="analytic")),
                      ("CVODE BDF, difference-quotient Jacobian (fc.integrate)", dict(jacobian="dq"))]:
        wall, res = timed(lambda: fc.integrate(motor, x0, t, u=u, d=LOAD, rtol=RTOL, atol=ATOL, **kw),
                          max(args.repeats, 5))
        st = res.stats
        results[label] = res.y.T
        rows.append((label, wall, st["steps"], st["total_rhs_evals"], st["jac_evals"]))
    for method in ("LSODA", "BDF"):
        label = f"scipy solve_ivp {method} (numpy RHS, finite-difference Jacobian)"
        wall, sol = timed(lambda: solve_ivp(f, (0.0, T_END), x0, method=method, t_eval=t, rtol=RTOL, atol=ATOL),
                          args.repeats)
        if not sol.success:
            raise SystemExit(f"{label} failed: {sol.message}")
        results[label] = sol.y.T
        rows.append((label, wall, None, sol.nfev, sol.njev))  # solve_ivp does not report its step count

    ref_label = rows[0][0]
    ref = results[ref_label]
    scale = np.abs(ref).max(axis=0)
    dev = {k: (np.abs(v - ref).max(axis=0) / scale) for k, v in results.items()}
    cv_wall = rows[0][1]

    header = "| solver | median wall time [s] | vs CVODE | steps | RHS evals (incl. Jacobian) | Jacobian evals | max deviation from CVODE (relative to state range) x1 / x2 / x3 / z |"
    lines = [header, "|---|---|---|---|---|---|---|"]
    for label, wall, steps, nfev, njev in rows:
        d = dev[label]
        dtxt = " / ".join(f"{v:.1e}" for v in d) if label != ref_label else "(reference)"
        lines.append(f"| {label} | {wall:.4f} | {wall / cv_wall:.1f}x | {steps if steps is not None else '-'} | "
                     f"{nfev} | {njev} | {dtxt} |")
    table = "\n".join(lines)
    print(table)

    lsoda = next(r for r in rows if "LSODA" in r[0])
    bdf = next(r for r in rows if "BDF (numpy" in r[0])
    section = f"""## Open-loop motor: CVODE vs scipy

Produced by `bench/bench_motor_open_loop.py` (edit the script, not this section). Induction motor of
eq. (21)-(23) with LuGre friction, sigma0 = 1e5 (defaults of docs/scenarios.md), 0.8 N m load, open loop
with u = 6 sin(0.2 pi t) V sampled every 10 ms and interpolated linearly by both sides, t = 0..{T_END:g} s,
10001 output points, rtol = {RTOL:g}, atol = {ATOL:g} for every solver. Wall times are medians over
repeated runs in the same process (CVODE at least 5, scipy {args.repeats}). Deviations are the largest
difference from the first CVODE row over the run, per state, divided by that state's largest magnitude.
Machine: {platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}, scipy
{scipy.__version__}, SUNDIALS {fc.sundials_version}.

{table}

CVODE (analytic Jacobian) is {lsoda[1] / cv_wall:.0f}x faster than LSODA and {bdf[1] / cv_wall:.0f}x faster than
scipy's BDF here. Most of the gap is the cost of a Python right-hand side (scipy calls it
{lsoda[3]} and {bdf[3]} times against CVODE's {rows[0][3]}). The two CVODE rows differ by
step-size selection, not by the cost of the Jacobian (4 x 4, evaluated a few hundred times either way).
"""
    if not args.no_write:
        path = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"
        text = path.read_text() if path.exists() else ""
        pattern = re.compile(r"## Open-loop motor: CVODE vs scipy\n.*?(?=\n## |\Z)", re.S)
        if pattern.search(text):
            text = pattern.sub(lambda m: section.rstrip("\n"), text)
        else:
            text = (text.rstrip("\n") + "\n\n" if text.strip() else "") + section
        path.write_text(text.rstrip("\n") + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
