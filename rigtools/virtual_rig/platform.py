"""The virtual platform: one axis of the paper's device, simulated in time, with its digital controller.

What is simulated (none of it is the book's design model, which is linear):

* the axis: the two-inertia model of eq. (8) (:mod:`rigtools.physics.axis`)
  driven by the motor torque, with the lower base's acceleration a_b as the
  inertial torque -M r a_b on the screw and, at the screw, the direction-dependent
  Stribeck friction of :mod:`rigtools.physics.friction` with static friction: the
  linear part is stepped exactly (zero-order hold at 4 kHz, ``scipy.signal.cont2discrete``),
  the friction torque by the stick rule :func:`rigtools.physics.friction.stick_rule`
  (the axis sticks when the torque that would stop it is within the static level);
* the sensors: the upper- and lower-base accelerometers through their signal
  conditioning (a 0.2 Hz AC coupling and a 60 Hz anti-alias low-pass, run at
  4 kHz), white noise and a 16-bit converter over +-50 m/s^2; the motor encoder
  (10000 counts per revolution, 2 um of travel a count);
* the controller at 1 kHz: the regulator (12) with its notch by Tustin, the
  position PD on the encoder with a filtered difference for speed, the friction
  compensation (a callable of the filtered encoder speed; the linear viscous part
  of the design if none is given), an optional base-acceleration feedforward; the
  torque clipped at the axis's limit and converted by a 16-bit DAC; the command
  computed from sample k acts one sample later (latency);
* planted effects for the diagnosis: an extra resonance between the axis and the
  top accelerometer (a flexible upper base), an extra loop delay, a lower torque
  limit, an extra low-pass in the top sensor's conditioning.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import control as ct
import numpy as np
from scipy import signal

from rigtools.design.vibration import VibrationDesign, discrete_controller, position_gains
from rigtools.physics.axis import AxisParameters, axis_state_space
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.physics.friction import Friction, stick_rule, stribeck_level
from rigtools.rigs.platform import ENCODER_COUNTS_PER_REV

__all__ = ["Sensors", "PlatformHardware", "PlatformRun", "VirtualPlatformAxis", "sine_base", "sweep_base",
           "circle_reference"]

TAU = 2 * math.pi
N_SUB = 4


def _sliding_friction(w: float, f: Friction, c_linear: float) -> float:
    """The friction torque [N m] of a screw sliding at ``w`` [rad/s] (Python floats), less the linear
    part ``c_linear`` w already in the axis model."""
    tc, ts, c = f.direction(w > 0)
    return math.copysign(stribeck_level(w, tc, ts, f.vs_rad_per_s, exp=math.exp), w) + (c - c_linear) * w


@dataclass(frozen=True)
class Sensors:
    """The platform's accelerometers and encoder.

    Attributes
    ----------
    accel_noise_m_per_s2 : float
        White noise on each accelerometer, rms.
    accel_range_m_per_s2 : float
        The converters' range (+-).
    accel_bits : int
        Their resolution.
    conditioning : Conditioning
        The accelerometers' AC coupling and anti-alias low-pass.
    encoder_counts_per_rev : int
        The motor encoder's counts a revolution.
    """

    accel_noise_m_per_s2: float = 0.01
    accel_range_m_per_s2: float = 50.0
    accel_bits: int = 16
    conditioning: Conditioning = field(default_factory=Conditioning)
    encoder_counts_per_rev: int = ENCODER_COUNTS_PER_REV


@dataclass(frozen=True)
class PlatformHardware:
    """The physical axis and what may be wrong with it.

    Attributes
    ----------
    axis : AxisParameters
        The axis simulated: the two-inertia model of eq. (8), its friction, torque limit and stroke.
    friction : Friction | None
        None: the axis's own; use Friction(0,0,..) for none
    sensors : Sensors
        The accelerometers (noise, range, resolution, conditioning) and the motor encoder.
    torque_limit_Nm : float | None
        None: the axis's F_max r
    torque_noise_Nm : float
        A white torque disturbance on the applied motor torque, rms, one draw a controller
        sample [N m].
    resonance_Hz : float | None
        Planted: upper-base mode under the top accelerometer
    resonance_zeta : float
        Damping ratio of the planted upper-base resonance (used only with ``resonance_Hz``).
    extra_delay_s : float
        Planted: latency beyond one sample
    sensor_filter_Hz : float | None
        Planted: extra 2nd-order low-pass on the top channel
    """

    axis: AxisParameters
    friction: Friction | None = None            # None: the axis's own; use Friction(0,0,..) for none
    sensors: Sensors = field(default_factory=Sensors)
    torque_limit_Nm: float | None = None        # None: the axis's F_max r
    torque_noise_Nm: float = 0.002
    resonance_Hz: float | None = None           # planted: upper-base mode under the top accelerometer
    resonance_zeta: float = 0.05
    extra_delay_s: float = 0.0                  # planted: latency beyond one sample
    sensor_filter_Hz: float | None = None       # planted: extra 2nd-order low-pass on the top channel

    def with_(self, **changes) -> "PlatformHardware":
        return replace(self, **changes)

    @property
    def friction_law(self) -> Friction:
        return self.axis.friction if self.friction is None else self.friction


@dataclass
class PlatformRun:
    """Signals at the controller's rate (1 kHz).

    Attributes
    ----------
    time : np.ndarray
        Sample times from the run's start, at the controller's rate [s].
    base_true : np.ndarray
        The lower base's true acceleration a_b [m/s^2].
    top_true : np.ndarray
        The upper base's true acceleration a_top, before the sensor (no conditioning, noise or
        converter) [m/s^2].
    base : np.ndarray
        Measured, conditioned [m/s^2]
    top : np.ndarray
        Measured, conditioned [m/s^2]
    x : np.ndarray
        Travel relative to the lower base, screw side [m]
    x_encoder : np.ndarray
        Travel read at the motor encoder [m]
    x_ref : np.ndarray
        The travel's set point, relative to the lower base (zeros without a reference) [m].
    torque : np.ndarray
        Applied motor torque [N m]
    command : np.ndarray
        Torque the controller asked for, before the clip [N m]
    friction : np.ndarray
        Friction torque at the screw [N m]
    torque_limit_Nm : float
        The motor torque limit the command was clipped at [N m] (the hardware's, or the
        axis's F_max r).
    stroke_m : float
        The axis's stroke, the travel either side of the centre [m]; ``stroke_exceeded`` compares
        |x| with it.
    _r : float
        The screw's ratio r = lead / 2 pi [m/rad], for ``force`` = torque / r; set by the simulation
        (1.0 by default).
    """

    time: np.ndarray
    base_true: np.ndarray
    top_true: np.ndarray
    base: np.ndarray        # measured, conditioned [m/s^2]
    top: np.ndarray         # measured, conditioned [m/s^2]
    x: np.ndarray           # travel relative to the lower base, screw side [m]
    x_encoder: np.ndarray   # travel read at the motor encoder [m]
    x_ref: np.ndarray
    torque: np.ndarray      # applied motor torque [N m]
    command: np.ndarray     # torque the controller asked for, before the clip [N m]
    friction: np.ndarray    # friction torque at the screw [N m]
    torque_limit_Nm: float
    stroke_m: float

    @property
    def saturated_fraction(self) -> float:
        return float(np.mean(np.abs(self.command) >= self.torque_limit_Nm))

    @property
    def stroke_exceeded(self) -> bool:
        return bool(np.max(np.abs(self.x)) > self.stroke_m)

    @property
    def force(self) -> np.ndarray:
        """Motor torque as a force on the upper base, T / r [N]."""
        return self.torque / self._r

    _r: float = 1.0


def _filter_ss(tf, h):
    """A continuous SISO filter as (Phi, Gamma, C, D) at step h (Tustin)."""
    d = ct.c2d(ct.ss(tf), h, method="tustin")
    return (np.asarray(d.A), np.asarray(d.B)[:, 0], np.asarray(d.C)[0], float(np.asarray(d.D)[0, 0]))


class _Filter:
    def __init__(self, tf, h):
        self.A, self.B, self.C, self.D = _filter_ss(tf, h)
        self.x = np.zeros(self.A.shape[0])

    def step(self, u):
        y = self.C @ self.x + self.D * u
        self.x = self.A @ self.x + self.B * u
        return y


def _window(t, ramp_s):
    if not ramp_s:
        return np.ones_like(t)
    return 0.5 * (1 - np.cos(np.pi * np.clip(t / ramp_s, 0, 1)))


def _from_displacement(x_of_t, delta=1e-4):
    """The acceleration of a displacement history, by a central second difference
    (error of order delta^2 omega^4 X: 1e-6 of the amplitude at 10 Hz)."""
    def a(t):
        t = np.asarray(t, dtype=float)
        return (x_of_t(t + delta) - 2 * x_of_t(t) + x_of_t(t - delta)) / delta ** 2
    return a


def sine_base(f_Hz: float, amplitude: float, ramp_s: float = 1.0):
    """The shaking table's sinusoid of acceleration amplitude ``amplitude`` at ``f_Hz``,
    faded in over ``ramp_s``.  Made from a windowed, zero-mean displacement
    -A/w^2 sin(w t) so that the table stays where it is (an acceleration A sin(w t)
    switched on at t = 0 would carry the table away at a mean speed A/w).

    Parameters
    ----------
    f_Hz : array_like
        Frequencies [Hz].
    amplitude : float
        Acceleration amplitude [m/s^2].
    ramp_s : float
        Fade-in time [s].
    """
    w = TAU * f_Hz
    return _from_displacement(lambda t: -amplitude / w ** 2 * _window(t, ramp_s) * np.sin(w * t))


def sweep_base(f0: float, f1: float, duration_s: float, amplitude: float, ramp_s: float = 0.5):
    """A linear sweep f0 -> f1 over ``duration_s`` of (nearly) constant acceleration
    amplitude: displacement -A/w(t)^2 sin(phi(t)), windowed at the start.

    Parameters
    ----------
    f0 : float
        Start frequency [Hz].
    f1 : float
        End frequency [Hz].
    duration_s : float
        The run's length [s].
    amplitude : float
        Acceleration amplitude [m/s^2].
    ramp_s : float
        Fade-in time [s].
    """
    k = (f1 - f0) / duration_s

    def x(t):
        tt = np.clip(t, 0, None)
        w = TAU * (f0 + k * tt)
        return -amplitude / w ** 2 * _window(tt, ramp_s) * np.sin(TAU * (f0 * tt + 0.5 * k * tt ** 2))
    return _from_displacement(x)


def circle_reference(radius_m: float, period_s: float, axis: str, ramp_s: float = 2.0):
    """Set-point of one axis for a circle of ``radius_m`` in the xz plane about the centre of
    the strokes, x = R cos(phi), z = R sin(phi), reached by a spiral: the radius and the
    angular speed rise smoothly over ``ramp_s`` (returns x_ref(t)).

    Parameters
    ----------
    radius_m : float
        The circle's radius [m].
    period_s : float
        Its period [s].
    axis : str
        'x' or 'z'.
    ramp_s : float
        Fade-in time [s].
    """
    w = TAU / period_s

    def ref(t):
        t = np.asarray(t, dtype=float)
        tt = np.clip(t, 0, None)
        ph = np.where(tt < ramp_s, w * tt ** 2 / (2 * ramp_s), w * (tt - ramp_s / 2))
        rad = radius_m * _window(tt, ramp_s)
        return rad * (np.cos(ph) if axis == "x" else np.sin(ph))
    return ref


class VirtualPlatformAxis:
    """One axis of the platform with its controller; :meth:`run` simulates an experiment.

    Parameters
    ----------
    hardware : callable, optional
        Axis name -> PlatformHardware.
    design : VibrationDesign
        The design.
    friction_compensation : Callable | None
        The friction compensation: screw speed [rad/s] -> torque [N m] the controller adds, fed the
        filtered encoder speed (the set point's below ``reference_fallback_rad_per_s``).  None: the
        design's linear viscous part, ``viscous_compensation`` c w.
    seed : int
        The noise's seed.
    reference_fallback_rad_per_s : float
        Screw speed [rad/s] below which ``friction_compensation`` is given the set point's speed
        instead of the measured one, so that the axis does not stick through a reversal of the set
        point.
    """

    def __init__(self, hardware: PlatformHardware, design: VibrationDesign | None,
                 friction_compensation: Callable | None = None, seed: int = 0,
                 reference_fallback_rad_per_s: float = 0.5):
        self.hw = hardware
        self.design = design
        self.compensation = friction_compensation
        self.seed = seed
        self.fallback_rad_per_s = float(reference_fallback_rad_per_s)

    def run(self, duration_s: float, base: Callable | None = None, x_ref: Callable | None = None,
            acceleration_loop: bool = True) -> PlatformRun:
        hw, p = self.hw, self.hw.axis
        d = self.design
        fs = d.sample_rate_Hz if d is not None else 1000.0
        dt = 1.0 / fs
        h = dt / N_SUB
        n = int(round(duration_s * fs))
        rng = np.random.default_rng(self.seed)
        r = p.r_m_per_rad

        # plant: states [w, w_m, th, th_m]; inputs [T_m, T_screw]
        sys = axis_state_space(p)
        A = np.asarray(sys.A, dtype=float).copy()
        Bm = np.asarray(sys.B, dtype=float)[:, 0]
        Bs = np.asarray(sys.B, dtype=float)[:, 1]
        if p.balance_stiffness_N_per_m:
            A[0, 2] -= p.balance_stiffness_N_per_m * r ** 2 / p.J_star_kgm2
        nx = 4
        Phi, G = signal.cont2discrete((A, np.column_stack([Bm, Bs]), np.zeros((1, nx)), np.zeros((1, 2))), h,
                                      method="zoh")[:2]
        Gm, Gs = G[:, 0], G[:, 1]
        g_fric = Gs[0]
        fr = hw.friction_law
        c_lin = p.c_Nms
        M_r = p.moving_mass_kg * r

        # sensors
        sens = hw.sensors
        cond = conditioning(sens.conditioning)
        top_tf = cond
        if hw.resonance_Hz:
            wr = TAU * hw.resonance_Hz
            zr = hw.resonance_zeta
            top_tf = top_tf * ct.tf([2 * zr * wr, wr ** 2], [1, 2 * zr * wr, wr ** 2])
        if hw.sensor_filter_Hz:
            wf = TAU * hw.sensor_filter_Hz
            top_tf = top_tf * ct.tf([wf ** 2], [1, math.sqrt(2) * wf, wf ** 2])
        f_top, f_base = _Filter(top_tf, h), _Filter(cond, h)
        lsb = 2 * sens.accel_range_m_per_s2 / 2 ** sens.accel_bits
        count = TAU / sens.encoder_counts_per_rev

        # controller
        limit = hw.torque_limit_Nm if hw.torque_limit_Nm is not None else p.torque_max_Nm
        dac = 2 * limit / 2 ** 16
        if d is not None:
            Cd = discrete_controller(d)
            Ac, Bc, Cc, Dc = (np.asarray(m, dtype=float) for m in (Cd.A, Cd.B, Cd.C, Cd.D))
            Bc, Cc, Dc = Bc[:, 0], Cc[0], float(Dc[0, 0])
            xc = np.zeros(Ac.shape[0])
            kp, kd = position_gains(d)
            a_d = math.exp(-TAU * d.derivative_filter_Hz * dt)
            a_v = math.exp(-TAU * d.compensation_filter_Hz * dt)
            ki_pos = kp * TAU * d.position_integral_Hz * dt
            jrot = p.J_total_kgm2 - p.moving_mass_kg * r ** 2
            k_ff = d.feedforward * jrot / r
        lat = N_SUB + int(round(hw.extra_delay_s / h))   # substeps from measurement to action
        tq_queue = np.zeros(n * N_SUB + lat + N_SUB)

        t_sub = np.arange(n * N_SUB) * h
        # the base's acceleration held over each substep at its midpoint value (a hold at the
        # substep's start would feed the plant the base 1/8 ms late)
        ab_sub = np.asarray(base(t_sub + 0.5 * h), dtype=float) if base is not None else np.zeros(n * N_SUB)
        t = np.arange(n) * dt
        xr = np.asarray(x_ref(t), dtype=float) if x_ref is not None else np.zeros(n)
        # the set-point's acceleration: fed forward as a torque through the axis's inertia, and
        # taken out of the acceleration loop's input as the top accelerometer would see it
        # (through the same conditioning), so that the loop does not fight the commanded motion
        if x_ref is not None:
            dl = 1e-3
            ar = (np.asarray(x_ref(t + dl)) - 2 * xr + np.asarray(x_ref(t - dl))) / dl ** 2
            wr = (np.asarray(x_ref(t + dl)) - np.asarray(x_ref(t - dl))) / (2 * dl) / r
            cond_d = ct.c2d(ct.ss(cond), dt, method="tustin")
            ar_seen = np.asarray(ct.forced_response(cond_d, T=t, U=ar).outputs).ravel()
        else:
            ar = ar_seen = wr = np.zeros(n)
        m_eff = p.J_total_kgm2 / r
        k_bal = p.balance_stiffness_N_per_m * r      # the set-point's share of the balance spring

        out = {k: np.zeros(n) for k in ("base_true", "top_true", "base", "top", "x", "xe", "tq", "cmd", "fr")}
        x = np.zeros(nx)
        e_prev = 0.0
        de_f = 0.0
        xe_prev = 0.0
        v_f = 0.0
        vb_hp = 0.0
        e_int = 0.0
        stuck = True
        tq_noise = rng.normal(0, hw.torque_noise_Nm, n)
        an_top = rng.normal(0, sens.accel_noise_m_per_s2, n)
        an_base = rng.normal(0, sens.accel_noise_m_per_s2, n)
        v_eps = 1e-6
        a_top_c = a_base_c = 0.0
        for k in range(n):
            # --- sample the sensors at t_k (filters hold their output from the last substep)
            top_m = np.round((a_top_c + an_top[k]) / lsb) * lsb
            base_m = np.round((a_base_c + an_base[k]) / lsb) * lsb
            xe = np.round(x[3] / count) * count * r
            # --- controller
            cmd = 0.0
            if d is not None:
                u_a = 0.0
                if acceleration_loop:
                    a_err = top_m - ar_seen[k]
                    u_a = -(Cc @ xc + Dc * a_err)
                    xc = Ac @ xc + Bc * a_err
                e = xr[k] - xe
                de = (e - e_prev) / dt if k else 0.0
                de_f = a_d * de_f + (1 - a_d) * de
                e_prev = e
                v = (xe - xe_prev) / dt if k else 0.0
                xe_prev = xe
                v_f = a_v * v_f + (1 - a_v) * v
                w_f = v_f / r
                if d.predicted_speed:
                    # complementary: + HP of minus the base speed, HP(v_b) = a_b / (s + w_v)
                    vb_hp = a_v * vb_hp + (1 - a_v) * base_m / (TAU * d.compensation_filter_Hz)
                    w_f = (v_f - vb_hp) / r
                e_int += ki_pos * e
                if self.compensation is not None:
                    # the compensation's speed: the measured one, or the set-point's where the measured
                    # one is below the fallback speed (through a reversal of the set-point the axis
                    # would otherwise stick until the position error builds the static torque)
                    u_c = float(self.compensation(w_f if abs(w_f) >= self.fallback_rad_per_s else wr[k]))
                else:
                    u_c = d.viscous_compensation * c_lin * w_f
                cmd = u_a + kp * e + e_int + kd * de_f + u_c - k_ff * base_m + m_eff * ar[k] + k_bal * xr[k]
            tq = min(max(cmd, -limit), limit)
            tq = np.round(tq / dac) * dac
            tq_queue[k * N_SUB + lat:k * N_SUB + lat + N_SUB] = tq   # held for one sample
            out["cmd"][k] = cmd
            out["top"][k], out["base"][k], out["xe"][k] = top_m, base_m, xe
            # --- plant over one sample
            for j in range(N_SUB):
                i = k * N_SUB + j
                T = tq_queue[i] + tq_noise[k]
                ab = ab_sub[i]
                x0 = Phi @ x + Gm * T + Gs * (-M_r * ab)
                w = x[0]
                if stuck or abs(w) <= v_eps:
                    # at rest: the static level of the direction the screw is pushed
                    stuck, tf_ = stick_rule(-x0[0] / g_fric, fr.direction(x0[0] > 0)[1])
                else:
                    tf_ = -_sliding_friction(float(w), fr, c_lin)
                    if (x0[0] + g_fric * tf_) * w < 0:      # would reverse: stop there if it can
                        holds, need = stick_rule(-x0[0] / g_fric, fr.direction(w > 0)[1])
                        if holds:
                            tf_, stuck = need, True
                x = x0 + Gs * tf_
                if stuck:
                    x[0] = 0.0 if abs(x[0]) < 1e-12 else x[0]
                # true accelerations at the end of the substep
                acc = A[0] @ x + Bm[0] * T + Bs[0] * (tf_ - M_r * ab)
                a_top = ab + r * acc
                a_top_c = f_top.step(a_top)
                a_base_c = f_base.step(ab)
            out["base_true"][k] = ab
            out["top_true"][k] = a_top
            out["x"][k] = r * x[2]
            out["tq"][k] = tq
            out["fr"][k] = tf_
        run = PlatformRun(t, out["base_true"], out["top_true"], out["base"], out["top"], out["x"], out["xe"], xr,
                          out["tq"], out["cmd"], out["fr"], limit, p.stroke_m)
        run._r = r
        return run
