"""A Markdown report as one self-contained HTML file: tables, inlined pictures, embedded 3-D views.

:func:`report_html` turns the Markdown (Python-Markdown, with tables and fenced code) into a page that
holds everything it shows: each picture the report links (``![…](robot/iso.png)``, a path inside the
report's folder) is inlined as a ``data:`` URI, downscaled to :data:`MAX_PICTURE_PX` and re-encoded
as WebP (the study's PNGs are 44 MB for nine arms; a page of them must stay mailable); a link to an
``.mp4`` becomes an inline video; and the 3-D views (:func:`~mjws.viewer.figures.scene_figure`) are
drawn by plotly.js, embedded once in the page, each when it comes into view. Nothing is fetched when
the page opens: no CDN, no server, no fonts — it opens by double click, offline.

The page ends with a comment holding the SHA-256 of the text above it, as ``report.md`` does, so that
the study replaces only a page it wrote and nobody edited since (:func:`html_is_ours`).
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from mjws.core.io import atomic_write_text

if TYPE_CHECKING:
    import plotly.graph_objects as go

__all__ = ["MAX_PICTURE_PX", "html_is_ours", "report_html", "write_report_html"]

MAX_PICTURE_PX = 800  # longest side of an inlined picture [px] (the study's are 1200-2400)
_MAX_INLINE_BYTES = 64 << 20  # a linked file larger than this stays a link
_MARK = "<!-- written by mjws; it replaces this file only while this sha256 matches the text above: "
_IMG = re.compile(r'<img alt="([^"]*)" src="([^"]+)"\s*/?>')
_VIDEO = re.compile(r'<a href="([^"]+\.mp4)">([^<]*)</a>')
_H2 = re.compile(r"<h2>(.*?)</h2>")
_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; max-width: 1200px; margin: 2em auto;
       padding: 0 1em; color: #1d1f21; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #c8ccd0; padding: 0.25em 0.6em; text-align: left; }
th { background: #eef1f4; }
pre { background: #f5f7f9; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
img { max-width: 49%; height: auto; vertical-align: top; }
video { max-width: 60%; }
.mjws-scene { width: 100%; height: 640px; border: 1px solid #dde1e5; margin: 0.6em 0 1.2em; }
"""


def _inside(base: Path, link: str) -> Path | None:
    """The regular file ``link`` names inside ``base`` (no URL, no escape upward, no link out), or None."""
    if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", link) or link.startswith(("/", "#")):
        return None
    try:
        p = (base / link).resolve(strict=True)
        p.relative_to(base.resolve())
    except (OSError, ValueError, RuntimeError):
        return None
    return p if p.is_file() and p.stat().st_size <= _MAX_INLINE_BYTES else None


def _picture(path: Path) -> str:
    """The picture at ``path`` as a ``data:`` URI: downscaled to :data:`MAX_PICTURE_PX`, WebP (quality 70)."""
    from PIL import Image

    with Image.open(path) as im:
        im.load()
        pic = im.convert("RGBA") if im.mode in ("RGBA", "LA", "P") else im.convert("RGB")
    pic.thumbnail((MAX_PICTURE_PX, MAX_PICTURE_PX))
    buf = io.BytesIO()
    pic.save(buf, format="WEBP", quality=70, method=2)
    return "data:image/webp;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _inline(body: str, base: Path) -> str:
    def img(m: re.Match[str]) -> str:
        p = _inside(base, html.unescape(m.group(2)))
        if p is None or p.suffix.lower() not in (".png", ".jpg", ".jpeg", ".gif", ".webp"):
            return m.group(0)
        return f'<img alt="{m.group(1)}" src="{_picture(p)}">'

    def video(m: re.Match[str]) -> str:
        p = _inside(base, html.unescape(m.group(1)))
        if p is None:
            return m.group(0)
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        return f'<video controls muted loop title="{m.group(2)}" src="data:video/mp4;base64,{data}"></video>'

    return _VIDEO.sub(video, _IMG.sub(img, body))


