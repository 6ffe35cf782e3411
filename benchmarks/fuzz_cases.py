"""The cases of the command-line fuzz suite, how one is run, and how its outcome is judged.

The command line's promise (``hitogata.cli``, docs/formats.md): any error a user can cause
ends with exactly one line ``hitogata VERB: error: ...`` on stderr and exit code 2, never a
traceback or a Python warning; outputs appear whole or not at all and no temporary file
stays behind; an existing output is kept unless ``--force``; SIGINT exits 130 and SIGTERM
143, leaving nothing behind.

A :class:`Case` is one or more command lines (:class:`Step`) run in a scratch folder of
their own, with the input files it needs written there first. Every argument that names
the scratch folder is written ``{d}/...`` (:data:`SCRATCH`); the shared, read-only inputs
(:class:`Fixtures`, built once by :func:`build_fixtures`) are absolute paths. A step
expects a refusal (:data:`REFUSE`), a success (:data:`OK`, the controls: valid input must
not be refused) or either (:data:`ANY`, for random mutations that may leave a file
valid). :func:`classify` names what broke the promise; an empty list is a clean case.

``benchmarks/fuzz.py`` runs every case of :func:`all_cases` as a subprocess
(:func:`run_case`); ``tests/hitogata/test_fuzz.py`` runs the ``quick`` ones in-process.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatch
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests" / "data"
MOTIONS = DATA / "motions"
CAM01_VIDEO = DATA / "video" / "pose2sim_cam01_540x960.mp4"
SPORTS_VIDEO = DATA / "video" / "sports2d_demo_884x498.mp4"
MEDIAPIPE_REF = DATA / "video" / "pose2sim_cam01_540x960_mediapipe.npz"
POSE2SIM_TOML = DATA / "calibration" / "pose2sim_Calib.toml"
SPORTS2D_TOML = DATA / "calibration" / "sports2d_Calib_demo.toml"
BUNDLED_BVH = ("deepmimic_walk.bvh", "deepmimic_run.bvh", "mixamo_walk.bvh", "mocapbank_sample.bvh")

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


# --- judging ---------------------------------------------------------------------------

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


# --- running as a subprocess -----------------------------------------------------------


def hitogata_command() -> list[str]:
    """The installed ``hitogata`` script beside this Python, else ``python -m hitogata``."""
    script = Path(sys.executable).with_name("hitogata")
    return [str(script)] if script.exists() else [sys.executable, "-m", "hitogata"]


MEMORY_LIMIT_KB = 6_000_000
"""Address-space limit of each command (``ulimit -v``): a runaway allocation becomes an
error rather than the machine's OOM killer."""


def command_env(cache: Path, display: str | None = None) -> dict[str, str]:
    """The environment of a command: headless EGL rendering, a landmark cache of the
    case's own, and the user's matplotlib and Mesa caches (so neither is rebuilt)."""
    env = dict(os.environ)
    home_cache = Path(env.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    env.setdefault("MPLCONFIGDIR", str(home_cache / "matplotlib"))
    env.setdefault("MESA_SHADER_CACHE_DIR", str(home_cache / "mesa_shader_cache"))
    env["XDG_CACHE_HOME"] = str(cache)
    env["MUJOCO_GL"] = env.get("MUJOCO_GL", "egl")
    env.pop("PYTHONWARNINGS", None)
    env.pop("WAYLAND_DISPLAY", None)
    if display:
        env["DISPLAY"] = display
    else:
        env.pop("DISPLAY", None)
    return env


def resolve(argv: Sequence[str], scratch: Path) -> list[str]:
    """The arguments with :data:`SCRATCH` replaced by the scratch folder."""
    return [a.replace(SCRATCH, str(scratch)) for a in argv]


def prepare(case: Case, scratch: Path) -> None:
    """Make the case's folders and input files in ``scratch``."""
    for rel in case.dirs:
        (scratch / rel).mkdir(parents=True, exist_ok=True)
    for rel, content in case.files:
        p = scratch / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(content)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def _kill_group(pgid: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pgid, signal.SIGKILL)


def _wait_for_new_entry(proc: subprocess.Popen, scratch: Path, before: dict[str, str],
                        limit_s: float) -> None:  # fmt: skip
    end = time.monotonic() + limit_s
    while time.monotonic() < end and proc.poll() is None:
        if any(k not in before for k in snapshot(scratch)):
            return
        time.sleep(0.01)


def _send(proc: subprocess.Popen, signum: int) -> None:
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if signum == signal.SIGINT:
            os.killpg(proc.pid, signum)
        else:
            proc.send_signal(signum)


def _deliver(proc: subprocess.Popen, plan: SignalPlan, scratch: Path,
             before: dict[str, str], timeout_s: float) -> float | None:  # fmt: skip
    """Signal ``proc`` as planned; the time (``time.monotonic``) of the first signal, or
    None when it had exited before."""
    if plan.delay_s is None:
        _wait_for_new_entry(proc, scratch, before, timeout_s)
    else:
        end = time.monotonic() + plan.delay_s
        while time.monotonic() < end and proc.poll() is None:
            time.sleep(0.01)
    sent = time.monotonic() if proc.poll() is None else None
    _send(proc, plan.signum)
    if plan.second_after_s is not None:
        time.sleep(plan.second_after_s)
        _send(proc, plan.signum)
    return sent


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


def run_command(argv: Sequence[str], scratch: Path, io_dir: Path, env: dict[str, str],
                timeout_s: float, plan: SignalPlan | None = None,
                before: dict[str, str] | None = None,
                zygote: Zygote | None = None) -> Run:  # fmt: skip
    """Run ``hitogata ARGV`` in ``scratch`` (signalled as ``plan`` says). The command runs
    in a session of its own under :data:`MEMORY_LIMIT_KB` (forked from ``zygote`` when
    given, else a fresh interpreter); whatever is left of its process group is killed."""
    err_path = io_dir / "stderr"
    after_signal = None
    if zygote is not None and plan is None:
        pid, rc = zygote.run(argv, scratch, env, io_dir / "stdout", err_path, timeout_s)
    else:
        pid, rc, after_signal = _run_fresh(argv, scratch, io_dir, env, timeout_s, plan, before)
    child_alive = False
    end = time.monotonic() + 1.0
    while _group_alive(pid):
        if time.monotonic() > end:
            child_alive = True
            break
        time.sleep(0.05)
    _kill_group(pid)
    if rc is not None and rc < 0:
        rc = 128 - rc  # death by a signal, as a shell reports it (SIGTERM: 143)
    stderr = err_path.read_bytes().decode("utf-8", errors="replace")
    return Run(rc, stderr, child_alive, after_signal)


def _terminal_signals() -> None:
    """In the child before exec: SIGINT and SIGTERM at their defaults, as a command typed
    at a terminal has them (a process started in the background of a script, like this
    suite's own, inherits SIGINT ignored, and hitogata keeps an ignored signal ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _run_fresh(argv: Sequence[str], scratch: Path, io_dir: Path, env: dict[str, str],
               timeout_s: float, plan: SignalPlan | None,
               before: dict[str, str] | None) -> tuple[int, int | None, float | None]:  # fmt: skip
    """(pid, exit code or None on timeout, seconds from the signal to the exit) of
    ``hitogata ARGV`` in a fresh interpreter."""
    sent = None
    shell = f'ulimit -v {MEMORY_LIMIT_KB} 2>/dev/null; exec "$@"'
    with open(io_dir / "stdout", "wb") as out, open(io_dir / "stderr", "wb") as err:
        proc = subprocess.Popen(["/bin/sh", "-c", shell, "sh", *hitogata_command(), *argv],
                                cwd=scratch, env=env, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=err, start_new_session=True,
                                preexec_fn=_terminal_signals)  # fmt: skip
        try:
            if plan is not None:
                sent = _deliver(proc, plan, scratch, before or {}, timeout_s)
            rc: int | None = proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _kill_group(proc.pid)
            proc.wait()
            rc = None
    return proc.pid, rc, None if sent is None else time.monotonic() - sent


ZYGOTE_IMPORTS = ("hitogata.cli", "bodymodel", "bodymodel.formats", "bodymodel.render",
                  "bodymodel.video", "bodymodel.camera", "scipy.optimize", "cv2", "imageio.v3")  # fmt: skip
"""What a :class:`Zygote` imports before it forks: the start-up cost every command pays."""


class Zygote:
    """A Python process with hitogata imported that forks one child per command: the
    child runs ``hitogata.cli.main`` as the ``hitogata`` script would (same exit codes,
    tracebacks and warnings on stderr), in a session of its own, with the case's folder,
    environment, file descriptors and memory limit. It saves the second and a half of
    imports each fresh interpreter spends (what an import itself prints is only seen by
    fresh runs)."""

    def __init__(self) -> None:
        code = "import benchmarks.fuzz_cases as f; f.zygote_serve()"
        self.proc = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, env=command_env(Path("/nonexistent")),
                                     start_new_session=True)  # fmt: skip
        self._pending = b""
        ready = self._line(120.0)
        if ready != "ready":
            raise RuntimeError(f"the fuzz zygote did not start: {ready!r}")

    def _line(self, timeout_s: float) -> str | None:
        """The zygote's next output line, or None when none comes within ``timeout_s``."""
        import select

        fd = self.proc.stdout.fileno()  # type: ignore[union-attr]
        end = time.monotonic() + timeout_s
        while b"\n" not in self._pending:
            left = end - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                return None
            chunk = os.read(fd, 4096)
            if not chunk:
                raise RuntimeError("the fuzz zygote died")
            self._pending += chunk
        line, self._pending = self._pending.split(b"\n", 1)
        return line.decode().strip()

    def run(self, argv: Sequence[str], cwd: Path, env: dict[str, str], stdout: Path,
            stderr: Path, timeout_s: float) -> tuple[int, int | None]:  # fmt: skip
        """(pid, exit code or None on timeout) of one command."""
        request = {"argv": list(argv), "cwd": str(cwd), "env": env, "stdout": str(stdout),
                   "stderr": str(stderr), "limit_kb": MEMORY_LIMIT_KB}  # fmt: skip
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(request).encode() + b"\n")
        self.proc.stdin.flush()
        pid = int(self._line(60.0) or "0")
        if not pid:
            raise RuntimeError("the fuzz zygote did not fork")
        done = self._line(timeout_s)
        if done is None:
            _kill_group(pid)
            self._line(60.0)
            return pid, None
        return pid, int(done)

    def close(self) -> None:
        """End the zygote."""
        if self.proc.poll() is None:
            self.proc.stdin.close()  # type: ignore[union-attr]
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def zygote_serve() -> None:
    """The zygote's loop (run by :class:`Zygote`): import, then per request line fork a
    child, print its pid, wait for it and print its exit code (negative: its signal)."""
    import importlib

    for name in ZYGOTE_IMPORTS:
        importlib.import_module(name)
    print("ready", flush=True)
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            _zygote_child(request)
        print(pid, flush=True)
        _, status = os.waitpid(pid, 0)
        print(os.waitstatus_to_exitcode(status), flush=True)


