"""Temporary outputs that no exit leaves behind, and signals held back while they change.

Every temporary file or folder an output is written to is made here: beside its target,
hidden (``.name.XXXXXXXX``), and entered in this process's list of temporaries in the
same breath (with SIGINT and SIGTERM held back, so that no signal falls between making
it and listing it). Publishing it (renaming it onto its target) or removing it takes it
off the list. :func:`remove_all` removes whatever is still listed and runs the cleanups
of what is still open (an ffmpeg encoder, say): the command line calls it on its way
out, whatever the exit, so that a signal at any point leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

_LOCK = threading.Lock()
_PATHS: dict[Path, bool] = {}
"""Listed temporaries: path -> whether it is a folder."""
_CLEANUPS: dict[int, Callable[[], None]] = {}
"""Cleanups of open writers, by key."""


_hold = threading.local()
_deferred: list[int] = []
"""Signals that came while held, in order; sent again when the outermost hold ends."""


def _depth() -> int:
    return getattr(_hold, "depth", 0)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the body runs; they take effect after it.

    A signal is a process's, and the kernel may hand it to any thread (NumPy's BLAS
    threads, ffmpeg's log readers), so masking it in one thread does not hold it. The
    hold is kept here instead: a handler that cooperates (the command line's, see
    :func:`defer`) asks whether a hold is on and, if so, leaves the signal here; the
    outermost hold sends it again as it ends. Python's own ``KeyboardInterrupt`` handler
    does not cooperate, so outside the command line a hold holds nothing.
    """
    _hold.depth = _depth() + 1
    try:
        yield
    finally:
        _hold.depth -= 1
        main = threading.current_thread() is threading.main_thread()
        if _hold.depth == 0 and _deferred and main:
            signum = _deferred[0]
            _deferred.clear()
            signal.raise_signal(signum)


def defer(signum: int) -> bool:
    """For a signal handler: whether a hold is on in the main thread; if so the signal
    is kept and sent again when the hold ends (the handler should then return)."""
    if threading.current_thread() is not threading.main_thread() or _depth() == 0:
        return False
    _deferred.append(signum)
    return True


def signal_pending() -> bool:
    """Whether SIGINT or SIGTERM came during the current hold and waits to take effect."""
    return bool(_deferred)


def take_pending_signals() -> None:
    """Drop the signals that came during the current hold: for a job whose outputs were
    published as a signal came, which has nothing left to stop."""
    _deferred.clear()


def temp_file(target: Path) -> Path:
    """A new, empty, listed temporary file beside ``target``, with its suffix (which
    picks a writer's format)."""
    with signals_held():
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix,
                                    dir=target.parent)  # fmt: skip
        os.close(fd)
        path = Path(name)
        with _LOCK:
            _PATHS[path] = False
    return path


def temp_folder(target: Path) -> Path:
    """A new, empty, listed temporary folder beside ``target``."""
    with signals_held():
        path = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.resolve().parent))
        with _LOCK:
            _PATHS[path] = True
    return path


def publish(tmp: Path, target: Path) -> None:
    """Rename the temporary ``tmp`` onto ``target`` and take it off the list.

    A file gets the permissions a plain ``open()`` would have given it (``mkstemp``
    makes files readable by the owner only), a folder those of ``mkdir``.
    """
    umask = os.umask(0)
    os.umask(umask)
    with signals_held():
        os.chmod(tmp, (0o777 if tmp.is_dir() else 0o666) & ~umask)
        os.replace(tmp, target)
        with _LOCK:
            _PATHS.pop(tmp, None)


def discard(tmp: Path) -> None:
    """Remove the temporary ``tmp`` (if it is still there) and take it off the list."""
    with signals_held():
        with _LOCK:
            folder = _PATHS.pop(tmp, None)
        if folder or (folder is None and tmp.is_dir()):
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            tmp.unlink(missing_ok=True)


def add_cleanup(key: object, cleanup: Callable[[], None]) -> None:
    """Run ``cleanup`` in :func:`remove_all` unless :func:`drop_cleanup` comes first."""
    with _LOCK:
        _CLEANUPS[id(key)] = cleanup


def drop_cleanup(key: object) -> None:
    """Forget the cleanup added for ``key``."""
    with _LOCK:
        _CLEANUPS.pop(id(key), None)


def remove_all() -> None:
    """Run the open writers' cleanups and remove every listed temporary."""
    with _LOCK:
        cleanups = list(_CLEANUPS.values())
        _CLEANUPS.clear()
    for cleanup in cleanups:
        with contextlib.suppress(Exception):
            cleanup()
    with _LOCK:
        paths = list(_PATHS)
    for path in paths:
        discard(path)

