"""Render Mitsuba 3's documentation scenes in weft and in Mitsuba 3 and compare them.

Called by scripts/mitsuba-compat.sh (which sets up the Python environment and the weft
binary); see that script for the options. Each scene is rendered at 1/8 of its film size
(at least 1 pixel) and at the same sample count in both renderers. Mitsuba's side uses its
parser API (mitsuba.parser) to change the film size and sample count in memory, so the
corpus is read in place and never copied or rewritten.

Per scene it prints: whether weft loads and renders it (else weft's first error line), the
relative difference of the image means, and the fraction of 8x8 pixel blocks whose means
agree within 8%. A scene "matches" when the means agree within 3% and 90% of the blocks
agree within 8%.
"""

import argparse
import os
import re
import subprocess
import sys
import time

import numpy as np

# Kinds outside weft's scope: polarisation, hair, curves, SDF grids, participating media
# and measured BSDFs.
OUT_OF_SCOPE = re.compile(r"polari|pplastic|stokes|hair|curve|sdfgrid|medium|measured")

BASE_RESOLVER = None

MEAN_TOL = 0.03
BLOCK_TOL = 0.08
BLOCK_FRACTION = 0.90
BLOCK = 8


def mitsuba_render(mi, path, spp, scale):
    """Render `path` in Mitsuba at 1/`scale` film size; an (h, w, 3) float array."""
    config = mi.parser.ParserConfig(mi.variant())
    # Mitsuba's file resolver is global and <path> prepends to it for good: start every
    # scene from a fresh one, so a scene cannot find files through an earlier one's paths.
    resolver = mi.FileResolver(BASE_RESOLVER)
    # What mi.load_file adds: the scene's own folder.
    resolver.prepend(os.path.dirname(os.path.abspath(path)))
    mi.set_file_resolver(resolver)
    try:
        state = mi.parser.parse_file(config, path, spp=spp)
    except RuntimeError as e:
        # A scene without $spp rejects the parameter as unused.
        if "unused parameters" not in str(e):
            raise
        state = mi.parser.parse_file(config, path)
    # What mi.load_file does between parsing and instantiating (references, upgrades).
    mi.parser.transform_all(config, state)
    size = None
    for node in state.nodes:
        if node.type == mi.ObjectType.Film:
            w = int(node.props.get("width", 768))
            h = int(node.props.get("height", 576))
            size = (max(1, w // scale), max(1, h // scale))
            node.props["width"] = size[0]
            node.props["height"] = size[1]
        elif node.type == mi.ObjectType.Sampler:
            node.props["sample_count"] = spp
    scene = mi.parser.instantiate(config, state)
    if isinstance(scene, list):
        scene = scene[0]
    image = np.array(mi.render(scene, spp=spp), dtype=np.float64)
    if image.ndim == 2:
        image = image[:, :, None]
    if image.shape[2] == 1:
        image = np.repeat(image, 3, axis=2)
    return image[:, :, :3], size or (image.shape[1], image.shape[0])


def read_exr_rgb(mi, path):
    """The R, G, B channels of an EXR weft wrote."""
    bitmap = mi.Bitmap(path)
    names = [c for c in bitmap.channel_names()] if hasattr(bitmap, "channel_names") else None
    data = np.array(bitmap, dtype=np.float64)
    if data.ndim == 2:
        data = data[:, :, None]
    if names:
        idx = [names.index(c) for c in ("R", "G", "B") if c in names]
        if len(idx) == 3:
            return data[:, :, idx]
    return data[:, :, :3]


def compare(a, b):
    """(relative difference of the means, fraction of 8x8 blocks within BLOCK_TOL) of
    weft's image `a` against Mitsuba's `b`."""
    ma, mb = float(a.mean()), float(b.mean())
    mean_diff = abs(ma - mb) / max(mb, 1e-6)
    h, w = b.shape[:2]
    bh, bw = max(1, h // BLOCK), max(1, w // BLOCK)
    ok = total = 0
    # Blocks darker than 1% of the image mean are compared in absolute terms against that
    # floor, so black background blocks do not count as mismatches from a few stray samples.
    floor = max(0.01 * mb, 1e-6)
    for by in range(bh):
        for bx in range(bw):
            ys = slice(by * BLOCK, min(h, (by + 1) * BLOCK) if by < bh - 1 else h)
            xs = slice(bx * BLOCK, min(w, (bx + 1) * BLOCK) if bx < bw - 1 else w)
            va, vb = float(a[ys, xs].mean()), float(b[ys, xs].mean())
            total += 1
            if abs(va - vb) <= BLOCK_TOL * max(vb, floor):
                ok += 1
    return mean_diff, ok / max(total, 1)


def first_error_line(text, scenes_dir):
    """weft's first error line, with the corpus folder and the "loading the scene" prefix
    cut so the table stays readable."""
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    line = next((l for l in lines if "error" in l.lower()), lines[0] if lines else "(no message)")
    line = re.sub(r"^error: loading the scene [^:]*: ", "", line)
    return line.replace(scenes_dir.rstrip("/") + "/", "")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("corpus")
    p.add_argument("--weft", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--spp", type=int, default=32)
    p.add_argument("--scale", type=int, default=8)
    p.add_argument("--variant", default="scalar_rgb")
    p.add_argument("--only", default="", help="regular expression on scene names")
    p.add_argument("--timeout", type=int, default=300)
    args = p.parse_args()

    import mitsuba as mi

    mi.set_variant(args.variant)
    mi.set_log_level(mi.LogLevel.Error)
    # The resolver as Mitsuba starts (it finds the plugins too), restored for every scene.
    global BASE_RESOLVER
    BASE_RESOLVER = mi.FileResolver(mi.file_resolver())

    corpus = os.path.realpath(args.corpus)
    scenes_dir = os.path.join(corpus, "docs", "scenes")
    if not os.path.isdir(scenes_dir):
        scenes_dir = corpus
    names = sorted(n for n in os.listdir(scenes_dir) if n.endswith(".xml"))
    skipped = [n for n in names if OUT_OF_SCOPE.search(n)]
    names = [n for n in names if not OUT_OF_SCOPE.search(n)]
    if args.only:
        names = [n for n in names if re.search(args.only, n)]
    os.makedirs(args.out, exist_ok=True)

    print(f"# {len(names)} scenes in scope ({len(skipped)} out of scope), "
          f"spp {args.spp}, 1/{args.scale} film size, Mitsuba {mi.__version__} {args.variant}")
    print(f"{'scene':44} {'weft':6} {'mean':>7} {'blocks':>7}  note")
    rendered = matched = 0
    for name in names:
        path = os.path.join(scenes_dir, name)
        stem = name[:-4]
        t0 = time.time()
        cached = os.path.join(args.out, f"{stem}.{args.variant}.spp{args.spp}.scale{args.scale}.exr")
        try:
            if os.path.exists(cached):
                # Mitsuba's image from an earlier run into the same folder (OUT).
                ref = np.array(mi.Bitmap(cached), dtype=np.float64)[:, :, :3]
                size = (ref.shape[1], ref.shape[0])
            else:
                ref, size = mitsuba_render(mi, path, args.spp, args.scale)
                mi.Bitmap(ref.astype(np.float32)).write(cached)
        except Exception as e:  # a scene Mitsuba itself cannot render is reported as such
            msg = " ".join(str(e).split())
            print(f"{stem:44} {'-':6} {'':>7} {'':>7}  Mitsuba fails: {msg[-200:]}", flush=True)
            continue
        t1 = time.time()
        out = os.path.join(args.out, stem + ".weft.exr")
        # -D spp as Mitsuba's parse_file(spp=...) gets it: some scenes take $spp without a
        # default.
        cmd = [args.weft, "render", path, "-D", f"spp={args.spp}", "--spp", str(args.spp),
               "--resolution", f"{size[0]}x{size[1]}", "-o", out]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
            code, err = run.returncode, run.stderr
        except subprocess.TimeoutExpired:
            code, err = -1, f"timed out after {args.timeout} s"
        t2 = time.time()
        if code != 0 or not os.path.exists(out):
            msg = first_error_line(err, scenes_dir)
            print(f"{stem:44} {'fails':6} {'':>7} {'':>7}  {msg[:160]}", flush=True)
            continue
        rendered += 1
        img = read_exr_rgb(mi, out)
        if img.shape != ref.shape:
            print(f"{stem:44} {'loads':6} {'':>7} {'':>7}  size {img.shape} != Mitsuba's {ref.shape}")
            continue
        mean_diff, blocks = compare(img, ref)
        ok = mean_diff <= MEAN_TOL and blocks >= BLOCK_FRACTION
        matched += ok
        warn = [l for l in err.splitlines()
                if "warning" in l.lower() and "given with -D is not used" not in l]
        note = ("match" if ok else "differs") + f"  ({t1 - t0:.1f} s Mitsuba, {t2 - t1:.1f} s weft)"
        if warn:
            note += f"  {len(warn)} warning(s): {warn[0].strip()[:100]}"
        print(f"{stem:44} {'loads':6} {100 * mean_diff:6.1f}% {100 * blocks:6.1f}%  {note}",
              flush=True)
    print(f"# total: {rendered} of {len(names)} render in weft, {matched} match Mitsuba "
          f"(mean within {100 * MEAN_TOL:.0f}%, {100 * BLOCK_FRACTION:.0f}% of {BLOCK}x{BLOCK} "
          f"blocks within {100 * BLOCK_TOL:.0f}%)")


if __name__ == "__main__":
    sys.exit(main())
