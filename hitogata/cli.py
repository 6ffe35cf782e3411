"""The ``hitogata`` command line: one verb per job, each with ``--help`` and an example.

Errors a user can cause end with one line on stderr and exit code 2; ``--debug`` shows
the traceback instead. SIGINT and SIGTERM unwind the job, so that temporary outputs are
removed, and exit with 130 and 143.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import pkgutil
import signal
import sys
import threading
import warnings
from collections.abc import Iterator, Sequence
from types import FrameType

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


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived: the job unwinds (temporary outputs are removed on the
    way) and the command exits with 128 + the signal's number.

    A ``BaseException``, like ``KeyboardInterrupt``, so that no ``except Exception`` on
    the way swallows it.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _in_finalizer(frame: FrameType | None) -> bool:
    """Whether ``frame`` runs inside a ``__del__`` (where an exception is only printed)."""
    depth = 0
    while frame is not None and depth < 64:
        if frame.f_code.co_name == "__del__":
            return True
        frame, depth = frame.f_back, depth + 1
    return False


def _on_signal(signum: int, frame: FrameType | None) -> None:
    # The first signal unwinds the job; later ones are ignored, so that the teardown
    # (removing temporary files, closing ffmpeg and the renderer) prints nothing more.
    # One that lands in a finalizer is sent again a moment later, once it has run.
    if _in_finalizer(frame):
        threading.Timer(0.05, os.kill, (os.getpid(), signum)).start()
        return
    for s in _SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    raise Interrupted(signum)


@contextlib.contextmanager
def _signals_unwind() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Interrupted` while the body runs (main thread
    only; elsewhere Python's own handling stays)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in _SIGNALS}
    for s in _SIGNALS:
        signal.signal(s, _on_signal)
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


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
    parser = build_parser()
    args = parser.parse_args(argv)
    verb = getattr(args, "verb", args.command)
    try:
        with _signals_unwind():
            return _run(args)
    except HitogataError as exc:
        if args.debug:
            raise
        _say(f"{verb}: error: {exc}")
        return 2
    except (Interrupted, KeyboardInterrupt) as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
        _say(f"{verb}: interrupted by {signal.Signals(signum).name}; no output was left "
             "half-written")  # fmt: skip
        return 128 + int(signum)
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


def _say(line: str) -> None:
    """One line on stderr, prefixed ``hitogata``, whatever the text held."""
    text = " ".join(line.split())
    print(f"hitogata {text}", file=sys.stderr, flush=True)


def entry() -> None:
    """The ``hitogata`` console script: :func:`main`, then an exit that no late signal
    turns into a traceback (signals are ignored from here on)."""
    code = main()
    for s in _SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    sys.stdout.flush()
    sys.exit(code)
