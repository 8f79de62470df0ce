"""Actuator limits as events (options.saturation = "events", issue #13 item 2).

Conditional integration freezes an integral that would wind the command further into saturation.
When the free side's field pushes the state into saturation and the frozen side's field pushes it
back, the state slides along the limit: Filippov's solution, with the integral running at the
fraction of its rate that keeps u_unsat on the limit. "switch" (the law as written) makes CVODE chase
the switches; "events" locates the crossings and integrates that sliding motion.

Truths used here, none chosen by this project: the closed form of a PID on a double integrator
sliding along its limit; the convergence of the maglev run as the tolerance tightens; the sampled
controller (Euler, holding u for a sample), which converges at first order in the sample time to the
Filippov solution; and the unchanged trace of a loop that never reaches its limits.
"""

import json
import math

import numpy as np
import pytest

import frictionctl as fc

# ---- a closed form ---------------------------------------------------------------------------------
#
# x1'' = u, u = sat(u_unsat) with |u| <= 1, u_unsat = -(kp e + ki z + kd e'), z' = e, e = x1 (r = 0),
# kp = kd = 1, ki = 2, x1(0) = 10 (or -10: the mirror image at u_max). Saturated from the start with z
# frozen, x1 = 10 - t^2/2; u_unsat reaches -1 at t1 = sqrt(19) - 1, where the free field (z running)
# would take it back below -1: it slides, z = (1 - kp e - kd e')/ki keeps u_unsat = -1, and z' = a e
# with a = (kp t + kd)/(ki x1), which is 1/2 at t1 and reaches 1 at t2 = (sqrt(77) - 1)/2.
T1 = math.sqrt(19.0) - 1.0
T2 = (math.sqrt(77.0) - 1.0) / 2.0


def double_integrator(x10):
    plant = fc.ChainedPlant(lambda x, d: [0.0, 0.0], lambda x: [1.0, 1.0], n=2, x0=[x10, 0.0])
    return fc.Loop(plant=plant, controller=fc.Pid(kp=1.0, ki=2.0, kd=1.0, u_min=-1.0, u_max=1.0),
                   reference=fc.Constant(0.0))


# CVODE locates the roots with its own root finder, DOP853 on its dense output: the same truths hold.
INTEGRATORS = ("cvode", "dop853")


