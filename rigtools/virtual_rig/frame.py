"""Virtual shaker rig: the frame acceleration in time, as ``shaker-frame`` records.

The frame moves as the exact linkage with the actuator mounting offset
(thesis eq. 5.26) at the crank angle the motor gives it.  The motor on its
frequency inverter does not turn at an exactly constant speed: the speed has
a ripple (:class:`InverterMotor`), so the crank angle is

    theta(t) = phase0 + omega t + (depth omega / omega_r) sin(omega_r t + psi),

a speed ``omega (1 + depth cos(omega_r t + psi))``.  The frame acceleration
is formed from the frame height by central differences at the rig's internal
rate and read by the frame accelerometer of :class:`~.shaker.VirtualShaker`
(the CXL04LP3's DC-100 Hz response, its gain, white noise, the +-4 g range and
16-bit quantisation, sampled by the DAQ).  The accelerometer's axis is
vertical, so it also reads gravity, ``static_m_per_s2``; with no ripple and
no static reading the record is exactly the one
:meth:`VirtualShaker.frame_acceleration` draws from the same generator.

So the three things the one-tone model of the frame leaves out arise from the
physics, not from a formula: overtones from the linkage, sidebands from the
speed ripple, flat tops where the sensor saturates.

:class:`ReferenceExciter` is the accelerometer on a calibration exciter, a
Scotch yoke whose table moves as a pure sinusoid, read through the same
channel: a record on which the one-tone model is right.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rigtools.physics.linkage import crank_angle, frame_position_mounted
from rigtools.records import Record, make_record
from rigtools.virtual_rig.shaker import G, Accelerometer, VirtualShaker

__all__ = ["InverterMotor", "FrameRig", "ReferenceExciter", "frame_record"]


@dataclass(frozen=True)
class InverterMotor:
    """The three-phase motor on its frequency inverter, as the crank sees it.

    The crank speed is ``omega (1 + depth cos(2 pi ripple_Hz t + phase_rad))``
    about the set speed ``omega``.  The ripple of an induction motor on an
    inverter comes from its slip: an asymmetric rotor modulates the torque,
    and so the speed, at twice the slip frequency (:meth:`slip_beat`); current
    ripple of the inverter does so at its own frequencies.

    Parameters
    ----------
    ripple_Hz : float
        Frequency of the speed ripple (0 for none).
    depth : float
        Relative depth of the speed ripple (0 for a constant speed).
    phase_rad : float
        Phase of the ripple at t = 0.
    """

    ripple_Hz: float = 0.0
    depth: float = 0.0
    phase_rad: float = 0.0

    def __post_init__(self):
        if not np.isfinite(self.depth) or not 0 <= self.depth < 0.5:
            raise ValueError(f"InverterMotor.depth must lie in [0, 0.5), got {self.depth!r}")
        if self.depth > 0 and (not np.isfinite(self.ripple_Hz) or self.ripple_Hz <= 0):
            raise ValueError(f"InverterMotor.ripple_Hz must be positive when depth > 0, got {self.ripple_Hz!r}")

    @classmethod
    def slip_beat(cls, omega_rad_s: float, slip: float, depth: float, pole_pairs: int = 2,
                  phase_rad: float = 0.0) -> "InverterMotor":
        """A ripple at twice the slip frequency, ``2 s f_e``, with ``f_e = p omega / (2 pi (1 - s))``
        the inverter's electrical frequency at crank speed ``omega`` (the shaft drives the crank
        directly, eq. 5.39) for a motor of ``pole_pairs`` pole pairs (the thesis's 1375 rpm at
        50 Hz is a four-pole motor at a slip of 0.083).

        Parameters
        ----------
        omega_rad_s : float
            Crank speed.
        slip : float
            The motor's slip, in (0, 1).
        depth : float
            Relative depth of the ripple.
        pole_pairs : int
            The motor's pole pairs.
        phase_rad : float
            Phase of the ripple at t = 0.

        Returns
        -------
        InverterMotor
        """
        if not 0 < slip < 1:
            raise ValueError(f"slip must lie in (0, 1), got {slip!r}")
        f_e = pole_pairs * omega_rad_s / (2 * np.pi * (1 - slip))
        return cls(2 * slip * f_e, depth, phase_rad)

    def crank_angle(self, omega_rad_s: float, k, dt: float, phase0: float):
        """Crank angle at the instants ``k dt`` for a set speed (:func:`rigtools.physics.linkage.crank_angle`).

        Parameters
        ----------
        omega_rad_s : float
            The set speed.
        k : array_like of int
            Sample indices.
        dt : float
            The step in s.
        phase0 : float
            The crank angle at k = 0.

        Returns
        -------
        ndarray
            The crank angle in rad.
        """
        if self.depth > 0:
            theta, _, _ = crank_angle(np.asarray(k) * dt, omega_rad_s, 2 * np.pi * self.ripple_Hz,
                                      self.depth * np.cos(self.phase_rad), self.depth * np.sin(self.phase_rad))
            return theta + phase0
        return omega_rad_s * k * dt + phase0


def _read(position_m, shaker: VirtualShaker, static_m_per_s2: float, lead: int, n: int, ratio: int,
          dt: float, rng):
    """Central differences of the frame height, gravity, the accelerometer, the DAQ."""
    accel = (position_m[2:] - 2 * position_m[1:-1] + position_m[:-2]) / dt**2
    if static_m_per_s2:
        accel = accel + static_m_per_s2
    measured = shaker.accelerometer.measure(accel, 1.0 / dt, rng)
    return measured[lead::ratio][:n]


def _timing(shaker: VirtualShaker):
    ratio = int(round(shaker.internal_rate_hz / shaker.daq_rate_hz))
    n = int(round(shaker.run_s * shaker.daq_rate_hz))
    dt = 1.0 / (shaker.daq_rate_hz * ratio)
    lead = int(0.5 / shaker.daq_rate_hz / dt * shaker.daq_rate_hz)  # 0.5 s for the filters to settle
    k = np.arange(-lead - 1, n * ratio + 1)
    return ratio, n, dt, lead, k


@dataclass(frozen=True)
class FrameRig:
    """The shaker's frame accelerometer recorded in time at one operating point.

    Parameters
    ----------
    shaker : VirtualShaker
        The virtual shaker (linkage, accelerometer, DAQ and internal rates, run length).
    motor : InverterMotor
        The motor on its inverter (speed ripple).
    static_m_per_s2 : float
        The static reading along the accelerometer's axis, gravity for the vertical frame
        axis (0 for a channel zeroed before the sensor, which the CXL04LP3's range still
        limits).
    """

    shaker: VirtualShaker = field(default_factory=VirtualShaker)
    motor: InverterMotor = field(default_factory=InverterMotor)
    static_m_per_s2: float = G

    def frame_acceleration(self, x_reported_mm: float, omega_rad_s: float, rng):
        """One run at the DAQ rate, as :meth:`VirtualShaker.frame_acceleration` with the motor's
        crank angle and gravity.

        Parameters
        ----------
        x_reported_mm : float
            The carriage position targeted.
        omega_rad_s : float
            The set speed.
        rng : numpy.random.Generator
            The run's generator.

        Returns
        -------
        (ndarray, ndarray)
            Time in s and acceleration in m/s^2.
        """
        s = self.shaker
        if not np.isfinite(omega_rad_s) or omega_rad_s <= 0:
            raise ValueError(f"omega_rad_s must be positive, got {omega_rad_s!r}")
        g = s.geometry
        x_true = x_reported_mm + (g.b - s.reported_b_mm) + s.position_offset_mm
        ratio, n, dt, lead, k = _timing(s)
        phase0 = rng.uniform(0, 2 * np.pi)
        theta = self.motor.crank_angle(omega_rad_s, k, dt, phase0)
        scale = 1.0 + s.amplitude_scatter * rng.standard_normal()
        y = frame_position_mounted(x_true, theta, g) * 1e-3 * scale  # m
        daq = _read(y, s, self.static_m_per_s2, lead, n, ratio, dt, rng)
        return np.arange(n) / s.daq_rate_hz, daq

    def record(self, x_reported_mm: float, omega_rad_s: float, title: str | None = None) -> Record:
        """A ``shaker-frame`` record of one run, seeded by the shaker's seed.

        Parameters
        ----------
        x_reported_mm : float
            The carriage position targeted.
        omega_rad_s : float
            The set speed.
        title : str, optional
            The record's title.

        Returns
        -------
        Record
        """
        rng = np.random.default_rng(self.shaker.seed)
        t, a = self.frame_acceleration(x_reported_mm, omega_rad_s, rng)
        m = self.motor
        ripple = (f"speed ripple {100 * m.depth:g} % at {m.ripple_Hz:.4g} Hz" if m.depth > 0
                  else "constant speed")
        return frame_record(
            t, a, self.shaker.daq_rate_hz,
            title=title or f"frame acceleration at x = {x_reported_mm:g} mm, omega = {omega_rad_s:g} rad/s",
            source=f"virtual rig (rigtools.virtual_rig.FrameRig), seed {self.shaker.seed}",
            setpoint=f"x = {x_reported_mm:g} mm, omega = {omega_rad_s:g} rad/s, {ripple}")


@dataclass(frozen=True)
class ReferenceExciter:
    """The frame accelerometer on a calibration exciter: a Scotch yoke, whose table moves as a
    pure sinusoid ``stroke_mm sin(theta)``, on a speed-controlled motor, read through the
    same channel as on the shaker (gravity included).

    Parameters
    ----------
    accelerometer : Accelerometer
        The channel.
    motor : InverterMotor
        The exciter's motor.
    static_m_per_s2 : float
        The static reading (gravity).
    daq_rate_hz, internal_rate_hz, run_s : float
        Sampling of the run.
    seed : int
        Seed of the generator.
    """

    accelerometer: Accelerometer = field(default_factory=Accelerometer)
    motor: InverterMotor = field(default_factory=InverterMotor)
    static_m_per_s2: float = G
    daq_rate_hz: float = 1000.0
    internal_rate_hz: float = 10000.0
    run_s: float = 2.0
    seed: int = 11

    def record(self, stroke_mm: float, omega_rad_s: float, title: str | None = None) -> Record:
        """A ``shaker-frame`` record of the exciter.

        Parameters
        ----------
        stroke_mm : float
            The table's amplitude.
        omega_rad_s : float
            The set speed.
        title : str, optional
            The record's title.

        Returns
        -------
        Record
        """
        if not np.isfinite(stroke_mm) or stroke_mm <= 0:
            raise ValueError(f"stroke_mm must be positive, got {stroke_mm!r}")
        if not np.isfinite(omega_rad_s) or omega_rad_s <= 0:
            raise ValueError(f"omega_rad_s must be positive, got {omega_rad_s!r}")
        # the exciter shares the shaker's sampling; VirtualShaker carries it and the channel
        timing = VirtualShaker(accelerometer=self.accelerometer, daq_rate_hz=self.daq_rate_hz,
                               internal_rate_hz=self.internal_rate_hz, run_s=self.run_s)
        rng = np.random.default_rng(self.seed)
        ratio, n, dt, lead, k = _timing(timing)
        theta = self.motor.crank_angle(omega_rad_s, k, dt, rng.uniform(0, 2 * np.pi))
        y = stroke_mm * 1e-3 * np.sin(theta)
        a = _read(y, timing, self.static_m_per_s2, lead, n, ratio, dt, rng)
        return frame_record(np.arange(n) / self.daq_rate_hz, a, self.daq_rate_hz,
                            title=title or f"reference exciter, {stroke_mm:g} mm at {omega_rad_s:g} rad/s",
                            source=f"virtual rig (rigtools.virtual_rig.ReferenceExciter), seed {self.seed}",
                            setpoint=f"stroke {stroke_mm:g} mm, omega = {omega_rad_s:g} rad/s")


def frame_record(time_s, accel_m_per_s2, sample_rate_hz: float, **metadata) -> Record:
    """A ``shaker-frame`` record from sampled acceleration, times rounded to 1 us and
    accelerations to 0.01 mm/s^2 (far below one DAQ step of 6 mm/s^2).

    Parameters
    ----------
    time_s, accel_m_per_s2 : array_like
        The samples.
    sample_rate_hz : float
        The sampling rate.
    **metadata
        Further metadata (title, source, ...).

    Returns
    -------
    Record
    """
    t = np.asarray(time_s, float)
    a = np.asarray(accel_m_per_s2, float)
    return make_record("shaker-frame", {"time [s]": np.round(t, 6), "a [m/s^2]": np.round(a, 5)},
                       sample_rate_hz=f"{float(sample_rate_hz):g}", **metadata)
