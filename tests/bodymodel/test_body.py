"""The body: names, levels, anthropometry, the checked-in MJCF, collisions, ranges."""

from __future__ import annotations

import itertools
from pathlib import Path

import mujoco
import numpy as np
import pytest

import bodymodel.anthropometry as anth
from bodymodel.anthropometry import BodyParams
from bodymodel.body import Body
from bodymodel.builder import body_xml
from bodymodel.errors import InputError
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import HINGE_NAMES, HINGE_QPOS, JOINT_NAMES, LEVELS, LINK_NAMES

EXPECTED_LINKS = {
    "pelvis", "torso", "head", "upper_arm_l", "upper_arm_r", "forearm_l", "forearm_r",
    "thigh_l", "thigh_r", "shank_l", "shank_r",
}  # fmt: skip
EXPECTED_JOINTS = {
    "neck", "torso", "shoulder_l", "shoulder_r", "elbow_l", "elbow_r", "hip_l", "hip_r",
    "knee_l", "knee_r",
}  # fmt: skip
DEFAULT_XML = Path(__file__).resolve().parents[2] / "mjcf" / "body.xml"


@pytest.fixture(scope="module")
def body() -> Body:
    return Body()


def test_names_and_levels(body: Body) -> None:
    m = body.model
    assert set(LINK_NAMES) == EXPECTED_LINKS
    assert set(JOINT_NAMES) == EXPECTED_JOINTS
    assert m.nq == 37 and m.nv == 36 and m.njnt == 31
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE and m.joint(0).name == "root"
    assert [m.joint(i).name for i in range(1, 31)] == list(HINGE_NAMES)
    for joint in JOINT_NAMES:
        bodies = {m.jnt_bodyid[m.joint(f"{joint}_{a}").id] for a in "xyz"}
        assert len(bodies) == 1, f"{joint}'s three hinges must sit in one body"
        for k, a in enumerate("xyz"):
            np.testing.assert_array_equal(m.joint(f"{joint}_{a}").axis, np.eye(3)[k])
    assert {n: lev for n, lev in LEVELS.items() if lev == 0} == {"pelvis": 0}
    assert {n for n, lev in LEVELS.items() if lev == 1} == {"torso", "thigh_l", "thigh_r"}
    assert {n for n, lev in LEVELS.items() if lev == 2} == {
        "head", "upper_arm_l", "upper_arm_r", "shank_l", "shank_r"}  # fmt: skip
    assert {n for n, lev in LEVELS.items() if lev == 3} == {"forearm_l", "forearm_r"}
    # level k+1 hangs from level k
    for name in LINK_NAMES[1:]:
        parent = m.body(m.body(name).parentid[0]).name
        assert LEVELS[name] == LEVELS[parent] + 1


@pytest.mark.parametrize(
    "params", [BodyParams(), BodyParams(1.62, 55.0, "female"), BodyParams(1.90, 95.0, "male")]
)
def test_total_mass_and_fractions(params: BodyParams) -> None:
    body = Body(params)
    assert body.total_mass == pytest.approx(params.mass_kg, rel=1e-12)
    t = anth.DE_LEVA[params.sex]
    # fractions read from the table by hand, independent of mass_fractions()
    pct = {
        "pelvis": t["lower_trunk"].mass_pct,
        "torso": t["upper_trunk"].mass_pct + t["middle_trunk"].mass_pct,
        "head": t["head"].mass_pct,
        "upper_arm_l": t["upper_arm"].mass_pct,
        "forearm_l": t["forearm"].mass_pct + t["hand"].mass_pct,
        "thigh_l": t["thigh"].mass_pct,
        "shank_l": t["shank"].mass_pct + t["foot"].mass_pct,
    }
    total_pct = sum(v * (2 if k.endswith("_l") else 1) for k, v in pct.items())
    assert total_pct == pytest.approx(100.0, abs=0.02)  # the published columns sum to 100
    for name, p in pct.items():
        for side_name in {name, name.replace("_l", "_r")}:
            frac = body.model.body(side_name).mass[0] / params.mass_kg
            assert frac == pytest.approx(p / total_pct, rel=1e-9), side_name


def test_de_leva_reference_values() -> None:
    # spot checks against the printed Table 4 of de Leva (1996)
    male, female = anth.DE_LEVA["male"], anth.DE_LEVA["female"]
    assert male["thigh"].mass_pct == 14.16 and male["thigh"].com_pct == 40.95
    assert female["thigh"].mass_pct == 14.78 and female["shank"].com_pct == 44.16
    assert male["upper_arm"].length_mm == 281.7 and female["forearm"].length_mm == 264.3
    assert sum(s.mass_pct for k, s in male.items() if k.endswith("trunk")) == pytest.approx(43.46)


