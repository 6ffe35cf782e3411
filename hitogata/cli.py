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
    args = None  # None until the command line is parsed
    try:
        with signals.unwinding():
            args = build_parser().parse_args(argv)
            return _run(args)
    except (signals.Interrupted, KeyboardInterrupt) as exc:
        return _interrupted(args, signals.Interrupted.of(exc))
    except HitogataError as exc:
        if args is None or args.debug:  # a fault while building the parser: show it
            raise
        _say(f"{_verb(args)}: error: {exc}")
        return 2
    except BrokenPipeError:
        # stdout closed early (``hitogata info M.npz | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except MemoryError:
        if args is None or args.debug:
            raise
        _say(f"{_verb(args)}: error: not enough memory for this job (try fewer frames, a smaller "
             "--scale or a lower --fps)")  # fmt: skip
        return 2
    except Exception as exc:
        stop = signals.Interrupted.behind(exc)
        if stop is not None:
            return _interrupted(args, stop)
        if args is None or args.debug:
            raise
        _say(f"{_verb(args)}: internal error: {type(exc).__name__}: {exc} (rerun with --debug for "
             "the traceback, and please report it)")  # fmt: skip
        return 1
    finally:
        with signals_held():
            remove_all()


def _interrupted(args: argparse.Namespace | None, stop: signals.Interrupted) -> int:
    """Say that ``stop`` came (while starting, when ``args`` is None); its exit code."""
    if args is None:
        _say(": interrupted while starting")
    else:
        _say(f"{_verb(args)}: interrupted by {stop.name}; no output was left half-written")
    return stop.exit_code


def _verb(args: argparse.Namespace) -> str:
    """The verb as errors name it: ``render``, ``ica fit``."""
    return getattr(args, "verb", args.command)


def _say(line: str) -> None:
    """One line on stderr, prefixed ``hitogata``, whatever the text held."""
    text = " ".join(line.split())
    print(f"hitogata{'' if text.startswith(':') else ' '}{text}", file=sys.stderr, flush=True)
