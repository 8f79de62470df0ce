"""The chapter's scenarios from Python: the same core, parameters and messages as the CLI."""

from __future__ import annotations

import inspect
import json
import math
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from . import _core
from .trace import Trace, _sidecar_path, read_trace  # noqa: F401  (public here too, as before)

__all__ = ["Trace", "scenarios", "describe", "run", "simulate", "read_trace", "SolverError"]

SolverError = _core.SolverError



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
        return _checked_json(name), True
    kind = type(name).__name__
    raise TypeError(f"expected a preset name (fc.scenarios()), an fc.Loop or a description dict, got {kind}; "
                    f"build a loop with fc.Loop(plant=..., controller=...)")


def _python_plant(loop: Any) -> Any:
    """The fc.ChainedPlant a Loop runs with (its plant section is "chained"), else None."""
    from .loop import Loop
    return loop.plant if isinstance(loop, Loop) else None


def describe(name: Any) -> dict:
    """Every parameter of a preset or loop with value, unit, doc and allowed range.

    The same tree as ``frictionctl describe NAME --json``: ``{"name", "summary",
    "parameters": {section: [ {name, value, unit, doc, range}, ...]}, "run_defaults": {...}}``.
    """
    text, is_desc = _loop_arg(name)
    return json.loads(_core._describe(text, is_desc))


_NUMBER_OPTIONS = ("t_end", "rtol", "atol", "dt", "dt_out", "sample_time", "max_step")
_TEXT_OPTIONS = {"integrator": '"auto", "cvode", "dop853", "dopri5", "rodas4" or "rk4"', "kernels": '"eigen" or "sundials"',
                 "stick_slip": '"band", "events" or "band-events"', "saturation": '"switch" or "events"'}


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
            if key == "max_step" and not np.isfinite(v):
                v = _max_step_json(v, key)
            elif not np.isfinite(v):
                raise ValueError(f"{key} = {v:g}: must be finite")
        elif key == "max_steps":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"max_steps: expected an integer, got {v!r}")
            v = int(v)
            if not 0 < v < 2 ** 63:
                raise ValueError(f"max_steps = {v}: must be an integer > 0" + (" and < 2**63" if v > 0 else ""))
        elif key in _TEXT_OPTIONS:
            if not isinstance(v, str):
                raise ValueError(f"{key}: expected {_TEXT_OPTIONS[key]}, got {v!r}")
        elif key == "atol_states":
            if not isinstance(v, Mapping):
                raise ValueError(f"atol_states: expected a dict of state names and tolerances, e.g. "
                                 f"{{'x2': 1e-6}}, got {v!r}")
            checked = {}
            for state, a in v.items():
                if not isinstance(state, str):
                    raise ValueError(f"atol_states: state names are strings, got {state!r}")
                if isinstance(a, bool) or not isinstance(a, (int, float, np.integer, np.floating)) or np.ndim(a) != 0:
                    raise ValueError(f"atol_states.{state}: expected a number, got {a!r}")
                try:
                    a = float(a)
                except OverflowError:
                    a = float("inf")
                if not np.isfinite(a):
                    raise ValueError(f"atol_states.{state} = {a:g}: must be finite and in (0, 1)")
                checked[state] = a
            v = checked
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


def _max_step_json(v: float, what: str) -> None:
    """A max_step that is not finite: inf is no limit (null in JSON); nan and -inf are refused."""
    if v == math.inf:
        return None
    raise ValueError(f"{what} = {v:g}: must be a number > 0 (inf: no limit)")


