"""Benchmark of motion from video, by a protocol that cannot flatter itself.

Every row renders a synthetic video of a known motion at 320x240 (``hitogata synth``'s
textured body), takes keyframes every K frames from the truth (optionally noisy),
estimates every other frame and scores the estimate against the truth on the
non-keyframes. Methods: ``spline`` (the initial estimate), ``patent`` (the default: the
refinement with its self-check; ``patent-whole`` in the table is the same run's
refinement taken whole, before the self-check's blends, with the time it took alone),
``luminance`` (alpha = 0), and any of them with ``-free`` (free keys, noisy rows only).

Motions (``--motions``, comma-separated; a group name picks its members):

- ``clips``: every clip in tests/data/motions: walk (deepmimic_walk, one cycle closed and
  tiled 3 times on a treadmill, 115 frames), run (deepmimic_run tiled 4 times, 97),
  cmu (cmu_playground at 30 fps, frames 120-269), mixamo (mixamo_walk, 69), mocapbank
  (mocapbank_sample, frames 0-149).
- ``variants``: the clips changed as ``hitogata synth`` can change them: ``~mirror``
  (left and right swapped), ``~reverse`` (time-reversed), ``~speed1.5`` / ``~speed0.7``
  (played faster or slower at the same frame rate), ``~front``, ``~side``, ``~back``,
  ``~high`` (other camera views; the default is a three-quarter view from the front
  left). Written ``CLIP~VARIANT[~VARIANT]``; the group is ``VARIANTS``, one variant of
  each kind.
- ``unseen``: procedural motions of kinds no clip contains
  (:mod:`estimation.synthetic.procedural`): spin (720 degrees), cartwheel, punch, kick, jump.

The protocol:

- **Which motions chose the defaults.** ``TUNED`` (walk and run) are the clips every
  default of the estimator was chosen on, in this and earlier sessions; their variants
  count as tuned too. The summary gives the figures of tuned and held-out rows apart,
  and only the held-out ones are evidence.
- **Leave one clip out.** With ``--candidates`` (a JSON list of settings), every row is
  estimated with every candidate; then, for each clip family (a clip and its
  variants), the candidate with the best mean ratio on all *other* families is chosen
  and that family is reported with it: no family's figure comes from settings chosen on
  it.
- Per row: the ratio patent / spline of the mean hinge error (the hinges only: each
  cell also keeps the joint error ``mpjpe_mm`` and the root's orientation error
  ``root_deg``, which the ratio does not see; the 720-degree spin's spline was 26
  degrees off at the root every 15 frames while its hinges were within 0.26), and the self-check's
  figures (spline and refined at the held-out keyframes). The summary gives the worst
  and the mean ratio, the mean at every 15 frames with 3 deg of noise, the correlation
  between the self-check's refined figure and the true error over the rows, and how
  often the self-check's verdict (refined below spline or not) agrees with the truth.

    python benchmarks/estimation.py --motions walk --every 15 --noise 3   # one row
    python benchmarks/estimation.py --motions clips,variants,unseen --jobs 2 --json all.json
    python benchmarks/estimation.py --motions unseen --every 15 --noise 3
    python benchmarks/estimation.py --summary a.json,b.json   # the tables again from JSONs
    python benchmarks/estimation.py --motions clips,variants --shard 0/2 --json a.json &
    python benchmarks/estimation.py --motions clips,variants --shard 1/2 --json b.json

Rows run the goal case (every 15, 3 deg) first for every motion; ``--resume`` skips the
rows that JSON files already hold.
"""

from __future__ import annotations

import argparse
import copy
import itertools
import json
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

os.environ.setdefault("MUJOCO_GL", "egl")
# this script is named like the package it measures: keep its folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from bodymodel.body import Body, get_body  # noqa: E402
from bodymodel.camera.pinhole import Camera  # noqa: E402
from bodymodel.formats.retarget import import_motion  # noqa: E402
from bodymodel.motion import Motion  # noqa: E402
from bodymodel.poses import PoseSet, load_poses  # noqa: E402
from bodymodel.skeleton import LINK_NAMES  # noqa: E402
from bodymodel.variants import mirror, retime, reverse  # noqa: E402
from bodymodel.video import VideoReader  # noqa: E402
from estimation.evaluate import evaluate_qpos  # noqa: E402
from estimation.refine.optimizer import EstimateSettings, estimate_motion  # noqa: E402
from estimation.refine.self_check import (  # noqa: E402
    choose_weight,
    held_out_folds,
    trust_units,
    unit_channels,
    vetoed,
)
from estimation.refine.terms.landmark import LandmarkTargets  # noqa: E402
from estimation.synthetic.procedural import PROCEDURAL  # noqa: E402
from estimation.synthetic.synth import (  # noqa: E402
    LIGHTINGS,
    VIEWS,
    SynthResult,
    framing_camera,
    synthesise,
    synthetic_landmarks,
)

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "motions"
CLIPS = ("walk", "run", "cmu", "mixamo", "mocapbank")
TUNED = ("walk", "run")
VARIANTS = ("walk~mirror", "run~reverse", "cmu~high", "mixamo~speed1.5", "mixamo~side",
            "mocapbank~front")  # fmt: skip
