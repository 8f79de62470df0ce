"""Friction identification: fit a friction model's parameters to measured data.

Three kinds of experiment, one function::

    fit = fc.identify("curve.csv", model="stribeck", experiment="steady")         # v, F pairs
    fit = fc.identify("ramp.csv", model="lugre", experiment="breakaway",           # t, v or x, F
                      fixed=steady_fit)
    fit = fc.identify("run.csv", model="lugre", experiment="trajectory",           # t, x and/or v, u
                      plant=fc.CoulombMass(m=1.0), initial=fit)

- ``steady``: one row per steady sliding velocity, the model's steady curve ``steady_force(v)``.
- ``presliding`` / ``breakaway``: a time series of the motion (``v``, or ``x`` differentiated) and
  the friction force; the model's internal state is integrated along the measured motion by the
  friction class's own ``response(t, v, z0, substeps)`` (the exact exponential-midpoint scheme).
- ``trajectory``: the plant's position and/or velocity under a measured input, simulated by the
  compiled loop (``fc.simulate``) with controller ``none`` and the input as a ``table`` signal.

The parameters are found by ``scipy.optimize.least_squares`` within each parameter's allowed range
(the ranges ``fc.describe`` lists). The result carries standard errors and 95 % intervals from the
Jacobian of the residuals; parameters the data cannot determine are named in an
:class:`UnidentifiableError` instead of being returned with meaningless values.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import re
import warnings
from functools import lru_cache
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = ["identify", "FrictionFit", "IdentificationError", "UnidentifiableError", "read_data", "MODELS",
           "EXPERIMENTS"]

MODELS = ("coulomb", "stribeck", "lugre", "dahl", "stick-slip")
EXPERIMENTS = ("steady", "presliding", "breakaway", "trajectory")

_CLASSES = {"coulomb": "Coulomb", "stribeck": "Stribeck", "lugre": "LuGre", "dahl": "Dahl", "stick-slip": "StickSlip"}

# Parameters that are not in the equation an experiment fits (so no data of that kind can determine
# them). They are reported as `undetermined` and left out of fit.json.
_NOT_IN_STEADY = {"coulomb": ("Fs", "dv"), "stribeck": (), "lugre": ("sigma0", "sigma1", "vd"),
                  "dahl": ("sigma0", "delta"), "stick-slip": ("beta1", "beta2", "beta3", "dv")}
# Switches of the model rather than physical constants (LuGre's vd = inf and the band dv = 0: off):
# held at their value unless asked for.
_OPTIONS = {"coulomb": ("dv",), "lugre": ("vd",), "stick-slip": ("dv",)}
# Cross-field rules of validate(): the first name is >= the sum of the others.
_ORDER = {"coulomb": [("Fs", ("Fc",))], "stribeck": [("Fs", ("Fc",))], "lugre": [("Fs", ("Fc",))],
          "dahl": [], "stick-slip": [("tau_st", ("tau_c", "beta1"))]}
# What kind of quantity each parameter is: its natural scale in the data and the hint for more data.
_KIND = {
    "Fc": "force", "Fs": "force", "tau_st": "force", "tau_c": "force", "beta1": "force",
    "Fv": "viscous", "sigma2": "viscous", "k_vis": "viscous", "sigma1": "damping",
    "vs": "velocity", "vd": "velocity", "dv": "velocity", "T0": "slowness",
    "ds": "exponent", "delta": "exponent", "sigma0": "stiffness", "beta2": "wavenumber", "beta3": "angle",
}
_HINTS = {
    "Fs": "motion from rest or velocities at and below the Stribeck velocity",
    "tau_st": "motion from rest or velocities near zero",
    "vs": "several velocities across the Stribeck drop",
    "ds": "several velocities across the Stribeck drop",
    "T0": "several velocities across the Stribeck drop",
    "tau_c": "velocities well above the Stribeck drop",
    "Fc": "sliding at velocities well above the Stribeck velocity",
    "Fv": "a wider range of sliding velocities", "sigma2": "a wider range of sliding velocities",
    "k_vis": "a wider range of sliding velocities",
    "sigma0": "pre-sliding motion (displacements well below Fs/sigma0, resolved by the sensor)",
    "sigma1": "faster pre-sliding motion (sigma1 v comparable to sigma0 z)",
    "delta": "pre-sliding motion up to a large fraction of Fc",
    "beta1": "sliding over several periods of the position term",
    "beta2": "sliding over several periods of the position term",
    "beta3": "sliding over several periods of the position term",
    "vd": "pre-sliding and sliding at velocities around vd", "dv": "stick phases resolved in time",
}


class IdentificationError(ValueError):
    """Data or arguments that cannot be fitted; the message is one line naming the column or field."""


class UnidentifiableError(IdentificationError):
    """The data do not determine some parameters; ``names`` lists them."""

    def __init__(self, message: str, names: Sequence[str]):
        super().__init__(message)
        self.names = list(names)


def _scipy():
    try:
        from scipy import optimize, stats
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] != "scipy":
            raise
        raise ImportError('fc.identify needs scipy, which is not installed: pip install "frictionctl[identify]" '
                          "(or pip install scipy)") from None
    return optimize, stats


# ---- parameters: names, ranges, constraints --------------------------------------------------

def _model_name(model: Any) -> str:
    if isinstance(model, str):
        name = model.strip().lower().replace("_", "-")
        if name == "stickslip":
            name = "stick-slip"
        if name not in MODELS:
            import difflib
            close = difflib.get_close_matches(name, MODELS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise IdentificationError(f"model: unknown friction model '{model}'{hint}; one of {', '.join(MODELS)}")
        return name
    for key, cls in _CLASSES.items():
        if type(model).__name__ == cls and type(model).__module__ == _core.__name__:
            return key
    raise IdentificationError(f"model: expected one of {', '.join(MODELS)} or a friction model object, got {model!r}")


def _parse_range(text: str) -> Tuple[float, float, bool, bool]:
    m = re.fullmatch(r"\s*([\[(])\s*([^,]+),\s*([^\])]+)([\])])\s*", text)
    if not m:
        return -math.inf, math.inf, True, True
    return float(m.group(2)), float(m.group(3)), m.group(1) == "(", m.group(4) == ")"


@lru_cache(maxsize=None)
def _fields(model: str) -> Tuple[Tuple[str, float, float, bool, bool, str, str], ...]:
    """(name, lo, hi, lo_open, hi_open, unit, doc) of each parameter, from the loop description's
    reflection of the C++ Params struct (what ``fc.describe`` lists)."""
    cls = getattr(_core, _CLASSES[model])
    desc = json.loads(_core._describe(json.dumps({"plant": {"type": "coulomb-mass"}, "friction": {"model": model}}), True))
    out = []
    for f in desc["parameters"]["friction"]:
        if f["name"] == "model":
            continue
        lo, hi, lo_open, hi_open = _parse_range(f["range"])
        out.append((f["name"], lo, hi, lo_open, hi_open, f.get("unit", ""), f.get("doc", "")))
    names = [f[0] for f in out]
    assert names == list(cls().params), (names, list(cls().params))
    return tuple(out)


def _range_text(f) -> str:
    name, lo, hi, lo_open, hi_open = f[:5]
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def _json_numbers(values: Mapping[str, float]) -> Dict[str, Optional[float]]:
    """Parameter values as JSON takes them: an infinity (LuGre's vd = inf) as None, JSON's null."""
    return {k: (None if math.isinf(v) else float(v)) for k, v in values.items()}


def _defaults(model: str) -> Dict[str, float]:
    return dict(getattr(_core, _CLASSES[model])().params)


def _make(model: str, values: Mapping[str, float]):
    return getattr(_core, _CLASSES[model])(**{k: float(v) for k, v in values.items()})


def _values_of(obj: Any, what: str, model: str) -> Dict[str, float]:
    """Parameter values from a dict, a FrictionFit or a friction model object, checked by name and range."""
    if obj is None:
        return {}
    if isinstance(obj, FrictionFit):
        if obj.model != model:
            raise IdentificationError(f"{what}: a fit of model '{obj.model}', not '{model}'")
        return dict(obj.params)
    if hasattr(obj, "params") and type(obj).__module__ == _core.__name__:
        if _model_name(obj) != model:
            raise IdentificationError(f"{what}: a {type(obj).__name__} model, not '{model}'")
        return dict(obj.params)
    if not isinstance(obj, Mapping):
        raise IdentificationError(f"{what}: expected a dict of parameter values or an earlier fit, got {type(obj).__name__}")
    fields = {f[0]: f for f in _fields(model)}
    out = {}
    for k, v in obj.items():
        if k == "model":
            if _model_name(v) != model:
                raise IdentificationError(f"{what}.model = '{v}': the fit is of model '{model}'")
            continue
        if k not in fields:
            import difflib
            close = difflib.get_close_matches(str(k), list(fields), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise IdentificationError(f"{what}.{k}: model '{model}' has no parameter '{k}'{hint}; parameters: "
                                      f"{', '.join(fields)}")
        f = fields[k]
        # a number, or the infinity a field admits (LuGre's vd = inf: sigma1 constant), which a
        # description and fit.json write as null
        admits_inf = math.isinf(f[2]) and not f[4]
        if v is None and admits_inf:
            v = math.inf
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not (
                math.isfinite(float(v)) or (admits_inf and float(v) == math.inf)):
            raise IdentificationError(f"{what}.{k}: expected a finite number{' or inf' if admits_inf else ''}, got {v!r}")
        x = float(v)
        if x < f[1] or x > f[2] or (f[3] and x == f[1]) or (f[4] and x == f[2]):
            raise IdentificationError(f"{what}.{k} = {x:g}: outside the allowed range {_range_text(f)}")
        out[k] = x
    return out


# ---- data ------------------------------------------------------------------------------------

class _Data:
    """Named float columns with where each row came from (for one-line messages)."""

    def __init__(self, cols: Dict[str, np.ndarray], source: str, first_line: Optional[int]):
        self.cols = cols
        self.source = source
        self.first_line = first_line  # CSV: the file line of row 0; None: rows are counted from 0

    def where(self, i: int) -> str:
        return f"line {i + self.first_line}" if self.first_line is not None else f"row {i}"

    def __len__(self) -> int:
        return len(next(iter(self.cols.values()))) if self.cols else 0


def read_data(path: Union[str, os.PathLike]) -> Dict[str, np.ndarray]:
    """Reads a data CSV (a header row of column names, then numbers; an empty field is a missing
    value, NaN) into a dict of float arrays. Errors are one line naming the file, line and column."""
    return dict(_read_csv(os.fspath(path)).cols)


def _read_csv(path: str) -> _Data:
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise IdentificationError(f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise IdentificationError(f"{path}: not a text CSV file") from None
    if not rows or not any(c.strip() for c in rows[0]):
        raise IdentificationError(f"{path}: empty (expected a header row of column names, then numbers)")
    names = [c.strip() for c in rows[0]]
    for j, n in enumerate(names):
        if not n:
            raise IdentificationError(f"{path} line 1: column {j + 1} has no name")
        if names.index(n) != j:
            raise IdentificationError(f"{path} line 1: column name '{n}' appears twice")
    data: List[List[float]] = []
    for k, row in enumerate(rows[1:]):
        line = k + 2
        if not row or all(not c.strip() for c in row):
            if k + 1 == len(rows) - 1:
                continue
            raise IdentificationError(f"{path} line {line}: an empty line inside the data")
        if len(row) != len(names):
            raise IdentificationError(f"{path} line {line}: {len(row)} fields, the header has {len(names)}")
        vals = []
        for j, c in enumerate(row):
            c = c.strip()
            if c == "" or c.lower() in ("nan", "na", "null"):
                vals.append(math.nan)
                continue
            try:
                vals.append(float(c))
            except ValueError:
                raise IdentificationError(f"{path} line {line}, column '{names[j]}': '{c[:40]}' is not a number") from None
        data.append(vals)
    arr = np.array(data, dtype=float).reshape(len(data), len(names))
    return _Data({n: arr[:, j].copy() for j, n in enumerate(names)}, path, 2)


def _as_data(data: Any) -> _Data:
    if isinstance(data, _Data):
        return data
    if isinstance(data, (str, os.PathLike)):
        return _read_csv(os.fspath(data))
    from .trace import Trace
    if isinstance(data, Trace):
        return _Data({n: np.asarray(data[n], float) for n in data.names}, "trace", None)
    if hasattr(data, "columns") and hasattr(data, "to_numpy") and not isinstance(data, Mapping):  # pandas
        cols = {}
        if getattr(data.index, "name", None) and data.index.name not in data.columns:
            cols[str(data.index.name)] = np.asarray(data.index, dtype=float)
        for c in data.columns:
            cols[str(c)] = np.asarray(data[c], dtype=float)
        return _Data(cols, "data", None)
    from .experiments import Experiment
    if isinstance(data, Experiment):
        return _Data({k: np.asarray(v, float) for k, v in data.data.items()}, data.name, None)
    if isinstance(data, np.ndarray) and data.dtype.names:
        return _Data({n: np.asarray(data[n], float) for n in data.dtype.names}, "data", None)
    if isinstance(data, Mapping):
        cols = {}
        n = None
        for k, v in data.items():
            a = np.asarray(v, dtype=float).ravel()
            if n is not None and a.size != n:
                raise IdentificationError(f"data: column '{k}' has {a.size} values, the others {n}")
            n = a.size
            cols[str(k)] = a
        return _Data(cols, "data", None)
    raise IdentificationError(f"data: expected a CSV path, a dict of columns, a pandas DataFrame or an fc.Trace, "
                              f"got {type(data).__name__}")


def _columns(d: _Data, needed: Sequence[str], optional: Sequence[str], alias: Mapping[str, str],
             why: str) -> Dict[str, np.ndarray]:
    """The columns an experiment uses, checked: present, same length, no NaN, finite."""
    out = {}
    for name in list(needed) + list(optional):
        col = alias.get(name, name)
        trace_name = {"x": "x1", "v": "x2"}.get(name)
        if col not in d.cols and name not in alias and trace_name in d.cols:
            col = trace_name  # a trace of the compiled loop: x1, x2
        if col in d.cols:
            out[name] = d.cols[col]
        elif name in needed:
            have = ", ".join(d.cols) or "none"
            raise IdentificationError(f"{d.source}: no column '{col}' ({why}); columns: {have}")
    if not out:
        return out
    bad = np.zeros(len(next(iter(out.values()))), dtype=bool)
    for a in out.values():
        bad |= ~np.isfinite(a)
    if bad.any():
        i = int(np.argmax(bad))
        col = next(alias.get(k, k) for k, a in out.items() if not np.isfinite(a[i]))
        kind = "NaN or missing" if any(np.isnan(a[i]) for a in out.values()) else "infinite"
        raise IdentificationError(f"{d.source}: {int(bad.sum())} row(s) with {kind} values (first: {d.where(i)}, "
                                  f"column '{col}'); remove or fill them")
    return out


def _check_time(d: _Data, t: np.ndarray, name: str) -> None:
    dt = np.diff(t)
    if dt.size and not (dt > 0).all():
        i = int(np.argmax(~(dt > 0))) + 1
        raise IdentificationError(f"{d.source}: column '{name}' is not strictly increasing at {d.where(i)} "
                                  f"({name} = {t[i]:.9g} after {t[i - 1]:.9g}); sort the rows or remove repeated times")


def _check_count(d: _Data, n: int, names: Sequence[str]) -> None:
    need = max(10, 2 * len(names))
    if n < need:
        raise IdentificationError(f"{d.source}: too few points: {n} row(s); fitting {len(names)} parameter(s) "
                                  f"({', '.join(names)}) needs at least {need}")


def _check_sign_change(d: _Data, v: np.ndarray, vname: str, names: Sequence[str]) -> None:
    asked = [n for n in names if n in ("Fs", "tau_st")]
    if not asked:
        return
    s = np.sign(v)
    if s.min() == s.max():
        side = "> 0" if s[0] > 0 else "< 0"
        raise IdentificationError(
            f"{asked[0]}: the velocity never changes sign in {d.source} (column '{vname}' is {side} in every row), so "
            f"no break-away from rest is observed; record the motion from rest or through a reversal, or fix "
            f"{asked[0]} (fixed={{'{asked[0]}': ...}})")


# ---- the result ------------------------------------------------------------------------------

class FrictionFit:
    """What :func:`identify` returns: the fitted friction parameters with their uncertainty.

    Attributes
    ----------
    model, experiment : str
    params : dict
        Every parameter the fit determines or was given: the estimates, the ``fixed`` values and the
        options held (``held``). This is the ``friction`` section written by :meth:`to_json`.
    estimates, stderr : dict
        The fitted parameters and their standard errors (from the Jacobian of the residuals at the
        solution, scaled by the residual variance).
    intervals : dict
        95 % confidence intervals ``(lo, hi)`` (Student t on the residual degrees of freedom),
        clipped to each parameter's allowed range.
    fixed, held : dict
        Parameters given by the caller, and model switches held at their value (LuGre's ``vd``:
        inf = off; the Karnopp band ``dv``: 0 = off).
    undetermined : list of str
        Parameters this kind of experiment cannot determine at all (they do not enter its
        equation, e.g. LuGre's sigma0 in steady sliding). They are not in ``params`` nor in fit.json.
    residual_rms : float
        RMS of the residuals in the data's unit (the force; for a trajectory the position, or the
        velocity if no position was given).
    channel_rms : dict
        The residual RMS of each fitted channel (``F``; or ``x`` and ``v``).
    condition : float
        Condition number of the Jacobian with each column scaled by its parameter's magnitude.
    correlation : ndarray
        Correlation matrix of the estimates, in the order of ``estimates``.
    n, dof : int
        Number of residuals and residual degrees of freedom.
    initial_state : dict
        For a trajectory: the initial position ``x10`` and velocity ``x20``, fitted with the
        parameters (the first samples are as noisy as the others).
    weights : dict
        For a trajectory: the noise level each channel's residuals were divided by (``x``, ``v``),
        as given or estimated; empty for the other experiments.
    weights_estimated : list of str
        The channels whose level was estimated from the residuals (those ``weights`` left out).
    warnings : list of str
    """

    def __init__(self, **kw: Any):
        self.__dict__.update(kw)

    # -- views ----------------------------------------------------------------------------
    @property
    def section(self) -> dict:
        """The loop description's ``friction`` section: ``{"model": ..., parameters...}``."""
        # JSON has no inf: an infinite value (LuGre's vd: sigma1 constant) is null, as the library writes it
        return {"model": self.model, **_json_numbers(self.params)}

    def friction(self, **missing: float):
        """The fitted model as an object (``fc.LuGre(...)``). Parameters the experiment did not
        determine must be given (``fit.friction(sigma0=1e5, sigma1=316)``)."""
        values = dict(self.params)
        values.update(missing)
        lacking = [n for n in self.undetermined if n not in values]
        if lacking:
            raise UnidentifiableError(
                f"{', '.join(lacking)}: not determined by {self.experiment} data; give them: "
                f"fit.friction({', '.join(f'{n}=...' for n in lacking)})", lacking)
        return _make(self.model, values)

    def apply(self, loop: Any):
        """A copy of a loop (fc.Loop, description dict or preset name) with this fit as its friction."""
        from .loop import Loop
        if isinstance(loop, str):
            loop = Loop.preset(loop)
        elif isinstance(loop, dict):
            loop = Loop.from_description(loop)
        out = Loop.from_description(loop.description)
        return out.update({"friction": self.section})

    def table(self) -> str:
        """The parameters as a text table: estimate, standard error, 95 % interval."""
        units = {f[0]: f[5] for f in _fields(self.model)}
        rms = ", ".join(f"{c} {v:.4g}" for c, v in self.channel_rms.items())
        lines = [f"{self.model} from {self.experiment} data ({self.source}): {self.n} residuals, "
                 f"residual rms {rms}, condition {self.condition:.3g}",
                 f"  {'parameter':<10} {'estimate':>13} {'std error':>11}   {'95 % interval':<29} unit"]
        for k, v in self.estimates.items():
            lo, hi = self.intervals[k]
            lines.append(f"  {k:<10} {v:>13.6g} {self.stderr[k]:>11.3g}   [{lo:.6g}, {hi:.6g}]".ljust(68) +
                         f" {units.get(k, '')}")
        for k, v in self.fixed.items():
            lines.append(f"  {k:<10} {v:>13.6g} {'fixed':>11}".ljust(68) + f" {units.get(k, '')}")
        for k, v in self.held.items():
            lines.append(f"  {k:<10} {v:>13.6g} {'held':>11}   (a model switch, not fitted)".ljust(68) +
                         f" {units.get(k, '')}")
        if self.initial_state:
            lines.append("  initial state, fitted with them: " +
                         ", ".join(f"{k} = {v:.6g}" for k, v in self.initial_state.items()))
        if self.undetermined:
            lines.append(f"  not determined by {self.experiment} data (left out of fit.json): "
                         f"{', '.join(self.undetermined)}")
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        est = ", ".join(f"{k}={v:.4g}+-{self.stderr[k]:.2g}" for k, v in self.estimates.items())
        return f"<FrictionFit {self.model} ({self.experiment}): {est}; rms {self.residual_rms:.3g}>"

    def __str__(self) -> str:
        return self.table()

    def summary(self) -> str:
        """One line: what was fitted from what, how well, and what is missing."""
        s = (f"friction identified by frictionctl from {self.source} ({self.model}, {self.experiment} experiment): "
             f"residual rms {', '.join(f'{c} {v:.4g}' for c, v in self.channel_rms.items())} over {self.n} residuals, "
             f"condition {self.condition:.3g}")
        if self.undetermined:
            s += f"; not determined (the loop keeps its own): {', '.join(self.undetermined)}"
        return s

    def to_dict(self) -> dict:
        """Everything as JSON-ready data: the section, estimates, errors, intervals, statistics."""
        return {
            "model": self.model, "experiment": self.experiment, "source": self.source,
            "friction": self.section,
            "estimates": dict(self.estimates), "stderr": dict(self.stderr),
            "intervals": {k: list(v) for k, v in self.intervals.items()},
            "fixed": _json_numbers(self.fixed), "held": _json_numbers(self.held), "undetermined": list(self.undetermined),
            "residual_rms": self.residual_rms, "channel_rms": dict(self.channel_rms), "condition": self.condition, "n": self.n, "dof": self.dof,
            "correlation": np.asarray(self.correlation).tolist(), "nfev": self.nfev, "warnings": list(self.warnings),
            "weights": dict(self.weights), "weights_estimated": list(self.weights_estimated),
        }

    def to_json(self, path: Union[str, os.PathLike, None] = None) -> str:
        """The fit as a loop configuration: ``{"summary": ..., "friction": {...}}``.

        ``frictionctl run PRESET --config fit.json`` and ``fc.run(PRESET, friction=fit.section)``
        run with it; parameters not determined are left out, so the loop keeps its own values for
        them. The file is written atomically (a failure leaves no half-written file).
        """
        text = json.dumps({"summary": self.summary(), "friction": self.section}, indent=2) + "\n"
        if path is not None:
            _core._write_text(os.fspath(path), text)
        return text

    # -- predictions and the figure -------------------------------------------------------
    def predict(self, **inputs: Any) -> np.ndarray:
        """The fitted model's output for new inputs: ``v=`` (steady), ``t=, v=`` (presliding,
        breakaway) or the data's inputs when none are given."""
        return self._predict(self._theta_full(), **inputs)

    def _theta_full(self) -> Dict[str, float]:
        return dict(self._work, **self.params, **self._nuisance)

    def plot(self, path: Union[str, os.PathLike, None] = None, *, title: Optional[str] = None, dpi: int = 120):
        """Data against the fitted model, and the residuals. Saved to ``path`` if given; returns the figure."""
        from .plot import _pyplot
        plt = _pyplot()
        d = self._inputs
        if self.experiment == "steady":
            fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
            v, F = d["v"], d["F"]
            th = self._theta_full()
            av = np.abs(v)
            logx = float(av.min()) > 0 and float(av.max()) > 30 * float(av.min())
            if logx:  # a Stribeck curve over decades: |F| against |v|, each direction
                grid = np.geomspace(float(av.min()), float(av.max()), 800)
                for sgn, mk, col, lab in ((1, "o", "C0", "v > 0"), (-1, "s", "C2", "v < 0")):
                    m = np.sign(v) == sgn
                    if not m.any():
                        continue
                    a.plot(av[m], sgn * F[m], mk, ms=4, color=col, mfc="none" if sgn < 0 else col, label=f"data, {lab}")
                    a.plot(grid, sgn * self._predict(th, v=sgn * grid), "-", color="C3" if sgn > 0 else "C1", lw=1.2,
                           label=f"fitted, {lab}")
                    b.plot(av[m], self._residuals_full[m], mk, ms=3.5, color=col, mfc="none" if sgn < 0 else col)
                for ax in (a, b):
                    ax.set_xscale("log")
                a.set_ylabel("friction force |F|")
                b.set_xlabel("sliding speed |v|")
            else:
                grid = np.linspace(float(v.min()), float(v.max()), 2001)
                a.plot(v, F, "o", ms=3.5, color="C0", label="data")
                a.plot(grid, self._predict(th, v=grid), "-", color="C3", lw=1.3, label="fitted model")
                a.set_ylabel("friction force F")
                b.plot(v, self._residuals_full, "o", ms=3, color="C0")
                b.set_xlabel("velocity v")
            b.axhline(0, color="k", lw=0.6)
            b.set_ylabel("residual")
            a.legend(loc="best", fontsize=9)
            a.set_title("(a) steady friction curve", loc="left", fontsize=10)
            b.set_title("(b) residuals", loc="left", fontsize=10)
        elif self.experiment in ("presliding", "breakaway"):
            fig, (a, b, c) = plt.subplots(3, 1, figsize=(7, 8), gridspec_kw={"height_ratios": [2, 2, 1.2]})
            t, F = d["t"], d["F"]
            Fm = self._predict(self._theta_full())
            a.plot(t, F, lw=0.6, color="C0", label="data")
            a.plot(t, Fm, lw=1.1, color="C3", label="fitted model")
            a.set_xlabel("t [s]")
            a.set_ylabel("friction force F")
            a.legend(loc="best", fontsize=9)
            a.set_title("(a) force over time", loc="left", fontsize=10)
            x = d["x"] if "x" in d else _cumtrapz(d["v"], t)
            b.plot(x, F, lw=0.6, color="C0")
            b.plot(x, Fm, lw=1.1, color="C3")
            b.set_xlabel("displacement x")
            b.set_ylabel("F")
            b.set_title("(b) force against displacement", loc="left", fontsize=10)
            c.plot(t, self._residuals_full, lw=0.5, color="C0")
            c.axhline(0, color="k", lw=0.6)
            c.set_xlabel("t [s]")
            c.set_ylabel("residual")
            c.set_title("(c) residuals", loc="left", fontsize=10)
        else:
            chans = [c for c in ("x", "v") if c in d]
            fig, axes = plt.subplots(len(chans) + 1, 1, figsize=(7, 3 + 2.4 * len(chans)), sharex=True)
            sim = self._predict(self._theta_full())
            labels = {"x": "position x", "v": "velocity v"}
            for k, (ax, ch) in enumerate(zip(axes, chans)):
                ax.plot(d["t"], d[ch], lw=0.6, color="C0", label="data")
                ax.plot(d["t"], sim[ch], lw=1.1, color="C3", label="simulated, fitted model")
                ax.set_ylabel(labels[ch])
                ax.set_title(f"({'abc'[k]}) {labels[ch]}", loc="left", fontsize=10)
                ax.legend(loc="best", fontsize=9)
            r = self._residuals_full
            ax = axes[-1]
            n = len(d["t"])
            for j, ch in enumerate(chans):
                ax.plot(d["t"], r[j * n:(j + 1) * n], lw=0.5, label=f"{ch} (weighted)")
            ax.axhline(0, color="k", lw=0.6)
            ax.set_xlabel("t [s]")
            ax.set_ylabel("residual / noise")
            ax.legend(loc="best", fontsize=9)
            ax.set_title(f"({'abc'[len(chans)]}) weighted residuals", loc="left", fontsize=10)
        fig.suptitle(title or f"{self.model} fitted to {self.experiment} data", fontsize=11)
        fig.tight_layout()
        if path is not None:
            fig.savefig(os.fspath(path), dpi=dpi)
        return fig


def _cumtrapz(v: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])


