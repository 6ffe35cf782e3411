"""Cameras from real calibration files, checked against OpenCV's own projection."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from bodymodel.camera.calibration import (
    camera_from_extrinsics,
    pick_camera,
    read_calibration,
    undistort_maps,
    undistort_pixels,
)
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError

DATA = Path(__file__).resolve().parents[2] / "data" / "calibration"
K = np.array([[800.0, 0.0, 330.0], [0.0, 790.0, 235.0], [0.0, 0.0, 1.0]])
RVEC = np.array([1.7, 0.9, -0.4])
TVEC = np.array([0.3, 0.9, 2.9])
DIST = np.array([-0.25, 0.08, 0.001, -0.0007])


def _points(n: int = 50) -> np.ndarray:
    """World points in front of the camera of RVEC/TVEC."""
    rng = np.random.default_rng(0)
    r = cv2.Rodrigues(RVEC)[0]
    cam_pts = np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.4, 0.4, n),
                               rng.uniform(2.0, 4.0, n)])  # fmt: skip
    return (cam_pts - TVEC) @ r  # x_world = R^T (x_cam - t)


def _toml(tmp_path: Path, dist: np.ndarray = DIST, extra: str = "") -> Path:
    def arr(a: np.ndarray) -> str:
        return "[" + ", ".join(str(float(v)) for v in a) + "]"

    text = f"""[cam_a]