def _zygote_child(request: dict) -> None:
    """In a forked child: become the ``hitogata`` command of ``request``; never returns."""
    import atexit
    import resource
    import traceback

    code = 1
    try:
        os.setsid()
        limit = request["limit_kb"] * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        fd_in = os.open(os.devnull, os.O_RDONLY)
        fd_out = os.open(request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        fd_err = os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        for fd, target in ((fd_in, 0), (fd_out, 1), (fd_err, 2)):
            os.dup2(fd, target)
            os.close(fd)
        sys.stdin = open(0, closefd=False)
        sys.stdout = open(1, "w", closefd=False)
        sys.stderr = open(2, "w", closefd=False)
        sys.argv = ["hitogata", *request["argv"]]
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        from hitogata.cli import main

        try:
            code = main(request["argv"])
        except SystemExit as exc:
            if exc.code is None or isinstance(exc.code, int):
                code = exc.code or 0
            else:
                print(exc.code, file=sys.stderr)
                code = 1
        code = int(code or 0) & 0xFF
    except BaseException:
        traceback.print_exc()
        code = 1
    try:
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


def run_case(case: Case, workdir: Path, display: str | None = None,
             zygote: Zygote | None = None) -> list[StepResult]:  # fmt: skip
    """Run a case as subprocesses in ``workdir`` (its own empty folder) and judge every
    step. A signal case judges its one step by :func:`classify_signal`. Forked from
    ``zygote`` when given, unless the case is ``fresh``."""
    if case.fresh:
        zygote = None
    scratch, cache, io_dir = workdir / "work", workdir / "cache", workdir / "io"
    for p in (scratch, cache, io_dir):
        p.mkdir(parents=True)
    prepare(case, scratch)
    env = command_env(cache, display if case.display else None)
    results = []
    for step in case.steps:
        before = snapshot(scratch)
        argv = resolve(step.argv, scratch)
        start = time.perf_counter()
        run = run_command(argv, scratch, io_dir, env, case.timeout_s, case.signal, before, zygote)
        after = snapshot(scratch)
        if case.signal is not None:
            classes, detail = classify_signal(step, case.signal, run, before, after)
        else:
            classes, detail = classify(step, case.verb, run.rc, run.stderr, before, after)
            if run.child_alive:
                classes = _ordered([*classes, "leftover-files"])
                detail += "; a child process outlived the command"
        classes, detail = _check_cache(cache, classes, detail)
        seconds = time.perf_counter() - start
        results.append(StepResult(tuple(step.argv), run.rc, run.stderr, classes, detail, seconds))
    return results


def _check_cache(cache: Path, classes: list[str], detail: str) -> tuple[list[str], str]:
    """Temporary files left in the landmark cache count as leftovers too."""
    root = cache / "hitogata"
    stray = [k for k in snapshot(root) if TEMP_NAME.search(Path(k.rstrip("/")).name)] if root.is_dir() else []  # fmt: skip
    if stray:
        return _ordered([*classes, "leftover-files"]), f"{detail}; cache: {', '.join(stray[:3])}"
    return classes, detail


def wipe(path: Path) -> None:
    """Remove a case's folder, whatever it holds."""
    shutil.rmtree(path, ignore_errors=True)


# --- fixtures: the valid inputs every case starts from ----------------------------------

YAML_CALIBRATION = """%YAML:1.0
---
image_width: 1920
image_height: 1080
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1500., 0., 959.5, 0., 1500., 539.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.05, -0.12, 0., 0., 0.03 ]
rvec: [ 1.2, -1.2, 1.2 ]
tvec: [ 0.1, 1.2, 4.0 ]
"""

STORYBOARD = {
    "format": "hitogata-poses",
    "fps": 30,
    "poses": [
        {"frame": 0, "root_position_m": [0.0, 0.0, 0.93], "root_orientation_deg": [0, 0, 0],
         "joints_deg": {"hip_l_y": -25.0, "knee_l_y": 40.0}},
        {"frame": 10, "joints_deg": {"hip_l_y": 10.0, "knee_r_y": 30.0}},
        {"frame": 20, "root_position_m": [0.9, 0.0, 0.93], "joints_deg": {"hip_l_y": -5.0},
         "weight": 0.5, "comment": "fixed by hand"},
    ],
}  # fmt: skip


@dataclass(frozen=True)
class Fixtures:
    """The shared, valid inputs (absolute paths under ``root``)."""

    root: Path

    def __getattr__(self, name: str) -> Path:
        if name in FIXTURE_FILES:
            return self.root / FIXTURE_FILES[name]
        raise AttributeError(name)

    def read(self, name: str) -> bytes:
        """The bytes of fixture ``name``."""
        return getattr(self, name).read_bytes()


FIXTURE_FILES = {
    "walk": "walk.npz",  # deepmimic walk, 39 frames at 30 fps
    "short": "short.npz",  # deepmimic run at 10 fps: 9 frames
    "long": "long.npz",  # mocapbank sample, 455 frames at 30 fps (signal cases)
    "still": "still.npz",  # standing still, 40 frames
    "two": "two.npz",  # 2 frames
    "tall": "tall.npz",  # the walk on a 1.95 m body
    "walk_csv": "walk.csv",
    "walk_json": "walk.json",
    "walk_bvh": "walk.bvh",  # our own BVH export
    "ica": "ica.npz",
    "story": "story.json",
    "syn_dir": "syn",
    "syn_video": "syn/video.mp4",  # synth of short.npz, 64x48, keyframes every 4
    "syn_camera": "syn/camera.json",
    "keys": "syn/keyframes.json",
    "truth": "syn/truth.npz",
    "est": "est.npz",  # spline estimate of syn
    "cam": "cam.json",  # pose2sim cam01 at 540x960
    "landmarks": "landmarks.npz",  # cam01 landmarks, from the MediaPipe reference
    "clip": "clip.mp4",  # the first 6 frames of cam01
    "amc": "play.amc",  # the first 40 frames of the CMU playground clip
    "asf": "play.asf",
    "yaml": "calib.yml",
    "name_map": "plain_map.json",
    "png": "image.png",
    "curve": "curve.txt",  # 39 numbers, one per frame of the walk
}


def _cli(argv: Sequence[str]) -> None:
    from hitogata.cli import main

    with contextlib.redirect_stdout(io.StringIO()):
        code = main(list(argv))
    if code != 0:
        raise RuntimeError(f"fixture step failed ({code}): hitogata {' '.join(argv)}")


def _motion_fixtures(fx: Fixtures) -> None:
    from bodymodel import Motion, get_body
    from bodymodel.anthropometry import BodyParams
    from bodymodel.formats.motion_files import load_motion, save_motion

    _cli(["import", str(MOTIONS / "deepmimic_walk.bvh"), "--out", str(fx.walk)])
    _cli(["import", str(MOTIONS / "deepmimic_run.bvh"), "--fps", "10", "--out", str(fx.short)])
    _cli(["import", str(MOTIONS / "mocapbank_sample.bvh"), "--out", str(fx.long)])
    for name in ("walk_csv", "walk_json", "walk_bvh"):
        _cli(["export", str(fx.walk), "--out", str(getattr(fx, name))])
    q = np.tile(get_body().standing_qpos(), (40, 1))
    save_motion(fx.still, Motion(q, 30.0))
    walk = load_motion(fx.walk)
    save_motion(fx.two, Motion(walk.qpos[:2], walk.fps))
    save_motion(fx.tall, Motion(walk.qpos, walk.fps, BodyParams(1.95, 80.0, "male")))
    fx.curve.write_text("\n".join(f"{np.sin(k / 5):.6f}" for k in range(walk.n_frames)) + "\n")


def _acclaim_fixtures(fx: Fixtures) -> None:
    shutil.copyfile(MOTIONS / "cmu_playground.asf", fx.asf)
    text = (MOTIONS / "cmu_playground.amc").read_text()
    frames = re.split(r"(?m)^(?=\d+\s*$)", text)
    fx.amc.write_text("".join(frames[:41]))  # the header, then 40 frames


def _landmark_fixtures(fx: Fixtures) -> None:
    from bodymodel.video import VideoReader, write_video
    from estimation.realvideo.landmarks import (
        Landmarks,
        VideoSignature,
        mask_size,
        save_landmarks,
    )

    ref = np.load(MEDIAPIPE_REF)
    n = len(ref["detected"])
    w, h = (int(v) for v in ref["image_size"])
    mw, mh = mask_size((w, h))
    lm = Landmarks(landmarks=ref["landmarks"], z=ref["z"], confidence=ref["visibility"],
                   presence=np.where(ref["detected"][:, None], 1.0, np.nan) * np.ones((n, 33)),
                   world=ref["world"], detected=ref["detected"].astype(bool),
                   mask=np.zeros((n, mh, mw), np.uint8), fps=30.0, image_size=(w, h),
                   video=VideoSignature.of(CAM01_VIDEO), model="mediapipe-reference",
                   model_sha256="0" * 64, person="largest")  # fmt: skip
    save_landmarks(fx.landmarks, lm)
    with VideoReader(CAM01_VIDEO, rgb=True) as reader:
        frames = [np.array(reader.frame(i)) for i in range(6)]
    write_video(fx.clip, frames, 30.0)


def _small_fixtures(fx: Fixtures) -> None:
    import imageio.v3 as iio

    fx.png.write_bytes(iio.imwrite("<bytes>", np.full((8, 8, 3), 200, np.uint8), extension=".png"))
    fx.story.write_text(json.dumps(STORYBOARD, indent=1) + "\n")
    fx.yaml.write_text(YAML_CALIBRATION)
    maps = json.loads((REPO / "bodymodel" / "formats" / "name_maps.json").read_text())["maps"]
    plain = next(m for m in maps if m["name"] == "plain")
    fx.name_map.write_text(json.dumps({**plain, "name": "my_plain"}, indent=1) + "\n")


def build_fixtures(root: Path) -> Fixtures:
    """Make every fixture under ``root`` (an empty folder), in-process; a few seconds."""
    fx = Fixtures(root)
    _motion_fixtures(fx)
    _acclaim_fixtures(fx)
    _small_fixtures(fx)
    _landmark_fixtures(fx)
    _cli(["ica", "fit", str(fx.walk), "--out", str(fx.ica)])
    _cli(["synth", str(fx.short), "--out", str(fx.syn_dir), "--width", "64", "--height", "48",
          "--every", "4"])  # fmt: skip
    _cli(["estimate", str(fx.syn_video), "--keyframes", str(fx.keys), "--camera",
          str(fx.syn_camera), "--out", str(fx.est), "--method", "spline", "--quiet"])  # fmt: skip
    _cli(["camera", "--from", str(POSE2SIM_TOML), "--name", "cam01", "--scale", "0.5",
          "--out", str(fx.cam)])  # fmt: skip
    for p in root.rglob("*"):
        if p.is_file():
            p.chmod(0o444)
    return fx


# --- random mutations, seeded -----------------------------------------------------------

WEIRD_TEXT_NUMBERS = ("nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-0",
                      "-1", "1e309", "9" * 40, "0.0.0", "1e", "x", "", "1,5", "0x1F")  # fmt: skip
WEIRD_JSON_VALUES: tuple[object, ...] = (
    float("nan"), float("inf"), float("-inf"), 1e300, -1e300, 1e-300, 0, -1, 0.5, 10**30,
    -(10**30), "x", "", "NaN", None, True, [], {}, [1, 2], {"a": 1}, [[[[[[[[]]]]]]]],
)  # fmt: skip
NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    """One random byte-level damage: flipped bits, a span deleted, duplicated, zeroed or
    replaced by random bytes, or a truncation."""
    b = bytearray(data)
    n = max(len(b), 1)
    op = rng.choice(("flip", "delete", "duplicate", "insert", "zero", "truncate"))
    i = rng.randrange(n)
    span = rng.randint(1, max(1, min(64, n // 4)))
    if op == "flip":
        for _ in range(rng.randint(1, 8)):
            k = rng.randrange(n)
            if k < len(b):
                b[k] ^= 1 << rng.randrange(8)
    elif op == "delete":
        del b[i : i + span]
    elif op == "duplicate":
        b[i:i] = b[i : i + span]
    elif op == "insert":
        b[i:i] = bytes(rng.randrange(256) for _ in range(span))
    elif op == "zero":
        b[i : i + span] = bytes(len(b[i : i + span]))
    else:
        del b[rng.randrange(n) :]
    return bytes(b)


def mutate_text(data: bytes, rng: random.Random) -> bytes:
    """One random damage to a text format: numbers replaced by odd ones (NaN, 1e300,
    "", ...), a line deleted, duplicated or moved, a word dropped, or byte damage."""
    op = rng.choice(("numbers", "numbers", "numbers", "line", "word", "bytes"))
    if op == "numbers":
        matches = list(NUMBER.finditer(data))
        if matches:
            out = bytearray(data)
            for m in sorted(rng.sample(matches, min(len(matches), rng.randint(1, 3))),
                            key=lambda m: -m.start()):  # fmt: skip
                out[m.start() : m.end()] = rng.choice(WEIRD_TEXT_NUMBERS).encode()
            return bytes(out)
    if op == "line":
        lines = data.split(b"\n")
        i = rng.randrange(len(lines))
        how = rng.choice(("delete", "duplicate", "move"))
        if how == "delete":
            del lines[i]
        elif how == "duplicate":
            lines.insert(i, lines[i])
        else:
            lines.insert(rng.randrange(len(lines)), lines.pop(i))
        return b"\n".join(lines)
    if op == "word":
        words = list(re.finditer(rb"[A-Za-z_]+", data))
        if words:
            m = rng.choice(words)
            return data[: m.start()] + data[m.end() :]
    return mutate_bytes(data, rng)


def _json_paths(doc: object, prefix: tuple = ()) -> list[tuple]:
    paths = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            paths += _json_paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            paths += _json_paths(v, (*prefix, i))
    return paths


def _parent(doc: object, path: tuple) -> object:
    for key in path[:-1]:
        doc = doc[key]  # type: ignore[index]
    return doc


def mutate_json(data: bytes, rng: random.Random) -> bytes:
    """One random damage to a JSON document: a value replaced by an odd one (NaN, 1e300,
    10**30, a string, null, a container), a key or element removed or added, two list
    elements swapped; a quarter of them byte-level instead."""
    if rng.random() < 0.25:
        return mutate_text(data, rng)
    doc = json.loads(data)
    paths = [p for p in _json_paths(doc) if p]
    if not paths:
        return mutate_text(data, rng)
    path = rng.choice(paths)
    parent = _parent(doc, path)
    op = rng.choice(("replace", "replace", "replace", "remove", "add", "swap"))
    if op == "replace":
        parent[path[-1]] = rng.choice(WEIRD_JSON_VALUES)  # type: ignore[index]
    elif op == "remove":
        del parent[path[-1]]  # type: ignore[attr-defined]
    elif op == "add" and isinstance(parent, dict):
        parent[rng.choice(("extra", "frame", "fps", "height_m", "weight"))] = rng.choice(WEIRD_JSON_VALUES)
    elif op == "swap" and isinstance(parent, list) and len(parent) > 1:
        i, j = rng.sample(range(len(parent)), 2)
        parent[i], parent[j] = parent[j], parent[i]
    else:
        parent[path[-1]] = rng.choice(WEIRD_JSON_VALUES)  # type: ignore[index]
    return json.dumps(doc).encode()


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def _odd_array(a: np.ndarray, rng: random.Random) -> np.ndarray:
    """``a`` with one odd change: a non-finite or huge element, strings, another shape,
    no rows, or another dtype."""
    op = rng.choice(("value", "value", "value", "strings", "shape", "empty", "dtype"))
    if op == "value" and a.dtype.kind in "biuf" and a.size:
        out = a.astype(np.float64).copy()
        out.flat[rng.randrange(out.size)] = rng.choice((np.nan, np.inf, -np.inf, 1e300, -1e300, 0.0, -1.0))
        return out
    if op == "strings" or a.dtype.kind not in "biufb":
        return np.full(max(a.size, 1), rng.choice(("x", "nan", "", "hitogata-ica")))
    if op == "shape":
        return a.reshape(-1)[: max(a.size - 1, 0)] if a.ndim <= 1 else np.swapaxes(a, 0, -1)
    if op == "empty":
        return a[:0] if a.ndim else np.array([], dtype=a.dtype)
    return a.astype(rng.choice((np.int8, np.complex128, np.bool_, np.float16)))


def mutate_npz(data: bytes, rng: random.Random) -> bytes:
    """One random damage to an ``.npz``: an array changed (:func:`_odd_array`), dropped,
    a scalar made an array, an unknown key added; a third of them byte-level instead."""
    if rng.random() < 1 / 3:
        return mutate_bytes(data, rng)
    with np.load(io.BytesIO(data)) as z:
        arrays = {k: z[k] for k in z.files}
    key = rng.choice(sorted(arrays))
    op = rng.choice(("array", "array", "array", "drop", "scalar", "extra"))
    if op == "array":
        arrays[key] = _odd_array(arrays[key], rng)
    elif op == "drop":
        del arrays[key]
    elif op == "scalar":
        arrays[key] = np.atleast_1d(arrays[key]).repeat(2)
    else:
        arrays["extra"] = np.array([np.nan])
    return _npz_bytes(arrays)


MUTATORS = {"text": mutate_text, "json": mutate_json, "npz": mutate_npz, "bytes": mutate_bytes}


def mutations(kind: str, data: bytes, style: str, n: int) -> Iterator[tuple[int, bytes]]:
    """``n`` seeded mutations of ``data`` (seed ``kind:i``), each different from ``data``."""
    mutate = MUTATORS[style]
    for i in range(n):
        rng = random.Random(f"{kind}:{i}")
        out = data
        for _ in range(8):
            out = mutate(data, rng)
            if out != data:
                break
        yield i, out


# --- command templates ------------------------------------------------------------------

MARKER = re.compile(r"<(\w+)>")


@dataclass(frozen=True)
class Template:
    """A verb's valid command line with named input slots (``<motion>``).

    A slot whose value is None is left out, with the option before it.
    """

    verb: str
    tokens: tuple[str, ...]
    slots: dict[str, str | None]
    outputs: tuple[str, ...] = ()

    def argv(self, extra: Sequence[str] = (), **slots: str | None) -> tuple[str, ...]:
        """The command line with ``slots`` replacing the defaults, then ``extra``."""
        values = {**self.slots, **slots}
        out: list[str] = []
        for tok in self.tokens:
            m = MARKER.search(tok)
            if m:
                value = values[m.group(1)]
                if value is None:
                    if out and out[-1].startswith("--"):
                        out.pop()
                    continue
                tok = tok.replace(m.group(0), value)
            out.append(tok)
        return (*out, *extra)


SYNTH_OUTPUTS = ("s/", "s/video.mp4", "s/camera.json", "s/keyframes.json", "s/truth.npz")


def templates(fx: Fixtures) -> dict[str, Template]:
    """Every verb's valid, cheap command line (tiny images, few frames, spline estimates)."""
    t = [
        Template("body", ("body", "--out", d("body.xml")), {}, ("body.xml",)),
        Template("camera", ("camera", "--from", "<calib>", "--name", "<name>", "--video",
                            "<video>", "--out", d("cam.json")),
                 {"calib": str(POSE2SIM_TOML), "name": "cam01", "video": None}, ("cam.json",)),
        Template("demo", ("demo", "--out", d("demo")), {}, ("demo/", "demo/*")),
        Template("estimate", ("estimate", "<video>", "--keyframes", "<keyframes>", "--camera",
                              "<camera>", "--landmarks", "<landmarks>", "--out", d("est.npz"),
                              "--report", "<report>", "--method", "spline", "--quiet"),
                 {"video": str(fx.syn_video), "keyframes": str(fx.keys),
                  "camera": str(fx.syn_camera), "landmarks": None, "report": None}, ("est.npz",)),
        Template("evaluate", ("evaluate", "<estimate>", "<truth>", "--json"),
                 {"estimate": str(fx.est), "truth": str(fx.truth)}),
        Template("export", ("export", "<motion>", "--out", d("out.csv")),
                 {"motion": str(fx.walk)}, ("out.csv",)),
        Template("ica fit", ("ica", "fit", "<motion>", "--out", d("ica.npz")),
                 {"motion": str(fx.walk)}, ("ica.npz",)),
        Template("ica plot", ("ica", "plot", "<ica>", "<motion>", "--out", d("fig.png")),
                 {"ica": str(fx.ica), "motion": str(fx.walk)}, ("fig.png",)),
        Template("ica edit", ("ica", "edit", "<motion>", "--ica", "<ica>", "--gain", "1=1.5",
                              "--replace", "<replace>", "--out", d("edit.npz")),
                 {"motion": str(fx.walk), "ica": str(fx.ica), "replace": None}, ("edit.npz",)),
        Template("ica isolate", ("ica", "isolate", "<motion>", "--ica", "<ica>", "--component",
                                 "1", "--out", d("c1.npz")),
                 {"motion": str(fx.walk), "ica": str(fx.ica)}, ("c1.npz",)),
        Template("import", ("import", "<input>", "--asf", "<asf>", "--map", "<map>", "--out",
                            d("m.npz")),
                 {"input": str(MOTIONS / "deepmimic_walk.bvh"), "asf": None, "map": None},
                 ("m.npz",)),
        Template("info", ("info", "<motion>"), {"motion": str(fx.walk)}),
        Template("interpolate", ("interpolate", "<story>", "--ica", "<ica>", "--mode", "<mode>",
                                 "--out", d("interp.npz")),
                 {"story": str(fx.story), "ica": None, "mode": "joint"}, ("interp.npz",)),
        Template("keyframes", ("keyframes", "<video>", "--landmarks", "<landmarks>", "--camera",
                               "<camera>", "--frames", "0,29", "--out", d("keys.json")),
                 {"video": str(CAM01_VIDEO), "landmarks": str(fx.landmarks), "camera": str(fx.cam)},
                 ("keys.json",)),
        Template("landmarks", ("landmarks", "<video>", "--out", d("lm.npz")),
                 {"video": str(fx.clip)}, ("lm.npz",)),
        Template("plot", ("plot", "<motion>", "--out", d("plot.png")),
                 {"motion": str(fx.short)}, ("plot.png",)),
        Template("render", ("render", "<motion>", "--camera", "<camera>", "--overlay", "<overlay>",
                            "--out", d("r.mp4"), "--width", "<width>", "--height", "<height>",
                            "--fast"),
                 {"motion": str(fx.short), "camera": None, "overlay": None, "width": "64",
                  "height": "48"}, ("r.mp4",)),
        Template("synth", ("synth", "<motion>", "--camera", "<camera>", "--out", d("s"),
                           "--width", "64", "--height", "48", "--every", "4"),
                 {"motion": str(fx.short), "camera": None}, SYNTH_OUTPUTS),
        Template("torques", ("torques", "<motion>", "--out", d("tau.csv")),
                 {"motion": str(fx.short)}, ("tau.csv",)),
        Template("view", ("view", "<motion>", "--camera", "<camera>", "--exit-after", "0.5"),
                 {"motion": str(fx.short), "camera": None}),
    ]  # fmt: skip
    return {tpl.verb: tpl for tpl in t}


# --- the input kinds, their valid bytes, and the generic damage every slot gets ---------


@dataclass(frozen=True)
class Kind:
    """An input file kind: extension, a valid example, another kind's file of the same
    extension (or text of another format), and its mutation style."""

    ext: str
    valid: bytes
    other: bytes
    style: str


def kinds(fx: Fixtures) -> dict[str, Kind]:
    """Every input kind the verbs read."""
    bvh = (MOTIONS / "deepmimic_walk.bvh").read_bytes()
    return {
        "motion": Kind(".npz", fx.read("walk"), fx.read("ica"), "npz"),
        "motion_csv": Kind(".csv", fx.read("walk_csv"), fx.read("curve"), "text"),
        "motion_json": Kind(".json", fx.read("walk_json"), fx.read("story"), "json"),
        "bvh": Kind(".bvh", bvh, fx.read("walk_json"), "text"),
        "amc": Kind(".amc", fx.read("amc"), bvh, "text"),
        "asf": Kind(".asf", fx.read("asf"), fx.read("amc"), "text"),
        "poses": Kind(".json", fx.read("keys"), fx.read("syn_camera"), "json"),
        "story": Kind(".json", fx.read("story"), fx.read("syn_camera"), "json"),
        "camera": Kind(".json", fx.read("syn_camera"), fx.read("story"), "json"),
        "toml": Kind(".toml", POSE2SIM_TOML.read_bytes(), fx.read("yaml"), "text"),
        "yaml": Kind(".yml", fx.read("yaml"), POSE2SIM_TOML.read_bytes(), "text"),
        "ica": Kind(".npz", fx.read("ica"), fx.read("walk"), "npz"),
        "landmarks": Kind(".npz", fx.read("landmarks"), fx.read("walk"), "npz"),
        "video": Kind(".mp4", fx.read("clip"), fx.read("walk"), "bytes"),
        "map": Kind(".json", fx.read("name_map"), fx.read("story"), "json"),
        "curve": Kind(".txt", fx.read("curve"), bvh, "text"),
    }


def _truncated(data: bytes) -> bytes:
    """The first half of ``data``, cut inside a line."""
    cut = len(data) // 2
    while cut > 1 and data[cut - 1 : cut] in (b"\n", b"\r", b" "):
        cut -= 1
    return data[:cut]


TRUNCATED_MAY_BE_VALID = {"video", "toml"}
"""Kinds whose first half can itself be a valid file (a shorter video, whole cameras)."""


def damaged_files(kind: str, k: Kind, png: bytes) -> list[tuple[str, str, tuple, tuple, str]]:
    """The generic damage to an input of kind ``kind``: (name, path argument, files,
    folders, expectation) for a missing file, an empty one, a truncated one, a PNG or
    another kind's file under the extension, random bytes, a folder, and a missing file
    whose name holds a newline."""
    ext = k.ext
    garbage = random.Random(f"garbage:{kind}").randbytes(2048)
    trunc = ANY if kind in TRUNCATED_MAY_BE_VALID else REFUSE
    return [
        ("missing", d(f"missing{ext}"), (), (), REFUSE),
        ("empty", d(f"empty{ext}"), ((f"empty{ext}", b""),), (), REFUSE),
        ("truncated", d(f"trunc{ext}"), ((f"trunc{ext}", _truncated(k.valid)),), (), trunc),
        ("png", d(f"image{ext}"), ((f"image{ext}", png),), (), REFUSE),
        ("other-kind", d(f"other{ext}"), ((f"other{ext}", k.other),), (), REFUSE),
        ("garbage", d(f"garbage{ext}"), ((f"garbage{ext}", garbage),), (), REFUSE),
        ("folder", d(f"folder{ext}"), (), (f"folder{ext}",), REFUSE),
        ("newline-name", d(f"no\nsuch{ext}"), (), (), REFUSE),
    ]


SLOTS: tuple[tuple[str, str, str], ...] = (
    ("camera", "calib", "toml"), ("camera", "video", "video"),
    ("estimate", "video", "video"), ("estimate", "keyframes", "poses"),
    ("estimate", "camera", "camera"), ("estimate", "landmarks", "landmarks"),
    ("evaluate", "estimate", "motion"), ("evaluate", "truth", "motion"),
    ("export", "motion", "motion"), ("export", "motion", "motion_csv"),
    ("export", "motion", "motion_json"), ("export", "motion", "bvh"),
    ("ica fit", "motion", "motion"), ("ica plot", "ica", "ica"), ("ica plot", "motion", "motion"),
    ("ica edit", "motion", "motion"), ("ica edit", "ica", "ica"), ("ica edit", "replace", "curve"),
    ("ica isolate", "motion", "motion"), ("ica isolate", "ica", "ica"),
    ("import", "input", "bvh"), ("import", "input", "amc"), ("import", "asf", "asf"),
    ("import", "map", "map"),
    ("info", "motion", "motion"), ("info", "motion", "motion_csv"),
    ("info", "motion", "motion_json"), ("info", "motion", "bvh"), ("info", "motion", "amc"),
    ("interpolate", "story", "story"), ("interpolate", "ica", "ica"),
    ("keyframes", "video", "video"), ("keyframes", "landmarks", "landmarks"),
    ("keyframes", "camera", "camera"),
    ("landmarks", "video", "video"),
    ("plot", "motion", "motion"),
    ("render", "motion", "motion"), ("render", "motion", "bvh"), ("render", "camera", "camera"),
    ("render", "overlay", "video"),
    ("synth", "motion", "motion"), ("synth", "camera", "camera"),
    ("torques", "motion", "motion"),
    ("view", "motion", "motion"), ("view", "camera", "camera"),
)  # fmt: skip
"""(verb, slot, kind): which input of which verb gets the damage of each kind."""


# --- case generators --------------------------------------------------------------------


class _Suite:
    """Collects cases; every name is unique within its verb."""

    def __init__(self, fx: Fixtures) -> None:
        self.fx = fx
        self.t = templates(fx)
        self.k = kinds(fx)
        self.cases: list[Case] = []

    def add(self, verb: str, name: str, argv: Sequence[str], expect: str = REFUSE, *,
            files: Iterable[tuple[str, bytes]] = (), dirs: Iterable[str] = (),
            outputs: Sequence[str] | None = None, quick: bool = False,
            timeout_s: float | None = None, fresh: bool = False) -> None:  # fmt: skip
        """One single-step case; ``outputs`` default to the verb's template's."""
        outs = self.t[verb].outputs if outputs is None and verb in self.t else (outputs or ())
        timeout = timeout_s or (30.0 if expect == REFUSE else 90.0)
        self.cases.append(Case(verb, name, (Step(tuple(argv), expect, tuple(outs)),),
                               tuple(files), tuple(dirs), quick=quick, timeout_s=timeout,
                               display=verb == "view", fresh=fresh))  # fmt: skip

    def argv(self, verb: str, extra: Sequence[str] = (), **slots: str | None) -> tuple[str, ...]:
        """``verb``'s template with ``slots`` and ``extra`` (a render through a camera file
        leaves the image size to it)."""
        if verb == "render" and slots.get("camera"):
            slots = {"width": None, "height": None, **slots}
        return self.t[verb].argv(extra, **slots)


def _slot_context(fx: Fixtures, verb: str, slot: str, kind: str) -> dict[str, str]:
    """Other slots a damaged slot needs set (an AMC's skeleton, an overlay's camera)."""
    if verb == "import" and slot == "asf":
        return {"input": str(fx.amc)}
    if verb == "import" and kind == "amc":
        return {"asf": str(fx.asf)}
    if verb == "render" and slot == "overlay":
        return {"camera": str(fx.syn_camera)}
    return {}


def _slot_value(slot: str, path: str) -> str:
    return f"1={path}" if slot == "replace" else path


def generic_cases(s: _Suite) -> None:
    """Every verb's every input slot: missing, empty, truncated, PNG, another kind's file,
    random bytes, a folder, a newline in the name."""
    png = s.fx.read("png")
    first_slot: set[str] = set()
    for verb, slot, kind in SLOTS:
        context = _slot_context(s.fx, verb, slot, kind)
        primary = verb not in first_slot
        first_slot.add(verb)
        for name, path, files, dirs, expect in damaged_files(kind, s.k[kind], png):
            quick = (primary and name in ("missing", "truncated", "png")) or (
                not primary and name == "other-kind" and kind != "video"
            )
            argv = s.argv(verb, **{**context, slot: _slot_value(slot, path)})
            s.add(verb, f"{slot} ({kind}) {name}", argv, expect, files=files, dirs=dirs,
                  quick=quick)  # fmt: skip


FPS_BAD = ("0", "-1", "nan", "inf", "-inf", "1e9", "1e-300", "1e300")
POSITIVE_BAD = ("0", "-1", "nan", "inf", "-inf", "1e300")
WEIGHT_BAD = ("-1", "nan", "inf", "1e300")
HUGE_COUNT = "1000000000"
SEEDS = ("-1", str(2**32 + 5))
SIZES_BAD = ("0", "-1", "100000", "1e9", "nan")

NUMERIC: tuple[tuple[str, str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("body", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("body", "--mass", (*POSITIVE_BAD, "1e-300"), ()),
    ("camera", "--scale", (*POSITIVE_BAD, "1e-9", "1e9"), ()),
    ("estimate", "--alpha", WEIGHT_BAD, ("0",)),
    ("estimate", "--beta", WEIGHT_BAD, ("0",)),
    ("estimate", "--cover", WEIGHT_BAD, ("0",)),
    ("estimate", "--robust", WEIGHT_BAD, ("0",)),
    ("estimate", "--prior", WEIGHT_BAD, ("0",)),
    ("estimate", "--landmark-weight", WEIGHT_BAD, ()),
    ("estimate", "--direction-weight", WEIGHT_BAD, ()),
    ("estimate", "--iterations", ("-1", "nan"), ("0", HUGE_COUNT)),
    ("estimate", "--passes", ("0", "-1"), (HUGE_COUNT,)),
    ("estimate", "--scale", (*POSITIVE_BAD, "1e-9", "1e9"), ()),
    ("estimate", "--seed", (), SEEDS),
    ("estimate", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("ica fit", "--variance", ("0", "-1", "1.5", "nan", "inf"), ("1",)),
    ("ica fit", "--components", ("0", "-1", "31", HUGE_COUNT), ()),
    ("ica fit", "--seed", (), SEEDS),
    ("ica fit", "--fps", FPS_BAD, ()),
    ("ica plot", "--joints", ("0", "-1"), (HUGE_COUNT,)),
    ("ica edit", "--gain", ("1=nan", "1=inf", "1=1e300", "99=2", "0=2", "x=2", "1=2@10:5",
                            "1=2@0:10:-1", "1=2@nan:5", "1=", "=2"), ("1=2@0:1000000000",)),
    ("ica edit", "--offset", ("1=nan", "1=inf", "1=1e300", "9=1", "1=x"), ()),
    ("ica isolate", "--component", ("0", "-1", "4", HUGE_COUNT, "nan"), ()),
    ("import", "--fps", FPS_BAD, ()),
    ("import", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("import", "--mass", (*POSITIVE_BAD, "1e-300"), ()),
    ("interpolate", "--fps", FPS_BAD, ()),
    ("keyframes", "--every", ("0", "-1", "nan"), (HUGE_COUNT,)),
    ("keyframes", "--auto", ("0", "1", "-1", HUGE_COUNT), ()),
    ("keyframes", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("landmarks", "--person", ("-1", "99", "foo", "1e30", str(10**30)), ()),
    ("render", "--width", SIZES_BAD, ()),
    ("render", "--height", SIZES_BAD, ()),
    ("render", "--fps", FPS_BAD, ()),
    ("render", "--fovy", ("0", "180", "200", "-5", "nan", "inf"), ()),
    ("render", "--azimuth", ("nan", "inf", "-inf"), ("1e300", "-720")),
    ("render", "--elevation", ("nan", "inf"), ("91", "-91")),
    ("render", "--distance", POSITIVE_BAD, ()),
    ("synth", "--every", ("0", "-1"), (HUGE_COUNT,)),
    ("synth", "--noise-deg", ("inf", "nan", "-1", "1e300"), ()),
    ("synth", "--width", SIZES_BAD, ()),
    ("synth", "--height", SIZES_BAD, ()),
    ("synth", "--azimuth", ("nan", "inf"), ()),
    ("synth", "--elevation", ("91", "-91", "nan", "inf"), ()),
    ("synth", "--fps", FPS_BAD, ()),
    ("synth", "--speed", (*POSITIVE_BAD, "1e-300"), ()),
    ("synth", "--frames", ("0", "-1"), (HUGE_COUNT,)),
    ("synth", "--seed", (), SEEDS),
    ("view", "--speed", POSITIVE_BAD, ()),
    ("view", "--exit-after", ("-1", "nan"), ()),
)  # fmt: skip
"""(verb, option, values to refuse, values that may run but must end cleanly)."""

NUMERIC_CONTEXT: dict[str, tuple[str, ...]] = {
    "estimate": ("--method", "patent", "--iterations", "1", "--no-self-check"),
    "synth": ("--noise-deg", "3"),
}
"""Options that make a verb use the option fuzzed (the estimate refines, synth adds noise)."""


def _numeric_slots(s: _Suite, verb: str, option: str) -> dict[str, str]:
    if verb == "import" and option == "--source-fps":
        return {"input": str(s.fx.amc), "asf": str(s.fx.asf)}
    return {}


def numeric_cases(s: _Suite) -> None:
    """Every numeric option at 0, negative, NaN, infinite, huge and tiny values."""
    table = (*NUMERIC, ("import", "--source-fps", FPS_BAD, ()))
    quick_done: dict[str, int] = {}
    for verb, option, bad, maybe in table:
        context = NUMERIC_CONTEXT.get(verb, ())
        slots = _numeric_slots(s, verb, option)
        for value in bad:
            quick = quick_done.get(verb, 0) < 2 and value in ("nan", "0", "-1", "1=nan")
            if quick:
                quick_done[verb] = quick_done.get(verb, 0) + 1
            s.add(verb, f"{option} {value}", s.argv(verb, (*context, f"{option}={value}"), **slots),
                  REFUSE, quick=quick)  # fmt: skip
        for value in maybe:
            s.add(verb, f"{option} {value} (may run)",
                  s.argv(verb, (*context, f"{option}={value}"), **slots), ANY)  # fmt: skip
    lookat = (("nan", "0", "0"), ("inf", "0", "0"), ("1e300", "0", "0"))
    for xyz in lookat:
        s.add("render", f"--lookat {' '.join(xyz)}", s.argv("render", ("--lookat", *xyz)))
    overlay = {"camera": str(s.fx.syn_camera), "overlay": str(s.fx.syn_video)}
    for value in ("-0.5", "1.5", "nan", "inf"):
        s.add("render", f"--alpha {value} over an overlay",
              s.argv("render", (f"--alpha={value}",), **overlay), quick=value == "nan")  # fmt: skip
    frames = ("0,29,10", "-1,5", "0,100000000", "", "0", "0,0", "0,1e3", f"0,{10**30}", "0,x")
    for value in frames:
        s.add("keyframes", f"--frames {value!r}", s.argv("keyframes", (f"--frames={value}",)),
              quick=value == "0,29,10")  # fmt: skip
    s.add("keyframes", "--frames '0,,29' (may run)", s.argv("keyframes", ("--frames=0,,29",)), ANY)
    guess = ("--camera-out", d("guess.json"))
    for value in (*POSITIVE_BAD, "1e-300"):
        s.add("keyframes", f"--focal {value}", s.argv("keyframes", (*guess, f"--focal={value}"),
                                                      camera=None))  # fmt: skip
    s.add("keyframes", "--height floor without a calibrated camera",
          s.argv("keyframes", (*guess, "--height", "floor"), camera=None), quick=True)
    s.add("keyframes", "--height floor (calibrated camera)", s.argv("keyframes", ("--height", "floor")), ANY)


def _npz_arrays(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data)) as z:
        return {k: z[k] for k in z.files}


def _npz_with(data: bytes, **changes: object) -> bytes:
    """The ``.npz`` ``data`` with arrays replaced (a value of None drops the key)."""
    arrays = _npz_arrays(data)
    for key, value in changes.items():
        if value is None:
            arrays.pop(key, None)
        else:
            arrays[key] = value  # type: ignore[assignment]
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # object arrays are pickled: a file the reader must refuse
    return buf.getvalue()


def _qpos_with(qpos: np.ndarray, rows: slice | int, cols: slice | int, value: float) -> np.ndarray:
    q = qpos.copy()
    q[rows, cols] = value
    return q


def crafted_motions(walk: bytes) -> list[tuple[str, bytes, str]]:
    """Motion ``.npz`` files with one thing wrong (or, for the controls, unusual but valid)."""
    q = _npz_arrays(walk)["qpos"]
    return [
        ("qpos of strings", _npz_with(walk, qpos=q.astype(str)), REFUSE),
        ("qpos of objects (pickled)", _npz_with(walk, qpos=q.astype(object)), REFUSE),
        ("qpos complex", _npz_with(walk, qpos=q.astype(complex)), REFUSE),
        ("a hinge at 1e300 rad", _npz_with(walk, qpos=_qpos_with(q, 5, 10, 1e300)), REFUSE),
        ("a hinge NaN", _npz_with(walk, qpos=_qpos_with(q, 3, 12, np.nan)), REFUSE),
        ("a hinge inf", _npz_with(walk, qpos=_qpos_with(q, 3, 12, np.inf)), REFUSE),
        ("root at 1e300 m", _npz_with(walk, qpos=_qpos_with(q, slice(None), 0, 1e300)), REFUSE),
        ("zero quaternion", _npz_with(walk, qpos=_qpos_with(q, 2, slice(3, 7), 0.0)), REFUSE),
        ("quaternion NaN", _npz_with(walk, qpos=_qpos_with(q, 2, 3, np.nan)), REFUSE),
        ("fps 1e300", _npz_with(walk, fps=np.float64(1e300)), REFUSE),
        ("fps 0", _npz_with(walk, fps=np.float64(0)), REFUSE),
        ("fps NaN", _npz_with(walk, fps=np.float64(np.nan)), REFUSE),
        ("fps -30", _npz_with(walk, fps=np.float64(-30)), REFUSE),
        ("fps a string", _npz_with(walk, fps=np.str_("30")), REFUSE),
        ("fps two numbers", _npz_with(walk, fps=np.array([30.0, 30.0])), REFUSE),
        ("no fps", _npz_with(walk, fps=None), REFUSE),
        ("no qpos", _npz_with(walk, qpos=None), REFUSE),
        ("qpos no frames", _npz_with(walk, qpos=q[:0]), REFUSE),
        ("qpos 36 columns", _npz_with(walk, qpos=q[:, :36]), REFUSE),
        ("qpos one-dimensional", _npz_with(walk, qpos=q[0]), REFUSE),
        ("qpos three-dimensional", _npz_with(walk, qpos=q[None]), REFUSE),
        ("joint names of another body", _npz_with(walk, joint_names=np.array([f"j{i}" for i in range(30)])), REFUSE),
        ("a foreign format field", _npz_with(walk, format=np.str_("hitogata-ica")), REFUSE),
        ("height NaN", _npz_with(walk, height_m=np.float64(np.nan)), REFUSE),
        ("height -1.7", _npz_with(walk, height_m=np.float64(-1.7)), REFUSE),
        ("height 1e300", _npz_with(walk, height_m=np.float64(1e300)), REFUSE),
        ("mass 0", _npz_with(walk, mass_kg=np.float64(0)), REFUSE),
        ("sex robot", _npz_with(walk, sex=np.str_("robot")), REFUSE),
        ("an extra key (valid)", _npz_with(walk, notes=np.str_("mine")), OK),
        ("no format or names (valid)", _npz_with(walk, format=None, version=None, joint_names=None,
                                                 qpos_names=None), OK),
        ("one frame", _npz_with(walk, qpos=q[:1]), ANY),
        ("quaternion not unit", _npz_with(walk, qpos=_qpos_with(q, slice(None), 3, 2.0)), ANY),
    ]  # fmt: skip


MOTION_CONSUMERS = ("render", "synth", "torques", "export", "plot", "ica fit", "view")
"""Verbs that also get the crafted motions that are most likely to break the maths."""
MOTION_HARD = ("a hinge at 1e300 rad", "fps 1e300", "zero quaternion", "root at 1e300 m",
               "a hinge NaN", "fps 0", "qpos of strings")  # fmt: skip


def crafted_motion_cases(s: _Suite) -> None:
    """Crafted motions to ``info`` (all) and the hardest to every other motion verb."""
    for name, content, expect in crafted_motions(s.fx.read("walk")):
        files = (("m.npz", content),)
        s.add("info", f"motion: {name}", s.argv("info", motion=d("m.npz")), expect, files=files,
              quick=name in ("qpos of strings", "a hinge at 1e300 rad", "fps 1e300", "an extra key (valid)"))  # fmt: skip
        if name not in MOTION_HARD:
            continue
        for verb in MOTION_CONSUMERS:
            s.add(verb, f"motion: {name}", s.argv(verb, motion=d("m.npz")), expect, files=files,
                  quick=name == "a hinge at 1e300 rad" and verb in ("render", "torques"))  # fmt: skip
    for name in ("fps 1e300", "a hinge NaN"):
        content = dict((n, c) for n, c, _ in crafted_motions(s.fx.read("walk")))[name]
        s.add("evaluate", f"truth: {name}", s.argv("evaluate", truth=d("t.npz")),
              files=(("t.npz", content),))  # fmt: skip
        s.add("ica edit", f"motion: {name}", s.argv("ica edit", motion=d("m.npz")),
              files=(("m.npz", content),))  # fmt: skip


def _bvh_replace(text: str, old: str, new: str, count: int = 1) -> bytes:
    if old not in text:
        raise ValueError(f"{old!r} not in the BVH")
    return text.replace(old, new, count).encode()


def _bvh_frame_value(text: str, value: str, frame: int = 0) -> bytes:
    head, motion = text.split("MOTION", 1)
    lines = motion.split("\n")
    first = next(i for i, line in enumerate(lines) if line.startswith("Frame Time")) + 1 + frame
    vals = lines[first].split()
    vals[len(vals) // 2] = value
    lines[first] = " ".join(vals)
    return (head + "MOTION" + "\n".join(lines)).encode()


def _deep_bvh(depth: int) -> bytes:
    body = "".join(f"JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                   for i in range(depth))  # fmt: skip
    text = ("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition "
            "Zrotation Xrotation Yrotation\n" + body + "}\n" * depth + "}\nMOTION\nFrames: 1\n"
            "Frame Time: 0.033\n" + " ".join(["0"] * (6 + 3 * depth)) + "\n")  # fmt: skip
    return text.encode()


def crafted_bvhs(bvh: bytes) -> list[tuple[str, bytes, str]]:
    """BVH files with one thing wrong (and valid variants: CRLF, a BOM, tabs)."""
    t = bvh.decode()
    ft = re.search(r"Frame Time:\s*(\S+)", t).group(0)  # type: ignore[union-attr]
    fr = re.search(r"Frames:\s*(\d+)", t).group(0)  # type: ignore[union-attr]
    motion_at = t.index("MOTION")
    return [
        ("Frame Time 1e-300", _bvh_replace(t, ft, "Frame Time: 1e-300"), REFUSE),
        ("Frame Time 0", _bvh_replace(t, ft, "Frame Time: 0"), REFUSE),
        ("Frame Time -0.033", _bvh_replace(t, ft, "Frame Time: -0.033"), REFUSE),
        ("Frame Time nan", _bvh_replace(t, ft, "Frame Time: nan"), REFUSE),
        ("Frame Time inf", _bvh_replace(t, ft, "Frame Time: inf"), REFUSE),
        ("Frame Time 1e300", _bvh_replace(t, ft, "Frame Time: 1e300"), REFUSE),
        ("Frame Time text", _bvh_replace(t, ft, "Frame Time: fast"), REFUSE),
        ("Frames 0", _bvh_replace(t, fr, "Frames: 0"), REFUSE),
        ("Frames 1000000000", _bvh_replace(t, fr, "Frames: 1000000000"), REFUSE),
        ("Frames 10**30", _bvh_replace(t, fr, f"Frames: {10**30}"), REFUSE),
        ("Frames -1", _bvh_replace(t, fr, "Frames: -1"), REFUSE),
        ("a channel value NaN", _bvh_frame_value(t, "nan"), REFUSE),
        ("a channel value inf", _bvh_frame_value(t, "inf"), REFUSE),
        ("a channel value 1e300", _bvh_frame_value(t, "1e300"), REFUSE),
        ("a channel value text", _bvh_frame_value(t, "x"), REFUSE),
        ("a frame one value short", _bvh_frame_value(t, "", 3), REFUSE),
        ("CHANNELS 7", _bvh_replace(t, "CHANNELS 6", "CHANNELS 7"), REFUSE),
        ("CHANNELS 1000000000", _bvh_replace(t, "CHANNELS 6", "CHANNELS 1000000000"), REFUSE),
        ("an unknown channel", _bvh_replace(t, "Zrotation", "Wrotation"), REFUSE),
        ("an OFFSET NaN", _bvh_replace(t, "OFFSET", "OFFSET nan", 2).replace(b"OFFSET nan", b"OFFSET", 1), REFUSE),
        ("a brace missing", (t[:motion_at].rstrip().rstrip("}") + "\n" + t[motion_at:]).encode(), REFUSE),
        ("no ROOT", _bvh_replace(t, "ROOT", "RUT"), REFUSE),
        ("a joint name twice", _bvh_replace(t, "LeftUpLeg", "RightUpLeg"), REFUSE),
        ("5000 nested joints", _deep_bvh(5000), REFUSE),
        ("the hierarchy only", t[:motion_at].encode(), REFUSE),
        ("every OFFSET zero", re.sub(r"OFFSET[^\n]*", "OFFSET 0 0 0", t).encode(), REFUSE),
        ("CRLF line ends (valid)", t.replace("\n", "\r\n").encode(), OK),
        ("a byte-order mark (valid)", b"\xef\xbb\xbf" + bvh, OK),
        ("tabs for spaces (valid)", t.replace(" ", "\t").encode(), OK),
        ("one frame", (t[: t.index(fr)] + "Frames: 1\n" + ft + "\n" + t.split(ft, 1)[1].strip().split("\n")[0] + "\n").encode(), ANY),
    ]  # fmt: skip


def crafted_bvh_cases(s: _Suite) -> None:
    """Crafted BVH files to ``import`` (all) and a few to ``info`` and ``render``."""
    bvh = (MOTIONS / "deepmimic_walk.bvh").read_bytes()
    for name, content, expect in crafted_bvhs(bvh):
        files = (("clip.bvh", content),)
        quick = name in ("Frame Time 1e-300", "Frames 1000000000", "a channel value NaN",
                         "CRLF line ends (valid)", "5000 nested joints")  # fmt: skip
        s.add("import", f"bvh: {name}", s.argv("import", input=d("clip.bvh")), expect,
              files=files, quick=quick)  # fmt: skip
        if name in ("Frame Time 1e-300", "a channel value 1e300", "Frames 0", "CRLF line ends (valid)"):
            s.add("info", f"bvh: {name}", s.argv("info", motion=d("clip.bvh")), expect, files=files)
            s.add("render", f"bvh: {name}", s.argv("render", motion=d("clip.bvh")), expect, files=files)


def _amc_frames(amc: str) -> tuple[str, list[str]]:
    parts = re.split(r"(?m)^(?=\d+\s*$)", amc)
    return parts[0], parts[1:]


def crafted_acclaim(amc: bytes, asf: bytes) -> list[tuple[str, str, bytes, str]]:
    """(name, which file, content, expectation) for ASF/AMC pairs with one thing wrong."""
    text = amc.decode()
    head, frames = _amc_frames(text)
    a = asf.decode()
    cut = text.index(frames[-1]) + len(frames[-1]) // 2
    missing_bone = frames[3].split("\n")
    del missing_bone[4]
    unknown = frames[2].replace("lfemur", "lfemurx", 1)
    return [
        ("truncated AMC (mid frame)", "amc", text[:cut].encode(), REFUSE),
        ("AMC value NaN", "amc", re.sub(r"(?m)^(ltibia) \S+", r"\1 nan", text, count=1).encode(), REFUSE),
        ("AMC value 1e300", "amc", re.sub(r"(?m)^(ltibia) \S+", r"\1 1e300", text, count=1).encode(), REFUSE),
        ("AMC value inf", "amc", re.sub(r"(?m)^(rtibia) \S+", r"\1 inf", text, count=1).encode(), REFUSE),
        ("AMC unknown bone", "amc", (head + "".join(frames[:2]) + unknown + "".join(frames[3:])).encode(), REFUSE),
        ("AMC a bone missing in a frame", "amc", (head + "".join(frames[:3]) + "\n".join(missing_bone) + "".join(frames[4:])).encode(), REFUSE),
        ("AMC a bone with too few values", "amc", re.sub(r"(?m)^(lfemur) \S+ ", r"\1 ", text, count=1).encode(), REFUSE),
        ("AMC header only", "amc", head.encode(), REFUSE),
        ("AMC frames out of order", "amc", (head + frames[1] + frames[0] + "".join(frames[2:])).encode(), ANY),
        ("ASF length NaN", "asf", re.sub(r"length \S+", "length nan", a, count=2).encode(), REFUSE),
        ("ASF direction zero", "asf", re.sub(r"direction [^\n]+", "direction 0 0 0", a, count=3).encode(), REFUSE),
        ("ASF direction 1e300", "asf", re.sub(r"direction [^\n]+", "direction 1e300 0 0", a, count=2).encode(), REFUSE),
        ("ASF hierarchy names an unknown bone", "asf", a.replace("root lhipjoint", "root lhipjointx", 1).encode(), REFUSE),
        ("ASF no bonedata", "asf", re.sub(r"(?s):bonedata.*?:hierarchy", ":hierarchy", a).encode(), REFUSE),
        ("ASF dof with 50 rx", "asf", a.replace("dof rx ry rz", "dof " + "rx " * 50, 1).encode(), REFUSE),
    ]  # fmt: skip


def crafted_acclaim_cases(s: _Suite) -> None:
    """Crafted ASF/AMC pairs to ``import``, and an AMC with no skeleton beside it."""
    for name, which, content, expect in crafted_acclaim(s.fx.read("amc"), s.fx.read("asf")):
        if which == "amc":
            files = (("clip.amc", content),)
            argv = s.argv("import", input=d("clip.amc"), asf=str(s.fx.asf))
        else:
            files = (("clip.asf", content),)
            argv = s.argv("import", input=str(s.fx.amc), asf=d("clip.asf"))
        s.add("import", f"acclaim: {name}", argv, expect, files=files,
              quick=name in ("truncated AMC (mid frame)", "ASF length NaN"))  # fmt: skip
    s.add("import", "acclaim: AMC without an ASF beside it", s.argv("import", input=d("clip.amc")),
          files=(("clip.amc", s.fx.read("amc")),), quick=True)  # fmt: skip
    s.add("info", "acclaim: AMC without an ASF beside it", s.argv("info", motion=d("clip.amc")),
          files=(("clip.amc", s.fx.read("amc")),))  # fmt: skip


def _json_bytes(doc: object) -> bytes:
    return json.dumps(doc).encode()


def _with(doc: dict, path: Sequence[object], value: object) -> dict:
    """A deep copy of ``doc`` with the value at ``path`` set (``_DROP`` removes it)."""
    out = json.loads(json.dumps(doc))
    parent = out
    for key in path[:-1]:
        parent = parent[key]
    if value is _DROP:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return out


_DROP = object()
DEEP_JSON = b"[" * 100_000 + b"]" * 100_000


def crafted_pose_files(doc: dict, video_frames: int) -> list[tuple[str, bytes, str]]:
    """Pose files (keyframes or storyboards) with one thing wrong: huge or non-finite
    numbers, bad frames, heights and weights, foreign formats, deep nesting."""
    last = len(doc["poses"]) - 1
    p0 = doc["poses"][0]
    quat_nan = _with(doc, ("poses", 0, "root_quat_wxyz"), [1.0, 0.0, 0.0, 0.0])
    quat_nan["poses"][0]["root_orientation_deg"] = [float("nan"), 0.0, 0.0]
    many = _with(doc, ("poses", last, "frame"), 10**8)
    joint = next(iter(p0.get("joints_deg", {"hip_l_y": 0.0})))
    return [
        ("fps 0", _json_bytes(_with(doc, ("fps",), 0)), REFUSE),
        ("fps NaN", _json_bytes(_with(doc, ("fps",), float("nan"))), REFUSE),
        ("fps -30", _json_bytes(_with(doc, ("fps",), -30)), REFUSE),
        ("fps 1e300", _json_bytes(_with(doc, ("fps",), 1e300)), REFUSE),
        ("fps a string", _json_bytes(_with(doc, ("fps",), "30")), REFUSE),
        ("a pose at frame 10**8", _json_bytes(many), REFUSE),
        ("a frame 10**30", _json_bytes(_with(doc, ("poses", last, "frame"), 10**30)), REFUSE),
        ("a frame 1.5", _json_bytes(_with(doc, ("poses", 1, "frame"), 1.5)), REFUSE),
        ("a frame as a string", _json_bytes(_with(doc, ("poses", 1, "frame"), "4")), REFUSE),
        ("a negative frame", _json_bytes(_with(doc, ("poses", 0, "frame"), -1)), REFUSE),
        ("frames not increasing", _json_bytes(_with(doc, ("poses", 1, "frame"), 0)), REFUSE),
        ("a joint at 10**30 deg", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), 10**30)), REFUSE),
        ("a joint at 1e300 deg", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), 1e300)), REFUSE),
        ("a joint NaN", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), float("nan"))), REFUSE),
        ("a joint as a string", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), "10")), REFUSE),
        ("an unknown hinge", _json_bytes(_with(doc, ("poses", 0, "joints_deg", "tail_x"), 3.0)), REFUSE),
        ("an unknown field", _json_bytes(_with(doc, ("poses", 0, "speed"), 1.0)), REFUSE),
        ("root position 1e300", _json_bytes(_with(doc, ("poses", 0, "root_position_m"), [1e300, 0, 0.9])), REFUSE),
        ("root position of 2 numbers", _json_bytes(_with(doc, ("poses", 0, "root_position_m"), [0, 0.9])), REFUSE),
        ("NaN root_orientation_deg beside root_quat_wxyz", _json_bytes(quat_nan), REFUSE),
        ("a zero root_quat_wxyz", _json_bytes(_with(doc, ("poses", 0, "root_quat_wxyz"), [0, 0, 0, 0])), REFUSE),
        ("root_quat_wxyz 1e300", _json_bytes(_with(doc, ("poses", 0, "root_quat_wxyz"), [1e300, 1e300, 0, 0])), REFUSE),
        ("weight 0", _json_bytes(_with(doc, ("poses", 0, "weight"), 0)), REFUSE),
        ("weight -1", _json_bytes(_with(doc, ("poses", 0, "weight"), -1)), REFUSE),
        ("weight 1e300", _json_bytes(_with(doc, ("poses", 0, "weight"), 1e300)), ANY),
        ("height_m NaN", _json_bytes(_with(doc, ("height_m",), float("nan"))), REFUSE),
        ("height_m -1.7", _json_bytes(_with(doc, ("height_m",), -1.7)), REFUSE),
        ("height_m a string", _json_bytes(_with(doc, ("height_m",), "tall")), REFUSE),
        ("height_m 1e300", _json_bytes(_with(doc, ("height_m",), 1e300)), REFUSE),
        ("a foreign format field", _json_bytes(_with(doc, ("format",), "hitogata-camera")), REFUSE),
        ("no poses", _json_bytes(_with(doc, ("poses",), [])), REFUSE),
        ("poses not a list", _json_bytes(_with(doc, ("poses",), {"0": p0})), REFUSE),
        ("a pose not an object", _json_bytes(_with(doc, ("poses", 0), [0, 1])), REFUSE),
        ("the top level a list", _json_bytes([doc]), REFUSE),
        ("JSON nested 100000 deep", DEEP_JSON, REFUSE),
        ("poses nested 100000 deep", b'{"poses": ' + DEEP_JSON + b"}", REFUSE),
        ("a number 1e400", re.sub(r'"fps": [^,}]+', '"fps": 1e400', json.dumps(doc), count=1).encode(), REFUSE),
        ("an integer of 5000 digits", json.dumps(doc).replace('"frame": 0', '"frame": ' + "9" * 5000, 1).encode(), REFUSE),
        ("invalid UTF-8", json.dumps(doc).replace('"poses"', '"poses\udcff"', 1).encode(errors="surrogateescape"), REFUSE),
        ("a byte-order mark", b"\xef\xbb\xbf" + _json_bytes(doc), ANY),
        ("'keyframes' for 'poses' (valid)", _json_bytes({("keyframes" if k == "poses" else k): v for k, v in doc.items()}), OK),
        ("a unicode comment (valid)", _json_bytes(_with(doc, ("poses", 0, "comment"), "歩く — ok ✓")), OK),
        (f"a pose at frame {video_frames} (beyond the end)", _json_bytes(_with(doc, ("poses", last, "frame"), video_frames)), ANY),
    ]  # fmt: skip


