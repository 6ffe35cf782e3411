"""The silhouette term: the link's samples that fall off the person's silhouette pay.

A sample facing the camera whose pixel lies outside the person's silhouette
(:class:`~estimation.refine.video_terms.VideoTerms`: the pose model's person masks, or
what differs from the median frame) pays its distance to the silhouette in pixels, out
of the image too, capped at ``SIL_CAP_PX`` and divided by it, so a link that is entirely
off costs ``silhouette`` (in the units where the luminance term starts at ``beta``).
The term is one-sided; :mod:`estimation.refine.terms.cover` is its other side.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from estimation.refine.terms.term import Block, ImageTerm, LinkView, per_frame_block

SIL_CAP_PX = 5.0
"""Where a sample's distance to the silhouette saturates (pixels)."""


class SilhouetteTerm(ImageTerm):
    """Samples off the silhouette, one row per (frame, sample).

    Args:
        distance: the distance (pixels) of (F, N, 2) pixels to the silhouette
            (:meth:`~estimation.refine.video_terms.VideoTerms.silhouette_distance`).
        facing: (F, N) bool, the samples facing the camera at the start of the solve.
        owner: (N,) the link each sample lies on.
        weight: the term's weight (``EstimateSettings.silhouette``).
        cap_px: where the distance saturates (pixels).
    """

    name = "silhouette"

    def __init__(self, distance: Callable[[np.ndarray], np.ndarray], facing: np.ndarray,
                 owner: np.ndarray, weight: float, cap_px: float = SIL_CAP_PX) -> None:  # fmt: skip
        self.distance, self.owner, self.cap_px = distance, owner, cap_px
        self.blocks = [per_frame_block("sil", facing.astype(float))]
        self.scale = float(np.sqrt(weight / max(int(facing.sum()), 1)))

    def row_links(self, block: Block) -> np.ndarray:
        return self.owner[block.columns]

    def measure(self, view: LinkView) -> dict[str, np.ndarray]:
        return {"sil": np.minimum(self.distance(view.uv) / self.cap_px, 1.0)}
