"""The F column of a trace is as accurate as the states (issue #13, item 3).

The trace's friction force of a model with a rate term (LuGre's sigma1 dz/dt, elasto-plastic's,
GMS's element damping) is computed from the integrator's interpolated dz/dt at the output time.
Evaluated from z instead, dz/dt = v - sigma0 |v| z / g(v) turns z's relative error (the
tolerance) into a force error sigma1 sigma0 |v| / g(v) times larger: about 1e8 at the motor's
speeds. Truth here: the same loop at rtol 1e-10 (CVODE's own error at that tolerance is far below
the differences measured), and the force recomputed from the trace's own z the old way.
"""

import numpy as np
import pytest

import frictionctl as fc


def lugre_of(name, **kw):
    params = dict(fc.describe(name, **kw)["parameters"])["friction"]
    p = {f["name"]: f["value"] for f in params}
    assert p["model"] == "lugre"
    return fc.LuGre(sigma0=p["sigma0"], sigma1=p["sigma1"], sigma2=p["sigma2"], Fc=p["Fc"], Fs=p["Fs"], vs=p["vs"],
                    vd=p["vd"])


def test_motor_friction_column_to_the_tolerance():
    tight = fc.run("induction-motor", rtol=1e-10, atol=1e-12)
    r = fc.run("induction-motor")
    fr = lugre_of("induction-motor")
    # ours: 1.1e-4 N m (7.6e-5 Fs), largest within a velocity reversal, where a shift of the
    # reversal by the solver's error moves the steep bristle transient
    new = np.max(np.abs(r.F - tight.F))
    assert new < 1.5e-4
    # from z, as the column was computed before: 0.013 N m (0.9 % of Fs; 0.08 N m before z had
    # its scaled atol), 115 times the error of the column now
    old = np.max(np.abs(fr.force(r.z, r.x2) - tight.F))
    assert old == pytest.approx(0.013, rel=0.2)
    assert old > 50 * new
    # the rate-based column follows the tolerance
    fine = fc.run("induction-motor", rtol=1e-8, atol=1e-10)
    assert np.max(np.abs(fine.F - tight.F)) < 5e-6


def test_motor_friction_column_sampled():
    # a sampled controller (CVODE restarts at every sample): the rate comes from the interpolant of
    # the step that ends at the output time, before the restart. (Here the steps are short enough
    # that z alone gives the force as accurately: 8.6e-5 N m either way.)
    kw = dict(sample_time=1e-3, t_end=20.0)
    tight = fc.run("induction-motor", rtol=1e-10, atol=1e-12, **kw)
    r = fc.run("induction-motor", **kw)
    fr = lugre_of("induction-motor")
    assert r.solver["mode"] == "sampled"
    assert np.max(np.abs(r.F - tight.F)) < 1e-4 * fr.Fs


@pytest.mark.parametrize("model", ["lugre", "elasto-plastic", "gms"])
def test_friction_column_of_the_rate_models_on_the_motor(model):
    kw = dict(friction={"model": model}, t_end=20.0)
    tight = fc.run("induction-motor", rtol=1e-10, atol=1e-12, **kw)
    r = fc.run("induction-motor", **kw)
    # measured 6e-5 (elasto-plastic) to 3e-4 (gms) of the largest force, within reversals
    assert np.max(np.abs(r.F - tight.F)) < 2e-4 * np.max(np.abs(tight.F))
