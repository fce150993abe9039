#!/usr/bin/env python3
"""Compare weft's materials with Mitsuba 3's, direction pair by direction pair.

For every case below (a Mitsuba `<bsdf>` element), both renderers evaluate eval (the BSDF
times |cos theta_i|) and pdf on the same pairs of local directions; the script prints the
largest relative difference of each, per material and parameter set, and the pair where
it occurs. Mitsuba runs in its `scalar_rgb` variant, weft through its hidden
`weft bsdf material` subcommand.

Run by hand (not in CI), from the repository root:

    cargo build --release -p weft-cli
    python3 scripts/compare-bsdf-mitsuba.py [--weft target/release/weft] [--pairs 2000]

Cases whose lobes are delta lobes (smooth conductors, plastic's coat) have no eval to
compare; for them (the SAMPLE_CASES) both renderers also sample the material for the same
random numbers, and the script compares the sampled direction, the weight and the pdf.

With --texture-audit, the script prints for every bsdf parameter of the plugins weft
reads whether Mitsuba and weft accept a texture for it (each loads the parameter as a
`checkerboard`; a number parameter refuses it): the audit table of docs/scene-format.md.

With --albedo XML, the script instead prints Mitsuba's directional albedo of that
`<bsdf>` seen from --wo: the mean of --samples sample weights (uniform random numbers),
per channel, with its standard error: the estimator of weft's furnace tests.

Without mitsuba importable, the script makes a virtual environment in
target/mitsuba-venv, installs mitsuba and numpy from PyPI there, and runs itself with it.

Mitsuba's materials are one-sided (they scatter from the front, z > 0, only); weft's are
two-sided, so pairs are drawn with wo (Mitsuba's si.wi) above the surface, except for
materials that transmit (which Mitsuba evaluates from both sides), whose wi and wo are on
both sides.
"""
import argparse
import math
import os
import random
import subprocess
import sys
import venv

VENV = os.path.join("target", "mitsuba-venv")

