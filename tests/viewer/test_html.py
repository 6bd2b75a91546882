"""``report.html`` in a real browser with the network off: no request leaves the page, no console error,
every picture and table of the Markdown is there, and the 3-D view draws something (screenshot pixels).

Also: the page says it is mjws's own until edited (what lets the study replace it), and links that
leave the report's folder are not inlined.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

import mjws
from mjws.viewer.figures import scene_figure
from mjws.viewer.html import html_is_ours, report_html, write_report_html

MD = """# a report

## ur5e

| a | b |
|---|---|
| 1 | 2 |

![picture one](ur5e/one.png) ![picture two](ur5e/two.png)

## other

| c |
|---|
| 3 |

![outside](../secret.png)
"""


def _png(path: Path, rgb: tuple[int, int, int]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (1600, 900), rgb).save(path)  # larger than the page's pictures: downscaled


@pytest.fixture(scope="module")
def page_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    _png(out / "ur5e" / "one.png", (200, 40, 40))
    _png(out / "ur5e" / "two.png", (40, 40, 200))
    _png(out.parent / "secret.png", (0, 0, 0))
    (out / "report.md").write_text(MD, encoding="utf-8")
    robot = mjws.load_robot("ur5e")
    env = mjws.sample_workspace(robot, 300_000, seed=0, voxel=0.05).envelope()  # coarse: a picture, ~1 s
    dmap = mjws.dexterity_map(robot, 100_000, seed=0)
    fig = scene_figure(robot, envelope=env, dmap=dmap, title="ur5e at home")
    return write_report_html(out / "report.md", out / "report.html", scenes={"ur5e": fig})


def test_page_is_self_contained(page_file: Path) -> None:
    text = page_file.read_text(encoding="utf-8")
    assert "ur5e/one.png" not in text and "data:image/webp;base64," in text  # inlined
    assert "../secret.png" in text  # outside the report's folder: left a link, not read
    assert text.count("<table>") == 2
    size_mb = page_file.stat().st_size / 1e6
    assert size_mb < 8  # plotly.js (4.8 MB) + one arm's scene + two small pictures
    assert html_is_ours(page_file)
    page_file.with_name("edited.html").write_text(text.replace("a report", "my report"), encoding="utf-8")
    assert not html_is_ours(page_file.with_name("edited.html"))  # control: an edit is noticed


def test_scene_without_heading_goes_to_the_end(tmp_path: Path) -> None:
    fig = scene_figure(mjws.load_robot("ur5e"))
    page = report_html("# r\n\n## one\n\ntext\n", tmp_path, scenes={"elsewhere": fig})
    assert page.index("<h2>3-D views</h2>") > page.index("<h2>one</h2>")
    assert "3-D view: elsewhere" in page


@pytest.mark.slow  # ~7 s: a real browser with software WebGL
def test_report_opens_offline(chromium: Any, page_file: Path) -> None:
    chromium.set_offline(True)
    page = chromium.new_page()
    requests: list[str] = []
    console: list[str] = []
    page.on("request", lambda r: None if r.url.startswith(("file:", "data:", "blob:")) else requests.append(r.url))
    page.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: console.append(str(e)))
    try:
        page.goto(page_file.as_uri())
        canvas = "() => document.querySelector('.mjws-scene .gl-container canvas') !== null"
        page.wait_for_function(canvas, timeout=30_000)
        page.wait_for_timeout(1500)  # plotly draws the WebGL scene on the next frames
        images = page.evaluate("() => Array.from(document.images).map(i => [i.alt, i.naturalWidth, i.src.slice(0, 5)])")
        assert images[:2] == [["picture one", 800, "data:"], ["picture two", 800, "data:"]]
        assert page.evaluate("() => document.querySelectorAll('table').length") == 2
        shot = page.locator(".mjws-scene").first.screenshot()
        if out := os.environ.get("MJWS_SCREENSHOTS"):
            Path(out, "report_scene.png").write_bytes(shot)
    finally:
        page.close()
        chromium.set_offline(False)
    pixels = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"), dtype=np.float64)
    drawn = (np.abs(pixels - 255.0).sum(axis=2) > 30).mean()  # pixels clearly not the white background
    # measured 27 % drawn here; without WebGL only the title, legend and colour bar (SVG) would be, a few %
    assert drawn > 0.10, f"the 3-D view looks blank: {drawn:.1%} of its pixels drawn"
    assert pixels.std() > 20.0
    assert requests == [] and console == []


@pytest.mark.slow  # a small placement search: 0.4 s with warm kernels, ~17 s under load
def test_placement_page(tmp_path: Path) -> None:
    from mjws.viewer.placement_page import write_placement_html

    robot = mjws.load_robot("ur5e")
    q = np.array([[0.3, -1.2, 1.4, -1.8, -1.57, 0.0], [-0.4, -1.0, 1.2, -1.6, -1.57, 0.5]])
    tasks = robot.fk(q)  # reachable from the origin: the search finds a base (and the page says so)
    dmap = mjws.dexterity_map(robot, 1 << 20, seed=0)
    p = mjws.place_base(robot, tasks, dmap=dmap, region=(-0.1, 0.1, -0.1, 0.1), yaw_steps=8, top=2)
    Image.new("RGB", (100, 80), (10, 200, 10)).save(tmp_path / "placement_map.png")
    page = write_placement_html(p, tmp_path, [tmp_path / "placement_map.png"]).read_text(encoding="utf-8")
    assert page.count("<table>") == 2 and page.count("<tr>") == 1 + 1 + 1 + len(tasks)  # headers and rows
    assert "data:image/webp;base64," in page and "3-D view: The arm in the cell" in page
    assert html_is_ours(tmp_path / "report.html")
