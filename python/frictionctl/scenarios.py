"""The chapter's scenarios from Python: the same core, parameters and messages as the CLI."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np

from . import _core

__all__ = ["Trace", "scenarios", "describe", "run", "simulate", "read_trace", "SolverError"]

SolverError = _core.SolverError



class Trace:
    """A simulation trace: named columns (numpy arrays) plus what produced them.

    Columns are reached by name, ``tr["x1"]``, or as attributes for the common ones
    (``tr.t``, ``tr.u``...). ``names`` lists them in file order.

    Attributes
    ----------
    names : list of str
        Column names, in the order of the CSV file.
    metrics : dict
        The run's metrics over its window (IAE, ISE, ITAE, RMS and max error, chattering
        index, control energy, saturated fraction).
    params : dict
        Every parameter used, as a nested dict (section -> name -> value).
    solver : dict
        Integrator name, mode and statistics.
    options : dict
        The run options used (t_end, integrator, tolerances, steps).
    scenario : str or None
        The scenario name.
    meta : dict
        The whole sidecar (what ``frictionctl run`` writes as JSON beside the CSV).
    """

    def __init__(self, columns: Dict[str, np.ndarray], meta: Optional[dict] = None):
        self._cols = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        self.names: List[str] = list(self._cols)
        self.meta: dict = dict(meta or {})

    # -- columns ---------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._cols[name]
        except KeyError:
            raise KeyError(f"no column '{name}' in trace; columns: {' '.join(self.names)}") from None

    def __getattr__(self, name: str) -> np.ndarray:
        cols = self.__dict__.get("_cols", {})
        if name in cols:
            return cols[name]
        raise AttributeError(f"Trace has no attribute or column '{name}'")

    def __contains__(self, name: str) -> bool:
        return name in self._cols

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self._cols[self.names[0]]) if self.names else 0

    def __repr__(self) -> str:
        scen = self.scenario or "trace"
        return f"<Trace {scen}: {len(self)} rows, columns {', '.join(self.names)}>"

    # -- metadata --------------------------------------------------------------------------
    @property
    def metrics(self) -> dict:
        return self.meta.get("metrics", {})

    @property
    def params(self) -> dict:
        return self.meta.get("parameters", {})

    @property
    def solver(self) -> dict:
        return self.meta.get("solver", {})

    @property
    def options(self) -> dict:
        return self.meta.get("options", {})

    @property
    def scenario(self) -> Optional[str]:
        return self.meta.get("scenario")

    def metrics_over(self, t0: float, t1: float) -> dict:
        """Metrics of the error column ``e`` and input ``u`` over [t0, t1] (same definitions as ``metrics``)."""
        sat = self["u"] != self["u_unsat"] if "u_unsat" in self else None
        return _core.metrics(self["t"], self["e"], self["u"], sat, t0, t1)

    # -- files -----------------------------------------------------------------------------
    def to_csv(self, path: str | os.PathLike, sidecar: bool = True) -> str:
        """Writes the CSV exactly as ``frictionctl run --out`` does, plus the JSON sidecar.

        Returns the path written. The sidecar goes beside it with the extension ``.json``.
        """
        path = os.fspath(path)
        _core._write_trace_csv(path, self.names, [self._cols[n] for n in self.names])
        if sidecar and self.meta:
            _core._write_text(_sidecar_path(path), json.dumps(self.meta, indent=2) + "\n")
        return path

    def to_pandas(self):
        """The columns as a pandas DataFrame (pandas is an optional dependency)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Trace.to_pandas needs pandas: pip install pandas") from e
        df = pd.DataFrame({n: self._cols[n] for n in self.names})
        df.attrs.update(self.meta)
        return df


def _sidecar_path(path: str) -> str:
    root, ext = os.path.splitext(path)
    return (root if ext else path) + ".json"


def scenarios() -> List[str]:
    """Names of the built-in presets (the chapter's scenarios), in the chapter's order."""
    return list(_core._scenario_names())


