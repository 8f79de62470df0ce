"""An option the run's integrator does not use is refused when a user asks for it, never ignored,
and the record keeps only what the run used (fc.run, the CLI, --config, fc.sweep, fc.integrate)."""

import json

import numpy as np
import pytest

import frictionctl as fc


@pytest.mark.parametrize("preset,kw,msg", [
    # the pendulum preset runs RK4
    ("pendulum", dict(rtol=1e-8), r"^rtol: rk4 takes fixed steps and has no tolerances \(the run's integrator: rk4\); "
                                  r"use integrator = auto, cvode, dop853, dopri5 or rodas4, or drop rtol$"),
    ("pendulum", dict(atol=1e-10), r"^atol: rk4 takes fixed steps and has no tolerances"),
    ("pendulum", dict(max_steps=10), r"^max_steps: rk4 takes fixed steps and has no step budget"),
    ("pendulum", dict(max_step=1e-3), r"^max_step: rk4 steps by dt .*set dt for the RK4 step"),
    ("coulomb-mass", dict(integrator="rk4", rtol=1e-8), r"^rtol: rk4 takes fixed steps"),
    # the motor runs CVODE
    ("induction-motor", dict(dt=1e-3), r"^dt: the RK4 step; integrator = cvode chooses its own steps .*use integrator = rk4"),
    ("coulomb-mass", dict(integrator="dop853", kernels="sundials"),
     r"^kernels: CVODE's vector and dense-LU code; integrator = dop853 does not use it .*use integrator = cvode"),
    ("coulomb-mass", dict(integrator="dopri5", dt=1e-4), r"^dt: the RK4 step; integrator = dopri5"),
    ("pendulum", dict(kernels="sundials"), r"^kernels: CVODE's vector and dense-LU code; integrator = rk4 does not use it"),
    # a value out of range is named first, as before
    ("pendulum", dict(kernels="blas"), r"^kernels = 'blas': must be one of eigen, sundials$"),
])
def test_an_option_the_integrator_does_not_use_is_refused(preset, kw, msg):
    with pytest.raises(ValueError, match=msg):
        fc.run(preset, t_end=0.1, **kw)


def test_the_same_options_are_used_with_an_integrator_that_uses_them():
    tr = fc.run("coulomb-mass", t_end=2.0, rtol=1e-8, atol=1e-10, max_step=1e-3)
    o = tr.options
    assert (o["integrator"], o["rtol"], o["atol"], o["max_step"]) == ("cvode", 1e-8, 1e-10, 1e-3)
    assert "dt" not in o                       # CVODE took its own steps: no RK4 step recorded
    assert tr.meta["solver"]["rtol"] == 1e-8   # and the solver got them
    rk = fc.run("coulomb-mass", t_end=2.0, integrator="rk4", dt=5e-4)
    assert rk.options["dt"] == 5e-4 and rk.meta["solver"]["dt"] == 5e-4
    for unused in ("rtol", "atol", "max_step", "max_steps", "kernels"):
        assert unused not in rk.options, unused
    d5 = fc.run("coulomb-mass", t_end=1.0, integrator="dopri5")
    assert "kernels" not in d5.options and "dt" not in d5.options and d5.options["rtol"] == 1e-6


def test_a_loops_own_defaults_for_other_integrators_are_not_refused():
    # a preset's description keeps the options of the other integrators for a run that switches to
    # them; they are its defaults, not a request, so they are not refused
    d = fc.Loop.preset("pendulum").description
    assert d["options"]["integrator"] == "rk4" and "rtol" in d["options"]
    assert fc.run(d, t_end=0.1).options["integrator"] == "rk4"
    cm = fc.Loop.preset("coulomb-mass").description
    assert cm["options"]["integrator"] == "cvode" and cm["options"]["dt"] == 1e-3
    assert fc.run(cm, t_end=0.5, integrator="rk4").options["dt"] == 1e-3   # the loop's RK4 step, used
    assert fc.run(cm, t_end=0.5).options["rtol"] == cm["options"]["rtol"]
    # per-state tolerances among a loop's defaults are not refused either when the run is RK4
    cm["options"]["atol_states"] = {"x2": 1e-7}
    tr = fc.run(cm, t_end=0.5, integrator="rk4")
    assert "atol_states" not in tr.options and "rtol" not in tr.options
    assert fc.run(cm, t_end=0.5).options["atol_states"] == {"x2": 1e-7}


