"""`make bench`: every benchmark of frictionctl, peers measured in the same run, one table.

Prints the table and writes it into docs/benchmarks.md between the markers
<!-- make-bench:begin --> and <!-- make-bench:end -->. Timings are medians over repeats;
ratios are computed from timings of this one run. Nothing here is asserted: it reports.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import frictionctl as fc

sys.path.insert(0, str(Path(__file__).parent))
import peers  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BEGIN, END = "<!-- make-bench:begin -->", "<!-- make-bench:end -->"


def median_wall(fn, repeat, min_total=0.5, max_repeat=50):
    """Median wall time of fn() over at least `repeat` calls, more (up to max_repeat) until they
    add up to min_total seconds: short runs are noisy on a shared machine."""
    times, result = [], None
    while len(times) < repeat or (sum(times) < min_total and len(times) < max_repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def cli_exe():
    exe = shutil.which("frictionctl")
    if exe is None:
        sys.exit("frictionctl is not on PATH (run inside the environment `make` creates)")
    return exe


def run_child(args):
    """Runs a command; returns (wall seconds, peak resident memory in MiB). The memory is only an
    upper bound (it includes this process's RSS at the fork): use peak_rss_child for memory."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed: {proc.stderr.read().decode()}")
    return wall, usage.ru_maxrss / 1024.0


# Runs a command and reports its exit code, wall time and peak RSS. In between so that the peak is
# the command's own: Linux keeps the largest RSS a process had across exec(), so a child forked
# from this (large) process would report at least this process's RSS at the fork.
_RSS_WRAPPER = """import os, subprocess, sys, time
t0 = time.perf_counter()
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL)
_, status, usage = os.wait4(p.pid, 0)
print(os.waitstatus_to_exitcode(status), time.perf_counter() - t0, usage.ru_maxrss)
"""


def peak_rss_child(args):
    """(wall seconds, peak resident memory in MiB) of a command, measured by a small intermediate
    process (see _RSS_WRAPPER)."""
    out = subprocess.run([sys.executable, "-c", _RSS_WRAPPER, *args], capture_output=True, text=True)
    fields = out.stdout.split()
    if out.returncode != 0 or len(fields) != 3 or fields[0] != "0":
        raise RuntimeError(f"{' '.join(args)} failed: {out.stderr.strip()}")
    return float(fields[1]), int(fields[2]) / 1024.0


def machine():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.machine()}, {cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}, " \
           f"frictionctl {fc.__version__}, SUNDIALS {fc.sundials_version}, numpy {np.__version__}"


# Per scenario, the RK4 step that is stable for it (the motor's bristles need a small one).
RK4_OPTIONS = {"induction-motor": dict(dt=2e-6, t_end=10.0), "induction-motor-encoder": dict(dt=2e-6, t_end=10.0)}


