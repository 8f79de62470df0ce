"""Friction identification (issue 18): fc.identify, fc.experiments and frictionctl identify.

The truths are the library's default parameters; the data are simulated by the compiled loop
(CVODE, or RK4 for the bare-sign laws) and read through seeded sensor noise, so the fit never sees
the integrator it uses itself (the pre-sliding fit integrates with the models' own `response`).
"""

import json
import math
import os
import re
import shlex
import warnings
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from scipy import optimize, stats

matplotlib.use("Agg")

import frictionctl as fc  # noqa: E402
from frictionctl import identify_cli  # noqa: E402
from frictionctl.identify import IdentificationError, UnidentifiableError  # noqa: E402

DOC = Path(__file__).resolve().parents[2] / "docs" / "friction.md"


def inside(fit, truth):
    """Parameters whose 95 % interval contains the true value."""
    return [k for k, (lo, hi) in fit.intervals.items() if lo <= truth[k] <= hi]


# ---- recovery ------------------------------------------------------------------------------

@pytest.mark.parametrize("truth", [fc.LuGre(), fc.Stribeck(), fc.Coulomb(dv=1e-5), fc.Dahl()], ids=lambda m: m.name)
def test_steady_curve_recovers_the_true_parameters(truth):
    ex = fc.experiments.velocity_steps(truth, noise={"F": 0.02}, seed=0)
    assert ex.meta["dropped"] == [] and len(ex) == 16
    fit = fc.identify(ex, truth.name, "steady")
    assert set(inside(fit, truth.params)) == set(fit.estimates), fit.table()
    # what steady data cannot show is named, not returned
    absent = {"lugre": {"sigma0", "sigma1", "vd"}, "stribeck": set(), "coulomb": {"Fs", "dv"}, "dahl": {"sigma0", "delta"}}
    assert set(fit.undetermined) == absent[truth.name]
    assert not set(fit.undetermined) & set(json.loads(fit.to_json())["friction"])
    # the residuals are the noise of a plateau mean (100 samples): 0.002 within 30 %
    assert 0.0014 < fit.residual_rms < 0.0026


def test_steady_fit_agrees_with_an_independent_curve_fit():
    """The same Stribeck data through scipy's curve_fit (Levenberg-Marquardt, no bounds) of the closed
    formula of eq. (3), written here in numpy: same optimum, same standard errors."""
    truth = fc.Stribeck()
    ex = fc.experiments.velocity_steps(truth, velocities=np.r_[np.geomspace(1e-4, 0.1, 12), -np.geomspace(1e-4, 0.1, 12)],
                                       hold=1.0, noise={"F": 0.05}, seed=4)
    fit = fc.identify(ex, "stribeck", "steady")

    def stribeck(v, Fc, Fs, vs, ds, Fv):
        return (Fc + (Fs - Fc) * np.exp(-(np.abs(v) / vs) ** ds)) * np.sign(v) + Fv * v

    p, pcov = optimize.curve_fit(stribeck, ex["v"], ex["F"], p0=[0.8, 1.2, 2e-3, 1.5, 0.2], maxfev=20000)
    names = ["Fc", "Fs", "vs", "ds", "Fv"]
    for k, pk, sk in zip(names, p, np.sqrt(np.diag(pcov))):
        assert fit.estimates[k] == pytest.approx(pk, rel=1e-5, abs=1e-9), k
        assert fit.stderr[k] == pytest.approx(sk, rel=1e-3), k


def test_breakaway_record_determines_all_lugre_parameters():
    truth = fc.LuGre()
    ex = fc.experiments.force_ramp(truth, duration=5.0, rate=2000.0, noise={"F": 0.02}, seed=0)
    fit = fc.identify(ex, "lugre", "breakaway")
    assert set(fit.estimates) == {"sigma0", "sigma1", "sigma2", "Fc", "Fs", "vs"}
    assert fit.held == {"vd": math.inf} and fit.undetermined == []  # inf: sigma1 constant, the default
    assert fit.section["vd"] is None and json.loads(fit.to_json())["friction"]["vd"] is None  # JSON's null
    assert set(inside(fit, truth.params)) == set(fit.estimates), fit.table()


def test_dahl_from_presliding():
    truth = fc.Dahl()
    ex = fc.experiments.presliding(truth, amplitude=0.8, duration=1.0, rate=5000.0, noise={"F": 0.005}, seed=0)
    fit = fc.identify(ex, "dahl", "presliding")
    assert set(fit.estimates) == {"sigma0", "Fc", "delta"}
    assert set(inside(fit, truth.params)) == set(fit.estimates), fit.table()


