"""ASF/AMC reading: units, hierarchy, the Acclaim transform L = C M C^-1, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bodymodel.errors import InputError
from bodymodel.formats.acclaim import (
    CMU_FPS,
    acclaim_skeleton,
    parse_amc_text,
    parse_asf_text,
    read_acclaim,
    read_asf,
)
from bodymodel.formats.source_skeleton import Y_UP_TO_Z_UP

DATA = Path(__file__).resolve().parents[2] / "data" / "motions"
A = Y_UP_TO_Z_UP

TINY_ASF = """:version 1.10
:name tiny
:units
  mass 1.0
  length 1.0
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name thigh
     direction 0 -1 0
     length 2
     axis 0 0 0 XYZ
    dof rx
    limits (-160.0 20.0)
  end
  begin
     id 2
     name shin
     direction 0 -1 0
     length 1
     axis 0 0 90 XYZ
    dof rx
  end
:hierarchy
  begin
    root thigh
    thigh shin
  end
"""
TINY_AMC = """:FULLY-SPECIFIED
:DEGREES
1
root 0 5 0 0 0 0
thigh 90
shin 0
2
root 0 5 0 0 0 0
thigh 0
shin 90
"""


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_tiny_chain_by_hand() -> None:
    asf = parse_asf_text(TINY_ASF)
    skel = acclaim_skeleton(asf, parse_amc_text(TINY_AMC, asf))
    assert skel.names == ("root", "thigh", "shin", "shin_end")
    assert skel.fps == CMU_FPS and skel.n_frames == 2
    # frame 0: the thigh turns 90 deg about x: -y becomes -z (source axes)
    knee0 = np.array([0.0, 5.0, 0.0]) + 2 * np.array([0.0, 0.0, -1.0])
    assert np.allclose(skel.pos[0, 2], A @ knee0)
    assert np.allclose(skel.pos[0, 3], A @ (knee0 + np.array([0.0, 0.0, -1.0])))
    # frame 1: the shin's axis is turned 90 deg about z, so its "rx" is a rotation about
    # the global y axis (C x = y), which leaves a bone along -y where it was
    assert np.allclose(skel.pos[1, 3], A @ [0.0, 2.0, 0.0])
    # ... and its frame turns: G C with G = C Rx C^-1 = Ry(90)
    assert np.allclose(skel.rot[1, 2], A @ _ry(np.pi / 2) @ _rz(np.pi / 2) @ A.T)
    assert np.allclose(skel.rest_rot[2], A @ _rz(np.pi / 2) @ A.T)


def test_cmu_skeleton_facts() -> None:
    asf = read_asf(DATA / "cmu_playground.asf")
    assert len(asf.bones) == 31 and asf.length_unit == 0.45 and asf.degrees
    assert (
        asf.bones["lfemur"].dof == ["rx", "ry", "rz"] and asf.bones["lfemur"].parent == "lhipjoint"
    )
    assert asf.bones["ltibia"].children == ["lfoot"]
    assert asf.root_order == ["tx", "ty", "tz", "rx", "ry", "rz"]


def _reference_fk(asf, values: dict[str, np.ndarray], frame: int) -> dict[str, np.ndarray]:
    """Far end of each bone in source axes, by the Acclaim rule with hand-made matrices."""

    def euler(angles_deg, axes: str) -> np.ndarray:
        r = np.eye(3)
        for a, ax in zip(np.deg2rad(angles_deg), axes, strict=True):
            r = {"x": _rx, "y": _ry, "z": _rz}[ax](a) @ r  # extrinsic: later axes on the left
        return r

    root = asf.bones["root"]
    c = euler(root.axis, root.axis_order.lower())
    rv = values["root"][frame]
    g = {"root": c @ euler(rv[3:6], "xyz") @ c.T}
    end = {"root": rv[0:3]}
    queue = list(root.children)
    while queue:
        name = queue.pop(0)
        b = asf.bones[name]
        c = euler(b.axis, b.axis_order.lower())
        m = euler(values[name][frame], "".join(d[1] for d in b.dof)) if b.dof else np.eye(3)
        g[name] = g[b.parent] @ c @ m @ c.T
        end[name] = end[b.parent] + g[name] @ (b.direction / np.linalg.norm(b.direction)) * b.length
        queue.extend(b.children)
    return end


def test_cmu_positions_match_a_reference() -> None:
    asf = read_asf(DATA / "cmu_playground.asf")
    text = (DATA / "cmu_playground.amc").read_text()
    values = parse_amc_text(text, asf)
    skel = acclaim_skeleton(asf, values)
    assert skel.n_frames == 2751 and skel.unit == "1/0.45 inch"
    assert skel.metres_per_unit == pytest.approx(0.0254 / 0.45)
    for frame in (0, 1000, 2750):
        ref = _reference_fk(asf, values, frame)
        # a bone's far end is its children's near end, or its end site
        for name in ("lfemur", "ltibia", "thorax", "head", "lhumerus", "rradius"):
            b = asf.bones[name]
            j = skel.index(b.children[0] if b.children else f"{name}_end")
            assert np.allclose(skel.pos[frame, j], A @ ref[name], atol=1e-9), name


def test_read_acclaim_and_errors(tmp_path: Path) -> None:
    asf = tmp_path / "t.asf"
    asf.write_text(TINY_ASF)
    amc = tmp_path / "t.amc"
    amc.write_text(TINY_AMC)
    assert read_acclaim(amc, asf, fps=60).fps == 60.0
    bad = tmp_path / "bad.amc"
    bad.write_text(TINY_AMC.replace("shin 90", "shin 90 3"))
    with pytest.raises(InputError, match="frame 1 gives 2 values for 'shin'"):
        read_acclaim(bad, asf)
    bad.write_text(TINY_AMC.replace("shin 90", "foot 90"))
    with pytest.raises(InputError, match="bones not in the ASF: foot"):
        read_acclaim(bad, asf)
    bad.write_text("just text\n")
    with pytest.raises(InputError, match="not an AMC file"):
        read_acclaim(bad, asf)
    not_asf = tmp_path / "x.asf"
    not_asf.write_text("hello\n")
    with pytest.raises(InputError, match="not an ASF file"):
        read_asf(not_asf)
