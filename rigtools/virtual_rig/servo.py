"""Virtual carriage servo: the LA12's DC motor, the Elmo servo without a tachometer, the potentiometer.

The linear actuator (thesis 3.2.3) is a 24 V DC motor geared to a screw of
2 mm pitch (2 mm of stroke per revolution); the analogue servo SSA-12/55
(3.2.4) has no tachometer and regulates the speed it infers from the motor's
back-EMF, V - R_c i (armature-voltage feedback with IR compensation R_c).
Simulated here, at an internal rate of 1 kHz (ten steps per DAQ sample):

* the servo: the command u [V] (polarity-dependent gain, optionally
  delayed) sets a speed reference K_ref u; an error amplifier with gain K_p and
  a lag tau_a, clamped at the supply rails +-V_s, drives the armature; the
  speed estimate is (V_a - R_c i) / K_e through a 1 ms filter;
* the DC motor: L di/dt = V_a - R i - K_e w and
  J dw/dt = K_t i - b w - T_c tanh(w / w_s) - T_load, with a band-limited
  random load torque (the screw and the brushes);
* the screw: stroke = pitch theta / 2 pi between end stops at 0 and 100 mm,
  optionally with backlash between the nut and the carriage;
* the potentiometer x_s = K_s y_s + b_s (5.32, Table 6.2) read by a 16-bit
  DAQ at 100 Hz with noise; the rig software reports x = 5 + x_s (5.30).

The linear part is stepped exactly (its zero-order-hold sampling by
:func:`scipy.signal.cont2discrete`), the Coulomb friction implicitly (backward
Euler, so stiction is stable at any step; the Newton iteration starts from the
stick decision of :func:`rigtools.physics.friction.stick_rule`), the rails by
clamping.  The dead-zone compensation of 6.5.3 is the chapter's
(:func:`rigtools.physics.servo.compensate_dead_zone`).  None of the book's servo
model is used to make a record; the book's model (5.37) is what the diagnosis
tests against them.

Why the servo has a dead zone: it has no integrator, so at standstill its
armature voltage is proportional to the command, K_p K_ref u, and the motor
breaks away only when the torque that voltage drives exceeds the Coulomb
friction.  In steady motion (the static velocity of 6.5.1), with
R_eff = R + K_p (R - R_c) / K_e,

    K_p K_ref u = (K_e + K_p + R_eff b / K_t) w + R_eff T_c sign(w) / K_t,

a line in u with a dead zone u0 = R_eff T_c / (K_t K_p K_ref); and the speed
stops rising when the armature voltage reaches the rail,
V_s = K_e w + R (b w + T_c) / K_t.  :meth:`ServoHardware.design` solves these
for the friction, the reference gain, the rail and the amplifier lag that give
a wanted gain, dead zone, speed limit and time constant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
from scipy import optimize, signal

from rigtools.physics.friction import stick_rule
from rigtools.physics.servo import compensate_dead_zone
from rigtools.records import Record, make_record
from rigtools.rigs.servo import (DAQ_LSB_V, DAQ_RATE_HZ, DEAD_ZONE_V, POSITION_OFFSET_MM, POTENTIOMETER_B_S_MM,
                                 POTENTIOMETER_K_S_MM_PER_V, SERVO_NOMINAL, STROKE_MM, U_MAX_V,
                                 VELOCITY_LIMIT_MM_PER_S)

__all__ = [
    "ServoHardware",
    "Potentiometer",
    "VirtualServo",
    "OpenLoop",
    "PController",
    "RandomSteps",
]


@dataclass(frozen=True)
class ServoHardware:
    """Physical parameters of the actuator and its servo (SI unless the name says otherwise).

    The motor's constants are referred to the screw (through the actuator's gearbox):
    ``motor_constant`` is K_t = K_e at the screw, ``inertia_kg_m2`` the rotor and gear
    seen there; one screw revolution moves the carriage ``pitch_mm``.

    Build it with :meth:`design` from the behaviour wanted; the properties give the
    behaviour back from the physics (the truths the tests compare estimates with).

    Attributes
    ----------
    resistance_ohm, inductance_H, motor_constant, inertia_kg_m2, viscous_Nms, coulomb_Nm : float
        The DC motor, referred to the screw.
    reference_gain, negative_gain_ratio, loop_gain, ir_compensation_ohm, supply_V : float
        The servo.
    backlash_mm, delay_s, load_torque_rms_Nm : float
        Further imperfections.
    """

    # DC motor of the LA12
    resistance_ohm: float = 2.5
    inductance_H: float = 2.5e-3
    motor_constant: float = 0.155          # K_t [N m/A] = K_e [V s/rad]
    inertia_kg_m2: float = 9.2e-4          # rotor and gear, referred to the screw
    viscous_Nms: float = 2.0e-5
    coulomb_Nm: float = 0.0
    stiction_speed_rad_s: float = 0.005    # w_s of the tanh friction law (creep below it)
    pitch_mm: float = 2.0                  # stroke per motor revolution
    # the servo (armature-voltage feedback with IR compensation)
    reference_gain: float = 125.7          # K_ref [rad/s per V], positive commands
    negative_gain_ratio: float = 1.0       # K_ref for negative commands / K_ref
    loop_gain: float = 0.03875             # K_p [V per rad/s], a quarter of K_e
    ir_compensation_ohm: float = 0.5       # R_c, set well below R (full IR compensation rings)
    feedback_filter_s: float = 1.0e-3
    amplifier_lag_s: float = 0.002         # tau_a
    supply_V: float = 24.0                 # the rails of the output stage
    # further imperfections
    backlash_mm: float = 0.0
    delay_s: float = 0.0
    load_torque_rms_Nm: float = 0.004
    load_torque_bandwidth_hz: float = 20.0

    @property
    def _mm_per_rad(self) -> float:
        return self.pitch_mm / (2 * math.pi)

    @property
    def effective_resistance_ohm(self) -> float:
        """R_eff = R + K_p (R - R_c) / K_e: the load sensitivity of the back-EMF loop."""
        return self.resistance_ohm + self.loop_gain * (self.resistance_ohm - self.ir_compensation_ohm) / self.motor_constant

    @property
    def _denominator(self) -> float:
        return self.motor_constant + self.loop_gain + self.effective_resistance_ohm * self.viscous_Nms / self.motor_constant

    @property
    def static_gain_mm_per_Vs(self) -> float:
        """Slope of the static velocity against a positive command, beyond the dead zone."""
        return self._mm_per_rad * self.loop_gain * self.reference_gain / self._denominator

    @property
    def dead_zone_V(self) -> float:
        """The command below which the motor does not break away (positive side)."""
        return (self.effective_resistance_ohm * self.coulomb_Nm
                / (self.motor_constant * self.loop_gain * self.reference_gain))

    @property
    def velocity_limit_mm_per_s(self) -> float:
        """Steady speed with the armature at the rail: V_s = K_e w + R (b w + T_c) / K_t."""
        kt, r = self.motor_constant, self.resistance_ohm
        w = (self.supply_V - r * self.coulomb_Nm / kt) / (kt + r * self.viscous_Nms / kt)
        return self._mm_per_rad * w

    def _loop_matrices(self):
        """Continuous (A, B) of the states (theta, w, i, w_hat, V_a), inputs (w_ref, T_load)."""
        kt, r, l = self.motor_constant, self.resistance_ohm, self.inductance_H
        j, b, kp = self.inertia_kg_m2, self.viscous_Nms, self.loop_gain
        tf, ta, rc = self.feedback_filter_s, self.amplifier_lag_s, self.ir_compensation_ohm
        a = np.array([
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [0.0, -b / j, kt / j, 0.0, 0.0],
            [0.0, -kt / l, -r / l, 0.0, 1.0 / l],
            [0.0, 0.0, -rc / (kt * tf), -1.0 / tf, 1.0 / (kt * tf)],
            [0.0, 0.0, 0.0, -kp / ta, -1.0 / ta],
        ])
        bm = np.array([[0.0, 0.0], [0.0, -1.0 / j], [0.0, 0.0], [0.0, 0.0], [kp / ta, 0.0]])
        return a, bm

    @property
    def equivalent_tau_s(self) -> float:
        """The time constant of the first-order model with the same low-frequency lag:
        -G'(0) / G(0) of the speed response to the reference, in steady motion."""
        a, bm = self._loop_matrices()
        a4, b4 = a[1:, 1:], bm[1:, :1]
        c = np.zeros((1, 4))
        c[0, 0] = 1.0
        ia_b = np.linalg.solve(a4, b4)
        g0 = -(c @ ia_b).item()
        g1 = -(c @ np.linalg.solve(a4, ia_b)).item()
        return -g1 / g0

    @classmethod
    def design(cls, k_mm_per_Vs: float = SERVO_NOMINAL.k_mm_per_Vs, tau_s: float = SERVO_NOMINAL.tau_s,
               dead_zone_V: float = DEAD_ZONE_V, velocity_limit_mm_per_s: float = VELOCITY_LIMIT_MM_PER_S,
               **others) -> "ServoHardware":
        """The hardware whose static gain, dead zone, speed limit and time constant are those given.

        Solves the steady-state relations of the module docstring for K_ref, T_c and V_s,
        and the inertia J for :attr:`equivalent_tau_s` by a root find (the lag is
        mechanical: the drive torque and the friction meet at the rotor, so the dead zone
        acts on the command before the lag); ``others`` set any further field (motor
        constants, backlash, delay, noise...).
        """
        for name, value in (("k_mm_per_Vs", k_mm_per_Vs), ("tau_s", tau_s),
                            ("velocity_limit_mm_per_s", velocity_limit_mm_per_s)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"ServoHardware.design: {name} must be positive, got {value!r}")
        if not (np.isfinite(dead_zone_V) and dead_zone_V >= 0):
            raise ValueError(f"ServoHardware.design: dead_zone_V must be non-negative, got {dead_zone_V!r}")
        hw = cls(**others)
        k_ref = k_mm_per_Vs * hw._denominator / (hw._mm_per_rad * hw.loop_gain)
        tc = dead_zone_V * hw.motor_constant * hw.loop_gain * k_ref / hw.effective_resistance_ohm
        kt, r = hw.motor_constant, hw.resistance_ohm
        w_lim = velocity_limit_mm_per_s / hw._mm_per_rad
        vs = kt * w_lim + r * (hw.viscous_Nms * w_lim + tc) / kt
        hw = replace(hw, reference_gain=k_ref, coulomb_Nm=tc, supply_V=vs)
        lo = 1e-7
        if replace(hw, inertia_kg_m2=lo).equivalent_tau_s > tau_s:
            raise ValueError(f"ServoHardware.design: tau_s = {tau_s} s is faster than the servo's electronics "
                             f"allow ({replace(hw, inertia_kg_m2=lo).equivalent_tau_s:.3g} s)")
        j = optimize.brentq(lambda jj: replace(hw, inertia_kg_m2=jj).equivalent_tau_s - tau_s, lo, 1.0,
                            xtol=1e-15, rtol=1e-13)
        return replace(hw, inertia_kg_m2=j)

    def with_(self, **changes) -> "ServoHardware":
        return replace(self, **changes)


