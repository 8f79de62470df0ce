"""The behaviours that set the elasto-plastic, Maxwell-slip and GMS models apart from LuGre, as the
papers describe them (issue 20): no drift below break-away, return-point memory, the Stribeck curve
in steady sliding, frictional lag. The numbers docs/friction.md states are asserted here on the
windows it names."""

import numpy as np
import pytest

import frictionctl as fc

W = 2 * np.pi  # the drift test's forcing: 1 Hz


def drift_run(friction, cycles, peak):
    """A unit mass on a unit spring (coulomb-mass, no controller) under d(t) = peak (1 - cos 2 pi t) / 2:
    a force oscillating between 0 and `peak` for `cycles` periods, integrated by CVODE."""
    lp = fc.Loop(plant=fc.CoulombMass(friction=friction), controller=fc.NullController(),
                 reference=fc.Constant(0.0),
                 disturbance=fc.Constant(peak / 2) + fc.Sines(-peak / 2, W, np.pi / 2))
    tr = fc.simulate(lp, t_end=float(cycles), dt_out=0.01)
    t, x = tr["t"], tr["x1"]
    first, last = t <= 1.0, t >= cycles - 1.0
    return x[first], x[last]


def test_lugre_drifts_under_a_force_at_half_break_away():
    # Quasi-statically each cycle of a force 0 -> A -> 0 moves LuGre's body by
    # -(Fs / sigma0) ln(1 - A^2 / Fs^2) (creep while loading minus creep while unloading).
    m = fc.LuGre()
    peak = 0.5 * m.Fs
    first, last = drift_run(m, 1000, peak)
    drift = last.mean() - first.mean()
    per_cycle = -(m.Fs / m.sigma0) * np.log(1 - (peak / m.Fs) ** 2)
    assert 4.1e-3 < drift < 4.5e-3                            # docs: 4.3 mm in 1000 cycles
    assert drift == pytest.approx(1000 * per_cycle, rel=0.03)  # docs: the estimate 4.3 um per cycle
    assert drift > 300 * np.ptp(first)                        # docs: over 300 times the first cycle's range
    assert last.min() > first.max()                           # the body has left its first cycle's range


def test_elasto_plastic_stays_within_its_first_cycle():
    m = fc.ElastoPlastic()
    assert 0.5 * m.Fs < m.sigma0 * m.z_ba                     # the force stays in the elastic range
    first, last = drift_run(m, 1000, 0.5 * m.Fs)
    span = np.ptp(first)
    assert span > 0.9 * 0.5 * m.Fs / m.sigma0                 # the first cycle deflects elastically
    tol = 1e-5 * span                                         # the output's interpolation error
    assert first.min() - tol <= last.min() and last.max() <= first.max() + tol
    assert abs(last.mean() - first.mean()) < 1e-4 * span


def test_elasto_plastic_drifts_once_the_force_passes_its_elastic_limit():
    # The same test at 70 % of break-away, above sigma0 z_ba = 0.9 N: the bristle deforms plastically
    # every cycle and the body ratchets, far slower than LuGre's (0.43 mm in 100 cycles).
    m = fc.ElastoPlastic()
    assert 0.7 * m.Fs > m.sigma0 * m.z_ba
    first, last = drift_run(m, 100, 0.7 * m.Fs)
    assert last.mean() - first.mean() > 0.5 * np.ptp(first)
    assert last.mean() - first.mean() < 1e-5


def minor_loop_path(A, B, C, n=2000):
    """0 -> A -> -A -> A (the major loop), then down to B, up to C, down to B again (the minor loop),
    and on down to -A; x piecewise linear at 10 um/s. Returns x, t and the indices of the corners."""
    corners = [0.0, A, -A, A, B, C, B, -A]
    x = np.concatenate([np.linspace(a, b, n, endpoint=False) for a, b in zip(corners, corners[1:])] + [[-A]])
    idx = np.arange(len(corners)) * n
    t = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(x)) / 1e-5)])
    return x, t, idx


@pytest.mark.parametrize("model", [fc.MaxwellSlip(), fc.Gms(), fc.MaxwellSlip(k=[4e4, 9e3, 3e3], W=[0.2, 0.5, 0.9]),
                                   fc.Gms(k=[8e4, 2e4, 5e3], alpha=[0.5, 0.3, 0.2], C=5.0)],
                         ids=["maxwell-slip", "gms", "maxwell-slip-3", "gms-3"])
def test_minor_loops_close_at_their_turning_point(model):
    x, t, idx = minor_loop_path(2e-5, 5e-6, 1.4e-5)
    z, F = model.displacement_response(x, t)
    height = np.ptp(F)
    # back at B the force is where it was when the minor loop began (return-point memory)...
    assert abs(F[idx[6]] - F[idx[4]]) < 1e-12 * height
    # ...and on the way down it continues on the major branch it left (the minor loop is wiped out)
    down = slice(idx[1], idx[2])
    after = slice(idx[6], idx[7])
    F_major = np.interp(x[after], x[down][::-1], F[down][::-1])
    assert np.max(np.abs(F[after] - F_major)) < 1e-3 * height


def test_lugre_minor_loop_does_not_close():
    x, t, idx = minor_loop_path(2e-5, 5e-6, 1.4e-5)
    z, F = fc.LuGre().displacement_response(x, t)
    gap = abs(F[idx[6]] - F[idx[4]]) / np.ptp(F)
    assert 5e-3 < gap < 1.5e-2  # docs: misses by 0.8 % of the major loop's height


