"""Segment lengths, masses, centres of mass and inertias of the body.

Source: P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
Journal of Biomechanics 29(9):1223-1230, 1996, Table 4 (the reference male is 1.741 m
and 73.0 kg, the reference female 1.735 m and 61.9 kg). Lengths scale with stature,
masses with body mass, radii of gyration with the segment length.

de Leva gives, per segment, its length between two landmarks, its mass as a fraction of
body mass, the position of its centre of mass as a fraction of the length from the first
(proximal) landmark, and three radii of gyration as fractions of the length: about the
sagittal (antero-posterior, our x), the transverse (medio-lateral, our y) and the
longitudinal (our z) axis through the centre of mass.

Our eleven links merge de Leva's segments: ``torso`` = upper + middle trunk (CERV-OMPH),
``pelvis`` = lower trunk (OMPH-MIDH), ``head`` = head and neck (VERT-CERV), ``forearm`` =
forearm + hand, ``shank`` = shank + foot. Merged inertias use the parallel axis theorem.

What the table does not give (the widths of the body, the height of the ankle, the
cylinder radii that are drawn) comes from the segment-length proportions of D. A.
Winter, "Biomechanics and Motor Control of Human Movement", 4th ed., 2009, Fig. 4.1,
as fractions of stature; those only place joints sideways and shape the drawing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bodymodel.errors import InputError

REFERENCE_STATURE_M = {"male": 1.741, "female": 1.735}


@dataclass(frozen=True)
class Segment:
    """One row of de Leva (1996) Table 4.

    Attributes:
        length_mm: landmark-to-landmark length of the reference subject (mm).
        mass_pct: mass as % of body mass.
        com_pct: centre of mass as % of the length from the proximal landmark.
        r_sag_pct, r_trans_pct, r_long_pct: radii of gyration as % of the length.
    """

    length_mm: float
    mass_pct: float
    com_pct: float
    r_sag_pct: float
    r_trans_pct: float
    r_long_pct: float


# de Leva 1996, Table 4. Keys name the segment and its landmarks.
DE_LEVA: dict[str, dict[str, Segment]] = {
    "male": {
        "head": Segment(242.9, 6.94, 50.02, 30.3, 31.5, 26.1),  # VERT-CERV
        "upper_trunk": Segment(242.1, 15.96, 29.99, 71.6, 45.4, 65.9),  # CERV-XYPH
        "middle_trunk": Segment(215.5, 16.33, 45.02, 48.2, 38.3, 46.8),  # XYPH-OMPH
        "lower_trunk": Segment(145.7, 11.17, 61.15, 61.5, 55.1, 58.7),  # OMPH-MIDH
        "upper_arm": Segment(281.7, 2.71, 57.72, 28.5, 26.9, 15.8),  # SJC-EJC
        "forearm": Segment(268.9, 1.62, 45.74, 27.6, 26.5, 12.1),  # EJC-WJC
        "hand": Segment(86.2, 0.61, 79.00, 62.8, 51.3, 40.1),  # WJC-MET3
        "thigh": Segment(422.2, 14.16, 40.95, 32.9, 32.9, 14.9),  # HJC-KJC
        "shank": Segment(434.0, 4.33, 44.59, 25.5, 24.9, 10.3),  # KJC-LMAL
        "foot": Segment(258.1, 1.37, 44.15, 25.7, 24.5, 12.4),  # HEEL-TTIP
    },
    "female": {
        "head": Segment(243.7, 6.68, 48.41, 27.1, 29.5, 26.1),
        "upper_trunk": Segment(228.0, 15.45, 20.77, 74.6, 50.2, 71.8),
        "middle_trunk": Segment(205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
        "lower_trunk": Segment(181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
        "upper_arm": Segment(275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
        "forearm": Segment(264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
        "hand": Segment(78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
        "thigh": Segment(368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
        "shank": Segment(432.3, 4.81, 44.16, 27.1, 26.7, 9.3),
        "foot": Segment(228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
    },
}

# Winter (2009) Fig. 4.1, fractions of stature: they place joints and size the drawing.
HIP_HALF_WIDTH = 0.191 / 2 * 0.5  # hip joint centres at half the bitrochanteric half-width
SHOULDER_HALF_WIDTH = 0.259 / 2 * 0.8  # joint centres inside the acromia
SHOULDER_DROP = 0.03  # shoulder joint centre below CERV
ANKLE_HEIGHT = 0.039
FOOT_WIDTH = 0.055
HEEL_BEHIND_ANKLE = 0.2  # of foot length
HAND_LENGTH = 0.108


@dataclass(frozen=True)
class BodyParams:
    """Who the body is.

    Attributes:
        height_m: stature (m), 0.5-2.5.
        mass_kg: body mass (kg), 10-300.
        sex: ``"male"`` or ``"female"``: which column of de Leva's table.
    """

    height_m: float = 1.75
    mass_kg: float = 70.0
    sex: str = "male"

    def __post_init__(self) -> None:
        if self.sex not in DE_LEVA:
            raise InputError(f"sex must be one of {sorted(DE_LEVA)}, got {self.sex!r}")
        if not (np.isfinite(self.height_m) and 0.5 <= self.height_m <= 2.5):
            raise InputError(f"height must be between 0.5 and 2.5 m, got {self.height_m}")
        if not (np.isfinite(self.mass_kg) and 10.0 <= self.mass_kg <= 300.0):
            raise InputError(f"mass must be between 10 and 300 kg, got {self.mass_kg}")


@dataclass(frozen=True)
class LinkInertia:
    """Mass properties of one of our links, in the link frame (m, kg, kg m^2).

    Attributes:
        mass: kg.
        com: (3,) centre of mass in the link frame (m).
        inertia: (3, 3) inertia about the centre of mass, link axes (kg m^2).
    """

    mass: float
    com: np.ndarray = field(repr=False)
    inertia: np.ndarray = field(repr=False)


def _segment_inertia(seg: Segment, length: float, mass: float) -> np.ndarray:
    """Diagonal inertia (3, 3) of a segment whose long axis is z."""
    r = np.array([seg.r_sag_pct, seg.r_trans_pct, seg.r_long_pct]) / 100.0 * length
    return np.diag(mass * r**2)


def combine(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> LinkInertia:
    """Merge rigid parts (mass, com (3,), inertia about com (3, 3)) into one body."""
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    inertia = np.zeros((3, 3))
    for mi, ci, ii in parts:
        d = ci - c
        inertia += ii + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return LinkInertia(float(m), c, inertia)


@dataclass(frozen=True)
class Geometry:
    """Where the joints sit and how long the segments are, for one subject (m).

    Every length is de Leva's scaled by stature / reference stature.
    """

    head: float
    torso: float
    pelvis: float
    upper_arm: float
    forearm: float
    hand: float
    hand_met3: float
    thigh: float
    shank: float
    foot: float
    hip_half_width: float
    shoulder_half_width: float
    shoulder_drop: float
    ankle_height: float
    foot_width: float
    stature: float

    @property
    def standing_pelvis_height(self) -> float:
        """Height of the pelvis origin (mid hip joint centre) standing at zero angles (m)."""
        return self.ankle_height + self.shank + self.thigh

    @property
    def standing_height(self) -> float:
        """Height of the top of the head standing at zero angles (m)."""
        return self.standing_pelvis_height + self.pelvis + self.torso + self.head

    @property
    def leg_length(self) -> float:
        """Hip joint centre to the floor, standing (m)."""
        return self.standing_pelvis_height


def geometry(params: BodyParams) -> Geometry:
    """Segment lengths and joint placement of a subject (m)."""
    t = DE_LEVA[params.sex]
    s = params.height_m / REFERENCE_STATURE_M[params.sex]
    h = params.height_m

    def length(name: str) -> float:
        return t[name].length_mm / 1000.0 * s

    return Geometry(
        head=length("head"),
        torso=length("upper_trunk") + length("middle_trunk"),
        pelvis=length("lower_trunk"),
        upper_arm=length("upper_arm"),
        forearm=length("forearm"),
        hand=HAND_LENGTH * h,
        hand_met3=length("hand"),
        thigh=length("thigh"),
        shank=length("shank"),
        foot=length("foot"),
        hip_half_width=HIP_HALF_WIDTH * h,
        shoulder_half_width=SHOULDER_HALF_WIDTH * h,
        shoulder_drop=SHOULDER_DROP * h,
        ankle_height=ANKLE_HEIGHT * h,
        foot_width=FOOT_WIDTH * h,
        stature=h,
    )


def link_inertias(params: BodyParams) -> dict[str, LinkInertia]:
    """Mass, centre of mass and inertia of each of our links, in the link frame.

    Link frames sit at the proximal joint centre (the pelvis at the mid point of the
    hip joint centres), axes aligned with the world at zero angles: x forward, y left,
    z up. Limbs hang along -z; the torso and head rise along +z.
    """
    t = DE_LEVA[params.sex]
    g = geometry(params)
    scale = g.stature / REFERENCE_STATURE_M[params.sex]
    # de Leva's female column sums to 99.99 %: renormalise so the body weighs what it should
    mass = params.mass_kg / (
        sum(2 * s.mass_pct if _is_limb(n) else s.mass_pct for n, s in t.items()) / 100.0
    )

    def part(name: str, length: float, top: float) -> tuple[float, np.ndarray, np.ndarray]:
        """A de Leva segment along -z whose proximal landmark is at height ``top``."""
        seg = t[name]
        m = seg.mass_pct / 100.0 * mass
        com = np.array([0.0, 0.0, top - seg.com_pct / 100.0 * length])
        return m, com, _segment_inertia(seg, length, m)

    upper_trunk = t["upper_trunk"].length_mm / 1000.0 * scale
    middle_trunk = g.torso - upper_trunk
    out: dict[str, LinkInertia] = {
        # lower trunk OMPH (top, z = pelvis length) -> MIDH (z = 0)
        "pelvis": combine([part("lower_trunk", g.pelvis, g.pelvis)]),
        # middle trunk XYPH -> OMPH (z = 0) and upper trunk CERV (z = torso) -> XYPH:
        # both are listed from their upper landmark
        "torso": combine(
            [
                part("middle_trunk", middle_trunk, middle_trunk),
                part("upper_trunk", upper_trunk, g.torso),
            ]
        ),
        # head VERT (top) -> CERV (z = 0)
        "head": combine([part("head", g.head, g.head)]),
    }
    foot = t["foot"]
    m_foot = foot.mass_pct / 100.0 * mass
    heel_x = -HEEL_BEHIND_ANKLE * g.foot
    com_foot = np.array(
        [heel_x + foot.com_pct / 100.0 * g.foot, 0.0, -g.shank - 0.5 * g.ankle_height]
    )
    # the foot lies along x: its longitudinal radius is about x, its sagittal one about
    # the vertical axis (both perpendicular to the foot), its transverse one about y
    r_foot = np.array([foot.r_long_pct, foot.r_trans_pct, foot.r_sag_pct]) / 100.0 * g.foot
    for side in "lr":
        out[f"upper_arm_{side}"] = combine([part("upper_arm", g.upper_arm, 0.0)])
        out[f"forearm_{side}"] = combine(
            [part("forearm", g.forearm, 0.0), part("hand", g.hand_met3, -g.forearm)]
        )
        out[f"thigh_{side}"] = combine([part("thigh", g.thigh, 0.0)])
        out[f"shank_{side}"] = combine(
            [part("shank", g.shank, 0.0), (m_foot, com_foot, np.diag(m_foot * r_foot**2))]
        )
    return out


def _is_limb(segment: str) -> bool:
    return segment in ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")


def mass_fractions(sex: str) -> dict[str, float]:
    """Fraction of body mass in each of our links, summed from de Leva's segments."""
    t = DE_LEVA[sex]
    limb = {
        "upper_arm": t["upper_arm"].mass_pct,
        "forearm": t["forearm"].mass_pct + t["hand"].mass_pct,
        "thigh": t["thigh"].mass_pct,
        "shank": t["shank"].mass_pct + t["foot"].mass_pct,
    }
    out = {
        "pelvis": t["lower_trunk"].mass_pct,
        "torso": t["upper_trunk"].mass_pct + t["middle_trunk"].mass_pct,
        "head": t["head"].mass_pct,
    }
    for side in "lr":
        for name, pct in limb.items():
            out[f"{name}_{side}"] = pct
    total = sum(out.values())
    # de Leva's female column sums to 99.99 %: renormalise so the body weighs what it should
    return {k: v / total for k, v in out.items()}