name = "front"
size = [ 640.0, 480.0]
matrix = [ {arr(K[0])}, {arr(K[1])}, {arr(K[2])}]
distortions = {arr(dist)}
rotation = {arr(RVEC)}
translation = {arr(TVEC)}
fisheye = false
{extra}
[metadata]
adjusted = false
error = 0.0
"""
    p = tmp_path / "calib.toml"
    p.write_text(text)
    return p


def test_toml_camera_projects_like_opencv(tmp_path: Path) -> None:
    cams = read_calibration(_toml(tmp_path, np.zeros(4)))
    assert [c.name for c in cams] == ["front"]
    cam = cams[0].camera
    assert (cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy) == (640, 480, 800, 790, 330, 235)
    assert cam.distortion == ()
    pts = _points()
    ours, depth = cam.project(pts)
    ref = cv2.projectPoints(pts, RVEC, TVEC, K, None)[0].reshape(-1, 2)
    assert np.abs(ours - ref).max() < 1e-9
    assert (depth > 1.9).all()


def test_distortion_is_kept_and_undistorted_points_fit_the_pinhole(tmp_path: Path) -> None:
    cam = pick_camera(read_calibration(_toml(tmp_path)), "front").camera
    assert np.allclose(cam.distortion, DIST)
    pts = _points()
    distorted = cv2.projectPoints(pts, RVEC, TVEC, K, DIST)[0].reshape(-1, 2)
    pinhole, _ = cam.project(pts)
    assert np.abs(distorted - pinhole).max() > 5.0  # the lens matters here
    back = undistort_pixels(cam, distorted)
    assert np.abs(back - pinhole).max() < 0.05
    # NaN (a missing landmark) stays NaN, shapes are kept
    grid = np.stack([distorted[:6].reshape(2, 3, 2), np.full((2, 3, 2), np.nan)])
    out = undistort_pixels(cam, grid)
    assert out.shape == grid.shape and np.isnan(out[1]).all()
    # the camera file keeps the coefficients, and so does a scaled copy
    cam.save(tmp_path / "c.json")
    again = Camera.load(tmp_path / "c.json")
    assert np.allclose(again.distortion, DIST) and again.scaled(0.5).distortion == again.distortion


def test_undistorted_frame_puts_a_point_where_the_pinhole_does(tmp_path: Path) -> None:
    from bodymodel.video import VideoReader, write_video

    cam = read_calibration(_toml(tmp_path))[0].camera
    pts = _points(6)
    distorted = cv2.projectPoints(pts, RVEC, TVEC, K, DIST)[0].reshape(-1, 2)
    pinhole, _ = cam.project(pts)
    img = np.zeros((480, 640, 3), np.uint8)
    for u, v in distorted:
        cv2.circle(img, (round(u * 16), round(v * 16)), 5 * 16, (255, 255, 255), -1,
                   cv2.LINE_AA, shift=4)  # fmt: skip
    write_video(tmp_path / "v.mp4", [img] * 3, 30.0)
    with VideoReader(tmp_path / "v.mp4", camera=cam) as v:
        frame = v.frame(0)
    for (u, v), (ud, vd) in zip(pinhole, distorted):
        x0, y0 = round(u) - 12, round(v) - 12
        win = frame[y0 : y0 + 25, x0 : x0 + 25].astype(np.float64)
        win = np.where(win > 0.3, win, 0.0)
        yy, xx = np.mgrid[0:25, 0:25]
        c = np.array([(win * xx).sum(), (win * yy).sum()]) / win.sum() + [x0, y0]
        assert np.hypot(*(c - [u, v])) < 0.5, (c, (u, v), (ud, vd))
    assert undistort_maps(Camera.from_json({**cam.to_json(), "distortion": []})) is None
    with pytest.raises(InputError, match="the camera is 320x240 but the video"):
        VideoReader(tmp_path / "v.mp4", camera=cam.scaled(0.5))


def test_yaml_matches_toml(tmp_path: Path) -> None:
    p = tmp_path / "front.yml"
    fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", K)
    fs.write("distortion_coefficients", DIST.reshape(1, -1))
    fs.write("R", cv2.Rodrigues(RVEC)[0])
    fs.write("T", TVEC.reshape(3, 1))
    fs.release()
    (cam_y,) = read_calibration(p)
    cam_t = read_calibration(_toml(tmp_path))[0]
    assert cam_y.name == "front"
    assert np.allclose(cam_y.camera.rotation, cam_t.camera.rotation, atol=1e-12)
    assert np.allclose(cam_y.camera.position, cam_t.camera.position, atol=1e-12)
    assert np.allclose(cam_y.camera.distortion, cam_t.camera.distortion)
    assert cam_y.camera.K.tolist() == cam_t.camera.K.tolist()


def test_bad_calibrations_say_what_is_wrong(tmp_path: Path) -> None:
    cams = read_calibration(_toml(tmp_path))
    with pytest.raises(InputError, match="no camera 'side' \\(it has front\\)"):
        pick_camera(cams, "side")
    bad = tmp_path / "fish.toml"
    bad.write_text(_toml(tmp_path).read_text().replace("fisheye = false", "fisheye = true"))
    with pytest.raises(InputError, match="fisheye"):
        read_calibration(bad)
    other = tmp_path / "calib.json"
    other.write_text("{}")
    with pytest.raises(InputError, match=r"unknown calibration format '\.json'"):
        read_calibration(other)
    with pytest.raises(InputError, match="3x3 intrinsic matrix"):
        camera_from_extrinsics("c", [640, 480], np.eye(2), None, RVEC, TVEC)
    with pytest.raises(InputError, match="size must be"):
        camera_from_extrinsics("c", [640.5, 480], K, None, RVEC, TVEC)
    with pytest.raises(InputError, match="distortions must be"):
        camera_from_extrinsics("c", [640, 480], K, [0.1, 0.2, 0.3], RVEC, TVEC)
    empty = tmp_path / "empty.toml"
    empty.write_text("[metadata]\nerror = 0.0\n")
    with pytest.raises(InputError, match="no camera in the file"):
        read_calibration(empty)
    broken = tmp_path / "broken.toml"
    broken.write_text("[cam\nname = ")
    with pytest.raises(InputError, match="not a TOML file"):
        read_calibration(broken)


def test_the_real_lab_calibration() -> None:
    """Pose2Sim's three lab cameras: above the floor, looking down at the force plate."""
    cams = read_calibration(DATA / "pose2sim_Calib.toml")
    assert [c.name for c in cams] == ["cam01", "cam02", "cam03"]
    sizes = [c.camera.size for c in cams]
    assert sizes == [(1080, 1920), (1080, 1920), (1088, 1920)]
    for c in cams:
        cam = c.camera
        assert 1.0 < cam.position[2] < 3.0  # camera heights (m), world z up
        assert cam.rotation[2, 2] < 0  # the optical axis points down
        uv, depth = cam.project(np.array([0.0, 0.0, 0.9]))  # a person's hip above the origin
        assert 0 < uv[0] < cam.width and 0 < uv[1] < cam.height and 2.0 < depth < 6.0
        assert len(cam.distortion) == 4
    (demo,) = read_calibration(DATA / "sports2d_Calib_demo.toml")
    assert demo.camera.size == (1768, 994) and demo.camera.distortion == ()


@pytest.mark.parametrize(
    ("distortion", "message"),
    [
        ((1e30, 0.0, 0.0, 0.0), r"moves the image border to 1\.32e-10 times"),
        ((-1.0, 0.0, 0.0, 0.0), "cannot be undone over the 1080x1920 image"),
    ],
)
def test_lens_that_no_image_can_have_is_refused(distortion: tuple, message: str) -> None:
    from dataclasses import replace

    from bodymodel.camera.pinhole import check_user_camera

    real = read_calibration(DATA / "pose2sim_Calib.toml")[0].camera
    check_user_camera(real, "Calib.toml")  # the shared calibration passes
    with pytest.raises(InputError, match=message):
        check_user_camera(replace(real, distortion=distortion), "cam.json")


@pytest.mark.parametrize(
    "text",
    ["", "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n  cols: 3\n", "{{{ [ not yaml"],
)
def test_damaged_yaml_is_one_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "cam.yml"
    path.write_text(text)
    with pytest.raises(InputError, match=r"cam\.yml: not a readable OpenCV YAML file"):
        read_calibration(path)
