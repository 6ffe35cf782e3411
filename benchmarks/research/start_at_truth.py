"""Does a refinement started at the truth stay there: where is the objective's minimum?

:mod:`benchmarks.research.objective_at_truth` asks, link by link with every other link
at the truth, whether the objective prefers the truth to the estimate. This script asks
the same of the whole motion: the refinement (the self-check off) runs as usual, with its
prior towards the spline through the keyframes, but starts from the truth instead of
that spline: the keyframes stay as given (noisy ones too) and every other control value
of the spline is fitted to the true motion by least squares (the representation's
floor, :mod:`benchmarks.research.spline_floor`: about 0.05 of the spline's error).

- If the objective's minimum were at the truth, the refinement would stay there, and its
  error would stay near that floor.
- What it drifts to is where the objective (and the search) takes a motion that starts
  right: no better optimiser of the same objective can be expected to end nearer the
  truth. A ratio (to the spline) well above the floor means the objective, not the
  optimiser, is what keeps the estimate from the truth.

Per row: the spline's error, the start's (truth fitted, keyframes as given), the
refinement from that start, and the usual refinement from the spline, each the mean
absolute hinge error (deg) on the non-keyframes, with the ratios to the spline.

Motions are those of :mod:`benchmarks.cases`. Run from the repository root:

    python -m benchmarks.research.start_at_truth --motions walk,run --every 15 --noise 3
    python -m benchmarks.research.start_at_truth --motions clips,variants,unseen --shard 0/2
    python -m benchmarks.research.start_at_truth --summary benchmarks/results/start_at_truth.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from benchmarks.cases import TUNED, expand, family, synthetic_case
from benchmarks.research.spline_floor import unrefined_hinges
from bodymodel.skeleton import HINGE_DOF, HINGE_NAMES, NV
from estimation.evaluate import hinge_error_deg, hinge_errors_deg
from estimation.refine.optimizer import refine_from
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.synthetic import LIGHTINGS

_FLEXION = HINGE_DOF + 3 * np.arange(10) + 1  # each link's middle hinge: what the search shifts
_UNREFINED = HINGE_DOF + np.flatnonzero(unrefined_hinges(EstimateSettings()))
_HINGE_DOFS = np.arange(HINGE_DOF, NV)
CHANNELS = {
    "all": np.arange(NV),
    "root": np.arange(HINGE_DOF),
    "flexion": _FLEXION,
    "other": np.setdiff1d(_HINGE_DOFS, _FLEXION),
    "unrefined": _UNREFINED,
    "refined_other": np.setdiff1d(_HINGE_DOFS, np.union1d(_FLEXION, _UNREFINED)),
    "refined": np.setdiff1d(np.arange(NV), _UNREFINED),
}
"""The channels (DOF indices) ``--truth-channels`` can start at the truth: all, the
root's, the flexions (the hinges the search shifts), the other hinges, the hinges the
default settings leave at the spline (:mod:`benchmarks.research.spline_floor`), the
other hinges the refinement moves, and every channel the refinement moves (all but
those left at the spline: what a perfect optimiser of the objective could set right)."""


def truth_fitted(ms: MotionSpline, truth: np.ndarray,
                 channels: np.ndarray = CHANNELS["all"]) -> MotionSpline:  # fmt: skip
    """``ms`` with its free control values (all but the keyframes') fitted to the truth.

    Args:
        ms: the spline through the keyframes (subdivided: knots every few frames).
        truth: (F, 37) the true poses of frames 0 .. F-1.
        channels: the DOF indices fitted (the others keep ``ms``'s control values).

    Returns:
        The same knots and keyframe values, the other control values the least squares
        fit of the truth's channel values (in ``ms``'s own frame, the root's rotation a
        correction of its orientation).
    """
    f = np.arange(len(truth))
    target = ms.qpos_to_values(truth, f)  # (F, 36)
    spline = ms.spline
    basis = spline.basis(f)
    c = np.array(spline.control)
    free = spline.free_rows
    fixed = basis[:, ~free] @ c[~free]
    sol, *_ = np.linalg.lstsq(basis[:, free], target - fixed, rcond=None)
    rows = np.flatnonzero(free)
    c[np.ix_(rows, channels)] = sol[:, channels]
    return ms.with_spline(spline.with_control(c))


def hinge_error(qpos: np.ndarray, truth: np.ndarray, keys: np.ndarray) -> float:
    """Mean absolute hinge error (deg) on the non-keyframes."""
    rest = np.setdiff1d(np.arange(len(truth)), keys)
    return hinge_error_deg(qpos[rest], truth[rest])


def per_hinge_deg(qpos: np.ndarray, truth: np.ndarray, keys: np.ndarray) -> list[float]:
    """(30,) mean absolute error (deg) of each hinge on the non-keyframes."""
    rest = np.setdiff1d(np.arange(len(truth)), keys)
    return hinge_errors_deg(qpos[rest], truth[rest]).mean(0).tolist()


def run_row(spec: str, every: int, noise: float, seed: int, settings: dict,
            channels: str = "all", baseline: bool = True, lighting: str = "lit") -> dict:  # fmt: skip
    """One row: the errors of spline, start, refinement from the truth and (``baseline``)
    from the spline, overall and per hinge (``per_hinge``: name -> the same errors);
    ``channels`` (a key of :data:`CHANNELS`) start at the truth; the video is lit as
    ``lighting`` says (:data:`estimation.synthetic.LIGHTINGS`)."""
    c = synthetic_case(spec, every, noise, seed, lighting=lighting)
    s = EstimateSettings(**{**settings, "self_check": False})
    truth = np.asarray(c.motion.qpos)
    keys, key_qpos = c.poses.frames, c.poses.qpos
    f = np.arange(len(truth))
    ms0 = MotionSpline.from_keyframes(keys, key_qpos).subdivide_every(s.knot_step)
    start = truth_fitted(ms0, truth, CHANNELS[channels])
    out = {"motion": spec, "family": family(spec), "tuned": family(spec) in TUNED,
           "every": every, "noise_deg": noise, "truth_channels": channels}  # fmt: skip
    if lighting != "lit":
        out["lighting"] = lighting
    runs = [("from_truth", start)] + ([("from_spline", ms0)] if baseline else [])
    per = {}
    for name, first in runs:
        ms = refine_from(c.body, c.camera, c.frames, keys, key_qpos, first, c.fps, s)
        out[name] = hinge_error(ms.qpos(f), truth, keys)
        per[name] = per_hinge_deg(ms.qpos(f), truth, keys)
    out["spline"] = hinge_error(ms0.qpos(f), truth, keys)
    out["start"] = hinge_error(start.qpos(f), truth, keys)
    per["spline"] = per_hinge_deg(ms0.qpos(f), truth, keys)
    per["start"] = per_hinge_deg(start.qpos(f), truth, keys)
    out["per_hinge"] = {h: {k: per[k][i] for k in ("spline", "start", *dict(runs))}
                        for i, h in enumerate(HINGE_NAMES)}  # fmt: skip
    return out


def hinge_lines(r: dict, top: int = 10) -> list[str]:
    """The ``top`` hinges the refinement from the truth leaves furthest from it."""
    per = r.get("per_hinge", {})
    worst = sorted(per, key=lambda h: -per[h]["from_truth"])[:top]
    cols = [k for k in ("spline", "start", "from_truth", "from_spline") if worst and k in per[worst[0]]]
    out = [f"  {r['motion']}, the hinges furthest from the truth (deg: {', '.join(cols)}):"]
    out += [f"    {h:14s} " + " ".join(f"{per[h][k]:6.2f}" for k in cols) for h in worst]
    return out


HEADER = ("| motion | every | noise | spline deg | start (truth fitted) deg | ratio "
          "| refined from the truth deg | ratio | refined from the spline deg | ratio |\n"
          "|---|---|---|---|---|---|---|---|---|---|")


def row_line(r: dict) -> str:
    """One row of the table."""
    sp = r["spline"]
    cells = [f"{r[k]:.2f} | {r[k] / sp:.3f}" if k in r else "- | -"
             for k in ("start", "from_truth", "from_spline")]  # fmt: skip
    chans = r.get("truth_channels", "all")
    light = f" ({r['lighting']} light)" if "lighting" in r else ""
    return (f"| {r['motion']}{' (tuned)' if r['tuned'] else ''}{light}"
            f"{'' if chans == 'all' else f' ({chans} at the truth)'} | {r['every']} | "
            f"{r['noise_deg']:g} | {sp:.2f} | {' | '.join(cells)} |")  # fmt: skip


def oracle_ratio(r: dict) -> float:
    """A row's error, as a share of the spline's, of the better of the spline and the
    refinement from the truth taken per hinge with the truth as the judge: the most any
    choice between the two (a self-check's) could reach. NaN without per-hinge errors."""
    per = r.get("per_hinge")
    if not per:
        return float("nan")
    sp = np.array([v["spline"] for v in per.values()])
    ft = np.array([v["from_truth"] for v in per.values()])
    return float(np.minimum(sp, ft).mean() / sp.mean())


def summary_lines(rows: list[dict]) -> list[str]:
    """Mean ratios to the spline of the start, both refinements and the per-hinge oracle
    (:func:`oracle_ratio`), tuned and held out, per keyframe spacing, noise and choice of
    the channels started at the truth."""

    def case(r: dict) -> tuple:
        return r.get("truth_channels", "all"), r["every"], r["noise_deg"], r.get("lighting", "lit")

    out = []
    for chans, every, noise, light in dict.fromkeys(case(r) for r in rows):
        mine = [r for r in rows if case(r) == (chans, every, noise, light)]
        for label, sel in (("tuned", [r for r in mine if r["tuned"]]),
                           ("held-out", [r for r in mine if not r["tuned"]])):  # fmt: skip
            if not sel:
                continue
            m = {k: f"{np.mean([r[k] / r['spline'] for r in sel]):.3f}"
                 if all(k in r for r in sel) else "-"
                 for k in ("start", "from_truth", "from_spline")}  # fmt: skip
            lit = "" if light == "lit" else f", {light} light"
            oracle = np.mean([oracle_ratio(r) for r in sel])
            out.append(f"every {every}, noise {noise:g}{lit}, {chans} at the truth, {label}: "
                       f"{len(sel)} rows, mean ratio start "
                       f"{m['start']}, refined from the truth {m['from_truth']}, from the spline "
                       f"{m['from_spline']}, per-hinge oracle of spline and refinement from "
                       f"the truth {'-' if np.isnan(oracle) else f'{oracle:.3f}'}")  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.start_at_truth",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motions", default="clips,variants,unseen")
    ap.add_argument("--every", type=int, default=15)
    ap.add_argument("--noise", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    ap.add_argument("--shard", help="I/N: every N-th motion from the I-th (from 0)")
    ap.add_argument("--truth-channels", default="all", choices=sorted(CHANNELS),
                    help="which channels start at the truth (default all)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the usual refinement from the spline")
    ap.add_argument("--lighting", default="lit", choices=LIGHTINGS,
                    help="how the synthetic video is lit (flat: ambient light only)")
    ap.add_argument("--per-hinge", action="store_true",
                    help="also print each row's hinges furthest from the truth")
    ap.add_argument("--json", help="write the rows here")
    ap.add_argument("--summary", help="print the table of JSON files written before "
                    "(comma-separated, the shards') and run nothing")  # fmt: skip
    args = ap.parse_args(argv)
    if args.summary:
        rows = [r for p in args.summary.split(",") for r in json.loads(Path(p).read_text())]
        print(HEADER)
        print("\n".join(row_line(r) for r in rows) + "\n\n" + "\n".join(summary_lines(rows)))
        return 0
    specs = expand(args.motions)
    if args.shard:
        i, n = (int(x) for x in args.shard.split("/"))
        specs = specs[i::n]
    rows = []
    print(HEADER)
    for spec in specs:
        r = run_row(spec, args.every, args.noise, args.seed, json.loads(args.settings),
                    args.truth_channels, not args.no_baseline, args.lighting)  # fmt: skip
        rows.append(r)
        print(row_line(r), flush=True)
        if args.per_hinge:
            print("\n".join(hinge_lines(r)), flush=True)
        if args.json:
            Path(args.json).write_text(json.dumps(rows))
    print("\n" + "\n".join(summary_lines(rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
