#!/usr/bin/env bash
# weft against Mitsuba 3 on the same scene files, interleaved, scene load excluded on both
# sides. Prints paths (camera samples) per second of each renderer and their ratio, then
# time to equal quality on the Cornell box (relative MSE against each renderer's own long
# reference, times render time).
#
#   bash scripts/bench-vs-mitsuba.sh            # the full run (about an hour on 2 cores)
#   QUICK=1 bash scripts/bench-vs-mitsuba.sh    # small sizes, one round: checks the script
#
# Environment: ROUNDS (default 3), WEFT (a weft binary; default: cargo build --release),
# MITSUBA_PYTHON (a python with mitsuba 3 and numpy; default: a venv created under
# ${XDG_CACHE_HOME:-~/.cache}/weft-bench-venv from PyPI), VARIANT (default llvm_ad_rgb,
# which needs libLLVM >= 15: the script looks for one, offers `apt-get install libllvm19`
# when run as root, and sets DRJIT_LIBLLVM_PATH), SKIP_THROUGHPUT=1 (only time to equal
# quality), SKIP_QUALITY=1 (only paths per second), KEEP=1 (keep the temp dir).
#
# The scenes, written into a temp dir:
# - cornell.xml: Mitsuba's `mi.cornell_box()` dict written as XML (same transforms, colours,
#   Gaussian filter, max depth 8), 512x512 at 64 spp;
# - sheet.xml: a 1M-triangle wavy sheet (binary PLY, flat normals), twosided diffuse, one
#   rectangle area light and a constant environment, 512x512 at 16 spp.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

rounds=${ROUNDS:-3}
variant=${VARIANT:-llvm_ad_rgb}
if [[ -n ${QUICK:-} ]]; then
    rounds=1 res=128 cb_spp=16 sheet_spp=4 sheet_n=200 q_spp=16 ref_spp=256 q_res=64
else
    res=512 cb_spp=64 sheet_spp=16 sheet_n=708 q_spp=64 ref_spp=${REF_SPP:-2048} q_res=${Q_RES:-256}
fi

# --- the renderers -------------------------------------------------------------------
if [[ -z ${WEFT:-} ]]; then
    cargo build -q --release -p weft-cli
    WEFT="${CARGO_TARGET_DIR:-$root/target}/release/weft"
fi
if [[ -z ${MITSUBA_PYTHON:-} ]]; then
    venv="${XDG_CACHE_HOME:-$HOME/.cache}/weft-bench-venv"
    if [[ ! -x $venv/bin/python ]]; then
        python3 -m venv "$venv"
        "$venv/bin/pip" install -q mitsuba numpy
    fi
    MITSUBA_PYTHON=$venv/bin/python
