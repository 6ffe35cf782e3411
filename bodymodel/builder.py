"""Build the 30-DOF cylinder body and its scene with ``mujoco.MjSpec``.

The default body (``BodyParams()``: male, stature 1.75 m, 70 kg; standing height of
the model 1.779 m, since de Leva's landmark lengths overlap by about 1.7 %) is checked in
as the repository's ``mjcf/body.xml`` (``hitogata body --out mjcf/body.xml``; a test keeps
the file and this builder in step); the package builds its model here and never reads it.
"""

from __future__ import annotations

import mujoco
import numpy as np

import bodymodel.anthropometry as anth
from bodymodel.anthropometry import BodyParams
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import AXES, LINK_BY_NAME, LINKS, ROOT_JOINT

# drawing radii as fractions of stature (Winter 2009 girths, rounded)
_RADIUS = {
    "pelvis": 0.070,
    "torso": 0.080,
    "neck": 0.030,
    "upper_arm": 0.025,
    "forearm": 0.020,
    "thigh": 0.037,
    "shank": 0.028,
}
# limbs collide with the floor (for a user who simulates) but never with each other
_LIMB_CONTYPE, _LIMB_CONAFFINITY = 1, 0
_FLOOR_CONTYPE, _FLOOR_CONAFFINITY = 0, 1


def _joint_offsets(g: anth.Geometry) -> dict[str, np.ndarray]:
    """Position of each link's frame in its parent's frame at zero angles (m)."""
    return {
        "torso": np.array([0.0, 0.0, g.pelvis]),
        "head": np.array([0.0, 0.0, g.torso]),
        "upper_arm_l": np.array([0.0, g.shoulder_half_width, g.torso - g.shoulder_drop]),
        "upper_arm_r": np.array([0.0, -g.shoulder_half_width, g.torso - g.shoulder_drop]),
        "forearm_l": np.array([0.0, 0.0, -g.upper_arm]),
        "forearm_r": np.array([0.0, 0.0, -g.upper_arm]),
        "thigh_l": np.array([0.0, g.hip_half_width, 0.0]),
        "thigh_r": np.array([0.0, -g.hip_half_width, 0.0]),
        "shank_l": np.array([0.0, 0.0, -g.thigh]),
        "shank_r": np.array([0.0, 0.0, -g.thigh]),
    }


def _add_scene(spec: mujoco.MjSpec) -> None:
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.32, 0.36, 0.40],
        rgb2=[0.22, 0.25, 0.28],
        width=512,
        height=512,
        mark=mujoco.mjtMark.mjMARK_EDGE,
        markrgb=[0.6, 0.6, 0.6],
    )
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.55, 0.65, 0.75],
        rgb2=[0.1, 0.12, 0.15],
        width=256,
        height=256,
    )
    floor_mat = spec.add_material(name="floor", texrepeat=[2, 2], texuniform=True, reflectance=0.1)
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.add_material(name="skin", rgba=[0.85, 0.72, 0.62, 1.0], specular=0.2)
    spec.add_material(name="left", rgba=[0.35, 0.55, 0.85, 1.0], specular=0.2)
    spec.add_material(name="right", rgba=[0.85, 0.40, 0.35, 1.0], specular=0.2)
    spec.add_material(name="trunk", rgba=[0.55, 0.6, 0.55, 1.0], specular=0.2)
    world = spec.worldbody
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 0.05],
        material="floor",
        contype=_FLOOR_CONTYPE,
        conaffinity=_FLOOR_CONAFFINITY,
    )
    world.add_light(name="key", pos=[2, -2, 4], dir=[-0.45, 0.45, -0.77], diffuse=[0.7] * 3,
                    castshadow=True)  # fmt: skip
    world.add_light(name="fill", pos=[-2, 2, 3], dir=[0.5, -0.5, -0.7], diffuse=[0.35] * 3,
                    castshadow=False)  # fmt: skip
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]


def _material(link: str) -> str:
    if link.endswith("_l"):
        return "left"
    if link.endswith("_r"):
        return "right"
    return "skin" if link == "head" else "trunk"


