"""Visibility of the links: points on the cylinder surfaces, depth and mask caches.

Render rarely, project often (docs/method.md, "Occlusion"): depth and link masks of the
current estimate are rendered once per level (and again only for frames whose pose has
moved by more than ``move_px`` pixels since), and every cost evaluation inside the
optimiser projects points sampled on the link surfaces and z-tests them against the
cached depth instead of rendering.

A surface sample is visible in a frame when it faces the camera, projects inside the
image, and is not behind another link: its depth is at most the cached depth of the
*other* links at its pixel plus ``DEPTH_TOL_M``. The link's own pixels in the cached
render are ignored for its own samples, so a link that moves is not hidden by its
previous self.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import mujoco
import numpy as np

from bodymodel.arrays import readonly
from bodymodel.body import Body
from bodymodel.camera.pinhole import Camera
from bodymodel.kinematics import link_poses
from bodymodel.skeleton import LINK_NAMES, LINKS

DEPTH_TOL_M = 0.03
"""Slack of the z-test (m): the depth render is per pixel, samples are not at its centres."""


@dataclass(frozen=True)
class SurfaceSamples:
    """Points on the surface of one link's geoms, in the link frame.

    Attributes:
        link: index into ``LINK_NAMES``.
        points: (N, 3) positions in the link frame (m).
        normals: (N, 3) outward unit normals in the link frame.
    """

    link: int
    points: np.ndarray = field(repr=False)
    normals: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", readonly(self.points))
        object.__setattr__(self, "normals", readonly(self.normals))

    def __len__(self) -> int:
        return len(self.points)


def _cylinder(r: float, half: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    n_a = max(int(np.ceil(2 * np.pi * r / step)), 8)
    n_z = max(int(np.ceil(2 * half / step)), 2)
    a = (np.arange(n_a) + 0.5) * 2 * np.pi / n_a
    z = -half + (np.arange(n_z) + 0.5) * 2 * half / n_z
    aa, zz = np.meshgrid(a, z)
    nrm = np.stack([np.cos(aa), np.sin(aa), np.zeros_like(aa)], -1).reshape(-1, 3)
    pts = nrm * r
    pts[:, 2] = zz.ravel()
    return pts, nrm


def _ellipsoid(size: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    area = 4 * np.pi * (np.prod(size) ** (2 / 3))
    n = max(int(area / step**2), 32)
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i  # Fibonacci sphere: even spread
    u = np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], -1)
    pts = u * size
    nrm = u / size
    return pts, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


def _box(half: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    pts, nrm = [], []
    for ax in range(3):
        others = [a for a in range(3) if a != ax]
        n0 = max(int(np.ceil(2 * half[others[0]] / step)), 2)
        n1 = max(int(np.ceil(2 * half[others[1]] / step)), 2)
        g0 = -half[others[0]] + (np.arange(n0) + 0.5) * 2 * half[others[0]] / n0
        g1 = -half[others[1]] + (np.arange(n1) + 0.5) * 2 * half[others[1]] / n1
        aa, bb = np.meshgrid(g0, g1)
        for sign in (-1.0, 1.0):
            p = np.zeros((aa.size, 3))
            p[:, others[0]], p[:, others[1]], p[:, ax] = aa.ravel(), bb.ravel(), sign * half[ax]
            nn = np.zeros_like(p)
            nn[:, ax] = sign
            pts.append(p)
            nrm.append(nn)
    return np.vstack(pts), np.vstack(nrm)


def surface_samples(
    body: Body, step_m: float = 0.02, max_per_link: int = 600
) -> list[SurfaceSamples]:
    """Samples on every link's geoms, about ``step_m`` apart (fewer on big links).

    Returns:
        One :class:`SurfaceSamples` per link, in ``LINK_NAMES`` order.
    """
    m = body.model
    out = []
    for li, name in enumerate(LINK_NAMES):
        bid = body.link_ids[name]
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == bid]
        step = step_m
        for _ in range(8):
            pts, nrm = [], []
            for g in geoms:
                t, size = m.geom_type[g], m.geom_size[g]
                if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
                    p, n = _cylinder(size[0], size[1], step)
                elif t == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
                    p, n = _ellipsoid(size, step)
                elif t == mujoco.mjtGeom.mjGEOM_BOX:
                    p, n = _box(size, step)
                else:
                    continue
                rot = np.empty(9)
                mujoco.mju_quat2Mat(rot, m.geom_quat[g])
                rot = rot.reshape(3, 3)
                pts.append(p @ rot.T + m.geom_pos[g])
                nrm.append(n @ rot.T)
            pts_a, nrm_a = np.vstack(pts), np.vstack(nrm)
            if len(pts_a) <= max_per_link:
                break
            step *= np.sqrt(len(pts_a) / max_per_link) * 1.02
        out.append(SurfaceSamples(li, pts_a, nrm_a))
    return out


def descendants(link: int) -> list[int]:
    """Indices of ``link`` and every link below it in the tree (``LINK_NAMES`` order)."""
    names = {LINK_NAMES[link]}
    for lk in LINKS:
        if lk.parent in names:
            names.add(lk.name)
    return [i for i, n in enumerate(LINK_NAMES) if n in names]


def world_samples(
    rot: np.ndarray, pos: np.ndarray, samples: SurfaceSamples
) -> tuple[np.ndarray, np.ndarray]:
    """World points and normals of a link's samples over frames.

    Args:
        rot: (F, 3, 3) link rotations (columns: link axes in the world).
        pos: (F, 3) link origins (m).
        samples: the link's samples.

    Returns:
        (F, N, 3) points (m) and (F, N, 3) unit normals.
    """
    pts = np.einsum("fij,nj->fni", rot, samples.points) + pos[:, None, :]
    nrm = np.einsum("fij,nj->fni", rot, samples.normals)
    return pts, nrm


def sample_pixels(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear values of images at pixel coordinates (centres at integers), clamped.

    Args:
        image: (F, H, W) float images.
        uv: (F, N, 2) pixel coordinates per frame.

    Returns:
        (F, N) values.
    """
    f_count, h, w = image.shape
    u = np.clip(uv[..., 0], 0.0, w - 1.000001)
    v = np.clip(uv[..., 1], 0.0, h - 1.000001)
    u0 = np.floor(u).astype(np.int64)
    v0 = np.floor(v).astype(np.int64)
    du, dv = u - u0, v - v0
    flat = image.reshape(f_count, -1)
    base = np.arange(f_count)[:, None] * (h * w) + v0 * w + u0
    flat = flat.reshape(-1)
    a = flat[base]
    b = flat[base + 1]
    c = flat[base + w]
    d = flat[base + w + 1]
    return (a * (1 - du) + b * du) * (1 - dv) + (c * (1 - du) + d * du) * dv


