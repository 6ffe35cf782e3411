"""The cover term: the person's pixels that a link should cover, and how far it is from them.

The silhouette term (:mod:`estimation.refine.terms.silhouette`) is one-sided: a link's samples
that fall off the person's silhouette pay, but a link that lies over the torso while
the true arm sticks out beside it pays nothing. The cover term is the other side of the
chamfer distance between the silhouette and the body's image:

- **Which pixels.** In each frame, the person's pixels (``fg``) within ``reach_px`` of
  the link in the current estimate's render that no other link covers there: the
  pixels whose cost the link's move can change.
- **The residual** of a pixel: its distance (pixels) to the body's image, the nearer of
  the link's projected surface samples (less ``gap_px``, how far apart they lie, so
  that a covered pixel costs nothing) and the other links' rendered pixels (they hold
  still), capped and divided by ``cap_px`` as the silhouette's. A link that leaves
  pixels it covered pays for them unless another link is near; no pixel is given to a
  link that a nearer one should cover (a straight forearm's pixels beside a folded one
  are not the upper arm's to cover).

At most ``per_frame`` pixels per frame are drawn; each stands for its share of the
frame's pixels (``weight``), so a frame counts by its area.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from bodymodel.camera.pinhole import Camera
from estimation.refine.terms.term import ImageTerm, LinkView, per_frame_block

COVER_SAMPLES = 160
"""Surface samples the cover term measures against (a subset of the link's)."""


@dataclass(frozen=True)
class CoverTargets:
    """The person's pixels whose cost a link's move can change.

    Attributes:
        pixels: (F, M, 2) float pixel centres (u, v); padding rows repeat a pixel.
        weight: (F, M) how many of the frame's pixels each stands for (0 for padding).
        covered: (F, M) bool, covered by the link in the render the targets came from.
        others_px: (F, M) distance (pixels) to the nearest pixel the other links cover
            in that render (they hold still while the link moves).
    """

    pixels: np.ndarray
    weight: np.ndarray
    covered: np.ndarray
    others_px: np.ndarray

    @property
    def total(self) -> float:
        """The number of pixels the targets stand for."""
        return float(self.weight.sum())


def cover_targets(fg: np.ndarray, mask: np.ndarray, links: list[int], reach_px: float,
                  per_frame: int, rng: np.random.Generator, cap_px: float = 5.0
                  ) -> CoverTargets:  # fmt: skip
    """The person's pixels near ``links`` that no other link covers, frame by frame.

    Args:
        fg: (F, H, W) bool, the person's silhouette.
        mask: (F, H, W) int link index of the estimate's render (-1 background).
        links: the links being fitted.
        reach_px: how far from the rendered links a pixel may be and still count
            (pixels): the most the link is expected to move in one solve.
        per_frame: the most pixels drawn in one frame.
        rng: for the draw.
        cap_px: where the residuals saturate (pixels): the other links' distances are
            exact up to it.
    """
    n_f = len(fg)
    pixels = np.zeros((n_f, per_frame, 2))
    weight = np.zeros((n_f, per_frame))
    covered = np.zeros((n_f, per_frame), bool)
    others_px = np.zeros((n_f, per_frame))
    sub = np.asarray(links)
    h, w = fg.shape[1:]
    # the work is done on a crop around the link: the residuals saturate at the cap, so
    # other links further than that from the crop's inner part change nothing
    margin = int(np.ceil(reach_px + cap_px)) + 2
    for f in range(n_f):
        vs, us = np.nonzero(np.isin(mask[f], sub))
        if not len(vs):
            continue
        v0, v1 = max(vs.min() - margin, 0), min(vs.max() + margin + 1, h)
        u0, u1 = max(us.min() - margin, 0), min(us.max() + margin + 1, w)
        crop_mask = mask[f, v0:v1, u0:u1]
        mine = np.isin(crop_mask, sub)
        others = (crop_mask >= 0) & ~mine
        near = _distance_to(mine) <= reach_px
        cand = np.flatnonzero(fg[f, v0:v1, u0:u1] & near & ~others)
        if not len(cand):
            continue
        take = cand if len(cand) <= per_frame else rng.choice(cand, per_frame, replace=False)
        m = len(take)
        v, u = np.divmod(take, u1 - u0)
        pixels[f, :m] = np.stack([u + u0, v + v0], -1)
        pixels[f, m:] = pixels[f, 0]
        weight[f, :m] = len(cand) / m
        covered[f, :m] = mine.ravel()[take]
        if others.any():
            others_px[f, :m] = _distance_to(others).ravel()[take]
        else:
            others_px[f, :m] = np.inf
    return CoverTargets(pixels, weight, covered, others_px)


def _distance_to(region: np.ndarray) -> np.ndarray:
    """(H, W) exact distance (pixels) of every pixel to the nearest pixel of ``region``."""
    return cv2.distanceTransform((~region).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def nearest_sample_px(uv: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """(F, M) distance (pixels) from each target pixel to the nearest of (F, N, 2) samples.

    As ``|p|^2 + |q|^2 - 2 p.q`` with a batched product: 2.5 times faster than the
    differences (F 115, M 48, N 160), and within 1e-10 pixels of them.
    """
    d2 = ((pixels * pixels).sum(-1)[:, :, None] + (uv * uv).sum(-1)[:, None, :]
          - 2.0 * np.matmul(pixels, uv.transpose(0, 2, 1)))  # fmt: skip
    return np.sqrt(np.maximum(d2.min(axis=2), 0.0))


def cover_residuals(uv: np.ndarray, targets: CoverTargets, gap_px: float, cap_px: float
                    ) -> np.ndarray:  # fmt: skip
    """(F, M) residuals in [0, 1]: each pixel's distance to the body's image (the link's
    samples less the gap, or the other links' pixels, whichever is nearer), over the cap."""
    d = np.maximum(nearest_sample_px(uv, targets.pixels) - gap_px, 0.0)
    return np.minimum(np.minimum(d, targets.others_px) / cap_px, 1.0)


def sample_gap_px(uv: np.ndarray, targets: CoverTargets) -> float:
    """How far the covered target pixels lie from the samples (90th percentile, pixels).

    Projected samples are points some pixels apart; a pixel the link covers is this far
    from the nearest, so the term starts counting beyond it.
    """
    sel = targets.covered & (targets.weight > 0)
    if not sel.any():
        return 1.0
    return float(np.percentile(nearest_sample_px(uv, targets.pixels)[sel], 90))


class CoverTerm(ImageTerm):
    """The cover term of one link's solve: one row per (frame, target pixel).

    Args:
        targets: the person's pixels the link's move can change (:func:`cover_targets`).
        columns: (n,) the surface samples measured against (indices into the link's).
        gap_px: how far covered pixels lie from the samples (:func:`sample_gap_px`).
        weight: the term's weight (``EstimateSettings.cover``), in the silhouette's units.
        cap_px: where a pixel's residual saturates (pixels).
    """

    name = "cover"

    def __init__(self, targets: CoverTargets, columns: np.ndarray, gap_px: float, weight: float,
                 cap_px: float) -> None:  # fmt: skip
        self.targets, self.columns, self.gap_px, self.cap_px = targets, columns, gap_px, cap_px
        coef = np.sqrt(weight * targets.weight / targets.total)
        self.blocks = [per_frame_block("cover", coef)]

    def measure(self, view: LinkView) -> dict[str, np.ndarray]:
        return {"cover": cover_residuals(view.uv[:, self.columns], self.targets, self.gap_px,
                                         self.cap_px)}  # fmt: skip


def cover_term(fg: np.ndarray, mask: np.ndarray, links: list[int], camera: Camera,
               points: np.ndarray, weight: float, per_frame: int, rng: np.random.Generator,
               cap_px: float) -> CoverTerm | None:  # fmt: skip
    """The cover term of the samples at (F, N, 3) world ``points`` of ``links``, or None
    when no pixel needs covering.

    Args:
        fg: (F, H, W) bool, the person's silhouette.
        mask: (F, H, W) link index of the current estimate's render.
        links: the links the samples lie on.
        camera: the camera.
        points: (F, N, 3) the samples in the world at the start of the solve (m).
        weight: ``EstimateSettings.cover``.
        per_frame: the most target pixels drawn per frame.
        rng: for the draws (target pixels, then sample subset).
        cap_px: where residuals saturate (pixels); pixels count within three caps.
    """
    targets = cover_targets(fg, mask, links, 3 * cap_px, per_frame, rng, cap_px)
    if targets.total <= 0:
        return None
    n_s = points.shape[1]
    columns = (np.sort(rng.choice(n_s, COVER_SAMPLES, replace=False))
               if n_s > COVER_SAMPLES else np.arange(n_s))  # fmt: skip
    uv, _ = camera.project(points[:, columns])
    gap = sample_gap_px(np.nan_to_num(uv, nan=-1e3), targets)
    return CoverTerm(targets, columns, gap, weight, cap_px)