def _json_value(v: Any, what: str, depth: int = 0, seen: Optional[set] = None, in_list: bool = False) -> Any:
    """A parameter value as JSON data, checked: finite numbers, strings, bools, lists, dicts. A
    single infinity becomes "inf" or "-inf", which the core takes where a field admits it (an
    absent actuator limit) and refuses by name elsewhere; one in a list is refused here."""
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
        if not -2 ** 63 <= v < 2 ** 64:  # beyond the 64-bit integers (seeds): the number it is, as a float
            try:
                return float(v)
            except OverflowError:
                raise ValueError(f"{what}: an integer too large for a float") from None
        return v
    if isinstance(v, float):
        if what == "options.max_step" and not np.isfinite(v):
            return _max_step_json(v, what)
        # JSON has no inf: a parameter's goes to the core as text, which takes it where the field admits
        # it (u_max: no limit) and refuses it by name elsewhere; run options and stage times are numbers
        if math.isinf(v) and not in_list and not what.startswith(("options", "schedule")):
            return "inf" if v > 0 else "-inf"
        if not np.isfinite(v):
            raise ValueError(f"{what} = {v}: must be finite")
        return v
    seen = set() if seen is None else seen
    if id(v) in seen:
        raise ValueError(f"{what}: a value that contains itself")
    if isinstance(v, dict):
        seen = seen | {id(v)}
        return {str(k): _json_value(x, f"{what}.{k}" if what else str(k), depth + 1, seen) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        seen = seen | {id(v)}
        out = []
        for i, x in enumerate(v):  # plain numbers without a path string each (a table of 10^6 samples)
            if type(x) is float and math.isfinite(x):
                out.append(x)
            else:
                out.append(_json_value(x, f"{what}[{i}]", depth + 1, seen, in_list=True))
        return out
    from .loop import Signal
    if isinstance(v, Signal):  # its own values checked too: fc.Step(t=nan) as an override
        return _json_value(v.to_json(), what, depth, seen)
    raise ValueError(f"{what}: expected a number, string, bool, list or dict, got {type(v).__name__}")


def _checked_json(v: Any, what: str = "") -> str:
    """A description (or a part of one, named `what`) as JSON text for the core, every value checked
    as an override's is: a NaN, an infinity or a value of no JSON type is refused by its path
    ("plant.m = nan: must be finite"), numpy values become Python ones."""
    return json.dumps(_json_value(v, what), allow_nan=False)


def _run_options() -> List[str]:
    """fc.run's keyword options (its signature is the one list of them)."""
    return [p.name for p in inspect.signature(run).parameters.values() if p.kind is inspect.Parameter.KEYWORD_ONLY]


def _run_option_hint(message: str, overrides: Mapping[str, Any]) -> Optional[str]:
    """For a keyword the core refused as an unknown parameter that reads like a misspelt run option
    (fc.run(name, integator="rk4")), the message that names the option; else None."""
    import difflib
    sections = message.split("; sections: ", 1)[1].split() if "; sections: " in message else []
    for k in overrides:
        if "." in k or not message.startswith(f"unknown parameter '{k}'"):
            continue
        close = difflib.get_close_matches(k, _run_options() + sections, n=1, cutoff=0.6)
        if close and close[0] in _run_options():
            return f"unknown parameter '{k}' (did you mean the run option {close[0]}=...?)"
        if close:
            return f"unknown parameter '{k}' (did you mean the section {close[0]}=...?)"
    return None


def _overrides(overrides: Dict[str, Any]) -> str:
    return json.dumps([[k, _json_value(v, k)] for k, v in overrides.items()], allow_nan=False)


def run(name: Any, *, t_end: Optional[float] = None, integrator: Optional[str] = None,
        rtol: Optional[float] = None, atol: Optional[float] = None,
        atol_states: Optional[Mapping[str, float]] = None, dt: Optional[float] = None,
        dt_out: Optional[float] = None, sample_time: Optional[float] = None,
        max_step: Optional[float] = None, max_steps: Optional[int] = None, kernels: Optional[str] = None,
        stick_slip: Optional[str] = None, saturation: Optional[str] = None,
        window: Optional[Tuple[Optional[float], Optional[float]]] = None,
        progress: bool = False, **overrides: Any) -> Trace:
    """Runs a preset or a loop and returns its trace.

    Parameters
    ----------
    name : str, Loop or dict
        A preset (``fc.scenarios()``: ``"coulomb-mass"``, ``"pendulum"``, ``"induction-motor"``,
        ``"maglev"``, ``"induction-motor-encoder"``), an :class:`fc.Loop`, or a loop description dict.
    t_end, integrator, rtol, atol, dt, dt_out, sample_time, max_step, max_steps, kernels, stick_slip, saturation : optional
        Run options, as the CLI's ``--t-end``, ``--integrator`` (``"auto"``, ``"cvode"``, ``"dop853"``, ``"dopri5"``, ``"rodas4"`` or ``"rk4"``) etc.;
        unset ones take the loop's defaults (see ``describe(name)["run_defaults"]``).
        ``"auto"`` runs DOPRI5 and, where its stiffness test fires, the whole run again under
        CVODE; ``trace.solver["integrator"]`` and ``trace.solver["auto"]`` say which ran and why.
        ``max_step`` is a number > 0, ``math.inf`` for no limit (``null`` in a description's JSON).
        ``sample_time = 0`` is a continuous controller (Ts = 0, as control toolboxes mark continuous time).
        ``kernels`` picks CVODE's vector and dense-LU code: ``"eigen"`` (default) or
        ``"sundials"`` (the linked library's own; same equations, slower here). ``stick_slip``:
        ``"band"`` (default: stiction by the Karnopp band), ``"events"`` (stick and slide phases
        tracked exactly by root finding) or ``"band-events"`` (the Karnopp band's own phases by root
        finding: the same law as ``"band"``, without stepping across its jumps); the events need
        CVODE, DOP853, DOPRI5 or RODAS, a continuous controller and Coulomb stiction.
        ``saturation``: ``"switch"`` (default: the actuator limits and the anti-windup act by the
        sign of ``u_unsat - limit``) or ``"events"`` (the limit crossings located by root finding,
        and a state that both sides push onto a limit slides along it, Filippov's solution;
        continuous controller, CVODE, DOP853, DOPRI5 or RODAS). See docs/control.md.
    atol_states : dict, optional
        Absolute tolerances of named plant states (the trace's state columns), used as given in
        place of ``atol``, e.g. ``{"x2": 1e-6}``; auto, cvode, dop853, dopri5 and rodas4 only. The tolerances a run used
        are ``trace.solver["atol_per_state"]``. See docs/integrators.md.
    window : (t0, t1), optional
        Metrics window [s]; either end may be None (the loop's default, or t_end).
    progress : bool
        A tqdm bar over the simulated time. Ctrl-C stops a run at its next output row (with or
        without the bar) and raises KeyboardInterrupt.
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
    options = _options(dict(t_end=t_end, integrator=integrator, rtol=rtol, atol=atol, atol_states=atol_states,
                            dt=dt, dt_out=dt_out,
                            sample_time=sample_time, max_step=max_step, max_steps=max_steps, kernels=kernels,
                            stick_slip=stick_slip, saturation=saturation, window=window))
    bar, update = None, None
    if progress:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            raise ImportError("progress=True needs tqdm: pip install tqdm") from None
        total = json.loads(options).get("t_end") or describe(name)["run_defaults"]["t_end"]
        bar = tqdm(total=float(total), unit="s", bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}]")

        def update(t: float) -> None:
            bar.update(t - bar.n)
    try:
        cols, meta, wall = _core._run(text, is_desc, _overrides(overrides), options, update, _python_plant(name))
    except KeyError as e:
        hint = _run_option_hint(str(e.args[0]) if e.args else "", overrides)
        if hint:
            raise KeyError(hint) from None
        raise
    finally:
        if bar is not None:
            bar.close()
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