def bench_scenarios(repeat, lines):
    exe = cli_exe()
    lines += ["### Scenarios end to end", "",
              "CLI: `frictionctl run NAME -q` (no output file; includes process start). `fc.run`: the same run "
              "from Python. Overhead = solver wall time (inside `fc.run`) / (RHS evaluations x cost of one RHS "
              "evaluation); the RHS cost is timed by replaying, in order, the RHS calls of the scenario's default "
              "run, with the same integrator (`Scenario::rhs_seconds`), median of 5. CLI and `fc.run` are timed "
              "alternately, at least 3 times each and until they fill 1 s; medians. `cvode, sundials kernels`: the same CVODE run with SUNDIALS' own vector operations and "
              "dense LU (`--kernels sundials`) instead of frictionctl's Eigen ones.", "",
              "Error-test and Newton failures, Jacobian evaluations: CVODE's counters (RODAS: rejected steps, "
              "no Newton iteration, Jacobians).", "",
              "| scenario | integrator | t_end [s] | steps | RHS evals | error-test / Newton fails / Jacobians | "
              "CLI [s] | fc.run [s] | fc.run / CLI | RHS cost [ns] | overhead |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    results = {}
    for name in fc.scenarios():
        # A preset whose controller is sampled (the encoder preset: its sensors need samples) runs
        # sampled in every row; its right-hand side is the plant's alone, so no RHS replay.
        sampled = fc.describe(name)["run_defaults"].get("sample_time", 0.0) > 0.0
        variants = [("cvode", dict(integrator="cvode")),
                    ("cvode, sundials kernels", dict(integrator="cvode", kernels="sundials")),
                    ("rk4", dict(integrator="rk4", **RK4_OPTIONS.get(name, {})))]
        if sampled:  # the one-step method between samples (the encoder preset's own)
            variants.insert(0, ("rodas4", dict(integrator="rodas4")))
        for label, opts in variants:
            if sampled:
                label += " (sampled)"
            args = [exe, "run", name, "-q"]
            for k, v in opts.items():
                args += [f"--{k.replace('_', '-')}", str(v)]
            try:
                # the RHS timed on the calls of this very run (its integrator, its step pattern)
                rhs_cost = float("nan") if sampled else statistics.median(
                    fc._core._rhs_seconds(name, False, "[]", 200000, json.dumps(opts)) for _ in range(max(repeat, 5)))
                # CLI and fc.run alternate, so that a change in the machine's speed hits both alike
                cli_ts, py_ts, inner_walls = [], [], []
                while len(py_ts) < repeat or (sum(py_ts) + sum(cli_ts) < 1.0 and len(py_ts) < 50):
                    cli_ts.append(run_child(args)[0])
                    t0 = time.perf_counter()
                    tr = fc.run(name, **opts)
                    py_ts.append(time.perf_counter() - t0)
                    inner_walls.append(tr.meta["wall_seconds"])
                cli_t, py_t = statistics.median(cli_ts), statistics.median(py_ts)
            except (RuntimeError, ValueError, fc.SolverError) as e:
                reason = str(e).split("failed: ")[-1].strip().splitlines()[0]
                lines.append(f"| {name} | {label} | - | - | - | - | failed | failed | - | - | "
                             f"{reason[:90]} |")
                print(lines[-1], flush=True)
                continue
            st = tr.solver
            inner = statistics.median(inner_walls)
            overhead = inner / (st["rhs_evals"] * rhs_cost)
            cs = st.get("stats")
            fails = (f"{cs['err_test_fails']} / {cs['nonlin_conv_fails']} / {cs['jac_evals']}" if cs and "err_test_fails" in cs
                     else f"{cs['rejected']} / - / {cs['jac_evals']}" if cs and "jac_evals" in cs else "-")
            results[(name, label)] = dict(cli=cli_t, py=py_t, trace=tr, rhs_cost=rhs_cost, overhead=overhead)
            cost = "-" if sampled else f"{rhs_cost * 1e9:.0f}"
            over = "-" if sampled else f"{overhead:.1f}"
            lines.append(f"| {name} | {label} | {tr.options['t_end']:g} | {st['steps']} | {st['rhs_evals']} | {fails} | "
                         f"{cli_t:.3f} | {py_t:.3f} | {py_t / cli_t:.2f} | {cost} | {over} |")
            print(lines[-1], flush=True)
    lines.append("")
    return results


def _alternate(fns, repeat, min_total=1.0, max_repeat=30):
    """Calls each (label, fn) in turn, round after round, so that a change in the machine's speed
    hits all alike; at least `repeat` rounds, more until the first fills min_total seconds.
    Returns {label: (median wall, last result)}."""
    times = {label: [] for label, _ in fns}
    last = {}
    rounds = 0
    while rounds < repeat or (sum(times[fns[0][0]]) < min_total and rounds < max_repeat):
        for label, fn in fns:
            t0 = time.perf_counter()
            last[label] = fn()
            times[label].append(time.perf_counter() - t0)
        rounds += 1
    return {label: (statistics.median(times[label]), last[label]) for label, _ in fns}


def _paired_rounds(ours, peer, rounds):
    """Times `ours` and `peer` back to back, `rounds` times, the first of each pair alternating,
    so that both of a pair meet the same machine. Returns the (ours, peer) wall seconds of each
    round: their ratio per round is the speed-up the round measured."""
    pairs = []
    for k in range(rounds):
        walls = {}
        for which in (("ours", "peer") if k % 2 == 0 else ("peer", "ours")):
            t0 = time.perf_counter()
            (ours if which == "ours" else peer)()
            walls[which] = time.perf_counter() - t0
        pairs.append((walls["ours"], walls["peer"]))
    return pairs


# The presets without stiff states, for which a user would also try an explicit method.
NON_STIFF = ("coulomb-mass", "maglev")
AUTO_LABEL = "frictionctl auto, no max_step (DOPRI5, or the stiff method where DOPRI5 finds the loop stiff)"
# A sampled preset's RK4 pair (ours and the numba peer, at the preset's dt between samples) runs to
# this t_end, a tenth of the preset's.
SAMPLED_RK4_T_END = 10.0


def bench_peers(repeat, lines, budget):
    """Issue #17: every preset against the strongest Python peers, timed in this run."""
    sampled = [n for n in fc.scenarios() if n in peers.SAMPLED]
    lines += ["### Python peers: every preset (issue #17)", "",
              "The same loops written as a Python user would (`bench/peers.py`): one plain-Python source of the "
              "equations, compiled by `numba.njit` into a `numba.cfunc` that numbalsoda's `lsoda` (LSODA in C) or "
              "`dop853` calls with no Python in between, and called as it is by scipy's `solve_ivp` (every "
              "evaluation in Python). Parameters from `fc.describe`; the presets' rtol, atol, t_end and output grid; "
              "hand-overs by integrating in segments and setting the incoming cascade's integral states as "
              "`Cascade::match_output` does (bumpless), every stop time of ours (hand-overs, the disturbance's "
              "amplitude step) a restart. scipy's solvers are stepped as `solve_ivp` steps them (its outputs from "
              "the dense output), to count their steps. numbalsoda has no maximum step (CVODE and scipy use the preset's "
              "max_step) and one scalar atol (CVODE scales the LuGre state's by Fs/sigma0); `mxstep` = 100000 "
              "internal steps per output interval, as our max_steps. Deviation: max |x1_peer - x1_ours| on our "
              "output grid over the scale named per preset. frictionctl and the numba peers are timed alternately "
              "(medians, at least 5 rounds); scipy once, or the median of the repeats when a run takes under 5 s, "
              f"and stopped after {budget:g} s. RHS evals of the numba and scipy peers: counted by the right-hand "
              "side itself; of ours: CVODE's count (the controller's Jacobian columns by differences not included).",
              "",
              f"A sampled preset ({', '.join(sampled) or 'none'}) runs as our sampled-data loop: its whole sample loop "
              "(the encoder's quantiser, Levant's differentiator, the cascade's law and Euler step, the input held) "
              "in one numba function, the plant alone between samples by numbalsoda's `lsoda` called from inside "
              "it and restarted at every sample, as CVODE is (its right-hand side: the plant's alone). Its RK4 pair, "
              f"ours (`integrator = rk4`) and the numba peer with RK4 at the same dt between samples, runs to "
              f"t_end = {SAMPLED_RK4_T_END:g}; the numba RK4 row's wall / frictionctl and deviation are against our "
              "RK4 row above it, whose own deviation is against our CVODE run on its rows. No scipy peer: "
              "`solve_ivp` restarted at every sample.",
              ""]
    try:
        import numba  # noqa: F401
        import numbalsoda  # noqa: F401
    except ImportError:
        lines += ["(numba and numbalsoda are not installed: `make bench` installs them, PY_BENCH_DEPS)", ""]
        return None
    load0 = os.getloadavg()[0]
    compile_s = peers.warm_up()
    names = [n for n in fc.scenarios() if n in peers.SCENARIOS]
    check = {name: peers.compare_with_ours(name, peers.params_of(fc.describe(name)), n_states=100)
             for name in names}
    parts = {name: peers.compare_sampled_parts(name, peers.params_of(fc.describe(name)))
             for name in names if name in peers.SAMPLED}
    rhs_ns = {name: peers.numba_rhs_seconds(name) * 1e9 for name in names}
    worst = max(c["rhs"] for c in check.values())
    hand = max((c["hand_over"] for c in check.values() if not math.isnan(c["hand_over"])), default=0.0)
    parts_txt = "".join(f"; {name}'s sampled parts against ours: " + ", ".join(
        f"{k} {v:.1e}" for k, v in r.items()) + " (largest absolute difference; the quantiser against "
        "`fc.Sensor.measure`, half counts included, the differentiator's step against `fc.Differentiator.step`)"
        for name, r in parts.items())
    lines += [f"Right-hand sides checked first: the peer's against ours (bound plant, `fc.Switcher` / `fc.Cascade`, "
              f"our signals) at {sum(c['evaluations'] for c in check.values())} random states of the "
              f"{len(names)} presets ({sum(c['saturated'] for c in check.values())} with the input saturated): "
              f"largest relative difference {worst:.1e}; the bumpless hand-over against `Switcher.on_switch`: "
              f"{hand:.1e}{parts_txt} (`tests/python/test_bench_peers.py` asserts these). numba compilation of "
              f"the {len(names)} peers (once per process, not in the timings): {compile_s:.1f} s. The numba "
              "right-hand side alone, in a compiled loop of 10^6 calls: "
              + ", ".join(f"{k}{' (the plant alone)' if k in peers.SAMPLED else ''} {v:.0f} ns"
                          for k, v in rhs_ns.items())
              + " a call (ours: the RHS cost column of the table above). The rows of `integrator = auto` count "
              "the steps and right-hand sides of both its runs where DOPRI5's attempt was handed over "
              "(`solver.auto.dopri5_steps`, `dopri5_rhs_evals`).", "",
              "| preset | solver | wall [s] | steps | RHS evals | wall / RHS eval [us] | wall / frictionctl | "
              "max deviation / scale |",
              "|---|---|---|---|---|---|---|---|"]
    out = {}
    flips = {}
    for name in names:
        P = peers.params_of(fc.describe(name))
        ref = fc.run(name)
        # the run's record holds what its integrator used (an RK4 run: no tolerances); the peers'
        # adaptive solvers take the loop's own defaults for the rest
        o = {**fc.describe(name)["run_defaults"], **ref.options}
        t, rtol, atol = ref.t, o["rtol"], o["atol"]
        sampled_run = name in peers.SAMPLED
        scale, scale_txt = peers.output_scale(name, P, ref.x1)
        ms = math.inf if o["max_step"] is None else o["max_step"]
        ours_label = {"cvode": "frictionctl CVODE BDF (fc.run)", "rodas4": "frictionctl RODAS (fc.run)"}.get(
            o["integrator"], f"frictionctl RK4, dt = {o['dt']:g} (fc.run)")
        fns = [(ours_label, lambda: fc.run(name)),
               ("numba + numbalsoda LSODA", lambda: peers.run_numba(name, P, t, rtol, atol, method="lsoda"))]
        if name in NON_STIFF:
            fns.append(("numba + numbalsoda DOP853", lambda: peers.run_numba(name, P, t, rtol, atol, method="dop853")))
        if math.isfinite(ms) and o["integrator"] == "cvode":
            fns.append(("frictionctl CVODE BDF, no max_step (as numbalsoda)", lambda: fc.run(name, max_step=math.inf)))
        if name in NON_STIFF:  # the same method as the DOP853 peer, with its settings
            fns.append(("frictionctl DOP853, no max_step (as numbalsoda)",
                        lambda: fc.run(name, integrator="dop853", max_step=math.inf)))
            # the order-5 pair, which numbalsoda does not have
            fns.append(("frictionctl DOPRI5, no max_step",
                        lambda: fc.run(name, integrator="dopri5", max_step=math.inf)))
        if o["integrator"] != "rk4":  # DOPRI5, or the stiff method where DOPRI5 finds the loop stiff
            fns.append((AUTO_LABEL, lambda: fc.run(name, integrator="auto", max_step=math.inf)))
        if o["integrator"] == "rk4":
            fns.append((f"numba RK4, dt = {o['dt']:g}", lambda: peers.run_numba_rk4(name, P, t, o["dt"])))
        if o["integrator"] == "rodas4":  # the preset under the integrator it ran before (docs/integrators.md)
            fns.append(("frictionctl CVODE BDF (integrator = cvode)", lambda: fc.run(name, integrator="cvode")))
        # rows whose deviation and wall / frictionctl are against another of our runs than `ref`
        against = {}
        if sampled_run:  # the RK4 pair, to SAMPLED_RK4_T_END
            rk_opts = dict(integrator="rk4", t_end=SAMPLED_RK4_T_END)
            ref_rk = fc.run(name, **rk_opts)
            ours_rk = f"frictionctl RK4, dt = {ref_rk.options['dt']:g}, t_end = {SAMPLED_RK4_T_END:g} (fc.run)"
            peer_rk = f"numba RK4, dt = {ref_rk.options['dt']:g}, t_end = {SAMPLED_RK4_T_END:g}"
            fns += [(ours_rk, lambda: fc.run(name, **rk_opts)),
                    (peer_rk, lambda: peers.run_numba_rk4(name, P, ref_rk.t, ref_rk.options["dt"]))]
            against[peer_rk] = ours_rk
        with peers.quiet_c_output():
            timed = _alternate(fns, max(repeat, 5))
        ms_txt = f", max_step {ms:g}" if math.isfinite(ms) else ""
        slow = [] if sampled_run else [(f"scipy LSODA{ms_txt}", "LSODA", ms)]
        if name in NON_STIFF:
            slow += [("scipy LSODA, no max_step (as numbalsoda)", "LSODA", math.inf),
                     (f"scipy DOP853{ms_txt}", "DOP853", ms)]
        if name == "induction-motor":
            slow += [("scipy BDF", "BDF", ms), ("scipy Radau", "Radau", ms)]
        for label, method, mstep in slow:
            fn = (lambda method=method, mstep=mstep:
                  peers.run_scipy(name, P, t, rtol, atol, method=method, max_step=mstep, budget=budget))
            t0 = time.perf_counter()
            res = fn()
            walls = [time.perf_counter() - t0]
            while res[1] and walls[0] < 5.0 and len(walls) < repeat:
                t0 = time.perf_counter()
                res = fn()
                walls.append(time.perf_counter() - t0)
            timed[label] = (statistics.median(walls), res)
        ours_t = timed[ours_label][0]
        rec = {"ours": ours_t, "scale": scale_txt, "peers": {}}
        lines.append(f"| {name} | {ours_label} | {ours_t:.4f} | {ref.solver['steps']} | {ref.solver['rhs_evals']} | "
                     f"{ours_t / ref.solver['rhs_evals'] * 1e6:.2f} | 1 | 0 (reference; scale: {scale_txt}) |")
        for label, (wall, res) in list(timed.items())[1:]:
            if label.startswith("frictionctl"):  # ours with other settings
                rows = len(res.x1)  # a shorter run (the sampled RK4 pair): on its rows, no wall ratio
                dev = float(np.max(np.abs(res.x1 - ref.x1[:rows])) / scale)
                ratio = f"{wall / ours_t:.2f}" if rows == len(ref.x1) else "-"
                tried = res.solver.get("auto", {})  # auto: DOPRI5's attempt counts too where it was handed over
                steps = res.solver["steps"] + tried.get("dopri5_steps", 0)
                evals = res.solver["rhs_evals"] + tried.get("dopri5_rhs_evals", 0)
                lines.append(f"| {name} | {label} | {wall:.4f} | {steps} | {evals} | "
                             f"{wall / evals * 1e6:.2f} | {ratio} | {dev:.1e} |")
                rec.setdefault("variants", {})[label] = {"wall": wall, "dev": dev, "ran": res.solver["integrator"]}
                if "CVODE" in label and "no max_step" in label:
                    rec["no_max_step"] = wall
                continue
            Y, ok, msg, nfev = res[:4]
            # scipy's step count; numbalsoda reports none (RK4: four evaluations a step)
            steps = res[4] if len(res) > 4 else (nfev // 4 if "RK4" in label else "-")
            if not ok and label.startswith("numba"):  # where it stopped (not timed)
                method = "dop853" if "DOP853" in label else "lsoda"
                with peers.quiet_c_output():
                    msg = peers.run_numba(name, P, t, rtol, atol, method=method, locate=True)[2]
            per = f"{wall / nfev * 1e6:.2f}" if nfev else "-"
            base_wall, base_x1 = ((timed[against[label]][0], timed[against[label]][1].x1) if label in against
                                  else (ours_t, ref.x1))
            if ok:
                dev = float(np.max(np.abs(Y[:, 0] - base_x1)) / scale)
                lines.append(f"| {name} | {label} | {wall:.4f} | {steps} | {nfev} | {per} | {wall / base_wall:.1f} | "
                             f"{dev:.1e} |")
            else:
                lines.append(f"| {name} | {label} | failed after {wall:.3g} | {steps} | {nfev} | {per} | - | {msg} |")
            entry = {"wall": wall, "ok": ok, "dev": dev if ok else None, "evals": nfev,
                     "stopped": not ok and msg.startswith("stopped after")}
            if label not in against:  # a row against another of our runs is not in the goals below
                rec["peers"][label] = entry
            print(lines[-1], flush=True)
        # Whose error is a deviation? Ours at a tenth of the tolerances, against ours and the peers.
        finished = {label: res[0] for label, (_, res) in list(timed.items())[1:]
                    if label.startswith("numba") and res[1] and label not in against}
        cross = {"name": name}
        if o["integrator"] != "rk4":
            try:
                tight = fc.run(name, rtol=rtol / 10, atol=atol / 10).x1
                cross["tight_vs_ours"] = float(np.max(np.abs(tight - ref.x1)) / scale)
                cross["tight_vs_peers"] = {label: float(np.max(np.abs(tight - Y[:, 0])) / scale)
                                           for label, Y in finished.items()}
            except fc.SolverError as e:
                cross["tight_failed"] = str(e).splitlines()[0][:80]
        if len(finished) >= 2:
            (la, Ya), (lb, Yb) = list(finished.items())[:2]
            cross["between"] = (la, lb, float(np.max(np.abs(Ya[:, 0] - Yb[:, 0])) / scale))
        rec["cross"] = cross
        out[name] = rec
        if sampled_run and o["integrator"] != "rk4":
            flips[name] = _first_other_count(name, P, ref, scale)
    others = [n for n in fc.scenarios() if n not in peers.SCENARIOS]
    lines += ["", (f"Presets without a peer in `bench/peers.py`: {', '.join(others)}. " if others else "")
              + f"Load average (1 min) at the start and the end of this section: {load0:.1f} / "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs.", "",
              "Whose error a deviation is: frictionctl at a tenth of the preset's rtol and atol (the same scale "
              "as above) against our default run and against the numba peers that finish, and two numba peers "
              "against each other.", "",
              "| preset | ours at rtol/10 vs ours | ours at rtol/10 vs numba peers | numba peers against each other |",
              "|---|---|---|---|"]
    short = lambda label: label.replace("numba + numbalsoda ", "").replace("numba ", "")  # noqa: E731
    for name, rec in out.items():
        c = rec["cross"]
        if "tight_failed" in c:
            a, b = f"failed: {c['tight_failed']}", "-"
        elif "tight_vs_ours" in c:
            a = f"{c['tight_vs_ours']:.1e}"
            b = "; ".join(f"{short(k)} {v:.1e}" for k, v in c["tight_vs_peers"].items()) or "-"
        else:
            a = b = "- (RK4)"
        btw = f"{short(c['between'][0])} vs {short(c['between'][1])}: {c['between'][2]:.1e}" if "between" in c else "-"
        lines.append(f"| {name} | {a} | {b} | {btw} |")
    lines.append("")
    for name, fl in flips.items():
        def said(label, f):
            if f is None:
                return f"{label}: the same count at every sample"
            return (f"{label} at t = {f['t']:g} (before it: max deviation {f['before']:.1e}; the angle there "
                    f"{f['to_half']:.1e} rad from the half count between the two readings in our default run, "
                    f"{f['peer_to_half']:.1e} rad on its other side in that run)")
        lines += [f"{name}, sample by sample (the run again with dt_out = its sample time; its rows at our output "
                  f"times differ from our default run's by {fl['same']:.1e}): the first sample at which another run "
                  "reads another encoder count than our default run: "
                  + "; ".join(said(k, f) for k, f in fl["runs"].items()) + ". From there on the differentiator's "
                  "speed estimate and the input differ, and the runs settle counts apart: the deviations above.", ""]
    _peer_goals(lines, out)
    return out


def _first_other_count(name, P, ref, scale):
    """A sampled preset sample by sample: ours again with an output row per sample, against ours at a
    tenth of the tolerances and the numba LSODA peer. For each, the first sample where its encoder
    reading differs from ours: its time, the deviation of x1 before it, and how far our angle and
    its angle lie from the half count between the two readings."""
    o = ref.options
    Ts = o["sample_time"]
    fine = fc.run(name, dt_out=Ts)
    every = int(round(o["dt_out"] / Ts))
    same = float(np.max(np.abs(fine.x1[::every] - ref.x1)) / scale)
    cpu = P["sensors.y1"]["counts_per_unit"]
    tight = fc.run(name, dt_out=Ts, rtol=o["rtol"] / 10, atol=o["atol"] / 10)
    with peers.quiet_c_output():
        Y, ok, msg, _ = peers.run_numba(name, P, fine.t, o["rtol"], o["atol"])
    runs = {"ours at rtol/10": (tight["y1_meas"], tight.x1)}
    if ok:
        runs["numba + numbalsoda LSODA"] = (Y[:, peers.SIZES[name][1] + 1], Y[:, 0])
    res = {}
    for label, (y1, x1) in runs.items():
        d = np.nonzero(y1 != fine["y1_meas"])[0]
        if len(d) == 0:
            res[label] = None
            continue
        k = int(d[0])
        half = (max(y1[k], fine["y1_meas"][k]) - 0.5 / cpu)  # the half count between the readings
        res[label] = {"t": float(fine.t[k]), "before": float(np.max(np.abs(x1[:k] - fine.x1[:k])) / scale),
                      "to_half": abs(fine.x1[k] - half), "peer_to_half": abs(x1[k] - half)}
    return {"same": same, "runs": res}


def _peer_goals(lines, out):
    """The goals of issue #17 as measured in this run."""
    def ratio(name, label):
        p = out[name]["peers"].get(label)
        if p is None:
            return None, "-"
        if p["stopped"]:  # stopped by the time budget: a lower bound
            lower = p["wall"] / out[name]["ours"]
            return lower, f"more than {lower:.0f}x (the peer was stopped)"
        if not p["ok"]:
            return math.inf, "peer fails"
        return p["wall"] / out[name]["ours"], f"{p['wall'] / out[name]['ours']:.1f}x"

    lines += ["#### Goals of issue #17 in this run", "",
              "| goal | measured (peer wall / frictionctl wall) | met |", "|---|---|---|"]
    r, txt = ratio("induction-motor", "numba + numbalsoda LSODA")
    lines.append(f"| induction-motor: at least 3x faster than numbalsoda LSODA with a numba RHS | {txt} | "
                 f"{'yes' if r >= 3 else 'no'} |")
    r, txt = ratio("induction-motor", "scipy LSODA")
    lines.append(f"| induction-motor: at least 300x faster than scipy LSODA with a numpy RHS | {txt} | "
                 f"{'yes' if r >= 300 else 'no'} |")
    parts, met = [], True
    for name in out:
        r, txt = ratio(name, "numba + numbalsoda LSODA")
        parts.append(f"{name} {txt}")
        met &= r > 1
    lines.append(f"| every preset faster than its numbalsoda LSODA peer | {'; '.join(parts)} | {'yes' if met else 'no'} |")
    parts, met = [], True
    for name, rec in out.items():
        best = min(((p["wall"], label) for label, p in rec["peers"].items() if p["ok"] and label.startswith("numba")),
                   default=None)
        if best is None:
            parts.append(f"{name}: every numba peer fails")
            continue
        extra = (f"; {best[0] / rec['no_max_step']:.1f}x against ours without max_step" if "no_max_step" in rec else "")
        parts.append(f"{name} {best[0] / rec['ours']:.1f}x ({best[1].replace('numba + numbalsoda ', '')}{extra})")
        met &= best[0] > rec["ours"]
    lines.append(f"| every preset faster than its fastest numba peer that finishes, with the preset's own settings | "
                 f"{'; '.join(parts)} | {'yes' if met else 'no'} |")
    def explicit_row(ours_label, goal):
        """A goal row: ours with the run options of `ours_label` against the numba DOP853 peer."""
        parts, met = [], True
        for name, rec in out.items():
            ours = rec.get("variants", {}).get(ours_label)
            peer = rec["peers"].get("numba + numbalsoda DOP853")
            if ours is None or peer is None or not peer["ok"]:
                continue
            parts.append(f"{name} {peer['wall'] / ours['wall']:.2f}x (deviation of ours {ours['dev']:.1e}, "
                         f"of the peer {peer['dev']:.1e})")
            met &= peer["wall"] > ours["wall"]
        if parts:
            lines.append(f"| {goal} | {'; '.join(parts)} | {'yes' if met else 'no'} |")

    # Like for like: the same method and settings on both sides (DOP853 against DOP853, no max_step).
    explicit_row("frictionctl DOP853, no max_step (as numbalsoda)",
                 "the non-stiff presets under DOP853 on both sides, no max_step: faster than the numba peer")
    # Ours under DOPRI5 (a pair numbalsoda does not offer) against the peer's DOP853, no max_step either side.
    explicit_row("frictionctl DOPRI5, no max_step",
                 "the non-stiff presets, ours under DOPRI5 against the numba DOP853 peer, no max_step: faster")
    # integrator = auto (docs/integrators.md) against the fastest numba peer that finishes
    parts, met = [], True
    for name, rec in out.items():
        ours = rec.get("variants", {}).get(AUTO_LABEL)
        best = min(((p["wall"], label) for label, p in rec["peers"].items() if p["ok"] and label.startswith("numba")),
                   default=None)
        if ours is None or best is None:
            continue
        parts.append(f"{name} {best[0] / ours['wall']:.2f}x ({best[1].replace('numba + numbalsoda ', '')}; ran "
                     f"{ours['ran']}; deviation of ours from the preset's run {ours['dev']:.1e})")
        met &= best[0] > ours["wall"]
    if parts:
        lines.append(f"| every preset but the RK4 one under integrator = auto, no max_step, against its fastest numba "
                     f"peer that finishes: faster | {'; '.join(parts)} | {'yes' if met else 'no'} |")
    lines.append("")


def bench_step(lines, build):
    exe = build / "bench" / "bench_control_step"
    lines += ["### Embedded step (Google Benchmark)", ""]
    if not exe.exists():
        lines += ["(bench_control_step not built: run `make bench`, which configures with FRICTIONCTL_BUILD_BENCH=ON)", ""]
        return
    out = subprocess.run([str(exe), "--benchmark_format=json", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true"], capture_output=True, text=True, check=True)
    data = json.loads(out.stdout)
    lines += ["| benchmark | median CPU time [ns] | median wall time [ns] |", "|---|---|---|"]
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            lines.append(f"| `{b['run_name']}` | {b['cpu_time']:.1f} | {b['real_time']:.1f} |")
    lines.append("")


def bench_loop_rhs(lines, build):
    """The closed-loop right-hand side of a loop description against the compile-time loop."""
    exe = build / "bench" / "bench_loop_rhs"
    lines += ["### Runtime composition: one right-hand side (Google Benchmark)", "",
              "The same loop (equations, parameters, states) as a loop description (`DynLoop`: controllers behind a "
              "virtual call, runtime-sized state, signal sums) and composed at compile time (the embedded "
              "`ClosedLoop`). The pendulum in its twisting phase (the cascade tracking), the motor's 3-loop cascade.", ""]
    if not exe.exists():
        lines += ["(bench_loop_rhs not built: run `make bench`)", ""]
        return
    out = subprocess.run([str(exe), "--benchmark_format=json", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true"], capture_output=True, text=True, check=True)
    med = {b["run_name"]: b["cpu_time"] for b in json.loads(out.stdout)["benchmarks"]
           if b.get("aggregate_name") == "median"}  # in each benchmark's unit (ns; ms for the runs)
    lines += ["| loop | compile-time [ns] | description [ns] | ratio |", "|---|---|---|---|"]
    for name in ("Pendulum", "Motor"):
        ct, de = med[f"BM_{name}Rhs_CompileTime"], med[f"BM_{name}Rhs_Description"]
        lines.append(f"| {name.lower()} | {ct:.1f} | {de:.1f} | {de / ct:.2f} |")
        print(lines[-1], flush=True)
    lines.append("")
    # the whole RK4 run: the same 10^4 steps, the integrator's vector work included
    ct, de = med["BM_PendulumRk4Run_CompileTime"], med["BM_PendulumRk4Run_Description"]
    lines += ["The pendulum's whole RK4 run, 1 s of the preset's steps (dt = 1e-4: 10^4 steps, 4 x 10^4 right-hand "
              "sides) from rest, the same steps both ways (the integrator's work on the runtime-sized state "
              "included):", "",
              "| run | compile-time [ms] | description [ms] | ratio |", "|---|---|---|---|",
              f"| pendulum, RK4, 1 s | {ct:.3f} | {de:.3f} | {de / ct:.2f} |", ""]
    print(lines[-2], flush=True)


SWEEP = dict(loop="coulomb-mass", draws={"plant.m": "rel:0.2"}, n=200, seed=1, window=(50.0, 100.0))
# ~0.05 s per run on this machine (quiet): the pendulum (RK4, dt 1e-4) cut from 30 s to 16 s
DASK = dict(loop="pendulum", draws={"plant.m": "rel:0.2"}, n=1000, seed=2, t_end=16.0)
MEMORY_RUNS = 100


def bench_sweep(repeat, lines):
    """Issue #16: sweep throughput against the numbalsoda peer in a Pool of 2, Dask, memory."""
    S = SWEEP
    name = S["loop"]
    lines += ["### Sweeps (issue #16)", "",
              f"{S['n']} runs of `{name}` with `plant.m` drawn uniformly within +-20 % (`draws={S['draws']}`, "
              f"seed {S['seed']}), metrics over [{S['window'][0]:g}, {S['window'][1]:g}], traces not kept. "
              "frictionctl: the `fc.sweep` call (C++ worker threads, the GIL released), jobs = 1 and 2 alternately, "
              f"median of {repeat}. Peer: the same masses (`fc.sweep_rows`) run by the numba cfunc of "
              "`bench/peers.py` under numbalsoda in a `multiprocessing` pool of 2 (fork, workers started and warm "
              "before the clock starts, which favours the peer), each run computing max |e| over the window from "
              "its states on the output grid's points inside the window (its only outputs besides the start, "
              "the end and the stops: the whole run is integrated, the states are interpolated only where the "
              "metric needs them, as `fc.sweep`'s runs, which keep no trace, compute only the window's rows); "
              "DOP853 (the numba peer that finishes this loop) and LSODA.", ""]
    try:
        import numba  # noqa: F401
        import numbalsoda  # noqa: F401
        have_peer = True
    except ImportError:
        have_peer = False
    load0 = os.getloadavg()[0]
    kw = dict(draws=S["draws"], n=S["n"], seed=S["seed"], window=S["window"])
    t_ours = {1: [], 2: []}
    cpu_ours = {1: [], 2: []}
    df = None
    for _ in range(repeat):
        for jobs in (1, 2):
            c0, t0 = os.times(), time.perf_counter()
            df = fc.sweep(name, jobs=jobs, **kw)
            t_ours[jobs].append(time.perf_counter() - t0)
            c1 = os.times()
            cpu_ours[jobs].append(c1.user - c0.user + c1.system - c0.system)
    w1, w2 = statistics.median(t_ours[1]), statistics.median(t_ours[2])
    c1_, c2_ = statistics.median(cpu_ours[1]), statistics.median(cpu_ours[2])
    n = S["n"]
    lines += ["CPU: user + system seconds of the process during the `fc.sweep` call (of the peer: the sum over "
              "its runs of each worker's process time); runs per CPU second do not depend on how many cores "
              "other processes leave free, runs per second do.", "",
              "| sweep | wall [s] | runs/s | CPU [s] | runs per CPU s | failed runs | "
              "max abs difference of max_abs_error from fc.sweep |",
              "|---|---|---|---|---|---|---|",
              f"| fc.sweep, jobs = 1 | {w1:.2f} | {n / w1:.0f} | {c1_:.2f} | {n / c1_:.0f} | "
              f"{int((df.status != 'ok').sum())} | (reference) |",
              f"| fc.sweep, jobs = 2 | {w2:.2f} | {n / w2:.0f} | {c2_:.2f} | {n / c2_:.0f} | "
              f"{int((df.status != 'ok').sum())} | 0 |"]
    # the peer has no maximum step (numbalsoda cannot set one): ours without it too
    c0, t0 = os.times(), time.perf_counter()
    df0 = fc.sweep(name, jobs=2, max_step=math.inf, **kw)
    w0 = time.perf_counter() - t0
    c1 = os.times()
    cpu0 = c1.user - c0.user + c1.system - c0.system
    d0 = float(np.nanmax(np.abs(df0["max_abs_error"].to_numpy() - df["max_abs_error"].to_numpy())))
    lines.append(f"| fc.sweep, jobs = 2, no max_step (as the peer) | {w0:.2f} | {n / w0:.0f} | {cpu0:.2f} | "
                 f"{n / cpu0:.0f} | {int((df0.status != 'ok').sum())} | {d0:.1e} |")
    def timed(label, **options):
        """Median wall and CPU seconds of `repeat` jobs = 2 sweeps with these run options, and its row."""
        walls, cpus = [], []
        for _ in range(repeat):
            c0, t0 = os.times(), time.perf_counter()
            out = fc.sweep(name, jobs=2, **options, **kw)
            walls.append(time.perf_counter() - t0)
            c1 = os.times()
            cpus.append(c1.user - c0.user + c1.system - c0.system)
        w, c = statistics.median(walls), statistics.median(cpus)
        d = float(np.nanmax(np.abs(out["max_abs_error"].to_numpy() - df["max_abs_error"].to_numpy())))
        lines.append(f"| {label} | {w:.2f} | {n / w:.0f} | {c:.2f} | {n / c:.0f} | {int((out.status != 'ok').sum())} | "
                     f"{d:.1e} |")
        return w, c, out

    # the same method as the DOP853 peer, with its settings
    wd, cpud, _ = timed("fc.sweep, jobs = 2, DOP853, no max_step (the peer's method and settings)",
                     integrator="dop853", max_step=math.inf)
    # the peer's band law with its jumps located (stick_slip = band-events): the same law, another way
    # of integrating it
    wb, cpub, df_band = timed("fc.sweep, jobs = 2, DOP853, no max_step, the band by events (stick_slip = band-events; the "
                     "peer's law)", integrator="dop853", max_step=math.inf, stick_slip="band-events")
    # exact stick/slip, located on DOP853's dense output: a sharper model than the peer's band (no
    # jumps to step across), so not like for like
    we, cpue, _ = timed("fc.sweep, jobs = 2, DOP853, no max_step, exact stick/slip (stick_slip = events; not the "
                     "peer's band)", integrator="dop853", max_step=math.inf, stick_slip="events")
    # the same band by events under the order-5 pair, which wastes fewer stages at the loop's kinks
    w5, cpu5, df_d5 = timed("fc.sweep, jobs = 2, DOPRI5, no max_step, the band by events (integrator = dopri5; the "
                            "peer's law)", integrator="dopri5", max_step=math.inf, stick_slip="band-events")
    peer_rate = {}
    paired = []
    if have_peer:
        P = peers.params_of(fc.describe(name))
        ref = fc.run(name)
        ms = [r["values"][0][1] for r in fc.sweep_rows(name, draws=S["draws"], n=n, seed=S["seed"])]
        ours_err = df["max_abs_error"].to_numpy()
        # The peer's output grid: the start, its stops and the window's points (what its max |e|
        # needs), as our runs without a trace compute only the window's rows; the rest of the run
        # is integrated all the same
        t = np.asarray(ref.t)
        win0, win1 = S["window"]
        _, stops = peers.events(name, P, float(t[-1]))
        keep = (t >= win0) & (t <= win1) | (t == t[0]) | (t == t[-1])
        for ts in stops:
            keep[int(np.argmin(np.abs(t - ts)))] = True
        t_peer = t[keep]
        # The same sweep: every run computes the eight metrics of our rows (the input from its
        # cascade at each row of the window); "max |e| only" computes the one metric, less than
        # our rows hold
        metrics = ["iae", "ise", "itae", "rms_error", "max_abs_error", "chattering", "control_energy",
                   "saturated_fraction"]
        ours_metrics = np.column_stack([df_band[k].to_numpy() for k in metrics])
        ours5_metrics = np.column_stack([df_d5[k].to_numpy() for k in metrics])
        worst, worst5 = {}, {}
        for key, method, every in (("dop853", "dop853", True), ("dop853, max |e| only", "dop853", False),
                                   ("lsoda", "lsoda", True)):
            peers.sweep_setup(name, P, t_peer, ref.options["rtol"], ref.options["atol"], S["window"], method,
                              every_metric=every)
            label = f"numba + numbalsoda {method.upper()}" + ("" if every else ", max |e| only")
            if key == "dop853":
                t0 = time.perf_counter()
                res = [peers.sweep_one(m) for m in ms]
                serial = time.perf_counter() - t0
                cpu = sum(r[3] for r in res)
                lines.append(f"| {label}, one process | {serial:.2f} | {n / serial:.0f} | {cpu:.2f} | {n / cpu:.0f} "
                             f"| {int(sum(not r[2] for r in res))} | - |")
            with multiprocessing.get_context("fork").Pool(2, initializer=peers.silence_worker) as pool:
                pool.map(peers.sweep_one, ms[:8])  # both workers up and through a run
                walls, cpus = [], []
                for _ in range(repeat):
                    t0 = time.perf_counter()
                    res = pool.map(peers.sweep_one, ms)
                    walls.append(time.perf_counter() - t0)
                    cpus.append(sum(r[3] for r in res))
                if key == "dop853":  # the goal's ratio, ours and the peer back to back in each round
                    paired = _paired_rounds(lambda: fc.sweep(name, jobs=2, integrator="dopri5", max_step=math.inf,
                                                             stick_slip="band-events", **kw),
                                            lambda: pool.map(peers.sweep_one, ms), max(repeat, 7))
            wall, cpu = statistics.median(walls), statistics.median(cpus)
            err = np.array([r[1] for r in res])
            failed = int(sum(not r[2] for r in res))
            diff = float(np.nanmax(np.abs(err - ours_err))) if failed < n else math.nan
            lines.append(f"| {label}, Pool(2) | {wall:.2f} | {n / wall:.0f} | {cpu:.2f} | {n / cpu:.0f} | {failed} | "
                         f"{'-' if math.isnan(diff) else f'{diff:.1e}'} |")
            peer_rate[key] = (n / wall, failed, n / cpu)
            if key == "dop853":  # the peer's metrics against ours (the band by events), metric by metric
                pm = np.array([r[4] for r in res])
                worst = {k: float(np.max(np.abs(pm[:, i] - ours_metrics[:, i]) /
                                         np.maximum(np.abs(ours_metrics[:, i]), 1e-300)))
                         for i, k in enumerate(metrics)}
                worst5 = {k: float(np.max(np.abs(pm[:, i] - ours5_metrics[:, i]) /
                                          np.maximum(np.abs(ours5_metrics[:, i]), 1e-300)))
                          for i, k in enumerate(metrics)}
            print(lines[-1], flush=True)
    lines += ["", f"Speed-up from 1 to 2 jobs: {w1 / w2:.2f}x. "
              + f"CPU seconds of jobs = 2 over jobs = 1: {c2_ / c1_:.2f}. "
              + "; ".join(f"fc.sweep (jobs = 2) against the {m.replace('dop853', 'DOP853').replace('lsoda', 'LSODA')} "
                          f"peer in Pool(2): {(n / w2) / rate:.2f}x its runs/s, {(n / c2_) / per_cpu:.2f}x its runs per "
                          "CPU second" + (f" ({failed} of its {n} runs fail)" if failed else "")
                          for m, (rate, failed, per_cpu) in peer_rate.items())
              + ("; fc.sweep with DOP853 and no max_step (jobs = 2) against the DOP853 peer in Pool(2): "
                 f"{(n / wd) / peer_rate['dop853'][0]:.2f}x its runs/s, "
                 f"{(n / cpud) / peer_rate['dop853'][2]:.2f}x its runs per CPU second; with the band by events: "
                 f"{(n / wb) / peer_rate['dop853'][0]:.2f}x its runs/s, "
                 f"{(n / cpub) / peer_rate['dop853'][2]:.2f}x its runs per CPU second; with exact stick/slip: "
                 f"{(n / we) / peer_rate['dop853'][0]:.2f}x its runs/s, "
                 f"{(n / cpue) / peer_rate['dop853'][2]:.2f}x its runs per CPU second; the band by events under DOPRI5: "
                 f"{(n / w5) / peer_rate['dop853'][0]:.2f}x its runs/s, "
                 f"{(n / cpu5) / peer_rate['dop853'][2]:.2f}x its runs per CPU second; the band by events against the "
                 f"DOP853 peer computing max |e| only: {(n / wb) / peer_rate['dop853, max |e| only'][0]:.2f}x its runs/s, "
                 f"{(n / cpub) / peer_rate['dop853, max |e| only'][2]:.2f}x its runs per CPU second. The DOP853 peer's "
                 "metrics against those of the band by events, largest relative difference over the runs: "
                 + ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
                 + "; against those of the band by events under DOPRI5: "
                 + ", ".join(f"{k} {v:.1e}" for k, v in worst5.items()) if "dop853" in peer_rate else "")
              + f". Load average (1 min) at the start and the end: {load0:.1f} / {os.getloadavg()[0]:.1f}.", ""]
    if paired:
        ratios = sorted(p / o for o, p in paired)
        lines += [f"The goal's ratio in paired rounds: the band by events under DOPRI5 (jobs = 2) and the DOP853 peer computing "
                  f"every metric (Pool(2)) timed back to back, {len(paired)} times, which of the two goes first "
                  f"alternating, so both of a pair meet the same load. Our runs/s over the peer's, per round: "
                  + ", ".join(f"{r:.2f}x" for r in ratios) + f"; median {statistics.median(ratios):.2f}x "
                  f"(ours {statistics.median(o for o, _ in paired):.2f} s, the peer "
                  f"{statistics.median(p for _, p in paired):.2f} s, medians); the fastest round of each, the "
                  f"least disturbed: ours {min(o for o, _ in paired):.2f} s, the peer "
                  f"{min(p for _, p in paired):.2f} s, "
                  f"{min(p for _, p in paired) / min(o for o, _ in paired):.2f}x.", ""]
    dask = bench_dask(lines)
    mem = bench_sweep_memory(lines)
    return dict(speedup=w1 / w2, ours_rate=n / w2, ours_rate_dop853=n / wd, ours_rate_band_events=n / wb, ours_rate_events=n / we,
                peer_rate=peer_rate, dask=dask,
                memory=mem, cpu_ratio=c2_ / c1_)


def bench_dask(lines):
    D = DASK
    try:
        import distributed
    except ImportError:
        lines += ["(dask.distributed is not installed: no Dask row)", ""]
        return None
    kw = dict(draws=D["draws"], n=D["n"], seed=D["seed"], t_end=D["t_end"])
    lines += ["#### Dask", "",
              f"{D['n']} runs of `{D['loop']}` cut to t_end = {D['t_end']:g} s (RK4, dt 1e-4: "
              f"{int(round(D['t_end'] / 1e-4))} steps a run), `plant.m` drawn within +-20 %, seed {D['seed']}: "
              "`fc.sweep(..., jobs=2)` against `fc.sweep(..., executor=Client(LocalCluster(n_workers=2, "
              "threads_per_worker=1)))` (its default batches, each a Dask task: 64 runs a task while more than 256 "
              "are left, then a quarter of what is left, down to single runs), alternately, twice each; the "
              "cluster is started and its workers have imported frictionctl (a 4-run sweep) before the clock starts.",
              ""]
    load0 = os.getloadavg()[0]
    t_local, t_dask = [], []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        fc.sweep(D["loop"], executor=client, **dict(kw, n=4))
        for _ in range(2):
            t0 = time.perf_counter()
            local = fc.sweep(D["loop"], jobs=2, **kw)
            t_local.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            remote = fc.sweep(D["loop"], executor=client, **kw)
            t_dask.append(time.perf_counter() - t0)
    same = all(list(local[c]) == list(remote[c]) for c in ("index", "plant.m", "max_abs_error", "steps", "status"))
    tl, td = statistics.median(t_local), statistics.median(t_dask)
    per_run = float(local["wall_seconds"].median())
    overhead = (td - tl) / tl * 100.0
    lines += ["| sweep | wall [s] | runs/s | median run [s] |", "|---|---|---|---|",
              f"| fc.sweep, jobs = 2 | {tl:.2f} | {D['n'] / tl:.0f} | {per_run:.3f} |",
              f"| fc.sweep, Dask LocalCluster (2 workers x 1 thread) | {td:.2f} | {D['n'] / td:.0f} | "
              f"{float(remote['wall_seconds'].median()):.3f} |", "",
              f"Dask overhead: {overhead:+.1f} % of the local run; rows identical to the local run: "
              f"{'yes' if same else 'no'}. Load average (1 min) at the start and the end: {load0:.1f} / "
              f"{os.getloadavg()[0]:.1f}.", ""]
    print(lines[-2], flush=True)
    return dict(overhead=overhead, same=same)


def bench_sweep_memory(lines):
    S = SWEEP
    code = ("import sys, frictionctl as fc; fc.sweep(%r, draws=%r, n=int(sys.argv[1]), seed=1, jobs=2)"
            % (S["loop"], S["draws"]))
    lines += ["#### Memory of a sweep", "",
              f"Peak resident memory of a Python process that imports frictionctl and runs one `fc.sweep` of "
              f"`{S['loop']}` (jobs = 2, traces not kept, the DataFrame of results kept), against the number of "
              "runs (measured as in the memory table above).", "",
              "| runs | wall [s] | peak RSS [MiB] |", "|---|---|---|"]
    rss = {}
    for n in (1, MEMORY_RUNS, 4 * MEMORY_RUNS):
        wall, rss[n] = peak_rss_child([sys.executable, "-c", code, str(n)])
        lines.append(f"| {n} | {wall:.2f} | {rss[n]:.1f} |")
        print(lines[-1], flush=True)
    growth = rss[4 * MEMORY_RUNS] - rss[MEMORY_RUNS]
    lines += ["", f"From {MEMORY_RUNS} to {4 * MEMORY_RUNS} runs the peak grows by {growth:.1f} MiB "
              f"({growth / rss[MEMORY_RUNS] * 100:.1f} %).", ""]
    return dict(growth_mib=growth, rel=growth / rss[MEMORY_RUNS])


def bench_memory(lines):
    exe = cli_exe()
    lines += ["### Memory with decimated output", "",
              "coulomb-mass, RK4, output every 0.01 s (10^4 rows); only the step count changes. Peak RSS of the "
              "CLI process itself (measured from a small intermediate process: a child forked from this one "
              "would report this process's RSS).", "",
              "| RK4 steps | dt [s] | wall [s] | peak RSS [MiB] |", "|---|---|---|---|"]
    for dt in (1e-4, 1e-5):
        wall, rss = peak_rss_child([exe, "run", "coulomb-mass", "-q", "--integrator", "rk4", "--dt", str(dt)])
        lines.append(f"| {int(round(100 / dt)):.0e} | {dt:g} | {wall:.2f} | {rss:.1f} |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_chained(repeat, lines):
    """Issue #12: a plant given as Python callables (fc.ChainedPlant) in the compiled loop."""
    name = "maglev"
    P = peers.params_of(fc.describe(name))
    pre = fc.Loop.preset(name)
    d = pre.description
    d["plant"] = {"type": "chained", "n": 3, "j": 2, "x0": [0.0, 0.0, 0.0]}
    chained = fc.Loop.from_description(d, plant=peers.chained_maglev(P))
    ref = fc.simulate(pre)
    o = ref.options
    lines += ["### A plant of Python callables in the compiled loop (issue #12)", "",
              f"The `{name}` preset ({o['t_end']:g} s, CVODE, rtol {o['rtol']:g}) three ways: as the preset (the plant "
              "compiled); with the plant an `fc.ChainedPlant` whose f(x, d) and g(x) are plain Python "
              "(`bench/peers.py: chained_maglev`), everything else (controllers, hand-over, signals, CVODE) "
              "compiled, its Jacobian by central differences (2n plant calls); and the whole closed loop in "
              "Python under scipy's LSODA (`bench/peers.py`, what a user wrote before: the fallback). "
              f"Medians of {repeat} alternating runs (scipy: one run). Deviation: max |x1 - x1 of the preset| "
              "over the preset's max |x1|.", "",
              "| run | wall [s] | steps | RHS evals | wall / RHS eval [us] | wall / preset | deviation |",
              "|---|---|---|---|---|---|---|"]
    walls = {"preset": [], "chained": []}
    traces = {}
    for _ in range(max(repeat, 3)):
        for key, loop in (("preset", pre), ("chained", chained)):
            t0 = time.perf_counter()
            traces[key] = fc.simulate(loop)
            walls[key].append(time.perf_counter() - t0)
    base = statistics.median(walls["preset"])
    scale = float(np.max(np.abs(ref.x1)))
    for key, label in (("preset", "frictionctl, the preset (compiled plant)"),
                       ("chained", "frictionctl, fc.ChainedPlant (Python f, g)")):
        tr, w = traces[key], statistics.median(walls[key])
        st = tr.solver
        dev = float(np.max(np.abs(tr.x1 - ref.x1))) / scale
        lines.append(f"| {label} | {w:.3f} | {st['steps']} | {st['rhs_evals']} | {w / st['rhs_evals'] * 1e6:.2f} | "
                     f"{w / base:.1f} | {dev:.1e} |")
        print(lines[-1], flush=True)
    t0 = time.perf_counter()
    Y, ok, msg, evals, steps = peers.run_scipy(name, P, ref.t, o["rtol"], o["atol"], method="LSODA",
                                              max_step=math.inf if o["max_step"] is None else o["max_step"])
    w = time.perf_counter() - t0
    dev = f"{float(np.max(np.abs(Y[:, 0] - ref.x1))) / scale:.1e}" if ok else msg
    lines.append(f"| scipy LSODA, the whole loop in Python | {w:.3f} | {steps} | {evals} | {w / max(evals, 1) * 1e6:.2f} | "
                 f"{w / base:.1f} | {dev} |")
    print(lines[-1], flush=True)
    lines.append("")


def bench_precision(repeat, lines):
    """Issue #17, "same accuracy": the motor's work against its error, ours and the numba LSODA peer's,
    over a range of tolerances, so that the two are compared where their errors are equal rather
    than at equal settings."""
    name = "induction-motor"
    P = peers.params_of(fc.describe(name))
    nb = peers.numba_peer()
    ref = fc.run(name, rtol=1e-11, atol=1e-14)
    t = np.asarray(ref.t)
    scale = float(np.max(np.abs(ref.x1)))
    Yr, ok_r, msg_r, _ = peers.run_numba(name, P, t, 1e-11, 1e-14, nb=nb)
    ref_check = f"{float(np.max(np.abs(Yr[:, 0] - ref.x1))) / scale:.1e}" if ok_r else msg_r
    lines += ["### Work against error: the motor (issue #17)", "",
              f"`{name}`, 100 s, at rtol 1e-5 ... 1e-8 with atol = rtol / 1000: frictionctl as the preset "
              "(the LuGre state's atol scaled by Fs/sigma0), frictionctl with the velocity's atol at rtol "
              "(`atol_states={'x2': rtol}`), and the numba peer under numbalsoda's LSODA (one scalar atol). "
              "Error: max |x1 - x1_ref| on the output grid over max |x1_ref|, against frictionctl at rtol 1e-11, "
              f"atol 1e-14 (the peer at those tolerances is {ref_check} from that reference). Wall times: "
              f"medians of at least {repeat} alternating rounds. The last column is the peer's wall time at our "
              "row's error, interpolated log-log between the two peer rows that bracket it (blank outside "
              "their range), over ours.", "",
              "| rtol | frictionctl [s] | error | with x2 atol = rtol [s] | error | numbalsoda LSODA [s] | error | "
              "LSODA at our error / ours (preset, x2) |",
              "|---|---|---|---|---|---|---|---|"]
    rows = []
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8):
        atol = rtol * 1e-3
        res = _alternate([("ours", lambda: fc.run(name, rtol=rtol, atol=atol)),
                          ("x2", lambda: fc.run(name, rtol=rtol, atol=atol, atol_states={"x2": rtol})),
                          ("lsoda", lambda: peers.run_numba(name, P, t, rtol, atol, nb=nb))], repeat)
        err = {k: float(np.max(np.abs(res[k][1].x1 - ref.x1))) / scale for k in ("ours", "x2")}
        Y, ok, msg, _ = res["lsoda"][1]
        err["lsoda"] = float(np.max(np.abs(Y[:, 0] - ref.x1))) / scale if ok else math.nan
        rows.append((rtol, {k: res[k][0] for k in res}, err))
    peer = [(r[2]["lsoda"], r[1]["lsoda"]) for r in rows if math.isfinite(r[2]["lsoda"])]

    for rtol, w, e in rows:
        ratios = []
        for k in ("ours", "x2"):
            pw = _wall_at(peer, e[k])
            ratios.append(f"{pw / w[k]:.2f}x" if pw else "")
        lines.append(f"| {rtol:g} | {w['ours']:.4f} | {e['ours']:.1e} | {w['x2']:.4f} | {e['x2']:.1e} | "
                     f"{w['lsoda']:.4f} | {e['lsoda']:.1e} | {', '.join(r or '-' for r in ratios)} |")
        print(lines[-1], flush=True)
    lines.append("")
    bench_precision_non_stiff(repeat, lines, nb)


def _wall_at(curve, e):
    """The wall time at error e on a work-error curve [(error, wall), ...], interpolated log-log
    between the two points that bracket e; None outside the curve."""
    for (e0, w0), (e1, w1) in zip(curve, curve[1:]):
        if min(e0, e1) <= e <= max(e0, e1) and e0 != e1:
            f = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(w0) + f * (math.log(w1) - math.log(w0)))
    return None


def bench_precision_non_stiff(repeat, lines, nb):
    """Issue #17 on coulomb-mass and maglev at equal error: integrator = auto (which runs DOPRI5 there)
    against the numba peer under numbalsoda's DOP853, both without max_step, over a range of
    tolerances, errors against a reference nobody here chose the method of (DOP853 at rtol 1e-12)."""
    lines += ["### Work against error: the non-stiff presets under integrator = auto (issue #17)", "",
              "coulomb-mass and maglev at rtol 1e-5 ... 1e-8, atol = the preset's atol x rtol / 1e-6, no max_step: "
              "frictionctl under `integrator = auto` (DOPRI5 ran on every row: its `solver.integrator`), frictionctl "
              "under DOP853, and the numba peer under numbalsoda's DOP853. Error: max |x1 - x1_ref| on the output "
              "grid over the preset's scale (as in the peers table), against frictionctl's DOP853 at rtol 1e-12, "
              "atol 1e-14 (the peer's DOP853 at those tolerances: its distance from that reference in the heading "
              f"of each preset). Wall times: medians of at least {repeat} alternating rounds. The last column: "
              "the peer's wall time at the error of our auto row, interpolated log-log between the two peer rows "
              "that bracket it (blank outside their range), over ours.", ""]
    for name in NON_STIFF:
        P = peers.params_of(fc.describe(name))
        atol0 = float(fc.describe(name)["run_defaults"]["atol"])
        ref = fc.run(name, integrator="dop853", rtol=1e-12, atol=1e-14, max_step=math.inf)
        t = np.asarray(ref.t)
        scale, scale_txt = peers.output_scale(name, P, ref.x1)
        Yr, ok_r, msg_r, _ = peers.run_numba(name, P, t, 1e-12, 1e-14, method="dop853", nb=nb, mxstep=10**7)
        ref_check = f"{float(np.max(np.abs(Yr[:, 0] - ref.x1))) / scale:.1e} from the reference" if ok_r else msg_r
        dp5 = fc.run(name, integrator="dopri5", rtol=1e-11, atol=1e-13, max_step=math.inf)
        dp5_check = float(np.max(np.abs(dp5.x1 - ref.x1))) / scale
        lines += [f"{name} (scale: {scale_txt}; the peer at rtol 1e-12: {ref_check}; frictionctl's DOPRI5 at "
                  f"rtol 1e-11: {dp5_check:.1e} from the reference)", "",
                  "| rtol | frictionctl auto [s] | ran | error | frictionctl DOP853 [s] | error | "
                  "numbalsoda DOP853 [s] | error | DOP853 peer at our auto row's error / ours |",
                  "|---|---|---|---|---|---|---|---|---|"]
        rows = []
        for rtol in (1e-5, 1e-6, 1e-7, 1e-8):
            atol = atol0 * rtol / 1e-6
            kw = dict(rtol=rtol, atol=atol, max_step=math.inf)
            res = _alternate([("auto", lambda: fc.run(name, integrator="auto", **kw)),
                              ("dop853", lambda: fc.run(name, integrator="dop853", **kw)),
                              ("peer", lambda: peers.run_numba(name, P, t, rtol, atol, method="dop853", nb=nb))],
                             repeat)
            err = {k: float(np.max(np.abs(res[k][1].x1 - ref.x1))) / scale for k in ("auto", "dop853")}
            Y, ok, msg, _ = res["peer"][1]
            err["peer"] = float(np.max(np.abs(Y[:, 0] - ref.x1))) / scale if ok else math.nan
            rows.append((rtol, {k: res[k][0] for k in res}, err, res["auto"][1].solver["integrator"]))
        curve = [(r[2]["peer"], r[1]["peer"]) for r in rows if math.isfinite(r[2]["peer"])]
        for rtol, w, e, ran in rows:
            pw = _wall_at(curve, e["auto"])
            ratio = f"{pw / w['auto']:.2f}x" if pw else "-"
            lines.append(f"| {rtol:g} | {w['auto']:.4f} | {ran} | {e['auto']:.1e} | {w['dop853']:.4f} | "
                         f"{e['dop853']:.1e} | {w['peer']:.4f} | {e['peer']:.1e} | {ratio} |")
            print(lines[-1], flush=True)
        lines.append("")


SECTIONS = ("scenarios", "peers", "step", "loop-rhs", "chained", "memory", "sweep", "precision")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3, help="repeats per timing (median is reported)")
    ap.add_argument("--no-write", action="store_true", help="print only; do not update docs/benchmarks.md")
    ap.add_argument("--peer-budget", type=float, default=60.0,
                    help="seconds after which a scipy peer run is stopped (reported as such)")
    ap.add_argument("--build-dir", default=str(ROOT / "build"),
                    help="the build tree whose bench/ programs (Google Benchmark) to run")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"comma-separated sections to run ({', '.join(SECTIONS)}); "
                         "anything but all of them implies --no-write")
    args = ap.parse_args()
    only = [x.strip() for x in args.only.split(",") if x.strip()]
    unknown = set(only) - set(SECTIONS)
    if unknown:
        ap.error(f"--only: unknown section(s) {', '.join(sorted(unknown))}; known: {', '.join(SECTIONS)}")
    write = not args.no_write and set(only) == set(SECTIONS)
    lines = [f"Measured by `make bench` on {time.strftime('%Y-%m-%d')}: {machine()}. "
             f"Medians of {args.repeat} runs unless stated.", ""]
    if "scenarios" in only:
        bench_scenarios(args.repeat, lines)
    if "peers" in only:
        bench_peers(args.repeat, lines, args.peer_budget)
    if "step" in only:
        bench_step(lines, Path(args.build_dir))
    if "loop-rhs" in only:
        bench_loop_rhs(lines, Path(args.build_dir))
    if "chained" in only:
        bench_chained(args.repeat, lines)
    if "memory" in only:
        bench_memory(lines)
    if "sweep" in only:
        bench_sweep(args.repeat, lines)
    if "precision" in only:
        bench_precision(args.repeat, lines)
    text = "\n".join(lines)
    print("\n" + text)
    if write:
        doc = ROOT / "docs" / "benchmarks.md"
        old = doc.read_text() if doc.exists() else "# Benchmarks\n"
        block = f"{BEGIN}\n{text}\n{END}"
        if BEGIN in old and END in old:
            new = old[: old.index(BEGIN)] + block + old[old.index(END) + len(END):]
        else:
            new = old.rstrip() + "\n\n## make bench\n\n" + block + "\n"
        doc.write_text(new)
        print(f"updated {doc}")


if __name__ == "__main__":
    main()
