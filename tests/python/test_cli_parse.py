"""Command-line usage errors: one line `frictionctl: error: ...` and exit 2; --help and --version exit 0."""
import json

import pytest


@pytest.mark.parametrize(
    "args, message",
    [
        ([], "a command is required: curve, list, describe, "),
        (["rnu"], "unknown command 'rnu' (did you mean 'run'?); commands: curve, list, describe, "),
        (["frobnicate"], "unknown command 'frobnicate'; commands:"),
        (["--bogus"], "unknown option '--bogus'"),
        (["run"], "run: name is required"),
        (["describe"], "describe: name is required"),
        (["curve"], "curve: model is required"),
        (["run", "pendulum", "--t-end", "abc"], "run: Could not convert: --t-end = abc"),  # CLI11 104
        (["run", "pendulum", "--t-end"], "run: --t-end: 1 required FLOAT missing"),  # 114
        (["run", "pendulum", "--bogus"], "run: The following argument was not expected: --bogus"),  # 109
        (["list", "extra"], "list: The following argument was not expected: extra"),
        (["curve", "lugre", "--points", "x"], "curve: Could not convert: --points = x"),
        (["curve", "lugre", "--v-max", "inf"], "--v-max = inf: must be finite"),
        (["curve", "lugre", "--v-min", "-inf"], "--v-min = -inf: must be finite"),
        (["curve", "lugre", "--v-max", "nan"], "--v-max = nan: must be finite"),
        # a run option at inf or nan is named as not finite, not as out of a range it satisfies
        (["run", "coulomb-mass", "--max-step", "nan"], "max_step = nan: must be >= 1e-07 (inf, or null in JSON: no limit)"),
        # 0 is not a way of saying "no limit": inf is
        (["run", "coulomb-mass", "--max-step", "0"], "max_step = 0: must be >= 1e-07 (inf, or null in JSON: no limit)"),
        (["run", "coulomb-mass", "--t-end", "inf"], "t_end = inf: must be finite and > 0"),
        (["run", "coulomb-mass", "--rtol", "nan"], "rtol = nan: must be finite and in [1e-14, 1)"),
        (["plot"], "plot: the following arguments are required: trace, -o/--out"),
    ],
)
def test_usage_errors_are_one_line_with_exit_2(cli, args, message):
    code, out, err = cli(*args)
    assert code == 2, (code, err)
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("frictionctl: error: ") and message in err, err


@pytest.mark.parametrize("args", [["--help"], ["-h"], ["run", "--help"], ["curve", "-h"], ["--version"]])
def test_help_and_version_exit_0(cli, args):
    code, out, err = cli(*args)
    assert code == 0, err
    assert out.strip() and err == ""


def test_plot_help_shows_the_plot_options(cli):
    code, out, err = cli("plot", "--help")
    assert code == 0, err
    for option in ("-o OUT, --out OUT", "--title", "--dpi", "trace"):
        assert option in out


def test_plot_finds_python_when_a_python_directory_sits_beside_the_program(cli, tmp_path):
    # A build tree has build/python/ (the importable package) beside build/frictionctl. The plot
    # command took that directory for an interpreter and left argv[0] pointing at it, so the
    # Python found on PATH could not locate its environment (no matplotlib).
    import os
    import shutil
    import subprocess
    import sys

    exe = shutil.which("frictionctl", path=os.environ.get("PATH", "") + os.pathsep + os.path.dirname(sys.executable))
    bindir = tmp_path / "bin"
    (bindir / "python").mkdir(parents=True)
    shutil.copy(exe, bindir / "frictionctl")
    csv = tmp_path / "m.csv"
    cli("run", "maglev", "--t-end", "120", "-o", csv, check=True)
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    p = subprocess.run(
        [str(bindir / "frictionctl"), "plot", str(csv), "-o", str(tmp_path / "m.png")],
        capture_output=True, text=True, timeout=300, env=env,
    )
    assert p.returncode == 0, p.stderr[-400:]
    assert (tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args, message", [
    # integers as typed: CLI11 alone wrapped a negative seed, clamped a huge n or max_steps
    (["sweep", "coulomb-mass", "--seed", "-1"], "seed = -1: must be an integer in [0, 2^53 = 9007199254740992]"),
    (["sweep", "coulomb-mass", "--seed", "9007199254740993"], "seed = 9007199254740993: must be an integer in [0, 2^53"),
    (["sweep", "coulomb-mass", "-n", "99999999999999999999"], "n = 99999999999999999999: must be an integer in [1, 1e8]"),
    (["sweep", "coulomb-mass", "-n", "2.5"], "n: expected an integer, got '2.5'"),
    (["sweep", "coulomb-mass", "-j", "100000"], "jobs = 100000: must be an integer in [1, 1024]"),
    (["sweep", "coulomb-mass", "-j", "0"], "jobs = 0: must be an integer in [1, 1024]"),
    (["sweep", "coulomb-mass", "--spec", "foo < 1"], "spec: unknown metric 'foo'; known: iae, ise, itae, rms_error, "
                                                     "max_abs_error, chattering, control_energy, saturated_fraction"),
    (["run", "coulomb-mass", "--max-steps", "99999999999999999999"], "max_steps = 99999999999999999999: must be an "
                                                                     "integer > 0"),
    (["run", "coulomb-mass", "--max-steps", "0"], "max_steps = 0: must be an integer > 0"),
])
def test_integer_flags_and_sweep_settings_are_checked_as_typed(cli, tmp_path, args, message):
    out = tmp_path / "o.csv"
    code, _, err = cli(*args, "--t-end", "0.5", "-o", out)
    assert code == 2 and len(err.strip().splitlines()) == 1, (code, err)
    assert err.startswith("frictionctl: error: " + message), err
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_the_largest_exact_seed_is_written_exactly(cli, tmp_path):
    import json
    out = tmp_path / "s.csv"
    cli("sweep", "coulomb-mass", "--t-end", "0.5", "--seed", "9007199254740992", "--draw", "plant.m=rel:0.1",
        "-q", "-o", out, check=True)
    assert out.read_text().splitlines()[1].split(",")[1] == "9007199254740992"
    assert json.loads(out.with_suffix(".json").read_text())["sweep"]["seed"] == 9007199254740992


