"""The rules of the fuzz suite: what a case is and how its outcome is judged.

A :class:`Case` is one or more command lines (:class:`Step`) run in a scratch folder of
their own, with the input files it needs written there first. Every argument that names
the scratch folder is written ``{d}/...`` (:data:`SCRATCH`); the shared, read-only inputs
(:mod:`benchmarks.fuzz.fixtures`) are absolute paths. A step expects a refusal
(:data:`REFUSE`), a success (:data:`OK`, the controls: valid input must not be refused)
or either (:data:`ANY`, for random mutations that may leave a file valid).
:func:`classify` (and :func:`classify_signal` for a signalled step, from its
:class:`Run`) names what broke the promise, among :data:`CLASSES`; an empty list is a
clean case.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatch
from pathlib import Path

SCRATCH = "{d}"
"""Stands for the case's scratch folder in an argument."""

OK, REFUSE, ANY = "ok", "refuse", "any"

CLASSES = (
    "traceback",
    "exit0-should-refuse",
    "wrong-exit-code",
    "multi-line-stderr",
    "python-warning",
    "leftover-files",
    "overwrote-without-force",
    "hang",
    "signal-leftover",
    "signal-wrong-exit",
    "valid-refused",
    "missing-output",
)
"""Every way a case can break the promise, most serious first (the first one a case
shows is its primary class)."""

CLASS_HELP = {
    "traceback": "a Python traceback on stderr (or, in-process, an exception out of main)",
    "exit0-should-refuse": "bad input, yet exit code 0",
    "wrong-exit-code": "an exit code other than 0 or 2 (a crash, 1, a signal)",
    "multi-line-stderr": "a refusal whose stderr is not exactly one 'hitogata VERB: error:' line",
    "python-warning": "a Python warning (…Warning) on stderr",
    "leftover-files": "a new file or folder that is not a complete output (temp files, partial outputs)",
    "overwrote-without-force": "a file that existed before was changed or removed (no --force, or an input)",
    "hang": "still running at the case's timeout",
    "signal-leftover": "after SIGINT/SIGTERM: new files, a partial output set or a live child process",
    "signal-wrong-exit": "after SIGINT/SIGTERM: an exit code other than 130/143 (or 0 when done first)",
    "valid-refused": "valid input (a control), yet not exit code 0",
    "missing-output": "exit code 0, but a promised output is missing",
}


def d(name: str) -> str:
    """An argument naming ``name`` in the case's scratch folder."""
    return f"{SCRATCH}/{name}"


@dataclass(frozen=True)
class Step:
    """One command line of a case.

    Attributes:
        argv: the arguments after ``hitogata`` (``{d}`` is the scratch folder).
        expect: :data:`REFUSE`, :data:`OK` or :data:`ANY`.
        outputs: the complete outputs of a success, relative to the scratch folder; glob
            patterns are allowed, a folder ends with ``/``.
    """

    argv: tuple[str, ...]
    expect: str = REFUSE
    outputs: tuple[str, ...] = ()


@dataclass(frozen=True)
class SignalPlan:
    """When to signal a case's one step.

    Attributes:
        signum: ``signal.SIGINT`` (sent to the process group, as a terminal's Ctrl-C) or
            ``signal.SIGTERM`` (sent to the process, as ``kill PID``).
        delay_s: seconds after the start; None: as soon as a first new file or folder
            appears in the scratch folder (the command started writing).
        second_after_s: send the same signal again this many seconds after the first
            (a second Ctrl-C during teardown), or None.
    """

    signum: int
    delay_s: float | None
    second_after_s: float | None = None


@dataclass(frozen=True)
class Case:
    """A fuzz case: input files, command lines, and what to check.

    Attributes:
        verb: the table row (``"render"``, ``"ica fit"``).
        name: a short, unique description.
        steps: the command lines, run in order in one scratch folder.
        files: (path relative to the scratch folder, content) written before the first step.
        dirs: folders made in the scratch folder before the files.
        signal: for a signal case (one step): when to signal it.
        quick: part of the quick subset (``make test``, ``--quick``).
        timeout_s: per step.
        display: run with an X display when the suite has one (``hitogata view``).
        fresh: always run in a fresh interpreter, never forked from a :class:`Zygote`
            (signal cases: their timing includes the start; controls: import-time output).
    """

    verb: str
    name: str
    steps: tuple[Step, ...]
    files: tuple[tuple[str, bytes], ...] = ()
    dirs: tuple[str, ...] = ()
    signal: SignalPlan | None = None
    quick: bool = False
    timeout_s: float = 60.0
    display: bool = False
    fresh: bool = False

    @property
    def case_id(self) -> str:
        """``verb: name``, unique in :func:`all_cases`."""
        return f"{self.verb}: {self.name}"


@dataclass
class StepResult:
    """What one step did and the promise classes it broke."""

    argv: tuple[str, ...]
    rc: int | None
    stderr: str
    classes: list[str] = field(default_factory=list)
    detail: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class Run:
    """How one command ended.

    Attributes:
        rc: exit code (128 + N for a death by signal N), None when it timed out.
        stderr: what it wrote to stderr.
        child_alive: a process of its group outlived it (by a second).
        after_signal_s: seconds from the first signal to its exit (None: not signalled
            while it ran).
    """

    rc: int | None
    stderr: str
    child_alive: bool = False
    after_signal_s: float | None = None


TEMP_NAME = re.compile(r"^\.|\.tmp|~$|\.part$")
WARNING = re.compile(r"\b[A-Z]\w*Warning\b")


