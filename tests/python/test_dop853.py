"""The explicit integrator (integrator = "dop853") in the loop runner, against truths nobody here
chose: the same loop integrated by scipy's DOP853 (bench/peers.py: the equations written again in
plain Python, scipy's own implementation of the method), a tight CVODE run, and Hairer's stiffness
test on the stiff loops. The C++ tests (tests/cpp/test_dop853.cpp) check the method itself."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import peers  # noqa: E402

NON_STIFF = ["coulomb-mass", "maglev"]


@pytest.mark.parametrize("name", NON_STIFF)
def test_dop853_agrees_with_scipys_dop853_on_the_same_loop(name):
    ours = fc.run(name, integrator="dop853", max_step=math.inf)
    assert ours.solver["integrator"] == "dop853"
    P = peers.params_of(fc.describe(name))
    Y, ok, msg = peers.run_scipy(name, P, ours.t, ours.options["rtol"], ours.options["atol"], method="DOP853",
                                 max_step=np.inf, budget=60)[:3]
    assert ok, msg
    scale = np.max(np.abs(ours.x1))
    # two implementations of one method at rtol 1e-6: 1.6e-6 (coulomb-mass) and 1.1e-6 (maglev) measured
    assert np.max(np.abs(Y[:, 0] - ours.x1)) / scale < 5e-6


@pytest.mark.parametrize("name,step_ratio,bdf_error", [("coulomb-mass", 2.6, 2e-5), ("maglev", 3.03, 6e-6)])
def test_dop853_is_closer_to_a_tight_reference_than_cvode_at_the_same_tolerances(name, step_ratio, bdf_error):
    # The table of docs/integrators.md ("When it is the better choice"): at the presets' rtol and atol,
    # without a maximum step, DOP853 lands within 2e-6 of the amplitude of a tight run, CVODE at 2e-5
    # (coulomb-mass) and 6e-6 (maglev), with 2.6 and 3.03 times DOP853's steps. maglev's runs all
    # use the preset's saturation = events (the sliding motion on u_min after the hand-over located:
    # by CVODE's root finder, or on DOP853's dense output); the tight reference is CVODE at 1e-11.
    if name == "maglev":
        tight = fc.run(name, rtol=1e-11, atol=1e-13, max_step=math.inf)
    else:
        tight = fc.run(name, rtol=1e-10, atol=1e-12, max_step=math.inf)
    scale = np.max(np.abs(tight.x1))
    dop = fc.run(name, integrator="dop853", max_step=math.inf)
    bdf = fc.run(name, max_step=math.inf)
    assert np.max(np.abs(dop.x1 - tight.x1)) / scale < 2e-6
    assert np.max(np.abs(bdf.x1 - tight.x1)) / scale == pytest.approx(bdf_error, rel=0.25)
    assert bdf.solver["steps"] / dop.solver["steps"] == pytest.approx(step_ratio, abs=0.05)
    # the sidecar says what was used
    st = dop.solver["stats"]
    assert st["accepted"] + st["rejected"] <= st["steps"]
    assert dop.solver["rhs_evals"] == st["rhs_evals"] > 12 * st["accepted"]
    if name == "maglev":
        assert dop.options["saturation"] == "events" and "saturation_note" not in dop.options


def test_dop853_keeps_the_chapters_claims_on_the_coulomb_mass():
    # the metrics of the preset's window move by less than the tolerance would explain
    a = fc.run("coulomb-mass", integrator="dop853")
    b = fc.run("coulomb-mass")
    for key in ("max_abs_error", "rms_error", "iae"):
        assert a.metrics[key] == pytest.approx(b.metrics[key], rel=1e-3)
    # docs/integrators.md: under the preset's max_step of 0.01, a step per 0.01 s at least and ten
    # times CVODE's right-hand sides
    assert a.options["max_step"] == 0.01
    assert a.solver["steps"] >= 10000
    assert a.solver["rhs_evals"] / b.solver["rhs_evals"] == pytest.approx(10.0, rel=0.15)


@pytest.mark.parametrize("name,kwargs", [("induction-motor", {}),
                                         ("coulomb-mass", {"friction": {"model": "lugre"}})])
def test_stiff_loops_are_refused_with_the_time_and_the_way_out(name, kwargs):
    with pytest.raises(fc.SolverError, match=r"dop853: the system became stiff at t = [0-9.]+ .*use integrator = cvode"):
        fc.run(name, integrator="dop853", **kwargs)


def test_dop853_in_a_sampled_loop_matches_its_own_tight_run():
    kw = dict(sample_time=1e-3, max_step=math.inf, t_end=30.0)
    a = fc.run("coulomb-mass", integrator="dop853", **kw)
    b = fc.run("coulomb-mass", integrator="dop853", rtol=1e-10, atol=1e-12, **kw)
    c = fc.run("coulomb-mass", rtol=1e-10, atol=1e-12, **kw)
    assert a.solver["mode"] == "sampled"
    assert np.max(np.abs(a.x1 - b.x1)) < 2e-6
    assert np.max(np.abs(b.x1 - c.x1)) < 1e-5  # and the tight runs of both integrators agree


def test_dop853_with_hand_overs_restarts_at_each_event():
    r = fc.run("coulomb-mass", integrator="dop853", max_step=math.inf)
    # the hand-over at 50 and the disturbance step at 75 are restarts, not smeared
    assert r.solver["stats"]["restarts"] == 2
    assert r.solver["switches"][0]["t"] == 50.0


def test_stick_slip_events_under_dop853_agree_with_cvode():
    # the chapter's run with exact stick/slip: DOP853 locates the transitions on its dense output
    # where CVODE locates them with its own root finder; at tight tolerances the two agree
    kw = dict(stick_slip="events", rtol=1e-10, atol=1e-12)
    a = fc.run("coulomb-mass", integrator="dop853", max_step=math.inf, **kw)
    b = fc.run("coulomb-mass", integrator="cvode", **kw)
    la, lb = a.solver["stick_slip"]["log"], b.solver["stick_slip"]["log"]
    assert a.solver["stick_slip"]["transitions"] == b.solver["stick_slip"]["transitions"] > 10
    assert [m for _, m in la] == [m for _, m in lb]
    assert max(abs(ta - tb) for (ta, _), (tb, _) in zip(la, lb)) < 1e-8
    assert np.max(np.abs(a.x1 - b.x1)) < 1e-8
    # stuck rows hold the velocity at exactly 0 under DOP853 too
    stuck = sum(1 for _, m in la if m == "stick")
    assert stuck > 3 and np.count_nonzero(a.x2 == 0.0) > 100


def test_dop853_budget_and_unknown_integrator_messages():
    with pytest.raises(fc.SolverError, match=r"dop853: too much work at t = .*max_steps"):
        fc.run("coulomb-mass", integrator="dop853", max_steps=5)
    with pytest.raises(ValueError, match=r"integrator = 'dopri': must be one of auto, cvode, dop853, dopri5, rodas4, rk4"):
        fc.run("coulomb-mass", integrator="dopri")


def test_cli_runs_dop853_and_records_it(cli, tmp_path):
    out = tmp_path / "cm.csv"
    cli("run", "coulomb-mass", "--integrator", "dop853", "--max-step", "inf", "-q", "-o", out, check=True)
    tr = fc.read_trace(out)
    assert tr.solver["integrator"] == "dop853"
    assert tr.options["max_step"] == math.inf  # null in the sidecar: no limit
    ref = fc.run("coulomb-mass", integrator="dop853", max_step=math.inf)
    assert np.max(np.abs(tr.x1 - ref.x1)) < 1e-12


@pytest.mark.parametrize("ctrl", ["ihosmc", "pid", "none"])
@pytest.mark.parametrize("plant, model", [("coulomb-mass", "coulomb"), ("induction-motor", "coulomb"), ("maglev", None)])
def test_every_non_stiff_plant_and_smooth_controller_agrees_with_tight_cvode(plant, model, ctrl):
    from test_loop import loop  # the combinations of tests/python/test_loop.py

    lp = loop(plant, model, ctrl)
    a = fc.simulate(lp, t_end=5.0, dt_out=0.01, integrator="dop853", max_step=math.inf, rtol=1e-8, atol=1e-10)
    b = fc.simulate(lp, t_end=5.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    scale = max(np.max(np.abs(b.x1)), 1e-3)
    assert np.max(np.abs(a.x1 - b.x1)) / scale < 1e-5
    assert np.max(np.abs(a.u - b.u)) <= 1e-4 * max(np.max(np.abs(b.u)), 1.0)


def test_a_bare_sign_where_the_body_sticks_stops_the_explicit_steps_with_a_message():
    # The pendulum's Coulomb term is sign(v) with no band: where the controlled pendulum comes to
    # rest (t = 3.15), the right-hand side switches on every step and DOP853's step collapses. The
    # run stops with the budget named, not after hours (docs/loops.md: use RK4 or CVODE there).
    from test_loop import loop

    with pytest.raises(fc.SolverError, match=r"dop853: too much work at t = 3\.1[0-9]*: 100000 steps"):
        fc.simulate(loop("pendulum", None, "ihosmc"), t_end=5.0, dt_out=0.01, integrator="dop853", max_step=math.inf,
                    rtol=1e-8, atol=1e-10)


def test_located_transitions_spare_dop853_the_band_jumps():
    # docs/integrators.md: exact stick/slip takes about half the right-hand sides of the band run
    # (19 492 against 36 589, 395 rejected steps against 1 277); the maglev's located sliding motion
    # 50 191 against 62 606 with saturation = switch
    band = fc.run("coulomb-mass", integrator="dop853", max_step=math.inf)
    exact = fc.run("coulomb-mass", integrator="dop853", max_step=math.inf, stick_slip="events")
    assert band.solver["rhs_evals"] == pytest.approx(36589, rel=0.02)
    assert exact.solver["rhs_evals"] == pytest.approx(19492, rel=0.02)
    assert band.solver["stats"]["rejected"] == pytest.approx(1277, rel=0.05)
    assert exact.solver["stats"]["rejected"] == pytest.approx(395, rel=0.05)
    assert exact.solver["stick_slip"]["transitions"] == 40
    # the same tracking: the metrics move by less than the model's difference explains
    assert exact.metrics["max_abs_error"] == pytest.approx(band.metrics["max_abs_error"], rel=0.01)
    sw = fc.run("maglev", integrator="dop853", max_step=math.inf, saturation="switch")
    ev = fc.run("maglev", integrator="dop853", max_step=math.inf)
    assert sw.solver["rhs_evals"] == pytest.approx(62606, rel=0.02)
    assert ev.solver["rhs_evals"] == pytest.approx(50191, rel=0.02)
    assert ev.solver["saturation"]["transitions"] >= 2
