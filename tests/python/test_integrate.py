"""fc.integrate: methods, inputs, statistics and the documented errors."""
import re

import numpy as np
import pytest

import frictionctl as fc


def decay_plant(k=0.4):
    """x1' = x2, x2' = -k x2 + u: for u = 0 and x0 = (0, 1), x2 = exp(-k t), x1 = (1 - exp(-k t))/k."""
    return fc.ChainedPlant(lambda x, d: [0.0, -k * x[1] + d], lambda x: [1.0, 1.0], n=2, x0=[0.0, 1.0])


def exact_decay(t, k=0.4):
    """Shape (2, nt): one row per state, as IntegrationResult.y."""
    return np.vstack([(1 - np.exp(-k * t)) / k, np.exp(-k * t)])


def test_cvode_returns_named_result_states_as_rows():
    t = np.linspace(0, 5, 51)
    res = fc.integrate(decay_plant(), None, t, rtol=1e-10, atol=1e-12)
    assert isinstance(res, fc.IntegrationResult)
    np.testing.assert_array_equal(res.t, t)
    assert res.y.shape == (2, 51)  # (nx, nt), as scipy's solve_ivp
    np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-8)
    assert res.time is res.t and res.states is res.y  # python-control's names
    np.testing.assert_array_equal(res.inputs, np.zeros(51))
    stats = res.stats
    for key in ("steps", "rhs_evals", "lin_rhs_evals", "jac_evals", "err_test_fails", "nonlin_conv_fails", "last_step"):
        assert key in stats
    assert stats["steps"] > 0 and stats["method"] == "cvode-bdf"


