"""The build as a user meets it: the header-only core compiles without CMake, a missing system
library is named with its Debian package in one line, and version.hpp says pyproject's version."""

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


# Each system library of CMakeLists.txt, and the Debian package scripts/install-deps installs for it.
SYSTEM_LIBRARIES = [("Eigen3", "libeigen3-dev"), ("SUNDIALS", "libsundials-dev"),
                    ("nlohmann_json", "nlohmann-json3-dev"), ("CLI11", "libcli11-dev")]


@pytest.mark.parametrize("package, debian", SYSTEM_LIBRARIES)
def test_missing_system_library_names_its_debian_package(package, debian, tmp_path):
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("needs cmake")
    assert re.search(rf"^\s*{re.escape(debian)}\b", (ROOT / "scripts" / "install-deps").read_text(), flags=re.M)
    # CMAKE_DISABLE_FIND_PACKAGE_<name> makes find_package fail as if the library were not installed.
    p = subprocess.run([cmake, "-S", str(ROOT), "-B", str(tmp_path / "build"), f"-DCMAKE_DISABLE_FIND_PACKAGE_{package}=ON",
                        "-DFRICTIONCTL_BUILD_TESTS=OFF", "-DFRICTIONCTL_BUILD_PYTHON=OFF"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode != 0
    lines = [line.strip() for line in p.stderr.splitlines() if debian in line]
    if package == "CLI11":  # only the program needs it, and the message says how to build without it
        assert lines == ["frictionctl's command-line program needs CLI11, which CMake did not find: install the "
                         "Debian package libcli11-dev (apt-get install libcli11-dev, or scripts/install-deps), or "
                         "build without the program: -DFRICTIONCTL_BUILD_CLI=OFF (pip install . -C "
                         "cmake.define.FRICTIONCTL_BUILD_CLI=OFF)"], p.stderr
        return
    assert lines == [f"frictionctl needs {package}, which CMake did not find: install the Debian package {debian} "
                     f"(apt-get install {debian}, or scripts/install-deps for all of them)"], p.stderr


def test_the_libraries_and_module_configure_without_cli11(tmp_path):
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("needs cmake")
    p = subprocess.run([cmake, "-S", str(ROOT), "-B", str(tmp_path / "build"), "-DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON",
                        "-DFRICTIONCTL_BUILD_CLI=OFF", "-DFRICTIONCTL_BUILD_TESTS=OFF", "-DFRICTIONCTL_BUILD_PYTHON=OFF"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr


def test_readme_pip_section_names_what_install_deps_installs():
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## Installing with pip"):readme.index("## The chapter's examples")]
    assert "pip install -v ." in section and 'pip install ".[plot]"' in section
    named = set(re.findall(r"`([a-z0-9][a-z0-9.+-]*-dev|python3-venv)`", section))
    deps = (ROOT / "scripts" / "install-deps").read_text()
    installed = set(re.findall(r"^\s+([a-z0-9][a-z0-9.+-]+)\s+#", deps, flags=re.M)) | {"python3-dev", "python3-venv"}
    assert {"libeigen3-dev", "libsundials-dev", "nlohmann-json3-dev", "libcli11-dev"} <= named
    assert named <= installed, named - installed
    # every library the build looks for is named there with its package
    cmake = (ROOT / "CMakeLists.txt").read_text()
    for deb in re.findall(r"frictionctl_require\(\w+ (\S+)", cmake) + ["libcli11-dev"]:
        assert deb in named, deb
