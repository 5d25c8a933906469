"""radiant.render gives the command's image bit for bit, its layers, its
messages, and stops when the progress callback says so."""

import numpy as np
import pytest
import radiant

SMALL = {"width": 16, "height": 12}
SMALL_FLAGS = ["--width", "16", "--height", "12"]


def cli_image(cli, tmp_path, *args):
    """The command's image (its .npy output) for these arguments."""
    out = tmp_path / "cli.npy"
    code, _, err = cli("render", *args, *SMALL_FLAGS, "--output", out, "--quiet")
    assert code == 0, err
    return np.load(out)


@pytest.mark.parametrize(
    ("flags", "options"),
    [
        (["--spp", "4", "--seed", "3"], {"spp": 4, "seed": 3}),
        (["--integrator", "light", "--spp", "2", "--filter", "box"], {"integrator": "light", "spp": 2, "filter": "box"}),
        (
            ["--integrator", "radiosity", "--stop", "0.3", "--patch-size", "0.25", "--elements", "1", "--spp", "2"],
            {"integrator": "radiosity", "stop": 0.3, "patch_size": 0.25, "elements": 1, "spp": 2},
        ),
        (["--spp", "3", "--max-depth", "2", "--builtin", "cornell-box-mitsuba"], {"spp": 3, "max_depth": 2, "builtin": "cornell-box-mitsuba"}),
    ],
)
def test_the_image_equals_the_commands(cli, tmp_path, flags, options):
    expected = cli_image(cli, tmp_path, *flags)
    image, layers, summary = radiant.render(**options, **SMALL)
    assert image.dtype == np.float32 and image.shape == (12, 16, 3)
    assert np.array_equal(image, expected)
    assert summary["width"] == 16 and summary["height"] == 12 and not summary["stopped"]
    assert image.mean() > 0.0 and len(layers) == 1


def test_a_scene_file_renders_as_the_command_renders_it(cli, tmp_path):
    path = tmp_path / "box.toml"
    code, _, err = cli("render", "--builtin", "cornell-box", "--write-scene", path, "--quiet")
    assert code == 0, err
    expected = cli_image(cli, tmp_path, path, "--spp", "2")
    image, _, summary = radiant.render(path, spp=2, **SMALL)
    assert np.array_equal(image, expected)
    assert summary["spp"] == 2.0


def test_the_multi_pass_film_has_its_components(cli, tmp_path):
    flags = ["--integrator", "pmm", "--accuracy", "0.5", "--min-spp", "1", "--max-spp", "2", "--photons", "2000"]
    flags += ["--prr-stop", "0.3", "--prr-final", "0.2", "--patch-size", "0.25", "--elements", "1"]
    expected = cli_image(cli, tmp_path, "--builtin", "pmm-spot-wall", *flags)
    options = {"integrator": "pmm", "accuracy": 0.5, "min_spp": 1, "max_spp": 2, "photons": 2000}
    options |= {"prr_stop": "0.3", "prr_final": 0.2, "patch_size": 0.25, "elements": 1}
    image, layers, _ = radiant.render(builtin="pmm-spot-wall", **options, **SMALL)
    assert np.array_equal(image, expected)
    assert len(layers) > 1
    for name, layer in layers.items():
        assert layer.shape == (12, 16, 3) and layer.dtype == np.float32, name
        assert np.all(np.isfinite(layer)), name


def test_an_unlit_scene_warns_of_the_default_light(plates_obj):
    with pytest.warns(UserWarning):
        lit, _, _ = radiant.render(plates_obj, spp=1, **SMALL)
    dark, _, _ = radiant.render(plates_obj, spp=1, default_light=False, **SMALL)
    assert lit.max() > 0.0 and dark.max() == 0.0


@pytest.mark.parametrize(
    ("flags", "options"),
    [
        (["--spp", "0"], {"spp": 0}),
        (["--max-depth", "0"], {"max_depth": 0}),
        (["--time=-1"], {"time": -1.0}),
        (["--integrator", "radiosity", "--stop", "1.5"], {"integrator": "radiosity", "stop": 1.5}),
        (["--integrator", "pmm", "--prr-stop", "x"], {"integrator": "pmm", "prr_stop": "x"}),
        (["--builtin", "no-such-scene"], {"builtin": "no-such-scene"}),
    ],
)
def test_bad_input_is_a_value_error_with_the_commands_message(cli, flags, options):
    code, _, err = cli("render", *flags, "--output", "/nonexistent-dir-is-not-reached.exr", "--quiet")
    assert code == 2
    with pytest.raises(ValueError) as raised:
        radiant.render(**options, **SMALL)
    assert str(raised.value) in err, err


def test_a_malformed_scene_file_names_its_line(cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[camera]\nwidth = 'wide'\n")
    code, _, err = cli("render", path, "--quiet")
    assert code == 2
    with pytest.raises(ValueError, match="bad.toml") as raised:
        radiant.render(path)
    assert str(raised.value) in err, err


def test_progress_false_stops_the_render():
    calls = []

    def stop(done, total):
        calls.append((done, total))
        return False

    image, _, summary = radiant.render(spp=20000, progress=stop, **SMALL)
    assert summary["stopped"] and summary["spp"] < 20000
    assert calls and all(total == 1000 and 0 <= done <= total for done, total in calls)
    assert image.shape == (12, 16, 3)


def test_an_image_too_large_for_memory_is_a_memory_error(cli):
    code, _, err = cli("render", "--width", "40000", "--height", "40000", "--quiet")
    assert code == 2
    with pytest.raises(MemoryError) as raised:
        radiant.render(width=40000, height=40000)
    assert str(raised.value) in err, err


def test_ctrl_c_stops_the_render_with_keyboard_interrupt():
    import os
    import signal

    seen = []

    def interrupt_once(done, total):
        seen.append((done, total))
        if len(seen) == 1:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C in a terminal

    with pytest.raises(KeyboardInterrupt):
        radiant.render(spp=20000, progress=interrupt_once, **SMALL)
    # Stopped early: the pass did not reach its end.
    assert seen and seen[-1][0] < seen[-1][1] == 1000
