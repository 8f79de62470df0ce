"""The Karnopp band by events (stick_slip = "band-events"): the same stiction law as the default
band, integrated phase by phase (stuck, moving inside the band, sliding either way) with its jumps
located as roots instead of stepped across.

The truth it is held to is nobody's here: the band law written again in plain Python (bench/peers.py)
and integrated by scipy's DOP853 at rtol 1e-11, stepping across the jumps with ever smaller steps.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import peers  # noqa: E402

NAME = "coulomb-mass"
AMPLITUDE = 0.3  # the reference's


@pytest.fixture(scope="module")
def peer():
    """The tight independent solution of the preset's loop on the output grid, and that grid."""
    base = fc.run(NAME, integrator="dop853", max_step=math.inf)
    P = peers.params_of(fc.describe(NAME))
    Y, ok, msg = peers.run_scipy(NAME, P, base.t, 1e-11, 1e-13, method="DOP853", budget=120)[:3]
    assert ok, msg
    return base.t, Y[:, 0]


def deviation(tr, peer):
    t, x1 = peer
    assert np.array_equal(tr.t, t)
    return float(np.max(np.abs(tr.x1 - x1))) / AMPLITUDE


@pytest.mark.parametrize("integ, bound", [("dop853", 2e-8), ("cvode", 2e-7)])
def test_band_events_integrate_the_band_law(peer, integ, bound):
    # at tight tolerances the phase-by-phase run lands on the independent solution of the band law:
    # 6.1e-9 of the amplitude measured under DOP853 at rtol 1e-10 (the stepped band run: 5.6e-9), and
    # 1.3e-7 under CVODE (its stepped band run: 1.2e-7), so the law is the band's
    tr = fc.run(NAME, integrator=integ, max_step=math.inf, stick_slip="band-events", rtol=1e-10, atol=1e-12)
    assert tr.options["stick_slip"] == "band-events"
    assert deviation(tr, peer) < bound


def test_band_events_phases_and_their_log():
    tr = fc.run(NAME, integrator="dop853", max_step=math.inf, stick_slip="band-events")
    log = tr.solver["stick_slip"]["log"]
    modes = [m for _, m in log]
    assert set(modes) == {"stick", "band-move", "slide+", "slide-"}
    assert log[0] == [0.0, "stick"]  # at rest at t = 0 with no push
    assert tr.solver["stick_slip"]["transitions"] == len(log) > 40
    # a slide ends in the band (stuck, or moving through it), and leaves it to slide again
    for (_, a), (_, b) in zip(log, log[1:]):
        if a.startswith("slide"):
            assert b in ("stick", "band-move")
    # while stuck in the band the velocity is held, on every row of the phase, and within the band
    dv = fc.describe(NAME)["parameters"]["friction"]
    dv = next(p["value"] for p in dv if p["name"] == "dv")
    ends = [t for t, _ in log[1:]] + [tr.t[-1]]
    held = 0
    for (t0, m), t1 in zip(log, ends):
        if m != "stick":
            continue
        rows = (tr.t > t0 + 1e-9) & (tr.t < t1 - 1e-9)
        if rows.sum() > 1:
            held += int(rows.sum())
            assert np.ptp(tr.x2[rows]) == 0.0
            assert np.all(np.abs(tr.x2[rows]) <= dv * (1 + 1e-9))
    assert held > 100


def test_band_events_spare_dop853_the_jumps(peer):
    # docs/integrators.md: under DOP853 the band by events takes 20 209 right-hand sides against the
    # stepped band's 36 589 at the preset's tolerances; its error there is larger (2.8e-5 of the
    # amplitude against 8.5e-6), and at equal error it still needs fewer: at rtol 3e-7 (atol rtol/100)
    # 23 403 right-hand sides for 5.2e-6
    band = fc.run(NAME, integrator="dop853", max_step=math.inf)
    ev = fc.run(NAME, integrator="dop853", max_step=math.inf, stick_slip="band-events")
    assert band.solver["rhs_evals"] == pytest.approx(36589, rel=0.02)
    assert ev.solver["rhs_evals"] == pytest.approx(20209, rel=0.02)
    assert deviation(band, peer) == pytest.approx(8.5e-6, rel=0.2)
    assert deviation(ev, peer) == pytest.approx(2.8e-5, rel=0.2)
    tighter = fc.run(NAME, integrator="dop853", max_step=math.inf, stick_slip="band-events", rtol=3e-7, atol=3e-9)
    assert tighter.solver["rhs_evals"] == pytest.approx(23403, rel=0.02)
    assert deviation(tighter, peer) < deviation(band, peer)
    assert tighter.solver["rhs_evals"] < 0.7 * band.solver["rhs_evals"]
    # the metrics of the preset's window agree with the band run's
    assert ev.metrics["max_abs_error"] == pytest.approx(band.metrics["max_abs_error"], rel=1e-4)


@pytest.mark.parametrize("kwargs, message", [
    (dict(name=NAME, integrator="rk4"),
     r"stick_slip = 'band-events': needs integrator = auto, cvode, dop853, dopri5 or rodas4 \(root finding\), got 'rk4'"),
    (dict(name=NAME, sample_time=0.01), r"stick_slip = 'band-events': needs a continuous controller"),
    (dict(name="induction-motor"), r"stick_slip = 'band-events': this scenario's friction has no stiction"),
])
def test_band_events_where_they_cannot_apply(kwargs, message):
    name = kwargs.pop("name")
    with pytest.raises(ValueError, match=message):
        fc.run(name, t_end=1.0, stick_slip="band-events", **kwargs)


def test_cli_band_events(cli, tmp_path):
    out = tmp_path / "cm.csv"
    cli("run", NAME, "--integrator", "dop853", "--max-step", "inf", "--stick-slip", "band-events", "-q", "-o", out,
        check=True)
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["options"]["stick_slip"] == "band-events"
    assert side["solver"]["stick_slip"]["transitions"] > 40
    # and a sweep takes it too
    sw = fc.sweep(NAME, draws={"plant.m": "rel:0.2"}, n=4, seed=1, integrator="dop853", max_step=math.inf,
                  stick_slip="band-events")
    assert list(sw.status) == ["ok"] * 4


@pytest.mark.parametrize("ctrl", ["ihosmc", "pid", "none"])
def test_band_events_on_the_motor_with_coulomb_stiction(ctrl):
    # the other plant with Coulomb stiction: the band by events agrees with the stepped band run
    # (tight CVODE) under both integrators, 4e-8 of the amplitude at most measured
    from test_loop import loop  # the combinations of tests/python/test_loop.py

    lp = loop("induction-motor", "coulomb", ctrl)
    kw = dict(t_end=5.0, dt_out=0.01, max_step=math.inf, rtol=1e-10, atol=1e-12)
    ref = fc.simulate(lp, **kw)
    scale = max(np.max(np.abs(ref.x1)), 1e-3)
    for integ in ("cvode", "dop853"):
        tr = fc.simulate(lp, integrator=integ, stick_slip="band-events", **kw)
        assert tr.solver["stick_slip"]["transitions"] >= 1
        assert np.max(np.abs(tr.x1 - ref.x1)) / scale < 2e-7
