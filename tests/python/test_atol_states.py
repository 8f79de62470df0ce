"""options.atol_states: absolute tolerances of named plant states, used as given.

What is checked: the solver gets exactly the vector the option describes (the sidecar's
solver.atol_per_state), a value equal to the default changes nothing bit for bit, a looser one on
the motor's velocity saves the steps docs/integrators.md claims without moving the trace beyond
the solver's own error, the option reaches sampled runs, sweeps and sidecars, and every wrong use is
refused with one line naming the field.
"""
import json
import math

import numpy as np
import pytest

import frictionctl as fc


def amplitude_deviation(a, b, col="x1"):
    return float(np.max(np.abs(a[col] - b[col])) / np.max(np.abs(a[col])))


@pytest.fixture(scope="module")
def motor_default():
    return fc.run("induction-motor")


def test_the_solver_gets_the_named_tolerances_and_the_others_keep_theirs(motor_default):
    tr = fc.run("induction-motor", t_end=1.0, atol_states={"x2": 1e-7, "z": 1e-12})
    default = fc.run("induction-motor", t_end=1.0).solver["atol_per_state"]
    used = tr.solver["atol_per_state"]
    assert len(used) == len(default) == 10
    assert used[1] == 1e-7 and used[3] == 1e-12  # x2 and z as given (z not scaled by Fs/sigma0)
    assert used[0] == default[0] == 1e-9 and used[2] == default[2]
    assert used[4:] == default[4:]  # the controller's states
    assert default[3] == pytest.approx(1e-9 * 1.5 / 1e5)  # the friction state's default scaling
    assert tr.options["atol_states"] == {"x2": 1e-7, "z": 1e-12}
    assert "atol_states" not in motor_default.options  # recorded only when given


def test_the_default_value_given_explicitly_changes_nothing():
    a = fc.run("coulomb-mass", t_end=20.0)
    b = fc.run("coulomb-mass", t_end=20.0, atol_states={"x2": a.solver["atol"]})
    assert a.solver["steps"] == b.solver["steps"]
    np.testing.assert_array_equal(a["x1"], b["x1"])


def test_a_looser_velocity_tolerance_saves_steps_on_the_motor_within_the_solvers_error(motor_default):
    # docs/integrators.md: a fifth fewer steps, x1 within about 1e-6 of its amplitude
    loose = fc.run("induction-motor", atol_states={"x2": 1e-6})
    assert loose.solver["steps"] < 0.85 * motor_default.solver["steps"]
    dev = amplitude_deviation(loose, motor_default)
    assert dev < 3e-6
    # the scale of that deviation is the solver's own: a run at rtol / 10 is as far from the default
    tight = fc.run("induction-motor", rtol=1e-7, atol=1e-10)
    assert dev < 3.0 * amplitude_deviation(tight, motor_default)


def test_dop853_and_the_sampled_controller_take_it_too():
    base = fc.run("coulomb-mass", t_end=20.0, integrator="dop853", max_step=math.inf)
    loose = fc.run("coulomb-mass", t_end=20.0, integrator="dop853", max_step=math.inf, atol_states={"x1": 1e-3, "x2": 1e-3})
    assert loose.solver["atol_per_state"][:2] == [1e-3, 1e-3]
    assert loose.solver["steps"] < base.solver["steps"]
    sampled = fc.run("coulomb-mass", t_end=5.0, sample_time=1e-3, atol_states={"x2": 1e-7})
    assert sampled.solver["mode"] == "sampled"
    assert sampled.solver["atol_per_state"] == [sampled.solver["atol"], 1e-7]


def test_sidecar_round_trip_and_sweep(tmp_path):
    tr = fc.run("coulomb-mass", t_end=5.0, atol_states={"x2": 1e-7})
    again = fc.run(tr.loop, t_end=5.0)  # the loop of a trace keeps the run's options
    assert again.options["atol_states"] == {"x2": 1e-7}
    np.testing.assert_array_equal(again["x1"], tr["x1"])
    df = fc.sweep("coulomb-mass", grid={"plant.m": [0.9, 1.1]}, t_end=5.0, atol_states={"x2": 1e-7}, jobs=1)
    assert list(df["status"]) == ["ok", "ok"]
    single = fc.run("coulomb-mass", t_end=5.0, atol_states={"x2": 1e-7}, plant={"m": 0.9})
    assert df["max_abs_error"].iloc[0] == pytest.approx(single.metrics["max_abs_error"], rel=1e-12)


