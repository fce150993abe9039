"""Renders one scene with `weft render` (weft.render) and with Mitsuba 3 + weft.mitsuba,
and compares them: mean difference per channel (with its standard error), the largest
16x16-block difference, PNGs side by side. Optionally times the Mitsuba render against the
same scene with `diffuse` in place of every `microcylinder`.

    python compare_mitsuba.py scenes/two-fabrics.xml --res 256 --spp 1024 --out /tmp/cmp
"""

import argparse
import pathlib
import re
import time

import numpy as np


def to_png(path, image):
    import mitsuba as mi

    mi.util.write_bitmap(str(path), np.ascontiguousarray(image, dtype=np.float32), write_async=False)


def block_means(image, size=16):
    h, w, _ = image.shape
    return image[: h // size * size, : w // size * size].reshape(h // size, size, w // size, size, 3).mean(axis=(1, 3))


def mitsuba_render(mi, scene, spp, passes):
    """The average of `passes` renders of spp / passes samples, with different seeds (so no
    wavefront holds every sample at once)."""
    per = spp // passes
    images = [np.array(mi.render(scene, spp=per, seed=k)) for k in range(passes)]
    return np.mean(images, axis=0), np.std(images, axis=0) / np.sqrt(passes)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("scene")
    p.add_argument("--res", type=int, default=256)
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--passes", type=int, default=16)
    p.add_argument("--variant", default="llvm_ad_rgb")
    p.add_argument("--out", default="/tmp/weft-vs-mitsuba")
    p.add_argument("--time-diffuse", action="store_true")
    args = p.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    import mitsuba as mi

    mi.set_variant(args.variant)
    import weft
    import weft.mitsuba

    weft.mitsuba.register()
    defines = {"res": args.res, "spp": args.spp}
    t = time.time()
    ours, stats = weft.render(args.scene, spp=args.spp, resolution=(args.res, args.res), defines=defines)
    print(f"weft: {time.time() - t:.1f} s, mean {ours.mean(axis=(0, 1))}, "
          f"standard error of the mean {stats['mean_standard_error']}")
    scene = mi.load_file(args.scene, **{k: str(v) for k, v in defines.items()})
    mitsuba_render(mi, scene, args.passes, args.passes)  # compile the kernels
    t = time.time()
    theirs, sem = mitsuba_render(mi, scene, args.spp, args.passes)
    t_cloth = time.time() - t
    print(f"mitsuba + weft.mitsuba ({args.variant}): {t_cloth:.1f} s, mean {theirs.mean(axis=(0, 1))}")
    np.save(out / "weft.npy", ours)
    np.save(out / "mitsuba.npy", theirs)
    to_png(out / "weft.png", ours)
    to_png(out / "mitsuba.png", theirs)
    to_png(out / "side-by-side.png", np.concatenate([ours, np.ones_like(ours[:, :4]), theirs], axis=1))
    to_png(out / "difference-x4.png", 4 * np.abs(ours - theirs))

    d = ours.mean(axis=(0, 1)) - theirs.mean(axis=(0, 1))
    rel = d / theirs.mean(axis=(0, 1))
    se = np.sqrt(np.square(stats["mean_standard_error"]) + np.square(sem).sum(axis=(0, 1)) / sem[..., 0].size ** 2)
    print(f"mean difference weft - mitsuba per channel: {d} ({100 * rel} %), standard error {se}")
    bw, bm = block_means(ours), block_means(theirs)
    diff = np.abs(bw - bm)
    k = np.unravel_index(np.argmax(diff.max(axis=2)), diff.shape[:2])
    print(f"largest 16x16-block difference: {diff[k]} at block (row {k[0]}, col {k[1]}) "
          f"(weft {bw[k]}, mitsuba {bm[k]}, relative {diff[k] / np.maximum(bm[k], 1e-6)})")
    print(f"median block difference (relative): {np.median(diff / np.maximum(bm, 1e-3))}")

    if args.time_diffuse:
        text = pathlib.Path(args.scene).read_text()
        text = re.sub(r'<bsdf type="microcylinder">.*?</bsdf>', '<bsdf type="diffuse"/>', text, flags=re.S)
        resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
        resolver.prepend(str(pathlib.Path(args.scene).resolve().parent))
        plain = mi.load_string(text, **{k: str(v) for k, v in defines.items()})
        mitsuba_render(mi, plain, args.passes, args.passes)
        t = time.time()
        mitsuba_render(mi, plain, args.spp, args.passes)
        t_diffuse = time.time() - t
        print(f"same scene with diffuse in place of the cloth: {t_diffuse:.1f} s "
              f"(cloth {t_cloth:.1f} s, {t_cloth / t_diffuse:.1f}x)")


if __name__ == "__main__":
    main()