def _add_geoms(body: mujoco.MjsBody, link: str, g: anth.Geometry) -> None:
    h = g.stature
    base = link[:-2] if link.endswith(("_l", "_r")) else link
    common = dict(contype=_LIMB_CONTYPE, conaffinity=_LIMB_CONAFFINITY, material=_material(link))
    cyl = mujoco.mjtGeom.mjGEOM_CYLINDER

    def cylinder(name: str, z0: float, z1: float, radius: float) -> None:
        body.add_geom(
            name=name, type=cyl, fromto=[0, 0, z0, 0, 0, z1], size=[radius, 0, 0], **common
        )

    if base == "pelvis":
        cylinder("pelvis", -0.02 * h, g.pelvis, _RADIUS["pelvis"] * h)
    elif base == "torso":
        cylinder("torso", 0.0, g.torso, _RADIUS["torso"] * h)
    elif base == "head":
        cylinder("neck", 0.0, 0.35 * g.head, _RADIUS["neck"] * h)
        body.add_geom(name="head", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, pos=[0, 0, 0.6 * g.head],
                      size=[0.06 * h, 0.05 * h, 0.4 * g.head], **common)  # fmt: skip
    elif base == "upper_arm":
        cylinder(link, 0.0, -g.upper_arm, _RADIUS["upper_arm"] * h)
    elif base == "forearm":
        cylinder(link, 0.0, -g.forearm, _RADIUS["forearm"] * h)
        body.add_geom(name=f"hand_{link[-1]}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      pos=[0, 0, -g.forearm - 0.5 * g.hand],
                      size=[0.025 * h, 0.008 * h, 0.5 * g.hand], **common)  # fmt: skip
    elif base == "thigh":
        cylinder(link, 0.0, -g.thigh, _RADIUS["thigh"] * h)
    elif base == "shank":
        cylinder(link, 0.0, -g.shank, _RADIUS["shank"] * h)
        heel = -anth.HEEL_BEHIND_ANKLE * g.foot
        body.add_geom(name=f"foot_{link[-1]}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      pos=[heel + 0.5 * g.foot, 0, -g.shank - 0.5 * g.ankle_height],
                      size=[0.5 * g.foot, 0.5 * g.foot_width, 0.5 * g.ankle_height],
                      **common)  # fmt: skip


def build_spec(params: BodyParams | None = None) -> mujoco.MjSpec:
    """The MjSpec of the body and scene for one subject.

    Args:
        params: stature, mass and sex; the default body if omitted.

    Returns:
        An uncompiled spec: floor, lights, materials, the 11 links with explicit
        inertia (de Leva 1996), 30 limited hinges and the free joint ``root``.
    """
    params = params or BodyParams()
    g = anth.geometry(params)
    inertias = anth.link_inertias(params)
    offsets = _joint_offsets(g)

    spec = mujoco.MjSpec()
    spec.modelname = "hitogata_body"
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.option.timestep = 1.0 / 240.0
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    spec.stat.center = [0.0, 0.0, 0.9 * g.standing_pelvis_height]
    spec.stat.extent = 2.0
    # the body's parameters travel with the file, so a model file says whom it describes
    spec.add_numeric(name="height_m", data=[params.height_m])
    spec.add_numeric(name="mass_kg", data=[params.mass_kg])
    spec.add_text(name="sex", data=params.sex)
    _add_scene(spec)

    bodies: dict[str, mujoco.MjsBody] = {}
    for link in LINKS:
        if link.parent is None:
            body = spec.worldbody.add_body(name=link.name, pos=[0, 0, g.standing_pelvis_height])
            body.add_freejoint(name=ROOT_JOINT)
        else:
            body = bodies[link.parent].add_body(name=link.name, pos=offsets[link.name])
            for axis_index, axis in enumerate(AXES):
                hinge = f"{link.joint}_{axis}"
                lo, hi = np.deg2rad(joint_range_deg(hinge))
                vec = [0.0, 0.0, 0.0]
                vec[axis_index] = 1.0
                body.add_joint(name=hinge, type=mujoco.mjtJoint.mjJNT_HINGE, axis=vec,
                               range=[lo, hi], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                               damping=0.0, stiffness=0.0, armature=0.0)  # fmt: skip
        inertia = inertias[link.name]
        body.explicitinertial = True
        body.mass = inertia.mass
        body.ipos = inertia.com
        i = inertia.inertia
        body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
        _add_geoms(body, link.name, g)
        bodies[link.name] = body
    assert set(bodies) == set(LINK_BY_NAME)
    return spec


def body_xml(params: BodyParams | None = None) -> str:
    """The MJCF text of a body (what ``hitogata body`` writes)."""
    return build_spec(params).to_xml()
