"""Linear regression by least squares, thesis eqs. (4.28)-(4.36), with standard errors."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.fit import fit_percent

__all__ = ["LinearRegression", "linear_regression"]


@dataclass(frozen=True)
class LinearRegression:
    """Result of ``y = Phi theta + e``.

    Attributes
    ----------
    names : tuple of str
        Parameter names.
    theta : ndarray
        Estimate (4.36), theta = pinv(Phi) y.
    covariance : ndarray
        sigma^2 (Phi^T Phi)^-1 with sigma^2 = V_N N / (N - n).
    sigma : float
        Rms of the residual, unbiased.
    fit_percent : float
        The fit (4.19) on the data fitted.
    residual : ndarray
        y - Phi theta.
    """

    names: tuple[str, ...]
    theta: np.ndarray
    covariance: np.ndarray
    sigma: float
    fit_percent: float
    residual: np.ndarray

    @property
    def std_errors(self) -> np.ndarray:
        """Standard errors of the parameters, the root of the covariance's diagonal."""
        return np.sqrt(np.diag(self.covariance))

    def __getitem__(self, name: str) -> float:
        return float(self.theta[self.names.index(name)])

    def std_error(self, name: str) -> float:
        """The standard error of parameter ``name``.

        Parameters
        ----------
        name : str
            A parameter's name.

        Returns
        -------
        float
        """
        return float(self.std_errors[self.names.index(name)])

    def table(self, digits: int = 4) -> str:
        """The estimates with their standard errors and the fit, one per line.

        Parameters
        ----------
        digits : int
            Significant digits of the estimates.

        Returns
        -------
        str
        """
        rows = [f"{n:>10s} = {t:.{digits}g} +- {s:.2g}" for n, t, s in zip(self.names, self.theta, self.std_errors)]
        return "\n".join(rows + [f"{'fit':>10s} = {self.fit_percent:.2f} %"])


def linear_regression(phi, y, names=None) -> LinearRegression:
    """Least-squares estimate of ``theta`` in ``y = Phi theta + e`` with its covariance.

    Parameters
    ----------
    phi : array_like
        The regressors, shape (N, n) (or (N,) for one).
    y : array_like
        The measurements, N values.
    names : sequence of str, optional
        The parameters' names (default ``theta1``, ``theta2``, ...).

    Returns
    -------
    LinearRegression

    Raises
    ------
    ValueError
        On non-finite input, mismatched sizes, no more rows than parameters, or a
        regressor matrix without full column rank (the data cannot identify every
        parameter).
    """
    phi = np.asarray(phi, dtype=float)
    y = np.asarray(y, dtype=float).ravel()
    if phi.ndim == 1:
        phi = phi[:, None]
    n, p = phi.shape
    if y.size != n:
        raise ValueError(f"linear_regression: Phi has {n} rows but y has {y.size} values")
    if not (np.all(np.isfinite(phi)) and np.all(np.isfinite(y))):
        raise ValueError("linear_regression: Phi and y must be finite")
    names = tuple(names) if names is not None else tuple(f"theta{i + 1}" for i in range(p))
    if len(names) != p:
        raise ValueError(f"linear_regression: {len(names)} names for {p} parameters")
    if n <= p:
        raise ValueError(f"linear_regression: {n} rows cannot identify {p} parameters")
    rank = np.linalg.matrix_rank(phi)
    if rank < p:
        raise ValueError(f"linear_regression: the regressors are linearly dependent (rank {rank} < {p}); "
                         f"the data cannot identify all of {', '.join(names)}")
    theta, *_ = np.linalg.lstsq(phi, y, rcond=None)
    resid = y - phi @ theta
    sigma2 = float(resid @ resid) / (n - p)
    cov = sigma2 * np.linalg.inv(phi.T @ phi)
    return LinearRegression(names, theta, cov, float(np.sqrt(sigma2)), fit_percent(y, phi @ theta), resid)
