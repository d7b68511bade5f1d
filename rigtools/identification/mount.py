"""Identifying the linear mount from accelerometer magnitudes by nonlinear least squares (thesis 4.6.1).

Only the amplitudes of the base and top accelerations at the shaker frequency are
used: their ratio is the transmissibility (M2), whose decibels
``20 log10(top / base)`` are fitted for ``fn_Hz`` and ``zeta`` with
:func:`rigtools.identification.nls.fit_curve` (``scipy.optimize.least_squares``).
The curve fit is (4.85)-(4.89) with ``y_l`` the measured decibels, ``u_l`` the
frequency and ``gamma`` the model's decibels.
"""
from __future__ import annotations

import numpy as np

from rigtools.identification.nls import CurveFit, fit_curve
from rigtools.physics.mount import transmissibility_db

__all__ = ["transmissibility_data", "peak_start", "fit_linear_mount", "level_groups"]

#: Fewest distinct frequencies, and least band f_max / f_min, that identify fn_Hz and zeta.
MIN_FREQUENCIES = 5
MIN_BAND_RATIO = 1.5
#: A transmissibility that varies less than this over the band shows no resonance: the mount stuck.
MIN_SPREAD_DB = 1.0


def transmissibility_data(f_Hz, base_m_per_s2, top_m_per_s2):
    """Validated arrays ``(f, 20 log10(top / base))`` of a stepped-sine test.

    Raises
    ------
    ValueError
        On mis-shaped, non-finite or non-positive values, a single frequency, too
        few frequencies or too narrow a band to identify ``fn_Hz`` and ``zeta``.
    """
    arrays = [np.asarray(v, dtype=float) for v in (f_Hz, base_m_per_s2, top_m_per_s2)]
    names = ("f_Hz", "base_m_per_s2", "top_m_per_s2")
    for name, v in zip(names, arrays):
        if v.ndim != 1:
            raise ValueError(f"{name} must be one-dimensional, got shape {v.shape}")
        if v.shape != arrays[0].shape:
            raise ValueError(f"{name} has {v.size} values, f_Hz has {arrays[0].size}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} holds non-finite values")
        if np.any(v <= 0):
            raise ValueError(f"{name} must be positive (frequencies and amplitudes)")
    f, base, top = arrays
    distinct = np.unique(np.round(f, 2))
    if distinct.size == 1:
        raise ValueError(f"every point is at {distinct[0]:g} Hz: a single frequency cannot identify fn_Hz and zeta")
    if distinct.size < MIN_FREQUENCIES:
        raise ValueError(f"{distinct.size} distinct frequencies cannot identify fn_Hz and zeta; "
                         f"at least {MIN_FREQUENCIES} are needed")
    if f.max() / f.min() < MIN_BAND_RATIO:
        raise ValueError(f"the band {f.min():.3g}-{f.max():.3g} Hz is too narrow to identify fn_Hz and zeta "
                         f"(f_max / f_min < {MIN_BAND_RATIO:g}); it must span the resonance")
    return f, 20.0 * np.log10(top / base)


def peak_start(f_Hz, y_db):
    """Starts ``[fn_Hz, zeta]`` for the fit: the measured peak's frequency, its height through
    ``|T|max ~ 1 / (2 zeta)``, and neighbours of both."""
    i = int(np.argmax(y_db))
    fpk = float(f_Hz[i])
    tpk = float(10 ** (y_db[i] / 20))
    z0 = float(np.clip(0.5 / np.sqrt(max(tpk**2 - 1.0, 1e-2)), 0.01, 0.7))
    return [[fn, z] for fn in (fpk, 0.8 * fpk, 1.25 * fpk) for z in (z0, 3 * z0)]


def fit_linear_mount(f_Hz, base_m_per_s2, top_m_per_s2, start=None, weights=None) -> CurveFit:
    """Fit ``fn_Hz`` and ``zeta`` of the linear mount (M2) to measured amplitudes.

    Parameters
    ----------
    f_Hz, base_m_per_s2, top_m_per_s2 : the stepped-sine test, one row per run.
    start : ``[fn_Hz, zeta]``; by default several from :func:`peak_start`, the best kept.
    weights : optional weight of each row (1 / its standard deviation in dB).

    Returns
    -------
    CurveFit
        With ``x = [fn_Hz, zeta]``, their covariance and the residual in dB.

    Raises
    ------
    ValueError
        As :func:`transmissibility_data`, and when the transmissibility varies by less than
        ``MIN_SPREAD_DB`` over the band (a mount that did not move shows no resonance).
    """
    f, y = transmissibility_data(f_Hz, base_m_per_s2, top_m_per_s2)
    if np.ptp(y) < MIN_SPREAD_DB:
        raise ValueError(f"the transmissibility stays within {np.ptp(y):.2g} dB at every frequency: the mount "
                         "did not move relative to its base, and fn_Hz and zeta cannot be identified")
    starts = peak_start(f, y) if start is None else [list(start)]
    bounds = ([0.3 * f.min(), 1e-3], [3.0 * f.max(), 2.0])
    best = None
    for s0 in starts:
        s0 = np.clip(s0, np.array(bounds[0]) * 1.0001, np.array(bounds[1]) * 0.9999)
        fit = fit_curve(lambda th, ff: transmissibility_db(ff, th[0], th[1]), f, y, s0, names=("fn_Hz", "zeta"),
                        bounds=bounds, weights=weights)
        if best is None or fit.cost < best.cost:
            best = fit
    return best


def level_groups(base, gap: float = 1.25):
    """Labels 0, 1, ... of the base levels of a record: amplitudes within a factor ``gap`` of the
    next smaller one belong to the same level."""
    base = np.asarray(base, float)
    if base.ndim != 1 or base.size == 0 or not np.all(np.isfinite(base)) or np.any(base <= 0):
        raise ValueError("level_groups: base must be a non-empty 1-D array of positive amplitudes")
    order = np.argsort(base)
    labels = np.empty(base.size, int)
    label = 0
    for i, j in enumerate(order):
        if i and base[j] > gap * base[order[i - 1]]:
            label += 1
        labels[j] = label
    return labels
