"""``frictionctl identify DATA.csv --model lugre --out fit.json``: fit a friction model to measured data.

The C++ program hands ``identify`` and its arguments to :func:`main` (as it does for ``plot``);
``python -m frictionctl.identify_cli`` runs it directly. Exit codes: 0 done, 2 bad input (the data,
an argument, or parameters the data cannot determine; one line on stderr naming the column, field
or parameter), 1 the fit itself failed. Every output file is written only when the whole fit has
succeeded, each atomically: no half-written file is left behind.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from typing import Dict, List, Optional, Sequence

PROG = "frictionctl identify"


class _Usage(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line with exit 2, like the rest of the frictionctl program."""

    def error(self, message: str):  # type: ignore[override]
        raise _Usage(f"{message} (see frictionctl identify --help)")


def _parser() -> _Parser:
    from .identify import EXPERIMENTS, MODELS
    ap = _Parser(
        prog=PROG,
        description="Fit a friction model to measured data: estimates with standard errors and 95 %% intervals, "
                    "written as a loop configuration (fit.json: frictionctl run PRESET --config fit.json).",
        epilog="Data columns (a CSV with a header row): steady: v, F (one row per sliding velocity); presliding, "
               "breakaway: t, F and v or x; trajectory: t, u and x and/or v, with --plant. SI units (N, m, m/s; "
               "N m, rad, rad/s on a rotary plant). Exit codes: 0 done, 2 bad input, 1 the fit failed.")
    ap.add_argument("data", help="measurements as CSV (header row, then numbers; an empty field is missing)")
    ap.add_argument("--model", "-m", required=True, choices=MODELS, metavar="MODEL",
                    help=f"friction model: {', '.join(MODELS)}")
    ap.add_argument("--experiment", "-e", choices=EXPERIMENTS, metavar="KIND",
                    help=f"kind of data: {', '.join(EXPERIMENTS)} (default: steady without a t column, "
                         f"trajectory with --plant)")
    ap.add_argument("--out", "-o", metavar="FIT.json", help="write the fit as a loop configuration (friction section)")
    ap.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                    help="hold a parameter at a known value (repeatable)")
    ap.add_argument("--fixed-from", metavar="FIT.json", help="hold the parameters of an earlier fit.json fixed")
    ap.add_argument("--params", metavar="A,B,...", help="fit only these parameters")
    ap.add_argument("--initial", metavar="FIT.json", help="start the search from an earlier fit.json")
    ap.add_argument("--plant", metavar="TYPE|LOOP.json",
                    help="the plant of a trajectory: coulomb-mass, induction-motor, or a loop description / sidecar")
    ap.add_argument("--set", action="append", default=[], dest="sets", metavar="plant.KEY=VALUE",
                    help="a plant parameter for --plant (repeatable)")
    ap.add_argument("--column", action="append", default=[], metavar="ROLE=NAME",
                    help="the data's column name for a role t, x, v, F or u (repeatable)")
    ap.add_argument("--z0", type=float, default=0.0, help="initial friction state of presliding/breakaway data (default 0)")
    ap.add_argument("--substeps", type=int, default=4, help="integration steps per sample interval (default 4)")
    ap.add_argument("--plot", metavar="FIG.png", help="figure of data against the fitted model (png, pdf, svg)")
    ap.add_argument("--report", metavar="REPORT.json",
                    help="everything about the fit as JSON (errors, intervals, correlation, condition)")
    ap.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    return ap


def _pairs(items: Sequence[str], what: str) -> Dict[str, str]:
    out = {}
    for it in items:
        if "=" not in it:
            raise _Usage(f"{what} '{it}': expected NAME=VALUE")
        k, v = it.split("=", 1)
        k = k.strip()
        if not k:
            raise _Usage(f"{what} '{it}': empty name")
        out[k] = v.strip()
    return out