def snapshot(root: Path) -> dict[str, str]:
    """Every file (its SHA-1) and folder (``"dir"``) under ``root``, keyed by its path
    relative to ``root`` (folders end with ``/``)."""
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        base = Path(dirpath)
        for name in dirnames:
            out[(base / name).relative_to(root).as_posix() + "/"] = "dir"
        for name in filenames:
            p = base / name
            rel = p.relative_to(root).as_posix()
            try:
                out[rel] = hashlib.sha1(p.read_bytes()).hexdigest()
            except OSError:
                out[rel] = "unreadable"
    return out


def _is_output(rel: str, outputs: Sequence[str]) -> bool:
    return any(fnmatch(rel, pattern) for pattern in outputs)


def error_line_problem(stderr: str, verb: str) -> str:
    """Why ``stderr`` is not one ``hitogata ...: error: ...`` line ("" when it is)."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    if len(lines) != 1:
        return f"{len(lines)} stderr lines"
    if not lines[0].startswith("hitogata") or ": error: " not in lines[0]:
        return f"not a 'hitogata {verb.split()[0]}: error:' line"
    return ""


def _common(stderr: str) -> list[str]:
    found = []
    if "Traceback (most recent call last)" in stderr:
        found.append("traceback")
    if WARNING.search(stderr):
        found.append("python-warning")
    return found


def _file_changes(before: dict[str, str], after: dict[str, str]) -> tuple[list[str], list[str]]:
    """(new entries, entries changed or removed)."""
    new = sorted(k for k in after if k not in before)
    changed = sorted(k for k, v in before.items() if after.get(k) != v)
    return new, changed


def classify(step: Step, verb: str, rc: int | None, stderr: str,
             before: dict[str, str], after: dict[str, str]) -> tuple[list[str], str]:  # fmt: skip
    """The promise classes a finished (or timed-out, ``rc`` None) step broke, and a
    one-line detail."""
    if rc is None:
        return ["hang"], "timed out"
    found = _common(stderr)
    new, changed = _file_changes(before, after)
    notes = []
    expect = step.expect
    if expect == ANY:
        expect = OK if rc == 0 else REFUSE
    if expect == REFUSE:
        if rc == 0:
            found.append("exit0-should-refuse")
        elif rc != 2:
            found.append("wrong-exit-code")
            notes.append(f"exit {rc}")
        else:
            problem = error_line_problem(stderr, verb)
            if problem:
                found.append("multi-line-stderr")
                notes.append(problem)
        if rc != 0 and new:
            found.append("leftover-files")
            notes.append("new: " + ", ".join(new[:4]))
        if changed:
            found.append("overwrote-without-force")
            notes.append("changed: " + ", ".join(changed[:4]))
    else:
        if rc != 0:
            found.append("valid-refused")
            notes.append(f"exit {rc}")
        else:
            stray = [k for k in new if not _is_output(k, step.outputs)]
            if stray:
                found.append("leftover-files")
                notes.append("new: " + ", ".join(stray[:4]))
            missing = _missing_outputs(step.outputs, after)
            if missing:
                found.append("missing-output")
                notes.append("missing: " + ", ".join(missing))
            touched = [k for k in changed if not _is_output(k, step.outputs)]
            if touched:
                found.append("overwrote-without-force")
                notes.append("changed: " + ", ".join(touched[:4]))
    return _ordered(found), "; ".join(notes)


def _missing_outputs(outputs: Sequence[str], after: dict[str, str]) -> list[str]:
    return [p for p in outputs if not any(fnmatch(k, p) for k in after)]


def _ordered(found: Iterable[str]) -> list[str]:
    seen = set(found)
    return [c for c in CLASSES if c in seen]


FINISHED_FIRST_S = 2.0
"""An exit 0 this soon after the signal counts as a run that finished first; later, the
signal was ignored."""


def classify_signal(step: Step, plan: SignalPlan, run: Run, before: dict[str, str],
                    after: dict[str, str]) -> tuple[list[str], str]:  # fmt: skip
    """The promise classes a signalled step broke: exit 128 + signal (or 0 with every
    output complete when it finished first), at most one stderr line, nothing new left
    behind, no child process outliving it."""
    rc, stderr = run.rc, run.stderr
    if rc is None:
        return ["hang"], "still running after the signal"
    found = _common(stderr)
    notes = []
    if run.after_signal_s is not None:
        notes.append(f"exit {run.after_signal_s:.1f} s after the signal")
    new, changed = _file_changes(before, after)
    if rc not in (0, 128 + plan.signum):
        found.append("signal-wrong-exit")
        notes.append(f"exit {rc}")
    elif rc == 0 and (run.after_signal_s or 0.0) > FINISHED_FIRST_S:
        found.append("signal-wrong-exit")
        notes.append("the signal was ignored: exit 0")
    lines = [line for line in stderr.splitlines() if line.strip()]
    if rc != 0 and len(lines) > 1:
        found.append("multi-line-stderr")
        notes.append(f"{len(lines)} stderr lines")
    if rc == 0:
        stray = [k for k in new if not _is_output(k, step.outputs)]
        missing = _missing_outputs(step.outputs, after)
        if stray or missing:
            found.append("signal-leftover")
            notes.append("finished; new: " + ", ".join(stray[:4]) + " missing: " + ", ".join(missing))
    elif new:
        found.append("signal-leftover")
        notes.append("new: " + ", ".join(new[:4]))
    if run.child_alive:
        found.append("signal-leftover")
        notes.append("a child process outlived the command")
    if changed:
        found.append("overwrote-without-force")
        notes.append("changed: " + ", ".join(changed[:4]))
    return _ordered(found), "; ".join(notes)