# ---- the fitting machinery -------------------------------------------------------------------

class _Problem:
    """Maps the fitted parameters to internal coordinates with box bounds (the cross-field rules
    Fs >= Fc and tau_st >= tau_c + beta1 become excesses >= 0), normalised to order one."""

    def __init__(self, model: str, names: List[str], base: Dict[str, float], scale: Dict[str, float]):
        self.model, self.names, self.base = model, names, dict(base)
        fields = {f[0]: f for f in _fields(model)}
        for n in names:  # nuisance parameters (a trajectory's initial state): unbounded
            fields.setdefault(n, (n, -math.inf, math.inf, True, True, "", ""))
        self.excess: Dict[str, Tuple[str, ...]] = {}
        upper: Dict[str, float] = {}
        for top, parts in _ORDER[model]:
            free = [p for p in parts if p in names]
            if top in names:
                self.excess[top] = parts
            elif free:
                if len(free) > 1:
                    raise IdentificationError(f"{top} is fixed while {', '.join(free)} are fitted: the rule "
                                              f"{top} >= {' + '.join(parts)} cannot be kept by bounds; fix one of "
                                              f"{', '.join(free)} too")
                rest = sum(base[p] for p in parts if p not in names)
                upper[free[0]] = base[top] - rest
        lb, ub = [], []
        for n in names:
            f = fields[n]
            if n in self.excess:
                lo, hi = 0.0, math.inf
            else:
                lo, hi = f[1], min(f[2], upper.get(n, math.inf))
            lb.append(lo)
            ub.append(hi)
        self.scale = np.array([scale[n] for n in names])
        self.lb = np.array(lb) / self.scale
        self.ub = np.array(ub) / self.scale
        # theta = A p + c (linear); A from unit vectors
        n = len(names)
        c = self._theta_vec(np.zeros(n))
        self.A = np.column_stack([self._theta_vec(np.eye(n)[j]) - c for j in range(n)]) if n else np.zeros((0, 0))

    def _theta_vec(self, p: np.ndarray) -> np.ndarray:
        th = dict(self.base)
        for n, x in zip(self.names, p):
            th[n] = x
        for top, parts in self.excess.items():
            th[top] = th[top] + sum(th[q] for q in parts)
        return np.array([th[n] for n in self.names])

    def theta(self, q: np.ndarray) -> Dict[str, float]:
        p = np.asarray(q, float) * self.scale
        vec = self._theta_vec(p)
        th = dict(self.base)
        th.update(zip(self.names, vec))
        return th

    def q_of(self, theta: Mapping[str, float]) -> np.ndarray:
        vec = np.array([theta[n] for n in self.names])
        c = self._theta_vec(np.zeros(len(self.names)))
        p = np.linalg.solve(self.A, vec - c) if len(self.names) else vec
        return p / self.scale

    def clip_q(self, q: np.ndarray) -> np.ndarray:
        """Strictly inside the bounds (least_squares needs a feasible start)."""
        q = np.array(q, float)
        for j in range(q.size):
            lo, hi = self.lb[j], self.ub[j]
            if not q[j] > lo:
                q[j] = lo + (1e-3 if math.isinf(hi) else min(1e-3, 0.5 * (hi - lo)))
            if not q[j] < hi:
                q[j] = hi - min(1e-3 * max(abs(hi), 1.0), 0.5 * (hi - lo))
        return q


