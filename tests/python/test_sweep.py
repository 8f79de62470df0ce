"""Sweeps and Monte Carlo: the rows are reproducible per seed and per row, whoever runs them."""

import json
import math
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import frictionctl as fc

pd = pytest.importorskip("pandas")


def test_a_monte_carlo_is_reproducible_per_seed_and_independent_of_the_job_count():
    kw = dict(draws={"plant.m": "rel:0.3", "friction.Fs": ("uniform", 0.4, 0.5)}, n=12, seed=7, window=(60, 100),
              t_end=100.0)
    a = fc.sweep("coulomb-mass", jobs=2, **kw)
    b = fc.sweep("coulomb-mass", jobs=1, **kw)
    assert len(a) == 12 and list(a["index"]) == list(range(12))
    for col in ("plant.m", "friction.Fs", "max_abs_error", "steps"):
        assert np.array_equal(a[col].values, b[col].values), col
    c = fc.sweep("coulomb-mass", **dict(kw, seed=8))
    assert not np.array_equal(a["plant.m"].values, c["plant.m"].values)
    # row i draws from the stream (seed, i): a longer sweep starts with the same rows
    d = fc.sweep("coulomb-mass", **dict(kw, n=20))
    assert np.array_equal(d["plant.m"].values[:12], a["plant.m"].values)
    # one row reruns alone with fc.run and the row's values
    row = a.iloc[5]
    tr = fc.run("coulomb-mass", window=(60, 100), **{"plant.m": row["plant.m"], "friction.Fs": row["friction.Fs"]})
    assert tr.metrics["max_abs_error"] == row["max_abs_error"]


def test_grids_are_the_product_of_their_axes_the_last_fastest():
    df = fc.sweep("coulomb-mass", grid={"plant.m": "0.8:1.2:3", "friction.Fs": [0.35, 0.45]},
                  t_end=2.0)
    assert list(zip(df["plant.m"].round(12), df["friction.Fs"])) == [
        (0.8, 0.35), (0.8, 0.45), (1.0, 0.35), (1.0, 0.45), (1.2, 0.35), (1.2, 0.45)]
    rows = fc.sweep_rows("induction-motor", grid={"friction.sigma0": "log:1e3:1e5:3"})
    assert [r["values"][0][1] for r in rows] == pytest.approx([1e3, 1e4, 1e5], rel=1e-12)


def test_draws_follow_their_distributions():
    rows = fc.sweep_rows("coulomb-mass", draws={"plant.m": "normal:1.0:0.1", "plant.alpha": "rel:0.2",
                                                "friction.Fc": "lognormal:-1.2:0.1"}, n=4000, seed=3)
    v = {k: np.array([dict(r["values"])[k] for r in rows]) for k in ("plant.m", "plant.alpha", "friction.Fc")}
    assert abs(v["plant.m"].mean() - 1.0) < 4 * 0.1 / math.sqrt(4000) and abs(v["plant.m"].std() - 0.1) < 0.005
    assert v["plant.alpha"].min() >= 0.8 and v["plant.alpha"].max() <= 1.2  # the preset's alpha = 1, +-20 %
    assert abs(np.log(v["friction.Fc"]).mean() + 1.2) < 0.01


def test_a_failing_run_is_a_row_with_its_reason_never_the_end_of_the_sweep():
    df = fc.sweep("coulomb-mass", grid={"plant.m": [1.0, -1.0, 0.9]}, t_end=2.0, spec="max_abs_error < 10")
    assert list(df["status"]) == ["ok", "invalid", "ok"]
    assert df["error"][1] == "plant.m = -1: must be > 0" and np.isnan(df["max_abs_error"][1])
    assert list(df["passed"]) == [True, False, True]
    motor = fc.sweep("induction-motor", grid={"plant.J": [0.01]}, t_end=1.0, max_steps=5)
    assert motor["status"][0] == "solver failed" and "t=" in motor["error"][0].replace(" = ", "=")