def _loop_arg(name: Any):
    """(text, is_description) for the core: a preset name, a Loop, or a description dict."""
    from .loop import Loop
    if isinstance(name, str):
        return name, False
    if isinstance(name, Loop):
        return json.dumps(name._desc), True
    if isinstance(name, dict):
        return json.dumps(name), True
    kind = type(name).__name__
    raise TypeError(f"expected a preset name (fc.scenarios()), an fc.Loop or a description dict, got {kind}; "
                    f"build a loop with fc.Loop(plant=..., controller=...)")


def describe(name: Any) -> dict:
    """Every parameter of a preset or loop with value, unit, doc and allowed range.

    The same tree as ``frictionctl describe NAME --json``: ``{"name", "summary",
    "parameters": {section: [ {name, value, unit, doc, range}, ...]}, "run_defaults": {...}}``.
    """
    text, is_desc = _loop_arg(name)
    return json.loads(_core._describe(text, is_desc))


_NUMBER_OPTIONS = ("t_end", "rtol", "atol", "dt", "dt_out", "sample_time", "max_step")
_TEXT_OPTIONS = {"integrator": '"cvode" or "rk4"', "kernels": '"eigen" or "sundials"',
                 "stick_slip": '"band" or "events"'}


def _options(options: Dict[str, Any]) -> str:
    """Run options as JSON for the core, each checked for its type here (ranges are the core's)."""
    out: Dict[str, Any] = {}
    for key, v in options.items():
        if v is None:
            continue
        if key in _NUMBER_OPTIONS:
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or np.ndim(v) != 0:
                raise ValueError(f"{key}: expected a number, got {v!r}")
            v = float(v)
            if not np.isfinite(v):
                raise ValueError(f"{key} = {v:g}: must be finite")
        elif key == "max_steps":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"max_steps: expected an integer, got {v!r}")
            v = int(v)
        elif key in _TEXT_OPTIONS:
            if not isinstance(v, str):
                raise ValueError(f"{key}: expected {_TEXT_OPTIONS[key]}, got {v!r}")
        elif key == "window":
            if not (isinstance(v, (tuple, list)) and len(v) == 2):
                raise ValueError(f"window: expected (t0, t1) (either may be None), got {v!r}")
            w = []
            for x in v:
                if x is not None and (isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating))
                                      or not np.isfinite(x)):
                    raise ValueError(f"window: expected (t0, t1) with finite numbers or None, got {v!r}")
                w.append(None if x is None else float(x))
            v = w
        out[key] = v
    return json.dumps(out)


