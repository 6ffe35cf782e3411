"""How close can the estimator's representation come to the truth, keyframes fixed?

The refinement moves the spline's free control values (everything but the keyframes'
own values, knots every 5 frames). This script fits those values to the true hinge
angles by linear least squares, with the keyframes as ``hitogata synth`` makes them
(every K frames, optionally noisy), and reports the mean hinge error on the
non-keyframes of that best possible curve against the spline's: the floor below which
no image term can bring the estimate. No video is rendered.

With noisy keyframes it also reports a second floor, that of a refinement which gets
the motion exactly right relative to the keyframes but keeps their noise: the truth
plus the difference between the spline through the noisy keyframes and the spline
through the exact ones. The luminance term measures motion against templates lifted
at the keyframes' poses, so a perfect luminance fit lands there, not on the truth.

A third figure bounds what the default settings can reach without landmarks: they leave
some hinges at the spline (the torso's and the head's, ``spline_links``, and those of
at most ``held_range_deg`` of anatomical range: the knees' and elbows' sideways tilts,
the knees' twists, the hips' abduction), so those keep the spline's error while the
others are taken at the relative floor.

Motions are those of :mod:`benchmarks.cases`. Run from the repository root:

    python -m benchmarks.research.spline_floor        # every benchmark motion, 10/15/30
    python -m benchmarks.research.spline_floor --motions punch --every 15 --noise 3
"""

from __future__ import annotations

import argparse

import numpy as np

from benchmarks.cases import TUNED, expand, family, make_motion
from bodymodel.dynamics.inverse import LINK_DOFS
from bodymodel.skeleton import HINGE_DOF, HINGE_NAMES, HINGES, LINK_NAMES
from estimation.evaluate import hinge_error_deg, hinge_errors_deg
from estimation.refine.link_model import held_dof
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.synthetic.synth import keyframe_numbers, noisy_keyframes


def _with_hinges(qpos: np.ndarray, hinges: np.ndarray) -> np.ndarray:
    """(F, 37) poses ``qpos`` with their hinge angles (F, 30) replaced."""
    q = np.array(qpos, dtype=np.float64)
    q[:, HINGES] = hinges
    return q


def floor(motion_qpos: np.ndarray, keys: np.ndarray, key_qpos: np.ndarray,
          knot_step: int = 5) -> tuple[float, float]:  # fmt: skip
    """(spline, best) mean absolute hinge error (deg) on the non-keyframes."""
    n = len(motion_qpos)
    ms = MotionSpline.from_keyframes(keys, key_qpos).subdivide_every(knot_step)
    basis = ms.spline.basis(np.arange(n))
    c = np.array(ms.spline.control)
    free = ms.spline.free_rows
    target = motion_qpos[:, HINGES]
    fixed = basis[:, ~free] @ c[~free, HINGE_DOF:]
    sol, *_ = np.linalg.lstsq(basis[:, free], target - fixed, rcond=None)
    best = fixed + basis[:, free] @ sol
    rest = np.setdiff1d(np.arange(n), keys)

    def err(hinges: np.ndarray) -> float:
        return hinge_error_deg(_with_hinges(motion_qpos, hinges)[rest], motion_qpos[rest])

    return err(basis @ c[:, HINGE_DOF:]), err(best)


def hinge_floors(motion_qpos: np.ndarray, keys: np.ndarray, key_qpos: np.ndarray,
                 exact_qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(30,) each, per hinge, mean absolute error (deg) on the non-keyframes: of the
    spline, and of the truth carrying the keyframes' interpolated noise (``truth +
    spline(noisy keys) - spline(exact keys)``)."""
    f = np.arange(len(motion_qpos))
    noisy = MotionSpline.from_keyframes(keys, key_qpos).qpos(f)
    exact = MotionSpline.from_keyframes(keys, exact_qpos).qpos(f)
    rest = np.setdiff1d(f, keys)
    spline = hinge_errors_deg(noisy[rest], motion_qpos[rest]).mean(0)
    return spline, hinge_errors_deg(noisy[rest], exact[rest]).mean(0)


def unrefined_hinges(settings: EstimateSettings) -> np.ndarray:
    """(30,) bool: the hinges (``HINGE_NAMES``) that ``settings`` leave at the spline
    without landmarks: those of its ``spline_links`` and those of at most
    ``held_range_deg`` of anatomical range."""
    out = np.array([held_dof(HINGE_DOF + i, settings.held_range_deg)
                    for i in range(len(HINGE_NAMES))])  # fmt: skip
    for name in settings.spline_links:
        dofs = LINK_DOFS[LINK_NAMES.index(name)]
        out[dofs.start - HINGE_DOF : dofs.stop - HINGE_DOF] = True  # hinge = DOF - HINGE_DOF
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.spline_floor",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motions", default="clips,variants,unseen")
    ap.add_argument("--every", default="10,15,30")
    ap.add_argument("--noise", default="0,3")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    print("| motion | every | noise | spline deg | best with keys fixed deg | ratio "
          "| relative floor deg | ratio | the defaults' bound deg | ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    held, held_rel, held_bound = [], [], []
    unrefined = unrefined_hinges(EstimateSettings())
    for spec in expand(args.motions):
        motion, _ = make_motion(spec)
        q = np.asarray(motion.qpos)
        for k in (int(x) for x in args.every.split(",")):
            for s in (float(x) for x in args.noise.split(",")):
                keys = keyframe_numbers(len(q), k)
                poses = noisy_keyframes(motion, keys, s, args.seed)
                sp, best = floor(q, poses.frames, poses.qpos)
                sp_h, rel_h = hinge_floors(q, poses.frames, poses.qpos, q[poses.frames])
                rel = float(rel_h.mean())
                # the defaults' bound: their unrefined hinges keep the spline's error
                bound = float(np.where(unrefined, sp_h, rel_h).mean())
                print(f"| {spec} | {k} | {s:g} | {sp:.2f} | {best:.2f} | {best / sp:.3f} "
                      f"| {rel:.2f} | {rel / sp:.3f} | {bound:.2f} | {bound / sp:.3f} |")
                if family(spec) not in TUNED and (k, s) == (15, 3.0):
                    held.append(best / sp)
                    held_rel.append(rel / sp)
                    held_bound.append(bound / sp)
    if held:
        print(f"\nheld-out rows every 15, noise 3: mean ratio {np.mean(held):.3f} over {len(held)}"
              f"; the relative floor's {np.mean(held_rel):.3f}; the defaults' bound "
              f"{np.mean(held_bound):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
