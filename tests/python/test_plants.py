"""The plant classes from Python: parameters, friction models, deriv/jacobian, errors."""
import numpy as np
import pytest

import frictionctl as fc

PLANTS = [fc.InductionMotor, fc.CoulombMass, fc.Pendulum, fc.Maglev]


@pytest.mark.parametrize("cls", PLANTS)
def test_defaults_repr_and_shapes(cls):
    p = cls()
    assert repr(p).startswith(cls.__name__ + "(")
    assert p.name in ("induction-motor", "coulomb-mass", "pendulum", "maglev")
    x0 = p.initial_state()
    assert x0.shape == (p.nx,)
    assert p.deriv(x0).shape == (p.nx,)
    assert p.jacobian(x0, u=1.0).shape == (p.nx, p.nx)
    assert p.nominal_gains().shape == (p.n_chain,)
    assert isinstance(p.params, dict) and p.params
    assert cls.__doc__ and "Parameters" in cls.__doc__


def test_motor_gains_and_parameters():
    m = fc.InductionMotor(J=0.02, K_T=0.5, b=20.0)
    np.testing.assert_allclose(m.nominal_gains(), [1.0, 0.5 / 0.02, 20.0])
    assert m.J == 0.02 and m.params["K_T"] == 0.5
    assert "friction=LuGre(" in repr(m)


@pytest.mark.parametrize("friction, nz", [(fc.LuGre(), 1), (fc.Dahl(), 1), (fc.Coulomb(), 0), (fc.Stribeck(), 0),
                                          (fc.StickSlip(), 0)])
def test_motor_friction_is_one_argument(friction, nz):
    m = fc.InductionMotor(friction=friction)
    assert m.nz == nz and m.nx == 3 + nz
    assert type(m.friction) is type(friction)
    assert m.friction.params == friction.params
    assert f"friction={type(friction).__name__}(" in repr(m)


def test_mass_default_friction_is_coulomb_with_stiction():
    m = fc.CoulombMass()
    assert isinstance(m.friction, fc.Coulomb) and m.nx == 2
    # stuck: the friction balances u - alpha x1 below Fs, so nothing accelerates
    x = np.array([0.2, 0.0])
    assert m.deriv(x, u=1.0)[1] == 0.0
    assert m.friction_force(x, u=1.0) == pytest.approx(1.0 - 0.2)
    # above Fs = 1.5 it breaks away with (f - Fs)/m at the first instant
    assert m.deriv(x, u=2.0 + 0.2)[1] == pytest.approx(2.0 - 1.5)


@pytest.mark.parametrize("cls", PLANTS)
def test_jacobian_matches_central_differences(cls):
    p = cls()
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = p.initial_state() + rng.normal(size=p.nx) * 0.5
        x[1] = 0.5 + abs(x[1])  # away from the friction kinks at zero velocity
        if cls is fc.InductionMotor:
            x[3] = 3e-6
        J = p.jacobian(x, u=0.4, d=0.1)
        Jfd = np.empty_like(J)
        for k in range(p.nx):
            h = 1e-6 * (1 + abs(x[k]))
            e = np.zeros(p.nx)
            e[k] = h
            Jfd[:, k] = (p.deriv(x + e, 0.4, 0.1) - p.deriv(x - e, 0.4, 0.1)) / (2 * h)
        # entry by entry: FD round-off grows with the row's largest (stiff) entry
        row = np.abs(Jfd).max(axis=1, keepdims=True)
        assert np.all(np.abs(J - Jfd) <= 1e-4 * np.abs(Jfd) + 1e-9 * row + 1e-9)


@pytest.mark.parametrize(
    "cls, kwargs, exc, message",
    [
        (fc.InductionMotor, dict(J=0.0), ValueError, "J = 0: must be > 0"),
        (fc.InductionMotor, dict(Jj=1.0), KeyError, "did you mean 'J'"),
        (fc.CoulombMass, dict(m=-1.0), ValueError, "m = -1: must be > 0"),
        (fc.Pendulum, dict(l=float("nan")), ValueError, "l = nan: must be finite"),
        (fc.Maglev, dict(mu1=1.0), ValueError, "mu1 = 1: must be < 1"),
        (fc.Maglev, dict(eps=0.0), ValueError, "eps = 0: must be > 0"),
        (fc.InductionMotor, dict(friction=3), TypeError, "friction must be a frictionctl friction model"),
    ],
)
def test_bad_parameters_name_the_field(cls, kwargs, exc, message):
    with pytest.raises(exc, match=message):
        cls(**kwargs)


def test_deriv_checks_the_state_size():
    with pytest.raises(ValueError, match="x must be a 1-D array of 4 states"):
        fc.InductionMotor().deriv([0.0, 1.0])


def test_maglev_hysteresis_switch_vectorised():
    g = fc.Maglev(mu1=0.3, mu2=0.1, eps=0.02)
    v = np.array([-1.0, -0.02, -0.01, 0.0, 0.01, 0.02, 1.0])
    np.testing.assert_allclose(g.hysteresis(v), [-0.1, -0.1, -0.0, 0.1, 0.2, 0.3, 0.3], atol=1e-15)
    # larger force while the gap shrinks than while it grows, at the same gap
    assert g.levitation_force(0.5, -1.0) > g.levitation_force(0.5, 1.0)


def test_chained_plant_reproduces_the_pendulum():
    pend = fc.Pendulum(m=1.2, l=0.9, x10=1.0)  # swings for the whole run (no Coulomb sticking)
    J = pend.inertia
    assert J == pytest.approx(1.2 * 0.9**2)
    chain = fc.ChainedPlant(
        lambda x, d: [0.0, -pend.g * np.sin(x[0]) / pend.l - (pend.v_s * x[1] + pend.p_s * np.sign(x[1])) / J + d],
        lambda x: [1.0, 1.0 / J], n=2, x0=pend.initial_state())
    assert chain.nx == 2 and chain.n_chain == 2 and chain.name == "chained"
    np.testing.assert_allclose(chain.nominal_gains(), pend.nominal_gains())
    x = np.array([0.4, -0.9])
    np.testing.assert_allclose(chain.deriv(x, 0.3, 0.2), pend.deriv(x, 0.3, 0.2), rtol=1e-14)
    np.testing.assert_allclose(chain.jacobian(x, 0.3, 0.2), pend.jacobian(x, 0.3, 0.2), rtol=1e-6, atol=1e-8)
    t = np.linspace(0, 3, 31)
    yc = fc.integrate(chain, None, t, u=0.1, rtol=1e-10, atol=1e-12).y
    yp = fc.integrate(pend, None, t, u=0.1, rtol=1e-10, atol=1e-12).y
    np.testing.assert_allclose(yc, yp, atol=1e-7)


def test_chained_plant_checks_its_callables():
    with pytest.raises(ValueError, match="j = 3: must be in"):
        fc.ChainedPlant(lambda x, d: x, lambda x: x, n=2, j=3)
    with pytest.raises(TypeError, match="f must be callable"):
        fc.ChainedPlant(1.0, lambda x: x, n=2)
    bad = fc.ChainedPlant(lambda x, d: [0.0], lambda x: [1.0, 1.0], n=2)
    with pytest.raises(ValueError, match=r"f\(x, d\) must return a sequence of 2 numbers"):
        bad.deriv([0.0, 0.0])
