"""The ``hitogata`` command line: one verb per job, each with ``--help`` and an example.

Errors a user can cause end with one line on stderr and exit code 2; ``--debug`` shows
the traceback instead.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
from collections.abc import Sequence

import hitogata.commands
from bodymodel.errors import HitogataError
from hitogata import __version__
from hitogata.cli_util import ArgumentParser


def build_parser() -> ArgumentParser:
    """The ``hitogata`` parser, with one sub-command per module of :mod:`hitogata.commands`."""
    parser = ArgumentParser(
        prog="hitogata",
        description="Video of a person to editable 3D motion of a 30-DOF body, on MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"hitogata {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    sub.required = True
    for info in sorted(pkgutil.iter_modules(hitogata.commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"hitogata.commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.run(args)
    except HitogataError as exc:
        if args.debug:
            raise
        print(f"hitogata {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hitogata {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return int(code or 0)
