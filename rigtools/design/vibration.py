"""Vibration control of one platform axis (paper Section V.A and V.C).

The command of eq. (11) is the motor torque T_m = -g R(s) a_top fed back from
the upper base's absolute acceleration, with the regulator (12)

    R(s) = mu (1 + s/omega_z) / (1 + s/omega_p),   f_p = 2 Hz, f_z = 20 Hz,

the gain g folded into mu [N m per m/s^2].  The measured acceleration passes
through the accelerometer's signal conditioning H_c(s) (a 0.2 Hz AC coupling
and a 2nd-order 60 Hz Butterworth low-pass: our choice, the paper measured its
own but does not print it) and a notch N(s) at the belt resonance.  A position
loop on the motor encoder keeps the axis off its end stops (Section V.C):
a PD placed by pole placement on the rigid axis, J_tot/r s^2 + K_d s + K_p with
roots at omega_n (zeta_n +- sqrt(zeta_n^2 - 1)), f_n = 2 Hz and zeta_n = 1.1 for
x and y, 1 Hz for z.

Loop functions, all with the position loop closed:

* the acceleration loop gain L(s) = R N H_c P_a with P_a the torque-to-
  acceleration transfer of the axis (position loop included);
* the disturbance sensitivity S = 1/(1 + L) (paper Fig. 11, with and without
  H_c);
* the transmissibility a_top/a_b of the closed loop (paper Fig. 12).

The regulator gain is not in the paper: :func:`paper_design` chooses it so
that the design model attenuates the 5 Hz base acceleration of test 1 by 4,
the paper's result; every other number of Part II is then a prediction.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import Callable

import control as ct
import numpy as np
from scipy.optimize import brentq

from rigtools.physics.axis import AxisParameters, base_excited_plant, rigid_plant
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.physics.friction import Friction, friction_torque
from rigtools.physics.loop import ControllerBlock, DigitalLoop, state_space
from rigtools.rigs.platform import SAMPLE_RATE_HZ, axis

__all__ = ["VibrationDesign", "regulator", "notch", "position_gains",
           "position_controller", "acceleration_controller", "closed_loop", "transmissibility", "freqresp",
           "sensitivity", "loop_gain", "isolation_ratio", "paper_design", "PAPER_MU", "mu_for_isolation", "improved_design",
           "discrete_controller", "stability_margins", "controller_blocks", "digital_loop",
           "placed_poles", "rigid_loop_polynomial", "position_loop_transmissibility", "virtual_mass_poles",
           "belt_mode", "belt_mode_damping", "speed_filter", "setpoint_response", "quasi_static_error",
           "friction_disturbance_error", "describing_gain", "LimitCycle", "limit_cycle_prediction"]

_s = ct.tf("s")
TAU = 2 * math.pi




@dataclass(frozen=True)
class VibrationDesign:
    """Everything that defines the controller of one axis.

    Attributes
    ----------
    axis : AxisParameters
        The axis the design is for: its two-inertia model, belt, friction and limits.
    mu_Nm_per_m_s2 : float
        The regulator gain mu of eq. (12), the feedback gain g folded in [N m per m/s^2]: the motor
        torque per unit of upper-base acceleration at low frequency.
    pole_Hz : float
        The regulator's pole f_p = omega_p / 2 pi of eq. (12) [Hz]; the paper's 2 Hz by default.
    zero_Hz : float
        The regulator's zero f_z = omega_z / 2 pi of eq. (12) [Hz]; the paper's 20 Hz by default.
    notch_Hz : float | None
        None: no notch
    notch_depth : float
        Zeta of the notch's zeros
    notch_width : float
        Zeta of its poles
    position_Hz : float
        The natural frequency f_n at which the position PD places the rigid axis's poles [Hz]; 2 Hz
        for x and y, 1 Hz for z in the paper (Sec. V.C).
    position_damping : float
        The damping ratio zeta_n of those poles; the paper's 1.1 (two real poles) by default.
    derivative_filter_Hz : float
        Corner of the first-order low-pass on the PD's derivative term, K_d s / (1 + s/w_f)
        with w_f = 2 pi f [Hz].
    conditioning : Conditioning
        The top accelerometer's signal conditioning H_c(s) (default a 0.2 Hz AC coupling and a
        2nd-order 60 Hz Butterworth low-pass); analogue, so not part of the discrete controller.
    sample_rate_Hz : float
        The digital controller's sample rate [Hz] (the platform's 1 kHz by default): the rate of the
        Tustin discretisation and the Nyquist limit of the margins' frequency grid.
    integral_Hz : float
        Corner of an optional integral factor (1 + omega_i/s) on the regulator, omega_i = 2 pi f
        [Hz]: more gain on the acceleration error below it; 0 for none (the paper's).
    feedforward : float
        Share of the base-acceleration feedforward (0..1)
    viscous_compensation : float
        Share of the viscous torque c v_m / r fed forward (Sec. V.B)
    compensation_filter_Hz : float
        Low-pass on the encoder speed the compensation uses
    predicted_speed : bool
        Give the friction compensation, above ``compensation_filter_Hz``, the speed the isolation
        predicts (minus the lower base's speed, its accelerometer integrated and high-passed)
        instead of the encoder's: a complementary blend with no lag and no loop through the belt.
        False (the paper's): the filtered encoder speed alone.
    position_integral_Hz : float
        Integral action of the position loop (drift)
    name : str
        A label for the design (``'paper'``, ``'improved'``); it does not change the dynamics.
    """

    axis: AxisParameters
    mu_Nm_per_m_s2: float
    pole_Hz: float = 2.0
    zero_Hz: float = 20.0
    notch_Hz: float | None = None          # None: no notch
    notch_depth: float = 0.05              # zeta of the notch's zeros
    notch_width: float = 0.5               # zeta of its poles
    position_Hz: float = 2.0
    position_damping: float = 1.1
    derivative_filter_Hz: float = 100.0
    conditioning: Conditioning = field(default_factory=Conditioning)
    sample_rate_Hz: float = SAMPLE_RATE_HZ
    # improved designs: an integrator on the acceleration error below this (Hz), and base feedforward
    integral_Hz: float = 0.0
    feedforward: float = 0.0               # share of the base-acceleration feedforward (0..1)
    viscous_compensation: float = 1.0      # share of the viscous torque c v_m / r fed forward (Sec. V.B)
    compensation_filter_Hz: float = 10.0   # low-pass on the encoder speed the compensation uses
    # above compensation_filter_Hz take the speed the isolation predicts, minus the lower base's
    # (its accelerometer integrated): a complementary blend with no lag and no loop through the belt
    predicted_speed: bool = False
    position_integral_Hz: float = 0.0      # integral action of the position loop (drift)
    name: str = "paper"

    def with_(self, **changes) -> "VibrationDesign":
        return replace(self, **changes)


def regulator(d: VibrationDesign) -> ct.TransferFunction:
    """R(s) of eq. (12), times an optional integral term (1 + omega_i/s).

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    ct.TransferFunction
    """
    wz, wp = TAU * d.zero_Hz, TAU * d.pole_Hz
    R = d.mu_Nm_per_m_s2 * (1 + _s / wz) / (1 + _s / wp)
    if d.integral_Hz:
        R = R * (_s + TAU * d.integral_Hz) / _s
    return R


def notch(f_Hz: float, depth: float = 0.05, width: float = 0.5) -> ct.TransferFunction:
    """N(s) = (s^2 + 2 depth w s + w^2) / (s^2 + 2 width w s + w^2): depth/width at f.

    Parameters
    ----------
    f_Hz : array_like
        Frequencies [Hz].
    depth : float
        Damping ratio of the notch's zeros.
    width : float
        Damping ratio of the notch's poles.

    Returns
    -------
    ct.TransferFunction
    """
    w = TAU * f_Hz
    return (_s ** 2 + 2 * depth * w * _s + w ** 2) / (_s ** 2 + 2 * width * w * _s + w ** 2)




def position_gains(d: VibrationDesign) -> tuple[float, float]:
    """(K_p [N m/m], K_d [N m s/m]) placing the rigid axis's poles at f_n, zeta_n.

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    tuple[float, float]
    """
    p = d.axis
    m = p.J_total_kgm2 / p.r_m_per_rad          # torque per m/s^2 of travel
    w = TAU * d.position_Hz
    kp = m * w ** 2 - p.balance_stiffness_N_per_m * p.r_m_per_rad
    return kp, m * 2 * d.position_damping * w


def position_controller(d: VibrationDesign) -> ct.TransferFunction:
    """T_pos = -(K_p + K_d s/(1 + s/w_f)) x_m, on the motor encoder.

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    ct.TransferFunction
    """
    kp, kd = position_gains(d)
    wf = TAU * d.derivative_filter_Hz
    C = kp + kd * _s / (1 + _s / wf)
    if d.position_integral_Hz:
        C = C + kp * TAU * d.position_integral_Hz / _s
    return C


def acceleration_controller(d: VibrationDesign, with_conditioning: bool = True) -> ct.StateSpace:
    """C_a(s) = R N H_c from the true top acceleration to the torque (sign: T = -C_a a),
    as a series of small state-space blocks (a product of transfer functions of this
    order loses digits when converted to state space).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    with_conditioning : bool
        Include the accelerometer's conditioning H_c.

    Returns
    -------
    ct.StateSpace
    """
    blocks = [ct.ss(regulator(d))]
    if d.notch_Hz:
        blocks.append(ct.ss(notch(d.notch_Hz, d.notch_depth, d.notch_width)))
    if with_conditioning:
        blocks.append(ct.ss(conditioning(d.conditioning)))
    C = blocks[0]
    for b in blocks[1:]:
        C = ct.series(C, b)
    return C


def _named(sys, inputs, outputs, name):
    sys = ct.ss(sys)
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=inputs, outputs=outputs, name=name)


def closed_loop(d: VibrationDesign, rigid: bool = False, with_conditioning: bool = True,
                delay_s: float = 0.0, acceleration_loop: bool = True) -> ct.StateSpace:
    """The axis with both loops closed: inputs [a_b, x_ref, T_ext], outputs [a_top, x, x_m, T_m].

    ``delay_s`` adds a Pade(3) delay to the acceleration path (computation and
    sampling, about 1.5 samples at 1 kHz for a ZOH with one sample of latency).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    rigid : bool
        Take the belt as rigid.
    with_conditioning : bool
        Include the accelerometer's conditioning H_c.
    delay_s : float
        A latency added as a Pade(3) delay [s].
    acceleration_loop : bool
        Close the acceleration loop (else the position loop alone).

    Returns
    -------
    ct.StateSpace
    """
    P = rigid_plant(d.axis) if rigid else base_excited_plant(d.axis)
    P = _named(P, ["T_m", "a_b"], ["a_top", "x", "v", "x_m", "v_m"], "plant")
    Ca = acceleration_controller(d, with_conditioning) if acceleration_loop else ct.tf([0.0], [1.0])
    if delay_s:
        num, den = ct.pade(delay_s, 3)
        Ca = ct.series(ct.ss(Ca), ct.ss(ct.tf(num, den)))
    Ca = _named(-Ca, ["a_top"], ["u_a"], "Ca")
    Cp = _named(position_controller(d), ["e_x"], ["u_p"], "Cp")
    err = ct.summing_junction(["x_ref", "-x_m"], "e_x", name="err")
    ff_terms = ["u_a", "u_p", "T_ext"]
    sysl = [P, Ca, Cp, err]
    if d.viscous_compensation:
        # the linear part of the friction compensation: + c v_m / r on the encoder speed
        p = d.axis
        wv = TAU * d.compensation_filter_Hz
        k = d.viscous_compensation * p.c_Nms / p.r_m_per_rad
        Cv = _named(ct.tf([k * wv], [1.0, wv]), ["v_m"], ["u_v"], "Cv")
        sysl.append(Cv)
        ff_terms.append("u_v")
        if d.predicted_speed:
            # - k HP(v_b), v_b = a_b / s through the same corner: -k a_b / (s + wv)
            Cb = _named(ct.tf([-k], [1.0, wv]), ["a_b"], ["u_vb"], "Cvb")
            sysl.append(Cb)
            ff_terms.append("u_vb")
    if d.feedforward:
        # T_ff = -k (J_rot / r) a_b: cancels the rotor inertia the lower base drags
        p = d.axis
        jrot = p.J_total_kgm2 - p.moving_mass_kg * p.r_m_per_rad ** 2
        Cf = _named(ct.tf([-d.feedforward * jrot / p.r_m_per_rad], [1.0]), ["a_b"], ["u_f"], "Cf")
        sysl.append(Cf)
        ff_terms.append("u_f")
    sm = ct.summing_junction(ff_terms, "T_m", name="sum")
    sysl.append(sm)
    return ct.interconnect(sysl, inputs=["a_b", "x_ref", "T_ext"], outputs=["a_top", "x", "x_m", "T_m"],
                           check_unused=False)


def transmissibility(d: VibrationDesign, f_Hz, **kw) -> np.ndarray:
    """|a_top / a_b| of the closed loop at frequencies ``f_Hz``.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    f_Hz : array_like
        Frequencies [Hz].
    **kw : keyword arguments
        Passed to :func:`closed_loop`.

    Returns
    -------
    np.ndarray
    """
    cl = closed_loop(d, **kw)
    return np.abs(freqresp(cl[0, 0], f_Hz))


def freqresp(sys, f_Hz) -> np.ndarray:
    """Complex frequency response of a SISO system at ``f_Hz`` (by a linear solve).

    Parameters
    ----------
    sys : LTI
        A SISO python-control system.
    f_Hz : array_like
        Frequencies [Hz].

    Returns
    -------
    np.ndarray
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    I = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(1j * TAU * f * I - A, B) + D)[0, 0] for f in np.atleast_1d(f_Hz)])


