"""The linearly implicit one-step integrator (integrator = "rodas4") in the loop runner, against truths
nobody here chose: CVODE (SUNDIALS' BDF, another method and another code) at tight tolerances, on
the sampled encoder preset, the continuous motor, and the located events of coulomb-mass and maglev.
The C++ tests (tests/cpp/test_rodas4.cpp) check the method itself against closed forms.
docs/integrators.md states the numbers asserted here."""

import json

import numpy as np
import pytest

import frictionctl as fc

ENC = "induction-motor-encoder"
TS = 1e-3


def first_other_count(a, b):
    """The first sample at which two runs of the encoder preset read different counts (None: none),
    and the largest deviation of x1 before it over the reference amplitude 5.6."""
    d = np.nonzero(a["y1_meas"] != b["y1_meas"])[0]
    k = int(d[0]) if len(d) else len(a.t)
    return (float(a.t[k]) if len(d) else None), float(np.max(np.abs(a.x1[:k] - b.x1[:k])) / 5.6)


@pytest.fixture(scope="module")
def encoder_runs():
    kw = dict(dt_out=TS)  # a row per sample: every encoder reading
    return {"tight cvode": fc.run(ENC, integrator="cvode", rtol=1e-10, atol=1e-13, **kw),
            "tight rodas4": fc.run(ENC, rtol=1e-10, atol=1e-13, **kw),
            "preset": fc.run(ENC, **kw),
            "cvode": fc.run(ENC, integrator="cvode", **kw),
            "cvode rtol/10": fc.run(ENC, integrator="cvode", rtol=1e-7, atol=1e-10, **kw)}


def test_the_encoder_preset_runs_rodas4(encoder_runs):
    assert fc.describe(ENC)["run_defaults"]["integrator"] == "rodas4"
    tr = encoder_runs["preset"]
    assert tr.solver["integrator"] == "rodas4" and tr.solver["mode"] == "sampled"
    st = tr.solver["stats"]
    # one Jacobian and one df/dt per step, a factorisation and 5 stages per attempt, f at each
    # step's start but the first (the derivative and the first-step guess at t = 0)
    assert st["jac_evals"] == st["accepted"] and st["decompositions"] == st["steps"]
    assert st["rhs_evals"] == 1 + 5 * st["steps"] + 2 * st["accepted"]
    assert st["restarts"] == 100000  # one a sample: the held input changes


def test_rodas4_reads_the_tight_runs_counts_longer_than_cvode(encoder_runs):
    r = encoder_runs
    # the two tight runs (two methods, two codes) read the same counts up to t = 28.7: the reference
    t_ref, dev_ref = first_other_count(r["tight rodas4"], r["tight cvode"])
    assert t_ref == pytest.approx(28.694, abs=0.01) and dev_ref < 1e-7
    # at the preset's rtol 1e-6 RODAS reads them up to t = 19.2; CVODE at 1e-6 up to 0.83, at 1e-7 up to 6.1
    t_ros, dev_ros = first_other_count(r["preset"], r["tight cvode"])
    t_cv, dev_cv = first_other_count(r["cvode"], r["tight cvode"])
    t_cv7, dev_cv7 = first_other_count(r["cvode rtol/10"], r["tight cvode"])
    assert t_ros == pytest.approx(19.174, abs=0.01) and t_cv == pytest.approx(0.829, abs=0.01)
    assert t_cv7 == pytest.approx(6.083, abs=0.01)
    assert dev_ros < 3e-7 and dev_cv < 3e-7 and dev_cv7 < 3e-7
    # and with a sixth of CVODE's steps: fewer than 2 a sample against CVODE's 11
    assert r["preset"].solver["steps"] == pytest.approx(180823, rel=0.02)
    assert r["cvode"].solver["steps"] == pytest.approx(1139370, rel=0.02)
    assert r["preset"].solver["steps"] < 2 * 100000 < 11 * 100000 < r["cvode"].solver["steps"]


