"""The benchmark motions and synthetic cases the scripts share.

Motions (names as ``--motions`` takes them, comma-separated; a group name picks its
members):

- ``clips`` (:data:`CLIPS`): every clip in tests/data/motions: walk (deepmimic_walk, one
  cycle closed and tiled 3 times on a treadmill, 115 frames), run (deepmimic_run tiled 4
  times, 97), cmu (cmu_playground at 30 fps, frames 120-269), mixamo (mixamo_walk, 69),
  mocapbank (mocapbank_sample, frames 0-149).
- ``variants`` (:data:`VARIANTS`): the clips changed as ``hitogata synth`` can change
  them: ``~mirror`` (left and right swapped), ``~reverse`` (time-reversed),
  ``~speed1.5`` / ``~speed0.7`` (played faster or slower at the same frame rate),
  ``~front``, ``~side``, ``~back``, ``~high`` (other camera views; the default is a
  three-quarter view from the front left). Written ``CLIP~VARIANT[~VARIANT]``; the group
  has one variant of each kind.
- ``unseen`` (:data:`UNSEEN`): procedural motions of kinds no clip contains
  (:mod:`estimation.synthetic.procedural`): spin (720 degrees), cartwheel, punch, kick,
  jump.

:data:`TUNED` (walk and run) are the clips the estimator's defaults were chosen on;
their variants count as tuned too (:func:`family`).

:func:`synthetic_case` renders a benchmark motion as ``hitogata synth`` renders it (the
textured body, keyframes every K frames from the truth, optionally noisy) and reads the
video back as an estimate reads it; :func:`render_case` does the same for any motion.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel import Body, Motion, get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.formats.retarget import import_motion
from bodymodel.poses import PoseSet, load_poses
from bodymodel.skeleton import HINGES, ROOT_QUAT
from bodymodel.variants import mirror, retime, reverse
from bodymodel.video import VideoReader
from estimation.synthetic import PROCEDURAL, VIEWS, SynthResult, framing_camera, synthesise

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "motions"
"""The bundled clips (in the repository)."""
CLIPS = ("walk", "run", "cmu", "mixamo", "mocapbank")
TUNED = ("walk", "run")
VARIANTS = ("walk~mirror", "run~reverse", "cmu~high", "mixamo~speed1.5", "mixamo~side",
            "mocapbank~front")  # fmt: skip
UNSEEN = ("spin", "cartwheel~front", "punch", "kick", "jump")
GROUPS = {"clips": CLIPS, "variants": VARIANTS, "unseen": UNSEEN}

_HORIZONTAL = slice(0, 2)  # the root's x and y (m)
_HEIGHT = 2  # the root's z (m)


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
    closed[:, HINGES] += s * (q[0, HINGES] - q[-1, HINGES])
    closed[:, _HEIGHT] += s[:, 0] * (q[0, _HEIGHT] - q[-1, _HEIGHT])
    rots = Rotation.from_quat(q[:, ROOT_QUAT], scalar_first=True)
    fix = (rots[-1].inv() * rots[0]).as_rotvec()
    closed[:, ROOT_QUAT] = (rots * Rotation.from_rotvec(s * fix)).as_quat(scalar_first=True)
    step = q[-1, _HORIZONTAL] - q[0, _HORIZONTAL]
    if treadmill:
        closed[:, _HORIZONTAL] -= s * step
        step = np.zeros(2)
    parts = []
    for i in range(copies):
        c = closed[:-1].copy()
        c[:, _HORIZONTAL] += i * step
        parts.append(c)
    last = closed[-1:].copy()
    last[:, _HORIZONTAL] += (copies - 1) * step
    return Motion.from_qpos(np.vstack([*parts, last]), motion.fps, motion.body)


def base_clip(name: str) -> Motion:
    """One of :data:`CLIPS` or :data:`UNSEEN` (without its variants) as a motion."""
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
    """The clip a motion spec is a variant of (``walk~mirror`` -> ``walk``)."""
    return spec.split("~")[0]


def expand(names: str) -> list[str]:
    """Comma-separated motion specs and group names (:data:`GROUPS`) as a list of specs."""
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


def render_case(motion: Motion, every: int, noise: float, seed: int,
                size: tuple[int, int] = (320, 240), lighting: str = "lit",
                view: str | None = None) -> SyntheticCase:  # fmt: skip
    """Render ``motion`` as ``hitogata synth`` does at ``size`` (width, height) with
    keyframes every ``every`` frames and ``noise`` deg of keyframe noise (seeded by
    ``seed``), lit as ``lighting`` says (:data:`estimation.synthetic.LIGHTINGS`), seen
    from ``view`` (a key of :data:`estimation.synthetic.VIEWS`; None: the default
    three-quarter view), and read it back."""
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


def synthetic_case(spec: str, every: int, noise: float, seed: int,
                   size: tuple[int, int] = (320, 240), lighting: str = "lit") -> SyntheticCase:  # fmt: skip
    """The benchmark motion ``spec`` (:func:`make_motion`: its view too) rendered and read
    back by :func:`render_case` (320x240 by default)."""
    motion, view = make_motion(spec)
    return render_case(motion, every, noise, seed, size, lighting, view)