def loop_gain(d: VibrationDesign, with_conditioning: bool = True, rigid: bool = False) -> ct.TransferFunction:
    """L(s) = C_a P_a, P_a the torque-to-acceleration transfer with the position loop closed.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    with_conditioning : bool
        Include the accelerometer's conditioning H_c.
    rigid : bool
        Take the belt as rigid.

    Returns
    -------
    ct.TransferFunction
    """
    cl = closed_loop(d, rigid=rigid, acceleration_loop=False)
    Pa = cl[0, 2]                    # T_ext -> a_top, position loop closed
    return ct.series(Pa, acceleration_controller(d, with_conditioning))


def sensitivity(d: VibrationDesign, f_Hz, with_conditioning: bool = True, rigid: bool = False) -> np.ndarray:
    """|S(j w)| = |1/(1 + L)| of the acceleration loop (paper Fig. 11).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    f_Hz : array_like
        Frequencies [Hz].
    with_conditioning : bool
        Include the accelerometer's conditioning H_c.
    rigid : bool
        Take the belt as rigid.

    Returns
    -------
    np.ndarray
    """
    L = loop_gain(d, with_conditioning, rigid)
    return np.abs(1.0 / (1.0 + freqresp(L, f_Hz)))


def isolation_ratio(d: VibrationDesign, f_Hz, **kw) -> np.ndarray:
    """Base over top acceleration amplitude, the figure of merit of the paper's tests.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    f_Hz : array_like
        Frequencies [Hz].
    **kw : keyword arguments
        Passed to :func:`closed_loop`.

    Returns
    -------
    np.ndarray
    """
    return 1.0 / transmissibility(d, f_Hz, **kw)


