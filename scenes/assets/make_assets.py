#!/usr/bin/env python3
"""Generates the small procedural assets of the example scenes (run from scenes/):
studio.hdr (a 64 x 32 equirectangular studio environment, Mitsuba's layout: +y up),
pillow.obj (a pillow without normals or uvs: weft computes normals and projects uvs),
floor.ply (a binary little-endian PLY quad with normals and uvs, as Blender writes)."""
import math
import struct

def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes([0, 0, 0, 0])
    e = math.frexp(m)[1]
    s = 256.0 / 2.0 ** e
    return bytes([int(r * s), int(g * s), int(b * s), e + 128])

def studio(w=64, h=32):
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n".encode())
    for y in range(h):
        theta = math.pi * (y + 0.5) / h          # from +y (top row) to -y
        for x in range(w):
            phi = 2 * math.pi * (x + 0.5) / w
            up = math.cos(theta)
            # Soft grey dome, darker floor, two bright softboxes left and right of the front.
            c = 0.35 + 0.25 * max(up, 0.0) if up > -0.05 else 0.06
            box = 0.0
            for centre in (0.25, 0.75):
                d = abs(phi / (2 * math.pi) - centre)
                if d < 0.06 and 0.2 < up < 0.7:
                    box = 12.0
            out += rgbe(c + box, c + box * 0.95, c * 1.05 + box * 0.9)
    return bytes(out)

def pillow(n=12):
    lines = ["# a pillow: no normals, no uvs"]
    for j in range(n + 1):
        for i in range(n + 1):
            x, y = 2 * i / n - 1, 2 * j / n - 1
            z = 0.3 * (1 - x ** 4) * (1 - y ** 4)
            lines.append(f"v {x:.5f} {y:.5f} {z:.5f}")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            lines.append(f"f {a} {a + 1} {a + n + 2} {a + n + 1}")
    return "\n".join(lines) + "\n"

def floor():
    header = ("ply\nformat binary_little_endian 1.0\ncomment as Blender writes it\n"
              "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              "property float s\nproperty float t\n"
              "element face 1\nproperty list uchar uint vertex_indices\nend_header\n")
    body = b""
    for (x, y, s, t) in [(-4, -4, 0, 0), (4, -4, 4, 0), (4, 4, 4, 4), (-4, 4, 0, 4)]:
        body += struct.pack("<8f", x, y, 0, 0, 0, 1, s, t)
    body += struct.pack("<B4I", 4, 0, 1, 2, 3)
    return header.encode() + body

open("assets/studio.hdr", "wb").write(studio())
open("assets/pillow.obj", "w").write(pillow())
open("assets/floor.ply", "wb").write(floor())
