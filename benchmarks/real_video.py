"""Motion from one real camera, measured against the other calibrated cameras.

The Pose2Sim single-person recording (three synchronised, calibrated views, 60 fps, 100
frames; ``../shared/video/pose2sim_single_person``, BSD-3; not in the repository: give
its folder with ``--data``) is estimated from one view at a time, the way a user runs
it, through the library's one real-video path (:mod:`estimation.realvideo.pipeline`):

1. ``hitogata landmarks`` on every view (BlazePose on LiteRT, cached per video);
2. ``hitogata camera --from Calib.toml`` for the input view (its lens undistorted);
3. ``hitogata keyframes --auto N --height floor`` on the input view
   (:func:`~estimation.realvideo.pipeline.keyframes_from_landmarks`: left and right
   kept apart, the keyframes chosen, the body fitted to their landmarks, its stature
   the one that puts the feet on the lab's floor);
4. ``hitogata estimate --landmarks`` on the input view at ``--scale``
   (:func:`~estimation.acquisition.read_frames`,
   :func:`~estimation.realvideo.pipeline.landmark_inputs`).

**The reference** is triangulated from the *other* views' 2D landmarks (undistorted,
confidence above 0.5, linear triangulation): with two views left there is no third to
outvote a wrong one, so a point is kept only where it reprojects within ``--max-px`` of
both views' landmarks and the two rays meet at an angle of at least 5 degrees. Every
view's landmarks get the left/right fix of :mod:`estimation.realvideo.sides` first (in
cam02 the pose model names the whole body wrongly for 36 frames; uncorrected, those
frames spoil the reference of the other two views).

**Scored**, on the 12 joints (shoulders, elbows, wrists, hips, knees, ankles) and the
frames with a reference:

- MPJPE (mm): in the calibration's world; the peer's landmarks are centred on the hips,
  so for them (and, to compare, for ours) the root-aligned figure (hip centres made to
  coincide) is given too;
- PA-MPJPE (mm): after the per-frame similarity (rotation, translation, scale) that best
  aligns the 12 points with the reference (Procrustes);

for the pose model's own 3D world landmarks (the peer, rotated from the input camera's
axes to the world), the spline through the automatic keyframes, and the full estimate.
Also the estimate's reprojection error in the views it did not see (median pixels
against their landmarks) and the seconds per frame of each stage.

Run from the repository root:

    python -m benchmarks.real_video                     # every view in turn
    python -m benchmarks.real_video --views cam01 --auto 8 --scale 0.25
    python -m benchmarks.real_video --height 1.75 --json real_video_height175.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from bodymodel import BodyParams, get_body
from bodymodel.camera.calibration import read_calibration, undistort_pixels
from bodymodel.camera.pinhole import Camera
from estimation.acquisition import local_frames, read_frames
from estimation.body_points import POINT_NAMES, body_points
from estimation.realvideo import (
    FLOOR,
    KeyframeChoice,
    extract_landmarks,
    keyframes_from_landmarks,
    landmark_inputs,
    landmarks_with_consistent_sides,
)
from estimation.refine import EstimateSettings, estimate_motion

DATA = Path(__file__).resolve().parents[2] / "shared" / "video" / "pose2sim_single_person"
"""Where the recording lies beside the repository (``../shared``)."""
JOINTS = ("shoulder_l", "shoulder_r", "elbow_l", "elbow_r", "wrist_l", "wrist_r", "hip_l",
          "hip_r", "knee_l", "knee_r", "ankle_l", "ankle_r")  # fmt: skip
"""The 12 joints scored."""
MP_INDEX = {"shoulder_l": 11, "shoulder_r": 12, "elbow_l": 13, "elbow_r": 14, "wrist_l": 15,
            "wrist_r": 16, "hip_l": 23, "hip_r": 24, "knee_l": 25, "knee_r": 26, "ankle_l": 27,
            "ankle_r": 28}  # fmt: skip
"""Each joint's index among the pose model's 33 landmarks."""
LANDMARKS = [MP_INDEX[j] for j in JOINTS]
"""The landmark indices of :data:`JOINTS`."""
JOINT_POINTS = [POINT_NAMES.index(j) for j in JOINTS]
"""The body-point indices (:data:`estimation.body_points.POINT_NAMES`) of :data:`JOINTS`."""
_HIPS = [JOINTS.index("hip_l"), JOINTS.index("hip_r")]


def projection(cam: Camera) -> np.ndarray:
    """(3, 4) pinhole projection matrix ``K [R^T | -R^T c]``."""
    r = cam.rotation.T
    return cam.K @ np.hstack([r, (-r @ cam.position)[:, None]])


def triangulate(cams: list[Camera], pixels: list[np.ndarray], conf: list[np.ndarray],
                max_px: float, min_conf: float = 0.5, min_angle_deg: float = 5.0
                ) -> np.ndarray:  # fmt: skip
    """(F, J, 3) points seen by two views (NaN where not both agree).

    Args:
        cams: two cameras (pinhole, undistorted).
        pixels: per view (F, J, 2) undistorted pixels.
        conf: per view (F, J) confidences.
        max_px: largest reprojection error kept (pixels, each view).
    """
    (c1, c2), (x1, x2) = cams, pixels
    f, j = x1.shape[:2]
    h = cv2.triangulatePoints(projection(c1), projection(c2), x1.reshape(-1, 2).T,
                              x2.reshape(-1, 2).T)  # fmt: skip
    pts = (h[:3] / h[3]).T.reshape(f, j, 3)
    ok = (conf[0] >= min_conf) & (conf[1] >= min_conf) & np.isfinite(x1).all(-1) & np.isfinite(
        x2).all(-1)  # fmt: skip
    for cam, x in zip(cams, pixels):
        uv, depth = cam.project(pts)
        ok &= (np.linalg.norm(uv - x, axis=-1) < max_px) & (depth > 0)
    r1 = pts - c1.position
    r2 = pts - c2.position
    cos = np.einsum("fjk,fjk->fj", r1, r2) / (
        np.linalg.norm(r1, axis=-1) * np.linalg.norm(r2, axis=-1)
    )
    ok &= cos < np.cos(np.radians(min_angle_deg))
    return np.where(ok[..., None], pts, np.nan)


def procrustes_error(pred: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """(F,) mean joint error (m) after the per-frame similarity aligning pred to ref
    (over the joints both have; NaN for frames with fewer than 4)."""
    out = np.full(len(pred), np.nan)
    for i, (p, r) in enumerate(zip(pred, ref)):
        ok = np.isfinite(p).all(1) & np.isfinite(r).all(1)
        if ok.sum() < 4:
            continue
        a, b = p[ok] - p[ok].mean(0), r[ok] - r[ok].mean(0)
        u, s, vt = np.linalg.svd(a.T @ b)
        d = np.sign(np.linalg.det(u @ vt))
        fix = np.diag([1.0, 1.0, d])
        rot = u @ fix @ vt
        scale = (s * np.diag(fix)).sum() / (a**2).sum()
        out[i] = np.linalg.norm(scale * a @ rot - b, axis=1).mean()
    return out


def _root_aligned(x: np.ndarray) -> np.ndarray:
    """(F, 12, 3) joints with the hips' centre moved to the origin."""
    return x - x[:, _HIPS].mean(1, keepdims=True)


