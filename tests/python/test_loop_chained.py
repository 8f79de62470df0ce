"""fc.ChainedPlant (f and g written in Python) in the compiled loop: the same traces as the library
plant with the same equations, under the loop's controllers, hand-overs, sampled form and
integrators; Python errors reach the caller unchanged; what cannot run is refused by name."""

import copy
import json
import math
import numpy as np
import pytest

import frictionctl as fc


def chained_loop(desc, chain):
    """The description with its plant replaced by `chain` (and no friction section)."""
    d = copy.deepcopy(desc)
    d["plant"] = {"type": "chained", "n": chain.nx, "j": chain.n_chain, "x0": list(chain.initial_state())}
    d.pop("friction", None)
    return fc.Loop.from_description(d, plant=chain)


def pendulum_chain(pend):
    """Eq. (20) as f and g: the same arithmetic as the compiled plant. The elementary functions
    are math's, the C library's that the compiled plants call: numpy's own (SIMD) versions may
    differ from it in the last bit, on some processors, and the loops here amplify that."""
    J = pend.inertia

    def f(x, d):
        return [0.0, -pend.g * math.sin(x[0]) / pend.l - (pend.v_s * x[1] + pend.p_s * np.sign(x[1])) / J + d]

    return fc.ChainedPlant(f, lambda x: [1.0, 1.0 / J], n=2, x0=pend.initial_state())


def pendulum_pair(**plant):
    loop = fc.Loop.preset("pendulum")
    if plant:
        loop.update({f"plant.{k}": v for k, v in plant.items()})
    d = loop.description
    pend = fc.Pendulum(**{k: v for k, v in d["plant"].items() if k != "type"})
    return loop, chained_loop(d, pendulum_chain(pend))


def motor_chain(desc):
    """Eq. (21) with LuGre friction (n = 4: the chain x1..x3, then the bristle state z)."""
    p = {k: v for k, v in desc["plant"].items() if k != "type"}
    fr = desc["friction"]
    assert fr["model"] == "lugre" and fr["vd"] is None

    def f(x, d):
        v, z = x[1], x[3]
        g = fr["Fc"] + (fr["Fs"] - fr["Fc"]) * math.exp(-(v / fr["vs"]) ** 2)
        dz = v - fr["sigma0"] * abs(v) * z / g
        F = fr["sigma0"] * z + fr["sigma1"] * dz + fr["sigma2"] * v
        return [0.0, (-d - F) / p["J"], p["a1"] * x[1] + p["a2"] * x[2], dz]

    # x2' = f2 + g2 x3 with g2 = K_T / J; x3' = f3 + g3 u with g3 = b
    return fc.ChainedPlant(f, lambda x: [1.0, p["K_T"] / p["J"], p["b"]], n=4, j=3,
                           x0=[p["x10"], p["x20"], p["x30"], 0.0])


def test_pendulum_as_callables_runs_the_preset_bit_for_bit():
    # RK4 over the hand-over at t = 15 (twisting -> cascade): the same steps, the same arithmetic.
    pre, chained = pendulum_pair()
    a = fc.simulate(chained, t_end=16.0, dt=1e-3)
    b = fc.simulate(pre, t_end=16.0, dt=1e-3)
    assert a.names == b.names
    for c in ("x1", "x2", "u", "e", "active", "eta1", "eta2"):
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-12, err_msg=c)
    assert set(a["active"]) == {0.0, 1.0}
    assert np.all(a["F"] == 0.0)  # no separate friction channel: friction is inside f
    assert a.meta["parameters"]["plant"] == {"type": "chained", "n": 2, "j": 2, "x0": [0.0, 0.0]}


def test_pendulum_as_callables_sampled_and_dop853():
    pre, chained = pendulum_pair()
    opts = dict(t_end=3.0, dt=1e-3, sample_time=2e-3)
    a, b = fc.simulate(chained, **opts), fc.simulate(pre, **opts)
    np.testing.assert_allclose(a["x1"], b["x1"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a["u"], b["u"], rtol=0, atol=1e-12)
    # DOP853 (the twisting phase's sliding motion is no job for it: the maglev instead), with an
    # internal state after the chain (x3)
    pre = fc.Loop.preset("maglev")
    mp = pre.description["plant"]

    def h(v):
        if v >= mp["eps"]:
            return mp["mu1"]
        if v <= -mp["eps"]:
            return -mp["mu2"]
        return (mp["mu1"] - mp["mu2"]) / 2 + (mp["mu1"] + mp["mu2"]) * v / (2 * mp["eps"])

    def f(x, d):
        return [0.0, -mp["delta"] * x[1] - x[0] + x[2] + d,
                -mp["gamma"] * (x[2] - mp["F0"] * math.exp(-x[0]) * (1 - h(x[1])))]

    chained = chained_loop(pre.description, fc.ChainedPlant(f, lambda x: [1.0, 1.0], n=3, j=2))
    opts = dict(t_end=5.0, integrator="dop853", max_step=math.inf)
    a, b = fc.simulate(chained, **opts), fc.simulate(pre, **opts)
    assert a.names[:5] == ["t", "x1", "x2", "x3", "r"]
    assert a.meta["solver"]["steps"] == b.meta["solver"]["steps"]
    for c in ("x1", "x2", "x3", "u"):
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-12, err_msg=c)


