"""Does another step-size control cut DOP853's rejections on the friction loops? (docs/benchmarks.md)

DOP853 rejects many steps near the loops' non-smooth points (bench/rejections.py), where the local
error falls off as a low power of the step and Hairer's control, which assumes the 8th, shrinks
the step too little after a rejection. This runs the peer right-hand side of bench/peers.py (the
band law stepped across, the hand-over as in peers.drive) under scipy's DOP853 stages and error
estimate with the step-size control replaced by:

- hairer: Hairer's DOP853 (safety 0.9, step ratio in [1/3, 6], no increase after a rejection);
  what numbalsoda's and frictionctl's DOP853 do.
- order: after two rejections in a row, the step from the error's observed order between them,
  log(err1 / err2) / log(h1 / h2) in [1, 8], decreasing by up to 10x.
- order1: as order, and the first rejection assumes order 4 (err^(1/4)).
- min10: a rejection may shrink the step 10x instead of 3x.
- betaB: Hairer's stabilised (PI) control with beta = B (his DOPRI5 uses 0.04; DOP853's default 0).

It prints each control's right-hand sides, accepted and rejected steps, and the deviation of x1
from a tight frictionctl run (rtol 1e-11) over the largest |x1| of that run. A work count, not a
timing; nothing asserted.

    .venv/bin/python bench/step_control.py [coulomb-mass|maglev] [CONTROL ...]
"""

import math
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853
from scipy.integrate._ivp.rk import rk_step

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers  # noqa: E402

import frictionctl as fc  # noqa: E402


class Controlled(DOP853):
    """scipy's DOP853 stages, error norm and dense output; the step-size control of `control`."""

    control = "hairer"

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.rejected = 0
        self.facold = 1e-4

    def _shrink(self, err: float, tries) -> float:
        fac = min(1 / 0.333, err ** 0.125 / 0.9)  # Hairer: h / min(1 / fac1, fac11 / safe)
        c = self.control
        if c == "min10":
            return min(10.0, err ** 0.125 / 0.9)
        if c in ("order", "order1"):
            if len(tries) >= 2:
                (h1, e1), (h2, e2) = tries[-2], tries[-1]
                q = math.log(e1 / e2) / math.log(h1 / h2) if e1 > e2 and h1 > h2 else 8.0
                return min(10.0, max(fac, e2 ** (1 / min(max(q, 1.0), 8.0)) / 0.9))
            if c == "order1":
                return min(10.0, max(fac, err ** 0.25 / 0.9))
        return fac

    def _grow(self, err: float) -> float:
        if self.control.startswith("beta"):
            beta = float(self.control[4:])
            fac = err ** (0.125 - 0.2 * beta) / self.facold ** beta
            self.facold = max(err, 1e-4)
        else:
            fac = err ** 0.125
        return max(1 / 6, min(1 / 0.333, fac / 0.9))

    def _step_impl(self):
        t, y = self.t, self.y
        h = min(self.h_abs, self.max_step)
        tries = []
        while True:
            t_new = self.t_bound if t + 1.01 * h >= self.t_bound else t + h
            h = t_new - t
            y_new, f_new = rk_step(self.fun, t, y, self.f, h, self.A, self.B, self.C, self.K)
            scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
            err = self._estimate_error_norm(self.K, h, scale)
            if err <= 1:
                h_next = h / self._grow(err)
                if tries:
                    h_next = min(h_next, h)
                break
            self.rejected += 1
            tries.append((h, err))
            h = h / self._shrink(err, tries)
        self.h_previous = h
        self.y_old = y
        self.t, self.y, self.f = t_new, y_new, f_new
        self.h_abs = h_next
        return True, None


def run(name: str, control: str, t_grid: np.ndarray, rtol: float = 1e-6, atol: float = 1e-8):
    P = peers.params_of(fc.describe(name))
    pl = peers.pack(name, P).tolist()
    fun = peers.scipy_rhs(name, pl)
    count = {"accepted": 0, "rejected": 0}

    def integrate(X0, ts):
        s = Controlled(fun, float(ts[0]), X0, float(ts[-1]), rtol=rtol, atol=atol)
        s.control = control
        Y = np.empty((len(ts), len(X0)))
        Y[0] = X0
        k = 1
        while s.status == "running":
            s.step()
            count["accepted"] += 1
            if k < len(ts) and ts[k] <= s.t:
                j = int(np.searchsorted(ts, s.t, side="right"))
                Y[k:j] = s.dense_output()(ts[k:j]).T
                k = j
        count["rejected"] += s.rejected
        return Y, True, ""

    Y, ok, msg = peers.drive(name, P, t_grid, pl, integrate)
    assert ok, msg
    return Y, int(pl[peers.P_COUNT]), count


def main(name: str, controls) -> None:
    t_end = {"coulomb-mass": 100.0, "maglev": 200.0}[name]
    tg = np.linspace(0.0, t_end, int(round(t_end / 0.01)) + 1)
    ref = np.asarray(fc.run(name, integrator="dop853", max_step=math.inf, rtol=1e-11, atol=1e-13)["x1"])
    scale = float(np.max(np.abs(ref)))
    print(f"{name}, rtol 1e-6, atol 1e-8 (the band law stepped across, as the peers):")
    for c in controls:
        Y, rhs, n = run(name, c, tg)
        print(f"  {c:8s} RHS {rhs:6d}  accepted {n['accepted']:5d}  rejected {n['rejected']:5d}  "
              f"deviation {np.max(np.abs(Y[:, 0] - ref)) / scale:.1e}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(args[0] if args else "coulomb-mass",
         args[1:] or ["hairer", "order", "order1", "min10", "beta0.04", "beta0.08"])
