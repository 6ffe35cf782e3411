"""Mirrored, reversed and retimed motions: identities on a real clip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.formats.retarget import import_motion
from bodymodel.kinematics import JOINT_CENTRE_NAMES, end_points, link_poses
from bodymodel.motion import Motion
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import HINGE_NAMES, LINK_NAMES
from bodymodel.variants import mirror, mirror_hinges, retime, reverse

DATA = Path(__file__).resolve().parent.parent / "data" / "motions"
M = np.diag([1.0, -1.0, 1.0])


def _twin(name: str) -> str:
    """The other side's name of a link, joint, hinge or segment end."""
    for a, b in (("_l", "_r"), ("_r", "_l")):
        if name.endswith(a):
            return name[: -len(a)] + b
        if f"{a}_" in name:
            return name.replace(f"{a}_", f"{b}_")
    return name


@pytest.fixture(scope="module")
def clip() -> Motion:
    return import_motion(DATA / "deepmimic_walk.bvh").motion


def test_mirror_reflects_joint_centres_and_link_frames(clip: Motion) -> None:
    body = get_body(clip.body)
    pos, rot = link_poses(body, clip.qpos)
    mpos, mrot = link_poses(body, mirror(clip).qpos)
    swap = [JOINT_CENTRE_NAMES.index(_twin(n)) for n in JOINT_CENTRE_NAMES]
    # joint centre i of the mirror is the reflected centre of i's twin
    np.testing.assert_allclose(mpos, pos[:, swap] @ M, atol=1e-9)
    assert np.abs(mpos - pos).max() > 0.05  # the clip is not symmetric to begin with
    links = [LINK_NAMES.index(_twin(n)) for n in LINK_NAMES]
    np.testing.assert_allclose(mrot, M @ rot[:, links] @ M, atol=1e-9)
    ends, mends = end_points(body, clip.qpos), end_points(body, mirror(clip).qpos)
    for name, value in mends.items():
        np.testing.assert_allclose(value, ends[_twin(name)] @ M, atol=1e-9)


def test_mirror_twice_is_the_identity(clip: Motion) -> None:
    twice = mirror(mirror(clip))
    assert np.array_equal(twice.qpos, clip.qpos)
    assert twice.fps == clip.fps and twice.body == clip.body


def test_mirror_turns_left_into_right(clip: Motion) -> None:
    yaw = Rotation.from_quat(clip.root_quat, scalar_first=True).as_euler("ZYX")[:, 0]
    myaw = Rotation.from_quat(mirror(clip).root_quat, scalar_first=True).as_euler("ZYX")[:, 0]
    np.testing.assert_allclose(myaw, -yaw, atol=1e-9)
    np.testing.assert_allclose(mirror(clip).root_pos[:, 1], -clip.root_pos[:, 1])


def test_joint_ranges_are_mirror_symmetric() -> None:
    for h in HINGE_NAMES:
        low, high = joint_range_deg(_twin(h))
        if h.endswith("_y"):
            assert joint_range_deg(h) == (low, high), h
        else:
            assert joint_range_deg(h) == (-high, -low), h
    # so a pose drawn inside the ranges stays inside them mirrored
    rng = np.random.default_rng(0)
    lo, hi = np.deg2rad(np.array([joint_range_deg(h) for h in HINGE_NAMES])).T
    poses = rng.uniform(lo, hi, (200, len(HINGE_NAMES)))
    mirrored = mirror_hinges(poses)
    assert np.all((mirrored >= lo - 1e-12) & (mirrored <= hi + 1e-12))


def test_reverse(clip: Motion) -> None:
    r = reverse(clip)
    assert r.n_frames == clip.n_frames and r.fps == clip.fps
    for i in (0, 7, clip.n_frames - 1):
        assert np.array_equal(r.qpos[i], clip.qpos[clip.n_frames - 1 - i])
    assert np.array_equal(reverse(r).qpos, clip.qpos)


def test_retime_twice_as_fast_keeps_even_frames(clip: Motion) -> None:
    fast = retime(clip, 2.0)
    assert fast.fps == clip.fps
    assert fast.n_frames == (clip.n_frames - 1) // 2 + 1
    np.testing.assert_allclose(fast.qpos, clip.qpos[::2], atol=1e-12)


def test_retime_slower_interpolates_between_frames(clip: Motion) -> None:
    slow = retime(clip, 0.5)
    assert slow.n_frames == 2 * clip.n_frames - 1
    np.testing.assert_allclose(slow.qpos[::2], clip.qpos, atol=1e-12)
    # the root orientation halfway between two frames is their slerp midpoint
    rots = Rotation.from_quat(clip.root_quat, scalar_first=True)
    mids = Rotation.from_quat(slow.root_quat[1::2], scalar_first=True)
    to_prev = (rots[:-1].inv() * mids).magnitude()
    to_next = (mids.inv() * rots[1:]).magnitude()
    np.testing.assert_allclose(to_prev, to_next, atol=1e-9)
    # hinges by cubic splines: a time-reversed clip retimed is the retimed clip reversed
    np.testing.assert_allclose(retime(reverse(clip), 0.5).qpos, reverse(slow).qpos, atol=1e-9)
    assert np.array_equal(retime(clip, 1.0).qpos, clip.qpos)
    assert retime(clip, 3.0).n_frames == (clip.n_frames - 1) // 3 + 1


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan"), float("inf"), "fast", 1e-9])
def test_retime_refuses_bad_speeds(clip: Motion, speed: object) -> None:
    with pytest.raises(InputError, match="speed"):
        retime(clip, speed)  # type: ignore[arg-type]


def test_variants_refuse_what_is_not_a_motion() -> None:
    for f in (mirror, reverse):
        with pytest.raises(InputError, match="needs a Motion"):
            f(np.zeros((3, 37)))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="30 values"):
        mirror_hinges(np.zeros(29))
