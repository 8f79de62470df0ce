"""Robustness study: IHOSMC against twisting, super-twisting and PID under +-30 % plant and friction
uncertainty, on the coulomb mass (section 4.1) and the induction motor (section 4.3).

    python examples/robustness/robustness.py                 # 7-point grids, figure and table
    python examples/robustness/robustness.py --points 3      # the grid the tests run

Each controller keeps its tuning for the nominal plant while one parameter at a time moves over
[0.7, 1.3] of its nominal value (the others nominal). The controllers are on from t = 0, so the
study measures the controllers and not the preset's hand-over; `handover()` measures that
hand-over separately (the coulomb-mass preset switches the cascade on at t = 50 after an
uncontrolled phase). docs/robustness.md explains the results; tests/python/test_robustness.py
asserts every number it states.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

import frictionctl as fc

# The baselines' tunings: by hand, for the nominal plant, within the same input bound as the
# preset's cascade (|u| <= 10 on the mass, <= 100 on the motor). The discontinuous laws run
# sampled at 1 kHz (docs/loops.md: a variable-step solver cannot follow their switching).
BASELINES = {
    "coulomb-mass": {
        "twisting": {"type": "twisting", "r1": 6, "r2": 3, "u_min": -10, "u_max": 10},
        "super-twisting": {"type": "super-twisting", "c": 2, "k1": 3, "k2": 2, "u_min": -10, "u_max": 10},
        "pid": {"type": "pid", "kp": 20, "ki": 5, "kd": 8, "u_min": -10, "u_max": 10},
    },
    "induction-motor": {
        "twisting": {"type": "twisting", "r1": 40, "r2": 20, "u_min": -100, "u_max": 100},
        "super-twisting": {"type": "super-twisting", "c": 5, "k1": 30, "k2": 50, "u_min": -100, "u_max": 100},
        "pid": {"type": "pid", "kp": 300, "ki": 300, "kd": 30, "u_min": -100, "u_max": 100},
    },
}
SAMPLED = {"twisting", "super-twisting"}
CONTROLLERS = ["ihosmc", "twisting", "super-twisting", "pid"]

# Parameters varied, per plant; the metrics window (after the start-up transients) and the run length.
PARAMETERS = {
    "coulomb-mass": ["plant.m", "friction.Fc", "friction.Fs"],
    "induction-motor": ["plant.J", "friction.Fc", "friction.Fs", "friction.sigma0"],
}
WINDOW = {"coulomb-mass": (30.0, 100.0), "induction-motor": (20.0, 40.0)}
T_END = {"coulomb-mass": 100.0, "induction-motor": 40.0}
SPREAD = 0.3


def loop_of(plant: str, controller: str) -> fc.Loop:
    """The plant's preset with `controller` in charge from t = 0."""
    d = copy.deepcopy(fc.Loop.preset(plant).description)
    if controller != "ihosmc":
        d["controller"] = copy.deepcopy(BASELINES[plant][controller])
    d["schedule"] = [{"t": 0.0, "controller": "controller"}]
    d["options"]["t_end"] = T_END[plant]
    d["options"]["window"] = list(WINDOW[plant])
    d["options"]["sample_time"] = 1e-3 if controller in SAMPLED else 0.0
    d["name"] = f"{plant}-{controller}"
    return fc.Loop.from_description(d)


def nominal(plant: str, key: str) -> float:
    section, name = key.split(".")
    return float(fc.Loop.preset(plant).description[section][name])


def study(points: int = 7, jobs: int | None = None, plants=("coulomb-mass", "induction-motor")):
    """One-at-a-time grids: a DataFrame with plant, controller, parameter, factor and the metrics."""
    import pandas as pd

    factors = np.linspace(1.0 - SPREAD, 1.0 + SPREAD, points)
    frames = []
    for plant in plants:
        for ctrl in CONTROLLERS:
            lp = loop_of(plant, ctrl)
            for key in PARAMETERS[plant]:
                base = nominal(plant, key)
                df = fc.sweep(lp, grid={key: [float(base * f) for f in factors]}, jobs=jobs)
                df = df.rename(columns={key: "value"})
                df.insert(0, "factor", factors)
                df.insert(0, "parameter", key)
                df.insert(0, "controller", ctrl)
                df.insert(0, "plant", plant)
                frames.append(df)
    return pd.concat(frames, ignore_index=True)


def summary(df):
    """Per plant and controller: nominal and worst max |e|, their ratio, the worst parameter,
    nominal chattering (total variation of u per second) and the runs that failed."""
    import pandas as pd

    rows = []
    for (plant, ctrl), g in df.groupby(["plant", "controller"], sort=False):
        ok = g[g.status == "ok"]
        nom = ok[np.isclose(ok.factor, 1.0)]
        worst = ok.loc[ok.max_abs_error.idxmax()]
        rows.append({"plant": plant, "controller": ctrl,
                     "nominal max |e|": float(nom.max_abs_error.iloc[0]),
                     "worst max |e|": float(worst.max_abs_error),
                     "worst / nominal": float(worst.max_abs_error / nom.max_abs_error.iloc[0]),
                     "worst at": f"{worst.parameter} x {worst.factor:.2f}",
                     "chattering": float(nom.chattering.iloc[0]),
                     "failed runs": int((g.status != "ok").sum())})
    return pd.DataFrame(rows)