def test_bad_sweep_definitions_are_refused_naming_the_field():
    with pytest.raises(ValueError, match=r"unknown parameter 'plant.mm' \(did you mean 'plant.m'\?\)"):
        fc.sweep("coulomb-mass", grid={"plant.mm": [1, 2]})
    with pytest.raises(ValueError, match=r"draw plant.m: unknown distribution 'gauss'"):
        fc.sweep("coulomb-mass", draws={"plant.m": "gauss:1:2"})
    with pytest.raises(ValueError, match=r"grid plant.m: expected FROM:TO:N"):
        fc.sweep("coulomb-mass", grid={"plant.m": "1:2"})
    with pytest.raises(ValueError, match=r"plant.type: a sweep varies numbers"):
        fc.sweep("coulomb-mass", grid={"plant.type": [1, 2]})
    with pytest.raises(ValueError, match=r"spec: unknown metric 'max_error'"):
        fc.sweep("coulomb-mass", n=1, spec="max_error < 1")
    with pytest.raises(ValueError, match=r"plant.m: varied twice"):
        fc.sweep("coulomb-mass", grid={"plant.m": [1, 2]}, draws={"plant.m": "rel:0.1"})
    with pytest.raises(ValueError, match=r"jobs = 0: must be an integer in \[1, 1024\]"):
        fc.sweep("coulomb-mass", jobs=0)


def test_the_cli_sweep_writes_the_same_rows(cli, tmp_path):
    out = tmp_path / "sw.csv"
    code, text, err = cli("sweep", "coulomb-mass", "--draw", "plant.m=rel:0.3", "-n", "10", "--seed", "4",
                          "--window", "60:100", "--spec", "max_abs_error < 0.01", "-o", out)
    assert code == 0, err
    tr = fc.read_trace(out)
    df = fc.sweep("coulomb-mass", draws={"plant.m": "rel:0.3"}, n=10, seed=4, window=(60, 100),
                  spec="max_abs_error < 0.01")
    assert np.array_equal(tr["plant.m"], df["plant.m"].values)
    assert np.array_equal(tr["max_abs_error"], df["max_abs_error"].values)
    assert list(tr["passed"].astype(bool)) == list(df["passed"])
    side = json.loads((tmp_path / "sw.json").read_text())
    assert side["sweep"]["seed"] == 4 and side["sweep"]["runs"] == 10 and side["description"]["name"] == "coulomb-mass"
    assert f"{int(tr['passed'].sum())} of 10 pass 'max_abs_error < 0.01'" in text
    code, _, err = cli("sweep", "coulomb-mass", "--grid", "plant.mm=1:2:3", "-o", tmp_path / "bad.csv")
    assert code == 2 and "did you mean 'plant.m'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bad.csv").exists()


def test_a_lighter_mass_catches_up_later_but_tracks():
    # The robustness question the sweep exists for: the coulomb-mass preset's gains, the mass
    # varied by +-30 %. On [60, 100] the lighter masses are still catching up after the hand-over
    # at 50 (error orders of magnitude larger); by [100, 120] every one tracks (docs/python.md).
    df = fc.sweep("coulomb-mass", grid={"plant.m": [0.7, 0.8, 0.85, 1.0, 1.3]}, window=(60, 100))
    e = dict(zip(df["plant.m"], df["max_abs_error"]))
    assert e[1.0] < 0.01 and e[1.3] < 0.01
    assert e[0.7] > 0.1 and e[0.8] > 0.01 and e[0.85] > 0.01
    late = fc.sweep("coulomb-mass", grid={"plant.m": [0.7, 0.8, 0.85]}, t_end=300.0, window=(100, 120))
    assert late["max_abs_error"].max() < 0.004