def test_rk4_converges_at_fourth_order():
    t = np.linspace(0, 5, 6)
    errs = []
    for h in (0.2, 0.1, 0.05):
        res = fc.integrate(decay_plant(), None, t, method="rk4", max_step=h)
        assert res.stats["steps"] == round(5 / h)
        errs.append(np.abs(res.y - exact_decay(t)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    np.testing.assert_allclose(orders, 4.0, atol=0.1)


def test_adams_and_bdf_agree_with_exact_solution():
    t = np.linspace(0, 5, 11)
    for lmm in ("adams", "bdf"):
        res = fc.integrate(decay_plant(), None, t, lmm=lmm, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-8)
        assert res.stats["method"] == "cvode-" + lmm


def test_inputs_number_array_and_callable_agree():
    m = fc.CoulombMass(alpha=0.0)
    t = np.linspace(0, 2, 201)
    u_values = 3.0 + 0.0 * t
    a = fc.integrate(m, None, t, u=3.0, rtol=1e-10, atol=1e-12)
    b = fc.integrate(m, None, t, u=u_values, rtol=1e-10, atol=1e-12)
    c = fc.integrate(m, None, t, u=lambda tt, x: 3.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(b.y, a.y, atol=1e-12)
    np.testing.assert_allclose(c.y, a.y, atol=1e-9)
    assert c.stats["jacobian"] == "difference-quotient"  # a callable may depend on x
    # (3 - Fc) t^2 / 2 with Fc = 1, m = 1
    np.testing.assert_allclose(a.y[0], t**2, atol=1e-8)
    for res in (a, b, c):  # the input at the output times, whichever way it was given
        np.testing.assert_array_equal(res.inputs, u_values)


def test_array_input_is_linearly_interpolated():
    # x'' = u(t) with u sampled from a ramp: linear interpolation is exact, x = t^3/6
    plant = fc.ChainedPlant(lambda x, d: [0.0, 0.0], lambda x: [1.0, 1.0], n=2)
    t = np.linspace(0, 2, 5)
    res = fc.integrate(plant, None, t, u=t.copy(), rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(res.y[0], t**3 / 6, atol=1e-8)


def test_per_state_atol_and_x0():
    m = fc.InductionMotor()
    t = np.linspace(0, 0.5, 11)
    y = fc.integrate(m, [0.1, 0.0, 0.0, 0.0], t, u=6.0, atol=[1e-8, 1e-8, 1e-8, 1e-12]).y
    assert y[0, 0] == 0.1 and y[1, -1] > 0
    with pytest.raises(ValueError, match="atol has 2 components: the plant has 4 states"):
        fc.integrate(m, None, t, atol=[1e-8, 1e-8])
    with pytest.raises(ValueError, match="x0 must be a 1-D array of 4 states"):
        fc.integrate(m, [0.0, 0.0], t)


def test_nan_rhs_is_reported_with_its_time():
    t = np.linspace(0, 2, 21)
    with pytest.raises(fc.IntegrationError, match=r"right-hand side returned NaN at t=1\.5"):
        fc.integrate(decay_plant(), None, t, u=lambda tt, x: np.nan if tt > 1.5 else 0.0)


def test_impossible_tolerance_is_reported():
    with pytest.raises(fc.IntegrationError, match="CV_TOO_MUCH_ACC: tolerance too small"):
        fc.integrate(decay_plant(), None, np.linspace(0, 1, 3), rtol=1e-30, atol=1e-300)


def test_step_budget_errors():
    t = np.linspace(0, 10, 3)
    with pytest.raises(ValueError, match="max_steps = 0: must be >= 1"):
        fc.integrate(decay_plant(), None, t, max_steps=0)
    with pytest.raises(fc.IntegrationError, match=r"at t=.*CV_TOO_MUCH_WORK: too much work"):
        fc.integrate(fc.InductionMotor(), None, t, u=6.0, max_steps=5)
    assert issubclass(fc.IntegrationError, RuntimeError)


def test_python_exception_in_an_input_propagates():
    def u(tt, x):
        raise ZeroDivisionError("from u")

    with pytest.raises(ZeroDivisionError, match="from u"):
        fc.integrate(decay_plant(), None, np.linspace(0, 1, 3), u=u)
    for method in ("rodas4", "dopri5", "rk4"):  # through the difference Jacobian too (rodas4)
        with pytest.raises(ZeroDivisionError, match="from u"):
            fc.integrate(decay_plant(), None, np.linspace(0, 1, 3), u=u, method=method)


def test_rk4_blow_up_is_an_error_not_garbage():
    # the stiff LuGre motor needs steps far below 1e-3 for explicit RK4
    with pytest.raises(fc.IntegrationError, match="RK4 state became non-finite"):
        fc.integrate(fc.InductionMotor(), None, np.linspace(0, 1, 11), u=6.0, method="rk4", max_step=1e-3)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(method="euler"), "method = 'euler': must be 'cvode', 'dop853', 'dopri5', 'rodas4' or 'rk4'"),
        (dict(lmm="rk"), "lmm = 'rk': must be 'bdf' or 'adams'"),
        (dict(jacobian="yes"), "jacobian = 'yes'"),
        (dict(rtol=-1.0), r"rtol = -1: must be in \[0, 1\)"),
        (dict(t=[0.0, 1.0, 1.0]), "t must be strictly increasing"),
        (dict(u=[1.0, 2.0]), "u as an array must have the shape of t"),
        (dict(kernels="blas"), "kernels = 'blas': must be 'eigen' or 'sundials'"),
        (dict(jac_eval_frequency=0), "jac_eval_frequency = 0: must be >= 1"),
    ],
)
def test_bad_options_raise_value_error(kwargs, message):
    args = dict(t=np.linspace(0, 1, 5))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        fc.integrate(decay_plant(), None, **args)


def test_not_a_plant():
    with pytest.raises(TypeError, match="expected a frictionctl plant"):
        fc.integrate(fc.LuGre(), None, [0.0, 1.0])


def test_jac_eval_frequency_reaches_cvode():
    # CVODE re-evaluates the Jacobian at most every jac_eval_frequency steps (and only at a linear
    # solver setup): reusing it for 1 step must take more evaluations than reusing it for 51.
    t = np.linspace(0.0, 5.0, 51)
    often = fc.integrate(fc.InductionMotor(), None, t, u=6.0, d=0.8, jac_eval_frequency=1).stats
    rarely = fc.integrate(fc.InductionMotor(), None, t, u=6.0, d=0.8, jac_eval_frequency=51).stats
    assert often["jac_evals"] > 1.5 * rarely["jac_evals"]
    assert often["jac_evals"] <= often["lin_setups"]


def test_tuple_unpacking_still_works_with_a_deprecation_warning():
    t = np.linspace(0, 5, 11)
    res = fc.integrate(decay_plant(), None, t)
    with pytest.warns(DeprecationWarning, match=r"use res\.t, res\.y \(shape \(nx, nt\)\) and res\.stats"):
        tt, x, stats = res
    assert tt is res.t and stats is res.stats
    assert x.shape == (11, 2)  # the old layout: one row per output time
    np.testing.assert_array_equal(x, res.y.T)
    with pytest.warns(DeprecationWarning):
        assert res[2] is res.stats


def test_callable_input_is_evaluated_on_the_returned_states():
    m = fc.CoulombMass(alpha=0.0)
    t = np.linspace(0, 1, 11)
    res = fc.integrate(m, None, t, u=lambda tt, x: 2.0 + x[1])
    np.testing.assert_allclose(res.inputs, 2.0 + res.y[1], rtol=0, atol=0)


def test_dop853_matches_the_exact_solution_and_reports_its_work():
    t = np.linspace(0, 5, 11)
    res = fc.integrate(decay_plant(), None, t, method="dop853", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-9)
    st = res.stats
    assert st["method"] == "dop853" and st["accepted"] >= 1
    assert st["rhs_evals"] >= 12 * st["accepted"]
    # per-state atol is used, and a wrong length is refused
    res2 = fc.integrate(decay_plant(), None, t, method="dop853", atol=[1e-12, 1e-12], rtol=1e-10)
    np.testing.assert_allclose(res2.y, res.y, atol=1e-12)
    with pytest.raises(ValueError, match="atol has 3 components: the plant has 2 states"):
        fc.integrate(decay_plant(), None, t, method="dop853", atol=[1e-9] * 3)


def test_dopri5_matches_the_exact_solution_and_reports_its_work():
    t = np.linspace(0, 5, 11)
    res = fc.integrate(decay_plant(), None, t, method="dopri5", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-9)
    st = res.stats
    assert st["method"] == "dopri5" and st["accepted"] >= 1
    assert st["rhs_evals"] == 6 * st["steps"] + 2  # FSAL: 6 a step, 2 for the start, none for outputs
    with pytest.raises(fc.IntegrationError, match=r"dopri5: the system became stiff at t = .*> 3\.25 .*"
                                                  r"use method='cvode'"):
        fc.integrate(fc.InductionMotor(), None, np.linspace(0, 1, 11), u=6.0, d=0.8, method="dopri5")


def test_rodas4_matches_the_exact_solution_and_refuses_cvodes_own_options():
    t = np.linspace(0, 5, 11)
    res = fc.integrate(decay_plant(), None, t, method="rodas4", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-9)
    st = res.stats
    assert st["method"] == "rodas4" and st["jac_evals"] == st["accepted"] >= 1
    # a ChainedPlant's Jacobian is central differences of its f and g: 2 nx calls each, counted
    assert st["jacobian"] == "central-difference" and st["jac_rhs_evals"] == 4 * st["jac_evals"]
    assert st["total_rhs_evals"] == st["rhs_evals"] + st["jac_rhs_evals"]
    for opt in (dict(lmm="adams"), dict(kernels="eigen"), dict(jac_eval_frequency=5)):
        with pytest.raises(ValueError, match=rf"^{next(iter(opt))} applies to method = 'cvode' only, not method = "
                                             r"'rodas4'; drop it$"):
            fc.integrate(decay_plant(), None, t, method="rodas4", **opt)
    with pytest.raises(ValueError, match=r"^jacobian applies to method = 'cvode' or 'rodas4' only, not method = 'rk4'"):
        fc.integrate(decay_plant(), None, t, method="rk4", jacobian="dq")


def test_rodas4_with_a_state_feedback_input_takes_a_difference_jacobian():
    # d = -x1 on the decay plant: x1'' + k x1' + x1 = 0, against scipy's DOP853 at tight tolerances
    from scipy.integrate import solve_ivp
    t = np.linspace(0, 10, 101)
    res = fc.integrate(decay_plant(), None, t, u=0.0, d=lambda tt, x: -x[0], method="rodas4", rtol=1e-9, atol=1e-12)
    ref = solve_ivp(lambda tt, y: [y[1], -0.4 * y[1] - y[0]], (0, 10), [0.0, 1.0], method="DOP853", t_eval=t,
                    rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.y, ref.y, atol=1e-7)
    # forward differences, n calls each: f at the step's start is RODAS's own, except on the first
    # step, whose f the first-step guess took
    assert res.stats["jacobian"] == "difference-quotient"
    assert res.stats["jac_rhs_evals"] == 2 * res.stats["jac_evals"] + 1
    # a RODAS failure names its status and does not send a stiff solver to CVODE
    with pytest.raises(fc.IntegrationError, match=r"^rodas4: too much work at t = [0-9.e-]+: 2 steps \(max_steps\) did "
                                                  r"not reach the next output at t = 0\.1 \(next step [0-9.e-]+\); "
                                                  r"raise max_steps$"):
        fc.integrate(decay_plant(), None, t, d=lambda tt, x: -x[0], method="rodas4", rtol=1e-12, atol=1e-14,
                     max_steps=2)


def test_dop853_on_the_stiff_motor_says_so():
    with pytest.raises(fc.IntegrationError, match=r"dop853: the system became stiff at t = .*use method='cvode'"):
        fc.integrate(fc.InductionMotor(), None, np.linspace(0, 1, 11), u=6.0, d=0.8, method="dop853")


def test_dop853_out_of_steps_names_the_budget_and_the_next_output():
    # 3 steps cannot cover an output interval of 1 s at rtol 1e-10: the message says how many
    # steps were allowed, where it stopped and which output it was heading for
    t = np.linspace(0, 5, 6)
    with pytest.raises(fc.IntegrationError,
                       match=r"dop853: too much work at t = [0-9.e-]+: 3 steps \(max_steps\) did not reach "
                             r"the next output at t = 1 \(next step [0-9.e-]+\); raise max_steps, or use "
                             r"method='cvode' if the system is stiff") as err:
        fc.integrate(decay_plant(), None, t, method="dop853", rtol=1e-10, atol=1e-12, max_steps=3)
    stopped = float(re.search(r"at t = ([0-9.e-]+):", str(err.value)).group(1))
    assert 0.0 < stopped < 1.0


def test_dop853_python_exception_in_an_input_propagates():
    def u(t, x):
        if t > 0.5:
            raise KeyError("from the input")
        return 1.0

    with pytest.raises(KeyError, match="from the input"):
        fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1, 5), u=u, method="dop853")