def crafted_keyframe_cases(s: _Suite) -> None:
    """Crafted keyframe files to ``estimate`` (spline), and what keyframes alone must have."""
    doc = json.loads(s.fx.read("keys"))
    for name, content, expect in crafted_pose_files(doc, 9):
        if name.startswith("a pose at frame 9"):
            expect = REFUSE  # keyframes must lie inside the video
        s.add("estimate", f"keyframes: {name}", s.argv("estimate", keyframes=d("k.json")), expect,
              files=(("k.json", content),),
              quick=name in ("fps 0", "a pose at frame 10**8", "NaN root_orientation_deg beside root_quat_wxyz",
                             "JSON nested 100000 deep", "height_m NaN"))  # fmt: skip
    one = _with(doc, ("poses",), doc["poses"][:1])
    no_root = _with(doc, ("poses", 1, "root_position_m"), _DROP)
    fps30 = _with(doc, ("fps",), 30)
    for name, d_, expect in (("one keyframe", one, REFUSE), ("a keyframe without a root", no_root, REFUSE),
                             ("fps 30 for a 10 fps video", fps30, ANY)):  # fmt: skip
        s.add("estimate", f"keyframes: {name}", s.argv("estimate", keyframes=d("k.json")), expect,
              files=(("k.json", _json_bytes(d_)),), quick=name == "one keyframe")  # fmt: skip


