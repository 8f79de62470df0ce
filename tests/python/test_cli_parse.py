"""Command-line usage errors: one line `frictionctl: error: ...` and exit 2; --help and --version exit 0."""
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
