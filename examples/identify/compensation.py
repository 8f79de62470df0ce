"""Identify, then compensate: a friction model fitted to a noisy experiment, fed forward through the
IHOSMC cascade, against the same loop without compensation and with the true model
(docs/control.md, "Model-based friction compensation").

    python examples/identify/compensation.py        # table and figure

tests/python/test_compensation.py reruns it and asserts every number docs/control.md states.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

import frictionctl as fc

WINDOW = {"coulomb-mass": (30.0, 100.0), "induction-motor": (20.0, 100.0)}
INERTIA = {"coulomb-mass": 1.0, "induction-motor": 0.01}   # the presets' nominal m and J


def loop_of(plant: str) -> fc.Loop:
    """The plant's preset, its cascade on from t = 0, metrics on WINDOW."""
    d = copy.deepcopy(fc.Loop.preset(plant).description)
    d["schedule"] = [{"t": 0.0, "controller": "controller"}]
    d["options"]["window"] = list(WINDOW[plant])
    return fc.Loop.from_description(d)


def true_friction(plant: str) -> dict:
    return dict(fc.Loop.preset(plant).description["friction"])


def identified(plant: str, seed: int = 1):
    """The steady friction curve measured with force noise 0.02 (velocity_steps) and fitted."""
    truth = true_friction(plant)
    model = truth.pop("model")
    cls = {"coulomb": fc.Coulomb, "lugre": fc.LuGre}[model]
    data = fc.experiments.velocity_steps(cls(**truth), noise={"F": 0.02}, seed=seed)
    # Coulomb's viscous term is zero here: the curve cannot tell it from noise, so it is held at 0
    fixed = {"Fv": 0.0} if model == "coulomb" else None
    return fc.identify(data, model=model, experiment="steady", fixed=fixed)


def compensation(section: dict, plant: str) -> dict:
    return {**section, "inertia": INERTIA[plant]}


def table(seed: int = 1):
    import pandas as pd

    rows, traces = [], {}
    for plant in ("coulomb-mass", "induction-motor"):
        fit = identified(plant, seed)
        variants = {"none": None, "identified": compensation(fit.section, plant),
                    "true model": compensation(true_friction(plant), plant)}
        for label, comp in variants.items():
            d = copy.deepcopy(loop_of(plant).description)
            if comp is not None:
                d["compensation"] = comp
            tr = fc.simulate(fc.Loop.from_description(d))
            m = tr.metrics
            rows.append({"plant": plant, "compensation": label, "max |e|": m["max_abs_error"],
                         "rms e": m["rms_error"], "chattering": m["chattering"]})
            traces[(plant, label)] = tr
    return pd.DataFrame(rows), traces


def figure(traces, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(13, 4.2), constrained_layout=True)
    colors = {"none": "C3", "identified": "C0", "true model": "0.3"}
    for k, plant in enumerate(("coulomb-mass", "induction-motor")):
        a, b = WINDOW[plant]
        for label, c in colors.items():
            tr = traces[(plant, label)]
            w = (tr.t >= a) & (tr.t <= min(b, a + 20.0))
            ax[k].plot(tr.t[w], tr.e[w], color=c, lw=0.9 if label != "true model" else 0.6,
                       ls="-" if label != "true model" else "--", label=f"compensation: {label}")
        ax[k].set_title(f"{plant}: tracking error", fontsize=10)
        ax[k].set_xlabel("t [s]")
        ax[k].set_ylabel("e")
        ax[k].grid(alpha=0.3)
        ax[k].legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figure", default=str(Path(__file__).resolve().parents[2] / "docs" / "figures" / "compensation.png"))
    args = ap.parse_args(argv)
    df, traces = table()
    print(df.to_string(index=False, float_format=lambda x: f"{x:.3g}"))
    figure(traces, args.figure)
    print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