@pytest.mark.parametrize("kwargs, message", [
    (dict(atol=0.0), r"^atol = 0: must be a finite number > 0 \(or an array of them, one per state\)$"),
    (dict(atol=[1e-9, 0.0]), r"^atol\[1\] = 0: must be a finite number > 0$"),
    (dict(method="rk4", max_step=1e-12), r"^max_step = 1e-12: 1e\+12 RK4 steps over t; must be >= \(t\[-1\] - t\[0\]\) / 1e10"),
    (dict(atol=[]), r"^atol must be a number or a 1-D array \(one per state\)$"),
])
def test_tolerances_and_the_rk4_step_are_refused_before_a_run(kwargs, message):
    # atol = 0 divided the error of a state at 0 by 0 (CVODE: CV_ILL_INPUT); a max_step of 1e-12
    # made RK4 take 1e12 steps with nothing to stop it
    with pytest.raises(ValueError, match=message):
        fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1, 11), u=2.0, **kwargs)


def test_rk4_names_an_input_that_returned_nan():
    with pytest.raises(fc.IntegrationError, match=r"^u returned nan at t=0\.3.*, at a finite state; RK4 stopped$"):
        fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1, 11), u=lambda t, x: np.nan if t >= 0.3 else 1.0,
                     method="rk4")