fi
if [[ $variant == llvm* && -z ${DRJIT_LIBLLVM_PATH:-} ]]; then
    find_llvm() { # the newest first
        local v f
        for v in 20 19 18 17 16 15; do
            for f in /usr/lib/llvm-$v/lib/libLLVM.so* /usr/lib/*-linux-gnu/libLLVM-$v.so*; do
                if [[ -e $f ]]; then echo "$f"; return; fi
            done
        done
    }
    lib=$(find_llvm || true)
    if [[ -z $lib && $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
        apt-get install -y -q libllvm19 >/dev/null
        lib=$(find_llvm || true)
    fi
    if [[ -z $lib ]]; then
        echo "no libLLVM >= 15 found (apt-get install libllvm19); using scalar_rgb" >&2
        variant=scalar_rgb
    else
        export DRJIT_LIBLLVM_PATH=$lib
    fi
fi

tmp=$(mktemp -d)
if [[ -z ${KEEP:-} ]]; then trap 'rm -rf "$tmp"' EXIT; else echo "temp dir: $tmp"; fi

# --- the scenes ----------------------------------------------------------------------
cat >"$tmp/cornell.xml" <<'EOF'
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="256"/>
    <integrator type="path"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <transform name="to_world"><lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.885809, 0.698859, 0.666422"/></bsdf>
    <bsdf type="diffuse" id="green"><rgb name="reflectance" value="0.105421, 0.37798, 0.076425"/></bsdf>
    <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.570068, 0.0430135, 0.0443706"/></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.23" y="0.19" z="0.19"/><rotate x="1" angle="90"/><translate y="0.99" z="0.01"/></transform>
        <ref id="white"/>
        <emitter type="area"><rgb name="radiance" value="18.387, 13.9873, 6.75357"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/><translate y="-1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="90"/><translate y="1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><translate z="-1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="-90"/><translate x="1"/></transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="90"/><translate x="-1"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="-17"/><translate x="0.335" y="-0.7" z="0.38"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.3" y="0.61" z="0.3"/><rotate y="1" angle="18.25"/><translate x="-0.33" y="-0.4" z="-0.28"/></transform>
        <ref id="white"/>
    </shape>
</scene>
EOF

cat >"$tmp/sheet.xml" <<'EOF'
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="512"/>
    <integrator type="path"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0, -2.2, 1.6" target="0, 0, 0" up="0, 0, 1"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="sheet.ply"/>
        <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.5, 0.4"/></bsdf></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.4"/><rotate x="1" angle="180"/><translate x="-0.8" y="-0.6" z="2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="20, 18, 15"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.3, 0.35, 0.4"/></emitter>
</scene>
EOF

"$MITSUBA_PYTHON" - "$tmp/sheet.ply" "$sheet_n" <<'EOF'
import sys
import numpy as np
path, n = sys.argv[1], int(sys.argv[2])
# An n x n vertex grid over [-1.5, 1.5]^2, z a sum of two waves: 2 (n-1)^2 triangles.
t = np.linspace(-1.5, 1.5, n, dtype=np.float32)
x, y = np.meshgrid(t, t, indexing="xy")
z = 0.08 * np.sin(9.0 * x) * np.cos(7.0 * y) + 0.05 * np.sin(23.0 * (x + 0.5 * y))
v = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype("<f4")
i = np.arange(n * n, dtype=np.int64).reshape(n, n)
a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]
tris = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
faces = np.zeros(len(tris), dtype=[("n", "u1"), ("i", "<i4", (3,))])
faces["n"] = 3
faces["i"] = tris
with open(path, "wb") as f:
    f.write(
        (
            "ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n"
        ).encode()
    )
    f.write(v.tobytes())
    f.write(faces.tobytes())
print(f"sheet: {len(tris)} triangles", file=sys.stderr)
EOF

# Mitsuba: load (untimed), one warm-up render (JIT compilation, kernel cache), then the
# timed render; prints the seconds of the timed render. Writes the image when asked.
cat >"$tmp/mi_render.py" <<'EOF'
import sys, time
import mitsuba as mi
import drjit as dr
variant, scene, res, spp, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
seed = int(sys.argv[6]) if len(sys.argv) > 6 else 0
mi.set_variant(variant)
s = mi.load_file(scene, res=res, spp=spp)
def go(seed):
    img = mi.render(s, spp=spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    return img
go(1)
t0 = time.perf_counter()
img = go(seed)
print(time.perf_counter() - t0)
if out != "-":
    mi.Bitmap(img).write(out)
EOF

cat >"$tmp/relmse.py" <<'EOF'
import sys
import numpy as np
import mitsuba as mi
mi.set_variant("scalar_rgb")
def rgb(path):
    b = mi.Bitmap(path)
    chans = dict(b.split())
    if "R" in chans:
        return np.stack([np.array(chans[c], dtype=np.float64)[..., 0] for c in "RGB"], -1)
    return np.array(b, dtype=np.float64)[..., :3]
img, ref, spp, ref_spp = rgb(sys.argv[1]), rgb(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
def raw(x):
    return np.mean((x - ref) ** 2 / (ref ** 2 + 1e-2))
if len(sys.argv) > 5:
    # The reference's own noise, estimated from an image of the reference's estimator at
    # `spp` (its error is v/spp + v/ref_spp), is subtracted from an image of another
    # estimator, whose variance is not v/spp.
    f = spp / ref_spp
    print(raw(img) - raw(rgb(sys.argv[5])) * f / (1.0 + f))
else:
    # Same estimator as the reference: its noise adds spp/ref_spp of the image's variance.
    print(raw(img) / (1.0 + spp / ref_spp))
EOF

# weft's render time: the loop alone ("N spp, T s, ..." on stderr), load excluded.
weft_render() { # scene res spp out [args...]
    local scene=$1 r=$2 spp=$3 out=$4
    shift 4
    (cd "$tmp" && "$WEFT" render "$scene" -D res="$r" --spp "$spp" -o "$out" "$@" 2>&1) |
        sed -n 's/^weft: [0-9]* spp, \([0-9.]*\) s,.*/\1/p'
}
mi_render() { # scene res spp out [seed]
    (cd "$tmp" && "$MITSUBA_PYTHON" mi_render.py "$variant" "$@")
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg); weft: $WEFT; mitsuba $variant"
declare -A wt mt
median() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
if [[ -z ${SKIP_THROUGHPUT:-} ]]; then
for ((r = 1; r <= rounds; r++)); do
    for scene in cornell sheet; do
        if [[ $scene == cornell ]]; then spp=$cb_spp; else spp=$sheet_spp; fi
        # Alternate who goes first, so drifting load falls on both.
        if ((r % 2)); then
            w=$(weft_render $scene.xml $res $spp w.png)
            m=$(mi_render $scene.xml $res $spp -)
        else
            m=$(mi_render $scene.xml $res $spp -)
            w=$(weft_render $scene.xml $res $spp w.png)
        fi
        wt[$scene]+="$w "
        mt[$scene]+="$m "
        printf 'round %d %-8s weft %8.3f s  mitsuba %8.3f s\n' "$r" "$scene" "$w" "$m"
    done
