"""The chapter's scenarios from Python: the same core, parameters and messages as the CLI."""

from __future__ import annotations

import json
from typing import Any, List, Optional

from . import _core
from .trace import Trace, _sidecar_path, read_trace  # noqa: F401  (public here too, as before)

__all__ = ["Trace", "scenarios", "describe", "run", "read_trace", "SolverError"]

SolverError = _core.SolverError

_OPTION_KEYS = ("t_end", "integrator", "rtol", "atol", "dt", "dt_out", "sample_time", "max_step", "max_steps")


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