def stability_margins(d: VibrationDesign, delay_s: float = 0.0) -> dict[str, float]:
    """Closed-loop stability, the gain margin of the acceleration loop and the peak of |S|
    (its inverse is the smallest distance of L to -1, the modulus margin).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    delay_s : float
        A latency added as a Pade(3) delay [s].

    Returns
    -------
    dict[str, float]
    """
    L = loop_gain(d)
    if delay_s:
        num, den = ct.pade(delay_s, 3)
        L = ct.series(L, ct.ss(ct.tf(num, den)))
    f = np.logspace(-2, math.log10(0.5 * d.sample_rate_Hz), 4000)
    Lf = freqresp(L, f)
    s_peak = float(np.max(np.abs(1.0 / (1.0 + Lf))))
    # gain margin: the smallest 1/|L| where L crosses the negative real axis
    cross = np.nonzero((np.sign(Lf.imag[:-1]) != np.sign(Lf.imag[1:])) & (Lf.real[:-1] < 0))[0]
    gm = float(np.min(1.0 / np.abs(Lf[cross]))) if cross.size else math.inf
    stable = bool(np.all(closed_loop(d, delay_s=delay_s).poles().real < 0))
    return {"stable": stable,
            "gain_margin_dB": float(20 * math.log10(gm)) if np.isfinite(gm) and gm > 0 else math.inf,
            "sensitivity_peak_dB": 20 * math.log10(s_peak)}


