#!/usr/bin/env python3
"""Writes the README's largest pbrt-v4 test scene (issue 25) into DIR: big.ply, a binary
little-endian PLY of an N x N grid of quads (a rippled square, normals and uv; N = 1000 gives
2 million triangles, 49 MB), its gzip'd copy big.ply.gz, and big.pbrt / biggz.pbrt rendering them
at 64 x 64, 1 spp. Usage: big-plymesh.py DIR [N]; then
  build/strata render DIR/big.pbrt -o out.exr --stats s.json"""
import gzip
import math
import struct
import sys

out_dir = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {(n + 1) ** 2}\n"
          + "".join(f"property float {p}\n" for p in ("x", "y", "z", "nx", "ny", "nz", "u", "v"))
          + f"element face {n * n}\nproperty list uchar int vertex_indices\nend_header\n")
data = bytearray(header.encode())
for j in range(n + 1):
    for i in range(n + 1):
        x, z = i / n * 2 - 1, j / n * 2 - 1
        data += struct.pack("<8f", x, 0.1 * math.sin(6 * x) * math.cos(6 * z), z, 0, 1, 0, i / n, j / n)
for j in range(n):
    for i in range(n):
        a = j * (n + 1) + i
        data += struct.pack("<B4i", 4, a, a + n + 1, a + n + 2, a + 1)
with open(f"{out_dir}/big.ply", "wb") as f:
    f.write(data)
with open(f"{out_dir}/big.ply.gz", "wb") as f:
    f.write(gzip.compress(bytes(data), 6))
for name, mesh in (("big.pbrt", "big.ply"), ("biggz.pbrt", "big.ply.gz")):
    with open(f"{out_dir}/{name}", "w") as f:
        f.write(f"""LookAt 0 2 3  0 0 0  0 1 0
Camera "perspective" "float fov" 45
Film "rgb" "integer xresolution" 64 "integer yresolution" 64
Sampler "independent" "integer pixelsamples" 1
PixelFilter "box"
WorldBegin
LightSource "infinite" "rgb L" [1 1 1]
Shape "plymesh" "string filename" "{mesh}"
""")