# docs/integrators.md, "RODAS": continuous runs at the presets' tolerances, against a tight CVODE
# run (the deviation over the largest |x1| of it): the bound, the measured deviations of RODAS and
# CVODE, and their steps; the located transitions of exact stick/slip, the band's phases and the
# actuator limits (maglev) are the tight run's, within the bound on their times given last (CVODE at
# the preset's tolerances: 4.6e-6, 1.2e-5 and 3.2e-5 s)
@pytest.mark.parametrize("name, opts, bound, measured, t_cvode", [
    ("coulomb-mass", {}, 2e-7, (4.8e-8, 3.5e-6, 12792, 13406), None),
    ("coulomb-mass", {"stick_slip": "events"}, 5e-7, (1.2e-7, 2.3e-6, 10990, 11856), 4.6e-6),
    ("coulomb-mass", {"stick_slip": "band-events"}, 1e-7, (1.9e-8, 2.6e-6, 11143, 12009), 1.2e-5),
    ("maglev", {}, 1e-6, (4.4e-7, 3.1e-6, 21975, 23437), 3.2e-5),
])
def test_rodas4_continuous_runs_against_a_tight_cvode_run(name, opts, bound, measured, t_cvode):
    tight = fc.run(name, integrator="cvode", rtol=1e-10, atol=1e-12, **opts)
    scale = np.max(np.abs(tight.x1))
    ros = fc.run(name, integrator="rodas4", **opts)
    cv = fc.run(name, integrator="cvode", **opts)
    e_ros = np.max(np.abs(ros.x1 - tight.x1)) / scale
    e_cv = np.max(np.abs(cv.x1 - tight.x1)) / scale
    assert e_ros < bound < e_cv
    m_ros, m_cv, s_ros, s_cv = measured
    assert e_ros == pytest.approx(m_ros, rel=0.3) and e_cv == pytest.approx(m_cv, rel=0.3)
    assert ros.solver["steps"] == pytest.approx(s_ros, rel=0.02) and cv.solver["steps"] == pytest.approx(s_cv, rel=0.02)
    # what a step costs: about 7 right-hand sides under RODAS, about 1.2 under CVODE
    assert 6.5 < ros.solver["rhs_evals"] / ros.solver["steps"] < 7.5
    assert 1.1 < cv.solver["rhs_evals"] / cv.solver["steps"] < 1.3
    keys = [k for k in ("stick_slip", "saturation") if k in tight.solver]
    assert len(keys) == (0 if t_cvode is None else 1)  # the located transitions are there to compare
    for key in keys:
        b = tight.solver[key]["log"]
        dt = {}
        for label, run in (("rodas4", ros), ("cvode", cv)):
            a = run.solver[key]["log"]
            assert [m for _, m in a] == [m for _, m in b]
            dt[label] = max(abs(ta - tb) for (ta, _), (tb, _) in zip(a, b))
        assert dt["rodas4"] < 1e-6 and dt["cvode"] == pytest.approx(t_cvode, rel=0.3)


def test_rodas4_on_the_continuous_motor_pays_for_the_sliding_laws_roots():
    # The IHOSMC's sig(e)^(1/p) has an unbounded slope where a loop error crosses 0, and the closed
    # loop keeps crossing there; a Rosenbrock method builds the Jacobian into its formula and loses
    # its order at such points (CVODE's Newton iteration does not). The steps grow with the root's
    # order: p = 1.01 (nearly linear), the preset's 2, and 3.
    steps = {}
    for p in (1.01, 2.0, 3.0):
        ros = fc.run("induction-motor", integrator="rodas4", **{"controller.p": p})
        cv = fc.run("induction-motor", **{"controller.p": p})
        steps[p] = (ros.solver["steps"], cv.solver["steps"])
    assert steps[1.01][0] == pytest.approx(35112, rel=0.02) and steps[1.01][1] == pytest.approx(24739, rel=0.02)
    assert steps[2.0][0] == pytest.approx(82476, rel=0.02) and steps[2.0][1] == pytest.approx(26897, rel=0.02)
    assert steps[3.0][0] == pytest.approx(263538, rel=0.02) and steps[3.0][1] == pytest.approx(39659, rel=0.02)
    # and closer to a tight run than CVODE (1.2e-6, docs/benchmarks.md)
    tight = fc.run("induction-motor", rtol=1e-10, atol=1e-13)
    scale = np.max(np.abs(tight.x1))
    ros = fc.run("induction-motor", integrator="rodas4")
    cv = fc.run("induction-motor")
    assert np.max(np.abs(ros.x1 - tight.x1)) / scale == pytest.approx(1.6e-8, rel=0.3)
    assert np.max(np.abs(cv.x1 - tight.x1)) / scale == pytest.approx(1.2e-6, rel=0.3)


