"""Every plant integrated by CVODE (fc.integrate) against scipy's Radau on the same equations
written here in numpy from the chapter (eq. 18-26, with the corrections of docs/scenarios.md).

Both solvers run at rtol=1e-10; the stated bound is BOUND (relative to each state's range over
the run, plus an absolute floor of the same size): at these tolerances both global errors are
~1e-8 of the range, so a model or solver discrepancy shows up as orders of magnitude more.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionctl as fc

RTOL, ATOL = 1e-10, 1e-12
BOUND = 1e-6


def motor_rhs(p, fr):
    J, KT, a1, a2, b = p["J"], p["K_T"], p["a1"], p["a2"], p["b"]
    s0, s1, s2, Fc, Fs, vs = fr["sigma0"], fr["sigma1"], fr["sigma2"], fr["Fc"], fr["Fs"], fr["vs"]

    def f(t, x, u, d):
        v, z = x[1], x[3]
        g = Fc + (Fs - Fc) * np.exp(-((v / vs) ** 2))
        zdot = v - s0 * abs(v) * z / g
        F = s0 * z + s1 * zdot + s2 * v
        return [v, (KT * x[2] - F - d) / J, a1 * v + a2 * x[2] + b * u, zdot]

    return f


def mass_rhs(p, fr):
    m, alpha = p["m"], p["alpha"]

    def f(t, x, u, d):
        fa = u + d - alpha * x[0]
        v = x[1]
        F = np.clip(fa, -fr["Fs"], fr["Fs"]) if abs(v) <= fr["dv"] else fr["Fc"] * np.sign(v) + fr["Fv"] * v
        return [v, (fa - F) / m]

    return f


def pendulum_rhs(p):
    J = p["m"] * p["l"] ** 2

    def f(t, x, u, d):
        return [x[1], -p["g"] * np.sin(x[0]) / p["l"] - p["v_s"] * x[1] / J - p["p_s"] * np.sign(x[1]) / J + d + u / J]

    return f


def maglev_rhs(p):
    def h(v):
        if v >= p["eps"]:
            return p["mu1"]
        if v <= -p["eps"]:
            return -p["mu2"]
        return (p["mu1"] - p["mu2"]) / 2 + (p["mu1"] + p["mu2"]) * v / (2 * p["eps"])

    def f(t, x, u, d):
        F = p["F0"] * np.exp(-x[0]) * (1 - h(x[1]))
        return [x[1], -p["delta"] * x[1] - x[0] + x[2] + d + u, -p["gamma"] * (x[2] - F)]

    return f


def radau(f, x0, t, u, d, method="Radau"):
    sol = solve_ivp(lambda tt, x: f(tt, x, u(tt), d(tt)), (t[0], t[-1]), x0, method=method, t_eval=t,
                    rtol=RTOL, atol=ATOL)
    assert sol.success, sol.message
    return sol.y.T


def assert_close_by_state(x, ref, bound=BOUND):
    scale = np.ptp(ref, axis=0) + np.abs(ref).max(axis=0)
    err = np.abs(x - ref).max(axis=0)
    assert np.all(err <= bound * scale + bound * 1e-6 * scale.max()), f"errors {err}, allowed {bound * scale}"
    return err / scale


@pytest.mark.parametrize("jacobian", ["analytic", "dq"])
def test_open_loop_motor_stiff_lugre_matches_radau(jacobian):
    motor = fc.InductionMotor(friction=fc.LuGre(sigma0=1e5))
    assert motor.friction.sigma0 == 1e5
    t = np.linspace(0.0, 4.0, 401)
    u = lambda tt: 6.0 * np.sin(np.pi * tt)  # voltage reversals: the rotor sticks and breaks away
    d = lambda tt: 0.3
    res = fc.integrate(motor, None, t, u=lambda tt, xx: u(tt), d=0.3, rtol=RTOL, atol=ATOL, jacobian=jacobian)
    x, stats = res.y.T, res.stats  # one row per time, as the scipy reference below
    ref = radau(motor_rhs(motor.params, motor.friction.params), motor.initial_state(), t, u, d)
    rel = assert_close_by_state(x, ref)
    assert rel.max() < BOUND
    assert np.any(np.diff(np.sign(ref[:, 1])) != 0)  # the run does reverse the rotor
    assert stats["jacobian"] == ("analytic" if jacobian == "analytic" else "difference-quotient")
    assert (stats["lin_rhs_evals"] == 0) == (jacobian == "analytic")


@pytest.mark.parametrize("jacobian", ["analytic", "dq"])
def test_open_loop_motor_under_rodas4_matches_radau(jacobian):
    # RODAS (fc.integrate(method="rodas4")) on the same stiff run, with the plant's Jacobian or
    # forward differences of the right-hand side
    motor = fc.InductionMotor(friction=fc.LuGre(sigma0=1e5))
    t = np.linspace(0.0, 4.0, 401)
    u = lambda tt: 6.0 * np.sin(np.pi * tt)
    res = fc.integrate(motor, None, t, u=lambda tt, xx: u(tt), d=0.3, method="rodas4", rtol=RTOL, atol=ATOL,
                       jacobian=jacobian)
    ref = radau(motor_rhs(motor.params, motor.friction.params), motor.initial_state(), t, u, lambda tt: 0.3)
    assert assert_close_by_state(res.y.T, ref).max() < BOUND
    st = res.stats
    assert st["method"] == "rodas4" and st["jacobian"] == ("analytic" if jacobian == "analytic" else "difference-quotient")
    assert (st["jac_rhs_evals"] == 0) == (jacobian == "analytic")
    assert st["jac_evals"] == st["accepted"] and st["decompositions"] == st["steps"]
    assert st["total_rhs_evals"] == st["rhs_evals"] + st["jac_rhs_evals"]
    # one shift per state (4 states); f at x is RODAS's own, but for the first step, whose f the
    # first-step guess took
    assert st["jac_rhs_evals"] in (0, 4 * st["jac_evals"] + 1)
    assert res.stats["settings"]["jacobian"] == jacobian


def test_coulomb_mass_matches_the_piecewise_harmonic_solution_and_radau():
    # m = alpha = 1, Fc = 1, Fs = 1.5, u = 5 from rest: slides about x = u - Fc = 4 with
    # amplitude 4 until t = pi (x = 8, |f_applied| = 3 > Fs: it turns and slides on), then about
    # u + Fc = 6 with amplitude 2.
    mass = fc.CoulombMass()
    t = np.linspace(0.0, 6.0, 601)
    x = fc.integrate(mass, None, t, u=5.0, rtol=RTOL, atol=ATOL).y.T
    exact = np.where(t <= np.pi, 4 - 4 * np.cos(t), 6 - 2 * np.cos(t))
    np.testing.assert_allclose(x[:, 0], exact, atol=1e-6)
    xr = fc.integrate(mass, None, t, u=5.0, method="rodas4", rtol=RTOL, atol=ATOL).y.T
    np.testing.assert_allclose(xr[:, 0], exact, atol=1e-6)
    ref = radau(mass_rhs(mass.params, mass.friction.params), mass.initial_state(), t, lambda tt: 5.0, lambda tt: 0.0)
    assert_close_by_state(x, ref)


def test_pendulum_with_coulomb_friction_matches_scipy():
    # The sign(x2) jump at each swing reversal: scipy's Radau stalls at ~1e-4 there whatever its
    # tolerance (1e-8 ... 1e-12 all give ~5e-5), while DOP853 and CVODE converge to each other as
    # the tolerances shrink. The pendulum is not stiff, so DOP853 is the reference here.
    pend = fc.Pendulum(x10=1.0)
    t = np.linspace(0.0, 5.0, 501)
    d = lambda tt: 0.5 * np.sin(2 * tt) + 0.5 * np.cos(5 * tt)  # the chapter's tau_d
    x = fc.integrate(pend, None, t, d=lambda tt, xx: d(tt), rtol=RTOL, atol=ATOL).y.T
    ref = radau(pendulum_rhs(pend.params), pend.initial_state(), t, lambda tt: 0.0, d, method="DOP853")
    assert_close_by_state(x, ref)
    assert np.count_nonzero(np.diff(np.sign(x[:, 1]))) >= 4  # several reversals in the run


def test_maglev_with_hysteresis_matches_radau():
    mag = fc.Maglev()
    t = np.linspace(0.0, 30.0, 601)
    d = lambda tt: 0.5 * np.sin(0.8 * tt)
    x = fc.integrate(mag, None, t, d=lambda tt, xx: d(tt), rtol=RTOL, atol=ATOL).y.T
    ref = radau(maglev_rhs(mag.params), mag.initial_state(), t, lambda tt: 0.0, d)
    assert_close_by_state(x, ref)
    assert np.abs(x[:, 1]).max() > mag.eps  # the run leaves the linear band


@pytest.mark.parametrize("friction", [fc.LuGre(), fc.Dahl(), fc.Stribeck(), fc.Coulomb(Fv=0.2), fc.StickSlip()])
def test_numpy_model_and_bound_motor_agree_on_the_rhs(friction):
    motor = fc.InductionMotor(friction=friction)
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.normal(size=motor.nx) * np.r_[1.0, 2.0, 1.0, [1e-5] * motor.nz]
        dx = motor.deriv(x, u=0.7, d=0.2)
        assert dx.shape == (motor.nx,)
        # the mechanical part is the same whatever the friction: x1' = x2, x3' = a1 x2 + a2 x3 + b u
        assert dx[0] == x[1]
        assert dx[2] == pytest.approx(motor.a1 * x[1] + motor.a2 * x[2] + motor.b * 0.7)
        F = motor.friction_force(x, u=0.7, d=0.2)
        assert dx[1] == pytest.approx((motor.K_T * x[2] - F - 0.2) / motor.J)
        if isinstance(friction, fc.LuGre):
            np.testing.assert_allclose(dx, motor_rhs(motor.params, friction.params)(0, x, 0.7, 0.2), rtol=1e-12)
