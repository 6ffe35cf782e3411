"""The coarse search before each link's local solve, and the smooth path through it.

A local method only finds what lies within a few degrees (the luminance basin is about
+-10 degrees wide); between keyframes 15 frames apart a knee can be 60 degrees off the
spline (100 on the run). With the keyframe template, the image terms of frame f depend
on frame f's pose only, so one evaluation per trial shift scores that shift for every
frame at once:

- :func:`search_shifts`: the shifts tried along one move (rad for a hinge or the root's
  rotation, m for the root's position; by default a hinge's anatomical range (at most
  150 deg), the root's +-15 cm across the optical axis and +-24.5 deg), where each is
  allowed, the smoothness unit;
- :func:`smooth_path`: the path through the (S, F) table of per-frame costs that
  minimises them plus a smoothness penalty (Viterbi, dynamic programming);
- :func:`search`: the moves of one link (its flexion channel; the root: its position
  across the optical axis, then each rotation channel, twice round), a path per move,
  and a least squares fit of the link's control values to the shifted curve.

The search reads the link's problem through :class:`SearchProblem` (what
:class:`~estimation.refine.link_problem.LinkProblem` provides), so it does not import it.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from bodymodel.camera.pinhole import Camera
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import DOF_NAMES
from estimation.refine.settings import EstimateSettings

FLEXION = 1
"""A joint's flexion channel (``<joint>_y``: forward and back) among its three."""

_RANGE_MARGIN = np.deg2rad(5.0)  # the search may go this far past a hinge's range


class _Terms(Protocol):
    """What the search reads of the video terms: the camera."""

    camera: Camera


class SearchProblem(Protocol):
    """What the search reads of one link's problem (a :class:`LinkProblem`).

    ``ch``: (nch,) the DOF indices of the link's channels; ``mv``: (nmv,) the ones the
    solve moves (indices into ``ch``;
    the control values ``x`` are (nr, nmv), row-major); ``rows``: (nr,) the control rows
    that move; ``bf``: (F, nr) their basis weights per frame; ``base``: (F, nch) the
    channel values from everything else;
    ``ref_a``, ``ref_b``: (F,) the keyframes bracketing each frame.
    """

    s: EstimateSettings
    t: _Terms
    link: int
    ch: np.ndarray
    mv: np.ndarray
    nmv: int
    rows: np.ndarray
    n_frames: int
    ref_a: np.ndarray
    ref_b: np.ndarray
    bf: np.ndarray
    base: np.ndarray
    search_target: np.ndarray

    def channel_values(self, x: np.ndarray) -> np.ndarray: ...

    def frame_costs_from_values(self, values: np.ndarray, torque: bool = True,
                                owner: int | None = None) -> np.ndarray: ...  # fmt: skip


def smooth_path(
    costs: np.ndarray, states: np.ndarray, fixed: np.ndarray, smooth: float
) -> np.ndarray:
    """The sequence of states minimising per-frame costs plus a smoothness penalty (Viterbi).

    Args:
        costs: (S, F) cost of state s in frame f (inf: not allowed).
        states: (S,) the state values (in the units the penalty is per).
        fixed: (F,) bool, frames held at the state nearest 0.
        smooth: weight of ``(states[j] - states[i]) ** 2`` between consecutive frames,
            with the costs in units of their mean over the frames that are not fixed.

    Returns:
        (F,) int, the state index of each frame.
    """
    n_s, n_f = costs.shape
    free = ~np.asarray(fixed)
    seen = costs[:, free][np.isfinite(costs[:, free])]
    u = costs / max(float(seen.mean()) if seen.size else 1.0, 1e-30)
    zero = int(np.argmin(np.abs(states)))
    u[:, ~free] = np.where(np.arange(n_s)[:, None] == zero, 0.0, np.inf)
    pair = smooth * (states[:, None] - states[None, :]) ** 2
    acc = u[:, 0].copy()
    back = np.zeros((n_f, n_s), np.int64)
    for f in range(1, n_f):
        tot = acc[:, None] + pair  # from state i (rows) to state j (columns)
        back[f] = np.argmin(tot, axis=0)
        acc = tot[back[f], np.arange(n_s)] + u[:, f]
    path = np.zeros(n_f, np.int64)
    path[-1] = int(np.argmin(acc))
    for f in range(n_f - 1, 0, -1):
        path[f - 1] = back[f, path[f]]
    return path