def test_ctrl_c_stops_the_sweep_and_returns_what_finished(tmp_path):
    script = textwrap.dedent("""
        import sys, warnings
        import frictionctl as fc
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            print("started", flush=True)
            df = fc.sweep("induction-motor", draws={"plant.J": "rel:0.1"}, n=400, jobs=2)
        print("rows", len(df), "warned", any("interrupted" in str(x.message) for x in w), flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    import time
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    rows = int(out.split()[1])
    assert 0 < rows < 400 and "warned True" in out


def test_a_dask_local_cluster_gives_the_local_rows():
    distributed = pytest.importorskip("distributed")
    kw = dict(draws={"plant.m": "rel:0.3"}, n=10, seed=2, window=(60, 100))
    local = fc.sweep("coulomb-mass", **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        remote = fc.sweep("coulomb-mass", executor=client, batch_size=3, **kw)
        guided = fc.sweep("coulomb-mass", executor=client, **kw)
    for df in (remote, guided):
        for col in ("index", "plant.m", "max_abs_error", "steps", "status"):
            assert list(df[col]) == list(local[col]), col
    assert remote.attrs["batches"] == [3, 3, 3, 1]
    # two threads: a quarter of what is left per task, the last ones single rows
    assert guided.attrs["batches"] == [3, 2, 2, 1, 1, 1]


def test_a_dask_worker_lost_mid_sweep_is_replaced_and_its_runs_rerun():
    # A worker process killed while it runs one of the sweep's tasks: its nanny starts a new one,
    # the scheduler runs the lost tasks again, and the sweep returns every row, the local ones.
    distributed = pytest.importorskip("distributed")
    import os
    import threading
    import time
    kw = dict(draws={"plant.m": "rel:0.2"}, n=48, seed=3, t_end=8.0)
    local = fc.sweep("pendulum", **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        fc.sweep("pendulum", executor=client, **dict(kw, n=2))  # workers up, frictionctl imported
        pids = client.run(os.getpid)
        out = {}
        th = threading.Thread(target=lambda: out.update(df=fc.sweep("pendulum", executor=client, batch_size=2, **kw)))
        th.start()
        victim, deadline = None, time.time() + 60
        while victim is None and time.time() < deadline:
            victim = next((a for a, keys in client.processing().items() if keys), None)
            time.sleep(0.01)
        assert victim is not None, "no task of the sweep reached a worker"
        time.sleep(0.05)
        assert th.is_alive()  # the sweep is still running when its worker goes
        os.kill(pids[victim], signal.SIGKILL)
        th.join(120)
        assert not th.is_alive(), "the sweep did not finish after losing a worker"
        assert victim not in client.run(os.getpid)  # the killed worker was replaced
    df = out["df"]
    for col in ("index", "plant.m", "max_abs_error", "steps", "status"):
        assert list(df[col]) == list(local[col]), col


def test_dask_batches_shrink_so_every_thread_gets_work_and_none_waits_long():
    from frictionctl.sweep import _batch_sizes
    for n, threads in ((1, 1), (10, 2), (200, 32), (1000, 2), (5000, 8), (77, 3)):
        sizes = _batch_sizes(n, threads)
        assert sum(sizes) == n and all(1 <= b <= 64 for b in sizes)
        assert sizes == sorted(sizes, reverse=True)  # the large tasks first
        assert len(sizes) >= min(n, threads)  # every thread can have one
        # when a task starts, the tasks after it hold at least 2 * threads - 1 times its rows
        # (or it is a single row): the others can keep busy while it runs
        for i, b in enumerate(sizes):
            assert b == 1 or sum(sizes[i + 1:]) >= (2 * threads - 1) * (b - 1), (n, threads, i)
    assert _batch_sizes(1000, 2)[:12] == [64] * 12 and _batch_sizes(1000, 2)[-1] == 1
    assert _batch_sizes(200, 32)[0] == 4  # a fixed 64 would give 4 tasks for 32 threads
    assert _batch_sizes(10, 4, batch_size=4) == [4, 4, 2]
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="batch_size"):
            _batch_sizes(10, 2, batch_size=bad)
    with pytest.raises(ValueError, match="batch_size = 8: sizes the Dask tasks"):
        fc.sweep("coulomb-mass", n=2, batch_size=8)


METRICS = ("iae", "ise", "itae", "rms_error", "max_abs_error", "chattering", "control_energy", "saturated_fraction")


@pytest.mark.parametrize("name, param, opts", [
    ("coulomb-mass", "plant.m", {}),  # CVODE, the disturbance step at t = 75 inside the window
    ("coulomb-mass", "plant.m", dict(integrator="dop853", max_step=math.inf, stick_slip="band-events")),
    ("coulomb-mass", "plant.m", dict(stick_slip="events")),  # CVODE, exact stick/slip
    ("coulomb-mass", "plant.m", dict(integrator="rk4")),
    ("coulomb-mass", "plant.m", dict(sample_time=1e-3)),  # sampled, CVODE between samples
    ("induction-motor", "plant.J", dict(t_end=30.0)),  # LuGre: F from the interpolated rates
    ("maglev", "plant.gamma", dict(integrator="dop853", max_step=math.inf)),  # hand-over, saturation events
    ("coulomb-mass", "plant.m", dict(integrator="dopri5", max_step=math.inf, stick_slip="band-events")),
    ("coulomb-mass", "plant.m", dict(integrator="dopri5", sample_time=1e-3)),  # sampled, DOPRI5 between samples
])
def test_a_row_holds_the_metrics_of_its_run_bit_for_bit(name, param, opts):
    # A sweep's runs keep no trace and compute only the output rows inside the metrics window;
    # what they report must be what fc.run (which computes every row) reports for the same run.
    t_end = opts.get("t_end", 100.0 if name != "maglev" else 200.0)
    window = (0.45 * t_end, 0.9 * t_end)  # both ends inside the run
    value = fc.Loop.preset(name).description["plant"][param.split(".")[1]]
    df = fc.sweep(name, grid={param: [value, 1.1 * value]}, window=window, **opts)
    assert list(df["status"]) == ["ok", "ok"]
    for i, v in enumerate((value, 1.1 * value)):
        tr = fc.run(name, window=window, **{param: v}, **opts)
        assert tr.metrics["window"][0] >= window[0] and tr.metrics["window"][1] <= window[1]
        for m in METRICS:
            assert df[m].iloc[i] == tr.metrics[m], (m, df[m].iloc[i], tr.metrics[m])
        assert df["steps"].iloc[i] == tr.meta["solver"]["steps"]


def test_the_ranges_docs_python_names_for_jobs_n_and_seed():
    # docs/python.md: jobs 1 to 1024, n 1 to 1e8, fc.sweep's seed any integer below 2^64
    assert fc.sweep_rows("coulomb-mass", n=1, seed=2 ** 64 - 1)[0]["seed"] == 2 ** 64 - 1
    with pytest.raises(ValueError, match=r"seed = 18446744073709551616: must be an integer in \[0, 2\*\*64\)"):
        fc.sweep_rows("coulomb-mass", seed=2 ** 64)
    with pytest.raises(ValueError, match=r"n = 100000001: must be an integer in \[1, 1e8\]"):
        fc.sweep_rows("coulomb-mass", n=10 ** 8 + 1)
    with pytest.raises(ValueError, match=r"jobs = 1025: must be an integer in \[1, 1024\]"):
        fc.sweep("coulomb-mass", jobs=1025)
    assert len(fc.sweep("coulomb-mass", t_end=0.5, jobs=1024)) == 1


@pytest.mark.parametrize("kw,msg", [
    (dict(grid={"plant.m": [True, False]}), r"grid plant.m: expected finite numbers"),
    (dict(grid={"plant.m": ["1", "2"]}), r"grid plant.m: expected finite numbers"),
    (dict(grid={"plant.m": np.array([True, False])}), r"grid plant.m: expected finite numbers"),
    (dict(grid={"plant.m": np.array(["1", "2"])}), r"grid plant.m: expected finite numbers"),
    (dict(grid={1: [1.0, 2.0]}), r"grid: a key names a parameter, e.g. 'plant.m'; got 1"),
    (dict(draws={("plant", "m"): "rel:0.1"}), r"draws: a key names a parameter"),
    # the coulomb-mass starts at rest: a relative draw of x10 = 0 would be 0 in every row
    (dict(draws={"plant.x10": "rel:0.2"}), r"draw plant.x10: rel:F scales the loop's own value, which is 0, so every "
                                           r"row would be 0; use uniform:A:B or normal:MEAN:SD"),
])
def test_values_a_sweep_would_turn_into_other_numbers_are_refused(kw, msg):
    with pytest.raises(ValueError, match=msg):
        fc.sweep_rows("coulomb-mass", **kw)


def test_an_npz_suffix_in_any_case_writes_an_archive(cli, tmp_path):
    out = tmp_path / "x.NPZ"
    cli("run", "coulomb-mass", "--t-end", "0.5", "-q", "-o", out, check=True)
    assert out.read_bytes()[:2] == b"PK" and (tmp_path / "x.json").exists()
    tr = fc.read_trace(str(out))
    assert np.array_equal(tr["x1"], fc.run("coulomb-mass", t_end=0.5)["x1"])
