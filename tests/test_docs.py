"""The documentation: every page in the nav exists, every link and named path resolves, the README stays short.

The cheap checks read the files (no site is built); one slow test builds the site with ``mkdocs build --strict``,
as ``make docs`` does, where MkDocs is installed (the ``docs`` extra).
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
if not (ROOT / "mkdocs.yml").is_file():  # an sdist carries no docs
    pytest.skip("not a checkout: no mkdocs.yml", allow_module_level=True)

README_MAX_LINES = 200  # issue 19: a README that fits on a screen or two, the rest in docs/
PAGES = sorted(p for p in DOCS.rglob("*.md") if "hooks" not in p.relative_to(DOCS).parts)
TEXTS = [ROOT / "README.md", *PAGES]

_FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)
_CODE = re.compile(r"``.+?``|`[^`\n]+`")
_LINK = re.compile(r"\]\(([^)\s]+)\)")
_PATH = re.compile(r"`((?:src|tests|benchmarks|examples)/[\w/{},.-]+?\.py)(?:::(\w+))?`")


def nav_pages(text: str | None = None) -> list[str]:
    """The ``.md`` files named in ``mkdocs.yml``'s ``nav:`` (a commented-out entry is not one)."""
    lines = (text if text is not None else (ROOT / "mkdocs.yml").read_text(encoding="utf-8")).splitlines()
    start = lines.index("nav:")
    found = []
    for line in lines[start + 1 :]:
        if line and not line.startswith(" "):
            break  # the next top-level key
        entry = line.split("#", 1)[0]
        if m := re.search(r"([\w./-]+\.md)\"?\s*$", entry):
            found.append(m.group(1))
    return found


def nav_file(entry: str) -> Path:
    """Where a nav entry's file lives: under docs/."""
    return DOCS / entry


def prose(text: str) -> str:
    """``text`` without fenced blocks and inline code (whose brackets are not links)."""
    return _CODE.sub("", _FENCE.sub("", text))


def slug(heading: str) -> str:
    """A heading's anchor as MkDocs (python-markdown's toc) and GitHub make it, for the headings used here."""
    text = unicodedata.normalize("NFKD", re.sub(r"[`*]", "", heading)).encode("ascii", "ignore").decode()
    return re.sub(r"[-\s]+", "-", re.sub(r"[^\w\s-]", "", text).strip().lower())


def anchors(path: Path) -> set[str]:
    text = _FENCE.sub("", path.read_text(encoding="utf-8"))
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+?)\s*$", text, re.MULTILINE)}


def links(path: Path) -> list[str]:
    """The relative targets of the Markdown links and images in ``path``."""
    targets = _LINK.findall(prose(path.read_text(encoding="utf-8")))
    return [t for t in targets if not re.match(r"^[a-z]+:", t)]


def test_the_nav_lists_pages() -> None:
    """Negative control for the parser below: the nav has the pages this test knows must be there."""
    pages = nav_pages()
    assert {"index.md", "getting-started.md", "development.md", "api/index.md", "api/workspace.md"} <= set(pages)
    assert "placement.md" in pages
    commented = nav_pages("nav:\n  - Home: index.md\n  # - Hidden: hidden.md\n")
    assert commented == ["index.md"], "a commented-out entry is not a page"


def test_every_nav_page_exists() -> None:
    missing = [p for p in nav_pages() if not nav_file(p).is_file()]
    assert not missing, f"mkdocs.yml's nav names missing pages: {missing}"


def test_every_page_is_in_the_nav() -> None:
    listed = {nav_file(p).resolve() for p in nav_pages()}
    orphans = [str(p.relative_to(ROOT)) for p in PAGES if p.resolve() not in listed]
    assert not orphans, f"pages no reader can reach from the nav: {orphans}"


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_point_to_files(path: Path) -> None:
    bad = []
    for target in links(path):
        file, _, anchor = target.partition("#")
        where = (path.parent / file).resolve() if file else path
        if not where.exists():
            bad.append(f"{target} (no such file)")
        elif anchor and where.suffix == ".md" and anchor not in anchors(where):
            bad.append(f"{target} (no such heading)")
    assert not bad, f"{path.relative_to(ROOT)}: broken links: {bad}"