def test_motor_as_callables_follows_the_compiled_motor():
    # A chain of 3 with an internal state (LuGre's z), stiff, under CVODE with a Jacobian by
    # differences: the same solution to the tolerance, not the same steps.
    pre = fc.Loop.preset("induction-motor")
    chained = chained_loop(pre.description, motor_chain(pre.description))
    opts = dict(t_end=2.0, rtol=1e-9, atol=1e-11)
    a, b = fc.simulate(chained, **opts), fc.simulate(pre, **opts)
    assert a.names[:4] == ["t", "x1", "x2", "x3"] and "x4" in a.names
    amp = np.max(np.abs(b["x1"]))
    assert amp > 0.3
    assert np.max(np.abs(a["x1"] - b["x1"])) < 1e-6 * amp
    assert np.max(np.abs(a["x4"] - b["z"])) < 1e-6 * np.max(np.abs(b["z"]))
    assert np.max(np.abs(a["u"] - b["u"])) < 1e-3 * np.max(np.abs(b["u"]))


def test_chained_loop_from_parts_tracks():
    # The README's kind of loop: a plant of one's own, a library controller, a step reference.
    plant = fc.ChainedPlant(lambda x, d: [0.0, -2.0 * x[1] - 0.3 * np.tanh(50 * x[1]) + d],
                            lambda x: [1.0, 1.0], n=2)
    loop = fc.Loop(plant=plant, controller=fc.Cascade(), reference=fc.Step(t=1.0, height=0.5))
    assert loop.plant is plant
    assert loop.description["plant"] == {"type": "chained", "n": 2, "j": 2, "x0": [0.0, 0.0]}
    tr = fc.simulate(loop, t_end=6.0)
    assert tr["r"][-1] == 0.5
    assert tr.metrics_over(4.0, 6.0)["max_abs_error"] < 1e-3
    loop.set("plant.x0", [0.2, 0.0])
    assert fc.simulate(loop, t_end=0.1)["x1"][0] == 0.2


def test_python_errors_pass_through():
    def f(x, d):
        if x[0] > 0.1:
            raise ZeroDivisionError("f gave up at x1 = %g" % x[0])
        return [0.0, d]

    loop = fc.Loop(plant=fc.ChainedPlant(f, lambda x: [1.0, 1.0], n=2), controller=fc.Pid(),
                   reference=fc.Constant(1.0))
    for integrator in ("cvode", "rk4", "dop853"):
        with pytest.raises(ZeroDivisionError, match="f gave up"):
            fc.simulate(loop, t_end=5.0, integrator=integrator)
    bad = fc.Loop(plant=fc.ChainedPlant(lambda x, d: [0.0], lambda x: [1.0, 1.0], n=2), controller=fc.Pid())
    with pytest.raises(ValueError, match=r"f\(x, d\) must return a sequence of 2 numbers"):
        fc.simulate(bad, t_end=1.0)


def test_what_cannot_run_is_refused_by_name(tmp_path, cli):
    f, g = (lambda x, d: np.zeros(len(x))), (lambda x: np.ones(2))
    with pytest.raises(ValueError, match=r"plant.n = 9: must be <= 8"):
        fc.Loop(plant=fc.ChainedPlant(f, g, n=9, j=2))
    with pytest.raises(ValueError, match=r"plant.j = 1: must be >= 2"):
        fc.Loop(plant=fc.ChainedPlant(f, lambda x: [1.0], n=2, j=1))
    with pytest.raises(TypeError, match="no friction model to set"):
        fc.Loop(plant=fc.ChainedPlant(f, g, n=2), friction=fc.LuGre())
    with pytest.raises(ValueError, match="an ihosmc cascade has one loop per state"):
        fc.Loop(plant=fc.ChainedPlant(f, lambda x: np.ones(3), n=3, j=3),
                controller=fc.Cascade(delta1=[2.0, 2.0], delta2=[1.0, 1.0], **{"lambda": [1.0, 1.0]}))
    loop = fc.Loop(plant=fc.ChainedPlant(f, g, n=2), controller=fc.Pid())
    with pytest.raises(TypeError, match="sweep: the loop's plant is an fc.ChainedPlant"):
        fc.sweep(loop, draws={"pid.kp": "rel:0.1"}, n=2)
    # The description alone (a file, the CLI) has no callables: one line, exit 2, nothing written.
    orphan = fc.Loop.from_description(loop.description)
    assert orphan.plant is None
    with pytest.raises(ValueError, match=r"plant.type = 'chained': its f\(x, d\) and g\(x\) are Python callables"):
        fc.simulate(orphan, t_end=1.0)
    path = tmp_path / "chained.json"
    loop.to_json(path)
    out = tmp_path / "out.csv"
    code, _, err = cli("run", path, "-o", out)
    assert code != 0
    assert "Python callables" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    with pytest.raises(ValueError, match="description whose plant.type is 'pendulum'"):
        fc.Loop.from_description(fc.Loop.preset("pendulum").description, plant=fc.ChainedPlant(f, g, n=2))
    # sizes changed in the description but not in the plant
    loop2 = fc.Loop(plant=fc.ChainedPlant(f, g, n=2), controller=fc.Pid())
    loop2.update({"plant.n": 3, "plant.x0": [0.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="the description has n = 3, j = 2, the fc.ChainedPlant given n = 2"):
        fc.simulate(loop2, t_end=1.0)


def test_ctrl_c_stops_a_chained_run():
    # The worker thread calls f and g with the GIL; the waiting thread still sees the signal.
    import signal
    import subprocess
    import sys
    import textwrap
    import time
    script = textwrap.dedent("""
        import time, numpy as np, frictionctl as fc
        plant = fc.ChainedPlant(lambda x, d: [0.0, -x[1] + d], lambda x: [1.0, 1.0], n=2)
        loop = fc.Loop(plant=plant, controller=fc.Pid(), reference=fc.Sines(amplitude=[1.0], omega=[1.0]))
        print("started", flush=True)
        t0 = time.monotonic()
        try:
            fc.simulate(loop, t_end=1e6, integrator="rk4", dt=1e-3, dt_out=10.0)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", time.monotonic() - t0, flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert time.monotonic() - sent < 5.0
    assert "interrupted after" in out, (out, err)
