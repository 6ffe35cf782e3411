"""The scene's shading fitted at the keyframes (estimation.refine.terms.shading) against the renderer's lights."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.poses import load_poses
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES
from bodymodel.video import VideoReader
from estimation.refine.occlusion import DepthCache, surface_samples
from estimation.refine.terms.shading import MIN_EXPLAINED, Shading, fit_shading, sh_basis
from estimation.synthetic.synth import framing_camera, synthesise, synthetic_walk, textured_model


def _fit(tmp: Path, noise_deg: float, lighting: str = "lit",
         crossing: bool = False) -> tuple[Shading | None, Camera]:  # fmt: skip
    """The fit on a walk on the spot, where the key light (a spotlight) points, as the
    benchmark's clips are; ``crossing``: a walk 1.6 m across the scene instead."""
    if crossing:
        motion = synthetic_walk(48)
        cam = Camera.orbit(35, 10, 3.0, (0.5, 0, 0.9), 240, 180)
    else:
        motion = synthetic_walk(48, speed_mps=0.0)
        cam = framing_camera(motion, 320, 240)
    synthesise(motion, tmp, every=6, noise_deg=noise_deg, camera=cam, seed=3, lighting=lighting)
    with VideoReader(tmp / "video.mp4") as v:
        frames = v.read()
    poses = load_poses(tmp / "keyframes.json")
    body = get_body()
    qpos = np.array(motion.qpos)
    qpos[poses.frames] = poses.qpos
    with BodyRenderer(body, cam, fast=True) as r:
        cache = DepthCache(r, body)
        cache.update(qpos)
        sh = fit_shading(body, cam, frames, poses.frames, poses.qpos, surface_samples(body),
                         [cache.occluders(i) for i in range(len(LINK_NAMES))], 0.35)  # fmt: skip
    return sh, cam


def _renderer_irradiance(cam: Camera, normals: np.ndarray) -> np.ndarray:
    """Diffuse irradiance of the synthetic scene's lights (ambient, headlight, key, fill)."""
    m = textured_model(get_body(), cam)
    s = np.full(len(normals), float(m.vis.headlight.ambient[0] + m.light_ambient[:, 0].sum()))
    s += m.vis.headlight.diffuse[0] * np.maximum(0.0, normals @ -cam.rotation[:, 2])
    for d, c in zip(m.light_dir, m.light_diffuse[:, 0], strict=True):
        s += c * np.maximum(0.0, normals @ -(d / np.linalg.norm(d)))
    return s


def _facing_normals(cam: Camera, n: int = 4000) -> np.ndarray:
    nrm = np.random.default_rng(0).normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return nrm[nrm @ -cam.rotation[:, 2] > 0.2]


def test_exact_keyframes_recover_the_renderers_lights(tmp_path: Path) -> None:
    sh, cam = _fit(tmp_path, 0.0)
    assert sh is not None and sh.usable and sh.explained > MIN_EXPLAINED, sh
    nrm = _facing_normals(cam)
    fitted, true = sh.irradiance(nrm), _renderer_irradiance(cam, nrm)
    assert np.corrcoef(fitted, true)[0, 1] > 0.85
    # mean 1 over the samples seen; the lights' own spread is of the same order
    assert 0.05 < sh.spread < 0.5
    ratio = fitted / true  # one scale apart where the fit is right
    assert float(np.std(ratio) / np.mean(ratio)) < 0.25


def test_noisy_keyframes_explain_too_little_to_be_used(tmp_path: Path) -> None:
    sh, _ = _fit(tmp_path, 3.0)
    assert sh is not None and not sh.usable and sh.explained < MIN_EXPLAINED, sh


def test_a_walk_across_a_spotlights_cone_is_not_fitted(tmp_path: Path) -> None:
    # the fit assumes distant lights; a spotlight's falloff across 1.6 m of a walk is
    # not one, and the fit explains too little of the brightness change to be used
    sh, _ = _fit(tmp_path, 0.0, crossing=True)
    assert sh is None or sh.explained < MIN_EXPLAINED, sh


def test_flat_light_leaves_nothing_to_explain(tmp_path: Path) -> None:
    sh, _ = _fit(tmp_path, 0.0, lighting="flat")
    # no normal changes a sample's brightness: nothing fitted is used, or it is flat
    assert sh is None or sh.explained < MIN_EXPLAINED or sh.spread < 0.05, sh


def test_albedo_divides_by_the_floored_irradiance() -> None:
    coef = np.array([1.0, 0.0, 0.0, 0.5])  # S = 1 + 0.5 z
    sh = Shading(coef, 0.2, 100, 0.3, 0.9)
    up, down, side = np.array([0, 0, 1.0]), np.array([0, 0, -1.0]), np.array([1.0, 0, 0])
    assert sh.irradiance(np.stack([up, down, side])) == pytest.approx([1.5, 0.5, 1.0])
    assert sh.albedo(np.array([0.75]), up[None]) == pytest.approx([0.5])
    steep = Shading(np.array([1.0, 0.0, 0.0, 2.0]), 0.2, 100, 0.3, 0.9)  # negative facing down
    assert steep.irradiance(down[None]) == pytest.approx([0.2])  # floored
    assert sh_basis(np.stack([up, side])).shape == (2, 4)
    # used only when it predicts and its spread is one a light can give
    assert sh.usable and not Shading(coef, 0.2, 100, 0.3, 0.4).usable
    assert not Shading(coef, 0.2, 100, 1.0, 0.9).usable