@pytest.mark.parametrize("opts, message", [
    (dict(dt=1e-4), r"^dt: the RK4 step; integrator = rodas4 chooses its own steps \(the run's integrator: rodas4\); "
                    r"use integrator = rk4, or max_step to bound the steps, or drop dt$"),
    (dict(kernels="sundials"), r"^kernels: CVODE's vector and dense-LU code; integrator = rodas4 does not use it"),
])
def test_options_rodas4_does_not_use_are_refused(opts, message):
    with pytest.raises(ValueError, match=message):
        fc.run("coulomb-mass", integrator="rodas4", **opts)


def test_the_cli_runs_rodas4_and_records_it(cli, tmp_path):
    out = tmp_path / "m.csv"
    code, _, err = cli("run", "coulomb-mass", "--integrator", "rodas4", "--t-end", "5", "-q", "-o", str(out))
    assert code == 0, err
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["solver"]["integrator"] == "rodas4" and side["options"]["integrator"] == "rodas4"
    assert side["solver"]["stats"]["jac_evals"] > 0
    code, _, err = cli("run", "induction-motor-encoder", "--integrator", "cvode", "--t-end", "1", "-q", "-o",
                       str(tmp_path / "e.csv"))
    assert code == 0, err
    assert json.loads((tmp_path / "e.json").read_text())["solver"]["integrator"] == "cvode"


@pytest.mark.parametrize("model", ["lugre", "elasto-plastic", "maxwell-slip", "gms"])
def test_rodas4_with_friction_states_against_a_tight_cvode_run(model):
    # the stiff bristle and element states (the elements' modes settled after every step, as under
    # DOP853), on the coulomb-mass loop over 20 s, against CVODE at rtol 1e-10: RODAS at the
    # preset's tolerances is closer than CVODE at the same tolerances, and within 1e-3
    kw = {"friction.model": model, "t_end": 20.0}
    tight = fc.run("coulomb-mass", integrator="cvode", rtol=1e-10, atol=1e-12, **kw)
    scale = np.max(np.abs(tight.x1))
    e_ros = np.max(np.abs(fc.run("coulomb-mass", integrator="rodas4", **kw).x1 - tight.x1)) / scale
    e_cv = np.max(np.abs(fc.run("coulomb-mass", integrator="cvode", **kw).x1 - tight.x1)) / scale
    assert e_ros < e_cv and e_ros < 1e-3


def test_a_sweep_runs_rodas4_rows_equal_to_fc_run():
    df = fc.sweep(ENC, grid={"plant.J": [0.01, 0.012]}, t_end=3.0, jobs=2)
    assert (df.status == "ok").all()
    for J, row in zip([0.01, 0.012], df.itertuples()):
        tr = fc.run(ENC, t_end=3.0, **{"plant.J": J})
        assert tr.solver["integrator"] == "rodas4"
        assert row.max_abs_error == tr.metrics["max_abs_error"]


def test_a_rodas4_failure_says_when_and_why_without_sending_a_stiff_solver_to_cvode():
    with pytest.raises(fc.SolverError, match=r"^rodas4: too much work at t = [0-9.e-]+: 3 steps \(max_steps\) did not "
                                             r"reach the next output at t = [0-9.e-]+ \(next step [0-9.e-]+\); "
                                             r"raise max_steps$"):
        fc.run("induction-motor", integrator="rodas4", max_steps=3)
