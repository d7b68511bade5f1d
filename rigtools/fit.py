"""The normalised fit of thesis eq. (4.19), used by identification and diagnosis alike."""
from __future__ import annotations

import numpy as np

__all__ = ["fit_percent"]


def fit_percent(y, y_hat) -> float:
    """Normalised fit of thesis eq. (4.19): ``100 (1 - ||y - y_hat|| / ||y - mean(y)||)``.

    Parameters
    ----------
    y : array_like
        Measured output (at least two values, not constant).
    y_hat : array_like
        Model output, as many values.

    Returns
    -------
    float
        The fit, %: 100 for a perfect model, 0 for the mean, negative for worse.

    Raises
    ------
    ValueError
        On shapes that differ, fewer than two values or a constant ``y``.
    """
    y = np.asarray(y, dtype=float).ravel()
    y_hat = np.asarray(y_hat, dtype=float).ravel()
    if y.shape != y_hat.shape:
        raise ValueError(f"fit_percent: y has {y.size} values but y_hat has {y_hat.size}")
    if y.size < 2:
        raise ValueError("fit_percent needs at least two values")
    spread = np.linalg.norm(y - y.mean())
    if spread == 0:
        raise ValueError("fit_percent: the measured output is constant, the fit is undefined")
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / spread))
