"""MkDocs hook: the study's committed output (``renders/``: pictures, report) served by the site, without a copy.

MkDocs serves only files under ``docs/``. The pages link the pictures as ``../renders/wam7/render_iso.png``,
which is right on GitHub and in an editor; this hook adds every file of ``renders/`` to the site at
``renders/...`` (the meshes ``*.stl``, not committed, are skipped) and rewrites such links to that place, so
that ``mkdocs build --strict`` checks each one like any other link. ``renders/report.md`` becomes a page.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[2]
RENDERS = ROOT / "renders"
SKIP = {".stl"}  # envelope meshes: `make study` writes them, git does not keep them (39 MB)
_LINK = re.compile(r"(\]\()([^)\s]+)")


def on_files(files: Files, config: Any) -> Files:
    for path in sorted(RENDERS.rglob("*")):
        if path.is_file() and path.suffix not in SKIP:
            rel = path.relative_to(ROOT).as_posix()
            files.append(File(rel, src_dir=str(ROOT), dest_dir=config["site_dir"],
                              use_directory_urls=config["use_directory_urls"]))  # fmt: skip
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    """Links from a page in ``docs/`` into ``../renders/`` pointed at the files :func:`on_files` added."""
    if page.file.src_uri.startswith("renders/"):
        return markdown  # the report's own links are relative to renders/ already
    here = Path(config["docs_dir"]) / page.file.src_uri

    def fix(match: re.Match[str]) -> str:
        target = match.group(2)
        if "://" in target or target.startswith(("#", "/", "mailto:")):
            return match.group(0)
        real = (here.parent / target.split("#")[0]).resolve()
        if not real.is_relative_to(RENDERS):
            return match.group(0)
        rel = posixpath.relpath(real.relative_to(ROOT).as_posix(), posixpath.dirname(page.file.src_uri) or ".")
        anchor = target[len(target.split("#")[0]) :]
        return match.group(1) + rel + anchor

    return _LINK.sub(fix, markdown)
