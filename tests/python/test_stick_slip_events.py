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


def params(**friction):
    d = fc.describe("coulomb-mass")["parameters"]
    get = {sec: {p["name"]: p["value"] for p in items} for sec, items in d.items()}
    P = dict(m=get["plant"]["m"], alpha=get["plant"]["alpha"], Fc=get["friction"]["Fc"],
             Fs=get["friction"]["Fs"], w=get["disturbance"]["omega"][0])
    P.update(friction)
    return P


def hybrid_reference(P, t_end, A, x0=0.0, v0=0.0):
    """Piecewise solution and the list of (time, mode) from t = 0 (the initial mode first)."""
    m, alpha, Fc, Fs, w = P["m"], P["alpha"], P["Fc"], P["Fs"], P["w"]
    fa = lambda t, x: A * math.sin(w * t) - alpha * x  # noqa: E731
    t, x, v = 0.0, x0, v0
    pieces = []
    mode = "slide+" if v > 0 else "slide-" if v < 0 else "stick"
    transitions = [(0.0, mode)]
    while t < t_end:
        if mode == "stick":
            # breakaway: the first t' >= t where |fa(t', x)| exceeds Fs, scanned on a fine grid, refined
            grid = np.linspace(t, min(t_end, t + 20.0), 20001)
            g = Fs - np.abs(A * np.sin(w * grid) - alpha * x)
            idx = np.nonzero(g[1:] < 0)[0]
            if len(idx) == 0:
                pieces.append(("stick", t, t_end, x))
                break
            k = idx[0] + 1
            tb = brentq(lambda s_: Fs - abs(fa(s_, x)), grid[k - 1], grid[k], xtol=1e-14)
            pieces.append(("stick", t, tb, x))
            t = tb
            mode = "slide+" if fa(grid[k], x) > 0 else "slide-"
            transitions.append((t, mode))
        else:
            s = 1.0 if mode == "slide+" else -1.0

            def rhs(tt, y):
                return [y[1], (A * math.sin(w * tt) - alpha * y[0] - s * Fc) / m]

            def stop(tt, y):
                return s * y[1]

            stop.terminal = True
            stop.direction = -1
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


def collapse(log):
    """Transitions at one instant (stuck at t, breaking away at once) count as the last one."""
    out = []
    for t, mode in log:
        if out and abs(t - out[-1][0]) < 1e-12:
            out[-1] = (t, mode)
        else:
            out.append((t, mode))
    return out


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