def search(problem: SearchProblem, x: np.ndarray) -> np.ndarray:
    """A coarse search frame by frame, a smooth path through it, a spline fit to that.

    Shifts of the link's flexion channel across its anatomical range (the root: its
    position across the optical axis, then each rotation channel, twice round; see
    :func:`search_shifts`) are scored on the link's own surface (its children are still
    at the spline and would pull it their way; the root: on the trunk's); the path of
    shifts that minimises the per-frame costs plus ``search_smooth`` times the squared
    change of shift from frame to frame (per 10 degrees, costs in units of their mean),
    with no shift at the keyframes, is found by dynamic programming (:func:`smooth_path`).
    The control values are then fitted to the shifted curve by least squares (the
    keyframe values stay); the local solve starts from there, and
    :meth:`~estimation.refine.link_problem.LinkProblem.solve` still keeps the start if it is
    better. Only with the ``pixel`` luminance against a keyframe reference; otherwise
    ``x`` comes back as it is.

    Args:
        problem: the link's problem.
        x: (nr * nmv,) control values to start from.

    Returns:
        (nr * nmv,) the control values fitted to the path found; the path's channel
        values, (F, nch), are left in ``problem.search_target``.
    """
    if problem.s.luminance != "pixel" or problem.s.reference == "previous":
        return x
    nr, nch = len(problem.rows), len(problem.ch)  # x: (nr, nmv), values: (F, nch)
    fixed = np.zeros(problem.n_frames, bool)
    fixed[np.asarray(problem.ref_a)] = True
    fixed[np.asarray(problem.ref_b)] = True
    values = problem.channel_values(x)
    target = values.copy()
    only = None if problem.link == 0 else problem.link  # the root: the whole trunk
    # each move: (the change of the channel values per unit of shift, its channel)
    moves: list[tuple[np.ndarray, int | None]] = []
    if problem.link == 0:
        # the root: its position across the optical axis (a run bounces by 10 cm),
        # then each rotation channel, twice round; the depth prior holds the rest
        for axis in (problem.t.camera.rotation[:, 1], problem.t.camera.rotation[:, 0]):
            moves.append((np.concatenate([axis, np.zeros(nch - 3)]), None))
        moves += [(np.eye(nch)[c], c) for c in range(3, 6)]
        moves = moves * 2
    else:
        # flexion (y) only: in a walk or a run it is what the spline misses most;
        # shifts of the sideways and twist hinges found this way mostly mimic it
        moves = [(np.eye(nch)[FLEXION], FLEXION)]
    for direction, c in moves:
        shifts, allowed, unit = search_shifts(problem, target, c)
        table = np.full((len(shifts), problem.n_frames), np.inf)
        for i, d in enumerate(shifts):
            vt = target.copy()
            vt[~fixed] += d * direction
            fc = problem.frame_costs_from_values(vt, torque=False, owner=only)
            table[i] = np.where(allowed[i] | fixed, fc, np.inf)
        path = smooth_path(table, shifts / unit, fixed, problem.s.search_smooth)
        target[~fixed] += shifts[path][~fixed, None] * direction
    problem.search_target = target
    # least squares fit of the control values to the found curve (the moving channels)
    own = np.arange(problem.nmv)  # into x's columns
    cols = problem.mv[own]  # the same channels, into the values' columns
    xm = x.reshape(nr, problem.nmv).copy()
    lam = 1e-3 * float(np.trace(problem.bf.T @ problem.bf)) / nr
    a = problem.bf.T @ problem.bf + lam * np.eye(nr)
    rhs = problem.bf.T @ (target[:, cols] - problem.base[:, cols]) + lam * xm[:, own]
    xm[:, own] = np.linalg.solve(a, rhs)
    return xm.ravel()


def search_shifts(
    problem: SearchProblem, values: np.ndarray, c: int | None
) -> tuple[np.ndarray, np.ndarray, float]:
    """The shifts the search tries along one move, where each is allowed, its unit.

    - A hinge (channel ``c`` of a link): every shift (rad) that takes some frame
      anywhere in the anatomical range (plus 5 degrees), up to ``search_deg`` (a
      run's knee can be 100 degrees off the spline); a shift is allowed in a frame
      where it lands in the range; the smoothness penalty is per 10 degrees.
    - The root's rotation (``c`` in 3..5): up to ``search_root_deg`` either way,
      everywhere, per 3.5 degrees.
    - The root's position (``c`` None): up to ``search_root_m`` (m), per 3.5 cm.

    Args:
        problem: the link's problem (its settings, link and channels).
        values: (F, nch) current channel values.
        c: the channel shifted (an index into ``problem.ch``), None for the root's
            position across the optical axis.

    Returns:
        ``(shifts, allowed, unit)``: (S,), (S, F) bool and the penalty's unit.
    """
    n_f = len(values)
    if c is None or (c < 6 and problem.link == 0):
        if c is None:
            limit, step, unit = problem.s.search_root_m, 0.01, 0.035
        else:
            limit = np.deg2rad(problem.s.search_root_deg)
            step, unit = np.deg2rad(0.35 * problem.s.search_step_deg), np.deg2rad(3.5)
        shifts = np.arange(-limit, limit + 1e-9, step)
        shifts -= shifts[np.argmin(np.abs(shifts))]  # zero is on the grid
        return shifts, np.ones((len(shifts), n_f), bool), unit
    current = values[:, c]
    step = np.deg2rad(problem.s.search_step_deg)
    limit = np.deg2rad(problem.s.search_deg)
    lo, hi = np.deg2rad(joint_range_deg(DOF_NAMES[problem.ch[c]]))
    lo, hi = lo - _RANGE_MARGIN, hi + _RANGE_MARGIN
    down = min(limit, max(0.0, float(current.max()) - lo))
    up = min(limit, max(0.0, hi - float(current.min())))
    shifts = np.concatenate([-np.arange(step, down + 1e-9, step)[::-1], [0.0],
                             np.arange(step, up + 1e-9, step)])  # fmt: skip
    landed = current[None, :] + shifts[:, None]
    allowed = (landed >= lo) & (landed <= hi) | (shifts[:, None] == 0.0)
    return shifts, allowed, np.deg2rad(10.0)
