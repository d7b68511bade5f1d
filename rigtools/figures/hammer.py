"""Figures of the hammer test (paper Figs. 7-8) and of the accelerance of eq. (10).

Measured curves are drawn in ``COLORS["measured"]``, the model in ``COLORS["nominal"]``,
a modal fit dashed in ``COLORS["extended"]``.  The analysis they draw is
:mod:`rigtools.identification.hammer`.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rigtools.figures.style import COLORS, LINESTYLES, PlotHandle
from rigtools.identification.hammer import FRF, ModalFit, model_accelerance
from rigtools.physics.axis import AxisParameters

__all__ = ["plot_hits", "plot_spectrum", "plot_frf", "plot_accelerance"]


def _hits(x, name, caller):
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2:
        raise ValueError(f"{caller}: {name} must be one record or an array of records (hits x samples), "
                         f"got shape {np.shape(x)}")
    return a


def plot_hits(time, force, acceleration, axes=None, window_s=(0.0, 0.4), hit: int | None = None) -> PlotHandle:
    """The hammer's force and the upper base's acceleration against time (paper Fig. 7).

    Every hit in grey, ``hit`` (default the first) in black.

    Parameters
    ----------
    time : array_like
        Time of a hit's samples [s].
    force, acceleration : array_like
        One hit or hits x samples [N], [m/s^2].
    axes : pair of Axes, optional
        Where to draw (force, acceleration).
    window_s : (float, float)
        The time range drawn.
    hit : int, optional
        The hit drawn in black.

    Returns
    -------
    PlotHandle
        ``lines`` = (force, acceleration) of the hit drawn in black.
    """
    f = _hits(force, "force", "plot_hits")
    a = _hits(acceleration, "acceleration", "plot_hits")
    t = np.asarray(time, dtype=float)
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True)
    ax_f, ax_a = axes
    k = 0 if hit is None else int(hit)
    for row_f, row_a in zip(f, a):
        ax_f.plot(1e3 * t, row_f, color="#b0b0b0", lw=0.8)
        ax_a.plot(1e3 * t, row_a, color="#b0b0b0", lw=0.8)
    (lf,) = ax_f.plot(1e3 * t, f[k], color=COLORS["measured"], lw=1.2)
    (la,) = ax_a.plot(1e3 * t, a[k], color=COLORS["measured"], lw=1.0)
    ax_f.set_ylabel("hammer force [N]")
    ax_a.set_ylabel("acceleration [m/s$^2$]")
    ax_a.set_xlabel("time [ms]")
    ax_a.set_xlim(1e3 * window_s[0], 1e3 * window_s[1])
    return PlotHandle(ax_f.figure, (ax_f, ax_a), (lf, la))


def plot_spectrum(f_Hz, amplitude, ax=None, f_max: float = 150.0, mark_Hz: float | None = None) -> PlotHandle:
    """The acceleration's peak amplitude spectrum (paper Fig. 8), with the prevalent frequency marked.

    Parameters
    ----------
    f_Hz, amplitude : array_like
        The spectrum (:func:`rigtools.identification.hammer.acceleration_spectrum`).
    ax : Axes, optional
        Where to draw.
    f_max : float
        The highest frequency drawn.
    mark_Hz : float, optional
        A frequency to mark.

    Returns
    -------
    PlotHandle
        ``lines`` = (spectrum,), ``texts`` = the mark's label.
    """
    if ax is None:
        _, ax = plt.subplots()
    f = np.asarray(f_Hz, dtype=float)
    keep = f <= f_max
    (line,) = ax.plot(f[keep], np.asarray(amplitude)[keep], color=COLORS["measured"], lw=1.2)
    texts = []
    if mark_Hz is not None:
        ax.axvline(mark_Hz, color=COLORS["reference"], ls=":", lw=1.2)
        texts.append(ax.annotate(f"{mark_Hz:.1f} Hz", xy=(mark_Hz, ax.get_ylim()[1] * 0.9), xytext=(6, 0),
                                 textcoords="offset points", color=COLORS["reference"]))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [m/s$^2$]")
    ax.set_xlim(0, f_max)
    return PlotHandle(ax.figure, (ax,), (line,), tuple(texts))


def plot_frf(frf: FRF, axes=None, models: dict | None = None, band_Hz=(20.0, 90.0), raw: FRF | None = None,
             fit: ModalFit | None = None) -> PlotHandle:
    """|H1| with the coherence below it on ``band_Hz``.

    Parameters
    ----------
    frf : FRF
        The accelerance.
    axes : pair of Axes, optional
        Where to draw (|H|, coherence).
    models : dict, optional
        ``{label: (f, H)}`` drawn in the house colours (by the label's first word).
    band_Hz : (float, float)
        The band drawn.
    raw : FRF, optional
        The FRF before the sensor's correction.
    fit : ModalFit, optional
        The modal fit, on its band.

    Returns
    -------
    PlotHandle
        ``lines`` = (raw, measured, the models, the fit, each if drawn, then the coherence).
    """
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True, height_ratios=(3, 1))
    ax_h, ax_c = axes
    f = frf.frequency_Hz
    keep = (f >= band_Hz[0]) & (f <= band_Hz[1])
    lines = []
    if raw is not None:
        (l0,) = ax_h.plot(f[keep], np.abs(raw.H[keep]), color="#a0a0a0", lw=1.0, label="measured, uncorrected")
        lines.append(l0)
    (l1,) = ax_h.plot(f[keep], np.abs(frf.H[keep]), color=COLORS["measured"], lw=1.4, label="measured H1")
    lines.append(l1)
    for label, (fm, hm) in (models or {}).items():
        key = label.split()[0].lower()
        (lm,) = ax_h.plot(fm, np.abs(hm), color=COLORS.get(key, COLORS["nominal"]),
                          ls=LINESTYLES.get(key, "-"), lw=1.4, label=label)
        lines.append(lm)
    if fit is not None:
        ff = np.linspace(*fit.band_Hz, 400)
        (lf,) = ax_h.plot(ff, np.abs(fit(ff)), color=COLORS["extended"], ls="--", lw=1.4, label="modal fit")
        lines.append(lf)
    ax_h.set_yscale("log")
    ax_h.set_ylabel("|a / F| [(m/s$^2$)/N]")
    ax_h.legend()
    (lc,) = ax_c.plot(f[keep], frf.coherence[keep], color=COLORS["measured"], lw=1.2)
    lines.append(lc)
    ax_c.set_ylim(0.0, 1.05)
    ax_c.set_ylabel("coherence [-]")
    ax_c.set_xlabel("frequency [Hz]")
    ax_c.set_xlim(*band_Hz)
    return PlotHandle(ax_h.figure, (ax_h, ax_c), tuple(lines))


def plot_accelerance(p: AxisParameters, belt_Hz: float = 48.0, belt_damping: float = 0.02, measured: FRF | None = None,
                     c_Nms: float | None = None, ax=None, band_Hz=(20.0, 90.0)) -> PlotHandle:
    """The model's accelerance with the belt at ``belt_Hz`` and ``belt_damping``, against a measured FRF.

    The inertias are fixed; the static figure and the widget of the chapter.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    belt_Hz, belt_damping : float
        The belt's free-free mode and damping ratio.
    measured : FRF, optional
        The measured accelerance.
    c_Nms : float, optional
        The viscous coefficient (the friction's local slope).
    ax : Axes, optional
        Where to draw.
    band_Hz : (float, float)
        The band drawn.

    Returns
    -------
    PlotHandle
        ``lines`` = (measured if given, model).
    """
    if ax is None:
        _, ax = plt.subplots()
    q = p.with_(belt_frequency_Hz=float(belt_Hz), belt_damping=float(belt_damping))
    f = np.linspace(band_Hz[0], band_Hz[1], 800)
    lines = []
    if measured is not None:
        keep = (measured.frequency_Hz >= band_Hz[0]) & (measured.frequency_Hz <= band_Hz[1])
        (lm,) = ax.plot(measured.frequency_Hz[keep], np.abs(measured.H[keep]), color=COLORS["measured"], lw=1.4,
                        label="measured H1")
        lines.append(lm)
    (ln,) = ax.plot(f, np.abs(model_accelerance(q, f, c_Nms)), color=COLORS["nominal"], lw=1.4,
                    label=f"model: belt {belt_Hz:.1f} Hz, zeta {belt_damping:.3f}")
    lines.append(ln)
    ax.set_yscale("log")
    ax.set_ylim(0.01, 1.0)
    ax.set_xlim(*band_Hz)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|a / F| [(m/s$^2$)/N]")
    ax.legend(loc="upper left")
    return PlotHandle(ax.figure, (ax,), tuple(lines))