@pytest.mark.parametrize("model", [fc.Gms(), fc.Gms(Fc=0.7, Fs=2.1, vs=3e-3, ds=0.8, sigma2=1.1, C=50.0),
                                   fc.ElastoPlastic(), fc.ElastoPlastic(Fc=0.7, Fs=2.1, vs=3e-3, sigma2=1.1, z_ba=3e-6)])
def test_steady_sliding_reproduces_the_stribeck_curve(model):
    p = model.params
    curve = fc.Stribeck(Fc=p["Fc"], Fs=p["Fs"], vs=p["vs"], ds=p.get("ds", 2.0), Fv=p["sigma2"])
    for v in [-0.02, -4e-3, -1e-3, -2e-4, 1e-4, 5e-4, 1.5e-3, 6e-3, 0.05]:
        t = np.linspace(0.0, 10.0, 2001)  # constant speed for 10 s: every element slips, the force settles
        z, F = model.response(t, np.full_like(t, v))
        assert F[-1] == pytest.approx(curve.force(v), rel=1e-9)
    v = np.linspace(-0.01, 0.01, 101)
    np.testing.assert_allclose(model.steady_force(v), curve.force(v), rtol=1e-13)


def lag_loop(model, f, V=2e-3, vm=1e-3):
    """F at v = vm on the accelerating and the decelerating quarter of v(t) = V sin(2 pi f t), third
    period, and the element modes at the accelerating point."""
    w = 2 * np.pi * f
    t = np.linspace(0, 3 / f, 120001)
    v = V * np.sin(w * t)
    z, F = model.response(t, v, substeps=2)
    k0 = 80000
    tt, vv, FF, zz = t[k0:], v[k0:], F[k0:], z[k0:]
    ph = np.mod(w * tt, 2 * np.pi)
    acc = (ph > 1e-3) & (ph < np.pi / 2)
    dec = (ph > np.pi / 2) & (ph < np.pi - 1e-3)
    Fa = np.interp(vm, vv[acc], FF[acc])
    o = np.argsort(vv[dec])
    Fd = np.interp(vm, vv[dec][o], FF[dec][o])
    modes = zz[acc][np.argmin(np.abs(vv[acc] - vm)), 1::2]
    return Fa, Fd, modes


def test_gms_frictional_lag_loop_widens_with_frequency():
    m = fc.Gms()
    freqs = [0.05, 0.1, 0.2, 0.5]
    widths = []
    for f in freqs:
        Fa, Fd, modes = lag_loop(m, f)
        assert np.all(modes == 1.0)  # sliding (every element slips), not pre-sliding
        # accelerating: the force lags above the curve; decelerating: below it
        assert Fa > m.steady_force(1e-3) > Fd
        widths.append(Fa - Fd)
    assert np.all(np.diff(widths) > 0)
    assert 0.022 < widths[0] < 0.026   # docs: 0.024 N at 0.05 Hz
    assert 0.15 < widths[-1] < 0.17    # docs: 0.16 N at 0.5 Hz
    assert widths[1] / widths[0] == pytest.approx(2.0, rel=0.05)  # docs: proportional to f at low f
    # docs: above about 1 Hz the accelerating point is still in pre-sliding (not every element slips)
    assert not np.all(lag_loop(m, 1.0)[2] == 1.0)
    # the lag is the slip law's: a faster attraction (C x 10) narrows the loop about tenfold
    Fa, Fd, _ = lag_loop(fc.Gms(C=200.0), 0.1)
    assert (Fa - Fd) == pytest.approx(widths[1] / 10, rel=0.1)


@pytest.mark.parametrize("model", ["elasto-plastic", "maxwell-slip", "gms"])
def test_new_models_run_in_loop_descriptions_with_scaled_tolerances(model):
    tr = fc.run("coulomb-mass", **{"friction.model": model, "t_end": 60.0})
    assert np.all(np.isfinite(tr["x1"]))
    states = {"elasto-plastic": ["z"], "maxwell-slip": ["F1", "F2", "F3", "F4"],
              "gms": ["F1", "m1", "F2", "m2", "F3", "m3", "F4", "m4"]}[model]
    cols = list(tr)
    assert cols[3:3 + len(states)] == states and cols[3 + len(states)] == "r"  # none for unused elements
    atol, a = tr.solver["atol_per_state"], tr.solver["atol"]
    assert atol[0] == a
    if model == "elasto-plastic":
        assert atol[2] == pytest.approx(a * 1.5e-5)              # z's range Fs / sigma0
    else:
        assert atol[2] == pytest.approx(a * 0.375)               # element 1's force range, W_1 or alpha_1 Fs
    if model == "gms":
        assert tr.solver["friction_mode_switches"] > 0
        modes = np.concatenate([tr[c] for c in states if c.startswith("m")])
        assert set(np.unique(modes)) <= {-1.0, 0.0, 1.0}


@pytest.mark.parametrize("options", [dict(sample_time=1e-3), dict(integrator="rk4", dt=2e-5),
                                     dict(sample_time=1e-3, integrator="rk4", dt=2e-5)],
                         ids=["sampled-cvode", "rk4", "sampled-rk4"])
def test_gms_modes_switch_in_every_integration_path(options):
    ref = fc.run("coulomb-mass", **{"friction.model": "gms", "t_end": 20.0})
    tr = fc.run("coulomb-mass", **{"friction.model": "gms", "t_end": 20.0, **options})
    assert tr.solver["friction_mode_switches"] > 0
    modes = np.concatenate([tr[f"m{i}"] for i in range(1, 5)])
    assert set(np.unique(modes)) <= {-1.0, 0.0, 1.0}
    # the same motion (control is off until t = 50: the mass rocks in pre-sliding) to 1 % of its range
    assert np.max(np.abs(tr["x1"] - ref["x1"])) < 0.01 * np.ptp(ref["x1"])
