"""The thesis's stroke calibration (5.49)/(6.14): a linear regression on a ``shaker-stroke`` table."""
from __future__ import annotations

import numpy as np

from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.physics.linkage import ShakerGeometry
from rigtools.rigs.shaker import TABLE_6_1

__all__ = ["thesis_calibration"]

_MM_PER_M = 1e3


def thesis_calibration(x_mm, omega_rad_s, a_m_per_s2, geometry: ShakerGeometry = TABLE_6_1) -> LinearRegression:
    """The regression of (5.49): ``x = (1 - a_x) (r_A / r_d) a / omega^2 + b_x``.

    Parameters
    ----------
    x_mm : array_like
        Carriage positions in mm.
    omega_rad_s : array_like
        Frame angular frequencies.
    a_m_per_s2 : array_like
        Peak frame accelerations at the fundamental.
    geometry : ShakerGeometry
        The linkage (its r_A and r_d).

    Returns
    -------
    LinearRegression
        Parameters ``one_minus_ax`` and ``bx_mm`` (the regressor
        ``(r_A / r_d) 1000 a / omega^2`` is in mm).
    """
    x = np.asarray(x_mm, float)
    q = geometry.r_A / geometry.r_d * _MM_PER_M * np.asarray(a_m_per_s2, float) / np.asarray(omega_rad_s, float) ** 2
    return linear_regression(np.column_stack([q, np.ones_like(q)]), x, ("one_minus_ax", "bx_mm"))
