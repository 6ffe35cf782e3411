"""Procedural test motions: valid, in range, on the floor, and doing what they are named."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import BodyParams
from bodymodel.body import Body, get_body
from bodymodel.dynamics.inverse import inverse_dynamics
from bodymodel.errors import InputError
from bodymodel.kinematics import JOINT_CENTRE_NAMES, end_points, joint_centres
from bodymodel.motion import Motion
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import HINGE_NAMES
from estimation.synthetic.keyed import cruise, keyed, lowest_points
from estimation.synthetic.procedural import PROCEDURAL, cartwheel, jump, procedural, spin

FRAMES = {"spin": 120, "cartwheel": 90, "punch": 65, "kick": 70, "jump": 100}


@pytest.fixture(scope="module")
def motions() -> dict[str, Motion]:
    return {name: make() for name, make in PROCEDURAL.items()}


def _deg(m: Motion, hinge: str) -> np.ndarray:
    return np.rad2deg(m.hinges[:, HINGE_NAMES.index(hinge)])


def _lowest_end(body: Body, m: Motion) -> np.ndarray:
    """(T,) lowest joint centre or segment end (m)."""
    ends = np.stack(list(end_points(body, m.qpos).values()), axis=1)
    return np.concatenate([joint_centres(body, m.qpos), ends], axis=1)[..., 2].min(1)


def test_registry_and_frame_counts(motions: dict[str, Motion]) -> None:
    assert set(PROCEDURAL) == set(FRAMES)
    for name, m in motions.items():
        assert isinstance(m, Motion) and m.fps == 30.0 and m.body == BodyParams()
        assert m.n_frames == FRAMES[name], name
        np.testing.assert_allclose(np.linalg.norm(m.root_quat, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("name", list(FRAMES))
def test_hinges_stay_within_their_ranges(motions: dict[str, Motion], name: str) -> None:
    lo, hi = np.array([joint_range_deg(h) for h in HINGE_NAMES]).T
    deg = np.rad2deg(motions[name].hinges)
    bad = [
        HINGE_NAMES[i] for i in np.flatnonzero((deg < lo - 1e-9).any(0) | (deg > hi + 1e-9).any(0))
    ]
    assert not bad, f"{name}: out of range: {bad}"


@pytest.mark.parametrize("name", list(FRAMES))
def test_nothing_goes_below_the_floor(motions: dict[str, Motion], name: str) -> None:
    body = get_body()
    m = motions[name]
    assert _lowest_end(body, m).min() > -0.03
    low = lowest_points(body, m.qpos)  # every geom, soles and hands included
    assert low.min() > -0.005
    # and something touches it (but in the jump's flight and the cartwheel's transfers)
    assert np.median(low) < 0.01


@pytest.mark.parametrize("name", list(FRAMES))
def test_torques_stay_bounded(motions: dict[str, Motion], name: str) -> None:
    # smooth curves: the inverse-dynamics torques stay near those of a mocap run
    # (whose largest is about 560 N m and whose root force reaches 3600 N)
    tau = inverse_dynamics(None, motions[name]).tau
    assert np.abs(tau[:, 6:]).max() < 1000.0
    assert np.linalg.norm(tau[:, :3], axis=1).max() < 5000.0


def test_lowest_point_of_the_standing_body_is_on_the_floor() -> None:
    body = get_body()
    assert abs(lowest_points(body, body.standing_qpos())[0]) < 1e-9


def test_spin_turns_two_full_turns(motions: dict[str, Motion]) -> None:
    m = motions["spin"]
    rot = Rotation.from_quat(m.root_quat, scalar_first=True)
    yaw = np.rad2deg(np.unwrap(rot.as_euler("ZYX")[:, 0]))
    assert abs(yaw[-1] - yaw[0] - 720.0) < 1.0
    assert np.all(np.diff(yaw) >= -1e-9)  # one way round, counter-clockwise
    up = rot.apply([0.0, 0.0, 1.0])
    assert up[:, 2].min() > 1 - 1e-9  # the pelvis stays upright
    assert np.ptp(m.root_pos[:, :2], axis=0).max() < 1e-9  # on the spot
    assert _deg(m, "knee_l_y").max() == pytest.approx(20.0)
    assert _deg(m, "shoulder_l_x").max() == pytest.approx(40.0)
    back = spin(-1.0)
    yaw = np.unwrap(Rotation.from_quat(back.root_quat, scalar_first=True).as_euler("ZYX")[:, 0])
    assert np.rad2deg(yaw[-1] - yaw[0]) == pytest.approx(-360.0, abs=1.0)


def test_spin_keeps_its_timing_at_another_rate(motions: dict[str, Motion]) -> None:
    fast = spin(fps=60.0)
    assert fast.n_frames == 240
    # the curves are functions of time: frame 2k at 60 fps is frame k at 30 fps
    np.testing.assert_allclose(fast.hinges[::2], motions["spin"].hinges, atol=1e-12)


def test_cartwheel_rolls_over_to_the_right(motions: dict[str, Motion]) -> None:
    m = motions["cartwheel"]
    rot = Rotation.from_quat(m.root_quat, scalar_first=True).as_matrix()
    roll = np.rad2deg(np.unwrap(np.arctan2(rot[:, 2, 1], rot[:, 2, 2])))
    assert abs(roll[-1] - roll[0] - 360.0) < 1.0
    assert np.abs(rot[:, :, 0] - [1.0, 0.0, 0.0]).max() < 1e-9  # facing +x throughout
    mid = m.n_frames // 2
    assert rot[mid, 2, 2] < -0.99  # upside down halfway
    body = get_body()
    head = joint_centres(body, m.qpos)[:, JOINT_CENTRE_NAMES.index("neck")]
    assert head[mid, 2] < m.root_pos[mid, 2] - 0.4
    # sideways to its right, about the perimeter of the star pose
    assert -6.0 < m.root_pos[-1, 1] - m.root_pos[0, 1] < -4.0
    assert _deg(m, "shoulder_l_x").max() == pytest.approx(165.0)
    assert _deg(m, "hip_r_x").min() == pytest.approx(-40.0)


def test_punch_extends_each_arm_forward_in_five_frames(motions: dict[str, Motion]) -> None:
    m = motions["punch"]
    body = get_body()
    ends = end_points(body, m.qpos)
    centres = joint_centres(body, m.qpos)
    for side, (start, hit) in {"r": (10, 15), "l": (33, 38)}.items():
        elbow = _deg(m, f"elbow_{side}_y")
        assert elbow[start] == pytest.approx(-130.0) and elbow[hit] == pytest.approx(-3.0)
        shoulder = centres[:, JOINT_CENTRE_NAMES.index(f"shoulder_{side}")]
        reach = ends[f"wrist_{side}"][:, 0] - shoulder[:, 0]
        assert reach[hit] > 0.45  # the wrist a forearm and an upper arm ahead
        assert reach[start] < 0.35
        assert abs(ends[f"wrist_{side}"][hit, 2] - shoulder[hit, 2]) < 0.05  # at shoulder height
    # the other fist stays in the guard
    assert _deg(m, "elbow_l_y")[15] == pytest.approx(-130.0)


def test_kick_raises_the_right_leg_forward(motions: dict[str, Motion]) -> None:
    m = motions["kick"]
    body = get_body()
    ankle = end_points(body, m.qpos)["ankle_r"]
    hit = 28
    assert _deg(m, "hip_r_y")[hit] == pytest.approx(-85.0, abs=0.5)
    assert _deg(m, "knee_r_y")[hit] == pytest.approx(10.0, abs=0.5)
    assert ankle[hit, 0] - m.root_pos[hit, 0] > 0.7  # far ahead
    assert ankle[hit, 2] > 0.7  # near the height of the hip
    support = end_points(body, m.qpos)["ankle_l"]
    assert np.ptp(support[:, :2], axis=0).max() < 1e-9  # the support foot stays put
    assert np.ptp(support[:, 2]) < 2e-3


def test_jump_takes_off_flies_and_lands_where_it_started(motions: dict[str, Motion]) -> None:
    m = motions["jump"]
    body = get_body()
    low = lowest_points(body, m.qpos)
    air = np.flatnonzero(low > 1e-3)
    assert len(air) > 8 and np.all(np.diff(air) == 1)  # one flight of about 0.5 s
    apex = int(np.argmax(m.root_pos[:, 2]))
    assert low[apex] > 0.2  # the feet clear the floor
    off = air[0] - 1
    # the pelvis rises 0.3 m above its take-off height (less the part of a frame)
    rise = m.root_pos[apex, 2] - m.root_pos[off, 2]
    assert 0.25 < rise < 0.32
    # a counter-movement: the pelvis first sinks, the arms swing back, then forward
    assert m.root_pos[:, 2].min() < m.root_pos[0, 2] - 0.2
    assert _deg(m, "shoulder_l_y").max() == pytest.approx(50.0, abs=0.5)
    assert _deg(m, "shoulder_l_y")[apex] < -140.0
    # the second half mirrors the first
    np.testing.assert_allclose(m.qpos, m.qpos[::-1], atol=1e-12)
    # the ballistic flight: vertical acceleration -g between take-off and landing
    acc = np.diff(m.root_pos[air[1] : air[-1], 2], 2) * m.fps**2
    np.testing.assert_allclose(acc, -9.81, atol=1e-6)
    assert np.ptp(m.root_pos[air, 0]) < 1e-9  # straight up


def test_motions_fit_another_body() -> None:
    small = Body(BodyParams(1.5, 50.0, "female"))
    for make in (jump, cartwheel):
        m = make(body=small)
        assert m.body == small.params
        assert _lowest_end(small, m).min() > -0.03
        assert lowest_points(small, m.qpos).min() > -0.005
    assert jump(0.5).root_pos[:, 2].max() > jump().root_pos[:, 2].max() + 0.15


def test_curves() -> None:
    t = np.linspace(0.0, 2.0, 2001)
    y = keyed(t, [(0.5, 1.0), (1.0, 3.0), (1.5, -2.0)])
    assert y[0] == 1.0 and y[-1] == -2.0 and y.max() == pytest.approx(3.0)
    assert -2.0 <= y.min() and y.max() <= 3.0  # never past its keys
    # C2: first and second differences vanish at the keys
    v, a = np.gradient(y, t), np.gradient(np.gradient(y, t), t)
    for k in (500, 1000, 1500):
        assert abs(v[k]) < 1e-3 * np.abs(v).max() and abs(a[k]) < 1e-2 * np.abs(a).max()
    s = np.linspace(0.0, 1.0, 10001)
    c = cruise(s, 0.3)
    assert c[0] == 0.0 and c[-1] == pytest.approx(1.0)
    assert np.gradient(c, s).max() == pytest.approx(1 / 0.7, rel=1e-4)
    assert np.all(np.diff(c) >= 0)


def test_bad_options_are_input_errors() -> None:
    with pytest.raises(InputError, match="valid names are spin, cartwheel, punch, kick, jump"):
        procedural("backflip")
    for call, message in [
        (lambda: spin(float("nan")), "turns"),
        (lambda: spin(duration_s=0.0), "duration_s"),
        (lambda: cartwheel(fps=5.0), "at least 10"),
        (lambda: jump(1.0), "height_m"),
        (lambda: jump(fps="fast"), "fps must be a number"),  # type: ignore[arg-type]
        (lambda: spin(body=BodyParams()), "body must be"),  # type: ignore[arg-type]
    ]:
        with pytest.raises(InputError, match=message):
            call()
    assert procedural("spin", fps=60.0).n_frames == 240