#: The regulator gain [N m per m/s^2].  The paper does not give it; it is the value at which the
#: virtual platform, running the paper's whole controller (friction compensation included),
#: attenuates a 5 Hz, 4 m/s^2 base acceleration on x by 4 -- the paper's result for test 3 --
#: found by a root search on that simulation (scripts in Chapter 12; checked by the tests).
#: The linear design model alone would ask for less (:func:`mu_for_isolation`), because it
#: knows no friction.
PAPER_MU = 0.28


def mu_for_isolation(name: str = "x", isolation: float = 4.0, f_Hz: float = 5.0) -> float:
    """The regulator gain at which the *linear design model* of axis ``name`` isolates by
    ``isolation`` at ``f_Hz`` (pole 2 Hz, zero 20 Hz, notch, position loop as the paper's).

    Parameters
    ----------
    name : str
        The axis ('x', 'y' or 'z').
    isolation : float
        The isolation ratio asked for.
    f_Hz : array_like
        Frequencies [Hz].

    Returns
    -------
    float
    """
    d0 = paper_design(name)
    return float(brentq(lambda m: isolation_ratio(d0.with_(mu_Nm_per_m_s2=m), f_Hz)[0] - isolation,
                        1e-3, 5.0, xtol=1e-6))


def paper_design(name: str = "y", notch_on: bool = True, mu: float = PAPER_MU) -> VibrationDesign:
    """The paper's design for axis ``name``: pole 2 Hz, zero 20 Hz (Sec. V.A), notch at the belt
    frequency, position loop by pole placement at 2 Hz with damping 1.1 (1 Hz for z, Sec. V.C),
    friction compensation on the encoder speed filtered at 10 Hz, the gain ``mu``.

    Parameters
    ----------
    name : str
        The axis ('x', 'y' or 'z').
    notch_on : bool
        With the notch at the belt frequency.
    mu : float
        The regulator gain [N m per m/s^2].

    Returns
    -------
    VibrationDesign
    """
    p = axis(name)
    pos = 1.0 if name == "z" else 2.0
    return VibrationDesign(p, mu, notch_Hz=p.belt_frequency_Hz if notch_on else None, position_Hz=pos,
                           compensation_filter_Hz=10.0, name="paper")


def improved_design(name: str = "y") -> VibrationDesign:
    """A better design within the same actuator and sensors (Chapter 14):

    * the lower base's acceleration fed forward through the rotor inertia it drags,
      -(J_rot / r) a_b -- the lower-base accelerometer is the one the tests already use;
    * the friction compensated at the speed the isolation predicts (minus the lower
      base's, above 5 Hz) instead of a lagging encoder speed;
    * the position loop moved down to 0.5 Hz (damping 1.0): at 2 Hz with damping 1.1
      its derivative term ties the upper base to the lower one in the very band to
      be isolated;
    * a regulator with more gain in the band (mu 0.5, pole 1.7 Hz, zero 27 Hz), a wider
      notch (width 1.0) and a wider conditioning band (0.05-120 Hz).

    Found by a search that kept the loop stable with 1.5 ms of latency, a gain margin
    of at least 6 dB and the peak of the sensitivity near 12 dB.

    Parameters
    ----------
    name : str
        The axis ('x', 'y' or 'z').

    Returns
    -------
    VibrationDesign
    """
    p = axis(name)
    return VibrationDesign(p, 0.5, pole_Hz=1.7, zero_Hz=27.0, notch_Hz=p.belt_frequency_Hz, notch_width=1.0,
                           position_Hz=0.5, position_damping=1.0, feedforward=1.0, predicted_speed=True,
                           compensation_filter_Hz=5.0, conditioning=Conditioning(0.05, 120.0),
                           name="improved")


def discrete_controller(d: VibrationDesign) -> ct.StateSpace:
    """C_a without the conditioning (that is analogue, before the converter), by Tustin at
    the sample rate with the notch pre-warped: the filter the controller runs.

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    ct.StateSpace
    """
    dt = 1.0 / d.sample_rate_Hz
    C = acceleration_controller(d, with_conditioning=False)
    if d.notch_Hz:
        return ct.c2d(C, dt, method="tustin", prewarp_frequency=TAU * d.notch_Hz)
    return ct.c2d(C, dt, method="tustin")


# --- the digital loop ------------------------------------------------------------------------

def _static(gain: float) -> tuple:
    return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[gain]])


def _discrete_tf(num, den, dt) -> tuple:
    return state_space(ct.tf(num, den, dt))


