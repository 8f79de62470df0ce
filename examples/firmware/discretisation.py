"""Explicit against implicit discretisation of the sampled sliding-mode laws, and position-only
feedback through Levant's differentiator (docs/control.md, "Firmware conditions").

    python examples/firmware/discretisation.py            # table and figure

tests/python/test_firmware.py reruns every function here and asserts each number docs/control.md states.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

import frictionctl as fc

# (case, preset, key of the law's `implicit` flag, metrics window, run options)
CASES = [
    ("pendulum, twisting phase", "pendulum", "twisting.implicit", (5.0, 15.0), {"t_end": 15.0}),
    ("pendulum, IHOSMC phase", "pendulum", "controller.implicit", (20.0, 30.0), {}),
    ("coulomb mass, super-twisting", "coulomb-mass", "controller.implicit", (30.0, 100.0), {}),
    ("motor, IHOSMC", "induction-motor", "controller.implicit", (20.0, 40.0), {"t_end": 40.0}),
]
SAMPLE_TIMES = (1e-3, 1e-2)


def loop_of(preset: str) -> fc.Loop:
    if preset != "coulomb-mass":
        return fc.Loop.preset(preset)
    # the mass under super-twisting from t = 0 (the robustness study's tuning)
    d = copy.deepcopy(fc.Loop.preset("coulomb-mass").description)
    d["controller"] = {"type": "super-twisting", "c": 2, "k1": 3, "k2": 2, "u_min": -10, "u_max": 10}
    d["schedule"] = [{"t": 0.0, "controller": "controller"}]
    return fc.Loop.from_description(d)


def table():
    """One row per case, sample time and form: max |e| and chattering (total variation of u per
    second) on the case's window, every sample on the output grid."""
    import pandas as pd

    rows = []
    for case, preset, key, (a, b), opts in CASES:
        lp = loop_of(preset)
        for Ts in SAMPLE_TIMES:
            for implicit in (False, True):
                tr = fc.simulate(lp, sample_time=Ts, dt_out=Ts, **opts, **{key: implicit})
                m = tr.metrics_over(a, b)
                rows.append({"case": case, "Ts": Ts, "form": "implicit" if implicit else "explicit",
                             "window": f"[{a:g}, {b:g}]", "max |e|": m["max_abs_error"], "chattering": m["chattering"]})
    return pd.DataFrame(rows)


def steady_state(Ts: float = 1e-3):
    """The pendulum held at r = 0.5 by twisting alone, no disturbance: the input over [5, 10]."""
    d = copy.deepcopy(fc.Loop.preset("pendulum").description)
    d["reference"] = {"type": "constant", "value": 0.5}
    d["disturbance"] = {"type": "constant", "value": 0.0}
    d["schedule"] = [{"t": 0.0, "controller": "twisting"}]
    d.pop("controller")
    out = {}
    for implicit in (False, True):
        tr = fc.simulate(fc.Loop.from_description(d), sample_time=Ts, dt_out=Ts, t_end=10.0,
                         **{"twisting.implicit": implicit})
        w = tr.t >= 5.0
        out["implicit" if implicit else "explicit"] = {"u": tr.u[w], "t": tr.t[w], "max |e|": float(np.abs(tr.e[w]).max())}
    return out


def encoder_twisting(Ts: float = 1e-3):
    """The pendulum's twisting phase with a 4096-count encoder on the angle (the velocity exact):
    chattering on [5, 15], explicit and implicit."""
    d = copy.deepcopy(fc.Loop.preset("pendulum").description)
    d["sensors"] = {"y1": {"counts_per_unit": 4096 / (2 * np.pi)}}
    out = {}
    for implicit in (False, True):
        tr = fc.simulate(fc.Loop.from_description(d), sample_time=Ts, dt_out=Ts, t_end=15.0,
                         **{"twisting.implicit": implicit})
        out["implicit" if implicit else "explicit"] = tr.metrics_over(5.0, 15.0)["chattering"]
    return out


def encoder():
    """The induction-motor-encoder preset against the same sampled loop reading the exact states."""
    enc = fc.run("induction-motor-encoder")
    d = copy.deepcopy(fc.Loop.preset("induction-motor-encoder").description)
    d.pop("sensors")
    d.pop("differentiator")
    exact = fc.simulate(fc.Loop.from_description(d))
    w = enc.t >= 10.0
    half_count = np.pi / 4096
    return {"max |e|": enc.metrics["max_abs_error"], "exact max |e|": exact.metrics["max_abs_error"],
            "chattering": enc.metrics["chattering"], "exact chattering": exact.metrics["chattering"],
            "speed error": float(np.abs(enc["y2_meas"][w] - enc.x2[w]).max()),
            "peak speed": float(np.abs(enc.x2[w]).max()),
            "angle reading error / half count": float(np.abs(enc["y1_meas"] - enc.x1).max() / half_count),
            "trace": enc}


def figure(path, steady, enc):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lp = fc.Loop.preset("pendulum")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    for implicit, color in ((False, "C3"), (True, "C0")):
        tr = fc.simulate(lp, sample_time=1e-3, dt_out=1e-3, t_end=15.0, **{"twisting.implicit": implicit})
        w = (tr.t >= 10.0) & (tr.t <= 10.05)
        ax[0].step(tr.t[w], tr.u[w], where="post", color=color, label="implicit" if implicit else "explicit")
    ax[0].set_title("pendulum, twisting at Ts = 1 ms: input on [10, 10.05]", fontsize=10)
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("u")
    ax[0].legend(fontsize=8)
    for form, color in (("explicit", "C3"), ("implicit", "C0")):
        s = steady[form]
        w = s["t"] <= 5.05
        ax[1].step(s["t"][w], s["u"][w], where="post", color=color, label=form)
    ax[1].axhline(9.81 * np.sin(0.5), color="0.4", ls=":", label="m g l sin(0.5)")
    ax[1].set_title("held at r = 0.5, no disturbance: input on [5, 5.05]", fontsize=10)
    ax[1].set_xlabel("t [s]")
    ax[1].legend(fontsize=8)
    tr = enc["trace"]
    w = (tr.t >= 10.0) & (tr.t <= 20.0)
    ax[2].plot(tr.t[w], tr.x2[w], color="0.3", lw=1.2, label="speed x2")
    ax[2].plot(tr.t[w], tr["y2_meas"][w], color="C0", lw=0.6, label="differentiator's estimate")
    ax[2].set_title("motor, 4096-count encoder + Levant differentiator (L = 50)", fontsize=10)
    ax[2].set_xlabel("t [s]")
    ax[2].set_ylabel("rad/s")
    ax[2].legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figure", default=str(Path(__file__).resolve().parents[2] / "docs" / "figures" / "firmware.png"))
    args = ap.parse_args(argv)
    import pandas as pd
    with pd.option_context("display.width", 200):
        print(table().to_string(index=False, float_format=lambda x: f"{x:.3g}"))
    steady = steady_state()
    for form, s in steady.items():
        print(f"steady state, {form}: u in [{s['u'].min():.6g}, {s['u'].max():.6g}], max |e| {s['max |e|']:.3g}")
    enc = encoder()
    print({k: (f"{v:.4g}" if isinstance(v, float) else "...") for k, v in enc.items()})
    figure(args.figure, steady, enc)
    print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
