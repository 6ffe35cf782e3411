"""What every image term of a link's objective is: residual blocks over per-frame quantities.

A term of the objective (:mod:`estimation.refine.terms`) is a small object that holds
its residuals and its settings; :class:`~estimation.refine.link_problem.LinkProblem`
only adds them up. Two kinds:

- an **image term** (:class:`ImageTerm`: luminance, silhouette, cover, landmarks, bone
  directions) measures the posed link in the image, frame by frame: its quantities in
  frame f depend on the link's channel values in frame f only. That is what makes its
  Jacobian cheap: shifting one channel in every frame at once gives every frame's
  derivative in one evaluation, and the Bezier locality (each frame's value is a fixed
  blend of at most four control values) turns those into the control values' columns.
  Its residual rows are :class:`Block` s: fixed linear combinations of its quantities.
- a **control term** (:class:`~estimation.refine.terms.torque.TorqueTerm`,
  :class:`~estimation.refine.terms.prior.PriorTerm`,
  :class:`~estimation.refine.terms.prior.DepthPrior`) has residuals and a Jacobian of
  its own over the control values.

The image terms read the link through a :class:`LinkView`: its surface samples in the
world and in the image at one set of channel values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Block:
    """Residual rows ``coef * sum(sign * Q[quantity][frame, column])`` over a few parts.

    Attributes:
        quantity: the name of the (F, M) quantity the rows combine.
        coef: (R,) each row's weight.
        parts: ``(sign, frames, columns)`` with (R,) int index arrays: the first part's
            frame of each row is the frame the row belongs to.
    """

    quantity: str
    coef: np.ndarray
    parts: tuple[tuple[float, np.ndarray, np.ndarray], ...]

    def __len__(self) -> int:
        return len(self.coef)

    @property
    def frames(self) -> np.ndarray:
        """(R,) the frame of each row."""
        return self.parts[0][1]

    @property
    def columns(self) -> np.ndarray:
        """(R,) the quantity's column (sample, pixel, point) of each row."""
        return self.parts[0][2]

    def raw(self, q: dict[str, np.ndarray]) -> np.ndarray:
        """(R,) the rows at quantities ``q``."""
        acc = np.zeros(len(self.coef))
        for sign, fr, col in self.parts:
            acc += sign * q[self.quantity][fr, col]
        return self.coef * acc


def per_frame_block(quantity: str, coef: np.ndarray) -> Block:
    """The block of one row per (frame, column) of an (F, M) quantity, weighted by (F, M)
    ``coef``: row ``f * M + m`` is ``coef[f, m] * Q[f, m]``."""
    n_f, n_c = coef.shape
    return Block(quantity, coef.ravel(), ((1.0, np.repeat(np.arange(n_f), n_c),
                                           np.tile(np.arange(n_c), n_f)),))  # fmt: skip


@dataclass(frozen=True)
class LinkView:
    """The link at one set of (F, nch) channel values, as the image terms see it.

    Attributes:
        values: (F, nch) the link's channel values.
        rotation: (F, 3, 3) the link's world rotation per frame.
        origin: (F, 3) its world origin (m).
        points: (F, N, 3) its surface samples in the world (m).
        normals: (F, N, 3) their world normals, or None when no term needs them.
        uv: (F, N, 2) the samples' pixels (far outside the image where not projectable).
    """

    values: np.ndarray
    rotation: np.ndarray
    origin: np.ndarray
    points: np.ndarray
    normals: np.ndarray | None
    uv: np.ndarray


class ImageTerm:
    """A term measured in the image, frame by frame (see the module docstring).

    Subclasses set ``name`` (its key in the objective's breakdown), ``blocks`` (its
    residual rows, in order) and ``scale`` (which multiplies every row), and define
    :meth:`measure`; ``needs_normals`` asks for the samples' world normals in the view.
    """

    name: str = ""
    needs_normals: bool = False
    blocks: list[Block]
    scale: float = 1.0

    def measure(self, view: LinkView) -> dict[str, np.ndarray]:
        """The term's (F, M) quantities at ``view``."""
        raise NotImplementedError

    def row_links(self, block: Block) -> np.ndarray | None:
        """(R,) the link whose surface each of a block's rows measures (so a cost can be
        restricted to one link's own surface), or None when its rows are not one link's."""
        return None

    def block_residuals(self, block: Block, q: dict[str, np.ndarray]) -> np.ndarray:
        """(R,) a block's rows, before the term's scale."""
        return block.raw(q)

    def block_slope(self, block: Block, q: dict[str, np.ndarray]) -> np.ndarray | None:
        """(R,) d residual / d raw row at ``q`` for a loss that is not plain squares, else None."""
        return None

    def residuals(self, q: dict[str, np.ndarray]) -> np.ndarray:
        """The term's residuals at quantities ``q``, scaled."""
        return np.concatenate([self.scale * self.block_residuals(b, q) for b in self.blocks])

    def value(self, q: dict[str, np.ndarray]) -> float:
        """The term's share of the objective: its sum of squared residuals."""
        r = self.residuals(q)
        return float(r @ r)
