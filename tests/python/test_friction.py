"""The friction models from Python, checked against closed forms written here in numpy and
against scipy's Radau solver as an independent integrator."""

import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionctl as fc

ALL = [fc.Coulomb, fc.Dahl, fc.LuGre, fc.StickSlip, fc.Stribeck, fc.ElastoPlastic, fc.MaxwellSlip, fc.Gms]
STATIC = [fc.Coulomb, fc.StickSlip, fc.Stribeck]
DYNAMIC = [fc.Dahl, fc.LuGre, fc.ElastoPlastic]   # one internal state
ELEMENTS = [fc.MaxwellSlip, fc.Gms]                # one (Maxwell-slip) or two (GMS) per element


# ---- closed forms, independent of the C++ code -------------------------------------------------

def lugre_g(v, Fc=1.0, Fs=1.5, vs=1e-3):
    return Fc + (Fs - Fc) * np.exp(-((v / vs) ** 2))


def lugre_dz(z, v, sigma0=1e5, **kw):
    return v - sigma0 * np.abs(v) * z / lugre_g(v, **kw)


def lugre_force(z, v, sigma0=1e5, sigma1=math.sqrt(1e5), sigma2=0.4, vd=math.inf, **kw):
    s1 = sigma1 * np.exp(-((v / vd) ** 2))  # vd = inf: exp(0), sigma1 constant
    return sigma0 * z + s1 * lugre_dz(z, v, sigma0, **kw) + sigma2 * v


def steady_formula(cls, v, p):
    if cls is fc.Coulomb:
        return p["Fc"] * np.sign(v) + p["Fv"] * v
    if cls is fc.Dahl:
        return p["Fc"] * np.sign(v)
    if cls in (fc.LuGre, fc.ElastoPlastic):
        return lugre_g(v, p["Fc"], p["Fs"], p["vs"]) * np.sign(v) + p["sigma2"] * v
    if cls is fc.MaxwellSlip:
        return np.sum(p["W"]) * np.sign(v) + p["sigma2"] * v
    if cls is fc.Gms:
        return (p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-((np.abs(v) / p["vs"]) ** p["ds"]))) * np.sign(v) + p["sigma2"] * v
    if cls is fc.StickSlip:
        return (p["tau_st"] - p["tau_c"] * (1 - np.exp(-p["T0"] * np.abs(v)))) * np.sign(v) + p["k_vis"] * v
    return (p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-((np.abs(v) / p["vs"]) ** p["ds"]))) * np.sign(v) + p["Fv"] * v


# ---- construction, parameters, errors ----------------------------------------------------------