@pytest.mark.parametrize("value, message", [
    ({"v": 1e-6}, "atol_states.v: not a state of this plant; its states are x1, x2, x3, z"),
    ({"x2": -1.0}, "atol_states.x2 = -1: must be in (0, 1)"),
    ({"x2": 0.0}, "atol_states.x2 = 0: must be in (0, 1)"),
    ({"x2": float("nan")}, "atol_states.x2 = nan: must be finite and in (0, 1)"),
    ({"x2": "small"}, "atol_states.x2: expected a number, got 'small'"),
    ({"x2": 10 ** 400}, "atol_states.x2 = inf: must be finite and in (0, 1)"),
    ({"": 1e-6}, "atol_states: a state name is empty; the states are x1, x2, x3, z"),
    (1e-6, "atol_states: expected a dict of state names and tolerances"),
])
def test_wrong_values_are_refused_naming_the_field(value, message):
    with pytest.raises(ValueError) as err:
        fc.run("induction-motor", t_end=0.1, atol_states=value)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_rk4_has_no_tolerances_and_says_so():
    with pytest.raises(ValueError, match=r"^atol_states: rk4 takes fixed steps and has no tolerances \(the run's "
                                         r"integrator: rk4\); use integrator = auto, cvode, dop853, dopri5 or rodas4, or drop "
                                         r"atol_states$"):
        fc.run("pendulum", t_end=1.0, atol_states={"x2": 1e-6})


def test_cli(cli, tmp_path):
    out = tmp_path / "m.csv"
    code, _, err = cli("run", "induction-motor", "--t-end", "2", "--atol-state", "x2=1e-6", "--atol-state", "z=1e-12",
                       "-q", "-o", out)
    assert code == 0, err
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["options"]["atol_states"] == {"x2": 1e-6, "z": 1e-12}
    assert side["solver"]["atol_per_state"][1] == 1e-6 and side["solver"]["atol_per_state"][3] == 1e-12
    # the sidecar as a config reproduces the run
    again = tmp_path / "again.csv"
    code, _, err = cli("run", "induction-motor", "--config", out.with_suffix(".json"), "-q", "-o", again)
    assert code == 0, err
    assert json.loads(again.with_suffix(".json").read_text())["options"]["atol_states"] == {"x2": 1e-6, "z": 1e-12}
    assert again.read_text() == out.read_text()
    for args, line in [
        (["--atol-state", "x2"], "frictionctl: error: --atol-state expects NAME=VALUE (e.g. x2=1e-6), got 'x2'"),
        (["--atol-state", "x2=1e-6", "--atol-state", "x2=1e-7"],
         "frictionctl: error: --atol-state: state 'x2' given twice"),
        (["--atol-state", "v=1e-6"],
         "frictionctl: error: atol_states.v: not a state of this plant; its states are x1, x2, x3, z"),
        (["--atol-state", "x2=2"], "frictionctl: error: atol_states.x2 = 2: must be in (0, 1)"),
    ]:
        bad = tmp_path / "bad.csv"
        code, _, err = cli("run", "induction-motor", "--t-end", "0.1", *args, "-o", bad)
        assert code == 2 and not bad.exists() and not bad.with_suffix(".json").exists()
        assert err.strip().splitlines() == [line]


def test_a_later_source_sets_its_states_and_keeps_the_others(cli, tmp_path):
    # the loop's options (here from a trace) and the run's: merged per state
    tr = fc.run("induction-motor", t_end=0.5, atol_states={"x2": 1e-6})
    both = fc.run(tr.loop, t_end=0.5, atol_states={"z": 1e-12})
    assert both.options["atol_states"] == {"x2": 1e-6, "z": 1e-12}
    assert both.solver["atol_per_state"][1] == 1e-6 and both.solver["atol_per_state"][3] == 1e-12
    over = fc.run(tr.loop, t_end=0.5, atol_states={"x2": 1e-7})
    assert over.options["atol_states"] == {"x2": 1e-7}
    # the CLI: a --config's and the command line's
    out = tmp_path / "a.csv"
    assert cli("run", "induction-motor", "--t-end", "0.5", "--atol-state", "x2=1e-6", "-q", "-o", out)[0] == 0
    again = tmp_path / "b.csv"
    code, _, err = cli("run", "induction-motor", "--config", out.with_suffix(".json"), "--atol-state", "z=1e-12",
                       "-q", "-o", again)
    assert code == 0, err
    assert json.loads(again.with_suffix(".json").read_text())["options"]["atol_states"] == {"x2": 1e-6, "z": 1e-12}


def test_a_sweep_refuses_an_unknown_state_before_any_run(cli, tmp_path):
    out = tmp_path / "s.csv"
    code, _, err = cli("sweep", "coulomb-mass", "--grid", "plant.m=0.9,1.1", "--t-end", "1", "--atol-state", "v=1e-6",
                       "-o", out)
    assert code == 2 and not out.exists() and not out.with_suffix(".json").exists()
    assert err.strip().splitlines() == ["frictionctl: error: atol_states.v: not a state of this plant; its states are x1, x2"]
    # fc.sweep too, as it refuses every run option that no row could use
    with pytest.raises(ValueError, match=r"^atol_states.v: not a state of this plant; its states are x1, x2$"):
        fc.sweep("coulomb-mass", grid={"plant.m": [0.9, 1.1]}, t_end=1.0, atol_states={"v": 1e-6}, jobs=1)
    with pytest.raises(ValueError, match=r"^integrator = 'rk5': must be one of auto, cvode, dop853, dopri5, rodas4, rk4$"):
        fc.sweep("coulomb-mass", grid={"plant.m": [0.9, 1.1]}, t_end=1.0, integrator="rk5", jobs=1)
