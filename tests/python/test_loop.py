"""Loops as data: every plant x friction model x controller runs compiled, checked against physics.

Truths used here, none of them chosen by this project: Newton's law as an energy balance (the
work of the friction force column equals the loss of mechanical energy), the steady sliding force
of each model's closed form, the closed forms of the signal terms, and the chapter's presets run as
hand-written descriptions of the same loop.
"""

import json
import math

import numpy as np
import pytest

import frictionctl as fc

FRICTION = ["coulomb", "dahl", "stribeck", "lugre", "stick-slip"]
CONTROLLERS = {
    2: {"ihosmc": {"type": "ihosmc", "delta1": [25, 10], "delta2": [2.3, 1], "lambda": [0.5, 0.5],
                   "u_min": -10, "u_max": 10},
        "twisting": {"type": "twisting", "r1": 6, "r2": 3, "u_min": -10, "u_max": 10},
        "super-twisting": {"type": "super-twisting", "c": 2, "k1": 3, "k2": 2, "u_min": -10, "u_max": 10},
        "pid": {"type": "pid", "kp": 20, "ki": 5, "kd": 8, "u_min": -10, "u_max": 10},
        "none": {"type": "none"}},
}
CONTROLLERS[3] = dict(CONTROLLERS[2])
CONTROLLERS[3]["ihosmc"] = {"type": "ihosmc", "delta1": [25, 100, 500], "delta2": [2.3, 10, 50],
                            "lambda": [5, 20, 50], "g": [1, 100, 50], "u_min": -100, "u_max": 100}

PLANTS = [("coulomb-mass", m) for m in FRICTION] + [("induction-motor", m) for m in FRICTION] + \
         [("pendulum", None), ("maglev", None)]


def loop(plant, model, ctrl, **extra):
    chain = 3 if plant == "induction-motor" else 2
    d = {"plant": {"type": plant}, "controller": CONTROLLERS[chain][ctrl],
         "reference": {"type": "sines", "amplitude": [0.3], "omega": [0.5], "phase": [0]}}
    if model:
        # Coulomb's default band is dv = 0 (rest only at v == 0 exactly): a variable-step solver
        # then grinds where the body sticks, so the loops here use the band of the coulomb-mass preset.
        d["friction"] = {"model": model, "dv": 1e-4} if model == "coulomb" else {"model": model}
    d.update(extra)
    return fc.Loop.from_description(d)


@pytest.mark.parametrize("ctrl", ["ihosmc", "twisting", "super-twisting", "pid", "none"])
@pytest.mark.parametrize("plant, model", PLANTS)
def test_every_combination_runs_sampled_and_continuous(plant, model, ctrl):
    lp = loop(plant, model, ctrl)
    limit = 100 if (plant == "induction-motor" and ctrl == "ihosmc") else 10
    # Sampled at 1 kHz: any controller, however discontinuous. The static laws with a bare sign(v)
    # (stribeck, stick-slip) make v chatter through 0 when the body should stick, which a
    # variable-step solver cannot resolve: those plants run under RK4 (docs/scenarios.md).
    sign_law = model in ("stribeck", "stick-slip")
    steps = dict(integrator="rk4", dt=1e-5 if plant == "induction-motor" else 1e-4) if sign_law else \
        dict(integrator="cvode")
    tr = fc.simulate(lp, t_end=2.0, sample_time=1e-3, dt_out=0.01, **steps)
    assert len(tr) == 201
    for c in tr.names:
        assert np.all(np.isfinite(tr[c])), c
    assert np.all(np.abs(tr.u) <= limit + 1e-12)
    assert tr.description["friction"]["model"] == model if model else "friction" not in tr.description
    # Continuous, for the laws CVODE can integrate (the sign laws chatter without a sample clock).
    if ctrl in ("ihosmc", "pid", "none") and not sign_law:
        tc = fc.simulate(lp, t_end=2.0, dt_out=0.01)
        assert np.all(np.isfinite(tc.x1)) and tc.solver["mode"] == "continuous"


