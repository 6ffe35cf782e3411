"""The hand-written branch Newton-Euler against mj_inverse on the same model."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import BodyParams
from bodymodel.body import Body, get_body
from bodymodel.dynamics.branches import NELink, branch_model
from bodymodel.dynamics.inverse import inverse_dynamics, inverse_dynamics_states, inverse_model
from bodymodel.dynamics.newton_euler import HingeTurn
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import HINGE_DOF, HINGE_NAMES, HINGES, LINK_NAMES, ROOT_POS, ROOT_QUAT

TOL = 1e-9  # N m (N for the root's force)
DATA = Path(__file__).resolve().parents[2] / "data" / "motions"


def random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random root poses, hinge angles within their ranges and up to 1 rad beyond, rates
    and accelerations of the size a fast human motion reaches (and more)."""
    rng = np.random.default_rng(seed)
    qpos = np.empty((n, 37))
    qpos[:, ROOT_POS] = rng.uniform(-3.0, 3.0, (n, 3))
    qpos[:, ROOT_QUAT] = Rotation.random(n, random_state=rng).as_quat(scalar_first=True)
    lo, hi = np.deg2rad(np.array([joint_range_deg(h) for h in HINGE_NAMES])).T
    qpos[:, HINGES] = rng.uniform(lo - 1.0, hi + 1.0, (n, 30))
    qvel = rng.normal(0.0, 3.0, (n, 36))
    qacc = rng.normal(0.0, 30.0, (n, 36))
    return qpos, qvel, qacc


def mj_inverse_loop(body: Body, qpos, qvel, qacc) -> np.ndarray:
    """mj_inverse frame by frame on a fresh MjData: independent of the module's cache."""
    model = inverse_model(body)
    data = mujoco.MjData(model)
    out = np.empty((len(qpos), model.nv))
    for f in range(len(qpos)):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[f], qvel[f], qacc[f]
        mujoco.mj_inverse(model, data)
        out[f] = data.qfrc_inverse
    return out


BODIES = [BodyParams(), BodyParams(1.6, 55.0, "female")]


@pytest.mark.parametrize("params", BODIES, ids=["default", "female-1.6m-55kg"])
@pytest.mark.parametrize("fixed_base", [False, True], ids=["floating", "fixed"])
def test_newton_euler_equals_mj_inverse_on_random_states(params, fixed_base) -> None:
    body = get_body(params)
    qpos, qvel, qacc = random_states(250, seed=7 + int(fixed_base))
    ne = inverse_dynamics_states(body, qpos, qvel, qacc, fixed_base, "newton-euler")
    ref_vel, ref_acc = qvel.copy(), qacc.copy()
    if fixed_base:
        ref_vel[:, :HINGE_DOF] = 0.0
        ref_acc[:, :HINGE_DOF] = 0.0
    ref = mj_inverse_loop(body, qpos, ref_vel, ref_acc)
    assert np.abs(ref).max() > 100.0  # the states are not trivially small
    assert np.abs(ne - ref).max() <= TOL
    # the module's own mj_inverse path gives the same numbers
    mj = inverse_dynamics_states(body, qpos, qvel, qacc, fixed_base, "mujoco")
    np.testing.assert_array_equal(mj, ref)


def test_branches_follow_the_skeleton() -> None:
    bm = branch_model(get_body().model)
    got = [(b.number, b.cob, b.col, b.links[0].hinge, b.links[-1].hinge) for b in bm.branches]
    assert got == [
        (1, 0, 0, "torso_x", "neck_z"),
        (2, 1, 0, "hip_l_x", "knee_l_z"),
        (3, 1, 0, "hip_r_x", "knee_r_z"),
        (4, 1, 3, "shoulder_l_x", "elbow_l_z"),  # the arms hang from torso_z, link 3
        (5, 1, 3, "shoulder_r_x", "elbow_r_z"),
    ]
    links = [link for b in bm.branches for link in b.links]
    assert sorted(link.hinge for link in links) == sorted(HINGE_NAMES)
    massive = [link for link in links if link.mass > 0]
    # one massive link per segment, on the third hinge; the first two are massless
    assert sorted(link.segment for link in massive) == sorted(LINK_NAMES[1:])
    assert all(link.hinge.endswith("_z") for link in massive)
    total = bm.base_mass + sum(link.mass for link in links)
    assert total == pytest.approx(70.0, abs=1e-9)
    # B^k of a leg is the hip's placement in the pelvis
    np.testing.assert_allclose(bm.branches[1].B_p, get_body().model.body("thigh_l").pos)


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, -0.8, 0], [-1, 0, 0]])
def test_hinge_turn_is_the_rotation_matrix(axis) -> None:
    """The coordinate-axis shortcut and the general path both rotate like scipy's matrix."""
    rng = np.random.default_rng(3)
    axis = np.asarray(axis, dtype=float)
    q = rng.uniform(-4, 4, 50)
    rot0 = Rotation.random(random_state=rng).as_matrix()
    link = NELink("h", 7, 6, axis, rot0, np.zeros(3), 0.0, np.zeros(3), np.zeros((3, 3)), "")
    turn = HingeTurn(link, np.cos(q), np.sin(q))
    r = rot0 @ Rotation.from_rotvec(q[:, None] * axis).as_matrix()
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(turn.to_child(v), np.einsum("tji,tj->ti", r, v), atol=1e-14)
    np.testing.assert_allclose(turn.to_parent(v), np.einsum("tij,tj->ti", r, v), atol=1e-14)
    qd, qdd = rng.normal(size=50), rng.normal(size=50)
    np.testing.assert_allclose(turn.spin(v, qd), v + qd[:, None] * axis, atol=1e-14)
    want = v + np.cross(v, qd[:, None] * axis) + qdd[:, None] * axis
    np.testing.assert_allclose(turn.spin_acc(v, v, qd, qdd), want, atol=1e-14)


def _clips() -> list[tuple[str, dict]]:
    return [
        ("deepmimic_walk.bvh", {}),
        ("deepmimic_run.bvh", {}),
        ("mixamo_walk.bvh", {}),
        ("mocapbank_sample.bvh", {}),
        ("cmu_playground.amc", {"asf": DATA / "cmu_playground.asf"}),
    ]


@pytest.mark.parametrize("name, options", _clips(), ids=[c[0] for c in _clips()])
def test_newton_euler_equals_mj_inverse_on_imported_clips(name: str, options: dict) -> None:
    retarget = pytest.importorskip(
        "bodymodel.formats.retarget",
        reason="bodymodel.formats.retarget (the mocap importer) does not exist yet",
    )
    motion = retarget.import_motion(DATA / name, **options).motion
    body = get_body(motion.body)
    for fixed_base in (False, True):
        mj = inverse_dynamics(body, motion, fixed_base, "mujoco")
        ne = inverse_dynamics(body, motion, fixed_base, "newton-euler")
        np.testing.assert_array_equal(ne.frames, np.arange(1, motion.n_frames - 1))
        assert np.abs(ne.tau - mj.tau).max() <= TOL, (name, fixed_base)
