"""weft.mitsuba: the `microcylinder` plugin in Mitsuba 3's scalar_rgb and llvm_ad_rgb
variants, against weft's own kernels and renderer. Skipped without mitsuba; the llvm
tests are skipped when Dr.Jit finds no libLLVM."""

import glob
import os
import re

import numpy as np
import pytest

import weft

from conftest import REPO

if "DRJIT_LIBLLVM_PATH" not in os.environ:
    found = sorted(glob.glob("/usr/lib/*/libLLVM-1[5-9]*.so*") + glob.glob("/usr/lib/*/libLLVM.so.1[5-9]*"))
    if found:
        os.environ["DRJIT_LIBLLVM_PATH"] = found[-1]

mi = pytest.importorskip("mitsuba")
import drjit as dr  # noqa: E402  (after mitsuba)

import weft.mitsuba  # noqa: E402


def use(variant):
    try:
        mi.set_variant(variant)
    except Exception as error:  # no libLLVM
        pytest.skip(f"mitsuba variant {variant} unavailable: {error}")
    weft.mitsuba.register()


def directions(n, seed, lower=False):
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(n, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    if not lower:
        w[:, 2] = np.abs(w[:, 2])
    # Values a float32 holds: Mitsuba's arrays are float32.
    return w.astype(np.float32).astype(np.float64)


def interaction(wi, uv=None):
    """A wavefront (or, in scalar_rgb, one lane) of surface interactions with local wi."""
    n = len(wi)
    si = dr.zeros(mi.SurfaceInteraction3f, n) if n > 1 else mi.SurfaceInteraction3f()
    col = (lambda a: mi.Float(np.ascontiguousarray(a, dtype=np.float32))) if n > 1 else (lambda a: float(a[0]))
    si.wi = mi.Vector3f(col(wi[:, 0]), col(wi[:, 1]), col(wi[:, 2]))
    if uv is not None:
        si.uv = mi.Point2f(col(uv[:, 0]), col(uv[:, 1]))
    return si, col


def rows(value, width):
    a = np.asarray(value, dtype=np.float64)
    return a.reshape(-1, 1) if width == 1 else (a.reshape(width, 1) if a.ndim == 1 else a).T


PROPS = """<bsdf version="3.0.0" type="microcylinder">
    <string name="preset" value="polyester-satin-charmeuse"/><string name="back" value="velvet"/>
    <float name="warp.gamma_s" value="9"/><rgb name="weft.albedo" value="0.2, 0.5, 0.1"/>
    <float name="rotation" value="30"/><float name="back.weft.kd" value="0.5"/>
</bsdf>"""


def expected_cloth():
    front = weft.Fabric.from_toml('preset = "polyester-satin-charmeuse"\n[warp]\ngamma_s = 9.0\n'
                                  "[weft]\nalbedo = [0.2, 0.5, 0.1]\n")
    back = weft.Fabric.from_toml('preset = "velvet"\n[weft]\nkd = 0.5\n')
    return weft.Cloth(front, back, rotation=30.0)


@pytest.mark.parametrize("variant", ["scalar_rgb", "llvm_ad_rgb"])
def test_the_plugin_is_weft(variant):
    use(variant)
    bsdf = mi.load_string(PROPS)
    cloth = expected_cloth()
    n = 1 if variant.startswith("scalar") else 500
    ctx = mi.BSDFContext()
    for seed in range(3 if n == 1 else 1):
        v, l = directions(n, seed, lower=True), directions(n, seed + 100, lower=True)
        si, col = interaction(v)
        wo = mi.Vector3f(col(l[:, 0]), col(l[:, 1]), col(l[:, 2]))
        f, p = bsdf.eval_pdf(ctx, si, wo)
        # Mitsuba's si.wi is weft's wo (towards the viewer), Mitsuba's wo is weft's wi.
        np.testing.assert_array_equal(rows(f, 3).astype(np.float32), cloth.eval(l, v).reshape(-1, 3))
        np.testing.assert_array_equal(rows(p, 1)[:, 0].astype(np.float32), np.reshape(cloth.pdf(v, l), -1))
        np.testing.assert_array_equal(rows(bsdf.eval(ctx, si, wo), 3), rows(f, 3))
        u = np.random.default_rng(seed).random((n, 3))
        bs, weight = bsdf.sample(ctx, si, col(u[:, 0]), mi.Point2f(col(u[:, 1]), col(u[:, 2])))
        wi, w, pdf = cloth.sample(v, u)
        # A failed draw: pdf and weight 0 (the plugin's wo is then the normal, unused).
        drawn = np.reshape(pdf, -1) > 0
        assert drawn.mean() > 0.5
        np.testing.assert_array_equal(rows(bs.wo, 3).astype(np.float32)[drawn], np.reshape(wi, (-1, 3))[drawn])
        np.testing.assert_array_equal(rows(bs.pdf, 1)[:, 0].astype(np.float32), np.reshape(pdf, -1))
        np.testing.assert_array_equal(rows(weight, 3).astype(np.float32), np.reshape(w, (-1, 3)))


@pytest.mark.parametrize("variant", ["scalar_rgb", "llvm_ad_rgb"])
def test_textured_albedo(variant):
    use(variant)
    bsdf = mi.load_dict({"type": "microcylinder", "preset": "velvet",
                         "warp_albedo": {"type": "checkerboard",
                                         "color0": {"type": "rgb", "value": [0.4, 0.05, 0.3]},
                                         "color1": {"type": "rgb", "value": [0.1, 0.05, 0.45]}}})
    velvet = weft.Fabric.preset("velvet")
    cloth = weft.Cloth(velvet)
    n = 1 if variant.startswith("scalar") else 64
    uv = np.column_stack([np.linspace(0.05, 0.95, n), np.full(n, 0.2)]) if n > 1 else np.array([[0.2, 0.2]])
    v, l = directions(n, 1), directions(n, 2)
    si, col = interaction(v, uv)
    f = rows(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(col(l[:, 0]), col(l[:, 1]), col(l[:, 2]))), 3)
    # Mitsuba's checkerboard: color0 where floor(2u) + floor(2v) is even.
    even = (np.floor(2 * uv[:, 0]) + np.floor(2 * uv[:, 1])) % 2 == 0
    warp = np.where(even[:, None], [0.4, 0.05, 0.3], [0.1, 0.05, 0.45])
    albedo = np.hstack([warp, np.tile(velvet.params["weft"]["albedo"], (n, 1))])
    np.testing.assert_allclose(f, cloth.eval(l, v, albedo=albedo).reshape(-1, 3), rtol=1e-6, atol=1e-9)


