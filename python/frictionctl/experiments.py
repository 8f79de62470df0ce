"""Friction identification experiments, simulated: the data a lab would record, on any plant with
any friction model, with seeded sensor noise and quantisation.

Each function runs the compiled loop (``fc.simulate``) on a plant that has a friction section
(``fc.CoulombMass``, ``fc.InductionMotor``) and returns an :class:`Experiment`, whose ``data`` are
the measured columns and whose :meth:`Experiment.to_csv` writes them as a lab would::

    ex = fc.experiments.velocity_steps(fc.LuGre(), noise={"F": 0.01}, seed=1)
    ex.to_csv("curve.csv")                       # v, F, F_std, n: one row per velocity plateau
    fit = fc.identify("curve.csv", model="lugre", experiment="steady")

- :func:`velocity_steps`: the steady friction curve. The plant is driven through a staircase of
  constant velocities by a stiff IHOSMC cascade tracking a position ramp; each plateau's settled
  part is averaged into one row.
- :func:`force_ramp`: break-away. A slowly rising force on the body at rest, open loop.
- :func:`presliding`: small sinusoidal forces, below break-away, open loop.
- :func:`trajectory`: any applied force, open loop: the record a simulation-based fit uses.

Columns (SI units; for the induction motor read N m for N and rad for m):

======  =========  =================================================================
t       s          sample time
x       m          position of the body (x1)
v       m/s        velocity (x2)
F       N          friction force, as a force sensor in the contact would read it
u       N          force applied to the body (the motor: a shaft torque, applied
                   through the load channel, tau_l = -u)
======  =========  =================================================================

A steady curve has ``v, F, F_std, n`` instead: the plateau means of velocity and force, the
standard deviation of the force samples and their number.
"""

from __future__ import annotations

import copy
import json
import math
import os
from typing import Any, Dict, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core

__all__ = ["Experiment", "velocity_steps", "force_ramp", "presliding", "trajectory", "measure"]

_DRIVE = {"coulomb-mass": 1.0, "induction-motor": -1.0}  # applied force -> disturbance
# A stiff velocity loop for the staircase (the chapter's tracking gains let the body stick and
# slip at low speeds, which is the hunting a friction experiment must avoid).
_RIG_GAINS = {
    "coulomb-mass": {"type": "ihosmc", "delta1": [100.0, 2000.0], "delta2": [10.0, 200.0], "lambda": [20.0, 200.0]},
    "induction-motor": {"type": "ihosmc", "delta1": [100.0, 2000.0, 5000.0], "delta2": [10.0, 200.0, 500.0],
                        "lambda": [20.0, 200.0, 500.0], "g": [1.0, 100.0, 50.0]},
}


