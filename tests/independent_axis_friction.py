"""The second route of the axis-friction hidden-effect tests, with numpy alone.

A smooth steady friction law that is not the catalogue's (its own code, no rigtools
physics): ``tanh(v / eps) [Tc + (Ts - Tc) / (1 + (|v|/vs)^k)] + c v`` per direction, a
rational Stribeck decay of order k instead of the package's Gaussian, on a drawn speed grid
with unequal counts per direction, with multiplicative and additive noise and a read speed
that is not quite the set one.  Only the record writer comes from rigtools.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.records import make_record


@dataclass(frozen=True)
class DirectionalLaw:
    """The smooth law's parameters: Coulomb level, static level and slope of each direction, and
    the speed of the rational decay [N m, rad/s]."""

    Tc_pos: float
    Ts_pos: float
    c_pos: float
    Tc_neg: float
    Ts_neg: float
    c_neg: float
    vs: float


def smooth_law(v, law: DirectionalLaw, order: float, eps: float):
    """``tanh(v / eps) [Tc + (Ts - Tc) / (1 + (|v|/vs)^order)] + c v``, each direction its own."""
    v = np.asarray(v, dtype=float)
    pos = v > 0
    tc = np.where(pos, law.Tc_pos, law.Tc_neg)
    ts = np.where(pos, law.Ts_pos, law.Ts_neg)
    c = np.where(pos, law.c_pos, law.c_neg)
    return np.tanh(v / eps) * (tc + (ts - tc) / (1.0 + (np.abs(v) / law.vs) ** order)) + c * v


def smooth_record(law: DirectionalLaw, offset_Nm: float, noise: float, rng):
    """An axis-friction record of the smooth law on a grid drawn from ``rng`` (half log-uniform, the
    Stribeck region, half uniform, the line), with relative ``noise`` and a small additive one."""
    n_pos, n_neg = int(rng.integers(15, 26)), int(rng.integers(15, 26))
    lo, hi = float(rng.uniform(0.4, 1.2)), float(rng.uniform(60.0, 150.0))

    def grid(k):
        a = np.exp(rng.uniform(np.log(lo), np.log(hi), k // 2))
        b = rng.uniform(lo, hi, k - k // 2)
        return np.sort(np.concatenate([a, b]))

    v = np.concatenate([-grid(n_neg)[::-1], grid(n_pos)])
    order = float(rng.uniform(1.5, 3.0))
    eps = float(rng.uniform(0.01, 0.05))
    t = smooth_law(v, law, order, eps) + offset_Nm
    t = t * (1.0 + noise * rng.standard_normal(v.size)) + float(rng.uniform(2e-4, 1e-3)) * rng.standard_normal(v.size)
    v_read = v * (1.0 + 1e-3 * rng.standard_normal(v.size))
    return make_record("axis-friction", {"v [rad/s]": np.round(v_read, 4), "T [N m]": np.round(t, 5)},
                       title="planted case, smooth route")
