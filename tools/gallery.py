"""The committed gallery: the pictures the README and the docs show, copied from the study's output, smaller.

``make study`` writes everything into ``renders/``, which git ignores (every regeneration of ~200 pictures
used to add tens of MB to the history). The few pictures the README and the docs pages show live in
``docs/images/`` and are committed. This script finds every link into ``docs/images/`` in ``README.md`` and
``docs/**/*.md``, copies the matching file ``renders/<path>`` to ``docs/images/<path>`` and re-encodes PNGs
losslessly (an opaque alpha channel dropped, a palette where 256 colours suffice, zlib at its best). A picture
with no counterpart in ``renders/`` (a screenshot, say) is left as it is. A file is rewritten only when its
pixels changed, so a regeneration that draws the same picture adds nothing to the history.

    python tools/gallery.py [--renders renders] [--check]

``--check`` changes nothing and exits 1 when a linked picture is missing from ``docs/images/``.
"""

from __future__ import annotations

import argparse
import io
import re
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from mjws.core.io import atomic_write_bytes

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"
_LINK = re.compile(r"\]\(([^)\s]+)\)|src=\"([^\"]+)\"")


def linked(root: Path = ROOT) -> set[Path]:
    """Every file under ``docs/images/`` that README.md or a docs page links, as paths relative to it."""
    pages = [root / "README.md", *sorted((root / "docs").rglob("*.md"))]
    images = (root / "docs" / "images").resolve()
    found: set[Path] = set()
    for page in pages:
        for match in _LINK.finditer(page.read_text(encoding="utf-8")):
            target = (match.group(1) or match.group(2)).split("#")[0]
            if "://" in target or not target:
                continue
            path = (page.parent / target).resolve()
            if path.is_relative_to(images):
                found.add(path.relative_to(images))
    return found


def pixels(data: bytes) -> np.ndarray:
    """The picture's pixels as RGBA, whatever its mode, for a lossless comparison."""
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGBA"))


def smaller_png(data: bytes) -> bytes:
    """The same pixels in the smallest of a few lossless encodings (never larger than ``data``)."""
    with Image.open(io.BytesIO(data)) as im:
        im.load()
        candidates = [im]
        if im.mode == "RGBA" and im.getchannel("A").getextrema() == (255, 255):
            candidates.append(im.convert("RGB"))
        base = candidates[-1]
        if base.mode in ("RGB", "RGBA") and base.getcolors(256) is not None:
            candidates.append(base.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE))
        best = data
        want = pixels(data)
        for candidate in candidates:
            out = io.BytesIO()
            candidate.save(out, "PNG", optimize=True)
            encoded = out.getvalue()
            if len(encoded) < len(best) and np.array_equal(pixels(encoded), want):
                best = encoded
    return best


def _write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, data)  # mjws's own: a temporary file, then rename


def refresh(renders: Path, images: Path = IMAGES, root: Path = ROOT) -> list[str]:
    """Copies each linked picture from ``renders`` into ``images``; returns one line per file it rewrote."""
    lines = []
    for rel in sorted(linked(root)):
        source, target = renders / rel, images / rel
        if not source.is_file():
            continue
        data = source.read_bytes()
        if source.suffix.lower() == ".png":
            if target.is_file() and np.array_equal(pixels(target.read_bytes()), pixels(data)):
                continue
            data = smaller_png(data)
        elif target.is_file() and target.read_bytes() == data:
            continue
        _write(target, data)
        lines.append(f"{rel.as_posix()}: {source.stat().st_size} -> {len(data)} bytes")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--renders", type=Path, default=ROOT / "renders", help="the study's output folder")
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a linked picture is missing")
    args = parser.parse_args(argv)
    if args.check:
        missing = sorted(p.as_posix() for p in linked() if not (IMAGES / p).is_file())
        for name in missing:
            print(f"docs/images/{name}: linked but missing", file=sys.stderr)
        return 1 if missing else 0
    for line in refresh(args.renders):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