def _jacobian(fun, q: np.ndarray, lb: np.ndarray, ub: np.ndarray, h: float) -> np.ndarray:
    """Central differences in the normalised coordinates; one-sided at a bound."""
    r0 = fun(q)
    J = np.empty((r0.size, q.size))
    for j in range(q.size):
        step = h * max(1.0, abs(q[j]))
        up, dn = q.copy(), q.copy()
        if q[j] + step < ub[j] and q[j] - step > lb[j]:
            up[j] += step
            dn[j] -= step
            J[:, j] = (fun(up) - fun(dn)) / (2 * step)
        elif q[j] + step < ub[j]:
            up[j] += step
            J[:, j] = (fun(up) - r0) / step
        else:
            dn[j] -= step
            J[:, j] = (r0 - fun(dn)) / step
    return J


def _typical(kind: str, d: Dict[str, np.ndarray]) -> float:
    """A parameter's natural size in these data, for the relative interval width test."""
    Fmax = float(np.max(np.abs(d["F"] if "F" in d else d["u"]))) if ("F" in d or "u" in d) else 1.0
    vmax = float(np.max(np.abs(d["v"]))) if "v" in d else 1.0
    xr = float(np.ptp(d["x"])) if "x" in d and np.ptp(d["x"]) > 0 else (vmax * float(np.ptp(d["t"])) if "t" in d else 1.0)
    Fmax = Fmax or 1.0
    vmax = vmax or 1.0
    xr = xr or 1.0
    return {"force": Fmax, "viscous": Fmax / vmax, "damping": Fmax / vmax, "velocity": vmax, "slowness": 1.0 / vmax,
            "exponent": 1.0, "stiffness": Fmax / xr, "wavenumber": 1.0 / xr, "angle": 1.0}.get(kind, 1.0)