# (disturbance amplitude, plant x10, plant x20, friction overrides): from rest; from rest with the
# spring already pulling at exactly Fs (a root CVODE cannot see: it starts at zero); sliding from the
# start; and Fs = Fc (no stiction margin).
CASES = {
    "from-rest": (0.46, 0.0, 0.0, {}),
    "at-breakaway": (0.46, -0.45, 0.0, {}),
    "sliding-start": (0.46, 0.0, 0.5, {}),
    "Fs-equals-Fc": (0.46, 0.0, 0.0, {"Fs": 0.3}),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    amp, x10, x20, fr = CASES[request.param]
    P = params(**fr)
    pieces, transitions = hybrid_reference(P, T_END, amp, x10, x20)
    kw = dict(t_end=T_END, rtol=1e-10, atol=1e-12, disturbance={"amplitude": [amp]},
              plant={"x10": x10, "x20": x20}, friction=fr)
    # tight tolerances, so that the comparison measures the event handling, not rtol = 1e-6
    # under both integrators that locate roots: CVODE's own root finder, DOP853's on its dense output
    ours = {integ: fc.run("coulomb-mass", stick_slip="events", integrator=integ, **kw) for integ in INTEGRATORS}
    band = fc.run("coulomb-mass", **kw)
    return request.param, pieces, transitions, ours, band


INTEGRATORS = ("cvode", "dop853")


@pytest.mark.parametrize("integ", INTEGRATORS)
def test_transitions_match_the_hybrid_reference(case, integ):
    name, _, ref, runs, _ = case
    ours = runs[integ]
    assert ours.solver["integrator"] == integ
    log = collapse([tuple(e) for e in ours.solver["stick_slip"]["log"]])
    ref = collapse(ref)
    assert [m for _, m in log] == [m for _, m in ref]
    assert max(abs(a - b) for (a, _), (b, _) in zip(log, ref)) < 5e-10  # docs/scenarios.md: "to 5e-10 s"
    if name == "from-rest":
        assert len([m for _, m in ref if m == "stick"]) >= 3  # the case really sticks, repeatedly
        # the first breakaway is analytic: A sin(w t) = Fs
        assert ref[1][0] == pytest.approx(math.asin(0.45 / 0.46) / params()["w"], abs=1e-12)
    if name == "at-breakaway":
        assert ref[0] == (0.0, "slide+")


@pytest.mark.parametrize("integ", INTEGRATORS)
def test_trace_matches_the_hybrid_reference_and_sticks_exactly(case, integ):
    _, pieces, _, runs, band = case
    ours = runs[integ]
    x_ref, v_ref = evaluate(pieces, ours.t)
    assert np.max(np.abs(ours["x1"] - x_ref)) < 5e-10  # docs/scenarios.md: "the trace to 5e-10"
    assert np.max(np.abs(ours["x2"] - v_ref)) < 5e-10
    # in every stick phase the velocity is exactly zero and x is constant, on every row
    stuck_rows = 0
    for kind, t0, t1, xs in pieces:
        if kind != "stick":
            continue
        sel = (ours.t > t0 + 1e-9) & (ours.t < t1 - 1e-9)
        stuck_rows += int(np.count_nonzero(sel))
        assert np.all(ours["x2"][sel] == 0.0)
        assert np.all(ours["x1"][sel] == xs) or np.ptp(ours["x1"][sel]) == 0.0
    if stuck_rows:
        # the Karnopp band only approximates this: its velocity creeps inside the band
        assert np.max(np.abs(band["x1"] - x_ref)) > 10 * np.max(np.abs(ours["x1"] - x_ref))
    # docs/scenarios.md: "the band runs are off by 1e-4 to 0.03"
    assert 1e-4 < np.max(np.abs(band["x1"] - x_ref)) < 0.03


def test_stuck_at_the_hand_over_stays_stuck():
    # A = 0.3 < Fs: the mass never moves before t = 50. The hand-over must not invent a breakaway
    # from the new controller's not yet initialised state; u stays continuous (bumpless).
    ev = fc.run("coulomb-mass", t_end=60.0, stick_slip="events", disturbance={"amplitude": [0.3]})
    band = fc.run("coulomb-mass", t_end=60.0, disturbance={"amplitude": [0.3]})
    i50 = int(np.argmin(np.abs(ev.t - 50.0)))
    assert abs(ev["u"][i50] - band["u"][i50]) < 1e-9
    assert np.all(ev["x1"][ev.t <= 50.0] == 0.0) and np.all(ev["x2"][ev.t <= 50.0] == 0.0)
    log = [(t, m) for t, m in ev.solver["stick_slip"]["log"] if t > 0.0]
    # the first transition is the genuine breakaway once the controller has pushed |F_applied| to
    # Fs, a little after the hand-over, not a phantom one at t = 50 itself
    t_b, mode = log[0]
    assert 50.0 + 1e-3 < t_b < 51.0 and mode.startswith("slide")
    d = 0.3 * np.sin(1.25 * t_b)
    fa = np.interp(t_b, ev.t, ev["u"]) + d  # x1 = 0 until then
    assert abs(abs(fa) - 0.45) < 0.01
    assert np.all(ev["x1"][ev.t <= t_b] == 0.0)
    assert ev.metrics["max_abs_error"] == pytest.approx(band.metrics["max_abs_error"], rel=0.05)


def test_the_chapter_run_with_events_keeps_the_claims():
    # the full scenario (hand-over at 50, amplitude step at 75) runs with exact stick/slip and
    # gives the band run's tracking within a few percent
    ev = fc.run("coulomb-mass", stick_slip="events")
    band = fc.run("coulomb-mass")
    assert ev.solver["stick_slip"]["transitions"] > 10
    assert ev.metrics["max_abs_error"] == pytest.approx(band.metrics["max_abs_error"], rel=0.05)
    assert ev.metrics["iae"] == pytest.approx(band.metrics["iae"], rel=0.05)


@pytest.mark.parametrize("kwargs, message", [
    (dict(name="coulomb-mass", integrator="rk4"), "stick_slip = 'events': needs integrator = auto, cvode"),
    (dict(name="coulomb-mass", sample_time=0.01), "stick_slip = 'events': needs a continuous controller"),
    (dict(name="induction-motor"), "stick_slip = 'events': this scenario's friction has no stiction"),
])
def test_events_where_they_cannot_apply_are_value_errors(kwargs, message):
    name = kwargs.pop("name")
    with pytest.raises(ValueError, match=message):
        fc.run(name, t_end=1.0, stick_slip="events", **kwargs)


def test_cli_stick_slip_option(cli, tmp_path):
    code, _, err = cli("run", "coulomb-mass", "--stick-slip", "exact", "--out", tmp_path / "t.csv")
    assert code == 2 and "stick_slip = 'exact': must be one of band, events, band-events" in err
    assert list(tmp_path.iterdir()) == []
    code, _, err = cli("run", "induction-motor", "--stick-slip", "events", "--t-end", "1", "--out", tmp_path / "t.csv")
    assert code == 2 and "has no stiction" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
