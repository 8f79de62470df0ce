"""The chapter's section 4 claims, turned into thresholds, through the frictionctl program."""

import json

import numpy as np
import pytest

import frictionctl as fc


def run(cli, tmp_path, name, *args):
    out = tmp_path / f"{name}.csv"
    code, stdout, stderr = cli("run", name, "--out", out, *args)
    assert code == 0, stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    side = json.loads((tmp_path / f"{name}.json").read_text())
    return data, side, stdout


def window(d, t0, t1):
    m = (d["t"] >= t0) & (d["t"] <= t1)
    e, u = d["e"][m], d["u"][m]
    return {
        "rms": float(np.sqrt(np.mean(e**2))),
        "max": float(np.abs(e).max()),
        # total variation of u per unit time, the chattering index of the metrics
        "chattering": float(np.abs(np.diff(u)).sum() / (t1 - t0)),
    }


def test_list_names_the_presets(cli):
    code, out, _ = cli("list")
    assert code == 0
    presets, parts = out.strip().split("\n\n")
    assert [line.split()[0] for line in presets.splitlines()] == [
        "coulomb-mass", "pendulum", "induction-motor", "maglev", "induction-motor-encoder"]
    lines = dict(line.split(": ", 1) for line in parts.splitlines())
    assert lines["plant types"].split(", ") == fc.parts()["plants"] == [
        "coulomb-mass", "pendulum", "induction-motor", "maglev", "chained"]
    assert lines["friction models"].split(", ") == ["coulomb", "dahl", "stribeck", "lugre", "stick-slip",
                                                    "elasto-plastic", "maxwell-slip", "gms"]
    assert lines["controller types"].split(", ") == ["ihosmc", "twisting", "super-twisting", "pid", "none"]
    assert lines["signal terms"].split(", ") == ["sines", "constant", "step", "ramp", "chirp", "table"]


def test_coulomb_mass_claims(cli, tmp_path):
    d, side, _ = run(cli, tmp_path, "coulomb-mass")
    before = d["t"] < 50
    # Uncontrolled, the forced stick-slip oscillation is far larger than the reference (0.3).
    assert np.ptp(d["x1"][before & (d["t"] > 20)]) > 1.0
    assert np.all(d["u"][before] == 0.0)
    # After switch-on and a catch-up of 5 s the position tracks 0.3 sin(0.5 t) ...
    assert window(d, 55, 75)["max"] < 0.005
    # ... and keeps tracking after the 20 % disturbance increase at t = 75.
    assert window(d, 75, 100)["max"] < 0.005
    assert np.all(np.abs(d["u"]) <= 10.0 + 1e-12)
    assert side["solver"]["switch_time"] == 50.0


def test_pendulum_ihosmc_smoother_than_twisting(cli, tmp_path):
    d, side, _ = run(cli, tmp_path, "pendulum")
    twist, ihosmc = window(d, 5, 15), window(d, 20, 30)  # equal 10 s windows after the transients
    # Both follow sin(t) to within 5 % of its amplitude ...
    assert twist["max"] < 0.05 and ihosmc["max"] < 0.05
    # ... but IHOSMC does it with a control input that varies a hundred times less.
    assert ihosmc["chattering"] < 0.01 * twist["chattering"]
    # The hand-over itself is clean: the cascade's observers have tracked the plant since t = 0.
    assert window(d, 15, 20)["max"] < 0.05
    assert set(np.unique(d["active"])) == {0.0, 1.0}


def test_induction_motor_tracks_eq24_under_load(cli, tmp_path):
    d, side, _ = run(cli, tmp_path, "induction-motor")
    assert side["solver"]["integrator"] == "cvode"
    assert side["parameters"]["friction"]["sigma0"] == 1e5
    assert side["parameters"]["disturbance"] == {"type": "constant", "value": 0.8}
    r = 5.6 * np.sin(0.4 * np.pi * d["t"]) * np.sin(0.02 * np.pi * d["t"])
    np.testing.assert_allclose(d["r"], r, atol=1e-12)
    w = window(d, 5, 100)
    assert w["max"] < 0.02 * 5.6  # within 2 % of the reference amplitude
    assert side["metrics"]["max_abs_error"] < 0.05 * 5.6


def test_maglev_regulated_after_switch_on(cli, tmp_path):
    d, side, _ = run(cli, tmp_path, "maglev")
    before = (d["t"] > 50) & (d["t"] < 100)
    assert np.ptp(d["x1"][before]) > 0.2  # uncontrolled: the excitation keeps it moving
    after = d["t"] > 150
    assert np.abs(d["x1"][after]).max() < 0.01 * np.ptp(d["x1"][before])  # regulated to 0
    lim = side["parameters"]["controller"]["u_max"]
    sat = np.abs(d["u"]) >= lim - 1e-12
    assert np.any(sat[(d["t"] >= 100) & (d["t"] <= 101)])  # saturates early ...
    assert not np.any(sat[d["t"] > 101])                   # ... and only early
    assert np.all(np.abs(d["u"]) <= lim + 1e-12)


def test_csv_round_trip_and_sidecar(cli, tmp_path):
    d, side, _ = run(cli, tmp_path, "coulomb-mass", "--t-end", "5")
    assert list(d.dtype.names) == side["columns"]
    assert len(d) == side["rows"] == 501
    # Re-running from the sidecar reproduces the run bit for bit.
    out2 = tmp_path / "again.csv"
    code, _, err = cli("run", "coulomb-mass", "--config", tmp_path / "coulomb-mass.json", "--out", out2)
    assert code == 0, err
    assert (tmp_path / "coulomb-mass.csv").read_text() == out2.read_text()


def test_describe_json_lists_every_parameter(cli):
    code, out, _ = cli("describe", "induction-motor", "--json")
    assert code == 0
    d = json.loads(out)
    names = {p["name"] for p in d["parameters"]["friction"]}
    assert {"sigma0", "sigma1", "sigma2", "Fc", "Fs", "vs"} <= names
    delta1 = next(p for p in d["parameters"]["controller"] if p["name"] == "delta1")
    assert delta1["value"][0] == 25.0 and delta1["range"] == "(0, inf)"


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", "nosuch"], "unknown scenario 'nosuch'; known: coulomb-mass, pendulum, induction-motor, maglev"),
        (["run", "pendulum", "--set", "controller.delta11=1"], "did you mean 'controller.delta1'"),
        (["run", "pendulum", "--set", "plantt.m=1"], "did you mean 'plant.m'"),
        (["run", "pendulum", "--set", "plant.m=heavy"], "plant.m: expected a number, got 'heavy'"),
        (["run", "pendulum", "--set", "plant.m=-1"], "plant.m = -1: must be > 0"),
        (["run", "pendulum", "--set", "plant.m=nan"], "plant.m = nan: must be finite"),
        (["run", "pendulum", "--set", "controller.delta1=1,7"], "controller.delta1[0] = 1: must be > delta2"),
        (["run", "pendulum", "--integrator", "euler"], "integrator = 'euler': must be one of auto, cvode, dop853, dopri5, rodas4, rk4"),
        (["run", "pendulum", "--rtol", "-1"], "rtol = -1: must be in [1e-14, 1)"),
        (["run", "pendulum", "--t-end", "-3"], "t_end = -3: must be > 0"),
        (["run", "pendulum", "--t-end", "0"], "t_end = 0: must be > 0"),
        (["run", "pendulum", "--atol", "0"], "atol = 0: must be > 0"),
        (["run", "coulomb-mass", "--max-steps", "0"], "max_steps = 0: must be an integer > 0"),
        (["run", "coulomb-mass", "--kernels", "blas"], "kernels = 'blas': must be one of eigen, sundials"),
    ],
)
def test_bad_input_is_one_line_with_exit_2(cli, tmp_path, args, message):
    out = tmp_path / "trace.csv"
    code, _, err = cli(*args, "--out", out)
    assert code == 2, err
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_malformed_and_unreadable_config(cli, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    code, _, err = cli("run", "pendulum", "--config", bad)
    assert code == 2 and "is not valid JSON" in err
    code, _, err = cli("run", "pendulum", "--config", tmp_path / "missing.json")
    assert code == 2 and "cannot read" in err
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"plant": {"m": "x"}}))
    code, _, err = cli("run", "pendulum", "--config", wrong)
    assert code == 2 and "plant.m: expected a number" in err


