"""integrator = "auto": DOPRI5 with Hairer's stiffness test, and the whole run again under CVODE
where the test fires. What is asserted: a loop that is not stiff gets DOPRI5's trace and a stiff
one CVODE's, each to the bit (the choice changes nothing else); the record says what ran, where
the test fired and what it measured, and the options keep "auto", so a rerun from a sidecar
decides again the same way; the stiffness found is real (|h lambda| beyond DOPRI5's stability
limit, where DOPRI5 asked alone refuses the loop at the same instant). docs/integrators.md,
"integrator = auto", states what is asserted here."""

import json
import math
import re
import subprocess

import numpy as np
import pytest

import frictionctl as fc


def _same(a, b):
    assert list(a) == list(b)
    for c in a:
        np.testing.assert_array_equal(a[c], b[c], err_msg=c)


@pytest.mark.parametrize("name", ["coulomb-mass", "maglev"])
def test_a_loop_that_is_not_stiff_gets_dopri5s_run_to_the_bit(name):
    auto = fc.run(name, integrator="auto", max_step=math.inf)
    dp5 = fc.run(name, integrator="dopri5", max_step=math.inf)
    _same(auto, dp5)
    assert auto.solver["integrator"] == "dopri5"
    assert auto.solver["auto"]["ran"] == "dopri5" and "stiff_at" not in auto.solver["auto"]
    assert auto.solver["auto"]["note"] == "integrator = auto: dopri5 ran to the end"
    assert auto.solver["steps"] == dp5.solver["steps"]
    assert auto.options["integrator"] == "auto"
    assert auto.metrics == dp5.metrics


def test_a_stiff_loop_gets_cvodes_run_to_the_bit_and_says_where_it_was_found_stiff():
    auto = fc.run("induction-motor", integrator="auto", t_end=20.0)
    cv = fc.run("induction-motor", integrator="cvode", t_end=20.0)
    _same(auto, cv)
    rec = auto.solver["auto"]
    assert auto.solver["integrator"] == "cvode" and rec["ran"] == "cvode"
    assert auto.solver["stats"] == cv.solver["stats"]
    # the bristles (sigma0 = 1e5) make the loop stiff from the start: the test looks first after
    # 1000 accepted steps and fires on the 15th estimate above DOPRI5's limit of 3.25
    assert 0.0 < rec["stiff_at"] < 0.1
    assert rec["h_lambda"] > 3.25
    assert 0.0 < rec["dopri5_seconds"] < auto.meta["wall_seconds"]
    # docs/integrators.md: at least 1014 DOPRI5 steps before the test can fire, 6 right-hand sides each
    assert rec["dopri5_steps"] >= 1014 and rec["dopri5_rhs_evals"] >= 6 * rec["dopri5_steps"]
    assert auto.solver["steps"] == cv.solver["steps"]  # the stiff method's alone
    assert rec["note"].startswith("integrator = auto: dopri5 found the loop stiff at t = ")
    assert rec["note"].endswith("), ran cvode from t = 0")
    # DOPRI5 asked alone refuses the loop at the instant the record names
    with pytest.raises(fc.SolverError, match="became stiff at t = (\\S+) ") as e:
        fc.run("induction-motor", integrator="dopri5", t_end=20.0)
    assert f"at t = {rec['stiff_at']:.12g} (|h lambda| = {rec['h_lambda']:.10g} > 3.25" in str(e.value)


def test_a_stiff_friction_model_on_a_loop_that_was_not_stiff():
    # coulomb-mass with LuGre's bristles: the bristles' rate sigma0 |v| / g(v) grows with the
    # speed, and DOPRI5's test fires half-way through the run (docs/integrators.md; t = 50.3)
    kw = dict(friction={"model": "lugre"}, max_step=math.inf)
    auto = fc.run("coulomb-mass", integrator="auto", **kw)
    assert auto.solver["integrator"] == "cvode"
    assert 45.0 < auto.solver["auto"]["stiff_at"] < 55.0
    _same(auto, fc.run("coulomb-mass", integrator="cvode", **kw))
    assert fc.run("coulomb-mass", integrator="auto", max_step=math.inf).solver["integrator"] == "dopri5"