def test_an_output_is_never_one_of_the_inputs(cli, tmp_path):
    import json
    cfg = tmp_path / "my.json"
    text = json.dumps({"t_end": 0.5, "plant": {"m": 2}})
    cfg.write_text(text)
    for cmd in ("run", "sweep"):
        code, _, err = cli(cmd, "coulomb-mass", "--config", cfg, "-o", tmp_path / "my.csv")
        assert code == 2 and "-o " in err and "its sidecar" in err and "is the --config file" in err, err
        assert cfg.read_text() == text and not (tmp_path / "my.csv").exists()
    desc = tmp_path / "loop.txt"  # a path: a description file, whatever its suffix
    code, new_desc, _ = cli("new", "coulomb-mass")
    desc.write_text(new_desc)
    code, _, err = cli("run", desc, "--t-end", "0.5", "-o", desc)
    assert code == 2 and "the CSV" in err and "is the loop description being run" in err, err
    assert desc.read_text() == new_desc


def test_one_number_for_a_per_loop_array_is_every_loops_value(cli, tmp_path):
    import json
    out = tmp_path / "l.csv"
    cli("run", "coulomb-mass", "--t-end", "0.2", "--set", "controller.lambda=5", "-q", "-o", out, check=True)
    assert json.loads(out.with_suffix(".json").read_text())["parameters"]["controller"]["lambda"] == [5.0, 5.0]
    # a signal's list of terms is not a per-loop array: one number there is a list of one term
    code, text, err = cli("new", "pendulum", "--set", "disturbance.amplitude=0.7", "--set", "disturbance.omega=2",
                          "--set", "disturbance.phase=0")
    assert code == 0, err
    d = json.loads(text)["disturbance"]
    assert (d["amplitude"], d["omega"], d["phase"]) == ([0.7], [2.0], [0.0])


@pytest.mark.parametrize("args, message", [
    (["--seed=+-0"], "seed: expected an integer, got '+-0'"),
    (["--seed=99999999999999999999x"], "seed: expected an integer, got '99999999999999999999x'"),
    (["--set", "controller.lambda=1,2", "--set", "controller.lambda.1=5"],
     "--set controller.lambda.1: given twice (as controller.lambda and as controller.lambda.1); drop one of them"),
    (["--set", "options.rtol=1e-7", "--grid", "options.rtol=1e-4,1e-8"],
     "options.rtol: varied by the sweep and set by --set options.rtol, which every row would replace"),
])
def test_sweep_flags_that_would_be_read_otherwise_than_typed(cli, tmp_path, args, message):
    out = tmp_path / "s.csv"
    code, _, err = cli("sweep", "coulomb-mass", "--t-end", "0.05", *args, "-o", out)
    assert code == 2 and err.startswith("frictionctl: error: " + message), err
    assert not out.exists()


def test_an_rk4_step_count_beyond_an_int_is_refused_not_wrapped(cli):
    # 4e9 steps in one output interval: counted in an int, it wrapped negative and no step was taken
    code, out, err = cli("run", "coulomb-mass", "--integrator", "rk4", "--t-end", "1", "--dt-out", "1", "--dt",
                         "2.5e-10", "-o", "-")
    assert code == 2 and out == "" and ("dt = 2.5e-10: must be >= dt_out / 2147483647 (at most 2^31 - 1 RK4 steps in "
                                        "an output interval)") in err, err


def test_a_config_changing_the_loops_options_asks_for_them(cli, tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"options.rtol": 1e-7}))
    code, _, err = cli("run", "pendulum", "--t-end", "0.01", "--config", cfg, "-o", tmp_path / "x.csv")
    assert code == 2 and "options.rtol: rk4 takes fixed steps" in err, err
    cfg.write_text(json.dumps({"options": {"rtol": 1e-8, "integrator": "dopri5"}, "options.rtol": 1e-7}))
    code, _, err = cli("run", "pendulum", "--t-end", "0.01", "--config", cfg, "-o", tmp_path / "x.csv")
    assert code == 2 and "options.rtol: the run option rtol = 1e-08 is given too and would win" in err, err
    assert not (tmp_path / "x.csv").exists()