@pytest.mark.parametrize("cls", ALL)
def test_repr_round_trips_and_params_are_read_only(cls):
    m = cls()
    assert m.nz == {fc.MaxwellSlip: 4, fc.Gms: 8}.get(cls, 1 if cls in DYNAMIC else 0)
    assert isinstance(m.name, str) and m.name
    again = eval(repr(m), {cls.__name__: cls})
    assert again.params.keys() == m.params.keys()
    for key, value in m.params.items():
        np.testing.assert_array_equal(again.params[key], value)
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
        (fc.LuGre, dict(vd=0.0), "vd = 0: must be > 0"),  # inf, the default, keeps sigma1 constant
        (fc.LuGre, dict(vd=-math.inf), "vd = -inf: must be finite, or inf"),
        (fc.LuGre, dict(sigma1="stiff"), "sigma1: expected a number"),
        (fc.Dahl, dict(delta=0.0), "delta = 0: must be > 0"),
        (fc.Dahl, dict(Fc=float("nan")), "Fc = nan: must be finite"),
        (fc.Coulomb, dict(Fs=0.2), "Fs = 0.2: must be >= Fc"),
        (fc.Coulomb, dict(dv=-1e-3), "dv = -0.001: must be >= 0"),
        (fc.StickSlip, dict(tau_c=3.0), "tau_c = 3: must be <= tau_st"),
        (fc.StickSlip, dict(beta1=2.0), "beta1 = 2: must be <= tau_st - tau_c"),
        (fc.StickSlip, dict(T0=-2.0), "T0 = -2: must be > 0"),
        (fc.ElastoPlastic, dict(z_ba=2e-5), "z_ba = 2e-05: must be < Fc/sigma0 = 1e-05"),
        (fc.ElastoPlastic, dict(sigma0=2e5), "z_ba = 9e-06: must be < Fc/sigma0 = 5e-06"),
        (fc.ElastoPlastic, dict(z_ba=-1.0), "z_ba = -1: must be >= 0"),
        (fc.MaxwellSlip, dict(k=[1e4, 2e4]), "len(W) = 4: must equal len(k) = 2"),
        (fc.MaxwellSlip, dict(W=[0.5, -0.1, 0.3, 0.2]), r"W[1] = -0.1: must be > 0"),
        (fc.MaxwellSlip, dict(k=[], W=[]), "k: expected an array of 1 to 8 numbers"),
        (fc.MaxwellSlip, dict(k=np.ones(9), W=np.ones(9)), "k: expected an array of 1 to 8 numbers"),
        (fc.Gms, dict(alpha=[0.4, 0.4, 0.1, 0.05]), "sum(alpha) = 0.95: must be 1 (within 1e-6)"),
        (fc.Gms, dict(k=[1e4], alpha=[0.5, 0.5]), "len(alpha) = 2: must equal len(k) = 1"),
        (fc.Gms, dict(C=-3.0), "C = -3: must be > 0"),
        (fc.Gms, dict(Fs=0.9), "Fs = 0.9: must be >= Fc"),
    ],
)
def test_invalid_parameters_raise_valueerror_naming_the_field(cls, kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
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
                                     (fc.StickSlip, {}), (fc.Coulomb, dict(Fv=0.2)),
                                     (fc.ElastoPlastic, dict(z_ba=6.5e-6)), (fc.ElastoPlastic, dict(z_ba=0.0))])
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
    (fc.ElastoPlastic, {}, 3e-3, 1e-5),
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
    assert code == 2 and "known: coulomb, dahl, lugre, stick-slip, stribeck, elasto-plastic, maxwell-slip, gms" in err
    code, _, err = cli("curve", "gms", "--set", "alpha=0.5,0.6", "--out", tmp_path / "x.csv")
    assert code == 2 and err.strip() == "frictionctl: error: len(alpha) = 2: must equal len(k) = 4"
    code, _, err = cli("run", "coulomb-mass", "--set", "friction.model=gms", "--set", "friction.alpha=0.5,0.6",
                       "--out", tmp_path / "x.csv")
    assert code == 2 and err.strip() == "frictionctl: error: len(friction.alpha) = 2: must equal len(k) = 4"
    with pytest.raises(ValueError, match=re.escape("sum(friction.alpha) = 1.1: must be 1 (within 1e-6)")):
        fc.run("coulomb-mass", **{"friction.model": "gms", "friction.alpha": [0.5, 0.6], "friction.k": [1e4, 1e4]})
    code, _, err = cli("curve", "elasto-plastic", "--set", "z_ba=1e-4", "--out", tmp_path / "x.csv")
    assert code == 2 and err.strip() == "frictionctl: error: z_ba = 0.0001: must be < Fc/sigma0 = 1e-05"
    assert not (tmp_path / "x.csv").exists()


# ---- the multi-element models: states on the last axis --------------------------------------------

def gms_state(m, v, slipping):
    """A GMS state at velocity v: elements in `slipping` at 97 % of their level, the others stuck."""
    z = np.zeros(m.nz)
    s = np.sign(v)
    for i in range(m.elements):
        if i in slipping:
            z[2 * i], z[2 * i + 1] = 0.97 * s * m.alpha[i] * m.s(v), s
        else:
            z[2 * i] = -0.2 * m.alpha[i] + 0.01 * i
    return z


@pytest.mark.parametrize("cls, kw", [(fc.MaxwellSlip, {}), (fc.MaxwellSlip, dict(k=[3e4, 1e4], W=[0.3, 0.9], sigma2=0.2)),
                                     (fc.Gms, {}), (fc.Gms, dict(sigma1=60.0, ds=1.4))])
def test_element_partials_match_finite_differences(cls, kw):
    m = cls(**kw)
    for v in [-0.03, -1.1e-3, 4e-4, 2.5e-3]:
        if cls is fc.Gms:
            z = gms_state(m, v, {1, 3})
        else:
            z = 0.3 * np.asarray(m.W) * np.array([1, -1, 0.5, 0.2])[: m.elements]
        P = m.partials(z, v)
        hv = 1e-6 * abs(v)
        fd_v = (m.dz(z, v + hv) - m.dz(z, v - hv)) / (2 * hv)
        np.testing.assert_allclose(P["ddz_dv"], fd_v, rtol=1e-6, atol=1e-6 * np.abs(fd_v).max())
        fd_Fv = (m.force(z, v + hv) - m.force(z, v - hv)) / (2 * hv)
        assert P["dF_dv"] == pytest.approx(fd_Fv, rel=1e-5, abs=1e-6)
        for j in range(0, m.nz, 1 if cls is fc.MaxwellSlip else 2):  # GMS modes are not differentiated
            e = np.zeros(m.nz)
            e[j] = 1e-7
            col = (m.dz(z + e, v) - m.dz(z - e, v)) / 2e-7
            np.testing.assert_allclose(P["ddz_dz"][:, j], col, rtol=1e-6, atol=1e-9)
            assert P["dF_dz"][j] == pytest.approx((m.force(z + e, v) - m.force(z - e, v)) / 2e-7, rel=1e-6)