@pytest.mark.parametrize("model", FRICTION)
def test_ihosmc_tracks_on_the_mass_with_every_friction_model(model):
    # The chapter's gains for (18) on the same mass under each friction law: once the transient is
    # over the error stays small, whatever the model (the observer estimates the friction).
    # Measured: 0.0064 (dahl) to 0.0071 (stick-slip) on [20, 40].
    sign_law = model in ("stribeck", "stick-slip")
    steps = dict(integrator="rk4", dt=1e-4) if sign_law else dict(integrator="cvode")
    tr = fc.simulate(loop("coulomb-mass", model, "ihosmc"), t_end=40.0, dt_out=0.01,
                     sample_time=1e-3 if model == "lugre" else 0.0, **steps)
    assert tr.metrics_over(20, 40)["max_abs_error"] < 0.01


@pytest.mark.parametrize("model", FRICTION)
def test_ihosmc_tracks_on_the_motor_with_every_friction_model(model):
    # The motor preset's three-loop gains on 0.3 sin(0.5 t); measured 0.0125 (dahl) to 0.0146 (coulomb).
    sign_law = model in ("stribeck", "stick-slip")
    steps = dict(integrator="rk4", dt=1e-5) if sign_law else dict(integrator="cvode")
    tr = fc.simulate(loop("induction-motor", model, "ihosmc"), t_end=20.0, sample_time=1e-4, **steps)
    assert tr.metrics_over(5, 20)["max_abs_error"] < 0.02


# Passive models: with no input, friction only takes energy out of the mass on a spring.
@pytest.mark.parametrize("model", FRICTION)
def test_energy_balance_of_the_unforced_mass(model):
    # m v' = -F - alpha x (no input, no disturbance): d/dt (m v^2/2 + alpha x^2/2) = -F v. The
    # trace's F column integrated against v must account for the energy lost, whatever the model.
    fr = {"model": model, "dv": 1e-4} if model == "coulomb" else {"model": model}
    lp = fc.Loop(plant=fc.CoulombMass(m=1.0, alpha=1.0, x10=2.0), friction=fr, controller=None)
    sign_law = model in ("stribeck", "stick-slip")
    steps = dict(integrator="rk4", dt=1e-5) if sign_law else dict(integrator="cvode", rtol=1e-10, atol=1e-12)
    tr = fc.simulate(lp, t_end=6.0, dt_out=1e-4, **steps)
    E = 0.5 * tr.x2 ** 2 + 0.5 * tr.x1 ** 2
    work = np.concatenate([[0.0], np.cumsum(0.5 * (tr.F[1:] * tr.x2[1:] + tr.F[:-1] * tr.x2[:-1]) * np.diff(tr.t))])
    assert np.max(np.abs(E + work - E[0])) < 2e-3 * E[0]
    if model != "stick-slip":  # eq. (6)'s position term can feed energy in; the others dissipate
        assert E[-1] < 0.9 * E[0]


@pytest.mark.parametrize("model, cls", [("stribeck", fc.Stribeck), ("lugre", fc.LuGre)])
def test_steady_sliding_force_is_the_models_steady_curve(model, cls):
    # A free mass (no spring) pushed by a constant force d settles where the friction balances it:
    # F = d at the velocity v* with steady_force(v*) = d.
    fr = cls(sigma2=0.4) if model == "lugre" else cls(Fv=0.4)
    lp = fc.Loop(plant=fc.CoulombMass(alpha=0.0), friction=fr, controller=None, disturbance=2.0)
    tr = fc.simulate(lp, t_end=60.0, dt_out=0.1, rtol=1e-9, atol=1e-12)
    v = tr.x2[-1]
    assert abs(tr.F[-1] - 2.0) < 1e-6
    assert float(fr.steady_force(np.array([v]))[0]) == pytest.approx(2.0, abs=1e-6)
    assert v == pytest.approx((2.0 - 1.0) / 0.4, rel=1e-3)  # Fc = 1, the Stribeck hump long gone


# ---- presets are data ------------------------------------------------------------------------------

def handwritten_coulomb_mass():
    return fc.Loop(
        name="coulomb-mass",
        plant=fc.CoulombMass(m=1.0, alpha=1.0),
        friction=fc.Coulomb(Fc=0.3, Fs=0.45, Fv=0.0, dv=1e-4),
        controller=fc.Schedule((0, None), (50, fc.Cascade(delta1=[25, 10], delta2=[2.3, 1], **{"lambda": [0.5, 0.5]},
                                                           g=[1, 1], u_min=-10, u_max=10))),
        reference=fc.Sines(0.3, 0.5),
        disturbance=fc.Sines(1.0, 1.25, t_step=75.0, step_fraction=0.2),
        options={"t_end": 100.0, "integrator": "cvode", "rtol": 1e-6, "atol": 1e-8, "dt": 1e-3, "dt_out": 0.01,
                 "sample_time": 0.0, "max_step": 0.01, "max_steps": 100000, "window": (50.0, None)})