def crafted_story_cases(s: _Suite) -> None:
    """Crafted storyboards to ``interpolate`` in joint space (all) and through the ICA."""
    doc = json.loads(s.fx.read("story"))
    through_ica = ("fps 0", "a pose at frame 10**8", "height_m NaN", "a joint at 1e300 deg")
    for name, content, expect in crafted_pose_files(doc, 10**6):
        if name.startswith("a pose at frame 1000000"):
            continue
        files = (("sb.json", content),)
        s.add("interpolate", f"storyboard: {name}", s.argv("interpolate", story=d("sb.json")),
              expect, files=files,
              quick=name in ("fps 0", "a pose at frame 10**8", "height_m a string",
                             "NaN root_orientation_deg beside root_quat_wxyz", "a unicode comment (valid)"))  # fmt: skip
        if name in through_ica:
            s.add("interpolate", f"storyboard through the ICA: {name}",
                  s.argv("interpolate", story=d("sb.json"), ica=str(s.fx.ica), mode="subspace"),
                  expect, files=files)  # fmt: skip
    rootless = {"format": "hitogata-poses", "fps": 30,
                "poses": [{"frame": 0, "joints_deg": {"knee_l_y": 30}}, {"frame": 8}]}  # fmt: skip
    s.add("interpolate", "storyboard: no roots at all (valid)", s.argv("interpolate", story=d("sb.json")),
          OK, files=(("sb.json", _json_bytes(rootless)),))  # fmt: skip
    single = _with(doc, ("poses",), doc["poses"][:1])
    s.add("interpolate", "storyboard: a single pose", s.argv("interpolate", story=d("sb.json")), ANY,
          files=(("sb.json", _json_bytes(single)),))  # fmt: skip
    s.add("interpolate", "--mode subspace without --ica", s.argv("interpolate", mode="subspace"),
          quick=True)  # fmt: skip


