"""fc.run and friends: the same core as the CLI, feeling like Python."""

import json
import sys

import numpy as np
import pytest

import frictionctl as fc


def test_scenarios_and_describe_match_the_cli(cli):
    assert fc.scenarios() == ["coulomb-mass", "pendulum", "induction-motor", "maglev", "induction-motor-encoder"]
    for name in fc.scenarios():
        code, out, _ = cli("describe", name, "--json")
        assert code == 0
        assert fc.describe(name) == json.loads(out)


def test_python_and_cli_give_the_same_trace_bit_for_bit(cli, tmp_path):
    tr = fc.run("pendulum", t_end=3.0, **{"controller.delta1": [12, 8]})
    out = tmp_path / "p.csv"
    code, _, err = cli("run", "pendulum", "--t-end", "3", "--set", "controller.delta1=12,8", "--out", out)
    assert code == 0, err
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert list(data.dtype.names) == tr.names
    for n in tr.names:
        np.testing.assert_array_equal(data[n], tr[n], err_msg=n)
    side = json.loads((tmp_path / "p.json").read_text())
    assert side["parameters"] == tr.params
    assert side["metrics"] == tr.metrics


def test_nested_and_dotted_overrides_agree():
    a = fc.run("coulomb-mass", t_end=2.0, controller={"delta1": [20, 9]}, plant={"m": 1.2})
    b = fc.run("coulomb-mass", t_end=2.0, **{"controller.delta1": [20, 9], "plant.m": 1.2})
    assert a.params["controller"]["delta1"] == [20, 9] and a.params["plant"]["m"] == 1.2
    for n in a.names:
        np.testing.assert_array_equal(a[n], b[n])


def test_trace_columns_metadata_and_repr():
    tr = fc.run("induction-motor", t_end=1.0)
    assert tr.names[:6] == ["t", "x1", "x2", "x3", "z", "r"]
    assert len(tr) == 101 and tr.t[-1] == 1.0
    assert tr.x1 is tr["x1"]
    assert tr.solver["integrator"] == "cvode" and tr.solver["steps"] > 0
    assert tr.scenario == "induction-motor"
    assert "induction-motor" in repr(tr)
    with pytest.raises(KeyError, match="no column 'x9'"):
        tr["x9"]
    m = tr.metrics_over(*tr.metrics["window"])
    for k in ("iae", "ise", "rms_error", "max_abs_error", "chattering"):
        assert m[k] == pytest.approx(tr.metrics[k], rel=1e-12)


def test_round_trip_through_csv(tmp_path):
    tr = fc.run("maglev", t_end=2.0)
    path = tr.to_csv(tmp_path / "m.csv")
    back = fc.read_trace(path)
    assert back.names == tr.names
    for n in tr.names:
        np.testing.assert_array_equal(back[n], tr[n])
    assert back.params == tr.params and back.metrics == tr.metrics and back.scenario == "maglev"


def test_errors_are_python_exceptions_with_the_cli_messages():
    with pytest.raises(KeyError, match=r"did you mean 'controller\.delta1'"):
        fc.run("pendulum", **{"controller.delta11": 1.0})
    with pytest.raises(KeyError, match=r"did you mean 'plant\.m'"):
        fc.run("pendulum", plantt={"m": 1.0})
    with pytest.raises(ValueError, match=r"plant\.m = -1: must be > 0"):
        fc.run("pendulum", plant={"m": -1})
    with pytest.raises(ValueError, match="unknown scenario 'nope'"):
        fc.run("nope")
    with pytest.raises(ValueError, match="integrator = 'euler': must be one of auto, cvode, dop853, dopri5, rodas4, rk4"):
        fc.run("pendulum", integrator="euler")
    with pytest.raises(ValueError, match="t_end = 0: must be > 0"):
        fc.run("pendulum", t_end=0)
    with pytest.raises(ValueError, match="kernels = 'blas': must be one of eigen, sundials"):
        fc.run("pendulum", kernels="blas")
    with pytest.raises(ValueError, match='kernels: expected "eigen" or "sundials", got 3'):
        fc.run("pendulum", kernels=3)
    with pytest.raises(fc.SolverError, match="t="):
        fc.run("induction-motor", t_end=1.0, max_steps=5)
    # one family of solver failures for scenarios and fc.integrate
    assert issubclass(fc.SolverError, fc.IntegrationError) and issubclass(fc.IntegrationError, RuntimeError)


def test_metrics_function_matches_closed_forms():
    t = np.linspace(0, 2 * np.pi, 20001)
    m = fc.metrics(t, np.sin(t), np.cos(t))
    assert m["iae"] == pytest.approx(4.0, rel=1e-6)
    assert m["ise"] == pytest.approx(np.pi, rel=1e-6)
    assert m["chattering"] == pytest.approx(4 / (2 * np.pi), rel=1e-6)