Occluders = np.ndarray | Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None
"""What may hide samples: an (F, H, W) depth image (m, inf: nothing), a function of
(frame, row, column) index arrays that gives that depth (:meth:`DepthCache.occluders`),
or None (nothing)."""


def visibility(
    camera: Camera,
    points: np.ndarray,
    normals: np.ndarray,
    other_depth: Occluders,
    tol_m: float = DEPTH_TOL_M,
    min_cos: float = 0.0,
) -> np.ndarray:
    """Which samples are visible.

    Args:
        camera: the camera.
        points: (F, N, 3) world points (m).
        normals: (F, N, 3) world normals.
        other_depth: what may hide the samples (:data:`Occluders`).
        tol_m: z-test slack (m).
        min_cos: least cosine between the normal and the direction to the camera;
            above 0 it drops grazing samples, whose pixels mix with what lies behind.

    Returns:
        (F, N) bool.
    """
    uv, z = camera.project(points)
    to_cam = camera.position - points
    facing = np.einsum("fni,fni->fn", normals, to_cam) > min_cos * np.linalg.norm(to_cam, axis=-1)
    inside = (
        (z > 0)
        & (uv[..., 0] >= 0)
        & (uv[..., 0] <= camera.width - 1)
        & (uv[..., 1] >= 0)
        & (uv[..., 1] <= camera.height - 1)
    )
    ui = np.clip(np.rint(np.nan_to_num(uv[..., 0])), 0, camera.width - 1).astype(np.int64)
    vi = np.clip(np.rint(np.nan_to_num(uv[..., 1])), 0, camera.height - 1).astype(np.int64)
    if other_depth is None:
        return facing & inside
    fi = np.broadcast_to(np.arange(len(points))[:, None], ui.shape)
    occluder = other_depth(fi, vi, ui) if callable(other_depth) else other_depth[fi, vi, ui]
    return facing & inside & (z <= occluder + tol_m)


