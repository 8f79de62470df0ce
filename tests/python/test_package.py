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


def pyproject():
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def test_license_file_is_mit_and_matches_the_metadata():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n")
    assert "Copyright (c) 2026 frictionctl developers" in text
    assert "THE SOFTWARE IS PROVIDED \"AS IS\", WITHOUT WARRANTY OF ANY KIND" in text
    project = pyproject()["project"]
    assert project["license"] == {"text": "MIT"}
    assert "License :: OSI Approved :: MIT License" in project["classifiers"]


def test_classifiers_are_trove_classifiers():
    classifiers = pyproject()["project"]["classifiers"]
    assert "Typing :: Typed" in classifiers and (ROOT / "python" / "frictionctl" / "py.typed").exists()
    try:
        from trove_classifiers import classifiers as known
    except ImportError:  # not a test dependency; check the form then
        assert all(re.fullmatch(r"[A-Z][\w/+.\- ]*( :: [\w/+.()\- ]+)+", c) for c in classifiers), classifiers
    else:
        assert set(classifiers) <= known
    assert "urls" not in pyproject()["project"]  # no public host to name yet


def test_pip_build_is_verbose_and_keeps_its_build_tree():
    sk = pyproject()["tool"]["scikit-build"]
    # a persistent tree per wheel tag: installing an extra afterwards reuses it
    assert sk["build-dir"] == "build/{wheel_tag}"
    assert sk["build"]["verbose"] is True and sk["logging"]["level"] == "INFO"
    # make's own tree (-C build-dir=build) still takes precedence over the pyproject one
    assert "-C build-dir=$(BUILD)" in (ROOT / "Makefile").read_text()
