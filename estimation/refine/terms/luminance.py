"""The luminance term (eq. 14): how much the link's visible surface changes in brightness.

Surface samples of the link (:mod:`estimation.refine.occlusion`) are projected with the
camera and read from the blurred frames (bilinear). Two forms:

- ``pixel`` (the default, brightness constancy): each visible sample carries its
  brightness from a reference frame to frame f with the link; a row is the difference.
  The reference is the two keyframes that bracket f, weighted by nearness
  (``keyframe``: a template lifted at the keyframes' poses, which the spline holds
  exactly), frame f-1 (``previous``: the literal per-pixel reading of eq. 14) or both.
- ``region`` (the patent's): ``m_f``, the mean brightness of the link's visible samples
  in frame f, and a row ``m_f - m_{f-1}``.

Every row of a sample in frame f is weighted by the link's visible fraction in f, so the
frames where the link is mostly hidden count less than those where it is seen. (The term
as a whole is scaled to ``beta`` at the start of the solve, so a link hidden in every
frame still has ``beta`` against the torques: the weighting moves weight between its
frames, not to the torques.) The rows pass
through a pseudo-Huber loss (``luminance_robust`` robust deviations of the start's rows;
0: plain squares) so that a sample that lands on another surface pulls like a distance,
not its square. The term is scaled so that it is ``beta`` at the start of the solve.
With a usable shading fit (:mod:`estimation.refine.terms.shading`) the samples' albedo
is compared instead of their brightness.
"""

from __future__ import annotations

import numpy as np

from estimation.refine.occlusion import sample_pixels
from estimation.refine.terms.shading import Shading
from estimation.refine.terms.term import Block, ImageTerm, LinkView