def test_a_preset_is_a_description_and_runs_bit_identical_to_it_written_by_hand():
    hand = handwritten_coulomb_mass()
    preset = fc.Loop.preset("coulomb-mass")
    a = fc.simulate(hand)
    b = fc.run("coulomb-mass")
    for c in b.names:
        assert np.array_equal(a[c], b[c]), c
    assert a.metrics == b.metrics
    assert hand.description["plant"] == preset.description["plant"]
    assert hand.description["friction"] == preset.description["friction"]


@pytest.mark.parametrize("name", ["coulomb-mass", "pendulum", "induction-motor", "maglev"])
def test_new_prints_a_description_that_runs_as_the_preset(cli, tmp_path, name):
    code, out, err = cli("new", name)
    assert code == 0, err
    path = tmp_path / "my.json"
    path.write_text(out)
    args = ["--t-end", "3"]
    assert cli("run", name, *args, "-q", "-o", tmp_path / "a.csv")[0] == 0
    assert cli("run", path, *args, "-q", "-o", tmp_path / "b.csv")[0] == 0
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    assert json.loads(out) == fc.Loop.preset(name).description


def test_set_friction_model_on_the_cli_and_in_python_give_the_same_run(cli, tmp_path):
    out = tmp_path / "cm.csv"
    code, _, err = cli("run", "coulomb-mass", "--set", "friction.model=lugre", "--set", "friction.sigma0=2e4",
                       "--t-end", "60", "-q", "-o", out)
    assert code == 0, err
    side = json.loads((tmp_path / "cm.json").read_text())
    assert side["parameters"]["friction"]["model"] == "lugre" and side["parameters"]["friction"]["sigma0"] == 2e4
    assert side["parameters"]["friction"]["Fs"] == 1.5  # LuGre's defaults, not the Coulomb preset's levels
    py = fc.run("coulomb-mass", t_end=60, friction={"model": "lugre", "sigma0": 2e4})
    csv = fc.read_trace(out)
    assert np.array_equal(csv.x1, py.x1)
    # and the sidecar reproduces the loop
    code, _, err = cli("run", tmp_path / "cm.json", "-q", "-o", tmp_path / "again.csv")
    assert code == 0, err
    assert (tmp_path / "again.csv").read_text() == out.read_text()


def test_loop_set_resets_a_section_on_a_new_type_and_checks_the_whole():
    lp = fc.Loop.preset("coulomb-mass").set("friction.model", "dahl")
    assert lp.description["friction"] == {"model": "dahl", **fc.Dahl().params}
    with pytest.raises(ValueError, match=r"controller.delta1\[1\] = 30: must be > delta2 35"):
        lp.update({"controller.delta1": [40, 30], "controller.delta2": [20, 35]})
    lp.update({"controller.delta1": [40, 30], "controller.delta2": [20, 25]})  # invalid midway, valid at the end
    assert lp.description["controller"]["delta2"] == [20, 25]


# ---- the hand-over happens between steps ------------------------------------------------------------

def test_an_rk4_step_that_ends_at_a_hand_over_uses_the_outgoing_law():
    # One RK4 step per output interval, the step [0.5, 1.0] ending exactly at the hand-over: its last
    # stage is evaluated at t = 1.0, where the time-based rule of the old Switcher picked the incoming
    # law. The state at t = 1 must be the same whether the hand-over is at 1.0 or later.
    kw = dict(t_end=2.0, integrator="rk4", dt=0.5, dt_out=0.5)
    at = fc.run("pendulum", **{"schedule.1.t": 1.0}, **kw)
    later = fc.run("pendulum", **{"schedule.1.t": 1.5}, **kw)
    upto = at.t <= 1.0
    assert np.array_equal(at.x1[upto], later.x1[upto]) and np.array_equal(at.x2[upto], later.x2[upto])
    assert not np.array_equal(at.x2, later.x2)  # and the hand-over does change what follows
    assert at.active.tolist() == [0, 0, 1, 1, 1] and at.solver["switches"] == [{"t": 1.0, "stage": 1, "bumpless": False}]


