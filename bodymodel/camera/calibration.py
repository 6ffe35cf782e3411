"""Real cameras from calibration files: OpenCV/Pose2Sim/Sports2D TOML and OpenCV YAML.

A calibration gives, per camera, the intrinsic matrix ``K`` (pixels), the lens
distortion (OpenCV's model: ``k1, k2, p1, p2[, k3[, k4, k5, k6]]``), and the pose as
the world-to-camera transform ``x_cam = R x_world + t`` with ``R`` a Rodrigues vector
or a 3x3 matrix and ``t`` in metres, in OpenCV axes (x right, y down, z forward): the
same axes as :class:`~bodymodel.camera.pinhole.Camera`, whose rotation is camera-to-world, so
``rotation = R^T`` and ``position = -R^T t``. The estimate then lives in the
calibration's world frame (Pose2Sim's lab: z up, metres).

**Lens distortion is removed from the images, not modelled in the projection.** The
renders that find occlusion and the body's silhouette are MuJoCo's, and MuJoCo's camera
is a pinhole; so the frames are undistorted once on reading
(:class:`~bodymodel.video.VideoReader` with ``camera=``, ``cv2.remap`` through
``cv2.initUndistortRectifyMap`` with the same ``K`` as the new camera matrix), 2D points
are undistorted with :func:`undistort_pixels`, and every projection after that is the
pinhole of ``K``. The camera file keeps the coefficients (``distortion``) so that a
later step knows the frames need it.

TOML layout (Pose2Sim ``Calib.toml``, Sports2D ``Calib_demo.toml``): one table per
camera with ``name``, ``size = [width, height]``, ``matrix`` (3x3), ``distortions``,
``rotation`` (Rodrigues), ``translation``, ``fisheye``; tables without ``matrix``
(``[metadata]``) are skipped. YAML layout (``cv2.FileStorage``): one camera per file,
with ``image_width`` and ``image_height`` (or ``size``), ``camera_matrix`` (or ``K``,
``M``, ``matrix``), ``distortion_coefficients`` (or ``dist_coeffs``, ``D``,
``distortions``), ``R`` / ``rvec`` / ``rotation`` and ``T`` / ``tvec`` / ``t`` /
``translation``; its name is the file's stem unless it has ``name``.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from bodymodel.camera.pinhole import Camera, check_user_camera
from bodymodel.errors import InputError
from bodymodel.fileio import require_file

SUFFIXES = (".toml", ".yml", ".yaml")
_YAML_KEYS = {
    "matrix": ("camera_matrix", "K", "M", "matrix", "intrinsics"),
    "distortion": ("distortion_coefficients", "dist_coeffs", "D", "distortions", "dist"),
    "rotation": ("R", "rvec", "rotation"),
    "translation": ("T", "tvec", "t", "translation"),
}


@dataclass(frozen=True)
class CalibratedCamera:
    """One camera of a calibration file.

    Attributes:
        name: the camera's name in the file.
        camera: the pinhole camera of the undistorted image (its ``distortion`` holds the
            lens' coefficients).
        source: the file it came from.
    """

    name: str
    camera: Camera
    source: str


def camera_from_extrinsics(name: str, size: Any, matrix: Any, distortion: Any, rotation: Any,
                           translation: Any, source: str = "calibration") -> Camera:  # fmt: skip
    """A :class:`Camera` from OpenCV's calibration values.

    Args:
        name: the camera's name (for error messages).
        size: (width, height) of the calibrated image (pixels, integers).
        matrix: (3, 3) intrinsic matrix (pixels; no skew).
        distortion: OpenCV distortion coefficients (4, 5, 8, 12 or 14 numbers; none or
            zeros for an ideal lens).
        rotation: world-to-camera rotation, a (3,) Rodrigues vector or a (3, 3) matrix.
        translation: (3,) world-to-camera translation ``t`` (m).
        source: name of the file in error messages.

    Raises:
        InputError: for missing, non-finite or malformed values.
    """
    where = f"{source}: camera {name!r}"

    def array(value: Any, what: str) -> np.ndarray:
        try:
            a = np.array(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{where}: {what} must hold numbers, got {value!r}") from None
        if not np.isfinite(a).all():
            raise InputError(f"{where}: {what} must be finite")
        return a

    wh = array(size, "size").ravel()
    if wh.shape != (2,) or not all(v.is_integer() and v >= 1 for v in wh):
        raise InputError(f"{where}: size must be [width, height] in whole pixels, got {size!r}")
    k = array(matrix, "matrix")
    if k.shape != (3, 3) or abs(k[0, 1]) > 1e-9 * abs(k[0, 0]) or not np.allclose(k[2], [0, 0, 1]):
        raise InputError(f"{where}: matrix must be a 3x3 intrinsic matrix without skew")
    d = array([] if distortion is None else distortion, "distortions").ravel()
    if len(d) not in (0, 4, 5, 8, 12, 14):
        raise InputError(f"{where}: distortions must be 4, 5, 8, 12 or 14 numbers, got {len(d)}")
    r = array(rotation, "rotation")
    if r.size == 3:
        r = cv2.Rodrigues(r.reshape(3, 1))[0]
    elif r.shape != (3, 3):
        raise InputError(f"{where}: rotation must be a Rodrigues vector or a 3x3 matrix")
    t = array(translation, "translation").ravel()
    if t.shape != (3,):
        raise InputError(f"{where}: translation must be 3 numbers, got {translation!r}")
    try:
        camera = Camera(int(wh[0]), int(wh[1]), k[0, 0], k[1, 1], k[0, 2], k[1, 2], r.T,
                        -r.T @ t, tuple(float(v) for v in d) if np.any(d) else ())  # fmt: skip
        check_user_camera(camera, "")
        return camera
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def _read_toml(path: Path) -> list[CalibratedCamera]:
    try:
        doc = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not a TOML file ({exc})") from None
    out = []
    for key, table in doc.items():
        if not isinstance(table, dict) or "matrix" not in table:
            continue  # [metadata] and the like
        name = str(table.get("name", key))
        if table.get("fisheye", False):
            raise InputError(f"{path}: camera {name!r} is a fisheye calibration, which is not "
                             "supported (only OpenCV's standard lens model)")  # fmt: skip
        for field in ("size", "rotation", "translation"):
            if field not in table:
                raise InputError(f"{path}: camera {name!r} has no {field!r}")
        out.append(CalibratedCamera(name, camera_from_extrinsics(
            name, table["size"], table["matrix"], table.get("distortions"), table["rotation"],
            table["translation"], str(path)), str(path)))  # fmt: skip
    return out


def _read_yaml(path: Path) -> list[CalibratedCamera]:
    try:
        return _read_yaml_storage(path)
    except (cv2.error, SystemError) as exc:  # OpenCV's parser on a damaged or empty file
        kind = "empty" if path.stat().st_size == 0 else "not valid YAML or badly indented"
        raise InputError(f"{path}: not a readable OpenCV YAML file ({kind})") from exc


def _read_yaml_storage(path: Path) -> list[CalibratedCamera]:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_FORMAT_YAML)
    try:
        if not fs.isOpened():
            raise InputError(f"{path}: not an OpenCV YAML file")

        def node(keys: tuple[str, ...]) -> Any:
            for k in keys:
                n = fs.getNode(k)
                if not n.empty():
                    return n
            return None

        def value(keys: tuple[str, ...], what: str, required: bool = True) -> Any:
            n = node(keys)
            if n is None:
                if required:
                    raise InputError(f"{path}: no {what} (one of {', '.join(keys)})")
                return None
            if n.isSeq():
                return [n.at(i).real() for i in range(n.size())]
            m = n.mat()
            return m if m is not None else n.real()

        name_node = node(("name",))
        name = name_node.string() if name_node is not None and name_node.isString() else path.stem
        if node(("image_width",)) is not None and node(("image_height",)) is not None:
            size = [node(("image_width",)).real(), node(("image_height",)).real()]
        else:
            size = value(("size", "image_size"), "image size (image_width, image_height)")
        cam = camera_from_extrinsics(
            name, size, value(_YAML_KEYS["matrix"], "camera matrix"),
            value(_YAML_KEYS["distortion"], "distortion", required=False),
            value(_YAML_KEYS["rotation"], "rotation"), value(_YAML_KEYS["translation"], "translation"),
            str(path))  # fmt: skip
        return [CalibratedCamera(name, cam, str(path))]
    finally:
        fs.release()


def read_calibration(path: str | os.PathLike) -> list[CalibratedCamera]:
    """Every camera of a calibration file (TOML or OpenCV YAML, see the module docstring).

    Raises:
        InputError: for a missing or unreadable file, an unknown extension, a file with
            no camera, or malformed values (one line naming the file and the camera).
    """
    p = Path(require_file(path))
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(f"{p}: unknown calibration format {suffix or '(none)'!r}; use "
                         + ", ".join(SUFFIXES))  # fmt: skip
    cams = _read_toml(p) if suffix == ".toml" else _read_yaml(p)
    if not cams:
        raise InputError(f"{p}: no camera in the file (a camera needs a 'matrix')")
    return cams


def pick_camera(cameras: list[CalibratedCamera], name: str | None) -> CalibratedCamera:
    """The camera called ``name``, or the only one when ``name`` is None.

    Raises:
        InputError: when the name is not in the file, or the file has several cameras and
            no name was given.
    """
    names = [c.name for c in cameras]
    if name is None:
        if len(cameras) > 1:
            raise InputError(f"the calibration has {len(cameras)} cameras ({', '.join(names)}): "
                             "choose one with --name")  # fmt: skip
        return cameras[0]
    for c in cameras:
        if c.name == name:
            return c
    raise InputError(f"the calibration has no camera {name!r} (it has {', '.join(names)})")


def undistort_pixels(camera: Camera, pixels: np.ndarray) -> np.ndarray:
    """(..., 2) pixels of the distorted image moved to the undistorted (pinhole) image.

    With no distortion the pixels come back unchanged. NaN pixels stay NaN.
    """
    uv = np.asarray(pixels, dtype=np.float64)
    if not camera.distortion:
        return uv.copy()
    flat = uv.reshape(-1, 2)
    ok = np.isfinite(flat).all(1)
    out = np.full_like(flat, np.nan)
    if ok.any():
        k = camera.K
        und = cv2.undistortPoints(flat[ok].reshape(-1, 1, 2), k,
                                  np.asarray(camera.distortion), P=k)  # fmt: skip
        out[ok] = und.reshape(-1, 2)
    return out.reshape(uv.shape)


def undistort_maps(camera: Camera) -> tuple[np.ndarray, np.ndarray] | None:
    """The (H, W) float32 x and y maps for ``cv2.remap`` that undistort a frame, or None
    for a camera without distortion (the new camera matrix is the camera's own ``K``)."""
    if not camera.distortion:
        return None
    return cv2.initUndistortRectifyMap(camera.K, np.asarray(camera.distortion), None,
                                       camera.K, camera.size, cv2.CV_32FC1)  # fmt: skip