UNSEEN = ("spin", "cartwheel~front", "punch", "kick", "jump")
GROUPS = {"clips": CLIPS, "variants": VARIANTS, "unseen": UNSEEN}
FREE = "-free"
WHOLE = "-whole"  # the refinement before the self-check's blends (same run)


def tile_cycle(motion: Motion, copies: int, treadmill: bool = True) -> Motion:
    """A looping cycle closed (its end drift spread linearly) and repeated ``copies`` times.

    With ``treadmill`` the root's mean horizontal velocity is taken out (a treadmill):
    accelerations, and so the torques, are unchanged, and a fixed camera can frame the
    body closely (a 12 m run framed whole leaves the runner 24 pixels tall at 320x240).
    """
    q = np.array(motion.qpos)
    n = len(q)
    s = (np.arange(n) / (n - 1))[:, None]
    closed = q.copy()
    closed[:, 7:] += s * (q[0, 7:] - q[-1, 7:])
    closed[:, 2] += s[:, 0] * (q[0, 2] - q[-1, 2])
    rots = Rotation.from_quat(q[:, 3:7], scalar_first=True)
    fix = (rots[-1].inv() * rots[0]).as_rotvec()
    closed[:, 3:7] = (rots * Rotation.from_rotvec(s * fix)).as_quat(scalar_first=True)
    step = q[-1, 0:2] - q[0, 0:2]
    if treadmill:
        closed[:, 0:2] -= s * step
        step = np.zeros(2)
    parts = []
    for i in range(copies):
        c = closed[:-1].copy()
        c[:, 0:2] += i * step
        parts.append(c)
    last = closed[-1:].copy()
    last[:, 0:2] += (copies - 1) * step
    return Motion.from_qpos(np.vstack([*parts, last]), motion.fps, motion.body)


def base_clip(name: str) -> Motion:
    """One of ``CLIPS`` or ``UNSEEN`` as a motion."""
    if name in PROCEDURAL:
        return PROCEDURAL[name]()
    if name == "walk":
        return tile_cycle(import_motion(DATA / "deepmimic_walk.bvh").motion, 3)
    if name == "run":
        return tile_cycle(import_motion(DATA / "deepmimic_run.bvh").motion, 4)
    if name == "cmu":
        m = import_motion(DATA / "cmu_playground.amc", asf=DATA / "cmu_playground.asf", fps=30)
        return m.motion.frames(120, 270)
    if name == "mixamo":
        return import_motion(DATA / "mixamo_walk.bvh").motion
    if name == "mocapbank":
        return import_motion(DATA / "mocapbank_sample.bvh").motion.frames(0, 150)
    raise SystemExit(f"unknown motion {name!r}: use {', '.join(CLIPS + UNSEEN)} or a group")


def make_motion(spec: str) -> tuple[Motion, str | None]:
    """``CLIP~VARIANT~...`` as ``(motion, view)``: the view is None for the default."""
    name, *changes = spec.split("~")
    motion = base_clip(name)
    view = None
    for c in changes:
        if c == "mirror":
            motion = mirror(motion)
        elif c == "reverse":
            motion = reverse(motion)
        elif c.startswith("speed"):
            motion = retime(motion, float(c[5:]))
        elif c in VIEWS:
            view = c
        else:
            raise SystemExit(f"unknown variant {c!r} in {spec!r}")
    return motion, view


def family(spec: str) -> str:
    return spec.split("~")[0]


def expand(names: str) -> list[str]:
    out: list[str] = []
    for n in names.split(","):
        out += list(GROUPS.get(n, (n,)))
    return out


