"""SIGINT and SIGTERM: the job unwinds, its temporaries go, and it exits 130 or 143.

Light imports only (the standard library and :mod:`bodymodel.temporaries`), so that
:mod:`hitogata.console` can install the handlers before the heavy imports (MuJoCo,
OpenCV, SciPy) start.

A signal the process was started with ignored (a background job of a shell script,
``nohup``) stays ignored, as every Unix tool does.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType

from bodymodel.temporaries import defer

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_fired: list[int] = []
"""The signal that came, once one has: from then on both are ignored for good."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived: the job unwinds (temporary outputs are removed on the
    way) and the command exits with 128 + the signal's number.

    A ``BaseException``, like ``KeyboardInterrupt``, so that no ``except Exception`` on
    the way swallows it.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum

    @property
    def name(self) -> str:
        """``SIGINT`` or ``SIGTERM``."""
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """130 for SIGINT, 143 for SIGTERM."""
        return 128 + self.signum

    @classmethod
    def of(cls, exc: BaseException) -> Interrupted:
        """``exc`` itself, or SIGINT's for Python's own ``KeyboardInterrupt``."""
        return exc if isinstance(exc, Interrupted) else cls(signal.SIGINT)

    @classmethod
    def behind(cls, exc: BaseException) -> Interrupted | None:
        """The interruption ``exc`` comes from, if any: a signal during the import of a
        compiled module surfaces as that module's ``ImportError``, caused by it."""
        seen = 0
        cause: BaseException | None = exc
        while cause is not None and seen < 32:
            if isinstance(cause, (Interrupted, KeyboardInterrupt)):
                return cls.of(cause)
            cause, seen = cause.__cause__ or cause.__context__, seen + 1
        return None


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
    if defer(signum):  # outputs are being published: the signal takes effect after
        return
    if _in_finalizer(frame):
        threading.Timer(0.05, os.kill, (os.getpid(), signum)).start()
        return
    ignore()
    _fired.append(signum)
    raise Interrupted(signum)


def ignore() -> None:
    """Ignore SIGINT and SIGTERM from now on (for the teardown)."""
    for s in SIGNALS:
        signal.signal(s, signal.SIG_IGN)


def install() -> None:
    """From now on SIGINT and SIGTERM raise :class:`Interrupted` (main thread), except
    a signal that is ignored already."""
    for s in SIGNALS:
        if signal.getsignal(s) is not signal.SIG_IGN:
            signal.signal(s, _on_signal)


@contextlib.contextmanager
def unwinding() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Interrupted` while the body runs, except a
    signal already ignored when it starts. Main thread only; elsewhere nothing changes.
    The handlers before it are restored after it, unless a signal came: then both
    stay ignored, for the teardown."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in SIGNALS}
    install()
    try:
        yield
    finally:
        if not _fired:
            for s, handler in old.items():
                signal.signal(s, handler)
