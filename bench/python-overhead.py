#!/usr/bin/env python3
"""Issue 27's overhead table: a render from Python against the same render by the CLI.

    PYTHONPATH=build/python /usr/bin/python3 bench/python-overhead.py build/strata [REPEATS]

For 1 and 64 spp of the Cornell box at 256², each written as an EXR, median wall seconds of
REPEATS (default 5) interleaved runs of: the CLI process; a fresh Python process that imports
strata, renders and saves; strata.render(name).save() in a running interpreter; and render(scene)
of a scene loaded once (the ray-query structure shared). Each run's render_seconds (the render
proper, the same code in all four) is reported beside it, so that what remains is the overhead.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import strata

binary = sys.argv[1]
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
out = tempfile.mkdtemp()
exr, stats = os.path.join(out, "x.exr"), os.path.join(out, "stats.json")
scene = strata.load("cornell-box")


def cli(spp):
    start = time.monotonic()
    subprocess.run([binary, "render", "cornell-box", "--size", "256", "--spp", str(spp), "-q",
                    "-o", exr, "--stats", stats], check=True)
    wall = time.monotonic() - start
    with open(stats) as f:
        return wall, json.load(f)["render_seconds"]


def python_process(spp):
    start = time.monotonic()
    seconds = subprocess.run(
        [sys.executable, "-c", "import strata; i = strata.render('cornell-box', size=256, "
         f"spp={spp}); i.save({exr!r}); print(i.seconds)"],
        check=True, capture_output=True, text=True).stdout
    return time.monotonic() - start, float(seconds)


def in_interpreter(spp):
    start = time.monotonic()
    image = strata.render("cornell-box", size=256, spp=spp)
    image.save(exr)
    return time.monotonic() - start, image.seconds


def loaded_scene(spp):
    start = time.monotonic()
    image = strata.render(scene, size=256, spp=spp)
    image.save(exr)
    return time.monotonic() - start, image.seconds


ways = {"CLI process": cli, "Python process (import, render, save)": python_process,
        "strata.render(name).save() in an interpreter": in_interpreter,
        "strata.render(loaded scene).save()": loaded_scene}
print("| spp | way | wall s (median) | render s (median) | wall − render |")
print("|---|---|---|---|---|")
for spp in (1, 64):
    runs = {name: [] for name in ways}
    for _ in range(repeats):
        for name, way in ways.items():
            runs[name].append(way(spp))
    for name, r in runs.items():
        wall = statistics.median(w for w, _ in r)
        render = statistics.median(s for _, s in r)
        print(f"| {spp} | {name} | {wall:.3f} | {render:.3f} | {wall - render:.3f} |")
