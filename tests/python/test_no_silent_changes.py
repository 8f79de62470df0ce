"""What a user asks for is used, or refused with a message, and what was used is recorded: the
cases an audit of the interfaces found changed silently (a sentinel 0, a rounded grid, a clipped
window, an unrecorded seed)."""
import numpy as np
import pytest

import frictionctl as fc


def test_a_dt_out_that_does_not_divide_t_end_drops_no_row():
    # 1 / 0.45 = 2.2 intervals: the rows were 0, 0.45, 1.0 (0.9 dropped by rounding); now every
    # multiple of dt_out before t_end is a row, and the last is at t_end
    tr = fc.run("coulomb-mass", t_end=1.0, dt_out=0.45)
    np.testing.assert_allclose(tr.t, [0.0, 0.45, 0.9, 1.0], rtol=0, atol=1e-12)
    assert tr.options["dt_out"] == 0.45
    tr = fc.run("coulomb-mass", t_end=1.0, dt_out=0.3)  # 3.33 intervals: it had the row at 0.9 already
    np.testing.assert_allclose(tr.t, [0.0, 0.3, 0.6, 0.9, 1.0], rtol=0, atol=1e-12)
    tr = fc.run("coulomb-mass", t_end=0.3, dt_out=0.1)  # 0.3 / 0.1 is 2.9999999999999996: no extra row
    np.testing.assert_allclose(tr.t, [0.0, 0.1, 0.2, 0.3], rtol=0, atol=1e-12)
    tr = fc.run("coulomb-mass", t_end=2.345)  # the preset's dt_out 0.01 with a t_end of the user's
    assert len(tr.t) == 236 and tr.t[-1] == 2.345 and tr.t[-2] == pytest.approx(2.34)


def test_cli_rows_of_a_dt_out_that_does_not_divide_t_end(cli, tmp_path):
    out = tmp_path / "x.csv"
    cli("run", "coulomb-mass", "--t-end", "1", "--dt-out", "0.45", "-q", "-o", out, check=True)
    np.testing.assert_allclose(fc.read_trace(out).t, [0.0, 0.45, 0.9, 1.0], rtol=0, atol=1e-9)


def test_a_default_window_end_beyond_t_end_says_so():
    loop = fc.Loop.preset("coulomb-mass").set("options.window", [10.0, 80.0])
    tr = fc.run(loop, t_end=60.0)
    assert tr.metrics["window"] == [10.0, 60.0]
    assert tr.options["window_note"] == "the default window end 80 is beyond t_end = 60; metrics up to t_end"
    # both ends out of reach: both are said
    tr = fc.run(loop, t_end=5.0)
    assert tr.metrics["window"] == [0.0, 5.0]
    assert tr.options["window_note"] == ("the default window end 80 is beyond t_end = 5; metrics up to t_end; the "
                                         "default window start 10 is not before 5; metrics over the whole run")
    # a window asked for is used or refused, never clipped
    with pytest.raises(ValueError, match=r"^window = \[10, 80\]: must be"):
        fc.run(loop, t_end=60.0, window=(10.0, 80.0))


def test_cascade_n_loops_zero_is_not_unset():
    with pytest.raises(ValueError, match=r"^n_loops = 0: must be 1, 2 or 3$"):
        fc.Cascade(n_loops=0)
    assert fc.Cascade().n_loops == 2 and fc.Cascade(n_loops=None, delta1=[25.0], delta2=[2.3]).n_loops == 1


def test_an_experiment_is_a_whole_number_of_samples():
    with pytest.raises(ValueError, match=r"^duration = 1.05 s at rate = 10.0 Hz is 10.5 samples: must be a whole "
                                         r"number of samples \(1 / rate = 0.1 s\)$"):
        fc.experiments.force_ramp(fc.Coulomb(), duration=1.05, rate=10.0)
    with pytest.raises(ValueError, match=r"^hold = 0.25 s at rate = 10.0 Hz is 2.5 samples"):
        fc.experiments.velocity_steps(fc.Coulomb(), velocities=[0.01], hold=0.25, rate=10.0)
    ex = fc.experiments.force_ramp(fc.Coulomb(), duration=1.0, rate=100.0)
    np.testing.assert_allclose(np.diff(ex.data["t"]), 0.01, rtol=1e-9)


def test_fresh_noise_records_its_seed():
    ex = fc.experiments.force_ramp(fc.Coulomb(), duration=0.5, rate=100.0, noise={"F": 0.01}, seed=None)
    seed = ex.meta["seed"]
    assert isinstance(seed, int) and 0 <= seed < 2 ** 63
    again = fc.experiments.force_ramp(fc.Coulomb(), duration=0.5, rate=100.0, noise={"F": 0.01}, seed=seed)
    np.testing.assert_array_equal(again.data["F"], ex.data["F"])
    other = ex.remeasure(noise={"F": 0.01}, seed=None)
    assert other.meta["seed"] != seed
    np.testing.assert_array_equal(ex.remeasure(noise={"F": 0.01}, seed=other.meta["seed"]).data["F"], other.data["F"])


def test_an_empty_column_name_is_not_the_default(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("t,a,b\n0,1,2\n1,3,4\n")
    np.testing.assert_array_equal(fc.Table.from_csv(p).to_json()["y"], [1.0, 3.0])
    with pytest.raises(KeyError, match="no column ''"):
        fc.Table.from_csv(p, column="")


def test_an_empty_title_is_no_title(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    from frictionctl.plot import plot_trace
    tr = fc.run("coulomb-mass", t_end=0.5)
    assert plot_trace(tr, title="")._suptitle.get_text() == ""
    assert plot_trace(tr)._suptitle.get_text() == "coulomb-mass"


def test_sweep_rows_keep_what_their_runs_said():
    # a row whose t_end cuts the preset's default window says so, as fc.run does
    df = fc.sweep("coulomb-mass", grid={"options.t_end": [20.0, 60.0]}, jobs=2)
    assert list(df["status"]) == ["ok", "ok"]
    assert df["note"][0] == fc.run("coulomb-mass", t_end=20.0).options["window_note"]
    assert df["note"].isna()[1] and df["error"].isna().all()  # missing, not an empty string
    assert df.attrs["jobs"] == 2 and df.attrs["threads"] == 2
    one = fc.sweep("coulomb-mass", grid={"plant.m": [1.0]}, t_end=1.0, jobs=4)
    assert one.attrs["jobs"] == 4 and one.attrs["threads"] == 1  # one row: one thread ran
    bad = fc.sweep("coulomb-mass", grid={"plant.m": [-1.0, 1.0]}, t_end=1.0, jobs=1)
    assert bad["status"][0] == "invalid" and np.isnan(bad["steps"][0]) and bad["steps"][1] > 0


def test_cli_sweep_records_threads_and_notes(cli, tmp_path):
    import json
    out = tmp_path / "s.csv"
    cli("sweep", "coulomb-mass", "--grid", "options.t_end=20,60", "--grid", "plant.m=-1,1", "--jobs", "3", "-q",
        "-o", out, check=True)
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["sweep"]["jobs"] == 3 and side["sweep"]["threads"] == 3 and side["sweep"]["spec"] is None
    _, cols = fc._core._read_trace_csv(str(out))
    ok = cols["status"] == 0
    noted = {n["index"] for n in side["notes"]}
    assert noted and noted == {int(i) for i, t, k in zip(cols["index"], cols["options.t_end"], ok) if t == 20.0 and k}
    assert (~ok).any() and np.isnan(cols["steps"][~ok]).all() and (cols["steps"][ok] > 0).all()