def test_the_link_checker_sees_a_broken_link(tmp_path: Path) -> None:
    """Negative control: a missing file, a missing heading and a link inside code."""
    (tmp_path / "b.md").write_text("# Title here\n")
    page = tmp_path / "a.md"
    page.write_text("[x](missing.md) [y](b.md#title-here) [z](b.md#nope) `[w](inside-code.md)`\n")
    assert links(page) == ["missing.md", "b.md#title-here", "b.md#nope"]
    assert anchors(tmp_path / "b.md") == {"title-here"}
    assert slug("Every bundled arm (`make study`, 2 cm voxels, until converged)") == (
        "every-bundled-arm-make-study-2-cm-voxels-until-converged"
    )


def _expand(path: str) -> list[str]:
    """``benchmarks/{fk,workspace}.py`` -> both paths."""
    m = re.search(r"\{([^}]*)\}", path)
    if not m:
        return [path]
    return [e for alt in m.group(1).split(",") for e in _expand(path[: m.start()] + alt + path[m.end() :])]


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_named_source_paths_exist(path: Path) -> None:
    """Every ``src/…``, ``tests/…``, ``benchmarks/…`` or ``examples/…`` file the text names exists, and so does a
    test it names as ``file.py::test_name`` (a page that still says ``tests/test_envelope.py`` after the
    package split fails here)."""
    bad = []
    for m in _PATH.finditer(path.read_text(encoding="utf-8")):
        for name in _expand(m.group(1)):
            file = ROOT / name
            if not file.is_file():
                bad.append(name)
            elif m.group(2) and f"def {m.group(2)}(" not in file.read_text(encoding="utf-8"):
                bad.append(f"{name}::{m.group(2)}")
    assert not bad, f"{path.relative_to(ROOT)} names paths that do not exist: {bad}"


def test_readme_is_short() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) < README_MAX_LINES, f"README.md has {len(lines)} lines; move detail into docs/"


