"""Inputs that used to pass silently or fail obscurely, found by a hostile-input review: each is
refused in one line that names the field, or now does what a user would expect."""
import json
import os
import re
import resource
import subprocess
import time

import numpy as np
import pytest

import frictionctl as fc

nan = float("nan")


def one_line(e):
    text = str(e.value)
    assert len(text.splitlines()) == 1, text
    return text


# -- loop descriptions from Python: a NaN, a numpy value, deep nesting ----------------------------

@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), reference=fc.Sines(nan, 1)),
         "reference.amplitude[0] = nan: must be finite"),
        (lambda: fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), reference=fc.Step(t=nan, height=1)),
         "reference.t = nan: must be finite"),
        (lambda: fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), reference=fc.Table([0, 1, 2], [0, nan, 0])),
         "reference.y[1] = nan: must be finite"),
        (lambda: fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), options={"t_end": nan}),
         "options.t_end = nan: must be finite"),
        (lambda: fc.run({"plant": {"type": "coulomb-mass", "m": nan}}), "plant.m = nan: must be finite"),
        (lambda: fc.describe({"plant": {"type": "coulomb-mass", "m": float("inf")}}), "plant.m = inf: must be finite"),
        (lambda: fc.Loop.from_description({"plant": {"type": "coulomb-mass", "m": -nan}}), "plant.m = nan: must be finite"),
        (lambda: fc.Sines(nan, 1)(np.array([0.0, 1.0])), "signal.amplitude[0] = nan: must be finite"),
    ],
)
def test_a_non_finite_value_in_a_description_is_named(make, message):
    # before: the C++ JSON parser's "parse error at line 1, column 467: syntax error ... 'NaN'"
    with pytest.raises(ValueError, match="^" + re.escape(message)) as e:
        make()
    one_line(e)


def test_numpy_values_in_a_description_are_numbers():
    d = {"plant": {"type": "coulomb-mass", "x10": np.float32(0.25)}, "options": {"t_end": np.int64(1)}}
    tr = fc.run(d)  # before: TypeError: Object of type float32 is not JSON serializable
    assert tr.params["plant"]["x10"] == 0.25 and tr.options["t_end"] == 1.0
    assert fc.Loop.from_description(d).description["plant"]["x10"] == 0.25


def test_a_deeply_nested_description_is_a_value_error():
    d = x = {}
    for _ in range(5000):
        x["a"] = {}
        x = x["a"]
    with pytest.raises(ValueError, match="nested too deeply") as e:  # before: RecursionError
        fc.run(d)
    assert len(one_line(e)) < 300


def test_a_misspelt_run_option_is_named_as_one():
    for kw, option in [({"integator": "rk4"}, "integrator"), ({"tend": 3}, "t_end"), ({"rtl": 1e-3}, "rtol")]:
        with pytest.raises(KeyError, match=f"did you mean the run option {option}=") as e:
            fc.run("coulomb-mass", **kw)
        one_line(e)
    with pytest.raises(KeyError, match=r"did you mean 'plant.m'"):  # a parameter's own suggestion stays
        fc.run("coulomb-mass", **{"plantt.m": 1.0})
    # the form --set gives it (before: "options.unknown run option 'tend' ...")
    with pytest.raises(ValueError, match=r"^unknown run option 'options.tend' \(did you mean 'options.t_end'\?\)$"):
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), options={"tend": 1})


# -- metrics over a window ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def trace():
    return fc.run("coulomb-mass", t_end=2.0)


@pytest.mark.parametrize(
    "window, message",
    [((1.5, 0.5), r"window = \[1.5, 0.5\]: must be \[t0, t1\] with t0 < t1"),
     ((nan, 1.0), r"window = \[nan, 1\]: must be"),
     ((5.0, 6.0), r"window = \[5, 6\]: holds no sample of t \(t runs over \[0, 2\]\)")],
)
def test_a_window_that_covers_nothing_is_refused(trace, window, message):
    # before: every metric 0.0, which reads as perfect tracking
    with pytest.raises(ValueError, match="^" + message) as e:
        trace.metrics_over(*window)
    one_line(e)
    assert trace.metrics_over(0.5, 1.5)["window"] == pytest.approx((0.5, 1.5))


