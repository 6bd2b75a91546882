"""Single-assignment names for generated kernels: the same code, which numba compiles faster.

The kernel generators reuse short names for temporaries (the sincos's ``k_``, ``r_``, ``z_`` … once per joint,
a draw's ``z`` four times per joint). numba rebuilds SSA form from such names by putting a phi node for every
name with several definitions at every merge and loop header, live or not, and then types every phi: for the
dexterity kernel that was 4 s of its 12 s compile, for the workspace kernel about a quarter. Giving each
definition of a temporary its own name (``k___0``, ``k___1`` … — a suffix no generator makes) leaves the
computation as it was (each use reads the value it read before), so the machine code gives the same bits
(``tests/jit/test_names.py`` compares kernels' outputs both ways), and numba has nothing to rebuild.

Only names that are provably local to a straight run of simple statements (a *block*: consecutive lines at one
indentation, no ``for``/``if``/``else`` between) are renamed: in every block that mentions the name, its first
mention is a plain ``name = …`` definition (not in its own right-hand side), and no control line, module-level
line, augmented, tuple or chained assignment names it. Such a name is dead where each block starts, so each
definition's uses are the block's lines up to the name's next definition.
"""

from __future__ import annotations

import ast
import re

__all__ = ["single_assignment"]

_SUFFIX = re.compile(r"__\d+$")
_SIMPLE = (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Expr)


def _statement(text: str) -> ast.stmt | None:
    """The one simple statement of a stripped line (``None`` for a control line, a decorator, a ``def``, …)."""
    try:
        body = ast.parse(text).body
    except SyntaxError:
        return None
    return body[0] if len(body) == 1 and isinstance(body[0], _SIMPLE) else None


def single_assignment(source: str) -> str:
    """``source`` with each definition of a block-local name renamed apart (module doc). Returns ``source``
    unchanged where a name already ends like a renamed one (``__`` and digits) or nothing is renamed."""
    lines = source.split("\n")
    block = [-1] * len(lines)
    parsed: list[tuple[str | None, list[ast.Name]] | None] = [None] * len(lines)
    bad: set[str] = set()
    first: dict[tuple[int, str], bool] = {}  # (block, name) -> its first mention there is a definition
    count, indent_of = -1, None
    for n, line in enumerate(lines):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        indent = len(line) - len(line.lstrip())
        node = _statement(text) if indent > 0 else None
        names: list[ast.Name] = []
        if node is None:  # a control or module-level line: the names it mentions are never renamed
            indent_of = None
            try:
                bad.update(t.id for t in ast.walk(ast.parse(text + "\n    pass" if text.endswith(":") else text))
                           if isinstance(t, ast.Name))  # fmt: skip
            except SyntaxError:  # a decorator alone, a ``def`` line: no name of the kernel's body
                bad.update(re.findall(r"[A-Za-z_]\w*", text))
            continue
        if indent != indent_of:
            count += 1
            indent_of = indent
        block[n] = count
        target = None
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            target = node.targets[0].id
        for t in ast.walk(node):
            if isinstance(t, ast.Name):
                if isinstance(t.ctx, ast.Store) and t.id != target:
                    bad.add(t.id)  # augmented, tuple, chained or comprehension targets
                names.append(t)
        loads = sorted((t for t in names if isinstance(t.ctx, ast.Load)), key=lambda t: t.col_offset)
        for t in loads:
            first.setdefault((count, t.id), False)
        if target is not None:
            first.setdefault((count, target), True)
        parsed[n] = (target, loads)
    bad.update(name for (_, name), is_def in first.items() if not is_def)
    if any(_SUFFIX.search(name) for _, name in first) or any(_SUFFIX.search(name) for name in bad):
        return source
    renamed: dict[str, int] = {}
    current: dict[str, str] = {}
    last_block = -2
    out = list(lines)
    for n, entry in enumerate(parsed):
        if entry is None:
            continue
        if block[n] != last_block:
            last_block, current = block[n], {}
        target, loads = entry
        line = lines[n]
        indent = len(line) - len(line.lstrip())
        edits = [(t.col_offset, t.end_col_offset or t.col_offset, current[t.id]) for t in loads if t.id in current]
        if target is not None and target not in bad:
            k = renamed.get(target, 0)
            renamed[target] = k + 1
            current[target] = f"{target}__{k}"
            edits.append((0, len(target), current[target]))
        for start, end, name in sorted(edits, reverse=True):
            line = line[: indent + start] + name + line[indent + end :]
        out[n] = line
    return "\n".join(out) if renamed else source
