"""Sweeps and Monte Carlo over a loop: grids and random draws over any parameter, all cores or Dask.

``fc.sweep`` runs every variation of a loop in C++ worker threads (the GIL released) and returns
one row per run: the varied parameters, the run's seed, its status and, for a failed run, its
one-line reason, every metric, and whether it meets an optional spec. Traces are not kept, so
memory stays flat in the number of runs; a run computes only the output rows inside its metrics
window (the metrics are those of ``fc.run`` for the same run, bit for bit). The same expansion (``frictionctl sweep``) gives the same
rows whatever the job count or executor.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = ["sweep", "sweep_rows"]

_METRICS = tuple(_core._metric_names())


def _grid_values(key: Any, v: Any) -> List[float]:
    if not isinstance(key, str):
        raise ValueError(f"grid: a key names a parameter, e.g. 'plant.m'; got {key!r}")
    if isinstance(v, str):
        return list(_core._parse_grid(key, v))
    # numbers only: numpy would read True as 1.0 and "2" as 2.0
    kind = v.dtype.kind if isinstance(v, np.ndarray) else ""
    items = v if isinstance(v, (list, tuple)) else list(v.ravel()) if kind == "O" else [v] if np.ndim(v) == 0 else []
    if kind in ("b", "U", "S") or any(isinstance(x, (bool, np.bool_, str, bytes)) for x in items):
        raise ValueError(f"grid {key}: expected finite numbers, a range 'FROM:TO:N', or 'log:FROM:TO:N', got {v!r}")
    arr = np.atleast_1d(np.asarray(v, dtype=float))
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"grid {key}: expected finite numbers, a range 'FROM:TO:N', or 'log:FROM:TO:N', got {v!r}")
    return arr.tolist()


def _asked(opts: str) -> dict:
    """The sweep's run options as given (its JSON's null max_step is no limit: inf, as fc.run takes it)."""
    o = json.loads(opts)
    if "max_step" in o and o["max_step"] is None:
        o["max_step"] = math.inf
    return o


def _draw_text(key: Any, v: Any) -> str:
    if not isinstance(key, str):
        raise ValueError(f"draws: a key names a parameter, e.g. 'plant.m'; got {key!r}")
    if isinstance(v, str):
        return v
    if isinstance(v, (tuple, list)) and v and isinstance(v[0], str):
        return ":".join([v[0]] + [repr(float(x)) for x in v[1:]])
    raise ValueError(f"draw {key}: expected 'uniform:A:B', 'normal:MEAN:SD', 'lognormal:MEAN:SD', 'rel:F' or "
                     f"'relnormal:F' (or a tuple like ('normal', 1.0, 0.1)), got {v!r}")


def sweep_rows(loop: Any, grid: Optional[Dict[str, Any]] = None, draws: Optional[Dict[str, Any]] = None,
               n: int = 1, seed: int = 0) -> List[dict]:
    """The runs of a sweep, each ``{"index", "seed", "values": [[key, value], ...]}`` (no run made)."""
    from .scenarios import _loop_arg
    text, is_desc = _loop_arg(loop)
    desc = json.loads(_core._preset(text)) if not is_desc else json.loads(text)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 100_000_000:
        raise ValueError(f"n = {n!r}: must be an integer in [1, 1e8]")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2 ** 64:
        raise ValueError(f"seed = {seed!r}: must be an integer in [0, 2**64)")
    spec = {"grid": [[k, _grid_values(k, v)] for k, v in (grid or {}).items()],
            "draws": [[k, _draw_text(k, v)] for k, v in (draws or {}).items()],
            "n": int(n), "seed": int(seed)}
    return json.loads(_core._sweep_expand(json.dumps(desc), json.dumps(spec)))


def _run_batch(desc: str, rows: str, options: str, jobs: int) -> str:
    """One batch on a (Dask) worker: the rows' results as JSON."""
    out, _, _ = _core._sweep_run(desc, rows, options, jobs, None)
    return out


