"""Procedural test motions of kinds that no mocap clip in the repository contains.

The clips under ``tests/data/motions`` are walks, runs and playground moves; an
estimator tuned on them has never seen a pirouette, a cartwheel, a punch, a kick or a
jump. Each function here builds one such motion for a body from a few key poses, at any
frame rate, for checking estimation on unseen motion (``hitogata synth
procedural:NAME``).

How the motions are built (:mod:`estimation.synthetic.keyed`): hinge curves through
key values joined by minimum-jerk blends, the root height that keeps the lowest geom on
the floor, a support foot pinned by moving the root. Where the support passes from one
limb to another at a corner (the cartwheel's hand placements) the smoothed body hovers
for a frame or two.

- The jump is built differently, since a flight phase needs a ballistic root: the root
  height is designed (quintic push, parabola, mirrored landing) and the legs solved
  from it by two-link inverse kinematics with the sole's lowest corner on the floor.

Hinge signs (checked on renders): for a hanging limb a negative ``_y`` swings it
forward (hip and shoulder flexion), a negative ``elbow_y`` and a positive ``knee_y``
bend the joint; a positive ``shoulder_l_x`` / ``hip_l_x`` moves the left limb out to the
side (the right one needs a negative value); a positive ``torso_z`` turns the chest to
the left (right shoulder forward); a positive ``torso_y`` bends forward. The body's
foot is rigid on the shank (there is no ankle joint): a shank that leans forward points
the toes down, so crouches keep the shank near vertical or stand on the toes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial import ConvexHull

from bodymodel.body import Body
from bodymodel.errors import InputError
from bodymodel.kinematics import end_points, joint_centres
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES
from estimation.synthetic.jump import jump
from estimation.synthetic.keyed import (
    KeyedPose,
    Keys,
    checked_body,
    cruise,
    frame_times,
    keyed,
    min_jerk,
    number,
    pin,
    pose_qpos,
    settle,
)


def _guard(p: KeyedPose, keys_shoulder_y: Keys | float = -45.0) -> None:
    """Both fists up in front of the chin (a boxing guard)."""
    p.both("shoulder", "y", keys_shoulder_y)
    p.both("shoulder", "x", 12.0)
    p.both("shoulder", "z", -25.0)
    p.both("elbow", "y", -130.0)


# --- the motions ----------------------------------------------------------------------


def spin(turns: float = 2.0, *, duration_s: float = 4.0, fps: float = 30.0,
         body: Body | None = None) -> Motion:  # fmt: skip
    """Standing turn on the spot about the vertical axis (a pirouette-like spin).

    In the first 15 % of the time the body bends its knees to 20 deg (hips -20 deg:
    shanks vertical, feet flat) and lifts its arms 40 deg out to the sides with the
    elbows at -30 deg; between 10 % and 90 % the root turns by ``turns`` * 360 deg
    (positive: to the left, counter-clockwise seen from above) along a minimum-jerk
    curve, peak rate ``1.875 * turns * 360 / (0.8 duration_s)`` deg/s (422 deg/s by
    default), the head turned up to 20 deg ahead in proportion to the rate; in the
    last 15 % it stands up again. The feet turn on the spot about the pelvis axis.

    Args:
        turns: number of full turns (finite, |turns| <= 10).
        duration_s: length (s); the motion has ``round(duration_s * fps)`` frames
            (120 by default).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = checked_body(fps, body)
    if abs(number("turns", turns)) > 10:
        raise InputError(f"turns must be within [-10, 10], got {turns}")
    t = frame_times(duration_s, fps)
    d = float(duration_s)  # key times in fractions of it, the same at every rate
    p = KeyedPose(t)
    ramp = [(0.0, 0.0), (0.15 * d, 1.0), (0.85 * d, 1.0), (d, 0.0)]
    p.both("shoulder", "x", [(k, 40.0 * v) for k, v in ramp])
    p.both("elbow", "y", [(k, -30.0 * v) for k, v in ramp])
    p.both("knee", "y", [(k, 20.0 * v) for k, v in ramp])
    p.both("hip", "y", [(k, -20.0 * v) for k, v in ramp])
    s = (t - 0.1 * d) / (0.8 * d)
    yaw = 2 * np.pi * turns * min_jerk(s)
    # the head turns ahead of the body, in proportion to the turning rate (the
    # minimum-jerk rate 30 s^2 (1 - s)^2 over its peak 30 / 16)
    s = np.clip(s, 0.0, 1.0)
    lead = np.sign(turns) * 16.0 * s**2 * (1.0 - s) ** 2
    p.hinges[:, HINGE_NAMES.index("neck_z")] = np.deg2rad(20.0) * lead
    euler = np.column_stack([yaw, np.zeros_like(t), np.zeros_like(t)])
    q = settle(body, pose_qpos(t, p, euler), fps)
    return Motion.from_qpos(q, fps, body.params)