# ---- interval coverage over seeds -----------------------------------------------------------

def check_coverage(z, covered, n):
    """About 95 % of the intervals contain the truth: a two-sided binomial test at 0.1 % per
    parameter, and the standardised errors have unit spread (intervals neither too narrow nor too wide)."""
    lo, hi = stats.binom.ppf(0.0005, n, 0.95), stats.binom.isf(0.0005, n, 0.95)
    for k in covered:
        assert lo <= covered[k] <= hi, (k, covered[k], n, lo, hi)
        assert 0.8 < np.std(z[k]) < 1.25, (k, np.std(z[k]))


def test_steady_interval_coverage_over_seeds():
    truth = fc.Stribeck()
    base = fc.experiments.velocity_steps(truth, velocities=np.r_[np.geomspace(1e-4, 0.1, 12), -np.geomspace(1e-4, 0.1, 12)],
                                         hold=1.0)
    n = 200
    covered = dict.fromkeys(truth.params, 0)
    z = {k: [] for k in truth.params}
    for seed in range(n):
        fit = fc.identify(base.remeasure(noise={"F": 0.05}, seed=seed), "stribeck", "steady")
        for k in covered:
            covered[k] += int(fit.intervals[k][0] <= truth.params[k] <= fit.intervals[k][1])
            z[k].append((fit.estimates[k] - truth.params[k]) / fit.stderr[k])
    check_coverage(z, covered, n)


def test_presliding_interval_coverage_over_seeds():
    truth = fc.LuGre()
    base = fc.experiments.presliding(truth, duration=1.0, rate=2000.0)
    static = {k: truth.params[k] for k in ("Fc", "Fs", "vs", "sigma2")}
    n = 100
    covered = {"sigma0": 0, "sigma1": 0}
    z = {k: [] for k in covered}
    for seed in range(n):
        fit = fc.identify(base.remeasure(noise={"F": 0.02}, seed=seed), "lugre", "presliding", fixed=static)
        for k in covered:
            covered[k] += int(fit.intervals[k][0] <= truth.params[k] <= fit.intervals[k][1])
            z[k].append((fit.estimates[k] - truth.params[k]) / fit.stderr[k])
    check_coverage(z, covered, n)


# ---- parameters the data cannot determine ----------------------------------------------------

def test_fast_steady_data_cannot_show_the_stribeck_drop():
    """Above 20 vs the curve is flat: the shape of the drop (where and how sharp) is not in the data.
    The fit names what it cannot determine; Fc and the viscous term it determines."""
    truth = fc.Stribeck()
    ex = fc.experiments.velocity_steps(truth, velocities=np.r_[np.geomspace(0.02, 0.1, 8), -np.geomspace(0.02, 0.1, 8)],
                                       noise={"F": 0.02}, seed=0)
    with pytest.raises(UnidentifiableError) as e:
        fc.identify(ex, "stribeck", "steady")
    assert e.value.names and set(e.value.names) <= {"Fs", "vs", "ds"}
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(", ".join(e.value.names) + ": not determined by these data")
    assert "several velocities across the Stribeck drop" in msg
    # held at known values, the rest is determined
    fit = fc.identify(ex, "stribeck", "steady", fixed={"Fs": 1.5, "vs": 1e-3, "ds": 2.0})
    assert set(fit.estimates) == {"Fc", "Fv"} and set(inside(fit, truth.params)) == {"Fc", "Fv"}


def test_parameters_outside_the_experiments_equation_are_refused_by_name():
    ex = fc.experiments.velocity_steps(fc.LuGre(), velocities=[1e-3, 1e-2, 1e-1, -1e-3, -1e-2, -1e-1] * 2, hold=1.0,
                                       noise={"F": 0.01})
    with pytest.raises(UnidentifiableError) as e:
        fc.identify(ex, "lugre", "steady", params=["Fc", "sigma0", "sigma1"])
    assert e.value.names == ["sigma0", "sigma1"]
    assert str(e.value).startswith("sigma0, sigma1: not in the steady friction curve of 'lugre'")