@dataclass(frozen=True)
class SyntheticCase:
    """A benchmark motion rendered as ``hitogata synth`` renders it, read back.

    Attributes:
        motion: the true motion.
        body: its body.
        camera: the video's camera.
        frames: (F, H, W) float32 luminance of the video.
        fps: its frame rate.
        poses: the keyframes (every K frames, with their noise).
        synth: what :func:`~estimation.synthetic.synth.synthesise` wrote (its visibility is used).
    """

    motion: Motion
    body: Body
    camera: Camera
    frames: np.ndarray
    fps: float
    poses: PoseSet
    synth: SynthResult


def synthetic_case(spec: str, every: int, noise: float, seed: int,
                   size: tuple[int, int] = (320, 240), lighting: str = "lit") -> SyntheticCase:  # fmt: skip
    """Render ``spec`` (a motion of :func:`make_motion`) at ``size`` (width, height;
    320x240 by default) with keyframes every ``every`` frames and ``noise`` deg of
    keyframe noise, lit as ``lighting`` says (:data:`estimation.synthetic.synth.LIGHTINGS`), and
    read it back."""
    motion, view = make_motion(spec)
    body = get_body(motion.body)
    w, h = size
    cam = framing_camera(motion, w, h, *VIEWS[view]) if view else None
    with tempfile.TemporaryDirectory() as tmp:
        res = synthesise(motion, tmp, every=every, noise_deg=noise, width=w, height=h,
                         camera=cam, seed=seed, lighting=lighting)  # fmt: skip
        with VideoReader(res.video) as v:
            frames, fps = v.read(), v.fps
        cam = Camera.load(res.camera)
        poses = load_poses(res.keyframes)
    return SyntheticCase(motion, body, cam, frames, fps, poses, res)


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
    motion, body, cam, frames, fps, poses, res = (c.motion, c.body, c.camera, c.frames, c.fps,
                                                  c.poses, c.synth)  # fmt: skip
    row = {"motion": spec, "family": family(spec), "tuned": family(spec) in TUNED,
           "frames": motion.n_frames, "every": every, "noise_deg": noise}  # fmt: skip
    targets = None
    if landmarks_px is not None:
        lm, conf = synthetic_landmarks(cam, body, np.asarray(motion.qpos), landmarks_px,
                                       seed=seed + 11)  # fmt: skip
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
        m = evaluate_qpos(est.qpos, np.asarray(motion.qpos), poses.frames, res.visibility, body)
        cell = {"hinge_deg": m.hinge_deg, "s_per_frame": sec / motion.n_frames,
                "occluded_deg": m.occluded_deg, "mpjpe_mm": m.mpjpe_mm,
                "root_deg": m.root_deg}  # fmt: skip
        if est.self_check is not None:
            sc = est.self_check
            cell["check"] = {"held_out": sc.held_out, "spline_deg": sc.spline_deg,
                             "refined_deg": sc.refined_deg, "whole_deg": sc.whole_deg,
                             "weights": sc.weights(), "vetoed": sc.vetoed,
                             "sq_errors": {t.link: t.sq_errors for t in sc.trust},
                             "key_errors": {t.link: t.key_errors for t in sc.trust},
                             "link_abs": link_abs_errors(est.spline_qpos, est.refined_qpos,
                                                         np.asarray(motion.qpos), poses.frames),
                             "hinge_errors": [[list(h) for h in k] for k in sc.hinge_errors],
                             "hinge_abs": hinge_abs_errors(est.spline_qpos, est.refined_qpos,
                                                           np.asarray(motion.qpos), poses.frames),
                             }  # fmt: skip
            # the refinement taken whole, before the check's blends, and its own time
            w = evaluate_qpos(est.refined_qpos, np.asarray(motion.qpos), poses.frames,
                              res.visibility, body)  # fmt: skip
            row[name + WHOLE] = {"hinge_deg": w.hinge_deg, "occluded_deg": w.occluded_deg,
                                 "mpjpe_mm": w.mpjpe_mm, "root_deg": w.root_deg,
                                 "s_per_frame": est.refine_seconds / motion.n_frames}  # fmt: skip
        row[name] = cell
    if "spline" in row and "patent" in row:
        row["ratio"] = row["patent"]["hinge_deg"] / row["spline"]["hinge_deg"]
    return row


