"""Firmware conditions (issue 19): the differentiator and sensor bindings, the loop sections, the
induction-motor-encoder preset, and every number docs/control.md states about them."""

import re
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "control.md").read_text()
sys.path.insert(0, str(ROOT / "examples" / "firmware"))
import discretisation as D  # noqa: E402


def test_differentiator_binding_differentiates_a_record():
    t = np.arange(0, 20, 1e-3)
    d = fc.Differentiator(order=2, L=1.5)
    z = d.run(t, np.sin(t))
    assert z.shape == (len(t), 3)
    late = t > 10
    assert np.abs(z[late, 1] - np.cos(t[late])).max() < 1e-4
    assert np.abs(z[late, 2] + np.sin(t[late])).max() < 0.01
    assert d.order == 2 and isinstance(d.order, int) and d.size == 3
    np.testing.assert_allclose(fc.Differentiator(order=3).coefficients, [1.1, 3.06, 4.16, 3], rtol=3e-3)
    # sample by sample gives the same numbers as run()
    d.reset(0.0)
    for k in range(5):
        np.testing.assert_array_equal(d.estimates, z[k])
        d.step(np.sin(t[k]), 1e-3)
    assert d.deriv(d.state, 0.1).shape == (3,)


@pytest.mark.parametrize("kwargs, message", [
    ({"order": 0}, r"order = 0: must be >= 1"),
    ({"order": 5, "filter": 3}, r"filter = 3: must be <= 7 - order"),
    ({"L": 0}, r"L = 0: must be > 0"),
])
def test_differentiator_refuses_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        fc.Differentiator(**kwargs)