def test_metrics_refuse_decreasing_times_and_non_finite_samples():
    t = np.linspace(0.0, 1.0, 11)
    e = np.sin(t)
    with pytest.raises(ValueError, match=r"^t\[1\] = 0.9: t must not decrease \(t\[0\] = 1\)"):
        fc.metrics(t[::-1], e, e)
    bad = e.copy()
    bad[3] = nan
    with pytest.raises(ValueError, match=r"^e\[3\] = nan: must be finite"):  # before: max |e| 0, iae nan
        fc.metrics(t, bad, e)
    with pytest.raises(ValueError, match=r"^u\[3\] = nan: must be finite"):
        fc.metrics(t, e, bad)
    m = fc.metrics(t, e, e)
    assert m["max_abs_error"] == pytest.approx(np.sin(1.0))
    assert m["iae"] == pytest.approx(np.sum((np.abs(e[1:]) + np.abs(e[:-1])) / 2 * np.diff(t)))


# -- JSON files: a key given twice, a table next to its description ---------------------------

def test_a_key_given_twice_is_refused(cli, tmp_path):
    p = tmp_path / "dup.json"
    p.write_text('{"plant": {"type": "coulomb-mass"}, "plant": {"type": "maglev"}}')
    code, out, err = cli("run", p, "-q", "-o", tmp_path / "x.csv")  # before: ran maglev, the last one
    assert code == 2 and out == "" and not (tmp_path / "x.csv").exists()
    assert err.strip() == f"frictionctl: error: loop: '{p}': plant: given twice (the keys of a JSON object must differ)"
    p.write_text('{"plant": {"type": "coulomb-mass"}, "schedule": [{"controller": "c"}, {"t": 1, "t": 2}]}')
    code, _, err = cli("run", p, "-q", "-o", tmp_path / "x.csv")
    assert code == 2 and "schedule[1].t: given twice" in err
    p.write_text('{"plant": {}, "plant": {}}')
    with pytest.raises(ValueError, match="'plant' given twice in one object") as e:
        fc.Loop.read(p)
    assert str(p) in one_line(e)


def test_a_table_file_is_found_beside_its_description(cli, tmp_path):
    sub = tmp_path / "loops"
    sub.mkdir()
    (sub / "profile.csv").write_text("t,r\n0,0\n1,0.5\n2,0.5\n")
    d = fc.Loop.preset("coulomb-mass").description
    d["reference"] = {"type": "table", "file": "profile.csv"}
    d["options"] = {"t_end": 2.0}
    (sub / "loop.json").write_text(json.dumps(d))
    out = tmp_path / "out.csv"
    # run from elsewhere: the relative name is the description's neighbour, not the working directory's
    p = subprocess.run(["frictionctl", "run", str(sub / "loop.json"), "-q", "-o", str(out)], cwd=tmp_path,
                       capture_output=True, text=True, env=_cli_env())
    assert p.returncode == 0, p.stderr
    tr = fc.read_trace(out)
    assert tr.params["reference"]["y"] == [0.0, 0.5, 0.5]
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)
        assert fc.Loop.read(sub / "loop.json").description["reference"]["y"] == [0.0, 0.5, 0.5]
    finally:
        os.chdir(cwd)


def _cli_env():
    import sys
    from pathlib import Path
    return dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))


@pytest.mark.parametrize(
    "rows, message",
    [("t,r,extra\n0,0,9\n1,1,9\n", "has 3 columns: a table needs two (t and the value)"),
     ("t,r\n0,0\n", "len(reference.t) = 1: must be >= 2")],
)
def test_a_table_of_the_wrong_shape_is_refused(tmp_path, rows, message):
    (tmp_path / "tab.csv").write_text(rows)
    with pytest.raises(ValueError, match=re.escape(message)) as e:
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(),
                reference={"type": "table", "file": str(tmp_path / "tab.csv")})
    one_line(e)
    with pytest.raises(ValueError, match=r"^len\(reference.y\) = 1: must equal len\(t\) = 2"):
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), reference=fc.Table([0, 1], [0]))


