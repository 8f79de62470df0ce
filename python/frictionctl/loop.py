"""Closed loops as data: any plant, friction model, controller schedule and signals, run compiled.

A :class:`Loop` is one description, the same value the CLI reads (``frictionctl run LOOP.json``)
and every run records in its sidecar::

    import frictionctl as fc
    loop = fc.Loop(plant=fc.CoulombMass(friction=fc.LuGre()),
                   controller=fc.SuperTwisting(c=2.0, k1=3.0, k2=2.0, u_min=-10, u_max=10),
                   reference=fc.Sines(0.3, 0.5) + fc.Step(t=60, height=0.2))
    tr = fc.simulate(loop, t_end=100)

Plants, friction models and controllers are the bound classes (``fc.CoulombMass``, ``fc.LuGre``,
``fc.Cascade``...) or plain dicts (``{"type": "ihosmc", "delta1": [25, 10]}``); signals are the
terms below, summed with ``+``.
"""

from __future__ import annotations

import copy
import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = ["Loop", "Schedule", "Signal", "Sines", "Constant", "Step", "Ramp", "Chirp", "Table", "SignalSum", "parts"]

# Bound classes and the description's names for them.
_PLANTS = {"CoulombMass": "coulomb-mass", "Pendulum": "pendulum", "InductionMotor": "induction-motor",
           "Maglev": "maglev"}
_FRICTION = {"Coulomb": "coulomb", "Dahl": "dahl", "Stribeck": "stribeck", "LuGre": "lugre",
             "StickSlip": "stick-slip", "ElastoPlastic": "elasto-plastic", "MaxwellSlip": "maxwell-slip",
             "Gms": "gms"}
_CONTROLLERS = {"Cascade": "ihosmc", "Twisting": "twisting", "SuperTwisting": "super-twisting", "Pid": "pid",
                "NullController": "none"}


def parts() -> Dict[str, List[str]]:
    """The names a loop description accepts: plant types, friction models, controller types, signal terms."""
    return dict(_core._parts())


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as JSON-ready Python values."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _core_class(obj: Any, what: str):
    """The bound frictionctl class of obj; refuses a Python subclass that overrides its methods.

    The compiled loop runs the library's own equations: a Python override of force() or deriv()
    would be ignored, which is a silent wrong answer, so it is refused instead.
    """
    for cls in type(obj).__mro__:
        if cls.__module__ == _core.__name__:
            break
    else:
        return None
    if cls is not type(obj):
        for sub in type(obj).__mro__:
            if sub is cls:
                break
            over = sorted(k for k in vars(sub) if not k.startswith("__") and hasattr(cls, k))
            if over:
                raise TypeError(
                    f"{what}: {type(obj).__name__} overrides {cls.__name__}.{', '.join(over)}; the compiled loop runs "
                    f"fc.{cls.__name__}'s own equations and would ignore the override. Pass an fc.{cls.__name__}, or "
                    "add the model in C++ (docs/scenarios.md, 'Your own parts')")
    return cls


def _typed(obj: Any, table: Dict[str, str], key: str, what: str) -> dict:
    if isinstance(obj, dict):
        return copy.deepcopy(obj)
    cls = _core_class(obj, what)
    if cls is None or cls.__name__ not in table:
        allowed = ", ".join(f"fc.{c}" for c in table)
        raise TypeError(f"{what}: expected one of {allowed} or a dict {{'{key}': ...}}, got {obj!r}")
    d = {key: table[cls.__name__]}
    d.update({k: _plain(v) for k, v in obj.params.items()})
    return d


# ---- signals ----------------------------------------------------------------------------------