def crafted_cameras(doc: dict) -> list[tuple[str, bytes, str]]:
    """Camera files with one thing wrong (and valid variants: a field of view, look_at)."""
    pos = doc["position"]
    rot2 = [[2 * v for v in row] for row in doc["rotation"]]
    fovy = {k: v for k, v in doc.items() if k not in ("fx", "fy", "cx", "cy")}
    look = {k: v for k, v in doc.items() if k != "rotation"}
    c = _json_bytes
    return [
        ("width 0", c(_with(doc, ("width",), 0)), REFUSE),
        ("width -64", c(_with(doc, ("width",), -64)), REFUSE),
        ("width 10**9", c(_with(doc, ("width",), 10**9)), REFUSE),
        ("width 10**30", c(_with(doc, ("width",), 10**30)), REFUSE),
        ("width 64.5", c(_with(doc, ("width",), 64.5)), REFUSE),
        ("width a string", c(_with(doc, ("width",), "64")), REFUSE),
        ("height 0", c(_with(doc, ("height",), 0)), REFUSE),
        ("4000x3000, over the render buffer", c(_with(_with(doc, ("width",), 4000), ("height",), 3000)), REFUSE),
        ("fx 0", c(_with(doc, ("fx",), 0)), REFUSE),
        ("fx -58", c(_with(doc, ("fx",), -58)), REFUSE),
        ("fx NaN", c(_with(doc, ("fx",), float("nan"))), REFUSE),
        ("fx 1e300", c(_with(doc, ("fx",), 1e300)), REFUSE),
        ("fx 1e-300", c(_with(doc, ("fx",), 1e-300)), REFUSE),
        ("cx NaN", c(_with(doc, ("cx",), float("nan"))), REFUSE),
        ("cy inf", c(_with(doc, ("cy",), float("inf"))), REFUSE),
        ("cx 1e300", c(_with(doc, ("cx",), 1e300)), REFUSE),
        ("position NaN", c(_with(doc, ("position", 0), float("nan"))), REFUSE),
        ("position 1e300", c(_with(doc, ("position", 0), 1e300)), REFUSE),
        ("position of 2 numbers", c(_with(doc, ("position",), pos[:2])), REFUSE),
        ("no position", c(_with(doc, ("position",), _DROP)), REFUSE),
        ("rotation NaN", c(_with(doc, ("rotation", 1, 1), float("nan"))), REFUSE),
        ("rotation not orthonormal", c(_with(doc, ("rotation",), rot2)), REFUSE),
        ("rotation 2x2", c(_with(doc, ("rotation",), [[1, 0], [0, 1]])), REFUSE),
        ("rotation a mirror", c(_with(doc, ("rotation",), [[-1, 0, 0], [0, 1, 0], [0, 0, 1]])), REFUSE),
        ("distortion coefficient 1e30", c(_with(doc, ("distortion",), [1e30, 0, 0, 0])), REFUSE),
        ("distortion of 3 coefficients", c(_with(doc, ("distortion",), [0.1, 0, 0])), REFUSE),
        ("distortion NaN", c(_with(doc, ("distortion",), [float("nan"), 0, 0, 0, 0])), REFUSE),
        ("distortion strings", c(_with(doc, ("distortion",), ["a", "b", "c", "d"])), REFUSE),
        ("fovy_deg 0", c(_with(fovy, ("fovy_deg",), 0)), REFUSE),
        ("fovy_deg 180", c(_with(fovy, ("fovy_deg",), 180)), REFUSE),
        ("fovy_deg NaN", c(_with(fovy, ("fovy_deg",), float("nan"))), REFUSE),
        ("look_at at the position", c(_with(look, ("look_at",), pos)), REFUSE),
        ("up along the view", c(_with(_with(look, ("look_at",), [pos[0], pos[1], pos[2] - 1]), ("up",), [0, 0, 1])), REFUSE),
        ("a foreign format field", c(_with(doc, ("format",), "hitogata-poses")), REFUSE),
        ("the top level a list", c([doc]), REFUSE),
        ("JSON nested 100000 deep", DEEP_JSON, REFUSE),
        ("fovy_deg 50 (valid)", c(_with(fovy, ("fovy_deg",), 50)), OK),
        ("look_at and up (valid)", c(_with(look, ("look_at",), [0, 0, 0.9])), OK),
        ("small distortion (valid)", c(_with(doc, ("distortion",), [0.01, 0, 0, 0, 0])), OK),
    ]  # fmt: skip


