"""Controllers from Python: construction and validation, the sampled form in a user's own loop, and
the continuous form under scipy's integrator (an independent solver)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import frictionctl as fc


def coulomb_mass(x, u, Fc=0.5, smooth=False):
    """x0' = x1, x1' = -Fc sign(x1) + u (tanh(x1/0.05) when smooth)."""
    v = x[1]
    s = np.tanh(v / 0.05) if smooth else float(np.sign(v))
    return np.array([v, -Fc * s + u])


def run_sampled(ctrl, x0, t_end, dt, sub=1, ref=lambda t: (0.3 * np.sin(0.5 * t), 0.15 * np.cos(0.5 * t)), **kw):
    """The user's loop: step the controller, hold u, integrate the plant with RK4 substeps."""
    x = np.array(x0, float)
    ctrl.reset(x[: ctrl.ny], ref(0.0)[0])
    n = int(round(t_end / dt))
    ts, xs, us = np.empty(n), np.empty((n, len(x))), np.empty(n)
    h = dt / sub
    for k in range(n):
        t = k * dt
        r, dr = ref(t)
        u = ctrl.step(x[: ctrl.ny], r, dr, dt=dt)
        ts[k], xs[k], us[k] = t, x, u
        for _ in range(sub):
            k1 = coulomb_mass(x, u, **kw)
            k2 = coulomb_mass(x + h / 2 * k1, u, **kw)
            k3 = coulomb_mass(x + h / 2 * k2, u, **kw)
            k4 = coulomb_mass(x + h * k3, u, **kw)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, xs, us


def test_cascade_defaults_are_the_chapters_gains():
    c = fc.Cascade()
    assert c.n_loops == 2 and c.ny == 2 and c.nc == 4
    np.testing.assert_array_equal(c.delta1, [25.0, 10.0])
    np.testing.assert_array_equal(c.delta2, [2.3, 1.0])
    assert c.params["observer"] is True
    assert repr(c).startswith("Cascade(delta1=[25.0,10.0], delta2=[2.3,1.0]")