class Signal:
    """A reference or disturbance term; ``a + b`` is their sum. ``sig(t)`` evaluates it (numpy)."""

    type: str = ""

    def to_json(self) -> Union[dict, list]:
        raise NotImplementedError

    def __add__(self, other: Any) -> "SignalSum":
        return SignalSum(_terms(self) + _terms(_as_signal(other)))

    def __radd__(self, other: Any) -> "SignalSum":
        return SignalSum(_terms(_as_signal(other)) + _terms(self))

    def __call__(self, t: Any) -> np.ndarray:
        from .scenarios import _checked_json
        v, _, _ = _core._signal(_checked_json(self.to_json(), "signal"), t)
        return np.asarray(v).reshape(np.shape(t))

    def derivative(self, t: Any) -> np.ndarray:
        """The time derivative the controllers' feed-forward uses (steps contribute none)."""
        from .scenarios import _checked_json
        _, dv, _ = _core._signal(_checked_json(self.to_json(), "signal"), t)
        return np.asarray(dv).reshape(np.shape(t))

    def __repr__(self) -> str:
        body = self.to_json()
        args = ", ".join(f"{k}={v!r}" for k, v in body.items() if k != "type") if isinstance(body, dict) else body
        return f"{type(self).__name__}({args})"


class _Term(Signal):
    def __init__(self, **fields: Any):
        self._fields = {k: _plain(v) for k, v in fields.items()}

    def to_json(self) -> dict:
        return {"type": self.type, **self._fields}


class Sines(_Term):
    """``k(t) env(t) (offset + sum_i a_i sin(w_i t + phi_i))``: the chapter's signals, any number of sines.

    ``Sines(0.3, 0.5)`` is 0.3 sin(0.5 t); ``Sines([0.5, 0.5], [2, 5], [0, np.pi / 2])`` two terms.
    ``envelope_omega`` multiplies by sin(w_env t + phi_env); ``step_fraction`` changes the amplitude
    by that fraction from ``t_step`` on (section 4.1's +20 %).
    """

    type = "sines"

    def __init__(self, amplitude: Any = (), omega: Any = (), phase: Any = None, *, offset: float = 0.0,
                 envelope_omega: float = 0.0, envelope_phase: float = 0.0, t_step: float = 0.0,
                 step_fraction: float = 0.0):
        a = np.atleast_1d(np.asarray(amplitude, dtype=float))
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        p = np.zeros_like(a) if phase is None else np.atleast_1d(np.asarray(phase, dtype=float))
        super().__init__(amplitude=a, omega=w, phase=p, offset=offset, envelope_omega=envelope_omega,
                         envelope_phase=envelope_phase, t_step=t_step, step_fraction=step_fraction)


class Constant(_Term):
    """A constant value."""

    type = "constant"

    def __init__(self, value: float = 0.0):
        super().__init__(value=value)


class Step(_Term):
    """0 before ``t``, ``height`` from ``t`` on (the simulator stops exactly at ``t``)."""

    type = "step"

    def __init__(self, t: float = 0.0, height: float = 1.0):
        super().__init__(t=t, height=height)


class Ramp(_Term):
    """0 before ``t0``, linear to ``height`` at ``t1``, ``height`` after."""

    type = "ramp"

    def __init__(self, t0: float = 0.0, t1: float = 1.0, height: float = 1.0):
        super().__init__(t0=t0, t1=t1, height=height)


class Chirp(_Term):
    """``a sin(w0 s + (w1 - w0) s^2 / (2 (t1 - t0)))``, s = t - t0, on [t0, t1]; 0 outside."""

    type = "chirp"

    def __init__(self, amplitude: float = 1.0, omega0: float = 0.1, omega1: float = 10.0, t0: float = 0.0,
                 t1: float = 10.0):
        super().__init__(amplitude=amplitude, omega0=omega0, omega1=omega1, t0=t0, t1=t1)