def region_means(values: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """(F,) mean luminance of the visible samples per frame (0 where none is visible).

    Args:
        values: (F, N) luminance at each sample's pixel.
        visible: (F, N) bool.
    """
    n = visible.sum(1)
    return np.where(n > 0, (values * visible).sum(1) / np.maximum(n, 1), 0.0)


def region_residuals(values: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """(F-1,) eq. 14's ``m_f - m_{f-1}`` with m the region mean (see :func:`region_means`)."""
    return np.diff(region_means(values, visible))


def d_k_region(values: np.ndarray, visible: np.ndarray) -> float:
    """Eq. 14, the patent's region form: sum over f of (m_f - m_{f-1})^2."""
    return float((region_residuals(values, visible) ** 2).sum())


def d_k_pixel(
    values: np.ndarray, visible: np.ndarray, ref_values: np.ndarray, ref_visible: np.ndarray
) -> float:
    """Eq. 14, per pixel: the squared intensity change of surface points seen in both frames.

    Args:
        values: (F, N) luminance at each sample's pixel in frame f.
        visible: (F, N) bool, visible in frame f.
        ref_values: (F, N) luminance of the same samples in their reference frame.
        ref_visible: (F, N) bool, visible in the reference frame.
    """
    both = visible & ref_visible
    return float((((values - ref_values) * both) ** 2).sum())


def reference_frames(
    n_frames: int, key_frames: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two keyframes that bracket each frame and their weights.

    Returns:
        ``(before, after, w_after)``: (F,) int keyframe numbers and (F,) weight of the
        later one (the earlier weighs ``1 - w_after``).
    """
    keys = np.asarray(key_frames)
    f = np.arange(n_frames)
    i = np.clip(np.searchsorted(keys, f, side="right") - 1, 0, len(keys) - 2)
    a, b = keys[i], keys[i + 1]
    w = np.clip((f - a) / np.maximum(b - a, 1), 0.0, 1.0)
    return a, b, w


def robust_residuals(r: np.ndarray, c: float) -> np.ndarray:
    """Residuals whose squares are the pseudo-Huber loss of ``r`` at scale ``c``.

    ``rho(r)^2 = 2 c^2 (sqrt(1 + (r/c)^2) - 1)``: ``r^2`` for ``|r| << c``, growing as
    ``2 c |r|`` beyond, so a luminance sample that lands on another surface (a template
    lifted at a noisy keyframe pose, an occluder the cache misses) pulls like a
    distance, not like its square.
    """
    u = r / c
    return np.sign(r) * c * np.sqrt(2.0 * (np.sqrt(1.0 + u * u) - 1.0))


def robust_slope(r: np.ndarray, c: float) -> np.ndarray:
    """d rho / d r of :func:`robust_residuals` (1 at 0)."""
    u = r / c
    s = np.sqrt(1.0 + u * u)
    rho = np.sqrt(2.0 * (s - 1.0))  # rho / c, >= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.abs(u) / (rho * s)
    return np.where(rho > 1e-6, out, 1.0)


class LuminanceTerm(ImageTerm):
    """Eq. 14 over one link's samples (see the module docstring).

    Args:
        images: (F, H, W) the blurred frames.
        form: ``pixel`` or ``region``.
        reference: for ``pixel``: ``keyframe``, ``previous`` or ``both``.
        key_frames: (K,) the keyframes (local frame numbers).
        visible: (F, N) bool, the samples seen at the start of the solve (fixed during it).
        weight: (F, N) the visible fraction of each sample's link per frame.
        owner: (N,) the link each sample lies on.
        links: the links the samples lie on, in order (for the region form).
        shading: the scene's shading when albedo is compared, else None.
    """

    name = "luminance"

    def __init__(self, images: np.ndarray, form: str, reference: str, key_frames: np.ndarray,
                 visible: np.ndarray, weight: np.ndarray, owner: np.ndarray, links: list[int],
                 shading: Shading | None) -> None:  # fmt: skip
        self.images, self.form, self.shading = images, form, shading
        self.needs_normals = shading is not None
        self.visible, self.owner, self.links = visible, owner, links
        n_f, n_s = visible.shape
        self.ref_a, self.ref_b, self.w_b = reference_frames(n_f, key_frames)
        f_all = np.repeat(np.arange(n_f), n_s)
        n_all = np.tile(np.arange(n_s), n_f)
        blocks: list[Block] = []
        if form == "region":
            frac = np.stack([weight[:, owner == d][:, 0] for d in links], axis=1)
            fr = np.repeat(np.arange(1, n_f), len(links))
            col = np.tile(np.arange(len(links)), n_f - 1)
            blocks.append(Block("region", frac[fr, col], ((1.0, fr, col), (-1.0, fr - 1, col))))
        else:
            if reference in ("keyframe", "both"):
                for ref, wr in ((self.ref_a, 1.0 - self.w_b), (self.ref_b, self.w_b)):
                    coef = (np.sqrt(wr)[:, None] * weight * (visible & visible[ref])).ravel()
                    blocks.append(Block("vals", coef, ((1.0, f_all, n_all),
                                                       (-1.0, ref[f_all], n_all))))  # fmt: skip
            if reference in ("previous", "both"):
                keep = f_all >= 1
                coef = (weight * (visible & np.roll(visible, 1, axis=0))).ravel()[keep]
                blocks.append(Block("vals", coef, ((1.0, f_all[keep], n_all[keep]),
                                                   (-1.0, f_all[keep] - 1, n_all[keep]))))  # fmt: skip
        self.blocks = blocks
        self.robust_c = 0.0
        self.scale = 1.0

    def calibrate(self, q0: dict[str, np.ndarray], robust: float, beta: float) -> None:
        """Set the robust loss' scale from the start's rows (``robust`` robust standard
        deviations; 0: plain squares) and the scale that makes the term ``beta`` there."""
        if robust > 0:
            raw = np.concatenate([b.raw(q0) for b in self.blocks])
            raw = np.abs(raw[raw != 0])
            if len(raw):
                self.robust_c = float(robust * 1.4826 * np.median(raw))
        lum0 = self.residuals(q0)
        self.scale = float(np.sqrt(beta / max(float(lum0 @ lum0), 1e-12)))

    def measure(self, view: LinkView) -> dict[str, np.ndarray]:
        vals = sample_pixels(self.images, view.uv)
        if self.shading is not None and view.normals is not None:  # brightness over shading
            vals = self.shading.albedo(vals, view.normals)
        out = {"vals": vals}
        if self.form == "region":
            out["region"] = np.stack(
                [region_means(vals[:, self.owner == d], self.visible[:, self.owner == d])
                 for d in self.links], axis=1)  # fmt: skip
        return out

    def row_links(self, block: Block) -> np.ndarray:
        if block.quantity == "region":
            return np.asarray(self.links)[block.columns]
        return self.owner[block.columns]

    def block_residuals(self, block: Block, q: dict[str, np.ndarray]) -> np.ndarray:
        r = block.raw(q)
        return robust_residuals(r, self.robust_c) if self.robust_c > 0 else r

    def block_slope(self, block: Block, q: dict[str, np.ndarray]) -> np.ndarray | None:
        return robust_slope(block.raw(q), self.robust_c) if self.robust_c > 0 else None
