"""Traces: the table a run returns or a trace file holds, with the metadata that produced it."""

from __future__ import annotations

import errno
import json
import math
import os
import zipfile
from typing import Dict, Iterator, List, Optional

import numpy as np

from . import _core

__all__ = ["Trace", "read_trace"]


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
        The run options used (t_end, integrator, tolerances, steps; max_step inf: no limit).
    scenario : str or None
        The scenario name.
    meta : dict
        The whole sidecar (what ``frictionctl run`` writes as JSON beside the CSV).
    time, outputs, inputs : ndarray, shape (nt,)
        python-control's names for a single-input single-output response: the ``t``, ``x1``
        (the output y = x1 the cascade controls) and ``u`` (the input as applied) columns.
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

    # -- python-control's names (single input, single output) -------------------------------
    @property
    def time(self) -> np.ndarray:
        """The ``t`` column."""
        return self["t"]

    @property
    def outputs(self) -> np.ndarray:
        """The controlled output y = x1 (the ``x1`` column)."""
        return self["x1"]

    @property
    def inputs(self) -> np.ndarray:
        """The control input as applied to the plant (the ``u`` column)."""
        return self["u"]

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
        o = self.meta.get("options", {})
        if "max_step" in o and o["max_step"] is None:  # the sidecar's null: no limit, as fc.run takes it
            o = dict(o, max_step=math.inf)
        return o

    @property
    def scenario(self) -> Optional[str]:
        return self.meta.get("scenario")

    @property
    def description(self) -> dict:
        """The whole loop description that produced the trace (plant, friction, controllers, schedule,
        signals, run defaults); ``fc.Loop.from_description(tr.description)`` rebuilds the loop."""
        if "description" in self.meta:
            return self.meta["description"]
        d = dict(self.params)
        if self.scenario:
            d["name"] = self.scenario
        return d

    @property
    def loop(self):
        """The :class:`fc.Loop` that produced the trace, with the run options it used as its defaults."""
        from .loop import Loop
        d = dict(self.description)
        if self.options:
            d["options"] = {k: v for k, v in self.options.items() if k not in ("window_note", "saturation_note")}
        return Loop.from_description(d)

    def metrics_over(self, t0: float, t1: float) -> dict:
        """Metrics of the error column ``e`` and input ``u`` over [t0, t1] (same definitions as ``metrics``)."""
        sat = self["u"] != self["u_unsat"] if "u_unsat" in self else None
        return _core.metrics(self["t"], self["e"], self["u"], sat, t0, t1)

    # -- files -----------------------------------------------------------------------------
    def to_csv(self, path: str | os.PathLike, sidecar: bool = True) -> str:
        """Writes the CSV exactly as ``frictionctl run --out`` does, plus the JSON sidecar.

        Returns the path written. The sidecar goes beside it with the extension ``.json``; the two
        are committed together (a failure leaves an older pair as it was).
        """
        path = os.fspath(path)
        if path.lower().endswith(".npz"):
            raise ValueError(f"{path}: to_csv writes CSV; for an .npz archive use to_npz")
        return self._write(path, sidecar)

    def to_npz(self, path: str | os.PathLike, sidecar: bool = True) -> str:
        """Writes the trace as a NumPy archive (one float64 array per column, as ``frictionctl run
        -o FILE.npz``), plus the JSON sidecar; :func:`read_trace` and ``numpy.load`` read it back.
        Several times smaller and faster than CSV for long runs."""
        path = os.fspath(path)
        if not path.lower().endswith(".npz"):
            raise ValueError(f"{path}: an .npz archive needs a name ending in .npz")
        return self._write(path, sidecar)

    def _write(self, path: str, sidecar: bool) -> str:
        parent = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(parent):
            raise FileNotFoundError(errno.ENOENT, "no such directory to write the trace into", path)
        with_side = bool(sidecar and self.meta)
        _core._write_trace(path, self.names, [self._cols[n] for n in self.names],
                           json.dumps(self.meta, indent=2) + "\n" if with_side else "", with_side)
        return path

    def to_pandas(self, index: Optional[str] = "t"):
        """The columns as a pandas DataFrame (pandas is an optional dependency).

        Parameters
        ----------
        index : str or None, default "t"
            The column that becomes the index (time by default, as for a time series);
            None keeps every column, ``t`` included, with a plain 0..n-1 index.

        The sidecar is in ``df.attrs``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError('Trace.to_pandas needs pandas, which is not installed: pip install pandas') from None
        df = pd.DataFrame({n: self._cols[n] for n in self.names})
        if index is not None:
            if index not in self._cols:
                raise KeyError(f"index: no column '{index}' in trace; columns: {' '.join(self.names)}")
            df = df.set_index(index)
        df.attrs.update(self.meta)
        return df

    def to_xarray(self):
        """The trace as an ``xarray.Dataset`` on the time coordinate ``t`` (xarray is optional).

        Every other column is a data variable over ``t``. ``ds.attrs`` holds the scenario
        name and the whole sidecar as JSON text (``ds.attrs["sidecar"]``), so that the dataset
        can be written to netCDF as it is.
        """
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('Trace.to_xarray needs xarray, which is not installed: pip install xarray') from None
        t = self._cols["t"]
        ds = xr.Dataset({n: ("t", self._cols[n]) for n in self.names if n != "t"}, coords={"t": t})
        ds["t"].attrs["units"] = "s"
        if self.scenario:
            ds.attrs["scenario"] = self.scenario
        if self.meta:
            ds.attrs["sidecar"] = json.dumps(self.meta)
        return ds


def _sidecar_path(path: str) -> str:
    root, ext = os.path.splitext(path)
    return (root if ext else path) + ".json"


def _exists(path: str) -> None:
    """A missing file or a directory as Python's own errors (FileNotFoundError, IsADirectoryError)."""
    if os.path.isdir(path):
        raise IsADirectoryError(errno.EISDIR, "a directory, not a trace file", path)
    if not os.path.exists(path):
        raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), path)


def read_trace(path: str | os.PathLike) -> Trace:
    """Reads a trace written by ``frictionctl run --out`` (CSV, or .npz) or :meth:`Trace.to_csv` /
    :meth:`Trace.to_npz`, with its sidecar if present.

    A missing file raises FileNotFoundError, a directory IsADirectoryError; a CSV that is not a
    trace raises RuntimeError naming the file and the fault, an archive or a sidecar that is not
    one ValueError."""
    path = os.fspath(path)
    _exists(path)
    if path.lower().endswith(".npz"):
        try:
            with np.load(path) as z:
                names = [f[:-4] if f.endswith(".npy") else f for f in z.files]
                cols = {n: z[f] for n, f in zip(names, z.files)}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:  # an empty file: EOFError
            raise ValueError(f"{path}: not a trace archive: {e or type(e).__name__}") from None
    else:
        names, cols = _core._read_trace_csv(path)
    meta = {}
    side = _sidecar_path(path)
    if os.path.exists(side):
        try:
            with open(side, encoding="utf-8") as f:
                meta = json.load(f)
        except (ValueError, UnicodeDecodeError) as e:  # JSONDecodeError is a ValueError
            raise ValueError(f"{side}: not a valid JSON sidecar of {os.path.basename(path)}: {e}") from None
        if not isinstance(meta, dict):
            raise ValueError(f"{side}: not a valid JSON sidecar of {os.path.basename(path)}: expected an object")
    return Trace({n: cols[n] for n in names}, meta)