# -- the CLI's numbers, curve and memory ------------------------------------------------------

def test_cli_numbers_are_decimal_and_subnormals_are_numbers(cli, tmp_path):
    code, _, err = cli("run", "coulomb-mass", "--set", "plant.m=0x10", "-q", "-o", tmp_path / "a.csv")
    assert code == 2 and err.strip() == "frictionctl: error: plant.m: expected a decimal number, got '0x10'"
    # a subnormal is a number (strtod's ERANGE on underflow was taken for "not a number")
    code, _, err = cli("run", "coulomb-mass", "--set", "plant.x10=1e-320", "--t-end", "0.01", "-q", "-o",
                       tmp_path / "b.csv")
    assert code == 0, err
    assert fc.read_trace(tmp_path / "b.csv").params["plant"]["x10"] == 1e-320
    code, _, err = cli("run", "coulomb-mass", "--set", "plant.m=1e999", "-q", "-o", tmp_path / "c.csv")
    assert code == 2 and "'1e999' is out of range" in err


def test_curve_refuses_a_range_it_cannot_compute(cli, tmp_path):
    out = tmp_path / "c.csv"
    code, _, err = cli("curve", "lugre", "--v-min", "-1e308", "--v-max", "1e308", "--points", "3", "-o", out)
    assert code == 2 and "the velocity range must have a finite width" in err and not out.exists()
    code, _, err = cli("curve", "stribeck", "--set", "Fv=1e300", "--v-min", "-1e10", "--v-max", "1e10", "-o", out)
    assert code == 2 and "is -inf (not finite); narrow the velocity range" in err and not out.exists(), err


def test_out_of_memory_is_one_line(tmp_path):
    # a trace of about 2 GiB (under the 4 GiB refusal) in a process limited to 1 GiB of address space
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
    out = tmp_path / "big.csv"
    p = subprocess.run(["frictionctl", "run", "coulomb-mass", "--t-end", "2e5", "-q", "-o", str(out)],
                       capture_output=True, text=True, env=_cli_env(), preexec_fn=limit, timeout=120)
    assert p.returncode == 1, p.stderr
    assert p.stderr.strip().startswith("frictionctl: failed: out of memory (std::bad_alloc)"), p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not out.exists()


def test_progress_before_the_first_row_does_not_guess(tmp_path):
    # a sampled run at 1 ns: no output row within the first seconds
    p = subprocess.Popen(["frictionctl", "run", "coulomb-mass", "--t-end", "1", "--sample-time", "1e-9",
                          "-o", str(tmp_path / "s.csv")], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                         text=True, env=_cli_env())
    time.sleep(3.5)
    p.kill()
    err = p.communicate()[1]
    assert "time to go not known yet" in err and "about 0 s to go" not in err, err


# -- files from Python ------------------------------------------------------------------------

def test_missing_files_are_python_file_errors(trace, tmp_path):
    with pytest.raises(FileNotFoundError):
        fc.read_trace(tmp_path / "missing.csv")
    with pytest.raises(IsADirectoryError):
        fc.read_trace(tmp_path)
    with pytest.raises(FileNotFoundError):
        trace.to_csv(tmp_path / "no-such-dir" / "t.csv")
    assert not (tmp_path / "no-such-dir").exists()


def test_an_integer_beyond_64_bits_is_the_number_it_is():
    # before: "plant.x10 = 1e+20: out of range" for a parameter whose range is (-inf, inf)
    assert fc.Loop.preset("coulomb-mass").set("plant.x10", 10 ** 20).description["plant"]["x10"] == 1e20
    with pytest.raises(ValueError, match="^plant.m = -1.84467440737e\\+19: must be > 0"):
        fc.run("coulomb-mass", t_end=0.1, plant={"m": -2 ** 64})
    with pytest.raises(ValueError, match="^plant.m: an integer too large for a float"):
        fc.run("coulomb-mass", t_end=0.1, plant={"m": 10 ** 400})