def test_griffe_extension_documents_constants_and_links_roles() -> None:
    """docs/hooks/griffe_roles.py, on the real package: a constant's comment becomes its docstring, a role naming
    a public object becomes a required cross-reference, one naming a private helper an optional one."""
    if importlib.util.find_spec("griffe") is None:
        pytest.skip("griffe (the docs extra) is not installed")
    import griffe

    spec = importlib.util.spec_from_file_location("griffe_roles", DOCS / "hooks" / "griffe_roles.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    pkg = griffe.load("mjws", search_paths=[str(ROOT / "src")], extensions=griffe.load_extensions(module.SphinxRoles))
    limits = pkg["core.limits"]
    assert limits["MAX_ROWS"].docstring.value == "DH rows ([[joint]] tables, fixed ones included)"
    sampling = pkg["workspace.sampling"].docstring.value
    assert "[`mjws.workspace.kernel.workspace_source`][mjws.workspace.kernel.workspace_source]" in sampling
    assert ":func:" not in sampling
    kernel = pkg["workspace.reaches._reach_lines"].docstring.value  # a private helper names another
    assert '<autoref identifier="mjws.workspace.reaches._reach_points" optional>' in kernel


@pytest.mark.slow
def test_the_site_builds_without_warnings(tmp_path: Path) -> None:
    """``mkdocs build --strict`` (as ``make docs``): a broken link, anchor or cross-reference, or a docstring
    mkdocstrings cannot read, fails it."""
    if importlib.util.find_spec("mkdocs") is None:
        pytest.skip("MkDocs (the docs extra) is not installed")
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr, proc.stderr[-3000:]
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    assert 'id="mjws.sample_workspace"' in api and 'id="mjws.Envelope"' in api  # the public API is rendered
    core = (site / "api" / "core" / "index.html").read_text(encoding="utf-8")
    assert 'href="#mjws.core.io.atomic_open"' in core  # a Sphinx role became a link
    assert (site / "images" / "wam7" / "render_iso.png").is_file()  # the gallery is on the site


_NAME = re.compile(r"`(mjws(?:\.\w+)+)(?:\([^`]*\))?`")
OLD_PATHS_NAMED_ON_PURPOSE = {"mjws.envelope", "mjws.cluster", "mjws.datasheet"}  # "0.1's paths still import"


def _resolve(name: str) -> object:
    """The object ``mjws.a.b.c`` names, as Python would reach it: attributes, importing submodules on the way.

    A module attribute under another name (``mjws.mjcf`` is ``mjws.formats.mjcf``) counts only where the parent
    hands it out (its ``__all__``): a 0.1 alias imported earlier in the session is an attribute too."""
    import importlib
    import types

    parts = name.split(".")
    obj: object = importlib.import_module(parts[0])
    for i, part in enumerate(parts[1:], start=2):
        path = ".".join(parts[:i])
        child = getattr(obj, part, None)
        if child is None or (
            isinstance(child, types.ModuleType) and child.__name__ != path and part not in getattr(obj, "__all__", ())
        ):
            if not hasattr(obj, "__path__"):
                raise AttributeError(path)  # not there, and no package to import it from
            child = importlib.import_module(path)  # an alias warns here
        obj = child
    return obj


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_named_python_objects_exist_at_their_new_paths(path: Path) -> None:
    """Every ``mjws.…`` name in backticks resolves, and not through a 0.1 path (mjws._compat's aliases warn)."""
    import warnings

    bad = []
    for name in sorted({m.group(1) for m in _NAME.finditer(path.read_text(encoding="utf-8"))}):
        if name in OLD_PATHS_NAMED_ON_PURPOSE:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error", DeprecationWarning)
            try:
                _resolve(name)
            except (ImportError, AttributeError, DeprecationWarning) as exc:
                bad.append(f"{name} ({type(exc).__name__})")
    assert not bad, f"{path.relative_to(ROOT)} names what does not exist (or only at a 0.1 path): {bad}"


def test_the_name_checker_refuses_old_paths() -> None:
    """Negative control: a 0.1 path imports with a warning, which counts as missing here; a typo fails."""
    import warnings

    with warnings.catch_warnings(), pytest.raises(DeprecationWarning):
        warnings.simplefilter("error", DeprecationWarning)
        _resolve("mjws.limits.MAX_ROWS")
    with pytest.raises(AttributeError):
        _resolve("mjws.core.limits.MAX_ROWZ")
    assert _resolve("mjws.core.limits.MAX_ROWS") == 32


def test_the_api_page_renders_every_public_name() -> None:
    """docs/api/index.md lists mjws's members by hand (in reading order): every name of ``mjws.__all__``, none
    twice and nothing else; the module ``mjcf`` has its own section on the formats page."""
    import mjws

    text = (DOCS / "api" / "index.md").read_text(encoding="utf-8")
    listed = re.findall(r"^ {8}- (\w+)\s*$", text, re.MULTILINE)
    assert len(listed) == len(set(listed)), "a name listed twice"
    assert set(listed) == set(mjws.__all__) - {"mjcf"}


def test_every_module_has_its_api_section() -> None:
    """Each module of each package is rendered on its package's API page (a new module is not left out)."""
    src = ROOT / "src" / "mjws"
    missing = []
    for page in sorted((ROOT / "docs" / "api").glob("*.md")):
        pkg = src / page.stem
        if not pkg.is_dir():
            continue
        text = page.read_text(encoding="utf-8")
        for mod in sorted(pkg.glob("*.py")):
            if mod.stem not in ("__init__", "__main__") and f"::: mjws.{page.stem}.{mod.stem}\n" not in text + "\n":
                missing.append(f"mjws.{page.stem}.{mod.stem}")
    assert not missing, f"not in docs/api/: {missing}"
