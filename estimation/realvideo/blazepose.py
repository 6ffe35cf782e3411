"""BlazePose on LiteRT: the pose model hitogata ships (:class:`BlazePose`).

:class:`BlazePose` implements :class:`~estimation.realvideo.pose_model.PoseModel` with Google's
BlazePose GHUM 3D (MediaPipe Pose, "full" landmark model) run on the LiteRT runtime,
with the pre- and post-processing of MediaPipe's CPU graphs redone in NumPy and OpenCV
(the constants are MediaPipe's; ``estimation/realvideo/models/README.md`` names the files read):

- detector: the whole frame letterboxed (zero border) into 224x224 in [-1, 1]; 2254
  SSD anchors; boxes and 4 keypoints decoded, scores through a sigmoid, kept above 0.5;
  weighted non-maximum suppression at IoU 0.3.
- region of interest (ROI): a square centred on the hip centre, of side 2.5 times the
  distance from the hip centre to the full-body scale point, rotated so that this
  vector points up.
- landmark model: the ROI warped (bilinear, replicated border) into 256x256 in [0, 1];
  39 landmarks refined on the 64x64 heatmaps (7x7 window), projected back through the
  ROI; visibility and presence through a sigmoid; world landmarks rotated by the ROI
  angle; the segmentation through a sigmoid and warped back into the image (zero
  border). A pose flag below 0.5 means nobody is in the ROI.
- tracking: the next frame's ROI comes from landmarks 33 and 34 (hip centre and scale
  point) after MediaPipe's one-euro filter (min cutoff 0.01 Hz, beta 10, derivative
  cutoff 1 Hz, values scaled by the body size), as in MediaPipe, where this filter is on
  even with smoothing off. The 33 output landmarks are not smoothed.

Pixel coordinates are MediaPipe's normalised coordinates times the image size, with
pixel centres at integers as in :mod:`bodymodel.camera.pinhole`; image arrays are (H, W, 3)
uint8 RGB.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy.special import expit

from bodymodel.arrays import readonly
from bodymodel.errors import HitogataError, InputError
from estimation.realvideo.pose_model import N_LANDMARKS, Detection, PoseResult, box_iou

MODEL_DIR = Path(__file__).resolve().parent / "models"
DETECTOR_FILE = "pose_detection.tflite"
LANDMARK_FILE = "pose_landmark_full.tflite"
# detector (pose_detection_cpu.pbtxt)
DETECTOR_SIZE = 224
ANCHOR_STRIDES = (8, 16, 32, 32, 32)
MIN_DETECTION_SCORE = 0.5
SCORE_CLIP = 100.0
NMS_IOU = 0.3
# region of interest (pose_detection_to_roi.pbtxt, pose_landmarks_to_roi.pbtxt)
ROI_SCALE = 1.25
# landmark model (pose_landmark_by_roi_cpu.pbtxt, tensors_to_pose_landmarks_and_segmentation)
LANDMARK_SIZE = 256
N_MODEL_LANDMARKS = 39
MIN_POSE_PRESENCE = 0.5
HEATMAP_KERNEL = 7
MIN_HEATMAP_CONFIDENCE = 0.5
# tracking filter on the auxiliary landmarks (pose_landmark_filtering.pbtxt)
AUX_MIN_CUTOFF_HZ = 0.01
AUX_BETA = 10.0
AUX_DERIVATIVE_CUTOFF_HZ = 1.0


def ssd_anchors(size: int = DETECTOR_SIZE, strides: tuple[int, ...] = ANCHOR_STRIDES) -> np.ndarray:
    """(N, 2) anchor centres (x, y) normalised to [0, 1], MediaPipe's SSD order.

    Layers of equal stride share a feature map; each layer adds two anchors per cell
    (aspect ratio 1 and the interpolated scale), all of fixed size 1, so only the
    centres matter.
    """
    out = []
    i = 0
    while i < len(strides):
        j = i
        while j < len(strides) and strides[j] == strides[i]:
            j += 1
        cells = math.ceil(size / strides[i])
        per_cell = 2 * (j - i)
        c = (np.arange(cells) + 0.5) / cells
        xx, yy = np.meshgrid(c, c)
        centres = np.stack([xx.ravel(), yy.ravel()], axis=1)
        out.append(np.repeat(centres, per_cell, axis=0))
        i = j
    return np.concatenate(out)


def decode_detections(
    raw_boxes: np.ndarray, raw_scores: np.ndarray, anchors: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes, keypoints and scores of the anchors scoring at least 0.5.

    Args:
        raw_boxes: (N, 12) the detector's regressors: box centre x, y, width, height,
            then 4 keypoints (x, y), in input pixels relative to the anchor.
        raw_scores: (N,) logits.
        anchors: (N, 2) anchor centres, normalised.

    Returns:
        ``scores`` (M,), ``boxes`` (M, 4) ``xmin, ymin, xmax, ymax`` and ``keypoints``
        (M, 4, 2), normalised to the detector's square input.
    """
    scores = expit(np.clip(raw_scores.astype(np.float64), -SCORE_CLIP, SCORE_CLIP))
    keep = scores >= MIN_DETECTION_SCORE
    raw = raw_boxes[keep].astype(np.float64) / DETECTOR_SIZE
    a = anchors[keep]
    centre = raw[:, :2] + a
    half = raw[:, 2:4] / 2
    boxes = np.concatenate([centre - half, centre + half], axis=1)
    keypoints = raw[:, 4:].reshape(-1, 4, 2) + a[:, None, :]
    return scores[keep].astype(np.float64), boxes, keypoints