def controller_blocks(d: VibrationDesign, dt: float) -> list[ControllerBlock]:
    """The design's digital controller at step ``dt``, block by block.

    * the regulator and notch, ``acceleration_controller(d, with_conditioning=False)`` by
      Tustin with the notch pre-warped (as :func:`discrete_controller`), on the reading;
    * the position PD of :func:`position_gains` on the encoder, its derivative a backward
      difference through the design's first-order filter (pole matched), its integral (if
      any) a running sum;
    * the compensation's speed: a backward difference of the encoder through the
      compensation filter, times c (the viscous compensation; minus the base's speed,
      high-passed, where the design predicts it);
    * the base feedforward on the base reading.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    dt : float
        The controller's step [s].

    Returns
    -------
    list of ControllerBlock
    """
    p = d.axis
    r = p.r_m_per_rad
    reg = ct.ss(acceleration_controller(d, with_conditioning=False))
    if d.notch_Hz:
        reg = ct.c2d(reg, dt, method="tustin", prewarp_frequency=TAU * d.notch_Hz)
    else:
        reg = ct.c2d(reg, dt, method="tustin")
    blocks = [ControllerBlock(state_space(reg), "top", -1.0, "loop")]
    kp, kd = position_gains(d)
    a_d = math.exp(-TAU * d.derivative_filter_Hz * dt)
    blocks.append(ControllerBlock(_static(kp), "encoder", -1.0))
    blocks.append(ControllerBlock(_discrete_tf([kd * (1 - a_d) / dt, -kd * (1 - a_d) / dt], [1.0, -a_d], dt),
                                  "encoder", -1.0))
    if d.position_integral_Hz:
        ki = kp * TAU * d.position_integral_Hz * dt
        blocks.append(ControllerBlock(_discrete_tf([ki, 0.0], [1.0, -1.0], dt), "encoder", -1.0))
    a_v = math.exp(-TAU * d.compensation_filter_Hz * dt)
    k = p.c_Nms / r
    blocks.append(ControllerBlock(_discrete_tf([k * (1 - a_v) / dt, -k * (1 - a_v) / dt], [1.0, -a_v], dt),
                                  "encoder", 1.0, "speed"))
    if d.predicted_speed:
        wv = TAU * d.compensation_filter_Hz
        blocks.append(ControllerBlock(_discrete_tf([k * (1 - a_v) / wv, 0.0], [1.0, -a_v], dt), "base", -1.0,
                                      "speed"))
    if d.feedforward:
        jrot = p.J_total_kgm2 - p.moving_mass_kg * r ** 2
        blocks.append(ControllerBlock(_static(d.feedforward * jrot / r), "base", -1.0))
    return blocks


@functools.lru_cache(maxsize=32)
def digital_loop(d: VibrationDesign, dt: float, band_rad_per_s: float = 0.5) -> DigitalLoop:
    """The design's digital loop of one axis at step ``dt`` (:class:`~rigtools.physics.loop.DigitalLoop`).

    The axis is :func:`~rigtools.physics.axis.base_excited_plant` (its reading a_top, the
    encoder x_m, the travel speed v) with a torque on the screw as its third input, the
    reading conditioned by the design's H_c; the controller is :func:`controller_blocks`,
    the latency one sample at the design's rate.  At low frequency it is
    :func:`closed_loop` (the tests check it).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    dt : float
        The controller's step [s].
    band_rad_per_s : float
        Over which the compensation's Coulomb torque ramps in (friction hook).

    Returns
    -------
    DigitalLoop
    """
    p = d.axis
    A, B, C, D = state_space(base_excited_plant(p))
    # a torque on the screw: the base's column is -M r times it, and the base's feedthrough
    # to a_top is 1 plus -M r times the torque's
    mr = -p.moving_mass_kg * p.r_m_per_rad
    B3 = np.column_stack([B, B[:, 1] / mr])
    D3 = np.column_stack([D, np.zeros(D.shape[0])])
    D3[0, 2] = (D[0, 1] - 1.0) / mr
    rows = [0, 3, 2]                       # a_top, x_m, v
    plant = (A, B3, C[rows], D3[rows])
    return DigitalLoop(plant, state_space(conditioning(d.conditioning)), controller_blocks(d, float(dt)), dt,
                       1.0 / d.sample_rate_Hz, p.r_m_per_rad, p.c_Nms, d.viscous_compensation, band_rad_per_s)


# --- the position loop and the friction compensation (paper Secs. V.B, V.C; Chapter 13) ---------------

def _check_design(d, caller: str) -> VibrationDesign:
    if not isinstance(d, VibrationDesign):
        raise TypeError(f"{caller}: expected a VibrationDesign, got {type(d).__name__}")
    return d


def _frequencies(f_Hz, caller: str) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f_Hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"{caller}: the frequencies must be a non-empty 1-D array of positive numbers")
    return f


