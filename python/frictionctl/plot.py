"""Figures: the chapter's closed-loop figure (with the tracking error between its two panels) and
friction curves.

Uses matplotlib with a non-interactive backend when no display is available. The command line
``frictionctl plot TRACE.csv -o FIG.png`` runs ``python -m frictionctl.plot_cli``.
"""

from __future__ import annotations

import math
import os
import sys
from typing import Optional, Sequence

import numpy as np

__all__ = ["plot_trace", "plot_friction", "plot_sweep"]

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
    except ModuleNotFoundError as e:
        if e.name != "matplotlib":  # matplotlib is there but one of its own imports fails: show that
            raise
        raise MissingMatplotlib(f"figures need matplotlib, which is not installed for {sys.executable}: "
                                f"{INSTALL_HINT}") from None

    if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _limits(trace) -> Sequence[float]:
    ctrl = trace.params.get("controller", {})
    lims = []
    for key in ("u_min", "u_max"):
        v = ctrl.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v):  # None, inf: no limit
            lims.append(float(v))
    return lims


def _error_panel(ax, t, e):
    """|e| on a log axis when it spans decades (tracking errors after switch-on are orders of
    magnitude below the swings before it), e itself on a linear axis otherwise."""
    ae = np.abs(e)
    nz = ae[np.isfinite(ae) & (ae > 0)]
    log = nz.size > 0 and np.percentile(nz, 99) > 100 * np.percentile(nz, 1)
    if log:
        floor = np.percentile(nz, 0.1)
        ax.semilogy(t, np.maximum(ae, floor), lw=0.8, color="C3", label="$|e|$")
        ax.set_ylabel("$|e| = |x_1 - x_{1,ref}|$")
    else:
        ax.plot(t, e, lw=0.8, color="C3", label="$e$")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel("$e = x_1 - x_{1,ref}$")
    ax.set_title("(b) tracking error" + (" (log scale)" if log else ""), loc="left", fontsize=10)
    return log


def _input_panel(ax, t, u, lims, ulab):
    """u with its saturation limits; the scale follows u, a limit far outside u's range is named
    in the legend instead of squeezing u into a flat line."""
    ax.plot(t, u, lw=0.8, color="C2", label="$u$ (applied)")
    lo, hi = float(np.min(u)), float(np.max(u))
    span = max(hi - lo, 1e-12 * max(1.0, abs(hi)), 1e-300)
    shown, hidden = [], []
    for lim in lims:
        (shown if lo - 0.25 * span <= lim <= hi + 0.25 * span else hidden).append(lim)
    for i, lim in enumerate(shown):
        ax.axhline(lim, ls=":", color="k", lw=0.8, label="saturation" if i == 0 else None)
    top = max([hi] + shown)
    bottom = min([lo] + shown)
    pad = 0.06 * max(top - bottom, span)
    ax.set_ylim(bottom - pad, top + pad)
    if hidden:
        ax.plot([], [], ls=":", color="k", lw=0.8,
                label="saturation " + ", ".join(f"{v:g}" for v in sorted(hidden)) + " (off scale)")
    ax.set_ylabel(ulab)
    ax.set_title("(c) control input", loc="left", fontsize=10)


def _twisting_inset(bx, trace, ts):
    """A zoom of a sign-switching first stage's input (twisting, super-twisting), whose switching at
    every few steps fills the panel as a solid band: 30 samples just before the hand-over."""
    desc = trace.description if hasattr(trace, "description") else {}
    sched = desc.get("schedule") or []
    first = desc.get(sched[0]["controller"], {}) if sched else {}
    if first.get("type") not in ("twisting", "super-twisting") or ts is None:
        return False
    t, u = trace["t"], trace["u"]
    k = int(np.searchsorted(t, ts))
    lo = max(0, k - 31)
    if k - lo < 5:
        return False
    ins = bx.inset_axes([0.58, 0.62, 0.4, 0.33])
    ins.step(t[lo:k], u[lo:k], where="post", lw=0.9, color="C2")
    ins.set_title(f"{first['type']}: u over the last {k - lo} rows before t = {ts:g}", fontsize=7)
    ins.tick_params(labelsize=6)
    ins.grid(True, alpha=0.3)
    return True


