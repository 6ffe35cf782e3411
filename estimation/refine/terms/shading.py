"""The scene's shading of the body, fitted at the keyframes, so that luminance compares albedo.

The luminance term compares a surface sample's brightness in each frame with its
brightness at the keyframes (brightness constancy, docs/method.md, "The luminance term"). A link that turns
under a light breaks that: its brightness changes although it is the same surface. On
the run's swinging upper arms that change is as large as a 40-degree error of the arm's
flexion makes (``python -m benchmarks.research.objective_profile``), so the luminance
there says little about the pose.

For a matte surface under distant light, a sample's brightness is its albedo times the
irradiance ``S(n)`` of its world normal ``n``, a smooth function that low-order
spherical harmonics represent well (Ramamoorthi and Hanrahan, "An efficient
representation for irradiance environment maps", 2001). Here the first order: four
coefficients ``c``, ``S(n) = c . (1, n)`` (the second order's nine overfit the few
informative rows of motions where little moves). A sample seen at two keyframes with
normals ``n1``, ``n2``
and brightness ``I1``, ``I2`` gives ``I1 S(n2) - I2 S(n1) = 0``, linear and homogeneous
in ``c``.

- The rows are summed over patches of each link's surface (8 sectors round its axis and
  its two ends), for every pair of keyframes, over the samples seen in both: a keyframe
  pose a few degrees off moves a sample over the link's texture, an error far larger
  than the shading's per sample but one that averages out over a patch.
- ``c`` is their least squares solution under the constraint that ``S`` averages 1 over
  the samples seen (without it, the least solution is an ``S`` near 0 wherever the
  samples' normals lie), in two rounds, the second without the rows beyond three robust
  standard deviations (an occluding edge gives them).
- Whether to use it: a fit on half of the links (those of even index, then odd: each
  half has trunk, arm and leg links) must explain at least :data:`MIN_EXPLAINED` of the
  other half's brightness change (in-sample, a few moving links' rows are explained
  whatever the light), and the irradiance must vary no more than :data:`MAX_SPREAD`.

The luminance term then compares ``I / S(n)`` (:meth:`Shading.albedo`), the sample's
albedo up to one scale. The fit needs keyframe poses that put each sample where the
image shows it: with 3 degrees of keyframe noise (the root's rotation moves a hand by
several pixels) it explains little, and brightness is compared as without this module.
What it cannot model it leaves as it was: specular highlights, cast shadows, lights that
move or fall off across the scene (a spotlight's cone). ``S`` is floored at ``_FLOOR``
of its mean, so that a normal the keyframes never showed cannot blow an albedo up.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from bodymodel.body import Body
from bodymodel.camera.pinhole import Camera
from estimation.refine.occlusion import (
    Occluders,
    SurfaceSamples,
    link_world_poses,
    sample_pixels,
    visibility,
)

_FLOOR = 0.2
"""The least irradiance, as a share of the mean over the samples the keyframes saw."""
MIN_EXPLAINED = 0.5
"""The least share of the brightness change on half of the links that a fit on the other
half must explain for the fit to be used (a priori: more than half). With exact
keyframes the renderer's lights are explained well above it; a motion where only a few
links move (a punch) is not, nor is light that changes with position across the scene;
with noisy keyframes the fits explain little (the figures: docs/benchmarks.md)."""
MAX_SPREAD = 0.5
"""The largest standard deviation of the fitted irradiance (mean 1) over the samples seen
for the fit to be used: the renderer's lights give about 0.1-0.25; a fit much beyond
that models something no light does."""
_MIN_ROWS = 50
"""Fewer patch pairs than this: no fit (the luminance stays as it is)."""
_PATCHES = 10
"""Patches per link: 8 sectors round its long (z) axis and its two ends."""
_MIN_PATCH = 5
"""The fewest samples seen at both keyframes for a patch to count."""


def _solve(m: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least ``||M c||^2`` with ``g . c = 1`` (``c`` is ``(M'M)^-1 g``, scaled), in two
    rounds, the second without the rows beyond three robust standard deviations; the
    coefficients and the rows kept."""
    keep = np.ones(len(m), bool)
    for _ in range(2):
        mtm = m[keep].T @ m[keep]
        coef = np.linalg.solve(mtm + 1e-9 * np.trace(mtm) * np.eye(len(g)), g)
        coef /= g @ coef
        r = np.abs(m @ coef)
        keep = r <= 3.0 * 1.4826 * np.median(r[keep]) + 1e-12
    return coef, keep


def _patch(normals: np.ndarray) -> np.ndarray:
    """(N,) the patch (0 .. _PATCHES - 1) of (N, 3) link-frame normals."""
    sector = np.floor((np.arctan2(normals[:, 1], normals[:, 0]) + np.pi) / (np.pi / 4)).astype(int)
    out = np.minimum(sector, 7)
    out[normals[:, 2] > 0.7] = 8
    out[normals[:, 2] < -0.7] = 9
    return out


def sh_basis(normals: np.ndarray) -> np.ndarray:
    """(..., 4) real spherical harmonics up to order 1 (unnormalised: 1, x, y, z) of
    (..., 3) unit normals."""
    return np.concatenate([np.ones_like(normals[..., :1]), normals], axis=-1)