def sweep(loop: Any, *, grid: Optional[Dict[str, Any]] = None, draws: Optional[Dict[str, Any]] = None,
          n: int = 1, seed: int = 0, jobs: Optional[int] = None, spec: Union[str, Callable, None] = None,
          window: Optional[Sequence[Optional[float]]] = None, executor: Any = None,
          batch_size: Optional[int] = None,
          progress: bool = False, **options: Any):
    """Runs a loop over a grid and/or random draws of its parameters; one row per run.

    Parameters
    ----------
    loop : str, fc.Loop or dict
        A preset name, a loop, or a description.
    grid : dict, optional
        ``{"friction.Fs": [0.3, 0.45, 0.6], "plant.m": "0.6:1.4:9", "friction.sigma0": "log:1e3:1e5:3"}``:
        their cartesian product (the last axis fastest).
    draws : dict, optional
        ``{"plant.m": "normal:1:0.1", "friction.Fc": "rel:0.3", "friction.Fs": ("uniform", 0.4, 0.5)}``;
        ``rel:F`` is uniform within +-F of the loop's own value, ``relnormal:F`` normal with sd F times it.
    n : int
        Runs per grid point, each with its own draws (a Monte Carlo of n runs without a grid).
    seed : int
        Row i draws from the stream (seed, i): the rows are the same for any ``jobs`` or executor,
        and a row reruns alone with ``fc.run(loop, **row_values)``.
    jobs : int, optional
        Worker threads, 1 to 1024 (default: all cores, at most 1024).
    spec : str or callable, optional
        ``"max_abs_error < 0.01"`` (<, <=, >, >=) or a function of the row: adds a ``passed`` column.
    window : (t0, t1), optional
        Metrics window (as :func:`fc.run`).
    executor : dask.distributed.Client, optional
        Runs the sweep as Dask tasks, each a batch of rows on one worker thread.
    batch_size : int, optional
        Rows per Dask task. By default the batches shrink as the sweep proceeds (each a share
        ``1 / (2 * threads)`` of the rows left, at most 64, at least 1, from the cluster's thread
        count at the call), so every worker gets work and they finish together; the sizes used are
        ``df.attrs["batches"]``.
    progress : bool
        A tqdm progress bar.
    **options
        Run options of :func:`fc.run` (``t_end``, ``integrator``, ``sample_time``...).

    Returns
    -------
    pandas.DataFrame
        Columns ``index``, ``seed``, the varied parameters, ``status`` ("ok", "solver failed",
        "invalid"), ``error`` (why a run failed; missing for one that ran), ``note`` (what a run's
        options changed and said so, e.g. a default window that did not fit its t_end; else missing),
        ``steps`` (NaN for a failed run), ``wall_seconds``, the metrics, and ``passed`` with a spec.
        ``df.attrs`` holds the sweep's definition, whether it was interrupted (Ctrl-C returns the
        runs that finished) and, for a local sweep, ``jobs`` and the ``threads`` that ran (fewer
        than jobs for fewer rows).
    """
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("fc.sweep returns a pandas DataFrame: pip install pandas (or \"frictionctl[sweep]\")") from None
    from .scenarios import _loop_arg, _options, _python_plant
    text, is_desc = _loop_arg(loop)
    if _python_plant(loop) is not None:
        raise TypeError("sweep: the loop's plant is an fc.ChainedPlant; a sweep runs in C++ worker threads (or Dask "
                        "workers) that cannot call its Python f and g. Run the rows one at a time: for each row of "
                        "fc.sweep_rows(...), fc.simulate(loop, **dict(row['values']))")
    desc = text if is_desc else _core._preset(text)
    rows = sweep_rows(loop, grid=grid, draws=draws, n=n, seed=seed)
    opts = _options(dict(options, window=window))
    _core._check_run_options(desc, opts, list(grid or {}), list(draws or {}))
    if jobs is None:
        jobs = min(os.cpu_count() or 1, 1024)
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or not 1 <= jobs <= 1024:
        raise ValueError(f"jobs = {jobs!r}: must be an integer in [1, 1024]")
    if batch_size is not None and executor is None:
        raise ValueError(f"batch_size = {batch_size!r}: sizes the Dask tasks of an executor= sweep; "
                         "a local sweep (jobs=) takes its rows one at a time")
    cond = None
    if isinstance(spec, str):
        cond = _parse_spec(spec)
    elif spec is not None and not callable(spec):
        raise ValueError(f"spec: expected 'METRIC < VALUE' or a function of the row, got {spec!r}")

    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            raise ImportError("progress=True needs tqdm: pip install tqdm") from None
        bar = tqdm(total=len(rows), unit="run")
    interrupted = False
    try:
        if executor is None:
            out, interrupted, threads = _core._sweep_run(desc, json.dumps(rows), opts, int(jobs),
                                                         bar.update if bar is not None else None)
            results = json.loads(out)
        else:
            results, batches = _run_on(executor, desc, rows, opts, batch_size, bar)
    finally:
        if bar is not None:
            bar.close()
    if interrupted:
        warnings.warn(f"sweep interrupted: {len(results)} of {len(rows)} runs finished", RuntimeWarning, stacklevel=2)
    df = _frame(pd, results, rows)
    if cond is not None:
        df["passed"] = [cond(r) for r in df.to_dict("records")]
    elif callable(spec):
        df["passed"] = [bool(spec(r)) for r in df.to_dict("records")]
    df.attrs.update({"grid": grid or {}, "draws": {k: _draw_text(k, v) for k, v in (draws or {}).items()},
                     "n": n, "seed": seed, "options": _asked(opts), "interrupted": bool(interrupted),
                     "runs": len(rows), "description": json.loads(desc)})
    if executor is not None:
        df.attrs["batches"] = batches
    else:  # the threads that ran: jobs, or fewer for fewer rows (or where the system started no more)
        df.attrs.update({"jobs": int(jobs), "threads": int(threads)})
    return df


