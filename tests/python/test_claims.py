"""Every number README.md and docs/scenarios.md state about the four scenarios, measured on the window
the sentence names.

Each test quotes its sentence as the document prints it (whitespace aside) and fails when the sentence is
edited without the test, or when the measurement no longer supports it. A bound ("within 0.005") is
asserted as a bound; a figure ("is 0.46 rad") within half a unit of its last digit.
"""

import re
from pathlib import Path

import numpy as np
import pytest

import frictionctl as fc

ROOT = Path(__file__).resolve().parents[2]


def text_of(name):
    return re.sub(r"\s+", " ", (ROOT / name).read_text())


def says(name, sentence):
    """The document prints this sentence (line breaks may fall anywhere)."""
    sentence = re.sub(r"\s+", " ", sentence.strip())
    assert sentence in text_of(name), f"{name} no longer says: {sentence}"


def max_e(tr, t0, t1):
    return tr.metrics_over(t0, t1)["max_abs_error"]


def figure(value, printed):
    """value rounds to the printed figure: within half a unit of its last digit."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(value - float(printed)) <= 0.5 * 10.0**-decimals + 1e-12


def settled_after(tr, tol):
    """First time from which |e| stays below tol to the end."""
    bad = np.nonzero(np.abs(tr.e) >= tol)[0]
    return tr.t[bad[-1] + 1] if len(bad) else tr.t[0]


@pytest.fixture(scope="module")
def runs():
    r = {name: fc.run(name) for name in fc.scenarios()}
    r["coulomb-mass events"] = fc.run("coulomb-mass", stick_slip="events")
    r["pendulum bumpless"] = fc.run("pendulum", **{"schedule.1.bumpless": True})
    r["pendulum lambda 2,2"] = fc.run("pendulum", **{"controller.lambda": [2.0, 2.0]})
    r["pendulum every step"] = fc.run("pendulum", t_end=15.0, dt_out=1e-4)  # a row per RK4 step (dt = 1e-4)
    r["induction-motor chapter gains"] = fc.run(
        "induction-motor", controller={"delta1": [25, 10, 100], "delta2": [2.3, 1, 10]})
    r["maglev sundials"] = fc.run("maglev", kernels="sundials")
    return r


# ---- coulomb-mass --------------------------------------------------------------------------------------

def test_coulomb_mass_readme(runs):
    says("README.md", "IHOSMC takes over at t = 50. After a catch-up of about 5 s (max |e| 0.22 on [50, 55]) it "
                      "follows 0.3 sin(0.5 t) to within 0.005 on [55, 100], the 20 % stronger disturbance from "
                      "t = 75 included, with |u| <= 10.")
    tr = runs["coulomb-mass"]
    assert tr.solver["switch_time"] == 50.0
    assert 4.0 < settled_after(tr, 0.005) - 50.0 <= 5.0
    assert figure(max_e(tr, 50, 55), "0.22")
    assert max_e(tr, 55, 100) < 0.005
    assert tr.params["disturbance"]["t_step"] == 75.0 and tr.params["disturbance"]["step_fraction"] == 0.2
    assert np.abs(tr.u).max() <= 10.0


def test_coulomb_mass_docs(runs):
    says("docs/scenarios.md", "max |e| < 0.005 on [55, 75] and on [75, 100] (tracking, and the 20 % disturbance "
                              "increase rejected); |u| <= 10 throughout; the hand-over happens at exactly t = 50.")
    says("docs/scenarios.md", "The first seconds after it are a catch-up: max |e| is 0.22 on [50, 55], which is why "
                              "the sidecar's metrics (window [50, 100], from the hand-over) report that same 0.22")
    tr = runs["coulomb-mass"]
    assert max_e(tr, 55, 75) < 0.005 and max_e(tr, 75, 100) < 0.005
    assert tr.metrics["window"] == [50.0, 100.0]
    assert figure(tr.metrics["max_abs_error"], "0.22") and tr.metrics["max_abs_error"] == max_e(tr, 50, 55)


def test_coulomb_mass_events_docs(runs):
    says("docs/scenarios.md", "The chapter's run with events needs about 12 % fewer steps than with the band and "
                              "keeps its metrics (window [50, 100]) within 1 %.")
    band, ev = runs["coulomb-mass"], runs["coulomb-mass events"]
    assert figure(100 * (1 - ev.solver["steps"] / band.solver["steps"]), "12")
    assert ev.metrics["window"] == band.metrics["window"] == [50.0, 100.0]
    for key, value in band.metrics.items():
        if key != "window" and value:
            assert abs(ev.metrics[key] - value) < 0.01 * abs(value), key


# ---- pendulum ------------------------------------------------------------------------------------------

def test_pendulum_readme(runs):
    says("README.md", "twisting control tracks sin(t) until t = 15 with an input that jumps between -45, -15, 15 "
                      "and 45 and changes sign every 4 integration steps on average")
    says("README.md", "tracks within 0.02 rad on [15, 30] with a smooth input (its chattering index on [20, 30] "
                      "is more than 5000 times smaller than twisting's on [5, 15]).")
    fine = runs["pendulum every step"]
    assert fine.options["dt"] == fine.options["dt_out"] == 1e-4
    twisting = fine.t < 15.0
    u = fine.u[twisting]
    assert set(np.unique(u)) == {-45.0, -15.0, 15.0, 45.0}
    sign_changes = np.count_nonzero(np.sign(u[1:]) != np.sign(u[:-1]))
    assert figure(len(u) / sign_changes, "4")
    tr = runs["pendulum"]
    assert tr.solver["switch_time"] == 15.0
    assert max_e(tr, 15, 30) < 0.02
    assert tr.metrics_over(5, 15)["chattering"] > 5000 * tr.metrics_over(20, 30)["chattering"]


def test_pendulum_docs(runs):
    says("docs/scenarios.md", "matching the cascade to twisting's momentary input (`schedule.1.bumpless = true`) "
                              "injects a 0.71 rad transient (max |e| on [15, 20]; twisting's input at t = 15 is one of +-15, +-45, so "
                              "this figure jumps with rounding), while the cascade's observers, "
                              "which track the plant from t = 0, let it take over within 0.017 rad on [15, 20]")
    says("docs/scenarios.md", "(with [2, 2] the max error on [15, 30] is 2.5 times larger)")
    says("docs/scenarios.md", "the twisting controller tracks more precisely (max |e| below 1e-6 on [5, 15]) at the "
                              "price of u jumping between -45, -15, 15 and 45 and changing sign every 4 steps on "
                              "average on [0, 15]; IHOSMC's error (below 0.02 rad on [15, 30])")
    says("docs/scenarios.md", "Asserted: on equal 10 s windows after the transients ([5, 15] twisting, [20, 30] "
                              "IHOSMC) both keep |e| below 5 % of the amplitude, and the IHOSMC's chattering index "
                              "(total variation of u per second) is below 1 % of the twisting controller's.")
    tr = runs["pendulum"]
    assert figure(max_e(runs["pendulum bumpless"], 15, 20), "0.71")
    assert max_e(tr, 15, 20) < 0.017
    assert figure(max_e(runs["pendulum lambda 2,2"], 15, 30) / max_e(tr, 15, 30), "2.5")
    assert max_e(tr, 5, 15) < 1e-6 and max_e(tr, 15, 30) < 0.02
    assert max_e(tr, 5, 15) < 0.05 and max_e(tr, 20, 30) < 0.05
    assert tr.metrics_over(20, 30)["chattering"] < 0.01 * tr.metrics_over(5, 15)["chattering"]


def test_pendulum_cvode_limit_docs():
    says("docs/scenarios.md", "the run stops with CV_TOO_MUCH_WORK within the first few seconds (at t = 1.54 with "
                              "the default settings; exit code 1, nothing written).")
    with pytest.raises(fc.SolverError, match="CV_TOO_MUCH_WORK") as err:
        fc.run("pendulum", integrator="cvode")
    t_fail = float(re.search(r"at t=([0-9.]+)", str(err.value)).group(1))
    assert figure(t_fail, "1.54")


# ---- induction-motor -----------------------------------------------------------------------------------

def test_induction_motor_readme(runs):
    says("README.md", "the three-loop cascade makes the rotor angle follow eq. (24) within 0.045 rad (0.8 % of the "
                      "amplitude) on [0, 100] against a 0.8 N m load")
    tr = runs["induction-motor"]
    assert tr.params["disturbance"] == {"type": "constant", "value": 0.8}
    assert max_e(tr, 0, 100) < 0.045 and max_e(tr, 0, 100) < 0.008 * 5.6


def test_induction_motor_docs(runs):
    says("docs/scenarios.md", "with the chapter's delta1 = [25, 10] and delta2 = [2.3, 1] reused for angle and speed "
                              "(and 100 and 10 for the current), max |e| on [0, 100] is 0.46 rad (RMS 0.16 rad); "
                              "with the inner loops 4 and 5 times faster it is below 0.045 rad (0.8 % of the "
                              "amplitude) on [0, 100].")
    says("docs/scenarios.md", "in the induction-motor scenario the current stays below 5 A and the voltage below "
                              "17 V on [0, 100].")
    slow = runs["induction-motor chapter gains"].metrics_over(0, 100)
    assert figure(slow["max_abs_error"], "0.46") and figure(slow["rms_error"], "0.16")
    tr = runs["induction-motor"]
    assert tr.params["controller"]["delta1"] == [25.0, 100.0, 500.0]  # 4 and 5 times the chapter's 25
    assert max_e(tr, 0, 100) < 0.045 and max_e(tr, 0, 100) < 0.008 * 5.6
    assert np.abs(tr.x3).max() < 5.0 and np.abs(tr.u).max() < 17.0


def test_induction_motor_rk4_step_docs():
    says("docs/scenarios.md", "(explicit RK4, driven open loop at 6 V for 1 s, overflows with steps of 4e-5 s and "
                              "longer and needs 1e-5 s to agree with CVODE to 1e-6)")
    says("docs/integrators.md", "driven open loop at 6 V for 1 s, steps of 4e-5 s and longer make the state "
                                "overflow, and it takes 1e-5 s to agree with CVODE to 1e-6")
    t = np.linspace(0.0, 1.0, 11)
    ref = fc.integrate(fc.InductionMotor(), None, t, u=6.0, rtol=1e-10, atol=1e-12).y
    for h in (1e-3, 1e-4, 4e-5):
        with pytest.raises(fc.IntegrationError, match="RK4 state became non-finite"):
            fc.integrate(fc.InductionMotor(), None, t, u=6.0, method="rk4", max_step=h)
    fine = fc.integrate(fc.InductionMotor(), None, t, u=6.0, method="rk4", max_step=1e-5).y
    assert np.abs(fine - ref).max() < 1e-6


# ---- maglev --------------------------------------------------------------------------------------------

def saturated(tr):
    return np.abs(tr.u) >= tr.params["controller"]["u_max"] - 1e-12


def test_maglev_readme(runs):
    says("README.md", "the controller saturates only within [100, 101] while it catches the motion, and holds the "
                      "gap at 0 to within 5e-4 on [130, 200].")
    tr = runs["maglev"]
    sat_t = tr.t[saturated(tr)]
    assert len(sat_t) > 0 and sat_t.min() >= 100.0 and sat_t.max() <= 101.0
    assert np.abs(tr.x1[tr.t >= 130]).max() < 5e-4


def test_maglev_docs(runs):
    says("docs/scenarios.md", "Asserted: peak-to-peak x1 > 0.2 on [50, 100] (uncontrolled oscillation); |x1| on "
                              "[150, 200] below 1 % of that, and below 5e-4 on [130, 200]; u at its limit somewhere "
                              "in [100, 101] and nowhere after t = 101")
    says("docs/scenarios.md", "holding the gap at 0 takes u close to -F0 = -2 (its mean on [150, 200] is within 0.05 "
                              "of it)")
    tr = runs["maglev"]
    before = tr.x1[(tr.t >= 50) & (tr.t <= 100)]
    assert np.ptp(before) > 0.2
    assert np.abs(tr.x1[tr.t >= 150]).max() < 0.01 * np.ptp(before)
    assert np.abs(tr.x1[tr.t >= 130]).max() < 5e-4
    sat = saturated(tr)
    assert np.any(sat[(tr.t >= 100) & (tr.t <= 101)]) and not np.any(sat[tr.t > 101])
    assert tr.params["plant"]["F0"] == 2.0
    assert abs(tr.u[tr.t >= 150].mean() + 2.0) < 0.05


def test_maglev_limits_docs(runs):
    says("docs/scenarios.md", "from t = 100.903 to 100.931 the state slides along u = u_min")
    says("docs/scenarios.md", "CVODE locates the seven transitions (at u_min, free, at u_max, free, at u_min, sliding "
                              "on u_min, free; the sidecar's `solver.saturation.log`)")
    says("docs/scenarios.md", "against a run at rtol 1e-11, x1 deviates by less than 1e-5 at the default rtol 1e-6, "
                              "1e-7 at 1e-8 and 5e-9 at 1e-10 (x1 peaks at 2.07), and changing nothing but the "
                              "rounding (`--kernels sundials`) moves x1 by less than 1e-5 on [100, 110] and 1e-6 on "
                              "[150, 200]. The sampled controller converges to the same solution, at first order in "
                              "its sample time (Ts = 1e-4: 8.5e-5 on [100, 102]; Ts = 1e-5: 8.6e-6). With "
                              "`--saturation switch` (the law as written, what this preset ran before) the trace at "
                              "rtol 1e-6 is more than 50 times farther from the converged one, and rtol 1e-8 or "
                              "tighter stops with CV_TOO_MUCH_WORK at t = 100.9, inside the sliding motion.")
    a, b = runs["maglev"], runs["maglev sundials"]
    assert a.options["saturation"] == "events"
    log = a.solver["saturation"]["log"]
    assert [m for _, m in log] == ["at u_min", "free", "at u_max", "free", "at u_min", "sliding on u_min", "free"]
    assert figure(log[5][0], "100.903") and figure(log[6][0], "100.931")
    tight = fc.run("maglev", rtol=1e-11, atol=1e-13)
    assert figure(np.abs(tight.x1).max(), "2.07")

    def moved(x, y, t0=0.0, t1=200.0):
        w = (x.t >= t0) & (x.t <= t1)
        return np.abs(x.x1[w] - y.x1[w]).max()

    assert moved(a, tight) < 1e-5  # measured 6.5e-6, 7.3e-8, 2.2e-9
    for rtol, bound in ((1e-8, 1e-7), (1e-10, 5e-9)):
        assert moved(fc.run("maglev", rtol=rtol, atol=rtol * 1e-2), tight) < bound
    assert moved(a, b, 100, 110) < 1e-5 and moved(a, b, 150, 200) < 1e-6  # 7.2e-6 and 1.7e-7
    # the sampled controller (RK4 with dt = Ts, which adds nothing visible at these sample times)
    ref = fc.run("maglev", rtol=1e-11, atol=1e-13, t_end=102.0, dt_out=1e-3)
    dev = {}
    for ts in (1e-4, 1e-5):
        tr = fc.run("maglev", sample_time=ts, integrator="rk4", dt=ts, t_end=102.0, dt_out=1e-3)
        dev[ts] = moved(tr, ref, 100, 102)
    assert figure(dev[1e-4] * 1e5, "8.5") and figure(dev[1e-5] * 1e6, "8.6")
    sw = fc.run("maglev", saturation="switch")
    assert moved(sw, tight) > 50 * moved(a, tight)  # 6.3e-4
    for rtol in (1e-8, 1e-11):
        with pytest.raises(fc.SolverError, match="CV_TOO_MUCH_WORK") as err:
            fc.run("maglev", rtol=rtol, saturation="switch")
        assert figure(float(re.search(r"at t=([0-9.]+)", str(err.value)).group(1)), "100.9")
    for key in ("iae", "ise", "itae", "rms_error", "max_abs_error"):
        assert abs(a.metrics[key] - b.metrics[key]) < 1e-4 * a.metrics[key], key