"""What every link solve shares: the video's frames and what is derived from them once.

:class:`VideoTerms` holds

- ``images``: (F, H, W) float32 luminance, blurred by a Gaussian of ``blur_px`` pixels
  (sigma) for smoother costs;
- ``dist``: (F, H, W) float32 distance (pixels) to the person's silhouette, 0 inside
  it: the person masks when given (a pose model's, ``hitogata landmarks``), otherwise
  what differs from the median frame of a fixed camera (which fails when the person
  hardly moves, the camera moves or other people pass);
- ``fg``: (F, H, W) bool, that silhouette itself (for the cover term: the person's
  pixels the estimate should cover);
- ``landmarks``: the 2D landmark targets (:mod:`estimation.refine.terms.landmark`) or None;
- ``samples``: the surface samples of each link (:func:`estimation.refine.occlusion.surface_samples`);
- ``cache``: the depth and masks of the current estimate
  (:class:`~estimation.refine.occlusion.DepthCache`, re-rendered only where a pose moved by
  more than ``move_px`` pixels);
- ``shading``: the scene's shading (:mod:`estimation.refine.terms.shading`) when the run fitted it,
  else None.
"""

from __future__ import annotations

import cv2
import numpy as np

from bodymodel.body import Body
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES
from estimation.refine.occlusion import DepthCache, sample_pixels, surface_samples
from estimation.refine.settings import EstimateSettings
from estimation.refine.terms.landmark import LandmarkTargets
from estimation.refine.terms.shading import Shading, fit_shading


class VideoTerms:
    """What every link solve shares: frames, silhouette distances, samples, the cache."""

    def __init__(self, body: Body, camera: Camera, frames: np.ndarray, settings: EstimateSettings,
                 renderer: BodyRenderer, landmarks: LandmarkTargets | None = None,
                 person_masks: np.ndarray | None = None) -> None:  # fmt: skip
        self.body = body
        self.camera = camera
        f, h, w = frames.shape
        if (w, h) != camera.size:
            raise InputError(
                f"the camera is {camera.width}x{camera.height} but the video is {w}x{h}"
            )
        raw = np.asarray(frames, dtype=np.float32)
        sigma = settings.blur_px
        self.images = (np.stack([cv2.GaussianBlur(im, (0, 0), sigma) for im in raw])
                       if sigma > 0 else raw)  # fmt: skip
        if landmarks is not None and landmarks.pixels.shape[0] != f:
            raise InputError(f"the landmarks cover {landmarks.pixels.shape[0]} frames, the video {f}")
        self.landmarks = landmarks
        if person_masks is not None:
            if person_masks.shape != (f, h, w):
                raise InputError(f"the person masks are {person_masks.shape}, the video {(f, h, w)}")
            fg_all = np.asarray(person_masks, dtype=np.uint8)
        else:
            # the person's silhouette: what differs from the median frame (a fixed camera)
            step = max(1, f // 60)
            background = np.median(raw[::step], axis=0)
            diff = np.abs(
                cv2.GaussianBlur(raw.reshape(f * h, w), (0, 0), 1.0).reshape(f, h, w) - background
            )
            kernel = np.ones((3, 3), np.uint8)
            fg_all = np.stack([cv2.morphologyEx((d > 0.04).astype(np.uint8), cv2.MORPH_OPEN, kernel)
                               for d in diff])  # fmt: skip
        self.fg = fg_all.astype(bool)
        self.dist = np.empty((f, h, w), np.float32)
        for i in range(f):
            fg = fg_all[i]
            if fg.any():
                self.dist[i] = cv2.distanceTransform(1 - fg, cv2.DIST_L2, 3)
            else:
                self.dist[i] = 0.0  # no silhouette found: the term says nothing
        self.samples = surface_samples(body)
        self.cache = DepthCache(renderer, body, settings.move_px)
        # the scene's shading, fitted at the keyframes by each run (settings.shading)
        self.shading: Shading | None = None
        self.rng_seed = settings.seed

    def fit_shading(self, keys: np.ndarray, key_qpos: np.ndarray,
                    settings: EstimateSettings) -> Shading | None:  # fmt: skip
        """Fit the scene's shading at keyframes ``keys`` (K,) in poses ``key_qpos`` (K, 37)
        (:func:`~estimation.refine.terms.shading.fit_shading`; the cache must hold those poses at those
        frames), and compare albedo from now on if the fit is usable. Returns the fit,
        used or not (None: too few samples to fit)."""
        fit = fit_shading(self.body, self.camera, self.images, keys, key_qpos,
                          self.samples, [self.cache.occluders(i) for i in range(len(LINK_NAMES))],
                          settings.min_cos)  # fmt: skip
        self.shading = fit if fit is not None and fit.usable else None
        return fit

    def silhouette_distance(self, uv: np.ndarray) -> np.ndarray:
        """(F, N) distance (pixels) of projections to the silhouette, outside the image too."""
        h, w = self.camera.height, self.camera.width
        u = np.nan_to_num(uv[..., 0], nan=-1e3)
        v = np.nan_to_num(uv[..., 1], nan=-1e3)
        outside = np.hypot(np.maximum(0, -u) + np.maximum(0, u - (w - 1)),
                           np.maximum(0, -v) + np.maximum(0, v - (h - 1)))  # fmt: skip
        inside = sample_pixels(self.dist, np.stack([u, v], -1))
        return inside + outside
