"""Figures: the chapter's two-panel closed-loop figure and friction curves.

Uses matplotlib with a non-interactive backend when no display is available. The command line
``frictionctl plot TRACE.csv -o FIG.png`` runs ``python -m frictionctl.plot_cli``.
"""

from __future__ import annotations

import math
import os
from typing import Optional, Sequence

import numpy as np

__all__ = ["plot_trace", "plot_friction"]

# What x1 and u are in each scenario, for axis labels.
_LABELS = {
    "coulomb-mass": ("position $x_1$ [-]", "force $u$ [-]"),
    "pendulum": ("angle $x_1$ [rad]", "torque $u$ [N m]"),
    "induction-motor": ("rotor angle $x_1$ [rad]", "stator voltage $u$ [V]"),
    "maglev": ("gap $x_1$ [-]", "control force $u$ [-]"),
}


# What to install when matplotlib is missing: the package's extra, or matplotlib itself.
INSTALL_HINT = 'pip install "frictionctl[plot]" (or pip install matplotlib)'


class MissingMatplotlib(ImportError):
    """matplotlib is not installed; the message is one line with the pip command."""


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise MissingMatplotlib(f"figures need matplotlib, which is not installed: {INSTALL_HINT}") from None

    if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _limits(trace) -> Sequence[float]:
    ctrl = trace.params.get("controller", {})
    lims = []
    for key in ("u_min", "u_max"):
        v = ctrl.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v) and abs(v) < 1e8:
            lims.append(float(v))
    return lims


def plot_trace(trace, path: Optional[str | os.PathLike] = None, *, title: Optional[str] = None, dpi: int = 120):
    """The chapter's figure for a trace: (a) output and reference, (b) control input.

    Parameters
    ----------
    trace : Trace
        From :func:`frictionctl.run` or :func:`frictionctl.read_trace`.
    path : path-like, optional
        Where to save the figure (format from the extension). Nothing is saved when omitted.
    title : str, optional
        Figure title; defaults to the scenario name.
    dpi : int
        Resolution when saving.

    Returns
    -------
    matplotlib.figure.Figure
        With two axes: ``fig.axes[0]`` output vs reference (switch-on time dashed),
        ``fig.axes[1]`` the input with its saturation limits dotted.
    """
    plt = _pyplot()
    ylab, ulab = _LABELS.get(trace.scenario or "", ("output $x_1$", "input $u$"))
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    t = trace["t"]
    ax.plot(t, trace["x1"], lw=1.2, label="$x_1$ (output)")
    ax.plot(t, trace["r"], "--", lw=1.0, label="$x_{1,ref}$ (reference)")
    ax.set_ylabel(ylab)
    ax.set_title("(a) output and reference", loc="left", fontsize=10)
    bx.plot(t, trace["u"], lw=0.8, color="C2", label="$u$ (applied)")
    for i, lim in enumerate(_limits(trace)):
        bx.axhline(lim, ls=":", color="k", lw=0.8, label="saturation" if i == 0 else None)
    bx.set_ylabel(ulab)
    bx.set_xlabel("time $t$ [s]")
    bx.set_title("(b) control input", loc="left", fontsize=10)
    ts = trace.solver.get("switch_time")
    if ts is not None:
        for a in (ax, bx):
            a.axvline(ts, color="0.4", ls="--", lw=0.8)
        ax.annotate(f"controller switched at t = {ts:g}", xy=(ts, 1.0), xycoords=("data", "axes fraction"),
                    xytext=(4, -12), textcoords="offset points", fontsize=8, color="0.3")
    for a in (ax, bx):
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or (trace.scenario or "trace"))
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def plot_friction(model, v=None, path: Optional[str | os.PathLike] = None, *, amplitude: Optional[float] = None,
                  period: float = 1.0, dpi: int = 120):
    """Friction curves of a model: steady force against velocity and, for dynamic models,
    the force-displacement hysteresis loop under a sinusoidal displacement.

    Parameters
    ----------
    model : friction model
        Any of ``fc.Coulomb``, ``fc.Stribeck``, ``fc.Dahl``, ``fc.LuGre``, ``fc.StickSlip``.
    v : array_like, optional
        Velocities for the steady curve; default symmetric around 0, a few Stribeck velocities wide.
    path : path-like, optional
        Where to save the figure.
    amplitude : float, optional
        Displacement amplitude of the hysteresis loop; default a few pre-sliding lengths.
    period : float
        Period of the displacement [s].

    Returns
    -------
    matplotlib.figure.Figure
        One axis (steady curve) for static models, two for dynamic ones.
    """
    plt = _pyplot()
    params = model.params
    vs = params.get("vs", 1e-3)
    if v is None:
        v = np.linspace(-10 * vs, 10 * vs, 2001)
    v = np.asarray(v, dtype=float)
    dynamic = model.nz > 0
    fig, axes = plt.subplots(1, 2 if dynamic else 1, figsize=(10 if dynamic else 5.5, 4), constrained_layout=True)
    axes = np.atleast_1d(axes)
    axes[0].plot(v, model.steady_force(v), lw=1.2)
    axes[0].set_xlabel("velocity $v$ [m/s]")
    axes[0].set_ylabel("steady friction $F_{ss}$ [N]")
    axes[0].set_title(f"{type(model).__name__}: steady state", fontsize=10)
    axes[0].axhline(0, color="k", lw=0.5)
    axes[0].axvline(0, color="k", lw=0.5)
    if dynamic:
        sigma0 = params.get("sigma0", 1.0)
        level = params.get("Fs", params.get("Fc", 1.0))
        a = amplitude if amplitude is not None else 3.0 * level / sigma0
        t = np.linspace(0.0, 3 * period, 6001)
        w = 2 * np.pi / period
        x = a * np.sin(w * t)
        vel = a * w * np.cos(w * t)
        _, F = model.response(t, vel, 0.0, 4)
        last = t >= period  # drop the first cycle (the virgin curve)
        axes[1].plot(x[last] * 1e6, F[last], lw=1.0)
        axes[1].set_xlabel(r"displacement $x$ [$\mu$m]")
        axes[1].set_ylabel("friction $F$ [N]")
        axes[1].set_title("hysteresis under sinusoidal displacement", fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig
