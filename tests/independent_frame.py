"""The second route of the ``shaker-frame`` hidden-effect tests, with numpy and scipy alone.

A crank exciter built from other physics than the package's: a slider-crank of rod ratio
lambda (lambda = 0 is a Scotch yoke) whose crank speed is integrated explicitly
(``solve_ivp``, RK45) from the torque balance of an induction motor on the Kloss curve, a
friction load and a rotor asymmetry that modulates the motor torque; the acceleration from
the analytic kinematics, read by a continuous-time second-order sensor (``lsim``, a corner
and damping of its own), white noise, a symmetric range and a 12-bit ADC, at 500, 1000 or
2000 Hz.  The truths are measured on the generated motion (the overtone from one crank
revolution of the kinematics times the sensor's gain at that frequency, the depth from the
integrated speed).  Nothing from rigtools but the record writer.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rigtools.records import make_record

G = 9.80665  # standard gravity, m/s^2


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


def ode_record(cause: str | None, rng):
    """A ``shaker-frame`` record of the exciter with the planted ``cause`` (None, ``"linkage-overtones"``,
    ``"speed-ripple"``, ``"sensor-saturation"``), and the truths measured on its motion."""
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
    # the record as the rig's writer makes it: times to 1 us, accelerations to 0.01 mm/s^2
    record = make_record("shaker-frame", {"time [s]": np.round(t_rec, 6), "a [m/s^2]": np.round(sampled, 5)},
                         sample_rate_hz=f"{fs:g}", title="planted case, slider-crank exciter",
                         source="tests/independent_frame.py (ODE route)")
    return record, truth