done
echo
printf '%-8s %14s %14s %10s\n' scene "weft Mpath/s" "mitsuba Mpath/s" "ratio"
for scene in cornell sheet; do
    if [[ $scene == cornell ]]; then spp=$cb_spp; else spp=$sheet_spp; fi
    paths=$((res * res * spp))
    w=$(echo "${wt[$scene]}" | median)
    m=$(echo "${mt[$scene]}" | median)
    awk -v p=$paths -v w="$w" -v m="$m" -v s=$scene \
        'BEGIN {printf "%-8s %14.3f %14.3f %9.2fx\n", s, p/w/1e6, p/m/1e6, m/w}'
done
fi

[[ -n ${SKIP_QUALITY:-} ]] && exit 0
# --- time to equal quality on the Cornell box ----------------------------------------
# Each renderer against its own long reference (so only variance is measured, not the
# small differences between the two renderers, which are printed separately).
echo
# Both films splat each sample onto every pixel a Gaussian filter reaches (its radius is
# 2 pixels, 4 standard deviations; weft as Mitsuba's hdrfilm, gathered in a fixed order so
# its image stays deterministic). The figure is given for the Gaussian (as in
# `cornell_box()`) and for a box filter, where both renderers give each sample to one
# pixel. relMSE x spp is the error of one sample per pixel: it does not depend on the
# machine's load, the times do.
sed 's/rfilter type="gaussian"/rfilter type="box"/' "$tmp/cornell.xml" >"$tmp/cornell-box-filter.xml"
# The scene files ask for the independent sampler (as `cornell_box()` does); weft's Sobol
# sampler is asked for on the command line.
samplers=("")
# The independent image goes first: it is the reference's estimator, whose error gives the
# reference's own noise, which is taken out of the Sobol image's error.
if "$WEFT" render --help | grep -q -- --sampler; then samplers=("--sampler independent" "--sampler sobol"); fi
for scene in cornell cornell-box-filter; do
    echo "$scene: references, $ref_spp spp at ${q_res}x$q_res ..."
    # References from other seeds than the images: weft's samples are a function of
    # (seed, pixel, sample index), so a 64-spp image of the same seed would be the first 64
    # samples of its reference, and its error would look smaller than it is.
    weft_render $scene.xml $q_res $ref_spp wref.png --seed 1009 >/dev/null
    mi_render $scene.xml $q_res $ref_spp "$tmp/mref.exr" 1009 >/dev/null
    for extra in "${samplers[@]}"; do
        # shellcheck disable=SC2086
        w=$(weft_render $scene.xml $q_res $q_spp wq.png $extra)
        m=$(mi_render $scene.xml $q_res $q_spp "$tmp/mq.exr")
        same=()
        if [[ $extra == "--sampler independent" ]]; then
            cp "$tmp/wq.exr" "$tmp/wq-independent.exr"
        elif [[ -n $extra ]]; then
            same=("$tmp/wq-independent.exr")
        fi
        ew=$("$MITSUBA_PYTHON" "$tmp/relmse.py" "$tmp/wq.exr" "$tmp/wref.exr" $q_spp $ref_spp "${same[@]}")
        em=$("$MITSUBA_PYTHON" "$tmp/relmse.py" "$tmp/mq.exr" "$tmp/mref.exr" $q_spp $ref_spp)
        awk -v w="$w" -v m="$m" -v ew="$ew" -v em="$em" -v x="${extra:-scene sampler}" 'BEGIN {
            printf "  %d spp, weft (%s): relMSE %.3e in %.3f s; mitsuba: relMSE %.3e in %.3f s\n", '"$q_spp"', x, ew, w, em, m
            printf "  relMSE x spp: weft %.3e, mitsuba %.3e (weft/mitsuba %.2f)\n", ew * '"$q_spp"', em * '"$q_spp"', ew / em
            printf "  time to equal quality, weft/mitsuba speed-up: %.2fx\n", (em * m) / (ew * w) }'
    done
    d=$("$MITSUBA_PYTHON" "$tmp/relmse.py" "$tmp/wref.exr" "$tmp/mref.exr" $ref_spp $ref_spp)
    echo "  relMSE between the two references (small if both converge to the same image): $d"
done
