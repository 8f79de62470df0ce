"""Property: random parameter sets inside each parameter's documented range either run, with every
trace column finite, or are refused in one line (a cross-field rule, or a solver failure saying when
and why); never a crash, a hang or a silent NaN. The runs happen in a child process, so a crash fails
the test instead of killing the test runner, and under a timeout, so a hang does too."""

import json
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(r"""
    import json, math, re, sys
    import numpy as np
    import frictionctl as fc

    def bounds(rng_text):
        lo, hi = rng_text[1:-1].split(", ")
        return (float(lo), rng_text[0] == "("), (float(hi), rng_text[-1] == ")")

    def draw(rng, value, rng_text):
        (lo, lo_open), (hi, hi_open) = bounds(rng_text)
        if math.isfinite(lo) and math.isfinite(hi):
            return float(rng.uniform(lo, hi)) if not (lo_open or hi_open) else float(lo + (hi - lo) * rng.uniform(0.01, 0.99))
        base = value if value != 0 else 1.0
        v = base * math.exp(rng.uniform(-1.0, 1.0)) * (1 if rng.uniform() < 0.8 else -1)
        if math.isfinite(lo) and not (v > lo if lo_open else v >= lo):
            v = lo + abs(base) * math.exp(rng.uniform(-1.0, 1.0))
        if math.isfinite(hi) and not (v < hi if hi_open else v <= hi):
            v = hi - abs(base) * math.exp(rng.uniform(-1.0, 1.0))
        return v

    name, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rng = np.random.default_rng(seed)
    d = fc.describe(name)
    skip = {"t_step", "t", "t0", "t1"}  # times of events: kept where the preset has them
    for k in range(n):
        over = {}
        for sec, items in d["parameters"].items():
            if sec in ("schedule",):
                continue
            for p in items:
                v = p["value"]
                if v is None:  # an infinity the field admits (LuGre's vd: sigma1 constant)
                    continue
                if p["name"] in skip or isinstance(v, (bool, str)) or p["range"] in ("true|false",) or "|" in p["range"]:
                    continue
                if isinstance(v, list):
                    if not v or not all(isinstance(x, (int, float)) for x in v):
                        continue
                    val = [draw(rng, x, p["range"]) for x in v]
                else:
                    val = draw(rng, v, p["range"])
                over[f"{sec}.{p['name']}"] = val
        try:
            tr = fc.run(name, t_end=2.0, **over)
            bad = [c for c in tr.names if not np.all(np.isfinite(tr[c]))]
            print(json.dumps({"k": k, "outcome": "ran", "nonfinite": bad}), flush=True)
        except (ValueError, KeyError, fc.SolverError) as e:
            print(json.dumps({"k": k, "outcome": type(e).__name__, "message": str(e)}), flush=True)
""")


@pytest.mark.parametrize("name", ["coulomb-mass", "pendulum", "induction-motor", "maglev"])
def test_random_valid_parameters_run_or_fail_in_one_line(name):
    p = subprocess.run([sys.executable, "-c", CHILD, name, "25", "7"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]  # a crash (or an exception outside the contract) fails here
    rows = [json.loads(line) for line in p.stdout.splitlines()]
    assert len(rows) == 25
    for r in rows:
        if r["outcome"] == "ran":
            assert r["nonfinite"] == [], r
        else:
            msg = r["message"]
            assert "\n" not in msg and len(msg) < 400, r
            if r["outcome"] == "ValueError":  # a cross-field rule: it names the field and the rule
                assert "must be" in msg or "expected" in msg, r
            else:
                assert "t=" in msg.replace(" = ", "=") or "at t" in msg, r
    assert any(r["outcome"] == "ran" for r in rows)  # the draws are not all refused
