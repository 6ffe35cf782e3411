"""Finite differences (eqs 11-12), inverse dynamics by mj_inverse and its physics, and the
per-link sums of eq 13."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import bodymodel.anthropometry as anth
from bodymodel.anthropometry import BodyParams
from bodymodel.body import get_body
from bodymodel.dynamics.differences import central_differences, motion_derivatives
from bodymodel.dynamics.inverse import (
    LINK_DOFS,
    Torques,
    inverse_dynamics,
    inverse_dynamics_states,
    inverse_model,
    link_torque_norms,
    link_torque_sq,
    tau_k,
)
from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import (
    DOF_NAMES,
    HINGE_DOF,
    HINGE_DOFS,
    HINGE_NAMES,
    HINGE_QPOS,
    HINGES,
    LINK_NAMES,
    ROOT_ANGULAR,
    ROOT_LINEAR,
    ROOT_POS,
    ROOT_QUAT,
)

G = 9.81
TOL = 1e-9


def hinge(name: str) -> int:
    """Index of a hinge in qvel / tau."""
    return 6 + HINGE_NAMES.index(name)


# --- differences ------------------------------------------------------------------------

AMP = np.linspace(0.2, 0.8, 30)
OMEGA = np.linspace(1.0, 6.0, 30)  # rad/s
PHASE = np.linspace(0.0, 3.0, 30)


def analytic_qpos(t: np.ndarray) -> np.ndarray:
    """Sinusoidal hinges, a curved root path, and the pelvis turning about a changing axis:
    R(t) = Rz(alpha) Rx(beta), alpha = sin(1.3 t), beta = 0.5 cos(0.7 t)."""
    q = np.zeros((len(t), 37))
    q[:, 0] = 1.1 * t
    q[:, 1] = 0.3 * np.sin(2.0 * t)
    q[:, 2] = 0.9 + 0.05 * np.cos(3.0 * t)
    alpha, beta = np.sin(1.3 * t), 0.5 * np.cos(0.7 * t)
    rot = Rotation.from_euler("z", alpha[:, None]) * Rotation.from_euler("x", beta[:, None])
    q[:, ROOT_QUAT] = rot.as_quat(scalar_first=True)
    q[:, HINGES] = AMP * np.sin(OMEGA * t[:, None] + PHASE)
    return q


def analytic_rates(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """qvel and qacc of :func:`analytic_qpos`; the pelvis' angular velocity in its own axes
    is (beta', alpha' sin beta, alpha' cos beta)."""
    v = np.zeros((len(t), 36))
    a = np.zeros((len(t), 36))
    v[:, 0], a[:, 0] = 1.1, 0.0
    v[:, 1], a[:, 1] = 0.6 * np.cos(2.0 * t), -1.2 * np.sin(2.0 * t)
    v[:, 2], a[:, 2] = -0.15 * np.sin(3.0 * t), -0.45 * np.cos(3.0 * t)
    al, dal, ddal = np.sin(1.3 * t), 1.3 * np.cos(1.3 * t), -1.69 * np.sin(1.3 * t)
    be, dbe, ddbe = 0.5 * np.cos(0.7 * t), -0.35 * np.sin(0.7 * t), -0.245 * np.cos(0.7 * t)
    del al
    v[:, 3], v[:, 4], v[:, 5] = dbe, dal * np.sin(be), dal * np.cos(be)
    a[:, 3] = ddbe
    a[:, 4] = ddal * np.sin(be) + dal * dbe * np.cos(be)
    a[:, 5] = ddal * np.cos(be) - dal * dbe * np.sin(be)
    v[:, HINGE_DOFS] = AMP * OMEGA * np.cos(OMEGA * t[:, None] + PHASE)
    a[:, HINGE_DOFS] = -AMP * OMEGA**2 * np.sin(OMEGA * t[:, None] + PHASE)
    return v, a


def test_differences_match_analytic_rates_to_second_order() -> None:
    errors = []
    for fps in (60.0, 120.0):
        h = 1.0 / fps
        t = np.arange(int(3 * fps)) * h
        d = central_differences(analytic_qpos(t), fps)
        np.testing.assert_array_equal(d.frames, np.arange(1, len(t) - 1))
        np.testing.assert_array_equal(d.qpos, analytic_qpos(t)[1:-1])
        v, a = analytic_rates(t[1:-1])
        ev, ea = np.abs(d.qvel - v), np.abs(d.qacc - a)
        # the sine's truncation error of eqs 11-12: A w^3 H^2 / 6 and A w^4 H^2 / 12
        assert (ev[:, HINGE_DOFS] <= AMP * OMEGA**3 * h**2 / 6 * (1 + 1e-6) + 1e-12).all()
        assert (ea[:, HINGE_DOFS] <= AMP * OMEGA**4 * h**2 / 12 * (1 + 1e-6) + 1e-9).all()
        errors.append(
            (
                ev[:, ROOT_ANGULAR].max(),
                ea[:, ROOT_ANGULAR].max(),
                ev[:, ROOT_LINEAR].max(),
                ea[:, ROOT_LINEAR].max(),
            )
        )
    # O(H^2): halving H divides every error by about 4, the pelvis' rotation included
    ratios = np.array(errors[0]) / np.array(errors[1])
    assert ((ratios > 3.6) & (ratios < 4.4)).all(), ratios
    assert errors[1][0] < 1e-4 and errors[1][1] < 1e-3


def test_constant_rate_rotation_is_exact_in_the_body_frame() -> None:
    """A pelvis turning at 2 rad/s about a fixed world axis has a constant angular
    velocity R0^T axis * 2 in its own axes and no angular acceleration."""
    fps, rate = 50.0, 2.0
    t = np.arange(40) / fps
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    r0 = Rotation.from_euler("xyz", [0.4, -1.0, 2.0])
    q = np.zeros((len(t), 37))
    q[:, ROOT_QUAT] = (Rotation.from_rotvec(rate * t[:, None] * axis) * r0).as_quat(
        scalar_first=True
    )
    d = central_differences(q, fps)
    np.testing.assert_allclose(d.qvel[:, ROOT_ANGULAR], np.tile(r0.inv().apply(axis) * rate, (38, 1)),
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(d.qacc[:, ROOT_ANGULAR], 0.0, atol=1e-9)


def test_hinge_differences_agree_with_mj_differentiate_pos() -> None:
    body = get_body()
    fps = 30.0
    q = analytic_qpos(np.arange(20) / fps)
    d = central_differences(q, fps)
    ref = np.empty(36)
    for i, f in enumerate(d.frames):
        mujoco.mj_differentiatePos(body.model, ref, 2.0 / fps, q[f - 1], q[f + 1])
        np.testing.assert_allclose(d.qvel[i, HINGE_DOFS], ref[HINGE_DOFS], rtol=0, atol=1e-12)
        np.testing.assert_allclose(d.qvel[i, ROOT_LINEAR], ref[ROOT_LINEAR], rtol=0, atol=1e-12)


def test_differences_need_three_frames() -> None:
    q = np.tile(get_body().standing_qpos(), (2, 1))
    with pytest.raises(InputError, match="at least 3 frames"):
        central_differences(q, 30.0)
    with pytest.raises(InputError, match="shape"):
        central_differences(np.zeros((5, 30)), 30.0)
    d = motion_derivatives(Motion(np.tile(get_body().standing_qpos(), (3, 1)), 25.0))
    assert d.frames.tolist() == [1] and d.qvel.shape == (1, 36) and not d.qvel.flags.writeable


# --- physics ------------------------------------------------------------------------------


def still_motion(q0: np.ndarray, frames: int = 5) -> Motion:
    return Motion(np.tile(q0, (frames, 1)), 30.0)


@pytest.mark.parametrize("fixed_base", [False, True])
def test_standing_still(fixed_base: bool) -> None:
    """Standing upright at rest: the root carries the body's weight, every hinge torque is
    zero but the hips' and knees' flexion ones, which hold the feet (their centres of
    mass lie ahead of the ankle). Expected values from the anthropometric tables."""
    params = BodyParams()
    body = get_body(params)
    torques = inverse_dynamics(body, still_motion(body.standing_qpos()), fixed_base)
    tau = torques.tau
    inert = anth.link_inertias(params)
    mass = sum(i.mass for i in inert.values())
    assert mass == pytest.approx(70.0)
    np.testing.assert_allclose(torques.root_force, np.tile([0, 0, mass * G], (3, 1)), atol=TOL)
    # the shank link holds shank and foot; its centre of mass is ahead of the knee
    shank = inert["shank_l"]
    assert shank.com[0] > 0.005
    knee = -shank.mass * G * shank.com[0]
    expected = np.zeros(30)
    for side in "lr":
        expected[HINGE_NAMES.index(f"knee_{side}_y")] = knee
        expected[HINGE_NAMES.index(f"hip_{side}_y")] = knee
    np.testing.assert_allclose(tau[:, HINGE_DOFS], np.tile(expected, (3, 1)), atol=TOL)
    # root moment: the body's weight acting at its centre of mass, about the pelvis origin
    g = anth.geometry(params)
    origin = {"pelvis": np.zeros(3), "torso": np.array([0, 0, g.pelvis]),
              "head": np.array([0, 0, g.pelvis + g.torso])}  # fmt: skip
    for side, y in (("l", 1.0), ("r", -1.0)):
        origin[f"thigh_{side}"] = np.array([0, y * g.hip_half_width, 0])
        origin[f"shank_{side}"] = np.array([0, y * g.hip_half_width, -g.thigh])
        shoulder = np.array([0, y * g.shoulder_half_width, g.pelvis + g.torso - g.shoulder_drop])
        origin[f"upper_arm_{side}"] = shoulder
        origin[f"forearm_{side}"] = shoulder - [0, 0, g.upper_arm]
    first_moment = sum(i.mass * (origin[n] + i.com) for n, i in inert.items())
    np.testing.assert_allclose(torques.root_moment[0], np.cross(first_moment, [0, 0, G]), atol=TOL)
    ne = inverse_dynamics(body, still_motion(body.standing_qpos()), fixed_base, "newton-euler")
    assert np.abs(ne.tau - tau).max() <= TOL


@pytest.mark.parametrize("yaw", [0.0, 2.1])
def test_horizontal_arm_holds_its_weight(yaw: float) -> None:
    """Shoulders abducted 90 deg, fixed base: the abduction torque is the weight of the arm
    times the horizontal distance of its centre of mass, from de Leva's table; a turn of
    the pelvis about the vertical changes nothing."""
    params = BodyParams(1.6, 55.0, "female")
    body = get_body(params)
    q = body.standing_qpos()
    q[ROOT_QUAT] = Rotation.from_euler("z", yaw).as_quat(scalar_first=True)
    q[HINGE_QPOS + HINGE_NAMES.index("shoulder_l_x")] = np.pi / 2
    q[HINGE_QPOS + HINGE_NAMES.index("shoulder_r_x")] = -np.pi / 2
    inert = anth.link_inertias(params)
    g = anth.geometry(params)
    upper, fore = inert["upper_arm_l"], inert["forearm_l"]
    # limb centres of mass lie on the segment's axis below the joint (com z < 0)
    elbow = fore.mass * G * -fore.com[2]
    shoulder = upper.mass * G * -upper.com[2] + fore.mass * G * (g.upper_arm - fore.com[2])
    for method in ("mujoco", "newton-euler"):
        tau = inverse_dynamics(body, still_motion(q), True, method).tau[0]
        assert tau[hinge("shoulder_l_x")] == pytest.approx(shoulder, abs=TOL)
        assert tau[hinge("shoulder_r_x")] == pytest.approx(-shoulder, abs=TOL)
        assert tau[hinge("elbow_l_x")] == pytest.approx(elbow, abs=TOL)
        assert tau[hinge("elbow_r_x")] == pytest.approx(-elbow, abs=TOL)
        for name in ("shoulder_l_y", "shoulder_l_z", "elbow_l_y", "elbow_l_z"):
            assert abs(tau[hinge(name)]) <= TOL
    assert 4.0 < shoulder < 15.0  # N m, a plausible size for a 55 kg person


def moving_motion(root_path) -> Motion:
    fps = 30.0
    t = np.arange(30) / fps
    q = analytic_qpos(t)
    q[:, ROOT_POS] = root_path(t)
    return Motion(q, fps)


def test_base_modes_and_root_motion() -> None:
    """Galilean invariance, and what the fixed base ignores."""
    body = get_body()
    still = moving_motion(lambda t: np.tile([0.0, 0.0, 0.9], (len(t), 1)))
    drift = moving_motion(lambda t: np.column_stack([1.3 * t, -0.4 * t, 0.9 + 0 * t]))
    accel = moving_motion(lambda t: np.column_stack([0 * t, 0 * t, 0.9 + 1.5 * t**2]))
    ref = inverse_dynamics(body, still).tau
    # a constant root velocity changes no force at all
    np.testing.assert_allclose(inverse_dynamics(body, drift).tau, ref, atol=TOL)
    # a vertical acceleration of 3 m/s^2 adds M a to the root's vertical force
    up = inverse_dynamics(body, accel).tau
    np.testing.assert_allclose(up[:, 2] - ref[:, 2], body.total_mass * 3.0, atol=1e-6)
    # the fixed base sees none of the root's translation
    fixed = [inverse_dynamics(body, m, fixed_base=True).tau for m in (still, drift, accel)]
    np.testing.assert_allclose(fixed[1], fixed[0], atol=TOL)
    np.testing.assert_allclose(fixed[2], fixed[0], atol=TOL)
    assert np.abs(fixed[0] - ref).max() > 0.1  # the pelvis' turning matters in one mode


def test_inverse_model_is_constraint_free_and_passive_free() -> None:
    body = get_body()
    model = inverse_model(body)
    assert model is not body.model and body.model.opt.disableflags == 0
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    q = body.standing_qpos()
    q[2] = 0.1  # feet through the floor, joints past their limits
    q[HINGES] = 3.0
    data.qpos[:], data.qvel[:], data.qacc[:] = q, rng.normal(size=36), rng.normal(size=36)
    mujoco.mj_inverse(model, data)
    assert np.all(data.qfrc_passive == 0.0) and np.all(data.qfrc_constraint == 0.0)
    assert data.ncon == 0
    tau = inverse_dynamics_states(body, data.qpos, data.qvel, data.qacc)
    np.testing.assert_array_equal(tau[0], data.qfrc_inverse)


def test_link_sums_of_eq_13() -> None:
    body = get_body()
    motion = moving_motion(lambda t: np.column_stack([t, 0 * t, 0.9 + 0 * t]))
    torques = inverse_dynamics(body, motion)
    assert isinstance(torques, Torques) and torques.dof_names == DOF_NAMES
    assert torques.tau.shape == (28, 36) and not torques.tau.flags.writeable
    np.testing.assert_array_equal(torques.frames, np.arange(1, 29))
    sq = link_torque_sq(torques)
    assert sq.shape == (28, len(LINK_NAMES))
    tau = torques.tau
    k = LINK_NAMES.index("forearm_r")
    elbow_r = [hinge(f"elbow_r_{a}") for a in "xyz"]
    np.testing.assert_allclose(sq[:, k], (tau[:, elbow_r] ** 2).sum(axis=1), rtol=1e-15)
    np.testing.assert_allclose(sq[:, 0], (tau[:, :HINGE_DOF] ** 2).sum(axis=1), rtol=1e-15)
    np.testing.assert_allclose(link_torque_norms(tau), np.sqrt(sq), rtol=1e-15)
    np.testing.assert_allclose(tau_k(torques), sq.sum(axis=0), rtol=1e-15)
    assert sum(s.stop - s.start for s in LINK_DOFS) == 36
    assert [body.dof_link()[s].tolist() for s in LINK_DOFS] == [
        [k] * (s.stop - s.start) for k, s in enumerate(LINK_DOFS)
    ]


def test_bad_arguments() -> None:
    body = get_body()
    motion = still_motion(body.standing_qpos())
    with pytest.raises(InputError, match="unknown method"):
        inverse_dynamics(body, motion, method="rnea")
    with pytest.raises(InputError, match="states must be"):
        inverse_dynamics_states(body, np.zeros((2, 37)), np.zeros((2, 30)), np.zeros((2, 36)))
    with pytest.raises(InputError, match="at least 3 frames"):
        inverse_dynamics(body, still_motion(body.standing_qpos(), frames=2))