def test_a_schedule_of_three_stages_warms_every_later_cascade():
    lp = fc.Loop(plant=fc.CoulombMass(), friction=fc.Coulomb(Fc=0.3, Fs=0.45, dv=1e-4),
                 controller=fc.Schedule((0, None), (10, fc.Pid(kp=10, ki=2, kd=5, u_min=-10, u_max=10)),
                                        (20, fc.Cascade(delta1=[25, 10], delta2=[2.3, 1], u_min=-10, u_max=10))),
                 reference=fc.Sines(0.3, 0.5), disturbance=fc.Sines(1.0, 1.25))
    assert [s["controller"] for s in lp.description["schedule"]] == ["none", "pid", "controller"]
    tr = fc.simulate(lp, t_end=40.0)
    assert sorted(set(tr.active.tolist())) == [0, 1, 2]
    assert [s["t"] for s in tr.solver["switches"]] == [10.0, 20.0]
    assert tr.metrics_over(30, 40)["max_abs_error"] < 0.01
    # The cascade's velocity-loop observer estimated the friction and load while the others drove:
    # at its first row in control its estimate is already far from its start value 0.
    i = np.searchsorted(tr.t, 20.0)
    assert tr.active[i] == 2 and abs(tr.eta2[i]) > 0.1


# ---- signals ----------------------------------------------------------------------------------------

def test_signal_terms_match_their_closed_forms():
    t = np.linspace(0.0, 20.0, 2001)
    s = fc.Sines([0.5, 0.5], [2.0, 5.0], [0.0, np.pi / 2]) + fc.Step(t=3.0, height=0.2) + \
        fc.Ramp(t0=5.0, t1=7.0, height=1.0) + fc.Chirp(amplitude=0.1, omega0=1.0, omega1=3.0, t0=10.0, t1=15.0) + 0.25
    ramp = np.clip((t - 5.0) / 2.0, 0.0, 1.0)
    tau = t - 10.0
    chirp = np.where((t >= 10) & (t <= 15), 0.1 * np.sin(1.0 * tau + 0.5 * (2.0 / 5.0) * tau ** 2), 0.0)
    expected = 0.5 * np.sin(2 * t) + 0.5 * np.cos(5 * t) + 0.2 * (t >= 3.0) + ramp + chirp + 0.25
    np.testing.assert_allclose(s(t), expected, atol=1e-14)
    # derivatives against central differences away from the kinks
    h = 1e-6
    tt = np.array([1.0, 4.0, 6.0, 12.5, 18.0])
    np.testing.assert_allclose(s.derivative(tt), (s(tt + h) - s(tt - h)) / (2 * h), atol=1e-6)
    table = fc.Table([0.0, 1.0, 3.0], [0.0, 2.0, 1.0])
    np.testing.assert_allclose(table([-1.0, 0.5, 2.0, 5.0]), [0.0, 1.0, 1.5, 1.0])


def test_a_step_reference_is_a_stop_for_the_solver_and_is_followed():
    lp = fc.Loop(plant=fc.CoulombMass(friction=fc.LuGre()),
                 controller=fc.Cascade(delta1=[25, 10], delta2=[2.3, 1], **{"lambda": [0.5, 0.5]}, u_min=-10,
                                       u_max=10),
                 reference=fc.Sines(0.3, 0.5) + fc.Step(t=60, height=0.2))
    tr = fc.simulate(lp, t_end=100.0, sample_time=1e-3)
    i = np.searchsorted(tr.t, 60.0)
    assert tr.r[i] - tr.r[i - 1] == pytest.approx(0.2, abs=1e-2)
    assert tr.metrics_over(65, 100)["max_abs_error"] < 0.01


def test_a_table_reference_from_a_csv(tmp_path):
    p = tmp_path / "profile.csv"
    p.write_text("t,pos\n0,0\n10,0.5\n20,0.5\n30,0\n")
    tab = fc.Table.from_csv(p)
    lp = fc.Loop(plant=fc.CoulombMass(), friction=fc.Coulomb(Fc=0.3, Fs=0.45, dv=1e-4),
                 controller={"type": "ihosmc", "delta1": [25, 10], "delta2": [2.3, 1], "lambda": [0.5, 0.5],
                             "u_min": -10, "u_max": 10},
                 reference=tab)
    tr = fc.simulate(lp, t_end=30.0)
    assert tr.description["reference"]["t"] == [0.0, 10.0, 20.0, 30.0]
    assert tr.metrics_over(12, 20)["max_abs_error"] < 0.01
    # the CLI reads a table from a file named in the description
    d = lp.description
    d["reference"] = {"type": "table", "file": str(p)}
    assert fc.Loop.from_description(d).description["reference"]["y"] == [0.0, 0.5, 0.5, 0.0]


