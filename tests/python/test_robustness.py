"""docs/robustness.md: the study reruns on the grid it names and every number on the page holds."""

import re
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "robustness.md").read_text()
sys.path.insert(0, str(ROOT / "examples" / "robustness"))
import robustness as R  # noqa: E402


def table_after(heading_regex):
    """The markdown table following the first line matching heading_regex, as rows of cells."""
    lines = DOC[re.search(heading_regex, DOC).end():].splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("|"))
    rows = []
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip("|").split("|")])
    return rows


def close(doc_value: str, value: float, rel=0.02):
    return float(doc_value) == pytest.approx(value, rel=rel)


@pytest.fixture(scope="module")
def grid():
    return R.study(points=3)


def test_summary_table_is_what_the_study_measures(grid):
    assert (grid.status == "ok").all() and len(grid) == 84          # "None of the 84 runs fails"
    s = R.summary(grid)
    rows = table_after(r"Worst case over the grid \{0.7, 1.0, 1.3\}")
    assert len(rows) == len(s) == 8
    for cells, (_, r) in zip(rows, s.iterrows()):
        assert cells[0] == r.plant and cells[1] == r.controller
        assert close(cells[2], r["nominal max |e|"]) and close(cells[3], r["worst max |e|"])
        assert close(cells[4], r["worst / nominal"]) and close(cells[6], r.chattering)
        assert cells[5].replace("`", "") == r["worst at"], (cells, r["worst at"])


def test_statements_about_the_grid(grid):
    s = R.summary(grid).set_index(["plant", "controller"])
    nom = s["nominal max |e|"]
    mass, motor = "coulomb-mass", "induction-motor"
    # "IHOSMC's error moves by at most 12 %"
    assert s.loc[(mass, "ihosmc"), "worst / nominal"] <= 1.125
    # "Twisting tracks more than 100 times more precisely"; "PID ... 16 times less precise"
    assert nom[(mass, "ihosmc")] / nom[(mass, "twisting")] > 100
    assert 16 <= nom[(mass, "pid")] / nom[(mass, "ihosmc")] < 17
    # super-twisting the most sensitive to the Coulomb level on the mass
    assert s.loc[(mass, "super-twisting"), "worst / nominal"] == s.loc[mass, "worst / nominal"].max()
    assert s.loc[(mass, "super-twisting"), "worst at"] == "friction.Fc x 1.30"
    # motor: twisting's limit cycle 0.13 rad, chattering above 4000/s; super-twisting within 0.05 rad at
    # about 100 times IHOSMC's chattering
    assert 0.125 <= nom[(motor, "twisting")] < 0.135 and s.loc[(motor, "twisting"), "chattering"] > 4000
    assert s.loc[(motor, "super-twisting"), "worst max |e|"] < 0.05
    assert 80 < s.loc[(motor, "super-twisting"), "chattering"] / s.loc[(motor, "ihosmc"), "chattering"] < 130
    # "sigma0 and Fs change no controller's error by more than 4 %"
    m = grid[(grid.plant == motor) & grid.parameter.isin(["friction.sigma0", "friction.Fs"])]
    for (_, ctrl), g in m.groupby(["parameter", "controller"]):
        assert np.all(np.abs(g.max_abs_error / nom[(motor, ctrl)] - 1) <= 0.04), (ctrl, g.max_abs_error.tolist())


def test_handover_table_and_its_cause():
    hand = R.handover()
    rows = table_after(r"so the motion at the hand-over grows")
    assert len(rows) == len(hand)
    for cells, (_, r) in zip(rows, hand.iterrows()):
        assert float(cells[0]) == r.m
        assert close(cells[1], r["natural frequency"], rel=1e-3)
        assert close(cells[2], r["max |x1| on [40, 50]"]) and close(cells[3], r["max |e| on [60, 100]"])
        assert float(cells[4]) == pytest.approx(r["saturated until"], abs=0.06)
    light = hand[hand.m < 0.9]["max |e| on [60, 100]"]
    heavy = hand[hand.m >= 0.9]["max |e| on [60, 100]"]
    assert (heavy < 0.01).all() and (light > 0.01).all()
    m07 = hand[hand.m == 0.7].iloc[0]
    assert 10.5 < m07["saturated until"] - 50 < 11.5                  # "the full input for 11 s"

    causes = R.handover_causes(0.7)
    rows = dict((c[0], c[1]) for c in table_after(r"What the failure is not:"))
    labels = {"the preset": "preset", "nominal input gain corrected, `g = [1, 1/m]`": "nominal gain g = 1/m",
              "observer bandwidth x 4": "observer bandwidth x4", "no observer": "no observer",
              "hard switch (`bumpless = false`)": "hard switch", "control on from t = 0": "on from t = 0"}
    assert set(rows) == set(labels)
    for text, key in labels.items():
        assert close(rows[text], causes[key]), (text, causes[key])
    # sqrt|e| falls at delta2 / (2 delta1) = 0.046 per second; measured 0.0462; ~40 s from t = 61
    assert causes["delta2 / (2 delta1)"] == pytest.approx(0.046)
    assert -causes["sqrt|e| slope on [65, 90]"] == pytest.approx(0.0462, abs=5e-5)
    assert 38 < np.sqrt(m07["max |e| on [60, 100]"]) / 0.046 < 44
    assert "falls at 0.0462 per second" in DOC and "about 40 s" in DOC
