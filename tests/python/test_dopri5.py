"""The lower-order explicit integrator (integrator = "dopri5") in the loop runner, against truths
nobody here chose: the same loop integrated by scipy's RK45 (the same Dormand-Prince 5(4) pair,
scipy's own implementation, its classical step control), tight runs, and Hairer's stiffness test.
The C++ tests (tests/cpp/test_dopri5.cpp) check the method itself. docs/integrators.md states the
numbers asserted here."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import peers  # noqa: E402


@pytest.mark.parametrize("name, measured", [("coulomb-mass", 5.6e-6), ("maglev", 1.3e-5)])
def test_dopri5_agrees_with_scipys_rk45_on_the_same_loop(name, measured):
    ours = fc.run(name, integrator="dopri5", max_step=math.inf)
    assert ours.solver["integrator"] == "dopri5"
    P = peers.params_of(fc.describe(name))
    Y, ok, msg = peers.run_scipy(name, P, ours.t, ours.options["rtol"], ours.options["atol"], method="RK45",
                                 max_step=np.inf, budget=60)[:3]
    assert ok, msg
    scale = np.max(np.abs(ours.x1))
    # the same pair under two step controls (Hairer's stabilised one, scipy's classical one)
    dev = np.max(np.abs(Y[:, 0] - ours.x1)) / scale
    assert dev < 2e-5
    assert dev == pytest.approx(measured, rel=0.3)  # the figures docs/integrators.md gives


# docs/integrators.md, "DOPRI5": at the presets' rtol and atol without a maximum step, the
# deviation from a tight run over the largest |x1|, and the right-hand sides against DOP853's
# (the bounds of its table, then the measured figures of the text below it: right-hand sides of
# DOPRI5 and DOP853, and their deviations)
@pytest.mark.parametrize("name, opts, error, rhs_ratio, measured", [
    ("coulomb-mass", {}, 5e-6, 0.6, (19758, 36589, 3.6e-6, 1.1e-6)),
    ("coulomb-mass", {"stick_slip": "band-events"}, 5e-6, 0.7, (13376, 20209, 2.0e-6, 3.5e-6)),
    ("maglev", {}, 1e-5, 0.7, (32004, 50191, 7.0e-6, 1.1e-6)),
])
def test_dopri5_against_a_tight_run_and_dop853s_work(name, opts, error, rhs_ratio, measured):
    tight = fc.run(name, integrator="dop853", max_step=math.inf, rtol=1e-11, atol=1e-13, **opts)
    scale = np.max(np.abs(tight.x1))
    d5 = fc.run(name, integrator="dopri5", max_step=math.inf, **opts)
    d8 = fc.run(name, integrator="dop853", max_step=math.inf, **opts)
    e5 = np.max(np.abs(d5.x1 - tight.x1)) / scale
    e8 = np.max(np.abs(d8.x1 - tight.x1)) / scale
    assert e5 < error and e8 < error
    assert d5.solver["rhs_evals"] / d8.solver["rhs_evals"] < rhs_ratio
    rhs5, rhs8, m5, m8 = measured
    assert d5.solver["rhs_evals"] == pytest.approx(rhs5, rel=0.02)
    assert d8.solver["rhs_evals"] == pytest.approx(rhs8, rel=0.02)
    assert e5 == pytest.approx(m5, rel=0.3) and e8 == pytest.approx(m8, rel=0.3)
    if name == "maglev":  # DOPRI5 at rtol 1e-7: closer, and still fewer right-hand sides than DOP853 at 1e-6
        t7 = fc.run(name, integrator="dopri5", max_step=math.inf, rtol=1e-7)
        assert t7.solver["rhs_evals"] == pytest.approx(39504, rel=0.02) and t7.solver["rhs_evals"] < rhs8
        assert np.max(np.abs(t7.x1 - tight.x1)) / scale == pytest.approx(2.0e-6, rel=0.3)
    # the sidecar's counts: 6 right-hand sides an attempted step, 2 a (re)start, none for outputs
    st = d5.solver["stats"]
    assert st["dense_steps"] == 0
    assert st["rhs_evals"] == 6 * st["steps"] + 2 * (st["restarts"] + 1)


def test_dopri5_is_refused_on_stiff_loops_with_the_time_and_the_way_out():
    with pytest.raises(fc.SolverError, match=r"^dopri5: the system became stiff at t = [0-9.e-]+ \(\|h lambda\| = "
                                             r"[0-9.]+ > 3\.25 on 15 tested steps.*use integrator = cvode or auto$"):
        fc.run("induction-motor", integrator="dopri5")


def test_dopri5_between_the_samples_of_a_sampled_loop():
    kw = dict(sample_time=1e-3, max_step=math.inf, t_end=30.0)
    a = fc.run("coulomb-mass", integrator="dopri5", **kw)
    c = fc.run("coulomb-mass", rtol=1e-10, atol=1e-12, **kw)
    assert a.solver["mode"] == "sampled" and a.solver["integrator"] == "dopri5"
    assert np.max(np.abs(a.x1 - c.x1)) < 1e-5


def test_stick_slip_events_under_dopri5_agree_with_cvode():
    kw = dict(stick_slip="events", rtol=1e-10, atol=1e-12)
    a = fc.run("coulomb-mass", integrator="dopri5", max_step=math.inf, **kw)
    b = fc.run("coulomb-mass", integrator="cvode", **kw)
    la, lb = a.solver["stick_slip"]["log"], b.solver["stick_slip"]["log"]
    assert a.solver["stick_slip"]["transitions"] == b.solver["stick_slip"]["transitions"] > 10
    assert [m for _, m in la] == [m for _, m in lb]
    assert max(abs(ta - tb) for (ta, _), (tb, _) in zip(la, lb)) < 1e-8
    assert np.max(np.abs(a.x1 - b.x1)) < 1e-8


def test_dopri5_budget_message_and_cli(cli, tmp_path):
    with pytest.raises(fc.SolverError, match=r"^dopri5: too much work at t = .*max_steps"):
        fc.run("coulomb-mass", integrator="dopri5", max_steps=5)
    out = tmp_path / "cm.csv"
    cli("run", "coulomb-mass", "--integrator", "dopri5", "--max-step", "inf", "-q", "-o", out, check=True)
    tr = fc.read_trace(out)
    assert tr.solver["integrator"] == "dopri5"
    assert tr.metrics["max_abs_error"] == pytest.approx(fc.run("coulomb-mass", integrator="dopri5",
                                                               max_step=math.inf).metrics["max_abs_error"], rel=1e-12)
