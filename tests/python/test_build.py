"""The build as a user meets it: the header-only core compiles without CMake, and version.hpp
says pyproject's version."""

import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EIGEN = Path("/usr/include/eigen3")


def test_version_header_matches_pyproject():
    with open(ROOT / "pyproject.toml", "rb") as f:
        version = tomllib.load(f)["project"]["version"]
    text = (ROOT / "include" / "frictionctl" / "version.hpp").read_text()
    major, minor, patch = version.split(".")
    assert f'#define FRICTIONCTL_VERSION "{version}"' in text
    for name, value in (("MAJOR", major), ("MINOR", minor), ("PATCH", patch)):
        assert re.search(rf"^#define FRICTIONCTL_VERSION_{name} {value}$", text, flags=re.M)


@pytest.mark.skipif(shutil.which("c++") is None or not EIGEN.is_dir(), reason="needs c++ and Debian's Eigen")
def test_umbrella_header_compiles_with_include_and_eigen_only(tmp_path):
    # only the two -I flags: no generated directory, no CMake
    p = subprocess.run(["c++", "-std=c++17", "-fsyntax-only", "-I", str(ROOT / "include"), "-I", str(EIGEN),
                        str(ROOT / "tests" / "header_only" / "umbrella.cpp")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
