import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mjws.spec.expressions import parse_expression


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("pi", math.pi),
        ("-pi/2", -math.pi / 2),
        ("3*pi/4", 3 * math.pi / 4),
        ("  pi / 2 ", math.pi / 2),
        ("0.5", 0.5),
        ("-1e-3", -1e-3),
        (".25*pi", 0.25 * math.pi),
        ("2*(pi - 1)", 2 * (math.pi - 1)),
        ("--pi", math.pi),
        ("pi/2 + pi/4", 3 * math.pi / 4),
    ],
)
def test_parses(text: str, value: float) -> None:
    assert parse_expression(text) == pytest.approx(value, rel=1e-15, abs=0)


@pytest.mark.parametrize(
    "text",
    ["", "pie", "pi/0", "2**3", "__import__('os')", "pi pi", "(pi", "pi)", "1/", "e", "sin(pi)", "1e999"],
)
def test_rejects(text: str) -> None:
    with pytest.raises(ValueError):
        parse_expression(text)


@given(st.integers(-50, 50), st.integers(1, 50))
def test_fractions_of_pi(num: int, den: int) -> None:
    assert parse_expression(f"{num}*pi/{den}") == num * math.pi / den


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_round_trips_any_float(x: float) -> None:
    assert parse_expression(repr(x)) == x


@given(st.text(alphabet="0123456789pi+-*/(). e", max_size=20))
def test_never_raises_anything_but_value_error(text: str) -> None:
    try:
        value = parse_expression(text)
    except ValueError:
        return
    assert math.isfinite(value)