def _batch_sizes(n_rows: int, threads: int, batch_size: Optional[int] = None) -> List[int]:
    """Row counts of a Dask sweep's tasks, in the order they are submitted.

    ``batch_size`` given: that many rows a task (the last one takes the rest). Otherwise guided
    self-scheduling: each task takes ceil(left / (2 * threads)) of the rows left, at most 64 and at
    least 1. Large tasks go first and the last ones are single rows, so no worker waits long for
    another at the end, and a sweep smaller than 64 rows a thread still reaches every thread (a
    fixed 64 would give a 200-row sweep four tasks, whatever the cluster's size).
    """
    if isinstance(batch_size, bool) or (batch_size is not None and (
            not isinstance(batch_size, (int, np.integer)) or batch_size < 1)):
        raise ValueError(f"batch_size = {batch_size!r}: must be an integer >= 1 (or None: sized from the cluster)")
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads = {threads!r}: must be an integer >= 1")
    sizes: List[int] = []
    left = int(n_rows)
    while left > 0:
        b = int(batch_size) if batch_size is not None else min(64, -(-left // (2 * int(threads))))
        b = min(b, left)
        sizes.append(b)
        left -= b
    return sizes


def _run_on(client: Any, desc: str, rows: List[dict], opts: str, batch_size: Optional[int],
            bar: Any) -> Tuple[List[dict], List[int]]:
    try:
        from distributed import as_completed
    except ImportError:
        raise ImportError("executor= needs dask.distributed: pip install \"dask[distributed]\"") from None
    threads = max(1, sum(client.nthreads().values())) if batch_size is None else 1
    sizes = _batch_sizes(len(rows), threads, batch_size)
    starts = np.cumsum([0] + sizes[:-1]).tolist()
    batches = [rows[a:a + b] for a, b in zip(starts, sizes)]
    futures = [client.submit(_run_batch, desc, json.dumps(b), opts, 1, pure=False) for b in batches]
    results: List[dict] = []
    for fut in as_completed(futures):
        part = json.loads(fut.result())
        results.extend(part)
        if bar is not None:
            bar.update(len(part))
    return sorted(results, key=lambda r: r["index"]), sizes


def _frame(pd: Any, results: List[dict], rows: List[dict]):
    keys = [k for k, _ in rows[0]["values"]] if rows else []
    recs = []
    for r in results:
        rec: Dict[str, Any] = {"index": r["index"], "seed": r["seed"]}
        rec.update({k: r["values"].get(k) for k in keys})
        rec.update({"status": r["status"], "error": r["error"] or None, "note": r.get("note") or None,
                    "steps": r["steps"] if r["status"] == "ok" else np.nan, "wall_seconds": r["wall_seconds"]})
        m = r["metrics"]
        for name in _METRICS:
            rec[name] = m.get(name, np.nan)
        w = m.get("window", [np.nan, np.nan])
        rec["window_t0"], rec["window_t1"] = w[0], w[1]
        recs.append(rec)
    cols = ["index", "seed", *keys, "status", "error", "note", "steps", "wall_seconds", *_METRICS, "window_t0", "window_t1"]
    return pd.DataFrame.from_records(recs, columns=cols)


def _parse_spec(text: str) -> Callable[[dict], bool]:
    """The CLI's rule (one parser for both): METRIC OP VALUE, true only for a run that finished;
    the core refuses an unknown metric."""
    _core._parse_spec(text)
    metric = text
    for op in ("<=", ">=", "<", ">"):
        if op in text:
            metric = text.split(op, 1)[0].strip()
            break
    return lambda row: row["status"] == "ok" and _core._spec_holds(text, json.dumps({metric: row[metric]}))