# ---- bad descriptions: one line naming the field ------------------------------------------------------

BAD = [
    ({"friction": {"model": "lugree"}}, r"friction.model = 'lugree': unknown \(did you mean 'lugre'\?\)"),
    ({"controller": {"type": "twistin"}}, r"controller.type = 'twistin': unknown \(did you mean 'twisting'\?\)"),
    ({"controller": {"type": "ihosmc", "delta1": [25, 10, 5]}},
     r"controller.delta1: expected an array of 2 numbers.*chain of 2 states"),
    ({"schedule": [{"t": 0, "controller": "none"}, {"t": 50, "controller": "controller"},
                   {"t": 40, "controller": "none"}]},
     r"schedule.2.t = 40: must be > schedule.1.t = 50 \(stages in order of time\)"),
    ({"schedule": [{"t": 5, "controller": "controller"}]}, r"schedule.0.t = 5: the first stage must start at 0"),
    ({"schedule": [{"t": 0, "controller": "ctrl"}]}, r"schedule.0.controller = 'ctrl': no such controller section"),
    ({"reference": {"type": "table", "t": [0, 2, 1], "y": [0, 1, 2]}},
     r"reference.t\[2\] = 1: must be > the previous entry 2"),
    ({"reference": {"type": "sines", "amplitude": [1, 2], "omega": [1]}},
     r"reference.omega = 1: must have as many entries as amplitude: 2"),
    ({"extra": {"type": "pid"}}, r"extra: controller section not used by the schedule"),
    ({"plant": {"type": "pendulum"}, "friction": {"model": "lugre"}},
     r"friction: plant 'pendulum' has its friction in its own equations"),
]


@pytest.mark.parametrize("change, message", BAD)
def test_bad_descriptions_are_refused_naming_the_field(change, message):
    d = fc.Loop.preset("coulomb-mass").description
    if "plant" in change:
        d = {"plant": change["plant"], "controller": {"type": "none"}}
    d.update({k: v for k, v in change.items() if k != "plant"})
    with pytest.raises(ValueError, match=message):
        fc.Loop.from_description(d)


def test_bad_descriptions_on_the_cli_are_one_line_with_exit_2(cli, tmp_path):
    d = fc.Loop.preset("maglev").description
    d["schedule"][1]["t"] = -1
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    code, _, err = cli("run", path, "-o", tmp_path / "out.csv")
    assert code == 2 and "schedule.1.t = -1: must be >= 0" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]
    code, _, err = cli("run", "pendulum", "--set", "friction.model=lugre")
    assert code == 2 and "has its friction in its own equations" in err


def test_python_parts_that_cannot_run_compiled_are_refused_not_ignored():
    class MyLuGre(fc.LuGre):
        def force(self, *args):  # would be silently ignored by compiled code
            return 0.0

    with pytest.raises(TypeError, match=r"MyLuGre overrides LuGre.force"):
        fc.CoulombMass(friction=MyLuGre())
    with pytest.raises(TypeError, match=r"MyLuGre overrides LuGre.force"):
        fc.Loop(plant=fc.CoulombMass(), friction=MyLuGre())

    class Tagged(fc.LuGre):  # adds a helper, overrides nothing: fine
        def label(self):
            return "lugre"

    assert fc.Loop(plant=fc.CoulombMass(), friction=Tagged(sigma0=2e4)).description["friction"]["sigma0"] == 2e4
    with pytest.raises(TypeError, match=r"sample it into fc.Table"):
        fc.Loop(plant=fc.CoulombMass(), reference=lambda t: math.sin(t))
    with pytest.raises(TypeError, match=r"fc.Schedule\(\(0, first\), \(t_switch, second\)\)"):
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Switcher(fc.NullController(2), fc.Cascade()))
    # (fc.ChainedPlant runs in the compiled loop: tests/python/test_loop_chained.py)