def handover(masses=(0.64, 0.7, 0.75, 0.8, 0.9, 1.0, 1.15, 1.3)):
    """The coulomb-mass preset as published (control off until t = 50) over the mass: the amplitude
    of the uncontrolled motion before the hand-over, the error after it, and how long the input
    stays saturated after it."""
    import pandas as pd

    lp = fc.Loop.preset("coulomb-mass")
    rows = []
    for m in masses:
        tr = fc.simulate(lp, window=(60.0, 100.0), **{"plant.m": float(m)})
        before = (tr.t > 40.0) & (tr.t <= 50.0)
        after = tr.t > 50.0
        sat = tr.t[after][np.abs(tr.u[after]) >= 10.0 - 1e-9]
        rows.append({"m": float(m), "natural frequency": float(np.sqrt(1.0 / m)),
                     "max |x1| on [40, 50]": float(np.abs(tr.x1[before]).max()),
                     "max |e| on [60, 100]": tr.metrics["max_abs_error"],
                     "saturated until": float(sat.max()) if len(sat) else 50.0})
    return pd.DataFrame(rows)


def handover_causes(m: float = 0.7) -> dict:
    """What the slow recovery of the preset at a light mass is not, and what it is: max |e| on
    [60, 100] for variants of the cascade, and the slope of sqrt|e| after the saturation ends
    against the rate delta2_1 / (2 delta1_1) of the outer loop's integral sliding manifold
    delta1 e + delta2 sigma = 0 (there e' = -(delta2/delta1) sign(e) |e|^(1/2))."""
    lp = fc.Loop.preset("coulomb-mass")
    c = lp.description["controller"]
    variants = {
        "preset": {},
        "nominal gain g = 1/m": {"controller.g": [1.0, 1.0 / m]},
        "observer bandwidth x4": {"controller.lambda": [4 * x for x in c["lambda"]]},
        "no observer": {"controller.observer": False},
        "hard switch": {"schedule.1.bumpless": False},
    }
    out = {}
    for label, sets in variants.items():
        tr = fc.simulate(lp, window=(60.0, 100.0), **{"plant.m": m, **sets})
        out[label] = tr.metrics["max_abs_error"]
    on = loop_of("coulomb-mass", "ihosmc")
    out["on from t = 0"] = fc.simulate(on, window=(60.0, 100.0), **{"plant.m": m}).metrics["max_abs_error"]
    tr = fc.simulate(lp, **{"plant.m": m})
    w = (tr.t >= 65.0) & (tr.t <= 90.0)
    root = np.sqrt(np.abs(tr.x1[w] - tr.r[w]))
    out["sqrt|e| slope on [65, 90]"] = float(np.polyfit(tr.t[w], root, 1)[0])
    out["delta2 / (2 delta1)"] = c["delta2"][0] / (2.0 * c["delta1"][0])
    return out


def figure(df, hand, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"ihosmc": "C0", "twisting": "C3", "super-twisting": "C2", "pid": "C1"}
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.8), constrained_layout=True)
    for row, plant in enumerate(("coulomb-mass", "induction-motor")):
        keys = PARAMETERS[plant]
        for col, key in enumerate(keys):
            ax = axes[row, col]
            for ctrl in CONTROLLERS:
                g = df[(df.plant == plant) & (df.controller == ctrl) & (df.parameter == key)]
                ax.semilogy(g.factor, g.max_abs_error, "o-", color=colors[ctrl], label=ctrl, ms=4)
            ax.set_xlabel(f"{key} / nominal")
            ax.set_title(f"{plant}: {key}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            if col == 0:
                w = WINDOW[plant]
                ax.set_ylabel(f"max |e| on [{w[0]:g}, {w[1]:g}]")
    axes[0, 0].legend(fontsize=8)
    ax = axes[0, 3]
    ax.semilogy(hand.m, hand["max |e| on [60, 100]"], "o-", color="C0", label="max |e| on [60, 100]")
    ax.semilogy(hand.m, hand["max |x1| on [40, 50]"], "s--", color="0.4", label="max |x1| on [40, 50] (control off)")
    ax.axvline(1 / 1.25 ** 2, color="C3", lw=0.8, ls=":", label="resonance m = 1/1.25²")
    ax.set_xlabel("plant.m")
    ax.set_title("coulomb-mass preset: IHOSMC switched on at t = 50", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle("Tracking error under +-30 % uncertainty, one parameter at a time (each controller tuned for the "
                 "nominal plant)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=7, help="grid points per parameter over [0.7, 1.3] (odd)")
    ap.add_argument("--jobs", type=int, default=None, help="worker threads (default: all cores)")
    ap.add_argument("--figure", default=str(Path(__file__).resolve().parents[2] / "docs" / "figures" /
                                            "robustness.png"), help="where to write the figure")
    args = ap.parse_args(argv)
    if args.points < 3 or args.points % 2 == 0:
        print("robustness: error: --points must be odd and >= 3 (the grid must contain the nominal value)",
              file=sys.stderr)
        return 2
    df = study(args.points, args.jobs)
    hand = handover()
    import pandas as pd
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(summary(df).to_string(index=False, float_format=lambda x: f"{x:.3g}"))
        print()
        print(hand.to_string(index=False, float_format=lambda x: f"{x:.3g}"))
        print()
        for k, v in handover_causes().items():
            print(f"{k}: {v:.3g}")
    figure(df, hand, args.figure)
    print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
