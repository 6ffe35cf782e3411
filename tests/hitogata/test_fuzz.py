"""The command line's promise on the quick subset of the fuzz suite (``benchmarks/fuzz/``):
bad input ends in one ``hitogata VERB: error:`` line and exit 2, never a traceback or a
warning; outputs are whole or absent, never replaced without --force; SIGINT and SIGTERM
exit 130 and 143 leaving nothing behind.

The cases run in-process (``hitogata.cli.main``), each in its own folder, under a time
limit and a memory cap; only the signal cases start a ``hitogata`` process. The full
suite is ``python -m benchmarks.fuzz``.
"""

from __future__ import annotations

import contextlib
import resource
import signal
import traceback
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest

from benchmarks.fuzz import (
    SCRATCH,
    Case,
    Fixtures,
    Step,
    build_fixtures,
    classify,
    prepare,
    quick_cases,
    run_case,
    snapshot,
)
from hitogata.cli import main

VERBS = ("(cli)", "body", "camera", "demo", "estimate", "evaluate", "export", "ica edit",
         "ica fit", "ica isolate", "ica plot", "import", "info", "interpolate", "keyframes",
         "landmarks", "plot", "render", "synth", "torques", "view")  # fmt: skip
STEP_LIMIT_S = 20.0
MEMORY_HEADROOM = 3 << 30
HIDDEN_WARNINGS = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Case]]:
    """The quick cases by verb, over fixtures built once."""
    fx: Fixtures = build_fixtures(tmp_path_factory.mktemp("fuzz-fixtures"))
    by_verb: dict[str, list[Case]] = {v: [] for v in VERBS}
    for case in quick_cases(fx):
        by_verb[case.verb].append(case)
    return by_verb


class _StepTimeout(BaseException):
    """Raised in the main thread when a step runs past its limit."""


@contextlib.contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    def expire(signum: int, frame: object) -> None:
        raise _StepTimeout

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _address_space() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmSize:"):
            return int(line.split()[1]) * 1024
    return 0


@contextlib.contextmanager
def _memory_cap(headroom: int) -> Iterator[None]:
    """Cap the address space at today's plus ``headroom``: a runaway allocation fails
    with MemoryError instead of taking the machine."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    used = _address_space()
    cap = used + headroom if used else resource.RLIM_INFINITY
    if hard != resource.RLIM_INFINITY and cap != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def run_in_process(argv: Sequence[str], capfd: pytest.CaptureFixture) -> tuple[int | None, str]:
    """``hitogata ARGV`` through ``main``: (exit code, None past the limit; stderr with
    any escaping exception as a traceback and any warning as ``Category: message``)."""
    problem = ""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for category in HIDDEN_WARNINGS:  # hidden by default on a terminal too
            warnings.filterwarnings("ignore", category=category)
        rc: int | None
        try:
            with _memory_cap(MEMORY_HEADROOM), _time_limit(STEP_LIMIT_S):
                rc = main(list(argv))
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
        except _StepTimeout:
            rc = None
        except Exception:
            rc, problem = 1, traceback.format_exc()
    err = capfd.readouterr().err + problem
    err += "".join(f"{w.category.__name__}: {w.message}\n" for w in caught)
    return rc, err


def run_case_in_process(case: Case, root: Path, capfd: pytest.CaptureFixture,
                        monkeypatch: pytest.MonkeyPatch) -> list[str]:  # fmt: skip
    """Run a case's steps in ``root`` and describe every broken promise (empty: clean)."""
    scratch = root / "work"
    scratch.mkdir(parents=True)
    monkeypatch.setenv("XDG_CACHE_HOME", str(root / "cache"))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    prepare(case, scratch)
    failures = []
    for n, step in enumerate(case.steps, 1):
        argv = [a.replace(SCRATCH, str(scratch)) for a in step.argv]
        before = snapshot(scratch)
        with contextlib.chdir(scratch):
            rc, err = run_in_process(argv, capfd)
        classes, detail = classify(step, case.verb, rc, err, before, snapshot(scratch))
        if classes:
            tail = err.strip().splitlines()[-3:] if err.strip() else ["(no stderr)"]
            failures.append(f"{case.case_id} (step {n}, exit {rc}): {', '.join(classes)} "
                            f"[{detail}] hitogata {' '.join(step.argv)!r} -> {' | '.join(tail)}")  # fmt: skip
    return failures


@pytest.mark.parametrize("verb", VERBS)
def test_quick_cases_keep_the_promise(verb: str, cases: dict[str, list[Case]], tmp_path: Path,
                                      capfd: pytest.CaptureFixture,
                                      monkeypatch: pytest.MonkeyPatch) -> None:  # fmt: skip
    in_process = [c for c in cases[verb] if c.signal is None]
    assert in_process, f"no quick case for {verb}"
    failures = []
    for i, case in enumerate(in_process):
        failures += run_case_in_process(case, tmp_path / f"case{i}", capfd, monkeypatch)
    assert not failures, f"{len(failures)} of {len(in_process)} cases broke the promise:\n" + "\n".join(failures)


def _signal_case(cases: dict[str, list[Case]], verb: str, prefix: str) -> Case:
    return next(c for c in cases[verb] if c.signal is not None and c.name.startswith(prefix))


@pytest.mark.parametrize(("verb", "prefix"), [("render", "SIGINT mp4"), ("render", "SIGTERM mp4"),
                                              ("synth", "SIGTERM folder")])  # fmt: skip
def test_a_signal_at_the_first_file_leaves_nothing(verb: str, prefix: str,
                                                   cases: dict[str, list[Case]],
                                                   tmp_path: Path) -> None:  # fmt: skip
    case = _signal_case(cases, verb, prefix)
    (result,) = run_case(case, tmp_path / "case")
    assert result.rc in (0, 128 + case.signal.signum), (result.rc, result.stderr)  # type: ignore[union-attr]
    assert not result.classes, f"{case.case_id}: {result.classes} [{result.detail}] {result.stderr[-800:]}"


def test_the_judge_tells_a_clean_refusal_from_a_broken_one() -> None:
    """The rules themselves, on made-up outcomes."""
    refuse = Step(("render", "x.npz", "--out", "{d}/r.mp4"))
    clean, _ = classify(refuse, "render", 2, "hitogata render: error: file not found: x.npz\n", {}, {})
    assert clean == []
    two_lines, _ = classify(refuse, "render", 2, "hitogata render: error: a\nmore\n", {}, {})
    assert two_lines == ["multi-line-stderr"]
    crash, _ = classify(refuse, "render", 1, "Traceback (most recent call last):\n  x\nValueError\n",
                        {}, {"r.mp4": "ab"})  # fmt: skip
    assert crash == ["traceback", "wrong-exit-code", "leftover-files"]
    kept, _ = classify(refuse, "render", 0, "", {"r.mp4": "old"}, {"r.mp4": "new"})
    assert kept == ["exit0-should-refuse", "overwrote-without-force"]
    ok = Step(("render", "x.npz"), "ok", ("r.mp4",))
    partial, detail = classify(ok, "render", 0, "RuntimeWarning: overflow\n", {}, {".r.mp4.abc.mp4": "x"})
    assert partial == ["python-warning", "leftover-files", "missing-output"], detail
    assert classify(ok, "render", None, "", {}, {})[0] == ["hang"]
