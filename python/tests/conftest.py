"""Shared by the module's tests: the CLI binary they compare with, and small scenes."""
import os
import pathlib
import subprocess

import pytest

STRATA_BINARY = os.environ.get("STRATA_BINARY", "build/strata")
SOURCE_DIR = pathlib.Path(os.environ.get("STRATA_SOURCE_DIR", "."))


def run_cli(*args):
    """The command line, as a user runs it: (exit code, stdout, stderr)."""
    p = subprocess.run([STRATA_BINARY, *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The one line the command line prints for bad input (exit 2), without 'strata: error: '."""
    code, _, err = run_cli(*args)
    assert code == 2, err
    line = err.strip().splitlines()[-1]
    prefix = "strata: error: "
    assert line.startswith(prefix)
    return line[len(prefix):]


def sphere_scene(albedo=(0.7, 0.7, 0.7), sky=(1.0, 1.0, 1.0)):
    """A diffuse sphere under a constant sky, as a dict in the scene format."""
    return {
        "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0],
                   "up": [0, 1, 0], "fov_y": 40},
        "film": {"width": 24, "height": 16},
        "render": {"spp": 4, "max_depth": 8},
        "environment": {"radiance": list(sky)},
        "materials": {"grey": {"type": "diffuse", "albedo": list(albedo)}},
        "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "grey"}],
    }


@pytest.fixture
def cli():
    return run_cli
