"""Left and right kept apart from frame to frame.

A pose model seen from the side often swaps the left and right limbs for a few frames:
both knees are found, with each other's names. Per limb group (the arms and hands, the
legs and feet) :func:`consistent_sides` decides for every frame whether to swap the
group's left and right landmarks back, by dynamic programming over the frames (Viterbi,
two states a frame): the chosen labelling moves the group's landmarks least from frame
to frame (the mean distance of its landmarks, divided by the person's trunk length),
and each swapped frame costs ``swap_cost`` (0.05 trunk lengths) so that where the motion
says nothing (the legs crossing) the model's own labels stand.
Landmarks missing in a frame (NaN) do not count in it.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from estimation.landmarks import Landmarks

GROUPS: dict[str, tuple[tuple[int, int], ...]] = {
    "arms": ((11, 12), (13, 14), (15, 16), (17, 18), (19, 20), (21, 22)),
    "legs": ((23, 24), (25, 26), (27, 28), (29, 30), (31, 32)),
}
"""MediaPipe's left/right landmark pairs per group."""


def _swap_index(pairs: tuple[tuple[int, int], ...]) -> tuple[np.ndarray, np.ndarray]:
    idx = np.array([i for p in pairs for i in p])
    swapped = np.array([i for a, b in pairs for i in (b, a)])
    return idx, swapped


def swap_states(landmarks: np.ndarray, pairs: tuple[tuple[int, int], ...], scale: np.ndarray,
                swap_cost: float) -> np.ndarray:  # fmt: skip
    """(F,) bool: the frames whose pairs should be swapped back (Viterbi over the frames).

    Args:
        landmarks: (F, 33, 2) pixels (NaN missing).
        pairs: the group's (left, right) landmark indices.
        scale: (F,) the person's size per frame (pixels) the distances are divided by.
        swap_cost: the cost of one swapped frame (in those units).
    """
    idx, swp = _swap_index(pairs)
    states = np.stack([landmarks[:, idx], landmarks[:, swp]], axis=1)  # (F, 2, n, 2)
    n = len(landmarks)
    cost = np.array([0.0, swap_cost])
    back = np.zeros((n, 2), np.int64)
    total = cost.copy()
    for t in range(1, n):
        d = np.linalg.norm(states[t][None, :] - states[t - 1][:, None], axis=-1)  # (2, 2, n)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a frame with nothing in common
            step = np.nanmean(d, axis=-1)
        step = np.nan_to_num(step, nan=0.0) / max(float(scale[t]), 1e-6)
        cand = total[:, None] + step  # from state a (rows) to state b (columns)
        back[t] = np.argmin(cand, axis=0)
        total = cand[back[t], [0, 1]] + cost
    out = np.zeros(n, np.int64)
    out[-1] = int(np.argmin(total))
    for t in range(n - 1, 0, -1):
        out[t - 1] = back[t, out[t]]
    return out.astype(bool)


def consistent_sides(landmarks: np.ndarray, *others: np.ndarray, swap_cost: float = 0.05
                     ) -> tuple[np.ndarray, tuple[np.ndarray, ...], dict[str, np.ndarray]]:  # fmt: skip
    """Landmarks with the left and right of each limb group kept consistent over frames.

    Args:
        landmarks: (F, 33, 2) pixels (NaN where missing).
        others: arrays (F, 33, ...) swapped along with them (confidence, world landmarks).
        swap_cost: the cost of swapping one frame's group, in trunk lengths of motion.

    Returns:
        ``(landmarks, others, swapped)``: the corrected copies and, per group, (F,) bool
        the frames that were swapped back.
    """
    lm = np.array(landmarks, dtype=np.float64)
    rest = [np.array(o) for o in others]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # frames without the person
        mid = np.nanmean(lm[:, [11, 12]], 1) - np.nanmean(lm[:, [23, 24]], 1)
        trunk = np.linalg.norm(mid, axis=1)
        trunk = np.where(np.isfinite(trunk) & (trunk > 0), trunk, np.nanmedian(trunk))
    swapped = {}
    for name, pairs in GROUPS.items():
        s = swap_states(lm, pairs, trunk, swap_cost)
        idx, swp = _swap_index(pairs)
        for a in (lm, *rest):
            a[np.ix_(s, idx)] = a[np.ix_(s, swp)]
        swapped[name] = s
    return lm, tuple(rest), swapped


def landmarks_with_consistent_sides(lm: Landmarks, swap_cost: float = 0.05
                                    ) -> tuple[Landmarks, int]:  # fmt: skip
    """A landmark file's arrays with :func:`consistent_sides` applied (the 2D and 3D
    landmarks, confidence, presence and z swap together); and how many (frame, group)
    swaps were undone."""
    fixed, (conf, pres, z, world), swapped = consistent_sides(
        lm.landmarks, lm.confidence, lm.presence, lm.z, lm.world, swap_cost=swap_cost
    )
    out = replace(lm, landmarks=fixed, confidence=conf, presence=pres, z=z, world=world)
    return out, int(sum(s.sum() for s in swapped.values()))
