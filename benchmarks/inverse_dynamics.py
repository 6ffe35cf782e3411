"""Inverse dynamics speed: a Python loop over ``mj_inverse`` against the vectorised branch
Newton-Euler, microseconds per frame on random states.

Run from the repository root: ``python -m benchmarks.inverse_dynamics [--repeats 5]``.
Each figure is the best of ``repeats`` runs (the least disturbed by other work on the
machine); both methods run in the same process, alternately, on the same states.
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel import get_body
from bodymodel.dynamics.inverse import inverse_dynamics_states
from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, NV, ROOT_POS, ROOT_QUAT


def random_states(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` random (qpos (n, 37), qvel (n, 36), qacc (n, 36)): the root within 2 m of
    the origin at any orientation, the hinges within their ranges."""
    rng = np.random.default_rng(seed)
    qpos = np.empty((n, NQ))
    qpos[:, ROOT_POS] = rng.uniform(-2.0, 2.0, (n, 3))
    qpos[:, ROOT_QUAT] = Rotation.random(n, random_state=rng).as_quat(scalar_first=True)
    lo, hi = np.deg2rad(np.array([joint_range_deg(h) for h in HINGE_NAMES])).T
    qpos[:, HINGES] = rng.uniform(lo, hi, (n, len(HINGE_NAMES)))
    return qpos, rng.normal(0.0, 3.0, (n, NV)), rng.normal(0.0, 30.0, (n, NV))


def elapsed(fn, *args) -> float:
    """Seconds one call of ``fn(*args)`` takes."""
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.inverse_dynamics",
                                     description=__doc__.splitlines()[0])  # fmt: skip
    parser.add_argument("--repeats", type=int, default=5, help="runs per figure (best kept)")
    parser.add_argument("--fixed-base", action="store_true", help="the patent's fixed base")
    args = parser.parse_args()
    body = get_body()
    print(f"mujoco {mujoco.__version__}, numpy {np.__version__}, {platform.processor() or platform.machine()}, "
          f"{'fixed' if args.fixed_base else 'floating'} base, best of {args.repeats}")  # fmt: skip
    print(f"{'T':>7} {'mj_inverse loop':>17} {'Newton-Euler':>14} {'ratio':>7} {'max |diff|':>11}")
    print(f"{'':>7} {'(us/frame)':>17} {'(us/frame)':>14} {'mj/NE':>7} {'(N m)':>11}")
    for n in (100, 1_000, 10_000):
        q, v, a = random_states(n)
        # warm the caches (model copy, branch tables) outside the timing
        inverse_dynamics_states(body, q[:3], v[:3], a[:3], args.fixed_base, "newton-euler")
        best = {"mujoco": np.inf, "newton-euler": np.inf}
        for _ in range(args.repeats):
            # alternate, so that a disturbance on the machine hits both alike
            for method in ("mujoco", "newton-euler"):
                s = elapsed(inverse_dynamics_states, body, q, v, a, args.fixed_base, method)
                best[method] = min(best[method], s)
        mj = inverse_dynamics_states(body, q, v, a, args.fixed_base, "mujoco")
        ne = inverse_dynamics_states(body, q, v, a, args.fixed_base, "newton-euler")
        us_mj, us_ne = best["mujoco"] / n * 1e6, best["newton-euler"] / n * 1e6
        print(f"{n:>7} {us_mj:>17.2f} {us_ne:>14.2f} {us_mj / us_ne:>7.2f} "
              f"{np.abs(mj - ne).max():>11.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
