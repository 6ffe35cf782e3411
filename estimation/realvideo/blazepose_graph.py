"""MediaPipe's pose graphs in NumPy and OpenCV: the steps around BlazePose's two networks.

:class:`~estimation.realvideo.blazepose.BlazePose` runs the networks; these are the
pre- and post-processing of MediaPipe's CPU graphs (the constants are MediaPipe's, the
graph files named beside them): SSD anchors and the detector's decoding, weighted
non-maximum suppression, the square tiles a wide frame is searched in, the rotated
region of interest, the heatmap refinement of the landmarks, and the one-euro filter of
the tracking landmarks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import expit

from bodymodel.arrays import readonly
from estimation.realvideo.pose_model import box_iou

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
class EuroState:
    """One-euro filter state over a few values: last raw input, output and derivative."""

    raw: np.ndarray
    value: np.ndarray
    derivative: np.ndarray


def _alpha(cutoff_hz: np.ndarray | float, rate_hz: float) -> np.ndarray | float:
    tau = 1.0 / (2 * math.pi * np.asarray(cutoff_hz))
    return 1.0 / (1.0 + tau * rate_hz)


def one_euro(
    state: EuroState | None, x: np.ndarray, value_scale: float, dt_s: float
) -> tuple[np.ndarray, EuroState]:
    """One step of MediaPipe's one-euro filter for the auxiliary landmarks; (filtered x, state)."""
    if state is None:
        return x, EuroState(x, x, np.zeros_like(x))
    rate = 1.0 / dt_s
    dx = (x - state.raw) * value_scale * rate
    a_d = _alpha(AUX_DERIVATIVE_CUTOFF_HZ, rate)
    edx = a_d * dx + (1 - a_d) * state.derivative
    a = _alpha(AUX_MIN_CUTOFF_HZ + AUX_BETA * np.abs(edx), rate)
    value = a * x + (1 - a) * state.value
    return value, EuroState(x, value, edx)
