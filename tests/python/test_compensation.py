"""Model-based friction compensation (issue 18): the loop section, its refusals, and every number
docs/control.md states about identify-then-compensate."""

import copy
import re
import sys
from pathlib import Path

import pytest

import frictionctl as fc

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "control.md").read_text()
sys.path.insert(0, str(ROOT / "examples" / "identify"))
import compensation as C  # noqa: E402


@pytest.fixture(scope="module")
def result():
    return C.table()[0]


def test_table_in_the_docs(result):
    rows = re.findall(r"^\| (coulomb-mass|induction-motor) \(\[([0-9, ]+)\]\) \| (none|identified|true model) \| "
                      r"([0-9.e-]+) \| ([0-9.e-]+) \| ([0-9.e-]+) \|$", DOC, flags=re.M)
    assert len(rows) == 6
    got = result.set_index(["plant", "compensation"])
    for plant, window, comp, e, rms, chat in rows:
        assert [float(x) for x in window.split(",")] == list(C.WINDOW[plant])
        r = got.loc[(plant, comp)]
        assert float(e) == pytest.approx(r["max |e|"], rel=0.01)
        assert float(rms) == pytest.approx(r["rms e"], rel=0.01)
        assert float(chat) == pytest.approx(r["chattering"], rel=0.01)


def test_statements(result):
    g = result.set_index(["plant", "compensation"])["max |e|"]
    ch = result.set_index(["plant", "compensation"])["chattering"]
    m = "induction-motor"
    assert g[(m, "none")] / g[(m, "identified")] == pytest.approx(7.5, abs=0.1)          # "a factor of 7.5"
    assert g[(m, "identified")] <= g[(m, "true model")] * 1.01                          # "as much as the true model"
    assert 1.25 < ch[(m, "identified")] / ch[(m, "none")] < 1.35                        # "about 30 % more chattering"
    c = "coulomb-mass"
    assert 1 - g[(c, "identified")] / g[(c, "none")] == pytest.approx(0.14, abs=0.01)   # "14 %"
    assert "identified 0.2994" in DOC
    fit = C.identified(c)
    assert fit.section["Fc"] == pytest.approx(0.2994, abs=5e-5)


def test_any_mismatch_gives_the_same_error_on_the_mass():
    base = C.loop_of("coulomb-mass").description
    errs = {}
    for Fc in (0.28, 0.29, 0.2994, 0.3, 0.31, 0.32):
        d = copy.deepcopy(base)
        d["compensation"] = {"model": "coulomb", "Fc": Fc, "Fs": 0.45, "inertia": 1.0}
        errs[Fc] = fc.simulate(fc.Loop.from_description(d)).metrics["max_abs_error"]
    mismatched = [v for k, v in errs.items() if k != 0.3]
    assert max(mismatched) < 1.01 * min(mismatched)                # "the same to within 1 %"
    assert errs[0.3] < 0.6 * min(mismatched)


def test_compensation_section_refusals_and_round_trip():
    d = copy.deepcopy(fc.Loop.preset("pendulum").description)
    d["compensation"] = {"model": "coulomb", "Fc": 0.1, "inertia": 1.0}
    with pytest.raises(ValueError, match=r"compensation: the friction feed-forward acts through the IHOSMC cascade's "
                                         r"loops; schedule.0 runs 'twisting'") as e:
        fc.Loop.from_description(d)
    assert "\n" not in str(e.value)
    d = copy.deepcopy(C.loop_of("induction-motor").description)
    for bad, msg in ((dict(model="lugre", inertia=0.0), r"compensation.inertia = 0: must be > 0"),
                     (dict(model="lugr", inertia=0.01), r"compensation.model = 'lugr'.*did you mean 'lugre'"),
                     (dict(model="lugre", inertia=0.01, band=-1), r"compensation.band = -1: must be >= 0"),
                     (dict(model="lugre", inertia=0.01, Fc=2.0), r"compensation.Fs = 1.5: must be >= Fc")):
        d["compensation"] = bad
        with pytest.raises((ValueError, KeyError), match=msg):
            fc.Loop.from_description(d)
    d["compensation"] = {"model": "lugre", "inertia": 0.01}
    lp = fc.Loop.from_description(d)
    assert lp.description["compensation"]["band"] == 0.0
    assert fc.Loop.from_description(lp.description) == lp
    # changing the model keeps the feed-forward's own fields
    lp2 = lp.set("compensation.model", "stribeck")
    assert lp2.description["compensation"]["inertia"] == 0.01
    # the sampled form uses it too
    tr = fc.simulate(lp, sample_time=1e-3, t_end=30.0, window=(20.0, 30.0))
    ref = fc.simulate(fc.Loop.preset("induction-motor"), sample_time=1e-3, t_end=30.0, window=(20.0, 30.0))
    assert tr.metrics["max_abs_error"] < 0.3 * ref.metrics["max_abs_error"]