class Experiment:
    """A simulated identification experiment: measured columns plus how they were made.

    Attributes
    ----------
    kind : str
        ``"steady"``, ``"breakaway"``, ``"presliding"`` or ``"trajectory"`` (the ``experiment``
        argument of :func:`fc.identify` that fits it).
    data : dict of ndarray
        The measured columns (noise and quantisation applied).
    clean : dict of ndarray
        The same columns without noise and quantisation.
    trace : fc.Trace
        The simulation the experiment was recorded from (noise-free, every state).
    meta : dict
        Plant, true friction model, sensor noise, quantisation, seed, settings; and for a steady
        curve the plateaus left out because the velocity did not settle (``dropped``).
    """

    def __init__(self, kind: str, data: Dict[str, np.ndarray], clean: Dict[str, np.ndarray], trace: Any, meta: dict):
        self.kind = kind
        self.experiment = kind
        self.data = data
        self.clean = clean
        self.trace = trace
        self.meta = meta
        self.name = f"{kind} experiment"

    @property
    def columns(self):
        return list(self.data)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[name]
        except KeyError:
            raise KeyError(f"no column '{name}'; columns: {', '.join(self.data)}") from None

    def __len__(self) -> int:
        return len(next(iter(self.data.values())))

    def __repr__(self) -> str:
        return (f"<Experiment {self.kind} on {self.meta['plant']['type']} with {self.meta['friction']['model']}: "
                f"{len(self)} rows, columns {', '.join(self.data)}>")

    @property
    def truth(self) -> dict:
        """The friction section the data were simulated with."""
        return copy.deepcopy(self.meta["friction"])

    def to_csv(self, path: Union[str, os.PathLike], sidecar: bool = True) -> str:
        """Writes the measured columns as CSV (header row, then numbers), atomically, and beside it
        a JSON sidecar (same name, ``.json``) with ``meta``. Returns the path."""
        path = os.fspath(path)
        names = list(self.data)
        side = json.dumps({"experiment": self.meta}, indent=2) + "\n" if sidecar else ""
        _core._write_trace(path, names, [np.asarray(self.data[n], float) for n in names], side, bool(sidecar))
        return path

    def to_pandas(self):
        """The measured columns as a pandas DataFrame (meta in ``df.attrs``)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Experiment.to_pandas needs pandas, which is not installed: pip install pandas") from None
        df = pd.DataFrame(dict(self.data))
        df.attrs.update(self.meta)
        return df

    def remeasure(self, noise: Optional[Mapping[str, float]] = None, quantization: Optional[Mapping[str, float]] = None,
                  seed: Optional[int] = 0) -> "Experiment":
        """The same run measured again with other sensors or another seed (no new simulation)."""
        seed = _seed(seed)
        meta = dict(self.meta, noise=dict(noise or {}), quantization=dict(quantization or {}), seed=seed)
        if self.kind == "steady":
            data, meta2 = _plateaus(self.trace, self.meta["plateaus"], noise, quantization, seed)
            meta.update(meta2)
            return Experiment(self.kind, data, self.clean, self.trace, meta)
        return Experiment(self.kind, measure(self.clean, noise, quantization, seed), self.clean, self.trace, meta)


# ---- sensors ---------------------------------------------------------------------------------

def measure(columns: Mapping[str, Any], noise: Optional[Mapping[str, float]] = None,
            quantization: Optional[Mapping[str, float]] = None, seed: Optional[int] = 0) -> Dict[str, np.ndarray]:
    """Sensor readings of noise-free columns: Gaussian noise of standard deviation ``noise[c]``,
    then rounding to multiples of ``quantization[c]`` (an encoder's count, an ADC's step).

    Parameters
    ----------
    columns : dict of array_like
    noise, quantization : dict, optional
        Per column name; columns not named are exact. ``t`` is never perturbed.
    seed : int or None
        The noise stream (numpy's default generator); the same seed gives the same readings.
    """
    noise = dict(noise or {})
    quantization = dict(quantization or {})
    cols = {k: np.array(v, dtype=float) for k, v in columns.items()}
    for what, table in (("noise", noise), ("quantization", quantization)):
        for k, s in table.items():
            if k not in cols:
                raise KeyError(f"{what}.{k}: no such column; columns: {', '.join(cols)}")
            if k == "t":
                raise ValueError(f"{what}.t: the sample times are exact")
            if isinstance(s, bool) or not isinstance(s, (int, float, np.integer, np.floating)) or not (s >= 0) \
                    or not math.isfinite(s):
                raise ValueError(f"{what}.{k} = {s!r}: must be a finite number >= 0")
    rng = np.random.default_rng(seed)
    out = {}
    for k in cols:  # a fixed order: the same seed draws the same numbers for each column
        y = cols[k]
        if noise.get(k, 0) > 0:
            y = y + float(noise[k]) * rng.standard_normal(y.shape)
        q = float(quantization.get(k, 0) or 0)
        if q > 0:
            y = np.round(y / q) * q
        out[k] = y
    return out


# ---- set-up shared by the experiments ---------------------------------------------------------

def _setup(friction: Any, plant: Any):
    """(plant section, friction section, friction object) of a plant with a friction section."""
    from .loop import _FRICTION, _plant_sections, _typed
    if plant is None:
        plant = _core.CoulombMass()
    if isinstance(plant, str):
        from .loop import Loop
        desc = Loop.preset(plant).description
        psec, fsec = desc["plant"], desc.get("friction")
    elif isinstance(plant, dict):
        psec = copy.deepcopy(plant.get("plant", plant))
        fsec = copy.deepcopy(plant.get("friction")) if "plant" in plant else None
    else:
        secs = _plant_sections(plant, None)
        psec, fsec = secs["plant"], secs.get("friction")
    if psec.get("type") not in _DRIVE:
        raise ValueError(f"plant: '{psec.get('type')}' has its friction in its own equations; an identification "
                         f"experiment needs a plant with a friction section: {', '.join(_DRIVE)}")
    if friction is not None:
        fsec = _typed(friction, _FRICTION, "model", "friction")
    if fsec is None:
        fsec = {"model": "coulomb" if psec["type"] == "coulomb-mass" else "lugre"}
    from .loop import Loop
    desc = Loop.from_description({"plant": psec, "friction": fsec}).description  # checked, defaults filled in
    fsec = desc["friction"]
    cls = {"coulomb": "Coulomb", "dahl": "Dahl", "stribeck": "Stribeck", "lugre": "LuGre", "stick-slip": "StickSlip"}
    obj = getattr(_core, cls[fsec["model"]])(**{k: v for k, v in fsec.items() if k != "model"})
    return desc["plant"], fsec, obj


def _level(fsec: dict) -> float:
    """The break-away level of a friction section (where sliding starts)."""
    m = fsec["model"]
    if m in ("coulomb", "stribeck", "lugre"):
        return float(max(fsec["Fs"], fsec["Fc"]))
    if m == "stick-slip":
        return float(fsec["tau_st"] + fsec["beta1"])
    return float(fsec["Fc"])


def _options(fsec: dict, options: Optional[dict]) -> dict:
    """Run options: CVODE at tight tolerances, RK4 for the laws with a bare sign(v) (CVODE cannot
    pass through their chattering at rest, docs/loops.md)."""
    bare_sign = fsec["model"] in ("stribeck", "stick-slip") or (fsec["model"] == "coulomb" and fsec.get("dv", 0) == 0)
    options = dict(options or {})
    # the defaults of the integrator that runs: the caller's, else RK4 for a bare sign(v)
    integrator = options.get("integrator", "rk4" if bare_sign else None)
    if integrator == "rk4":
        o = {"integrator": "rk4", "dt": 1e-5}
    else:
        o = {"rtol": 1e-10, "atol": 1e-12}
    o.update(options)
    return o


def _whole_samples(name: str, seconds: float, rate: float) -> int:
    """The samples in `seconds` at `rate`; a time that is not a whole number of them is refused, where
    the last sample would come early or late while the record says `rate`."""
    n = seconds * rate
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ValueError(f"{name} = {seconds!r} s at rate = {rate!r} Hz is {n!r} samples: must be a whole number of "
                         f"samples (1 / rate = {1.0 / rate!r} s)")
    return int(round(n))


def _seed(seed: Optional[int]) -> int:
    """The noise seed a measurement uses and records: the one given, or (None) one drawn from the
    operating system's entropy, so that a run with fresh noise can still be repeated."""
    return int(np.random.SeedSequence().entropy % 2 ** 63) if seed is None else seed


def _recorded(opts: dict) -> dict:
    """Run options as the sidecar's JSON records them: no limit on the step (inf) as null."""
    return {k: None if k == "max_step" and v == math.inf else v for k, v in opts.items()}


def _positive(name: str, x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)) or not (x > 0) or not math.isfinite(x):
        raise ValueError(f"{name} = {x!r}: must be a finite number > 0")
    return float(x)


