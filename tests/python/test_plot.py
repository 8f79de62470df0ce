"""Figures: check the axes and their contents, not pixels."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc


@pytest.fixture(scope="module")
def pendulum():
    return fc.run("pendulum", t_end=20.0)


def test_trace_figure_has_output_error_input_switch_and_limits(pendulum, tmp_path):
    path = tmp_path / "p.png"
    fig = fc.plot(pendulum, path)
    assert path.exists() and path.stat().st_size > 10_000
    a, e, b = fig.axes
    labels_a = [l.get_label() for l in a.get_lines()]
    assert "$x_1$ (output)" in labels_a and "$x_{1,ref}$ (reference)" in labels_a
    np.testing.assert_array_equal(a.get_lines()[0].get_ydata(), pendulum["x1"])
    assert "rad" in a.get_ylabel() and "[s]" in b.get_xlabel() and "N m" in b.get_ylabel()
    # the hand-over at t = 15 is marked on every panel
    for ax in (a, e, b):
        assert any(np.allclose(l.get_xdata(), 15.0) for l in ax.get_lines())
    # the saturation limits are drawn at +-u_max (u reaches 45 of 50)
    lim = pendulum.params["controller"]["u_max"]
    assert any(np.allclose(l.get_ydata(), lim) for l in b.get_lines())
    assert any(np.allclose(l.get_ydata(), -lim) for l in b.get_lines())


def switch_texts(fig):
    return [t for ax in fig.axes for t in [*ax.texts, ax.title, ax._left_title, ax._right_title]
            if "switched" in t.get_text()]


@pytest.mark.parametrize("name", ["coulomb-mass", "induction-motor"])
def test_error_panel_shows_the_claimed_accuracy(name):
    tr = fc.run(name)
    fig = fc.plot(tr)
    e_ax = fig.axes[1]
    line = e_ax.get_lines()[0]
    # |e| spans decades in both runs (before/after switch-on, peaks/zero crossings): log scale, |e| plotted
    assert e_ax.get_yscale() == "log"
    y = np.asarray(line.get_ydata())
    big = np.abs(tr.e) > 1e-3
    np.testing.assert_array_equal(y[big], np.abs(tr.e)[big])
    lo, hi = e_ax.get_ylim()
    assert lo < 1e-3 and hi > np.abs(tr.e).max()  # an error of 0.005 or 0.045 is readable, not a flat line


def test_input_panel_is_scaled_to_the_input():
    tr = fc.run("induction-motor")  # |u| <= 17 V against limits of +-100 V
    fig = fc.plot(tr)
    b = fig.axes[2]
    lo, hi = b.get_ylim()
    u = tr.u
    assert lo <= u.min() and hi >= u.max()
    assert hi - lo < 1.3 * np.ptp(u)
    # the limits are off that scale: named in the legend, not drawn
    assert not any(np.allclose(l.get_ydata(), 100.0) for l in b.get_lines() if len(l.get_ydata()))
    assert any("100 (off scale)" in t.get_text() for t in b.get_legend().get_texts())


@pytest.mark.parametrize("name", ["coulomb-mass", "pendulum", "maglev"])
def test_switch_annotation_is_clear_of_the_curves(name):
    fig = fc.plot(fc.run(name))
    fig.canvas.draw()
    texts = switch_texts(fig)
    assert len(texts) == 1
    renderer = fig.canvas.get_renderer()
    box = texts[0].get_window_extent(renderer)
    for ax in fig.axes:  # outside every plotting area, so no curve can run under it
        assert not box.overlaps(ax.get_window_extent(renderer))


def tick_labels_overlap(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    clashes = []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            boxes = [t.get_window_extent(renderer) for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            clashes += [(ax, i) for i in range(len(boxes) - 1) if boxes[i].overlaps(boxes[i + 1])]
    return clashes


@pytest.mark.parametrize("model", [fc.Stribeck(), fc.Coulomb(), fc.LuGre(), fc.Dahl(), fc.StickSlip(), fc.ElastoPlastic(),
                                   fc.MaxwellSlip(), fc.Gms()])
def test_friction_figure_tick_labels_do_not_run_together(model):
    fig = fc.plot_friction(model)
    assert tick_labels_overlap(fig) == []
    assert "/s]" in fig.axes[0].get_xlabel()


def test_trace_figure_tick_labels_do_not_run_together(pendulum):
    assert tick_labels_overlap(fc.plot(pendulum)) == []


def test_cli_plot_writes_png(cli, tmp_path):
    csv = tmp_path / "m.csv"
    cli("run", "maglev", "--t-end", "120", "--out", csv, check=True)
    png = tmp_path / "m.png"
    code, out, err = cli("plot", csv, "-o", png)
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_plot_bad_input(cli, tmp_path):
    code, _, err = cli("plot", tmp_path / "none.csv", "-o", tmp_path / "x.png")
    assert code == 2 and "cannot read" in err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("model", [fc.Stribeck(), fc.Coulomb(), fc.LuGre(), fc.Dahl(), fc.ElastoPlastic(), fc.MaxwellSlip(),
                                   fc.Gms()])
def test_friction_figure(model, tmp_path):
    fig = fc.plot_friction(model, path=tmp_path / "f.png")
    assert len(fig.axes) == (2 if model.nz else 1)
    v = fig.axes[0].get_lines()[0].get_xdata()
    F = fig.axes[0].get_lines()[0].get_ydata()
    assert np.all(np.sign(F[v > 0]) >= 0) and np.all(np.sign(F[v < 0]) <= 0)  # opposes motion
    if model.nz:
        x = fig.axes[1].get_lines()[0].get_xdata()
        F = fig.axes[1].get_lines()[0].get_ydata()
        # a hysteresis loop encloses area: the shoelace formula is clearly non-zero
        area = 0.5 * abs(np.dot(x, np.roll(F, -1)) - np.dot(F, np.roll(x, -1)))
        assert area > 0.01 * np.ptp(x) * np.ptp(F)


# A stand-in that fails to import as a missing matplotlib does; first on PYTHONPATH, it hides the real one.
NO_MATPLOTLIB = "raise ModuleNotFoundError(\"No module named 'matplotlib'\", name='matplotlib')\n"
HINT = 'pip install "frictionctl[plot]" (or pip install matplotlib)'


def without_matplotlib(tmp_path):
    shim = tmp_path / "shim"
    shim.mkdir()
    (shim / "matplotlib.py").write_text(NO_MATPLOTLIB)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(shim)] + [os.path.abspath(p) for p in
                                                      env.get("PYTHONPATH", "").split(os.pathsep) if p])
    env.pop("MPLBACKEND", None)
    return env


def test_fc_plot_without_matplotlib_names_the_install_command(tmp_path):
    code = ("import frictionctl as fc\n"
            "tr = fc.run('maglev', t_end=1.0)\n"
            "try:\n"
            "    fc.plot(tr, 'x.png')\n"
            "except ImportError as e:\n"
            "    print(type(e).__mro__[1].__name__, e)\n")
    p = subprocess.run([sys.executable, "-c", code], env=without_matplotlib(tmp_path), cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == (f"ImportError figures need matplotlib, which is not installed for {sys.executable}: "
                                f"{HINT}")


def test_cli_plot_without_matplotlib_exits_2_with_one_line(cli, tmp_path):
    csv = tmp_path / "m.csv"
    cli("run", "maglev", "--t-end", "1", "--out", csv, check=True)
    exe = shutil.which("frictionctl", path=os.environ.get("PATH", "") + os.pathsep + str(Path(sys.executable).parent))
    p = subprocess.run([exe, "plot", str(csv), "-o", str(tmp_path / "m.png")], env=without_matplotlib(tmp_path),
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    line = p.stderr.strip()
    assert re.fullmatch(rf"frictionctl: error: figures need matplotlib, which is not installed for \S*python3?\S*: "
                        rf"{re.escape(HINT)}", line), line
    assert not (tmp_path / "m.png").exists()
