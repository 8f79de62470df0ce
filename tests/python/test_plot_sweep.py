"""The sweep figure: a 1-D grid as a scatter with the spec line and failed runs marked, a 2-D grid as
a heat map, a Monte Carlo as a scatter beside its histogram and CDF; from Python and the CLI."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import frictionctl as fc  # noqa: E402

pytest.importorskip("pandas")


def test_a_one_axis_grid_is_a_scatter_with_the_spec_and_failed_runs_marked():
    df = fc.sweep("coulomb-mass", grid={"plant.m": [0.7, -1.0, 1.0, 1.3]}, window=(60, 100),
                  spec="max_abs_error < 0.01")
    fig = fc.plot_sweep(df, spec_limit=0.01)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "plant.m" and ax.get_ylabel() == "max_abs_error" and ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["passed the spec", "failed the spec", "failed to run", "spec 0.01"]
    crosses = ax.collections[2].get_offsets()
    assert np.allclose(crosses[:, 0], [-1.0])
    assert fig._suptitle.get_text() == "sweep of 4 runs, 1 failed to run"


def test_a_two_axis_grid_is_a_heat_map():
    df = fc.sweep("coulomb-mass", grid={"plant.m": "0.8:1.2:3", "friction.Fs": [0.35, 0.45]}, t_end=60.0)
    fig = fc.plot_sweep(df)
    ax = fig.axes[0]
    mesh = ax.collections[0]
    assert mesh.get_array().shape == (2, 3) and ax.get_xlabel() == "plant.m" and ax.get_ylabel() == "friction.Fs"
    assert fig.axes[1].get_ylabel() == "max_abs_error"  # the colorbar


def test_a_monte_carlo_shows_the_distribution_and_the_cli_draws_its_sweep_table(cli, tmp_path):
    df = fc.sweep("coulomb-mass", draws={"plant.m": "rel:0.3"}, n=30, seed=2, window=(60, 100))
    fig = fc.plot_sweep(df, spec_limit=0.01)
    scatter, hist, cdf = fig.axes
    assert sum(p.get_height() for p in hist.patches) == 30
    assert cdf.lines[0].get_ydata()[-1] == pytest.approx(1.0)
    out = tmp_path / "sw.csv"
    assert cli("sweep", "coulomb-mass", "--draw", "plant.m=rel:0.3", "-n", "12", "--window", "60:100",
               "--spec", "max_abs_error < 0.01", "-q", "-o", out)[0] == 0
    code, text, err = cli("plot", out, "-o", tmp_path / "sw.png")
    assert code == 0, err
    assert (tmp_path / "sw.png").stat().st_size > 10000
    fig = fc.plot_sweep(fc.read_trace(out))
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()][-1] == "spec 0.01"  # from the sidecar


def test_a_twisting_phase_gets_an_inset_and_rotary_friction_its_units():
    tr = fc.run("pendulum", t_end=16.0)
    bx = fc.plot_trace(tr).axes[2]
    (ins,) = bx.child_axes
    assert ins.get_title().startswith("twisting: u over the last 31 rows before t = 15")
    assert set(np.round(ins.lines[0].get_ydata())) <= {-45.0, -15.0, 15.0, 45.0}
    assert fc.plot_trace(fc.run("coulomb-mass", t_end=55.0)).axes[2].child_axes == []
    fig = fc.plot_friction(fc.LuGre(), rotary=True)
    assert "rad/s" in fig.axes[0].get_xlabel() and "[N m]" in fig.axes[0].get_ylabel()
    assert "rad" in fig.axes[1].get_xlabel() and "[N m]" in fig.axes[1].get_ylabel()
    lin = fc.plot_friction(fc.LuGre())
    assert "m/s" in lin.axes[0].get_xlabel() and lin.axes[0].get_ylabel().endswith("[N]")


def test_plot_with_a_python_that_lacks_the_package_says_so_in_one_line(cli, tmp_path):
    import os
    import shutil
    import subprocess
    if not os.path.exists("/usr/bin/python3") or subprocess.run(
            ["/usr/bin/python3", "-c", "import frictionctl"], capture_output=True).returncode == 0:
        pytest.skip("needs a system python3 without frictionctl")
    import sys
    exe = shutil.which("frictionctl", path=os.environ.get("PATH", "") + os.pathsep + os.path.dirname(sys.executable))
    lone = tmp_path / "bin"
    lone.mkdir()
    shutil.copy(exe, lone / "frictionctl")  # as a CMake install would place it: no Python beside it
    p = subprocess.run([str(lone / "frictionctl"), "plot", "x.csv", "-o", "x.png"], capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin"})
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    assert "plot needs the frictionctl Python package, which /usr/bin/python3 does not have" in p.stderr