def test_a_sampled_loop_runs_its_plant_under_dopri5_or_else_rodas():
    # not stiff: DOPRI5 between the samples, as integrator = dopri5
    kw = dict(sample_time=1e-3, max_step=math.inf, t_end=5.0)
    a = fc.run("coulomb-mass", integrator="auto", **kw)
    _same(a, fc.run("coulomb-mass", integrator="dopri5", **kw))
    assert a.solver["mode"] == "sampled" and a.solver["integrator"] == "dopri5"
    # stiff (the motor's bristles, read through an encoder): RODAS between the samples, to the bit
    enc = fc.run("induction-motor-encoder", integrator="auto", t_end=5.0)
    _same(enc, fc.run("induction-motor-encoder", integrator="rodas4", t_end=5.0))
    assert enc.solver["integrator"] == "rodas4" and enc.solver["auto"]["ran"] == "rodas4"
    assert enc.solver["auto"]["note"].endswith("), ran rodas4 from t = 0")
    assert 0.0 < enc.solver["auto"]["stiff_at"] < 5.0
    # the test restarts with the plant's integrator at every sample: in the first second it has not
    # fired, and the run is DOPRI5's (docs/integrators.md: the choice can depend on t_end)
    assert fc.run("induction-motor-encoder", integrator="auto", t_end=1.0).solver["integrator"] == "dopri5"


def test_kernels_are_an_option_of_auto_on_a_continuous_loop_and_recorded():
    # auto runs CVODE where a continuous loop is stiff: its kernels are not refused as unused
    a = fc.run("induction-motor", integrator="auto", kernels="sundials", t_end=2.0)
    b = fc.run("induction-motor", integrator="cvode", kernels="sundials", t_end=2.0)
    _same(a, b)
    assert a.options["kernels"] == "sundials"
    # recorded where DOPRI5 ran too: the options are the ones asked for
    d = fc.run("coulomb-mass", integrator="auto", kernels="sundials", max_step=math.inf, t_end=5.0)
    assert d.solver["integrator"] == "dopri5" and d.options["kernels"] == "sundials"
    assert d.options["integrator"] == "auto" and "dt" not in d.options
    # a sampled auto run never runs CVODE: its kernels are refused, by name
    with pytest.raises(ValueError, match=r"^kernels: CVODE's vector and dense-LU code; a sampled integrator = auto run "
                                         r"uses dopri5 or rodas4, never cvode \(the run's integrator: auto, sampled\); "
                                         r"use integrator = cvode, or drop kernels$"):
        fc.run("induction-motor-encoder", integrator="auto", kernels="sundials", t_end=1.0)
    # and it records none (its sidecar once recorded kernels = eigen, which a rerun from it refused)
    e = fc.run("induction-motor-encoder", integrator="auto", t_end=1.0)
    assert e.options["integrator"] == "auto" and "kernels" not in e.options
    assert "kernels" in fc.run("induction-motor-encoder", integrator="cvode", t_end=1.0).options


def test_a_dopri5_failure_that_is_not_stiffness_also_hands_the_run_to_cvode():
    # 1000 steps an output interval run out for DOPRI5 on the bristles just before its stiffness
    # test first looks (at the 1000th accepted step), and are enough for CVODE
    kw = dict(t_end=2.0, dt_out=0.1, max_steps=1000)
    auto = fc.run("induction-motor", integrator="auto", **kw)
    _same(auto, fc.run("induction-motor", integrator="cvode", **kw))
    rec = auto.solver["auto"]
    assert rec["ran"] == "cvode" and "stiff_at" not in rec
    # dopri5's message, less its advice to try another integrator (auto is taking it)
    assert re.fullmatch(r"dopri5: too much work at t = \S+: 1000 steps \(max_steps\) did not reach the next output "
                        r"at t = 0\.1 \(next step \S+\); raise max_steps", rec["dopri5_failure"])
    assert rec["dopri5_steps"] == 1000 and rec["dopri5_rhs_evals"] > 6000
    assert rec["note"] == f"integrator = auto: dopri5 failed ({rec['dopri5_failure']}), ran cvode from t = 0"


