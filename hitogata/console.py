"""The ``hitogata`` console script: signal handling first, then the command line.

The handlers go in before :mod:`hitogata.cli` is imported (a second or so of MuJoCo,
OpenCV and SciPy), so that a Ctrl-C while starting is one line and exit 130 too.
"""

from __future__ import annotations

import sys

from hitogata import signals


def _starting(stop: signals.Interrupted) -> None:
    """Exit for a signal that came while the command line was loading."""
    signals.ignore()
    print("hitogata: interrupted while starting", file=sys.stderr, flush=True)
    sys.exit(stop.exit_code)


def entry() -> None:
    """Run :func:`hitogata.cli.main` and exit with its code; no late signal turns the
    interpreter's teardown into a traceback (signals are ignored from the end on)."""
    signals.install()
    try:
        from hitogata.cli import main
    except Exception as exc:  # a signal inside a compiled module's import
        stop = signals.Interrupted.behind(exc)
        if stop is None:
            raise
        _starting(stop)
    except (signals.Interrupted, KeyboardInterrupt) as exc:
        _starting(signals.Interrupted.of(exc))
    code = main()
    signals.ignore()
    sys.stdout.flush()
    sys.exit(code)
