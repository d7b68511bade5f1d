"""Statistics of the diagnosis: the fit of (4.19), validation splits, residual tests.

Everything here is plain numpy/scipy; the tests that decide whether a finding
is reported are one-sided and conservative, so that clean data gives none.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from rigtools.fit import fit_percent

__all__ = [
    "fit_percent",
    "Whiteness",
    "whiteness",
    "kfold_indices",
    "Improvement",
    "improvement_test",
    "effective_samples",
    "Structure",
    "structure_test",
]


@dataclass(frozen=True)
class Whiteness:
    """Autocorrelation test of a residual (Ljung 1999, Sec. 16.6).

    Attributes
    ----------
    autocorrelation : ndarray
        The normalised autocorrelation at lags 1..max_lag.
    bound : float
        The confidence band for white noise, z/sqrt(N) (1.96/sqrt(N) at 95 %).
    q : float
        The Ljung-Box statistic.
    p_value : float
        Its p-value (chi-square with ``max_lag`` degrees of freedom).
    """

    autocorrelation: np.ndarray
    bound: float
    q: float
    p_value: float

    @property
    def fraction_outside(self) -> float:
        return float(np.mean(np.abs(self.autocorrelation) > self.bound))


def whiteness(residual, max_lag: int = 20, confidence: float = 0.95) -> Whiteness:
    """Normalised autocorrelation of ``residual`` with its confidence bound.

    Parameters
    ----------
    residual : array_like
        The residual (at least ``2 max_lag + 2`` samples, not identically zero).
    max_lag : int
        The largest lag.
    confidence : float
        The confidence level of the bound.

    Returns
    -------
    Whiteness
    """
    e = np.asarray(residual, dtype=float).ravel()
    n = e.size
    if n < 2 * max_lag + 2:
        raise ValueError(f"whiteness: {n} samples are too few for {max_lag} lags")
    e = e - e.mean()
    c0 = e @ e
    if c0 == 0:
        raise ValueError("whiteness: the residual is identically zero")
    r = np.array([e[k:] @ e[:-k] for k in range(1, max_lag + 1)]) / c0
    z = stats.norm.ppf(0.5 + confidence / 2)
    lags = np.arange(1, max_lag + 1)
    q = float(n * (n + 2) * np.sum(r**2 / (n - lags)))
    return Whiteness(r, float(z / np.sqrt(n)), q, float(stats.chi2.sf(q, max_lag)))


def kfold_indices(n: int, k: int = 5, seed: int = 0):
    """Deterministic k-fold split of ``range(n)``: a list of ``(train, test)`` index arrays.

    The permutation depends only on ``n`` and ``seed``, so every model of a
    diagnosis is judged on the same folds.

    Parameters
    ----------
    n : int
        Rows (at least ``2 k``).
    k : int
        Folds.
    seed : int
        Seed of the permutation.

    Returns
    -------
    list of (ndarray, ndarray)
        ``(train, test)`` index arrays, the tests covering every row once.
    """
    if n < 2 * k:
        raise ValueError(f"k-fold validation with k={k} needs at least {2 * k} rows, got {n}")
    perm = np.random.default_rng(seed).permutation(n)
    folds = np.array_split(perm, k)
    out = []
    for i in range(k):
        test = np.sort(folds[i])
        train = np.sort(np.concatenate([folds[j] for j in range(k) if j != i]))
        out.append((train, test))
    return out


@dataclass(frozen=True)
class Improvement:
    """Comparison of two models' held-out errors (see :func:`improvement_test`).

    Attributes
    ----------
    rms_current, rms_new : float
        Held-out rms errors of the current and the new model.
    reduction : float
        Relative reduction of the held-out rms error, 0..1.
    f : float
        F statistic of the held-out sums of squares.
    p_value : float
        One-sided: the new model predicts better.
    n_effective : float
        Independent samples the test counted.
    """

    rms_current: float
    rms_new: float
    reduction: float      # relative reduction of the held-out rms error, 0..1
    f: float              # F statistic of the held-out sums of squares
    p_value: float        # one-sided: the new model predicts better
    n_effective: float    # independent samples the test counted

    def significant(self, alpha: float, min_reduction: float) -> bool:
        return bool(self.p_value < alpha and self.reduction >= min_reduction)


def effective_samples(residual, max_lag: int = 50) -> float:
    """Number of independent samples in a correlated residual, n / (1 + 2 sum rho_k).

    The sum runs over lags until the autocorrelation first falls below zero
    (Geyer's initial positive sequence, simplified).

    Parameters
    ----------
    residual : array_like
        The residual.
    max_lag : int
        The largest lag summed.

    Returns
    -------
    float
        At least 2, at most ``n``.
    """
    e = np.asarray(residual, float).ravel()
    n = e.size
    e = e - e.mean()
    c0 = e @ e
    if n < 4 or c0 == 0:
        return float(n)
    total = 0.0
    for k in range(1, min(max_lag, n // 4) + 1):
        rho = (e[k:] @ e[:-k]) / c0
        if rho <= 0:
            break
        total += rho
    return float(max(2.0, n / (1.0 + 2.0 * total)))


def improvement_test(err_current, err_new, extra_parameters: int = 1, correlated: bool = False) -> Improvement:
    """One-sided F-test that the new model's held-out errors are smaller.

    Both error vectors are held-out (validation) errors, so the extra
    parameters of the new model have already paid for themselves there; the
    F statistic ``((S_c - S_n) / p) / (S_n / (n - p - 1))`` is then referred
    to F(p, n - p - 1).  For time series (``correlated=True``) ``n`` is the
    effective number of independent samples of the new residual.

    Parameters
    ----------
    err_current, err_new : array_like
        Held-out errors of the current and the new model, equal lengths.
    extra_parameters : int
        Parameters the new model adds.
    correlated : bool
        Count effective samples (time series).

    Returns
    -------
    Improvement
    """
    ec = np.asarray(err_current, float).ravel()
    en = np.asarray(err_new, float).ravel()
    if ec.shape != en.shape:
        raise ValueError("improvement_test: the two error vectors differ in length")
    p = max(1, int(extra_parameters))
    sc, sn = float(ec @ ec), float(en @ en)
    n = effective_samples(en) if correlated else float(ec.size)
    rms_c, rms_n = np.sqrt(sc / ec.size), np.sqrt(sn / en.size)
    reduction = 1.0 - rms_n / rms_c if rms_c > 0 else 0.0
    dof = n - p - 1
    if dof <= 0:
        return Improvement(float(rms_c), float(rms_n), float(reduction), 0.0, 1.0, n)
    if sn == 0:
        f = np.inf if sc > 0 else 0.0
    else:
        # For correlated errors the factor n / N shrinks F on top of the effective degrees of
        # freedom: a deliberately conservative choice (the effective count of a smooth residual
        # is itself uncertain), which the time-series kinds are tuned against.
        f = ((sc - sn) / p) / (sn / dof) * (n / ec.size if correlated else 1.0)
    pval = float(stats.f.sf(f, p, dof)) if f > 0 else 1.0
    return Improvement(float(rms_c), float(rms_n), float(reduction), float(f), pval, float(n))


@dataclass(frozen=True)
class Structure:
    """Dependence of a residual on one regressor: a polynomial F-test.

    Attributes
    ----------
    regressor : str
        The regressor's name.
    r_squared : float
        The share of the residual's variance the polynomial explains.
    f, p_value : float
        The F statistic against a constant and its p-value.
    degree : int
        The polynomial's degree (at most the distinct values less one).
    """

    regressor: str
    r_squared: float
    f: float
    p_value: float
    degree: int


def structure_test(residual, regressor, name: str, degree: int = 3, n_effective: float | None = None) -> Structure:
    """How much of ``residual`` a polynomial of ``degree`` in ``regressor`` explains.

    The F statistic compares the polynomial with a constant.  For a correlated
    residual (a time series) pass ``n_effective`` (:func:`effective_samples`):
    the degrees of freedom, and so the p-value, count independent samples only.

    Parameters
    ----------
    residual, regressor : array_like
        Equal lengths.
    name : str
        The regressor's name, kept in the result.
    degree : int
        The polynomial's degree.
    n_effective : float, optional
        Independent samples of a correlated residual.

    Returns
    -------
    Structure
    """
    e = np.asarray(residual, float).ravel()
    z = np.asarray(regressor, float).ravel()
    if e.shape != z.shape:
        raise ValueError("structure_test: residual and regressor differ in length")
    distinct = np.unique(z).size
    degree = int(min(degree, distinct - 1))
    n = e.size
    if degree < 1 or n <= degree + 2:
        return Structure(name, 0.0, 0.0, 1.0, max(degree, 0))
    zs = (z - z.mean()) / (z.std() or 1.0)
    basis = np.vander(zs, degree + 1)
    coef, *_ = np.linalg.lstsq(basis, e, rcond=None)
    rss1 = float(np.sum((e - basis @ coef) ** 2))
    rss0 = float(np.sum((e - e.mean()) ** 2))
    if rss0 == 0:
        return Structure(name, 0.0, 0.0, 1.0, degree)
    r2 = 1.0 - rss1 / rss0
    if n_effective is not None:
        n = max(degree + 3.0, min(float(n), float(n_effective)))
    dof = n - degree - 1
    f = ((rss0 - rss1) / degree) / (rss1 / dof) if rss1 > 0 else np.inf
    return Structure(name, float(r2), float(f), float(stats.f.sf(f, degree, dof)), degree)