def test_differentiator_refuses_bad_records():
    d = fc.Differentiator()
    with pytest.raises(ValueError, match="strictly increasing"):
        d.run([0.0, 1.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"f\[1\] is not finite"):
        d.run([0.0, 1.0, 2.0], [0.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="tau = 0"):
        d.step(1.0, 0.0)


def test_sensor_binding():
    y = np.linspace(-1, 1, 1001)
    q = fc.Sensor(counts_per_unit=100.0)
    assert q.quantize
    m = q.measure(y)
    assert np.abs(m - y).max() <= 0.005 + 1e-12 and np.allclose(m * 100, np.round(m * 100))
    delayed = fc.Sensor(delay=3).measure(y)
    np.testing.assert_array_equal(delayed[3:], y[:-3])
    noisy = fc.Sensor(noise_sd=0.1, seed=4)
    a, b = noisy.measure(np.zeros(20000)), noisy.measure(np.zeros(20000))
    np.testing.assert_array_equal(a, b)  # each call restarts the stream from its seed
    assert a.std() == pytest.approx(0.1, rel=0.03)
    assert not np.array_equal(a, fc.Sensor(noise_sd=0.1, seed=5).measure(np.zeros(20000)))
    with pytest.raises(ValueError, match=r"delay = 65: must be <= 64"):
        fc.Sensor(delay=65)


def test_loop_sections_round_trip_and_refusals(tmp_path, cli):
    lp = fc.Loop(fc.InductionMotor(), controller=fc.Loop.preset("induction-motor").description["controller"],
                 reference=fc.Sines(1.0, 1.0), sensors={"y1": fc.Sensor(counts_per_unit=651.9)},
                 differentiator=fc.Differentiator(order=1, L=50.0), options={"sample_time": 1e-3, "t_end": 5.0})
    d = lp.description
    assert d["sensors"]["y1"]["quantize"] is True and d["differentiator"]["channel"] == 1
    assert fc.Loop.from_description(d) == lp
    tr = fc.simulate(lp)
    assert {"y1_meas", "y2_meas", "y3_meas"} <= set(tr.names)
    np.testing.assert_array_equal(tr["y3_meas"], tr.x3)    # a channel without a sensor is read exactly
    assert np.abs(tr["y1_meas"] - tr.x1).max() <= 0.5 / 651.9 + 1e-12
    with pytest.raises(ValueError, match=r"sample_time = 0: sensors and a differentiator need a sampled controller"):
        fc.simulate(lp, sample_time=0.0)
    with pytest.raises(ValueError, match=r"sensors\.y4: no such channel"):
        fc.Loop.from_description({**d, "sensors": {"y4": {"noise_sd": 1.0}}})
    with pytest.raises(ValueError, match=r"differentiator\.order = 3: channel y1 has 2 channel\(s\) after it") as e:
        fc.Loop.from_description({**d, "differentiator": {"channel": 1, "order": 3}})
    assert "\n" not in str(e.value)
    # the CLI sets an integer field from text as an integer
    out = tmp_path / "m.json"
    lp.to_json(out)
    code, _, err = cli("run", out, "--set", "differentiator.order=3", "-q")
    assert code == 2 and err.count("\n") == 1 and "differentiator.order = 3" in err
    code, _, err = cli("run", out, "--set", "differentiator.order=1.5", "-q")
    assert code == 2 and "differentiator.order = 1.5: expected an integer" in err
    code, _, err = cli("run", out, "--set", "differentiator.L=20", "--set", "sensors.y1.delay=1", "-q")
    assert code == 0, err


def test_implicit_discretisation_table_in_the_docs():
    tab = D.table()
    got = {(r.case, r.Ts, r.form): r for r in tab.itertuples()}
    rows = re.findall(r"^\| ([a-zA-Z, -]+) \| (\[[0-9, ]+\]) \| ([0-9.]+) \| ([0-9.e+-]+) \| ([0-9.e+-]+) \| "
                      r"([0-9.e+-]+) \| ([0-9.e+-]+) \|$", DOC, flags=re.M)
    assert len(rows) == len(D.CASES) * len(D.SAMPLE_TIMES)
    for case, window, Ts, e_ex, e_im, c_ex, c_im in rows:
        ex, im = got[(case, float(Ts), "explicit")], got[(case, float(Ts), "implicit")]
        assert ex.window == window
        for doc, val in ((e_ex, ex[5]), (e_im, im[5]), (c_ex, ex[6]), (c_im, im[6])):
            assert float(doc) == pytest.approx(val, rel=0.01), (case, Ts, doc, val)
    twist = tab[tab.case == "pendulum, twisting phase"].set_index(["Ts", "form"])
    # "about 20 times more precisely (21 times at 1 ms, 20 times at 10 ms)"; 5.9 /s against 24 400 /s
    ratio = {Ts: twist.loc[(Ts, "explicit"), "max |e|"] / twist.loc[(Ts, "implicit"), "max |e|"] for Ts in D.SAMPLE_TIMES}
    assert round(ratio[1e-3]) == 21 and round(ratio[1e-2]) == 20
    assert twist.loc[(1e-3, "implicit"), "chattering"] == pytest.approx(5.94, rel=0.01)
    assert twist.loc[(1e-3, "explicit"), "chattering"] == pytest.approx(2.44e4, rel=0.01)
    st = tab[tab.case == "coulomb mass, super-twisting"].set_index(["Ts", "form"])
    for Ts in D.SAMPLE_TIMES:  # "halves the chattering"
        assert st.loc[(Ts, "implicit"), "chattering"] < 0.5 * st.loc[(Ts, "explicit"), "chattering"]
    # "10 % lower at 1 ms and 1.4 times higher at 10 ms"
    assert 1 - st.loc[(1e-3, "implicit"), "max |e|"] / st.loc[(1e-3, "explicit"), "max |e|"] == pytest.approx(0.10, abs=0.01)
    assert st.loc[(1e-2, "implicit"), "max |e|"] / st.loc[(1e-2, "explicit"), "max |e|"] == pytest.approx(1.4, abs=0.02)
    assert "5.9 /s instead of\n24 400 /s at 1 ms" in DOC


def test_implicit_twisting_settles_where_the_explicit_one_switches():
    s = D.steady_state()
    im, ex = s["implicit"]["u"], s["explicit"]["u"]
    assert im.max() - im.min() < 1e-9 and im[0] == pytest.approx(4.70312, abs=1e-5)
    assert 0.5 - np.arcsin(im[0] / 9.81) == pytest.approx(4.7e-6, rel=0.05)   # the gravity torque at the held angle
    assert ex.min() == -45 and ex.max() == 45 and len(np.unique(ex)) == 4
    assert "settles at one constant value, 4.70312" in DOC and "between -45 and 45" in DOC


def test_encoder_preset_claims():
    c = D.encoder()
    assert c["speed error"] < 0.34 and c["peak speed"] == pytest.approx(7.1, abs=0.05)
    assert c["max |e|"] == pytest.approx(0.0402, abs=5e-5) and c["exact max |e|"] == pytest.approx(0.0407, abs=5e-5)
    assert c["chattering"] == pytest.approx(74, abs=0.5) and c["exact chattering"] == pytest.approx(8.6, abs=0.05)
    assert c["angle reading error / half count"] <= 1.0 + 1e-9   # the encoder rounds to the nearest count
    for text in ("within 0.34 rad/s of the speed, whose peak is 7.1 rad/s", "max |e| = 0.0402, against 0.0407",
                 "chattering is 74 /s against 8.6 /s"):
        assert text in " ".join(DOC.split()), text


def test_quantised_measurement_leaves_part_of_the_chattering():
    c = D.encoder_twisting()
    ratio = c["implicit"] / c["explicit"]
    assert 0.36 < ratio < 0.45, c                    # "about 40 % of the explicit form's chattering"
    assert "leaves about 40 % of the explicit form's chattering" in " ".join(DOC.split())


def test_a_sweep_over_sensor_seeds_gives_noise_realisations():
    d = fc.Loop.preset("induction-motor-encoder").description
    d["sensors"]["y1"]["noise_sd"] = 1e-3
    lp = fc.Loop.from_description(d)
    df = fc.sweep(lp, grid={"sensors.y1.seed": "1:3:3"}, t_end=3.0, jobs=1)
    assert (df.status == "ok").all() and df["max_abs_error"].nunique() == 3
    same = fc.sweep(lp, grid={"sensors.y1.noise_sd": [1e-3]}, n=2, t_end=3.0, jobs=1)
    assert same["max_abs_error"].nunique() == 1      # one seed, one realisation
    assert 'grid={"sensors.y1.seed": "1:50:50"}' in DOC


def test_integer_fields_take_integral_values_only_and_within_range(cli):
    assert fc.Sensor(delay=3.0).delay == 3          # an integral float (a sweep grid's value) is that integer
    for bad, msg in ((dict(delay=2.5), r"delay: expected an integer, got 2.5"),
                     (dict(seed=-1), r"seed = -1: must be an integer in \[0, 18446744073709551615\]")):
        with pytest.raises(ValueError, match=msg):
            fc.Sensor(**bad)
    with pytest.raises(ValueError, match=r"order = 2147483649: must be an integer in"):
        fc.Differentiator(order=2 ** 31 + 1)
    df = fc.sweep("induction-motor-encoder", grid={"sensors.y1.delay": [0, 1, 2]}, t_end=2.0, jobs=1)
    assert (df.status == "ok").all()
    code, out, err = cli("sweep", "induction-motor-encoder", "--grid", "sensors.y1.delay=0,1", "--set", "options.t_end=2",
                         "-o", "/dev/null")
    assert code == 0 and "failed" not in err, err


def test_a_switcher_runs_its_controllers_implicit_forms():
    y = [3e-7, -0.01]
    bare = fc.Twisting(r1=30, r2=15, implicit=True)
    bare.reset(y, 0.0)
    sw = fc.Switcher(fc.Twisting(r1=30, r2=15, implicit=True), fc.Cascade(), t_switch=10.0)
    sw.reset(y, 0.0)
    explicit = fc.Twisting(r1=30, r2=15)
    explicit.reset(y, 0.0)
    u = bare.step(y, 0.0, 0.0, dt=1e-3)
    assert sw.step(y, 0.0, 0.0, dt=1e-3) == u and explicit.step(y, 0.0, 0.0, dt=1e-3) != u