def _number(text: str, what: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise _Usage(f"{what}: '{text}' is not a number") from None
    if math.isnan(x):
        raise _Usage(f"{what} = {text}: must be a number")
    return x  # an infinity is the model's to take or refuse (LuGre's vd = inf: sigma1 constant)


def _read_fit(path: str, what: str) -> dict:
    """The friction section of a fit.json (or of a --report file, or a loop description)."""
    from .loop import _DuplicateKey, _unique_keys
    try:
        with open(path, encoding="utf-8") as f:
            d = json.load(f, object_pairs_hook=_unique_keys)
    except OSError as e:
        raise _Usage(f"{what} {path}: cannot read: {e.strerror or e}") from None
    except _DuplicateKey as e:
        raise _Usage(f"{what} {path}: {e}") from None
    except RecursionError:
        raise _Usage(f"{what} {path}: JSON nested too deeply") from None
    except ValueError as e:
        raise _Usage(f"{what} {path}: not JSON: {e}") from None
    sec = d.get("friction") if isinstance(d, dict) else None
    if sec is None and isinstance(d, dict) and isinstance(d.get("parameters"), dict):
        sec = d["parameters"].get("friction")
    if not isinstance(sec, dict):
        raise _Usage(f"{what} {path}: no 'friction' section")
    return sec


def _plant(arg: str, sets: Dict[str, str]):
    from .loop import Loop
    if os.path.exists(arg):
        try:
            desc = Loop.read(arg).description
        except (OSError, ValueError, KeyError) as e:
            raise _Usage(f"--plant {arg}: {e}") from None
    else:
        desc = {"plant": {"type": arg}}
    plant = dict(desc["plant"])
    for k, v in sets.items():
        if not k.startswith("plant."):
            raise _Usage(f"--set {k}: only plant parameters (plant.KEY=VALUE) apply to identify")
        plant[k[len("plant."):]] = _number(v, f"--set {k}")
    try:
        return Loop.from_description({"plant": plant}).description["plant"]
    except (ValueError, KeyError) as e:
        msg = str(e).strip("'\"")
        raise _Usage(f"--plant: {msg}") from None


class _Outputs:
    """Files written side by side at the end: each to a temporary name first, then all renamed."""

    def __init__(self):
        self.items: List[tuple] = []

    def add(self, path: str, writer) -> None:
        root, ext = os.path.splitext(path)
        tmp = f"{root}.tmp-{os.getpid()}{ext}"
        self.items.append((path, tmp, writer))

    def commit(self) -> None:
        done = []
        try:
            for path, tmp, writer in self.items:
                writer(tmp)
                done.append(tmp)
            for path, tmp, _ in self.items:
                os.replace(tmp, path)
        except BaseException:
            for _, tmp, _ in self.items:
                if os.path.exists(tmp):
                    os.remove(tmp)
            raise


def _write_text(text: str):
    def w(path: str) -> None:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    return w


def _one_line(e: BaseException) -> str:
    msg = str(e.args[0]) if isinstance(e, KeyError) and e.args else str(e)
    return " ".join(msg.split())


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``frictionctl identify DATA.csv --model MODEL [--out fit.json] ...``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return _main(argv)
    except _Usage as e:
        print(f"frictionctl: error: identify: {_one_line(e)}", file=sys.stderr)
        return 2


def _main(argv: List[str]) -> int:
    ap = _parser()
    if any(a in ("-h", "--help") for a in argv):
        ap.print_help()
        return 0
    args = ap.parse_args(argv)
    from .identify import IdentificationError, identify

    fixed: Dict[str, float] = {}
    if args.fixed_from:
        fixed.update({k: v for k, v in _read_fit(args.fixed_from, "--fixed-from").items() if k != "model"})
    for k, v in _pairs(args.fix, "--fix").items():
        fixed[k] = _number(v, f"--fix {k}")
    initial = None
    if args.initial:
        initial = {k: v for k, v in _read_fit(args.initial, "--initial").items() if k != "model"}
    columns = _pairs(args.column, "--column")
    sets = _pairs(args.sets, "--set")
    if sets and not args.plant:
        raise _Usage("--set: plant parameters need --plant")
    plant = _plant(args.plant, sets) if args.plant else None
    if args.substeps < 1:
        raise _Usage(f"--substeps = {args.substeps}: must be >= 1")
    if not math.isfinite(args.z0):
        raise _Usage(f"--z0 = {args.z0}: must be finite")
    for opt, path in (("--out", args.out), ("--plot", args.plot), ("--report", args.report)):
        if path is not None:
            d = os.path.dirname(os.path.abspath(path))
            if not os.path.isdir(d):
                raise _Usage(f"{opt} {path}: no such directory '{d}'")
            if os.path.isdir(path):
                raise _Usage(f"{opt} {path}: is a directory")
    if args.plot:
        from .plot import MissingMatplotlib, _pyplot
        try:
            _pyplot()
        except MissingMatplotlib as e:
            raise _Usage(str(e)) from None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            fit = identify(args.data, args.model, args.experiment, fixed=fixed or None, params=args.params,
                           initial=initial, plant={"plant": plant} if plant else None, columns=columns or None,
                           z0=args.z0, substeps=args.substeps)
        except IdentificationError as e:
            raise _Usage(_one_line(e)) from None
        except ImportError as e:
            raise _Usage(_one_line(e)) from None
        except (ValueError, KeyError) as e:  # a parameter refused by the model or the loop
            raise _Usage(_one_line(e)) from None
        except RuntimeError as e:
            print(f"frictionctl: error: identify: the fit failed: {_one_line(e)}", file=sys.stderr)
            return 1
    out = _Outputs()
    if args.out:
        out.add(args.out, _write_text(fit.to_json()))
    if args.report:
        out.add(args.report, _write_text(json.dumps(fit.to_dict(), indent=2) + "\n"))
    if args.plot:
        def draw(path: str) -> None:
            import matplotlib.pyplot as plt
            fig = fit.plot(path)
            plt.close(fig)
        out.add(args.plot, draw)
    try:
        out.commit()
    except (OSError, ValueError) as e:
        print(f"frictionctl: error: identify: cannot write the output: {_one_line(e)}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(fit.table())
        for path in (args.out, args.report, args.plot):
            if path:
                print(f"wrote {path}")
    for w in caught:
        if issubclass(w.category, RuntimeWarning):
            print(f"frictionctl: warning: identify: {_one_line(w.message)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