def _json_value(v: Any, what: str, depth: int = 0, seen: Optional[set] = None) -> Any:
    """A parameter value as JSON data, checked: finite numbers, strings, bools, lists, dicts."""
    if depth > 32:
        raise ValueError(f"{what}: nested too deeply (more than 32 levels)")
    if isinstance(v, np.ndarray):
        if v.ndim == 0:
            return _json_value(v.item(), what, depth, seen)
        v = v.tolist()
    if isinstance(v, np.generic):
        v = v.item()
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, int):
        if abs(v) > 2 ** 63:
            raise ValueError(f"{what} = {v:.6g}: out of range" if abs(v) < 10 ** 300 else f"{what}: a number out of range")
        return v
    if isinstance(v, float):
        if not np.isfinite(v):
            raise ValueError(f"{what} = {v}: must be finite")
        return v
    seen = set() if seen is None else seen
    if id(v) in seen:
        raise ValueError(f"{what}: a value that contains itself")
    if isinstance(v, dict):
        seen = seen | {id(v)}
        return {str(k): _json_value(x, f"{what}.{k}", depth + 1, seen) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        seen = seen | {id(v)}
        return [_json_value(x, f"{what}[{i}]", depth + 1, seen) for i, x in enumerate(v)]
    from .loop import Signal
    if isinstance(v, Signal):
        return v.to_json()
    raise ValueError(f"{what}: expected a number, string, bool, list or dict, got {type(v).__name__}")


def _overrides(overrides: Dict[str, Any]) -> str:
    return json.dumps([[k, _json_value(v, k)] for k, v in overrides.items()])


def run(name: Any, *, t_end: Optional[float] = None, integrator: Optional[str] = None,
        rtol: Optional[float] = None, atol: Optional[float] = None, dt: Optional[float] = None,
        dt_out: Optional[float] = None, sample_time: Optional[float] = None,
        max_step: Optional[float] = None, max_steps: Optional[int] = None, kernels: Optional[str] = None,
        stick_slip: Optional[str] = None, window: Optional[Tuple[Optional[float], Optional[float]]] = None,
        **overrides: Any) -> Trace:
    """Runs a preset or a loop and returns its trace.

    Parameters
    ----------
    name : str, Loop or dict
        A preset (``fc.scenarios()``: ``"coulomb-mass"``, ``"pendulum"``, ``"induction-motor"``,
        ``"maglev"``), an :class:`fc.Loop`, or a loop description dict.
    t_end, integrator, rtol, atol, dt, dt_out, sample_time, max_step, max_steps, kernels, stick_slip : optional
        Run options, as the CLI's ``--t-end``, ``--integrator`` (``"cvode"`` or ``"rk4"``) etc.;
        unset ones take the loop's defaults (see ``describe(name)["run_defaults"]``).
        ``kernels`` picks CVODE's vector and dense-LU code: ``"eigen"`` (default) or
        ``"sundials"`` (the linked library's own; same equations, slower here). ``stick_slip``:
        ``"band"`` (default: stiction by the Karnopp band) or ``"events"`` (stick and slide phases
        tracked exactly by CVODE root finding; continuous controller, Coulomb stiction only).
    window : (t0, t1), optional
        Metrics window [s]; either end may be None (the loop's default, or t_end).
    **overrides
        Parameters: a section with a dict, ``controller={"delta1": [25, 10]}``,
        ``friction={"model": "lugre"}``, or the CLI's dotted keys, ``**{"controller.delta1": [25, 10]}``.

    Returns
    -------
    Trace

    Raises
    ------
    KeyError
        Unknown parameter (the message suggests the closest name).
    ValueError
        Unknown preset, wrong type, or a value outside its allowed range (the CLI's message).
    SolverError
        The integrator failed; the message says when and why.
    """
    text, is_desc = _loop_arg(name)
    options = _options(dict(t_end=t_end, integrator=integrator, rtol=rtol, atol=atol, dt=dt, dt_out=dt_out,
                            sample_time=sample_time, max_step=max_step, max_steps=max_steps, kernels=kernels,
                            stick_slip=stick_slip, window=window))
    cols, meta, wall = _core._run(text, is_desc, _overrides(overrides), options)
    tr = Trace(cols, json.loads(meta))
    tr.meta["wall_seconds"] = wall
    return tr


def simulate(loop: Any, **kwargs: Any) -> Trace:
    """Runs an :class:`fc.Loop` (or a description dict, or a preset name) and returns its trace.

    Takes the run options and overrides of :func:`run`: ``fc.simulate(loop, t_end=100, rtol=1e-8)``.
    """
    from .loop import Loop
    if not isinstance(loop, (Loop, dict, str)):
        if type(loop).__module__ == _core.__name__:
            raise TypeError(f"simulate: {type(loop).__name__} is a part, not a loop; wrap it: "
                            f"fc.simulate(fc.Loop(plant=..., controller=...))")
    return run(loop, **kwargs)


def read_trace(path: str | os.PathLike) -> Trace:
    """Reads a trace written by ``frictionctl run --out`` or :meth:`Trace.to_csv`, with its sidecar if present."""
    path = os.fspath(path)
    names, cols = _core._read_trace_csv(path)
    meta = {}
    side = _sidecar_path(path)
    if os.path.exists(side):
        with open(side) as f:
            meta = json.load(f)
    return Trace({n: cols[n] for n in names}, meta)