class Table(_Term):
    """Samples ``(t_k, y_k)``, linear in between, held constant outside (a measured profile)."""

    type = "table"

    def __init__(self, t: Any, y: Any):
        t = np.asarray(t, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        super().__init__(t=t, y=y)

    @classmethod
    def from_csv(cls, path: Union[str, os.PathLike], column: Optional[str] = None) -> "Table":
        """Reads columns ``t`` and ``column`` (default: the first other column) of a CSV with a header."""
        names, cols = _core._read_trace_csv(os.fspath(path))
        if "t" not in names or len(names) < 2:
            raise ValueError(f"{os.fspath(path)}: needs a column 't' and a value column; columns: {' '.join(names)}")
        col = next(n for n in names if n != "t") if column is None else column
        if col not in names:
            raise KeyError(f"{os.fspath(path)}: no column '{col}'; columns: {' '.join(names)}")
        return cls(cols["t"], cols[col])


class SignalSum(Signal):
    """The sum of several terms (``Sines(...) + Step(...)``)."""

    def __init__(self, terms: Sequence[Signal]):
        self.terms = list(terms)

    def to_json(self) -> list:
        out = []
        for t in self.terms:
            j = t.to_json()
            out.extend(j if isinstance(j, list) else [j])
        return out

    def __repr__(self) -> str:
        return " + ".join(repr(t) for t in self.terms)


def _terms(s: Signal) -> List[Signal]:
    return list(s.terms) if isinstance(s, SignalSum) else [s]


class _Raw(Signal):
    def __init__(self, body: Union[dict, list]):
        self.body = copy.deepcopy(body)

    def to_json(self):
        return self.body


def _as_signal(x: Any, what: str = "signal") -> Signal:
    if isinstance(x, Signal):
        return x
    if isinstance(x, (dict, list)):
        return _Raw(x)
    if isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool):
        return Constant(float(x))
    if callable(x):
        raise TypeError(f"{what}: a Python function cannot run in the compiled loop; sample it into "
                        f"fc.Table(t, f(t)) (linear in between), or build it from fc.Sines, fc.Step, fc.Ramp, fc.Chirp")
    raise TypeError(f"{what}: expected a number, a signal (fc.Sines, fc.Step, ...) or a dict, got {x!r}")


# ---- controllers and schedules ------------------------------------------------------------------

class Schedule:
    """Controllers handed over at given times: ``Schedule((0, fc.Twisting(...)), (15, fc.Cascade(...)))``.

    Each stage is ``(t, controller)`` or ``(t, controller, bumpless)``; ``None`` as controller is
    control off. The first stage starts at 0. While a stage drives, later cascades' observers track
    the plant, so they start warm; ``bumpless`` (default True) lets the incoming controller start
    from the outgoing one's last output where it can.
    """

    def __init__(self, *stages: Tuple[Any, ...]):
        if len(stages) == 1 and isinstance(stages[0], list):
            stages = tuple(stages[0])
        self.stages = []
        for k, st in enumerate(stages):
            if not isinstance(st, (tuple, list)) or len(st) not in (2, 3):
                raise TypeError(f"schedule.{k}: expected (t, controller) or (t, controller, bumpless), got {st!r}")
            t, c = st[0], st[1]
            bumpless = bool(st[2]) if len(st) == 3 else True
            self.stages.append((t, c, bumpless))

    def __repr__(self) -> str:
        return "Schedule(" + ", ".join(f"({t!r}, {c!r}, {b!r})" for t, c, b in self.stages) + ")"


def _controller_sections(controller: Any) -> Tuple[Dict[str, dict], Optional[list]]:
    """Sections and schedule for a controller, a Schedule, or None (control off)."""
    if controller is None:
        return {}, [{"t": 0.0, "controller": "none"}]
    if isinstance(controller, Schedule):
        sections: Dict[str, dict] = {}
        sched = []
        named = [c for _, c, _ in controller.stages if c is not None]
        for k, (t, c, b) in enumerate(controller.stages):
            if c is None:
                sched.append({"t": float(t), "controller": "none", "bumpless": b})
                continue
            sec = _typed(c, _CONTROLLERS, "type", f"schedule.{k}.controller")
            if sec["type"] == "none":  # the built-in off controller needs no section
                sched.append({"t": float(t), "controller": "none", "bumpless": b})
                continue
            name = "controller" if c is named[-1] else sec["type"].replace("-", "_")
            base, i = name, 2
            while name in sections:
                name, i = f"{base}{i}", i + 1
            sections[name] = sec
            sched.append({"t": float(t), "controller": name, "bumpless": b})
        return sections, sched
    if type(controller).__name__ == "Switcher" and type(controller).__module__ == _core.__name__:
        raise TypeError("controller: fc.Switcher is the step-by-step hand-over object; in a loop, write "
                        "fc.Schedule((0, first), (t_switch, second)) (any controllers, any number of stages)")
    return {"controller": _typed(controller, _CONTROLLERS, "type", "controller")}, None


