"""strata from Python: scenes in, images as numpy arrays out, studies as data.

    import strata
    image = strata.render("cornell-box", integrator="mis", spp=64, size=256)
    image.rgb            # numpy float32, H x W x 3, C-contiguous, a view of the render (no copy)
    image.variance       # the variance of each pixel's mean, same shape (None when absent)
    image.spp, image.seconds, image.metadata   # metadata: every setting, as in the EXR
    image.save("box.exr"); image.save("box.png", exposure=1, tone_map="aces")

Every keyword of render() is a switch of `strata render`, with '_' for '-' (light_select="bvh",
max_depth=4, nee=False for --no-nee); strata.render_keywords() lists them. Values are parsed and
checked by the command line's own definitions: an unknown keyword or a bad value raises
ValueError naming it. A bad scene raises SceneError (a ValueError) with the command line's one
line, "FILE: PLACE: MESSAGE".

The GIL is released while rendering. Ctrl-C (KeyboardInterrupt) stops a render after the tiles
in flight and raises RenderInterrupted, a KeyboardInterrupt whose .image is the image of the
samples so far (its .spp the samples every pixel has). Warnings go to stderr, as the command
line prints them.
"""
import csv as _csv
import os as _os

from ._core import (Image, RenderInterrupted, Scene, SceneError, compare, load, mc, read_exr,
                    render, render_keywords, verify)
from ._core import _add_script_place, _study

# strata.study's report runs scripts/study-report.py, found in share/strata/scripts: from the
# build tree's python/strata two folders up (build/share), from PREFIX/lib/python3.X/
# dist-packages/strata four (PREFIX/share).
_here = _os.path.dirname(_os.path.abspath(__file__))
for _up in ("../..", "../../../.."):
    _add_script_place(_os.path.normpath(_os.path.join(_here, _up, "share/strata/scripts")))

__all__ = ["Image", "RenderInterrupted", "Scene", "SceneError", "compare", "load", "mc",
           "read_exr", "render", "render_keywords", "study", "verify"]


def _number(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def study(scene, output, **keywords):
    """Runs `strata study SCENE -o OUTPUT` (the same engine; every keyword one of its options:
    vary=["integrator=nee,mis"], spp=[1, 4, 16] or time=[0.5, 1], seeds=, size=, ...) and returns
    the rows of OUTPUT/results.csv as dicts, numbers as numbers. `scene` is a built-in name or a
    path. A rerun with the same arguments renders only the missing rows."""
    output = _os.fspath(output)
    _study(_os.fspath(scene), output=output, **keywords)
    with open(_os.path.join(output, "results.csv"), newline="") as rows:
        lines = [line for line in rows if not line.startswith("#")]
    return [{key: _number(value) for key, value in row.items()}
            for row in _csv.DictReader(lines)]

