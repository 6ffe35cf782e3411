"""The ``hitogata`` console script: signal handling first, then the command line.

The handlers go in before :mod:`hitogata.cli` is imported (a second or so of MuJoCo,
OpenCV and SciPy), so that a Ctrl-C while starting is one line and exit 130 too.
"""

from __future__ import annotations

import sys

from hitogata import signals


def entry() -> None:
    """Run :func:`hitogata.cli.main` and exit with its code; no late signal turns the
    interpreter's teardown into a traceback (signals are ignored from the end on)."""
    signals.install()
    try:
        from hitogata.cli import main
    except (signals.Interrupted, KeyboardInterrupt) as exc:
        signals.ignore()
        print("hitogata: interrupted while starting", file=sys.stderr, flush=True)
        sys.exit(exc.exit_code if isinstance(exc, signals.Interrupted) else 130)
    code = main()
    signals.ignore()
    sys.stdout.flush()
    sys.exit(code)