@dataclass(frozen=True)
class Potentiometer:
    """The LA12's potentiometer and its DAQ channel: x_s = K_s y_s + b_s (5.32).

    ``true_*`` describe the part, ``K_s_mm_per_V``/``b_s_mm`` the calibration the rig
    software uses (Table 6.2); ``noise_V`` is rms white noise on y_s (2.5 mV, 0.03 mm: the
    motor's drive couples into the potentiometer's wiring), ``lsb_V`` the 16-bit step over
    +-10 V (0.004 mm).

    Attributes
    ----------
    K_s_mm_per_V, b_s_mm : float
        The calibration the rig software uses.
    true_K_s_mm_per_V, true_b_s_mm : float
        The part's.
    noise_V, lsb_V : float
        White noise and the DAQ's step.
    """

    K_s_mm_per_V: float = POTENTIOMETER_K_S_MM_PER_V
    b_s_mm: float = POTENTIOMETER_B_S_MM
    true_K_s_mm_per_V: float = POTENTIOMETER_K_S_MM_PER_V
    true_b_s_mm: float = POTENTIOMETER_B_S_MM
    noise_V: float = 0.0025
    lsb_V: float = DAQ_LSB_V

    def read(self, stroke_mm, rng) -> float:
        """The carriage position x [mm] the rig software reports for a true stroke."""
        y = (stroke_mm - self.true_b_s_mm) / self.true_K_s_mm_per_V + self.noise_V * rng.standard_normal()
        y = round(y / self.lsb_V) * self.lsb_V
        return POSITION_OFFSET_MM + self.K_s_mm_per_V * y + self.b_s_mm


