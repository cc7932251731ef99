"""Meshcat views: `tamp viz` writes a page that headless Chromium renders as the scene."""

import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from drake_scenes.viz import Frame, render_html, write_html
from drake_scenes.world import start_q9
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _screenshot(html_path, png_path, tmp_path, tries=3):
    """Headless Chromium's screenshot of a page. Chromium now and then hangs on a page that animates
    (seen once in CI: a 120 s timeout where it usually takes 4-40 s), so a hung run is retried with a
    fresh profile; a run that fails outright is not."""
    for attempt in range(tries):
        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run",
               f"--user-data-dir={tmp_path / f'profile{attempt}'}", "--window-size=1024,768",
               "--virtual-time-budget=4000", f"--screenshot={png_path}", html_path.as_uri()]
        try:
            subprocess.run(cmd, check=True, capture_output=True, timeout=90)
            break
        except subprocess.TimeoutExpired:
            if attempt == tries - 1:
                raise
    return np.asarray(Image.open(png_path).convert("RGB")).astype(float)


def _cli(*args):
    import tamp.cli.viz  # noqa: F401  (registers `viz` on the app)
    from tamp.cli.app import app
    return CliRunner().invoke(app, list(args))


def test_cli_writes_page(tmp_path):
    out = tmp_path / "scene.html"
    r = _cli("viz", "--domain", "home", "--scene", "1", "--out", str(out))
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert "<html" in text.lower() and len(text) > 100_000
    assert "wrote" in r.output


def test_cli_bad_domain_is_a_user_error(tmp_path):
    r = _cli("viz", "--domain", "hom", "--scene", "1", "--out", str(tmp_path / "x.html"))
    assert r.exit_code == 2 and "home" in r.output


def test_animation_page_is_larger_than_snapshot():
    scene = load_scene("home", 1)
    q = start_q9(scene)
    frames = [Frame(q + np.array([0.1 * i, 0, 0, 0, 0, 0, 0, 0, 0])) for i in range(5)]
    assert len(render_html(scene, frames)) > len(render_html(scene))


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
def test_page_renders_the_scene(tmp_path):
    scene = load_scene("home", 1)
    page = write_html(scene, tmp_path / "scene.html")
    img = _screenshot(page, tmp_path / "shot.png", tmp_path)
    assert img.std() > 20.0                                 # not a blank page
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    yellow = (r > 180) & (g > 120) & (b < 90)               # the robot's chassis
    blue = (b > 90) & (r < 90) & (g < 100)                  # the couch
    assert yellow.sum() > 50 and blue.sum() > 200
    # An empty Meshcat page shows neither.
    from pydrake.geometry import Meshcat
    empty = tmp_path / "empty.html"
    empty.write_text(Meshcat().StaticHtml())
    blank = _screenshot(empty, tmp_path / "empty.png", tmp_path)
    by = (blank[..., 0] > 180) & (blank[..., 1] > 120) & (blank[..., 2] < 90)
    assert by.sum() < yellow.sum() / 3


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
def test_the_plan_replay_page_of_make_demo_renders(tmp_path):
    """`make demo`'s plan (home/1, switch off the light) written as an animated replay: Chromium draws
    the robot and the room, not a blank page."""
    from planners.tamp_search import plan_tamp
    from tamp.cli.plan import write_replay_html
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state

    scene = load_scene("home", 1)
    res = plan_tamp(scene, goal_from_key("home", "light_off", initial_state(scene)), seed=0, time_limit=120,
                    fast_facts=True)
    assert res.solved, res.reason
    page = write_replay_html(scene, res.refined, tmp_path / "demo.html")
    img = _screenshot(page, tmp_path / "demo.png", tmp_path)
    assert img.std() > 20.0
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    assert ((r > 180) & (g > 120) & (b < 90)).sum() > 50          # the robot's chassis
    assert ((b > 90) & (r < 90) & (g < 100)).sum() > 200          # the couch
