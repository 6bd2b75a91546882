"""One parser per kind of option, for every command: ``--seed 1e3`` means 1000 wherever there is a seed."""

from __future__ import annotations

import argparse

import pytest

from mjws.cli import main
from mjws.cli.app import build_parser


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def _argv(name: str, command: argparse.ArgumentParser, *extra: str) -> list[str]:
    """The command with a placeholder for each positional and each required option (parsing only)."""
    out = [name]
    for action in command._actions:
        if not action.option_strings:
            out += [] if action.nargs == "*" else ["x"]
        elif action.required:
            out += [action.option_strings[0], "x.stl"]
    return [*out, *extra]


def test_no_option_uses_a_bare_int_or_float() -> None:
    """``int`` refuses ``1e3`` that the shared integer parser takes; ``float`` takes ``nan`` and ``inf``."""
    for name, command in _commands().items():
        for action in command._actions:
            assert action.type not in (int, float), f"mjws {name} {action.option_strings}: use the shared parsers"


SEEDED = [name for name, command in _commands().items() if any("--seed" in a.option_strings for a in command._actions)]


@pytest.mark.parametrize("name", SEEDED)
def test_every_seed_reads_alike(name: str, capsys) -> None:
    command = _commands()[name]
    assert build_parser().parse_args(_argv(name, command, "--seed", "1e3")).seed == 1000
    assert build_parser().parse_args(_argv(name, command, "--seed", "18446744073709551615")).seed == 2**64 - 1
    for bad in ("1.5e0", "-1", "nan", str(2**64)):
        assert main(_argv(name, command, "--seed", bad)) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--seed" in err and "integer in [0, 2**64)" in err, (name, bad, err)


def test_envelope_is_among_the_seeded_commands() -> None:
    assert {"workspace", "envelope", "dexterity", "check", "study"} <= set(SEEDED)


def test_every_warning_is_one_line(monkeypatch, capsys) -> None:
    """numpy's RuntimeWarning (with its source line) and mjws's own each print as one ``mjws: warning:`` line."""
    import warnings

    import numpy as np

    from mjws.cli import commands
    from mjws.errors import MjwsWarning

    def noisy(args: argparse.Namespace) -> int:
        np.log(np.zeros(1))  # "divide by zero encountered in log"
        warnings.warn("a\nrepair", MjwsWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(commands, "cmd_list", noisy)
    with np.errstate(divide="warn"):
        assert main(["list"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["mjws: warning: RuntimeWarning: divide by zero encountered in log", "mjws: warning: a\\nrepair"]