def _plant_sections(plant: Any, friction: Any) -> Dict[str, dict]:
    if isinstance(plant, _core.ChainedPlant):
        if friction is not None:
            raise TypeError("friction: an fc.ChainedPlant has no friction model to set; its friction is part of "
                            "its f(x, d)")
        return {"plant": _chained_section(plant)}
    out = {"plant": _typed(plant, _PLANTS, "type", "plant")}
    if friction is None and not isinstance(plant, dict) and hasattr(plant, "friction"):
        friction = plant.friction
    if friction is not None:
        out["friction"] = _typed(friction, _FRICTION, "model", "friction")
    return out


def _chained_section(plant: Any) -> dict:
    """The description's record of an fc.ChainedPlant: its sizes and initial state (the callables stay
    with the Loop object)."""
    return {"type": "chained", "n": int(plant.nx), "j": int(plant.n_chain),
            "x0": [float(v) for v in plant.initial_state()]}


def _check_chained(desc: dict, plant: Any) -> Any:
    """`plant` for a description, checked: an fc.ChainedPlant for a 'chained' plant section, or None."""
    if plant is None:
        return None
    if not isinstance(plant, _core.ChainedPlant):
        raise TypeError(f"plant: expected the fc.ChainedPlant whose callables a 'chained' plant section stands for, "
                        f"got {type(plant).__name__}")
    kind = desc.get("plant", {}).get("type")
    if kind != "chained":
        raise ValueError(f"plant: an fc.ChainedPlant was given for a description whose plant.type is {kind!r}, "
                         f"not 'chained'")
    return plant