def test_an_unknown_option_is_named_in_one_line():
    with pytest.raises(TypeError, match=r"^integrate\(\) got an unexpected keyword argument 'rtoll' \(did you mean "
                                        r"'rtol'\?\); its options: method, rtol, atol, max_step, max_steps, "):
        fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1, 3), rtoll=1e-6)
    # every option the signature names is accepted by name
    res = fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1, 3), method="cvode", rtol=1e-6, atol=1e-9,
                       max_step=0.1, max_steps=1000, lmm="bdf", jacobian="auto", init_step=1e-4, kernels="eigen",
                       jac_eval_frequency=5)
    assert res.stats["settings"]["init_step"] == 1e-4


def test_an_rk4_interval_beyond_an_int_of_steps_is_refused():
    # 2.5e9 steps in one interval wrapped negative in an int: no step, the start returned as the answer
    with pytest.raises(ValueError, match=r"^max_step = 4e-10: 2500000000 RK4 steps in one interval of t; at most "
                                         r"2\^31 - 1"):
        fc.integrate(fc.CoulombMass(), None, np.array([0.0, 1.0]), u=2.0, method="rk4", max_step=4e-10)


def test_rk4_blames_the_step_when_a_state_feedback_input_overflows_with_the_state():
    # u = -1e3 v with RK4 steps of 0.1 diverges; u returns inf because the state grew, not NaN
    with pytest.raises(fc.IntegrationError, match=r"RK4 state became non-finite .*too long for this system"):
        fc.integrate(fc.CoulombMass(), [0.0, 1.0], np.linspace(0, 100, 1001), u=lambda t, x: -1e3 * x[1],
                     method="rk4")