# ---- initial guesses -------------------------------------------------------------------------

def _steady_guess(model: str, v: np.ndarray, F: np.ndarray) -> Dict[str, float]:
    a = np.abs(v)
    f = F * np.sign(v)
    order = np.argsort(a)
    a, f = a[order], f[order]
    n = a.size
    hi = slice(n // 2, n)
    if np.ptp(a[hi]) > 0:
        slope, icpt = np.polyfit(a[hi], f[hi], 1)
    else:
        slope, icpt = 0.0, float(np.median(f[hi]))
    slope = max(float(slope), 0.0)
    Fc = max(float(icpt), 1e-3 * max(float(np.max(np.abs(f))), 1e-12))
    low = f[: max(1, n // 10)]
    Fs = max(float(np.mean(low)), Fc)
    excess = f - (Fc + slope * a)
    vs = float(np.sqrt(a[0] * a[-1])) if a[0] > 0 else float(a[-1] / 100)
    if Fs > Fc:
        below = np.nonzero(excess < 0.37 * (Fs - Fc))[0]
        if below.size:
            vs = float(max(a[below[0]], a[0] if a[0] > 0 else 1e-12))
    vs = max(vs, 1e-12)
    g = {"Fc": Fc, "Fs": Fs, "vs": vs, "ds": 2.0, "Fv": slope, "sigma2": slope, "k_vis": slope,
         "tau_st": Fs, "tau_c": Fs - Fc, "T0": 1.0 / vs}
    return {k: v for k, v in g.items() if k in dict.fromkeys(f[0] for f in _fields(model))}


def _dynamic_guess(model: str, t: np.ndarray, v: np.ndarray, x: np.ndarray, F: np.ndarray) -> Dict[str, float]:
    """sigma0 (and sigma1) from the first pre-sliding stretch, F ~ sigma0 (x - x0) + c v; levels from F."""
    Fmax = float(np.max(np.abs(F))) or 1.0
    out: Dict[str, float] = {}
    pre = np.nonzero(np.abs(F) < 0.5 * Fmax)[0]
    first = pre[: np.argmax(np.diff(pre) > 1)] if pre.size > 1 and (np.diff(pre) > 1).any() else pre
    if first.size >= 3 and np.ptp(x[first]) > 0:
        X = np.column_stack([x[first] - x[first[0]], v[first], np.ones(first.size)])
        coef, *_ = np.linalg.lstsq(X, F[first], rcond=None)
        if coef[0] > 0:
            out["sigma0"] = float(coef[0])
        if coef[1] > 0:
            out["sigma1"] = float(coef[1])
    if "sigma0" not in out:
        out["sigma0"] = Fmax / max(float(np.ptp(x)), 1e-12) * 10
    sliding = np.abs(v) > 0.5 * float(np.max(np.abs(v)))
    slides = float(np.ptp(x)) > 20 * Fmax / out["sigma0"]  # moved further than bristles deflect
    if not slides:
        out.update(Fs=2.0 * Fmax, Fc=1.4 * Fmax, vs=float(np.max(np.abs(v))) or 1.0, sigma2=0.0, Fv=0.0)
    elif sliding.sum() > 3 and np.ptp(np.abs(v[sliding])) > 0:
        out.update({k: val for k, val in _steady_guess(model, v[sliding], F[sliding]).items()
                    if k in ("Fc", "sigma2", "Fv")})
    else:
        out["Fc"] = 0.8 * Fmax
    out.setdefault("Fs", Fmax)
    out["Fs"] = max(out["Fs"], out.get("Fc", Fmax))
    out.setdefault("Fc", 0.8 * Fmax)
    out["Fc"] = min(out["Fc"], out["Fs"])
    if model == "dahl":
        out["Fc"] = Fmax
        out["delta"] = 1.0
    vmax = float(np.max(np.abs(v))) or 1.0
    out.setdefault("vs", 0.05 * vmax)
    names = [f[0] for f in _fields(model)]
    return {k: val for k, val in out.items() if k in names}


# ---- identify --------------------------------------------------------------------------------

def identify(data: Any, model: Any = "lugre", experiment: Optional[str] = None, *, fixed: Any = None,
             params: Optional[Sequence[str]] = None, initial: Any = None, plant: Any = None,
             columns: Optional[Mapping[str, str]] = None, z0: float = 0.0, substeps: int = 4,
             weights: Optional[Mapping[str, float]] = None) -> FrictionFit:
    """Fits a friction model to measured data by least squares, with the parameters' uncertainty.

    Parameters
    ----------
    data : str, path, dict of arrays, pandas DataFrame, fc.Trace or an fc.experiments result
        The measurements; a CSV has a header row (``t, x, v, F, u`` as needed, see below).
    model : str or friction model object
        ``"coulomb"``, ``"stribeck"``, ``"lugre"``, ``"dahl"`` or ``"stick-slip"``, or an object
        such as ``fc.LuGre(vd=0.01)``: its switches (LuGre ``vd``, the Karnopp band ``dv``) are
        held at its values; its other parameters are what the fit estimates, and the search starts
        from the data, not from them (``initial=`` the object starts it there; the fit's
        ``warnings`` say so where the object's values are not the model's defaults).
    experiment : str, optional
        ``"steady"``: columns ``v`` and ``F``, one row per steady sliding velocity.
        ``"presliding"`` or ``"breakaway"``: a time series ``t``, ``v`` (or ``x``, differentiated)
        and ``F``; the model's state is integrated along the measured motion from ``z0``.
        ``"trajectory"``: ``t``, ``x`` and/or ``v`` and the applied force ``u`` of a ``plant``,
        simulated open loop by the compiled loop. Default: ``"steady"`` without a ``t`` column,
        ``"trajectory"`` with a ``plant``.
    fixed : dict or FrictionFit, optional
        Known parameter values, held during the fit (e.g. the static parameters of an earlier
        steady fit when fitting pre-sliding data).
    params : list of str, optional
        The parameters to fit. Default: every parameter of the experiment's equation that is not
        fixed, except model switches (LuGre ``vd``, the Karnopp band ``dv``), which are held.
    initial : dict or FrictionFit, optional
        Where the search starts (default: estimated from the data; for a trajectory, the model's
        defaults). A trajectory fit needs a start near the answer: an earlier fit is best.
    plant : plant object, dict, fc.Loop or preset name
        For ``"trajectory"``: the plant and its (known) parameters; ``coulomb-mass`` takes the
        force ``u`` as applied, ``induction-motor`` a shaft torque through its load channel.
    columns : dict, optional
        Column names of the data for ``t``, ``x``, ``v``, ``F``, ``u`` if they differ
        (``columns={"F": "force_N"}``).
    z0 : float
        Initial internal state for presliding/breakaway data (0: from rest, unloaded).
    substeps : int
        Exact integration steps per sample interval for presliding/breakaway data.
    weights : dict, optional
        For a trajectory: the noise level (> 0, in the channel's unit) of the ``x`` and ``v``
        channels; a channel left out is estimated from the residuals. The levels used are the
        fit's ``weights``, the estimated ones named in ``weights_estimated``.

    Returns
    -------
    FrictionFit

    Raises
    ------
    IdentificationError
        Bad data (missing column, NaN rows, unsorted time, too few points, ...) or arguments; one
        line naming the column or field.
    UnidentifiableError
        The data cannot determine some parameters; the message names them and what data would.
    """
    optimize, stats = _scipy()
    model_obj = None if isinstance(model, str) else model
    model = _model_name(model)
    if experiment is None:
        d0 = _as_data(data)
        if plant is not None:
            experiment = "trajectory"
        elif (columns or {}).get("t", "t") not in d0.cols:
            experiment = "steady"
        else:
            raise IdentificationError("experiment: give 'steady' (v, F pairs), 'presliding' or 'breakaway' (t, v or x, F) "
                                      "or 'trajectory' (t, x or v, u, with plant=)")
        data = d0
    exp = str(experiment).strip().lower().replace("_", "-").replace("pre-sliding", "presliding")
    if exp == "break-away":
        exp = "breakaway"
    if exp not in EXPERIMENTS:
        raise IdentificationError(f"experiment: '{experiment}' is not one of {', '.join(EXPERIMENTS)}")
    if exp in ("presliding", "breakaway") and model in ("coulomb", "stribeck", "stick-slip"):
        raise IdentificationError(f"experiment '{exp}': model '{model}' has no internal state to integrate; fit it from "
                                  f"steady data (experiment='steady') or a plant trajectory (experiment='trajectory')")
    if exp == "trajectory" and plant is None:
        raise IdentificationError("experiment 'trajectory' needs plant= (fc.CoulombMass(...), fc.InductionMotor(...), "
                                  "a plant dict or a preset name): the plant's own parameters are taken as known")
    if exp == "trajectory":
        plant = _plant_description(plant)
    if not isinstance(substeps, (int, np.integer)) or isinstance(substeps, bool) or substeps < 1:
        raise IdentificationError(f"substeps: expected an integer >= 1, got {substeps!r}")
    if isinstance(z0, bool) or not isinstance(z0, (int, float, np.integer, np.floating)) or not math.isfinite(z0):
        raise IdentificationError(f"z0: expected a finite number, got {z0!r}")
    d = _as_data(data)
    alias = dict(columns or {})
    for k in alias:
        if k not in ("t", "x", "v", "F", "u"):
            raise IdentificationError(f"columns.{k}: not a data role; roles: t, x, v, F, u")

    fixed_v = _values_of(fixed, "fixed", model)
    init_v = _values_of(initial, "initial", model)
    obj_v = _values_of(model_obj, "model", model)
    all_names = [f[0] for f in _fields(model)]
    structural = set(_NOT_IN_STEADY[model]) if exp == "steady" else set()
    if params is None:
        fit_names = [n for n in all_names if n not in fixed_v and n not in structural and n not in _OPTIONS.get(model, ())]
    else:
        if isinstance(params, str):
            params = [p.strip() for p in params.split(",") if p.strip()]
        fit_names = []
        for p in params:
            if p not in all_names:
                import difflib
                close = difflib.get_close_matches(str(p), all_names, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise IdentificationError(f"params: model '{model}' has no parameter '{p}'{hint}; parameters: "
                                          f"{', '.join(all_names)}")
            if p in fixed_v:
                raise IdentificationError(f"params: '{p}' is both fitted and fixed")
            if p not in fit_names:
                fit_names.append(p)
        absent = [p for p in fit_names if p in structural]
        if absent:
            raise UnidentifiableError(
                f"{', '.join(absent)}: not in the steady friction curve of '{model}', so steady data cannot determine "
                f"{'it' if len(absent) == 1 else 'them'}; " + _hint_text(absent), absent)
    if not fit_names:
        raise IdentificationError("params: nothing to fit (every parameter is fixed)")
    defaults0 = _defaults(model)
    held = {n: init_v.get(n, obj_v.get(n, defaults0[n])) for n in _OPTIONS.get(model, ()) if n not in fit_names
            and n not in fixed_v and n not in structural}
    unused = [n for n in fit_names if n in obj_v and n not in init_v and obj_v[n] != defaults0[n]]
    model_note = (f"model: the object's {', '.join(unused)} {'is' if len(unused) == 1 else 'are'} fitted from the data's "
                  f"start, not from the object's value{'s' if len(unused) > 1 else ''} (initial= the object starts there)"
                  if unused else None)
    if weights is not None and exp != "trajectory":
        raise IdentificationError(f"weights: the channels' noise levels of a trajectory fit; a {exp} fit has one "
                                  f"channel, F, and takes none")
    undetermined = [n for n in all_names if n not in fit_names and n not in fixed_v and n not in held]

    # -- the data of each experiment, checked
    if exp == "steady":
        cols = _columns(d, ["v", "F"], [], alias, "the steady experiment needs v and F, one row per sliding velocity")
        v, F = cols["v"], cols["F"]
        _check_count(d, v.size, fit_names)
        if (v == 0).any():
            i = int(np.argmax(v == 0))
            raise IdentificationError(f"{d.source}: v = 0 at {d.where(i)} ({int((v == 0).sum())} row(s)): the steady "
                                      f"friction curve is for sliding; remove the rows at rest")
        inputs = {"v": v, "F": F}
    elif exp in ("presliding", "breakaway"):
        cols = _columns(d, ["t", "F"], ["v", "x"], alias, f"the {exp} experiment needs t, F and v or x")
        if "v" not in cols and "x" not in cols:
            have = ", ".join(d.cols)
            raise IdentificationError(f"{d.source}: no column '{alias.get('v', 'v')}' or '{alias.get('x', 'x')}' "
                                      f"(the {exp} experiment needs the motion: velocity v or position x); columns: {have}")
        t = cols["t"]
        _check_time(d, t, alias.get("t", "t"))
        _check_count(d, t.size, fit_names)
        v = cols["v"] if "v" in cols else np.gradient(cols["x"], t)
        x = cols["x"] if "x" in cols else _cumtrapz(v, t)
        _check_sign_change(d, v, alias.get("v", "v") if "v" in cols else f"d{alias.get('x', 'x')}/dt", fit_names)
        inputs = {"t": t, "v": v, "x": x, "F": cols["F"]}
    else:
        cols = _columns(d, ["t", "u"], ["x", "v"], alias, "the trajectory experiment needs t, the applied force u and x or v")
        if "v" not in cols and "x" not in cols:
            have = ", ".join(d.cols)
            raise IdentificationError(f"{d.source}: no column '{alias.get('x', 'x')}' or '{alias.get('v', 'v')}' "
                                      f"(a trajectory needs the measured position x or velocity v); columns: {have}")
        t = cols["t"]
        _check_time(d, t, alias.get("t", "t"))
        _check_count(d, t.size, fit_names)
        if "v" in cols:
            _check_sign_change(d, cols["v"], alias.get("v", "v"), fit_names)
        elif "x" in cols:
            _check_sign_change(d, np.diff(cols["x"]) if cols["x"].size > 1 else cols["x"], f"d{alias.get('x', 'x')}/dt",
                               fit_names)
        inputs = {k: cols[k] for k in ("t", "u", "x", "v") if k in cols}

    # -- the model of each experiment: residual function of the full parameter dict
    if exp == "steady":
        def predict(theta, v=None):
            return _make(model, theta).steady_force(inputs["v"] if v is None else np.asarray(v, float))

        def residual(theta):
            return predict(theta) - inputs["F"]
    elif exp in ("presliding", "breakaway"):
        def predict(theta, t=None, v=None):
            tt = inputs["t"] if t is None else np.asarray(t, float)
            vv = inputs["v"] if v is None else np.asarray(v, float)
            return _make(model, theta).response(tt, vv, float(z0), int(substeps))[1]

        def residual(theta):
            return predict(theta) - inputs["F"]
    else:
        sim = _TrajectorySim(plant, model, inputs)
        chans = [c for c in ("x", "v") if c in inputs]
        if weights is not None and not isinstance(weights, Mapping):
            raise IdentificationError(f"weights: expected a dict of channel noise levels, e.g. {{'x': 1e-4}}, "
                                      f"got {weights!r}")
        given = dict(weights or {})
        for c, val in given.items():
            if c not in chans:
                raise IdentificationError(f"weights.{c}: not a channel of this fit; its channels: {', '.join(chans)}")
            if isinstance(val, bool) or not isinstance(val, (int, float, np.integer, np.floating)) or np.ndim(val) != 0:
                raise IdentificationError(f"weights.{c}: expected a number, got {val!r}")
            if not (math.isfinite(float(val)) and float(val) > 0):
                raise IdentificationError(f"weights.{c} = {float(val):g}: must be a finite noise level > 0 "
                                          f"(leave {c} out of weights to estimate it from the residuals)")
        w = {c: float(given[c]) for c in given}

        def predict(theta):
            return sim.run(theta)

        def residual(theta):
            out = sim.run(theta)
            return np.concatenate([(out[c] - inputs[c]) / w[c] for c in chans])

    # -- start and scales
    defaults = _defaults(model)
    if exp == "steady":
        guess = _steady_guess(model, inputs["v"], inputs["F"])
    elif exp in ("presliding", "breakaway"):
        guess = _dynamic_guess(model, inputs["t"], inputs["v"], inputs["x"], inputs["F"])
    else:
        guess = {}
    start = dict(defaults)
    start.update(guess)
    start.update(init_v)
    start.update(fixed_v)
    start.update(held)
    for n in fit_names:  # an infinite default (LuGre's vd: no roll-off) is no place to search from
        if not math.isfinite(start[n]):
            start[n] = _typical(_KIND.get(n, ""), inputs)
    for top, parts in _ORDER[model]:  # the start must obey validate()'s rules
        need = sum(start[p] for p in parts)
        if start[top] < need:
            if top in fit_names:
                start[top] = need * 1.05 + 1e-12
            else:
                for p in parts:
                    if p in fit_names:
                        start[p] = max(0.0, start[p] - (need - start[top]) - 1e-9 * abs(start[top]))
                        need = sum(start[q] for q in parts)
    nuisance: List[str] = []
    if exp == "trajectory":
        # the initial position and velocity are measured with noise like every other sample: fitted
        # with the friction (not reported as friction parameters), so that a noisy first sample
        # does not bias the fit
        nuisance = ["x10", "x20"]
        start["x10"] = float(inputs["x"][0]) if "x" in inputs else float(sim.desc["plant"].get("x10", 0.0))
        start["x20"] = float(inputs["v"][0]) if "v" in inputs else 0.0
    friction_names = list(fit_names)
    fit_names = fit_names + nuisance
    typ = {n: _typical(_KIND.get(n, ""), inputs) for n in friction_names}
    if exp == "trajectory":
        typ["x10"] = float(np.std(inputs["x"])) if "x" in inputs and np.std(inputs["x"]) > 0 else 1.0
        typ["x20"] = float(np.std(inputs["v"])) if "v" in inputs and np.std(inputs["v"]) > 0 else typ["x10"]
    scale = {n: (abs(start[n]) if start[n] != 0 else typ[n]) for n in fit_names}
    for n in nuisance:
        scale[n] = typ[n]
    for n in fit_names:
        if n in _ORDER_TOPS.get(model, ()):
            parts = dict(_ORDER[model])[n]
            exc = start[n] - sum(start[p] for p in parts)
            scale[n] = max(exc, 0.05 * abs(start[n]), 1e-12) if start[n] != 0 else typ[n]
    prob = _Problem(model, fit_names, {k: start[k] for k in list(all_names) + nuisance}, scale)

    def fun(q):
        return residual(prob.theta(q))

    if exp == "trajectory":
        # channel weights: the data's spread first, then the residuals' own level
        estimated = [c for c in chans if c not in w]
        for c in estimated:
            w[c] = float(np.std(inputs[c])) or 1.0
        q0 = prob.clip_q(prob.q_of(start))
        nt = len(inputs["t"])
        res = _solve_trajectory(optimize, prob, lambda q, m: _trajectory_res(sim, prob.theta(q), inputs, chans, w, m),
                                q0, nt)
        if estimated:
            r = fun(res.x)
            for j, c in enumerate(chans):
                if c in estimated:
                    w[c] *= float(np.sqrt(np.mean(r[j * nt:(j + 1) * nt] ** 2))) or 1.0
            res = optimize.least_squares(fun, res.x, bounds=(prob.lb, prob.ub), x_scale=1.0, diff_step=_TRAJ_DIFF,
                                         method="trf", max_nfev=20 * (len(fit_names) + 1))
        h = _TRAJ_DIFF
    else:
        starts = [prob.clip_q(prob.q_of(start))]
        # a few starts across the data's velocity range for the Stribeck velocity (the cost has
        # local minima in it); the best one is kept
        for key in ("vs", "T0"):
            if key in fit_names and exp == "steady" and key not in init_v:
                a = np.abs(inputs["v"])
                for vs in np.geomspace(max(a.min(), 1e-12), a.max(), 5)[1:-1]:
                    s = dict(start)
                    s[key] = vs if key == "vs" else 1.0 / vs
                    starts.append(prob.clip_q(prob.q_of(s)))
        res = None
        for q0 in starts:
            try:
                r = optimize.least_squares(fun, q0, bounds=(prob.lb, prob.ub), x_scale="jac", method="trf",
                                           max_nfev=30 * (len(fit_names) + 1))
            except ValueError as e:
                raise IdentificationError(f"the fit failed: {e}") from None
            if res is None or r.cost < res.cost:
                res = r
        h = 1e-5

    theta = prob.theta(res.x)
    r = fun(res.x)
    n, p = r.size, len(fit_names)
    dof = n - p
    Jq = _jacobian(fun, res.x, prob.lb, prob.ub, h)
    # d theta / d q = A diag(scale): the Jacobian in the parameters themselves
    T = prob.A * prob.scale[None, :]
    J = Jq @ np.linalg.inv(T)
    s2 = float(r @ r) / dof if dof > 0 else math.nan
    est = np.array([theta[k] for k in fit_names])
    D = np.array([max(abs(theta[k]), 0.01 * typ[k]) for k in fit_names])
    Js = J * D[None, :]
    # covariance through the SVD of the column-scaled Jacobian: a direction the data do not see
    # (a zero singular value) gives an infinite error rather than pinv's silent zero
    _, sv, vt = np.linalg.svd(Js, full_matrices=False)
    cond = float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else math.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_s2 = np.where(sv > 1e-14 * sv[0], 1.0 / sv ** 2, math.inf) if sv.size else sv
        cov_s = (vt.T * inv_s2[None, :]) @ vt if np.isfinite(inv_s2).all() else None
    if cov_s is None:  # some direction unseen: infinite variance along it
        cov_s = np.where(np.abs(vt.T[:, ~np.isfinite(inv_s2)]).max(axis=1)[:, None] > 1e-8, math.inf, 0.0) + \
            (vt[np.isfinite(inv_s2)].T * inv_s2[np.isfinite(inv_s2)][None, :]) @ vt[np.isfinite(inv_s2)]
    cov = s2 * cov_s * np.outer(D, D)  # J = Js / D, so (J^T J)^-1 = D (Js^T Js)^-1 D
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    se[~np.isfinite(se)] = math.inf
    tq = float(stats.t.ppf(0.975, dof)) if dof > 0 else math.inf
    bad = [k for j, k in enumerate(fit_names) if not (tq * se[j] <= D[j]) and k not in nuisance]
    if bad:
        def half(k):
            e = tq * se[fit_names.index(k)]
            return f"{k} {theta[k]:.4g} +- {e:.2g}" if math.isfinite(e) else f"{k} unbounded"
        raise UnidentifiableError(
            f"{', '.join(bad)}: not determined by these data (95 % interval wider than the value: "
            f"{', '.join(half(k) for k in bad)}; condition {cond:.3g}); hold {'it' if len(bad) == 1 else 'them'} at "
            f"known values (fixed={{...}}, --fix NAME=VALUE) or record " + _hint_text(bad), bad)
    fields = {f[0]: f for f in _fields(model)}
    intervals = {}
    for j, k in enumerate(friction_names):
        f = fields[k]
        lo, hi = est[j] - tq * se[j], est[j] + tq * se[j]
        intervals[k] = (float(max(lo, f[1])), float(min(hi, f[2])))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = (cov / np.outer(se, se))[:len(friction_names), :len(friction_names)]
    cov = cov[:len(friction_names), :len(friction_names)]
    warn = []
    if exp != "steady":
        rr = r[:len(inputs["t"])]
        if rr.size > 3 and np.std(rr) > 0:
            ac = float(np.corrcoef(rr[:-1], rr[1:])[0, 1])
            if ac > 0.5:
                warn.append(f"the residuals are strongly correlated in time (lag-1 autocorrelation {ac:.2f}): the "
                            f"model does not follow the data as closely as the noise allows, so the intervals are "
                            f"too narrow; check the figure (fit.plot()) and the start (initial=...)")
    if not res.success:
        warn.append(f"the search stopped before converging ({res.message.rstrip('.')}): the estimates may not "
                    f"be the best fit")
    at_bound = [k for j, k in enumerate(friction_names) if res.active_mask[j] != 0]
    if at_bound:
        warn.append(f"{', '.join(at_bound)} at the edge of the allowed range: the interval is one-sided")
    if model_note:
        warn.append(model_note)
    for msg in warn:
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    if exp == "trajectory":  # in the data's units, per channel (the weighted residuals are ~1 by design)
        nt = len(inputs["t"])
        channel_rms = {c: float(np.sqrt(np.mean((r[j * nt:(j + 1) * nt] * w[c]) ** 2))) for j, c in enumerate(chans)}
    else:
        channel_rms = {"F": float(np.sqrt(np.mean(r ** 2)))}
    resid_rms = next(iter(channel_rms.values()))
    fit = FrictionFit(
        model=model, experiment=exp, source=d.source,
        estimates={k: float(theta[k]) for k in friction_names},
        stderr={k: float(se[j]) for j, k in enumerate(fit_names) if k in friction_names},
        initial_state={k: float(theta[k]) for k in nuisance},
        intervals=intervals, fixed=dict(fixed_v), held=dict(held), undetermined=undetermined,
        residual_rms=resid_rms, channel_rms=channel_rms, condition=cond, correlation=corr, covariance=cov, n=int(n), dof=int(dof),
        nfev=int(res.nfev), warnings=warn, success=bool(res.success), message=str(res.message),
        jacobian=J, weights={c: float(w[c]) for c in chans} if exp == "trajectory" else {},
        weights_estimated=list(estimated) if exp == "trajectory" else [],
    )
    fit.params = {k: float(theta[k]) for k in all_names if k in fit.estimates or k in fixed_v or k in held}
    fit.friction_names = friction_names
    fit._work = {k: v for k, v in theta.items() if k in all_names}
    fit._nuisance = {k: theta[k] for k in nuisance}
    fit._inputs = inputs
    fit._residuals_full = r if exp == "trajectory" else residual(theta)
    fit._predict = predict
    return fit


_ORDER_TOPS = {m: tuple(top for top, _ in rules) for m, rules in _ORDER.items()}


def _in_null(Js: np.ndarray, j: int) -> bool:
    _, s, vt = np.linalg.svd(Js, full_matrices=False)
    small = s <= 1e-10 * s[0]
    return bool(np.any(np.abs(vt[small, j]) > 0.1))


def _hint_text(names: Sequence[str]) -> str:
    seen, parts = set(), []
    for n in names:
        h = _HINTS.get(n)
        if h and h not in seen:
            seen.add(h)
            parts.append(f"{n}: {h}")
    return "data that determine them: " + "; ".join(parts) if parts else "data that excite them"


# ---- trajectories through the compiled loop --------------------------------------------------

_DRIVE = {"coulomb-mass": 1.0, "induction-motor": -1.0}  # how an applied force enters the disturbance
# The simulation of a trajectory fit: its tolerance and the relative finite-difference step (the
# step must be well above the solver's error for the Jacobian to be meaningful).
_TRAJ_RTOL = 1e-9
_TRAJ_DIFF = 1e-3


def _plant_description(plant: Any) -> dict:
    """{"plant": section} of a plant object, a dict, a Loop or a preset name; a plant with a friction section."""
    from .loop import Loop, _plant_sections
    try:
        if isinstance(plant, str):
            desc = Loop.preset(plant).description
        elif isinstance(plant, Loop):
            desc = plant.description
        elif isinstance(plant, dict) and "plant" in plant:
            desc = copy.deepcopy(plant)
        else:
            desc = {"plant": _plant_sections(plant, None)["plant"]}
    except (TypeError, ValueError, KeyError) as e:
        raise IdentificationError(f"plant: {str(e).strip(chr(39))}") from None
    ptype = desc["plant"].get("type")
    if ptype not in _DRIVE:
        raise IdentificationError(f"plant: '{ptype}' has its friction in its own equations; a trajectory fit needs a "
                                  f"plant with a friction section: {', '.join(_DRIVE)}")
    return {"plant": desc["plant"]}


class _TrajectorySim:
    """Runs the plant open loop (controller 'none') with the measured input as a table signal."""

    def __init__(self, plant: Any, model: str, inputs: Dict[str, np.ndarray]):
        desc = _plant_description(plant)
        ptype = desc["plant"]["type"]
        t, u = inputs["t"], inputs["u"]
        if abs(t[0]) > 1e-12 * max(1.0, abs(t[-1])):
            raise IdentificationError(f"t: a trajectory starts at t = 0 (the loop's start), the data at t = {t[0]:.6g}; "
                                      f"subtract the first time")
        self.t = t
        sec = {k: v for k, v in desc["plant"].items()}
        if "x" in inputs:
            sec["x10"] = float(inputs["x"][0])
        if "v" in inputs:
            sec["x20"] = float(inputs["v"][0])
        else:
            sec["x20"] = 0.0
        self.desc = {"plant": sec, "friction": {"model": model},
                     "schedule": [{"t": 0.0, "controller": "none"}],
                     "reference": {"type": "constant", "value": 0.0},
                     "disturbance": {"type": "table", "t": t.tolist(), "y": (_DRIVE[ptype] * u).tolist()}}
        self.model = model
        self.names = [f[0] for f in _fields(model)]
        dt = np.diff(t)
        self.uniform = bool(dt.size and np.allclose(dt, dt[0], rtol=1e-9, atol=0))
        self.dt = float(dt[0]) if dt.size else 1.0
        self.options = dict(rtol=_TRAJ_RTOL, atol=1e-12)
        if model == "coulomb":
            self.options["stick_slip"] = "events"
        elif model in ("stribeck", "stick-slip"):
            # a bare sign(v): CVODE cannot pass through the chattering at rest (docs/loops.md)
            self.options = dict(integrator="rk4", dt=self.dt / max(1, int(math.ceil(self.dt / 1e-4))))
        try:
            from .loop import Loop as _L
            _L.from_description(dict(self.desc, friction={"model": model}))
        except (ValueError, KeyError) as e:
            raise IdentificationError(f"plant: {e}") from None

    def run(self, theta: Mapping[str, float], n: Optional[int] = None) -> Dict[str, np.ndarray]:
        from .scenarios import run
        n = len(self.t) if n is None else n
        d = dict(self.desc)
        d["plant"] = dict(self.desc["plant"])
        for k in ("x10", "x20"):
            if k in theta:
                d["plant"][k] = float(theta[k])
        d["friction"] = {"model": self.model, **{k: float(v) for k, v in theta.items() if k in self.names}}
        t_end = float(self.t[n - 1])
        if self.uniform:
            tr = run(d, t_end=t_end, dt_out=self.dt, **self.options)
            x, v = tr["x1"][:n], tr["x2"][:n]
            if x.size < n:  # the last row is short of t_end by rounding
                x = np.interp(self.t[:n], tr["t"], tr["x1"])
                v = np.interp(self.t[:n], tr["t"], tr["x2"])
        else:
            dto = float(np.min(np.diff(self.t[:n]))) if n > 1 else t_end
            tr = run(d, t_end=t_end, dt_out=min(dto, t_end), **self.options)
            x = np.interp(self.t[:n], tr["t"], tr["x1"])
            v = np.interp(self.t[:n], tr["t"], tr["x2"])
        return {"x": x, "v": v}


def _trajectory_res(sim: _TrajectorySim, theta, inputs, chans, w, m: int) -> np.ndarray:
    from .scenarios import SolverError
    try:
        out = sim.run(theta, m)
    except SolverError:
        return np.full(m * len(chans), 1e6)
    return np.concatenate([(out[c] - inputs[c][:m]) / w[c] for c in chans])


def _lag1(r: np.ndarray) -> float:
    return float(np.corrcoef(r[:-1], r[1:])[0, 1]) if r.size > 3 and np.std(r) > 0 else 0.0


def _solve_trajectory(optimize, prob: _Problem, res_m, q0: np.ndarray, n: int):
    """Least squares on the whole record from the start; if the residuals then show that the
    simulation does not follow the data (a local minimum: a simulation error over a long record has
    them where break-away times shift by a cycle), again on a growing horizon (1/8, 1/4, 1/2, all of
    the record, each warm-started), which a short record does not trap. The better answer is kept."""
    budget = 30 * (len(q0) + 1)
    full = optimize.least_squares(lambda qq: res_m(qq, n), q0, bounds=(prob.lb, prob.ub), x_scale=1.0,
                                  diff_step=_TRAJ_DIFF, method="trf", max_nfev=budget)
    if _lag1(full.fun[:n]) < 0.5:
        return full
    q = q0
    grown = None
    for frac in (0.125, 0.25, 0.5, 1.0):
        m = max(min(n, int(frac * (n - 1)) + 1), min(n, 2 * len(q) + 2))
        grown = optimize.least_squares(lambda qq: res_m(qq, m), q, bounds=(prob.lb, prob.ub), x_scale=1.0,
                                       diff_step=_TRAJ_DIFF, method="trf", max_nfev=budget if m == n else budget // 3)
        q = grown.x
    return grown if grown.cost < full.cost else full
