"""kinematics_speedup: the vectorised closed-form linkage against a per-sample scalar root find.

Both compute the frame height with the mounting offset (5.26) over the same
grid of carriage positions and crank angles, in one run; the answers must agree
to 1e-9 mm before the ratio counts.
"""
import time

import numpy as np

from rigtools.physics.linkage import frame_position_mounted, frame_position_rootfind
from rigtools.rigs.shaker import TABLE_6_1


def run(quick: bool = False) -> dict:
    nx, nt = (5, 16) if quick else (20, 64)
    x = np.linspace(5.0, 105.0, nx)
    theta = np.linspace(0.0, 2 * np.pi, nt, endpoint=False)
    t0 = time.perf_counter()
    slow = np.array([[frame_position_rootfind(xi, ti, TABLE_6_1) for ti in theta] for xi in x])
    t_slow = time.perf_counter() - t0
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        fast = frame_position_mounted(x[:, None], theta[None, :], TABLE_6_1)
    t_fast = (time.perf_counter() - t0) / reps
    err = float(np.max(np.abs(fast - slow)))
    if err > 1e-9:
        raise AssertionError(f"kinematics benchmark: the two routes differ by {err:.3g} mm")
    return {"kinematics_speedup": round(t_slow / t_fast, 1)}
