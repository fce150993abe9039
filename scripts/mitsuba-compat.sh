#!/usr/bin/env bash
# Render Mitsuba 3's documentation scenes in weft and in Mitsuba 3 at 1/8 film size and the
# same sample count, and print per scene whether weft loads it (else its first error line),
# the difference of the means and the fraction of 8x8 blocks within 8%, then the totals.
#
# Usage: scripts/mitsuba-compat.sh [CORPUS_DIR] [--spp N] [--scale K] [--only REGEX]
#   CORPUS_DIR  the mitsuba-data checkout (default: ../shared/mitsuba-scenes next to the
#               repository); its docs/scenes folder is read in place, never copied.
# Environment:
#   WEFT            weft binary (default: build target/release/weft with cargo)
#   MITSUBA_PYTHON  a Python with mitsuba and numpy (default: a venv created on first use
#                   in ${XDG_CACHE_HOME:-$HOME/.cache}/weft-mitsuba-venv from PyPI)
#   MITSUBA_VARIANT scalar_rgb (default) or llvm_ad_rgb (needs libllvm; set
#                   DRJIT_LIBLLVM_PATH to libLLVM's .so if it is not found)
#   OUT             folder for the images (default: a new temporary folder); Mitsuba's
#                   images found there from an earlier run at the same settings are reused
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
corpus="$repo/../shared/mitsuba-scenes"
if [[ $# -gt 0 && "$1" != --* ]]; then
    corpus="$1"
    shift
fi
if [[ ! -d "$corpus" ]]; then
    echo "mitsuba-compat: corpus folder '$corpus' does not exist" >&2
    exit 2
fi

if [[ -z "${WEFT:-}" ]]; then
    (cd "$repo" && cargo build --release --locked -q -p weft-cli)
    WEFT="${CARGO_TARGET_DIR:-$repo/target}/release/weft"
fi

if [[ -z "${MITSUBA_PYTHON:-}" ]]; then
    venv="${XDG_CACHE_HOME:-$HOME/.cache}/weft-mitsuba-venv"
    if [[ ! -x "$venv/bin/python" ]] || ! "$venv/bin/python" -c 'import mitsuba, numpy' 2>/dev/null; then
        echo "mitsuba-compat: creating $venv with mitsuba and numpy from PyPI" >&2
        python3 -m venv "$venv"
        "$venv/bin/pip" install -q mitsuba numpy
    fi
    MITSUBA_PYTHON="$venv/bin/python"
fi

out="${OUT:-$(mktemp -d -t weft-mitsuba-compat.XXXXXX)}"
echo "# images in $out" >&2
exec "$MITSUBA_PYTHON" "$repo/scripts/mitsuba_compat.py" "$corpus" --weft "$WEFT" \
    --out "$out" --variant "${MITSUBA_VARIANT:-scalar_rgb}" "$@"