CAMERA_CONSUMERS = ("synth", "estimate", "view")
CAMERA_HARD = ("width 0", "fx NaN", "distortion coefficient 1e30", "rotation not orthonormal",
               "4000x3000, over the render buffer", "look_at at the position")  # fmt: skip


def crafted_camera_cases(s: _Suite) -> None:
    """Crafted cameras to ``render`` (all) and the hardest to synth, estimate and view."""
    doc = json.loads(s.fx.read("syn_camera"))
    for name, content, expect in crafted_cameras(doc):
        files = (("c.json", content),)
        s.add("render", f"camera: {name}", s.argv("render", camera=d("c.json")), expect,
              files=files, quick=name in ("width 0", "distortion coefficient 1e30", "fx NaN",
                                          "fovy_deg 50 (valid)"))  # fmt: skip
        if name in CAMERA_HARD:
            for verb in CAMERA_CONSUMERS:
                s.add(verb, f"camera: {name}", s.argv(verb, camera=d("c.json")), expect,
                      files=files, quick=verb == "estimate" and name == "distortion coefficient 1e30")  # fmt: skip
    cam = json.loads(s.fx.read("cam"))
    for name, value in (("distortion coefficient 1e30", [1e30, 0, 0, 0]), ("fx NaN", None)):
        bad = _with(cam, ("distortion",), value) if value else _with(cam, ("fx",), float("nan"))
        s.add("keyframes", f"camera: {name}", s.argv("keyframes", camera=d("c.json")),
              files=(("c.json", _json_bytes(bad)),))  # fmt: skip


def _toml_sub(text: str, pattern: str, repl: str, count: int = 1) -> bytes:
    out, n = re.subn(pattern, repl, text, count=count)
    if not n:
        raise ValueError(f"{pattern!r} not in the calibration")
    return out.encode()


def crafted_tomls(text: str) -> list[tuple[str, bytes, str]]:
    """Pose2Sim calibrations whose camera ``cam01`` has one thing wrong."""
    t = text
    return [
        ("matrix NaN", _toml_sub(t, r"\[ 1681\.244873046875", "[ nan"), REFUSE),
        ("matrix focal 0", _toml_sub(t, r"\[ 1681\.244873046875", "[ 0.0"), REFUSE),
        ("matrix focal 1e300", _toml_sub(t, r"\[ 1681\.244873046875", "[ 1e300"), REFUSE),
        ("matrix 2x2", _toml_sub(t, r"matrix = [^\n]+", "matrix = [ [ 1.0, 0.0], [ 0.0, 1.0]]"), REFUSE),
        ("matrix of strings", _toml_sub(t, r"matrix = [^\n]+", 'matrix = [ ["a", "b", "c"], ["d", "e", "f"], ["g", "h", "i"]]'), REFUSE),
        ("size 0", _toml_sub(t, r"size = [^\n]+", "size = [ 0.0, 0.0]"), REFUSE),
        ("size negative", _toml_sub(t, r"size = [^\n]+", "size = [ -1080.0, 1920.0]"), REFUSE),
        ("size 1e9", _toml_sub(t, r"size = [^\n]+", "size = [ 1e9, 1e9]"), REFUSE),
        ("size fractional", _toml_sub(t, r"size = [^\n]+", "size = [ 1080.5, 1920.0]"), REFUSE),
        ("distortion coefficient 1e30", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ 1e30, 0.0, 0.0, 0.0]"), REFUSE),
        ("distortion of 3 coefficients", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ 0.1, 0.0, 0.0]"), REFUSE),
        ("distortion NaN", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ nan, 0.0, 0.0, 0.0]"), REFUSE),
        ("rotation NaN", _toml_sub(t, r"rotation = \[ \S+", "rotation = [ nan,"), REFUSE),
        ("rotation inf", _toml_sub(t, r"rotation = \[ \S+", "rotation = [ inf,"), REFUSE),
        ("rotation of 2 values", _toml_sub(t, r"rotation = [^\n]+", "rotation = [ 1.0, 2.0]"), REFUSE),
        ("translation 1e300", _toml_sub(t, r"translation = \[ \S+", "translation = [ 1e300,"), REFUSE),
        ("translation a string", _toml_sub(t, r"translation = [^\n]+", 'translation = "here"'), REFUSE),
        ("fisheye", _toml_sub(t, r"fisheye = false", "fisheye = true"), REFUSE),
        ("no matrix", re.sub(r"matrix = [^\n]+\n", "", t).encode(), REFUSE),
        ("not TOML", _toml_sub(t, r"\[cam01\]", "[[cam01"), REFUSE),
        ("a unicode name (valid)", _toml_sub(t, r'name = "cam01"', 'name = "cam01 カメラ"'), OK),
    ]  # fmt: skip


def crafted_yamls(text: str) -> list[tuple[str, bytes, str]]:
    """OpenCV YAML calibrations with one thing wrong."""
    t = text
    return [
        ("matrix NaN", _toml_sub(t, r"data: \[ 1500\.", "data: [ .NaN"), REFUSE),
        ("matrix focal 1e300", _toml_sub(t, r"data: \[ 1500\.", "data: [ 1e300"), REFUSE),
        ("matrix rows 2", _toml_sub(t, r"rows: 3", "rows: 2"), REFUSE),
        ("matrix of 4 values", _toml_sub(t, r"data: \[ 1500\.[^\]]+\]", "data: [ 1., 2., 3., 4. ]"), REFUSE),
        ("distortion coefficient 1e30", _toml_sub(t, r"data: \[ 0\.05", "data: [ 1e30"), REFUSE),
        ("distortion of 3 coefficients", _toml_sub(t, r"cols: 5\n(\s+)dt: d\n(\s+)data: [^\n]+", "cols: 3\n\\1dt: d\n\\2data: [ 0.1, 0., 0. ]"), REFUSE),
        ("no camera matrix", re.sub(r"camera_matrix:.*?data: [^\n]+\n", "", t, flags=re.S).encode(), REFUSE),
        ("image width 0", _toml_sub(t, r"image_width: 1920", "image_width: 0"), REFUSE),
        ("image width 10**30", _toml_sub(t, r"image_width: 1920", f"image_width: {10**30}"), REFUSE),
        ("rvec NaN", _toml_sub(t, r"rvec: \[ 1\.2", "rvec: [ .NaN"), REFUSE),
        ("tvec 1e300", _toml_sub(t, r"tvec: \[ 0\.1", "tvec: [ 1e300"), REFUSE),
        ("not YAML", b"%YAML:1.0\n---\ncamera_matrix: [ [ \n", REFUSE),
    ]  # fmt: skip


