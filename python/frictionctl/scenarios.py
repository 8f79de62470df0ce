"""The chapter's scenarios from Python: the same core, parameters and messages as the CLI."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterator, List, Optional

import numpy as np

from . import _core

__all__ = ["Trace", "scenarios", "describe", "run", "read_trace", "SolverError"]

SolverError = _core.SolverError

_OPTION_KEYS = ("t_end", "integrator", "rtol", "atol", "dt", "dt_out", "sample_time", "max_step", "max_steps")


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
    """Names of the built-in scenarios, in the chapter's order."""
    return list(_core._scenario_names())


def describe(name: str) -> dict:
    """Every parameter of scenario ``name`` with value, unit, doc and allowed range.

    The same tree as ``frictionctl describe NAME --json``: ``{"name", "summary",
    "parameters": {section: [ {name, value, unit, doc, range}, ...]}, "run_defaults": {...}}``.
    """
    return json.loads(_core._describe(name))


def run(name: str, *, t_end: Optional[float] = None, integrator: Optional[str] = None,
        rtol: Optional[float] = None, atol: Optional[float] = None, dt: Optional[float] = None,
        dt_out: Optional[float] = None, sample_time: Optional[float] = None,
        max_step: Optional[float] = None, max_steps: Optional[int] = None, kernels: Optional[str] = None,
        stick_slip: Optional[str] = None, **overrides: Any) -> Trace:
    """Runs a built-in scenario and returns its trace.

    Parameters
    ----------
    name : str
        One of :func:`scenarios` (``"coulomb-mass"``, ``"pendulum"``, ``"induction-motor"``, ``"maglev"``).
    t_end, integrator, rtol, atol, dt, dt_out, sample_time, max_step, max_steps, kernels, stick_slip : optional
        Run options, as the CLI's ``--t-end``, ``--integrator`` (``"cvode"`` or ``"rk4"``) etc.;
        unset ones take the scenario's defaults (see ``describe(name)["run_defaults"]``).
        ``kernels`` picks CVODE's vector and dense-LU code: ``"eigen"`` (default) or
        ``"sundials"`` (the linked library's own; same equations, slower here). ``stick_slip``:
        ``"band"`` (default: stiction by the Karnopp band) or ``"events"`` (stick and slide phases
        tracked exactly by CVODE root finding; continuous controller, Coulomb stiction only).
    **overrides
        Parameters: a section with a dict, ``controller={"delta1": [25, 10]}``, or the CLI's
        dotted keys, ``**{"controller.delta1": [25, 10]}``.

    Returns
    -------
    Trace

    Raises
    ------
    KeyError
        Unknown parameter (the message suggests the closest name).
    ValueError
        Unknown scenario, wrong type, or a value outside its allowed range (the CLI's message).
    SolverError
        The integrator failed; the message says when and why.
    """
    options = {k: v for k, v in dict(t_end=t_end, integrator=integrator, rtol=rtol, atol=atol, dt=dt,
                                      dt_out=dt_out, sample_time=sample_time, max_step=max_step,
                                      max_steps=max_steps, kernels=kernels,
                                      stick_slip=stick_slip).items() if v is not None}
    if "t_end" in options and not options["t_end"] > 0:
        raise ValueError(f"t_end = {options['t_end']:g}: must be > 0")
    for key, allowed in (("integrator", '"cvode" or "rk4"'), ("kernels", '"eigen" or "sundials"'),
                         ("stick_slip", '"band" or "events"')):
        if key in options and not isinstance(options[key], str):
            raise ValueError(f"{key}: expected {allowed}, got {options[key]!r}")
    cols, meta, wall = _core._run(name, list(overrides.items()), json.dumps(options))
    tr = Trace(cols, json.loads(meta))
    tr.meta["wall_seconds"] = wall
    return tr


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