def placed_poles(d: VibrationDesign) -> np.ndarray:
    """The poles pole placement asks for: the roots of s^2 + 2 zeta w_n s + w_n^2,
    -w_n (zeta -+ sqrt(zeta^2 - 1)) [rad/s], sorted by magnitude (paper Sec. V.C).

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "placed_poles")
    w, z = TAU * d.position_Hz, d.position_damping
    return np.sort_complex(np.roots([1.0, 2 * z * w, w * w]).astype(complex))


def rigid_loop_polynomial(d: VibrationDesign) -> np.ndarray:
    """Characteristic polynomial (coefficients, highest power first) of the rigid axis under
    the position PD and the viscous compensation, with the filters the design has.

    On the screw, J_tot s^2 Theta + c s Theta = T with

        T = (K_p + K_d w_f s/(s + w_f)) (X_ref - r Theta) + kappa c w_v/(s + w_v) s Theta

    (derivative filtered at w_f, the compensation's encoder speed at w_v, share kappa);
    times (s + w_v)(s + w_f):

        J s^2 (s+w_v)(s+w_f) + c s [(s+w_v) - kappa w_v] (s+w_f)
          + r K_p (s+w_v)(s+w_f) + r K_d w_f s (s+w_v)   (+ k_pn r^2 (s+w_v)(s+w_f) on z).

    With kappa = 1 the viscous term is c s^2 (s + w_f): a residual that acts as an extra
    inertia c / w_v below w_v.  Without the compensation (``viscous_compensation = 0``) the
    design has no w_v and the polynomial is cubic.

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "rigid_loop_polynomial")
    p = d.axis
    r, J, c = p.r_m_per_rad, p.J_total_kgm2, p.c_Nms
    kp, kd = position_gains(d)
    kpn = p.balance_stiffness_N_per_m * r * r
    wf = TAU * d.derivative_filter_Hz
    P = np.polynomial.polynomial
    s = np.array([0.0, 1.0])
    sf = np.array([wf, 1.0])
    if d.viscous_compensation:
        wv = TAU * d.compensation_filter_Hz
        sv = np.array([wv, 1.0])
        k = d.viscous_compensation
        terms = [
            J * P.polymul(P.polymul([0, 0, 1.0], sv), sf),
            c * P.polymul(P.polymul(s, [wv - k * wv, 1.0]), sf),
            (r * kp + kpn) * P.polymul(sv, sf),
            r * kd * wf * P.polymul(s, sv),
        ]
    else:
        terms = [J * P.polymul([0, 0, 1.0], sf), c * P.polymul(s, sf), (r * kp + kpn) * sf, r * kd * wf * s]
    out = np.zeros(max(len(t) for t in terms))
    for t in terms:
        out[:len(t)] += t
    return out[::-1] / out[-1]


def position_loop_transmissibility(p: AxisParameters, f_Hz, position_Hz: float = 2.0,
                                   damping: float = 1.1) -> np.ndarray:
    """|a_top / a_b| of the rigid axis under the position PD alone (viscous friction compensated):

        T_p(s) = (rho s^2 + 2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2),
        rho = J_rot / J_tot = (J_screw + J_motor) / J_tot,

    from J_tot s^2 Theta = -(K_d s + K_p) r Theta - M r A_b and a_top = a_b + r s^2 Theta.
    ``position_Hz = 0`` gives the drive-off plateau rho.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    f_Hz : array_like
        Frequencies [Hz].
    position_Hz : float
        The position loop's natural frequency [Hz].
    damping : float
        Its damping ratio.

    Returns
    -------
    np.ndarray
    """
    f = _frequencies(f_Hz, "position_loop_transmissibility")
    if not (position_Hz >= 0 and damping >= 0):
        raise ValueError("position_loop_transmissibility: position_Hz and damping must be non-negative")
    rho = (p.J_screw_kgm2 + p.J_motor_star_kgm2) / p.J_total_kgm2
    s = 1j * TAU * f
    w = TAU * position_Hz
    return np.abs((rho * s * s + 2 * damping * w * s + w * w) / (s * s + 2 * damping * w * s + w * w))