def _sample(tr, psec: dict, applied: np.ndarray) -> Dict[str, np.ndarray]:
    return {"t": np.asarray(tr["t"]), "x": np.asarray(tr["x1"]), "v": np.asarray(tr["x2"]), "F": np.asarray(tr["F"]),
            "u": applied}


def _open_loop(kind: str, psec: dict, fsec: dict, force: Any, t_end: float, rate: float, noise, quantization, seed,
               options, settings: dict) -> Experiment:
    from .loop import Loop, _as_signal
    from .scenarios import simulate
    sig = _as_signal(force, "force")
    drive = _DRIVE[psec["type"]]
    # The rig applies the force as a digital actuator does: its samples at the sensor rate,
    # linear in between; so the u column is exactly the input the plant got.
    n = _whole_samples("duration", t_end, rate)
    ts = np.arange(n + 1) / rate
    ts[-1] = t_end
    applied = np.asarray(sig(ts), dtype=float)
    scaled = {"type": "table", "t": ts.tolist(), "y": (drive * applied).tolist()}
    loop = Loop.from_description({"plant": psec, "friction": fsec, "schedule": [{"t": 0.0, "controller": "none"}],
                                  "disturbance": scaled})
    opts = _options(fsec, options)
    seed = _seed(seed)
    tr = simulate(loop, t_end=t_end, dt_out=1.0 / rate, **opts)
    if len(tr["t"]) != ts.size or not np.allclose(tr["t"], ts, rtol=0, atol=1e-9 * max(1.0, t_end)):
        applied = np.interp(tr["t"], ts, applied)
    clean = _sample(tr, psec, applied)
    meta = {"kind": kind, "plant": psec, "friction": fsec, "noise": dict(noise or {}),
            "quantization": dict(quantization or {}), "seed": seed, "rate": rate, "t_end": t_end,
            "force": sig.to_json(), "options": _recorded(opts), **settings}
    return Experiment(kind, measure(clean, noise, quantization, seed), clean, tr, meta)


# ---- the experiments -------------------------------------------------------------------------

