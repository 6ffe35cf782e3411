"""Surface samples, the z-test and visible fractions against MuJoCo renders."""

from __future__ import annotations

from types import SimpleNamespace

import mujoco
import numpy as np

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.kinematics import link_poses
from bodymodel.render import BodyRenderer
from bodymodel.rotations import hinge_matrices
from bodymodel.skeleton import LINK_NAMES
from estimation.refine.occlusion import (
    DepthCache,
    descendants,
    sample_pixels,
    surface_samples,
    visible_fractions,
    world_samples,
)


def test_samples_lie_on_the_cylinders() -> None:
    body = get_body()
    samples = surface_samples(body)
    m = body.model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "thigh_l")
    s = samples[LINK_NAMES.index("thigh_l")]
    r = np.hypot(s.points[:, 0], s.points[:, 1])
    assert np.allclose(r, m.geom_size[g, 0])
    assert np.allclose(np.linalg.norm(s.normals, axis=1), 1.0)
    assert s.points[:, 2].max() <= 0 and s.points[:, 2].min() >= -2 * m.geom_size[g, 1] - 1e-9


def test_hinge_rotation_order_matches_mujoco() -> None:
    body = get_body()
    q = body.standing_qpos()
    rng = np.random.default_rng(1)
    q[7:] = rng.uniform(-0.6, 0.6, 30)
    _, rot = link_poses(body, q)
    i = LINK_NAMES.index("shank_r")
    parent = LINK_NAMES.index("thigh_r")
    ours = rot[0, parent] @ hinge_matrices(q[None, 7 + 27 : 7 + 30])[0]
    assert np.allclose(ours, rot[0, i], atol=1e-12)


def test_bilinear_sampling() -> None:
    img = np.arange(12, dtype=np.float32).reshape(1, 3, 4)
    uv = np.array([[[1.5, 1.0], [0.0, 0.0], [3.0, 2.0], [9.0, -3.0]]])
    assert np.allclose(sample_pixels(img, uv), [[5.5, 0.0, 11.0, 3.0]], atol=1e-4)


def test_visible_fraction_drops_behind_another_link() -> None:
    body = get_body()
    # a side view of the right side: the left arm is behind the torso, the right one in front
    cam = Camera.orbit(-90, 5, 3.0, (0, 0, 1.0), 96, 72)
    q = body.standing_qpos()[None]
    with BodyRenderer(body, cam, fast=True) as r:
        depth, mask = r.depth_and_mask(q[0])
    vis = visible_fractions(body, cam, q, depth[None], mask[None])[0]
    assert vis[LINK_NAMES.index("upper_arm_r")] > 0.7
    assert vis[LINK_NAMES.index("upper_arm_l")] < 0.3
    # projected samples of a well visible link land on its own pixels
    samples = surface_samples(body)
    pos, rot = link_poses(body, q)
    i = LINK_NAMES.index("torso")
    pts, _ = world_samples(rot[:, i], pos[:, i], samples[i])
    uv, _ = cam.project(pts)
    u, v = np.rint(uv[0, :, 0]).astype(int), np.rint(uv[0, :, 1]).astype(int)
    facing = samples[i].normals[:, 1] < -0.5  # towards a camera on the -y side
    assert (mask[v[facing], u[facing]] == i).mean() > 0.8


def test_cache_renders_only_frames_that_moved() -> None:
    body = get_body()
    cam = Camera.orbit(30, 5, 3.0, (0, 0, 1.0), 64, 48)
    q = np.tile(body.standing_qpos(), (4, 1))
    with BodyRenderer(body, cam, fast=True) as r:
        cache = DepthCache(r, body)
        assert list(cache.update(q)) == [0, 1, 2, 3]
        q2 = q.copy()
        q2[2, 7 + 3 * 7 + 1] = -0.8  # hip_l flexion in frame 2
        q2[1, 7 + 3 * 7 + 1] = 1e-4  # far below a pixel
        assert list(cache.update(q2)) == [2]
    assert descendants(LINK_NAMES.index("thigh_l")) == [
        LINK_NAMES.index("thigh_l"),
        LINK_NAMES.index("shank_l"),
    ]


def test_occluders_at_pixels_equal_the_eroded_depth() -> None:
    # the window minimum gathered at given pixels is the full eroded image's value there,
    # the image's edges and the link's own pixels (inf) included
    rng = np.random.default_rng(0)
    cache = DepthCache(SimpleNamespace(camera=None), get_body(), margin_px=2)
    cache.depth = rng.uniform(1.0, 5.0, (6, 40, 50)).astype(np.float32)
    cache.depth[:, :10] = np.inf  # nothing drawn there
    cache.mask = rng.integers(-1, 11, (6, 40, 50)).astype(np.int16)
    fi = np.broadcast_to(np.arange(6)[:, None], (6, 400))
    vi, ui = rng.integers(0, 40, (6, 400)), rng.integers(0, 50, (6, 400))
    vi[:, :20], ui[:, 20:40] = 0, 49  # edge pixels
    for link in (0, 3, 7):
        full = cache.other_depth(link)[fi, vi, ui]
        assert np.isinf(full).any() and np.isfinite(full).any()
        assert np.array_equal(cache.occluders(link)(fi, vi, ui), full)
