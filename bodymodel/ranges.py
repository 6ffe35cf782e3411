"""Joint ranges of motion stored in the model (degrees).

From the normal ranges of the American Academy of Orthopaedic Surgeons, "Joint Motion:
Method of Measuring and Recording" (1965), as tabulated by Kapandji and by Soucie et al.,
"Range of motion measurements: reference values and a database for comparison studies",
Haemophilia 17(3):500-507, 2011; spine and neck from the AAOS "Guides to the evaluation
of permanent impairment". Hinge axes are the link's own axes at rest (x forward, y left,
z up), so signs follow the right-hand rule: for a hanging limb a negative ``_y`` swings
it forward (hip and shoulder flexion), a positive ``_y`` bends the knee; for the upright
torso and head a positive ``_y`` bends forward. Left and right mirror each other in
``_x`` and ``_z``.

The ranges are information for the viewer, exporters and plausibility checks: inverse
dynamics disables constraints, so a motion outside them gains no constraint force.
"""

from __future__ import annotations

# (low, high) in degrees for the left side; the right side mirrors x and z.
_LEFT: dict[str, tuple[tuple[float, float], tuple[float, float], tuple[float, float]]] = {
    # lateral bend, flexion(+)/extension(-), axial rotation
    "torso": ((-35.0, 35.0), (-30.0, 80.0), (-45.0, 45.0)),
    "neck": ((-45.0, 45.0), (-60.0, 50.0), (-80.0, 80.0)),
    # abduction(+)/adduction, flexion(-)/extension(+), external(+)/internal rotation
    "shoulder": ((-50.0, 180.0), (-180.0, 60.0), (-90.0, 90.0)),
    # carrying angle, flexion(-), pronation/supination
    "elbow": ((-15.0, 15.0), (-150.0, 10.0), (-90.0, 90.0)),
    "hip": ((-30.0, 45.0), (-125.0, 30.0), (-45.0, 45.0)),
    # varus/valgus, flexion(+), tibial rotation
    "knee": ((-15.0, 15.0), (-10.0, 150.0), (-40.0, 40.0)),
}


def joint_range_deg(hinge: str) -> tuple[float, float]:
    """(low, high) range of one hinge, e.g. ``"hip_r_x"``, in degrees."""
    joint, axis = hinge.rsplit("_", 1)
    base = joint.rsplit("_", 1)[0] if joint.endswith(("_l", "_r")) else joint
    low, high = _LEFT[base]["xyz".index(axis)]
    if joint.endswith("_r") and axis in "xz":
        return -high, -low
    return low, high
