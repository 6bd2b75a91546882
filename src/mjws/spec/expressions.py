"""A tiny arithmetic grammar for angles and lengths written as strings.

Spec files may write ``alpha = "-pi/2"`` or ``"3*pi/4"``. The string is parsed by the
recursive-descent grammar below and never evaluated by Python::

    expr   := term (("+" | "-") term)*
    term   := unary (("*" | "/") unary)*
    unary  := ("+" | "-") unary | atom
    atom   := NUMBER | "pi" | "(" expr ")"

Only ASCII numbers, ``pi``, the four operators and parentheses are accepted, at most
:data:`~mjws.core.limits.MAX_EXPRESSION_DEPTH` parentheses deep and 256 characters long (a signed run of unary
operators is read in a loop, so no input recurses without bound).
"""

from __future__ import annotations

import math
import re

from mjws.core.limits import MAX_EXPRESSION_DEPTH

__all__ = ["parse_expression"]

# ASCII only: Python's \d and float() would read "١" or "１" as 1.
_TOKEN = re.compile(r"[ \t]*(?:([0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?)|(pi)|([-+*/()]))")
MAX_CHARS = 256


def _tokenize(text: str) -> list[str]:
    tokens: list[str] = []
    pos = 0
    text = text.rstrip(" \t")
    if len(text) > MAX_CHARS:
        raise ValueError(f"longer than {MAX_CHARS} characters")
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise ValueError(f"unexpected character {text[pos:].strip()[:1]!r} in {text!r}")
        tokens.append(m.group(m.lastindex or 0))
        pos = m.end()
    return tokens


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    def peek(self) -> str | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise ValueError(f"unexpected end of {self.text!r}")
        self.i += 1
        return tok

    def expr(self) -> float:
        value = self.term()
        while self.peek() in ("+", "-"):
            if self.take() == "+":
                value += self.term()
            else:
                value -= self.term()
        return value

    def term(self) -> float:
        value = self.unary()
        while self.peek() in ("*", "/"):
            if self.take() == "*":
                value *= self.unary()
            else:
                divisor = self.unary()
                if divisor == 0.0:
                    raise ValueError(f"division by zero in {self.text!r}")
                value /= divisor
        return value

    def unary(self) -> float:
        sign = 1.0
        while self.peek() in ("+", "-"):
            if self.take() == "-":
                sign = -sign
        return sign * self.atom()

    def atom(self) -> float:
        tok = self.take()
        if tok == "pi":
            return math.pi
        if tok == "(":
            self.depth += 1
            if self.depth > MAX_EXPRESSION_DEPTH:
                raise ValueError(f"parentheses nested deeper than {MAX_EXPRESSION_DEPTH}")
            value = self.expr()
            self.depth -= 1
            if self.take() != ")":
                raise ValueError(f"missing ')' in {self.text!r}")
            return value
        if tok[0] in "0123456789.":
            return float(tok)
        raise ValueError(f"unexpected {tok!r} in {self.text!r}")


def parse_expression(text: str) -> float:
    """Parses ``"-pi/2"``, ``"3*pi/4"``, ``"0.5"`` and the like into a float.

    Args:
        text: The expression: numbers, ``pi``, ``+ - * /`` and parentheses.

    Returns:
        The value.

    Raises:
        ValueError: The text is not such an expression (the message says why).
    """
    parser = _Parser(text)
    if not parser.tokens:
        raise ValueError("empty expression")
    value = parser.expr()
    if parser.peek() is not None:
        raise ValueError(f"unexpected {parser.peek()!r} in {text!r}")
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value