def test_describe_works_on_any_loop_with_units_of_the_plant():
    d = fc.describe(fc.Loop(plant=fc.InductionMotor(), friction=fc.Dahl(), controller=CONTROLLERS[3]["ihosmc"]))
    units = {p["name"]: p["unit"] for p in d["parameters"]["friction"]}
    assert units["Fc"] == "N m" and units["sigma0"] == "N m/rad"
    assert d["parameters"]["friction"][0] == {"name": "model", "value": "dahl", "unit": "",
                                              "doc": d["parameters"]["friction"][0]["doc"],
                                              "range": "coulomb|dahl|stribeck|lugre|stick-slip|elasto-plastic|maxwell-slip|gms"}
    assert {p["name"] for p in fc.describe("coulomb-mass")["parameters"]["friction"]} >= {"Fc", "Fs"}
    assert fc.describe("coulomb-mass")["parameters"]["friction"][1]["unit"] == "N"


def test_the_worked_example_of_docs_scenarios_runs_as_stated(cli, tmp_path):
    import re
    from pathlib import Path
    doc = (Path(__file__).resolve().parents[2] / "docs" / "scenarios.md").read_text()
    block = next(b for b in re.findall(r"```json\n(.*?)```", doc, flags=re.S) if "mass-lugre-super-twisting" in b)
    path = tmp_path / "mass-lugre.json"
    path.write_text(block)
    assert "frictionctl run mass-lugre.json -o run.csv    # max |e| on [65, 100] below 0.03" in doc
    assert "it keeps the error on [65, 100] below 0.01" in doc
    code, out, err = cli("run", path, "-o", tmp_path / "mass-lugre.csv")  # the sidecar would be the input
    assert code == 2 and "is the loop description being run" in err and path.read_text() == block
    code, out, err = cli("run", path, "-o", tmp_path / "run.csv")
    assert code == 0, err
    side = json.loads((tmp_path / "run.json").read_text())["parameters"]
    tr = fc.read_trace(tmp_path / "run.csv")
    assert tr.metrics["window"] == [65.0, 100.0] and tr.metrics["max_abs_error"] < 0.03
    assert tr.description["controller"]["type"] == "super-twisting" and side["plant"]["type"] == "coulomb-mass"
    code, out, err = cli("run", path, "--set", "controller.type=ihosmc", "--set", "controller.u_min=-10",
                         "--set", "controller.u_max=10", "-o", tmp_path / "ihosmc.csv")
    assert code == 0, err
    casc = fc.read_trace(tmp_path / "ihosmc.csv")
    assert casc.params["controller"]["lambda"] == [5.0, 5.0] and casc.params["controller"]["delta1"] == [25.0, 10.0]
    assert casc.metrics["max_abs_error"] < 0.01


def test_exact_stick_slip_on_the_motor_with_coulomb_friction():
    # Open loop (u = 0): the load torque 1.2 sin(t) against Coulomb friction with Fs = 0.8, Fc = 0.5.
    # Stuck from rest until |1.2 sin t| = Fs (t = asin(2/3)), then sliding backwards until the speed
    # is 0 again: the slide phase against scipy on the same equations (J x2' = K_T x3 - d + Fc,
    # x3' = a1 x2 + a2 x3), with the stop located by scipy's event finder.
    from scipy.integrate import solve_ivp
    d = {"plant": {"type": "induction-motor"}, "friction": {"model": "coulomb", "Fc": 0.5, "Fs": 0.8},
         "controller": {"type": "none"}, "disturbance": {"type": "sines", "amplitude": [1.2], "omega": [1.0]}}
    tr = fc.simulate(fc.Loop.from_description(d), t_end=8.0, stick_slip="events", rtol=1e-10, atol=1e-12)
    log = tr.solver["stick_slip"]["log"]
    assert [m for _, m in log[:4]] == ["stick", "slide-", "stick", "slide+"]
    t_break, t_stop = float(log[1][0]), float(log[2][0])
    assert t_break == pytest.approx(math.asin(0.8 / 1.2), abs=1e-9)
    p = fc.InductionMotor().params
    rhs = lambda t, y: [(p["K_T"] * y[1] - 1.2 * math.sin(t) + 0.5) / p["J"], p["a1"] * y[0] + p["a2"] * y[1]]
    stop = lambda t, y: y[0]
    stop.terminal, stop.direction = True, 1
    ref = solve_ivp(rhs, (t_break, 8.0), [0.0, 0.0], events=stop, rtol=1e-12, atol=1e-14, method="Radau",
                    first_step=1e-6)
    assert t_stop == pytest.approx(ref.t_events[0][0], abs=1e-7)
    stuck = (tr.t > t_stop + 1e-3) & (tr.t < float(log[3][0]) - 1e-3)
    # stuck: the speed is zero to far below atol (CVODE's Newton iterations with a Jacobian kept from
    # the slide phase leave rounding-level residues where the current x3 still moves)
    assert stuck.any() and np.max(np.abs(tr.x2[stuck])) < 1e-20