def _scene_divs(scenes: Mapping[str, go.Figure]) -> dict[str, str]:
    """Each figure as a ``<div>`` and its JSON (``<`` escaped, so no ``</script>`` can end it early)."""
    out = {}
    for n, (key, fig) in enumerate(scenes.items()):
        data = fig.to_json(validate=False).replace("<", "\\u003c")
        out[key] = (f'<div class="mjws-scene" id="mjws-scene-{n}" data-scene="{html.escape(key)}"></div>\n'
                    f'<script type="application/json" id="mjws-scene-{n}-json">{data}</script>')  # fmt: skip
    return out


# Each 3-D view is drawn when it comes near the window (a page of nine arms would otherwise start nine WebGL
# scenes at once: ~40 s with software WebGL before the page shows).
_DRAW = """<script>
(() => {
  const draw = div => {
    const fig = JSON.parse(document.getElementById(div.id + "-json").textContent);
    Plotly.newPlot(div, fig.data, fig.layout, {displaylogo: false, responsive: true});
  };
  const seen = new IntersectionObserver(entries => entries.forEach(e => {
    if (e.isIntersecting) { seen.unobserve(e.target); draw(e.target); }
  }), {rootMargin: "300px"});
  document.querySelectorAll(".mjws-scene").forEach(div => seen.observe(div));
})();
</script>"""


def report_html(markdown_text: str, base_dir: str | Path, *, scenes: Mapping[str, go.Figure] | None = None,
                title: str = "mjws report") -> str:  # fmt: skip
    """The page (see the module doc) of ``markdown_text``, whose relative links resolve in ``base_dir``.

    Args:
        markdown_text: The report (Markdown).
        base_dir: The folder its links are relative to.
        scenes: 3-D views by section: each is placed under the ``##`` heading that is its key, or, where
            no heading matches, in a section at the end.
        title: The page's ``<title>``.
    """
    import markdown
    import plotly.offline

    text = markdown_text.split("\n" + _MARK)[0]
    body = markdown.markdown(text, extensions=["tables", "fenced_code"], output_format="html")
    body = _inline(body, Path(base_dir))
    divs = _scene_divs(scenes or {})
    placed: set[str] = set()

    def section(m: re.Match[str]) -> str:
        key = html.unescape(m.group(1))
        if key not in divs:
            return m.group(0)
        placed.add(key)
        return f"{m.group(0)}\n<h3>3-D view: {html.escape(key)}</h3>\n{divs[key]}"

    body = _H2.sub(section, body)
    rest = [f"<h3>3-D view: {html.escape(k)}</h3>\n{d}" for k, d in divs.items() if k not in placed]
    if rest:
        body += "\n<h2>3-D views</h2>\n" + "\n".join(rest)
    js = f"<script>{plotly.offline.get_plotlyjs()}</script>" if divs else ""
    draw = _DRAW if divs else ""
    page = (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<meta name="generator" content="mjws">\n<title>{html.escape(title)}</title>\n'
            f"<style>{_STYLE}</style>\n{js}\n</head>\n<body>\n{body}\n{draw}\n</body>\n</html>\n")  # fmt: skip
    return f"{page}{_MARK}{hashlib.sha256(page.encode()).hexdigest()} -->\n"


def html_is_ours(path: str | Path) -> bool:
    """Whether ``path`` is a page :func:`report_html` wrote and nobody edited since (its closing SHA-256 matches)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    page, sep, tail = text.rpartition(_MARK)
    return bool(sep) and tail == f"{hashlib.sha256(page.encode()).hexdigest()} -->\n"


def write_report_html(markdown_path: str | Path, html_path: str | Path, *,
                      scenes: Mapping[str, go.Figure] | None = None, title: str | None = None) -> Path:  # fmt: skip
    """Writes the page of the Markdown report at ``markdown_path`` (links relative to its folder) to
    ``html_path``, atomically; returns the path. ``scenes`` as in :func:`report_html`."""
    md = Path(markdown_path)
    text = md.read_text(encoding="utf-8")
    first = next((ln[2:].strip() for ln in text.splitlines() if ln.startswith("# ")), md.stem)
    return atomic_write_text(html_path, report_html(text, md.parent, scenes=scenes, title=title or first))