def plot_trace(trace, path: Optional[str | os.PathLike] = None, *, title: Optional[str] = None, dpi: int = 120):
    """The chapter's figure for a trace, with the tracking error between its two panels:
    (a) output and reference, (b) the error, (c) control input.

    Parameters
    ----------
    trace : Trace
        From :func:`frictionctl.run` or :func:`frictionctl.read_trace`.
    path : path-like, optional
        Where to save the figure (format from the extension). Nothing is saved when omitted.
    title : str, optional
        Figure title; defaults to the scenario name ("" for none).
    dpi : int
        Resolution when saving.

    Returns
    -------
    matplotlib.figure.Figure
        With three axes: ``fig.axes[0]`` output vs reference, ``fig.axes[1]`` the error ``e``
        (``|e|`` on a log scale when it spans more than two decades), ``fig.axes[2]`` the input,
        scaled to ``u``, with the saturation limits dotted where they fall in that range, and, when
        a twisting or super-twisting stage hands over, an inset of its switching input just before
        the hand-over. The switch-on time is dashed on every panel and named above panel (a),
        outside the curves.
    """
    plt = _pyplot()
    ylab, ulab = _LABELS.get(trace.scenario or "", ("output $x_1$", "input $u$"))
    fig, (ax, ex, bx) = plt.subplots(3, 1, figsize=(8, 8), sharex=True, constrained_layout=True,
                                     gridspec_kw={"height_ratios": [3, 2, 2]})
    t = trace["t"]
    ax.plot(t, trace["x1"], lw=1.2, label="$x_1$ (output)")
    ax.plot(t, trace["r"], "--", lw=1.0, label="$x_{1,ref}$ (reference)")
    ax.set_ylabel(ylab)
    ax.set_title("(a) output and reference", loc="left", fontsize=10)
    e = trace["e"] if "e" in trace else trace["x1"] - trace["r"]
    _error_panel(ex, t, e)
    _input_panel(bx, t, trace["u"], _limits(trace), ulab)
    bx.set_xlabel("time $t$ [s]")
    ts = trace.solver.get("switch_time")
    inset = _twisting_inset(bx, trace, ts)
    if ts is not None:
        for a in (ax, ex, bx):
            a.axvline(ts, color="0.4", ls="--", lw=0.8)
        # named in the title row, right-aligned: it never covers a curve
        ax.set_title(f"controller switched at t = {ts:g} (dashed)", loc="right", fontsize=8, color="0.3")
    for a in (ax, ex, bx):
        a.grid(True, alpha=0.3)
        a.legend(loc="lower right" if (a is bx and inset) else "best", fontsize=8)
    fig.suptitle((trace.scenario or "trace") if title is None else title)  # "": no title
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def _velocity_unit(vmax: float):
    """(factor, unit) that puts vmax in [1, 1000) of m/s, mm/s or um/s."""
    for scale, unit in ((1.0, "m/s"), (1e3, "mm/s"), (1e6, r"$\mu$m/s")):
        if vmax * scale >= 1.0:
            return scale, unit
    return 1e6, r"$\mu$m/s"


def _presliding_length(params: dict) -> float:
    """The displacement over which a dynamic model's force builds up after a reversal: level /
    stiffness (Fs / sigma0), or for the element models (Maxwell-slip, GMS) the largest element's
    slip displacement W_i / k_i or alpha_i Fs / k_i."""
    if "k" in params:
        k = np.asarray(params["k"], dtype=float)
        level = np.asarray(params["W"], dtype=float) if "W" in params else np.asarray(params["alpha"]) * params["Fs"]
        return float(np.max(level / k))
    return params.get("Fs", params.get("Fc", 1.0)) / params.get("sigma0", 1.0)