def test_unwritable_output_fails_before_running(cli, tmp_path):
    code, _, err = cli("run", "pendulum", "--out", tmp_path / "no" / "dir" / "x.csv")
    assert code == 2 and "cannot write" in err


def test_solver_failure_reports_time_and_reason_and_writes_nothing(cli, tmp_path):
    out = tmp_path / "motor.csv"
    code, _, err = cli("run", "induction-motor", "--max-steps", "5", "--out", out)
    assert code == 1
    assert "solver failed" in err and "t=" in err.replace(" = ", "=")
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["coulomb-mass", "induction-motor", "maglev"])
def test_eigen_and_sundials_kernels_give_the_same_run(name):
    # The Eigen kernels replace SUNDIALS' vector arithmetic and dense LU; the integration must be the
    # same up to rounding-driven step-size differences, i.e. within the solver's own tolerance.
    # coulomb-mass runs past its hand-over at 50 s. maglev stops at its hand-over (100 s): right
    # after it u swings between the +-3 bounds while the anti-windup rule freezes and releases the
    # integrators (a discontinuous right-hand side), where rounding alone moves x1 by up to 3e-4
    # (tighter tolerances end in CV_TOO_MUCH_WORK there; docs/scenarios.md, test_claims.py).
    t_end = {"coulomb-mass": 60.0, "induction-motor": 20.0, "maglev": 100.0}[name]
    ours = fc.run(name, t_end=t_end, integrator="cvode")
    ref = fc.run(name, t_end=t_end, integrator="cvode", kernels="sundials")
    assert ours.options["kernels"] == "eigen" and ref.options["kernels"] == "sundials"
    assert not np.array_equal(ours["x1"], ref["x1"])  # the option really switches the code
    scale = max(1.0, float(np.max(np.abs(ref["x1"]))))
    assert np.max(np.abs(ours["x1"] - ref["x1"])) < 1e-4 * scale
    assert abs(ours.solver["steps"] - ref.solver["steps"]) <= 0.1 * ref.solver["steps"]


def test_a_value_given_twice_in_one_request_is_refused(cli, tmp_path):
    # which of the two would win was an accident of the order of the changes
    with pytest.raises(ValueError, match=r"^plant.m: given twice \(in plant and as plant.m\); drop one of them$"):
        fc.run("coulomb-mass", t_end=0.5, plant={"m": 2.0}, **{"plant.m": 3.0})
    # an empty section gives nothing; different fields of one section are one request each
    assert fc.run("coulomb-mass", t_end=0.05, plant={}, **{"plant.m": 2.0}).meta["parameters"]["plant"]["m"] == 2.0
    tr = fc.run("coulomb-mass", t_end=0.5, friction={"model": "lugre"}, **{"friction.sigma0": 2e4})
    assert tr.meta["parameters"]["friction"]["sigma0"] == 2e4
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"t_end": 0.5, "plant": {"m": 2}, "plant.m": 3}))
    code, _, err = cli("run", "coulomb-mass", "--config", cfg, "-o", tmp_path / "c.csv")
    assert code == 2 and "--config: plant.m: given twice (in plant and as plant.m); drop one of them" in err, err
    assert not (tmp_path / "c.csv").exists()