def weighted_nms(
    scores: np.ndarray, boxes: np.ndarray, keypoints: np.ndarray, iou: float = NMS_IOU
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MediaPipe's weighted non-maximum suppression.

    The best remaining box takes every box overlapping it by more than ``iou`` (itself
    included) and becomes their score-weighted mean (boxes and keypoints); it keeps its
    own score. Inputs and outputs are shaped as in :func:`decode_detections`.
    """
    remaining = np.argsort(-scores, kind="stable")
    out_s, out_b, out_k = [], [], []
    while remaining.size:
        top = remaining[0]
        near = box_iou(boxes[top], boxes[remaining]) > iou
        group = remaining[near]
        w = scores[group] / scores[group].sum()
        out_s.append(scores[top])
        out_b.append(w @ boxes[group])
        out_k.append(np.tensordot(w, keypoints[group], axes=1))
        remaining = remaining[~near]
    n, k = len(out_s), keypoints.shape[1]
    return (np.array(out_s), np.array(out_b).reshape(n, 4), np.array(out_k).reshape(n, k, 2))


def square_tiles(w: int, h: int) -> np.ndarray:
    """(T, 2) centres (pixels) of squares of the short side that cover a w x h image
    along its long side, overlapping by at least half; none for a square image."""
    short, long = min(w, h), max(w, h)
    if long == short:
        return np.zeros((0, 2))
    count = math.ceil((long - short) / (short / 2)) + 1
    along = short / 2 + np.linspace(0, long - short, count)
    across = np.full(count, short / 2)
    return np.stack([along, across] if w > h else [across, along], axis=1)


def _normalize_radians(angle: float) -> float:
    return angle - 2 * math.pi * math.floor((angle + math.pi) / (2 * math.pi))


@dataclass(frozen=True)
class Roi:
    """A rotated square region of an image, the landmark model's input.

    Attributes:
        centre: (2,) pixels.
        size: side in pixels.
        rotation: rad; the region's up is the image's up turned by this angle (positive
            turns x towards y, i.e. clockwise on screen).
    """

    centre: np.ndarray
    size: float
    rotation: float

    @classmethod
    def from_alignment(cls, centre: np.ndarray, scale_point: np.ndarray) -> Roi:
        """The region of a body whose hip centre and scale point are given (pixels)."""
        d = np.asarray(scale_point, float) - np.asarray(centre, float)
        rotation = _normalize_radians(math.pi / 2 - math.atan2(-d[1], d[0]))
        return cls(readonly(centre), 2.0 * math.hypot(*d) * ROI_SCALE, rotation)

    def rotation_matrix(self) -> np.ndarray:
        c, s = math.cos(self.rotation), math.sin(self.rotation)
        return np.array([[c, -s], [s, c]])

    def crop_to_image(self, n: int) -> np.ndarray:
        """(2, 3) affine map from the pixels of an n x n crop to image pixels."""
        r = self.rotation_matrix() * (self.size / n)
        t = self.centre - r @ np.array([n / 2, n / 2])
        return np.hstack([r, t[:, None]])

    def to_image(self, uv: np.ndarray) -> np.ndarray:
        """(N, 2) image pixels of (N, 2) points normalised to the region ([0, 1]^2)."""
        return self.centre + ((uv - 0.5) * self.size) @ self.rotation_matrix().T


def refine_from_heatmap(
    uv: np.ndarray, heatmap: np.ndarray, kernel: int = HEATMAP_KERNEL
) -> np.ndarray:
    """Landmarks moved to the confidence-weighted mean of their heatmap window.

    Args:
        uv: (L, 2) landmarks normalised to the crop.
        heatmap: (h, w, L) logits.

    Returns:
        (L, 2): a landmark whose window (``kernel`` cells square, clipped at the edges)
        peaks at a confidence of 0.5 or more moves to the window's weighted mean cell;
        others, and those outside the heatmap, stay.
    """
    h, w, n = heatmap.shape
    half = (kernel - 1) // 2
    col = np.trunc(uv[:, 0] * w).astype(int)
    row = np.trunc(uv[:, 1] * h).astype(int)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    conf = np.pad(expit(heatmap.astype(np.float64)), ((half, half), (half, half), (0, 0)))
    offs = np.arange(-half, half + 1)
    rows = np.clip(row, 0, h - 1)[:, None] + offs  # (L, k), in unpadded cells
    cols = np.clip(col, 0, w - 1)[:, None] + offs
    win = conf[rows[:, :, None] + half, cols[:, None, :] + half, np.arange(n)[:, None, None]]
    total = win.sum(axis=(1, 2))
    peak = win.max(axis=(1, 2))
    ok = inside & (peak >= MIN_HEATMAP_CONFIDENCE) & (total > 0)
    mean_row = np.einsum("lij,li->l", win, rows.astype(float)) / np.where(total > 0, total, 1)
    mean_col = np.einsum("lij,lj->l", win, cols.astype(float)) / np.where(total > 0, total, 1)
    out = np.array(uv, dtype=np.float64)
    out[ok, 0] = mean_col[ok] / w
    out[ok, 1] = mean_row[ok] / h
    return out


@dataclass(frozen=True)
class _Euro:
    """One-euro filter state over a few values: last raw input, output and derivative."""

    raw: np.ndarray
    value: np.ndarray
    derivative: np.ndarray


def _alpha(cutoff_hz: np.ndarray | float, rate_hz: float) -> np.ndarray | float:
    tau = 1.0 / (2 * math.pi * np.asarray(cutoff_hz))
    return 1.0 / (1.0 + tau * rate_hz)


def one_euro(
    state: _Euro | None, x: np.ndarray, value_scale: float, dt_s: float
) -> tuple[np.ndarray, _Euro]:
    """One step of MediaPipe's one-euro filter for the auxiliary landmarks; (filtered x, state)."""
    if state is None:
        return x, _Euro(x, x, np.zeros_like(x))
    rate = 1.0 / dt_s
    dx = (x - state.raw) * value_scale * rate
    a_d = _alpha(AUX_DERIVATIVE_CUTOFF_HZ, rate)
    edx = a_d * dx + (1 - a_d) * state.derivative
    a = _alpha(AUX_MIN_CUTOFF_HZ + AUX_BETA * np.abs(edx), rate)
    value = a * x + (1 - a) * state.value
    return value, _Euro(x, value, edx)


@dataclass(frozen=True)
class _Track:
    """BlazePose's state of a followed person: the next ROI and the filter behind it."""

    roi: Roi
    euro: _Euro


def _square_box(centre: np.ndarray, scale_point: np.ndarray) -> np.ndarray:
    r = float(np.hypot(*(np.asarray(scale_point) - centre)))
    return np.concatenate([centre - r, centre + r])


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send what C libraries write on file descriptor 2 to /dev/null for a while."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _same_person(a: Detection, b: Detection) -> bool:
    if box_iou(a.body_box, b.body_box[None])[0] >= NMS_IOU:
        return True
    radius = min(a.body_box[2] - a.body_box[0], b.body_box[2] - b.body_box[0]) / 2
    return bool(np.hypot(*(a.keypoints[0] - b.keypoints[0])) < radius / 2)


def _hash_files(paths: list[Path]) -> str:
    h = hashlib.sha256()
    for p in paths:
        h.update(p.read_bytes())
    return h.hexdigest()


def model_files(model_dir: str | os.PathLike | None = None) -> list[Path]:
    """The detector's and the landmark model's files (checked to exist).

    Raises:
        HitogataError: when one is missing.
    """
    folder = Path(model_dir) if model_dir is not None else MODEL_DIR
    paths = [folder / DETECTOR_FILE, folder / LANDMARK_FILE]
    for p in paths:
        if not p.is_file():
            raise HitogataError(f"pose model file {p} is missing; reinstall hitogata")
    return paths


def model_fingerprint(model_dir: str | os.PathLike | None = None) -> str:
    """:attr:`BlazePose.fingerprint` without loading the model (for caches)."""
    return _hash_files(model_files(model_dir))


class BlazePose:
    """MediaPipe's BlazePose (full) on LiteRT: a :class:`PoseModel`.

    Args:
        model_dir: folder holding ``pose_detection.tflite`` and
            ``pose_landmark_full.tflite`` (default: the files shipped with hitogata).
        num_threads: CPU threads of the runtime (default: all cores, at most 4).

    Raises:
        HitogataError: when a model file or the LiteRT runtime is missing.
    """

    name = "mediapipe-blazepose-full"

    def __init__(
        self, model_dir: str | os.PathLike | None = None, num_threads: int | None = None
    ) -> None:
        folder = Path(model_dir) if model_dir is not None else MODEL_DIR
        paths = model_files(folder)
        try:
            from ai_edge_litert.interpreter import Interpreter
        except ImportError:
            raise HitogataError(
                "the pose model needs the LiteRT runtime: pip install 'ai-edge-litert>=2.3,<3'"
            ) from None
        threads = num_threads or min(os.cpu_count() or 1, 4)
        try:
            self._det = Interpreter(model_path=str(paths[0]), num_threads=threads)
            self._lm = Interpreter(model_path=str(paths[1]), num_threads=threads)
        except (ValueError, RuntimeError) as exc:
            raise HitogataError(f"cannot load the pose model from {folder}: {exc}") from None
        with _quiet_stderr():  # LiteRT prints a line on stderr when it creates XNNPACK
            for it in (self._det, self._lm):
                it.allocate_tensors()
        self._det_in = self._det.get_input_details()[0]["index"]
        self._lm_in = self._lm.get_input_details()[0]["index"]
        det_out = {d["name"]: d["index"] for d in self._det.get_output_details()}
        lm_out = {d["name"]: d["index"] for d in self._lm.get_output_details()}
        self._det_boxes, self._det_scores = det_out["Identity"], det_out["Identity_1"]
        self._lm_points, self._lm_flag = lm_out["Identity"], lm_out["Identity_1"]
        self._lm_seg, self._lm_heat, self._lm_world = (
            lm_out["Identity_2"], lm_out["Identity_3"], lm_out["Identity_4"],
        )  # fmt: skip
        self._anchors = ssd_anchors()
        self.fingerprint = _hash_files(paths)

    def detect(self, rgb: np.ndarray) -> tuple[Detection, ...]:
        """The people in the whole frame (MediaPipe's input), then those found only in
        overlapping squares of the short side along the long one, where people look
        larger to the detector by the ratio of the sides; best first.

        A detection is the same person as one found before it (the whole frame first,
        each square best first) when their body boxes overlap by IoU 0.3 or more, or
        their hip centres are closer than half the smaller body box's half-side.
        """
        rgb = _check_image(rgb)
        h, w = rgb.shape[:2]
        found: list[Detection] = []
        squares = [(np.array([w / 2, h / 2]), float(max(w, h)))]
        squares += [(c, float(min(w, h))) for c in square_tiles(w, h)]
        for centre, side in squares:
            for d in self._detect_square(rgb, centre, side):
                if not any(_same_person(d, k) for k in found):
                    found.append(d)
        return tuple(sorted(found, key=lambda d: -d.score))

    def _detect_square(
        self, rgb: np.ndarray, centre: np.ndarray, side: float
    ) -> tuple[Detection, ...]:
        """The detections in the square of ``side`` pixels about ``centre`` (zero
        outside the image)."""
        n = DETECTOR_SIZE
        a = np.array([[side / n, 0, centre[0] - side / 2], [0, side / n, centre[1] - side / 2]])
        crop = cv2.warpAffine(rgb, a, (n, n), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=0)  # fmt: skip
        x = crop.astype(np.float32) * np.float32(2 / 255) - np.float32(1)
        self._det.set_tensor(self._det_in, x[None])
        self._det.invoke()
        raw_boxes = self._det.get_tensor(self._det_boxes)[0]
        raw_scores = self._det.get_tensor(self._det_scores)[0, :, 0]
        scores, _, keypoints = weighted_nms(
            *decode_detections(raw_boxes, raw_scores, self._anchors)
        )
        kp = (centre - side / 2) + keypoints * side
        return tuple(Detection(float(s), _square_box(k[0], k[1]), k) for s, k in zip(scores, kp))

    def start(
        self, rgb: np.ndarray, detection: Detection, mask_size: tuple[int, int]
    ) -> PoseResult | None:
        kp = detection.keypoints
        return self._landmarks(
            _check_image(rgb), Roi.from_alignment(kp[0], kp[1]), None, 0.0, mask_size
        )

    def follow(
        self, rgb: np.ndarray, previous: PoseResult, dt_s: float, mask_size: tuple[int, int]
    ) -> PoseResult | None:
        if not isinstance(previous.state, _Track):
            raise InputError("BlazePose can only follow a person it found itself")
        if not dt_s > 0:
            raise InputError(f"the time between frames must be positive, got {dt_s} s")
        track = previous.state
        return self._landmarks(_check_image(rgb), track.roi, track.euro, dt_s, mask_size)

    def _landmarks(
        self, rgb: np.ndarray, roi: Roi, euro: _Euro | None, dt_s: float, mask_size: tuple[int, int]
    ) -> PoseResult | None:
        n = LANDMARK_SIZE
        a = roi.crop_to_image(n)
        crop = cv2.warpAffine(rgb, a, (n, n), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
        self._lm.set_tensor(self._lm_in, (crop.astype(np.float32) * np.float32(1 / 255))[None])
        self._lm.invoke()
        score = float(self._lm.get_tensor(self._lm_flag).ravel()[0])
        if not score >= MIN_POSE_PRESENCE:
            return None
        raw = self._lm.get_tensor(self._lm_points).reshape(N_MODEL_LANDMARKS, 5).astype(np.float64)
        uv = refine_from_heatmap(raw[:, :2] / n, self._lm.get_tensor(self._lm_heat)[0])
        points = roi.to_image(uv)
        world = self._lm.get_tensor(self._lm_world).reshape(N_MODEL_LANDMARKS, 3)[:N_LANDMARKS]
        world = world.astype(np.float64)
        world[:, :2] = world[:, :2] @ roi.rotation_matrix().T
        mask = self._mask(a, mask_size, rgb.shape[1], rgb.shape[0])
        # the next frame's region, from the hip centre and scale point after the filter
        aux = points[N_LANDMARKS : N_LANDMARKS + 2]
        body_size = 2.0 * float(np.hypot(*(aux[1] - aux[0])))
        smooth, euro = one_euro(euro, aux, 1.0 / max(body_size, 1e-6), dt_s)
        return PoseResult(
            landmarks=readonly(points[:N_LANDMARKS]),
            z=readonly(raw[:N_LANDMARKS, 2] / n * roi.size),
            visibility=readonly(expit(raw[:N_LANDMARKS, 3])),
            presence=readonly(expit(raw[:N_LANDMARKS, 4])),
            world=readonly(world),
            mask=mask,
            score=score,
            body_box=readonly(_square_box(aux[0], aux[1])),
            state=_Track(Roi.from_alignment(smooth[0], smooth[1]), euro),
        )

    def _mask(
        self, crop_to_image: np.ndarray, mask_size: tuple[int, int], w: int, h: int
    ) -> np.ndarray:
        """(h', w') float32 person probability over the image, at ``mask_size`` (w', h')."""
        logits = self._lm.get_tensor(self._lm_seg)[0, :, :, 0]
        prob = expit(logits).astype(np.float32)
        mw, mh = mask_size
        kx, ky = mw / w, mh / h
        # image pixel p to mask pixel k (p + 1/2) - 1/2 (centres at integers in both)
        scale = np.array([[kx, 0, (kx - 1) / 2], [0, ky, (ky - 1) / 2], [0, 0, 1]])
        m = (scale @ np.vstack([crop_to_image, [0, 0, 1]]))[:2]
        out = cv2.warpAffine(prob, m, (mw, mh), flags=cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_CONSTANT, borderValue=0)  # fmt: skip
        out.setflags(write=False)
        return out


def _check_image(rgb: np.ndarray) -> np.ndarray:
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
        raise InputError(
            f"a pose model needs an (H, W, 3) uint8 RGB image, got {a.dtype} {a.shape}"
        )
    return np.ascontiguousarray(a)