def test_dahl_steady_fit_names_what_is_missing():
    ex = fc.experiments.velocity_steps(fc.Dahl(), noise={"F": 0.02}, seed=2)
    fit = fc.identify(ex, "dahl", "steady")
    assert fit.undetermined == ["sigma0", "delta"]
    assert list(fit.params) == ["Fc"] and fit.section == {"model": "dahl", "Fc": fit.params["Fc"]}
    with pytest.raises(UnidentifiableError) as e:
        fit.friction()
    assert e.value.names == ["sigma0", "delta"] and "fit.friction(sigma0=..., delta=...)" in str(e.value)
    m = fit.friction(sigma0=1e5, delta=1.0)
    assert isinstance(m, fc.Dahl) and m.Fc == fit.params["Fc"]


def test_presliding_cannot_show_the_sliding_levels():
    truth = fc.LuGre()
    ex = fc.experiments.presliding(truth, duration=0.5, rate=2000.0, noise={"F": 0.01}, seed=0)
    with pytest.raises(UnidentifiableError) as e:
        fc.identify(ex, "lugre", "presliding")
    assert e.value.names and set(e.value.names) <= {"Fc", "Fs", "vs", "sigma2"}


# ---- bad data: one line each -----------------------------------------------------------------

def write(path, header, rows):
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    return str(path)


