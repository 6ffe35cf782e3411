"""BVH reading (any channel order, end sites, axis conversion) and writing (round trip,
an independent parser, bvhio, against our forward kinematics)."""

from __future__ import annotations

from pathlib import Path

import bvhio
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import bodymodel.kinematics as kinematics
from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.formats.bvh import bvh_text, parse_bvh_text, read_bvh, save_bvh, zxy_channels_deg
from bodymodel.formats.retarget import import_motion
from bodymodel.formats.source_skeleton import Y_UP_TO_Z_UP
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGES, LINK_NAMES, NQ, ROOT_POS, ROOT_QUAT

DATA = Path(__file__).resolve().parents[2] / "data" / "motions"
A = Y_UP_TO_Z_UP

SMALL = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation
\tJOINT Knee
\t{
\t\tOFFSET 0 -2 0
\t\tCHANNELS 6 Xposition Yposition Zposition Yrotation Zrotation Xrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -1 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.04
1 2 3 10 20 30 0.5 0 0 40 50 60
0 0 0 0 0 0 0 0 0 0 0 90
"""


def test_axis_conversion_is_a_proper_rotation_to_z_up() -> None:
    assert np.allclose(A @ A.T, np.eye(3)) and np.isclose(np.linalg.det(A), 1.0)
    # BVH +Z forward -> our +x, +Y up -> +z, +X left -> +y
    assert np.allclose(A @ [0, 0, 1], [1, 0, 0])
    assert np.allclose(A @ [0, 1, 0], [0, 0, 1])
    assert np.allclose(A @ [1, 0, 0], [0, 1, 0])


def test_small_bvh_any_channel_order_crlf_and_tabs() -> None:
    skel = parse_bvh_text(SMALL.replace("\n", "\r\n"))
    assert skel.names == ("Hips", "Knee", "Knee_end")
    assert skel.parents == (-1, 0, 1)
    assert skel.is_end == (False, False, True)
    assert skel.fps == 25.0 and skel.n_frames == 2
    # by hand, in BVH axes: intrinsic products in the listed channel order
    r_hips = Rotation.from_euler("XYZ", [10, 20, 30], degrees=True).as_matrix()
    r_knee = Rotation.from_euler("YZX", [40, 50, 60], degrees=True).as_matrix()
    p_hips = np.array([1.0, 2.0, 3.0])
    p_knee = p_hips + r_hips @ np.array([0.5, -2.0, 0.0])
    p_end = p_knee + r_hips @ r_knee @ [0.0, -1.0, 0.0]
    assert np.allclose(skel.pos[0], np.array([p_hips, p_knee, p_end]) @ A.T)
    assert np.allclose(skel.rot[0, 1], A @ r_hips @ r_knee @ A.T)
    assert np.allclose(skel.rot[0, 2], skel.rot[0, 1])
    # frame 1: only the knee's X rotation, 90 deg: the end site swings to BVH -Z
    assert np.allclose(skel.pos[1, 2], A @ [0.0, -2.0, -1.0])
    assert np.allclose(skel.rest_pos, np.array([[0, 0, 0], [0, -2, 0], [0, -3, 0]]) @ A.T)


@pytest.mark.parametrize("name", ["mixamo_walk", "mocapbank_sample", "deepmimic_walk"])
def test_world_positions_match_bvhio(name: str) -> None:
    """An independent parser gives the same joint positions (any channel order)."""
    path = DATA / f"{name}.bvh"
    skel = read_bvh(path)
    root = bvhio.readAsHierarchy(str(path))
    joints = {j.Name: j for j, _, _ in root.layout()}
    named = [n for i, n in enumerate(skel.names) if not skel.is_end[i]]
    assert set(named) <= set(joints)
    for frame in (0, skel.n_frames // 2):
        root.loadPose(frame)
        for i, n in enumerate(skel.names):
            if skel.is_end[i]:
                continue
            theirs = np.array(joints[n].PositionWorld)
            scale = max(1.0, float(np.abs(theirs).max()))
            assert np.allclose(A.T @ skel.pos[frame, i], theirs, atol=1e-4 * scale), n


def test_file_facts() -> None:
    walk = read_bvh(DATA / "deepmimic_walk.bvh")
    assert (walk.n_frames, walk.fps, walk.unit) == (39, 30.0, "m")
    assert len(walk.names) == 13 + 5  # 13 joints, 5 end sites
    arm = walk.index("RightArm")
    assert np.allclose(walk.offsets[arm], A @ [-0.024050, 0.243500, 0.183110])
    mix = read_bvh(DATA / "mixamo_walk.bvh")
    assert mix.unit == "cm" and mix.n_frames == 69 and "mixamorig:HeadTop_End" in mix.names


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("hello world\nnot a bvh\n", "not a BVH file"),
        (SMALL.split("MOTION")[0], "no MOTION block"),
        (SMALL.replace("Frames: 2", "Frames: 5"), "truncated MOTION block"),
        (
            SMALL.replace("0 0 0 0 0 0 0 0 0 0 0 90", "0 0 0 0 0 0 0 0 0 0 0"),
            "frame 1 has 11 values",
        ),
        (
            SMALL.replace("Yrotation Zrotation Xrotation", "Yrotation Zrotation Wrotation"),
            "unknown channel",
        ),
        (SMALL.replace("\t}\n}\nMOTION", "\t}\nMOTION"), "not closed"),
        (SMALL.replace("0 0 0 0 0 0 0 0 0 0 0 90", "0 0 0 0 0 0 0 0 0 0 0 nan"), "non-finite"),
    ],
)
def test_bad_bvh_one_clear_error(text: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        parse_bvh_text(text)


def test_read_bvh_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        read_bvh(tmp_path / "nope.bvh")


@pytest.fixture(scope="module")
def imported() -> Motion:
    # frames where the knees bend past 90 deg and a hip flexes by 136 deg
    m = import_motion(DATA / "mocapbank_sample.bvh").motion.frames(120, 360)
    assert np.rad2deg(m.hinges).max() > 110.0
    return m


def test_export_round_trip(tmp_path: Path, imported: Motion) -> None:
    path = tmp_path / "m.bvh"
    save_bvh(path, imported)
    back = import_motion(path)
    assert back.map_name == "hitogata"
    q0, q1 = imported.qpos, back.motion.qpos
    assert q1.shape == q0.shape and back.motion.fps == pytest.approx(imported.fps, rel=1e-9)
    assert np.abs(q1[:, HINGES] - q0[:, HINGES]).max() < 1e-6  # rad
    assert np.abs(q1[:, ROOT_POS] - q0[:, ROOT_POS]).max() < 1e-6  # m
    # same orientation (the quaternion's sign may differ)
    dots = np.abs(np.einsum("ij,ij->i", q1[:, ROOT_QUAT], q0[:, ROOT_QUAT]))
    assert np.all(dots > 1 - 1e-12)


def test_export_matches_fk_through_bvhio(tmp_path: Path, imported: Motion) -> None:
    path = tmp_path / "m.bvh"
    save_bvh(path, imported)
    body = get_body(imported.body)
    root = bvhio.readAsHierarchy(str(path))
    joints = {j.Name: j for j, _, _ in root.layout()}
    assert set(LINK_NAMES) <= set(joints)
    frames = (0, 37, 119)
    ours = kinematics.joint_centres(body, imported.qpos[list(frames)])
    ends = kinematics.end_points(body, imported.qpos[list(frames)])
    for k, f in enumerate(frames):
        root.loadPose(f)
        for i, n in enumerate(LINK_NAMES):
            theirs = A @ np.array(joints[n].PositionWorld)
            assert np.allclose(theirs, ours[k, i], atol=1e-4), n
    # the end sites (head top, wrists, ankles) are children of those joints: check them too
    skel = read_bvh(path)
    for n, link in (("head_top", "head"), ("wrist_l", "forearm_l"), ("ankle_r", "shank_r")):
        i = skel.index(f"{link}_end")
        assert np.allclose(skel.pos[list(frames), i], ends[n], atol=1e-6), n


def test_zxy_channels_are_the_bvh_frame_decomposition() -> None:
    """Our x-y-z hinges re-expressed in BVH axes decompose in ZXY into the same angles."""
    rng = np.random.default_rng(5)
    ours = np.column_stack(
        [rng.uniform(-3, 3, 40), rng.uniform(-1.5, 1.5, 40), rng.uniform(-3, 3, 40)]
    )
    p = A.T  # our axes -> BVH
    r_bvh = p @ Rotation.from_euler("XYZ", ours).as_matrix() @ p.T
    assert np.allclose(Rotation.from_matrix(r_bvh).as_euler("ZXY"), ours, atol=1e-9)
    # and past 90 deg of flexion the channels stay the hinge angles, the same rotation
    bent = np.array([[0.1, 2.2, -0.3]])
    z, x, y = np.deg2rad(zxy_channels_deg(bent)[0])
    r = Rotation.from_euler("ZXY", [z, x, y]).as_matrix()
    assert np.allclose(r, p @ Rotation.from_euler("XYZ", bent[0]).as_matrix() @ p.T)


def test_export_text_states_its_conventions() -> None:
    q = np.zeros((2, NQ))
    q[:, 3] = 1.0
    q[:, 2] = get_body().geometry.standing_pelvis_height
    text = bvh_text(Motion(q, 30.0))
    assert text.startswith("HIERARCHY\nROOT pelvis\n")
    assert "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" in text
    assert text.count("CHANNELS 3 Zrotation Xrotation Yrotation") == 10
    assert text.count("End Site") == 5
    assert "Frames: 2" in text and "Frame Time: 0.0333333333" in text
    # rest pose: zero angles, the pelvis at its standing height on BVH +Y
    first = text.splitlines()[-2].split()
    assert float(first[1]) == pytest.approx(q[0, 2])
    assert np.allclose([float(v) for v in first[3:]], 0.0)
