"""Motion from synthetic video, by a protocol that cannot flatter itself.

Every row renders a synthetic video of a known motion at 320x240 (``hitogata synth``'s
textured body), takes keyframes every K frames from the truth (optionally noisy),
estimates every other frame and scores the estimate against the truth on the
non-keyframes. Methods: ``spline`` (the initial estimate), ``patent`` (the default: the
refinement with its self-check; ``patent-whole`` in the table is the same run's
refinement taken whole, before the self-check's blends, with the time it took alone),
``luminance`` (alpha = 0), and any of them with ``-free`` (free keys, noisy rows only).

Motions (``--motions``, comma-separated; a group name picks its members) are those of
:mod:`benchmarks.cases`: the groups ``clips`` (every clip in tests/data/motions),
``variants`` (the clips mirrored, reversed, retimed or seen from another view, written
``CLIP~VARIANT``) and ``unseen`` (procedural motions of kinds no clip contains: spin,
cartwheel, punch, kick, jump).

The protocol:

- **Which motions chose the defaults.** ``TUNED`` (walk and run) are the clips every
  default of the estimator was chosen on; their variants count as tuned too. The
  summary gives the figures of tuned and held-out rows apart, and only the held-out
  ones are evidence.
- **Leave one clip out.** With ``--candidates`` (a JSON list of settings), every row is
  estimated with every candidate; then, for each clip family (a clip and its
  variants), the candidate with the best mean ratio on all *other* families is chosen
  and that family is reported with it: no family's figure comes from settings chosen on
  it.
- Per row: the ratio patent / spline of the mean hinge error (the hinges only: each
  cell also keeps the joint error ``mpjpe_mm`` and the root's orientation error
  ``root_deg``, which the ratio does not see; the 720-degree spin's spline was 26
  degrees off at the root every 15 frames while its hinges were within 0.26), and the
  self-check's figures (spline and refined at the held-out keyframes). The summary
  gives the worst and the mean ratio, the mean at every 15 frames with 3 deg of noise,
  the correlation between the self-check's refined figure and the true error over the
  rows, and how often the self-check's verdict (refined below spline or not) agrees
  with the truth.

Run from the repository root:

    python -m benchmarks.synthetic_video --motions walk --every 15 --noise 3   # one row
    python -m benchmarks.synthetic_video --motions clips,variants,unseen --jobs 2 --json all.json
    python -m benchmarks.synthetic_video --motions unseen --every 15 --noise 3
    python -m benchmarks.synthetic_video --summary a.json,b.json   # the tables again from JSONs
    python -m benchmarks.synthetic_video --motions clips,variants --shard 0/2 --json a.json &
    python -m benchmarks.synthetic_video --motions clips,variants --shard 1/2 --json b.json

Rows run the goal case (every 15, 3 deg) first for every motion; ``--resume`` skips the
rows that JSON files already hold. The committed grid is
``benchmarks/results/synthetic_video.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from benchmarks.cases import TUNED, UNSEEN, expand, family, synthetic_case
from estimation import evaluate_qpos
from estimation.refine import EstimateSettings, LandmarkTargets, estimate_motion
from estimation.synthetic import LIGHTINGS, synthetic_landmarks

FREE = "-free"
WHOLE = "-whole"  # the refinement before the self-check's blends (same run)


def run_case(spec: str, every: int, noise: float, methods: list[str], settings: dict,
             seed: int, landmarks_px: float | None = None,
             size: tuple[int, int] = (320, 240), lighting: str = "lit") -> dict:  # fmt: skip
    """One row: synthesise (at ``size``, lit as ``lighting`` says), estimate with every
    method, score.

    With ``landmarks_px`` the estimate also gets 2D landmarks made from the true joints
    with that much noise (:func:`~estimation.synthetic.synth.synthetic_landmarks`): an ideal pose
    model, the landmark term's best case.
    """
    c = synthetic_case(spec, every, noise, seed, size, lighting)
    motion, body, cam, frames, fps, poses = c.motion, c.body, c.camera, c.frames, c.fps, c.poses
    truth = np.asarray(motion.qpos)
    visibility = c.synth.visibility
    row = {"motion": spec, "family": family(spec), "tuned": family(spec) in TUNED,
           "frames": motion.n_frames, "every": every, "noise_deg": noise}  # fmt: skip
    targets = None
    if landmarks_px is not None:
        lm, conf = synthetic_landmarks(cam, body, truth, landmarks_px, seed=seed + 11)
        targets = LandmarkTargets.from_landmarks(lm, conf, EstimateSettings().landmark_sigma)
        row["landmarks_px"] = landmarks_px
    if size != (320, 240):
        row["size"] = f"{size[0]}x{size[1]}"
    if lighting != "lit":
        row["lighting"] = lighting
    for method in methods:
        name = method
        free = method.endswith(FREE)
        if free:
            if noise == 0:
                continue  # clean keyframes: nothing to correct
            method = method[: -len(FREE)]
        s = EstimateSettings(**{"method": method, "free_keys": free, **settings})
        t0 = time.perf_counter()
        est = estimate_motion(body, cam, frames, poses.frames, poses.qpos, fps, s,
                              landmarks=targets if method != "spline" else None)  # fmt: skip
        sec = time.perf_counter() - t0
        m = evaluate_qpos(est.qpos, truth, poses.frames, visibility, body)
        cell = {"hinge_deg": m.hinge_deg, "s_per_frame": sec / motion.n_frames,
                "occluded_deg": m.occluded_deg, "mpjpe_mm": m.mpjpe_mm,
                "root_deg": m.root_deg}  # fmt: skip
        if est.self_check is not None:
            sc = est.self_check
            cell["check"] = {"held_out": sc.held_out, "folds": sc.folds,
                             "spline_deg": sc.spline_deg, "refined_deg": sc.refined_deg,
                             "whole_deg": sc.whole_deg, "weights": sc.weights(),
                             "vetoed": sc.vetoed}  # fmt: skip
            # the refinement taken whole, before the check's blends, and its own time
            w = evaluate_qpos(est.refined_qpos, truth, poses.frames, visibility, body)
            row[name + WHOLE] = {"hinge_deg": w.hinge_deg, "occluded_deg": w.occluded_deg,
                                 "mpjpe_mm": w.mpjpe_mm, "root_deg": w.root_deg,
                                 "s_per_frame": est.refine_seconds / motion.n_frames}  # fmt: skip
        row[name] = cell
    if "spline" in row and "patent" in row:
        row["ratio"] = row["patent"]["hinge_deg"] / row["spline"]["hinge_deg"]
    return row


def _unseen(r: dict) -> bool:
    return r["family"] in {u.split("~")[0] for u in UNSEEN}


def _row_order(r: dict) -> tuple:
    """Tuned clips first, then held-out ones, then the unseen; by spacing and noise."""
    kind = 0 if r["tuned"] else (2 if _unseen(r) else 1)
    return (kind, r["motion"], r["every"], r["noise_deg"])


def _row_key(r: dict) -> tuple:
    """What makes a row: motion, spacing, noise (and its own settings, where a file
    holds rows of several)."""
    return (r["motion"], r["every"], r["noise_deg"],
            json.dumps(r.get("settings"), sort_keys=True))  # fmt: skip


def _methods(rows: list[dict]) -> list[str]:
    """The methods rows hold, in order (for files that do not list them)."""
    out: dict[str, None] = {}
    for r in rows:
        for k, v in r.items():
            if isinstance(v, dict) and "hinge_deg" in v and not k.endswith(WHOLE):
                out[k] = None
    return list(out)


def _case_line(r: dict) -> str:
    parts = [f"{r['motion']} every {r['every']} noise {r['noise_deg']:g}:"]
    for k, v in r.items():
        if isinstance(v, dict) and "hinge_deg" in v:
            parts.append(f"{k} {v['hinge_deg']:.2f}")
    if "ratio" in r:
        parts.append(f"ratio {r['ratio']:.2f}")
    return " ".join(parts)


def leave_one_family_out(rows_by_candidate: list[list[dict]]) -> list[dict]:
    """Per family, the rows of the candidate that did best (mean ratio) on the others."""
    families = sorted({r["family"] for r in rows_by_candidate[0]})
    out = []
    for fam in families:
        scores = [np.mean([r["ratio"] for r in rows if r["family"] != fam and "ratio" in r])
                  for rows in rows_by_candidate]  # fmt: skip
        best = int(np.argmin(scores))
        out += [{**r, "candidate": best} for r in rows_by_candidate[best] if r["family"] == fam]
    return out


def summary(rows: list[dict], methods: list[str]) -> str:
    """The table and the summary lines (markdown)."""
    lines = []
    head = ["motion", "frames", "every", "noise", *[f"{m} deg" for m in methods], "ratio",
            "whole deg", "check spline", "check refined", "s/frame", "no-check s/frame"]  # fmt: skip
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in rows:
        p = r.get("patent", {})
        c = p.get("check")
        nc = r.get("patent" + WHOLE, {})
        mark = f" [{r['code']}]" if r.get("code") else ""  # rows of another version (merged)
        if "settings" in r:  # a file of rows with settings of their own
            mark += " " + json.dumps(r["settings"], separators=(",", ":"))
        cells = [r["motion"] + (" (tuned)" if r["tuned"] else "") + mark, str(r["frames"]),
                 str(r["every"]), f"{r['noise_deg']:g}",
                 *[f"{r[m]['hinge_deg']:.2f}" if m in r else "-" for m in methods],
                 f"{r['ratio']:.2f}" if "ratio" in r else "-",
                 f"{nc['hinge_deg']:.2f}" if nc else "-",
                 f"{c['spline_deg']:.2f}" if c else "-", f"{c['refined_deg']:.2f}" if c else "-",
                 f"{p['s_per_frame']:.2f}" if p else "-",
                 f"{nc['s_per_frame']:.2f}" if nc else "-"]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    for label, sel in (("held-out", [r for r in rows if not r["tuned"]]),
                       ("of which motions no clip contains", [r for r in rows if _unseen(r)]),
                       ("tuned (walk, run and their variants)", [r for r in rows if r["tuned"]]),
                       ("all", rows)):  # fmt: skip
        rat = np.array([r["ratio"] for r in sel if "ratio" in r])
        if not len(rat):
            continue
        goal = np.array([r["ratio"] for r in sel if "ratio" in r and r["every"] == 15
                         and r["noise_deg"] == 3])  # fmt: skip
        txt = (
            f"{label}: {len(rat)} rows, ratio patent/spline worst {rat.max():.3f}, "
            f"mean {rat.mean():.3f}, rows above 1.0: {(rat > 1.0 + 1e-9).sum()}"
        )
        if len(goal):
            txt += f"; every 15 noise 3: mean {goal.mean():.3f} over {len(goal)} rows"
        lines.append(txt)
    checked = [r for r in rows if "patent" in r and r["patent"].get("check")]
    if len(checked) >= 3:
        pred = np.array([r["patent"]["check"]["refined_deg"] for r in checked])
        true = np.array([r["patent"]["hinge_deg"] for r in checked])
        corr = float(np.corrcoef(pred, true)[0, 1])
        lines.append(f"self-check: correlation of its refined figure with the true error "
                     f"{corr:.3f} over {len(checked)} rows")  # fmt: skip
        whole = "patent" + WHOLE
        judged = [r for r in checked if "spline" in r and whole in r]
        if judged:
            agree = [(r["patent"]["check"]["refined_deg"] < r["patent"]["check"]["spline_deg"])
                     == (r[whole]["hinge_deg"] < r["spline"]["hinge_deg"]) for r in judged]  # fmt: skip
            lines.append(f"self-check verdict (refinement better than the spline or not) agrees "
                         f"with the truth (the refinement taken whole) in {sum(agree)} of "
                         f"{len(judged)} rows")  # fmt: skip
            best = [r["patent"]["hinge_deg"] <= min(r[whole]["hinge_deg"], r["spline"]["hinge_deg"])
                    * 1.02 for r in judged]  # fmt: skip
            lines.append(f"the checked estimate is within 2 % of the better of spline and "
                         f"whole refinement in {sum(best)} of {len(judged)} rows")  # fmt: skip
    return "\n".join(lines)


def _document(methods: list[str], candidates: list[dict],
              rows_by_candidate: list[list[dict]], seconds: float) -> dict:  # fmt: skip
    """The JSON file: the rows (with several candidates, each family's chosen one's) and,
    with several candidates, every candidate's rows."""
    doc = {"methods": methods, "candidates": candidates,
           "rows": rows_by_candidate[0] if len(candidates) == 1
           else leave_one_family_out(rows_by_candidate)}  # fmt: skip
    if len(candidates) > 1:
        doc["all"] = rows_by_candidate
    doc["seconds"] = seconds
    return doc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m benchmarks.synthetic_video", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    ap.add_argument("--motions", default="clips",
                    help="comma-separated motions or groups (clips, variants, unseen)")  # fmt: skip
    ap.add_argument("--every", default="10,15,30", help="keyframe spacings (default 10,15,30)")
    ap.add_argument("--noise", default="0,3", help="keyframe noise levels, deg (default 0,3)")
    ap.add_argument("--methods", default="spline,patent")
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    ap.add_argument("--candidates", help="JSON list of settings: leave one clip family out")
    ap.add_argument("--jobs", type=int, default=1, help="rows estimated at once")
    ap.add_argument("--json", help="write the rows here (rewritten after every row)")
    ap.add_argument("--summary", help="print the tables of JSON files written before "
                    "(comma-separated), run nothing")  # fmt: skip
    ap.add_argument("--shard", help="I/N: run every N-th row from the I-th (several processes)")
    ap.add_argument("--resume", help="JSON files of rows already done (comma-separated): "
                    "those rows are not run again, and are kept in the output")  # fmt: skip
    ap.add_argument("--landmarks", type=float, metavar="PX",
                    help="give the estimate 2D landmarks of the true joints with PX pixels "
                    "of noise (an ideal pose model)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--lighting", default="lit", choices=LIGHTINGS,
                    help="how the synthetic videos are lit (estimation.synthetic.LIGHTINGS)")
    ap.add_argument("--size", default="320x240", help="WxH of the synthetic videos "
                    "(default 320x240; the settings' pixel figures stay as given)")  # fmt: skip
    args = ap.parse_args(argv)
    methods = args.methods.split(",")
    if args.summary:
        docs = [json.loads(Path(p).read_text()) for p in args.summary.split(",")]
        rows = {_row_key(r): r for d in docs for r in d["rows"]}
        shown = docs[0].get("methods") or _methods(list(rows.values()))
        print(summary(sorted(rows.values(), key=_row_order), shown))
        return 0
    try:
        size = tuple(int(v) for v in args.size.lower().split("x"))
    except ValueError:
        size = ()
    if len(size) != 2 or min(size) < 16:
        raise SystemExit(f"--size must be WxH, e.g. 640x480: {args.size!r}")
    candidates = json.loads(args.candidates) if args.candidates else [json.loads(args.settings)]
    grid = [(int(k), float(s)) for k in args.every.split(",") for s in args.noise.split(",")]
    # the goal case first, so that a run cut short still has it for every motion
    grid.sort(key=lambda g: (g != (15, 3.0), g))
    cases = [(spec, k, s) for k, s in grid for spec in expand(args.motions)]
    if args.shard:
        i, n = (int(x) for x in args.shard.split("/"))
        cases = cases[i::n]
    done: list[dict] = []
    if args.resume:
        done = [r for p in args.resume.split(",") if Path(p).exists()
                for r in json.loads(Path(p).read_text())["rows"]]  # fmt: skip
        have = {(r["motion"], r["every"], r["noise_deg"]) for r in done}
        cases = [c for c in cases if c not in have]
    rows_by_candidate: list[list[dict]] = [list(done) for _ in candidates]
    jobs = [(ci, c) for ci in range(len(candidates)) for c in cases]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(run_case, spec, k, s, methods, candidates[ci], args.seed,
                               args.landmarks, size, args.lighting)
                   for ci, (spec, k, s) in jobs]  # fmt: skip
        for (ci, _), fut in zip(jobs, futures):
            row = fut.result()
            rows_by_candidate[ci].append(row)
            print(_case_line(row), file=sys.stderr, flush=True)
            if args.json:
                doc = _document(methods, candidates, rows_by_candidate, time.perf_counter() - t0)
                Path(args.json).write_text(json.dumps(doc))
    rows = rows_by_candidate[0] if len(candidates) == 1 else leave_one_family_out(rows_by_candidate)
    print(f"defaults chosen on: {', '.join(TUNED)} (rows marked tuned); every other row is "
          "held out" + (", and each family is reported with the candidate chosen on the others"
                        if len(candidates) > 1 else ""))  # fmt: skip
    print(summary(rows, methods))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
