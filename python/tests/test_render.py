"""weft.render against `weft render` of the same checkout, its errors, and Ctrl-C."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import weft

from conftest import REPO, read_png_rgb8

SCENE = REPO / "scenes" / "cornell-box.xml"


def srgb8(image):
    """What `weft render --tonemap clamp` writes to its PNG (Image::to_srgb8), in float32."""
    x = np.clip(image.astype(np.float32), 0, 1)
    v = np.where(x <= np.float32(0.0031308), np.float32(12.92) * x,
                 np.float32(1.055) * x ** np.float32(1 / 2.4) - np.float32(0.055))
    return np.clip(v * np.float32(255) + np.float32(0.5), 0, 255).astype(np.uint8)


def test_render_equals_the_cli(weft_cli, tmp_path):
    out = tmp_path / "box.png"
    weft_cli("render", SCENE, "--spp", 4, "--resolution", "40x30", "--seed", 3, "--threads", 2,
             "--tonemap", "clamp", "--no-exr", "-o", out)
    image, stats = weft.render(SCENE, spp=4, resolution=(40, 30), seed=3, threads=1)
    assert image.shape == (30, 40, 3) and image.dtype == np.float32
    assert np.isfinite(image).all() and image.mean() > 0.01
    assert stats["samples"] == 40 * 30 * 4 and stats["spp"] == 4 and stats["seed"] == 3
    assert stats["dropped"] == 0 and stats["resolution"] == (40, 30)
    np.testing.assert_allclose(stats["mean"], image.mean(axis=(0, 1)), rtol=1e-5)
    png = read_png_rgb8(out)
    mine = srgb8(image)
    # The same samples; the 8-bit conversion in float32 numpy may round a value that
    # sits on a half step the other way than Rust's powf.
    diff = np.abs(png.astype(int) - mine.astype(int))
    assert diff.max() <= 1 and (diff > 0).mean() < 0.01, diff.max()


def test_render_is_deterministic_whatever_the_threads():
    a, _ = weft.render(SCENE, spp=2, resolution=(24, 16), threads=1)
    b, _ = weft.render(SCENE, spp=2, resolution=(24, 16), threads=2)
    np.testing.assert_array_equal(a, b)


def test_defines_reach_the_scene(tmp_path):
    scene = tmp_path / "s.xml"
    scene.write_text(
        '<scene version="3.0.0"><default name="r" value="0.5"/>'
        '<sensor type="perspective"><float name="fov" value="40"/>'
        '<transform name="to_world"><lookat origin="0,-4,0" target="0,0,0" up="0,0,1"/></transform>'
        '<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>'
        '<emitter type="constant"><rgb name="radiance" value="$r"/></emitter></scene>'
    )
    half, _ = weft.render(scene, spp=1)
    two, _ = weft.render(scene, spp=1, defines={"r": 2})
    np.testing.assert_allclose(half, 0.5, rtol=1e-6)
    np.testing.assert_allclose(two, 2.0, rtol=1e-6)
    # A parameter the scene does not use is a warning, as for the CLI's -D.
    _, stats = weft.render(scene, spp=1, defines={"q": 1})
    assert any("'q'" in w and "not used" in w for w in stats["warnings"]), stats["warnings"]


def test_bad_renders(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.xml does not exist"):
        weft.render(tmp_path / "missing.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text('<scene version="3.0.0">\n  <shape type="spheer"/>\n</scene>\n')
    with pytest.raises(ValueError, match=r"bad.xml:2:.*did you mean 'sphere'"):
        weft.render(bad)
    with pytest.raises(ValueError, match="spp: expected at least 1"):
        weft.render(SCENE, spp=0)
    with pytest.raises(ValueError, match="threads: expected at least 1"):
        weft.render(SCENE, threads=0)
    with pytest.raises(ValueError, match="resolution: expected"):
        weft.render(SCENE, resolution=(0, 10))
    with pytest.raises(ValueError, match="spp: expected a non-negative integer"):
        weft.render(SCENE, spp=1.5)
    with pytest.raises(ValueError, match="defines: expected a dict"):
        weft.render(SCENE, defines=["a=1"])


def test_ctrl_c_interrupts_a_render():
    # A process that a non-interactive shell starts in the background (as `nohup ... &`
    # and some CI runners do) has SIGINT ignored, and Python then installs no handler for
    # it: the signal below would be dropped and the render run its minutes. So the test
    # installs Python's own handler for its duration.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        # A render that would take minutes; SIGINT after a moment.
        timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            weft.render(SCENE, spp=100000, resolution=(64, 64))
        assert time.monotonic() - start < 5.0
    finally:
        signal.signal(signal.SIGINT, previous)
    # The module still works afterwards.
    image, _ = weft.render(SCENE, spp=1, resolution=(8, 8))
    assert image.shape == (8, 8, 3)
