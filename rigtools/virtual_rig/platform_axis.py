"""A virtual platform axis for the hammer test and for position-controlled runs (Part II, Ch. 11).

This is the laboratory of Chapter 11 and of the ``axis-dynamics`` records, kept
apart from the models the book teaches.  What it simulates:

* **the axis**: two inertias, the screw side J* (the moving mass reflected
  through the lead) and the motor side J_m*, on a belt of torsional stiffness
  k_t and damping c_b (:class:`~rigtools.rigs.platform.AxisParameters`),
  or, for a rigid transmission, one inertia J* + J_m*;
* **friction at the screw**: the direction-dependent Stribeck law of
  :mod:`rigtools.physics.friction` (:func:`~rigtools.physics.friction.stribeck_level`)
  with its static level, by the stick rule :func:`~rigtools.physics.friction.stick_rule`:
  a sliding screw that would cross zero speed within a step stops, and a screw at rest
  stays there while the torque on it is within the static friction of that direction;
* optionally a spring on the upper base (the z axis's pneumatic balance) and a
  constant load force (an unbalanced weight, a cable);
* **the integration**: symplectic Euler at a fine step (20 per controller
  sample in closed loop, 10 per analyser sample in the hammer test), in plain
  floats, because the friction decides the next equation;
* **the drive**: the torque follows the command through the current loop (a
  first-order lag), with a torque ripple; the force written to a record is the
  *measured* current times K_t / r: it carries the current sensor's noise, its
  offset and its converter's steps, as a real drive's log does;
* **the encoder** on the motor (``counts_per_rev``, 2 um of travel a count for
  10000 counts and a 20 mm lead), read by truncation as a counter does;
* **the controller**: a digital PID on the encoder at 1 kHz, the derivative by a
  filtered difference, the command computed from sample k applied from sample
  k + 1, clipped at the axis's torque limit.

Experiments: :meth:`VirtualAxis.run` / :meth:`VirtualAxis.record` (closed-loop
position control following a reference: :func:`multisine_reference`,
:func:`chirp_reference`, :func:`random_reference`) and
:meth:`VirtualAxis.hammer_test` (the paper's Section IV.B, Figs. 7-8).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import control as ct
import numpy as np
from scipy import signal

from rigtools.physics.axis import AxisParameters
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.physics.friction import DELTA, Friction, stick_rule, stribeck_level
from rigtools.records import Record, make_record
from rigtools.rigs.platform import ENCODER_COUNTS_PER_REV, SAMPLE_RATE_HZ, axis

__all__ = ["Drive", "PositionController", "AxisHardware", "AxisRun", "HammerTest", "VirtualAxis",
           "NO_FRICTION", "multisine_reference", "chirp_reference", "random_reference", "traverse_reference",
           "friction_from_forces", "identification_reference", "X_AXIS", "BELT_AXIS", "CLEAN_AXIS",
           "axis_x_record", "axis_belt_record", "axis_clean_record"]

TAU = 2.0 * math.pi
N_SUB_LOOP = 20
N_SUB_HAMMER = 10

#: A friction law that is zero everywhere (for a viscous-only axis, pass ``c_*_Nms``).
NO_FRICTION = Friction(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0)


@dataclass(frozen=True)
class Drive:
    """The servo drive: current loop, torque ripple and the measured current as a force.

    Attributes
    ----------
    current_lag_s : float
        Time constant of the closed current loop
    torque_noise_Nm : float
        Torque ripple, rms, white at the controller's rate
    current_noise_N : float
        Current-sensor noise as a force, rms
    force_offset_N : float
        Current-sensor offset as a force
    force_lsb_N : float
        The current converter's step, as a force
    """

    current_lag_s: float = 2.0e-4      # time constant of the closed current loop
    torque_noise_Nm: float = 0.002     # torque ripple, rms, white at the controller's rate
    current_noise_N: float = 1.0       # current-sensor noise as a force, rms
    force_offset_N: float = 0.0        # current-sensor offset as a force
    force_lsb_N: float = 0.25          # the current converter's step, as a force


@dataclass(frozen=True)
class PositionController:
    """Digital PID on the encoder: u = K_p e + K_i sum(e) T + K_d de/dt (filtered difference).

    Attributes
    ----------
    kp_N_per_m : float
        Proportional gain K_p on the encoder's position error, as a force on the upper base [N/m].
    ki_N_per_m_s : float
        Integral gain K_i on the time integral of the error (frozen while the command is clipped)
        [N/(m s)].
    kd_Ns_per_m : float
        Derivative gain K_d on the filtered difference of the error [N s/m].
    derivative_filter_Hz : float
        Corner of the first-order low-pass on the error's difference, pole matched at the
        controller's rate [Hz].
    rate_Hz : float
        The controller's sample rate [Hz] (the platform's 1 kHz by default).
    """

    kp_N_per_m: float
    ki_N_per_m_s: float
    kd_Ns_per_m: float
    derivative_filter_Hz: float = 150.0
    rate_Hz: float = SAMPLE_RATE_HZ

    @classmethod
    def design(cls, mass_kg: float, bandwidth_Hz: float = 4.0, damping: float = 0.7,
               rate_Hz: float = SAMPLE_RATE_HZ, derivative_filter_Hz: float = 150.0) -> "PositionController":
        """Gains placing the rigid axis M s^3 + K_d s^2 + K_p s + K_i at (s + w)(s^2 + 2 zeta w s + w^2)."""
        if not (mass_kg > 0 and bandwidth_Hz > 0 and damping > 0):
            raise ValueError("PositionController.design: mass_kg, bandwidth_Hz and damping must be positive")
        w = TAU * bandwidth_Hz
        return cls(mass_kg * (2 * damping + 1) * w ** 2, mass_kg * w ** 3, mass_kg * (2 * damping + 1) * w,
                   derivative_filter_Hz, rate_Hz)


@dataclass(frozen=True)
class AxisHardware:
    """The physical axis and its instruments.

    ``friction`` None takes the axis's own law; ``belt_frequency_Hz`` None the axis's own
    belt (``rigid=True`` joins the two inertias); ``spring_N_per_m`` None the axis's balance
    stiffness; ``load_N`` is a constant force on the upper base along +x.

    Attributes
    ----------
    axis : AxisParameters
        The axis's nominal parameters: inertias, lead, belt, friction and limits.
    friction : Friction | None
        The friction law at the screw; None: the axis's own (:data:`NO_FRICTION` for none).
    belt_frequency_Hz : float | None
        The belt's free-free mode (motor torque-free), which sets its stiffness [Hz]; None: the
        axis's own.
    belt_damping : float | None
        The belt mode's damping ratio; None: the axis's own.
    rigid : bool
        A rigid transmission: the two inertias joined into one, J* + J_m*, no belt mode.
    spring_N_per_m : float | None
        Stiffness of a spring on the upper base (the z axis's pneumatic balance) [N/m]; None: the
        axis's balance stiffness.
    spring_rest_m : float
        The travel at which that spring exerts no force [m].
    load_N : float
        A constant force on the upper base along +x (an unbalanced weight, a cable) [N]; 0: none.
    drive : Drive
        The servo drive: current-loop lag, torque ripple, and the current sensor's noise, offset and
        step.
    counts_per_rev : int
        The motor encoder's counts a revolution (10000: 2 um of travel a count with a 20 mm lead).
    torque_limit_Nm : float | None
        The motor torque limit the command is clipped at [N m]; None: the axis's F_max r.
    """

    axis: AxisParameters
    friction: Friction | None = None
    belt_frequency_Hz: float | None = None
    belt_damping: float | None = None
    rigid: bool = False
    spring_N_per_m: float | None = None
    spring_rest_m: float = 0.0
    load_N: float = 0.0
    drive: Drive = field(default_factory=Drive)
    counts_per_rev: int = ENCODER_COUNTS_PER_REV
    torque_limit_Nm: float | None = None

    def with_(self, **changes) -> "AxisHardware":
        return replace(self, **changes)

    @property
    def parameters(self) -> AxisParameters:
        """The axis's parameters with this hardware's belt."""
        p = self.axis
        changes = {}
        if self.belt_frequency_Hz is not None:
            changes["belt_frequency_Hz"] = float(self.belt_frequency_Hz)
        if self.belt_damping is not None:
            changes["belt_damping"] = float(self.belt_damping)
        return p.with_(**changes) if changes else p

    @property
    def friction_law(self) -> Friction:
        return self.axis.friction if self.friction is None else self.friction

    @property
    def spring(self) -> float:
        return self.axis.balance_stiffness_N_per_m if self.spring_N_per_m is None else float(self.spring_N_per_m)

    @property
    def encoder_step_m(self) -> float:
        return self.axis.lead_m / self.counts_per_rev

    @property
    def torque_limit(self) -> float:
        return self.axis.torque_max_Nm if self.torque_limit_Nm is None else float(self.torque_limit_Nm)


@dataclass
class AxisRun:
    """One closed-loop run at the controller's rate; the first three are what a record holds.

    Attributes
    ----------
    time : np.ndarray
        Sample times from the run's start, at the controller's rate [s].
    force : np.ndarray
        Measured motor current as a force, T/r [N]
    position : np.ndarray
        Motor encoder [m]
    reference : np.ndarray
        Position set point [m]
    x_screw : np.ndarray
        True travel of the upper base [m]
    x_motor : np.ndarray
        True travel at the motor, r theta_m [m]
    v_screw : np.ndarray
        True speed of the upper base [m/s]
    force_true : np.ndarray
        Applied motor torque as a force [N]
    command : np.ndarray
        The controller's force before the clip [N]
    force_limit_N : float
        The clip on the controller's force: the torque limit over r [N].
    """

    time: np.ndarray
    force: np.ndarray          # measured motor current as a force, T/r [N]
    position: np.ndarray       # motor encoder [m]
    reference: np.ndarray      # position set point [m]
    x_screw: np.ndarray        # true travel of the upper base [m]
    x_motor: np.ndarray        # true travel at the motor, r theta_m [m]
    v_screw: np.ndarray        # true speed of the upper base [m/s]
    force_true: np.ndarray     # applied motor torque as a force [N]
    command: np.ndarray        # the controller's force before the clip [N]
    force_limit_N: float

    @property
    def saturated_fraction(self) -> float:
        return float(np.mean(np.abs(self.command) >= self.force_limit_N))


@dataclass
class HammerTest:
    """Hits of the dynamometric hammer on the upper base, sampled by the analyser.

    ``force`` and ``acceleration`` have one row a hit; time 0 is the start of each record,
    the pulse begins ``pretrigger_s`` later.

    Attributes
    ----------
    time : np.ndarray
        Time within each hit's record from its start, the same for every hit, at the analyser's rate
        [s].
    force : np.ndarray
        Hammer load cell [N]
    acceleration : np.ndarray
        Upper-base accelerometer through its conditioning [m/s^2]
    sample_rate_Hz : float
        The analyser's sample rate [Hz].
    pretrigger_s : float
        Time from the start of each record to the start of the hammer's pulse [s].
    conditioning : Conditioning
        The accelerometer's signal conditioning the acceleration passed through before the
        analyser's anti-alias filter (default the platform's).
    sliding_speed_rad_s : float
        Screw speed the axis slides at when hit (0: at rest)
    drive_torque_Nm : float
        The constant torque the drive holds during the test
    sliding_time_s : np.ndarray
        Per hit: how long the screw slid after the hit (inf: throughout)
    """

    time: np.ndarray
    force: np.ndarray            # hammer load cell [N]
    acceleration: np.ndarray     # upper-base accelerometer through its conditioning [m/s^2]
    sample_rate_Hz: float
    pretrigger_s: float
    conditioning: Conditioning
    sliding_speed_rad_s: float   # screw speed the axis slides at when hit (0: at rest)
    drive_torque_Nm: float       # the constant torque the drive holds during the test
    sliding_time_s: np.ndarray   # per hit: how long the screw slid after the hit (inf: throughout)

    @property
    def n_hits(self) -> int:
        return int(self.force.shape[0])


def friction_from_forces(p: AxisParameters, Fc_N: float = 0.0, Fs_N: float | None = None, c_Ns_per_m: float = 0.0,
                         vs_m_per_s: float = 0.0127, Fc_neg_N: float | None = None, Fs_neg_N: float | None = None,
                         c_neg_Ns_per_m: float | None = None) -> Friction:
    """A :class:`Friction` at the screw from levels given as forces on the upper base (F = T / r).

    Parameters
    ----------
    p : AxisParameters
        The axis.
    Fc_N : float
        Coulomb level as a force [N].
    Fs_N : float, optional
        Static level [N].
    c_Ns_per_m : float
        Viscous slope [N s/m].
    vs_m_per_s : float
        Stribeck speed [m/s].
    Fc_neg_N : float, optional
        Negative direction's Coulomb level [N].
    Fs_neg_N : float, optional
        Its static level [N].
    c_neg_Ns_per_m : float, optional
        Its viscous slope [N s/m].

    Returns
    -------
    Friction
    """
    r = p.r_m_per_rad
    Fs_N = Fc_N if Fs_N is None else Fs_N
    Fc_neg_N = Fc_N if Fc_neg_N is None else Fc_neg_N
    Fs_neg_N = Fs_N if Fs_neg_N is None else Fs_neg_N
    c_neg = c_Ns_per_m if c_neg_Ns_per_m is None else c_neg_Ns_per_m
    return Friction(Fc_N * r, Fs_N * r, c_Ns_per_m * r * r, Fc_neg_N * r, Fs_neg_N * r, c_neg * r * r,
                    vs_m_per_s / r)


# --- references ---------------------------------------------------------------------------

def _fade(t, ramp_s):
    if ramp_s <= 0:
        return np.ones_like(t)
    w = np.clip(t / ramp_s, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * w))


def multisine_reference(frequencies_Hz, amplitude_m: float, seed: int = 0, ramp_s: float = 0.5,
                        centre_m: float = 0.0) -> Callable:
    """x_ref(t): equal-velocity sines at ``frequencies_Hz`` with random phases, scaled so that the
    largest excursion is ``amplitude_m``, faded in over ``ramp_s``.

    Parameters
    ----------
    frequencies_Hz : array_like
        The lines [Hz].
    amplitude_m : float
        The largest excursion [m].
    seed : int
        The noise's seed.
    ramp_s : float
        Fade-in time [s].
    centre_m : float
        The stroke's centre [m].

    Returns
    -------
    Callable
    """
    f = np.asarray(frequencies_Hz, dtype=float)
    if f.ndim != 1 or f.size == 0 or np.any(f <= 0):
        raise ValueError("multisine_reference: frequencies_Hz must be positive")
    phase = np.random.default_rng(seed).uniform(0, TAU, f.size)
    weights = 1.0 / f            # the same speed amplitude at every line
    t_grid = np.linspace(0, 2.0 / f.min(), 4000)
    peak = np.max(np.abs(np.sin(TAU * np.outer(t_grid, f) + phase) @ weights))
    scale = amplitude_m / peak

    def ref(t):
        t = np.asarray(t, dtype=float)
        return centre_m + _fade(t, ramp_s) * scale * (np.sin(TAU * np.outer(t, f) + phase) @ weights)
    return ref


def chirp_reference(f0_Hz: float, f1_Hz: float, duration_s: float, acceleration_m_per_s2: float,
                    ramp_s: float = 0.3, max_amplitude_m: float = 0.03, centre_m: float = 0.0) -> Callable:
    """x_ref(t): a logarithmic sweep f0 -> f1 of constant acceleration amplitude, the displacement
    amplitude a / w^2 held below ``max_amplitude_m`` by a smooth limit (a kink in the envelope
    would be a jump of the speed).

    Parameters
    ----------
    f0_Hz : float
        Start frequency [Hz].
    f1_Hz : float
        End frequency [Hz].
    duration_s : float
        The run's length [s].
    acceleration_m_per_s2 : float
        Acceleration amplitude [m/s^2].
    ramp_s : float
        Fade-in time [s].
    max_amplitude_m : float
        Largest displacement amplitude [m].
    centre_m : float
        The stroke's centre [m].

    Returns
    -------
    Callable
    """
    if not (0 < f0_Hz < f1_Hz and duration_s > 0):
        raise ValueError("chirp_reference: need 0 < f0_Hz < f1_Hz and a positive duration")
    beta = math.log(f1_Hz / f0_Hz) / duration_s

    def ref(t):
        t = np.asarray(t, dtype=float)
        f = f0_Hz * np.exp(beta * t)
        phase = TAU * f0_Hz * (np.exp(beta * t) - 1.0) / beta
        free = acceleration_m_per_s2 / (TAU * f) ** 2
        amp = free / np.sqrt(1.0 + (free / max_amplitude_m) ** 2)
        return centre_m + _fade(t, ramp_s) * amp * np.sin(phase)
    return ref


def traverse_reference(speed_m_per_s: float, half_stroke_m: float, duration_s: float, corner_s: float = 0.15,
                       rate_Hz: float = 1000.0, ramp_s: float = 0.5, centre_m: float = 0.0,
                       extra: Callable | None = None) -> Callable:
    """x_ref(t): back and forth over +-``half_stroke_m`` at ``speed_m_per_s``, the reversals rounded
    over ``corner_s`` (a Hann-window average of the triangle), faded in over ``ramp_s``, plus an
    optional ``extra`` reference (a small broadband motion superimposed while the axis slides).

    Parameters
    ----------
    speed_m_per_s : float
        The traverse speed [m/s].
    half_stroke_m : float
        The half stroke [m].
    duration_s : float
        The run's length [s].
    corner_s : float
        The reversals' rounding [s].
    rate_Hz : float
        The grid's rate [Hz].
    ramp_s : float
        Fade-in time [s].
    centre_m : float
        The stroke's centre [m].
    extra : callable, optional
        A reference added on top.

    Returns
    -------
    Callable
    """
    if not (speed_m_per_s > 0 and half_stroke_m > 0 and duration_s > 0):
        raise ValueError("traverse_reference: speed, half stroke and duration must be positive")
    n = int(math.ceil(duration_s * rate_Hz)) + 2
    t = np.arange(n) / rate_Hz
    period = 4.0 * half_stroke_m / speed_m_per_s
    ph = (t / period + 0.25) % 1.0
    tri = np.where(ph < 0.5, -half_stroke_m + 4 * half_stroke_m * ph, 3 * half_stroke_m - 4 * half_stroke_m * ph)
    w = max(1, int(round(corner_s * rate_Hz)))
    k = np.hanning(2 * w + 1)
    smooth = np.convolve(np.pad(tri, (w, w), mode="edge"), k / k.sum(), mode="valid")

    def ref(tt):
        tt = np.asarray(tt, dtype=float)
        out = centre_m + _fade(tt, ramp_s) * np.interp(tt, t, smooth)
        return out + (extra(tt) if extra is not None else 0.0)
    return ref


def random_reference(band_Hz: float, rms_m: float, duration_s: float, seed: int = 0, rate_Hz: float = 1000.0,
                     ramp_s: float = 0.5, centre_m: float = 0.0) -> Callable:
    """x_ref(t): white noise through a 4th-order Butterworth low-pass at ``band_Hz`` (zero phase),
    scaled to ``rms_m``, interpolated between its samples.

    Parameters
    ----------
    band_Hz : float
        The low-pass's corner [Hz].
    rms_m : float
        The rms [m].
    duration_s : float
        The run's length [s].
    seed : int
        The noise's seed.
    rate_Hz : float
        The grid's rate [Hz].
    ramp_s : float
        Fade-in time [s].
    centre_m : float
        The stroke's centre [m].

    Returns
    -------
    Callable
    """
    n = int(math.ceil(duration_s * rate_Hz)) + 2
    rng = np.random.default_rng(seed)
    b, a = signal.butter(4, band_Hz / (rate_Hz / 2))
    x = signal.filtfilt(b, a, rng.standard_normal(n + 400))[200:200 + n]
    x *= rms_m / np.std(x)
    tg = np.arange(n) / rate_Hz

    def ref(t):
        t = np.asarray(t, dtype=float)
        return centre_m + _fade(t, ramp_s) * np.interp(t, tg, x)
    return ref


# --- the axis -----------------------------------------------------------------------------

class _Mechanics:
    """The state of the two-inertia axis with stick-slip friction at the screw, in plain floats."""

    def __init__(self, hw: AxisHardware, x0_m: float = 0.0):
        p = hw.parameters
        self.r = r = p.r_m_per_rad
        self.rigid = hw.rigid
        self.Js = p.J_star_kgm2
        self.Jm = p.J_motor_star_kgm2
        self.k = p.k_belt_Nm_per_rad
        self.cb = p.c_belt_Nms_per_rad
        f = hw.friction_law
        self.fr = (f.Tc_pos_Nm, f.Ts_pos_Nm, f.c_pos_Nms, f.Tc_neg_Nm, f.Ts_neg_Nm, f.c_neg_Nms, f.vs_rad_per_s)
        self.kspring = hw.spring * r * r                     # N m/rad at the screw
        self.qrest = hw.spring_rest_m / r
        self.tload = hw.load_N * r
        self.ws = self.wm = 0.0
        self.qs = self.qm = x0_m / r
        self.torque = 0.0                                    # applied motor torque

    def friction(self, w):
        """The sliding friction torque [N m] at screw speed ``w`` [rad/s] (a float, not zero)."""
        tcp, tsp, cp, tcn, tsn, cn, vs = self.fr
        if w > 0:
            return stribeck_level(w, tcp, tsp, vs, DELTA, math.exp) + cp * w
        return -stribeck_level(w, tcn, tsn, vs, DELTA, math.exp) + cn * w

    def advance(self, t_cmd, n_sub, h, alpha, t_ext=None, accel=None, offset=0):
        """Step ``n_sub`` fine steps of ``h`` with the torque moving toward ``t_cmd`` by ``alpha`` a
        step; ``t_ext[offset + i]`` an external torque on the screw (the hammer); the screw's
        acceleration r dw/dt is written to ``accel[offset + i]`` if given.  Returns the slid flag."""
        ws, wm, qs, qm, tm = self.ws, self.wm, self.qs, self.qm, self.torque
        Js, Jm, k, cb = self.Js, self.Jm, self.k, self.cb
        tsp, tsn = self.fr[1], self.fr[4]
        sliding = self.friction
        ksp, qrest, tload, r = self.kspring, self.qrest, self.tload, self.r
        rigid = self.rigid
        Jt = Js + Jm
        moved = False
        for i in range(n_sub):
            tm += alpha * (t_cmd - tm)
            te = tload - ksp * (qs - qrest)
            if t_ext is not None:
                te += t_ext[offset + i]
            if rigid:
                te += tm
                jj = Jt
            else:
                tb = k * (qm - qs) + cb * (wm - ws)
                wm += h * (tm - tb) / Jm
                te += tb
                jj = Js
            w_old = ws
            if ws == 0.0:
                # at rest: the static level of the direction the screw is pushed holds it, or it breaks away
                holds, tf = stick_rule(te, tsp if te > 0 else tsn)
                if not holds:
                    ws = h * (te - tf) / jj
            else:
                wn = ws + h * (te - sliding(ws)) / jj
                ws = 0.0 if wn * ws <= 0.0 else wn
            if ws != 0.0:
                moved = True
            if accel is not None:
                accel[offset + i] = r * (ws - w_old) / h
            qs += h * ws
            if rigid:
                wm, qm = ws, qs
            else:
                qm += h * wm
        self.ws, self.wm, self.qs, self.qm, self.torque = ws, wm, qs, qm, tm
        return moved


class VirtualAxis:
    """One platform axis on the bench: closed-loop runs and the hammer test.

    Parameters
    ----------
    hardware : callable, optional
        Axis name -> PlatformHardware.
    seed : int
        The noise's seed.
    """

    def __init__(self, hardware: AxisHardware | str = "x", seed: int = 0):
        self.hw = AxisHardware(axis(hardware)) if isinstance(hardware, str) else hardware
        self.seed = int(seed)

    def with_(self, seed: int | None = None, **changes) -> "VirtualAxis":
        return VirtualAxis(self.hw.with_(**changes) if changes else self.hw, self.seed if seed is None else seed)

    # -- closed loop -------------------------------------------------------------------------

    def run(self, reference: Callable, duration_s: float, controller: PositionController | None = None,
            start_m: float = 0.0) -> AxisRun:
        """Position control on the motor encoder following ``reference`` (t -> x_ref [m])."""
        hw = self.hw
        p = hw.parameters
        if controller is None:
            controller = PositionController.design(p.effective_mass_kg)
        fs = controller.rate_Hz
        dt = 1.0 / fs
        n = int(round(duration_s * fs))
        if n < 10:
            raise ValueError("VirtualAxis.run: duration_s is shorter than ten controller samples")
        h = dt / N_SUB_LOOP
        alpha = 1.0 - math.exp(-h / hw.drive.current_lag_s)
        rng = np.random.default_rng(self.seed)
        r = p.r_m_per_rad
        t = np.arange(n) * dt
        x_ref = np.asarray(reference(t), dtype=float) + start_m
        mech = _Mechanics(hw, start_m)
        q = hw.encoder_step_m
        tlim = hw.torque_limit
        flim = tlim / r
        kp, ki, kd = controller.kp_N_per_m, controller.ki_N_per_m_s, controller.kd_Ns_per_m
        a_d = math.exp(-TAU * controller.derivative_filter_Hz * dt)
        ripple = hw.drive.torque_noise_Nm * rng.standard_normal(n)
        sensor = hw.drive.current_noise_N * rng.standard_normal(n)
        enc_offset = rng.uniform(0, q)          # where the counter's zero falls within a count
        out_f, out_x, xs, xm, vs, ft, cmd = (np.empty(n) for _ in range(7))
        integral, d_state, e_prev = 0.0, 0.0, None
        pending = 0.0
        for i in range(n):
            # sample: encoder, current sensor
            x_enc = math.floor((mech.qm * r + enc_offset) / q) * q
            out_x[i] = x_enc
            xs[i], xm[i], vs[i] = mech.qs * r, mech.qm * r, mech.ws * r
            ft[i] = mech.torque / r
            out_f[i] = mech.torque / r + sensor[i] + hw.drive.force_offset_N
            # control law
            e = x_ref[i] - x_enc
            if e_prev is None:
                e_prev = e
            d_state = a_d * d_state + (1.0 - a_d) * (e - e_prev) / dt
            e_prev = e
            integral += e * dt
            u = kp * e + ki * integral + kd * d_state
            cmd[i] = u
            if abs(u) >= flim:
                integral -= e * dt               # no wind-up while clipped
            u = min(max(u, -flim), flim)
            # the command of sample i acts from sample i + 1
            mech.advance(pending * r + ripple[i], N_SUB_LOOP, h, alpha)
            pending = u
        lsb = hw.drive.force_lsb_N
        if lsb > 0:
            out_f = np.round(out_f / lsb) * lsb
        return AxisRun(t, out_f, out_x, x_ref, xs, xm, vs, ft, cmd, flim)

    def record(self, reference: Callable, duration_s: float, controller: PositionController | None = None,
               title: str = "position-controlled axis", start_m: float = 0.0) -> Record:
        """:meth:`run`, written as an ``axis-dynamics`` record."""
        run = self.run(reference, duration_s, controller, start_m)
        fs = 1.0 / (run.time[1] - run.time[0])
        return make_record("axis-dynamics", {"time [s]": np.round(run.time, 6), "force [N]": run.force,
                                             "position [m]": np.round(run.position, 9)},
                           title=title, sample_rate_hz=f"{fs:g}", axis=self.hw.axis.name,
                           source=f"virtual platform axis, seed {self.seed}")

    # -- the hammer test ---------------------------------------------------------------------

    def hammer_test(self, n_hits: int = 5, peak_force_N: float = 200.0, pulse_s: float = 1.0e-3,
                    sample_rate_Hz: float = 5000.0, record_s: float = 2.0, pretrigger_s: float = 0.05,
                    sliding_speed_rad_s: float = 10.0, settle_s: float = 0.4,
                    sensing: Conditioning | None = None, force_noise_N: float = 0.3,
                    accel_noise_m_per_s2: float = 0.005, accel_range_m_per_s2: float = 50.0,
                    accel_bits: int = 16, start_m: float = -0.09) -> HammerTest:
        """The paper's hammer test (Section IV.B): half-sine blows on the upper base.

        The drive holds a constant torque and does not respond to motion (torque mode, no loop):
        at the belt mode the motor is torque-free, as with the drive disabled.  With
        ``sliding_speed_rad_s`` > 0 the torque is the friction at that screw speed, so the axis
        slides steadily and each blow finds friction on its sliding branch; with 0 the axis is
        at rest and the torque is zero.  Each blow varies by 10 % in force and duration.  The
        accelerometer passes through ``sensing`` (default: the platform's conditioning) and both
        channels through the analyser's anti-alias filter (4th-order Butterworth at 0.4 fs) before
        sampling; the accelerometer's converter has ``accel_bits`` over +-``accel_range``.
        """
        if n_hits < 1 or record_s <= 0 or sample_rate_Hz <= 0 or pulse_s <= 0:
            raise ValueError("hammer_test: n_hits, record_s, sample_rate_Hz and pulse_s must be positive")
        hw = self.hw
        p = hw.parameters
        r = p.r_m_per_rad
        sensing = Conditioning() if sensing is None else sensing
        rng = np.random.default_rng(self.seed)
        n_sub = N_SUB_HAMMER
        h = 1.0 / (sample_rate_Hz * n_sub)
        alpha = 1.0 - math.exp(-h / hw.drive.current_lag_s)
        n = int(round(record_s * sample_rate_Hz))
        n_fine = n * n_sub
        mech0 = _Mechanics(hw, start_m)
        t0 = 0.0
        if sliding_speed_rad_s > 0:
            t0 = mech0.friction(sliding_speed_rad_s) - mech0.tload
        # the analyser: the same anti-alias filter on both channels; the accelerometer's
        # conditioning on its own channel, all at the fine step (Tustin)
        b_aa, a_aa = signal.butter(4, 0.4 * sample_rate_Hz / (0.5 / h))
        hc = ct.c2d(ct.tf(conditioning(sensing)), h, method="tustin")
        b_c = np.ravel(hc.num[0][0]) / hc.den[0][0][0]
        a_c = np.ravel(hc.den[0][0]) / hc.den[0][0][0]
        tf_fine = np.arange(n_fine) * h
        lsb = 2 * accel_range_m_per_s2 / 2 ** accel_bits
        forces, accels, slid = [], [], []
        for _ in range(n_hits):
            mech = _Mechanics(hw, start_m)
            # brought to speed, then left to the constant torque: start from the steady slide
            # (both sides at the speed, the belt stretched by the torque it carries) and settle
            mech.torque = t0
            if sliding_speed_rad_s > 0:
                mech.ws = mech.wm = float(sliding_speed_rad_s)
                if not mech.rigid:
                    mech.qm = mech.qs + t0 / mech.k
            n_settle = int(round(settle_s / h / n_sub))
            for _k in range(n_settle):
                mech.advance(t0, n_sub, h, alpha)
            amp = peak_force_N * rng.uniform(0.9, 1.1)
            width = pulse_s * rng.uniform(0.9, 1.1)
            tau = tf_fine - pretrigger_s
            f_true = np.where((tau >= 0) & (tau <= width), amp * np.sin(np.pi * np.clip(tau, 0, width) / width), 0.0)
            t_ext = (r * f_true).tolist()
            acc = [0.0] * n_fine
            stop = math.inf
            for k in range(n):
                moved = mech.advance(t0, n_sub, h, alpha, t_ext=t_ext, accel=acc, offset=k * n_sub)
                if not moved and math.isinf(stop) and k * n_sub * h > pretrigger_s + width:
                    stop = k * n_sub * h - pretrigger_s
            acc = np.asarray(acc)
            a_meas = signal.lfilter(b_c, a_c, acc)
            a_meas = signal.lfilter(b_aa, a_aa, a_meas)[::n_sub]
            a_meas = a_meas + accel_noise_m_per_s2 * rng.standard_normal(n)
            a_meas = np.clip(np.round(a_meas / lsb) * lsb, -accel_range_m_per_s2, accel_range_m_per_s2)
            f_meas = signal.lfilter(b_aa, a_aa, f_true)[::n_sub] + force_noise_N * rng.standard_normal(n)
            forces.append(f_meas)
            accels.append(a_meas)
            slid.append(stop)
        return HammerTest(np.arange(n) / sample_rate_Hz, np.array(forces), np.array(accels), float(sample_rate_Hz),
                          float(pretrigger_s), sensing, float(sliding_speed_rad_s), float(t0), np.array(slid))


# --- the records of data/platform ----------------------------------------------------------

def identification_reference(duration_s: float = 8.0, speed_m_per_s: float = 0.05, half_stroke_m: float = 0.04,
                             wiggle_Hz: float = 30.0, wiggle_rms_m: float = 1.5e-4, seed: int = 0) -> Callable:
    """The identification experiment of Chapter 11: traverses at constant speed with a small broadband
    motion on top, so that the axis slides (friction on its sliding branch, as in the hammer test) while
    the force carries frequencies up to and beyond the belt's.

    Parameters
    ----------
    duration_s : float
        The run's length [s].
    speed_m_per_s : float
        The traverse speed [m/s].
    half_stroke_m : float
        The half stroke [m].
    wiggle_Hz : float
        The broadband motion's band [Hz].
    wiggle_rms_m : float
        Its rms [m].
    seed : int
        The noise's seed.

    Returns
    -------
    Callable
    """
    wiggle = random_reference(wiggle_Hz, wiggle_rms_m, duration_s, seed=seed)
    return traverse_reference(speed_m_per_s, half_stroke_m, duration_s, extra=wiggle)


#: The x axis as the parameter set has it (its belt, its direction-dependent Stribeck friction) with a
#: current sensor that reads 1.5 N high.
X_AXIS = AxisHardware(axis("x"), drive=Drive(force_offset_N=1.5))
#: The y axis as the parameter set has it, its current sensor without offset.
BELT_AXIS = AxisHardware(axis("y"))
#: An axis without friction or compliance: the x axis's inertia on a stiff coupling, on guides with
#: viscous drag only (the book's choice for a record the nominal model describes).
CLEAN_AXIS = AxisHardware(axis("x"), friction=friction_from_forces(axis("x"), 0.0, 0.0, 133.0), rigid=True)


def axis_x_record() -> Record:
    """data/platform/axis_x.csv: the x axis under position control in the identification experiment.

    Returns
    -------
    Record
    """
    return VirtualAxis(X_AXIS, seed=61).record(identification_reference(seed=61), 8.0,
                                                title="x axis, traverses at 50 mm/s with a 30 Hz broadband motion")


def axis_belt_record() -> Record:
    """data/platform/axis_belt.csv: the y axis, a broadband motion up to 40 Hz on the traverses.

    Returns
    -------
    Record
    """
    return VirtualAxis(BELT_AXIS, seed=62).record(
        identification_reference(wiggle_Hz=40.0, wiggle_rms_m=2.0e-4, seed=62), 8.0,
        title="y axis, traverses at 50 mm/s with a 40 Hz broadband motion")


def axis_clean_record() -> Record:
    """data/platform/axis_clean.csv: a rigid, viscous axis following a multisine.

    Returns
    -------
    Record
    """
    return VirtualAxis(CLEAN_AXIS, seed=63).record(
        multisine_reference([0.3, 0.7, 1.1, 1.7, 2.3, 3.1], 0.03, seed=63), 8.0,
        title="a rigid viscous axis following a 0.3-3.1 Hz multisine")


#: The z axis on a stiff coupling with viscous drag only, carried by its pneumatic balance: the
#: balance's 400 N/m is the one effect the rigid model lacks.
BALANCE_AXIS = AxisHardware(axis("z"), friction=friction_from_forces(axis("z"), 0.0, 0.0, 133.0), rigid=True)
#: The x axis's inertia on a stiff coupling with a Stribeck friction: 15 N sliding, 30 N at rest,
#: falling over 12.7 mm/s (4 rad/s at the screw), the same in both directions.
STRIBECK_AXIS = AxisHardware(axis("x"), friction=friction_from_forces(axis("x"), 15.0, 30.0, 133.0, 0.0127),
                             rigid=True)


def axis_z_balance_record() -> Record:
    """data/platform/axis_z_balance.csv: the z axis on its pneumatic balance, following a multisine."""
    return VirtualAxis(BALANCE_AXIS, seed=64).record(
        multisine_reference([0.3, 0.7, 1.1, 1.7, 2.3, 3.1], 0.03, seed=64), 8.0,
        title="z axis on its pneumatic balance, a 0.3-3.1 Hz multisine")


def axis_stribeck_record() -> Record:
    """data/platform/axis_stribeck.csv: slow traverses through the Stribeck hump (2.5 vs, swaying)."""
    vs = 0.0127
    speed, f_sway = 2.5 * vs, 0.6
    sway = multisine_reference([f_sway], 0.8 * speed / (TAU * f_sway), seed=65)
    return VirtualAxis(STRIBECK_AXIS, seed=65).record(
        traverse_reference(speed, 0.01, 8.0, corner_s=0.2, extra=sway), 8.0,
        title="x axis, slow traverses at 32 mm/s swaying through the Stribeck hump")
