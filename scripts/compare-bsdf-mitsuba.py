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
]

# The bump map case's height field: 5 x 4 grey texels of a smooth bump, linear (EXR).
HEIGHT_EXR = os.path.join(os.environ.get("TMPDIR", "/tmp"), "weft-compare-height.exr")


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
    # weft's uv is Mitsuba's (u, 1 - v) (its bitmaps look up at (u, 1 - v)): a bitmap is
    # given Mitsuba's uv, and the plane weft parameterises by its frame (dp/du = x,
    # dp/dv = y in weft's v, for bumpmap) has Mitsuba's dp/dv = -y.
    flip_v = "bitmap" in xml
    for wi, wo, uv in ps:
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*wo)
        si.uv = mi.Point2f(uv[0], 1.0 - uv[1]) if flip_v else mi.Point2f(*uv)
        si.sh_frame = mi.Frame3f(mi.Vector3f(1, 0, 0), mi.Vector3f(0, 1, 0), mi.Vector3f(0, 0, 1))
        si.n = mi.Normal3f(0, 0, 1)
        si.dp_du = mi.Vector3f(1, 0, 0)
        si.dp_dv = mi.Vector3f(0, -1 if flip_v else 1, 0)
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


def rel(a, b):
    """Relative difference, 0 where both are below 1e-6 (both zero to float precision)."""
    m = max(abs(a), abs(b))
    return 0.0 if m < 1e-6 else abs(a - b) / m


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--weft", default=os.path.join("target", "release", "weft"))
    ap.add_argument("--pairs", type=int, default=2000)
    ap.add_argument("--only", help="run only the cases whose label contains this")
    args = ap.parse_args()
    ensure_mitsuba()
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    print(f"Mitsuba {mi.__version__} scalar_rgb vs {args.weft}, {args.pairs} pairs a case")
    print(f"{'material and parameters':48} {'eval':>10} {'pdf':>10}  worst pair (eval)")
    write_height()
    for k, (label, transmits, xml) in enumerate(CASES):
        if args.only and args.only not in label:
            continue
        xml = xml.replace("HEIGHT_EXR", HEIGHT_EXR)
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


if __name__ == "__main__":
    main()