def velocity_steps(friction: Any = None, *, plant: Any = None, velocities: Optional[Sequence[float]] = None,
                   hold: float = 2.0, settle: Optional[float] = None, rate: float = 100.0,
                   noise: Optional[Mapping[str, float]] = None, quantization: Optional[Mapping[str, float]] = None,
                   seed: Optional[int] = 0, controller: Any = None, options: Optional[dict] = None) -> Experiment:
    """The steady friction curve: a staircase of constant velocities, one averaged row per plateau.

    Parameters
    ----------
    friction : friction model object or dict, optional
        The true friction (default: the plant's).
    plant : fc.CoulombMass, fc.InductionMotor, dict or preset name, optional
        Default ``fc.CoulombMass()``.
    velocities : sequence of float, optional
        The plateaus, in the order driven; default 8 speeds from 1e-4 to 0.1 (log spaced), forward
        then backward. Zero is not allowed (the steady curve is for sliding).
    hold : float
        Duration of each plateau [s].
    settle : float, optional
        Time after each step before averaging starts (default hold / 2).
    rate : float
        Sample rate of the sensors [Hz]; the averages are over the samples.
    noise, quantization : dict, optional
        Sensor noise (standard deviation) and quantisation step per sample column (``x``, ``v``,
        ``F``, ``u``); applied to the samples before averaging.
    seed : int or None
        The noise stream; None draws one from the operating system's entropy and records it in
        ``meta["seed"]``, so the readings can be made again.
    controller : controller or dict, optional
        The rig's velocity loop (default: a stiff IHOSMC cascade tracking the position ramp).
    options : dict, optional
        Run options for ``fc.simulate`` (default CVODE at rtol 1e-10; RK4 for static laws with a bare sign).

    Returns
    -------
    Experiment
        kind ``"steady"``, columns ``v, F, F_std, n``. A plateau whose velocity did not settle
        (ripple above 5 % of its speed, e.g. stick-slip hunting) is left out and named in
        ``meta["dropped"]``.
    """
    from .loop import _CONTROLLERS, Loop, _typed
    from .scenarios import simulate
    psec, fsec, _ = _setup(friction, plant)
    if velocities is None:
        sp = np.geomspace(1e-4, 1e-1, 8)
        velocities = np.concatenate([sp, -sp])
    vel = np.asarray(velocities, dtype=float).ravel()
    if vel.size == 0 or not np.isfinite(vel).all() or (vel == 0).any():
        raise ValueError("velocities: expected finite, nonzero speeds (the steady curve is for sliding)")
    hold = _positive("hold", hold)
    settle = 0.5 * hold if settle is None else float(settle)
    if not (0 <= settle < hold):
        raise ValueError(f"settle = {settle!r}: must be in [0, hold)")
    rate = _positive("rate", rate)
    _whole_samples("hold", hold, rate)
    ts = [0.0]
    xs = [0.0]
    for v in vel:
        ts.append(ts[-1] + hold)
        xs.append(xs[-1] + v * hold)
    ctrl = _RIG_GAINS[psec["type"]] if controller is None else _typed(controller, _CONTROLLERS, "type", "controller")
    loop = Loop.from_description({"plant": psec, "friction": fsec, "controller": ctrl,
                                  "reference": {"type": "table", "t": ts, "y": xs}})
    opts = _options(fsec, options)
    tr = simulate(loop, t_end=ts[-1], dt_out=1.0 / rate, **opts)
    plateaus = [[ts[k] + settle, ts[k + 1], float(v)] for k, v in enumerate(vel)]
    seed = _seed(seed)
    data, extra = _plateaus(tr, plateaus, noise, quantization, seed)
    clean, _ = _plateaus(tr, plateaus, None, None, None)
    meta = {"kind": "steady", "plant": psec, "friction": fsec, "noise": dict(noise or {}),
            "quantization": dict(quantization or {}), "seed": seed, "rate": rate, "hold": hold, "settle": settle,
            "velocities": vel.tolist(), "controller": loop.description["controller"], "options": _recorded(opts), "plateaus": plateaus, **extra}
    return Experiment("steady", data, clean, tr, meta)


