"""Identifying the linear mount from accelerometer magnitudes by nonlinear least squares (thesis 4.6.1).

Only the amplitudes of the base and top accelerations at the shaker frequency are
used: their ratio is the transmissibility (M2), whose decibels
``20 log10(top / base)`` are fitted for ``fn_Hz`` and ``zeta`` by the one bounded
multistart search (:func:`rigtools.identification.search.multistart_least_squares`)
over :func:`linear_mount_space`, from the starts of :func:`peak_start`.  The curve fit
is (4.85)-(4.89) with ``y_l`` the measured decibels, ``u_l`` the frequency and
``gamma`` the model's decibels; its covariance is that of
:func:`rigtools.identification.nls.curve_fit_at`.
"""
from __future__ import annotations

import math

import numpy as np

from rigtools import config
from rigtools.identification.nls import CurveFit, curve_fit_at
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.mount import transmissibility_db

__all__ = ["transmissibility_data", "linear_mount_space", "peak_start", "fit_linear_mount", "level_groups",
           "measured_peaks", "MIN_FREQUENCIES", "MIN_BAND_RATIO", "MIN_SPREAD_DB"]

config.register({
    # fewest distinct frequencies, and least band f_max / f_min, that identify fn_Hz and zeta
    "identification.mount.min_frequencies": 5,
    "identification.mount.min_band_ratio": 1.5,
    # a transmissibility that varies less than this (dB) over the band shows no resonance: the mount stuck
    "identification.mount.min_spread_db": 1.0,
    # the search's bounds of fn_Hz, as factors on the band's lowest and highest frequency
    "identification.mount.fn_band_factors": (0.3, 3.0),
    # the starts of zeta: 1 / (2 zeta) of the measured peak, clipped to this range, and this many times it
    "identification.mount.zeta_start_range": (0.01, 0.7),
    "identification.mount.zeta_start_factor": 3,
    # the least |T|^2 - 1 of the peak the zeta start is computed from
    "identification.mount.min_peak_excess": 1e-2,
    # neighbours of the measured peak's frequency that start the search too
    "identification.mount.fn_start_factors": (1, 0.8, 1.25),
    # fit_linear_mount pulls its starts this far (relative) inside the bounds
    "identification.mount.start_inset": 1e-4,
    # amplitudes within this factor of the next smaller one belong to the same base level
    "identification.mount.level_gap": 1.25,
})
#: Fewest distinct frequencies that identify fn_Hz and zeta.
MIN_FREQUENCIES = config.defaults["identification.mount.min_frequencies"]
#: Least band f_max / f_min that identifies fn_Hz and zeta.
MIN_BAND_RATIO = config.defaults["identification.mount.min_band_ratio"]
#: A transmissibility that varies less than this over the band shows no resonance: the mount stuck.
MIN_SPREAD_DB = config.defaults["identification.mount.min_spread_db"]

#: The linear mount's parameters; the bounds of ``fn_Hz`` follow the record's band
#: (:func:`linear_mount_space`).
FN = Parameter("fn_Hz", 0.0, math.inf, summary="natural frequency of the payload on the springs")
ZETA = Parameter("zeta", 1e-3, 2.0, summary="damping ratio of the viscous part")


