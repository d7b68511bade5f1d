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

import math
from dataclasses import dataclass, field, replace

import control as ct
import numpy as np
from scipy.optimize import brentq

from rigtools.physics.axis import base_excited_plant, rigid_plant
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.physics.axis import AxisParameters
from rigtools.rigs.platform import SAMPLE_RATE_HZ, axis

__all__ = [ "VibrationDesign", "regulator", "notch", "position_gains",
           "position_controller", "acceleration_controller", "closed_loop", "transmissibility",
           "sensitivity", "loop_gain", "isolation_ratio", "paper_design", "PAPER_MU", "mu_for_isolation", "improved_design",
           "discrete_controller", "stability_margins"]

_s = ct.tf("s")
TAU = 2 * math.pi




@dataclass(frozen=True)
class VibrationDesign:
    """Everything that defines the controller of one axis."""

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
    """R(s) of eq. (12), times an optional integral term (1 + omega_i/s)."""
    wz, wp = TAU * d.zero_Hz, TAU * d.pole_Hz
    R = d.mu_Nm_per_m_s2 * (1 + _s / wz) / (1 + _s / wp)
    if d.integral_Hz:
        R = R * (_s + TAU * d.integral_Hz) / _s
    return R


def notch(f_Hz: float, depth: float = 0.05, width: float = 0.5) -> ct.TransferFunction:
    """N(s) = (s^2 + 2 depth w s + w^2) / (s^2 + 2 width w s + w^2): depth/width at f."""
    w = TAU * f_Hz
    return (_s ** 2 + 2 * depth * w * _s + w ** 2) / (_s ** 2 + 2 * width * w * _s + w ** 2)




def position_gains(d: VibrationDesign) -> tuple[float, float]:
    """(K_p [N m/m], K_d [N m s/m]) placing the rigid axis's poles at f_n, zeta_n."""
    p = d.axis
    m = p.J_total_kgm2 / p.r_m_per_rad          # torque per m/s^2 of travel
    w = TAU * d.position_Hz
    kp = m * w ** 2 - p.balance_stiffness_N_per_m * p.r_m_per_rad
    return kp, m * 2 * d.position_damping * w


def position_controller(d: VibrationDesign) -> ct.TransferFunction:
    """T_pos = -(K_p + K_d s/(1 + s/w_f)) x_m, on the motor encoder."""
    kp, kd = position_gains(d)
    wf = TAU * d.derivative_filter_Hz
    C = kp + kd * _s / (1 + _s / wf)
    if d.position_integral_Hz:
        C = C + kp * TAU * d.position_integral_Hz / _s
    return C


def acceleration_controller(d: VibrationDesign, with_conditioning: bool = True) -> ct.StateSpace:
    """C_a(s) = R N H_c from the true top acceleration to the torque (sign: T = -C_a a),
    as a series of small state-space blocks (a product of transfer functions of this
    order loses digits when converted to state space)."""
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
    sampling, about 1.5 samples at 1 kHz for a ZOH with one sample of latency)."""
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
    """|a_top / a_b| of the closed loop at frequencies ``f_Hz``."""
    cl = closed_loop(d, **kw)
    return np.abs(_freqresp(cl[0, 0], f_Hz))


def _freqresp(sys, f_Hz) -> np.ndarray:
    """Complex frequency response of a SISO system at ``f_Hz`` (by a linear solve)."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    I = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(1j * TAU * f * I - A, B) + D)[0, 0] for f in np.atleast_1d(f_Hz)])


def loop_gain(d: VibrationDesign, with_conditioning: bool = True, rigid: bool = False) -> ct.TransferFunction:
    """L(s) = C_a P_a, P_a the torque-to-acceleration transfer with the position loop closed."""
    cl = closed_loop(d, rigid=rigid, acceleration_loop=False)
    Pa = cl[0, 2]                    # T_ext -> a_top, position loop closed
    return ct.series(Pa, acceleration_controller(d, with_conditioning))


def sensitivity(d: VibrationDesign, f_Hz, with_conditioning: bool = True, rigid: bool = False) -> np.ndarray:
    """|S(j w)| = |1/(1 + L)| of the acceleration loop (paper Fig. 11)."""
    L = loop_gain(d, with_conditioning, rigid)
    return np.abs(1.0 / (1.0 + _freqresp(L, f_Hz)))


def isolation_ratio(d: VibrationDesign, f_Hz, **kw) -> np.ndarray:
    """Base over top acceleration amplitude, the figure of merit of the paper's tests."""
    return 1.0 / transmissibility(d, f_Hz, **kw)


def stability_margins(d: VibrationDesign, delay_s: float = 0.0) -> dict[str, float]:
    """Closed-loop stability, the gain margin of the acceleration loop and the peak of |S|
    (its inverse is the smallest distance of L to -1, the modulus margin)."""
    L = loop_gain(d)
    if delay_s:
        num, den = ct.pade(delay_s, 3)
        L = ct.series(L, ct.ss(ct.tf(num, den)))
    f = np.logspace(-2, math.log10(0.5 * d.sample_rate_Hz), 4000)
    Lf = _freqresp(L, f)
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
    ``isolation`` at ``f_Hz`` (pole 2 Hz, zero 20 Hz, notch, position loop as the paper's)."""
    d0 = paper_design(name)
    return float(brentq(lambda m: isolation_ratio(d0.with_(mu_Nm_per_m_s2=m), f_Hz)[0] - isolation,
                        1e-3, 5.0, xtol=1e-6))


def paper_design(name: str = "y", notch_on: bool = True, mu: float = PAPER_MU) -> VibrationDesign:
    """The paper's design for axis ``name``: pole 2 Hz, zero 20 Hz (Sec. V.A), notch at the belt
    frequency, position loop by pole placement at 2 Hz with damping 1.1 (1 Hz for z, Sec. V.C),
    friction compensation on the encoder speed filtered at 10 Hz, the gain ``mu``."""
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
    of at least 6 dB and the peak of the sensitivity near 12 dB."""
    p = axis(name)
    return VibrationDesign(p, 0.5, pole_Hz=1.7, zero_Hz=27.0, notch_Hz=p.belt_frequency_Hz, notch_width=1.0,
                           position_Hz=0.5, position_damping=1.0, feedforward=1.0, predicted_speed=True,
                           compensation_filter_Hz=5.0, conditioning=Conditioning(0.05, 120.0),
                           name="improved")


def discrete_controller(d: VibrationDesign) -> ct.StateSpace:
    """C_a without the conditioning (that is analogue, before the converter), by Tustin at
    the sample rate with the notch pre-warped: the filter the controller runs."""
    dt = 1.0 / d.sample_rate_Hz
    C = acceleration_controller(d, with_conditioning=False)
    if d.notch_Hz:
        return ct.c2d(C, dt, method="tustin", prewarp_frequency=TAU * d.notch_Hz)
    return ct.c2d(C, dt, method="tustin")
