import numpy as np
import pytest

import frictionctl as fc


def stribeck_formula(v, Fc, Fs, vs, ds, Fv):
    return (Fc + (Fs - Fc) * np.exp(-((np.abs(v) / vs) ** ds))) * np.sign(v) + Fv * v


def test_defaults_and_properties():
    s = fc.Stribeck()
    assert s.Fc == 1.0 and s.Fs == 1.5 and s.vs == 1e-3 and s.Fv == 0.4
    assert s.params == {"Fc": 1.0, "Fs": 1.5, "vs": 1e-3, "ds": 2.0, "Fv": 0.4}
    assert fc.Stribeck.nz == 0
    assert repr(s).startswith("Stribeck(Fc=1.0")


@pytest.mark.parametrize("ds", [0.5, 1.0, 2.0])
def test_vectorised_force_matches_formula(ds):
    p = dict(Fc=0.7, Fs=1.9, vs=0.02, ds=ds, Fv=0.3)
    s = fc.Stribeck(**p)
    v = np.linspace(-0.2, 0.2, 1_000_001)
    f = s.force(v)
    assert f.shape == v.shape and f.dtype == np.float64
    np.testing.assert_allclose(f, stribeck_formula(v, **p), rtol=1e-13, atol=1e-15)


def test_scalar_and_nd_inputs():
    s = fc.Stribeck()
    assert isinstance(s.force(0.01), float)
    v = np.full((3, 4), -0.5)
    assert s.force(v).shape == (3, 4)
    assert np.all(s.force(v) < 0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(vs=0.0), "vs = 0: must be > 0"),
        (dict(Fs=0.5), "Fs = 0.5: must be >= Fc"),
        (dict(Fc=float("nan")), "Fc = nan: must be finite"),
        (dict(Fc=-1.0), "Fc = -1: must be >= 0"),
        (dict(Fc="big"), "Fc: expected a number"),
    ],
)
def test_invalid_parameters_name_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        fc.Stribeck(**kwargs)


def test_unknown_parameter_suggests_closest():
    with pytest.raises(KeyError, match="did you mean 'vs'"):
        fc.Stribeck(vss=1.0)


def test_cli_curve_matches_python(cli, tmp_path):
    out = tmp_path / "curve.csv"
    cli("curve", "stribeck", "--v-min", -0.01, "--v-max", 0.01, "--points", 101, "--set", "Fc=0.8",
        "--out", out, check=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data.dtype.names == ("v", "F")
    s = fc.Stribeck(Fc=0.8)
    np.testing.assert_array_equal(data["F"], s.force(data["v"]))


@pytest.mark.parametrize(
    "args, message",
    [
        (["curve", "nosuch"], "unknown friction model 'nosuch'"),
        (["curve", "stribeck", "--set", "vs=-1"], "vs = -1: must be > 0"),
        (["curve", "stribeck", "--set", "Fcc=1"], "did you mean 'Fc'"),
        (["curve", "stribeck", "--set", "Fc"], "--set expects key=value"),
        (["curve", "stribeck", "--v-min", "1", "--v-max", "0"], "--v-max must be greater than --v-min"),
    ],
)
def test_cli_bad_input_one_line_nonzero(cli, args, message, tmp_path):
    out = tmp_path / "x.csv"
    code, stdout, stderr = cli(*args, "--out", out)
    assert code == 2
    assert message in stderr
    assert len(stderr.strip().splitlines()) == 1
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_cli_unwritable_output(cli, tmp_path):
    out = tmp_path / "missing-dir" / "x.csv"
    code, _, stderr = cli("curve", "stribeck", "--out", out)
    assert code == 2
    assert "cannot write" in stderr and "missing-dir" in stderr