def virtual_mass_poles(d: VibrationDesign) -> np.ndarray:
    """The position loop's poles with the acceleration loop closed, at low frequency, where
    R(s) ~ mu: the torque per travel acceleration grows from m = J_tot/r to m + mu, so

        (m + mu) s^2 + K_d s + K_p (+ k_pn r) = 0,
        w' = w_n sqrt(m / (m + mu)),  zeta' = zeta sqrt(m / (m + mu)).

    Parameters
    ----------
    d : VibrationDesign
        The design.

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "virtual_mass_poles")
    p = d.axis
    m = p.J_total_kgm2 / p.r_m_per_rad
    kp, kd = position_gains(d)
    k = kp + p.balance_stiffness_N_per_m * p.r_m_per_rad
    return np.sort_complex(np.roots([m + d.mu_Nm_per_m_s2, kd, k]).astype(complex))


def belt_mode(system: ct.StateSpace, p: AxisParameters) -> complex:
    """The closed-loop pole of ``system`` nearest the axis's belt mode (upper half plane).

    Parameters
    ----------
    system : StateSpace
        A closed loop.
    p : AxisParameters
        The axis.

    Returns
    -------
    complex
    """
    poles = np.asarray(system.poles(), dtype=complex)
    upper = poles[poles.imag > 0]
    if upper.size == 0:
        raise ValueError("belt_mode: the system has no complex poles")
    w_b = TAU * p.belt_frequency_Hz
    return complex(upper[np.argmin(np.abs(np.abs(upper) - w_b))])


def belt_mode_damping(d: VibrationDesign, f_v_Hz=None) -> dict[str, float]:
    """First-order (modal) damping of the belt mode under the position PD and the viscous
    compensation, the acceleration loop open.

    The undamped belt mode has the shape phi = [-J_m*/J*, 1] (screw, motor) and the modal
    inertia m_b = J_m* (1 + J_m*/J*).  Each damper in phase with a speed adds phi^T C phi:
    the belt's own c_b (1 + J_m*/J*)^2, the screw's viscous friction c (J_m*/J*)^2, the
    position loop's derivative on the motor encoder, K_d r Re H_f(j w_b), and the compensation
    on the motor speed, -kappa c Re H_v(j w_b), with H(s) = w/(s + w) the first-order filters:
    Re H(j w_b) = 1/(1 + (w_b/w)^2).  The damping ratio is the sum over 2 w_b m_b.

    Returns the terms [N m s/rad] and ``zeta``; ``f_v_Hz`` overrides the design's
    compensation filter (``math.inf``: the unfiltered speed).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    f_v_Hz : float, optional
        The compensation filter's corner [Hz] (default the design's).

    Returns
    -------
    dict[str, float]
    """
    d = _check_design(d, "belt_mode_damping")
    p = d.axis
    fv = d.compensation_filter_Hz if f_v_Hz is None else float(f_v_Hz)
    if not fv > 0:
        raise ValueError("belt_mode_damping: the filter frequency must be positive")
    fb = p.belt_frequency_Hz
    wb = TAU * fb
    ratio = p.J_motor_star_kgm2 / p.J_star_kgm2
    _, kd = position_gains(d)

    def re_h(f):
        return 1.0 if math.isinf(f) else 1.0 / (1.0 + (fb / f) ** 2)

    terms = {"belt": p.c_belt_Nms_per_rad * (1 + ratio) ** 2,
             "screw": p.c_Nms * ratio ** 2,
             "derivative": kd * p.r_m_per_rad * re_h(d.derivative_filter_Hz),
             "compensation": -d.viscous_compensation * p.c_Nms * re_h(fv)}
    m_b = p.J_motor_star_kgm2 * (1 + ratio)
    terms["zeta"] = sum(terms.values()) / (2 * wb * m_b)
    return terms


def speed_filter(f_Hz, f_v_Hz: float = 10.0) -> np.ndarray:
    """H_v(j w) = w_v / (j w + w_v): the first-order low-pass on the encoder speed.

    Parameters
    ----------
    f_Hz : array_like
        Frequencies [Hz].
    f_v_Hz : float, optional
        The compensation filter's corner [Hz] (default the design's).

    Returns
    -------
    np.ndarray
    """
    f = _frequencies(f_Hz, "speed_filter")
    if not f_v_Hz > 0:
        raise ValueError("speed_filter: f_v_Hz must be positive")
    return 1.0 / (1.0 + 1j * f / f_v_Hz)


def setpoint_response(d: VibrationDesign, f_Hz, feedforward: str = "full", rigid: bool = False) -> np.ndarray:
    """Complex x / x_ref of the closed loop (both loops) at ``f_Hz``.

    ``feedforward``:

    * ``"none"``: the set-point through the position loop only, G_xr;
    * ``"inertia"``: plus its acceleration through the axis's inertia as a torque,
      m s^2 X_ref (and the balance spring's k_pn r X_ref on z): G_xr + G_xT (m s^2 + k_pn r);
    * ``"full"``: as the virtual platform's controller does, also subtracted from the
      acceleration loop's input as the accelerometer would see it, which adds C_a(s) s^2 X_ref
      to the torque: G_xr + G_xT ((m + C_a) s^2 + k_pn r).

    G are the closed loop's responses (:func:`rigtools.design.vibration.closed_loop`).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    f_Hz : array_like
        Frequencies [Hz].
    feedforward : str
        ``'none'``, ``'inertia'`` or ``'full'``.
    rigid : bool
        Take the belt as rigid.

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "setpoint_response")
    f = _frequencies(f_Hz, "setpoint_response")
    if feedforward not in ("none", "inertia", "full"):
        raise ValueError(f"setpoint_response: feedforward must be 'none', 'inertia' or 'full', got {feedforward!r}")
    cl = closed_loop(d, rigid=rigid)
    s = 1j * TAU * f
    g_r = np.ravel(cl[1, 1](s))
    if feedforward == "none":
        return g_r
    p = d.axis
    g_t = np.ravel(cl[1, 2](s))
    m = p.J_total_kgm2 / p.r_m_per_rad
    ca = np.ravel(acceleration_controller(d)(s)) if (feedforward == "full" and d.mu_Nm_per_m_s2) else 0.0
    return g_r + g_t * ((m + ca) * s * s + p.balance_stiffness_N_per_m * p.r_m_per_rad)