def link_abs_errors(spline: np.ndarray, whole: np.ndarray, truth: np.ndarray,
                    key_frames: np.ndarray) -> dict[str, list[float]]:  # fmt: skip
    """Per link, summed absolute hinge error (deg) of spline and whole refinement.

    Over the non-keyframes and the link's three hinges (the sums of
    :func:`hinge_abs_errors` by link); divided by 30 times the number of non-keyframes,
    the sum over links is ``hinge_deg``. A checked estimate takes each link from one of
    the two, so :func:`replay` rebuilds its ``hinge_deg`` for any decision rule exactly
    (the pelvis has no hinges: it only counts through its children's fit, which the
    replay cannot see, and is left out).
    """
    per_hinge = np.asarray(hinge_abs_errors(spline, whole, truth, key_frames))
    out = {name: per_hinge[cols].sum(0).tolist()
           for name, cols in zip(LINK_NAMES[1:], _unit_columns("link"))}  # fmt: skip
    n_rest = len(np.setdiff1d(np.arange(len(truth)), key_frames))
    out["_count"] = [float(30 * n_rest)] * 2
    return out


def hinge_abs_errors(spline: np.ndarray, whole: np.ndarray, truth: np.ndarray,
                     key_frames: np.ndarray) -> list[list[float]]:  # fmt: skip
    """Per hinge, summed absolute error (deg) of spline and whole refinement on the
    non-keyframes: (30, 2) as lists (the per-hinge :func:`link_abs_errors`)."""
    rest = np.setdiff1d(np.arange(len(truth)), key_frames)
    e = [np.degrees(np.abs(q[rest][:, 7:] - truth[rest][:, 7:])).sum(0) for q in (spline, whole)]
    return np.stack(e, 1).tolist()


def _unit_columns(per: str) -> list[np.ndarray]:
    """Hinge indices (0..29) of each unit the self-check chooses for, the pelvis left out."""
    chans = [unit_channels(name) for name in trust_units(per)[1:]]
    return [np.arange(sl.start, sl.stop) - 6 for sl in chans]  # DOF index = hinge + 6


def _fold_rows(n_held: int) -> list[np.ndarray]:
    """Rows of each fold in a check's held-out keyframes (the folds one after the other)."""
    folds = held_out_folds(n_held + 2)
    sizes = np.cumsum([0, *(len(f) for f in folds)])
    return [np.arange(a, b) for a, b in itertools.pairwise(sizes)]


def replay(row: dict, z: float, veto: bool = True, per: str | None = None) -> float | None:
    """The checked estimate's ``hinge_deg`` had the self-check used margin ``z``.

    From the row's held-out keyframe errors (the same rules as the estimator's,
    :func:`~estimation.refine.self_check.choose_weight`, weights 0 and 1, per link or per hinge
    (``per``; None: the estimator's default, or per link for rows without per-hinge
    errors), and with ``veto``
    :func:`~estimation.refine.self_check.vetoed` over the two folds) and its errors of spline
    and whole refinement per hinge (per link in rows written before those were
    recorded: then only ``per="link"``); None for rows without them.
    """
    c = row.get("patent", {}).get("check") or {}
    if per is None:  # the estimator's default; rows without per-hinge errors: per link
        per = EstimateSettings().trust_per if "hinge_errors" in c else "link"
    if "hinge_errors" in c:
        sq = np.asarray(c["hinge_errors"], dtype=np.float64) ** 2  # (n_held, 30, 2)
        groups = _unit_columns(per)
        ke = [sq[:, g, :].sum(1) for g in groups]  # per unit (n_held, 2)
        ab = np.asarray(c["hinge_abs"])
        done = [ab[g, :].sum(0) for g in groups]
        count = row["patent"]["check"]["link_abs"]["_count"][0]
    elif "link_abs" in c and per == "link":
        names = LINK_NAMES[1:]
        ke = [np.asarray(c["key_errors"][n]) for n in names]
        done = [np.asarray(c["link_abs"][n]) for n in names]
        count = c["link_abs"]["_count"][0]
    else:
        return None
    choice = [int(choose_weight(e, (0.0, 1.0), z)) for e in ke]
    idx = _fold_rows(c["held_out"])
    if veto and len(idx) < 2:  # one fold: nothing cross-checks its choices
        choice = [0] * len(choice)
    elif veto:
        crossed = np.zeros((2, len(ke) + 1, 2))  # unit 0: the pelvis, left out
        for i in (0, 1):
            for u, e in enumerate(ke, start=1):
                w = int(choose_weight(e[idx[1 - i]], (0.0, 1.0), z))
                crossed[i, u] = e[idx[i], 0].sum(), e[idx[i], w].sum()
        if vetoed(crossed):
            choice = [0] * len(choice)
    return float(sum(d[w] for d, w in zip(done, choice)) / count)