def test_friction_states_get_an_absolute_tolerance_scaled_to_their_range():
    # LuGre's z spans Fs/sigma0 = 1.5e-5; with the plain atol = 1e-9 its error reached 5e-10, which
    # sigma1 dz/dt amplified into 0.08 N m in the trace's F column. Scaled, the F column follows a
    # tight reference run to 0.011 on the motor preset's first 20 s (and the steps drop by 6 %).
    ref = fc.run("induction-motor", t_end=20.0, rtol=1e-11, atol=1e-15)
    tr = fc.run("induction-motor", t_end=20.0)
    atol = tr.solver["atol_per_state"]
    assert atol[:3] == [1e-9] * 3 and atol[3] == pytest.approx(1e-9 * 1.5 / 1e5) and atol[4:] == [1e-9] * 6
    assert np.max(np.abs(tr.F - ref.F)) < 0.02
    assert np.max(np.abs(tr.z - ref.z)) < 3e-10
    assert np.max(np.abs(tr.x1 - ref.x1)) < 2e-6


def test_a_section_of_the_wrong_json_kind_is_refused_where_it_is_set():
    # Found by the fuzz target: a plant set to a non-object left the description unwalkable, and the
    # next dotted set raised a JSON library error instead of naming the field.
    with pytest.raises(ValueError, match=r"plant: expected an object, got false"):
        fc.run("pendulum", plant=False)
    with pytest.raises(ValueError, match=r"schedule: expected a list of stages"):
        fc.Loop.preset("maglev").set("schedule", {"t": 0})
    with pytest.raises(ValueError, match=r"reference: expected a signal term or a list of terms"):
        fc.Loop.preset("maglev").set("reference", 3)


def test_review_findings_stay_fixed(cli, tmp_path):
    # A non-string type names the field instead of a JSON library error.
    with pytest.raises(ValueError, match=r"reference.type: expected a string, got 5"):
        fc.Loop(plant=fc.CoulombMass(), reference={"type": 5})
    bad = tmp_path / "b.json"
    bad.write_text(json.dumps({"plant": {"type": "coulomb-mass"}, "controller": {"type": 5}}))
    code, _, err = cli("describe", bad)
    assert code == 2 and "controller.type: expected a string, got 5" in err
    # A huge list index is an unknown parameter, not an internal error.
    with pytest.raises(KeyError, match=r"unknown parameter 'schedule.99999999999999999999.t'"):
        fc.Loop.preset("pendulum").set("schedule.99999999999999999999.t", 1.0)
    # new and describe report a bad value as bad input, like run.
    code, _, err = cli("new", "coulomb-mass", "--set", "controller.delta1=1,0.5")
    assert code == 2 and "controller.delta1[0] = 1: must be > delta2" in err
    # plant.type goes first whatever the order of the --set options.
    (tmp_path / "pid.json").write_text(json.dumps({"plant": {"type": "coulomb-mass"}, "controller": {"type": "pid"}}))
    code, out, err = cli("new", tmp_path / "pid.json", "--set", "controller.type=ihosmc", "--set",
                         "plant.type=induction-motor")
    assert code == 0, err
    assert len(json.loads(out)["controller"]["delta1"]) == 3
    # A run option the description leaves out can be set by its dotted name.
    lp = fc.Loop(plant=fc.CoulombMass(), controller=fc.Pid()).set("options.t_end", 5.0)
    assert lp.description["options"]["t_end"] == 5.0 and len(fc.simulate(lp)) == 501
    with pytest.raises(KeyError, match=r"unknown run option 'options.t_ned' \(did you mean 'options.t_end'\?\)"):
        lp.set("options.t_ned", 5.0)
    # fc.NullController in a schedule is the built-in off stage.
    lp = fc.Loop(plant=fc.CoulombMass(), controller=fc.Schedule((0, fc.NullController(2)), (10, fc.Pid())))
    assert [s["controller"] for s in lp.description["schedule"]] == ["none", "controller"]
    with pytest.raises(ValueError, match=r"jobs = 5000: must be an integer in \[1, 1024\]"):
        fc.sweep("coulomb-mass", jobs=5000)


