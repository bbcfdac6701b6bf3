"""The viewer in a real browser: headless Chromium renders the static export (and the live
server after a replay) and the library objects' colours show up in the pixels."""

from __future__ import annotations

import textwrap
from pathlib import Path

import cv2
import numpy as np
import pytest

from ega.errors import EgaError
from ega.plugins.manager import get_plugin_manager
from ega.viz import RunViewer
from ega.viz.browser import find_chromium, screenshot

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="Chromium is not installed (apt-get install chromium; .ci/run installs it)")


@pytest.fixture(scope="module")
def viewer():
    from ega.geometry.hypotheses import generate
    from ega.sim import build_world, load_scene

    world = build_world(load_scene("default"))  # red cup and can, green box, blue bowl
    prims = get_plugin_manager().vision_backends.get("oracle").factory().perceive(
        world.capture())
    v = RunViewer(max_hypotheses=50)
    v.capture(world, prims, generate(prims).oppositions)
    world.close()
    return v


def rgb_of(png: Path) -> np.ndarray:
    img = cv2.imread(str(png), cv2.IMREAD_COLOR)
    assert img is not None, f"{png} is not an image"
    return img[:, :, ::-1].astype(float) / 255.0


def colour_fractions(img: np.ndarray) -> dict[str, float]:
    """Fractions of pixels that are clearly red (the cup, the can), green (the box)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    red = (r > 0.3) & (r > 2.5 * g) & (r > 2.5 * b)
    green = (g > 0.25) & (g > 1.8 * r) & (g > 1.8 * b)
    return {"red": float(red.mean()), "green": float(green.mean())}


def assert_shows_the_scene(img: np.ndarray) -> None:
    assert img.shape[:2] == (600, 800)
    assert img.std() > 0.05, "the screenshot is blank"
    assert len(np.unique((img * 15).astype(int).reshape(-1, 3), axis=0)) > 30
    floor = np.abs(img - np.array([0.36, 0.37, 0.40])).max(axis=2) < 0.12
    assert floor.mean() > 0.05, "no floor in the picture"
    frac = colour_fractions(img)
    assert frac["red"] > 0.002 and frac["green"] > 0.002, frac


def test_static_export_renders_offline(viewer, tmp_path: Path) -> None:
    page = viewer.save_html(tmp_path / "scene.html")
    png = screenshot(page, tmp_path / "scene.png")
    assert_shows_the_scene(rgb_of(png))


def test_an_empty_page_has_no_object_colours(tmp_path: Path) -> None:
    page = RunViewer().save_html(tmp_path / "empty.html", legend=False)
    img = rgb_of(screenshot(page, tmp_path / "empty.png"))
    frac = colour_fractions(img)  # only meshcat's thin axes
    assert frac["red"] < 5e-4 and frac["green"] < 5e-4, frac


def swatch_pixels(img: np.ndarray, rgb: tuple[float, float, float]) -> int:
    """Pixels of exactly ``rgb`` (to 8 bits) in the bottom-left quarter, where the legend is."""
    h, w = img.shape[:2]
    quarter = img[h // 2:, : w // 2]
    return int((np.abs(quarter - np.asarray(rgb)).max(axis=2) < 1.5 / 255).sum())


def assert_shows_the_legend(img: np.ndarray) -> None:
    from ega.viz.colors import EGA_COLORS, VERDICT_COLORS

    for rgb in (EGA_COLORS[4], VERDICT_COLORS["no_path"]):  # in no object of the scene
        q = np.round(np.asarray(rgb) * 255) / 255
        assert swatch_pixels(img, q) >= 40, rgb  # a 10 px swatch, less its border


def test_static_page_shows_the_legend(tmp_path: Path) -> None:
    img = rgb_of(screenshot(RunViewer().save_html(tmp_path / "legend.html"),
                            tmp_path / "legend.png"))
    assert_shows_the_legend(img)
    bare = rgb_of(screenshot(RunViewer().save_html(tmp_path / "bare.html", legend=False),
                             tmp_path / "bare.png"))
    from ega.viz.colors import EGA_COLORS

    assert swatch_pixels(bare, np.round(np.asarray(EGA_COLORS[4]) * 255) / 255) == 0


def test_live_server_shows_the_replayed_recording(viewer, tmp_path: Path) -> None:
    from ega.viz import LiveServer

    with LiveServer() as server:
        assert viewer.recording.replay(server) == len(viewer.recording.packed_commands())
        png = screenshot(server.web_url, tmp_path / "live.png")
    assert_shows_the_scene(rgb_of(png))
    assert_shows_the_legend(rgb_of(png))


def test_the_attempt_animation_plays_and_holds_its_last_frame(tmp_path: Path) -> None:
    from ega.viz import scene

    robot = get_plugin_manager().embodiments.get("rx60_parallel").factory()
    q0 = np.asarray(robot.home, float)
    q1 = q0 + np.array([0.9, 0.3, -0.3, 0.0, 0.4, 0.0])[: len(q0)]

    def page(name: str, drawn: np.ndarray, animate_to: np.ndarray | None) -> np.ndarray:
        v = RunViewer(robot)
        v.robot(drawn)
        scene.default_view(v.recording, np.array([[0.0, -0.3, 0.0], [0.5, 0.3, 0.8]]))
        if animate_to is not None:
            v.attempt(None, "successful", trajectory=np.array([drawn, animate_to]))
        html = v.save_html(tmp_path / f"{name}.html", legend=False)
        return rgb_of(screenshot(html, tmp_path / f"{name}.png", budget_ms=6000))

    animated, at_end, at_start = page("a", q0, q1), page("b", q1, None), page("c", q0, None)

    def differ(x: np.ndarray, y: np.ndarray) -> float:
        return float((np.abs(x - y).max(axis=2) > 0.1).mean())

    assert differ(at_end, at_start) > 0.003  # the two poses look different
    assert differ(animated, at_start) > 0.003  # the animation moved the robot
    # ... to q1, and it stayed there
    assert differ(animated, at_end) < 0.1 * differ(at_end, at_start)


def test_a_hung_chromium_is_killed_and_started_again(tmp_path: Path) -> None:
    """A Chromium that hangs (the first call here) is killed after ``timeout`` and run again;
    one that hangs every time gives one line naming the timeout and the tries."""
    fake = tmp_path / "chromium"
    marker = tmp_path / "ran-once"
    fake.write_text(textwrap.dedent(f"""\
        #!/bin/sh
        if [ ! -e {marker} ]; then touch {marker}; exec sleep 30; fi
        for a in "$@"; do
          case "$a" in --screenshot=*) printf PNG > "${{a#--screenshot=}}";; esac
        done
        """))
    fake.chmod(0o755)
    out = screenshot("about:blank", tmp_path / "shot.png", timeout=1.0, chromium=str(fake))
    assert out.read_bytes() == b"PNG" and marker.exists()
    hangs = tmp_path / "hangs"
    hangs.write_text("#!/bin/sh\nexec sleep 30\n")
    hangs.chmod(0o755)
    with pytest.raises(EgaError, match=r"^Chromium did not finish the screenshot within 1.0 s "
                                       r"\(2 tries\)$"):
        screenshot("about:blank", tmp_path / "never.png", timeout=1.0, chromium=str(hangs))
