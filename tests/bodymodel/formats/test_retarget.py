"""Retargeting every test clip onto our body; facing, rest alignment, grounding, maps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import bodymodel.kinematics as kinematics
from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.formats.bvh import parse_bvh_text, read_bvh
from bodymodel.formats.name_maps import BUILTIN_MAPS, PLAIN, detect_map, load_name_map
from bodymodel.formats.retarget import import_motion, retarget
from bodymodel.formats.source_skeleton import SourceSkeleton
from bodymodel.rotations import euler_xyz, min_rotation
from bodymodel.skeleton import HINGE_NAMES

DATA = Path(__file__).resolve().parents[2] / "data" / "motions"
EXAMPLE_MAP = Path(__file__).resolve().parents[3] / "examples" / "name_map_example.json"
CLIPS = {
    "deepmimic_walk.bvh": "plain",
    "deepmimic_run.bvh": "plain",
    "mixamo_walk.bvh": "mixamo",
    "mocapbank_sample.bvh": "mocapbank",
    "cmu_playground.amc": "cmu",
}


@pytest.fixture(scope="module")
def results():
    return {f: import_motion(DATA / f, max_frames=600) for f in CLIPS}


@pytest.mark.parametrize("clip", sorted(CLIPS))
def test_every_clip_within_bounds(results, clip: str) -> None:
    r = results[clip]
    assert r.map_name == CLIPS[clip]
    assert np.all(r.quality.mean_deg <= 3.0), r.quality.table()
    assert np.all(r.quality.max_deg <= 10.0), r.quality.table()


@pytest.mark.parametrize("clip", sorted(CLIPS))
def test_quality_is_the_angle_to_our_fk(results, clip: str) -> None:
    """Recompute the bone-direction error independently for a few frames and segments."""
    r = results[clip]
    body = get_body(r.motion.body)
    src = r.source
    maps = BUILTIN_MAPS[r.map_name]
    roles, _ = maps.resolve(src)
    frames = np.linspace(0, r.motion.n_frames - 1, 5).astype(int)
    pos = kinematics.joint_centres(body, r.motion.qpos[frames])
    ends = kinematics.end_points(body, r.motion.qpos[frames])
    pairs = {
        "thigh_l": (pos[:, 7], pos[:, 8]),
        "shank_r": (pos[:, 10], ends["ankle_r"]),
        "forearm_l": (pos[:, 4], ends["wrist_l"]),
        "head": (pos[:, 2], ends["head_top"]),
    }
    for seg, (near, far) in pairs.items():
        prox, dist, _ = roles[seg]
        s = src.pos[frames, dist] - src.pos[frames, prox]
        d = far - near
        cos = np.einsum("ij,ij->i", s, d) / np.linalg.norm(s, axis=1) / np.linalg.norm(d, axis=1)
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 1e-3, seg


def test_walks_go_forward_and_feet_touch_the_floor(results) -> None:
    for clip in ("deepmimic_walk.bvh", "mixamo_walk.bvh", "cmu_playground.amc"):
        m = results[clip].motion
        body = get_body(m.body)
        # the farthest point from the start (Mixamo's clip walks forward and back)
        travel = m.root_pos - m.root_pos[0]
        travel = travel[np.argmax(np.linalg.norm(travel[:, :2], axis=1))]
        # deepmimic faces BVH +X, Mixamo +Z: both must walk along our +x
        if clip != "cmu_playground.amc":
            assert travel[0] > 0.5 and abs(travel[1]) < 0.3 * travel[0], (clip, travel)
        ends = kinematics.end_points(body, m.qpos)
        lowest = min(ends["ankle_l"][:, 2].min(), ends["ankle_r"][:, 2].min())
        if clip != "cmu_playground.amc":  # only its first 600 frames were imported
            assert lowest == pytest.approx(body.geometry.ankle_height, abs=1e-9)
        # the head is above the pelvis: nobody walks upside down
        assert np.all(ends["head_top"][:, 2] > m.root_pos[:, 2] + 0.3)


def test_knees_and_elbows_bend_the_right_way(results) -> None:
    for clip, r in results.items():
        h = np.rad2deg(r.motion.hinges)
        knee = h[:, [HINGE_NAMES.index("knee_l_y"), HINGE_NAMES.index("knee_r_y")]]
        elbow = h[:, [HINGE_NAMES.index("elbow_l_y"), HINGE_NAMES.index("elbow_r_y")]]
        assert knee.max() > 30 and knee.min() > -15, clip
        assert elbow.max() < 15, clip


def test_source_facing_another_way_gives_the_same_angles() -> None:
    skel = read_bvh(DATA / "mixamo_walk.bvh")
    base = retarget(skel, BUILTIN_MAPS["mixamo"])
    turn = Rotation.from_euler("z", 137.0, degrees=True).as_matrix()
    turned = retarget(skel.rotated(turn), BUILTIN_MAPS["mixamo"])
    assert np.allclose(turned.motion.hinges, base.motion.hinges, atol=1e-9)
    assert np.allclose(turned.motion.root_pos, base.motion.root_pos, atol=1e-9)


def _rest_only(skel: SourceSkeleton) -> SourceSkeleton:
    return SourceSkeleton(skel.names, skel.parents, skel.offsets, skel.rest_pos, skel.rest_rot,
                          skel.rest_pos[None], skel.rest_rot[None], skel.fps, skel.is_end)  # fmt: skip


def test_t_pose_arm_becomes_abducted() -> None:
    """Mixamo's rest pose is a T pose: our shoulders abduct by the arm's elevation."""
    skel = _rest_only(read_bvh(DATA / "mixamo_walk.bvh"))
    r = retarget(skel, BUILTIN_MAPS["mixamo"], calibrate=False)
    arm = (
        skel.rest_pos[skel.index("mixamorig:LeftForeArm")]
        - skel.rest_pos[skel.index("mixamorig:LeftArm")]
    )
    elevation = 90.0 + np.degrees(np.arcsin(arm[2] / np.linalg.norm(arm)))
    h = np.rad2deg(r.motion.hinges[0])
    assert h[HINGE_NAMES.index("shoulder_l_x")] == pytest.approx(elevation, abs=3.0)
    assert h[HINGE_NAMES.index("shoulder_r_x")] == pytest.approx(-elevation, abs=3.0)
    assert abs(h[HINGE_NAMES.index("knee_l_y")]) < 10.0


def test_scale_is_the_leg_length_ratio(results) -> None:
    r = results["mixamo_walk.bvh"]
    g = get_body().geometry
    src = r.source
    idx = [src.index(f"mixamorig:{n}") for n in ("LeftUpLeg", "LeftLeg", "LeftFoot")]
    leg = np.linalg.norm(np.diff(src.rest_pos[idx], axis=0), axis=1).sum()
    assert r.scale == pytest.approx((g.thigh + g.shank) / leg, rel=0.02)  # mean of both legs
    assert r.source.unit == "cm"


def test_fps_resamples() -> None:
    r = import_motion(DATA / "deepmimic_run.bvh", fps=60)
    assert r.motion.fps == 60 and r.motion.n_frames == 49


def test_euler_branch_and_reconstruction() -> None:
    rng = np.random.default_rng(3)
    angles = np.column_stack(
        [rng.uniform(-0.2, 0.2, 50), np.linspace(0.0, 2.6, 50), rng.uniform(-0.3, 0.3, 50)]
    )
    r = Rotation.from_euler("XYZ", angles).as_matrix()
    knee_centre = np.deg2rad([0.0, 70.0, 0.0])
    e = euler_xyz(r, knee_centre)
    assert np.allclose(e, angles, atol=1e-9)  # past 90 deg flexion too
    assert np.allclose(Rotation.from_euler("XYZ", e).as_matrix(), r, atol=1e-12)


def test_min_rotation() -> None:
    rng = np.random.default_rng(0)
    u = rng.normal(size=(20, 3))
    v = rng.normal(size=(20, 3))
    v[0] = -u[0]
    r = min_rotation(u, v)
    un = u / np.linalg.norm(u, axis=1, keepdims=True)
    vn = v / np.linalg.norm(v, axis=1, keepdims=True)
    assert np.allclose(np.einsum("nij,nj->ni", r, un), vn, atol=1e-12)
    assert np.allclose(np.linalg.det(r), 1.0)
    angle = Rotation.from_matrix(r).magnitude()
    assert np.allclose(angle, np.arccos(np.clip(np.einsum("ij,ij->i", un, vn), -1, 1)), atol=1e-9)


def test_unknown_names_list_expectations_and_map_option(tmp_path: Path) -> None:
    text = (DATA / "deepmimic_walk.bvh").read_text()
    for old, new in (("Hips", "Becken"), ("Spine", "Ruecken"), ("LeftUpLeg", "Oberschenkel")):
        text = text.replace(old, new)
    path = tmp_path / "odd.bvh"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        import_motion(path)
    msg = str(info.value)
    assert "\n" not in msg and "--map MAP.json" in msg and "Becken" in msg
    assert "mixamo:" in msg and "LeftUpLeg" in msg and "cmu:" in msg and "lfemur" in msg


def test_user_json_map(tmp_path: Path) -> None:
    text = (DATA / "deepmimic_walk.bvh").read_text()
    names = {"Hips": "Pelvis", "Spine": "Spine1", "LeftArm": "L_Shoulder", "RightArm": "R_Shoulder",
             "LeftForeArm": "L_Elbow", "RightForeArm": "R_Elbow", "LeftUpLeg": "L_Hip",
             "RightUpLeg": "R_Hip", "LeftLeg": "L_Knee", "RightLeg": "R_Knee",
             "LeftFoot": "L_Ankle", "RightFoot": "R_Ankle"}  # fmt: skip
    lines = []
    for line in text.splitlines():
        tok = line.split()
        if len(tok) == 2 and tok[0] in ("ROOT", "JOINT") and tok[1] in names:
            line = line.replace(tok[1], names[tok[1]])
        lines.append(line)
    path = tmp_path / "rig.bvh"
    path.write_text("\n".join(lines) + "\n")
    mine = import_motion(path, name_map=EXAMPLE_MAP)
    plain = import_motion(DATA / "deepmimic_walk.bvh", name_map="plain")
    assert mine.map_name == "example_rig"
    assert np.allclose(mine.motion.qpos, plain.motion.qpos, atol=1e-12)
    # a broken map says what is wrong
    bad = tmp_path / "bad.json"
    data = json.loads(EXAMPLE_MAP.read_text())
    del data["segments"]["head"]
    bad.write_text(json.dumps(data))
    with pytest.raises(InputError, match="lacks the segments head"):
        load_name_map(bad)


def test_detect_prefers_specific_maps() -> None:
    assert detect_map(read_bvh(DATA / "mixamo_walk.bvh")).name == "mixamo"
    assert detect_map(read_bvh(DATA / "deepmimic_walk.bvh")) is PLAIN
    # any "xxx:" namespace is ignored
    text = (DATA / "deepmimic_walk.bvh").read_text()
    text = text.replace("ROOT ", "ROOT rig:").replace("JOINT ", "JOINT rig:")
    assert detect_map(parse_bvh_text(text)).name == "plain"


def test_amc_needs_an_asf(tmp_path: Path) -> None:
    amc = tmp_path / "alone.amc"
    amc.write_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n")
    with pytest.raises(InputError, match="--asf"):
        import_motion(amc)


def test_z_up_source_is_stood_up() -> None:
    """A source whose rest spine lies along another axis (a Z-up file read as Y-up)."""
    skel = read_bvh(DATA / "deepmimic_walk.bvh")
    base = retarget(skel, PLAIN)
    tipped = Rotation.from_euler("yz", [90.0, 30.0], degrees=True).as_matrix()
    turned = retarget(skel.rotated(tipped), PLAIN)
    assert np.allclose(turned.motion.hinges, base.motion.hinges, atol=1e-9)
    assert np.allclose(turned.motion.root_pos, base.motion.root_pos, atol=1e-9)


def test_cmu_hinge_joints_bend_about_our_y(results) -> None:
    """CMU's radius and tibia have one dof: after step 2b our elbows and knees bend only
    about y (without it the humerus frame's 30 deg turn shows as a carrying angle)."""
    r = results["cmu_playground.amc"]
    h = np.rad2deg(r.motion.hinges)
    for joint in ("elbow_l", "elbow_r", "knee_l", "knee_r"):
        for axis in "xz":
            assert np.abs(h[:, HINGE_NAMES.index(f"{joint}_{axis}")]).max() < 0.01, joint + axis
        assert np.ptp(h[:, HINGE_NAMES.index(f"{joint}_y")]) > 30.0
    assert r.limb_turns_deg["upper_arm_l"] == pytest.approx(
        -r.limb_turns_deg["upper_arm_r"], abs=0.1
    )
    raw = retarget(r.source, BUILTIN_MAPS["cmu"], calibrate=False).motion.hinges
    assert np.abs(np.rad2deg(raw[:, HINGE_NAMES.index("elbow_l_x")])).max() > 20.0
