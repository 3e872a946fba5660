#!/usr/bin/python3
"""strata against pbrt-v4 on the same .pbrt files (issue 25): renders each scene with both at
equal samples, and prints a markdown table of strata's image mean over pbrt-v4's (luminance and
per channel) over the whole image and over its central third (where the material scenes'
sphere is), with each renderer's wall time and strata's warnings.

pbrt-v4 is not a project dependency: give the path of a pbrt binary built elsewhere
(/work/shared/tools/pbrt-v4/README.md builds one). pbrt-v4 is spectral and strata RGB: the
diffuse control scene measures what that alone costs.

Usage: bench/pbrt-compare.py PBRT [--spp N] [--out DIR] [--build DIR] [--only NAME ...]
                              [--montage FILE.png]
Run with Debian's /usr/bin/python3 (numpy), from the repository or anywhere."""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH = os.path.join(ROOT, "bench", "pbrt")
# Scenes with their own camera, then the bench's material and light scenes.
SCENES = [
    ("cornell-box", os.path.join(ROOT, "scenes/cornell-box/scene.pbrt")),
    ("cornell-crop", None),  # the Cornell box with a cropwindow, written into --out
    ("veach-mis", os.path.join(ROOT, "scenes/veach-mis/scene.pbrt")),
    ("lights-room", os.path.join(ROOT, "tests/pbrt/lights/scene.pbrt")),
] + [(n, None) for n in [
    "diffuse", "coateddiffuse", "coatedconductor", "conductor-au", "conductor-ag-smooth", "mix",
    "diffusetransmission", "thindielectric", "dielectric-smooth", "dielectric-rough", "spot",
    "spot-power", "area-power", "infinite-map"]]
LUMINANCE = (0.2126, 0.7152, 0.0722)


def stage(out):
    """Copies the bench scenes into OUT/scenes with the files they need."""
    scenes = os.path.join(out, "scenes")
    os.makedirs(scenes, exist_ok=True)
    for f in os.listdir(BENCH):
        if f.endswith(".pbrt"):
            shutil.copy(os.path.join(BENCH, f), scenes)
    subprocess.run([sys.executable, os.path.join(BENCH, "make-sky.py"),
                    os.path.join(scenes, "sky.png")], check=True)
    cornell = open(os.path.join(ROOT, "scenes/cornell-box/scene.pbrt")).read()
    # The upper middle of the image: the light, the ceiling and the tall box's top.
    cropped, n = re.subn(r'(Film "rgb"[^\n]*)', r'\1 "float cropwindow" [ 0.25 0.75 0.05 0.45 ]',
                         cornell, count=1)
    assert n == 1
    open(os.path.join(scenes, "cornell-crop.pbrt"), "w").write(cropped)
    return scenes


def run(cmd):
    start = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return time.monotonic() - start, p.stderr


def means(rgb):
    import numpy as np
    h, w = rgb.shape[:2]
    centre = rgb[h // 3: h - h // 3, w // 3: w - w // 3]
    return [np.asarray(r, dtype=np.float64).reshape(-1, 3).mean(axis=0) for r in (rgb, centre)]


def main():
    a = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    a.add_argument("pbrt", help="the pbrt-v4 binary")
    a.add_argument("--spp", type=int, default=64, help="samples per pixel for both (64)")
    a.add_argument("--out", default="/tmp/pbrt-compare", help="images and staged scenes")
    a.add_argument("--build", default=os.path.join(ROOT, "build"), help="strata's build dir")
    a.add_argument("--threads", type=int, default=2, help="threads for both (2)")
    a.add_argument("--only", nargs="*", help="scene names to run (default: all)")
    a.add_argument("--reuse", action="store_true",
                   help="take the images already in --out instead of rendering (no times)")
    a.add_argument("--montage", help="also write the 160 x 120 scenes as a PNG grid at half "
                   "size: for each scene pbrt-v4's image above strata's")
    args = a.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    import strata
    scenes = stage(args.out)
    strata_bin = os.path.join(args.build, "strata")
    print(f"{args.spp} spp, {args.threads} threads, load average "
          f"{os.getloadavg()[0]:.1f} at the start\n")
    montage = []
    print("| scene | strata / pbrt-v4 mean (Y; R G B) | central third (Y) | "
          "pbrt-v4 s | strata s | strata's warnings |")
    print("|---|---|---|---|---|---|")
    for name, path in SCENES:
        if args.only and name not in args.only:
            continue
        path = path or os.path.join(scenes, name + ".pbrt")
        ref, test = (os.path.join(args.out, f"{name}-{who}.exr") for who in ("pbrt", "strata"))
        if args.reuse and os.path.exists(ref) and os.path.exists(test):
            t_pbrt = t_strata = float("nan")
        else:
            t_pbrt, _ = run([args.pbrt, "--nthreads", str(args.threads), "--spp", str(args.spp),
                             "--outfile", ref, "--quiet", path])
            t_strata, _ = run([strata_bin, "render", path, "--spp", str(args.spp), "--threads",
                               str(args.threads), "-q", "-o", test])
        warnings = len(strata.load(path).warnings)
        images = [strata.read_exr(f) for f in (test, ref)]
        for img, f in zip(images, (test, ref)):
            img.save(f[:-4] + ".png")
        sizes = [(i.width, i.height) for i in images]
        if sizes[0] != sizes[1]:
            sys.exit(f"{name}: strata's image is {sizes[0]}, pbrt-v4's {sizes[1]}")
        (s_all, s_mid), (p_all, p_mid) = (means(i.rgb) for i in images)
        if sizes[0] == (160, 120):
            montage.append([images[1].rgb, images[0].rgb])
        y = lambda m: sum(c * l for c, l in zip(m, LUMINANCE))
        ratio = " ".join(f"{s / p:.3f}" if p > 0 else "–" for s, p in zip(s_all, p_all))
        print(f"| {name} | {y(s_all) / y(p_all):.3f}; {ratio} | {y(s_mid) / y(p_mid):.3f} | "
              f"{t_pbrt:.1f} | {t_strata:.1f} | {warnings} |", flush=True)
    if args.montage and montage:
        import numpy as np
        columns = 7
        blank = np.zeros_like(montage[0][0])
        while len(montage) % columns:
            montage.append([blank, blank])
        rows = [np.concatenate([np.concatenate(pair, axis=0) for pair in montage[i:i + columns]],
                               axis=1) for i in range(0, len(montage), columns)]
        grid = np.concatenate(rows, axis=0)
        h, w = grid.shape[0] // 2, grid.shape[1] // 2  # half size: 2 x 2 means, a quarter of the bytes
        grid = grid[:2 * h, :2 * w].reshape(h, 2, w, 2, 3).mean(axis=(1, 3))
        strata.Image(np.ascontiguousarray(grid, dtype=np.float32)).save(args.montage)


if __name__ == "__main__":
    main()
