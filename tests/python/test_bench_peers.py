"""The benchmark peers of bench/peers.py (issue #17) compute our equations: their plain-Python
right-hand side (the same source numba compiles for the numbalsoda peer) against our bound plants,
controllers and signals, and a short run with a hand-over against fc.run. No timing here."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import peers  # noqa: E402


@pytest.mark.parametrize("name", peers.SCENARIOS)
def test_peer_rhs_is_ours(name):
    P = peers.params_of(fc.describe(name))
    r = peers.compare_with_ours(name, P, n_states=200)
    assert r["rhs"] < 1e-12
    # the comparison reached the saturated branch (anti-windup) and the unsaturated one
    assert 0 < r["saturated"] < r["evaluations"]
    if peers.schedule_of(P)[-1]["bumpless"] and len(peers.schedule_of(P)) > 1:
        assert r["hand_over"] < 1e-12


def test_peer_trace_with_hand_over_matches_ours():
    # coulomb-mass with its hand-over moved to t = 2 and the disturbance step to t = 3: the scipy
    # peer integrates in segments, sets the bumpless state and restarts, as fc.run does
    loop = fc.Loop.preset("coulomb-mass").set("schedule.1.t", 2.0).set("disturbance.t_step", 3.0)
    P = peers.params_of(fc.describe(loop))
    assert peers.events("coulomb-mass", P, 4.0) == ([2.0], [2.0, 3.0])
    tr = fc.simulate(loop, t_end=4.0, rtol=1e-9, atol=1e-11)
    Y, ok, msg, nfev, steps = peers.run_scipy("coulomb-mass", P, tr.t, 1e-9, 1e-11, method="LSODA", max_step=0.01)
    assert ok, msg
    assert nfev > steps >= 400  # max_step 0.01 over 4 s
    assert np.max(np.abs(Y[:, 0] - tr.x1)) < 1e-6
    # the controller is on after the hand-over (the trace is not the uncontrolled one)
    assert np.max(np.abs(tr.u[tr.t > 2.0])) > 0.01


def test_bench_dependencies_agree():
    # the Makefile's PY_BENCH_DEPS (what `make bench` installs) are in the `bench` extra too
    import re
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    root = Path(__file__).resolve().parents[2]
    line = next(x for x in (root / "Makefile").read_text().splitlines() if x.startswith("PY_BENCH_DEPS"))
    make_deps = re.findall(r'"([^"]+)"', line)
    extra = tomllib.loads((root / "pyproject.toml").read_text())["project"]["optional-dependencies"]["bench"]
    assert {"numba", "numbalsoda"} <= {re.split(r"[<>=\[]", d)[0] for d in make_deps}
    assert set(make_deps) <= set(extra)


def test_peer_metrics_are_ours():
    # the sweep peer's eight metrics (MetricsAccumulator written out, the input from the peer's
    # cascade at each row) on its own trace against fc.run's, over a window across the hand-over;
    # limits that the kick reaches, so that the saturated rows count (DOP853 on both sides: LSODA
    # grinds on the sliding motion along the limit)
    loop = fc.Loop.preset("coulomb-mass").set("schedule.1.t", 2.0).set("disturbance.t_step", 3.0)
    loop.set("controller.u_max", 3.0).set("controller.u_min", -3.0)
    P = peers.params_of(fc.describe(loop))
    window = (1.5, 4.0)
    tr = fc.simulate(loop, t_end=4.0, rtol=1e-8, atol=1e-10, window=window, integrator="dop853", max_step=math.inf)
    Y, ok, msg, _, _ = peers.run_scipy("coulomb-mass", P, tr.t, 1e-8, 1e-10, method="DOP853", budget=60)
    assert ok, msg
    m = peers.PLAIN.metrics_coulomb_mass(Y, np.asarray(tr.t), peers.pack("coulomb-mass", P), *window, 2.0)
    names = ["iae", "ise", "itae", "rms_error", "max_abs_error", "chattering", "control_energy", "saturated_fraction"]
    ours = tr.meta["metrics"]
    assert ours["saturated_fraction"] > 0.05
    for i, k in enumerate(names):
        assert m[i] == pytest.approx(ours[k], rel=1e-6), k


def test_sampled_peer_parts_are_ours():
    # the encoder preset's quantiser and Levant differentiator of the plain-Python peer against
    # fc.Sensor and fc.Differentiator (half counts included: std::round's halves away from zero)
    name = "induction-motor-encoder"
    P = peers.params_of(fc.describe(name))
    r = peers.compare_sampled_parts(name, P)
    assert set(r) == {"sensor y1", "differentiator"}
    assert max(r.values()) < 1e-15


def test_sampled_peer_trace_is_ours():
    # induction-motor-encoder: the numba sample loop (encoder, differentiator, the cascade's Euler
    # step, zero-order hold) with RK4 between samples reproduces fc.run's sampled RK4 run row by
    # row (the same arithmetic: to the last bit on this machine), the measured channels and the
    # held input included; and with LSODA between samples it follows our run (the preset's RODAS) at tight tolerances
    # (before t = 2 no encoder count differs there; a count that differs, where the angle lies
    # within the solvers' difference of a half count, moves the loop by counts, as a tighter run
    # of ours does: see bench/peers.py's docstring)
    pytest.importorskip("numba")
    pytest.importorskip("numbalsoda")
    name = "induction-motor-encoder"
    P = peers.params_of(fc.describe(name))
    amp = peers.output_scale(name, P, np.zeros(1))[0]
    tr = fc.run(name, integrator="rk4", t_end=1.5)
    Y, ok, msg, nfev = peers.run_numba_rk4(name, P, tr.t, tr.options["dt"])
    assert ok, msg
    assert nfev == tr.solver["rhs_evals"]
    cols = ["x1", "x2", "x3", "z", "u", "y1_meas", "y2_meas", "y3_meas"]
    ours = np.column_stack([tr[c] for c in cols])
    assert np.max(np.abs(Y[:, 0] - tr.x1)) / amp < 1e-12
    assert np.max(np.abs(Y - ours) / (1.0 + np.abs(ours))) < 1e-12
    # the run exercises what it checks: the encoder rounds, the differentiator moves, u is not 0
    assert 0.0 < np.max(np.abs(tr["y1_meas"] - tr.x1)) <= 0.5 / P["sensors.y1"]["counts_per_unit"] * (1 + 1e-12)
    assert np.max(np.abs(tr["y2_meas"])) > 0.1 and np.max(np.abs(tr.u)) > 1.0

    tr = fc.run(name, t_end=2.0, rtol=1e-8, atol=1e-11)
    Y, ok, msg, _ = peers.run_numba(name, P, tr.t, 1e-8, 1e-11)
    assert ok, msg
    assert np.array_equal(Y[:, 5], tr["y1_meas"])
    assert np.max(np.abs(Y[:, 0] - tr.x1)) / amp < 1e-6
