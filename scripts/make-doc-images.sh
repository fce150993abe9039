#!/usr/bin/env bash
# Regenerates the figures of docs/model.md (docs/images/*.png) with `weft plot`.
# Run from anywhere: bash scripts/make-doc-images.sh  (about three minutes in release mode).
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/images
mkdir -p "$out"
weft() { cargo run -q --release -p weft-cli -- "$@"; }

# Tangent curves and their quadrature nodes (spec section 3; weft_bsdf curve::nodes).
weft plot curve --fabric polyester-satin-charmeuse --size 760x300 -o "$out/curve-satin.png"
weft plot curve --fabric velvet --size 760x300 -o "$out/curve-velvet.png"
# Fresnel factors (spec section 2.1; weft_bsdf fresnel.rs).
weft plot fresnel --size 860x340 -o "$out/fresnel.png"
# The terms of F (spec sections 2.1 and 4; Fabric::eval_parts).
weft plot terms --fabric linen-plain --theta-i 30 --size 860x340 -o "$out/terms-linen.png"
weft plot terms --fabric silk-shot --theta-i 30 --channel red --size 860x340 -o "$out/terms-silk-shot.png"
# In-plane slices of F, the shape of measurement papers' figures.
weft plot inplane --fabric polyester-satin-charmeuse --theta-i 0,30,60 --size 900x620 -o "$out/inplane-satin.png"
# Lobes: fixed light over every view, and fixed view over every light (integrates to rho).
weft plot lobe --fabric polyester-satin-charmeuse --theta-i 30 --compare polyester-satin-charmeuse-back \
    --resolution 96 --size 820x400 -o "$out/lobe-satin-front-back.png"
weft plot lobe --fabric silk-shot --theta-o 30 --resolution 96 --size 460x400 -o "$out/lobe-silk-shot-over-wi.png"
# Directional albedo of every preset (spec section 7).
weft plot albedo --resolution 64 --size 900x560 -o "$out/albedo.png"
# The gallery: every preset on the same draped cloth under the same lights (about 2 minutes).
weft gallery --tile 160x120 --spp 128 -o "$out/gallery.png"
ls -l "$out"
