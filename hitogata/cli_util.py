"""What the command modules share: the parser class, how a verb is added, overwrite checks.

:mod:`hitogata.cli` assembles the command line from the modules in
:mod:`hitogata.commands`; they import from here, never from it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from bodymodel.errors import InputError

Subparsers = argparse._SubParsersAction
"""The type of ``ArgumentParser.add_subparsers()`` (argparse does not name it publicly)."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of a usage block."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def add_command(
    subparsers: Subparsers,
    name: str,
    help: str,
    example: str,
    run: Callable[[argparse.Namespace], int | None] | None = None,
) -> argparse.ArgumentParser:
    """Add a verb with a description, an example in its ``--help`` and ``--debug``."""
    parser = subparsers.add_parser(
        name,
        help=help,
        description=help,
        epilog=f"example:\n  {example}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    # the verb as errors name it: "render", "ica fit"
    parser.set_defaults(verb=parser.prog.removeprefix("hitogata "))
    if run is not None:
        parser.set_defaults(run=run)
    return parser


def refuse_overwrite(path: Path, force: bool) -> None:
    """Refuse to replace an existing file unless the user asked for it (``--force``)."""
    if path.exists() and not force:
        raise InputError(f"{path} exists; pass --force to overwrite it")