def transmissibility_data(f_Hz, base_m_per_s2, top_m_per_s2):
    """Validated arrays ``(f, 20 log10(top / base))`` of a stepped-sine test.

    Parameters
    ----------
    f_Hz, base_m_per_s2, top_m_per_s2 : array_like
        One row per run: frequency, Hz, and the base and top amplitudes, m/s^2.

    Returns
    -------
    f : ndarray
        Frequencies, Hz.
    y : ndarray
        Transmissibility, dB.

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
    return f, 20 * np.log10(top / base)


def linear_mount_space(f_Hz) -> ParameterSpace:
    """The search space of the linear mount over a record's band.

    Parameters
    ----------
    f_Hz : array_like
        The record's frequencies, Hz.

    Returns
    -------
    ParameterSpace
        ``fn_Hz`` within ``fn_band_factors`` of the band's ends, ``zeta`` in [1e-3, 2].
    """
    f = np.asarray(f_Hz, float)
    lo, hi = config.get("identification.mount.fn_band_factors")
    return ParameterSpace((FN.with_(lower=lo * f.min(), upper=hi * f.max()), ZETA))


def peak_start(f_Hz, y_db):
    """Starts ``[fn_Hz, zeta]`` for the fit: the measured peak's frequency, its height through
    ``|T|max ~ 1 / (2 zeta)``, and neighbours of both.

    Parameters
    ----------
    f_Hz : array_like
        Frequencies, Hz.
    y_db : array_like
        Measured transmissibility, dB.

    Returns
    -------
    list of list of float
        Six starts ``[fn_Hz, zeta]``.
    """
    i = int(np.argmax(y_db))
    fpk = float(f_Hz[i])
    tpk = float(10 ** (y_db[i] / 20))
    z_lo, z_hi = config.get("identification.mount.zeta_start_range")
    excess = config.get("identification.mount.min_peak_excess")
    z0 = float(np.clip(1 / 2 / np.sqrt(max(tpk**2 - 1, excess)), z_lo, z_hi))
    k = config.get("identification.mount.zeta_start_factor")
    factors = config.get("identification.mount.fn_start_factors")
    return [[fn, z] for fn in (factor * fpk for factor in factors) for z in (z0, k * z0)]


def fit_linear_mount(f_Hz, base_m_per_s2, top_m_per_s2, start=None, weights=None) -> CurveFit:
    """Fit ``fn_Hz`` and ``zeta`` of the linear mount (M2) to measured amplitudes.

    Parameters
    ----------
    f_Hz, base_m_per_s2, top_m_per_s2 : array_like
        The stepped-sine test, one row per run.
    start : sequence of float, optional
        ``[fn_Hz, zeta]``; by default several from :func:`peak_start`, the best kept.
    weights : array_like, optional
        Weight of each row (1 / its standard deviation in dB).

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
    space = linear_mount_space(f)
    w = np.ones_like(y) if weights is None else np.asarray(weights, float)
    inset = config.get("identification.mount.start_inset")
    lower = np.array([p.lower for p in space.parameters])
    upper = np.array([p.upper for p in space.parameters])
    starts = [dict(zip(space.names, np.clip(s0, lower * (1 + inset), upper * (1 - inset))))
              for s0 in (peak_start(f, y) if start is None else [list(start)])]

    def model(theta, ff):
        return transmissibility_db(ff, theta[0], theta[1])

    best = multistart_least_squares(lambda p: w * (y - model([p["fn_Hz"], p["zeta"]], f)), space, starts)
    return curve_fit_at(model, f, y, best.vector(), names=space.names, weights=weights, nfev=best.nfev)


def level_groups(base, gap: float | None = None):
    """Labels 0, 1, ... of the base levels of a record.

    Parameters
    ----------
    base : array_like
        Base amplitudes, m/s^2 (positive).
    gap : float, optional
        Amplitudes within this factor of the next smaller one belong to the same level
        (default ``config.defaults["identification.mount.level_gap"]``).

    Returns
    -------
    ndarray of int
        The level of each row, 0 for the lowest.
    """
    gap = config.get("identification.mount.level_gap", gap)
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


def measured_peaks(data):
    """The measured peak of the transmissibility at each base level.

    Parameters
    ----------
    data : mapping
        ``base`` (m/s^2), ``f`` (Hz) and ``y`` (dB) arrays.

    Returns
    -------
    list of tuple
        ``(level m/s^2, frequency Hz, transmissibility dB)``, the lowest level first.
    """
    labels = level_groups(data["base"])
    out = []
    for g in np.unique(labels):
        rows = np.flatnonzero(labels == g)
        i = rows[np.argmax(data["y"][rows])]
        out.append((float(np.median(data["base"][rows])), float(data["f"][i]), float(data["y"][i])))
    return out
