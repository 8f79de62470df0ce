"""Python callbacks that fail inside a C++ integration loop: the exception reaches Python unchanged.

Each case runs in a child interpreter: before the fix the RK4 path was noexcept and a Python
exception inside it called std::terminate (exit 134), which would take the test runner with it.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

PRELUDE = """
import numpy as np
import frictionctl as fc
t = np.linspace(0, 1, 3)
def report(fn):
    try:
        fn()
    except BaseException as e:
        print("RAISED", type(e).__name__, str(e).splitlines()[0] if str(e) else "")
    else:
        print("RETURNED")
"""


def run_child(body, timeout=120, **popen):
    code = PRELUDE + textwrap.dedent(body)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, **popen)


def chained(f=None, g=None):
    return (
        f"fc.ChainedPlant({f or 'lambda x, d: [0.0, -x[1] + d]'}, {g or 'lambda x: [1.0, 1.0]'}, n=2, x0=[0.0, 1.0])"
    )


CASES = [
    # (plant, keyword arguments, expected exception type, expected message start)
    ("fc.CoulombMass()", "u=lambda t, x: 1 / 0", "ZeroDivisionError", "division by zero"),
    ("fc.Pendulum()", "d=lambda t, x: {}['key']", "KeyError", "'key'"),
    ("fc.CoulombMass()", "d=lambda t, x: None", "TypeError", "d(t, x) must return a number, got NoneType"),
    ("fc.CoulombMass()", "d=lambda t, x: [1.0]", "TypeError", "d(t, x) must return a number, got list"),
    ("fc.Maglev()", "u=lambda t, x: 'one'", "TypeError", "u(t, x) must return a number, got str"),
    ("fc.Pendulum()", "u=lambda t, x: 10**400", "ValueError", "u(t, x) returned a number too large for a float"),
    (chained(f="lambda x, d: 1 / 0"), "", "ZeroDivisionError", "division by zero"),
    (chained(g="lambda x: [1.0, float('x')]"), "", "ValueError", "could not convert string to float"),
    (chained(f="lambda x, d: [0.0]"), "", "ValueError", "f(x, d) must return a sequence of 2 numbers"),
    (chained(g="lambda x: [1.0, 2.0, 3.0]"), "", "ValueError", "g(x) must return a sequence of 2 numbers"),
]


@pytest.mark.parametrize("method", ["rk4", "cvode"])
@pytest.mark.parametrize("plant, kwargs, exc, message", CASES)
def test_callback_exception_reaches_python(plant, kwargs, exc, message, method):
    p = run_child(f'report(lambda: fc.integrate({plant}, None, t, method="{method}", {kwargs}))')
    assert p.returncode == 0, f"child died with {p.returncode}: {p.stderr[-500:]}"
    assert p.stdout.startswith(f"RAISED {exc} {message}"), p.stdout


def test_callback_returning_numpy_scalars_still_works():
    p = run_child(
        """
        _, a, _ = fc.integrate(fc.CoulombMass(), None, t, u=lambda t, x: np.float64(2.0), method="rk4")
        _, b, _ = fc.integrate(fc.CoulombMass(), None, t, u=2.0, method="rk4")
        print("SAME" if np.array_equal(a, b) else "DIFFER")
        """
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "SAME"


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
@pytest.mark.parametrize(
    "call",
    [
        # a Python callable sees the KeyboardInterrupt
        'fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1e4, 1001), u=slow_u, method="rk4", max_step=1e-3)',
        # C++-only inputs: the loop checks for signals between output times
        'fc.integrate(fc.CoulombMass(), None, np.linspace(0, 1e5, 100001), u=1.0, method="rk4", max_step=1e-4)',
    ],
    ids=["python-callable", "constant-input"],
)
def test_ctrl_c_during_rk4_raises_keyboard_interrupt(call):
    body = f"""
        import sys
        calls = 0
        def slow_u(tt, x):
            global calls
            calls += 1
            if calls == 1:
                print("STARTED", flush=True)
            return 0.5
        print("READY", flush=True)
        report(lambda: {call})
        """
    child = subprocess.Popen(
        [sys.executable, "-c", PRELUDE + textwrap.dedent(body)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "READY"
        time.sleep(1.0)  # inside the integration (each run takes far longer than this)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, f"child died with {child.returncode}: {err[-500:]}"
    assert out.strip().splitlines()[-1] == "RAISED KeyboardInterrupt"
