"""Signal conditioning of the platform accelerometers: AC coupling and anti-alias low-pass (Chapter 9)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import scipy.signal as sig

__all__ = ["Conditioning", "conditioning"]

_TAU = 2 * math.pi
_s = ct.tf("s")


@dataclass(frozen=True)
class Conditioning:
    """The accelerometer's signal conditioning: AC coupling and anti-alias low-pass.

    Parameters
    ----------
    highpass_Hz : float
        Corner of the first-order high-pass (0: none).
    lowpass_Hz : float
        Corner of the Butterworth low-pass (0: none).
    lowpass_order : int
        Order of the low-pass.
    """

    highpass_Hz: float = 0.2
    lowpass_Hz: float = 60.0
    lowpass_order: int = 2

    def tf(self) -> ct.TransferFunction:
        """H_c(s), :func:`conditioning` of this conditioning.

        Returns
        -------
        control.TransferFunction
        """
        return conditioning(self)


def conditioning(c: Conditioning) -> ct.TransferFunction:
    """H_c(s): first-order high-pass times a Butterworth low-pass.

    Parameters
    ----------
    c : Conditioning
        The corners and the low-pass's order.

    Returns
    -------
    control.TransferFunction
    """
    wh, wl = _TAU * c.highpass_Hz, _TAU * c.lowpass_Hz
    H = ct.tf([1.0], [1.0])
    if c.highpass_Hz:
        H = H * (_s / wh) / (1 + _s / wh)
    if c.lowpass_Hz:
        b, a = sig.butter(c.lowpass_order, wl, analog=True)
        H = H * ct.tf(b, a)
    return H