def test_element_models_broadcast_states_against_velocities():
    m = fc.Gms()
    v = np.array([-1e-3, 0.0, 2e-3])
    Z = np.stack([m.steady_state(x) for x in v])         # (3, 8)
    assert m.steady_state(v).shape == (3, 8)
    np.testing.assert_array_equal(m.steady_state(v), Z)
    np.testing.assert_allclose(m.force(Z, v), m.steady_force(v), rtol=1e-14)
    assert m.force(Z[None, :, :], np.array([[1e-3], [2e-3]])).shape == (2, 3)
    assert isinstance(m.force(Z[0], v[0]), float)
    P = m.partials(Z, v)
    assert P["ddz_dz"].shape == (3, 8, 8) and P["ddz_dv"].shape == (3, 8) and P["dF_dv"].shape == (3,)
    assert m.dz(Z, v).shape == (3, 8)
    with pytest.raises(ValueError, match=r"z must have shape \(\.\.\., 8\)"):
        m.force(np.zeros(4), 1e-3)
    with pytest.raises(ValueError, match="z must be finite"):
        m.force(np.full(8, np.nan), 1e-3)
    assert m.state_names == ["F1", "m1", "F2", "m2", "F3", "m3", "F4", "m4"]
    assert fc.MaxwellSlip(k=[1e4], W=[1.0]).nz == 1 and fc.MaxwellSlip.capacity == 8


def test_maxwell_slip_is_rate_independent_and_follows_its_virgin_curve():
    m = fc.MaxwellSlip()
    x = np.linspace(0, 4e-5, 401)
    _, F1 = m.displacement_response(x)                        # unit time steps
    _, F2 = m.displacement_response(x, t=np.linspace(0, 1e-3, 401))
    np.testing.assert_allclose(F1, F2, rtol=1e-14, atol=1e-15)
    virgin = np.minimum(np.multiply.outer(x, m.k), m.W).sum(axis=1)
    np.testing.assert_allclose(F1, virgin, rtol=1e-12, atol=1e-15)


def test_gms_response_matches_scipy_radau_with_events():
    # scipy integrates the exposed dz with the exposed partials, stopping at the roots of mode_roots
    # and re-deciding the modes with settle: an independent integrator of the same hybrid model.
    m = fc.Gms(k=[4e3, 2e3, 1e3], alpha=[0.5, 0.3, 0.2], C=30.0)
    vel = lambda t: 4e-3 * np.sin(2 * np.pi * t) + 1e-3 * np.cos(5.3 * t)
    T = 1.5
    t = np.linspace(0.0, T, 3001)
    z, F = m.response(t, vel(t), substeps=8)
    y, t0, ts, ys = np.zeros(m.nz), 0.0, [], []
    events = [lambda tt, yy, i=i: m.mode_roots(yy, vel(tt))[i] for i in range(m.elements)]
    for e in events:
        e.terminal, e.direction = True, -1
    while t0 < T:
        sol = solve_ivp(lambda tt, yy: m.dz(yy, vel(tt)), (t0, T), y, method="Radau", rtol=1e-10, atol=1e-12,
                        jac=lambda tt, yy: m.partials(yy, vel(tt))["ddz_dz"], events=events, dense_output=True)
        ts.append(sol.t)
        ys.append(sol.y.T)
        if sol.status == 0:
            break
        # scipy locates a root to within rounding on either side of it: step 1 ns past it (as CVODE
        # returns) before re-deciding the modes there
        te, ye, dt = sol.t[-1], sol.y[:, -1], 1e-9
        t0, y = te + dt, m.settle(ye + dt * m.dz(ye, vel(te)), vel(te + dt))
    tt, yy = np.concatenate(ts), np.concatenate(ys)
    forces = np.interp(t, tt, [m.force(yi, vel(ti)) for ti, yi in zip(tt, yy)])
    assert np.max(np.abs(F - forces)) < 2e-3 * np.abs(F).max()


def test_plants_carry_the_element_states_and_integrate_them():
    p = fc.CoulombMass(friction=fc.Gms())
    assert p.nx == 2 + 16 and p.nz == 16     # room for the build's capacity of 8 elements
    r = fc.integrate(p, None, np.linspace(0, 5, 501), u=2.0)
    assert r.stats["friction_mode_switches"] >= 4          # every element went into slip
    assert set(np.unique(r.y[3:10:2])) <= {-1.0, 0.0, 1.0}
    assert np.all(r.y[10:] == 0.0)                         # unused elements stay at zero
    tr = fc.simulate(fc.Loop(plant=p, controller=fc.NullController(), reference=fc.Constant(0.0),
                             disturbance=fc.Constant(2.0)), t_end=5.0, dt_out=0.01)
    np.testing.assert_allclose(tr["x1"][::100], r.y[0][::100], rtol=1e-4, atol=1e-6)
