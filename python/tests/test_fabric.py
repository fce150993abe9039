"""weft.Fabric against the `weft bsdf` commands of the same checkout: every number
equal to the last printed digit (the CLI prints 9 significant digits, which read back to
the same float32)."""



import numpy as np
import pytest

import weft
from weft import _weft

from conftest import as_f32, read_csv

HEADER = "wi_x,wi_y,wi_z,wo_x,wo_y,wo_z"


def direction_pairs(n, seed):
    """Unnormalised pairs, some below the surface, a few exactly on it."""
    rng = np.random.default_rng(seed)
    wi = rng.normal(size=(n, 3)) * rng.uniform(0.1, 10.0, size=(n, 1))
    wo = rng.normal(size=(n, 3))
    wi[: n // 2, 2] = np.abs(wi[: n // 2, 2])
    wo[: n // 2 + n // 4, 2] = np.abs(wo[: n // 2 + n // 4, 2])
    wi[0] = [1.0, 0.0, 0.0]
    wo[1] = [0.0, 0.0, 1.0]
    return wi, wo


def csv_input(wi, wo):
    rows = [",".join(repr(float(x)) for x in (*a, *b)) for a, b in zip(wi, wo)]
    return HEADER + "\n" + "\n".join(rows) + "\n"


def test_presets_are_the_cli_list(weft_cli):
    listed = [line.split()[0] for line in weft_cli("bsdf", "presets").splitlines() if line.strip()]
    assert list(weft.presets()) == listed
    assert all(weft.presets().values())


@pytest.mark.parametrize("key", list(weft.presets()))
def test_params_are_the_fabric_file(weft_cli, key):
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    params = weft.Fabric.preset(key).params
    shown = tomllib.loads(weft_cli("bsdf", "show", key))
    for name in ("quadrature", "fresnel"):
        assert params[name] == shown[name]
    assert params["tangent_samples"] == shown.get("tangent_samples")
    assert list(params["gap"]) == shown["gap"]
    for side in ("warp", "weft"):
        for k, v in shown[side].items():
            got = params[side][k]
            assert (list(got) if isinstance(got, (tuple, list)) else got) == v, (side, k)
    # The file round-trips through from_toml to the same parameters.
    assert weft.Fabric.from_toml(weft.Fabric.preset(key).to_toml()).params == params


@pytest.mark.parametrize("key", ["velvet", "silk-shot", "polyester-satin-charmeuse"])
def test_eval_equals_the_cli(weft_cli, key):
    wi, wo = direction_pairs(300, seed=len(key))
    names, rows = read_csv(weft_cli("bsdf", "eval", "--fabric", key, stdin=csv_input(wi, wo)))
    assert names == HEADER.split(",") + ["r", "g", "b"]
    cli = as_f32(rows)
    fabric = weft.Fabric.preset(key)
    f = fabric.eval(wi, wo)
    assert f.dtype == np.float32 and f.shape == (300, 3)
    np.testing.assert_array_equal(f, cli[:, 6:9])
    # The CLI prints the normalised vectors: they are what was evaluated.
    n_wi = wi / np.linalg.norm(wi, axis=1, keepdims=True)
    np.testing.assert_allclose(cli[:, 0:3], n_wi, atol=1e-7)
    assert (f[wi[:, 2] < 0] == 0).all() and (f[wo[:, 2] < 0] == 0).all()
    assert (f[:150] > 0).any()


def test_pdf_equals_the_cli(weft_cli):
    wi, wo = direction_pairs(200, seed=5)
    names, rows = read_csv(weft_cli("bsdf", "pdf", "--fabric", "linen-plain", stdin=csv_input(wi, wo)))
    assert names[-1] == "pdf"
    pdf = weft.Fabric.preset("linen-plain").pdf(wo, wi)
    assert pdf.shape == (200,)
    np.testing.assert_array_equal(pdf, as_f32(rows)[:, 6])


@pytest.mark.parametrize("key,wo", [("silk-shot", (0.3, 0.1, 0.95)), ("velvet", (-2.0, 1.0, 0.5))])
def test_sample_equals_the_cli(weft_cli, key, wo):
    count, seed = 400, 11
    text = weft_cli("bsdf", "sample", "--fabric", key, "--wo", ",".join(map(str, wo)),
                    "--count", count, "--seed", seed)
    names, rows = read_csv(text)
    assert names == ["wi_x", "wi_y", "wi_z", "pdf", "r", "g", "b"]
    cli = as_f32(rows)
    u = np.array(_weft.cli_sample_numbers(seed, count), dtype=np.float64)
    fabric = weft.Fabric.preset(key)
    wi, weight, pdf = fabric.sample(np.tile(wo, (count, 1)), u)
    drawn = pdf > 0
    assert drawn.sum() == len(rows) > count // 2
    np.testing.assert_array_equal(wi[drawn], cli[:, 0:3])
    np.testing.assert_array_equal(pdf[drawn], cli[:, 3])
    np.testing.assert_array_equal(weight[drawn], cli[:, 4:7])
    # Failed draws are all zero; pdf() gives the sampler's density back.
    assert (wi[~drawn] == 0).all() and (weight[~drawn] == 0).all()
    # (pdf() normalises wi again in f64, which can move its last bit.)
    np.testing.assert_allclose(fabric.pdf(np.tile(wo, (drawn.sum(), 1)), wi[drawn]), pdf[drawn], rtol=2e-5)


def test_sample_with_two_numbers_a_row_draws_from_the_same_density():
    fabric = weft.Fabric.preset("polyester-satin-charmeuse")
    rng = np.random.default_rng(3)
    wo = np.tile([0.4, -0.2, 0.9], (20000, 1))
    wi, weight, pdf = fabric.sample(wo, rng.random((20000, 2)))
    ok = pdf > 0
    assert ok.mean() > 0.9
    # pdf() normalises wi again in f64, which can move its last bit.
    np.testing.assert_allclose(fabric.pdf(wo[ok], wi[ok]), pdf[ok], rtol=2e-5)
    np.testing.assert_allclose(weight[ok] * pdf[ok, None], fabric.eval(wi[ok], wo[ok]), rtol=1e-4, atol=1e-7)
    # The mean weight estimates the albedo, as with three numbers a row.
    est2 = weight.mean(axis=0)
    _, weight3, _ = fabric.sample(wo, rng.random((20000, 3)))
    est3 = weight3.mean(axis=0)
    sem = weight3.std(axis=0) / np.sqrt(20000)
    assert (np.abs(est2 - est3) < 5 * np.sqrt(2) * sem).all(), (est2, est3, sem)


def test_albedo_equals_the_cli(weft_cli):
    names, rows = read_csv(weft_cli("bsdf", "albedo", "--fabric", "velvet", "--format", "csv",
                                    "--resolution", "32,64"))
    assert names[:6] == ["fabric", "theta_o", "phi_o", "rho_r", "rho_g", "rho_b"]
    fabric = weft.Fabric.preset("velvet")
    theta = np.radians([float(r[1]) for r in rows])
    phi = np.radians([float(r[2]) for r in rows])
    wo = np.column_stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    value, error = fabric.albedo(wo, resolution=(32, 64), return_error=True)
    cli = as_f32([r[3:9] for r in rows])
    # At the normal wo is (0, 0, 1) on both sides: equal to the last digit.
    at_normal = theta == 0
    np.testing.assert_array_equal(value[at_normal], cli[at_normal, 0:3])
    np.testing.assert_array_equal(error[at_normal], cli[at_normal, 3:6])
    # Elsewhere the CLI builds wo with float32 sin/cos, numpy with float64: the
    # directions may differ in the last bit, the albedos in the sixth digit.
    np.testing.assert_allclose(value, cli[:, 0:3], rtol=1e-5)


def test_eval_conventional_is_f_over_cos_theta_i():
    fabric = weft.Fabric.preset("linen-plain")
    wi, wo = direction_pairs(100, seed=9)
    f, F = fabric.eval_conventional(wi, wo), fabric.eval(wi, wo)
    cos_i = (wi / np.linalg.norm(wi, axis=1, keepdims=True))[:, 2]
    up = cos_i > 0.05
    np.testing.assert_allclose(f[up] * cos_i[up, None], F[up], rtol=1e-5)
    assert (f[cos_i <= 0] == 0).all()


def test_one_vector_gives_one_row():
    fabric = weft.Fabric.preset("velvet")
    f = fabric.eval([0.3, 0.0, 1.0], [0.0, 0.2, 1.0])
    assert f.shape == (3,)
    np.testing.assert_array_equal(f, fabric.eval([[0.3, 0.0, 1.0]], [[0.0, 0.2, 1.0]])[0])
    assert np.shape(fabric.pdf([0, 0, 1], [0, 0.1, 1])) == ()
    assert fabric.albedo([0, 0, 1]).shape == (3,)
