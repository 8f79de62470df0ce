"""``fc.integrate``: a plant's open-loop ODE over given output times, with a named result.

The integration itself is ``_core.integrate`` (C++: CVODE, DOP853, DOPRI5, RODAS or RK4 on the concrete plant type);
this module gives its answer the shape scipy and python-control users expect: states as rows,
times as columns, fields by name.
"""

from __future__ import annotations

import difflib
import re
import warnings
from typing import Any, Iterator

import numpy as np

from . import _core

__all__ = ["integrate", "IntegrationResult"]


class IntegrationResult:
    """What :func:`integrate` returns.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        The output times (``time`` too, python-control's name).
    y : ndarray, shape (nx, nt)
        The states at the output times, one row per state as ``scipy.integrate.solve_ivp``'s
        ``y`` (``states`` too, python-control's name). ``y[:, k]`` is the state at ``t[k]``.
    stats : dict
        Solver statistics: steps, rhs_evals, jac_evals, ..., method, jacobian.
    inputs : ndarray, shape (nt,)
        The input u at the output times: the constant or the samples given, or the callable
        evaluated at ``(t[k], y[:, k])`` (computed when first asked for).

    Unpacking it as the tuple ``t, x, stats`` of earlier versions still works for now, with
    ``x`` shaped (nt, nx) as it was, but warns (DeprecationWarning): use the attributes.
    """

    def __init__(self, t: np.ndarray, x: np.ndarray, stats: dict, u: Any):
        self.t = t
        self._x = x  # (nt, nx), as the compiled core returns it; y is its transposed view
        self.y = x.T
        self.stats = stats
        self._u = u
        self._inputs = None

    # python-control's names
    @property
    def time(self) -> np.ndarray:
        return self.t

    @property
    def states(self) -> np.ndarray:
        return self.y

    @property
    def inputs(self) -> np.ndarray:
        if self._inputs is None:
            u = self._u
            if callable(u):
                vals = np.array([float(u(tk, self._x[k])) for k, tk in enumerate(self.t)])
            else:
                vals = np.broadcast_to(np.asarray(u, dtype=float), self.t.shape).copy()
            self._inputs = vals
        return self._inputs

    def __repr__(self) -> str:
        nx, nt = self.y.shape
        return (f"<IntegrationResult: {nt} times, {nx} states, {self.stats.get('method', '?')}, "
                f"{self.stats.get('steps', '?')} steps>")

    # the (t, x, stats) tuple of earlier versions
    def _legacy(self) -> tuple:
        warnings.warn("fc.integrate returns a result object: unpacking it as (t, x, stats) with x of shape (nt, nx) "
                      "is deprecated; use res.t, res.y (shape (nx, nt)) and res.stats", DeprecationWarning,
                      stacklevel=3)
        return (self.t, self._x, self.stats)

    def __iter__(self) -> Iterator[Any]:
        return iter(self._legacy())

    def __getitem__(self, i):
        return self._legacy()[i]

    def __len__(self) -> int:
        return 3


def _option_names() -> tuple:
    """The keyword options of _core.integrate, from pybind11's signature line."""
    first = (_core.integrate.__doc__ or "").splitlines()[:1]
    names = re.findall(r"(\w+): ", first[0]) if first else []
    return tuple(n for n in names if n not in ("plant", "x0", "t", "u", "d"))


_OPTIONS = _option_names()


def integrate(plant, x0, t, u=0.0, d=0.0, **options) -> IntegrationResult:
    for key in options:
        if _OPTIONS and key not in _OPTIONS:  # pybind11 would dump its whole signature
            close = difflib.get_close_matches(key, _OPTIONS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise TypeError(f"integrate() got an unexpected keyword argument '{key}'{hint}; its options: "
                            f"{', '.join(_OPTIONS)}")
    res_t, x, stats = _core.integrate(plant, x0, t, u, d, **options)
    return IntegrationResult(res_t, x, stats, u)


def _docstring() -> str:
    doc = _core.integrate.__doc__ or ""
    lines = doc.splitlines()
    if lines and lines[0].startswith("integrate("):  # pybind11's signature line
        lines = lines[1:]
    doc = "\n".join(lines).strip("\n")
    head, sep, _ = doc.partition("\nReturns\n-------\n")
    body = head if sep else doc
    raises = doc[doc.find("\nRaises\n------\n"):] if "\nRaises\n------\n" in doc else ""
    return (body.rstrip() + "\n\nReturns\n-------\nIntegrationResult\n"
            "    ``.t`` (nt,), ``.y`` (nx, nt): one row per state, ``.stats`` (dict), and python-control's\n"
            "    ``.time``, ``.states``, ``.inputs``. Unpacking it as ``t, x, stats`` (x of shape (nt, nx))\n"
            "    still works but is deprecated.\n" + raises)


integrate.__doc__ = _docstring()
