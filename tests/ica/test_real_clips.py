"""The ICA on every bundled real motion-capture clip (after import)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bodymodel.errors import InputError
from ica.model import MotionICA

retarget = pytest.importorskip(
    "bodymodel.formats.retarget", reason="needs the mocap importer bodymodel.formats.retarget"
)

DATA = Path(__file__).resolve().parents[1] / "data" / "motions"
CLIPS = {
    "deepmimic_walk.bvh": {},
    "mixamo_walk.bvh": {},
    "mocapbank_sample.bvh": {},
    "cmu_playground.amc": {"asf": DATA / "cmu_playground.asf", "fps": 30},
}


@pytest.fixture(scope="module")
def motions() -> dict:
    return {name: retarget.import_motion(DATA / name, **kw).motion for name, kw in CLIPS.items()}


@pytest.mark.parametrize("name", sorted(CLIPS))
def test_count_at_90_percent_and_same_seed_same_components(motions, name: str) -> None:
    motion = motions[name]
    a = MotionICA.fit(motion, seed=3)
    b = MotionICA.fit(motion, seed=3)
    cum = np.cumsum(a.pca_variance)
    m = a.n_components
    assert cum[m - 1] >= 0.9 - 1e-12 and (m == 1 or cum[m - 2] < 0.9)
    assert 1 <= m <= 30
    np.testing.assert_array_equal(a.basis, b.basis)
    np.testing.assert_array_equal(a.transform(motion), b.transform(motion))
    y = a.transform(motion)
    np.testing.assert_allclose(np.cov(y.T, bias=True).reshape(m, m), np.eye(m), atol=1e-6)
    assert np.abs(a.reconstruct(motion).qpos - motion.qpos).max() < 1e-10
    print(f"{name}: {motion.n_frames} frames, m = {m} at 90% ({100 * cum[m - 1]:.1f}%)")


def test_the_short_run_is_refused_alone_and_fits_with_the_walk() -> None:
    run = retarget.import_motion(DATA / "deepmimic_run.bvh").motion
    assert run.n_frames < 30
    with pytest.raises(InputError, match="fewer than the 30 signals"):
        MotionICA.fit(run)
    walk = retarget.import_motion(DATA / "deepmimic_walk.bvh").motion
    both = MotionICA.fit([walk, run])
    assert both.n_components >= 1 and both.train_lengths.tolist() == [walk.n_frames, run.n_frames]
