"""The committed gallery (issue 21, item 20): ``docs/images/`` holds exactly what the README and docs link,
re-encoded losslessly by ``tools/gallery.py``; the study's own output (``renders/``) is never committed."""

from __future__ import annotations

import importlib.util
import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
if not (ROOT / "tools" / "gallery.py").is_file():  # an sdist carries no tools/
    pytest.skip("not a checkout: no tools/gallery.py", allow_module_level=True)
_spec = importlib.util.spec_from_file_location("gallery", ROOT / "tools" / "gallery.py")
assert _spec is not None and _spec.loader is not None
gallery = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gallery)

GALLERY_MAX_BYTES = 8 * 2**20  # the README's and docs' pictures: ~2.6 MB of PNG today; 45 MB was the problem


def _git(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)


def test_the_gallery_holds_exactly_the_linked_pictures() -> None:
    linked = gallery.linked()
    assert linked, "README.md and docs/ link no picture in docs/images/"
    present = {p.relative_to(gallery.IMAGES) for p in gallery.IMAGES.rglob("*") if p.is_file()}
    assert linked - present == set(), f"linked but missing: {sorted(map(str, linked - present))}"
    assert present - linked == set(), f"committed but linked nowhere: {sorted(map(str, present - linked))}"
    assert sum((gallery.IMAGES / p).stat().st_size for p in present) < GALLERY_MAX_BYTES


def test_no_page_links_the_ignored_study_output() -> None:
    """A link into ``renders/`` is broken on a fresh clone: the pages show copies in ``docs/images/``."""
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for match in gallery._LINK.finditer(page.read_text(encoding="utf-8")):
            target = match.group(1) or match.group(2)
            assert "renders/" not in target, f"{page.relative_to(ROOT)} links {target}"


def test_renders_is_ignored_and_not_tracked() -> None:
    if shutil.which("git") is None or _git("rev-parse", "--git-dir").returncode != 0:
        pytest.skip("not a git checkout")
    assert _git("check-ignore", "-q", "renders/wam7/render_iso.png").returncode == 0
    assert _git("ls-files", "renders").stdout == ""


def _png(array: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(array).save(out, "PNG", compress_level=1)
    return out.getvalue()


@pytest.mark.parametrize("kind", ["few colours, opaque alpha", "many colours", "translucent"])
def test_the_re_encoding_is_lossless_and_never_larger(kind: str) -> None:
    rng = np.random.default_rng(0)
    if kind == "few colours, opaque alpha":  # a plot: palette + dropped alpha apply
        rgba = np.zeros((64, 96, 4), np.uint8)
        rgba[..., :3] = rng.integers(0, 5, (64, 96, 3)) * 60
        rgba[..., 3] = 255
    elif kind == "many colours":  # a render: neither applies, zlib at its best only
        rgba = rng.integers(0, 256, (64, 96, 4), dtype=np.uint8)
        rgba[..., 3] = 255
    else:  # a real alpha channel must survive
        rgba = rng.integers(0, 256, (64, 96, 4), dtype=np.uint8)
    data = _png(rgba)
    smaller = gallery.smaller_png(data)
    assert len(smaller) <= len(data)
    np.testing.assert_array_equal(gallery.pixels(smaller), rgba)  # lossless: every pixel, exactly
    if kind == "few colours, opaque alpha":
        assert len(smaller) < len(data)


def test_refresh_copies_changed_pictures_only(tmp_path: Path) -> None:
    """A regeneration drawing the same pixels rewrites nothing (the history does not grow); a changed one is
    copied; a linked picture with no study counterpart (a screenshot) is left alone."""
    root = tmp_path / "repo"
    (root / "docs" / "images" / "arm").mkdir(parents=True)
    (root / "README.md").write_text("![a](docs/images/arm/a.png) ![shot](docs/images/shot.png)\n")
    (root / "docs" / "page.md").write_text('<img src="images/arm/b.png">\n')
    renders = tmp_path / "renders" / "arm"
    renders.mkdir(parents=True)
    red = np.zeros((8, 8, 3), np.uint8)
    red[..., 0] = 255
    (renders / "a.png").write_bytes(_png(red))
    (renders / "b.png").write_bytes(_png(red[::-1].copy()))
    (root / "docs" / "images" / "shot.png").write_bytes(b"kept")
    images = root / "docs" / "images"
    lines = gallery.refresh(tmp_path / "renders", images, root)
    assert [line.split(":")[0] for line in lines] == ["arm/a.png", "arm/b.png"]
    assert gallery.refresh(tmp_path / "renders", images, root) == []  # same pixels: nothing rewritten
    blue = red[..., ::-1].copy()
    (renders / "a.png").write_bytes(_png(blue))
    assert [line.split(":")[0] for line in gallery.refresh(tmp_path / "renders", images, root)] == ["arm/a.png"]
    np.testing.assert_array_equal(gallery.pixels((images / "arm" / "a.png").read_bytes())[..., :3], blue)
    assert (images / "shot.png").read_bytes() == b"kept"