# --- controllers: what the rig computer writes to the servo at each DAQ sample ---------------

class OpenLoop:
    """A fixed command sequence u[n] [V].

    Parameters
    ----------
    u : array_like
        The command per DAQ sample [V].
    """

    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)
        if self.u.ndim != 1 or not np.all(np.isfinite(self.u)):
            raise ValueError("OpenLoop: u must be a finite one-dimensional array")

    def __call__(self, n: int, t: float, x_mm: float) -> float:
        return float(self.u[n])


class PController:
    """u = K_c (r - x), optionally through the dead-zone compensation of 6.5.3.

    ``setpoint`` is a function of time [s] giving r [mm]; ``compensation_V`` the u0 the
    compensation adds (0: none).

    Parameters
    ----------
    setpoint : callable
        r(t) [mm].
    gain_V_per_mm : float
        K_c.
    compensation_V : float
        The dead zone the compensation adds (0: none).
    """

    def __init__(self, setpoint: Callable[[float], float], gain_V_per_mm: float = 1.0,
                 compensation_V: float = 0.0):
        if not (np.isfinite(gain_V_per_mm) and gain_V_per_mm > 0):
            raise ValueError(f"PController: gain_V_per_mm must be positive, got {gain_V_per_mm!r}")
        self.setpoint, self.gain, self.u0 = setpoint, float(gain_V_per_mm), float(compensation_V)

    def __call__(self, n, t, x_mm):
        u = self.gain * (self.setpoint(t) - x_mm)
        if self.u0 > 0:
            u = float(compensate_dead_zone(u, self.u0))
        return u


