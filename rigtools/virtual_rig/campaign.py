"""The paper's experimental campaign (Section VI), run on the virtual platform.

The four tests, exactly as the paper lists them:

1. the lower base shaken along y, 5 Hz, 4 m/s^2, the upper base held in place;
2. along z, 9 Hz, 4 m/s^2, held in place;
3. along x, 5 Hz, 4 m/s^2, while the upper base follows a circle of 75 mm radius
   in the xz plane;
4. a sweep along y, 3-10 Hz, 6 m/s^2.

What the paper does not say, and we chose: the circle's period (8 s, so that its
speed, 59 mm/s, and its acceleration, 46 mm/s^2, stay far below the position
loop's band), the sweep's rate (0.5 Hz/s, 14 s), the runs' length (6 s, the
first 3 s to settle), the friction compensation (the identified Stribeck curve of
Chapter 10, with a dead band below 0.25 rad/s) and the sensors' noise
(:class:`rigtools.virtual_rig.platform.Sensors`).

The position error is the encoder's travel less the set-point, low-passed at
2 Hz (zero phase): below the vibration band.  Above it the travel must move --
the upper base stays still only if the axis travels against the lower base -- so
the vibration-band part is stroke, not error.

The isolation ratio is the lower base's acceleration amplitude over the upper
base's at the excitation frequency, from both measured (conditioned) signals
by a least-squares sinusoid over the settled part; for the sweep, the
magnitude of the H1 estimate of top/base (Welch, 1 s segments) between 3 and
10 Hz.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy import signal

from rigtools.design.compensation import compensation_torque
from rigtools.rigs.platform import axis
from rigtools.design.vibration import VibrationDesign, improved_design, paper_design
from rigtools.virtual_rig.platform import (PlatformHardware, PlatformRun, Sensors, VirtualPlatformAxis,
                                    circle_reference, sine_base, sweep_base)

__all__ = ["TestSpec", "TESTS", "TestResult", "run_test", "run_campaign", "tone_amplitude",
           "sweep_isolation", "dwell_isolation", "tracking_error_m", "compensation_for", "hardware_for", "CIRCLE_RADIUS_M", "CIRCLE_PERIOD_S",
           "PAPER_RESULTS"]

CIRCLE_RADIUS_M = 0.075
CIRCLE_PERIOD_S = 8.0
SETTLE_S = 3.0

#: what the paper reports: attenuation "about four times" (test 3, Fig. 18) and
#: "three times" at 10 Hz (test 4, Fig. 19); tests 1 and 2 "significantly lower".
PAPER_RESULTS = {"test3_x_5Hz": 4.0, "test4_at_10Hz": 3.0}


@dataclass(frozen=True)
class TestSpec:
    """One of the paper's tests (Section VI).

    Attributes
    ----------
    number : int
        1-4.
    axis : str
        The shaken axis.
    kind : str
        ``"sine"`` or ``"sweep"``.
    f_Hz, amplitude_m_per_s2 : float
        The base's frequency (a sweep's start) and acceleration amplitude.
    f1_Hz : float
        A sweep's end frequency.
    circle : bool
        The upper base follows the circle in xz meanwhile.
    duration_s : float
        The run's length.
    title : str
        As the book prints it.
    """

    number: int
    axis: str
    kind: str                 # "sine" or "sweep"
    f_Hz: float
    amplitude_m_per_s2: float
    f1_Hz: float = 0.0
    circle: bool = False
    duration_s: float = 6.0
    title: str = ""


TESTS = {
    1: TestSpec(1, "y", "sine", 5.0, 4.0, title="y, 5 Hz, 4 m/s^2, upper base held"),
    2: TestSpec(2, "z", "sine", 9.0, 4.0, title="z, 9 Hz, 4 m/s^2, upper base held"),
    3: TestSpec(3, "x", "sine", 5.0, 4.0, circle=True, duration_s=12.0,
                title="x, 5 Hz, 4 m/s^2, 75 mm circle in xz"),
    4: TestSpec(4, "y", "sweep", 3.0, 6.0, f1_Hz=10.0, duration_s=15.0, title="y sweep 3-10 Hz, 6 m/s^2"),
}


def compensation_for(name: str, share: float = 1.0, dead_band_rad_per_s: float = 0.25) -> Callable:
    """The friction compensation of axis ``name``: ``share`` times the identified Stribeck curve
    (Ch. 10), zero below ``dead_band_rad_per_s`` and rising linearly to full at twice it.

    Why a dead band and not a ramp through zero: a ramp is a negative damping of
    T_s / v_band at standstill (0.2 N m s/rad for a 0.5 rad/s ramp, 150 times the viscous
    coefficient); fed by a noisy encoder speed it drives the belt mode into a limit cycle at
    rest (about 68 Hz, 0.4 m/s^2 rms on the upper base in the virtual platform).  Below the
    dead band the axis may stick -- at a speed of 0.25 rad/s, 0.8 mm/s.

    Parameters
    ----------
    name : str
        The axis ('x', 'y' or 'z').
    share : float
        The compensation's share of the friction law.
    dead_band_rad_per_s : float
        The dead band [rad/s].

    Returns
    -------
    Callable
    """
    fr = axis(name).friction
    v0 = float(dead_band_rad_per_s)
    if not v0 > 0:
        raise ValueError(f"compensation_for: dead_band_rad_per_s must be positive, got {dead_band_rad_per_s!r}")
    return lambda w: compensation_torque(w, fr, dead_band_rad_per_s=v0, v_band_rad_per_s=v0, share=share)


def tone_amplitude(t, y, f_Hz: float) -> float:
    """Amplitude of the sinusoid at ``f_Hz`` in ``y`` (least squares with an offset).

    Parameters
    ----------
    t : array_like
        Times [s].
    y : array_like
        The signal.
    f_Hz : array_like
        Frequencies [Hz].

    Returns
    -------
    float
    """
    X = np.column_stack([np.sin(2 * np.pi * f_Hz * t), np.cos(2 * np.pi * f_Hz * t), np.ones_like(t)])
    c = np.linalg.lstsq(X, y, rcond=None)[0]
    return float(math.hypot(c[0], c[1]))


def sweep_isolation(run: PlatformRun, f0: float, f1: float, segment_s: float = 1.0):
    """(f, base/top isolation ratio) from the H1 estimate over the sweep, f0 <= f <= f1.

    Parameters
    ----------
    run : PlatformRun
        A virtual-platform run.
    f0 : float
        Start frequency [Hz].
    f1 : float
        End frequency [Hz].
    segment_s : float
        Welch segment length [s].
    """
    fs = 1.0 / (run.time[1] - run.time[0])
    m = run.time >= 1.0
    nper = int(segment_s * fs)
    f, Pbb = signal.welch(run.base[m], fs, nperseg=nper)
    _, Pbt = signal.csd(run.base[m], run.top[m], fs, nperseg=nper)
    band = (f >= f0) & (f <= f1)
    return f[band], np.abs(Pbb[band] / Pbt[band])


@dataclass
class TestResult:
    """A test run on the virtual platform.

    Attributes
    ----------
    spec : TestSpec
        The test.
    design : str
        The design's name.
    runs : dict
        Axis name -> PlatformRun.
    isolation : float
        Base over top at the excitation (the smallest over the band for the sweep).
    position_error_mm_rms : float
        Of the excited axis, encoder against set-point, below 2 Hz.
    circle_error_mm_rms : float or None
        The circle's radial error (test 3).
    sweep : tuple or None
        (f, ratio) of test 4.
    isolation_true : float
        From the true accelerations (no sensor).
    isolation_rms : float
        rms base over rms top over the settled part (harmonics included).
    """

    spec: TestSpec
    design: str
    runs: dict                       # axis name -> PlatformRun
    isolation: float                 # base/top at the excitation (min over the band for the sweep)
    position_error_mm_rms: float     # of the excited axis, encoder against set-point
    circle_error_mm_rms: float | None = None
    sweep: tuple | None = None       # (f, ratio) for test 4
    isolation_true: float = float("nan")  # from the true accelerations (no sensor)
    isolation_rms: float = float("nan")   # rms base over rms top, settled part: harmonics included

    @property
    def run(self) -> PlatformRun:
        return self.runs[self.spec.axis]


def _settled(run):
    return run.time >= SETTLE_S


def tracking_error_m(run: PlatformRun, fc_Hz: float = 2.0) -> np.ndarray:
    """Encoder travel less set-point, zero-phase low-passed at ``fc_Hz`` [m].

    Parameters
    ----------
    run : PlatformRun
        A virtual-platform run.
    fc_Hz : float
        The low-pass corner [Hz].

    Returns
    -------
    np.ndarray
    """
    fs = 1.0 / (run.time[1] - run.time[0])
    sos = signal.butter(2, fc_Hz, fs=fs, output="sos")
    return signal.sosfiltfilt(sos, run.x_encoder - run.x_ref)


def run_test(number: int, design: Callable[[str], VibrationDesign] = paper_design, seed: int = 0,
             hardware: Callable[[str], PlatformHardware] | None = None, compensation: bool = True) -> TestResult:
    """Simulate test ``number`` (1-4) with the design ``design(axis)`` on every moving axis.

    Parameters
    ----------
    number : int
        The test (1-4).
    design : VibrationDesign
        The design.
    seed : int
        The noise's seed.
    hardware : callable, optional
        Axis name -> PlatformHardware.
    compensation : bool
        Run the friction compensation.

    Returns
    -------
    TestResult
    """
    if number not in TESTS:
        raise ValueError(f"run_test: the paper has tests 1-4, not {number!r}")
    spec = TESTS[number]
    hw = hardware or (lambda a: hardware_for(design(a)))
    if spec.kind == "sine":
        base = sine_base(spec.f_Hz, spec.amplitude_m_per_s2)
    else:
        base = sweep_base(spec.f_Hz, spec.f1_Hz, spec.duration_s - 1.0, spec.amplitude_m_per_s2)
    axes = ("x", "z") if spec.circle else (spec.axis,)
    runs = {}
    for i, a in enumerate(axes):
        ref = circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, a) if spec.circle else None
        sim = VirtualPlatformAxis(hw(a), design(a), compensation_for(a) if compensation else None,
                                  seed=seed + 17 * i)
        runs[a] = sim.run(spec.duration_s, base=base if a == spec.axis else None, x_ref=ref)
    run = runs[spec.axis]
    m = _settled(run)
    err = 1e3 * tracking_error_m(run)[m]
    sweep = None
    if spec.kind == "sine":
        iso = tone_amplitude(run.time[m], run.base[m], spec.f_Hz) / tone_amplitude(run.time[m], run.top[m], spec.f_Hz)
        iso_true = (tone_amplitude(run.time[m], run.base_true[m], spec.f_Hz)
                    / tone_amplitude(run.time[m], run.top_true[m], spec.f_Hz))
    else:
        f, ratio = sweep_isolation(run, spec.f_Hz, spec.f1_Hz)
        iso, iso_true, sweep = float(ratio.min()), float("nan"), (f, ratio)
    circle = None
    if spec.circle:
        ex, ez = tracking_error_m(runs["x"]), tracking_error_m(runs["z"])
        circle = float(1e3 * np.sqrt(np.mean((ex ** 2 + ez ** 2)[m])))
    iso_rms = float(np.std(run.base[m]) / np.std(run.top[m]))
    return TestResult(spec, design(spec.axis).name, runs, float(iso), float(np.sqrt(np.mean(err ** 2))), circle,
                      sweep, float(iso_true), iso_rms)


def hardware_for(d: VibrationDesign) -> PlatformHardware:
    """The axis of design ``d`` with the accelerometer conditioning the design specifies (the
    conditioning is electronics, part of a design; the motor, screw, belt and stroke are not).

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    PlatformHardware
    """
    return PlatformHardware(d.axis, sensors=Sensors(conditioning=d.conditioning))


def run_campaign(design=paper_design, seed: int = 0) -> dict[int, TestResult]:
    """All four tests with ``design``.

    Parameters
    ----------
    design : VibrationDesign
        The design.
    seed : int
        The noise's seed.

    Returns
    -------
    dict[int, TestResult]
    """
    return {n: run_test(n, design, seed=seed) for n in TESTS}


def dwell_isolation(design=improved_design, name: str = "y", f_Hz=tuple(range(1, 11)),
                    amplitude: float = 4.0, table_stroke_m: float = 0.05, seed: int = 0):
    """Isolation at sinusoidal dwells 1-10 Hz: amplitude ``amplitude`` m/s^2, reduced where the
    shaking table's stroke ``table_stroke_m`` (50 mm) limits it (2 m/s^2 at 1 Hz).
    Returns (f, ratio, peak travel [mm], peak torque [N m]).

    Parameters
    ----------
    design : VibrationDesign
        The design.
    name : str
        The axis ('x', 'y' or 'z').
    f_Hz : array_like
        Frequencies [Hz].
    amplitude : float
        Acceleration amplitude [m/s^2].
    table_stroke_m : float
        The shaking table's stroke [m].
    seed : int
        The noise's seed.
    """
    out = []
    for f in f_Hz:
        A = min(amplitude, (2 * np.pi * f) ** 2 * table_stroke_m)
        sim = VirtualPlatformAxis(hardware_for(design(name)), design(name), compensation_for(name), seed=seed)
        run = sim.run(6.0, base=sine_base(f, A))
        m = _settled(run)
        out.append((f, tone_amplitude(run.time[m], run.base[m], f) / tone_amplitude(run.time[m], run.top[m], f),
                    1e3 * np.max(np.abs(run.x)), np.max(np.abs(run.command))))
    a = np.array(out)
    return a[:, 0], a[:, 1], a[:, 2], a[:, 3]