def plot_friction(model, v=None, path: Optional[str | os.PathLike] = None, *, amplitude: Optional[float] = None,
                  period: float = 1.0, rotary: bool = False, dpi: int = 120):
    """Friction curves of a model: steady force against velocity and, for dynamic models,
    the force-displacement hysteresis loop under a sinusoidal displacement.

    Parameters
    ----------
    model : friction model
        Any of ``fc.Coulomb``, ``fc.Stribeck``, ``fc.Dahl``, ``fc.LuGre``, ``fc.StickSlip``,
        ``fc.ElastoPlastic``, ``fc.MaxwellSlip``, ``fc.Gms``.
    v : array_like, optional
        Velocities for the steady curve; default symmetric around 0, a few Stribeck velocities wide.
    path : path-like, optional
        Where to save the figure.
    amplitude : float, optional
        Displacement amplitude of the hysteresis loop; default three pre-sliding lengths (Fs / sigma0,
        or the largest element's slip displacement for MaxwellSlip and Gms).
    period : float
        Period of the displacement [s].
    rotary : bool
        The model acts on a rotation (the pendulum's, the motor's): torque in N m against angular
        velocity in rad/s and angle in rad, instead of N, m/s and m.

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
    # Velocities of a few Stribeck widths are ~1e-2 m/s: ticks in a unit that makes them short
    # numbers (mm/s, um/s), the data left in m/s.
    scale, unit = _velocity_unit(np.max(np.abs(v)) if v.size else 1.0)
    if rotary:  # the same prefixes on rad/s
        unit = unit.replace("m/s", "rad/s")
    force = "N m" if rotary else "N"
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    axes[0].xaxis.set_major_locator(MaxNLocator(nbins=6, symmetric=True))
    axes[0].xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{x * scale:.6g}".replace("-", "\u2212")))
    axes[0].set_xlabel(f"{'angular velocity' if rotary else 'velocity'} $v$ [{unit}]")
    axes[0].set_ylabel(f"steady friction {'torque ' if rotary else ''}$F_{{ss}}$ [{force}]")
    axes[0].set_title(f"{type(model).__name__}: steady state", fontsize=10)
    axes[0].axhline(0, color="k", lw=0.5)
    axes[0].axvline(0, color="k", lw=0.5)
    if dynamic:
        a = amplitude if amplitude is not None else 3.0 * _presliding_length(params)
        t = np.linspace(0.0, 3 * period, 6001)
        w = 2 * np.pi / period
        x = a * np.sin(w * t)
        vel = a * w * np.cos(w * t)
        _, F = model.response(t, vel, substeps=4)
        last = t >= period  # drop the first cycle (the virgin curve)
        axes[1].plot(x[last] * 1e6, F[last], lw=1.0)
        axes[1].set_xlabel(r"angle $x$ [$\mu$rad]" if rotary else r"displacement $x$ [$\mu$m]")
        axes[1].set_ylabel(f"friction {'torque ' if rotary else ''}$F$ [{force}]")
        axes[1].set_title("hysteresis under sinusoidal displacement", fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def _sweep_table(sweep):
    """A sweep's rows as (columns, grid keys, draw keys, ok mask, spec text): from fc.sweep's DataFrame or a
    `frictionctl sweep` CSV read with read_trace (numeric: status 0 = ok)."""
    if hasattr(sweep, "columns") and hasattr(sweep, "attrs"):
        cols = {c: np.asarray(sweep[c]) for c in sweep.columns}
        grid, draws = list(sweep.attrs.get("grid", {})), list(sweep.attrs.get("draws", {}))
        return cols, grid, draws, cols["status"] == "ok", None
    side = sweep.meta.get("sweep", {})
    cols = {c: sweep[c] for c in sweep.names}
    return cols, list(side.get("grid", {})), list(side.get("draws", {})), cols["status"] == 0, side.get("spec") or None


def _spec_limit(spec: Optional[str], metric: str) -> Optional[float]:
    for op in ("<=", ">=", "<", ">"):
        if spec and op in spec:
            name, value = (x.strip() for x in spec.split(op, 1))
            return float(value) if name == metric else None
    return None


def plot_sweep(sweep, path: Optional[str | os.PathLike] = None, *, metric: str = "max_abs_error",
               spec_limit: Optional[float] = None, title: Optional[str] = None, dpi: int = 120):
    """The figure of a sweep: the metric against the varied parameter (a 1-D grid), a heat map (a 2-D
    grid), or, for a Monte Carlo, the metric against the first drawn parameter beside its histogram
    and empirical CDF.

    Parameters
    ----------
    sweep : pandas.DataFrame or Trace
        From :func:`frictionctl.sweep`, or a `frictionctl sweep` CSV read with :func:`read_trace`.
    metric : str
        The metric column to show (log scale when it spans more than two decades).
    spec_limit : float, optional
        Drawn as the pass/fail line (taken from the CLI sweep's spec when it names ``metric``).
    path, title, dpi
        As :func:`plot_trace`.

    Returns
    -------
    matplotlib.figure.Figure
        Runs that failed to run (solver failure, invalid parameters) are red crosses at the bottom of
        a scatter and are counted in the title.
    """
    plt = _pyplot()
    cols, grid, draws, ok, spec = _sweep_table(sweep)
    if metric not in cols:
        raise KeyError(f"no metric '{metric}' in the sweep; columns: {' '.join(cols)}")
    if spec_limit is None:
        spec_limit = _spec_limit(spec, metric)
    y = np.asarray(cols[metric], dtype=float)
    good = ok & np.isfinite(y)
    failed = int((~ok).sum())
    logy = bool(good.any() and y[good].min() > 0 and y[good].max() / y[good].min() > 100)
    heat = not draws and len(grid) == 2
    panels = 2 if draws or not grid else 1
    fig, axes = plt.subplots(1, panels, figsize=(8 if panels == 1 else 11, 5), constrained_layout=True, squeeze=False)
    axes = list(axes[0])
    if heat:
        from matplotlib.colors import LogNorm
        xk, yk = grid
        xs, ys = np.unique(cols[xk]), np.unique(cols[yk])
        z = np.full((len(ys), len(xs)), np.nan)  # failed runs stay blank
        for a, b, v, g in zip(cols[xk], cols[yk], y, good):
            if g:
                z[np.searchsorted(ys, b), np.searchsorted(xs, a)] = v
        im = axes[0].pcolormesh(xs, ys, z, shading="nearest", norm=LogNorm() if logy else None, cmap="viridis")
        fig.colorbar(im, ax=axes[0], label=metric)
        axes[0].set_xlabel(xk)
        axes[0].set_ylabel(yk)
        if spec_limit is not None and np.isfinite(z).sum() > 3:
            axes[0].contour(xs, ys, z, levels=[spec_limit], colors="w", linewidths=1.2)
    elif grid or draws:
        ax = axes[0]
        xk = (grid or draws)[0]
        x = np.asarray(cols[xk], dtype=float)
        if "passed" in cols:
            passed = np.asarray(cols["passed"]).astype(bool)
            ax.scatter(x[good & passed], y[good & passed], s=14, color="C2", label="passed the spec")
            ax.scatter(x[good & ~passed], y[good & ~passed], s=14, color="C1", label="failed the spec")
        else:
            ax.scatter(x[good], y[good], s=14, color="C0", label="runs")
        if failed:
            ax.scatter(x[~ok], np.full(failed, y[good].min() if good.any() else 0.0), marker="x", color="red",
                       label="failed to run")
        ax.set_xlabel(xk)
        ax.set_ylabel(metric)
        if logy:
            ax.set_yscale("log")
        if spec_limit is not None:
            ax.axhline(spec_limit, color="0.3", ls="--", lw=1.0, label=f"spec {spec_limit:g}")
        ax.legend(fontsize=8, loc="best")
        ax.grid(True, alpha=0.3)
    if panels == 2 and not heat:
        hx = axes[-1]
        cx = hx.twinx()
        v = np.sort(y[good])
        if v.size:
            if logy:
                # 10**log10(x) may round below x: pin the outer edges, so no run falls outside
                bins = np.logspace(np.log10(v[0]), np.log10(v[-1]), 30)
                bins[0], bins[-1] = v[0], v[-1]
            else:
                bins = 30
            hx.hist(v, bins=bins, color="C0", alpha=0.6)
            cx.step(v, np.arange(1, v.size + 1) / v.size, where="post", color="C3")
            if logy:
                hx.set_xscale("log")
        hx.set_xlabel(metric)
        hx.set_ylabel("runs (histogram)")
        cx.set_ylabel("fraction of runs at or below (CDF)", color="C3")
        cx.set_ylim(0, 1.02)
        if spec_limit is not None:
            hx.axvline(spec_limit, color="0.3", ls="--", lw=1.0)
        hx.grid(True, alpha=0.3)
    fig.suptitle((f"sweep of {len(y)} runs" + (f", {failed} failed to run" if failed else "")) if title is None
                 else title)  # "": no title
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig
