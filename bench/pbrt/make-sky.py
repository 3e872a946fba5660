#!/usr/bin/env python3
"""Writes sky.png, the 64 x 64 equal-area octahedral environment map of infinite-map.pbrt: a
smooth blue-to-warm gradient with a bright patch (8-bit sRGB, as pbrt-v4 reads PNGs). Pure
Python (zlib), so the comparison needs nothing installed."""
import struct
import sys
import zlib

N = 64
rows = []
for y in range(N):
    row = bytearray([0])  # filter type 0
    for x in range(N):
        u, v = (x + 0.5) / N, (y + 0.5) / N
        r, g, b = 0.25 + 0.5 * u, 0.35 + 0.2 * v, 0.8 - 0.5 * u
        if (u - 0.7) ** 2 + (v - 0.3) ** 2 < 0.01:
            r = g = b = 1.0
        row += bytes(int(255 * c + 0.5) for c in (r, g, b))
    rows.append(bytes(row))


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", N, N, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"".join(rows))) + chunk(b"IEND", b"")
open(sys.argv[1] if len(sys.argv) > 1 else "sky.png", "wb").write(png)
