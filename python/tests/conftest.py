"""Shared helpers: the `weft` binary of this checkout (to compare with), CSV and PNG
reading."""

import os
import pathlib
import struct
import subprocess
import zlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _weft_binary():
    if os.environ.get("WEFT_BIN"):
        return pathlib.Path(os.environ["WEFT_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "weft"


@pytest.fixture(scope="session")
def weft_cli():
    """Runs the `weft` binary (WEFT_BIN, else the release build of this checkout) and
    returns its stdout; required in CI, skipped elsewhere when it is not built."""
    binary = _weft_binary()
    if not binary.is_file():
        if os.environ.get("CI"):
            pytest.fail(f"the weft binary {binary} is missing (build it with cargo build --release)")
        pytest.skip(f"no weft binary at {binary}: cargo build --release -p weft-cli, or set WEFT_BIN")

    def run(*args, stdin=None):
        done = subprocess.run(
            [str(binary), *map(str, args)], input=stdin, capture_output=True, text=True, cwd=REPO
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


def read_csv(text):
    """CSV text with a header as (names, rows of strings)."""
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


def as_f32(cells):
    """Printed numbers as the float32 values they were printed from (9 significant digits
    read back to the same float32)."""
    return np.array([[np.float32(c) for c in row] for row in cells], dtype=np.float32)


def read_png_rgb8(path):
    """An 8-bit RGB, non-interlaced PNG (what `weft render` writes) as (H, W, 3) uint8."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 2, 0), header
    raw = zlib.decompress(idat)
    stride = 3 * width
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        line = raw[y * (stride + 1) : (y + 1) * (stride + 1)]
        kind, row = line[0], np.frombuffer(line[1:], dtype=np.uint8).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - 3] if x >= 3 else 0
            b = prev[x]
            c = prev[x - 3] if x >= 3 else 0
            if kind == 0:
                p = 0
            elif kind == 1:
                p = a
            elif kind == 2:
                p = b
            elif kind == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (row[x] + p) & 0xFF
        out[y], prev = cur, cur
    return out.reshape(height, width, 3).astype(np.uint8)
