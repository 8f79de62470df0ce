"""Hostile parameter values: deep or self-referencing structures, huge integers, 0-d arrays.

Each refusal is one line naming the field; the crashing cases run in a child process, since
before the fix they overflowed the stack (SIGSEGV) and would take the test runner with them.
"""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import frictionctl as fc

DEPTH_LIMIT = 64


def deep_object(depth):
    return '{"plant": ' + '{"a": ' * depth + "1" + "}" * (depth + 1)


@pytest.mark.parametrize(
    "text",
    [deep_object(100000), "[" * 100000 + "]" * 100000, '{"plant": {"m": ' + "[" * 65 + "1" + "]" * 65 + "}}"],
    ids=["object-100000", "array-100000", "array-65"],
)
def test_deeply_nested_config_is_refused_in_one_line(cli, tmp_path, text):
    cfg = tmp_path / "deep.json"
    cfg.write_text(text)
    code, out, err = cli("run", "pendulum", "--t-end", "0.01", "--config", cfg)
    assert code == 2, err
    assert err.strip() == f"frictionctl: error: --config: '{cfg}': JSON nested deeper than {DEPTH_LIMIT} levels"
    assert out == ""


def test_config_nesting_at_the_limit_reaches_the_parameter_check(cli, tmp_path):
    cfg = tmp_path / "ok.json"
    cfg.write_text('{"plant": {"m": ' + "[" * (DEPTH_LIMIT - 2) + "1" + "]" * (DEPTH_LIMIT - 2) + "}}")
    code, _, err = cli("run", "pendulum", "--t-end", "0.01", "--config", cfg)
    assert code == 2 and "plant.m: expected a number" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("content, message", [(None, "cannot read"), ('{"t_end": 1e400}', "number overflow")])
def test_config_directory_and_overflowing_number_are_input_errors(cli, tmp_path, content, message):
    cfg = tmp_path / "cfg"
    if content is None:
        cfg.mkdir()
    else:
        cfg.write_text(content)
    code, _, err = cli("run", "pendulum", "--t-end", "0.01", "--config", cfg)
    assert code == 2, err
    assert message in err and len(err.strip().splitlines()) == 1


CHILD_CASES = {
    "self-referencing list": "x = []; x.append(x); fc.run('pendulum', t_end=0.01, plant={'m': x})",
    "self-referencing dict": "d = {}; d['a'] = d; fc.run('pendulum', t_end=0.01, plant=d)",
    "100000-deep list": (
        "x = 1.0\nfor _ in range(100000): x = [x]\nfc.run('pendulum', t_end=0.01, plant={'m': x})"
    ),
    "deep list in a constructor": "x = []; x.append(x); fc.LuGre(Fc=x)",
}


@pytest.mark.parametrize("code", CHILD_CASES.values(), ids=CHILD_CASES.keys())
def test_recursive_python_values_are_a_value_error(code):
    prog = textwrap.dedent(
        """
        import frictionctl as fc
        try:
        {body}
        except ValueError as e:
            print("ValueError", e)
        """
    ).format(body=textwrap.indent(code, "    "))
    p = subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, f"child died with {p.returncode}: {p.stderr[-400:]}"
    line = p.stdout.strip()
    # a one-line ValueError naming the parameter (the wording is the converter's: depth or cycle)
    assert line.startswith("ValueError plant.") or line.startswith("ValueError Fc"), line
    assert len(line.splitlines()) == 1 and len(line) < 300


@pytest.mark.parametrize(
    "overrides, message",
    [
        (dict(plant={"m": 10**400}), "plant.m"),
        (dict(plant={"m": -(10**400)}), "plant.m"),
        (dict(plant={"m": np.array([2.0])}), "plant.m: expected a number, got [2.0]"),
        (dict(plant={"m": np.array(-1.0)}), "plant.m = -1: must be > 0"),
        (dict(controller={"delta1": np.array(0.5)}), "controller.delta1[0] = 0.5: must be > delta2 1"),  # one number: every loop
        (dict(controller={"delta1": np.zeros((1, 2))}), "controller.delta1: expected an array of 2 numbers"),
        (dict(plant={"m": b"1"}), "plant.m: expected a number"),
    ],
)
def test_bad_numbers_name_the_field(overrides, message):
    # the message starts with the field; huge ints must not surface as a cast or overflow error
    with pytest.raises(ValueError, match="^" + message.replace("[", r"\[").replace("]", r"\]")) as e:
        fc.run("pendulum", t_end=0.01, **overrides)
    assert len(str(e.value).splitlines()) == 1


def test_huge_int_in_a_constructor_names_the_field():
    with pytest.raises(ValueError, match="^Fc: an integer too large for a float"):
        fc.LuGre(Fc=10**400)


def test_numpy_scalars_and_0d_arrays_are_numbers():
    a = fc.run("pendulum", t_end=0.01, plant={"m": np.array(1.5)}, controller={"delta1": np.array([25.0, 10.0])})
    b = fc.run("pendulum", t_end=0.01, plant={"m": np.float32(1.5)}, controller={"delta1": [25, 10]})
    c = fc.run("pendulum", t_end=0.01, plant={"m": 1.5}, controller={"delta1": (np.int64(25), 10.0)})
    assert a.params["plant"]["m"] == b.params["plant"]["m"] == c.params["plant"]["m"] == 1.5
    assert fc.LuGre(Fc=np.array(1.0)).Fc == 1.0
