"""Virtual calibration experiments of the shaker's components (thesis Sections 6.2 and 6.3).

* :func:`potentiometer_calibration`: the actuator is moved to a set of strokes;
  the DAQ reads the potentiometer voltage and the stroke is read off a ruler
  (0.5 mm divisions, parallax).
* :func:`inverter_experiment`: the inverter gets a set of control signals; for
  each the frame accelerometer is recorded in time (the virtual shaker) and
  the frame frequency estimated from it, as the thesis's LabVIEW routine did.
  The motor's slip varies from run to run with load and temperature.
"""
from __future__ import annotations

import numpy as np

from rigtools.physics.components import FrequencyInverter, Potentiometer
from rigtools.records import Record, make_record
from rigtools.rigs.shaker import TABLE_6_2, TABLE_6_3
from rigtools.spectra import estimate_tone
from rigtools.virtual_rig.shaker import VirtualShaker

__all__ = ["potentiometer_calibration", "inverter_experiment"]


def potentiometer_calibration(strokes_mm=None, pot: Potentiometer = TABLE_6_2, ruler_step_mm: float = 0.5,
                              parallax_mm: float = 0.3, voltage_noise_V: float = 0.002,
                              seed: int = 1) -> Record:
    """A ``potentiometer`` record: DAQ voltage and ruler stroke at a set of strokes.

    Parameters
    ----------
    strokes_mm : array_like, optional
        The true strokes (default: about every 10 mm over the stroke, jogged).
    pot : Potentiometer
        The potentiometer.
    ruler_step_mm, parallax_mm : float
        The ruler's divisions and the reading's parallax (rms).
    voltage_noise_V : float
        Rms noise of the DAQ's voltage.
    seed : int
        Seed of the generator.

    Returns
    -------
    Record
    """
    rng = np.random.default_rng(seed)
    if strokes_mm is None:  # roughly every 10 mm: the actuator is jogged, not positioned exactly
        x_true = np.clip(np.arange(0.0, 100.1, 10.0) + rng.uniform(-2.0, 2.0, 11), 0.0, 100.0)
    else:
        x_true = np.asarray(strokes_mm, float)
    y_s = pot.voltage(x_true) + voltage_noise_V * rng.standard_normal(x_true.size)
    ruler = np.round((x_true + parallax_mm * rng.standard_normal(x_true.size)) / ruler_step_mm) * ruler_step_mm
    return make_record("potentiometer", {"y_s [V]": np.round(y_s, 4), "x_s [mm]": ruler},
                       title="potentiometer calibration: DAQ voltage against a ruler (thesis Fig. 6.1)",
                       source=f"virtual rig (rigtools.virtual_rig.components), seed {seed}")


def inverter_experiment(u_omega_V=None, inverter: FrequencyInverter = TABLE_6_3, slip_sd_rad_s: float = 0.25,
                        carriage_mm: float = 50.0, seed: int = 1) -> Record:
    """An ``inverter`` record: control signal and the frame frequency estimated from the accelerometer.

    Parameters
    ----------
    u_omega_V : array_like, optional
        Control signals (default 0.5-4 V every 0.25 V).
    inverter : FrequencyInverter
        The motor on its inverter.
    slip_sd_rad_s : float
        Rms run-to-run scatter of the speed (the motor's slip).
    carriage_mm : float
        The carriage position of the runs.
    seed : int
        Seed of the generator.

    Returns
    -------
    Record
    """
    rng = np.random.default_rng(seed)
    u = np.arange(0.5, 4.01, 0.25) if u_omega_V is None else np.asarray(u_omega_V, float)
    rig = VirtualShaker(seed=seed)
    omega = []
    for ui in u:
        w_true = float(inverter.omega(ui)) + slip_sd_rad_s * rng.standard_normal()
        _, a = rig.frame_acceleration(carriage_mm, w_true, rng)
        f0 = w_true / (2 * np.pi)
        tone = estimate_tone(a, rig.daq_rate_hz, fmin_hz=0.5 * f0, fmax_hz=1.5 * f0)
        omega.append(2 * np.pi * tone.frequency_hz)
    return make_record("inverter", {"u_omega [V]": np.round(u, 3), "omega [rad/s]": np.round(omega, 3)},
                       title="frame frequency against the inverter's control signal (thesis Fig. 6.2)",
                       source=f"virtual rig (rigtools.virtual_rig.components), seed {seed}")