def test_cli_refuses_in_one_line_and_writes_nothing(cli, tmp_path):
    out = tmp_path / "p.csv"
    code, _, err = cli("run", "pendulum", "--rtol", "1e-8", "-o", out)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "rtol: rk4 takes fixed steps" in lines[0], err
    assert not out.exists() and not out.with_suffix(".json").exists()
    code, _, err = cli("run", "coulomb-mass", "--dt", "1e-4", "-o", out)
    assert code == 2 and err.strip().startswith("frictionctl: error: dt: the RK4 step; integrator = cvode chooses its own "
                                                "steps"), err
    assert not out.exists()
    code, _, err = cli("run", "coulomb-mass", "--integrator", "rk4", "--dt", "1e-4", "--t-end", "2", "-o", out, "-q")
    assert code == 0, err
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["options"]["dt"] == 1e-4 and side["solver"]["dt"] == 1e-4


def test_a_sidecar_replays_its_run_also_from_an_earlier_version(cli, tmp_path):
    out = tmp_path / "p.csv"
    cli("run", "pendulum", "--t-end", "0.5", "-o", out, "-q", check=True)
    side = json.loads(out.with_suffix(".json").read_text())
    assert "rtol" not in side["options"]
    again = tmp_path / "again.csv"
    cli("run", "pendulum", "--config", out.with_suffix(".json"), "-o", again, "-q", check=True)
    assert np.array_equal(fc.read_trace(str(again))["x1"], fc.read_trace(str(out))["x1"])
    # an earlier version recorded every option; the ones RK4 did not use are dropped on replay
    side["options"].update(rtol=1e-6, atol=1e-8, max_step=0.001, max_steps=100000, kernels="eigen")
    old = tmp_path / "old.json"
    old.write_text(json.dumps(side))
    third = tmp_path / "third.csv"
    cli("run", "pendulum", "--config", old, "-o", third, "-q", check=True)
    assert np.array_equal(fc.read_trace(str(third))["x1"], fc.read_trace(str(out))["x1"])
    # a flat config is a request: an option its integrator does not use is refused there too
    flat = tmp_path / "flat.json"
    flat.write_text(json.dumps({"integrator": "rk4", "rtol": 1e-9}))
    code, _, err = cli("run", "pendulum", "--config", flat, "-o", third)
    assert code == 2 and "rtol: rk4 takes fixed steps" in err


def test_a_sweep_refuses_before_any_row_runs():
    with pytest.raises(ValueError, match=r"rtol: rk4 takes fixed steps"):
        fc.sweep("pendulum", grid={"plant.m": [1.0, 2.0]}, t_end=0.1, rtol=1e-8, jobs=1)


@pytest.mark.parametrize("kw,msg", [
    # the pendulum preset runs RK4: its rows would all be the same run
    (dict(grid={"options.rtol": [1e-6, 1e-7]}),
     r"^grid options.rtol: varies rtol, which this sweep's runs do not use: rk4 takes fixed steps and has no "
     r"tolerances \(the run's integrator: rk4\); use integrator = auto, cvode, dop853, dopri5 or rodas4, or drop options.rtol$"),
    (dict(draws={"options.max_steps": "rel:0.1"}), r"^draw options.max_steps: varies max_steps, .*no step budget"),
    (dict(grid={"options.dt": [1e-4, 2e-4]}, integrator="cvode"),
     r"^grid options.dt: varies dt, .*integrator = cvode chooses its own steps"),
    (dict(grid={"options.rtol": [1e-6, 1e-7]}, integrator="cvode", rtol=1e-8),
     r"^grid options.rtol: the run option rtol = 1e-08 is set for the whole sweep and overrides the value of every "
     r"row; drop one of them$"),
    (dict(grid={"options.t_end": [0.2, 0.3]}, t_end=0.2), r"^grid options.t_end: the run option t_end = 0.2 is set"),
])
def test_a_sweep_refuses_to_vary_a_run_option_its_rows_would_not_use(kw, msg):
    with pytest.raises(ValueError, match=msg):
        fc.sweep("pendulum", jobs=1, **kw)


def test_a_varied_run_option_the_rows_use_varies_them(cli, tmp_path):
    df = fc.sweep("pendulum", grid={"options.rtol": [1e-4, 1e-7]}, integrator="dopri5", t_end=0.05, jobs=1)
    assert list(df["status"]) == ["ok", "ok"]
    assert df["steps"][1] > df["steps"][0]  # tighter tolerance, more steps: the value reached the run
    one = fc.run("pendulum", integrator="dopri5", t_end=0.05, rtol=1e-7)
    assert df["max_abs_error"][1] == one.metrics["max_abs_error"]
    out = tmp_path / "s.csv"
    code, _, err = cli("sweep", "pendulum", "--grid", "options.rtol=1e-6,1e-7", "-o", out)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "grid options.rtol: varies rtol, which this sweep's runs do not use" in err, err
    assert not out.exists() and not out.with_suffix(".json").exists()
    code, _, err = cli("sweep", "pendulum", "--integrator", "dopri5", "--t-end", "0.05", "--grid",
                       "options.rtol=1e-4,1e-7", "-q", "-o", out)
    assert code == 0, err


