"""strata.load: built-in names, files and dicts; bad input is the command line's one line."""
import json

import pytest

import strata
from conftest import SOURCE_DIR, cli_error, sphere_scene


def bad_scene():
    scene = sphere_scene()
    scene["materials"]["grey"]["albedo"] = [0.5, -0.5, 0.5]
    return scene


def test_a_bad_file_raises_the_command_lines_line(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(bad_scene()))
    expected = cli_error("render", path)
    assert "materials.grey.albedo[1]" in expected
    with pytest.raises(strata.SceneError) as e:
        strata.load(path)
    assert str(e.value) == expected
    with pytest.raises(strata.SceneError) as again:
        strata.render(str(path), spp=1)  # a path as render's scene
    assert str(again.value) == expected
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("name", ["no-such-scene", "missing/scene.json", "many-lights:0"])
def test_a_missing_scene_raises_the_command_lines_line(name):
    with pytest.raises(strata.SceneError) as e:
        strata.load(name)
    assert str(e.value) == cli_error("render", name)


def test_a_truncated_file_names_its_place(tmp_path):
    path = tmp_path / "truncated.json"
    path.write_text(json.dumps(sphere_scene())[:-40])
    with pytest.raises(strata.SceneError) as e:
        strata.load(path)
    assert str(e.value) == cli_error("render", path)


def test_a_dict_scene_renders_as_its_file(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(sphere_scene()))
    scene = strata.load(sphere_scene())
    assert scene.name == "<dict>" and (scene.width, scene.height) == (24, 16)
    from_dict = strata.render(sphere_scene(), spp=8, seed=2)
    from_file = strata.render(strata.load(path), spp=8, seed=2)
    assert from_dict.rgb.tobytes() == from_file.rgb.tobytes()
    assert from_dict.rgb.mean() > 0


def test_a_dict_reads_its_meshes_relative_to_the_current_directory(monkeypatch):
    folder = SOURCE_DIR.resolve() / "scenes" / "cornell-box"
    monkeypatch.chdir(folder)
    scene = json.loads((folder / "scene.json").read_text())
    image = strata.render(scene, width=16, height=16, spp=2)
    assert image.rgb.tobytes() == strata.render("cornell-box", width=16, height=16,
                                                spp=2).rgb.tobytes()


def test_a_bad_dict_names_its_place():
    with pytest.raises(strata.SceneError,
                       match=r"^<dict>: materials\.grey\.albedo\[1\]: must lie in \[0, 1\]"):
        strata.load(bad_scene())
    with pytest.raises(TypeError):
        strata.load(42)