def test_inertia_is_explicit_and_matches_table(body: Body) -> None:
    """The model's inertia is the table's, not the geoms'."""
    m = body.model
    li = anth.link_inertias(body.params)
    for name in LINK_NAMES:
        b = m.body(name)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, b.iquat)
        rot = rot.reshape(3, 3)
        full = rot @ np.diag(b.inertia) @ rot.T
        np.testing.assert_allclose(full, li[name].inertia, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(b.ipos, li[name].com, atol=1e-12)
    # thigh: I = m (r L)^2 about its long axis, with de Leva's 14.9 % radius
    g = anth.geometry(body.params)
    thigh_mass = m.body("thigh_l").mass[0]
    izz = thigh_mass * (0.149 * g.thigh) ** 2
    assert li["thigh_l"].inertia[2, 2] == pytest.approx(izz, rel=1e-12)


def test_checked_in_mjcf_matches_builder() -> None:
    assert DEFAULT_XML.read_text() == body_xml(), (
        "mjcf/body.xml is out of date: regenerate it with `hitogata body --out mjcf/body.xml --force`"
    )
    m_file = mujoco.MjModel.from_xml_path(str(DEFAULT_XML))
    m_built = Body().model
    assert m_file.nq == m_built.nq and m_file.nbody == m_built.nbody
    np.testing.assert_allclose(m_file.body_mass, m_built.body_mass, rtol=1e-5)
    np.testing.assert_allclose(m_file.jnt_range, m_built.jnt_range, rtol=1e-5)


def test_limb_geoms_never_collide_with_each_other(body: Body) -> None:
    m = body.model
    floor = m.geom("floor").id
    limbs = [g for g in range(m.ngeom) if g != floor]
    for a, b in itertools.combinations(limbs, 2):
        collide = (m.geom_contype[a] & m.geom_conaffinity[b]) or (
            m.geom_contype[b] & m.geom_conaffinity[a]
        )
        assert not collide, (m.geom(a).name, m.geom(b).name)
    # and a crossed-legs pose produces no contacts between limbs
    d = mujoco.MjData(m)
    d.qpos[:] = body.standing_qpos()
    d.qpos[HINGE_QPOS + body.hinge_index("hip_l_x")] = -0.5
    d.qpos[HINGE_QPOS + body.hinge_index("hip_r_x")] = 0.5
    mujoco.mj_forward(m, d)
    pairs = {(d.contact.geom1[i], d.contact.geom2[i]) for i in range(d.ncon)}
    assert all(floor in p for p in pairs)


def test_scene_has_floor_lights_texture(body: Body) -> None:
    m = body.model
    assert m.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE
    assert m.nlight >= 1 and m.ntex >= 1
    assert m.mat_texid[m.geom_matid[m.geom("floor").id]].max() >= 0


def test_ranges_stored_and_mirrored(body: Body) -> None:
    m = body.model
    for h in HINGE_NAMES:
        j = m.joint(h)
        assert j.limited[0] == 1
        np.testing.assert_allclose(np.rad2deg(j.range), joint_range_deg(h), atol=1e-9)
    assert joint_range_deg("hip_r_x") == tuple(-v for v in reversed(joint_range_deg("hip_l_x")))
    assert joint_range_deg("knee_l_y")[1] >= 140  # knee flexes positively about y


def test_standing_pose_feet_on_floor(body: Body) -> None:
    d = mujoco.MjData(body.model)
    d.qpos[:] = body.standing_qpos()
    mujoco.mj_forward(body.model, d)
    foot = body.model.geom("foot_l")
    bottom = d.geom_xpos[foot.id][2] - foot.size[2]
    assert bottom == pytest.approx(0.0, abs=1e-9)
    top = d.geom_xpos[body.model.geom("head").id][2] + body.model.geom("head").size[2]
    assert top == pytest.approx(body.geometry.standing_height, abs=1e-9)


@pytest.mark.parametrize(
    "kwargs", [dict(sex="other"), dict(height_m=0.1), dict(mass_kg=float("nan"))]
)
def test_bad_params(kwargs: dict) -> None:
    with pytest.raises(InputError):
        BodyParams(**kwargs)


def test_unknown_hinge_lists_names(body: Body) -> None:
    with pytest.raises(InputError, match="hip_l_x"):
        body.hinge_index("hip_q")
