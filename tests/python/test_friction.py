"""The friction models from Python, checked against closed forms written here in numpy and
against scipy's Radau solver as an independent integrator."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionctl as fc

ALL = [fc.Coulomb, fc.Dahl, fc.LuGre, fc.StickSlip, fc.Stribeck]
STATIC = [fc.Coulomb, fc.StickSlip, fc.Stribeck]
DYNAMIC = [fc.Dahl, fc.LuGre]


# ---- closed forms, independent of the C++ code -------------------------------------------------

def lugre_g(v, Fc=1.0, Fs=1.5, vs=1e-3):
    return Fc + (Fs - Fc) * np.exp(-((v / vs) ** 2))


def lugre_dz(z, v, sigma0=1e5, **kw):
    return v - sigma0 * np.abs(v) * z / lugre_g(v, **kw)


def lugre_force(z, v, sigma0=1e5, sigma1=math.sqrt(1e5), sigma2=0.4, vd=0.0, **kw):
    s1 = sigma1 * np.exp(-((v / vd) ** 2)) if vd > 0 else sigma1
    return sigma0 * z + s1 * lugre_dz(z, v, sigma0, **kw) + sigma2 * v


def steady_formula(cls, v, p):
    if cls is fc.Coulomb:
        return p["Fc"] * np.sign(v) + p["Fv"] * v
    if cls is fc.Dahl:
        return p["Fc"] * np.sign(v)
    if cls is fc.LuGre:
        return lugre_g(v, p["Fc"], p["Fs"], p["vs"]) * np.sign(v) + p["sigma2"] * v
    if cls is fc.StickSlip:
        return (p["tau_st"] - p["tau_c"] * (1 - np.exp(-p["T0"] * np.abs(v)))) * np.sign(v) + p["k_vis"] * v
    return (p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-((np.abs(v) / p["vs"]) ** p["ds"]))) * np.sign(v) + p["Fv"] * v


# ---- construction, parameters, errors ----------------------------------------------------------

@pytest.mark.parametrize("cls", ALL)
def test_repr_round_trips_and_params_are_read_only(cls):
    m = cls()
    assert m.nz == (1 if cls in DYNAMIC else 0)
    assert isinstance(m.name, str) and m.name
    again = eval(repr(m), {cls.__name__: cls})
    assert again.params == m.params
    first = next(iter(m.params))
    with pytest.raises(AttributeError):
        setattr(m, first, 1.0)
    assert cls.__doc__ and "Parameters\n----------" in cls.__doc__
    for name in ("force", "steady_force", "partials"):
        assert "Returns" in getattr(cls, name).__doc__


@pytest.mark.parametrize(
    "cls, kwargs, message",
    [
        (fc.LuGre, dict(sigma0=-1.0), "sigma0 = -1: must be > 0"),
        (fc.LuGre, dict(Fs=0.5), "Fs = 0.5: must be >= Fc"),
        (fc.LuGre, dict(vs=0.0), "vs = 0: must be > 0"),
        (fc.LuGre, dict(vd=float("inf")), "vd = inf: must be finite"),
        (fc.LuGre, dict(sigma1="stiff"), "sigma1: expected a number"),
        (fc.Dahl, dict(delta=0.0), "delta = 0: must be > 0"),
        (fc.Dahl, dict(Fc=float("nan")), "Fc = nan: must be finite"),
        (fc.Coulomb, dict(Fs=0.2), "Fs = 0.2: must be >= Fc"),
        (fc.Coulomb, dict(dv=-1e-3), "dv = -0.001: must be >= 0"),
        (fc.StickSlip, dict(tau_c=3.0), "tau_c = 3: must be <= tau_st"),
        (fc.StickSlip, dict(beta1=2.0), "beta1 = 2: must be <= tau_st - tau_c"),
        (fc.StickSlip, dict(T0=-2.0), "T0 = -2: must be > 0"),
    ],
)
def test_invalid_parameters_raise_valueerror_naming_the_field(cls, kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        cls(**kwargs)


@pytest.mark.parametrize("cls, key, hint", [(fc.LuGre, "sigma_0", "sigma0"), (fc.Dahl, "delt", "delta"),
                                            (fc.Coulomb, "Fk", "Fc"), (fc.StickSlip, "tau_s", "tau_st")])
def test_unknown_parameter_is_keyerror_with_suggestion(cls, key, hint):
    with pytest.raises(KeyError, match=f"did you mean '{hint}'"):
        cls(**{key: 1.0})


# ---- vectorised evaluation ----------------------------------------------------------------------

@pytest.mark.parametrize("cls", ALL)
def test_steady_force_vectorised_matches_closed_form(cls):
    m = cls()
    v = np.linspace(-0.05, 0.05, 1_000_001)
    F = m.steady_force(v)
    assert F.shape == v.shape and F.dtype == np.float64
    np.testing.assert_allclose(F, steady_formula(cls, v, m.params), rtol=1e-12, atol=1e-14)
    assert isinstance(m.steady_force(0.01), float)
    # invariants: opposes motion, odd
    nz = v != 0
    assert np.all(F[nz] * v[nz] > 0)
    np.testing.assert_array_equal(m.steady_force(-v), -F)


def test_lugre_force_and_dz_broadcast_over_a_million_points():
    p = dict(sigma0=2e4, sigma1=150.0, sigma2=0.3, Fc=0.8, Fs=1.4, vs=2e-3, vd=1e-3)
    m = fc.LuGre(**p)
    rng = np.random.default_rng(1)
    v = rng.uniform(-0.02, 0.02, 1_000_000)
    z = rng.uniform(-1e-4, 1e-4, 1_000_000)
    kw = dict(Fc=p["Fc"], Fs=p["Fs"], vs=p["vs"])
    np.testing.assert_allclose(m.dz(z, v), lugre_dz(z, v, p["sigma0"], **kw), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(m.force(z, v), lugre_force(z, v, p["sigma0"], p["sigma1"], p["sigma2"], p["vd"], **kw),
                               rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(m.g(v), lugre_g(v, **kw), rtol=1e-14)
    # broadcasting (3,1) against (4,)
    Z = np.array([[-1e-5], [0.0], [1e-5]])
    V = np.array([-1e-3, 0.0, 1e-3, 0.1])
    assert m.force(Z, V).shape == (3, 4)
    assert m.partials(Z, V)["dF_dv"].shape == (3, 4)
    np.testing.assert_allclose(m.force(Z, V), lugre_force(Z, V, p["sigma0"], p["sigma1"], p["sigma2"], p["vd"], **kw),
                               rtol=1e-12, atol=1e-12)


def test_static_models_use_position_and_applied_force():
    c = fc.Coulomb(Fc=1.0, Fs=1.5, dv=1e-3)
    f = np.array([-3.0, -1.2, 0.4, 1.5, 2.0])
    np.testing.assert_array_equal(c.force(0.0, f_applied=f), np.clip(f, -1.5, 1.5))
    np.testing.assert_array_equal(c.force(5e-4, f_applied=f), np.clip(f, -1.5, 1.5))  # inside the band
    np.testing.assert_array_equal(c.force(0.1, f_applied=f), np.full(5, 1.0))
    np.testing.assert_array_equal(c.sticks(0.0, f), np.abs(f) <= 1.5)
    assert c.sticks(0.0, 1.0) is True and c.sticks(0.01, 1.0) is False

    s = fc.StickSlip(beta1=0.3, beta2=2.0, beta3=0.5)
    q = np.linspace(-3, 3, 101)
    fb = 1.5 + 0.3 * np.sin(2.0 * q + 0.5)
    np.testing.assert_allclose(s.breakaway(q), fb, rtol=1e-14)
    np.testing.assert_allclose(s.force(0.0, q, 10.0), fb, rtol=1e-14)
    np.testing.assert_allclose(s.force(0.0, q, 0.5 * fb), 0.5 * fb, rtol=1e-14)
    np.testing.assert_allclose(s.force(-0.2, q), -(1.5 - 0.5 * (1 - np.exp(-200.0)) + 0.3 * np.sin(2 * q + 0.5)) - 0.08,
                               rtol=1e-13)
    np.testing.assert_array_equal(s.sticks(0.0, q, 1.0), np.ones_like(q, dtype=bool))


@pytest.mark.parametrize("cls, kw", [(fc.LuGre, {}), (fc.LuGre, dict(vd=2e-3)), (fc.Dahl, {}),
                                     (fc.Dahl, dict(delta=2.5)), (fc.Stribeck, dict(ds=1.3)),
                                     (fc.StickSlip, {}), (fc.Coulomb, dict(Fv=0.2))])
def test_partials_match_finite_differences(cls, kw):
    m = cls(**kw)
    v = np.array([-0.3, -2e-3, -4e-4, 7e-4, 1.5e-3, 0.05])
    if m.nz == 0:
        hv = 1e-6 * np.abs(v)
        fd = (m.force(v + hv) - m.force(v - hv)) / (2 * hv)
        np.testing.assert_allclose(m.partials(v)["dF_dv"], fd, rtol=1e-6, atol=1e-8)
        return
    zs = 1.0 if cls is fc.Dahl else 1e-5
    z = zs * np.array([[-0.8], [0.3], [0.9]])
    P = m.partials(z, v)
    hz, hv = 1e-6 * zs, 1e-6 * np.abs(v)
    for key, fun, arg in [("ddz_dz", m.dz, "z"), ("ddz_dv", m.dz, "v"), ("dF_dz", m.force, "z"), ("dF_dv", m.force, "v")]:
        if arg == "z":
            fd = (fun(z + hz, v) - fun(z - hz, v)) / (2 * hz)
            scale = np.abs(fd).max()
        else:
            fd = (fun(z, v + hv) - fun(z, v - hv)) / (2 * hv)
            scale = np.abs(fd).max()
        np.testing.assert_allclose(P[key], fd, rtol=1e-5, atol=1e-7 * scale, err_msg=key)


# ---- integrating the internal state -------------------------------------------------------------

@pytest.mark.parametrize("cls, kw, v_amp, zs", [
    (fc.LuGre, {}, 3e-3, 1e-5),                 # stiff: sigma0 = 1e5
    (fc.LuGre, dict(vd=1e-3), 0.05, 1e-5),
    (fc.Dahl, {}, 2e-3, 1.0),
    (fc.Dahl, dict(delta=2.0, sigma0=2e4), 5e-3, 1.0),
    (fc.Dahl, dict(delta=0.6, sigma0=5e3), 5e-3, 1.0),
])
def test_response_matches_scipy_radau(cls, kw, v_amp, zs):
    m = cls(**kw)
    w = 2 * np.pi * 1.5
    vel = lambda t: v_amp * np.sin(w * t) + 0.3 * v_amp * np.cos(3.1 * w * t)
    t = np.linspace(0.0, 1.0, 2001)
    z, F = m.response(t, vel(t), z0=0.2 * zs, substeps=4)
    # scipy integrates the exposed derivative, with the exposed partial as Jacobian
    sol = solve_ivp(lambda tt, y: [m.dz(y[0], vel(tt))], (0.0, 1.0), [0.2 * zs], method="Radau",
                    t_eval=t, rtol=1e-10, atol=1e-12 * zs,
                    jac=lambda tt, y: [[m.partials(y[0], vel(tt))["ddz_dz"]]])
    assert sol.success
    scale = np.abs(sol.y[0]).max()
    np.testing.assert_allclose(z, sol.y[0], rtol=0, atol=1e-3 * scale)
    np.testing.assert_allclose(F, m.force(sol.y[0], vel(t)), rtol=0, atol=5e-3 * np.abs(F).max())
    # halving the step divides the error by about four (second order)
    err = []
    for n in (501, 1001):
        tt = np.linspace(0.0, 1.0, n)
        zz, _ = m.response(tt, vel(tt), z0=0.2 * zs)
        err.append(np.abs(zz - sol.y[0][:: (2000 // (n - 1))]).max())
    assert 3.0 < err[0] / err[1] < 6.0


def test_response_at_constant_velocity_is_exact_and_settles_on_steady_force():
    m = fc.LuGre()
    t = np.array([0.0, 1e-3, 2.0])
    for v in (-0.2, 4e-4, 3.0):
        z, F = m.response(t, np.full(3, v))
        rate = 1e5 * abs(v) / lugre_g(v)
        z_exact = lugre_g(v) * np.sign(v) / 1e5 * (1 - np.exp(-rate * t))
        np.testing.assert_allclose(z, z_exact, rtol=1e-12, atol=1e-20)
        assert F[-1] == pytest.approx(lugre_g(v) * np.sign(v) + 0.4 * v, rel=1e-12)
        assert F[-1] == pytest.approx(m.steady_force(v), rel=1e-12)


def test_dahl_response_follows_the_exponential_law():
    m = fc.Dahl(sigma0=4e4, Fc=0.7, delta=1.0)
    t = np.linspace(0, 1e-3, 101)
    v = 0.05
    _, F = m.response(t, np.full_like(t, v))
    np.testing.assert_allclose(F, 0.7 * (1 - np.exp(-4e4 * v * t / 0.7)), rtol=1e-12, atol=1e-15)


def test_lugre_hysteresis_loop_from_response():
    m = fc.LuGre()
    A, w = 5e-6, 2 * np.pi * 0.05
    n, cycles = 2000, 10
    t = np.linspace(0.0, cycles * 2 * np.pi / w, cycles * n + 1)
    x = A * np.sin(w * t)
    z, F = m.response(t, A * w * np.cos(w * t))
    last = slice((cycles - 1) * n, cycles * n + 1)
    area = np.trapz(F[last], x[last]) if hasattr(np, "trapz") else np.trapezoid(F[last], x[last])
    a = 1.5 / 1e5
    za = a * np.tanh(A / a)
    W = 2e5 * (2 * A * a - (a + za) * a * (1 - np.exp(-2 * A / a)))
    assert 0 < area < 4 * 1.5 * A
    assert area == pytest.approx(W, rel=0.02)
    assert abs(F[-1] - F[(cycles - 1) * n]) < 1e-4 * np.abs(F).max()  # the loop closes
    assert np.abs(x).max() <= A and np.abs(F).max() < 1.5


@pytest.mark.parametrize("args, message", [
    ((np.array([0.0, 1.0, 1.0]), np.zeros(3)), "strictly increasing"),
    ((np.array([0.0, 1.0]), np.zeros(3)), "same length"),
    ((np.zeros((2, 2)), np.zeros((2, 2))), "1-D"),
    ((np.array([0.0, np.nan]), np.zeros(2)), "finite"),
])
def test_response_rejects_bad_histories(args, message):
    with pytest.raises(ValueError, match=message):
        fc.LuGre().response(*args)


# ---- command line -------------------------------------------------------------------------------

@pytest.mark.parametrize("cls", ALL)
def test_cli_curve_for_every_model_matches_python(cli, tmp_path, cls):
    out = tmp_path / "curve.csv"
    cli("curve", cls.name, "--v-min", -0.02, "--v-max", 0.03, "--points", 57, "--out", out, check=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data.dtype.names == ("v", "F")
    np.testing.assert_allclose(data["F"], cls().steady_force(data["v"]), rtol=1e-15, atol=0)


def test_cli_curve_overrides_and_errors(cli, tmp_path):
    out = tmp_path / "c.csv"
    cli("curve", "lugre", "--set", "Fs=2", "--set", "sigma2=0", "--points", 11, "--out", out, check=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    np.testing.assert_allclose(data["F"], fc.LuGre(Fs=2.0, sigma2=0.0).steady_force(data["v"]), rtol=1e-15)
    code, _, err = cli("curve", "stick-slip", "--set", "tau_c=5", "--out", tmp_path / "x.csv")
    assert code == 2 and "tau_c = 5: must be <= tau_st" in err and len(err.strip().splitlines()) == 1
    code, _, err = cli("curve", "lugree")
    assert code == 2 and "known: coulomb, dahl, lugre, stick-slip, stribeck" in err
    assert not (tmp_path / "x.csv").exists()