def cross_fitted_deg(row: dict, per: str) -> float | None:
    """The self-check's refined figure (cross-fitted, mean absolute hinge error at the
    held-out keyframes, deg) under the rule ``per``, from the row's per-hinge errors."""
    c = row["patent"]["check"]
    if "hinge_errors" not in c:
        return None
    err = np.asarray(c["hinge_errors"], dtype=np.float64)  # (n_held, 30, 2)
    idx = _fold_rows(c["held_out"]) or [np.arange(c["held_out"])]
    out = np.zeros(err.shape[:2])
    for i, rows_i in enumerate(idx):
        other = idx[1 - i] if len(idx) == 2 else rows_i
        for g in _unit_columns(per):
            w = int(choose_weight((err[other][:, g, :] ** 2).sum(1), (0.0, 1.0), 0.0))
            out[np.ix_(rows_i, g)] = np.abs(err[rows_i][:, g, w])
    return float(out.mean())


def rewrite_row(row: dict, per: str, veto: bool) -> dict:
    """The row as the self-check rule (``per``, ``veto``, margin 0) would have made it.

    Exact for the hinge figures: the checked estimate's ``hinge_deg`` (:func:`replay`),
    the ratio and the self-check's refined figure (:func:`cross_fitted_deg`); its
    joint-position and occlusion figures are dropped (a replay cannot give them). Rows
    without per-hinge errors are returned as they are.
    """
    if "hinge_errors" not in (row.get("patent", {}).get("check") or {}):
        return row
    r = copy.deepcopy(row)
    p = r["patent"]
    p["hinge_deg"] = replay(row, 0.0, veto, per)
    p.pop("mpjpe_mm", None)
    p.pop("occluded_deg", None)
    p["check"]["refined_deg"] = cross_fitted_deg(row, per)
    p["check"]["rule"] = f"per {per}, {'with' if veto else 'without'} the veto (replayed)"
    r["ratio"] = p["hinge_deg"] / r["spline"]["hinge_deg"]
    return r


def replay_lines(rows: list[dict], zs: list[float]) -> list[str]:
    """Summary lines of the replayed checked estimate per margin, and a margin chosen
    leaving each clip family out.

    Per margin: worst and mean ratio checked / spline, rows above 1.0, and the mean at
    every 15 frames with 3 deg of noise, for tuned and held-out rows apart. Then, for
    each family, the margin with the least mean ratio on all *other* families' rows,
    and that family's rows replayed with it: no family's figure comes from a margin
    chosen on it.
    """
    rows = [r for r in rows if replay(r, 0.0) is not None]
    ratio = {z: [replay(r, z) / r["spline"]["hinge_deg"] for r in rows] for z in zs}

    def stats(label: str, sel: list[int], rat: list[float]) -> str:
        a = np.array([rat[i] for i in sel])
        goal = [rat[i] for i in sel if rows[i]["every"] == 15 and rows[i]["noise_deg"] == 3]
        return (f"{label}: {len(a)} rows, worst {a.max():.3f}, mean {a.mean():.3f}, above 1.0: "
                f"{(a > 1.0 + 1e-9).sum()}, every 15 noise 3: mean "
                f"{np.mean(goal) if goal else float('nan'):.3f} ({len(goal)} rows)")  # fmt: skip

    lines = []
    tuned = [i for i, r in enumerate(rows) if r["tuned"]]
    held = [i for i, r in enumerate(rows) if not r["tuned"]]
    # the self-check's rules: per link or per hinge, with the veto or without it
    for per in ("link", "hinge"):
        for veto in (False, True):
            alt = [replay(r, zs[0], veto, per) for r in rows]
            if any(a is None for a in alt):
                continue  # rows written before the per-hinge errors were recorded
            alt = [a / r["spline"]["hinge_deg"] for a, r in zip(alt, rows)]
            for label, sel in (("tuned", tuned), ("held-out", held)):
                if sel:
                    lines.append(stats(f"replay z={zs[0]:g} per {per}, "
                                       f"{'with' if veto else 'without'} the veto {label}", sel, alt))  # fmt: skip
    for z in zs:
        for label, sel in (("tuned", tuned), ("held-out", held)):
            if sel:
                lines.append(stats(f"replay z={z:g} {label}", sel, ratio[z]))
    # the oracle: each link takes the better of spline and whole refinement by the truth
    oracle = []
    for r in rows:
        la = r["patent"]["check"]["link_abs"]
        best = sum(min(v) for k, v in la.items() if k != "_count") / la["_count"][0]
        oracle.append(best / r["spline"]["hinge_deg"])
    for label, sel in (("tuned", tuned), ("held-out", held)):
        if sel:
            lines.append(stats(f"oracle (per link the better of the two, by the truth) {label}",
                               sel, oracle))  # fmt: skip
    families = sorted({r["family"] for r in rows})
    chosen, lofo = {}, [0.0] * len(rows)
    for fam in families:
        others = [i for i, r in enumerate(rows) if r["family"] != fam] or list(range(len(rows)))
        z = min(zs, key=lambda z: float(np.mean([ratio[z][i] for i in others])))
        chosen[fam] = z
        for i, r in enumerate(rows):
            if r["family"] == fam:
                lofo[i] = ratio[z][i]
    lines.append("margin chosen leaving each family out (least mean ratio on the others): "
                 + ", ".join(f"{f} {z:g}" for f, z in chosen.items()))  # fmt: skip
    for label, sel in (("tuned", tuned), ("held-out", held), ("all", list(range(len(rows))))):
        if sel:
            lines.append(stats(f"leave-one-family-out {label}", sel, lofo))
    return lines