@pytest.mark.parametrize("integ", INTEGRATORS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_pid_slides_along_its_limit_as_the_closed_form(sign, integ):
    tr = fc.simulate(double_integrator(10.0 * sign), t_end=4.5, dt_out=1e-3, saturation="events",
                     rtol=1e-10, atol=1e-12, integrator=integ)
    assert tr.solver["integrator"] == integ
    side = "u_min" if sign > 0 else "u_max"
    log = tr.solver["saturation"]["log"]
    assert [m for _, m in log[:3]] == [f"at {side}", f"sliding on {side}", "free"]
    assert log[0][0] == 0.0
    assert abs(log[1][0] - T1) < 1e-8 and abs(log[2][0] - T2) < 1e-8
    limit = -sign
    before = tr.t < T2 - 1e-3
    assert np.all(tr.u[before] == limit)                               # at the limit throughout
    assert np.abs(tr.x1[before] - sign * (10.0 - tr.t[before] ** 2 / 2)).max() < 1e-8
    sliding = (tr.t > T1 + 1e-3) & (tr.t < T2 - 1e-3)
    # held on the limit by the integral, to the tolerance (DOP853's error in the invariant grows
    # with the time it slides: 2.1e-9 measured at the end, CVODE's stays below 1e-9)
    assert np.abs(tr.u_unsat[sliding] - limit).max() < (1e-9 if integ == "cvode" else 5e-9)
    saturated = tr.t < T1 - 1e-3
    assert np.all(sign * (tr.u_unsat[saturated] - limit) < -1e-4)      # beyond it before t1
    assert np.all(np.abs(tr.u[(tr.t > T2 + 1e-3) & (tr.t < 4.6)]) < 1.0)  # inside after t2, to the next limit


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_pid_starting_on_its_limit_slides_from_the_start(sign):
    # x1(0) = 1: u_unsat(0) = -kp x1 is exactly -1. The fraction a = (kp t + kd)/(ki x1) is 1/2 at
    # t = 0 and reaches 1 where t^2 + t - 1 = 0, t = (sqrt(5) - 1)/2.
    tr = fc.simulate(double_integrator(sign), t_end=1.0, dt_out=1e-3, saturation="events", rtol=1e-10, atol=1e-12)
    side = "u_min" if sign > 0 else "u_max"
    log = tr.solver["saturation"]["log"]
    assert [m for _, m in log[:2]] == [f"sliding on {side}", "free"]
    assert log[0][0] == 0.0 and abs(log[1][0] - (math.sqrt(5.0) - 1.0) / 2.0) < 1e-8
    sliding = tr.t < log[1][0] - 1e-3
    assert np.abs(tr.u_unsat[sliding] + sign).max() < 1e-9


def test_limits_of_a_law_without_integrals_stay_as_written():
    # Twisting (no integral to freeze): the limits only clamp, with or without events, and the input
    # never leaves them, also where u_unsat jumps across both.
    plant = fc.ChainedPlant(lambda x, d: [0.0, 0.0], lambda x: [1.0, 1.0], n=2, x0=[1.0, 0.0])
    loop = fc.Loop(plant=plant, controller=fc.Twisting(r1=2.0, r2=1.0, u_min=-0.5, u_max=0.5), reference=fc.Constant(0.0))
    a = fc.simulate(loop, t_end=4.0, saturation="events", rtol=1e-8, atol=1e-10)
    b = fc.simulate(loop, t_end=4.0, saturation="switch", rtol=1e-8, atol=1e-10)
    assert np.abs(a.u).max() <= 0.5
    assert a.solver["saturation"]["transitions"] == 0
    assert np.array_equal(a.x1, b.x1)


@pytest.mark.parametrize("integ", ["cvode", "dop853", "dopri5", "rodas4"])
def test_a_sliding_motion_is_decided_again_when_the_mass_sticks(integ):
    # PID on a Coulomb mass that starts on u_min, sliding, and sticks at t = 1/3 (|u| <= 1 < Fs):
    # the stuck mass changes the field the sliding rests on. The reference: the same loop by
    # explicit Euler steps (conditional integration as written, the mass held once it stops),
    # which converges at first order to the Filippov solution.
    plant = fc.CoulombMass(friction=fc.Coulomb(Fc=0.5, Fs=1.5), m=1.0, alpha=0.0, x10=0.8, x20=0.5)
    loop = fc.Loop(plant=plant, controller=fc.Pid(kp=1.0, ki=5.0, kd=1.0, u_min=-1.0, u_max=1.0),
                   reference=fc.Sines(amplitude=[0.3], omega=[1.0], phase=[math.pi / 2]))
    tr = fc.simulate(loop, t_end=7.0, dt_out=1e-3, saturation="events", stick_slip="events", rtol=1e-10, atol=1e-12,
                     integrator=integ)
    # stuck from t = 1/3 the state stands still, and a one-step method's steps grow to seconds: the
    # second sliding phase lies inside one of them (docs/integrators.md, DOP853's root finding)
    log = [(t, m) for t, m in tr.solver["saturation"]["log"] if t > 1.0]
    assert [m for _, m in log] == ["sliding on u_min", "at u_min"], tr.solver["saturation"]["log"]
    assert log[0][0] == pytest.approx(4.38, abs=5e-3) and log[1][0] == pytest.approx(5.50, abs=5e-3)
    x1, x2, z, h = 0.8, 0.5, 0.0, 2e-5
    ref = {}
    for k in range(int(round(7.0 / h)) + 1):
        t = k * h
        e, de = x1 - 0.3 * math.cos(t), x2 + 0.3 * math.sin(t)
        uu = -(e + 5.0 * z + de)
        if k % 50000 == 0:
            ref[round(t, 6)] = uu
        u = min(1.0, max(-1.0, uu))
        frozen = (uu < -1.0 and -5.0 * e < 0.0) or (uu > 1.0 and -5.0 * e > 0.0)
        z += 0.0 if frozen else h * e
        if x2 != 0.0:
            v = x2 + h * (u - 0.5 * math.copysign(1.0, x2))
            x1 += h * x2
            x2 = 0.0 if v * x2 <= 0.0 and abs(u) <= 1.5 else v
    for t, uu in ref.items():
        if t >= 1.0:
            i = int(np.argmin(np.abs(tr.t - t)))
            assert abs(tr.u_unsat[i] - uu) < 2e-3, (t, tr.u_unsat[i], uu)
    assert np.all(tr.u >= -1.0) and np.all(tr.x2[tr.t > 0.34] == 0.0)
    # the root functions are checked every dt_out (or max_step) along a step, no more often: with
    # rows 3.5 s apart CVODE and DOPRI5 step over the phase (DOP853's and RODAS's shorter steps
    # happen to land in it), and max_step resolves it under each (docs/integrators.md, DOP853's
    # root finding)
    kw = dict(t_end=7.0, dt_out=3.5, saturation="events", stick_slip="events", rtol=1e-10, atol=1e-12, integrator=integ)
    coarse = [m for t, m in fc.simulate(loop, **kw).solver["saturation"]["log"] if t > 1.0]
    bounded = [(t, m) for t, m in fc.simulate(loop, max_step=0.01, **kw).solver["saturation"]["log"] if t > 1.0]
    if integ in ("cvode", "dopri5"):
        assert coarse == []
    assert [m for _, m in bounded] == ["sliding on u_min", "at u_min"]
    assert bounded[0][0] == pytest.approx(4.38, abs=5e-3) and bounded[1][0] == pytest.approx(5.50, abs=5e-3)


def test_stick_slip_breakaway_sees_the_limited_input():
    # A step in the reference at t = 1 asks for u far above 1, but the mass (Fs = 1.5) stays stuck.
    plant = fc.CoulombMass(friction=fc.Coulomb(Fc=0.5, Fs=1.5), m=1.0, alpha=0.0, x10=0.0, x20=0.0)
    loop = fc.Loop(plant=plant, controller=fc.Pid(kp=1.0, ki=1.0, kd=1.0, u_min=-1.0, u_max=1.0),
                   reference=fc.Step(t=1.0, height=5.0))
    tr = fc.simulate(loop, t_end=3.0, saturation="events", stick_slip="events", rtol=1e-10, atol=1e-12)
    assert tr.solver["stick_slip"]["log"] == [[0.0, "stick"]]
    assert np.all(tr.x1 == 0.0)


def test_pid_sliding_motion_is_too_much_work_for_the_switching_law():
    # The law as written: CVODE resolves switch after switch at t1 until its step budget runs out.
    with pytest.raises(fc.SolverError, match=r"CV_TOO_MUCH_WORK") as err:
        fc.simulate(double_integrator(10.0), t_end=4.5, dt_out=1e-3, saturation="switch", rtol=1e-6, atol=1e-12,
                    integrator="cvode")
    t = float(str(err.value).split("at t=")[1].split(":")[0])
    assert abs(t - T1) < 1e-4
    # the message names the likely cause and the remedy, on its one line
    assert "\n" not in str(err.value)
    assert str(err.value).endswith("): if the anti-windup holds the state on the limit, saturation = events "
                                   "integrates that sliding motion")
    assert "the input is at its limit there (u = -1, u_unsat = -1" in str(err.value)


# ---- the maglev preset --------------------------------------------------------------------------------

@pytest.mark.parametrize("integ", INTEGRATORS)
def test_maglev_sliding_motion_holds_u_unsat_on_u_min(integ):
    # The numbers of the maglev's limits are docs/scenarios.md's, asserted in test_claims.py; here
    # the motion itself, at a tolerance where the trace has rows inside it.
    tr = fc.run("maglev", rtol=1e-10, atol=1e-12, t_end=102.0, dt_out=1e-3, integrator=integ)
    assert tr.options["saturation"] == "events"
    log = tr.solver["saturation"]["log"]
    i = [m for _, m in log].index("sliding on u_min")
    t_in, t_out = log[i][0], log[i + 1][0]
    assert log[i + 1][1] == "free"
    rows = (tr.t > t_in) & (tr.t < t_out)
    assert rows.sum() >= 25
    assert np.all(tr.u[rows] == -3.0) and np.abs(tr.u_unsat[rows] + 3.0).max() < 1e-8
    assert np.all(tr.u_unsat[(tr.t > t_out) & (tr.t < t_out + 0.01)] > -3.0)


# ---- what events leave alone, and what they refuse --------------------------------------------------

def test_events_leave_a_loop_that_never_saturates_unchanged():
    a = fc.run("induction-motor", t_end=20.0, saturation="switch")
    b = fc.run("induction-motor", t_end=20.0, saturation="events")
    assert b.solver["saturation"]["transitions"] == 0
    assert np.array_equal(a.x1, b.x1) and np.array_equal(a.u, b.u)
    assert a.solver["steps"] == b.solver["steps"]


@pytest.mark.parametrize("integ", INTEGRATORS)
def test_events_with_exact_stick_slip(integ):
    # The coulomb-mass reaches its +-10 limit during its catch-up after t = 50: both sets of roots at once.
    kw = dict(rtol=1e-9, atol=1e-11, integrator=integ)
    both = fc.run("coulomb-mass", stick_slip="events", saturation="events", **kw)
    alone = fc.run("coulomb-mass", stick_slip="events", **kw)
    assert both.solver["saturation"]["transitions"] >= 2
    assert both.solver["stick_slip"]["transitions"] == alone.solver["stick_slip"]["transitions"]
    assert np.abs(both.u).max() <= 10.0
    assert np.abs(both.x1 - alone.x1).max() < 1e-5


@pytest.mark.parametrize("kw, message", [
    (dict(integrator="rk4"), r"saturation = 'events': needs integrator = auto, cvode, dop853, dopri5 or rodas4 \(root finding\), got 'rk4'"),
    (dict(sample_time=1e-3), r"saturation = 'events': needs a continuous controller \(sample_time = 0\), got 0.001"),
])
def test_asked_events_that_cannot_apply_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        fc.run("coulomb-mass", saturation="events", **kw)


def test_the_presets_default_gives_way_and_says_so():
    tr = fc.run("maglev", integrator="rk4")
    assert tr.options["saturation"] == "switch"
    assert tr.options["saturation_note"] == ("the loop's saturation = events needs a continuous CVODE, DOP853, DOPRI5 or RODAS run "
                                             "(root finding); this rk4 run uses switch")
    # the trace's own loop replays what ran
    assert tr.loop.description["options"]["saturation"] == "switch"
    with pytest.raises(ValueError, match=r"saturation = 'clamp': must be one of switch, events"):
        fc.run("maglev", saturation="clamp")


def test_cli_saturation(cli, tmp_path):
    out = tmp_path / "m.csv"
    code, _, err = cli("run", "maglev", "--saturation", "events", "--rtol", "1e-10", "--atol", "1e-12", "-q",
                       "-o", out)
    assert code == 0, err
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["options"]["saturation"] == "events"
    assert "sliding on u_min" in [m for _, m in side["solver"]["saturation"]["log"]]
    bad = tmp_path / "bad.csv"
    code, _, err = cli("run", "maglev", "--saturation", "clamp", "-o", bad)
    assert code == 2 and not bad.exists()
    assert err.strip().splitlines() == ["frictionctl: error: saturation = 'clamp': must be one of switch, events"]
    # a preset's default that the run cannot use: the summary says what was used
    code, so, err = cli("run", "maglev", "--integrator", "rk4", "-o", bad)
    assert code == 0, err
    assert ("(the loop's saturation = events needs a continuous CVODE, DOP853, DOPRI5 or RODAS run (root finding); this rk4 run "
            "uses switch)") in so