def crafted_calibration_cases(s: _Suite) -> None:
    """Crafted TOML and YAML calibrations to ``camera``, and --name trouble."""
    toml = POSE2SIM_TOML.read_text()
    for name, content, expect in crafted_tomls(toml):
        cam = "cam01 カメラ" if "unicode" in name else "cam01"
        s.add("camera", f"toml: {name}", s.argv("camera", calib=d("Calib.toml"), name=cam), expect,
              files=(("Calib.toml", content),),
              quick=name in ("matrix NaN", "distortion coefficient 1e30", "fisheye"))  # fmt: skip
    for name, content, expect in crafted_yamls(s.fx.read("yaml").decode()):
        s.add("camera", f"yaml: {name}", s.argv("camera", calib=d("cam.yml"), name=None), expect,
              files=(("cam.yml", content),), quick=name == "matrix NaN")  # fmt: skip
    s.add("camera", "toml: several cameras, no --name", s.argv("camera", name=None), quick=True)
    s.add("camera", "toml: --name of no camera", s.argv("camera", name="cam99"))
    s.add("camera", "toml: --name metadata", s.argv("camera", name="metadata"))
    s.add("camera", "--video of another size", s.argv("camera", video=str(CAM01_VIDEO)))
    s.add("camera", "--video of another size after --scale 0.25",
          s.argv("camera", ("--scale", "0.25"), video=str(CAM01_VIDEO)))  # fmt: skip


def crafted_icas(ica: bytes) -> list[tuple[str, bytes, str]]:
    """ICA files with one thing wrong."""
    a = _npz_arrays(ica)
    names = a["signal_names"]
    odd = np.array([f"foo_{i}" for i in range(len(names))])
    swapped = names.copy()
    swapped[[0, 1]] = swapped[[1, 0]]
    return [
        ("signal names no motion has", _npz_with(ica, signal_names=odd), REFUSE),
        ("signal names one short", _npz_with(ica, signal_names=names[:-1]), REFUSE),
        ("signal names reordered", _npz_with(ica, signal_names=swapped), ANY),
        ("basis NaN", _npz_with(ica, basis=np.full_like(a["basis"], np.nan)), REFUSE),
        ("basis 1e300", _npz_with(ica, basis=a["basis"] * 1e300), REFUSE),
        ("mean inf", _npz_with(ica, mean=np.full_like(a["mean"], np.inf)), REFUSE),
        ("mean of the wrong length", _npz_with(ica, mean=a["mean"][:5]), REFUSE),
        ("unmixing of the wrong shape", _npz_with(ica, unmixing=a["unmixing"].T), REFUSE),
        ("eigenvalues negative", _npz_with(ica, eigenvalues=-a["eigenvalues"]), REFUSE),
        ("a foreign format field", _npz_with(ica, format=np.str_("hitogata-motion")), REFUSE),
        ("version 99", _npz_with(ica, version=np.int64(99)), REFUSE),
        ("fps 0", _npz_with(ica, fps=np.float64(0)), REFUSE),
        ("fps 1e300", _npz_with(ica, fps=np.float64(1e300)), REFUSE),
        ("no basis", _npz_with(ica, basis=None), REFUSE),
        ("train signals NaN", _npz_with(ica, train_signals=np.full_like(a["train_signals"], np.nan)), REFUSE),
        ("strings for the basis", _npz_with(ica, basis=a["basis"].astype(str)), REFUSE),
    ]  # fmt: skip


def crafted_ica_cases(s: _Suite) -> None:
    """Crafted ICA files to ``ica isolate`` (all) and to edit, plot and interpolate;
    ``ica fit`` on motions that cannot be fitted."""
    for name, content, expect in crafted_icas(s.fx.read("ica")):
        files = (("i.npz", content),)
        s.add("ica isolate", f"ica: {name}", s.argv("ica isolate", ica=d("i.npz")), expect,
              files=files, quick=name in ("signal names no motion has", "basis NaN"))  # fmt: skip
        if name in ("signal names no motion has", "basis NaN", "fps 0", "mean inf"):
            s.add("ica edit", f"ica: {name}", s.argv("ica edit", ica=d("i.npz")), expect, files=files,
                  quick=name == "signal names no motion has")  # fmt: skip
            s.add("ica plot", f"ica: {name}", s.argv("ica plot", ica=d("i.npz")), expect, files=files)
            s.add("interpolate", f"ica: {name}",
                  s.argv("interpolate", ica=d("i.npz"), mode="subspace"), expect, files=files)  # fmt: skip
    fx = s.fx
    s.add("ica fit", "a motion that does not move", s.argv("ica fit", motion=str(fx.still)), quick=True)
    s.add("ica fit", "9 frames for 30 signals", s.argv("ica fit", motion=str(fx.short)))
    s.add("ica fit", "two motions of different bodies", s.argv("ica fit", (str(fx.tall),)))
    s.add("ica fit", "the same motion twice", s.argv("ica fit", (str(fx.walk),)), ANY)
    s.add("ica fit", "--root-height --root-tilt (valid)", s.argv("ica fit", ("--root-height", "--root-tilt")), OK)
    s.add("ica isolate", "a motion of another body", s.argv("ica isolate", motion=str(fx.tall)), ANY)
    s.add("ica edit", "--replace of 5 numbers", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", b"1\n2\n3\n4\n5\n"),), quick=True)  # fmt: skip
    n = 39
    nan_curve = "\n".join(["0.5"] * (n - 1) + ["nan"]).encode()
    s.add("ica edit", "--replace with a NaN", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", nan_curve),))  # fmt: skip
    s.add("ica edit", "--replace with 1e300", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", nan_curve.replace(b"nan", b"1e300")),))  # fmt: skip
    s.add("ica edit", "--replace 9=FILE (no component 9)", s.argv("ica edit", replace=f"9={fx.curve}"))
    s.add("ica edit", "--replace of the right length (valid)", s.argv("ica edit", replace=f"1={fx.curve}"), OK)
    s.add("ica edit", "--replace as .npy (valid)", s.argv("ica edit", replace=f"1={d('c.npy')}"), OK,
          files=(("c.npy", _npy(np.sin(np.arange(n) / 5.0))),))  # fmt: skip
    s.add("ica edit", "--replace as a pickled .npy", s.argv("ica edit", replace=f"1={d('c.npy')}"),
          files=(("c.npy", _npy(np.array([None] * n, dtype=object))),))  # fmt: skip


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=True)
    return buf.getvalue()


def crafted_landmarks(lm: bytes) -> list[tuple[str, bytes, str]]:
    """Landmark files with one thing wrong."""
    a = _npz_arrays(lm)
    pts = a["landmarks"].copy()
    pts[0, 5, 0] = np.nan
    nobody = {k: np.full_like(a[k], np.nan) for k in ("landmarks", "z", "confidence", "presence", "world")}
    return [
        ("NaN where the person was detected", _npz_with(lm, landmarks=pts), REFUSE),
        ("confidence 2", _npz_with(lm, confidence=np.full_like(a["confidence"], 2.0)), REFUSE),
        ("pixels 1e300", _npz_with(lm, landmarks=a["landmarks"] * 1e300), REFUSE),
        ("fps 0", _npz_with(lm, fps=np.float64(0)), REFUSE),
        ("image size 0", _npz_with(lm, image_size=np.array([0, 0])), REFUSE),
        ("nobody detected", _npz_with(lm, detected=np.zeros_like(a["detected"]), **nobody), REFUSE),
        ("format version 99", _npz_with(lm, format_version=np.int64(99)), REFUSE),
        ("mask of floats", _npz_with(lm, mask=a["mask"].astype(np.float32)), REFUSE),
        ("a foreign format field", _npz_with(lm, format=np.str_("hitogata-motion")), REFUSE),
        ("landmark names one short", _npz_with(lm, landmark_names=a["landmark_names"][:-1]), REFUSE),
    ]  # fmt: skip


def crafted_landmark_cases(s: _Suite) -> None:
    """Crafted landmark files to ``keyframes``; landmarks of another video."""
    for name, content, expect in crafted_landmarks(s.fx.read("landmarks")):
        s.add("keyframes", f"landmarks: {name}", s.argv("keyframes", landmarks=d("L.npz")), expect,
              files=(("L.npz", content),), quick=name == "NaN where the person was detected")  # fmt: skip
    s.add("keyframes", "landmarks of another video", s.argv("keyframes", video=str(SPORTS_VIDEO)),
          quick=True)  # fmt: skip
    s.add("estimate", "landmarks of another video", s.argv("estimate", landmarks=str(s.fx.landmarks)))


def misc_cases(s: _Suite) -> None:
    """What fits no kind: mismatched pairs, too-short motions, the demo, argparse."""
    fx = s.fx
    s.add("evaluate", "a truth shorter than the estimate", s.argv("evaluate", truth=str(fx.two)), quick=True)
    s.add("evaluate", "a truth of another motion, longer", s.argv("evaluate", truth=str(fx.walk)), ANY)
    s.add("evaluate", "a plain motion as the estimate", s.argv("evaluate", estimate=str(fx.short)), ANY)
    s.add("evaluate", "the estimate as its own truth", s.argv("evaluate", truth=str(fx.est)), ANY)
    s.add("torques", "a motion of 2 frames", s.argv("torques", motion=str(fx.two)), quick=True)
    s.add("torques", "a motion of 1 frame", s.argv("torques", motion=d("one.npz")),
          files=(("one.npz", _npz_with(fx.read("walk"), qpos=_npz_arrays(fx.read("walk"))["qpos"][:1])),))  # fmt: skip
    s.add("estimate", "a video of another size than the camera", s.argv("estimate", video=str(fx.clip)), quick=True)
    s.add("estimate", "a camera of another size than the video", s.argv("estimate", camera=str(fx.cam)))
    s.add("render", "--overlay without --camera", s.argv("render", overlay=str(fx.syn_video)), quick=True)
    s.add("render", "--overlay of another size than the camera",
          s.argv("render", camera=str(fx.syn_camera), overlay=str(fx.clip)))  # fmt: skip
    s.add("synth", "procedural:nothing", s.argv("synth", motion="procedural:nothing"), quick=True)
    s.add("synth", "procedural: (no name)", s.argv("synth", motion="procedural:"))
    s.add("synth", "--out an existing file", s.argv("synth"), files=(("s", b"mine"),), quick=True)
    s.add("interpolate", "a storyboard beyond a short --fps", s.argv("interpolate", ("--fps", "0.1")), ANY)
    s.add("import", "--map of no built-in name", s.argv("import", ("--map", "nosuchmap")), quick=True)
    s.add("import", "--map of another rig", s.argv("import", ("--map", "mixamo")))
    bad_map = json.loads(fx.read("name_map"))
    del bad_map["segments"]["shank_r"]
    s.add("import", "--map missing a segment", s.argv("import", map=d("map.json")),
          files=(("map.json", _json_bytes(bad_map)),))  # fmt: skip
    s.add("import", "--map naming joints not in the file", s.argv("import", map=str(REPO / "examples" / "name_map_example.json")))
    s.add("demo", "--out an existing file", s.argv("demo"), files=(("demo", b"mine"),), quick=True)
    s.add("view", "--frames-to-file in a missing folder", s.argv("view", ("--frames-to-file", d("no/f.json"))))
    for argv, name in (((), "no verb"), (("nosuchverb",), "an unknown verb"), (("--bogus",), "an unknown option"),
                       (("render",), "render without arguments"), (("ica",), "ica without a sub-verb"),
                       (("ica", "nosuch"), "an unknown ica sub-verb")):  # fmt: skip
        s.add("(cli)", name, argv, quick=name in ("no verb", "an unknown verb", "ica without a sub-verb"))
    for verb, tpl in s.t.items():
        s.add(verb, "an unknown option", tpl.argv(("--bogus",)), quick=True)
    s.add("render", "--view (a synth option)", s.argv("render", ("--view", "side")))
    s.add("synth", "--view of no name", s.argv("synth", ("--view", "top")))
    s.add("estimate", "--method of no name", s.argv("estimate", ("--method", "magic")))


def control_cases(s: _Suite) -> None:
    """Valid inputs that must succeed: every bundled clip, every verb's template, every
    export format, every calibration."""
    fx = s.fx
    for name in BUNDLED_BVH:
        s.add("info", f"bundled {name}", s.argv("info", motion=str(MOTIONS / name)), OK, quick=name == "deepmimic_walk.bvh")
        s.add("import", f"bundled {name}", s.argv("import", input=str(MOTIONS / name)), OK,
              quick=name == "mocapbank_sample.bvh")  # fmt: skip
    s.add("info", "bundled cmu_playground.amc", s.argv("info", motion=str(MOTIONS / "cmu_playground.amc")), OK)
    s.add("import", "bundled cmu_playground.amc at 30 fps",
          s.argv("import", ("--fps", "30"), input=str(MOTIONS / "cmu_playground.amc")), OK)  # fmt: skip
    for name in ("walk", "walk_csv", "walk_json", "walk_bvh", "amc"):
        s.add("info", f"fixture {FIXTURE_FILES[name]}", s.argv("info", motion=str(getattr(fx, name))), OK)
    for verb, tpl in s.t.items():
        if verb in ("demo", "view"):
            continue
        s.add(verb, "the valid command line", tpl.argv(), OK, fresh=True,
              quick=verb in ("body", "export", "render", "torques", "info", "camera", "interpolate"))
    for ext in (".bvh", ".csv", ".npz", ".json", ".xml"):
        s.add("export", f"to {ext}", _with_out(s.argv("export"), d(f"out{ext}")), OK, outputs=(f"out{ext}",))
    s.add("camera", "sports2d (one camera, no --name)", s.argv("camera", calib=str(SPORTS2D_TOML), name=None), OK)
    s.add("camera", "OpenCV YAML", s.argv("camera", calib=str(fx.yaml), name=None), OK)
    s.add("camera", "--scale 0.5 --video of that size",
          s.argv("camera", ("--scale", "0.5"), video=str(CAM01_VIDEO)), OK)  # fmt: skip
    s.add("render", "to a GIF", _with_out(s.argv("render"), d("r.gif")), OK, outputs=("r.gif",))
    s.add("render", "to a folder of frames", _with_out(s.argv("render"), d("frames/")), OK,
          outputs=("frames/", "frames/frame_*.png"), quick=True)  # fmt: skip
    s.add("render", "through a camera file", s.argv("render", camera=str(fx.syn_camera)), OK)
    s.add("render", "over an overlay", s.argv("render", camera=str(fx.syn_camera), overlay=str(fx.syn_video)), OK)
    s.add("interpolate", "through the ICA", s.argv("interpolate", ica=str(fx.ica), mode="subspace"), OK)
    s.add("import", "an AMC with its ASF", s.argv("import", input=str(fx.amc), asf=str(fx.asf)), OK)
    s.add("import", "--map file", s.argv("import", map=str(fx.name_map)), OK)
    s.add("estimate", "with --report", s.argv("estimate", report=d("rep.json")), OK, outputs=("est.npz", "rep.json"))
    s.add("keyframes", "--camera-out (guessed camera)",
          s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None), OK,
          outputs=("keys.json", "guess.json"))  # fmt: skip


OUT_OPTION_VERBS = ("body", "camera", "estimate", "export", "ica fit", "ica plot", "ica edit",
                    "ica isolate", "import", "interpolate", "keyframes", "landmarks", "plot",
                    "render", "synth", "torques")  # fmt: skip
BAD_EXTENSIONS = {"export": "out.txt", "import": "m.txt", "plot": "plot.jpg", "render": "r.avi",
                  "torques": "tau.json", "ica plot": "fig.txt", "interpolate": "interp.txt",
                  "landmarks": "lm.csv", "ica fit": "ica.csv", "body": "body.txt",
                  "camera": "cam.toml"}  # fmt: skip


def _with_out(argv: tuple[str, ...], out: str) -> tuple[str, ...]:
    i = argv.index("--out")
    return (*argv[: i + 1], out, *argv[i + 2 :])


def output_path_cases(s: _Suite) -> None:
    """Outputs that cannot be written: a missing folder, a name over 255 bytes, a folder
    where a file goes, an unknown extension."""
    for verb in OUT_OPTION_VERBS:
        argv = s.argv(verb)
        out = argv[argv.index("--out") + 1]
        name = out.rsplit("/", 1)[1]
        s.add(verb, "--out in a missing folder", _with_out(argv, d(f"no/such/{name}")),
              quick=verb in ("export", "render", "synth", "body"))  # fmt: skip
        _, dot, ext = name.partition(".")
        long = d("x" * 300 + dot + ext)
        s.add(verb, "--out a name of 300 bytes", _with_out(argv, long), quick=verb == "export")
        if verb == "render":  # documented: an existing folder takes PNG frames
            s.add(verb, "--out an existing folder, --force (PNG frames)", (*argv, "--force"), ANY,
                  dirs=(name,), outputs=(f"{name}/frame_*.png",))  # fmt: skip
        elif verb != "synth":
            s.add(verb, "--out an existing folder, --force", (*argv, "--force"), dirs=(name,),
                  quick=verb == "torques")  # fmt: skip
        if verb in BAD_EXTENSIONS:
            s.add(verb, f"--out {BAD_EXTENSIONS[verb]}", _with_out(argv, d(BAD_EXTENSIONS[verb])),
                  quick=verb in ("render", "plot"))  # fmt: skip
    s.add("estimate", "--report in a missing folder", s.argv("estimate", report=d("no/rep.json")), quick=True)
    s.add("keyframes", "--camera-out in a missing folder",
          s.argv("keyframes", ("--camera-out", d("no/guess.json")), camera=None))  # fmt: skip
    s.add("estimate", "--report the same file as --out", s.argv("estimate", report=d("est.npz")))


def force_cases(s: _Suite) -> None:
    """Every writing verb: a first run writes, a second without --force refuses and keeps
    the file byte for byte, a third with --force writes again."""
    extra = {"render frames": ("render", d("frames/"), ("frames/", "frames/frame_*.png")),
             "render gif": ("render", d("r.gif"), ("r.gif",))}  # fmt: skip
    runs: list[tuple[str, str, tuple[str, ...], tuple[str, ...]]] = []
    for verb in OUT_OPTION_VERBS:
        runs.append((verb, verb, s.argv(verb), s.t[verb].outputs))
    for label, (verb, out, outputs) in extra.items():
        runs.append((label, verb, _with_out(s.argv(verb), out), outputs))
    runs.append(("estimate with --report", "estimate", s.argv("estimate", report=d("rep.json")),
                 ("est.npz", "rep.json")))  # fmt: skip
    runs.append(("keyframes with --camera-out", "keyframes",
                 s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None),
                 ("keys.json", "guess.json")))  # fmt: skip
    quick = {"body", "export", "render frames", "synth", "estimate with --report", "torques", "import"}
    for label, verb, argv, outputs in runs:
        steps = (Step(argv, OK, outputs), Step(argv, REFUSE), Step((*argv, "--force"), OK, outputs))
        s.cases.append(Case(verb, f"--force: {label}: write, refuse, overwrite", steps,
                            quick=label in quick, timeout_s=90.0))  # fmt: skip