class Loop:
    """One closed loop as data: plant, friction, controllers, schedule, reference, disturbance, run options.

    Parameters
    ----------
    plant : fc.CoulombMass, fc.Pendulum, fc.InductionMotor, fc.Maglev, fc.ChainedPlant, or dict
        The plant; a plant with a friction template carries its friction model (``friction=``).
        An ``fc.ChainedPlant`` (f and g in Python, a chain of 2 or 3, at most 8 states) runs in the
        same compiled loop, its functions called from the integrator; the description records its
        sizes and initial state (``plant.type = "chained"``), the Loop object keeps the callables.
    friction : fc.LuGre, fc.Coulomb, ..., or dict, optional
        Overrides the plant's friction model.
    controller : controller, fc.Schedule, or None
        ``fc.Cascade`` (IHOSMC), ``fc.Twisting``, ``fc.SuperTwisting``, ``fc.Pid``, ``fc.NullController``,
        a dict ``{"type": ..., ...}``, a :class:`Schedule` of them, or None (open loop).
    reference, disturbance : signal, number or dict
        ``fc.Sines(...) + fc.Step(...)``, a constant, or the description's JSON.
    sensors : dict, optional
        ``{"y1": fc.Sensor(counts_per_unit=4096 / (2 * np.pi)), "y3": fc.Sensor(noise_sd=0.01)}``: what the
        controller reads of each channel (noise, quantisation, delay); other channels are read exactly.
        Needs a sampled controller (``sample_time > 0``).
    differentiator : fc.Differentiator, (channel, fc.Differentiator) or dict, optional
        Levant's differentiator on a channel (y1 by default), whose next ``order`` channels the
        controller then reads from its estimates: position-only feedback. Sampled controllers only.
    options : dict, optional
        The loop's default run options (``t_end``, ``integrator``, ``rtol``, ..., ``window``).
        Unset ones are ``t_end = 10``, ``integrator = "cvode"``, ``rtol = 1e-6``, ``atol = 1e-8``,
        no ``max_step``, ``dt_out = 0.01``: docs/loops.md. ``integrator = "auto"`` is DOPRI5, or
        CVODE where the loop is stiff (docs/integrators.md).
    name, summary : str, optional

    Every parameter is checked when the loop is built: a bad one raises ValueError (or KeyError for
    an unknown name) naming it, as the CLI does.
    """

    def __init__(self, plant: Any = None, *, friction: Any = None, controller: Any = None,
                 reference: Any = 0.0, disturbance: Any = 0.0, sensors: Optional[dict] = None,
                 differentiator: Any = None, options: Optional[dict] = None,
                 name: Optional[str] = None, summary: Optional[str] = None):
        if plant is None:
            raise TypeError("Loop: plant is required (fc.CoulombMass(), fc.Pendulum(), fc.InductionMotor(), fc.Maglev())")
        d: Dict[str, Any] = {}
        if name is not None:
            d["name"] = name
        if summary is not None:
            d["summary"] = summary
        d.update(_plant_sections(plant, friction))
        self._plant = plant if isinstance(plant, _core.ChainedPlant) else None
        sections, sched = _controller_sections(controller)
        d.update(sections)
        if sched is not None:
            d["schedule"] = sched
        d["reference"] = _as_signal(reference, "reference").to_json()
        d["disturbance"] = _as_signal(disturbance, "disturbance").to_json()
        if sensors is not None:
            d["sensors"] = _sensors_json(sensors)
        if differentiator is not None:
            d["differentiator"] = _differentiator_json(differentiator)
        if options:
            d["options"] = _options_json(options)
        self._desc = _normalize(d)

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def from_description(cls, description: dict, plant: Any = None) -> "Loop":
        """A loop from its JSON description (a dict as ``frictionctl new`` prints it).

        ``plant``: for a description whose ``plant.type`` is ``"chained"``, the ``fc.ChainedPlant``
        whose f and g it runs with (a description records only the plant's sizes and initial state).
        """
        self = cls.__new__(cls)
        self._desc = _normalize(copy.deepcopy(description))
        self._plant = _check_chained(self._desc, plant)
        return self

    @classmethod
    def preset(cls, name: str) -> "Loop":
        """One of the chapter's scenarios (``fc.scenarios()``) as a loop to start from."""
        return cls.from_description(json.loads(_core._preset(name)))

    @classmethod
    def read(cls, path: Union[str, os.PathLike], plant: Any = None) -> "Loop":
        """A description file, or the sidecar of an earlier run (which reproduces that run).
        ``plant``: as in :meth:`from_description`, for a ``"chained"`` plant."""
        path = os.fsdecode(path)
        with open(path, encoding="utf-8") as f:
            try:
                d = json.load(f, object_pairs_hook=_unique_keys)
            except _DuplicateKey as e:
                raise ValueError(f"{path}: {e}") from None
            except json.JSONDecodeError as e:
                raise ValueError(f"{path}: not valid JSON: {e}") from None
            except UnicodeDecodeError as e:
                raise ValueError(f"{path}: not UTF-8 text: {e}") from None
            except RecursionError:
                raise ValueError(f"{path}: JSON nested too deeply") from None
        if not isinstance(d, dict):
            raise ValueError(f"{path}: a loop description is a JSON object, got {type(d).__name__}")
        if "parameters" in d:
            side, d = d, dict(d["parameters"])
            for k in ("name", "summary"):
                if isinstance(side.get("scenario" if k == "name" else k), str):
                    d[k] = side["scenario" if k == "name" else k]
            if isinstance(side.get("options"), dict):
                d["options"] = {k: v for k, v in side["options"].items() if k not in ("window_note", "saturation_note")}
        # relative table files are beside the description, by the CLI's rule (the core's)
        from .scenarios import _checked_json
        d = json.loads(_core._resolve_table_files(_checked_json(d), os.fsencode(path)))  # bytes: any file name
        return cls.from_description(d, plant)

    # -- the description ------------------------------------------------------------------------
    @property
    def description(self) -> dict:
        """The whole description (a copy), every parameter filled in."""
        return copy.deepcopy(self._desc)

    def to_json(self, path: Union[str, os.PathLike, None] = None, indent: int = 2) -> str:
        """The description as JSON text; written to ``path`` if given (``frictionctl run PATH`` runs it)."""
        text = json.dumps(self._desc, indent=indent) + "\n"
        if path is not None:
            _core._write_text(os.fspath(path), text)
        return text

    def set(self, key: str, value: Any) -> "Loop":
        """Changes one parameter by its dotted name (``"friction.model"``, ``"controller.delta1"``,
        ``"schedule.1.t"``, ``"reference.0.height"``) and returns the loop. A new ``type``/``model``
        resets that section to the new type's defaults. The loop is checked afterwards."""
        return self.update({key: value})

    def update(self, changes: Dict[str, Any]) -> "Loop":
        """Changes several parameters at once (``{"controller.delta1": [...], "controller.delta2": [...]}``,
        or a section with a dict), then checks the loop: intermediate states may be invalid."""
        from .scenarios import _overrides
        self._desc = json.loads(_core._with_values(json.dumps(self._desc), _overrides(dict(changes))))
        if self._desc["plant"]["type"] != "chained":  # a new plant type leaves the callables behind
            self._plant = None
        return self

    @property
    def plant(self) -> Any:
        """The ``fc.ChainedPlant`` a ``"chained"`` plant section runs with, else None (the plant is data)."""
        return self._plant

    def describe(self) -> dict:
        """Every parameter with value, unit, doc and allowed range (as ``frictionctl describe``)."""
        return json.loads(_core._describe(json.dumps(self._desc), True))

    def simulate(self, **kwargs: Any):
        """Same as ``fc.simulate(self, **kwargs)``."""
        from .scenarios import simulate
        return simulate(self, **kwargs)

    @property
    def name(self) -> str:
        return self._desc.get("name", "loop")

    def __eq__(self, other: Any) -> bool:
        return isinstance(other, Loop) and other._desc == self._desc and other._plant is self._plant

    def __repr__(self) -> str:
        d = self._desc
        fr = f", friction {d['friction']['model']}" if "friction" in d else ""
        stages = " -> ".join(
            f"{s['controller']}" + (f"({d[s['controller']]['type']})" if s["controller"] in d else "") + f"@{s['t']:g}"
            for s in d["schedule"])
        return f"<Loop {self.name}: plant {d['plant']['type']}{fr}, {stages}>"