def steady_rows(n=20):
    v = np.r_[np.geomspace(1e-4, 0.1, n // 2), -np.geomspace(1e-4, 0.1, n // 2)]
    F = fc.Stribeck().steady_force(v)
    return [f"{float(a)!r},{float(b)!r}" for a, b in zip(v, F)]


def series_rows(n=50, start_at_rest=True):
    t = np.linspace(0, 1, n)
    v = 1e-3 * (t if start_at_rest else 1 + t)
    _, F = fc.LuGre().response(t, v)
    return [f"{float(a)!r},{float(b)!r},{float(c)!r}" for a, b, c in zip(t, v, F)]


def bad_cases(tmp):
    rows = steady_rows()
    srows = series_rows()
    unsorted = list(srows)
    unsorted[5], unsorted[6] = unsorted[6], unsorted[5]
    nan = list(rows)
    nan[2] = nan[2].split(",")[0] + ","
    zero = list(rows)
    zero[3] = "0," + zero[3].split(",")[1]
    return {
        "missing column": (write(tmp / "a.csv", "v", [r.split(",")[0] for r in rows]), "stribeck", "steady",
                           r"a\.csv: no column 'F' \(the steady experiment needs v and F.*columns: v$"),
        "NaN rows": (write(tmp / "b.csv", "v,F", nan), "stribeck", "steady",
                     r"b\.csv: 1 row\(s\) with NaN or missing values \(first: line 4, column 'F'\); remove or fill them"),
        "unsorted time": (write(tmp / "c.csv", "t,v,F", unsorted), "lugre", "breakaway",
                          r"c\.csv: column 't' is not strictly increasing at line 8 \(t = 0\.102040816 after 0\.12244898\)"),
        "too few points": (write(tmp / "d.csv", "v,F", rows[:6]), "stribeck", "steady",
                           r"d\.csv: too few points: 6 row\(s\); fitting 5 parameter\(s\) \(Fc, Fs, vs, ds, Fv\) needs "
                           r"at least 10"),
        "no sign change": (write(tmp / "e.csv", "t,v,F", series_rows(start_at_rest=False)), "lugre", "breakaway",
                           r"Fs: the velocity never changes sign in .*e\.csv \(column 'v' is > 0 in every row\)"),
        "rest in a steady curve": (write(tmp / "f.csv", "v,F", zero), "stribeck", "steady",
                                   r"f\.csv: v = 0 at line 5 \(1 row\(s\)\): the steady friction curve is for sliding"),
        "not a number": (write(tmp / "g.csv", "v,F", rows[:3] + ["0.5,abc"] + rows[4:]), "stribeck", "steady",
                         r"g\.csv line 5, column 'F': 'abc' is not a number"),
        "ragged row": (write(tmp / "h.csv", "v,F", rows[:3] + ["0.5,1,2"] + rows[4:]), "stribeck", "steady",
                       r"h\.csv line 5: 3 fields, the header has 2"),
    }


@pytest.mark.parametrize("case", ["missing column", "NaN rows", "unsorted time", "too few points", "no sign change",
                                  "rest in a steady curve", "not a number", "ragged row"])
def test_bad_data_gets_one_line(tmp_path, capsys, case):
    path, model, exp, pattern = bad_cases(tmp_path)[case]
    with pytest.raises(IdentificationError) as e:
        fc.identify(path, model, exp)
    assert "\n" not in str(e.value) and re.search(pattern, str(e.value)), str(e.value)
    out = tmp_path / "fit.json"
    assert identify_cli.main([path, "--model", model, "--experiment", exp, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("frictionctl: error: identify: ") and re.search(pattern, err), err
    assert not out.exists()


def test_arguments_are_checked_by_name_and_range(tmp_path, capsys):
    path = write(tmp_path / "s.csv", "v,F", steady_rows())
    cases = [
        (["--fix", "Fc=-1"], "fixed.Fc = -1: outside the allowed range [0, inf)"),
        (["--fix", "Fcc=1"], "fixed.Fcc: model 'stribeck' has no parameter 'Fcc' (did you mean 'Fc'?); parameters: Fc, Fs, vs, ds, Fv"),
        (["--fix", "Fc=abc"], "--fix Fc: 'abc' is not a number"),
        (["--params", "Fc,sigma0"], "params: model 'stribeck' has no parameter 'sigma0'"),
        (["--column", "speed=v"], "columns.speed: not a data role; roles: t, x, v, F, u"),
        (["--experiment", "steady", "--column", "F=force"], "no column 'force'"),
        (["--model", "lugr"], "argument --model/-m: invalid choice: 'lugr'"),
        (["--experiment", "trajectory"], "experiment 'trajectory' needs plant="),
        (["--plant", "pendulum", "--experiment", "trajectory"], "plant: 'pendulum' has its friction in its own equations"),
        (["--set", "plant.m=2"], "--set: plant parameters need --plant"),
    ]
    for extra, expect in cases:
        args = [path, "--model", "stribeck"] + extra if "--model" not in extra else [path] + extra
        assert identify_cli.main(args) == 2, extra
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and expect in err, (extra, err)
    with pytest.raises(IdentificationError, match=r"model: unknown friction model 'lugr' \(did you mean 'lugre'\?\)"):
        fc.identify(path, "lugr")
    with pytest.raises(IdentificationError, match="experiment 'presliding': model 'stribeck' has no internal state"):
        fc.identify(path, "stribeck", "presliding")


# ---- the command line ------------------------------------------------------------------------

def test_cli_writes_the_fit_only_when_everything_succeeded(tmp_path, capsys):
    ex = fc.experiments.velocity_steps(fc.Stribeck(), noise={"F": 0.02}, seed=5)
    data = ex.to_csv(tmp_path / "curve.csv")
    assert Path(data).with_suffix(".json").exists()  # the experiment's sidecar
    out, rep, fig = tmp_path / "fit.json", tmp_path / "report.json", tmp_path / "fit.png"
    assert identify_cli.main([data, "--model", "stribeck", "-o", str(out), "--report", str(rep), "--plot", str(fig)]) == 0
    stdout = capsys.readouterr().out
    assert "stribeck from steady data" in stdout and f"wrote {out}" in stdout
    cfg = json.loads(out.read_text())
    assert set(cfg) == {"summary", "friction"} and cfg["friction"]["model"] == "stribeck"
    assert set(cfg["friction"]) == {"model", "Fc", "Fs", "vs", "ds", "Fv"}
    report = json.loads(rep.read_text())
    assert set(report["intervals"]) == {"Fc", "Fs", "vs", "ds", "Fv"} and report["condition"] > 1
    assert fig.stat().st_size > 10000
    # the same fit from Python
    fit = fc.identify(data, "stribeck", "steady")
    assert cfg["friction"] == fit.section
    # a failure after the fit (a figure format matplotlib does not know) leaves the old files alone
    before = out.read_text()
    assert identify_cli.main([data, "--model", "stribeck", "-o", str(out), "--plot", str(tmp_path / "f.xyz")]) == 2
    assert "cannot write the output" in capsys.readouterr().err
    assert out.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curve.csv", "curve.json", "fit.json", "fit.png", "report.json"]
    # bad data: nothing written either
    bad = write(tmp_path / "bad.csv", "v,F", ["1,1"] * 3)
    assert identify_cli.main([bad, "--model", "stribeck", "-o", str(out)]) == 2
    assert out.read_text() == before
    assert identify_cli.main(["--help"]) == 0 and "frictionctl identify" in capsys.readouterr().out


def test_cli_fixes_parameters_from_an_earlier_fit(tmp_path, capsys):
    truth = fc.LuGre()
    steady = tmp_path / "steady.json"
    fc.identify(fc.experiments.velocity_steps(truth, noise={"F": 0.02}, seed=1), "lugre", "steady").to_json(steady)
    pre = fc.experiments.presliding(truth, duration=0.5, rate=4000.0, noise={"F": 0.01}, seed=1).to_csv(tmp_path / "p.csv")
    out = tmp_path / "fit.json"
    assert identify_cli.main([pre, "-m", "lugre", "-e", "presliding", "--fixed-from", str(steady), "-o", str(out), "-q"]) == 0
    assert capsys.readouterr().out == ""
    fr = json.loads(out.read_text())["friction"]
    assert set(fr) == {"model", "sigma0", "sigma1", "sigma2", "Fc", "Fs", "vs", "vd"}
    assert fr["Fc"] == json.loads(steady.read_text())["friction"]["Fc"]
    assert abs(fr["sigma0"] / 1e5 - 1) < 0.01
    # the configuration runs (the loop description takes it as a friction section)
    tr = fc.run("induction-motor", friction=fr, t_end=0.5)
    assert tr.params["friction"]["sigma0"] == fr["sigma0"]


def test_the_program_hands_identify_to_python(tmp_path, cli):
    """`frictionctl identify` runs identify_cli.main in the Python beside the program (apps/python_command.cpp)."""
    code, out, err = cli("identify", "--help")
    if code != 0 and "identify" in err and "usage" not in out:
        pytest.skip(f"this frictionctl build has no identify subcommand: {err.strip()}")
    assert code == 0 and "frictionctl identify" in out
    data = fc.experiments.velocity_steps(fc.LuGre(), noise={"F": 0.02}, seed=6).to_csv(tmp_path / "c.csv")
    code, out, err = cli("identify", data, "--model", "lugre", "--out", tmp_path / "fit.json")
    assert code == 0 and "lugre from steady data" in out, err
    code, _, err = cli("run", "coulomb-mass", "--config", tmp_path / "fit.json", "--t-end", 5, "-q", "-o", tmp_path / "r.csv")
    assert code == 0, err
    code, _, err = cli("identify", data, "--model", "lugre", "--fix", "Fs=-2")
    assert code == 2 and err == "frictionctl: error: identify: fixed.Fs = -2: outside the allowed range (0, inf)\n"


# ---- the experiments -------------------------------------------------------------------------

def test_experiment_sensors_are_seeded_and_quantised():
    base = fc.experiments.force_ramp(fc.LuGre(), duration=2.0, rate=500.0)
    a = base.remeasure(noise={"F": 0.01, "x": 1e-7}, quantization={"x": 1e-6, "F": 1e-3}, seed=7)
    b = base.remeasure(noise={"F": 0.01, "x": 1e-7}, quantization={"x": 1e-6, "F": 1e-3}, seed=7)
    c = base.remeasure(noise={"F": 0.01, "x": 1e-7}, quantization={"x": 1e-6, "F": 1e-3}, seed=8)
    assert all(np.array_equal(a[k], b[k]) for k in a.columns) and not np.array_equal(a["F"], c["F"])
    for k, q in (("x", 1e-6), ("F", 1e-3)):
        assert np.allclose(a[k] / q, np.round(a[k] / q), atol=1e-6)
    assert np.array_equal(a["t"], base.clean["t"]) and np.array_equal(a["u"], base.clean["u"])
    assert np.array_equal(a["v"], base.clean["v"])  # columns without a sensor model are exact
    assert np.std(a["F"] - base.clean["F"]) == pytest.approx(np.sqrt(0.01 ** 2 + 1e-3 ** 2 / 12), rel=0.1)
    with pytest.raises(KeyError, match="noise.y: no such column"):
        fc.experiments.measure(base.clean, noise={"y": 1})
    with pytest.raises(ValueError, match="quantization.x = -1: must be a finite number >= 0"):
        fc.experiments.measure(base.clean, quantization={"x": -1})


def test_experiments_produce_what_they_promise(tmp_path):
    truth = fc.LuGre()
    steady = fc.experiments.velocity_steps(truth)
    # the rig holds each velocity: the plateau means lie on the steady curve of eq. (22)-(23)
    assert np.allclose(steady["F"], truth.steady_force(steady["v"]), rtol=0, atol=1e-3)
    assert np.allclose(steady["n"], 100)
    pre = fc.experiments.presliding(truth)
    assert np.max(np.abs(pre.clean["F"])) < truth.Fs and np.ptp(pre.clean["x"]) < 10 * truth.Fs / truth.sigma0
    ramp = fc.experiments.force_ramp(truth)
    assert ramp["u"][-1] == pytest.approx(1.3 * truth.Fs) and ramp["v"][-1] > 0.1   # it broke away and slides
    path = ramp.to_csv(tmp_path / "ramp.csv")
    assert open(path).readline().strip() == "t,x,v,F,u"
    side = json.loads(Path(path).with_suffix(".json").read_text())["experiment"]
    # JSON has no inf: vd = inf (sigma1 constant) is null in the sidecar
    as_json = {k: (None if v == math.inf else v) for k, v in truth.params.items()}
    assert side["friction"] == dict(model="lugre", **as_json) and side["kind"] == "breakaway"
    assert repr(ramp).startswith("<Experiment breakaway on coulomb-mass with lugre: 10001 rows")
    with pytest.raises(ValueError, match="plant: 'pendulum' has its friction in its own equations"):
        fc.experiments.force_ramp(plant=fc.Pendulum())
    with pytest.raises(ValueError, match="velocities: expected finite, nonzero speeds"):
        fc.experiments.velocity_steps(truth, velocities=[0.1, 0.0])


def test_the_motor_rig_and_its_load_channel():
    """On the induction motor an applied torque goes through the load channel (tau_l = -u): the
    trajectory fit's open-loop simulation reproduces the experiment at the true parameters; and a
    velocity plateau the rig cannot hold (stick-slip hunting at low speed) is left out by name."""
    truth = fc.LuGre()
    ex = fc.experiments.trajectory(truth, plant=fc.InductionMotor(), duration=6.0, rate=100.0)
    assert np.ptp(ex["x"]) > 0.1 and np.min(ex["v"]) < 0 < np.max(ex["v"])
    sim = __import__("sys").modules["frictionctl.identify"]._TrajectorySim(fc.InductionMotor(), "lugre",
                                                                          {k: ex[k] for k in ("t", "u", "x", "v")})
    out = sim.run(truth.params)
    assert np.max(np.abs(out["x"] - ex["x"])) < 1e-5 * np.ptp(ex["x"])
    steady = fc.experiments.velocity_steps(truth, plant=fc.InductionMotor(), velocities=[1e-2, 1e-3, 1e-1, -1e-3])
    assert steady.meta["dropped"] == [1e-3, -1e-3] and len(steady) == 2
    assert np.allclose(steady["F"], truth.steady_force(steady["v"]), atol=1e-3)


def test_a_trajectory_fit_that_does_not_follow_the_data_says_so():
    """Coulomb's law fitted to a LuGre contact: the simulation cannot follow the record (no Stribeck
    drop), the residuals stay correlated in time, and the fit says so rather than reporting its
    (too narrow) intervals silently."""
    ex = fc.experiments.trajectory(fc.LuGre(), duration=10.0, rate=50.0, noise={"x": 1e-3, "v": 1e-2}, seed=0)
    with pytest.warns(RuntimeWarning, match="the residuals are strongly correlated in time"):
        fit = fc.identify(ex, "coulomb", plant=fc.CoulombMass(), initial={"Fc": 1.0, "Fs": 1.5, "Fv": 0.4})
    assert fit.warnings and fit.channel_rms["x"] > 1.3e-3  # the right model reaches the noise, 1e-3 (docs test)


def test_trajectory_data_from_a_trace():
    """A trace of the compiled loop is data too (x1, x2 are position and velocity)."""
    truth = fc.Coulomb(Fv=0.3)
    ex = fc.experiments.trajectory(truth, duration=6.0, rate=50.0, options={"stick_slip": "events", "integrator": "cvode"})
    with pytest.raises(IdentificationError, match=r"^t: a trajectory starts at t = 0 \(the loop's start\), the data at t = 1"):
        fc.identify({"t": ex["t"] + 1, "x": ex["x"], "u": ex["u"]}, "coulomb", plant=fc.CoulombMass())
    with pytest.raises(IdentificationError, match=r"no column 'x' or 'v' \(a trajectory needs the measured position"):
        fc.identify({"t": ex["t"], "u": ex["u"]}, "coulomb", plant=fc.CoulombMass())
    rng = np.random.default_rng(0)
    tr = fc.Trace({"t": ex["t"], "x1": ex["x"] + 1e-4 * rng.standard_normal(len(ex)), "u": ex["u"]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = fc.identify(tr, "coulomb", plant=fc.CoulombMass(), initial={"Fc": 1.02, "Fs": 1.53, "Fv": 0.31})
    assert fit.experiment == "trajectory" and set(inside(fit, truth.params)) == {"Fc", "Fs", "Fv"}, fit.table()
    assert fit.channel_rms["x"] == pytest.approx(1e-4, rel=0.1)


def test_a_model_objects_switches_are_held_at_its_values():
    """fc.LuGre(vd=0.01) as the model holds vd at 0.01 (it held 0, the default, silently), and the
    fit then finds the truth it was simulated with."""
    truth = fc.LuGre(vd=0.01)
    ex = fc.experiments.force_ramp(truth, duration=5.0, rate=2000.0, noise={"F": 0.02}, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the object's other values are the defaults: nothing to say
        fit = fc.identify(ex, fc.LuGre(vd=0.01), "breakaway")
    assert fit.held == {"vd": 0.01}
    assert set(inside(fit, truth.params)) == set(fit.estimates), fit.table()
    # initial= wins over the object, as for any other parameter
    assert fc.identify(ex, fc.LuGre(vd=0.01), "breakaway", initial={"vd": 0.02}).held == {"vd": 0.02}
    # the object's other values are not the start: said, not done silently
    with pytest.warns(RuntimeWarning, match=r"^model: the object's Fc is fitted from the data's start, not from the "
                                            r"object's value \(initial= the object starts there\)$"):
        fc.identify(ex, fc.LuGre(Fc=0.9, vd=0.01), "breakaway")


def test_trajectory_weights_are_checked_and_recorded():
    truth = fc.Coulomb(Fv=0.3)
    ex = fc.experiments.trajectory(truth, duration=6.0, rate=50.0, options={"stick_slip": "events", "integrator": "cvode"})
    rng = np.random.default_rng(0)
    data = {"t": ex["t"], "x": ex["x"] + 1e-4 * rng.standard_normal(len(ex)), "u": ex["u"]}
    kw = dict(plant=fc.CoulombMass(), initial={"Fc": 1.02, "Fs": 1.53, "Fv": 0.31})
    for weights, msg in [({"x": 0}, r"^weights\.x = 0: must be a finite noise level > 0 \(leave x out of weights to "
                                    r"estimate it from the residuals\)$"),
                         ({"x": -1e-4}, r"^weights\.x = -0\.0001: must be a finite noise level > 0"),
                         ({"x": math.nan}, r"^weights\.x = nan: must be a finite noise level > 0"),
                         ({"x": True}, r"^weights\.x: expected a number, got True$"),
                         ({"v": 1e-3}, r"^weights\.v: not a channel of this fit; its channels: x$"),
                         ([1e-4], r"^weights: expected a dict of channel noise levels")]:
        with pytest.raises(IdentificationError, match=msg):
            fc.identify(data, "coulomb", weights=weights, **kw)
    steady = fc.experiments.velocity_steps(fc.Coulomb(), noise={"F": 0.01}, seed=0)
    with pytest.raises(IdentificationError, match=r"^weights: the channels' noise levels of a trajectory fit; a steady "
                                                  r"fit has one channel, F, and takes none$"):
        fc.identify(steady, "coulomb", weights={"F": 0.01})
    given = fc.identify(data, "coulomb", weights={"x": 2e-4}, **kw)
    assert given.weights == {"x": 2e-4} and given.weights_estimated == []
    est = fc.identify(data, "coulomb", **kw)
    # estimated from the residuals: the noise the data were given
    assert est.weights_estimated == ["x"] and est.weights["x"] == pytest.approx(1e-4, rel=0.1)
    assert est.to_dict()["weights"] == est.weights and est.to_dict()["weights_estimated"] == ["x"]
    # with one channel the weight only scales the residuals, and the variance is estimated from
    # them: the same fit, to the search's tolerance (far inside the uncertainty)
    for k in est.estimates:
        assert abs(given.estimates[k] - est.estimates[k]) < 0.2 * est.stderr[k], k
    assert fc.identify(steady, "coulomb").weights == {}


# ---- the worked example of docs/friction.md ----------------------------------------------------

def test_friction_doc_runs_and_says_what_it_shows(tmp_path, capsys, cli):
    text = DOC.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        ns = {"__name__": "__friction_doc__"}
        for i, code in enumerate(blocks):
            exec(compile(code, f"{DOC.name} block {i + 1}", "exec"), ns)
        out = capsys.readouterr().out
        truth, steady, dyn, traj = ns["truth"].params, ns["steady"], ns["dyn"], ns["traj"]

        says = lambda s: " ".join(s.split()) in " ".join(text.split())  # noqa: E731
        assert says("All four static parameters (`Fc`, `Fs`, `vs`, `sigma2`) come back with the truth inside their 95 % intervals")
        assert "truth inside the 95 % interval: sigma2, Fc, Fs, vs" in out
        assert says("The residual RMS is about 0.002 N") and 0.0017 < steady.residual_rms < 0.0023
        assert steady.undetermined == ["sigma0", "sigma1", "vd"] and says("`sigma0`, `sigma1` and `vd` are listed as not determined")
        assert len(ns["curve"]) == 16 and np.all(ns["curve"]["n"] == 100)
        assert says("`steady.friction()` refuses to build a model until they are given")
        with pytest.raises(UnidentifiableError, match="sigma0, sigma1, vd: not determined by steady data"):
            steady.friction()
        assert says("The contact deflects by a few tens of micro-metres and never slides")
        assert 1e-5 < np.ptp(ns["pre"].clean["x"]) < 1e-4 and np.max(np.abs(ns["pre"].clean["F"])) < truth["Fs"]

        assert says("`sigma0` and `sigma1` come back within 0.2 % of the truth, with standard errors of about 0.03 % and 0.13 %")
        rel = {k: dyn.estimates[k] / truth[k] - 1 for k in ("sigma0", "sigma1")}
        assert all(abs(r) < 0.002 for r in rel.values()), rel
        assert 0.00025 < dyn.stderr["sigma0"] / truth["sigma0"] < 0.00035
        assert 0.0012 < dyn.stderr["sigma1"] / truth["sigma1"] < 0.0014
        assert says("sigma1's interval contains the truth. sigma0's does not: the estimate is about three of its "
                    "standard errors low")
        assert inside(dyn, truth) == ["sigma1"]
        assert -3.5 < (dyn.estimates["sigma0"] - truth["sigma0"]) / dyn.stderr["sigma0"] < -2.5
        assert says("held at the true static values, the fit gives the same sigma0 to within a tenth of its standard error")
        exact = fc.identify(ns["pre"], "lugre", "presliding", fixed={k: truth[k] for k in ("Fc", "Fs", "vs", "sigma2")})
        assert abs(exact.estimates["sigma0"] - dyn.estimates["sigma0"]) < 0.1 * dyn.stderr["sigma0"]
        assert json.loads((tmp_path / "fit.json").read_text())["friction"] == dyn.section
        assert (tmp_path / "fit.png").stat().st_size > 10000

        m = re.search(r"max \|e\| on \[50, 100\]: ([0-9.]+) identified, ([0-9.]+) true model", out)
        assert says("the maximum tracking errors on [50, 100] agree to within 1 %")
        assert abs(ns["tr"].metrics["max_abs_error"] / ns["ref"].metrics["max_abs_error"] - 1) < 0.01, m.group(0)
        assert ns["tr"].metrics["window"] == [50.0, 100.0]

        assert says("`Fc`, `Fs` and `sigma2` come back within 1 % of the truth and `vs` within 15 %")
        assert set(traj.estimates) == {"Fc", "Fs", "vs", "sigma2"}, traj.table()
        rel = {k: abs(traj.estimates[k] / truth[k] - 1) for k in traj.estimates}
        assert max(rel["Fc"], rel["Fs"], rel["sigma2"]) < 0.01 and rel["vs"] < 0.15, rel
        assert says("(1e-3 in x and 1e-2 in v, within 5 %)")
        assert traj.channel_rms["x"] == pytest.approx(1e-3, rel=0.05)
        assert traj.channel_rms["v"] == pytest.approx(1e-2, rel=0.05)
        assert traj.warnings == []

        assert says("so `Fc` and `vs` are named") and "not determined: ['Fc', 'vs']" in out
        assert says("a break-away (`force_ramp`) determines all six LuGre parameters at once")  # test_breakaway_record...

        # the command-line block: identify through the Python entry point, run through the program
        sh = re.search(r"On the command line the same steps are:\n\n```sh\n(.*?)```", text, flags=re.S).group(1)
        for line in sh.strip().splitlines():
            argv = shlex.split(line)
            assert argv[0] == "frictionctl"
            if argv[1] == "identify":
                assert identify_cli.main(argv[2:]) == 0, capsys.readouterr().err
            else:
                code, _, err = cli(*argv[1:], "-q")
                assert code == 0, err
        cfg = json.loads((tmp_path / "fit.json").read_text())
        assert cfg["friction"]["sigma0"] == pytest.approx(dyn.params["sigma0"], rel=1e-9)
        assert (tmp_path / "mass.csv").exists() and (tmp_path / "fit.png").exists()
        side = json.loads((tmp_path / "mass.json").read_text())
        assert side["parameters"]["friction"]["sigma0"] == cfg["friction"]["sigma0"]
    finally:
        os.chdir(cwd)