def test_a_chained_plants_jacobian_is_named_and_counted_as_central_differences():
    # f and g are Python callables: 'auto' takes central differences of them, named as such, and
    # every call of f is in total_rhs_evals (jac_rhs_evals the Jacobians' share); asking for an
    # analytic Jacobian is refused
    calls = [0]

    def f(x, d):
        calls[0] += 1
        return [0.0, -0.4 * x[1] + d]

    plant = fc.ChainedPlant(f, lambda x: [1.0, 1.0], n=2, x0=[0.0, 1.0])
    t = np.linspace(0, 5, 11)
    for method in ("cvode", "rodas4"):
        calls[0] = 0
        res = fc.integrate(plant, None, t, method=method, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(res.y, exact_decay(t), atol=1e-8)
        st = res.stats
        assert st["jacobian"] == "central-difference" and st["jac_evals"] >= 1
        assert st["total_rhs_evals"] == calls[0]
        assert st["jac_rhs_evals"] == 4 * st["jac_evals"]  # 2 calls per state, 2 states
        assert st["total_rhs_evals"] == st["rhs_evals"] + st.get("lin_rhs_evals", 0) + st["jac_rhs_evals"]
        with pytest.raises(ValueError, match=r"^jacobian = 'analytic': a ChainedPlant has no analytic Jacobian \(f and "
                                             r"g are Python callables\); use 'auto' \(central differences of f and g\) "
                                             r"or 'dq'$"):
            fc.integrate(plant, None, t, method=method, jacobian="analytic")
    # RODAS's forward differences (a callable input may read x): nx calls each, counted in full
    calls[0] = 0
    res = fc.integrate(plant, None, t, d=lambda tt, x: 0.0, method="rodas4", rtol=1e-10, atol=1e-12)
    assert res.stats["jacobian"] == "difference-quotient"
    assert res.stats["total_rhs_evals"] == calls[0] == res.stats["rhs_evals"] + res.stats["jac_rhs_evals"]
    # the compiled plants' Jacobians are analytic, and say so
    assert fc.integrate(fc.InductionMotor(), None, t[:3], u=6.0, d=0.8).stats["jacobian"] == "analytic"