def multi_output_cases(s: _Suite) -> None:
    """A verb with several outputs refuses before writing any when one of them exists."""
    mine = b"mine, not to be replaced"
    for name in ("video.mp4", "camera.json", "keyframes.json", "truth.npz"):
        s.add("synth", f"s/{name} exists", s.argv("synth"), files=((f"s/{name}", mine),),
              quick=name in ("truth.npz", "keyframes.json"))  # fmt: skip
    s.add("estimate", "--report exists", s.argv("estimate", report=d("rep.json")),
          files=(("rep.json", mine),), quick=True)  # fmt: skip
    s.add("estimate", "--out exists, --report does not", s.argv("estimate", report=d("rep.json")),
          files=(("est.npz", mine),))  # fmt: skip
    s.add("keyframes", "--camera-out exists",
          s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None),
          files=(("guess.json", mine),), quick=True)  # fmt: skip
    frames = _with_out(s.argv("render"), d("frames/"))
    s.add("render", "a frame exists in the output folder", frames,
          files=(("frames/frame_00004.png", mine),), quick=True)  # fmt: skip
    s.add("render", "an unrelated file in the output folder", frames, ANY,
          files=(("frames/notes.txt", mine),), outputs=("frames/frame_*.png",))  # fmt: skip


def odd_name_cases(s: _Suite) -> None:
    """Unicode, spaces and a leading dash in input and output names: all valid."""
    fx = s.fx
    uni = "wälk 走る ✓"
    s.add("info", "a unicode name with spaces", s.argv("info", motion=d(f"{uni}.npz")), OK,
          files=((f"{uni}.npz", fx.read("walk")),), quick=True)  # fmt: skip
    s.add("import", "a unicode BVH name and output name",
          _with_out(s.argv("import", input=d(f"{uni}.bvh")), d(f"{uni}.npz")), OK,
          files=((f"{uni}.bvh", (MOTIONS / "deepmimic_walk.bvh").read_bytes()),),
          outputs=(f"{uni}.npz",), quick=True)  # fmt: skip
    s.add("export", "a name starting with a dash", _with_out(s.argv("export"), d("-out.csv")), OK,
          outputs=("-out.csv",))  # fmt: skip
    s.add("render", "a unicode output name", _with_out(s.argv("render"), d("vidéo 1.mp4")), OK,
          outputs=("vidéo 1.mp4",))  # fmt: skip
    s.add("synth", "a unicode output folder", _with_out(s.argv("synth"), d("sÿnth dir")), OK,
          outputs=tuple(o.replace("s/", "sÿnth dir/") for o in SYNTH_OUTPUTS))  # fmt: skip
    s.add("camera", "a unicode calibration name", s.argv("camera", calib=d("калибровка.toml")), OK,
          files=(("калибровка.toml", POSE2SIM_TOML.read_bytes()),))  # fmt: skip
    s.add("info", "a missing file with a newline in its name", s.argv("info", motion=d("a\nb.npz")), quick=True)


MUTATION_PLAN: tuple[tuple[str, int, tuple[str, ...]], ...] = (
    ("motion", 50, ("info", "export", "torques", "render")),
    ("motion_csv", 20, ("info", "export")),
    ("motion_json", 20, ("info", "export")),
    ("bvh", 50, ("import",)),
    ("amc", 34, ("import",)),
    ("asf", 16, ("import",)),
    ("poses", 50, ("estimate",)),
    ("story", 50, ("interpolate",)),
    ("camera", 50, ("render", "render", "render", "render", "synth")),
    ("toml", 50, ("camera",)),
    ("yaml", 50, ("camera",)),
    ("ica", 50, ("ica isolate", "interpolate", "ica isolate", "ica edit")),
    ("landmarks", 50, ("keyframes",)),
    ("map", 20, ("import",)),
    ("video", 10, ("landmarks",)),
    ("curve", 10, ("ica edit",)),
)
"""(kind, mutations in the full suite, the verbs they go to in turn)."""

SLOW_WHEN_VALID = ("landmarks", "video")
"""Kinds whose mutations, when still valid, run a long fit (left out of the quick subset)."""

MUTATION_SLOT = {"motion": "motion", "motion_csv": "motion", "motion_json": "motion",
                 "bvh": "input", "amc": "input", "asf": "asf", "poses": "keyframes",
                 "story": "story", "camera": "camera", "toml": "calib", "yaml": "calib",
                 "ica": "ica", "landmarks": "landmarks", "map": "map", "video": "video",
                 "curve": "replace"}  # fmt: skip


def _mutation_slots(s: _Suite, kind: str, verb: str, path: str) -> dict[str, str | None]:
    slots: dict[str, str | None] = {MUTATION_SLOT[kind]: _slot_value(MUTATION_SLOT[kind], path)}
    slots.update(_slot_context(s.fx, verb, MUTATION_SLOT[kind], kind))
    if kind == "yaml":
        slots["name"] = None
    if verb == "interpolate" and kind == "ica":
        slots["mode"] = "subspace"
    return slots


def mutation_cases(s: _Suite, per_kind: int | None = None) -> None:
    """Seeded random mutations of every input kind (``per_kind`` each instead of the
    plan's counts when given); each must be refused in one line or run cleanly."""
    for kind, count, verbs in MUTATION_PLAN:
        k = s.k[kind]
        n = count if per_kind is None else min(count, per_kind)
        for i, content in mutations(kind, k.valid, k.style, n):
            verb = verbs[i % len(verbs)]
            name = f"m{i:02d}{k.ext}"
            argv = s.argv(verb, **_mutation_slots(s, kind, verb, d(name)))
            if verb == "export":
                argv = _with_out(argv, d("out.json"))
            outputs = ("out.json",) if verb == "export" else None
            s.add(verb, f"mutated {kind} #{i}", argv, ANY, files=((name, content),),
                  outputs=outputs, quick=i < 2 and kind not in SLOW_WHEN_VALID, timeout_s=90.0)  # fmt: skip


SIGNAL_JOBS: tuple[tuple[str, str, float], ...] = (
    ("render", "mp4", 8.0),
    ("render", "frames", 8.0),
    ("render", "gif", 8.0),
    ("synth", "folder", 6.0),
    ("estimate", "with --report", 8.0),
)
"""(verb, what, the last second a random signal may come)."""


def _signal_job(s: _Suite, verb: str, what: str) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(argv, outputs, folders made first) of a job long enough to be signalled."""
    fx = s.fx
    size = ("--width", "160", "--height", "120")
    if verb == "render":
        out = {"mp4": ("r.mp4",), "frames": ("frames/", "frames/frame_*.png"), "gif": ("r.gif",)}[what]
        argv = _with_out(s.argv("render", size, motion=str(fx.long)), d(out[0]))
        return argv, out, ()
    if verb == "synth":
        return s.argv("synth", size, motion=str(fx.walk)), SYNTH_OUTPUTS, ("s",)
    argv = s.argv("estimate", ("--method", "patent", "--iterations", "2", "--no-self-check"),
                  report=d("rep.json"))  # fmt: skip
    return argv, ("est.npz", "rep.json"), ()


def signal_cases(s: _Suite, random_delays: int = 3) -> None:
    """SIGINT and SIGTERM at seeded random moments, at the first file written, and twice
    in a row, for render (MP4, frames, GIF), synth and estimate."""
    quick = {("render", "mp4", signal.SIGINT), ("render", "mp4", signal.SIGTERM),
             ("synth", "folder", signal.SIGTERM)}  # fmt: skip
    for verb, what, last_s in SIGNAL_JOBS:
        argv, outputs, dirs = _signal_job(s, verb, what)
        for signum in (signal.SIGINT, signal.SIGTERM):
            sig = signal.Signals(signum).name
            rng = random.Random(f"signal:{verb}:{what}:{sig}")
            plans = [SignalPlan(signum, None)]
            plans += [SignalPlan(signum, round(rng.uniform(0.2, last_s), 2)) for _ in range(random_delays)]
            plans.append(SignalPlan(signum, None, second_after_s=round(rng.uniform(0.01, 0.2), 3)))
            for plan in plans:
                when = "at the first file" if plan.delay_s is None else f"after {plan.delay_s} s"
                twice = f", again {plan.second_after_s} s later" if plan.second_after_s else ""
                s.cases.append(Case(verb, f"{sig} {what} {when}{twice}",
                                    (Step(argv, ANY, outputs),), dirs=dirs, signal=plan,
                                    quick=(verb, what, signum) in quick and plan.delay_s is None
                                    and plan.second_after_s is None, timeout_s=60.0,
                                    fresh=True))  # fmt: skip


def all_cases(fx: Fixtures, mutations_per_kind: int | None = None,
              random_signal_delays: int = 3) -> list[Case]:  # fmt: skip
    """Every case of the full suite, in a fixed order (names unique per verb)."""
    s = _Suite(fx)
    for make in (control_cases, generic_cases, numeric_cases, crafted_motion_cases,
                 crafted_bvh_cases, crafted_acclaim_cases, crafted_keyframe_cases,
                 crafted_story_cases, crafted_camera_cases, crafted_calibration_cases,
                 crafted_ica_cases, crafted_landmark_cases, misc_cases, output_path_cases,
                 force_cases, multi_output_cases, odd_name_cases):  # fmt: skip
        make(s)
    mutation_cases(s, mutations_per_kind)
    signal_cases(s, random_signal_delays)
    ids = [c.case_id for c in s.cases]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate case names: {dup[:5]}")
    return s.cases


def quick_cases(fx: Fixtures) -> list[Case]:
    """The quick subset: a few representative cases per class and verb."""
    return [c for c in all_cases(fx, mutations_per_kind=2, random_signal_delays=0) if c.quick]
