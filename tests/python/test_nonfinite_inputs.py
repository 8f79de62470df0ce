"""Vectorised friction methods refuse NaN/inf inputs by name; the trace reader copes with CRLF files."""
import numpy as np
import pytest

import frictionctl as fc

nan, inf = float("nan"), float("inf")


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: fc.LuGre().response([0.0, 1.0], [0.0, 1.0], z0=nan), "z0 = nan: must be finite"),
        (lambda: fc.Dahl().response([0.0, 1.0], [0.0, 1.0], z0=inf), "z0 = inf: must be finite"),
        (lambda: fc.LuGre().response([0.0, inf], [0.0, 1.0]), "t must be finite: element 1"),
        (lambda: fc.LuGre().response([0.0, 1.0], [nan, 1.0]), "v must be finite: element 0"),
        (lambda: fc.LuGre().force(nan, 1.0), "z = nan: must be finite"),
        (lambda: fc.LuGre().dz(0.0, np.array([0.0, -inf])), "v must be finite: element 1"),
        (lambda: fc.LuGre().partials(np.array(nan), 0.1), "z must be finite: element 0"),
        (lambda: fc.LuGre().steady_force(inf), "v = inf: must be finite"),
        (lambda: fc.LuGre().steady_state([0.1, nan]), "v must be finite: element 1"),
        (lambda: fc.LuGre().g(nan), "v = nan: must be finite"),
        (lambda: fc.Stribeck().force(1.0, q=nan), "q = nan: must be finite"),
        (lambda: fc.Coulomb().force(0.0, f_applied=-inf), "f_applied = -inf: must be finite"),
        (lambda: fc.Coulomb().sticks(0.0, 10**400), "f_applied: a number too large for a float"),
        (lambda: fc.StickSlip().tau_pm(np.full((2, 2), nan)), "q must be finite: element 0"),
    ],
)
def test_non_finite_inputs_are_refused_by_name(call, message):
    with pytest.raises(ValueError, match="^" + message) as e:
        call()
    assert len(str(e.value).splitlines()) == 1


def test_finite_inputs_still_broadcast():
    m = fc.LuGre()
    assert m.force(np.zeros(3), 1.0).shape == (3,)
    assert isinstance(m.steady_force(0.5), float)
    assert fc.Coulomb().sticks(np.zeros(2), 0.1).tolist() == [True, True]
    z, F = m.response(np.linspace(0, 1e-3, 5), np.full(5, 1e-3), z0=0.0)
    assert np.isfinite(z).all() and np.isfinite(F).all()
    with pytest.raises(TypeError, match="^z: expected a number or an array of numbers"):
        m.dz("a", 1.0)


def test_crlf_trace_reads_like_lf(tmp_path):
    tr = fc.run("pendulum", t_end=0.05)
    lf = tmp_path / "lf.csv"
    tr.to_csv(lf)
    crlf = tmp_path / "crlf.csv"
    crlf.write_bytes(lf.read_bytes().replace(b"\n", b"\r\n"))
    a, b = fc.read_trace(lf), fc.read_trace(crlf)
    assert b.names == a.names and "\r" not in "".join(b.names)
    for name in a.names:
        assert np.array_equal(a[name], b[name])


@pytest.mark.parametrize(
    "header, message",
    [
        (b"t,x,u,x", "column name 'x' appears twice (columns 2 and 4)"),
        (b"t,,u,r", "column 2 has no name"),
        (b"t,\xff,u,r", "the header is not UTF-8 text"),
    ],
)
def test_bad_headers_name_the_file(tmp_path, header, message):
    path = tmp_path / "bad.csv"
    path.write_bytes(header + b"\n0,1,2,3\n")
    with pytest.raises(RuntimeError) as e:
        fc.read_trace(path)
    assert str(path) in str(e.value) and message in str(e.value)