def test_a_failure_of_both_says_what_each_said():
    with pytest.raises(fc.SolverError, match=r"^integrator = auto \(cvode, after dopri5 failed \(dopri5: too much "
                                             r"work .*\(max_steps\).*\)\): cvode: .*"):
        fc.run("coulomb-mass", integrator="auto", max_step=math.inf, max_steps=3)


def test_a_sweep_row_says_what_ran():
    df = fc.sweep("induction-motor", grid={"plant.J": [0.01, 0.012]}, t_end=2.0, integrator="auto", jobs=1)
    assert list(df["status"]) == ["ok", "ok"]
    for note in df["note"]:
        assert note.startswith("integrator = auto: dopri5 found the loop stiff at t = ")


def test_the_command_line_prints_the_choice_and_a_rerun_from_the_sidecar_decides_alike(tmp_path):
    out = tmp_path / "m.csv"
    r = subprocess.run(["frictionctl", "run", "induction-motor", "--integrator", "auto", "--t-end", "2",
                        "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "(integrator = auto: dopri5 found the loop stiff at t = " in r.stdout
    side = json.loads((tmp_path / "m.json").read_text())
    assert side["options"]["integrator"] == "auto"
    assert side["solver"]["integrator"] == "cvode" and side["solver"]["auto"]["ran"] == "cvode"
    again = tmp_path / "again.csv"
    r = subprocess.run(["frictionctl", "run", "induction-motor", "--config", str(tmp_path / "m.json"), "-o",
                        str(again)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert again.read_text() == out.read_text()
    assert json.loads((tmp_path / "again.json").read_text())["solver"]["auto"]["ran"] == "cvode"


def test_a_sampled_auto_run_reruns_from_its_sidecar(tmp_path):
    out = tmp_path / "e.csv"
    r = subprocess.run(["frictionctl", "run", "induction-motor-encoder", "--integrator", "auto", "--t-end", "1",
                        "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    side = json.loads((tmp_path / "e.json").read_text())
    assert side["options"]["integrator"] == "auto" and "kernels" not in side["options"]
    again = tmp_path / "again.csv"
    r = subprocess.run(["frictionctl", "run", "induction-motor-encoder", "--config", str(tmp_path / "e.json"), "-o",
                        str(again)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert again.read_text() == out.read_text()


def test_a_loop_without_options_runs_the_documented_defaults_and_auto_on_request():
    # docs/loops.md, the `options` row: what a description leaves out. CVODE stays the default:
    # the one-step methods settle a GMS model's element modes after each step where CVODE locates
    # them, so auto is asked for, not assumed
    lp = fc.Loop(plant=fc.CoulombMass(), friction=fc.Coulomb(Fc=0.3, Fs=0.45, dv=1e-4), controller=fc.Cascade(2))
    d = fc.describe(lp)["run_defaults"]
    assert {k: d[k] for k in ("t_end", "integrator", "rtol", "atol", "dt", "dt_out", "sample_time", "max_step",
                              "max_steps", "kernels", "stick_slip", "saturation")} == dict(
        t_end=10.0, integrator="cvode", rtol=1e-6, atol=1e-8, dt=1e-4, dt_out=0.01, sample_time=0.0, max_step=None,
        max_steps=100000, kernels="eigen", stick_slip="band", saturation="switch")
    tr = fc.simulate(lp, integrator="auto")
    assert tr.options["integrator"] == "auto" and tr.solver["integrator"] == "dopri5"
    # with LuGre's bristles the same loop is stiff, and its run is CVODE's
    stiff = fc.Loop(plant=fc.CoulombMass(), friction=fc.LuGre(), controller=fc.Cascade(2),
                    reference=fc.Sines(amplitude=[0.3], omega=[0.5]), options={"integrator": "auto"})
    tr = fc.simulate(stiff)
    assert tr.solver["integrator"] == "cvode" and "stiff_at" in tr.solver["auto"]
    _same(tr, fc.simulate(stiff, integrator="cvode"))