def test_hand_overs_in_one_sample_match_the_input_the_plant_had():
    # Two hand-overs closer than half a sample time happen at one sample: the bumpless stage must
    # match the input the plant was held at (0, control off), not the output of the twisting stage
    # that never drove. Sampled runs log their hand-overs like continuous ones.
    d = fc.Loop.preset("coulomb-mass").description
    d["twisting"] = {"type": "twisting", "r1": 6, "r2": 3, "u_min": -10, "u_max": 10}
    d["schedule"] = [{"t": 0, "controller": "none"}, {"t": 50, "controller": "twisting"},
                     {"t": 50.0002, "controller": "controller", "bumpless": True}]
    tr = fc.run(d, t_end=50.05, sample_time=1e-3, dt_out=1e-3)
    i = np.searchsorted(tr.t, 50.0)
    assert tr.active[i] == 2 and abs(tr.u[i]) < 1e-9 and tr.u[i - 1] == 0.0
    assert [s["stage"] for s in tr.solver["switches"]] == [1, 2] and tr.solver["switch_bumpless"] is True
    cont = fc.run(d, t_end=50.05, dt_out=1e-3)
    assert cont.solver["switches"][-1]["bumpless"] is True


def test_a_progress_callback_that_raises_stops_the_sweep_at_once():
    import time
    from frictionctl import _core
    desc = json.dumps(fc.Loop.preset("coulomb-mass").description)
    rows = json.dumps(fc.sweep_rows("coulomb-mass", draws={"plant.m": "rel:0.1"}, n=12))
    opts = json.dumps({"t_end": 5.0, "integrator": "rk4", "dt": 2e-5, "dt_out": 0.01})

    def boom(k):
        raise RuntimeError("callback failed")

    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="callback failed"):
        _core._sweep_run(desc, rows, opts, 1, boom)
    one = time.monotonic() - t0

    def interrupt(k):
        raise KeyboardInterrupt

    out, interrupted, threads = _core._sweep_run(desc, rows, opts, 1, interrupt)
    assert interrupted and 0 < len(json.loads(out)) < 12 and threads == 1
    t0 = time.monotonic()
    _core._sweep_run(desc, rows, opts, 1, None)
    assert one < 0.5 * (time.monotonic() - t0)  # it stopped after the run in flight, not after all 12


def test_one_rule_for_switches_and_per_loop_values_on_the_cli_and_in_python(cli, tmp_path):
    # `--set controller.observer=off` and observer="off" / 0 / False mean the same; one number for a
    # per-loop array sets every loop, as in fc.Cascade.
    py = [fc.run("coulomb-mass", t_end=55.0, controller={"observer": v}) for v in ("off", 0, False)]
    assert all(np.array_equal(p.x1, py[0].x1) for p in py) and py[0].params["controller"]["observer"] is False
    code, _, err = cli("run", "coulomb-mass", "--t-end", "55", "--set", "controller.observer=off", "-q",
                       "-o", tmp_path / "a.csv")
    assert code == 0, err
    assert np.array_equal(fc.read_trace(tmp_path / "a.csv").x1, py[0].x1)
    lam = fc.run("coulomb-mass", t_end=55.0, controller={"lambda": 2.0})
    assert lam.params["controller"]["lambda"] == [2.0, 2.0]
    assert list(fc.Cascade(**{"lambda": 2.0}).params["lambda"]) == [2.0, 2.0]
    with pytest.raises(ValueError, match=r"controller.observer: expected true or false, got 2"):
        fc.run("coulomb-mass", controller={"observer": 2})


def test_a_trace_too_large_for_memory_is_refused_before_the_run(cli, tmp_path):
    # 1e8 rows of 13 columns would be about 10 GiB, reserved up front: refused by name, exit 2.
    code, _, err = cli("run", "coulomb-mass", "--t-end", "1e6", "--dt-out", "0.01", "-o", tmp_path / "x.csv")
    assert code == 2 and "dt_out = 0.01: the trace would hold 100000001 rows of 13 columns" in err
    assert "more than the 4 GiB limit" in err and not (tmp_path / "x.csv").exists()
