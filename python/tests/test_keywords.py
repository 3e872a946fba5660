"""Every render switch is a keyword of strata.render, checked as the command line checks it."""
import pytest

import strata
from conftest import cli_error, sphere_scene

SMALL = dict(width=16, height=12, spp=2)

# Each keyword with a value other than its default and what the image's metadata then says (as
# the EXR's strata:KEY attributes). A keyword the command line gains is missing here, and
# test_every_keyword_is_covered fails until it is added.
CASES = {
    "spp": (3, {"spp": 3}),
    "size": (20, {"width": 20, "height": 15}),
    "width": (8, {"width": 8, "height": 6}),
    "height": (9, {"width": 12, "height": 9}),
    "max_depth": (3, {"max_depth": 3}),
    "integrator": ("nee", {"integrator": "nee", "mis": "none"}),
    "sampler": ("zsobol", {"sampler": "zsobol"}),
    "nee": (False, {"nee": "false"}),
    "mis": ("power", {"mis": "power"}),
    "light_select": ("ris", {"light_select": "ris"}),
    "light_visibility": (False, {"light_visibility": "false"}),
    "ris_source": ("power", {"ris_source": "power"}),
    "ris_candidates": (4, {"ris_candidates": 4}),
    "ris_weight": ("slide-normalized", {"ris_weight": "slide-normalized"}),
    "directions": ("uniform", {"directions": "uniform"}),
    "triangle_sampling": ("spherical", {"triangle_sampling": "spherical"}),
    "env_sampling": ("uniform", {"env_sampling": "uniform"}),
    "rr": (False, {"rr": "false"}),
    "guiding": (True, {"guiding": "true"}),
    "guide_selection": ("half", {"guide_selection": "half"}),
    "sample_range": ("1:2", {"sample_range": "1:2", "spp_total": 2}),
    "seed": (7, {"seed": 7}),
    "replicates": (2, {"replicates": 2}),
    "time_budget": (30, {}),  # checked below: no spp_requested, the budget's own spp
    "threads": (1, {}),  # checked below: the image does not depend on it
    "quiet": (True, {}),  # checked below: the scene's warnings are not printed
}


def test_every_keyword_is_covered():
    assert sorted(CASES) == sorted(strata.render_keywords())


def test_every_command_line_option_is_a_keyword_or_left_out_on_purpose():
    left_out = {"output", "stats", "checkpoint", "checkpoint_every", "resume", "debug_pixel",
                "debug_sample", "exposure", "tone_map", "no_nee", "no_rr", "no_guiding",
                "no_light_visibility"}
    options = set(strata._core.command_options("render"))
    assert options == set(strata.render_keywords()) | left_out


@pytest.mark.parametrize("keyword", [k for k, (_, m) in CASES.items() if m])
def test_keyword_reaches_the_metadata(keyword):
    value, expected = CASES[keyword]
    settings = {**SMALL, keyword: value}
    if keyword in ("size", "width", "height"):
        settings = {"spp": 2, keyword: value}
        scene = strata.load(sphere_scene())  # 24x16: aspect 3:2
        expected = {"size": {"width": 20, "height": 13}, "width": {"width": 8, "height": 5},
                    "height": {"width": 14, "height": 9}}[keyword]
    else:
        scene = "cornell-box"
    if keyword == "sampler":
        settings["spp"] = 4  # zsobol: a power of 4
    metadata = strata.render(scene, **settings).metadata
    for key, v in expected.items():
        assert metadata[key] == v, (key, metadata[key])


def test_threads_change_nothing():
    one = strata.render("cornell-box", **SMALL, threads=1)
    two = strata.render("cornell-box", **SMALL, threads=2)
    assert one.rgb.tobytes() == two.rgb.tobytes()


def test_time_budget_renders_without_an_spp_limit():
    image = strata.render("cornell-box", width=8, height=8, time_budget=0.2)
    assert "spp_requested" not in image.metadata and image.spp >= 1
    capped = strata.render("cornell-box", width=8, height=8, time_budget=30, spp=2)
    assert capped.metadata["spp_requested"] == 2 and capped.spp == 2


def test_quiet_silences_the_scene_warnings(capfd):
    dark = strata.load(sphere_scene(sky=(0, 0, 0)))
    dark_dict = sphere_scene()
    del dark_dict["environment"]  # no light at all: the command line warns
    strata.render(dark_dict, spp=1)
    assert "the scene has no light" in capfd.readouterr().err
    strata.render(dark_dict, spp=1, quiet=True)
    assert "the scene has no light" not in capfd.readouterr().err
    assert dark.name == "<dict>"


def test_unknown_keyword_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match="unknown keyword 'spp_per_pixel'"):
        strata.render("cornell-box", spp_per_pixel=4)
    with pytest.raises(ValueError, match="unknown keyword 'output'"):
        strata.render("cornell-box", output="x.exr")  # Image.save's
    with pytest.raises(ValueError, match="unknown keyword 'no_nee'"):
        strata.render("cornell-box", no_nee=True)  # nee=False


# Bad values: the command line's message, with the keyword's name for the flag's.
@pytest.mark.parametrize("keyword, value, flags", [
    ("spp", 0, ["--spp", "0"]),
    ("light_select", "brightest", ["--light-select", "brightest"]),
    ("mis", "cubic", ["--mis", "cubic"]),
    ("max_depth", -1, ["--max-depth", "-1"]),
    ("seed", "abc", ["--seed", "abc"]),
    ("time_budget", 0, ["--time-budget", "0"]),
    ("replicates", 0, ["--replicates", "0"]),
])
def test_bad_value_is_the_command_lines_message(keyword, value, flags):
    expected = cli_error("render", "cornell-box", *flags)
    assert expected.startswith("command line: " + flags[0])
    with pytest.raises(ValueError) as e:
        strata.render("cornell-box", **{keyword: value})
    assert str(e.value) == expected[len("command line: "):].replace(flags[0], keyword, 1)


def test_a_flag_takes_a_bool():
    with pytest.raises(ValueError, match="nee: must be True or False, got 'yes'"):
        strata.render("cornell-box", nee="yes")


def test_settings_the_command_line_refuses_after_parsing():
    with pytest.raises(ValueError, match="size"):
        strata.render("cornell-box", size=8, width=8)
    expected = cli_error("render", "cornell-box", "--sampler", "stratified", "--spp", "5")
    with pytest.raises(ValueError) as e:
        strata.render("cornell-box", sampler="stratified", spp=5)
    assert str(e.value) == expected.replace("--spp", "spp")
