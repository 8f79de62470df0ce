import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def cli():
    """Runs the installed frictionctl program; returns (exit code, stdout, stderr)."""
    # PATH first, so a developer build (PATH=build-dev:$PATH) wins over an older installed copy.
    exe = shutil.which("frictionctl", path=os.environ.get("PATH", "") + os.pathsep + str(Path(sys.executable).parent))
    if exe is None:
        pytest.fail("the frictionctl program is not on PATH; `pip install .` puts it next to python")

    # `frictionctl plot` starts the Python beside the program, else python3 from PATH: make that the
    # interpreter running the tests (a developer build has no Python beside it).
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))

    def run(*args, check=False):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, timeout=600, env=env)
        if check and p.returncode != 0:
            raise AssertionError(f"frictionctl {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p.returncode, p.stdout, p.stderr

    return run