def test_itae_weights_time_from_the_first_covered_sample():
    # the default window is (-inf, inf): a weight t - (-inf) made ITAE inf or NaN
    assert fc.metrics([0, 1, 2], [0, 1, 0], [0, 0, 0])["itae"] == pytest.approx(1.0)
    # int (t - t_first) |e| dt does not depend on where the time axis starts or on the requested start
    t = np.linspace(0, 4, 4001)
    e = np.sin(t)
    ref = fc.metrics(t, e, 0 * t)["itae"]
    assert np.isfinite(ref)
    assert fc.metrics(t + 100, e, 0 * t)["itae"] == pytest.approx(ref, rel=1e-12)
    assert fc.metrics(t, e, 0 * t, None, -50.0, 10.0)["itae"] == pytest.approx(ref, rel=1e-12)
    # a window starting inside the run weights from its first sample
    w = fc.metrics(t, e, 0 * t, None, 2.0, 4.0)
    assert w["itae"] == pytest.approx(fc.metrics(t[t >= 2] - 2, e[t >= 2], 0 * t[t >= 2])["itae"], rel=1e-12)


def test_csv_values_round_trip_exactly(tmp_path):
    # shortest text that reads back to the same double, through fc.read_trace and through numpy
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.standard_normal(2000) * 10.0 ** rng.integers(-300, 300, 2000),
                        [0.0, -0.0, 0.1 + 0.2, 1 / 3, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                         100000.0, 1e-5, np.inf, -np.inf, np.nan]])
    tr = fc.Trace({"t": np.arange(len(x), dtype=float), "x1": x})
    path = tr.to_csv(tmp_path / "x.csv", sidecar=False)
    back = fc.read_trace(path)["x1"]
    loaded = np.loadtxt(path, delimiter=",", skiprows=1)[:, 1]
    for y in (back, loaded):
        np.testing.assert_array_equal(y.view(np.int64)[:-1], x.view(np.int64)[:-1])  # bit for bit, -0.0 too
        assert np.isnan(y[-1])
    text = (tmp_path / "x.csv").read_text().splitlines()
    assert text[-12:-9] == ["2000,0", "2001,-0", "2002,0.30000000000000004"]
    assert text[-5:] == ["2007,1e+05", "2008,1e-05", "2009,inf", "2010,-inf", "2011,nan"]


def test_sampled_data_mode_holds_u_and_converges_to_continuous():
    cont = fc.run("coulomb-mass", t_end=60.0)
    coarse = fc.run("coulomb-mass", t_end=60.0, sample_time=0.05)
    assert coarse.solver["mode"] == "sampled" and coarse.solver["sample_time"] == 0.05
    # zero-order hold: within each sample period (5 output rows of 0.01) u does not change
    k = np.floor(coarse.t / 0.05 + 1e-9).astype(int)  # a row at a sample time shows that sample's u
    t_in = coarse.t > 50.0
    blocks = np.unique(k[t_in])
    assert len(blocks) > 100
    for blk in blocks:
        assert np.ptp(coarse.u[(k == blk) & t_in]) == 0.0
    assert np.count_nonzero(np.diff(coarse.u[t_in])) > 50  # and it does change from sample to sample
    # as Ts shrinks, the sampled loop approaches the continuous one (the motor: smooth, no stick-slip)
    motor = fc.run("induction-motor", t_end=10.0)
    errs = []
    for ts in (0.002, 0.001, 0.0003):  # 0.0003 does not divide the output grid: samples and outputs interleave
        tr = fc.run("induction-motor", t_end=10.0, sample_time=ts)
        errs.append(np.abs(tr.x1 - motor.x1).max())
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-3 * 5.6


def test_to_pandas_when_available():
    pd = pytest.importorskip("pandas")
    tr = fc.run("maglev", t_end=1.0)
    df = tr.to_pandas()  # a time series: indexed by t
    assert isinstance(df, pd.DataFrame) and df.index.name == "t" and list(df.columns)[:2] == ["x1", "x2"]
    np.testing.assert_array_equal(df.index.to_numpy(), tr.t)
    np.testing.assert_array_equal(df["u"].to_numpy(), tr.u)
    assert df.attrs["scenario"] == "maglev"
    flat = tr.to_pandas(index=None)
    assert list(flat.columns) == tr.names and isinstance(flat.index, pd.RangeIndex)
    with pytest.raises(KeyError, match="index: no column 'time'"):
        tr.to_pandas(index="time")


def test_to_xarray_when_available():
    xr = pytest.importorskip("xarray")
    tr = fc.run("induction-motor", t_end=1.0)
    ds = tr.to_xarray()
    assert isinstance(ds, xr.Dataset) and list(ds.coords) == ["t"]
    assert set(ds.data_vars) == set(tr.names) - {"t"}
    np.testing.assert_array_equal(ds["x1"].sel(t=tr.t[10]).item(), tr.x1[10])
    assert ds.attrs["scenario"] == "induction-motor"
    assert json.loads(ds.attrs["sidecar"])["parameters"] == tr.params


