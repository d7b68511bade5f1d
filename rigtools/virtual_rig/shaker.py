"""Virtual shaker rig: the linkage simulated in time and measured like the real rig.

The frame height y_E(t) comes from the exact linkage with the actuator mounting
offset (thesis eq. 5.26) at a high internal rate; its acceleration is formed by
finite differences in time; the accelerometer is a second-order low-pass
(the CXL04LP3 is flat from DC to 100 Hz), optionally followed by a first-order
low-pass (an RC filter on the DAQ input, say), with a sensitivity error, white
noise, a +-4 g range and 16-bit quantisation; the DAQ samples at 1 kHz.  From
each run the rig software estimates the frame frequency and the peak
acceleration at the fundamental, as the thesis's LabVIEW routine did.  The
carriage position it reports is computed by (5.30) with the drawing's b.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import signal as sps

from rigtools.physics.accelerometer import STANDARD_GRAVITY_M_PER_S2, lowpass_gain
from rigtools.physics.linkage import ShakerGeometry, displacement_amplitude, frame_position_mounted, fundamental_amplitude
from rigtools.records import Record, make_record
from rigtools.rigs.shaker import REPORTED_B_MM, TABLE_6_1
from rigtools.spectra import estimate_tone, fit_harmonics

__all__ = ["Accelerometer", "VirtualShaker", "operating_grid"]

G = STANDARD_GRAVITY_M_PER_S2


@dataclass(frozen=True)
class Accelerometer:
    """Accelerometer and DAQ channel.

    Parameters
    ----------
    gain : float
        Sensitivity relative to the factory calibration (1 = exact).
    bandwidth_hz : float
        Corner of the sensor's own second-order Butterworth response.
    extra_lowpass_hz : float or None
        Corner of an additional first-order low-pass, or None.
    noise_m_per_s2 : float
        Rms white noise at the DAQ rate.
    range_m_per_s2 : float
        The sensor saturates beyond +- this (4 g for the CXL04LP3).
    lsb_m_per_s2 : float
        Quantisation step (16 bits over +-10 V at 0.5 V/g).
    """

    gain: float = 1.0
    bandwidth_hz: float = 100.0
    extra_lowpass_hz: float | None = None
    noise_m_per_s2: float = 0.006
    range_m_per_s2: float = 4 * G
    lsb_m_per_s2: float = 20.0 / 65536 / 0.5 * G

    def measure(self, accel, rate_hz, rng):
        """Filter, scale, add noise, clip and quantise a true acceleration.

        Parameters
        ----------
        accel : ndarray
            The true acceleration, m/s^2.
        rate_hz : float
            Its sampling rate.
        rng : numpy.random.Generator
            The noise's generator.

        Returns
        -------
        ndarray
            The reading, m/s^2.
        """
        b, a = sps.butter(2, self.bandwidth_hz, fs=rate_hz)
        y = sps.lfilter(b, a, accel)
        if self.extra_lowpass_hz is not None:
            b1, a1 = sps.butter(1, self.extra_lowpass_hz, fs=rate_hz)
            y = sps.lfilter(b1, a1, y)
        y = self.gain * y + rng.normal(0.0, self.noise_m_per_s2, y.shape)
        y = np.clip(y, -self.range_m_per_s2, self.range_m_per_s2)
        return np.round(y / self.lsb_m_per_s2) * self.lsb_m_per_s2


def operating_grid(x_mm=None, omega_rad_s=None, geometry: ShakerGeometry = TABLE_6_1,
                   max_accel_m_per_s2: float = 0.85 * 4 * G):
    """Grid of (x, omega) set points of the stroke experiment (thesis Fig. 6.3).

    Points whose peak acceleration, planned with the approximate model (5.47),
    would exceed ``max_accel_m_per_s2`` are left out, as an experimenter keeps
    the accelerometer in range.

    Parameters
    ----------
    x_mm, omega_rad_s : array_like, optional
        Carriage positions and speeds (default every 5 mm over 5-105 mm, every
        15 rad/s over 30-150 rad/s).
    geometry : ShakerGeometry
        The linkage the plan uses.
    max_accel_m_per_s2 : float
        The largest planned acceleration.

    Returns
    -------
    (ndarray, ndarray)
        x and omega of the kept set points.
    """
    x = np.arange(5.0, 105.1, 5.0) if x_mm is None else np.asarray(x_mm, float)
    w = np.arange(30.0, 150.1, 15.0) if omega_rad_s is None else np.asarray(omega_rad_s, float)
    xx, ww = np.meshgrid(x, w, indexing="ij")
    xx, ww = xx.ravel(), ww.ravel()
    planned = displacement_amplitude(xx, geometry) * 1e-3 * ww**2
    keep = planned <= max_accel_m_per_s2
    return xx[keep], ww[keep]


@dataclass(frozen=True)
class VirtualShaker:
    """The shaker rig as simulated hardware.

    Parameters
    ----------
    geometry : ShakerGeometry
        The true linkage (Table 6.1 with h = 17 mm by default).
    reported_b_mm : float
        The carriage offset b the rig software uses in (5.30).
    accelerometer : Accelerometer
        The frame accelerometer and its DAQ channel.
    position_offset_mm : float
        Constant error of the carriage position reading (true minus reported), e.g. an
        actuator whose retracted length differs from the manual's x0.
    position_noise_mm : float
        Rms error of the carriage position reading, averaged over a run (1 LSB of the
        16-bit DAQ is 0.004 mm through the 12.1 mm/V potentiometer).
    amplitude_scatter : float
        Rms relative run-to-run scatter of the frame motion (compliance of the frame and
        the mount); 0 for none.
    daq_rate_hz, internal_rate_hz, run_s : float
        Sampling of each run.
    seed : int
        Seed of the rig's random generator.
    """

    geometry: ShakerGeometry = field(default_factory=lambda: TABLE_6_1)
    reported_b_mm: float = REPORTED_B_MM
    accelerometer: Accelerometer = field(default_factory=Accelerometer)
    position_offset_mm: float = 0.0
    position_noise_mm: float = 0.03
    amplitude_scatter: float = 0.0
    daq_rate_hz: float = 1000.0
    internal_rate_hz: float = 10000.0
    run_s: float = 2.0
    seed: int = 7

    def with_(self, **changes) -> "VirtualShaker":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Fields by name.

        Returns
        -------
        VirtualShaker
        """
        return replace(self, **changes)

    def frame_acceleration(self, x_reported_mm: float, omega_rad_s: float, rng):
        """One run: the accelerometer record (time [s], a [m/s^2]) at the DAQ rate.

        ``x_reported_mm`` is the carriage position the rig software targets; the
        true position differs by b - reported_b + position_offset.

        Parameters
        ----------
        x_reported_mm : float
            The carriage position the rig software targets.
        omega_rad_s : float
            The crank speed.
        rng : numpy.random.Generator
            The run's generator (phase, scatter, noise).

        Returns
        -------
        (ndarray, ndarray)
            Time in s and acceleration in m/s^2.
        """
        g = self.geometry
        x_true = x_reported_mm + (g.b - self.reported_b_mm) + self.position_offset_mm
        ratio = int(round(self.internal_rate_hz / self.daq_rate_hz))
        n = int(round(self.run_s * self.daq_rate_hz))
        dt = 1.0 / (self.daq_rate_hz * ratio)
        # two extra samples for the central differences, a lead-in for the filters
        lead = int(0.5 / self.daq_rate_hz / dt * self.daq_rate_hz)
        k = np.arange(-lead - 1, n * ratio + 1)
        phase0 = rng.uniform(0, 2 * np.pi)
        theta = omega_rad_s * k * dt + phase0
        scale = 1.0 + self.amplitude_scatter * rng.standard_normal()
        y = frame_position_mounted(x_true, theta, g) * 1e-3 * scale  # m
        accel = (y[2:] - 2 * y[1:-1] + y[:-2]) / dt**2
        measured = self.accelerometer.measure(accel, 1.0 / dt, rng)
        daq = measured[lead::ratio][:n]
        return np.arange(n) / self.daq_rate_hz, daq

    def reading_at_fundamental(self, x_reported_mm, omega_rad_s):
        """Noise-free peak acceleration at the fundamental as the rig's accelerometer reads it.

        The reference the rig is calibrated against: the exact linkage, the true
        carriage position, the accelerometer's gain and its specified response.

        Parameters
        ----------
        x_reported_mm : array_like
            Reported carriage positions.
        omega_rad_s : array_like
            Speeds.

        Returns
        -------
        ndarray
            Peak acceleration at the fundamental, m/s^2.
        """
        g = self.geometry
        x_true = np.asarray(x_reported_mm, float) + (g.b - self.reported_b_mm) + self.position_offset_mm
        w = np.asarray(omega_rad_s, float)
        acc = self.accelerometer
        droop = lowpass_gain(w, acc.bandwidth_hz, 2)
        if acc.extra_lowpass_hz is not None:
            droop = droop * lowpass_gain(w, acc.extra_lowpass_hz, 1)
        return acc.gain * droop * 1e-3 * w**2 * fundamental_amplitude(x_true, g, n_samples=128)

    def peak_acceleration(self, x_reported_mm, omega_rad_s, rng):
        """Frame frequency and peak acceleration at the fundamental from one run.

        Parameters
        ----------
        x_reported_mm : float
            The carriage position targeted.
        omega_rad_s : float
            The crank speed.
        rng : numpy.random.Generator
            The run's generator.

        Returns
        -------
        (float, float)
            The estimated frequency in rad/s and peak acceleration in m/s^2.
        """
        _, a = self.frame_acceleration(x_reported_mm, omega_rad_s, rng)
        f_guess = omega_rad_s / (2 * np.pi)
        tone = estimate_tone(a, self.daq_rate_hz, fmin_hz=0.7 * f_guess, fmax_hz=1.3 * f_guess)
        harm = fit_harmonics(a, self.daq_rate_hz, tone.frequency_hz, n_harmonics=6)
        return 2 * np.pi * tone.frequency_hz, float(harm.amplitudes[0])

    def stroke_experiment(self, x_mm=None, omega_rad_s=None, title: str | None = None) -> Record:
        """The experiment of thesis Fig. 6.3 as a ``shaker-stroke`` record.

        For every set point (x, omega) the rig runs the shaker, estimates the
        frame frequency and the peak acceleration at the fundamental from the
        accelerometer, and logs the carriage position it reads.

        Parameters
        ----------
        x_mm, omega_rad_s : array_like, optional
            The set points (default :func:`operating_grid`).
        title : str, optional
            The record's title.

        Returns
        -------
        Record
        """
        rng = np.random.default_rng(self.seed)
        if x_mm is None and omega_rad_s is None:
            xs, ws = operating_grid(geometry=self.geometry)
        else:
            xs, ws = np.broadcast_arrays(np.asarray(x_mm, float), np.asarray(omega_rad_s, float))
        rows = []
        for x_set, w_set in zip(xs, ws):
            w_meas, a_meas = self.peak_acceleration(x_set, w_set, rng)
            x_read = x_set + self.position_noise_mm * rng.standard_normal()
            rows.append((round(x_read, 3), round(w_meas, 4), round(a_meas, 5)))
        rows = np.array(rows)
        meta = {
            "title": title or "peak frame acceleration over the operating range (thesis Fig. 6.3)",
            "source": f"virtual rig (rigtools.virtual_rig.VirtualShaker), seed {self.seed}",
            "run": f"{self.run_s:g} s at {self.daq_rate_hz:g} Hz per set point",
        }
        return make_record("shaker-stroke", {"x [mm]": rows[:, 0], "omega [rad/s]": rows[:, 1],
                                             "a [m/s^2]": rows[:, 2]}, **meta)
