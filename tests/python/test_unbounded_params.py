"""Parameters whose natural "none" is an infinity: an actuator without limits (u_min = -inf,
u_max = inf, the controllers' defaults; they were +-1e9, which clipped a larger input silently) and
LuGre's damping roll-off vd (inf keeps sigma1 constant, the limit of exp(-(v/vd)^2) as vd grows; 0
meant "constant" before, the opposite of the formula's limit, and is refused now). JSON has no inf:
the library writes such a value as null and reads null, or "inf"/"-inf", as the infinity the field
admits, and refuses either where a field admits none. docs/control.md and docs/friction.md."""

import json
import math

import numpy as np
import pytest

import frictionctl as fc

CONTROLLERS = [fc.Pid, fc.Twisting, fc.SuperTwisting, lambda **kw: fc.Cascade(2, **kw)]


@pytest.mark.parametrize("make", CONTROLLERS, ids=["pid", "twisting", "super-twisting", "cascade"])
def test_a_controller_has_no_actuator_limit_by_default_and_refuses_the_wrong_infinity(make):
    c = make()
    assert c.params["u_min"] == -math.inf and c.params["u_max"] == math.inf
    assert make(u_max=math.inf, u_min=-10.0).params["u_max"] == math.inf
    with pytest.raises(ValueError, match=r"^u_max = -inf: must be finite, or inf$"):
        make(u_max=-math.inf)
    with pytest.raises(ValueError, match=r"^u_min = inf: must be finite, or -inf$"):
        make(u_min=math.inf)
    with pytest.raises(ValueError, match=r"^u_max = nan: must be finite, or inf$"):
        make(u_max=math.nan)
    # None, as describe() shows an absent limit, is that limit
    assert make(u_max=None).params["u_max"] == math.inf
    assert "u_min=-float('inf')" in repr(c) and "u_max=float('inf')" in repr(c)  # Python source, not JSON's null
    if not isinstance(make, type(lambda: 0)):  # the repr of a class with keyword arguments only runs again
        again = eval(repr(c), {type(c).__name__: type(c)})
        assert again.params == c.params


def test_an_input_beyond_1e9_reaches_the_plant():
    # u(0) = -kp (0 - 1) = 1e12: the old default limit of 1e9 clipped it to 1e9
    lp = fc.Loop(plant=fc.CoulombMass(m=1e6), controller=fc.Pid(kp=1e12, ki=0.0, kd=0.0),
                 reference=fc.Constant(value=1.0))
    tr = fc.simulate(lp, integrator="rk4", t_end=1e-3, dt=1e-6, dt_out=1e-4)
    assert tr.u[0] == pytest.approx(1e12, rel=1e-12)


def test_no_limit_is_null_in_descriptions_and_sidecars_and_reads_back(cli, tmp_path):
    lp = fc.Loop(plant=fc.CoulombMass(), friction=fc.LuGre(), controller=fc.Cascade(2),
                 reference=fc.Sines(amplitude=[0.3], omega=[0.5]), options={"t_end": 1.0})
    d = json.loads(lp.to_json())
    assert d["controller"]["u_min"] is None and d["controller"]["u_max"] is None
    assert d["friction"]["vd"] is None
    assert lp.description["controller"]["u_max"] is None
    # the command line runs the file, and its sidecar says null again
    path = tmp_path / "loop.json"
    lp.to_json(path)
    code, _, err = cli("run", path, "-q", "-o", tmp_path / "a.csv")
    assert code == 0, err
    side = json.loads((tmp_path / "a.json").read_text())
    assert side["parameters"]["controller"]["u_max"] is None and side["parameters"]["friction"]["vd"] is None
    code, _, err = cli("run", path, "--config", tmp_path / "a.json", "-q", "-o", tmp_path / "b.csv")
    assert code == 0, err
    assert (tmp_path / "b.csv").read_text() == (tmp_path / "a.csv").read_text()
    # --set takes a number where the value was null, and inf where it was a number
    code, _, err = cli("run", path, "--set", "controller.u_max=5", "--set", "controller.u_min=-5", "-q", "-o",
                       tmp_path / "c.csv")
    assert code == 0, err
    assert fc.read_trace(tmp_path / "c.csv").params["controller"]["u_max"] == 5.0
    code, _, err = cli("run", "coulomb-mass", "--set", "controller.u_max=inf", "--t-end", "1", "-q", "-o",
                       tmp_path / "d.csv")
    assert code == 0, err
    assert fc.read_trace(tmp_path / "d.csv").params["controller"]["u_max"] is None
    code, _, err = cli("run", "coulomb-mass", "--set", "controller.u_min=inf", "-q", "-o", tmp_path / "e.csv")
    assert code == 2 and err.strip() == "frictionctl: error: controller.u_min = inf: must be finite, or -inf"
    assert not (tmp_path / "e.csv").exists()


