"""``frictionctl plot TRACE.csv -o FIG.png``: the figure of a trace file: output and reference, tracking error, input."""

from __future__ import annotations

import argparse
import os
import sys
from typing import Optional, Sequence

from .plot import MissingMatplotlib, plot_sweep, plot_trace
from .trace import read_trace


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line with exit 2, like the rest of the frictionctl program."""

    def error(self, message: str):  # type: ignore[override]
        print(f"frictionctl: error: plot: {message} (see frictionctl plot --help)", file=sys.stderr)
        sys.exit(2)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``frictionctl plot TRACE.csv -o FIG.png``: the figure of a trace file: output and reference, tracking error, input."""
    ap = _Parser(prog="frictionctl plot", description="The figure of a trace CSV: (a) output and "
                 "reference, (b) tracking error, (c) control input.")
    ap.add_argument("trace", help="trace CSV written by `frictionctl run --out` (its .json sidecar is read too), "
                    "or a sweep CSV of `frictionctl sweep` (metric against the varied parameter, heat map, or histogram)")
    ap.add_argument("-o", "--out", required=True, help="output image (png, pdf, svg)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--dpi", type=int, default=120)
    args = ap.parse_args(argv)
    try:
        tr = read_trace(args.trace)
    except OSError as e:  # a missing file or a directory, as the C++ reader words it
        print(f"frictionctl: error: cannot read '{e.filename}': {e.strerror}", file=sys.stderr)
        return 2
    except (RuntimeError, ValueError) as e:
        print(f"frictionctl: error: {e}", file=sys.stderr)
        return 2
    is_sweep = "sweep" in tr.meta  # a `frictionctl sweep` table: the sweep's figure
    for col in (("index", "status") if is_sweep else ("t", "x1", "r", "u")):
        if col not in tr:
            print(f"frictionctl: error: '{args.trace}' has no column '{col}'", file=sys.stderr)
            return 2
    out = os.fspath(args.out)
    tmp = out + ".tmp-%d" % os.getpid() + os.path.splitext(out)[1]
    try:
        if is_sweep:
            plot_sweep(tr, tmp, title=args.title, dpi=args.dpi)
        else:
            plot_trace(tr, tmp, title=args.title, dpi=args.dpi)
        os.replace(tmp, out)
    except MissingMatplotlib as e:
        print(f"frictionctl: error: {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        print(f"frictionctl: error: cannot write '{out}': {e}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