def test_cascade_loop_count_from_lists_or_n_loops():
    assert fc.Cascade(delta1=[25, 10, 100], delta2=[2.3, 1, 10]).n_loops == 3
    c = fc.Cascade(n_loops=1, p=3)  # a scalar per-loop gain applies to every loop
    assert c.n_loops == 1 and c.nc == 2
    np.testing.assert_array_equal(c.p, [3.0])
    np.testing.assert_array_equal(fc.Cascade(n_loops=3, g=2.0).g, [2.0, 2.0, 2.0])
    with pytest.raises(ValueError, match="delta2: expected 2 values"):
        fc.Cascade(delta1=[25, 10], delta2=[2, 1, 1])
    with pytest.raises(ValueError, match="n_loops = 4: must be 1, 2 or 3"):
        fc.Cascade(n_loops=4)
    with pytest.raises(ValueError, match="^n_loops = 0: must be 1, 2 or 3$"):  # not "unset": that is None
        fc.Cascade(n_loops=0)
    with pytest.raises(ValueError, match="^the gains give 4 loops: a cascade has 1, 2 or 3$"):
        fc.Cascade(delta1=[1, 2, 3, 4])


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: fc.Cascade(delta2=[30, 1]), r"delta1\[0\] = 25: must be > delta2 30"),
        (lambda: fc.Cascade(**{"lambda": [5, 0]}), r"lambda\[1\] = 0: must be > 0"),
        (lambda: fc.Cascade(p=[2, 1]), r"p\[1\] = 1: must be > 1"),
        (lambda: fc.Cascade(g=[0, 1]), r"g\[0\] = 0: must be nonzero"),
        (lambda: fc.Cascade(u_min=5, u_max=-5), r"u_max = -5: must be > u_min"),
        (lambda: fc.Twisting(r1=1, r2=2), r"r1 = 1: must be > r2 2"),
        (lambda: fc.SuperTwisting(k1=-1), r"k1 = -1: must be > 0"),
        (lambda: fc.Pid(ki=-1), r"ki = -1: must be >= 0"),
        (lambda: fc.Switcher(fc.NullController(2), fc.Cascade(), t_switch=-1), r"t_switch = -1: must be >= 0"),
    ],
)
def test_invalid_gains_rejected_by_name(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_unknown_names_and_bad_shapes():
    with pytest.raises(KeyError, match="did you mean 'delta1'"):
        fc.Cascade(delta11=[1, 2])
    c = fc.Cascade()
    with pytest.raises(ValueError, match="y: expected 2 values"):
        c.step([0.0, 0.0, 0.0], 0.0, dt=1e-3)
    with pytest.raises(ValueError, match="dt = .*must be > 0"):
        c.step([0.0, 0.0], 0.0, dt=0.0)
    with pytest.raises(TypeError, match="unsupported pair"):
        fc.Switcher(fc.Twisting(), fc.Cascade(n_loops=3))


def test_sampled_cascade_in_a_python_loop_tracks_despite_coulomb_friction():
    ts, xs, us = run_sampled(fc.Cascade(), [0.2, 0.0], 20.0, 1e-3)
    err = xs[:, 0] - 0.3 * np.sin(0.5 * ts)
    assert abs(err[0]) > 0.15
    assert np.max(np.abs(err[ts > 10])) < 0.005
    off = fc.Cascade(observer=False)
    ts2, xs2, _ = run_sampled(off, [0.2, 0.0], 20.0, 1e-3)
    err2 = xs2[:, 0] - 0.3 * np.sin(0.5 * ts2)
    assert np.sqrt(np.mean(err2[ts2 > 10] ** 2)) > 1.4 * np.sqrt(np.mean(err[ts > 10] ** 2))


def test_continuous_form_under_scipy_matches_the_sampled_form_as_dt_shrinks():
    c = fc.Cascade()
    ref = lambda t: (0.3 * np.sin(0.5 * t), 0.15 * np.cos(0.5 * t))

    def rhs(t, z):
        x, xc = z[:2], z[2:]
        r, dr = ref(t)
        u, dxc = c.evaluate(t, xc, x, r, dr)
        return np.concatenate([coulomb_mass(x, u, smooth=True), dxc])

    z0 = np.concatenate([[0.2, 0.0], c.initial_state([0.2, 0.0], 0.0)])
    grid = np.arange(0.0, 5.0, 0.02)
    sol = solve_ivp(rhs, (0.0, 5.0), z0, method="RK45", t_eval=grid, rtol=1e-9, atol=1e-11, max_step=1e-2)
    assert sol.success
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        ts, xs, _ = run_sampled(fc.Cascade(), [0.2, 0.0], 5.0, dt, sub=2, smooth=True)
        idx = np.round(grid / dt).astype(int)
        errs.append(np.max(np.abs(xs[idx, 0] - sol.y[0])))
    assert errs[1] < 0.6 * errs[0] and errs[2] < 0.6 * errs[1]
    assert errs[2] < 3e-3


def test_single_loop_observer_estimate_lags_the_true_uncertainty():
    # y' = eta(t) + u, eta(t) = 2 sin(t): the loop's eta estimate follows eta through 1/(1 + s/lambda)
    lam = 20.0
    c = fc.Cascade(n_loops=1, delta1=[10], delta2=[1], **{"lambda": [lam]})
    dt, y = 1e-3, 0.1
    c.reset([y], 0.0)
    ts, etas = [], []
    for k in range(int(10 / dt)):
        t = k * dt
        u = c.step([y], 0.0, 0.0, dt=dt)
        ts.append(t)
        etas.append(c.last_output["eta"][0])
        # exact integration of y' = 2 sin(t) + u over the hold
        y += 2 * (np.cos(t) - np.cos(t + dt)) + u * dt
    ts, etas = np.array(ts), np.array(etas)
    lagged = 2 * lam * (lam * np.sin(ts) - np.cos(ts)) / (lam**2 + 1)  # steady first-order lag of 2 sin t
    late = ts > 3
    np.testing.assert_allclose(etas[late], lagged[late], atol=5e-3)
    assert np.max(np.abs(etas[late] - 2 * np.sin(ts[late]))) > 0.05  # and it is a lag, not the value


def test_switcher_turns_control_on_without_a_bump():
    sw = fc.Switcher(fc.NullController(2), fc.Cascade(), t_switch=5.0)
    assert sw.switch_time == 5.0 and sw.nc == 4
    ts, xs, us = run_sampled(sw, [0.2, 0.0], 25.0, 1e-3)
    assert sw.switched and sw.last_switch_bumpless
    assert np.all(us[ts < 5.0 - 1e-9] == 0.0)
    k = np.searchsorted(ts, 5.0 - 1e-9)
    assert abs(us[k]) < 1e-9  # first IHOSMC sample continues from u = 0
    assert abs(us[k + 50]) > 1e-3  # and then acts
    err = xs[:, 0] - 0.3 * np.sin(0.5 * ts)
    assert np.max(np.abs(err[ts > 20])) < 0.01


def test_switcher_continuous_on_switch_matches_the_previous_output():
    tw = fc.Twisting(r1=4, r2=2)
    sw = fc.Switcher(tw, fc.Cascade(), t_switch=15.0)
    xc = sw.initial_state([0.1, -0.2], 0.0)
    y, r, dr = [0.1, -0.2], 0.05, 0.1
    u_before, _ = sw.evaluate(14.999, xc, y, r, dr)
    ok, xc2 = sw.on_switch(15.0, xc, y, r, dr)
    u_after, _ = sw.evaluate(15.0, xc2, y, r, dr)
    assert ok and u_after == pytest.approx(u_before, abs=1e-12)
    assert sw.details(15.0, xc2, y, r, dr)["second"] is True


@pytest.mark.parametrize("make", [lambda: fc.Twisting(r1=4, r2=2), fc.SuperTwisting, fc.Pid])
def test_baselines_track_in_a_python_loop(make):
    ts, xs, _ = run_sampled(make(), [0.2, 0.0], 12.0, 1e-3)
    err = xs[:, 0] - 0.3 * np.sin(0.5 * ts)
    assert np.max(np.abs(err[ts > 8])) < 0.05


def test_every_public_control_name_has_a_docstring():
    for name in ["Cascade", "NullController", "Twisting", "SuperTwisting", "Pid", "Switcher"]:
        cls = getattr(fc, name)
        assert cls.__doc__ and len(cls.__doc__) > 40
        for meth in ["evaluate", "step", "reset", "initial_state", "details", "match_output"]:
            assert getattr(cls, meth).__doc__