# ---- fc.integrate ---------------------------------------------------------------------------------

T = np.linspace(0.0, 2.0, 21)


@pytest.mark.parametrize("method,kw,msg", [
    ("rk4", dict(rtol=1e-8), r"^rtol applies to method = 'cvode', 'dop853', 'dopri5' or 'rodas4' .*only, not method = 'rk4'"),
    ("rk4", dict(atol=1e-8), r"^atol applies to"),
    ("rk4", dict(max_steps=10), r"^max_steps applies to"),
    ("rk4", dict(init_step=1e-3), r"^init_step applies to"),
    ("dop853", dict(lmm="adams"), r"^lmm applies to method = 'cvode' only, not method = 'dop853'"),
    ("dopri5", dict(jacobian="dq"), r"^jacobian applies to method = 'cvode' or 'rodas4' only"),
    ("dop853", dict(kernels="sundials"), r"^kernels applies to method = 'cvode' only"),
    ("rk4", dict(jac_eval_frequency=5), r"^jac_eval_frequency applies to method = 'cvode' only"),
    ("cvode", dict(init_step=0.0), r"^init_step = 0: must be a finite number > 0 \(None: the solver estimates it\)"),
    ("cvode", dict(max_step=0.0), r"^max_step = 0: must be a number > 0 \(None or inf: unbounded\)"),
    ("rk4", dict(max_step=-1.0), r"^max_step = -1: must be a number > 0 \(None or inf: one RK4 step per output"),
    ("dopri5", dict(max_step=float("nan")), r"^max_step = nan: must be a number > 0 \(None or inf: unbounded\)"),
    ("dopri5", dict(max_steps=0), r"^max_steps = 0: must be >= 1"),
])
def test_integrate_refuses_what_its_method_does_not_use(method, kw, msg):
    with pytest.raises(ValueError, match=msg):
        fc.integrate(fc.Pendulum(), None, T, method=method, **kw)


def test_integrate_records_what_it_used():
    p = fc.Pendulum()
    cv = fc.integrate(p, None, T).stats["settings"]
    assert cv == dict(method="cvode", rtol=1e-6, atol=1e-9, max_steps=100000, init_step=None, max_step=None,
                      lmm="bdf", jacobian="auto", kernels="eigen", jac_eval_frequency=10)
    rk = fc.integrate(p, None, T, method="rk4", max_step=1e-3).stats["settings"]
    assert rk == dict(method="rk4", max_step=1e-3)
    d8 = fc.integrate(p, None, T, method="dop853", atol=[1e-9, 1e-10]).stats["settings"]
    assert d8["atol"] == [1e-9, 1e-10] and d8["init_step"] is None and "lmm" not in d8


@pytest.mark.parametrize("method", ["cvode", "dop853", "dopri5"])
def test_integrate_uses_a_given_first_step(method):
    p = fc.Pendulum()
    base = fc.integrate(p, [0.5, 0.0], T, u=1.0, method=method, rtol=1e-9, atol=1e-11)
    given = fc.integrate(p, [0.5, 0.0], T, u=1.0, method=method, rtol=1e-9, atol=1e-11, init_step=1e-7)
    assert given.stats["settings"]["init_step"] == 1e-7
    # the run differs (another first step), and agrees to the tolerance
    assert given.stats["rhs_evals"] != base.stats["rhs_evals"]
    assert np.max(np.abs(given.y - base.y)) < 1e-7


# ---- options changed through a run's parameter overrides ------------------------------------------
# fc.run's **{"options.K": v} or options={...}, the CLI's --set options.K=v: asked for as a run
# option is, so refused alike; the loop's own options (its description) are defaults and are not.

@pytest.mark.parametrize("kw,msg", [
    ({"options.rtol": 1e-7}, r"^options.rtol: rk4 takes fixed steps and has no tolerances \(the run's integrator: rk4\); "
                             r"use integrator = auto, cvode, dop853, dopri5 or rodas4, or drop options.rtol$"),
    ({"options": {"max_step": 0.1}}, r"^options.max_step: rk4 steps by dt"),
    ({"options.max_steps": 7}, r"^options.max_steps: rk4 takes fixed steps and has no step budget"),
    ({"options.rtol": 1e-7, "integrator": "cvode", "rtol": 1e-8},
     r"^options.rtol: the run option rtol = 1e-08 is given too and would win; drop one of them$"),
    ({"options": {"t_end": 0.1}, "t_end": 0.2}, r"^options.t_end: the run option t_end = 0.2 is given too"),
])
def test_an_option_override_is_a_request(kw, msg):
    with pytest.raises(ValueError, match=msg):
        fc.run("pendulum", **{"t_end": 0.05, **kw})