def _hull_perimeter(body: Body, q: np.ndarray) -> float:
    """Perimeter (m) of the convex hull of one pose's geom extremities in the y-z plane."""
    pts = np.concatenate(
        [joint_centres(body, q)[0], np.array([v[0] for v in end_points(body, q).values()])]
    )
    hull = ConvexHull(pts[:, 1:3])
    return float(hull.area)  # in 2-D, scipy's "area" is the perimeter


def cartwheel(*, duration_s: float = 3.0, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A cartwheel to the body's right: a full roll about the forward axis.

    In the first 18 % of the time the arms rise sideways to 165 deg of abduction and the
    legs open to 40 deg each (knees 5 deg); between 15 % and 85 % the root rolls by
    360 deg about its forward (x) axis (:func:`cruise` with 0.3 ramps: a steady
    248 deg/s by default) while travelling along -y, the body's right, by the
    perimeter of the star-shaped pose in its frontal plane (5.5 m), as a wheel rolls
    without slipping; in the last 18 % it closes back to standing, facing +x all the
    while. The support passes from the right foot to the right hand, the left hand,
    the left foot and back to both feet. The pose is rigid, so at each hand-foot
    transfer the pelvis would drop and rise at a corner; the smoothing of the root
    height leaves the body up to 0.15 m above the floor for a frame or two there.

    Args:
        duration_s: length (s); ``round(duration_s * fps)`` frames (90 by default).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = checked_body(fps, body)
    t = frame_times(duration_s, fps)
    d = float(duration_s)
    p = KeyedPose(t)
    ramp = [(0.0, 0.0), (0.18 * d, 1.0), (0.82 * d, 1.0), (d, 0.0)]
    p.both("shoulder", "x", [(k, 165.0 * v) for k, v in ramp])
    p.both("elbow", "y", [(k, -5.0 * v) for k, v in ramp])
    p.both("hip", "x", [(k, 40.0 * v) for k, v in ramp])
    p.both("knee", "y", [(k, 5.0 * v) for k, v in ramp])
    p.set("neck_x", [(k, 10.0 * v) for k, v in ramp])  # looks towards the leading hand
    roll = 2 * np.pi * cruise((t - 0.15 * d) / (0.7 * d), 0.3)
    euler = np.column_stack([np.zeros_like(t), np.zeros_like(t), roll])
    q = pose_qpos(t, p, euler)
    star = q[np.argmin(np.abs(t - 0.5 * d))].copy()
    star[3:7] = [1.0, 0.0, 0.0, 0.0]
    travel = _hull_perimeter(body, star)
    q[:, 1] = -travel * roll / (2 * np.pi)
    # a little more smoothing: the support passes between limbs at sharp corners
    q = settle(body, q, fps, smooth_s=0.05)
    return Motion.from_qpos(q, fps, body.params)


def punch(*, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A boxing stance, a fast right straight punch, then a left one.

    65 frames at 30 fps (2.17 s; other rates keep the timing in seconds). Orthodox
    stance throughout: pelvis turned 20 deg to the right, left foot forward (hip -25,
    knee 25 deg, shank vertical), right foot back on its toes (hip +10, knee 25 deg),
    chest 10 deg forward, chin tucked, both fists up at the chin (shoulder flexion -45,
    abduction 12, internal rotation 25, elbow -130 deg). From frame 10 the right arm
    extends in 5 frames: elbow -130 -> -3 deg, shoulder -45 -> -98 deg (with the chest
    leaning 10 deg the arm ends horizontal), the chest turning 20 deg to the left so
    the fist goes straight along +x; it holds 3 frames and comes back in 9. From frame
    33 the left arm does the same, the chest turning 5 deg back towards square (the
    jab goes 15 deg to the right of +x). Minimum-jerk blends: the elbow's
    peak rate is 1.875 * 127 deg / (5 / 30 s) = 1430 deg/s.

    Args:
        fps: frame rate (Hz, >= 10); the timing is in seconds.
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = checked_body(fps, body)
    f = 1.0 / 30.0  # key times are written in frames of a 30 fps clip
    t = frame_times(65 * f, fps)
    p = KeyedPose(t)
    p.set("hip_l_y", -25.0)
    p.set("knee_l_y", 25.0)
    p.set("hip_r_y", 10.0)
    p.set("knee_r_y", 25.0)
    p.both("hip", "x", 6.0)
    p.set("torso_y", 10.0)
    p.set("neck_y", 10.0)
    _guard(p)
    # right straight: frames 10-15 out, 18-27 back; left: 33-38 out, 41-50 back
    right = [(10 * f, 0.0), (15 * f, 1.0), (18 * f, 1.0), (27 * f, 0.0)]
    left = [(33 * f, 0.0), (38 * f, 1.0), (41 * f, 1.0), (50 * f, 0.0)]

    def blend(keys: Keys, rest: float, hit: float) -> list[tuple[float, float]]:
        return [(k, rest + (hit - rest) * v) for k, v in keys]

    p.set("elbow_r_y", blend(right, -130.0, -3.0))
    p.set("shoulder_r_y", blend(right, -45.0, -98.0))
    p.set("shoulder_r_x", blend(right, -12.0, 8.0))
    p.set("shoulder_r_z", blend(right, 25.0, 0.0))
    p.set("elbow_l_y", blend(left, -130.0, -3.0))
    p.set("shoulder_l_y", blend(left, -45.0, -98.0))
    p.set("shoulder_l_x", blend(left, 12.0, -8.0))
    p.set("shoulder_l_z", blend(left, -25.0, 0.0))
    p.hinges[:, HINGE_NAMES.index("torso_z")] = np.deg2rad(
        keyed(t, blend(right, 0.0, 20.0)) + keyed(t, blend(left, 0.0, 5.0))
    )
    euler = np.column_stack([np.full(len(t), np.deg2rad(-20.0)), np.zeros((len(t), 2))])
    q = settle(body, pose_qpos(t, p, euler), fps)
    return Motion.from_qpos(q, fps, body.params)


def kick(*, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A front kick with the right leg, arms in a guard.

    70 frames at 30 fps (2.33 s; other rates keep the timing in seconds). From a
    stance on soft knees (15 deg, hips -15 deg, feet flat) the right knee comes up
    over frames 8-22 (hip flexion -80 deg, knee 100 deg), the shank snaps out in 5
    frames (knee 100 -> 10 deg, hip -85 deg; peak knee rate 1010 deg/s), holds 3
    frames, re-chambers in 8 and the foot is back down at frame 52. The chest leans
    back 10 deg and the support knee bends to 20 deg while the leg is up; the left
    fist comes forward (shoulder -60 deg), the right one back (-20 deg).

    Args:
        fps: frame rate (Hz, >= 10); the timing is in seconds.
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = checked_body(fps, body)
    f = 1.0 / 30.0
    t = frame_times(70 * f, fps)
    p = KeyedPose(t)
    p.set("hip_r_y", [(8 * f, -15.0), (22 * f, -80.0), (27 * f, -85.0), (30 * f, -85.0),
                      (38 * f, -80.0), (52 * f, -15.0)])  # fmt: skip
    p.set("knee_r_y", [(8 * f, 15.0), (22 * f, 100.0), (27 * f, 10.0), (30 * f, 10.0),
                       (38 * f, 100.0), (52 * f, 15.0)])  # fmt: skip
    support = [(6 * f, 15.0), (20 * f, 20.0), (42 * f, 20.0), (54 * f, 15.0)]
    p.set("knee_l_y", support)
    p.set("hip_l_y", [(k, -v) for k, v in support])
    p.set("torso_y", [(8 * f, 5.0), (22 * f, -10.0), (38 * f, -10.0), (52 * f, 5.0)])
    p.set("neck_y", [(8 * f, 0.0), (22 * f, 12.0), (38 * f, 12.0), (52 * f, 0.0)])
    _guard(p)
    p.set("shoulder_l_y", [(8 * f, -45.0), (24 * f, -60.0), (38 * f, -60.0), (52 * f, -45.0)])
    p.set("shoulder_r_y", [(8 * f, -45.0), (24 * f, -20.0), (38 * f, -20.0), (52 * f, -45.0)])
    q = pin(body, pose_qpos(t, p), "ankle_l")  # the support foot stays where it is
    q = settle(body, q, fps)
    return Motion.from_qpos(q, fps, body.params)


PROCEDURAL: dict[str, Callable[..., Motion]] = {
    "spin": spin,
    "cartwheel": cartwheel,
    "punch": punch,
    "kick": kick,
    "jump": jump,
}
"""The procedural motions by name; each takes keyword ``fps`` and ``body``."""


def procedural(name: str, **options: object) -> Motion:
    """The procedural motion ``name`` (see :data:`PROCEDURAL`) with its options.

    Raises:
        InputError: naming the valid motions when ``name`` is unknown.
    """
    try:
        make = PROCEDURAL[name]
    except KeyError:
        raise InputError(
            f"unknown procedural motion {name!r}; valid names are {', '.join(PROCEDURAL)}"
        ) from None
    return make(**options)