def test_an_unknown_keyword_is_named_before_its_value_is_read():
    # before: "friction: expected a number, got LuGre(...)" (the pendulum's friction law is fixed)
    with pytest.raises(KeyError, match="unknown parameter 'friction'; known: m l g v_s p_s x10 x20"):
        fc.Pendulum(friction=fc.LuGre())
    with pytest.raises(KeyError, match=r"unknown parameter 'Fcc' \(did you mean 'Fc'\?\)"):
        fc.LuGre(Fcc=fc.LuGre())
    with pytest.raises(ValueError, match="^Fc: expected a number"):
        fc.LuGre(Fc="a")


# -- the second review: what the first fix missed ---------------------------------------------

def test_a_signal_given_as_an_override_is_checked_too():
    with pytest.raises(ValueError, match=re.escape("reference.t = nan: must be finite")) as e:
        fc.run("coulomb-mass", t_end=0.1, reference=fc.Step(t=nan, height=1))
    one_line(e)
    with pytest.raises(ValueError, match=re.escape("reference.amplitude[0] = inf: must be finite")):
        fc.Loop.preset("coulomb-mass").set("reference", fc.Sines(float("inf"), 1))
    with pytest.raises(ValueError, match=re.escape("reference.t = nan: must be finite")):
        fc.run({"plant": {"type": "coulomb-mass"}, "reference": fc.Step(t=nan, height=1)})


def test_a_64_bit_seed_passes_through_a_description_exactly(tmp_path):
    seed = 2 ** 63 + 12345  # a uint64, beyond int64
    d = fc.Loop.preset("induction-motor-encoder").description
    d["sensors"]["y1"]["seed"] = seed
    assert fc.Loop.from_description(d).description["sensors"]["y1"]["seed"] == seed
    p = tmp_path / "seed.json"
    p.write_text(json.dumps(d))
    assert fc.Loop.read(p).description["sensors"]["y1"]["seed"] == seed


def test_a_misspelt_section_is_named_as_one():
    with pytest.raises(KeyError, match=r"did you mean the section disturbance=") as e:
        fc.run("coulomb-mass", disturbanc=1)
    one_line(e)


@pytest.mark.parametrize("args", [["--set", "plant.m=\t0x2"], ["--t-end", "0x10"], ["--rtol", "0x1p-20"],
                                  ["--dt-out", "0x1"]])
def test_no_hexadecimal_on_the_command_line(cli, tmp_path, args):
    code, _, err = cli("run", "coulomb-mass", *args, "-q", "-o", tmp_path / "x.csv")
    assert code == 2 and "expected a decimal number" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "x.csv").exists()
    code, _, err = cli("curve", "lugre", "--points", "0x3", "-o", tmp_path / "c.csv")
    assert code == 2 and "expected a decimal number" in err
    code, _, err = cli("run", "coulomb-mass", "--max-steps", "0x100", "-q", "-o", tmp_path / "x.csv")
    assert code == 2 and "max_steps: expected an integer, got '0x100'" in err


def test_no_hexadecimal_in_a_table_file(tmp_path):
    (tmp_path / "tab.csv").write_text("t,r\n0,0\n1,0x10\n")
    with pytest.raises(ValueError, match=r"line 3: '0x10' is not a decimal number"):
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(),
                reference={"type": "table", "file": str(tmp_path / "tab.csv")})


def test_a_description_on_standard_input_finds_its_table_in_the_working_directory(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "profile.csv").write_text("t,r\n0,0\n1,0.25\n")
    d = fc.Loop.preset("coulomb-mass").description
    d["reference"] = {"type": "table", "file": "profile.csv"}
    d["options"] = {"t_end": 1.0}
    (tmp_path / "d" / "loop.json").write_text(json.dumps(d))
    with open(tmp_path / "d" / "loop.json") as f:  # /dev/stdin names no directory of its own
        p = subprocess.run(["frictionctl", "run", "/dev/stdin", "-q", "-o", str(tmp_path / "o.csv")], stdin=f,
                           cwd=tmp_path, capture_output=True, text=True, env=_cli_env())
    assert p.returncode == 0, p.stderr
    assert fc.read_trace(tmp_path / "o.csv").params["reference"]["y"] == [0.0, 0.25]


