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