def quasi_static_error(d: VibrationDesign, x_ref: Callable, t, share: float = 0.0,
                       friction: Friction | None = None) -> np.ndarray:
    """The tracking error [m] of a slow move in sliding, where the position loop's stiffness alone
    holds the uncompensated friction: e = x - x_ref = -(1 - share) T_f(omega_ref) / (K_p + k_pn r),
    omega_ref = x_ref' / r the set-point's screw speed.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    x_ref : callable
        The set-point x_ref(t) [m].
    t : array_like
        Times [s].
    share : float
        The compensation's share of the friction law.
    friction : Friction
        The friction law (default the axis's).

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "quasi_static_error")
    p = d.axis
    tt = np.asarray(t, dtype=float)
    dl = 1e-4
    w = (np.asarray(x_ref(tt + dl)) - np.asarray(x_ref(tt - dl))) / (2 * dl) / p.r_m_per_rad
    kp, _ = position_gains(d)
    k = kp + p.balance_stiffness_N_per_m * p.r_m_per_rad
    fr = p.friction if friction is None else friction
    return -(1.0 - share) * friction_torque(w, fr) / k


def friction_disturbance_error(d: VibrationDesign, x_ref: Callable, t, share: float = 0.0,
                               friction: Friction | None = None) -> np.ndarray:
    """The tracking error [m] the linear design model predicts when the uncompensated friction
    (1 - share) T_f, evaluated at the set-point's speed, acts as a known disturbance torque:
    the response of ``closed_loop(d)`` from T_ext to x_m to -(1 - share) T_f(x_ref'/r),
    simulated by python-control on the grid ``t`` (uniform, starting at rest).  With the
    set-point fed forward exactly, that is the whole error of a linear axis; what it misses is
    the friction at the axis's own speed -- sticking at the reversals.

    Parameters
    ----------
    d : VibrationDesign
        The design.
    x_ref : callable
        The set-point x_ref(t) [m].
    t : array_like
        Times [s].
    share : float
        The compensation's share of the friction law.
    friction : Friction
        The friction law (default the axis's).

    Returns
    -------
    np.ndarray
    """
    d = _check_design(d, "friction_disturbance_error")
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size < 3 or not np.all(np.diff(tt) > 0):
        raise ValueError("friction_disturbance_error: t must be an increasing 1-D grid of at least 3 times")
    p = d.axis
    dl = 1e-4
    w = (np.asarray(x_ref(tt + dl)) - np.asarray(x_ref(tt - dl))) / (2 * dl) / p.r_m_per_rad
    fr = p.friction if friction is None else friction
    u = -(1.0 - share) * friction_torque(w, fr)
    cl = closed_loop(d)
    G = cl[cl.output_labels.index("x_m"), cl.input_labels.index("T_ext")]
    return np.asarray(ct.forced_response(G, T=tt, U=u).outputs).ravel()


def describing_gain(friction: Friction, V_rad_per_s, n: int = 2048) -> np.ndarray:
    """Describing function N(V) [N m s/rad] of the friction law at a sinusoidal screw speed of
    amplitude V: the first Fourier coefficient of T_f(V sin phi) over V,
    N(V) = (1/(pi V)) int_0^{2 pi} T_f(V sin phi) sin phi dphi.  For Coulomb + viscous,
    4 T_c/(pi V) + c (the mean of the directions' levels).

    Parameters
    ----------
    friction : Friction
        The friction law (default the axis's).
    V_rad_per_s : array_like
        Speed amplitudes [rad/s].
    n : int
        Points over a period.

    Returns
    -------
    np.ndarray
    """
    V = np.atleast_1d(np.asarray(V_rad_per_s, dtype=float))
    if not (np.all(np.isfinite(V)) and np.all(V > 0)):
        raise ValueError("describing_gain: the speed amplitudes must be positive")
    phi = (np.arange(n) + 0.5) * TAU / n
    s = np.sin(phi)
    T = friction_torque(np.outer(V, s), friction)
    return (T * s).mean(axis=1) * 2.0 / V


@dataclass(frozen=True)
class LimitCycle:
    """The describing-function prediction of an over-compensated axis's limit cycle.

    Attributes
    ----------
    share : float
        The friction compensation's share of the friction law (> 1: over-compensated).
    f_Hz : float
        Frequency of the limit cycle, w / 2 pi with w^2 = K_p / (m + mu) (the balance spring's
        stiffness included in K_p) [Hz].
    speed_rad_per_s : float
        Amplitude V of the screw speed on the cycle, the larger (stable) solution of
        K_d r = (share - 1) N(V) [rad/s].
    amplitude_m : float
        Amplitude X = V r / w of the upper base's travel on the cycle [m].
    """

    share: float
    f_Hz: float
    speed_rad_per_s: float
    amplitude_m: float


def limit_cycle_prediction(d: VibrationDesign, share: float, friction: Friction | None = None) -> LimitCycle:
    """The hunting of an axis whose friction compensation is ``share`` > 1 times the friction.

    At the position loop's slow poles the net friction (1 - share) T_f is a negative friction.
    With the acceleration loop's virtual mass (R ~ mu) the travel obeys
    (m + mu) x'' + K_d x' + K_p x = (share - 1) T_f(x'/r), and a sinusoid x = X sin(w t) of
    screw speed V = w X / r balances it when (harmonic balance)

        w^2 = K_p / (m + mu),     K_d r = (share - 1) N(V),

    N the describing function of T_f.  Returns frequency, speed amplitude and travel
    amplitude of the one stable solution (the larger V: there N falls with V).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    share : float
        The compensation's share of the friction law.
    friction : Friction
        The friction law (default the axis's).

    Returns
    -------
    LimitCycle
    """
    d = _check_design(d, "limit_cycle_prediction")
    if not share > 1:
        raise ValueError(f"limit_cycle_prediction: a limit cycle needs share > 1, got {share!r}")
    p = d.axis
    fr = p.friction if friction is None else friction
    r = p.r_m_per_rad
    m = p.J_total_kgm2 / r
    kp, kd = position_gains(d)
    w = math.sqrt((kp + p.balance_stiffness_N_per_m * r) / (m + d.mu_Nm_per_m_s2))
    target = kd * r / (share - 1.0)
    V = np.geomspace(1e-2, 1e3, 4000)
    N = describing_gain(fr, V)
    above = np.nonzero(N > target)[0]
    if above.size == 0:
        raise ValueError("limit_cycle_prediction: no limit cycle, the position loop damps the friction")
    i = above[-1]
    if i + 1 >= V.size:
        raise ValueError("limit_cycle_prediction: no limit cycle below 1000 rad/s")
    # interpolate the crossing on log V
    lv = np.interp(target, [N[i + 1], N[i]], [math.log(V[i + 1]), math.log(V[i])])
    Vc = math.exp(lv)
    return LimitCycle(float(share), w / TAU, Vc, Vc * r / w)