def link_world_poses(body: Body, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, 11, 3, 3) rotations and (F, 11, 3) origins of every link (``LINK_NAMES`` order)."""
    pos, rot = link_poses(body, qpos)
    return rot, pos


def visible_fractions(
    body: Body,
    camera: Camera,
    qpos: np.ndarray,
    depth: np.ndarray,
    mask: np.ndarray,
    samples: list[SurfaceSamples] | None = None,
) -> np.ndarray:
    """Fraction of each link's camera-facing, in-image surface that is not hidden.

    Args:
        body: the body.
        camera: the camera.
        qpos: (F, 37) poses.
        depth: (F, H, W) depth renders of those poses (m).
        mask: (F, H, W) link masks of those renders.
        samples: surface samples (default :func:`surface_samples`).

    Returns:
        (F, 11) fractions in [0, 1]; 0 for a link that is out of the image or faces away.
    """
    samples = samples or surface_samples(body)
    rot, pos = link_world_poses(body, qpos)
    out = np.zeros((len(qpos), len(LINK_NAMES)))
    for li, s in enumerate(samples):
        pts, nrm = world_samples(rot[:, li], pos[:, li], s)
        other = np.where(mask == li, np.inf, depth)
        vis = visibility(camera, pts, nrm, other)
        all_visible = visibility(camera, pts, nrm, None)
        n = all_visible.sum(1)
        out[:, li] = np.where(n > 0, vis.sum(1) / np.maximum(n, 1), 0.0)
    return out


class DepthCache:
    """Depth and link masks of the current estimate, re-rendered only where poses moved.

    Args:
        renderer: a ``BodyRenderer`` (``fast=True`` is enough).
        body: the body.
        move_px: re-render a frame when a joint centre or segment end has moved more
            than this on the image since its last render (pixels).
        margin_px: grow the occluders by this much in :meth:`other_depth` (pixels).
    """

    def __init__(self, renderer, body: Body, move_px: float = 1.0, margin_px: int = 2) -> None:
        self.renderer = renderer
        self.margin_px = int(margin_px)
        self.body = body
        self.camera: Camera = renderer.camera
        self.move_px = move_px
        self.qpos: np.ndarray | None = None
        self.depth: np.ndarray | None = None
        self.mask: np.ndarray | None = None
        self.renders = 0

    def _keypoints(self, qpos: np.ndarray) -> np.ndarray:
        rot, pos = link_world_poses(self.body, qpos)
        g = self.body.geometry
        tips = np.array([0.0, 0.0, -0.3 * g.stature])  # a point down each limb
        ends = pos + np.einsum("flij,j->fli", rot, tips)
        uv, _ = self.camera.project(np.concatenate([pos, ends], axis=1))
        return np.nan_to_num(uv, nan=-1e4)

    def update(self, qpos: np.ndarray) -> np.ndarray:
        """Bring the cache to poses (F, 37); return the indices of the frames rendered."""
        qpos = np.asarray(qpos)
        if self.qpos is None or len(self.qpos) != len(qpos):
            todo = np.arange(len(qpos))
            h, w = self.camera.height, self.camera.width
            self.depth = np.empty((len(qpos), h, w), np.float32)
            self.mask = np.empty((len(qpos), h, w), np.int16)
            self.qpos = np.array(qpos)
        else:
            moved = np.abs(self._keypoints(qpos) - self._keypoints(self.qpos)).max(axis=(1, 2))
            todo = np.flatnonzero(moved > self.move_px)
        assert self.depth is not None and self.mask is not None
        for f in todo:
            self.depth[f], self.mask[f] = self.renderer.depth_and_mask(qpos[f])
            self.qpos[f] = qpos[f]
        self.renders += len(todo)
        return todo

    def occluders(self, link: int) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
        """:meth:`other_depth` at given pixels only: a function of (frame, row, column)
        index arrays (any one shape) that gives the depth there.

        The minimum over each pixel's window, gathered from the cache: where a link's
        samples fall is all a visibility test needs, and that is some hundred pixels of
        a frame's 77 thousand (at 320x240). Equal to :meth:`other_depth` at those pixels
        (indices beyond the edge are clamped, which the minimum does not notice).
        """
        assert self.depth is not None and self.mask is not None
        depth, mask, m = self.depth, self.mask, self.margin_px
        h, w = depth.shape[1:]

        def at(fi: np.ndarray, vi: np.ndarray, ui: np.ndarray) -> np.ndarray:
            out = np.full(np.shape(vi), np.inf, np.float32)
            for dv in range(-m, m + 1):
                v = np.clip(vi + dv, 0, h - 1)
                for du in range(-m, m + 1):
                    u = np.clip(ui + du, 0, w - 1)
                    d = np.where(mask[fi, v, u] == link, np.float32(np.inf), depth[fi, v, u])
                    np.minimum(out, d, out=out)
            return out

        return at

    def other_depth(self, link: int) -> np.ndarray:
        """(F, H, W) cached depth with the link's own pixels removed (what may hide it).

        The other links are grown by ``margin_px`` (a minimum filter on depth): the cache
        shows them where the estimate puts them, which is only near where they are.
        """
        assert self.depth is not None and self.mask is not None
        if self.margin_px <= 0:
            return np.where(self.mask == link, np.float32(np.inf), self.depth)
        k = np.ones((2 * self.margin_px + 1, 2 * self.margin_px + 1), np.uint8)
        far = np.float32(1e6)  # what the erosion may take as "nothing here"
        finite = np.where((self.mask == link) | ~np.isfinite(self.depth), far, self.depth)
        other = np.empty_like(finite)
        for f in range(len(finite)):  # into place: no stack of F new images
            cv2.erode(finite[f], k, dst=other[f])
        other[other >= far] = np.inf
        return other
