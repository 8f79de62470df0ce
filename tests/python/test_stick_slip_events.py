"""Exact stick/slip by events (stick_slip="events") against an independent hybrid solution in scipy.

The uncontrolled coulomb-mass (t < 50, u = 0) is m x'' = A sin(w t) - alpha x - F with Coulomb
friction and stiction. The reference integrates each sliding phase with scipy's DOP853 at tight
tolerances and locates v = 0 with its event finder; sticking phases are exact (x constant) and end
where |A sin(w t) - alpha x| reaches Fs, found by brentq. Nothing from frictionctl enters it except
the parameter values read from fc.describe.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import frictionctl as fc

A = 0.46  # just above Fs = 0.45: the mass sticks again after most reversals
T_END = 40.0


def params():
    d = fc.describe("coulomb-mass")["parameters"]
    get = {sec: {p["name"]: p["value"] for p in items} for sec, items in d.items()}
    return dict(m=get["plant"]["m"], alpha=get["plant"]["alpha"], Fc=get["friction"]["Fc"],
                Fs=get["friction"]["Fs"], w=get["disturbance"]["omega"][0])


def hybrid_reference(P, t_end):
    m, alpha, Fc, Fs, w = P["m"], P["alpha"], P["Fc"], P["Fs"], P["w"]
    fa = lambda t, x: A * math.sin(w * t) - alpha * x  # noqa: E731
    t, x, v = 0.0, 0.0, 0.0
    pieces, transitions = [], []
    mode = "stick"
    while t < t_end:
        if mode == "stick":
            # breakaway: first t' > t with |fa(t', x)| = Fs, scanned on a fine grid then refined
            grid = np.linspace(t, min(t_end, t + 20.0), 20001)
            g = Fs - np.abs(A * np.sin(w * grid) - alpha * x)
            idx = np.nonzero(g[1:] < 0)[0]
            if len(idx) == 0:
                pieces.append(("stick", t, t_end, x))
                break
            k = idx[0] + 1
            tb = brentq(lambda s: Fs - abs(fa(s, x)), grid[k - 1], grid[k], xtol=1e-14)
            pieces.append(("stick", t, tb, x))
            t = tb
            mode = "slide+" if fa(t, x) > 0 else "slide-"
            transitions.append((t, mode))
        else:
            s = 1.0 if mode == "slide+" else -1.0

            def rhs(tt, y):
                return [y[1], (A * math.sin(w * tt) - alpha * y[0] - s * Fc) / m]

            def stop(tt, y):
                return y[1]

            stop.terminal = True
            stop.direction = -s
            sol = solve_ivp(rhs, (t, t_end), [x, v], method="DOP853", rtol=1e-12, atol=1e-14,
                            events=stop, dense_output=True)
            t1 = sol.t_events[0][0] if len(sol.t_events[0]) else t_end
            pieces.append(("slide", t, t1, sol.sol))
            if t1 >= t_end:
                break
            t, x, v = t1, float(sol.y_events[0][0][0]), 0.0
            f = fa(t, x)
            mode = "stick" if abs(f) <= Fs else ("slide+" if f > 0 else "slide-")
            transitions.append((t, mode))
    return pieces, transitions


def evaluate(pieces, tq):
    x = np.full_like(tq, np.nan)
    v = np.full_like(tq, np.nan)
    for kind, t0, t1, data in pieces:
        sel = (tq >= t0) & (tq <= t1)
        if kind == "stick":
            x[sel], v[sel] = data, 0.0
        else:
            y = data(tq[sel])
            x[sel], v[sel] = y[0], y[1]
    return x, v


@pytest.fixture(scope="module")
def runs():
    P = params()
    pieces, transitions = hybrid_reference(P, T_END)
    # tight tolerances, so that the comparison measures the event handling, not rtol = 1e-6
    ours = fc.run("coulomb-mass", t_end=T_END, stick_slip="events", rtol=1e-10, atol=1e-12,
                  disturbance={"amplitude": [A, 0.0]})
    band = fc.run("coulomb-mass", t_end=T_END, rtol=1e-10, atol=1e-12, disturbance={"amplitude": [A, 0.0]})
    return P, pieces, transitions, ours, band


def test_transitions_match_the_hybrid_reference(runs):
    P, _, ref, ours, _ = runs
    log = [(t, m) for t, m in ours.solver["stick_slip"]["log"] if t > 0.0]
    assert [m for _, m in log] == [m for _, m in ref]
    assert len([m for _, m in ref if m == "stick"]) >= 3  # the case really sticks, repeatedly
    assert max(abs(a - b) for (a, _), (b, _) in zip(log, ref)) < 1e-8
    # the first breakaway is analytic: A sin(w t) = Fs
    assert ref[0][0] == pytest.approx(math.asin(P["Fs"] / A) / P["w"], abs=1e-12)


def test_trace_matches_the_hybrid_reference_and_sticks_exactly(runs):
    _, pieces, _, ours, band = runs
    x_ref, v_ref = evaluate(pieces, ours.t)
    assert np.max(np.abs(ours["x1"] - x_ref)) < 1e-8
    assert np.max(np.abs(ours["x2"] - v_ref)) < 1e-8
    # inside every stick phase (away from its ends) the velocity is exactly zero and x is constant
    for kind, t0, t1, xs in pieces:
        if kind != "stick" or t1 - t0 < 0.1:
            continue
        sel = (ours.t > t0 + 1e-3) & (ours.t < t1 - 1e-3)
        assert np.all(ours["x2"][sel] == 0.0)
        assert np.ptp(ours["x1"][sel]) == 0.0
    # the Karnopp band only approximates this: its velocity creeps inside the band
    assert np.max(np.abs(band["x1"] - x_ref)) > 10 * np.max(np.abs(ours["x1"] - x_ref))


def test_the_chapter_run_with_events_keeps_the_claims():
    # the full scenario (hand-over at 50, amplitude step at 75) runs with exact stick/slip and
    # gives the band run's tracking within a few percent
    ev = fc.run("coulomb-mass", stick_slip="events")
    band = fc.run("coulomb-mass")
    assert ev.solver["stick_slip"]["transitions"] > 10
    assert ev.metrics["max_abs_error"] == pytest.approx(band.metrics["max_abs_error"], rel=0.05)
    assert ev.metrics["iae"] == pytest.approx(band.metrics["iae"], rel=0.05)


@pytest.mark.parametrize("kwargs, message", [
    (dict(name="coulomb-mass", integrator="rk4"), "stick_slip = 'events': needs integrator = cvode"),
    (dict(name="coulomb-mass", sample_time=0.01), "stick_slip = 'events': needs a continuous controller"),
    (dict(name="induction-motor"), "stick_slip = 'events': this scenario's friction has no stiction"),
])
def test_events_where_they_cannot_apply_are_value_errors(kwargs, message):
    name = kwargs.pop("name")
    with pytest.raises(ValueError, match=message):
        fc.run(name, t_end=1.0, stick_slip="events", **kwargs)


def test_cli_stick_slip_option(cli, tmp_path):
    code, _, err = cli("run", "coulomb-mass", "--stick-slip", "exact", "--out", tmp_path / "t.csv")
    assert code == 2 and "stick_slip = 'exact': must be one of band, events" in err
    assert list(tmp_path.iterdir()) == []
    code, _, err = cli("run", "induction-motor", "--stick-slip", "events", "--t-end", "1", "--out", tmp_path / "t.csv")
    assert code == 2 and "has no stiction" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
