"""docs/python.md runs as written: its ```python blocks, in order, in one namespace."""

import os
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

DOC = Path(__file__).resolve().parents[2] / "docs" / "python.md"


def test_python_tutorial_runs(tmp_path, capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) >= 8
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        ns = {"__name__": "__tutorial__"}
        for i, code in enumerate(blocks):
            exec(compile(code, f"{DOC.name} block {i + 1}", "exec"), ns)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "must be > 0" in out and "did you mean 'controller.delta1'" in out
    assert (tmp_path / "maglev.png").exists() and (tmp_path / "lugre.png").exists()
    # the closed loop of one's own tracks
    assert "max |e| over the last 5 s:" in out
    # the compiled loop of one's own: the sentence after the example states these bounds
    m = re.search(r"max \|e\| on \[65, 100\]: super-twisting ([0-9.]+), IHOSMC ([0-9.]+)", out)
    assert m, out
    assert float(m.group(1)) < 0.03 and float(m.group(2)) < 0.01
    assert "IHOSMC's error on [65, 100] is below 0.01 and super-twisting's\nbelow 0.03" in DOC.read_text()
    assert "<Loop mass-lugre: plant coulomb-mass, friction lugre, controller(super-twisting)@0>" in out
    assert (tmp_path / "mass-lugre.json").exists()
    # a plant of one's own in Python, in the compiled loop
    m = re.search(r"own plant: max \|e\| on \[5, 10\] = ([0-9.e+-]+)", out)
    assert m, out
    assert float(m.group(1)) < 0.01
    assert "Its error on [5, 10] is below 0.01" in DOC.read_text()
    # the sweep: the lighter masses fail the chapter's tuning
    m = re.search(r"(\d+) of 40 runs within 0.01 on \[60, 100\]: (\d+) of (\d+) with m >= 0.9, (\d+) of (\d+) below",
                  out)
    assert m, out
    assert m.group(2) == m.group(3) and int(m.group(3)) > 0          # every m >= 0.9 passes
    assert int(m.group(4)) < 0.5 * int(m.group(5))                    # most below fail


def test_readme_python_blocks_run():
    # the README's Python, as a new user pastes it: its blocks in order, in one namespace
    readme = DOC.parents[1] / "README.md"
    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(), flags=re.S)
    assert len(blocks) >= 2
    ns = {"__name__": "__readme__"}
    for i, code in enumerate(blocks):
        exec(compile(code, f"README.md block {i + 1}", "exec"), ns)
    tr = ns["tr"]  # the last block: the Python plant follows the step
    assert tr.metrics_over(4.0, 6.0)["max_abs_error"] < 1e-3

