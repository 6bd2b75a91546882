"""The package's layout: packages in layers, imports run one way, nothing imports the CLI, modules stay small.

Read from the source with :mod:`ast` (nothing is imported): module-level imports of ``mjws``
modules, outside ``if TYPE_CHECKING:`` blocks, form the dependency graph. Imports inside
functions are counted too (a hidden import still runs the wrong way), except where a command
of the CLI defers a heavy import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "mjws"
MAX_LINES = 360  # "near 300" (DESIGN.md); the largest module today is the cross-check

# The packages, lowest first: a module may import from its own package and from those before it, never from
# one after it. The top-level modules (errors, _types, _version, _gl) are the foundation below them all; the
# package root (``mjws/__init__``, which hands everything out) and the 0.1 aliases sit above them all.
LAYERS = [
    "core", "jit", "kinematics", "spec", "formats", "workspace", "dexterity", "placement", "pictures", "viewer",
    "study", "comparison", "cli",
]  # fmt: skip
FOUNDATION = {"mjws.errors", "mjws._types", "mjws._version", "mjws._gl"}
TOP = {"mjws", "mjws._compat"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


_MODULES = {_module_name(p): p for p in SRC.rglob("*.py")}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(path: Path) -> set[str]:
    """The ``mjws`` modules ``path`` imports at run time (anywhere but under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            skip.update(id(n) for n in ast.walk(node))
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("mjws"))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("mjws"):
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                # `from mjws import streams` imports the submodule, not names of the package root
                found.add(sub if sub in _MODULES else node.module)
    return found


def _graph() -> dict[str, set[str]]:
    return {name: {d for d in _imports(path) if d in _MODULES and d != name} for name, path in _MODULES.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return [*stack[stack.index(m) :], m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_no_import_cycles() -> None:
    graph = _graph()
    assert _cycle(graph) is None, f"import cycle: {' -> '.join(_cycle(graph) or [])}"


def test_cycle_detector_finds_a_cycle() -> None:
    """Negative control: the detector is not vacuous."""
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_only_the_package_imports_the_cli() -> None:
    for name, deps in _graph().items():
        cli = sorted(d for d in deps if d == "mjws.cli" or d.startswith("mjws.cli."))
        assert not cli or name.startswith("mjws.cli"), f"{name} imports {cli} (data flows to the CLI, never from it)"


def test_nothing_below_imports_the_package_root() -> None:
    """Modules import what they use from its module, never from ``mjws`` itself (which imports everything)."""
    for name, deps in _graph().items():
        if name != "mjws":
            assert "mjws" not in deps, f"{name} imports the package root"


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_modules_stay_small(path: Path) -> None:
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES, f"{path.name} has {lines} lines; split it by concept (DESIGN.md: ~300)"


def _package(module: str) -> str | None:
    """The layer package of a module (``mjws.workspace.sampler`` -> ``workspace``); None for the foundation."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


def _upward(graph: dict[str, set[str]]) -> list[str]:
    """Every import that runs from a package to one above it, or from the foundation into a package."""
    bad = []
    for name, deps in graph.items():
        if name in TOP:
            continue
        here = _package(name)
        for dep in sorted(deps):
            there = _package(dep)
            if dep in TOP or (there is not None and (here is None or LAYERS.index(there) > LAYERS.index(here))):
                bad.append(f"{name} -> {dep}")
    return bad


def test_every_module_has_a_room() -> None:
    """Apart from the foundation and the root, every module lives in one of the layer packages."""
    homeless = sorted(m for m in _MODULES if _package(m) is None and m not in FOUNDATION | TOP)
    assert not homeless, f"modules outside the layer packages: {homeless} (add them to a package, or to LAYERS)"
    assert set(LAYERS) == {m.split(".")[1] for m in _MODULES if _package(m)}, "a package in LAYERS does not exist"


def test_packages_import_only_from_below() -> None:
    bad = _upward(_graph())
    assert not bad, "imports running upward (data flows one way; see LAYERS): " + "; ".join(bad)


def test_package_graph_has_no_cycle() -> None:
    packages: dict[str, set[str]] = {p: set() for p in LAYERS}
    for name, deps in _graph().items():
        if (here := _package(name)) is not None:
            packages[here] |= {p for d in deps if (p := _package(d)) is not None and p != here}
    assert _cycle(packages) is None


def test_upward_import_detector_is_not_vacuous() -> None:
    """Negative control: a workspace module importing the study, the foundation importing a package, found."""
    graph = {
        "mjws.workspace.sampler": {"mjws.study.report", "mjws.kinematics.robot"},
        "mjws.errors": {"mjws.core.io"},
        "mjws.core.io": {"mjws.errors"},
    }
    assert _upward(graph) == ["mjws.workspace.sampler -> mjws.study.report", "mjws.errors -> mjws.core.io"]


@pytest.mark.parametrize("package", LAYERS)
def test_each_package_says_what_it_is(package: str) -> None:
    """Each package's ``__init__`` opens with a docstring saying what it is and which module holds what."""
    doc = ast.get_docstring(ast.parse((SRC / package / "__init__.py").read_text(encoding="utf-8"))) or ""
    assert len(doc.splitlines()) >= 3, f"mjws.{package}'s __init__ does not say what it is and hands out"
    modules = sorted(p.stem for p in (SRC / package).glob("*.py") if p.stem not in ("__init__", "__main__"))
    missing = [m for m in modules if f"mjws.{package}.{m}" not in doc]
    assert not missing, f"mjws.{package}'s __init__ docstring does not name its modules {missing}"


def test_tests_mirror_the_packages() -> None:
    """``tests/<package>/`` for each layer package that has tests of its own; no test folder without a package."""
    tests = Path(__file__).resolve().parent
    folders = {p.name for p in tests.iterdir() if p.is_dir() and any(p.glob("test_*.py"))}
    assert folders - {"reliability"} <= set(LAYERS), f"test folders with no package: {folders - set(LAYERS)}"
