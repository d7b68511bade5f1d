"""Seeded random ``shaker-frame`` records with a planted cause, by two routes.

Neither route evaluates the catalogue's model (harmonics of a crank angle with a sinusoidal
speed ripple, clipped):

* ``rig``: the time-domain virtual rig (:mod:`rigtools.virtual_rig.frame`): the exact
  linkage with the mounting offset, or the calibration exciter's Scotch yoke, turned by the
  inverter motor, differentiated by central differences at 5-10 kHz, read by the virtual
  accelerometer (second-order Butterworth at 100 Hz, gain, gravity, white noise, range,
  16-bit quantisation) and decimated to the DAQ's 1 kHz;
* ``ode``: a crank exciter built here from other physics: a slider-crank of rod ratio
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
from scipy import signal as sps
from scipy.integrate import solve_ivp

from rigtools.records import Record
from rigtools.physics.linkage import TABLE_6_1, harmonic_amplitudes
from rigtools.virtual_rig import Accelerometer, VirtualShaker
from rigtools.virtual_rig.frame import FrameRig, InverterMotor, ReferenceExciter, frame_record

G = 9.80665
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


# --- route "ode": a slider-crank exciter on an induction motor, integrated ----------------------

@dataclass(frozen=True)
class _Exciter:
    r_m: float                 # crank radius
    rod_ratio: float           # lambda = r / l (0: Scotch yoke)
    omega_sync: float          # synchronous speed the inverter sets, rad/s
    inertia: float = 0.004     # kg m^2, motor and crank
    breakdown_Nm: float = 9.5  # Kloss breakdown torque (2.5 x the rated 3.8 N m of 0.55 kW at 1375 rpm)
    slip_k: float = 0.25       # Kloss breakdown slip
    friction_Nm: float = 2.0   # the exciter's load
    asym: float = 0.0          # rotor asymmetry: relative torque modulation
    asym_Hz: float = 0.0
    asym_phase: float = 0.0

    def torque(self, t, w):
        s = (self.omega_sync - w) / self.omega_sync
        t_motor = 2 * self.breakdown_Nm / (s / self.slip_k + self.slip_k / s) if s != 0 else 0.0
        mod = 1.0 + self.asym * np.cos(2 * np.pi * self.asym_Hz * t + self.asym_phase)
        return t_motor * mod - self.friction_Nm

    def rhs(self, t, z):
        return [z[1], self.torque(t, z[1]) / self.inertia]

    def steady_speed(self):
        # the slip at which the Kloss torque meets the friction load (small-slip branch)
        from scipy.optimize import brentq
        s = brentq(lambda s: 2 * self.breakdown_Nm / (s / self.slip_k + self.slip_k / s) - self.friction_Nm,
                   1e-9, self.slip_k)
        return self.omega_sync * (1 - s)

    def position(self, th):
        lam = self.rod_ratio
        if lam == 0:
            return self.r_m * np.cos(th)
        return self.r_m * np.cos(th) + self.r_m / lam * np.sqrt(1 - (lam * np.sin(th)) ** 2)

    def accel(self, th, w, wdot):
        r, lam = self.r_m, self.rod_ratio
        sn, cs = np.sin(th), np.cos(th)
        if lam == 0:
            d1, d2 = -r * sn, -r * cs
        else:
            root = np.sqrt(1 - (lam * sn) ** 2)
            d1 = -r * sn - r * lam * sn * cs / root
            d2 = -r * cs - r * lam * (np.cos(2 * th) / root + lam**2 * sn**2 * cs**2 / root**3)
        return d1 * wdot + d2 * w * w


def _ode_case(case: Case, rng) -> tuple[Record, dict]:
    cause = case.cause
    fs = float(rng.choice([500.0, 1000.0, 2000.0]))
    run_s = float(rng.uniform(1.5, 2.5))
    lam = float(rng.uniform(0.05, 0.3)) if cause == "linkage-overtones" else 0.0
    w_sync = float(rng.uniform(60.0, 150.0))
    ex = _Exciter(r_m=1e-3, rod_ratio=lam, omega_sync=w_sync, inertia=float(rng.uniform(0.002, 0.01)))
    w0 = ex.steady_speed()
    truth: dict = {}
    if cause == "speed-ripple":
        fr = float(rng.uniform(2.0 / (run_s * 2 / 3) * 1.2, 0.6 * w0 / (2 * np.pi)))
        # size the torque modulation for a depth of 0.8-4 % by the linearised torque balance
        # (slip stiffness D, inertia J); the depth the tests compare with is measured below
        stiff = 2 * ex.breakdown_Nm / ex.slip_k / w_sync
        wr = 2 * np.pi * fr
        want = float(rng.uniform(0.008, 0.03))
        asym = min(0.6, want * w0 * np.hypot(stiff, ex.inertia * wr) / ex.friction_Nm)
        ex = _Exciter(1e-3, lam, w_sync, ex.inertia, asym=float(asym), asym_Hz=fr,
                      asym_phase=float(rng.uniform(0, 2 * np.pi)))
    static = float(rng.choice([0.0, G]))
    limit = float(rng.uniform(2.0, 5.0)) * G
    if cause == "sensor-saturation":
        a_peak_target = float(rng.uniform(1.1, 1.6)) * limit - static
    else:
        a_peak_target = float(rng.uniform(0.2, 0.8)) * (limit - static)
    r = a_peak_target / (w0**2 * (1 + lam))
    ex = _Exciter(r, lam, w_sync, ex.inertia, asym=ex.asym, asym_Hz=ex.asym_Hz, asym_phase=ex.asym_phase)
    # integrate the crank from its steady speed; the first 0.5 s let the start-up settle
    lead = 0.5
    internal = 20 * fs if fs < 1000 else 10 * fs
    t_int = np.arange(int(round((run_s + lead) * internal))) / internal
    sol = solve_ivp(ex.rhs, (0.0, t_int[-1]), [float(rng.uniform(0, 2 * np.pi)), w0], method="RK45",
                    t_eval=t_int, rtol=1e-10, atol=1e-10, max_step=0.2 / (w0 / (2 * np.pi)))
    th, w = sol.y
    wdot = np.array([ex.torque(ti, wi) for ti, wi in zip(t_int, w)]) / ex.inertia
    acc = ex.accel(th, w, wdot) + static
    fc, zeta = float(rng.uniform(120.0, 300.0)), float(rng.uniform(0.6, 0.75))
    wc = 2 * np.pi * fc
    sensor = sps.lti([wc**2], [1.0, 2 * zeta * wc, wc**2])
    _, read, _ = sps.lsim(sensor, acc, t_int)
    ratio = int(round(internal / fs))
    keep = t_int >= lead
    sampled = read[keep][::ratio]
    t_rec = (t_int[keep][::ratio] - lead)
    w_kept = w[keep][::ratio]
    f_mean = float(np.mean(w_kept)) / (2 * np.pi)
    a1 = float(np.mean(w_kept) ** 2 * r * abs(sensor.freqresp([2 * np.pi * f_mean])[1][0]))
    noise = float(a1 * rng.uniform(0.002, 0.015 if cause == "speed-ripple" else 0.03))
    sampled = sampled + rng.normal(0.0, noise, sampled.size)
    sampled = np.clip(sampled, -limit, limit)
    lsb = 2 * 1.25 * limit / 4096
    sampled = np.round(sampled / lsb) * lsb
    truth.update(A_m_per_s2=a1, omega_rad_s=float(np.mean(w_kept)), noise=noise)
    if cause == "linkage-overtones":
        # the second harmonic of the kinematics over one revolution, times the sensor's gain there
        thg = 2 * np.pi * np.arange(256) / 256
        spec = np.fft.rfft(ex.position(thg))
        a2 = 2 * abs(spec[2]) / 256 * (2 * np.mean(w_kept)) ** 2
        truth["A2_m_per_s2"] = float(a2 * abs(sensor.freqresp([4 * np.pi * f_mean])[1][0]))
    if cause == "speed-ripple":
        tk = t_rec
        basis = np.column_stack([np.ones_like(tk), np.cos(2 * np.pi * ex.asym_Hz * tk),
                                 np.sin(2 * np.pi * ex.asym_Hz * tk)])
        c, *_ = np.linalg.lstsq(basis, w_kept, rcond=None)
        truth.update(ripple_Hz=ex.asym_Hz, depth=float(np.hypot(c[1], c[2]) / c[0]))
    if cause == "sensor-saturation":
        truth["limit_m_per_s2"] = limit
    record = frame_record(t_rec, sampled, fs, title="planted case, slider-crank exciter",
                          source="tests/planted_frame.py (ODE route)")
    return record, truth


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
    maker = {"rig": _rig_case, "ode": _ode_case, "combined": _combined_case}[case.route]
    record, truth = maker(case, rng)
    return record, case.with_truth(truth)