def test_a_bad_archive_is_a_value_error(tmp_path):
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 not a zip")
    for name in ("empty.npz", "junk.npz"):
        with pytest.raises(ValueError, match="not a trace archive"):
            fc.read_trace(tmp_path / name)


def test_identify_refuses_a_fit_with_a_key_given_twice(tmp_path, capsys):
    from frictionctl import identify_cli
    fit = tmp_path / "fit.json"
    fit.write_text('{"friction": {"model": "lugre", "Fc": 0.3, "Fc": 0.5}}')
    data = fc.experiments.velocity_steps(fc.LuGre(), seed=1).to_csv(tmp_path / "v.csv")
    assert identify_cli.main([data, "-m", "lugre", "--fixed-from", str(fit), "-o", str(tmp_path / "o.json")]) == 2
    assert "'Fc' given twice in one object" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()


# -- the third review --------------------------------------------------------------------------

def test_no_octal_integers_on_the_command_line(cli, tmp_path):
    code, _, err = cli("curve", "lugre", "--points", "010", "-o", tmp_path / "c.csv")  # CLI11 read 8
    assert code == 2 and "expected a decimal number without a leading 0, got '010'" in err
    code, out, _ = cli("curve", "lugre", "--points", "10")
    assert code == 0 and len(out.splitlines()) == 11
    code, _, err = cli("run", "coulomb-mass", "--t-end", "010", "-q", "-o", tmp_path / "x.csv")  # a float: 10
    assert code == 0, err


def test_a_control_character_in_a_refused_value_stays_on_one_line(cli, tmp_path):
    code, _, err = cli("run", "coulomb-mass", "--set", "plant.m=\n0x2", "-q", "-o", tmp_path / "x.csv")
    assert code == 2 and err.strip() == "frictionctl: error: plant.m: expected a decimal number, got '\\n0x2'"


@pytest.mark.parametrize("space", ["\r", "\v", "\f"])
def test_no_hexadecimal_in_a_csv_after_any_space(tmp_path, space):
    (tmp_path / "tab.csv").write_text(f"t,r\n0,0\n1,{space}0x10junk\n")
    with pytest.raises(ValueError, match=r"line 3: '0x10junk' is not a decimal number"):
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(),
                reference={"type": "table", "file": str(tmp_path / "tab.csv")})


def test_a_stream_is_told_from_a_file_by_its_name():
    from frictionctl._core import _description_directory  # the CLI's rule, which Loop.read uses
    assert _description_directory("/dev/stdin") == ""
    assert _description_directory("/dev/fd/0") == ""
    assert _description_directory("/proc/self/fd/0") == ""
    assert _description_directory(__file__) == os.path.dirname(__file__)
    if os.path.isdir("/dev/shm"):  # a regular file under /dev is a file, with neighbours
        import tempfile
        with tempfile.NamedTemporaryFile(dir="/dev/shm", suffix=".json") as f:
            assert _description_directory(f.name) == "/dev/shm"


def test_loop_read_names_the_file_for_what_json_cannot_read(tmp_path):
    p = tmp_path / "deep.json"
    p.write_text('{"plant": ' * 200000 + "1" + "}" * 200000)
    with pytest.raises(ValueError, match="JSON nested too deeply") as e:
        fc.Loop.read(p)
    assert str(p) in one_line(e)
    p.write_bytes(b'{"name": "\xff"}')
    with pytest.raises(ValueError, match="not UTF-8 text") as e:
        fc.Loop.read(p)
    assert str(p) in str(e.value)
    p.write_text(json.dumps(fc.Loop.preset("coulomb-mass").description))
    assert fc.Loop.read(os.fsencode(p)).description["plant"]["type"] == "coulomb-mass"  # a bytes path


