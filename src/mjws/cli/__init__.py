"""The ``mjws`` command line: :mod:`~mjws.cli.app` parses and prints, :mod:`~mjws.cli.commands` calls the library
(:mod:`~mjws.cli.reach`: ``mjws reach``, in batches), :mod:`~mjws.cli.checks` checks every output path and input
file before any work; :mod:`~mjws.cli.arguments` holds the parser class and the argument types.

:mod:`~mjws.cli.place` holds ``mjws place`` and ``mjws reach --scene --base``; :mod:`~mjws.cli.compare`
``mjws compare``; :mod:`~mjws.cli.view` ``mjws view``; :mod:`~mjws.cli.envelope` ``mjws envelope``.

Nothing imports the CLI. Exit codes: 0 ok, 1 a check failed, 2 bad input or usage (one line on stderr),
3 an internal error (a bug in mjws), 130 interrupted.
"""

from mjws.cli.app import main

__all__ = ["main"]
