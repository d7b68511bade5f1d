"""Chapter 12, "Vibration control": the chapter's runs of the virtual platform.

The design model is :mod:`rigtools.design.vibration`; here the chapter's comparisons of the
virtual platform (:mod:`rigtools.virtual_rig.platform`) against it: the isolation ratio of a
sinusoidal base on a quiet or a real axis, with or without the friction compensation.
"""
from __future__ import annotations

from typing import Callable

from rigtools.design.vibration import VibrationDesign
from rigtools.physics.friction import symmetric_friction
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import tone_amplitude
from rigtools.virtual_rig.platform import PlatformHardware, PlatformRun, Sensors, VirtualPlatformAxis, sine_base

__all__ = ["quiet_hardware", "dwell", "isolation"]


def quiet_hardware(name: str = "y") -> PlatformHardware:
    """Axis ``name`` with its viscous friction only, no torque ripple and noiseless accelerometers.

    Parameters
    ----------
    name : str
        The axis.

    Returns
    -------
    PlatformHardware
    """
    p = axis(name)
    return PlatformHardware(p, friction=symmetric_friction(0.0, p.c_Nms, vs_rad_per_s=p.friction.vs_rad_per_s),
                            torque_noise_Nm=0.0, sensors=Sensors(accel_noise_m_per_s2=0.0))


def dwell(hw: PlatformHardware, d: VibrationDesign, compensation: Callable | None, f_Hz: float,
          amplitude: float = 4.0, duration_s: float = 6.0, seed: int = 3) -> PlatformRun:
    """A sinusoidal base of ``amplitude`` m/s^2 at ``f_Hz`` under the design ``d``.

    Parameters
    ----------
    hw : PlatformHardware
        The axis.
    d : VibrationDesign
        Its controller.
    compensation : callable or None
        The friction compensation (None: the design's viscous part).
    f_Hz, amplitude : float
        The base's frequency and acceleration amplitude.
    duration_s : float
        The run's length.
    seed : int
        The noise's seed.

    Returns
    -------
    PlatformRun
    """
    return VirtualPlatformAxis(hw, d, compensation, seed=seed).run(duration_s, base=sine_base(f_Hz, amplitude))


def isolation(run: PlatformRun, f_Hz: float, t0: float = 3.0) -> float:
    """Base over top amplitude at ``f_Hz`` from the measured signals after ``t0``.

    Parameters
    ----------
    run : PlatformRun
        A run.
    f_Hz : float
        The excitation.
    t0 : float
        Where the settled part starts [s].

    Returns
    -------
    float
    """
    m = run.time >= t0
    return tone_amplitude(run.time[m], run.base[m], f_Hz) / tone_amplitude(run.time[m], run.top[m], f_Hz)