def test_options_window_and_max_steps_name_their_field():
    with pytest.raises(ValueError, match=r"^options.window: expected \[t0, t1\]") as e:
        fc.Loop(plant=fc.CoulombMass(), controller=fc.Cascade(), options={"window": [0, "a"]})
    one_line(e)
    for v, message in [(0, "max_steps = 0: must be an integer > 0"),
                       (2 ** 63, "max_steps = 9223372036854775808: must be an integer > 0 and < 2**63")]:
        with pytest.raises(ValueError, match="^" + re.escape(message)):
            fc.run("coulomb-mass", t_end=0.1, max_steps=v)


@pytest.mark.parametrize("call, message", [
    # numpy's cast to float64 reads None as nan, "1" as 1.0 and True as 1.0: refused by name instead
    (lambda: fc.Stribeck().force(None), "v: expected a number or an array of numbers, got None"),
    (lambda: fc.LuGre().force(0.0, ["1", "2"]), "v: expected a number or an array of numbers, got an array of dtype <U1"),
    (lambda: fc.Coulomb().sticks([None, 0.0], 0.1), "v: expected a number or an array of numbers, got an array of dtype object"),
    (lambda: fc.LuGre().dz(0.0, True), "v: expected a number or an array of numbers, got True"),
    (lambda: fc.Stribeck().steady_force(b"1"), "v: expected a number or an array of numbers, got b'1'"),
    (lambda: fc.integrate(fc.Pendulum(), None, ["0", "1"]), "t: expected a number or an array of numbers, got an array of dtype <U1"),
    (lambda: fc.integrate(fc.Pendulum(), ["0", "1"], [0.0, 1.0]), "x0: expected a number or an array of numbers, got an array of dtype <U1"),
    (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], u="1"), "u: expected a number or an array of numbers, got '1'"),
    (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], d=True), "d: expected a number or an array of numbers, got True"),
    (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], atol=["1e-9", "1e-9"]), "atol: expected a number or an array of numbers, got an array of dtype <U4"),
    (lambda: fc.Pendulum().deriv([None, 0.0], 0.0, 0.0), "x: expected a number or an array of numbers, got an array of dtype object"),
    (lambda: fc.Maglev().hysteresis("0.1"), "v: expected a number or an array of numbers, got '0.1'"),
])
def test_non_numbers_are_not_read_as_numbers(call, message):
    with pytest.raises(TypeError) as e:
        call()
    assert one_line(e) == message


def test_numbers_of_every_numeric_dtype_still_pass():
    m = fc.LuGre()
    for v in (0.1, 1, np.float32(0.1), np.int64(1), np.array([0.1, 0.2], dtype=np.float32), np.arange(3), [0.1, 1]):
        assert np.all(np.isfinite(m.force(0.0, v)))
    t = fc.integrate(fc.Pendulum(), None, np.arange(3)).t  # integer times
    np.testing.assert_array_equal(t, [0.0, 1.0, 2.0])


