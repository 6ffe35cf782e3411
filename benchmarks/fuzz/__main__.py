"""Fuzz the command line's promise: one-line errors, exit codes, atomic outputs, --force,
and clean interrupts (the cases and the rules: :mod:`benchmarks.fuzz`).

Every case runs ``hitogata`` as a subprocess, in a scratch folder of its own, with a
timeout, two at a time. Prints one row per verb: the cases, the clean ones and the count
of each failure class; ``--json OUT`` writes every failing case (verb, argv, class,
stderr tail).

Run from the repository root::

    python -m benchmarks.fuzz                  # the whole suite
    python -m benchmarks.fuzz --quick          # the subset tests/hitogata/test_fuzz.py runs
    python -m benchmarks.fuzz --verb render --json /tmp/fuzz_render.json
    python -m benchmarks.fuzz --name "Frame Time"  # the cases whose name holds this

``hitogata view`` runs under an Xvfb display when Xvfb is on PATH.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from benchmarks.fuzz.fixtures import build_fixtures
from benchmarks.fuzz.rules import CLASS_HELP, CLASSES, Case, StepResult, snapshot
from benchmarks.fuzz.runner import Zygote, run_case, wipe, xvfb
from benchmarks.fuzz.suite import all_cases, quick_cases

SHORT = {
    "traceback": "trace",
    "exit0-should-refuse": "exit0",
    "wrong-exit-code": "code",
    "multi-line-stderr": "lines",
    "python-warning": "warn",
    "leftover-files": "left",
    "overwrote-without-force": "overw",
    "hang": "hang",
    "signal-leftover": "sigleft",
    "signal-wrong-exit": "sigexit",
    "valid-refused": "refused",
    "missing-output": "missing",
}


def case_classes(results: Sequence[StepResult]) -> list[str]:
    """The classes a case broke, over all its steps, most serious first."""
    found = {c for r in results for c in r.classes}
    return [c for c in CLASSES if c in found]


def failure_record(case: Case, results: Sequence[StepResult]) -> dict:
    """The JSON entry of a failing case: its first failing step's argv, classes, exit
    code and the tail of its stderr."""
    step = next(r for r in results if r.classes)
    return {
        "verb": case.verb,
        "case": case.name,
        "argv": ["hitogata", *step.argv],
        "class": step.classes[0],
        "classes": case_classes(results),
        "step": results.index(step) + 1,
        "rc": step.rc,
        "detail": step.detail,
        "seconds": round(sum(r.seconds for r in results), 2),
        "stderr_tail": step.stderr[-1500:],
        "signal": None if case.signal is None else {
            "signum": case.signal.signum,
            "delay_s": case.signal.delay_s,
            "second_after_s": case.signal.second_after_s,
        },
    }  # fmt: skip


def table(outcomes: Sequence[tuple[Case, list[StepResult]]]) -> str:
    """Per verb: cases, clean cases and the cases of each failure class."""
    rows: dict[str, Counter] = {}
    for case, results in outcomes:
        row = rows.setdefault(case.verb, Counter())
        row["cases"] += 1
        classes = case_classes(results)
        row["clean"] += not classes
        for c in classes:
            row[c] += 1
    total = sum(rows.values(), Counter())
    head = ["verb", "cases", "clean", *(SHORT[c] for c in CLASSES)]
    lines = [head]
    for verb in sorted(rows):
        lines.append([verb, *(str(rows[verb][k]) for k in ("cases", "clean", *CLASSES))])
    lines.append(["total", *(str(total[k]) for k in ("cases", "clean", *CLASSES))])
    widths = [max(len(r[i]) for r in lines) for i in range(len(head))]
    text = [
        "  ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(r, widths)))
        for r in lines
    ]
    text.insert(1, "-" * len(text[0]))
    text.insert(len(text) - 1, "-" * len(text[0]))
    legend = [f"  {SHORT[c]:8} {c}: {CLASS_HELP[c]}" for c in CLASSES]
    return "\n".join([*text, "", "classes (a case counts once in each it shows):", *legend])


def run_all(cases: Sequence[Case], root: Path, jobs: int, display: str | None,
            fork: bool = True, progress: bool = True) -> list[tuple[Case, list[StepResult]]]:  # fmt: skip
    """Run ``cases`` ``jobs`` at a time (each in its own folder under ``root``, removed
    afterwards; forked from a :class:`Zygote` per worker unless ``fork`` is False);
    returns them in order with their results."""
    results: dict[int, list[StepResult]] = {}
    local = threading.local()
    zygotes: list[Zygote] = []
    lock = threading.Lock()

    def zygote() -> Zygote | None:
        if not fork:
            return None
        if getattr(local, "zygote", None) is None:
            local.zygote = Zygote()
            with lock:
                zygotes.append(local.zygote)
        return local.zygote

    def one(i: int) -> list[StepResult]:
        workdir = root / f"case{i:05d}"
        try:
            return run_case(cases[i], workdir, display, zygote())
        finally:
            wipe(workdir)

    start = time.perf_counter()
    pool = ThreadPoolExecutor(max_workers=jobs)
    try:
        futures = {pool.submit(one, i): i for i in range(len(cases))}
        for n, future in enumerate(as_completed(futures), 1):
            i = futures[future]
            results[i] = future.result()
            classes = case_classes(results[i])
            if progress and (classes or n % 50 == 0):
                mark = ", ".join(classes) if classes else "ok"
                print(f"[{n}/{len(cases)} {time.perf_counter() - start:6.0f} s] "
                      f"{cases[i].case_id}: {mark}", file=sys.stderr, flush=True)  # fmt: skip
    finally:
        pool.shutdown(wait=True, cancel_futures=True)  # interrupted: finish the running ones only
        for z in zygotes:
            z.close()
    return [(cases[i], results[i]) for i in range(len(cases))]


def select(cases: Sequence[Case], verb: str | None, name: str | None) -> list[Case]:
    """The cases of ``verb`` (``ica`` takes every ica sub-verb) whose name holds ``name``."""
    out = list(cases)
    if verb:
        out = [c for c in out if c.verb == verb or c.verb.split()[0] == verb]
    if name:
        out = [c for c in out if name.lower() in c.name.lower()]
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.fuzz",
                                     description=__doc__.split("\n\n")[0])  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="only the quick subset")
    parser.add_argument("--json", type=Path, help="write the failing cases here")
    parser.add_argument("--verb", help="only this verb's cases (ica: every ica sub-verb)")
    parser.add_argument("--name", help="only cases whose name holds this (case-insensitive)")
    parser.add_argument("--jobs", type=int, default=2, help="cases at a time (default 2)")
    parser.add_argument("--exec", action="store_true",
                        help="start every case in a fresh interpreter (exact, about 4x slower; "
                        "by default only signal cases and controls do, the rest are forked "
                        "from a process that has imported hitogata)")  # fmt: skip
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument("--slowest", type=int, default=10, help="print the N slowest cases (10)")
    args = parser.parse_args(argv)
    os.environ.setdefault("MUJOCO_GL", "egl")
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # clean up the scratch folders
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="hitogata-fuzz-") as tmp:
        root = Path(tmp)
        (root / "fixtures").mkdir()
        fx = build_fixtures(root / "fixtures")
        cases = select(quick_cases(fx) if args.quick else all_cases(fx), args.verb, args.name)
        if args.list:
            for c in cases:
                print(f"{c.case_id}  [{' | '.join(' '.join(s.argv) for s in c.steps)}]")
            return 0
        print(f"{len(cases)} cases; fixtures in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
        inputs = snapshot(fx.root)
        with xvfb() as display:
            outcomes = run_all(cases, root, args.jobs, display, fork=not args.exec)
        changed = sorted(k for k, v in inputs.items() if snapshot(fx.root).get(k) != v)
    elapsed = time.perf_counter() - t0
    print(table(outcomes))
    print(f"\n{len(outcomes)} cases in {elapsed:.0f} s ({args.jobs} at a time)")
    slowest = sorted(outcomes, key=lambda o: -sum(r.seconds for r in o[1]))[: args.slowest]
    if slowest:
        print("slowest cases:")
        for case, results in slowest:
            print(f"  {sum(r.seconds for r in results):6.1f} s  {case.case_id}")
    if changed:
        print(f"the shared inputs were changed: {', '.join(changed)}")
    failing = [failure_record(c, r) for c, r in outcomes if case_classes(r)]
    if args.json:
        args.json.write_text(json.dumps({"seconds": round(elapsed, 1), "cases": len(outcomes),
                                         "failing": failing}, indent=1, ensure_ascii=False) + "\n")  # fmt: skip
        print(f"wrote {args.json}: {len(failing)} failing cases")
    return 1 if failing or changed else 0


if __name__ == "__main__":
    sys.exit(main())
