"""max_step: a number > 0, or no limit, said as inf (Python, command line) or null (JSON).

A max_step of 0 used to mean "no limit"; it is refused now (a step of nothing is not a limit one
can ask for), and no limit is written as what it is everywhere a user gives or reads it back.
"""
import json
import math

import numpy as np
import pytest

import frictionctl as fc

NAME = "coulomb-mass"  # CVODE with max_step 0.01 by default: at least 10 000 steps over its 100 s


def test_no_limit_lifts_the_presets_bound():
    bounded = fc.run(NAME)
    free = fc.run(NAME, max_step=math.inf)
    assert bounded.options["max_step"] == 0.01
    assert bounded.solver["steps"] >= 100.0 / 0.01  # the bound forces a step per 0.01 s at least
    assert free.options["max_step"] == math.inf
    assert free.solver["steps"] < 0.9 * 100.0 / 0.01  # without it CVODE takes longer steps
    # the same run however no limit is said: a description's null, a dotted override, a Loop's options
    desc = fc.Loop.preset(NAME).description
    desc["options"]["max_step"] = None
    for tr in (fc.run(desc), fc.run(NAME, **{"options.max_step": math.inf}),
               fc.run(fc.Loop.preset(NAME).set("options.max_step", math.inf))):
        assert tr.options["max_step"] == math.inf
        np.testing.assert_array_equal(tr.x1, free.x1)


@pytest.mark.parametrize("value", [0, 0.0, -1.0])
def test_zero_or_negative_is_refused(value):
    with pytest.raises(ValueError, match=r"^max_step = (0|-1): must be >= 1e-09 \(inf, or null in JSON: no limit\)$"):
        fc.run(NAME, max_step=value, t_end=1.0)


@pytest.mark.parametrize("value", [math.nan, -math.inf])
def test_nan_and_minus_inf_are_refused_everywhere_alike(value):
    msg = r"max_step = (nan|-inf): must be a number > 0 \(inf: no limit\)$"
    with pytest.raises(ValueError, match="^" + msg):
        fc.run(NAME, max_step=value, t_end=1.0)
    with pytest.raises(ValueError, match=r"^options\." + msg):
        fc.run(NAME, t_end=1.0, **{"options.max_step": value})
    with pytest.raises(ValueError, match=r"^options\." + msg):
        fc.Loop.preset(NAME).set("options.max_step", value)


def test_refusal_names_the_way_to_say_no_limit():
    with pytest.raises(ValueError, match=r"^max_step = 0: must be >= 1e-07 \(inf, or null in JSON: no limit\)$"):
        fc.run(NAME, max_step=0.0)


def test_the_motor_preset_has_no_limit(cli, tmp_path):
    assert fc.describe("induction-motor")["run_defaults"]["max_step"] is None  # JSON null
    tr = fc.run("induction-motor", t_end=0.5)
    assert tr.options["max_step"] == math.inf
    assert tr.meta["options"]["max_step"] is None
    code, out, _ = cli("describe", "induction-motor")
    assert code == 0 and any(line.split() == ["max_step", "=", "inf", "(no", "limit)"] for line in out.splitlines()), out
    # a limit set on the command line where the loop has none (null) is a number, not text
    out_csv = tmp_path / "m.csv"
    cli("run", "induction-motor", "--t-end", "0.5", "--set", "options.max_step=0.001", "-q", "-o", out_csv, check=True)
    side = json.loads(out_csv.with_suffix(".json").read_text())
    assert side["options"]["max_step"] == 0.001
    assert side["solver"]["steps"] >= 0.5 / 0.001


def test_sweeps_with_no_limit():
    df = fc.sweep(NAME, grid={"plant.m": [0.9, 1.1]}, t_end=1.0, max_step=math.inf, jobs=1)
    assert df.attrs["options"]["max_step"] == math.inf
    assert (df["status"] == "ok").all()
    with pytest.raises(ValueError, match=r"^draw options.max_step: rel:F scales the loop's own value, which is inf "
                                         r"\(no limit\)"):
        fc.sweep("induction-motor", draws={"options.max_step": "rel:0.2"}, n=2, t_end=0.5, jobs=1)


def test_no_limit_survives_the_sidecar_and_trace_loop(tmp_path, cli):
    out = tmp_path / "cm.csv"
    cli("run", NAME, "--max-step", "inf", "-q", "-o", out, check=True)
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["options"]["max_step"] is None
    tr = fc.read_trace(out)
    assert tr.options["max_step"] == math.inf
    again = fc.run(tr.loop)
    assert again.options["max_step"] == math.inf
    np.testing.assert_allclose(again.x1, tr.x1, rtol=0, atol=1e-9)  # the CSV's digits
    # the sidecar as a --config gives the same run
    out2 = tmp_path / "again.csv"
    cli("run", NAME, "--config", out.with_suffix(".json"), "-q", "-o", out2, check=True)
    assert json.loads(out2.with_suffix(".json").read_text())["options"]["max_step"] is None
    # kwargs taken back from a trace ask for what it used
    back = fc.run(NAME, max_step=tr.options["max_step"])
    np.testing.assert_array_equal(back.x1, fc.run(NAME, max_step=math.inf).x1)


def test_cli_refuses_zero_and_set_takes_inf(tmp_path, cli):
    out = tmp_path / "z.csv"
    code, _, err = cli("run", NAME, "--max-step", "0", "-q", "-o", out)
    assert code == 2 and "max_step = 0: must be >= 1e-07 (inf, or null in JSON: no limit)" in err, err
    assert not out.exists()
    code, _, err = cli("run", NAME, "--set", "options.max_step=0", "-q", "-o", out)
    assert code == 2 and "max_step = 0: must be" in err, err
    cli("run", NAME, "--set", "options.max_step=inf", "-q", "-o", out, check=True)
    assert json.loads(out.with_suffix(".json").read_text())["options"]["max_step"] is None


def test_rk4_refuses_a_max_step_of_no_limit_too():
    # asked for is asked for: inf is a value, and rk4 does not use max_step
    with pytest.raises(ValueError, match=r"^max_step: rk4 steps by dt"):
        fc.run(NAME, integrator="rk4", max_step=math.inf, t_end=1.0)


def test_integrate_takes_inf_as_none():
    t = np.linspace(0.0, 2.0, 21)
    a = fc.integrate(fc.Pendulum(), None, t, method="dopri5")
    b = fc.integrate(fc.Pendulum(), None, t, method="dopri5", max_step=math.inf)
    np.testing.assert_array_equal(a.y, b.y)
    assert b.stats["settings"]["max_step"] is None
    c = fc.integrate(fc.Pendulum(), None, t, method="cvode", max_step=math.inf)
    np.testing.assert_array_equal(fc.integrate(fc.Pendulum(), None, t).y, c.y)