@pytest.mark.parametrize("method, module", [("to_pandas", "pandas"), ("to_xarray", "xarray")])
def test_optional_table_libraries_missing_give_the_install_command(monkeypatch, method, module):
    tr = fc.run("maglev", t_end=0.1)
    monkeypatch.setitem(sys.modules, module, None)  # import now fails as if not installed
    with pytest.raises(ImportError, match=f"needs {module}, which is not installed: pip install {module}$"):
        getattr(tr, method)()


def test_trace_has_python_control_names():
    tr = fc.run("pendulum", t_end=2.0)
    assert tr.time is tr.t and tr.outputs is tr.x1 and tr.inputs is tr.u
    assert tr.time.shape == tr.outputs.shape == tr.inputs.shape == (len(tr),)


def test_trace_names_still_reachable_from_the_scenarios_module():
    import importlib

    sc = importlib.import_module("frictionctl.scenarios")
    tr = importlib.import_module("frictionctl.trace")
    assert sc.Trace is tr.Trace is fc.Trace
    assert sc.read_trace is tr.read_trace is fc.read_trace
    assert sc._sidecar_path("a/b.csv") == "a/b.json"


def test_ctrl_c_stops_a_long_run_at_once_and_progress_reports_simulated_time(tmp_path):
    import signal
    import subprocess
    import sys
    import textwrap
    import time
    script = textwrap.dedent("""
        import time, frictionctl as fc
        print("started", flush=True)
        t0 = time.monotonic()
        try:
            fc.run("induction-motor", t_end=50000.0, dt_out=1.0, progress=True)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", time.monotonic() - t0, flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert time.monotonic() - sent < 5.0  # not the ~20 s the run would take
    assert "interrupted after" in out, (out, err)
    assert " s [" in err  # the tqdm bar over simulated seconds


def test_the_cli_shows_progress_for_a_long_run(cli, tmp_path):
    # about 4 s on this machine: progress shows after 2 s; -q silences it
    code, out, err = cli("run", "induction-motor", "--t-end", "16000", "--dt-out", "1", "-o", tmp_path / "m.csv")
    assert code == 0, err
    assert "induction-motor: t = " in err and " s to go" in err
    code, out, err = cli("run", "induction-motor", "--t-end", "16000", "--dt-out", "1", "-q", "-o", tmp_path / "m.csv")
    assert code == 0 and err == "" and out == ""


def test_binary_npz_traces_read_back_bit_for_bit(cli, tmp_path):
    import numpy as np
    code, out, err = cli("run", "induction-motor", "--t-end", "20", "-o", tmp_path / "m.npz")
    assert code == 0, err
    assert cli("run", "induction-motor", "--t-end", "20", "-q", "-o", tmp_path / "m.csv")[0] == 0
    a, b = fc.read_trace(tmp_path / "m.npz"), fc.read_trace(tmp_path / "m.csv")
    assert a.names == b.names and a.scenario == "induction-motor"
    assert all(np.array_equal(a[c], b[c]) for c in a.names)
    with np.load(tmp_path / "m.npz") as z:  # plain numpy (and pandas.DataFrame(dict(z))) read it
        assert z.files == b.names and z["x1"].dtype == np.float64
    assert (tmp_path / "m.npz").stat().st_size < 0.7 * (tmp_path / "m.csv").stat().st_size
    a.to_npz(tmp_path / "again.npz")
    assert np.array_equal(fc.read_trace(tmp_path / "again.npz").x1, a.x1)
    with pytest.raises(ValueError, match=r"to_csv writes CSV; for an .npz archive use to_npz"):
        a.to_csv(tmp_path / "x.npz")
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match=r"bad.npz: not a trace archive"):
        fc.read_trace(tmp_path / "bad.npz")
    code, _, err = cli("sweep", "coulomb-mass", "-n", "2", "--t-end", "2", "-q", "-o", tmp_path / "sw.npz")
    assert code == 0, err
    assert list(fc.read_trace(tmp_path / "sw.npz")["index"]) == [0.0, 1.0]


def test_a_broken_sidecar_is_named_when_a_trace_is_read(tmp_path):
    tr = fc.run("pendulum", t_end=0.05)
    tr.to_csv(tmp_path / "p.csv")
    (tmp_path / "p.json").write_text("{ broken")
    with pytest.raises(ValueError, match=r"p.json: not a valid JSON sidecar of p.csv"):
        fc.read_trace(tmp_path / "p.csv")
    (tmp_path / "p.json").write_bytes(b"\xff\xfe")
    with pytest.raises(ValueError, match=r"p.json: not a valid JSON sidecar of p.csv"):
        fc.read_trace(tmp_path / "p.csv")
