import re
import tomllib
from pathlib import Path

import frictionctl as fc

ROOT = Path(__file__).resolve().parents[2]


def pyproject_version():
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["project"]["version"]


def test_version_matches_pyproject():
    assert fc.__version__ == pyproject_version()


def test_cli_version_matches_pyproject(cli):
    code, out, _ = cli("--version")
    assert code == 0
    assert out.split()[0] == pyproject_version()
    assert re.search(r"SUNDIALS \d+\.\d+", out)


def test_cli_help_lists_subcommands(cli):
    code, out, _ = cli("--help")
    assert code == 0
    assert "curve" in out
