"""Chapter 14, "The experimental tests, simulated": the chapter's small analyses of virtual-platform runs.

The campaign itself is :mod:`rigtools.virtual_rig.campaign`; here is what the chapter
computes from its runs: the upper base's line at the excitation and what friction adds
above it.
"""
from __future__ import annotations

import numpy as np

from rigtools.virtual_rig.platform import PlatformRun

__all__ = ["harmonics"]


def harmonics(run: PlatformRun, f0: float, t0: float = 3.0, gap_Hz: float = 2.0) -> tuple[float, float]:
    """The upper base's true acceleration at the excitation and above it, over the settled part.

    Parameters
    ----------
    run : PlatformRun
        A virtual-platform run.
    f0 : float
        The excitation's frequency [Hz].
    t0 : float
        Where the settled part starts [s].
    gap_Hz : float
        The band above ``f0`` left out of the rest.

    Returns
    -------
    line : float
        The amplitude at the bin nearest ``f0`` [m/s^2].
    rest : float
        The rms of every bin above ``f0 + gap_Hz`` [m/s^2].
    """
    m = run.time >= t0
    f = np.fft.rfftfreq(int(m.sum()), run.time[1] - run.time[0])
    Y = 2 * np.abs(np.fft.rfft(run.top_true[m])) / m.sum()
    return Y[np.argmin(np.abs(f - f0))], np.sqrt(np.sum(Y[f > f0 + gap_Hz] ** 2 / 2))
