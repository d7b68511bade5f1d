"""Seeded random ``shaker-frame`` records with a planted cause, by two routes.

Neither route evaluates the catalogue's model (harmonics of a crank angle with a sinusoidal
speed ripple, clipped):

* ``rig``: the time-domain virtual rig (:mod:`rigtools.virtual_rig.frame`): the exact
  linkage with the mounting offset, or the calibration exciter's Scotch yoke, turned by the
  inverter motor, differentiated by central differences at 5-10 kHz, read by the virtual
  accelerometer (second-order Butterworth at 100 Hz, gain, gravity, white noise, range,
  16-bit quantisation) and decimated to the DAQ's 1 kHz;
* ``ode`` (tests/independent_frame.py, numpy and scipy alone): a crank exciter built there
  from other physics: a slider-crank of rod ratio
  lambda (lambda = 0 is a Scotch yoke) whose crank speed is integrated explicitly
  (``solve_ivp``, RK45) from the torque balance of an induction motor on the Kloss curve,
  a friction load and a rotor asymmetry that modulates the motor torque; the acceleration
  from the analytic kinematics, read by a continuous-time second-order sensor (``lsim``, a
  corner and damping of its own), white noise, a symmetric range and a 12-bit ADC, at
  500, 1000 or 2000 Hz.

The truths the tests compare with are measured on the generated motion (the overtone from
one crank revolution of the kinematics times the sensor's gain at that frequency, the depth
from the integrated speed), not taken from the catalogue.  Causes come from a shuffled
balanced list; sizes, noise, sampling and lengths are drawn from a seeded generator.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from independent_frame import ode_record
from rigtools.physics.accelerometer import STANDARD_GRAVITY_M_PER_S2 as G
from rigtools.physics.linkage import harmonic_amplitudes
from rigtools.records import Record
from rigtools.rigs.shaker import TABLE_6_1
from rigtools.virtual_rig import Accelerometer, VirtualShaker
from rigtools.virtual_rig.frame import FrameRig, InverterMotor, ReferenceExciter
CAUSES = (None, "linkage-overtones", "speed-ripple", "sensor-saturation")


@dataclass(frozen=True)
class Case:
    """One planted record: its cause, route, seed, and the truths the diagnosis should find."""

    seed: int
    cause: str | None
    route: str
    background: tuple = ()          # causes physically present besides the planted one
    truth: dict | None = None       # filled by make_case_record

    def with_truth(self, truth: dict) -> "Case":
        return Case(self.seed, self.cause, self.route, self.background, truth)


def _butterworth_gain(f_hz, fc_hz=100.0):
    return 1.0 / np.sqrt(1.0 + (np.asarray(f_hz) / fc_hz) ** 4)


# --- route "rig": the virtual rig of rigtools ---------------------------------------------------

def _rig_case(case: Case, rng) -> tuple[Record, dict]:
    run_s = float(rng.uniform(1.5, 2.5))
    internal = float(rng.choice([5000.0, 10000.0]))
    gain = float(rng.uniform(0.9, 1.1))
    static = float(rng.choice([0.0, G]))
    cause = case.cause
    if cause == "linkage-overtones" or (cause is None and case.seed % 3 == 0):
        # the shaker itself: x and omega so that the reading stays inside the +-4 g range
        while True:
            # one tone within the noise needs the overtones small: the far end of the stroke
            x = float(rng.uniform(50.0 if cause is None else 25.0, 100.0))
            w = float(rng.uniform(40.0, 140.0))
            h = float(rng.uniform(0.0, 20.0))
            geo = TABLE_6_1.with_(h=h)
            amps = harmonic_amplitudes(x, geo, 3, 128) * 1e-3 * (np.arange(1, 4) * w) ** 2
            if gain * (amps.sum() + static) < 0.85 * 4 * G:
                break
        f0 = w / (2 * np.pi)
        a1 = amps[0] * gain * _butterworth_gain(f0)
        a2 = amps[1] * gain * _butterworth_gain(2 * f0)
        if cause is None:
            # one tone within the noise: the overtones below a seventh of the noise
            noise = float(a2 * rng.uniform(7.0, 12.0))
        else:
            noise = float(a1 * rng.uniform(0.002, 0.02))
        shaker = VirtualShaker(geometry=geo, accelerometer=Accelerometer(gain=gain, noise_m_per_s2=noise),
                               run_s=run_s, internal_rate_hz=internal, seed=case.seed)
        record = FrameRig(shaker, InverterMotor(), static).record(x, w, title="planted case, linkage")
        return record, {"A2_m_per_s2": a2, "A_m_per_s2": a1, "omega_rad_s": w, "noise": noise}
    # the calibration exciter: a pure sinusoidal stroke, on a motor that may ripple
    w = float(rng.uniform(50.0, 150.0))
    f0 = w / (2 * np.pi)
    limit = 4 * G
    motor = InverterMotor()
    truth: dict = {"omega_rad_s": w}
    if cause == "sensor-saturation":
        limit = float(rng.uniform(2.0, 4.0)) * G
        overdrive = float(rng.uniform(1.1, 1.6))
        a1 = (overdrive * limit - gain * static) / gain
        truth["limit_m_per_s2"] = limit
    else:
        a1 = float(rng.uniform(0.15, 0.85)) * (4 * G - static * gain) / gain
    if cause == "speed-ripple":
        fr = float(rng.uniform(2.0 / (run_s * 2 / 3) * 1.2, 0.6 * f0))
        depth = float(rng.uniform(0.006, 0.04))
        motor = InverterMotor(fr, depth, float(rng.uniform(0, 2 * np.pi)))
        truth.update(ripple_Hz=fr, depth=depth)
    stroke_mm = a1 / w**2 * 1e3
    a1_read = a1 * gain * _butterworth_gain(f0)
    noise = float(a1_read * rng.uniform(0.002, 0.03))
    truth.update(A_m_per_s2=a1_read, noise=noise)
    exciter = ReferenceExciter(Accelerometer(gain=gain, noise_m_per_s2=noise, range_m_per_s2=limit), motor, static,
                               internal_rate_hz=internal, run_s=run_s, seed=case.seed)
    return exciter.record(stroke_mm, w, title="planted case, exciter"), truth


def _combined_case(case: Case, rng) -> tuple[Record, dict]:
    """The shaker with a planted ripple or saturation on top of its own overtones."""
    gain = float(rng.uniform(0.9, 1.1))
    x = float(rng.uniform(40.0, 100.0))
    h = float(rng.uniform(0.0, 20.0))
    geo = TABLE_6_1.with_(h=h)
    motor = InverterMotor()
    truth: dict = {}
    if case.cause == "speed-ripple":
        while True:
            w = float(rng.uniform(60.0, 130.0))
            amps = harmonic_amplitudes(x, geo, 3, 128) * 1e-3 * (np.arange(1, 4) * w) ** 2
            if gain * (amps.sum() * 1.1 + G) < 0.85 * 4 * G:
                break
            x *= 0.9
        fr = float(rng.uniform(1.5, 0.5 * w / (2 * np.pi)))
        depth = float(rng.uniform(0.01, 0.04))
        motor = InverterMotor(fr, depth, float(rng.uniform(0, 2 * np.pi)))
        truth.update(ripple_Hz=fr, depth=depth)
    else:
        # enough speed for the reading to pass 4 g by 10-50 %
        a_target = float(rng.uniform(1.1, 1.5)) * 4 * G / gain - G
        w = float(np.sqrt(a_target / (harmonic_amplitudes(x, geo, 1, 128)[0] * 1e-3)))
        truth["limit_m_per_s2"] = 4 * G
    f0 = w / (2 * np.pi)
    a2 = float(harmonic_amplitudes(x, geo, 2, 128)[1] * 1e-3 * (2 * w) ** 2 * gain * _butterworth_gain(2 * f0))
    noise = float(rng.uniform(0.005, 0.05))
    truth.update(A2_m_per_s2=a2, omega_rad_s=w, noise=noise)
    shaker = VirtualShaker(geometry=geo, accelerometer=Accelerometer(gain=gain, noise_m_per_s2=noise),
                           run_s=2.0, internal_rate_hz=5000.0, seed=case.seed)
    return FrameRig(shaker, motor, G).record(x, w, title="planted case, linkage with a second cause"), truth


# --- the cases ---------------------------------------------------------------------------------

def draw_cases(n: int, master_seed: int):
    """``n`` single-cause cases: a shuffled balanced list of causes, routes alternating."""
    rng = np.random.default_rng(master_seed)
    causes = [CAUSES[i % len(CAUSES)] for i in range(n)]
    rng.shuffle(causes)
    return [Case(int(rng.integers(1 << 30)), c, ("rig", "ode")[i % 2]) for i, c in enumerate(causes)]


def draw_combined_cases(n: int, master_seed: int):
    """``n`` cases of the shaker's linkage with a planted ripple or saturation besides."""
    rng = np.random.default_rng(master_seed)
    causes = [("speed-ripple", "sensor-saturation")[i % 2] for i in range(n)]
    rng.shuffle(causes)
    return [Case(int(rng.integers(1 << 30)), c, "combined", ("linkage-overtones",)) for c in causes]


def make_case_record(case: Case) -> tuple[Record, Case]:
    """The record of ``case`` and the case with its measured truths."""
    rng = np.random.default_rng(case.seed)
    maker = {"rig": _rig_case, "ode": lambda c, r: ode_record(c.cause, r), "combined": _combined_case}[case.route]
    record, truth = maker(case, rng)
    return record, case.with_truth(truth)