@dataclass(frozen=True)
class Shading:
    """The irradiance of the scene as a function of the world normal.

    Attributes:
        coef: (4,) coefficients of :func:`sh_basis`, scaled so that the irradiance
            averages 1 over the samples the keyframes saw.
        floor: the least irradiance returned (dimensionless).
        rows: the patch rows (a patch seen at a pair of keyframes) the fit kept.
        spread: the irradiance's standard deviation over those samples (0: no shading).
        explained: the share of the rows' residual under no shading (``S = 1``) that
            the fit explains, cross-validated between two halves of the links (1: all
            of it; below 0: worse than no shading).
    """

    coef: np.ndarray
    floor: float
    rows: int
    spread: float
    explained: float

    @property
    def usable(self) -> bool:
        """Whether the fit is used: it predicts enough of the brightness change
        (:data:`MIN_EXPLAINED`) with a plausible spread (:data:`MAX_SPREAD`)."""
        return self.explained >= MIN_EXPLAINED and self.spread <= MAX_SPREAD

    def to_json(self) -> dict:
        """JSON-ready: whether it is used, what it explains, its spread and coefficients."""
        return {"used": self.usable, "explained": self.explained, "spread": self.spread,
                "rows": self.rows, "coef": [float(c) for c in self.coef]}  # fmt: skip

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        """(...,) the irradiance (mean 1) at (..., 3) world unit normals, floored."""
        return np.maximum(sh_basis(normals) @ self.coef, self.floor)

    def albedo(self, values: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(...,) brightness ``values`` divided by the irradiance of their (..., 3) normals."""
        return values / self.irradiance(normals)


def fit_shading(body: Body, camera: Camera, images: np.ndarray, keys: np.ndarray,
                key_qpos: np.ndarray, samples: list[SurfaceSamples], occluders: list[Occluders],
                min_cos: float = 0.35) -> Shading | None:  # fmt: skip
    """The scene's shading from the keyframes' images at the keyframes' poses.

    Args:
        body: the body.
        camera: the camera.
        images: (F, H, W) the video's (blurred) luminance.
        keys: (K,) keyframe numbers.
        key_qpos: (K, 37) their poses.
        samples: the links' surface samples (:func:`~estimation.refine.occlusion.surface_samples`).
        occluders: per link, what hides its samples in every frame
            (:meth:`~estimation.refine.occlusion.DepthCache.occluders`, rendered at the
            keyframes' poses at least at the keyframes).
        min_cos: drop samples seen at a grazing angle (as the luminance term does).

    Returns:
        The fitted :class:`Shading` (whether to use it: :attr:`Shading.usable`), or None
        with fewer than two keyframes or fewer than ``_MIN_ROWS`` patch pairs.
    """
    keys = np.asarray(keys)
    if len(keys) < 2:
        return None
    rot, pos = link_world_poses(body, np.asarray(key_qpos))  # (K, 11, 3, 3), (K, 11, 3)
    key_images = images[keys]

    vals, nrms, seen, group = [], [], [], []
    for smp, occ in zip(samples, occluders, strict=True):
        r, p = rot[:, smp.link], pos[:, smp.link]
        wp = np.einsum("kij,nj->kni", r, smp.points) + p[:, None]
        wn = np.einsum("kij,nj->kni", r, smp.normals)

        def at_keys(fi: np.ndarray, vi: np.ndarray, ui: np.ndarray, occ=occ) -> np.ndarray:
            return occ(keys[fi], vi, ui) if callable(occ) else occ[keys[fi], vi, ui]

        vis = visibility(camera, wp, wn, at_keys if occ is not None else None, min_cos=min_cos)
        uv = np.nan_to_num(camera.project(wp)[0], nan=-1e3)
        vals.append(sample_pixels(key_images, uv))
        nrms.append(wn)
        seen.append(vis)
        group.append(smp.link * _PATCHES + _patch(smp.normals))
    val, nrm, vis = (np.concatenate(a, axis=1) for a in (vals, nrms, seen))  # (K, N[, 3])
    patch = np.concatenate(group)
    basis = sh_basis(nrm)  # (K, N, 4)
    blocks, owners = [], []
    n_groups = len(samples) * _PATCHES
    for a, b in combinations(range(len(keys)), 2):
        both = vis[a] & vis[b]
        if not both.any():
            continue
        rows = val[a, both, None] * basis[b, both] - val[b, both, None] * basis[a, both]
        # summed over each patch: a keyframe pose a few degrees off moves a sample over
        # the texture, and that error, unlike the shading, averages out over a patch
        summed = np.zeros((n_groups, rows.shape[1]))
        np.add.at(summed, patch[both], rows)
        count = np.bincount(patch[both], minlength=n_groups)
        full = count >= _MIN_PATCH
        blocks.append(summed[full] / count[full, None])
        owners.append(np.flatnonzero(full) // _PATCHES)
    if not blocks or sum(len(x) for x in blocks) < _MIN_ROWS:
        return None
    m, link = np.concatenate(blocks), np.concatenate(owners)
    g = basis[vis].mean(axis=0)  # the irradiance's mean over the samples seen: g . c
    coef, keep = _solve(m, g)
    # cross-validated: each half of the links (even and odd indices: each half has
    # trunk, arm and leg links) scored with the fit of the other half, against no
    # shading at all (S = 1); in-sample, a fit explains a few links' rows whatever
    # the light (a punch: only the arms move)
    const = np.eye(len(g))[0] / g[0]
    half = link % 2 == 0
    if half.sum() < _MIN_ROWS // 2 or (~half).sum() < _MIN_ROWS // 2:
        return None
    res, base = 0.0, 0.0
    for test in (half, ~half):
        c_other, _ = _solve(m[~test], g)
        k = keep & test
        res += float(np.sum((m[k] @ c_other) ** 2))
        base += float(np.sum((m[k] @ const) ** 2))
    explained = 1.0 - res / max(base, 1e-30)
    return Shading(coef, _FLOOR, int(keep.sum()), float(np.std(basis[vis] @ coef)), explained)