def _sensors_json(sensors: Any) -> dict:
    if not isinstance(sensors, dict):
        raise TypeError(f"sensors: expected a dict {{'y1': fc.Sensor(...) or dict, ...}}, got {sensors!r}")
    out = {}
    for ch, s in sensors.items():
        if isinstance(s, _core.Sensor):
            out[ch] = dict(s.params)
        elif isinstance(s, dict):
            out[ch] = {k: _plain(v) for k, v in s.items()}
        else:
            raise TypeError(f"sensors.{ch}: expected fc.Sensor(...) or a dict of its parameters, got {s!r}")
    return out


def _differentiator_json(diff: Any) -> dict:
    if isinstance(diff, _core.Differentiator):
        return {"channel": 1, **dict(diff.params)}
    if isinstance(diff, tuple) and len(diff) == 2 and isinstance(diff[1], _core.Differentiator):
        return {"channel": _plain(diff[0]), **dict(diff[1].params)}
    if isinstance(diff, dict):
        return {k: _plain(v) for k, v in diff.items()}
    raise TypeError("differentiator: expected fc.Differentiator(...) (on y1), (channel, fc.Differentiator(...)) or a "
                    f"dict with 'channel' and its parameters, got {diff!r}")


class _DuplicateKey(ValueError):
    pass


def _unique_keys(pairs: List[Tuple[str, Any]]) -> dict:
    """json.load's object_pairs_hook that refuses a key given twice in one object (the CLI's
    parser does; Python's would keep the last)."""
    d = dict(pairs)
    if len(d) != len(pairs):
        keys = [k for k, _ in pairs]
        k = next(k for k in keys if keys.count(k) > 1)
        raise _DuplicateKey(f"'{k}' given twice in one object (the keys of a JSON object must differ)")
    return d


def _normalize(d: dict) -> dict:
    from .scenarios import _checked_json
    return json.loads(_core._normalize(_checked_json(d)))


def _options_json(options: dict) -> dict:
    out = {}
    for k, v in options.items():
        if k == "window" and isinstance(v, tuple):
            v = list(v)  # its values are the core's to check: "window: expected [t0, t1] (numbers; ...)"
        out[k] = _plain(v)
    return out
