"""Choosing one person in a video and following them frame by frame with a pose model.

The person is chosen in the first frame where the detector finds anyone: the
``largest`` (body box area), the one nearest the image ``centre``, or by index among the
people of that frame sorted left to right (0 is the leftmost). From then on each frame's
landmarks come from the previous frame's (the model's own tracking); when the model
loses the person, the detector runs on that same frame and the detection overlapping the
person's last body box most (IoU above 0.3) takes over, so that nobody else is picked
up in their place. A person who reappears far from where they were lost is not picked up
again. Frames without the person are flagged and left empty, never filled in.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from bodymodel.arrays import readonly
from bodymodel.errors import InputError
from estimation.realvideo.pose_model import N_LANDMARKS, Detection, PoseModel, PoseResult, box_iou

PERSON_RULES = ("largest", "centre")
MATCH_IOU = 0.3


def parse_person(text: str | int) -> str | int:
    """``"largest"``, ``"centre"`` (or ``"center"``) or a non-negative index.

    Raises:
        InputError: for anything else.
    """
    if isinstance(text, int) and not isinstance(text, bool):
        value: str | int = text
    else:
        t = str(text).strip().lower()
        value = "centre" if t == "center" else t
        if t.isdigit():
            value = int(t)
    if isinstance(value, int):
        if value < 0:
            raise InputError(f"person index must be 0 or more, got {value}")
        return value
    if value not in PERSON_RULES:
        raise InputError(f"unknown person {text!r}; use largest, centre or an index 0, 1, ...")
    return value


def _centres(detections: tuple[Detection, ...]) -> np.ndarray:
    boxes = np.array([d.body_box for d in detections])
    return (boxes[:, :2] + boxes[:, 2:]) / 2


def choose_person(
    detections: tuple[Detection, ...],
    person: str | int,
    image_size: tuple[int, int],
    frame: int = 0,
) -> Detection:
    """The detection ``person`` names among those of one frame (at least one).

    Raises:
        InputError: for an index beyond the people found.
    """
    person = parse_person(person)
    if person == "largest":
        areas = [float(np.prod(d.body_box[2:] - d.body_box[:2])) for d in detections]
        return detections[int(np.argmax(areas))]
    centres = _centres(detections)
    if person == "centre":
        w, h = image_size
        return detections[int(np.argmin(np.hypot(*(centres - [(w - 1) / 2, (h - 1) / 2]).T)))]
    order = np.argsort(centres[:, 0], kind="stable")
    if person >= len(order):
        raise InputError(
            f"person {person} asked for, but frame {frame} (the first with anyone) has "
            f"{len(order)} {'person' if len(order) == 1 else 'people'} (0 is the leftmost)"
        )
    return detections[int(order[person])]


def match_person(detections: tuple[Detection, ...], body_box: np.ndarray) -> Detection | None:
    """The detection overlapping ``body_box`` (4,) most, if by more than IoU 0.3."""
    if not detections:
        return None
    iou = box_iou(np.asarray(body_box, float), np.array([d.body_box for d in detections]))
    best = int(np.argmax(iou))
    return detections[best] if iou[best] > MATCH_IOU else None


@dataclass(frozen=True)
class Track:
    """One person's landmarks over F frames; NaN (masks 0) where ``detected`` is False.

    Attributes:
        landmarks: (F, 33, 2) pixels.
        z: (F, 33) pixels, the model's relative depth.
        visibility: (F, 33) in [0, 1].
        presence: (F, 33) in [0, 1].
        world: (F, 33, 3) metres.
        mask: (F, h, w) uint8, the person's probability times 255.
        detected: (F,) bool.
        first_frame: the frame where the person was chosen (None: nobody anywhere).
        people: how many people the detector found in that frame.
    """

    landmarks: np.ndarray
    z: np.ndarray
    visibility: np.ndarray
    presence: np.ndarray
    world: np.ndarray
    mask: np.ndarray
    detected: np.ndarray
    first_frame: int | None
    people: int


def track_person(
    frames: Iterable[np.ndarray],
    n_frames: int,
    model: PoseModel,
    person: str | int,
    fps: float,
    mask_size: tuple[int, int],
    progress: bool = False,
) -> Track:
    """Choose ``person`` and follow them through ``frames`` ((H, W, 3) uint8 RGB).

    Args:
        frames: the video's frames, in order (``n_frames`` of them).
        model: the pose model.
        person: ``"largest"``, ``"centre"`` or an index (see the module docstring).
        fps: frame rate (frames/s), for the model's tracking filter.
        mask_size: (w, h) pixels of the stored masks.
        progress: show a progress bar.
    """
    person = parse_person(person)
    if not (math.isfinite(fps) and fps > 0):
        raise InputError(f"the frame rate must be positive, got {fps}")
    mw, mh = mask_size
    pts = np.full((n_frames, N_LANDMARKS, 2), np.nan)
    z = np.full((n_frames, N_LANDMARKS), np.nan)
    vis = np.full((n_frames, N_LANDMARKS), np.nan)
    pres = np.full((n_frames, N_LANDMARKS), np.nan)
    world = np.full((n_frames, N_LANDMARKS, 3), np.nan)
    mask = np.zeros((n_frames, mh, mw), np.uint8)
    detected = np.zeros(n_frames, bool)
    first: int | None = None
    people = 0
    last_box: np.ndarray | None = None
    prev: PoseResult | None = None
    bar = tqdm(total=n_frames, disable=not progress, unit="frame", desc="landmarks", leave=False)
    try:
        i = -1
        for i, rgb in enumerate(frames):
            if i >= n_frames:
                raise InputError(f"the video has more frames than the {n_frames} it declares")
            res = model.follow(rgb, prev, 1.0 / fps, mask_size) if prev is not None else None
            if res is None:
                found = model.detect(rgb)
                pick = None
                if found and first is None:
                    first, people = i, len(found)
                    pick = choose_person(found, person, (rgb.shape[1], rgb.shape[0]), i)
                    last_box = pick.body_box
                elif found and last_box is not None:
                    pick = match_person(found, last_box)
                res = model.start(rgb, pick, mask_size) if pick is not None else None
            if res is not None:
                pts[i], z[i], vis[i], pres[i], world[i] = (
                    res.landmarks, res.z, res.visibility, res.presence, res.world,
                )  # fmt: skip
                mask[i] = np.rint(np.clip(res.mask, 0, 1) * 255)
                detected[i] = True
                last_box = res.body_box
            prev = res
            bar.update(1)
        if i + 1 != n_frames:
            raise InputError(f"the video ended after {i + 1} of the {n_frames} frames it declares")
    finally:
        bar.close()
    return Track(
        *(readonly(a, None) for a in (pts, z, vis, pres, world, mask, detected)), first, people
    )


def missing_ranges(detected: np.ndarray) -> list[tuple[int, int]]:
    """The runs of frames where ``detected`` (F,) is False, as (first, last) inclusive."""
    d = np.concatenate([[True], np.asarray(detected, bool), [True]])
    starts = np.flatnonzero(d[:-1] & ~d[1:])
    stops = np.flatnonzero(~d[:-1] & d[1:])
    return [(int(a), int(b) - 1) for a, b in zip(starts, stops)]


def format_ranges(ranges: list[tuple[int, int]]) -> str:
    """``"3-7, 12"`` for [(3, 7), (12, 12)]."""
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in ranges)