def test_the_second_review_of_non_numbers():
    from decimal import Decimal
    from fractions import Fraction
    cases = [
        (lambda: fc.metrics(["0", "1"], [0.0, 1.0], [0.0, 0.0]), "t: expected a number or an array of numbers, got an array of dtype <U1"),
        (lambda: fc.metrics([0.0, 1.0], [None, 1.0], [0.0, 0.0]), "e: expected a number or an array of numbers, got an array of dtype object"),
        (lambda: fc.metrics([0.0, 1.0], [0.0, 1.0], [0.0, 0.0], ["a", "b"]), "saturated: expected a boolean array like t, got an array of dtype <U1"),
        (lambda: fc.metrics([0.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.5, 2.0]), "saturated: expected a boolean array like t, got an array of dtype float64"),
        (lambda: fc.Step(t=1.0)(None), "t: expected a number or an array of numbers, got None"),
        (lambda: fc.Step(t=1.0).derivative("2"), "t: expected a number or an array of numbers, got '2'"),
        (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], atol=True), "atol: expected a number or an array of numbers, got True"),
        (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], u=lambda t, x: True), "u(t, x) must return a number, got bool"),
        (lambda: fc.integrate(fc.Pendulum(), None, [0.0, 1.0], u=lambda t, x: np.True_), "u(t, x) must return a number, got bool"),
        (lambda: fc.Cascade(n_loops=True), "n_loops: expected an integer 1, 2 or 3 (or None), got True"),
        (lambda: fc.Cascade(n_loops=2.0), "n_loops: expected an integer 1, 2 or 3 (or None), got 2.0"),
        (lambda: fc.Stribeck().force("x" * 10 ** 6), "v: expected a number or an array of numbers, got 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx ..."),
        (lambda: fc.ChainedPlant(lambda x, d: [None, 0.0], lambda x: [1.0, 1.0], n=2).deriv([0.0, 0.0], 0.0, 0.0),
         "what f(x, d) returned: expected a number or an array of numbers, got an array of dtype object"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError) as e:
            call()
        assert one_line(e) == message
    with pytest.raises(ValueError, match=r"^n_loops = 1000000000000000000000000000000: must be 1, 2 or 3$"):
        fc.Cascade(n_loops=10 ** 30)
    assert fc.Cascade(n_loops=np.int64(3)).n_loops == 3
    # real numbers that numpy holds as objects are numbers
    m = fc.Stribeck()
    ref = m.force(np.array([0.1, 0.0]))
    for v in (np.array([0.1, 0.0], dtype=object), [Fraction(1, 10), 0], [Decimal("0.1"), 0]):
        np.testing.assert_array_equal(m.force(v), ref)
    assert np.isfinite(m.force([10 ** 20, 0])).all()
    np.testing.assert_array_equal(fc.Step(t=1.0)(np.array([0, 2], dtype=object)), [0.0, 1.0])
    # a single value that is no number is shown as itself; a number beyond float64 is a range error
    for call, message in [(lambda: fc.Step(t=1.0)(1 + 2j), "t: expected a number or an array of numbers, got (1+2j)"),
                          (lambda: m.force(object()), "v: expected a number or an array of numbers, got <object object at"),
                          (lambda: fc.Step(t=1.0)({}), "t: expected a number or an array of numbers, got {}")]:
        with pytest.raises(TypeError) as e:
            call()
        assert one_line(e).startswith(message)
    for call, name in [(lambda: fc.Step(t=1.0)(10 ** 400), "t"), (lambda: m.force([10 ** 400, 0]), "v")]:
        with pytest.raises(ValueError) as e:
            call()
        assert one_line(e) == f"{name}: a number beyond the range of float64 (about 1.8e308)"
    assert m.force(Decimal("0.1")) == m.force(0.1)  # a Decimal scalar is a number, as in a list


def test_loop_read_takes_a_file_name_that_is_not_utf8(tmp_path):
    d = os.path.join(os.fsencode(tmp_path), b"\xff")
    os.mkdir(d)
    (tmp_path / "t.csv").write_text("t,r\n0,0\n1,1\n")
    desc = fc.Loop.preset("coulomb-mass").description
    desc["reference"] = {"type": "table", "file": "../t.csv"}
    with open(os.path.join(d, b"loop.json"), "w") as f:
        json.dump(desc, f)
    with pytest.raises(ValueError, match="path that is not UTF-8 text") as e:
        fc.Loop.read(os.path.join(d, b"loop.json"))  # the table beside it: its path cannot be JSON
    one_line(e)
    desc["reference"] = {"type": "table", "file": str(tmp_path / "t.csv")}  # an absolute path can
    with open(os.path.join(d, b"loop.json"), "w") as f:
        json.dump(desc, f)
    tr = fc.run(fc.Loop.read(os.path.join(d, b"loop.json")), t_end=1.0)
    assert tr["r"][-1] == pytest.approx(1.0) and tr["r"][0] == 0.0
