"""Griffe extension for the API reference: constants' comments as their docs, Sphinx roles as cross-references.

A module-level constant in an ``__all__`` is documented by its comment: ``#:`` or ``#`` lines just above it, or
a comment at the end of its line (``MAX_ROWS = 32  # DH rows ...``). Without a docstring it would not be shown;
this gives it one from that comment (the code is never changed).

The docstrings are Google style but name other objects the Sphinx way (:func:`~mjws.core.io.atomic_open`,
:class:`Robot`; a short name is looked up from where it is written). mkdocstrings would print those literally;
this turns each into an autorefs link:

* a name of mjws that the API pages show (a public module, or a public object with a docstring) becomes
  ``[`title`][mjws.full.path]``, a required link, and so does a name written in full from ``mjws.`` that names
  nothing: under ``--strict`` a typo or a name that moved fails the build;
* anything else (a private helper, a constant without a comment, ``tomllib``, ``ValueError``) becomes an
  optional link, shown as code where nothing renders it.

``~`` shows the last part only, as in Sphinx. A trailing ``::`` (reST's literal-block marker) becomes ``:``.
Loaded by mkdocstrings (``extensions:`` in mkdocs.yml); runs on the docstrings' text, never on the code.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path
from typing import Any

import griffe

_ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|exc|obj|const):`(~?)([^`<]+?)`")
_LITERAL = re.compile(r"(?<=\S)::$", re.MULTILINE)


def _rendered(target: griffe.Object | griffe.Alias) -> bool:
    """Whether the API pages show ``target``: every public module; a public object with a docstring."""
    try:
        if target.is_module:
            return not any(part.startswith("_") and part != "__init__" for part in target.path.split("."))
        return bool(target.is_public and target.docstring is not None)
    except griffe.AliasResolutionError:
        return False


def _resolve(obj: griffe.Object, name: str, known: griffe.ModulesCollection) -> tuple[str, bool]:
    """The full path of ``name`` as written in ``obj``'s docstring (its first part looked up in scope), and
    whether the link must resolve (under ``--strict``)."""
    if name.startswith("mjws.") or name == "mjws":
        path = name
    else:
        head, _, rest = name.partition(".")
        try:
            path = obj.resolve(head)
        except (griffe.NameResolutionError, griffe.AliasResolutionError, KeyError):
            return name, False  # not a name of mjws: ValueError, tomllib
        path = f"{path}.{rest}" if rest else path
    try:
        target = known[path]
    except KeyError:
        # Written in full: a typo or a moved name, which must fail the build; a short name: something else
        # (`trimesh.Trimesh` inside a property named `trimesh`).
        return path, name.startswith("mjws")
    return path, _rendered(target)


_NOT_DOCS = re.compile(r"#\s*(fmt:|noqa|type:|pragma)")


def _comments(path: Path) -> dict[int, str]:
    """Line number → the comment on it (a ``#`` inside a string is not one)."""
    found: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline):
        if tok.type == tokenize.COMMENT and not _NOT_DOCS.match(tok.string):
            found[tok.start[0]] = tok.string
    return found


def comment_doc(attr: griffe.Object, comments: dict[int, str], lines: list[str]) -> str | None:
    """The constant's documentation from its comments: the ``#`` lines right above it, else its line's end."""
    above: list[str] = []
    row = (attr.lineno or 0) - 1
    while row >= 1 and lines[row - 1].lstrip().startswith("#") and row in comments:
        above.insert(0, comments[row])
        row -= 1
    text = above or [c for c in (comments.get(attr.lineno or 0), comments.get(attr.endlineno or 0)) if c][:1]
    if not text:
        return None
    return "\n".join(re.sub(r"^#:?\s?", "", c) for c in text).strip() or None


def rewrite(obj: griffe.Object, text: str, known: griffe.ModulesCollection) -> str:
    """``text`` with every role replaced by a cross-reference (see the module's docstring)."""

    def link(match: re.Match[str]) -> str:
        tilde, name = match.groups()
        name = name.strip()
        path, required = _resolve(obj, name, known)
        title = name.rsplit(".", 1)[-1] if tilde else name
        if required:
            return f"[`{title}`][{path}]"
        return f'<autoref identifier="{path}" optional><code>{title}</code></autoref>'

    return _LITERAL.sub(":", _ROLE.sub(link, text))


class SphinxRoles(griffe.Extension):
    """Rewrites each object's docstring once the package is loaded (so names in other modules resolve)."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        if pkg.name != "mjws":
            return
        objects: list[griffe.Object] = []
        stack: list[griffe.Object] = [pkg]
        while stack:
            obj = stack.pop()
            objects.append(obj)
            stack.extend(m for m in obj.members.values() if not m.is_alias)
        for module in (o for o in objects if o.is_module and o.filepath):
            comments, lines = _comments(module.filepath), module.filepath.read_text(encoding="utf-8").splitlines()
            for attr in module.members.values():
                documented = attr.is_alias or not attr.is_attribute or attr.docstring is not None
                if not documented and attr.is_public and (text := comment_doc(attr, comments, lines)) is not None:
                    attr.docstring = griffe.Docstring(text, parent=attr)
        for obj in objects:
            if obj.docstring is not None:
                obj.docstring.value = rewrite(obj, obj.docstring.value, loader.modules_collection)