class RandomSteps:
    """Random command levels held for random times, kept in the stroke (an identification input).

    Levels are drawn from +-[low_V, high_V] and held for ``hold_s`` (min, max) seconds;
    the sign is random unless the carriage is within ``margin_mm`` of an end, where it
    points back toward the middle. A fraction ``zero_fraction`` of the holds are u = 0.
    With ``keep_direction`` the sign changes only near the ends, so that the carriage
    keeps moving across the stroke (an input for identifying the linear model of a servo
    with friction: the friction then acts in one direction for seconds at a time).

    Parameters
    ----------
    rng : numpy.random.Generator
    low_V, high_V : float
        The levels' magnitudes.
    hold_s : (float, float)
        How long a level is held.
    margin_mm : float
        Within this of an end the sign points back.
    zero_fraction : float
    rate_hz : float
    keep_direction : bool
    """

    def __init__(self, rng, low_V=0.3, high_V=3.0, hold_s=(0.3, 1.5), margin_mm=25.0,
                 zero_fraction=0.1, rate_hz=DAQ_RATE_HZ, keep_direction: bool = False):
        self.rng, self.low, self.high = rng, float(low_V), float(high_V)
        self.hold, self.margin, self.zero = hold_s, float(margin_mm), float(zero_fraction)
        self.rate = float(rate_hz)
        self.keep = bool(keep_direction)
        self.left, self.level, self.sign = 0, 0.0, 1.0

    def __call__(self, n, t, x_mm):
        if self.left <= 0:
            self.left = max(1, int(round(self.rng.uniform(*self.hold) * self.rate)))
            if self.rng.uniform() < self.zero:
                self.level = 0.0
            else:
                size = self.rng.uniform(self.low, self.high)
                lo, hi = POSITION_OFFSET_MM + self.margin, POSITION_OFFSET_MM + STROKE_MM - self.margin
                if x_mm < lo:
                    self.sign = 1.0
                elif x_mm > hi:
                    self.sign = -1.0
                elif not self.keep:
                    self.sign = 1.0 if self.rng.uniform() < 0.5 else -1.0
                self.level = self.sign * size
        # leave early if the carriage runs toward an end
        lo, hi = POSITION_OFFSET_MM + 8.0, POSITION_OFFSET_MM + STROKE_MM - 8.0
        if (x_mm < lo and self.level < 0) or (x_mm > hi and self.level > 0):
            self.level, self.sign = -self.level, -self.sign
        self.left -= 1
        return self.level


