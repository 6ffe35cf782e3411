"""The procedural jump: a counter-movement jump on the spot, with a ballistic flight.

A flight phase needs a ballistic root, so the jump is built differently from the other
procedural motions (:mod:`estimation.synthetic.procedural`): the root height is designed
(a quintic push, the parabola, the landing mirrored in time) and the legs are solved
from it by two-link inverse kinematics with the sole's lowest corner on the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bodymodel.body import Body
from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES
from estimation.synthetic.keyed import (
    GRAVITY_MPS2,
    KeyedPose,
    checked_body,
    keyed,
    number,
    pose_qpos,
    quintic,
)

_TAKEOFF_HIP = (-0.14, 0.86)
"""Jump take-off: the hip this far forward of and above the ankle, in leg lengths (thigh
plus shank), knees at 59 deg for the default body."""
_FLIGHT_HIP = 0.976
"""Jump flight: the hip this far above the ankle, in leg lengths (knees at 19 deg)."""


class _Leg:
    """Sagittal two-link leg with its rigid foot: the hip relative to the ankle, and the
    height of the ankle above the floor when the foot's lowest corner touches it."""

    def __init__(self, body: Body) -> None:
        g = body.geometry
        self.a, self.b, self.ankle = g.thigh, g.shank, g.ankle_height
        self.toe, self.heel = 0.8 * g.foot, -0.2 * g.foot  # ahead of / behind the ankle
        self.length = g.thigh + g.shank

    def ik(self, hx: np.ndarray, hz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World pitch (rad, about +y) of the thigh and the shank for a hip at ``hx``
        forward and ``hz`` above the ankle (m), knee forward."""
        a, b = self.a, self.b
        r = np.hypot(hx, hz)
        beta = np.arccos(np.clip((b * b + r * r - a * a) / (2 * b * r), -1.0, 1.0))
        shank = np.arctan2(hx, hz) + beta
        thigh = np.arctan2(hx - b * np.sin(shank), hz - b * np.cos(shank))
        return thigh, shank

    def fk(self, thigh: np.ndarray, shank: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hip forward of and above the ankle (m) for world pitches (rad)."""
        hx = self.b * np.sin(shank) + self.a * np.sin(thigh)
        hz = self.b * np.cos(shank) + self.a * np.cos(thigh)
        return hx, hz

    def ankle_height(self, shank: np.ndarray) -> np.ndarray:
        """Ankle above the floor (m) with the lowest sole corner on it."""
        s = np.sin(shank)
        return np.maximum(self.toe * s, self.heel * s) + self.ankle * np.cos(shank)

    def root_height(self, hx: np.ndarray, hz: np.ndarray) -> np.ndarray:
        return hz + self.ankle_height(self.ik(hx, hz)[1])


def jump(height_m: float = 0.3, *, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A counter-movement jump on the spot: crouch, take off, fly, land, stand up.

    100 frames at 30 fps by default. After 0.6 s standing the body crouches in 0.65 s
    (knees to 90 deg with the shanks 18 deg forward, so it sinks onto the balls of its
    feet with the heels up; hips to -92 deg with the pelvis tilted 20 deg forward and
    the chest 30 deg more; the pelvis drops from 0.93 to 0.68 m and moves 0.25 m
    back) while the arms swing back to +50 deg. A push of 0.16 s then lifts the pelvis
    0.21 m and it leaves the floor at ``sqrt(2 g height_m)`` upwards (2.43 m/s by
    default) with the knees at 59 deg; in the air they straighten to 19 deg within
    0.05 s, the arms swing forward and up to -150 deg and the pelvis
    rises ``height_m`` above its take-off height (the jump height of a flight-time
    measurement; the feet clear the floor by 0.26 m by default). The landing is the
    take-off played backwards: the second half mirrors the first in time about the
    apex, so the body lands where it took off.

    On the floor the root height is a designed C2 curve (the crouch, then a quintic
    push that ends with the flight's velocity and acceleration -g, then the parabola)
    and the legs are solved for it by two-link inverse kinematics with the sole's
    lowest corner (the toes, once the heels are up) on the floor.

    Args:
        height_m: rise of the pelvis from take-off to the apex (m, 0.05 to 0.6).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = checked_body(fps, body)
    if not 0.05 <= number("height_m", height_m) <= 0.6:
        raise InputError(f"height_m must be within [0.05, 0.6] m, got {height_m}")
    leg = _Leg(body)
    plan = _jump_plan(leg, height_m, fps)
    t = np.arange(plan.n) / fps
    th = t[t <= plan.t_apex + 1e-9]
    hx, hz, root_z = _jump_hip_path(leg, plan, th)
    half = _jump_first_half(leg, plan, th, hx, hz, root_z)
    # the second half mirrors the first in time about the apex: frame j is frame n-1-j
    q = np.concatenate([half, half[plan.n - 1 - np.arange(len(th), plan.n)]])
    return Motion.from_qpos(q, fps, body.params)


@dataclass(frozen=True)
class _JumpPlan:
    """The jump's timing (s) and key hip placements (m, the hip relative to the ankle).

    Attributes:
        n: frames; the apex lies halfway between the first and the last.
        t_stand, t_crouch, t_off, t_apex: standing ends, the crouch's bottom, take-off,
            the apex.
        v0: take-off speed (m/s), ``sqrt(2 g height_m)``.
        crouch_shank, crouch_knee: the crouch's shank pitch and knee angle (rad).
        hx_c, hz_c, z_c: the crouch's hip forward of and above the ankle, and its root
            height.
        hx_off, hz_off, z_off: the same at take-off.
    """

    n: int
    t_stand: float
    t_crouch: float
    t_off: float
    t_apex: float
    v0: float
    crouch_shank: float
    crouch_knee: float
    hx_c: float
    hz_c: float
    z_c: float
    hx_off: float
    hz_off: float
    z_off: float


def _jump_plan(leg: _Leg, height_m: float, fps: float) -> _JumpPlan:
    """The timing that puts the apex halfway through a whole number of frames."""
    g = GRAVITY_MPS2
    v0 = math.sqrt(2 * g * height_m)
    t_crouch = 1.25  # the bottom of the crouch (s), after 0.6 s standing and 0.65 s down
    # the crouch: shank and knee angles (rad), the hip behind the ankle
    crouch_shank, crouch_knee = np.deg2rad(18.0), np.deg2rad(90.0)
    hx_c, hz_c = leg.fk(np.array(crouch_shank - crouch_knee), np.array(crouch_shank))
    z_c = float(leg.root_height(hx_c, hz_c))
    hx_off, hz_off = (leg.length * k for k in _TAKEOFF_HIP)
    z_off = float(leg.root_height(np.array(hx_off), np.array(hz_off)))
    push = 0.9 * 2 * (z_off - z_c) / v0  # about the time a constant push would need
    t_off = t_crouch + push
    t_apex = t_off + v0 / g
    n = round(2 * t_apex * fps) + 1
    t_apex = (n - 1) / (2 * fps)  # the apex halfway between the first and last frame
    t_off = t_apex - v0 / g
    t_crouch = t_off - push
    t_stand = t_crouch - 0.65
    return _JumpPlan(n, t_stand, t_crouch, t_off, t_apex, v0, crouch_shank, crouch_knee,
                     hx_c, hz_c, z_c, hx_off, hz_off, z_off)  # fmt: skip


def _jump_hip_path(leg: _Leg, plan: _JumpPlan, th: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Over the first half's times ``th``: the hip forward of and above the ankle (m)
    and the root height (m). The crouch in joint angles with the toe fixed; the push and
    the flight a designed root height with the legs solved for it."""
    g, v0, t_crouch, t_off = GRAVITY_MPS2, plan.v0, plan.t_crouch, plan.t_off
    z_c, z_off, hx_off, hz_off = plan.z_c, plan.z_off, plan.hx_off, plan.hz_off
    # the crouch, in joint angles from standing (knees 3 deg), with the toe fixed
    knee = keyed(th, [(plan.t_stand, np.deg2rad(3.0)), (t_crouch, plan.crouch_knee)])
    shank = keyed(th, [(plan.t_stand, 0.0), (t_crouch, plan.crouch_shank)])
    hx, hz = leg.fk(shank - knee, shank)
    root_z = leg.root_height(hx, hz)
    # the push and the flight: hip path designed, legs from inverse kinematics
    up = th > t_crouch
    hx[up] = keyed(th[up], [(t_crouch, float(plan.hx_c)), (t_off, hx_off)])
    z_push = quintic(th, t_crouch, t_off, (z_c, 0.0, 0.0), (z_off, v0, -g))
    ballistic = z_off + v0 * (th - t_off) - g / 2 * (th - t_off) ** 2
    root_z[up] = np.where(th[up] <= t_off, z_push[up], ballistic[up])
    # on the floor, the hip height over the ankle solves root_height(hx, hz) = root_z
    # (monotone over the push)
    grid = np.linspace(float(plan.hz_c) - 0.02, hz_off + 0.02, 4000)
    hx_keys = [(t_crouch, float(plan.hx_c)), (t_off, hx_off)]

    def pushed(times: np.ndarray) -> np.ndarray:
        z = quintic(times, t_crouch, t_off, (z_c, 0.0, 0.0), (z_off, v0, -g))
        x = keyed(times, hx_keys)
        out = np.empty(len(times))
        for i, (zi, xi) in enumerate(zip(z, x)):
            zs = leg.root_height(np.full_like(grid, xi), grid)
            if np.any(np.diff(zs) <= 0):
                raise RuntimeError("jump: the push leaves the range where the legs can be solved")
            out[i] = np.interp(zi, zs, grid)
        return out

    contact = up & (th <= t_off)
    hz[contact] = pushed(th[contact])
    # in the air the legs stop extending: the hip height over the ankle goes on from
    # its take-off rate and acceleration to _FLIGHT_HZ at rest, over the longest time
    # that does not overshoot (the knee stops within a few hundredths of a second)
    dt = 1e-3
    h2, h1, h0 = pushed(np.array([t_off - 2 * dt, t_off - dt, t_off]))
    rate, accel = (3 * h0 - 4 * h1 + h2) / (2 * dt), (h0 - 2 * h1 + h2) / dt**2
    top = _FLIGHT_HIP * leg.length
    fine = np.linspace(0.0, 1.0, 201)
    extend = 0.01
    for span in np.arange(0.01, min(0.3, plan.t_apex - t_off), 0.002):
        curve = quintic(t_off + span * fine, t_off, t_off + span, (hz_off, rate, accel),
                        (top, 0.0, 0.0))  # fmt: skip
        if curve.max() > top + 1e-6 or np.any(np.diff(curve) < -1e-9):
            break
        extend = span
    flying = th > t_off
    hz[flying] = quintic(th[flying], t_off, t_off + extend, (hz_off, rate, accel),
                         (top, 0.0, 0.0))  # fmt: skip
    return hx, hz, root_z


def _jump_first_half(leg: _Leg, plan: _JumpPlan, th: np.ndarray, hx: np.ndarray,
                     hz: np.ndarray, root_z: np.ndarray) -> np.ndarray:  # fmt: skip
    """(len(th), 37) the jump up to the apex: the legs from the hip path, the trunk's
    lean and the arms' swing, the ankles where they are."""
    t_stand, t_crouch, t_apex = plan.t_stand, plan.t_crouch, plan.t_apex
    thigh, shank = leg.ik(hx, hz)
    p = KeyedPose(th)
    pitch = keyed(th, [(t_stand, 0.0), (t_crouch - 0.1, np.deg2rad(20.0)), (t_apex, 0.0)])
    for side in "lr":
        p.hinges[:, HINGE_NAMES.index(f"knee_{side}_y")] = shank - thigh
        p.hinges[:, HINGE_NAMES.index(f"hip_{side}_y")] = thigh - pitch
    p.set("torso_y", [(t_stand, 0.0), (t_crouch - 0.1, 30.0), (t_apex, 0.0)])
    p.set("neck_y", [(t_stand, 0.0), (t_crouch - 0.1, -25.0), (t_apex, 0.0)])
    p.both("shoulder", "y", [(t_stand, 0.0), (t_crouch, 50.0), (t_apex - 0.05, -150.0)])
    p.both("shoulder", "x", [(t_stand, 5.0), (t_crouch, 12.0), (t_apex, 15.0)])
    p.both("elbow", "y", [(t_stand, -10.0), (t_crouch, -25.0), (t_apex, -15.0)])
    euler = np.column_stack([np.zeros_like(th), pitch, np.zeros_like(th)])
    half = pose_qpos(th, p, euler)
    half[:, 0] = hx - hx[0]  # the ankles stay where they are
    half[:, 2] = root_z
    return half
