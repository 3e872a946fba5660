"""strata.render against `strata render`: the same pixels, variance and metadata, the same files."""
import numpy as np

import strata
from conftest import run_cli

SETTINGS = dict(width=64, height=48, spp=16, seed=3)
FLAGS = ["--width", "64", "--height", "48", "--spp", "16", "--seed", "3", "-q"]


def test_rgb_is_bit_identical_to_the_cli_exr(tmp_path):
    code, _, err = run_cli("render", "cornell-box", *FLAGS, "-o", tmp_path / "cli.exr")
    assert code == 0, err
    cli = strata.read_exr(tmp_path / "cli.exr")
    image = strata.render("cornell-box", **SETTINGS)
    assert image.rgb.dtype == np.float32 and image.rgb.shape == (48, 64, 3)
    assert image.rgb.tobytes() == cli.rgb.tobytes()
    assert image.variance.tobytes() == cli.variance.tobytes()
    timing = {"seconds"}  # the only entry that differs between two renders
    assert {k: v for k, v in image.metadata.items() if k not in timing} == \
        {k: v for k, v in cli.metadata.items() if k not in timing}
    assert image.spp == 16 and image.seconds > 0


def test_rgb_is_a_c_contiguous_view_of_the_render():
    image = strata.render("cornell-box", width=16, height=12, spp=1)
    rgb = image.rgb
    assert rgb.flags["C_CONTIGUOUS"] and not rgb.flags["OWNDATA"]
    assert np.shares_memory(rgb, image.rgb)  # both views of the same pixels: no copy
    del image
    assert np.isfinite(rgb).all()  # the view keeps the image alive


def test_a_loaded_scene_renders_as_its_name():
    scene = strata.load("cornell-box")
    assert scene.name == "cornell-box" and scene.triangles > 0
    first = strata.render(scene, **SETTINGS)
    again = strata.render(scene, **SETTINGS)
    assert first.rgb.tobytes() == again.rgb.tobytes() == \
        strata.render("cornell-box", **SETTINGS).rgb.tobytes()


def test_save_writes_what_the_cli_writes(tmp_path):
    code, _, err = run_cli("render", "cornell-box", *FLAGS, "-o", tmp_path / "cli.png",
                           "-o", tmp_path / "cli.pfm", "--exposure", "1", "--tone-map", "aces")
    assert code == 0, err
    image = strata.render("cornell-box", **SETTINGS)
    image.save(tmp_path / "py.png", exposure=1, tone_map="aces")
    image.save(tmp_path / "py.pfm")
    image.save(tmp_path / "py.exr")
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert (tmp_path / "py.pfm").read_bytes() == (tmp_path / "cli.pfm").read_bytes()
    back = strata.read_exr(tmp_path / "py.exr")
    assert back.rgb.tobytes() == image.rgb.tobytes() and back.metadata == image.metadata
    image.save(tmp_path / "plain.png")  # no exposure: another PNG
    assert (tmp_path / "plain.png").read_bytes() != (tmp_path / "py.png").read_bytes()


def test_save_refuses_what_the_cli_refuses(tmp_path):
    image = strata.render("cornell-box", width=8, height=8, spp=1)
    for bad in (dict(tone_map="sepia"), dict(exposure=99), dict(spp=4)):
        try:
            image.save(tmp_path / "x.png", **bad)
        except ValueError as e:
            assert list(bad)[0] in str(e)
        else:
            raise AssertionError(f"{bad} was accepted")
    try:
        image.save(tmp_path / "x.tiff")
    except ValueError as e:
        assert "x.tiff" in str(e)
    else:
        raise AssertionError("a .tiff was written")
    assert not list(tmp_path.iterdir())


def test_an_image_made_from_arrays_compares():
    image = strata.render("cornell-box", width=16, height=12, spp=4, sampler="independent")
    same = strata.Image(image.rgb.copy(), image.variance.copy())
    c = strata.compare(same, image)
    assert c["mse"] == 0 and c["rel_mse"] == 0
    brighter = strata.Image(image.rgb * 2)
    assert strata.compare(brighter, image)["mse"] > 0
