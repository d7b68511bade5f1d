"""Figures of the spectrum and tone chapter (thesis Section 4.4), in the house style.

* :func:`plot_amplitude_spectrum`: the amplitude spectrum (4.47)/(4.48) of a record;
* :func:`plot_leakage`: the leakage of a tone between DFT bins, and zero padding;
* :func:`plot_tone_efficiency`: a Monte Carlo of the tone estimators against the
  Cramer-Rao bound (:func:`rigtools.spectra.tone_monte_carlo`).
"""
from __future__ import annotations

import numpy as np

from rigtools.figures.style import COLORS, PlotHandle, new_axes
from rigtools.spectra import ToneEfficiency, amplitude_spectrum

__all__ = ["plot_amplitude_spectrum", "plot_leakage", "plot_tone_efficiency"]


def plot_amplitude_spectrum(signal, sample_rate_hz, pad_factor: int = 1, ax=None, *, label=None,
                            color=None, ylabel: str = "amplitude [-]", window: str | None = None):
    """Draw the amplitude spectrum (4.47)/(4.48) of ``signal``.

    Without padding the bins are drawn as stems (the DFT samples the truncated
    DTFT, 4.43); with padding as a line (the denser sampling of 4.46).

    Parameters
    ----------
    signal : array_like
        Samples, uniformly spaced.
    sample_rate_hz : float
        Sampling rate.
    pad_factor : int
        Zero padding M / N (1: none).
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).
    label, color : optional
        Legend label and colour of the line.
    ylabel : str
        The y label, with its unit.
    window : str, optional
        A :func:`scipy.signal.get_window` name.

    Returns
    -------
    PlotHandle
        ``lines`` = (the spectrum,).
    """
    f, amp = amplitude_spectrum(signal, sample_rate_hz, pad_factor, window)
    _, ax = new_axes(ax)
    color = color or (COLORS["measured"] if pad_factor == 1 else COLORS["nominal"])
    if pad_factor == 1:
        ax.vlines(f, 0.0, amp, color=color, lw=0.8)
        (line,) = ax.plot(f, amp, ls="none", marker=".", ms=3, color=color, label=label)
    else:
        (line,) = ax.plot(f, amp, color=color, lw=1.0, label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, f[-1])
    ax.set_ylim(bottom=0)
    return PlotHandle(ax.figure, (ax,), (line,))


def plot_leakage(offset_bins: float = 0.4, pad_factor: int = 8, n_samples: int = 64, ax=None):
    """Leakage of a unit tone ``offset_bins`` from a DFT bin: its DFT bins and its zero-padded
    spectrum (the |Dirichlet kernel|), against frequency in bins.

    The bins read ``|sin(pi d) / (N sin(pi d / N))|`` at offset ``d`` from the tone, so the peak
    bin is low by the scalloping factor; zero padding samples the same kernel more densely.

    Parameters
    ----------
    offset_bins : float
        The tone's distance from a bin, in [0, 1] bins.
    pad_factor : int
        Zero padding of the dense spectrum.
    n_samples : int
        Record length N (at least 8).
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).

    Returns
    -------
    PlotHandle
        ``lines`` = (the DFT bins, the padded spectrum); ``texts`` = (the peak's label,).
    """
    n = int(n_samples)
    if n < 8:
        raise ValueError("plot_leakage: n_samples must be at least 8")
    if not np.isfinite(offset_bins) or not 0 <= offset_bins <= 1:
        raise ValueError("plot_leakage: offset_bins must lie in [0, 1]")
    if int(pad_factor) != pad_factor or pad_factor < 1:
        raise ValueError("plot_leakage: pad_factor must be a positive integer")
    k0 = n // 4
    x = np.cos(2 * np.pi * (k0 + offset_bins) * np.arange(n) / n)
    _, ax = new_axes(ax)
    fz, az = amplitude_spectrum(x, float(n), int(pad_factor))
    f1, a1 = amplitude_spectrum(x, float(n))
    window = (fz > k0 - 6) & (fz < k0 + 7)
    (padded,) = ax.plot(fz[window], az[window], color=COLORS["nominal"], lw=1.2,
                        label=f"zero padded, M = {int(pad_factor)}N")
    w1 = (f1 > k0 - 6) & (f1 < k0 + 7)
    ax.vlines(f1[w1], 0, a1[w1], color=COLORS["measured"], lw=1.0)
    (bins,) = ax.plot(f1[w1], a1[w1], "o", color=COLORS["measured"], ms=4, label="DFT bins (4.47)")
    ax.axvline(k0 + offset_bins, color=COLORS["reference"], ls=":", lw=1.2)
    peak = float(a1.max())
    txt = ax.text(0.02, 0.95, f"tone at bin {k0 + offset_bins:.2f}: highest bin reads {peak:.3f}",
                  transform=ax.transAxes, va="top", fontsize=9)
    ax.set_xlabel("frequency [bins]")
    ax.set_ylabel("amplitude [-]")
    ax.set_ylim(0, 1.1)
    ax.legend(loc="upper right")
    return PlotHandle(ax.figure, (ax,), (bins, padded), (txt,))


def plot_tone_efficiency(study: ToneEfficiency, parameter: str = "frequency_hz", ax=None):
    """Mean squared error against SNR, log axes, with the exact Cramer-Rao bound.

    Parameters
    ----------
    study : ToneEfficiency
        A :func:`rigtools.spectra.tone_monte_carlo` study.
    parameter : str
        ``"frequency_hz"`` or ``"amplitude"``.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).

    Returns
    -------
    PlotHandle
        ``lines`` = (estimate_tone, zero_padded_peak, the bound).
    """
    if parameter not in study.crlb:
        raise ValueError(f"plot_tone_efficiency: parameter must be one of {sorted(study.crlb)}")
    _, ax = new_axes(ax)
    snr = study.snr_db
    (ml,) = ax.semilogy(snr, study.mse["estimate_tone"][parameter], "o", color=COLORS["extended"],
                        label="estimate_tone (maximum likelihood)")
    (zp,) = ax.semilogy(snr, study.mse["zero_padded_peak"][parameter], "s", color=COLORS["approximate"],
                        mfc="none", label="zero-padded peak, M = 8N (thesis)")
    (bound,) = ax.semilogy(snr, study.crlb[parameter], color=COLORS["reference"], lw=1.4,
                           label="Cramér-Rao bound (exact, unknown offset)")
    unit = {"frequency_hz": "MSE of frequency [cycles$^2$/sample$^2$]",
            "amplitude": "MSE of amplitude [A$^2$]"}[parameter]
    ax.set_xlabel("SNR $A^2/2\\sigma^2$ [dB]")
    ax.set_ylabel(unit)
    ax.legend(loc="lower left")
    return PlotHandle(ax.figure, (ax,), (ml, zp, bound))
