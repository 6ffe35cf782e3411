"""The ``hitogata`` command line: one verb per job, each with ``--help`` and an example.

Errors a user can cause end with one line on stderr and exit code 2; ``--debug`` shows
the traceback instead. SIGINT and SIGTERM unwind the job, so that temporary outputs are
removed, and exit with 130 and 143.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import signal
import sys
import warnings
from collections.abc import Sequence

import hitogata.commands
from bodymodel.errors import HitogataError
from bodymodel.temporaries import remove_all, signals_held
from hitogata import __version__, signals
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


def _run(args: argparse.Namespace) -> int:
    """The verb, with warnings kept off the terminal unless ``--debug``."""
    with warnings.catch_warnings():
        if not args.debug:
            warnings.simplefilter("ignore")
        return int(args.run(args) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Exit codes: 0 done; 2 an error the user can fix (one line on stderr); 1 an internal
    error (one line, and the traceback with ``--debug``); 130 and 143 interrupted by
    SIGINT and SIGTERM, with no output left half-written.
    """
    try:
        with signals.unwinding():
            args = build_parser().parse_args(argv)
    except (signals.Interrupted, KeyboardInterrupt) as exc:
        code = exc.exit_code if isinstance(exc, signals.Interrupted) else 130
        _say(": interrupted while starting")
        return code
    verb = getattr(args, "verb", args.command)
    try:
        with signals.unwinding():
            return _run(args)
    except HitogataError as exc:
        if args.debug:
            raise
        _say(f"{verb}: error: {exc}")
        return 2
    except (signals.Interrupted, KeyboardInterrupt) as exc:
        if not isinstance(exc, signals.Interrupted):
            exc = signals.Interrupted(signal.SIGINT)
        _say(f"{verb}: interrupted by {exc.name}; no output was left half-written")
        return exc.exit_code
    except BrokenPipeError:
        # stdout closed early (``hitogata info M.npz | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except MemoryError:
        if args.debug:
            raise
        _say(f"{verb}: error: not enough memory for this job (try fewer frames, a smaller "
             "--scale or a lower --fps)")  # fmt: skip
        return 2
    except Exception as exc:
        if args.debug:
            raise
        _say(f"{verb}: internal error: {type(exc).__name__}: {exc} (rerun with --debug for "
             "the traceback, and please report it)")  # fmt: skip
        return 1
    finally:
        with signals_held():
            remove_all()


def _say(line: str) -> None:
    """One line on stderr, prefixed ``hitogata``, whatever the text held."""
    text = " ".join(line.split())
    print(f"hitogata{'' if text.startswith(':') else ' '}{text}", file=sys.stderr, flush=True)