def _unseen(r: dict) -> bool:
    return r["family"] in {u.split("~")[0] for u in UNSEEN}


def _row_order(r: dict) -> tuple:
    """Tuned clips first, then held-out ones, then the unseen; by spacing and noise."""
    kind = 0 if r["tuned"] else (2 if _unseen(r) else 1)
    return (kind, r["motion"], r["every"], r["noise_deg"])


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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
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
    ap.add_argument("--replay", help="with --summary: margins z of the self-check "
                    "(comma-separated) to replay the checked estimate with")  # fmt: skip
    ap.add_argument("--rule", help="with --summary: PER[,veto] (PER link or hinge) rewrites "
                    "the rows' checked figures as that self-check rule would have made them "
                    "(replayed, exact for the hinge figures)")  # fmt: skip
    ap.add_argument("--landmarks", type=float, metavar="PX",
                    help="give the estimate 2D landmarks of the true joints with PX pixels "
                    "of noise (an ideal pose model)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--lighting", default="lit", choices=LIGHTINGS,
                    help="how the synthetic videos are lit (estimation.synthetic.synth.LIGHTINGS)")
    ap.add_argument("--size", default="320x240", help="WxH of the synthetic videos "
                    "(default 320x240; the settings' pixel figures stay as given)")  # fmt: skip
    args = ap.parse_args(argv)
    methods = args.methods.split(",")
    if args.summary:
        docs = [json.loads(Path(p).read_text()) for p in args.summary.split(",")]
        rows = {(r["motion"], r["every"], r["noise_deg"]): r for d in docs for r in d["rows"]}
        if args.rule:
            per, *rest = args.rule.split(",")
            if per not in ("link", "hinge") or rest not in ([], ["veto"]):
                raise SystemExit(f"--rule must be link or hinge, optionally ',veto': {args.rule!r}")
            rows = {k: rewrite_row(r, per, bool(rest)) for k, r in rows.items()}
        print(summary(sorted(rows.values(), key=_row_order), docs[0]["methods"]))
        if args.replay:
            print(
                "\n".join(
                    replay_lines(list(rows.values()), [float(z) for z in args.replay.split(",")])
                )
            )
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
                doc = {"methods": methods, "candidates": candidates, "rows": rows_by_candidate[0]
                       if len(candidates) == 1 else leave_one_family_out(rows_by_candidate),
                       "all": rows_by_candidate, "seconds": time.perf_counter() - t0}  # fmt: skip
                Path(args.json).write_text(json.dumps(doc, indent=1))
    rows = rows_by_candidate[0] if len(candidates) == 1 else leave_one_family_out(rows_by_candidate)
    print(f"defaults chosen on: {', '.join(TUNED)} (rows marked tuned); every other row is "
          "held out" + (", and each family is reported with the candidate chosen on the others"
                        if len(candidates) > 1 else ""))  # fmt: skip
    print(summary(rows, methods))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
