"""Bad input raises ValueError (FileNotFoundError for a missing file) naming the
argument; nothing panics."""

import numpy as np
import pytest

import weft

GOOD = np.array([[0.0, 0.0, 1.0], [0.3, 0.1, 0.9]])


@pytest.fixture(scope="module")
def fabric():
    return weft.Fabric.preset("velvet")


@pytest.mark.parametrize(
    "wi,message",
    [
        (np.zeros((2, 2)), r"wi: expected shape \(N, 3\), got \(2, 2\)"),
        (np.zeros((2, 3, 1)), r"wi: expected shape"),
        (np.array([["a", "b", "c"]] * 2), "wi: expected a float array, got dtype <U1"),
        (GOOD.astype(complex), "wi: expected a float array, got dtype complex128"),
        (np.ones((2, 3), dtype=bool), "wi: expected a float array, got dtype bool"),
        ([[1, 2, 3], [4, 5]], "wi: expected an array of numbers"),
        (np.array([[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0]]), r"wi: row 1 \(NaN, 0, 1\) is not finite"),
        (np.array([[0.0, 0.0, np.inf], [0.0, 0.0, 1.0]]), "wi: row 0 .* is not finite"),
        (np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]), "wi: row 1 is the zero vector"),
        (GOOD[:1], "expected the same number of rows: wi has 1, wo has 2"),
    ],
)
def test_bad_wi(fabric, wi, message):
    with pytest.raises(ValueError, match=message):
        fabric.eval(wi, GOOD)


def test_bad_wo_and_u(fabric):
    with pytest.raises(ValueError, match="wo: row 0 is the zero vector"):
        fabric.pdf(np.zeros((1, 3)), GOOD[:1])
    with pytest.raises(ValueError, match=r"u: expected shape \(N, 2\) or \(N, 3\), got \(2, 4\)"):
        fabric.sample(GOOD, np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"u: row 1 holds 1; expected numbers in \[0, 1\)"):
        fabric.sample(GOOD, np.array([[0.5, 0.5, 0.5], [0.5, 1.0, 0.5]]))
    with pytest.raises(ValueError, match="u: row 0 holds NaN"):
        fabric.sample(GOOD, np.array([[np.nan, 0.5, 0.5], [0.5, 0.5, 0.5]]))
    with pytest.raises(ValueError, match="wo: row 0 .* is not finite"):
        fabric.albedo([[np.inf, 0.0, 1.0]])
    with pytest.raises(ValueError, match="resolution: expected two integers from 2 to 65536"):
        fabric.albedo(GOOD, resolution=(1, 8))
    with pytest.raises(ValueError, match="resolution: expected two integers"):
        fabric.albedo(GOOD, resolution="big")


def test_bad_fabrics(tmp_path):
    with pytest.raises(ValueError, match="unknown preset 'velvit'"):
        weft.Fabric.preset("velvit")
    with pytest.raises(FileNotFoundError, match="nope.toml does not exist"):
        weft.Fabric.from_file(tmp_path / "nope.toml")
    path = tmp_path / "bad.toml"
    path.write_text('preset = "velvet"\n\n[warp]\netaa = 1.5\n')
    with pytest.raises(ValueError, match=r"bad.toml:4:1: unknown key 'etaa'.*did you mean 'eta'"):
        weft.Fabric.from_file(path)
    with pytest.raises(ValueError, match="warp.eta"):
        weft.Fabric.from_toml('preset = "velvet"\n[warp]\neta = 0.5\n', name="mine.toml")
    with pytest.raises(ValueError, match="mine.toml"):
        weft.Fabric.from_toml("[warp\n", name="mine.toml")
    with pytest.raises(TypeError):
        weft.Fabric(None)


def test_bad_cloth(fabric):
    with pytest.raises(ValueError, match="rotation: expected degrees in"):
        weft.Cloth(fabric, rotation=1000.0)
    cloth = weft.Cloth(fabric)
    with pytest.raises(ValueError, match="albedo: row 0 holds -1"):
        cloth.eval(GOOD[:1], GOOD[:1], albedo=[[-1.0, 0, 0, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"albedo: expected shape \(N, 6\)"):
        cloth.eval(GOOD, GOOD, albedo=np.zeros((2, 3)))
