"""Motion from one real camera, measured against the other calibrated cameras.

The Pose2Sim single-person recording (three synchronised, calibrated views, 60 fps, 100
frames; ``../shared/video/pose2sim_single_person``, BSD-3) is estimated from one view at
a time, the way a user would run it:

1. ``hitogata landmarks`` on every view (BlazePose on LiteRT, cached per video);
2. ``hitogata camera --from Calib.toml`` for the input view (its lens undistorted);
3. ``hitogata keyframes --auto N --height floor`` on the input view (the body fitted to
   its landmarks, its stature the one that puts the feet on the lab's floor);
4. ``hitogata estimate --landmarks`` on the input view at ``--scale``.

**The reference** is triangulated from the *other* views' 2D landmarks (undistorted,
confidence above 0.5, linear triangulation): with two views left there is no third to
outvote a wrong one, so a point is kept only where it reprojects within ``--max-px`` of
both views' landmarks and the two rays meet at an angle of at least 5 degrees. Every
view's landmarks get the left/right fix of :mod:`estimation.realvideo.sides` first (in cam02 the
pose model names the whole body wrongly for 36 frames; uncorrected, those frames
spoil the reference of the other two views).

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

    python benchmarks/real_video.py                     # every view in turn
    python benchmarks/real_video.py --views cam01 --auto 8 --scale 0.25
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from bodymodel.anthropometry import BodyParams  # noqa: E402
from bodymodel.body import get_body  # noqa: E402
from bodymodel.camera.calibration import read_calibration, undistort_pixels  # noqa: E402
from bodymodel.camera.pinhole import Camera  # noqa: E402
from bodymodel.video import VideoReader  # noqa: E402
from estimation.acquisition.auto_keyframes import auto_keyframes, every_keyframes  # noqa: E402
from estimation.body_points import POINT_NAMES, body_points  # noqa: E402
from estimation.realvideo.keyframe_fit import FITTED_KEY_WEIGHT, fit_keyframes  # noqa: E402
from estimation.realvideo.landmarks import extract_landmarks  # noqa: E402
from estimation.realvideo.sides import landmarks_with_consistent_sides  # noqa: E402
from estimation.realvideo.stature import scaled_poses, stature_from_floor  # noqa: E402
from estimation.refine.optimizer import EstimateSettings, estimate_motion  # noqa: E402
from estimation.refine.terms.landmark import targets_and_masks  # noqa: E402

DATA = _HERE.parent.parent / "shared" / "video" / "pose2sim_single_person"
JOINTS = ("shoulder_l", "shoulder_r", "elbow_l", "elbow_r", "wrist_l", "wrist_r", "hip_l",
          "hip_r", "knee_l", "knee_r", "ankle_l", "ankle_r")  # fmt: skip
MP_INDEX = {"shoulder_l": 11, "shoulder_r": 12, "elbow_l": 13, "elbow_r": 14, "wrist_l": 15,
            "wrist_r": 16, "hip_l": 23, "hip_r": 24, "knee_l": 25, "knee_r": 26, "ankle_l": 27,
            "ankle_r": 28}  # fmt: skip
_J = [MP_INDEX[j] for j in JOINTS]
_P = [POINT_NAMES.index(j) for j in JOINTS]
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


def scores(pred: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """MPJPE, root-aligned MPJPE and PA-MPJPE (mm) of (F, 12, 3) against the reference."""
    err = np.linalg.norm(pred - ref, axis=-1)
    root = lambda x: x - x[:, _HIPS].mean(1, keepdims=True)  # noqa: E731
    rel = np.linalg.norm(root(pred) - root(ref), axis=-1)
    return {"mpjpe_mm": float(np.nanmean(err) * 1e3), "root_mpjpe_mm": float(np.nanmean(rel) * 1e3),
            "pa_mpjpe_mm": float(np.nanmean(procrustes_error(pred, ref)) * 1e3)}  # fmt: skip


def run_view(view: str, data: Path, auto: int | str, scale: float, max_px: float,
             settings: EstimateSettings | None = None, save: Path | None = None,
             key_weight: float = FITTED_KEY_WEIGHT, height: str = "floor") -> dict:  # fmt: skip
    cams = {c.name: c.camera for c in read_calibration(data / "Calib.toml")}
    names = sorted(cams)
    t = {}
    lms = {}
    for name in names:
        run = extract_landmarks(data / f"{name}.mp4")
        # every view is cleaned as the commands clean their input: a view whose pose
        # model swaps left and right would otherwise spoil the reference
        lms[name], swaps = landmarks_with_consistent_sides(run.landmarks)
        t[f"side_swaps_{name}"] = swaps
        if name == view:
            raw_world = run.landmarks.world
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
        opix.append(undistort_pixels(c, lms[n].landmarks[:, _J]))
        oconf.append(np.nan_to_num(lms[n].confidence[:, _J]))
    ref = triangulate(ocams, opix, oconf, max_px)
    # keyframes
    body = get_body()
    if isinstance(auto, str):  # "every:K"
        keys = every_keyframes(lm.detected, int(auto.split(":")[1]))
    else:
        keys = auto_keyframes(lm.landmarks, lm.confidence, lm.detected, auto)
    if keys[0] != 0 or keys[-1] != lm.n_frames - 1:
        raise SystemExit(f"{view}: the person is not found in the first or last frame")
    t0 = time.perf_counter()
    fit = fit_keyframes(body, cam, undistort_pixels(cam, lm.landmarks[keys]),
                        lm.confidence[keys], lm.world[keys])  # fmt: skip
    t["keyframes_s_per_key"] = (time.perf_counter() - t0) / len(keys)
    if height == "floor":  # as hitogata keyframes --height floor
        stature, key_qpos = stature_from_floor(cam, body, fit.qpos)
    else:
        stature = float(height)
        key_qpos = scaled_poses(cam, fit.qpos, stature / body.params.height_m)
    body = get_body(BodyParams(height_m=stature))
    # estimate
    small = cam.scaled(scale)
    settings = settings or EstimateSettings()
    with VideoReader(
        data / f"{view}.mp4", scale=scale, camera=cam if cam.distortion else None
    ) as v:
        if v.source_size != cam.size:
            raise SystemExit(f"{view}: video {v.source_size} and camera {cam.size} differ")
        frames = v.read()
        fps = v.fps
    targets, masks = targets_and_masks(lm, cam, small, 0, lm.n_frames, settings.landmark_sigma)
    t0 = time.perf_counter()
    key_w = np.full(len(keys), key_weight)  # as hitogata keyframes writes them
    est = estimate_motion(body, small, frames, keys, key_qpos, fps, settings, landmarks=targets,
                          person_masks=masks, key_weights=key_w)  # fmt: skip
    t["estimate_s_per_frame"] = (time.perf_counter() - t0) / lm.n_frames
    ours = body_points(body, est.qpos)[:, _P]
    spline = body_points(body, est.spline_qpos)[:, _P]
    # the peer: the model's world landmarks (camera axes, hips at 0) turned to the world,
    # as the model gave them and with the left/right fix the estimate's input had
    def placed(world: np.ndarray) -> np.ndarray:
        p = world[:, _J] @ cam.rotation.T
        return p + (ref[:, _HIPS].mean(1) - p[:, _HIPS].mean(1))[:, None]  # on the hips

    peer, peer_fixed = placed(raw_world), placed(lm.world)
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--data", default=str(DATA), help="folder with Calib.toml and camNN.mp4")
    ap.add_argument("--views", default="cam01,cam02,cam03")
    ap.add_argument("--auto", type=int, default=8, help="automatic keyframes (default 8)")
    ap.add_argument("--every", type=int, help="keyframes every K frames instead of --auto "
                    "(1: the keyframe fit at every frame, no estimate between)")  # fmt: skip
    ap.add_argument("--scale", type=float, default=0.25, help="estimation scale (default 0.25)")
    ap.add_argument("--max-px", type=float, default=30.0,
                    help="reference points must reproject within this in both views (px)")  # fmt: skip
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    ap.add_argument("--height", default="floor",
                    help="the subject's stature: 'floor' (default, as hitogata keyframes "
                    "--height floor) or metres")  # fmt: skip
    ap.add_argument("--key-weight", type=float, default=FITTED_KEY_WEIGHT,
                    help=f"the keyframes' weight (default {FITTED_KEY_WEIGHT:g}, as hitogata "
                    "keyframes writes them; 1: exact)")  # fmt: skip
    ap.add_argument("--json", help="write the rows here")
    ap.add_argument("--save", help="write each view's joints (reference, peer, spline, "
                    "estimate; m, world) to DIR/VIEW.npz")  # fmt: skip
    args = ap.parse_args(argv)
    settings = EstimateSettings(**json.loads(args.settings))
    data = Path(args.data)
    if not (data / "Calib.toml").is_file():
        print(f"real_video: no Calib.toml in {data} (give --data)", file=sys.stderr)
        return 2
    rows = []
    for view in args.views.split(","):
        keys = f"every:{args.every}" if args.every else args.auto
        rows.append(run_view(view, data, keys, args.scale, args.max_px, settings,
                             Path(args.save) if args.save else None, args.key_weight,
                             args.height))  # fmt: skip
        r = rows[-1]
        print(f"{view}: PA-MPJPE peer {r['peer']['pa_mpjpe_mm']:.0f} (sides fixed "
              f"{r['peer_sides_fixed']['pa_mpjpe_mm']:.0f}) spline "
              f"{r['spline']['pa_mpjpe_mm']:.0f} estimate {r['estimate']['pa_mpjpe_mm']:.0f} mm",
              file=sys.stderr, flush=True)  # fmt: skip
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=1))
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
