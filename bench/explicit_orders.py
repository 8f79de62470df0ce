"""Work against error of the explicit pairs on the peers' equations (docs/benchmarks.md, sweeps).

Runs the right-hand side of bench/peers.py (the band law stepped across, the hand-over as in
peers.drive) under scipy's DOP853, RK45 (Dormand-Prince 5(4), the pair of frictionctl's
integrator = dopri5) and RK23 at a few tolerances, atol = rtol / 100, and prints each run's
right-hand sides and the deviation of x1 from a tight frictionctl run (DOP853, rtol 1e-11) over the
largest |x1| of that run. A work count, not a timing; nothing asserted.

    .venv/bin/python bench/explicit_orders.py [coulomb-mass|maglev]
"""

import math
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, RK23, RK45

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers  # noqa: E402

import frictionctl as fc  # noqa: E402


def run(name, cls, t_grid, rtol, atol):
    P = peers.params_of(fc.describe(name))
    pl = peers.pack(name, P).tolist()
    fun = peers.scipy_rhs(name, pl)

    def integrate(X0, ts):
        s = cls(fun, float(ts[0]), X0, float(ts[-1]), rtol=rtol, atol=atol)
        Y = np.empty((len(ts), len(X0)))
        Y[0] = X0
        k = 1
        while s.status == "running":
            s.step()
            if k < len(ts) and ts[k] <= s.t:
                j = int(np.searchsorted(ts, s.t, side="right"))
                Y[k:j] = s.dense_output()(ts[k:j]).T
                k = j
        return Y, True, ""

    Y, ok, msg = peers.drive(name, P, t_grid, pl, integrate)
    assert ok, msg
    return Y, int(pl[peers.P_COUNT])


def main(name: str) -> None:
    t_end = {"coulomb-mass": 100.0, "maglev": 200.0}[name]
    tg = np.linspace(0.0, t_end, int(round(t_end / 0.01)) + 1)
    ref = np.asarray(fc.run(name, integrator="dop853", max_step=math.inf, rtol=1e-11, atol=1e-13)["x1"])
    scale = float(np.max(np.abs(ref)))
    print(f"{name} (the band law stepped across, as the peers), atol = rtol / 100:")
    for cls, rtols in ((DOP853, (1e-6, 1e-7)), (RK45, (1e-6, 1e-7, 1e-8)), (RK23, (1e-6,))):
        for rt in rtols:
            Y, rhs = run(name, cls, tg, rt, rt * 1e-2)
            print(f"  {cls.__name__:7s} rtol {rt:.0e}: RHS {rhs:7d}  deviation {np.max(np.abs(Y[:, 0] - ref)) / scale:.1e}",
                  flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "coulomb-mass")
