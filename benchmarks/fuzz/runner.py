"""Running a case as subprocesses and judging every step (:func:`run_case`).

Each command runs in the case's scratch folder, in a session of its own under
:data:`MEMORY_LIMIT_KB`, with a timeout; a signal case is signalled as its
:class:`~benchmarks.fuzz.rules.SignalPlan` says (SIGINT to the process group, as a
terminal's Ctrl-C, SIGTERM to the process), and whatever is left of the process group is
killed. Commands are forked from a :class:`Zygote` (a process with hitogata imported)
unless the case must start a fresh interpreter.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

from benchmarks.fuzz.paths import REPO
from benchmarks.fuzz.rules import (
    SCRATCH,
    TEMP_NAME,
    Case,
    Run,
    SignalPlan,
    StepResult,
    _ordered,
    classify,
    classify_signal,
    snapshot,
)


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
        code = "import benchmarks.fuzz.runner as f; f.zygote_serve()"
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


@contextlib.contextmanager
def xvfb() -> Iterator[str | None]:
    """An Xvfb display, ``":N"``, while the body runs: for ``hitogata view`` (None without
    Xvfb on PATH, or when it reports no display number)."""
    if shutil.which("Xvfb") is None:
        yield None
        return
    read_fd, write_fd = os.pipe()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
        pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as f:
            number = f.readline().strip()
        yield f":{number}" if number else None
    finally:
        proc.terminate()
        proc.wait(timeout=10)