def test_python_passes_an_infinity_by_name_and_the_core_decides():
    tr = fc.run("coulomb-mass", t_end=1.0, **{"controller.u_max": math.inf, "controller.u_min": -math.inf})
    assert tr.params["controller"]["u_max"] is None and tr.params["controller"]["u_min"] is None
    with pytest.raises(ValueError, match=r"^controller\.u_min = inf: must be finite, or -inf$"):
        fc.run("coulomb-mass", t_end=1.0, **{"controller.u_min": math.inf})
    with pytest.raises(ValueError, match=r"^plant\.m = inf: must be finite$"):
        fc.run("coulomb-mass", t_end=1.0, **{"plant.m": math.inf})
    # a description dict may say None (as describe() shows it) or inf
    d = fc.Loop.preset("coulomb-mass").description
    d["controller"]["u_max"] = None
    d["controller"]["u_min"] = -math.inf
    tr = fc.run(d, t_end=1.0)
    assert tr.params["controller"]["u_max"] is None and tr.params["controller"]["u_min"] is None


def test_an_identified_section_with_vd_null_goes_back_into_a_fit():
    truth = fc.LuGre()
    ex = fc.experiments.force_ramp(truth, duration=5.0, rate=2000.0, noise={"F": 0.02}, seed=0)
    fit = fc.identify(ex, "lugre", "breakaway")
    assert fit.section["vd"] is None
    again = fc.identify(ex, "lugre", "breakaway", initial=fit.section)
    assert again.held == {"vd": math.inf}
    for k in fit.estimates:
        assert again.estimates[k] == pytest.approx(fit.estimates[k], rel=1e-3), k


def test_lugre_vd_inf_keeps_sigma1_constant_and_0_is_refused(cli, tmp_path):
    m = fc.LuGre()
    assert m.params["vd"] == math.inf
    v = np.array([-1.0, -1e-3, 0.0, 2e-3, 5.0])
    np.testing.assert_array_equal(m.damping(v), np.full(v.shape, m.params["sigma1"]))
    # the roll-off tends to the constant as vd grows, as exp(-(v/vd)^2) does
    np.testing.assert_allclose(fc.LuGre(vd=1e8).damping(v), m.damping(v), rtol=1e-14)  # 1 - (5e-8)^2
    with pytest.raises(ValueError, match=r"^vd = 0: must be > 0$"):
        fc.LuGre(vd=0.0)
    assert fc.LuGre(vd=None).params["vd"] == math.inf
    with pytest.raises(ValueError, match=r"^Fc: expected a number, got null$"):
        fc.LuGre(Fc=None)
    # a description that says 0 (as earlier versions wrote) is refused by name, in one line
    d = fc.Loop.preset("induction-motor").description
    assert d["friction"]["vd"] is None
    d["friction"]["vd"] = 0.0
    path = tmp_path / "m.json"
    path.write_text(json.dumps(d))
    code, _, err = cli("run", path, "-q", "-o", tmp_path / "m.csv")
    assert code == 2 and err.strip() == f"frictionctl: error: {path}: friction.vd = 0: must be > 0"
    assert not (tmp_path / "m.csv").exists()