def _plateaus(tr, plateaus, noise, quantization, seed):
    """Plateau means of the sensor readings; plateaus whose (noise-free) velocity did not settle are dropped."""
    t = np.asarray(tr["t"])
    samples = measure({"x": tr["x1"], "v": tr["x2"], "F": tr["F"], "u": tr["u"]}, noise, quantization, seed)
    rows = {"v": [], "F": [], "F_std": [], "n": []}
    dropped = []
    for t0, t1, target in plateaus:
        m = (t >= t0) & (t < t1)
        vc = np.asarray(tr["x2"])[m]
        if m.sum() < 2 or np.std(vc) > 0.05 * abs(target) or abs(np.mean(vc) - target) > 0.05 * abs(target):
            dropped.append(target)
            continue
        rows["v"].append(float(np.mean(samples["v"][m])))
        rows["F"].append(float(np.mean(samples["F"][m])))
        rows["F_std"].append(float(np.std(samples["F"][m], ddof=1)))
        rows["n"].append(float(m.sum()))
    return {k: np.asarray(v, dtype=float) for k, v in rows.items()}, {"dropped": dropped}


def force_ramp(friction: Any = None, *, plant: Any = None, peak: Optional[float] = None, duration: float = 10.0,
               rate: float = 1000.0, noise: Optional[Mapping[str, float]] = None,
               quantization: Optional[Mapping[str, float]] = None, seed: Optional[int] = 0,
               options: Optional[dict] = None) -> Experiment:
    """Break-away: a force rising linearly from 0 to ``peak`` over ``duration`` on the body at rest.

    ``peak`` defaults to 1.3 times the friction's break-away level (Fs, tau_st + beta1, or Dahl's Fc),
    so the record holds the pre-sliding creep, the break-away and the first sliding. Columns
    ``t, x, v, F, u``; fit it with ``fc.identify(ex, model, experiment="breakaway")``.
    """
    from .loop import Ramp
    psec, fsec, _ = _setup(friction, plant)
    duration = _positive("duration", duration)
    rate = _positive("rate", rate)
    peak = 1.3 * _level(fsec) if peak is None else _positive("peak", peak)
    return _open_loop("breakaway", psec, fsec, Ramp(0.0, duration, peak), duration, rate, noise, quantization, seed,
                      options, {"peak": peak, "duration": duration})


def presliding(friction: Any = None, *, plant: Any = None, amplitude: Optional[float] = None,
               frequencies: Sequence[float] = (1.0, 10.0), duration: float = 2.0, rate: float = 10000.0,
               noise: Optional[Mapping[str, float]] = None, quantization: Optional[Mapping[str, float]] = None,
               seed: Optional[int] = 0, options: Optional[dict] = None) -> Experiment:
    """Pre-sliding: a sum of small sines, ``amplitude / len(frequencies)`` each, below break-away.

    ``amplitude`` (the peak of the sum) defaults to half the friction's break-away level, so the
    contact deflects without sliding: the bristle stiffness and damping show, the sliding levels
    hardly. Frequencies in Hz. Columns ``t, x, v, F, u``.
    """
    from .loop import Sines
    psec, fsec, _ = _setup(friction, plant)
    duration = _positive("duration", duration)
    rate = _positive("rate", rate)
    fr = [_positive("frequencies", f) for f in np.atleast_1d(np.asarray(frequencies, dtype=float))]
    amp = 0.5 * _level(fsec) if amplitude is None else _positive("amplitude", amplitude)
    sig = Sines([amp / len(fr)] * len(fr), [2 * math.pi * f for f in fr])
    return _open_loop("presliding", psec, fsec, sig, duration, rate, noise, quantization, seed, options,
                      {"amplitude": amp, "frequencies": fr, "duration": duration})


def trajectory(friction: Any = None, *, plant: Any = None, force: Any = None, duration: float = 20.0,
               rate: float = 100.0, noise: Optional[Mapping[str, float]] = None,
               quantization: Optional[Mapping[str, float]] = None, seed: Optional[int] = 0,
               options: Optional[dict] = None) -> Experiment:
    """An open-loop record under an applied force, for a simulation-based fit (``experiment="trajectory"``).

    ``force`` is a signal (``fc.Sines``, ``fc.Chirp``, ``fc.Table``, a sum) or a number; default two
    sines, 1.2 and 0.33 times the break-away level at 0.6 and 2.1 rad/s, which make the body slide
    both ways and stick in between. Columns ``t, x, v, F, u``.
    """
    from .loop import Sines
    psec, fsec, _ = _setup(friction, plant)
    duration = _positive("duration", duration)
    rate = _positive("rate", rate)
    if isinstance(force, tuple) and len(force) == 2:
        from .loop import Table
        force = Table(*force)
    if force is None:
        lv = _level(fsec)
        force = Sines([1.2 * lv, 0.33 * lv], [0.6, 2.1])
    return _open_loop("trajectory", psec, fsec, force, duration, rate, noise, quantization, seed, options,
                      {"duration": duration})
