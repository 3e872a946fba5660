#!/usr/bin/python3
"""A large OBJ for the load benchmark of issue 12: a wavy grid of 2·N·(N/2) triangles (N = 1000:
one million, 36 MB) under one small quad light, and a scene file that renders it.

    make-large-obj.py DIR [N]      → DIR/large.obj, DIR/large.mtl, DIR/large.json

Then: /usr/bin/time -v build/strata render DIR/large.json --spp 1 --width 8 --height 8 -q
(wall time = load + Embree build + a negligible render; "Maximum resident set size").
"""
import math
import os
import sys


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: make-large-obj.py DIR [N]")
    d = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) == 3 else 1000
    m = n // 2
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "large.obj"), "w") as f:
        f.write("mtllib large.mtl\nusemtl white\n")
        for j in range(m + 1):
            for i in range(n + 1):
                x, z = i / n * 4 - 2, j / m * 2 - 1
                f.write(f"v {x:.6f} {0.05 * math.sin(9 * x) * math.cos(7 * z):.6f} {z:.6f}\n")
        for j in range(m):
            for i in range(n):
                a = j * (n + 1) + i + 1
                f.write(f"f {a} {a + n + 1} {a + n + 2}\nf {a} {a + n + 2} {a + 1}\n")
        base = (n + 1) * (m + 1)
        f.write("usemtl light\nv -0.3 1.5 -0.3\nv 0.3 1.5 -0.3\nv 0.3 1.5 0.3\nv -0.3 1.5 0.3\n")
        f.write(f"f {base + 1} {base + 2} {base + 3}\nf {base + 1} {base + 3} {base + 4}\n")
    with open(os.path.join(d, "large.mtl"), "w") as f:
        f.write("newmtl white\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\nKe 20 20 20\n")
    with open(os.path.join(d, "large.json"), "w") as f:
        f.write('{"camera": {"type": "perspective", "position": [0, 2, 3], "look_at": [0, 0, 0], '
                '"up": [0, 1, 0], "fov_y": 50}, "film": {"width": 256, "height": 256}, '
                '"render": {"spp": 16, "max_depth": 5}, '
                '"shapes": [{"type": "obj", "file": "large.obj"}]}\n')


if __name__ == "__main__":
    main()
