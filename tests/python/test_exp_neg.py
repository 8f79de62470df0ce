"""What docs/benchmarks.md says of the motor's Stribeck level: exp(-(v/vs)^2) is below double's
underflow (exp_neg's threshold (53 + 1021 + 2) ln 2 = 745.8, i.e. |v| > 27.3 vs) on 95 % of the rows."""

import math
from pathlib import Path

import numpy as np

import frictionctl as fc

DOC = " ".join((Path(__file__).parents[2] / "docs" / "benchmarks.md").read_text().split())


def test_the_motor_is_beyond_the_underflow_of_its_stribeck_level_on_95_percent_of_its_rows():
    beyond = (53 + 1021 + 2) * math.log(2.0)
    assert round(math.sqrt(beyond), 1) == 27.3 and math.exp(-beyond) == 0.0
    vs = {p["name"]: p["value"] for p in fc.describe("induction-motor")["parameters"]["friction"]}["vs"]
    tr = fc.run("induction-motor")
    share = float(np.mean(np.abs(tr.x2) / vs > math.sqrt(beyond)))
    assert 0.945 <= share < 0.955, share
    assert "the motor's velocity is beyond 27.3 vs on 95 % of its rows" in DOC