# --- the rig ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class VirtualServo:
    """The carriage servo as simulated hardware, writing ``servo`` records.

    Attributes
    ----------
    hardware : the actuator and servo (:class:`ServoHardware`).
    potentiometer : the position reading.
    daq_rate_hz : the rig computer's loop rate (100 Hz).
    steps_per_sample : internal integration steps per DAQ sample.
    start_mm : the carriage position x at t = 0 (at rest).
    seed : seed of the rig's random generator (noise and load torque).
    """

    hardware: ServoHardware = field(default_factory=ServoHardware.design)
    potentiometer: Potentiometer = field(default_factory=Potentiometer)
    daq_rate_hz: float = DAQ_RATE_HZ
    steps_per_sample: int = 10
    start_mm: float = 55.0
    seed: int = 0

    def with_(self, **changes) -> "VirtualServo":
        return replace(self, **changes)

    def _discretised(self, h, at_rail: bool = False):
        """Zero-order-hold transition of the loop over one internal step; ``at_rail``: with the
        amplifier output held at the rail (its row of A and B zeroed)."""
        a, bm = self.hardware._loop_matrices()
        if at_rail:
            a, bm = a.copy(), bm.copy()
            a[4, :], bm[4, :] = 0.0, 0.0
        n, m = a.shape[0], bm.shape[1]
        phi, gamma, _, _, _ = signal.cont2discrete((a, bm, np.eye(n), np.zeros((n, m))), h, method="zoh")
        return phi, gamma

    def run(self, controller, duration_s: float, title: str = "carriage servo", **metadata) -> Record:
        """Run the rig for ``duration_s`` with ``controller(n, t, x_mm) -> u [V]`` and record it.

        At each DAQ sample n the rig reads x[n], the controller computes u[n] (clipped to
        +-10 V and quantised to the DAQ's 16 bits), and u[n] is held until the next sample.
        """
        if not (np.isfinite(duration_s) and duration_s > 0):
            raise ValueError(f"VirtualServo.run: duration_s must be positive, got {duration_s!r}")
        hw, pot = self.hardware, self.potentiometer
        rng = np.random.default_rng(self.seed)
        n_samples = int(round(duration_s * self.daq_rate_hz))
        ratio = int(self.steps_per_sample)
        h = 1.0 / (self.daq_rate_hz * ratio)
        phi, gam = self._discretised(h)
        p_lin = [[float(v) for v in row] for row in phi]
        g_lin = [[float(v) for v in row] for row in gam]
        phi, gam = self._discretised(h, at_rail=True)
        p_rail = [[float(v) for v in row] for row in phi]
        g_rail = [[float(v) for v in row] for row in gam]
        kp = hw.loop_gain
        # band-limited random load torque on the fine grid
        n_fine = n_samples * ratio
        if hw.load_torque_rms_Nm > 0:
            alpha = math.exp(-2 * math.pi * hw.load_torque_bandwidth_hz * h)
            white = rng.standard_normal(n_fine + 200) * hw.load_torque_rms_Nm * math.sqrt(1 - alpha**2)
            load = signal.lfilter([1.0], [1.0, -alpha], white)[200:]
        else:
            load = np.zeros(n_fine)
        load = load.tolist()
        mm_per_rad = hw._mm_per_rad
        x_offset = self.start_mm - POSITION_OFFSET_MM  # stroke at t = 0
        if not 0.0 <= x_offset <= STROKE_MM:
            raise ValueError(f"VirtualServo.run: start_mm = {self.start_mm} lies outside the stroke")
        theta = x_offset / mm_per_rad
        w = cur = w_hat = va = 0.0
        carriage = x_offset
        half_gap = 0.5 * hw.backlash_mm
        j_inv_h_tc = h * hw.coulomb_Nm / hw.inertia_kg_m2
        ws = hw.stiction_speed_rad_s
        vs = hw.supply_V
        vs_in = vs * (1.0 - 1e-9)  # at the rail, to within rounding
        kref_pos, kref_neg = hw.reference_gain, hw.reference_gain * hw.negative_gain_ratio
        delay_steps = int(round(hw.delay_s / h))
        history = []  # commands per fine step, for the delay
        lsb_u = DAQ_LSB_V
        u_rec = np.empty(n_samples)
        x_rec = np.empty(n_samples)
        theta_min, theta_max = 0.0, STROKE_MM / mm_per_rad
        k = 0
        for n in range(n_samples):
            t = n / self.daq_rate_hz
            x_meas = pot.read(carriage, rng)
            u = float(controller(n, t, x_meas))
            if not math.isfinite(u):
                raise ValueError(f"VirtualServo.run: the controller returned {u!r} at t = {t:g} s")
            u = min(max(u, -U_MAX_V), U_MAX_V)
            u = round(u / lsb_u) * lsb_u
            u_rec[n], x_rec[n] = u, x_meas
            for _ in range(ratio):
                history.append(u)
                idx = k - delay_steps
                uc = history[idx] if idx >= 0 else 0.0
                w_ref = uc * (kref_pos if uc >= 0 else kref_neg)
                td = load[k]
                s0, s1, s2, s3, s4 = theta, w, cur, w_hat, va
                # the output stage stays at its rail while the error amplifier pushes beyond it
                drive = kp * (w_ref - w_hat)
                at_rail = (va >= vs_in and drive >= vs) or (va <= -vs_in and drive <= -vs)
                p, g = (p_rail, g_rail) if at_rail else (p_lin, g_lin)
                theta = p[0][0] * s0 + p[0][1] * s1 + p[0][2] * s2 + p[0][3] * s3 + p[0][4] * s4 + g[0][0] * w_ref + g[0][1] * td
                w_star = p[1][0] * s0 + p[1][1] * s1 + p[1][2] * s2 + p[1][3] * s3 + p[1][4] * s4 + g[1][0] * w_ref + g[1][1] * td
                cur = p[2][0] * s0 + p[2][1] * s1 + p[2][2] * s2 + p[2][3] * s3 + p[2][4] * s4 + g[2][0] * w_ref + g[2][1] * td
                w_hat = p[3][0] * s0 + p[3][1] * s1 + p[3][2] * s2 + p[3][3] * s3 + p[3][4] * s4 + g[3][0] * w_ref + g[3][1] * td
                va = p[4][0] * s0 + p[4][1] * s1 + p[4][2] * s2 + p[4][3] * s3 + p[4][4] * s4 + g[4][0] * w_ref + g[4][1] * td
                # Coulomb friction, backward Euler: w + (h Tc / J) tanh(w / ws) = w_star (Newton)
                if j_inv_h_tc > 0:
                    # Newton's start: at rest if the friction (with the tanh's creep) holds it
                    holds, friction = stick_rule(w_star, j_inv_h_tc + 5 * ws)
                    wn = 0.0 if holds else w_star - math.copysign(j_inv_h_tc, friction)
                    for _ in range(30):
                        th = math.tanh(wn / ws)
                        fval = wn + j_inv_h_tc * th - w_star
                        step = fval / (1.0 + j_inv_h_tc * (1.0 - th * th) / ws)
                        wn -= step
                        if abs(step) < 1e-12 * (1.0 + abs(wn)):
                            break
                    w = wn
                else:
                    w = w_star
                if at_rail or va > vs or va < -vs:
                    va = math.copysign(vs, va)
                # end stops of the stroke
                if theta < theta_min:
                    theta, w = theta_min, max(w, 0.0)
                elif theta > theta_max:
                    theta, w = theta_max, min(w, 0.0)
                nut = theta * mm_per_rad
                if half_gap > 0:
                    if carriage < nut - half_gap:
                        carriage = nut - half_gap
                    elif carriage > nut + half_gap:
                        carriage = nut + half_gap
                else:
                    carriage = nut
                k += 1
        time = np.arange(n_samples) / self.daq_rate_hz
        meta = {"title": title, "sample_rate_hz": f"{self.daq_rate_hz:g}",
                "source": f"virtual rig (rigtools.virtual_rig.VirtualServo), seed {self.seed}"}
        meta.update({k_: str(v) for k_, v in metadata.items()})
        # the written voltage to 10 uV (the DAQ's step is 0.3 mV), the reading to 10 nm
        return make_record("servo", {"time [s]": np.round(time, 6), "u [V]": np.round(u_rec, 5),
                                     "x [mm]": np.round(x_rec, 5)}, **meta)

    # -- experiments ------------------------------------------------------------------------

    def static_velocity_experiment(self, levels_V=(0.2, 0.4, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0),
                                   travel_mm: float = 30.0, hold_range_s=(1.2, 3.0), centre_mm: float = 55.0,
                                   recentre_s: float = 2.0, title: str | None = None) -> Record:
        """The static-velocity test of thesis 6.5.1: constant commands +u then -u for each level.

        Before each level a P-controller brings the carriage back to ``centre_mm``; each hold
        lasts long enough for about ``travel_mm`` of travel at the nominal gain (within
        ``hold_range_s``), so the carriage stays in the stroke.
        """
        levels = np.asarray(levels_V, dtype=float)
        if levels.ndim != 1 or levels.size < 2 or np.any(levels <= 0) or np.any(levels > U_MAX_V):
            raise ValueError("static_velocity_experiment: levels_V must be at least two positive commands <= 10 V")
        rate = self.daq_rate_hz
        plan = []  # (kind, value, samples)
        for level in levels:
            hold = float(np.clip(travel_mm / (SERVO_NOMINAL.k_mm_per_Vs * level), *hold_range_s))
            plan += [("centre", centre_mm, int(recentre_s * rate)), ("hold", level, int(hold * rate)),
                     ("hold", -level, int(hold * rate))]
        plan.append(("centre", centre_mm, int(recentre_s * rate)))
        schedule = []
        for kind, value, count in plan:
            schedule += [(kind, value)] * count

        def controller(n, t, x):
            kind, value = schedule[n]
            if kind == "hold":
                return value
            return float(np.clip(0.5 * (value - x), -3.0, 3.0))

        return self.run(controller, len(schedule) / rate,
                        title=title or "static velocity test (thesis 6.5.1): constant commands, both directions",
                        levels_V=" ".join(f"{v:g}" for v in levels))

    def random_steps_experiment(self, duration_s: float = 40.0, low_V: float = 0.3, high_V: float = 3.0,
                                hold_s=(0.3, 1.5), keep_direction: bool = False, zero_fraction: float = 0.1,
                                title: str | None = None) -> Record:
        """An identification record: random command levels (:class:`RandomSteps`), in open loop
        except that the sign turns back near the ends of the stroke."""
        rng = np.random.default_rng(self.seed + 1_000_003)
        steps = RandomSteps(rng, low_V, high_V, hold_s, rate_hz=self.daq_rate_hz, zero_fraction=zero_fraction,
                            keep_direction=keep_direction)
        what = "across the stroke" if keep_direction else "in random directions"
        return self.run(steps, duration_s, title=title or
                        f"random command steps {low_V:g}-{high_V:g} V held {hold_s[0]:g}-{hold_s[1]:g} s, {what}")

    def setpoint_experiment(self, duration_s: float = 40.0, gain_V_per_mm: float = 0.3,
                            span_mm=(20.0, 90.0), step_mm=(3.0, 15.0), hold_s=(1.0, 3.0),
                            compensation_V: float = 0.0, title: str | None = None) -> Record:
        """A closed-loop record: P control of the carriage to random set points.

        Each set point moves the last one by ``step_mm`` (min, max) in a random direction,
        turned back at the ends of ``span_mm``, and is held for ``hold_s`` (min, max) s.
        """
        rng = np.random.default_rng(self.seed + 2_000_003)
        times, values, t, r = [], [], 0.0, self.start_mm
        while t < duration_s:
            step = rng.uniform(*step_mm) * (1.0 if rng.uniform() < 0.5 else -1.0)
            if not span_mm[0] <= r + step <= span_mm[1]:
                step = -step
            r = float(np.clip(r + step, *span_mm))
            times.append(t)
            values.append(r)
            t += rng.uniform(*hold_s)
        times, values = np.array(times), np.array(values)

        def setpoint(tt):
            return float(values[np.searchsorted(times, tt, side="right") - 1])

        ctrl = PController(setpoint, gain_V_per_mm, compensation_V)
        return self.run(ctrl, duration_s, title=title or
                        f"P control (K_c = {gain_V_per_mm:g} V/mm) to random set points")
