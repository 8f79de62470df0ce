"""`make bench`: every benchmark of frictionctl, peers measured in the same run, one table.

Prints the table and writes it into docs/benchmarks.md between the markers
<!-- make-bench:begin --> and <!-- make-bench:end -->. Timings are medians over repeats;
ratios are computed from timings of this one run. Nothing here is asserted: it reports.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import frictionctl as fc

sys.path.insert(0, str(Path(__file__).parent))
import peer_motor  # noqa: E402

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
    """Runs a command; returns (wall seconds, peak resident memory in MiB)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed: {proc.stderr.read().decode()}")
    return wall, usage.ru_maxrss / 1024.0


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
RK4_OPTIONS = {"induction-motor": dict(dt=2e-6, t_end=10.0)}


def bench_scenarios(repeat, lines):
    exe = cli_exe()
    lines += ["### Scenarios end to end", "",
              "CLI: `frictionctl run NAME -q` (no output file; includes process start). `fc.run`: the same run "
              "from Python. Overhead = solver wall time (inside `fc.run`) / (RHS evaluations x cost of one RHS "
              "evaluation); the RHS cost is timed by replaying, in order, the RHS calls of the scenario's default "
              "run, with the same integrator (`Scenario::rhs_seconds`), median of 5. CLI and `fc.run` are timed "
              "alternately, at least 3 times each and until they fill 1 s; medians. `cvode, sundials kernels`: the same CVODE run with SUNDIALS' own vector operations and "
              "dense LU (`--kernels sundials`) instead of frictionctl's Eigen ones.", "",
              "Error-test and Newton failures, Jacobian evaluations: CVODE's counters.", "",
              "| scenario | integrator | t_end [s] | steps | RHS evals | error-test / Newton fails / Jacobians | "
              "CLI [s] | fc.run [s] | fc.run / CLI | RHS cost [ns] | overhead |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    results = {}
    for name in fc.scenarios():
        for label, opts in (("cvode", dict(integrator="cvode")),
                            ("cvode, sundials kernels", dict(integrator="cvode", kernels="sundials")),
                            ("rk4", dict(integrator="rk4", **RK4_OPTIONS.get(name, {})))):
            args = [exe, "run", name, "-q"]
            for k, v in opts.items():
                args += [f"--{k.replace('_', '-')}", str(v)]
            try:
                # the RHS timed on the calls of this very run (its integrator, its step pattern)
                rhs_cost = statistics.median(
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
            except (RuntimeError, fc.SolverError) as e:
                reason = str(e).split("failed: ")[-1].strip().splitlines()[0]
                lines.append(f"| {name} | {label} | - | - | - | - | failed | failed | - | - | "
                             f"{reason[:90]} |")
                print(lines[-1], flush=True)
                continue
            st = tr.solver
            inner = statistics.median(inner_walls)
            overhead = inner / (st["rhs_evals"] * rhs_cost)
            cs = st.get("stats")
            fails = f"{cs['err_test_fails']} / {cs['nonlin_conv_fails']} / {cs['jac_evals']}" if cs else "-"
            results[(name, label)] = dict(cli=cli_t, py=py_t, trace=tr, rhs_cost=rhs_cost, overhead=overhead)
            lines.append(f"| {name} | {label} | {tr.options['t_end']:g} | {st['steps']} | {st['rhs_evals']} | {fails} | "
                         f"{cli_t:.3f} | {py_t:.3f} | {py_t / cli_t:.2f} | {rhs_cost * 1e9:.0f} | {overhead:.1f} |")
            print(lines[-1], flush=True)
    lines.append("")
    return results


def bench_motor_peer(repeat, lines, ours):
    P = peer_motor.params_of(fc.describe("induction-motor"))
    tr = ours[("induction-motor", "cvode")]["trace"]
    rtol, atol = tr.options["rtol"], tr.options["atol"]
    t_end = tr.options["t_end"]
    t_eval = tr.t
    rhs = peer_motor.make_rhs(P)
    X0 = peer_motor.initial_state(P)
    # sanity: the peer's right-hand side is the same function as ours (checked at the start)
    lines += ["### induction-motor: frictionctl (CVODE) against scipy on the same closed loop", "",
              f"Same equations and parameters (read from `fc.describe`), rtol = {rtol:g}, atol = {atol:g}, "
              f"t_end = {t_end:g} s. Deviation: max |x1_peer - x1_ours| on the output grid over the reference "
              "amplitude 5.6.", "",
              "| solver | wall [s] | RHS evals | ratio to frictionctl | max deviation / 5.6 |",
              "|---|---|---|---|---|"]
    ours_t = ours[("induction-motor", "cvode")]["py"]
    lines.append(f"| frictionctl CVODE BDF (fc.run) | {ours_t:.3f} | {tr.solver['rhs_evals']} | 1 | 0 (reference) |")
    stock = ours.get(("induction-motor", "cvode, sundials kernels"))
    if stock:
        dev = float(np.max(np.abs(stock["trace"].x1 - tr.x1)) / 5.6)
        lines.append(f"| frictionctl CVODE BDF, SUNDIALS' own kernels (fc.run) | {stock['py']:.3f} | "
                     f"{stock['trace'].solver['rhs_evals']} | {stock['py'] / ours_t:.1f} | {dev:.2e} |")
    for method in ("LSODA", "BDF", "Radau"):
        wall, sol = median_wall(
            lambda: solve_ivp(rhs, (0.0, t_end), X0, method=method, rtol=rtol, atol=atol, t_eval=t_eval), repeat)
        if not sol.success:
            lines.append(f"| scipy {method} | {wall:.2f} | {sol.nfev} | failed: {sol.message} | - |")
            continue
        dev = float(np.max(np.abs(sol.y[0] - tr.x1)) / 5.6)
        lines.append(f"| scipy {method} | {wall:.2f} | {sol.nfev} | {wall / ours_t:.0f} | {dev:.2e} |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_step(lines):
    exe = ROOT / "build" / "bench" / "bench_control_step"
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


def bench_loop_rhs(lines):
    """The closed-loop right-hand side of a loop description against the compile-time loop."""
    exe = ROOT / "build" / "bench" / "bench_loop_rhs"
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
           if b.get("aggregate_name") == "median"}
    lines += ["| loop | compile-time [ns] | description [ns] | ratio |", "|---|---|---|---|"]
    for name in ("Pendulum", "Motor"):
        ct, de = med[f"BM_{name}Rhs_CompileTime"], med[f"BM_{name}Rhs_Description"]
        lines.append(f"| {name.lower()} | {ct:.1f} | {de:.1f} | {de / ct:.2f} |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_memory(lines):
    exe = cli_exe()
    lines += ["### Memory with decimated output", "",
              "coulomb-mass, RK4, output every 0.01 s (10^4 rows); only the step count changes.", "",
              "| RK4 steps | dt [s] | wall [s] | peak RSS [MiB] |", "|---|---|---|---|"]
    for dt in (1e-4, 1e-5):
        wall, rss = run_child([exe, "run", "coulomb-mass", "-q", "--integrator", "rk4", "--dt", str(dt)])
        lines.append(f"| {int(round(100 / dt)):.0e} | {dt:g} | {wall:.2f} | {rss:.1f} |")
        print(lines[-1], flush=True)
    lines.append("")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3, help="repeats per timing (median is reported)")
    ap.add_argument("--no-write", action="store_true", help="print only; do not update docs/benchmarks.md")
    args = ap.parse_args()
    lines = [f"Measured by `make bench` on {time.strftime('%Y-%m-%d')}: {machine()}. "
             f"Medians of {args.repeat} runs unless stated.", ""]
    ours = bench_scenarios(args.repeat, lines)
    bench_motor_peer(args.repeat, lines, ours)
    bench_step(lines)
    bench_loop_rhs(lines)
    bench_memory(lines)
    text = "\n".join(lines)
    print("\n" + text)
    if not args.no_write:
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