def test_bad_properties():
    use("scalar_rgb")
    with pytest.raises(Exception, match=r"unknown preset 'velvit'.*did you mean 'velvet'"):
        mi.load_dict({"type": "microcylinder", "preset": "velvit"})
    with pytest.raises(Exception, match=r"warp\.gamma_ss.*did you mean 'warp\.gamma_s'"):
        mi.load_dict({"type": "microcylinder", "preset": "velvet", "warp_gamma_ss": 3.0})
    with pytest.raises(Exception, match=r"warp\.eta"):
        mi.load_dict({"type": "microcylinder", "preset": "velvet", "warp_eta": 0.5})


def test_a_fabric_file_next_to_the_scene(tmp_path):
    use("scalar_rgb")
    (tmp_path / "mine.toml").write_text('preset = "silk-shot"\n[weft]\ngamma_v = 21.5\n')
    (tmp_path / "s.xml").write_text('<scene version="3.0.0"><bsdf type="microcylinder" id="c">'
                                    '<string name="fabric" value="mine.toml"/></bsdf>'
                                    '<shape type="rectangle"><ref id="c"/></shape></scene>')
    scene = mi.load_file(str(tmp_path / "s.xml"))
    bsdf = scene.shapes()[0].bsdf()
    assert bsdf.cloth._core.front.params()["weft"]["gamma_v"] == 21.5


def test_dict_names():
    assert weft.mitsuba.weft_name("warp_gamma_s") == "warp.gamma_s"
    assert weft.mitsuba.weft_name("back_weft_kd") == "back.weft.kd"
    assert weft.mitsuba.weft_name("back") == "back"
    assert weft.mitsuba.weft_name("tangent_samples") == "tangent_samples"
    assert weft.mitsuba.weft_name("warp.albedo") == "warp.albedo"
    use("scalar_rgb")
    a = mi.load_dict({"type": "microcylinder", "preset": "velvet", "warp_gamma_s": 3.0, "back": "linen-plain",
                      "back_weft_kd": 0.25})
    assert a.cloth._core.front.params()["warp"]["gamma_s"] == 3.0
    assert a.cloth._core.back.params()["weft"]["kd"] == 0.25


SCENE = """<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="4"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, -3, 2" target="0, 0, 0" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
        <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="24"/><rfilter type="box"/></film>
    </sensor>
    <shape type="rectangle">
        <bsdf type="microcylinder"><string name="preset" value="polyester-satin-charmeuse"/>
            <float name="rotation" value="30"/></bsdf>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
</scene>
"""


@pytest.mark.parametrize("variant", ["scalar_rgb", "llvm_ad_rgb"])
def test_a_scene_renders_in_both_renderers(variant, tmp_path):
    use(variant)
    path = tmp_path / "cloth.xml"
    path.write_text(SCENE)
    scene = mi.load_file(str(path))
    spp = 16 if variant.startswith("scalar") else 256
    theirs = np.array(mi.render(scene, spp=spp))
    ours, stats = weft.render(path, spp=256)
    assert np.isfinite(theirs).all()
    # The whole image's mean, within five standard errors of both renders' noise.
    noise = np.array(stats["mean_standard_error"]) * np.sqrt(1 + 256 / spp)
    d = np.abs(theirs.mean(axis=(0, 1)) - ours.mean(axis=(0, 1)))
    assert (d < 5 * noise + 1e-4).all(), (d, noise)


def test_jit_calls_see_whole_wavefronts(tmp_path):
    use("llvm_ad_rgb")
    path = tmp_path / "cloth.xml"
    path.write_text(SCENE)
    scene = mi.load_file(str(path))
    calls = []
    for bsdf in scene.shapes()[0].bsdf(), :
        inner = bsdf.cloth

        class Counting:
            def __getattr__(self, name):
                method = getattr(inner, name)

                def counted(*args, **kwargs):
                    calls.append((name, len(np.atleast_2d(args[0]))))
                    return method(*args, **kwargs)
                return counted
        bsdf.cloth = Counting()
    mi.render(scene, spp=4)
    lanes = 24 * 24 * 4
    assert calls and len(calls) < 40, len(calls)
    assert max(n for _, n in calls) > lanes // 4, calls
