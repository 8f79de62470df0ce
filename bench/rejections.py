"""Where DOP853 rejects its steps on the controlled coulomb-mass (docs/benchmarks.md, "Sweeps").

Runs the numba peer's right-hand side of bench/peers.py (the band law, stepped across) under
scipy's DOP853 (Hairer's method, as numbalsoda's and ours) on [50, T] after the hand-over, counts
each step's right-hand sides (12 for an accepted step, 11 more per rejected attempt), and finds
the non-smooth points of the loop on a fine reference solution: the zero crossings of the two
loop errors (where sig(e)^(1/2) is not smooth), the edges of the Karnopp band |v| = dv, the
velocity reversals and the edges of the input limits. Prints how many of the steps that needed
rejections lie within 0.01, 0.05 and 0.2 s of one. A census, not a timing: nothing asserted.

    .venv/bin/python bench/rejections.py [T]
"""

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers  # noqa: E402

import frictionctl as fc  # noqa: E402


def crossings(t, x):
    """Times where x changes sign (or a boolean changes value) between samples."""
    return t[1:][np.sign(x[1:]) != np.sign(x[:-1])] if x.dtype != bool else t[1:][x[1:] != x[:-1]]


def main(t_end: float = 75.0) -> None:
    name = "coulomb-mass"
    P = peers.params_of(fc.describe(name))
    nb = peers.numba_peer()
    f = nb.eq.rhs[name]
    p = peers.pack(name, P)
    stage = peers.schedule_of(P)[1]
    t_on = stage["t"]
    Y, ok, msg, _ = peers.run_numba(name, P, np.linspace(0, t_on, 5001), 1e-6, 1e-8, method="dop853", p=p, nb=nb)
    assert ok, msg
    X = Y[-1].copy()
    peers.hand_over(name, X, p, t_on, stage)

    def fun(t, x):
        dx = np.empty_like(x)
        f(t, x, dx, p)
        return dx

    sol = DOP853(fun, t_on, X, t_end, rtol=1e-6, atol=1e-8)
    steps = []
    while sol.status == "running":
        n0, t0 = sol.nfev, sol.t
        sol.step()
        steps.append((t0, sol.nfev - n0))
    t_start = np.array([s[0] for s in steps])
    rejected = (np.array([s[1] for s in steps]) - 12) / 11
    rej_t = t_start[rejected > 0]

    fine = solve_ivp(fun, (t_on, t_end), X, method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True)
    tt = np.linspace(t_on, t_end, int(round((t_end - t_on) * 1e4)) + 1)
    Z = fine.sol(tt)
    dX = np.empty(Z.shape[0])
    e1, e2, v_law = [], [], []
    for k, t in enumerate(tt):
        r, dr = peers.PLAIN.signal(t, p, peers.P_REF)
        _, v = peers.PLAIN.cascade(Z[:, k], 2, dX, p, r, dr)
        e1.append(Z[0, k] - r)
        e2.append(dX[3])  # sig(e2)^(1/2): the sign of the inner loop's error
        v_law.append(v)
    lim = P["controller"]["u_max"]
    dv = P["friction"]["dv"]
    marks = {"loop 1 error zero crossings": crossings(tt, np.array(e1)),
             "loop 2 error zero crossings": crossings(tt, np.array(e2)),
             "band edges |v| = dv": crossings(tt, np.abs(Z[1]) - dv),
             "velocity reversals": crossings(tt, Z[1]),
             "input limit edges": crossings(tt, np.abs(np.array(v_law)) > lim)}
    every = np.sort(np.concatenate(list(marks.values())))
    print(f"[{t_on:g}, {t_end:g}]: {len(steps)} steps, {int(round(rejected.sum()))} rejected attempts in "
          f"{len(rej_t)} of them")
    for k, m in marks.items():
        print(f"  {k}: {len(m)}")
    for w in (0.01, 0.05, 0.2):
        near = sum(1 for t in rej_t if len(every) and np.min(np.abs(every - t)) < w)
        print(f"  steps with rejections within {w:g} s of one of them: {near} of {len(rej_t)}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 75.0)
