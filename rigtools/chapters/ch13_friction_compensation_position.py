"""Chapter 13, "Friction compensation and position control": the chapter's runs of the virtual platform.

The closed forms of the chapter are the design's (:mod:`rigtools.design.vibration`), its
figures :mod:`rigtools.figures.position`; what is here runs the virtual platform
(:mod:`rigtools.virtual_rig.platform`) for the chapter's experiments: one axis under the
paper's design with a share of the identified friction compensation read at one of
:data:`COMPENSATION_SPEEDS`, the references of its slow move and its hold, and the
tracking statistics it prints.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from rigtools.design.vibration import VibrationDesign, paper_design
from rigtools.physics.friction import Friction
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import compensation_for
from rigtools.virtual_rig.platform import PlatformHardware, PlatformRun, VirtualPlatformAxis

__all__ = ["COMPENSATION_SPEEDS", "simulate", "slow_move_reference", "hold_reference", "error_stats"]

TAU = 2 * math.pi

#: The speed the compensation reads, as the virtual platform's ``reference_fallback_rad_per_s``:
#: the filtered encoder speed only; the set-point's speed where the encoder's is below the
#: virtual platform's default fallback (0.5 rad/s; None: that default); the set-point's speed only
#: (a pure feedforward).
COMPENSATION_SPEEDS = {"measured": 0.0, "blended": None, "set-point": math.inf}


def simulate(name: str = "x", duration_s: float = 8.0, x_ref: Callable | None = None, base: Callable | None = None,
             share: float | None = 1.0, speed: str = "blended", seed: int = 1, design: VibrationDesign | None = None,
             friction: Friction | None = None) -> PlatformRun:
    """One run of the virtual platform's axis ``name`` under the paper's design (or ``design``).

    Parameters
    ----------
    name : str
        The axis.
    duration_s : float
        The run's length.
    x_ref, base : callable, optional
        The set-point x_ref(t) [m] and the base acceleration a_b(t) [m/s^2].
    share : float or None
        Times the identified friction compensation
        (:func:`rigtools.virtual_rig.campaign.compensation_for`; 0: none at all; None: only the
        design's linear viscous compensation).
    speed : str
        The speed the compensation reads, a key of :data:`COMPENSATION_SPEEDS`.
    seed : int
        The noise's seed.
    design : VibrationDesign, optional
        Instead of the paper's.
    friction : Friction, optional
        Replaces the axis's friction law in the hardware.

    Returns
    -------
    PlatformRun
    """
    if speed not in COMPENSATION_SPEEDS:
        raise ValueError(f"simulate: speed must be one of {list(COMPENSATION_SPEEDS)}, got {speed!r}")
    d = paper_design(name) if design is None else design
    comp = None if share is None else compensation_for(name, share=share)
    fallback = COMPENSATION_SPEEDS[speed]
    extra = {} if fallback is None else {"reference_fallback_rad_per_s": fallback}
    sim = VirtualPlatformAxis(PlatformHardware(axis(name), friction=friction), d, comp, seed=seed, **extra)
    return sim.run(duration_s, base=base, x_ref=x_ref)


def slow_move_reference(amplitude_m: float = 0.020, f_Hz: float = 0.25) -> Callable:
    """x_ref(t) = X (1 - cos w t): a sinusoid of amplitude X about X that starts at rest
    (a reversal) at t = 0, so that the run starts without a step of speed.

    Parameters
    ----------
    amplitude_m : float
        X.
    f_Hz : float
        Its frequency.

    Returns
    -------
    callable
        x_ref(t) [m].
    """
    if not (amplitude_m > 0 and f_Hz > 0):
        raise ValueError("slow_move_reference: amplitude_m and f_Hz must be positive")
    w = TAU * f_Hz

    def ref(t):
        return amplitude_m * (1.0 - np.cos(w * np.asarray(t, dtype=float)))
    return ref


def hold_reference(amplitude_m: float = 0.020, move_s: float = 2.0) -> Callable:
    """A move of 2 X in ``move_s`` (half a cosine), then a hold at 2 X.

    Parameters
    ----------
    amplitude_m : float
        X.
    move_s : float
        The move's duration.

    Returns
    -------
    callable
        x_ref(t) [m].
    """
    if not (amplitude_m > 0 and move_s > 0):
        raise ValueError("hold_reference: amplitude_m and move_s must be positive")
    w = math.pi / move_s

    def ref(t):
        tt = np.clip(np.asarray(t, dtype=float), 0.0, move_s)
        return amplitude_m * (1.0 - np.cos(w * tt))
    return ref


def error_stats(run, t0: float = 0.0, t1: float | None = None) -> dict[str, float]:
    """rms, largest and peak-to-peak tracking error [mm] (encoder less set-point) of a run.

    Parameters
    ----------
    run : PlatformRun
        A virtual-platform run.
    t0, t1 : float
        The window [s] (``t1`` None: to the end).

    Returns
    -------
    dict
        ``rms_mm``, ``max_mm``, ``ptp_mm``, ``mean_mm``.
    """
    t = np.asarray(run.time)
    m = (t >= t0) & (t <= (t[-1] if t1 is None else t1))
    if np.count_nonzero(m) < 10:
        raise ValueError("error_stats: fewer than 10 samples in the window")
    e = 1e3 * (np.asarray(run.x_encoder) - np.asarray(run.x_ref))[m]
    return {"rms_mm": float(np.sqrt(np.mean(e ** 2))), "max_mm": float(np.max(np.abs(e))),
            "ptp_mm": float(np.ptp(e)), "mean_mm": float(np.mean(e))}