def test_an_option_override_the_integrator_uses_is_used():
    tr = fc.run("coulomb-mass", t_end=0.5, **{"options.rtol": 1e-7})
    assert tr.options["rtol"] == 1e-7
    assert np.array_equal(tr["x1"], fc.run("coulomb-mass", t_end=0.5, rtol=1e-7)["x1"])
    # a loop whose own options name another integrator's settings is a loop's defaults: not refused
    lp = fc.Loop.preset("coulomb-mass").set("options.integrator", "rk4").set("options.rtol", 1e-7)
    assert "rtol" not in fc.simulate(lp, t_end=0.1).options


def test_cli_option_overrides_and_repeated_values_are_refused(cli, tmp_path):
    out = tmp_path / "p.csv"
    for args, msg in [(["pendulum", "--set", "options.rtol=1e-7"], "options.rtol: rk4 takes fixed steps"),
                      (["coulomb-mass", "--set", "options.dt=1e-4"], "options.dt: the RK4 step; integrator = cvode"),
                      (["coulomb-mass", "--set", "options.rtol=1e-7", "--rtol", "1e-8"],
                       "options.rtol: the run option rtol = 1e-08 is given too and would win"),
                      (["coulomb-mass", "--set", "plant.m=2", "--set", "plant.m=3"],
                       "--set plant.m: given twice (2 and 3); drop one of them")]:
        code, _, err = cli("run", *args, "--t-end", "0.5", "-o", out)
        assert code == 2 and len(err.strip().splitlines()) == 1 and msg in err, (args, err)
        assert not out.exists() and not out.with_suffix(".json").exists()
    code, _, err = cli("sweep", "pendulum", "--set", "options.rtol=1e-7", "--t-end", "0.05", "-o", out)
    assert code == 2 and "options.rtol: rk4 takes fixed steps" in err, err
    cli("run", "coulomb-mass", "--set", "options.rtol=1e-7", "--t-end", "0.5", "-q", "-o", out, check=True)
    assert json.loads(out.with_suffix(".json").read_text())["options"]["rtol"] == 1e-7


def test_a_config_giving_an_option_twice_is_refused(cli, tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"t_end": 0.5, "options": {"t_end": 0.3}}))
    code, _, err = cli("run", "coulomb-mass", "--config", cfg, "-o", tmp_path / "c.csv")
    assert code == 2 and 'frictionctl: error: --config: t_end given twice, at the top level and in "options"' in err, err


def test_a_sweep_refuses_a_varied_window_end_its_window_sets(cli, tmp_path):
    with pytest.raises(ValueError, match=r"^grid options.window.0: the run option window.0 = 0.1 is set for the whole "
                                         r"sweep and overrides the value of every row; drop one of them$"):
        fc.sweep("coulomb-mass", t_end=0.5, window=(0.1, 0.4), grid={"options.window.0": [0.1, 0.2]}, jobs=1)
    # the other end left to the rows: they differ
    df = fc.sweep("coulomb-mass", t_end=0.5, window=(None, 0.4), grid={"options.window.0": [0.1, 0.2]}, jobs=1)
    assert list(df["window_t0"]) == [0.1, 0.2] and df["iae"][0] != df["iae"][1]
    code, _, err = cli("sweep", "coulomb-mass", "--t-end", "0.5", "--window", "0.1:0.4", "--grid",
                       "options.window.0=0.1,0.2", "-o", tmp_path / "w.csv")
    assert code == 2 and "grid options.window.0: the run option window.0 = 0.1" in err, err


def test_a_sweep_varies_an_integer_option_on_a_grid_of_floats():
    # grid values are floats; an integral one is the integer (max_steps = 10 ends the short budget's rows)
    df = fc.sweep("coulomb-mass", t_end=0.5, grid={"options.max_steps": [10, 100000]}, jobs=1)
    assert list(df["status"]) == ["solver failed", "ok"], list(df["error"])
    assert "max_steps = 10" in df["error"][0]
    with pytest.raises(ValueError, match=r"max_steps: expected an integer, got 10.5"):
        fc.run("coulomb-mass", t_end=0.5, **{"options.max_steps": 10.5})


def test_per_state_tolerances_merge_state_by_state_and_an_empty_map_asks_nothing():
    tr = fc.run("coulomb-mass", t_end=0.05, atol_states={"x2": 1e-8}, options={"atol_states": {"x1": 1e-7}})
    assert tr.options["atol_states"] == {"x1": 1e-7, "x2": 1e-8}
    with pytest.raises(ValueError, match=r"^options.atol_states.x2: the run option atol_states.x2 = 1e-08 is given too"):
        fc.run("coulomb-mass", t_end=0.05, atol_states={"x2": 1e-8}, options={"atol_states": {"x2": 1e-7}})
    assert fc.run("pendulum", t_end=0.01, atol_states={}).options["integrator"] == "rk4"