def scores(pred: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """MPJPE, root-aligned MPJPE and PA-MPJPE (mm) of (F, 12, 3) against the reference."""
    err = np.linalg.norm(pred - ref, axis=-1)
    rel = np.linalg.norm(_root_aligned(pred) - _root_aligned(ref), axis=-1)
    return {"mpjpe_mm": float(np.nanmean(err) * 1e3), "root_mpjpe_mm": float(np.nanmean(rel) * 1e3),
            "pa_mpjpe_mm": float(np.nanmean(procrustes_error(pred, ref)) * 1e3)}  # fmt: skip


def run_view(view: str, data: Path, choice: KeyframeChoice, scale: float, max_px: float,
             settings: EstimateSettings | None = None, save: Path | None = None,
             key_weight: float | None = None, height: float | str = FLOOR) -> dict:  # fmt: skip
    """One row: ``view`` estimated as the commands estimate it, scored against the
    reference of the other views.

    Args:
        view: the input view (``camNN``).
        data: the folder with ``Calib.toml`` and ``camNN.mp4``.
        choice: the keyframes (``hitogata keyframes --auto/--every``).
        scale: the estimation's scale (``hitogata estimate --scale``).
        max_px: the reference's largest reprojection error (pixels).
        settings: the estimate's settings (default the defaults).
        save: write the joints of each to ``save/VIEW.npz``.
        key_weight: the keyframes' weight; None: as ``hitogata keyframes`` writes them.
        height: the stature (m), or ``"floor"`` (``--height``).
    """
    cams = {c.name: c.camera for c in read_calibration(data / "Calib.toml")}
    names = sorted(cams)
    t = {}
    raw = {}
    lms = {}
    for name in names:
        run = extract_landmarks(data / f"{name}.mp4")
        raw[name] = run.landmarks
        # every view is cleaned as the commands clean their input: a view whose pose
        # model swaps left and right would otherwise spoil the reference
        lms[name], swaps = landmarks_with_consistent_sides(run.landmarks)
        t[f"side_swaps_{name}"] = swaps
        t[f"landmarks_{name}"] = run.seconds_per_frame if not run.cached else None
    lm = lms[view]
    # a calibration says its image size; the video's is the one the pixels are in
    sized = {n: replace(c, width=lms[n].image_size[0], height=lms[n].image_size[1])
             for n, c in cams.items()}  # fmt: skip
    cam = sized[view]
    others = [n for n in names if n != view]
    ocams, opix, oconf = [], [], []
    for n in others:
        c = sized[n]
        ocams.append(replace(c, distortion=()))  # the pixels below are undistorted
        opix.append(undistort_pixels(c, lms[n].landmarks[:, LANDMARKS]))
        oconf.append(np.nan_to_num(lms[n].confidence[:, LANDMARKS]))
    ref = triangulate(ocams, opix, oconf, max_px)
    # hitogata keyframes: the pose model's landmarks as it gave them
    fit = keyframes_from_landmarks(raw[view], choice, cam, height)
    keys = fit.frames
    if keys[0] != 0 or keys[-1] != lm.n_frames - 1:
        raise SystemExit(f"{view}: the person is not found in the first or last frame")
    t["keyframes_s_per_key"] = fit.seconds_per_key
    poses = fit.poses()
    if key_weight is not None:
        poses = replace(poses, weights=np.full(len(keys), key_weight))
    # hitogata estimate --landmarks: the body at the keyframe file's stature
    settings = settings or EstimateSettings()
    body = get_body(BodyParams(height_m=fit.height_m))
    video = read_frames(data / f"{view}.mp4", cam, scale, poses)
    rng = video.range
    targets, masks = landmark_inputs(raw[view], video.source_camera, video.camera, rng.start,
                                     rng.stop, settings.landmark_sigma)  # fmt: skip
    t0 = time.perf_counter()
    est = estimate_motion(body, video.camera, video.images, local_frames(poses, rng), poses.qpos,
                          video.fps, settings, landmarks=targets, person_masks=masks,
                          key_weights=poses.weights)  # fmt: skip
    t["estimate_s_per_frame"] = (time.perf_counter() - t0) / lm.n_frames
    ours = body_points(body, est.qpos)[:, JOINT_POINTS]
    spline = body_points(body, est.spline_qpos)[:, JOINT_POINTS]

    # the peer: the model's world landmarks (camera axes, hips at 0) turned to the world,
    # as the model gave them and with the left/right fix the estimate's input had
    def placed(world: np.ndarray) -> np.ndarray:
        p = world[:, LANDMARKS] @ cam.rotation.T
        return p + (ref[:, _HIPS].mean(1) - p[:, _HIPS].mean(1))[:, None]  # on the hips

    peer, peer_fixed = placed(raw[view].world), placed(lm.world)
    row = {"view": view, "keyframes": keys.tolist(), "height_m": body.params.height_m, "frames_scored":
           int(np.isfinite(ref).all(-1).any(-1).sum()), "joints_scored": int(np.isfinite(ref).all(-1).sum()),
           "peer": scores(peer, ref), "peer_sides_fixed": scores(peer_fixed, ref),
           "spline": scores(spline, ref), "estimate": scores(ours, ref),
           "keyframe_reprojection_px": float(np.median(fit.reprojection_px)),
           "self_check": est.self_check.summary() if est.self_check else None, "seconds": t}  # fmt: skip
    for k in ("peer", "peer_sides_fixed"):  # hip-centred: only relative figures mean anything
        row[k]["mpjpe_mm"] = None
    unseen = {}
    for n, c, x in zip(others, ocams, opix):
        uv, _ = c.project(ours)
        unseen[n] = float(np.nanmedian(np.linalg.norm(uv - x, axis=-1)))
    row["unseen_reprojection_px"] = unseen
    if save is not None:  # the joints of each, to look at frame by frame
        save.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(save / f"{view}.npz", reference=ref, peer=peer, spline=spline,
                            estimate=ours, qpos=est.qpos, spline_qpos=est.spline_qpos,
                            keyframes=keys, joints=np.array(JOINTS))  # fmt: skip
    return row


def _stature(text: str) -> float | str:
    """``--height``: ``"floor"`` or metres."""
    if text.strip().lower() == FLOOR:
        return FLOOR
    try:
        return float(text)
    except ValueError:
        raise SystemExit(f"--height must be metres or 'floor', got {text!r}") from None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.real_video", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--data", default=str(DATA), help="folder with Calib.toml and camNN.mp4 "
                    "(default ../shared/video/pose2sim_single_person)")  # fmt: skip
    ap.add_argument("--views", default="cam01,cam02,cam03")
    ap.add_argument("--auto", type=int, default=8, help="automatic keyframes (default 8)")
    ap.add_argument("--every", type=int, help="keyframes every K frames instead of --auto "
                    "(1: the keyframe fit at every frame, no estimate between)")  # fmt: skip
    ap.add_argument("--scale", type=float, default=0.25, help="estimation scale (default 0.25)")
    ap.add_argument("--max-px", type=float, default=30.0,
                    help="reference points must reproject within this in both views (px)")  # fmt: skip
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    ap.add_argument("--height", default=FLOOR,
                    help="the subject's stature: 'floor' (default, as hitogata keyframes "
                    "--height floor) or metres (the body built at that stature and fitted, "
                    "as hitogata keyframes --height M)")  # fmt: skip
    ap.add_argument("--key-weight", type=float,
                    help="the keyframes' weight (default: as hitogata keyframes writes them; "
                    "1: exact)")  # fmt: skip
    ap.add_argument("--json", help="write the rows here")
    ap.add_argument("--save", help="write each view's joints (reference, peer, spline, "
                    "estimate; m, world) to DIR/VIEW.npz")  # fmt: skip
    args = ap.parse_args(argv)
    settings = EstimateSettings(**json.loads(args.settings))
    height = _stature(args.height)
    data = Path(args.data)
    if not (data / "Calib.toml").is_file():
        print(f"real_video: the Pose2Sim recording is not in {data} (no Calib.toml there); it "
              "is not part of the repository: give its folder with --data", file=sys.stderr)  # fmt: skip
        return 2
    choice = KeyframeChoice(every=args.every) if args.every else KeyframeChoice(auto=args.auto)
    rows = []
    for view in args.views.split(","):
        rows.append(run_view(view, data, choice, args.scale, args.max_px, settings,
                             Path(args.save) if args.save else None, args.key_weight, height))  # fmt: skip
        r = rows[-1]
        print(f"{view}: PA-MPJPE peer {r['peer']['pa_mpjpe_mm']:.0f} (sides fixed "
              f"{r['peer_sides_fixed']['pa_mpjpe_mm']:.0f}) spline "
              f"{r['spline']['pa_mpjpe_mm']:.0f} estimate {r['estimate']['pa_mpjpe_mm']:.0f} mm",
              file=sys.stderr, flush=True)  # fmt: skip
        if args.json:
            Path(args.json).write_text(json.dumps(rows))
    head = "| view | what | MPJPE mm | root-aligned mm | PA-MPJPE mm |"
    print(head + "\n|---|---|---|---|---|")
    for r in rows:
        for what in ("peer", "peer_sides_fixed", "spline", "estimate"):
            s = r[what]
            mp = "-" if s["mpjpe_mm"] is None else f"{s['mpjpe_mm']:.0f}"
            print(
                f"| {r['view']} | {what} | {mp} | {s['root_mpjpe_mm']:.0f} | {s['pa_mpjpe_mm']:.0f} |"
            )
    for r in rows:
        print(f"{r['view']}: {r['frames_scored']} frames / {r['joints_scored']} joints with a "
              f"reference; keyframes {r['keyframes']} (median reprojection "
              f"{r['keyframe_reprojection_px']:.1f} px); reprojection in the unseen views "
              + ", ".join(f"{k} {v:.0f} px" for k, v in r["unseen_reprojection_px"].items())
              + f"; seconds {json.dumps({k: round(v, 3) for k, v in r['seconds'].items() if v})}"
              + (f"; {r['self_check']}" if r["self_check"] else ""))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