# (label, transmits, <bsdf> element). Every string parameter form Mitsuba accepts is also
# what weft's scene loader reads, so the same element goes to both.
CASES = [
    ("roughconductor beckmann a=0.1 Cu", False,
     '<bsdf type="roughconductor"><string name="material" value="Cu"/></bsdf>'),
    ("roughconductor beckmann a=0.4 Au", False,
     '<bsdf type="roughconductor"><string name="material" value="Au"/>'
     '<float name="alpha" value="0.4"/></bsdf>'),
    ("roughconductor beckmann au=0.05 av=0.3 a-C", False,
     '<bsdf type="roughconductor"><string name="material" value="a-C"/>'
     '<float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/></bsdf>'),
    ("roughconductor beckmann a=0.3 not visible", False,
     '<bsdf type="roughconductor"><string name="material" value="Al"/>'
     '<float name="alpha" value="0.3"/><boolean name="sample_visible" value="false"/></bsdf>'),
    ("roughconductor ggx a=0.2 eta/k", False,
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/><rgb name="eta" value="0.2, 0.9, 1.1"/>'
     '<rgb name="k" value="3.9, 2.4, 2.1"/></bsdf>'),
    ("roughconductor ggx au=0.4 av=0.1 spec", False,
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<float name="alpha_u" value="0.4"/><float name="alpha_v" value="0.1"/>'
     '<rgb name="specular_reflectance" value="0.9, 0.6, 0.3"/></bsdf>'),
    ("roughconductor ggx a=0.7 not visible W", False,
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<string name="material" value="W"/><float name="alpha" value="0.7"/>'
     '<boolean name="sample_visible" value="false"/></bsdf>'),
    ("roughdielectric beckmann a=0.1 bk7", True,
     '<bsdf type="roughdielectric"/>'),
    ("roughdielectric ggx a=0.3 water", True,
     '<bsdf type="roughdielectric"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.3"/><string name="int_ior" value="water"/></bsdf>'),
    ("roughdielectric ggx au=0.05 av=0.4 eta 1.7", True,
     '<bsdf type="roughdielectric"><string name="distribution" value="ggx"/>'
     '<float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.4"/>'
     '<float name="int_ior" value="1.7"/></bsdf>'),
    ("roughdielectric beckmann a=0.4 not visible", True,
     '<bsdf type="roughdielectric"><float name="alpha" value="0.4"/>'
     '<boolean name="sample_visible" value="false"/>'
     '<rgb name="specular_transmittance" value="0.8, 0.9, 1.0"/></bsdf>'),
    ("roughdielectric ggx a=0.2 int 1 ext 1.5", True,
     '<bsdf type="roughdielectric"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/><float name="int_ior" value="1.0"/>'
     '<float name="ext_ior" value="1.5"/></bsdf>'),
    ("roughplastic beckmann a=0.1 default", False,
     '<bsdf type="roughplastic"/>'),
    ("roughplastic ggx a=0.3 bk7/water", False,
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.3"/><string name="int_ior" value="bk7"/>'
     '<string name="ext_ior" value="water"/>'
     '<rgb name="diffuse_reflectance" value="0.1, 0.4, 0.8"/></bsdf>'),
    ("roughplastic beckmann a=0.05 nonlinear", False,
     '<bsdf type="roughplastic"><float name="alpha" value="0.05"/>'
     '<boolean name="nonlinear" value="true"/>'
     '<rgb name="diffuse_reflectance" value="0.9, 0.2, 0.1"/></bsdf>'),
    ("roughplastic ggx a=0.6 not visible spec", False,
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.6"/><boolean name="sample_visible" value="false"/>'
     '<float name="int_ior" value="1.7"/>'
     '<rgb name="specular_reflectance" value="0.5, 0.7, 0.9"/></bsdf>'),
    ("roughplastic ggx a=0.2 checkerboard", False,
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/>'
     '<texture type="checkerboard" name="diffuse_reflectance">'
     '<rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/>'
     '</texture></bsdf>'),
    ("roughplastic beckmann a=0.3 int 1 ext 1.33", False,
     '<bsdf type="roughplastic"><float name="alpha" value="0.3"/>'
     '<float name="int_ior" value="1.0"/><float name="ext_ior" value="1.33"/></bsdf>'),
    ("blendbsdf w=0.3 roughconductor Cu / roughplastic", False,
     '<bsdf type="blendbsdf"><float name="weight" value="0.3"/>'
     '<bsdf type="roughconductor"><string name="material" value="Cu"/>'
     '<string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf>'
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/></bsdf></bsdf>'),
    ("blendbsdf checkerboard weight diffuse / ggx", False,
     '<bsdf type="blendbsdf"><texture type="checkerboard" name="weight">'
     '<rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.9, 0.8, 0.7"/>'
     '</texture><bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.5, 0.8"/></bsdf>'
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/></bsdf></bsdf>'),
    ("principled default", False, '<bsdf type="principled"/>'),
    ("principled rough diffuse, flatness", False,
     '<bsdf type="principled"><rgb name="base_color" value="0.9, 0.6, 0.3"/>'
     '<float name="roughness" value="0.9"/><float name="flatness" value="0.5"/></bsdf>'),
    ("principled metallic", False,
     '<bsdf type="principled"><rgb name="base_color" value="0.9, 0.6, 0.3"/>'
     '<float name="metallic" value="1"/><float name="roughness" value="0.3"/></bsdf>'),
    ("principled half metal, spec_tint, specular", False,
     '<bsdf type="principled"><rgb name="base_color" value="0.2, 0.5, 0.8"/>'
     '<float name="metallic" value="0.5"/><float name="spec_tint" value="0.7"/>'
     '<float name="specular" value="0.8"/></bsdf>'),
    ("principled clearcoat", False,
     '<bsdf type="principled"><float name="clearcoat" value="1"/>'
     '<float name="clearcoat_gloss" value="0.7"/><float name="roughness" value="0.6"/></bsdf>'),
    ("principled sheen, sheen_tint", False,
     '<bsdf type="principled"><rgb name="base_color" value="0.9, 0.3, 0.3"/>'
     '<float name="sheen" value="1"/><float name="sheen_tint" value="0.5"/></bsdf>'),
    ("principled anisotropic", False,
     '<bsdf type="principled"><float name="anisotropic" value="0.8"/>'
     '<float name="roughness" value="0.4"/><float name="metallic" value="0.3"/></bsdf>'),
    ("principled sampling rates, eta 1.33", False,
     '<bsdf type="principled"><float name="eta" value="1.33"/><float name="clearcoat" value="0.5"/>'
     '<float name="clearcoat_sampling_rate" value="3"/>'
     '<float name="diffuse_reflectance_sampling_rate" value="0.5"/>'
     '<float name="main_specular_sampling_rate" value="2"/></bsdf>'),
    ("principled checkerboard base_color", False,
     '<bsdf type="principled"><texture type="checkerboard" name="base_color">'
     '<rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/>'
     '</texture><float name="spec_tint" value="0.5"/><float name="sheen" value="0.5"/>'
     '<float name="sheen_tint" value="1"/></bsdf>'),
    ("principled spec_trans glass", True,
     '<bsdf type="principled"><float name="spec_trans" value="1"/><float name="eta" value="1.5"/>'
     '<float name="roughness" value="0.3"/><rgb name="base_color" value="0.9, 0.95, 1"/></bsdf>'),
    ("principled spec_trans 0.6, everything", True,
     '<bsdf type="principled"><float name="spec_trans" value="0.6"/>'
     '<rgb name="base_color" value="0.7, 0.5, 0.3"/><float name="metallic" value="0.2"/>'
     '<float name="roughness" value="0.5"/><float name="anisotropic" value="0.5"/>'
     '<float name="clearcoat" value="0.5"/><float name="sheen" value="0.5"/>'
     '<float name="spec_tint" value="0.3"/></bsdf>'),
    ("principled spec_trans, eta 1", True,
     '<bsdf type="principled"><float name="spec_trans" value="0.8"/><float name="eta" value="1"/>'
     '</bsdf>'),
    ("principledthin default", True, '<bsdf type="principledthin"/>'),
    ("principledthin diff_trans, sheen", True,
     '<bsdf type="principledthin"><rgb name="base_color" value="0.3, 0.8, 0.2"/>'
     '<float name="diff_trans" value="1.2"/><float name="sheen" value="0.5"/>'
     '<float name="sheen_tint" value="0.5"/></bsdf>'),
    ("principledthin spec_trans, spec_tint", True,
     '<bsdf type="principledthin"><rgb name="base_color" value="0.9, 0.6, 0.3"/>'
     '<float name="spec_trans" value="0.7"/><float name="spec_tint" value="0.5"/>'
     '<float name="roughness" value="0.6"/></bsdf>'),
    ("principledthin everything, anisotropic", True,
     '<bsdf type="principledthin"><float name="spec_trans" value="0.4"/>'
     '<float name="diff_trans" value="0.6"/><float name="anisotropic" value="0.6"/>'
     '<float name="flatness" value="0.5"/><float name="roughness" value="0.7"/>'
     '<float name="eta" value="1.33"/>'
     '<float name="specular_transmittance_sampling_rate" value="2"/></bsdf>'),
    # "transmits": pairs from below too, where the back bsdf answers.
    ("twosided diffuse front / roughconductor back", True,
     '<bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.6, 0.9"/>'
     '</bsdf><bsdf type="roughconductor"><string name="material" value="Au"/>'
     '<float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.4"/>'
     '<string name="distribution" value="ggx"/></bsdf></bsdf>'),
    # Adapters. The normal (0.3, -0.2, 0.9) and (-0.6, 0.1, 0.5), normalised, as colours
    # (n + 1) / 2; the bump map's height is HEIGHT_EXR, written by the script.
    ("normalmap roughplastic ggx", False,
     '<bsdf type="normalmap"><rgb name="normalmap" value="0.6547, 0.3969, 0.9641"/>'
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/></bsdf></bsdf>'),
    ("normalmap roughconductor Au no fold", False,
     '<bsdf type="normalmap"><rgb name="normalmap" value="0.1190, 0.5635, 0.8175"/>'
     '<boolean name="flip_invalid_normals" value="false"/>'
     '<bsdf type="roughconductor"><string name="material" value="Au"/>'
     '<float name="alpha" value="0.3"/></bsdf></bsdf>'),
    ("normalmap diffuse no shadowing", False,
     '<bsdf type="normalmap"><rgb name="normalmap" value="0.6547, 0.3969, 0.9641"/>'
     '<boolean name="use_shadowing_function" value="false"/>'
     '<bsdf type="diffuse"/></bsdf>'),
    ("bumpmap scale 0.05 roughconductor", False,
     '<bsdf type="bumpmap"><float name="scale" value="0.05"/>'
     '<texture type="bitmap" name="h"><string name="filename" value="HEIGHT_EXR"/></texture>'
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.2"/></bsdf></bsdf>'),
    ("mask opacity 0.3 roughplastic", False,
     '<bsdf type="mask"><float name="opacity" value="0.3"/>'
     '<bsdf type="roughplastic"/></bsdf>'),
    # Textured eta and k (ETA_EXR, K_EXR below) and plastic factors; at the end, so that
    # the cases above keep their seeds (the index) and pairs.
    ("roughconductor beckmann bitmap eta, k", False,
     '<bsdf type="roughconductor"><float name="alpha" value="0.2"/>'
     '<texture type="bitmap" name="eta"><string name="filename" value="ETA_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture>'
     '<texture type="bitmap" name="k"><string name="filename" value="K_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture></bsdf>'),
    ("roughconductor ggx aniso bitmap k", False,
     '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
     '<float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.4"/>'
     '<rgb name="eta" value="0.2, 0.9, 1.1"/>'
     '<texture type="bitmap" name="k"><string name="filename" value="K_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture></bsdf>'),
    ("plastic checkerboard specular (base, pdf)", False,
     '<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.3, 0.5, 0.7"/>'
     '<texture type="checkerboard" name="specular_reflectance">'
     '<rgb name="color0" value="0.9, 0.5, 0.2"/><rgb name="color1" value="0.2, 0.4, 1.0"/>'
     '</texture></bsdf>'),
    ("plastic checkerboard diffuse, nonlinear", False,
     '<bsdf type="plastic"><boolean name="nonlinear" value="true"/>'
     '<texture type="checkerboard" name="diffuse_reflectance">'
     '<rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/></texture>'
     '<rgb name="specular_reflectance" value="0.6"/></bsdf>'),
    ("roughplastic checkerboard specular", False,
     '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
     '<float name="alpha" value="0.3"/>'
     '<texture type="checkerboard" name="specular_reflectance">'
     '<rgb name="color0" value="0.9, 0.5, 0.2"/><rgb name="color1" value="0.2, 0.4, 1.0"/>'
     '</texture></bsdf>'),
]

# (label, <bsdf> element) of materials with delta lobes, compared by sampling: wo above
# the surface, (sample1, sample2) uniform, uv uniform. Checkerboards test the textures.
# Textured eta and k are bitmaps (ETA_EXR, K_EXR, written by the script: Mitsuba's
# checkerboard takes reflectances in [0, 1] only): one row of two texels, looked up nearest,
# so that the left and right halves of uv space are two different conductors.
SAMPLE_CASES = [
    ("conductor Au", '<bsdf type="conductor"><string name="material" value="Au"/></bsdf>'),
    ("conductor bitmap eta, k", '<bsdf type="conductor">'
     '<texture type="bitmap" name="eta"><string name="filename" value="ETA_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture>'
     '<texture type="bitmap" name="k"><string name="filename" value="K_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture></bsdf>'),
    ("conductor bitmap eta, k = 1", '<bsdf type="conductor">'
     '<texture type="bitmap" name="eta"><string name="filename" value="ETA_EXR"/>'
     '<string name="filter_type" value="nearest"/></texture></bsdf>'),
    ("plastic default", '<bsdf type="plastic"/>'),
    ("plastic nonlinear spec rgb", '<bsdf type="plastic"><boolean name="nonlinear" value="true"/>'
     '<rgb name="diffuse_reflectance" value="0.1, 0.4, 0.8"/>'
     '<rgb name="specular_reflectance" value="0.9, 0.6, 0.3"/></bsdf>'),
    ("plastic checkerboard specular", '<bsdf type="plastic">'
     '<rgb name="diffuse_reflectance" value="0.3, 0.5, 0.7"/>'
     '<texture type="checkerboard" name="specular_reflectance">'
     '<rgb name="color0" value="0.9, 0.5, 0.2"/><rgb name="color1" value="0.2, 0.4, 1.0"/>'
     '</texture></bsdf>'),
    ("plastic checkerboard diffuse and specular", '<bsdf type="plastic">'
     '<float name="int_ior" value="1.7"/>'
     '<texture type="checkerboard" name="diffuse_reflectance">'
     '<rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/></texture>'
     '<texture type="checkerboard" name="specular_reflectance">'
     '<rgb name="color0" value="0.9, 0.5, 0.2"/><rgb name="color1" value="0.2, 0.4, 1.0"/>'
     '</texture></bsdf>'),
]

# The bump map case's height field: 5 x 4 grey texels of a smooth bump, linear (EXR).
HEIGHT_EXR = os.path.join(os.environ.get("TMPDIR", "/tmp"), "weft-compare-height.exr")


ETA_EXR = os.path.join(os.environ.get("TMPDIR", "/tmp"), "weft-compare-eta.exr")
K_EXR = os.path.join(os.environ.get("TMPDIR", "/tmp"), "weft-compare-k.exr")


def write_eta_k():
    import mitsuba as mi
    import numpy as np

    eta = np.array([[[0.2, 0.9, 1.1], [0.27, 0.68, 1.3]]], dtype=np.float32)
    k = np.array([[[3.9, 2.4, 2.1], [0.5, 1.0, 4.0]]], dtype=np.float32)
    mi.Bitmap(eta, mi.Bitmap.PixelFormat.RGB).write(ETA_EXR)
    mi.Bitmap(k, mi.Bitmap.PixelFormat.RGB).write(K_EXR)


def textures(xml):
    return (xml.replace("HEIGHT_EXR", HEIGHT_EXR).replace("ETA_EXR", ETA_EXR)
            .replace("K_EXR", K_EXR))


def write_height():
    import mitsuba as mi
    import numpy as np

    y, x = np.mgrid[0:4, 0:5]
    h = 0.5 + 0.3 * np.sin(1.3 * x) * np.cos(0.9 * y) + 0.02 * x * y
    rgb = np.repeat(h.astype(np.float32)[:, :, None], 3, axis=2)
    mi.Bitmap(rgb, mi.Bitmap.PixelFormat.RGB).write(HEIGHT_EXR)


def ensure_mitsuba():
    """Import mitsuba, or re-run this script in a venv where it is installed."""
    try:
        import mitsuba  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python")
    if os.environ.get("WEFT_COMPARE_IN_VENV"):
        sys.exit("mitsuba is still not importable in " + VENV)
    if not os.path.exists(py):
        print(f"creating {VENV} and installing mitsuba from PyPI ...", file=sys.stderr)
        venv.create(VENV, with_pip=True)
        subprocess.check_call([py, "-m", "pip", "install", "-q", "mitsuba", "numpy"])
    os.environ["WEFT_COMPARE_IN_VENV"] = "1"
    os.execv(py, [py] + sys.argv)


def hemisphere(rng, sign):
    """A direction uniform over the hemisphere of z's sign, a tenth of them grazing."""
    z = rng.uniform(0.0, 0.08) if rng.random() < 0.1 else rng.random()
    z = max(z, 1e-3)
    r = math.sqrt(max(0.0, 1.0 - z * z))
    phi = 2.0 * math.pi * rng.random()
    return (r * math.cos(phi), r * math.sin(phi), sign * z)


def pairs(n, transmits, seed):
    rng = random.Random(seed)
    out = []
    for i in range(n):
        # Transmitting materials are seen from inside too (every fourth pair).
        wo = hemisphere(rng, -1.0 if transmits and i % 4 == 3 else 1.0)
        wi = hemisphere(rng, -1.0 if transmits and i % 2 else 1.0)
        out.append((wi, wo, (rng.random(), rng.random())))
    return out


def mitsuba_values(xml, ps):
    import mitsuba as mi

    bsdf = mi.load_string(xml.replace("<bsdf ", '<bsdf version="3.0.0" ', 1))
    ctx = mi.BSDFContext()
    out = []
    # Both get the same uv, Mitsuba's (`weft bsdf material` maps it to weft's (u, 1 - v)
    # as the scene loader does). The plane weft parameterises by its frame (dp/du = x,
    # dp/dv = y in weft's v, v up, for bumpmap) has Mitsuba's dp/dv = -y.
    for wi, wo, uv in ps:
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*wo)
        si.uv = mi.Point2f(*uv)
        si.sh_frame = mi.Frame3f(mi.Vector3f(1, 0, 0), mi.Vector3f(0, 1, 0), mi.Vector3f(0, 0, 1))
        si.n = mi.Normal3f(0, 0, 1)
        si.dp_du = mi.Vector3f(1, 0, 0)
        si.dp_dv = mi.Vector3f(0, -1, 0)
        f = bsdf.eval(ctx, si, mi.Vector3f(*wi))
        p = bsdf.pdf(ctx, si, mi.Vector3f(*wi))
        out.append(([float(f[0]), float(f[1]), float(f[2])], float(p)))
    return out


def weft_values(weft, xml, ps):
    text = "".join(
        f"{wi[0]!r} {wi[1]!r} {wi[2]!r} {wo[0]!r} {wo[1]!r} {wo[2]!r} {uv[0]!r} {uv[1]!r}\n"
        for wi, wo, uv in ps
    )
    run = subprocess.run(
        [weft, "bsdf", "material", "--bsdf", xml],
        input=text, capture_output=True, text=True,
    )
    if run.returncode != 0:
        raise RuntimeError(run.stderr.strip())
    out = []
    for line in run.stdout.splitlines():
        x = [float(t) for t in line.split()]
        out.append((x[:3], x[3]))
    return out


def samples_in(n, seed):
    """(wo above the surface, (sample1, sample2_x, sample2_y), uv) for sample cases."""
    rng = random.Random(seed)
    return [(hemisphere(rng, 1.0), (rng.random(), rng.random(), rng.random()),
             (rng.random(), rng.random())) for _ in range(n)]


def load_mitsuba(xml):
    import mitsuba as mi

    return mi.load_string(xml.replace("<bsdf ", '<bsdf version="3.0.0" ', 1))


def mitsuba_samples(xml, ins):
    """Mitsuba's samples: (wi, weight, pdf, delta) or None where it samples nothing."""
    import mitsuba as mi

    bsdf = load_mitsuba(xml)
    ctx = mi.BSDFContext()
    out = []
    for wo, u, uv in ins:
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*wo)
        si.uv = mi.Point2f(*uv)
        si.sh_frame = mi.Frame3f(mi.Vector3f(1, 0, 0), mi.Vector3f(0, 1, 0), mi.Vector3f(0, 0, 1))
        si.n = mi.Normal3f(0, 0, 1)
        bs, w = bsdf.sample(ctx, si, u[0], mi.Point2f(u[1], u[2]))
        if float(bs.pdf) <= 0.0 or max(float(w[0]), float(w[1]), float(w[2])) <= 0.0:
            out.append(None)
            continue
        delta = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
        out.append(([float(bs.wo[0]), float(bs.wo[1]), float(bs.wo[2])],
                    [float(w[0]), float(w[1]), float(w[2])], float(bs.pdf), bool(delta)))
    return out


def weft_samples(weft, xml, ins):
    text = "".join(
        f"{wo[0]!r} {wo[1]!r} {wo[2]!r} {u[0]!r} {u[1]!r} {u[2]!r} {uv[0]!r} {uv[1]!r}\n"
        for wo, u, uv in ins
    )
    run = subprocess.run(
        [weft, "bsdf", "material", "--sample", "--bsdf", xml],
        input=text, capture_output=True, text=True,
    )
    if run.returncode != 0:
        raise RuntimeError(run.stderr.strip())
    out = []
    for line in run.stdout.splitlines():
        if line.strip() == "none":
            out.append(None)
            continue
        x = [float(t) for t in line.split()]
        # weft reports a sample of weight 0 too (a black channel set); Mitsuba drops it.
        out.append(None if max(x[3:6]) <= 0.0 else (x[0:3], x[3:6], x[6], x[7] == 1.0))
    return out


def compare_samples(weft, label, xml, n, seed):
    """Largest relative differences of weight and pdf, the largest direction difference,
    and how many samples one renderer drew and the other did not (or drew from another
    kind of lobe)."""
    ins = samples_in(n, seed)
    mv, wv = mitsuba_samples(xml, ins), weft_samples(weft, xml, ins)
    worst_w = worst_p = worst_d = 0.0
    mismatched = 0
    for m, w in zip(mv, wv):
        if m is None and w is None:
            continue
        if m is None or w is None or m[3] != w[3]:
            mismatched += 1
            continue
        worst_w = max(worst_w, max(rel(a, b) for a, b in zip(m[1], w[1])))
        # A delta lobe's pdf is a probability in both, a density otherwise.
        worst_p = max(worst_p, rel(m[2], w[2]))
        worst_d = max(worst_d, max(abs(a - b) for a, b in zip(m[0], w[0])))
    print(f"{label:48} {worst_w:10.2e} {worst_p:10.2e}  |wi diff| {worst_d:.1e}, "
          f"{mismatched} of {n} samples drawn by one only")


def mitsuba_albedo(xml, wo, n, seed=1):
    """Mitsuba's directional albedo from wo: the mean sample weight over n samples,
    per channel, with its standard error."""
    import mitsuba as mi

    bsdf = load_mitsuba(xml)
    ctx = mi.BSDFContext()
    rng = random.Random(seed)
    si = mi.SurfaceInteraction3f()
    si.wi = mi.Vector3f(*wo)
    si.sh_frame = mi.Frame3f(mi.Vector3f(1, 0, 0), mi.Vector3f(0, 1, 0), mi.Vector3f(0, 0, 1))
    si.n = mi.Normal3f(0, 0, 1)
    s1 = [0.0] * 3
    s2 = [0.0] * 3
    for _ in range(n):
        bs, w = bsdf.sample(ctx, si, rng.random(), mi.Point2f(rng.random(), rng.random()))
        for c in range(3):
            x = float(w[c]) if float(bs.pdf) > 0.0 else 0.0
            s1[c] += x
            s2[c] += x * x
    out = []
    for c in range(3):
        mean = s1[c] / n
        var = max(0.0, (s2[c] - n * mean * mean) / (n - 1))
        out.append((mean, math.sqrt(var / n)))
    return out


# plugin: the parameters to audit (a "+" joins parameters given together).
AUDIT = {
    "diffuse": ["reflectance"],
    "conductor": ["eta", "k", "specular_reflectance"],
    "roughconductor": ["alpha", "alpha_u+alpha_v", "eta", "k", "specular_reflectance"],
    "dielectric": ["int_ior", "ext_ior", "specular_reflectance", "specular_transmittance"],
    "thindielectric": ["int_ior", "ext_ior", "specular_reflectance", "specular_transmittance"],
    "roughdielectric": ["alpha", "alpha_u+alpha_v", "int_ior", "ext_ior",
                        "specular_reflectance", "specular_transmittance"],
    "plastic": ["diffuse_reflectance", "specular_reflectance", "int_ior", "ext_ior"],
    "roughplastic": ["diffuse_reflectance", "specular_reflectance", "alpha", "int_ior",
                     "ext_ior"],
    "blendbsdf": ["weight"],
    "mask": ["opacity"],
    "normalmap": ["normalmap"],
    "bumpmap": ["scale"],
    "principled": ["base_color", "roughness", "anisotropic", "metallic", "spec_trans", "eta",
                   "specular", "spec_tint", "sheen", "sheen_tint", "flatness", "clearcoat",
                   "clearcoat_gloss", "main_specular_sampling_rate",
                   "clearcoat_sampling_rate", "diffuse_reflectance_sampling_rate"],
    "principledthin": ["base_color", "roughness", "anisotropic", "spec_trans", "eta",
                       "spec_tint", "sheen", "sheen_tint", "flatness", "diff_trans",
                       "specular_reflectance_sampling_rate",
                       "specular_transmittance_sampling_rate",
                       "diffuse_reflectance_sampling_rate",
                       "diffuse_transmittance_sampling_rate"],
}


def texture_audit(weft):
    import mitsuba as mi

    tex = lambda n: f'<texture type="checkerboard" name="{n}"/>'
    print(f"{'plugin':16} {'parameter':38} {'Mitsuba':>8} {'weft':>6}")
    for plugin, params in AUDIT.items():
        for prm in params:
            inner = "".join(tex(p) for p in prm.split("+"))
            if plugin == "blendbsdf":
                inner += '<bsdf type="diffuse"/><bsdf type="diffuse"/>'
            if plugin in ("mask", "normalmap", "bumpmap"):
                inner += '<bsdf type="diffuse"/>'
            if plugin == "bumpmap":
                inner += tex("height")
            xml = f'<bsdf type="{plugin}">{inner}</bsdf>'
            try:
                load_mitsuba(xml)
                m = "yes"
            except Exception:
                m = "no"
            run = subprocess.run([weft, "bsdf", "material", "--bsdf", xml],
                                 input="0 0 1 0 0 1\n", capture_output=True, text=True)
            w = "yes" if run.returncode == 0 else "no"
            print(f"{plugin:16} {prm:38} {m:>8} {w:>6}{'' if m == w else '  DIFFERENT'}")


def rel(a, b):
    """Relative difference, 0 where both are below 1e-6 (both zero to float precision)."""
    m = max(abs(a), abs(b))
    return 0.0 if m < 1e-6 else abs(a - b) / m


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--weft", default=os.path.join("target", "release", "weft"))
    ap.add_argument("--pairs", type=int, default=2000)
    ap.add_argument("--only", help="run only the cases whose label contains this")
    ap.add_argument("--texture-audit", action="store_true",
                    help="print which bsdf parameters take a texture, in both")
    ap.add_argument("--albedo", metavar="XML",
                    help="print Mitsuba's albedo of this <bsdf> instead of comparing")
    ap.add_argument("--wo", default="0,0,1", help="with --albedo: the direction, x,y,z")
    ap.add_argument("--samples", type=int, default=1_000_000, help="with --albedo")
    args = ap.parse_args()
    ensure_mitsuba()
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    if args.texture_audit:
        texture_audit(args.weft)
        return
    if args.albedo:
        wo = [float(t) for t in args.wo.split(",")]
        norm = math.sqrt(sum(x * x for x in wo))
        wo = [x / norm for x in wo]
        est = mitsuba_albedo(args.albedo, wo, args.samples)
        print(f"Mitsuba {mi.__version__} scalar_rgb, wo {wo}, {args.samples} samples: "
              + ", ".join(f"{m:.6f} +- {se:.6f}" for m, se in est))
        return
    print(f"Mitsuba {mi.__version__} scalar_rgb vs {args.weft}, {args.pairs} pairs a case")
    print(f"{'material and parameters':48} {'eval':>10} {'pdf':>10}  worst pair (eval)")
    write_height()
    write_eta_k()
    for k, (label, transmits, xml) in enumerate(CASES):
        if args.only and args.only not in label:
            continue
        xml = textures(xml)
        ps = pairs(args.pairs, transmits, seed=k)
        try:
            mv = mitsuba_values(xml, ps)
            wv = weft_values(args.weft, xml, ps)
        except Exception as e:  # one broken case must not hide the others
            print(f"{label:48} error: {e}")
            continue
        worst_f, worst_p, where = 0.0, 0.0, None
        for (wi, wo, _), (mf, mp), (wf, wp) in zip(ps, mv, wv):
            d = max(rel(a, b) for a, b in zip(mf, wf))
            if d > worst_f:
                worst_f, where = d, (wi, wo, mf, wf)
            worst_p = max(worst_p, rel(mp, wp))
        note = ""
        if where:
            wi, wo, mf, wf = where
            note = f"wi.z {wi[2]:.3f} wo.z {wo[2]:.3f}: mitsuba {mf[0]:.6g} weft {wf[0]:.6g}"
        print(f"{label:48} {worst_f:10.2e} {worst_p:10.2e}  {note}")
    print(f"\n{'sampled (delta lobes)':48} {'weight':>10} {'pdf':>10}")
    for k, (label, xml) in enumerate(SAMPLE_CASES):
        if args.only and args.only not in label:
            continue
        try:
            compare_samples(args.weft, label, textures(xml), args.pairs, seed=1000 + k)
        except Exception as e:
            print(f"{label:48} error: {e}")


if __name__ == "__main__":
    main()
