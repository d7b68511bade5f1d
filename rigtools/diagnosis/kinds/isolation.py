"""Experiment kind ``isolation``: the platform's upper-base acceleration under the vibration loop.

The record holds the two accelerometers of one axis, sampled at the
controller's rate through their signal conditioning: ``base [m/s^2]`` on the
lower base and ``top [m/s^2]`` on the upper base, whose reading the vibration
loop feeds back (paper eq. 11-12).  It must say which axis and which controller
it was taken with, in two metadata keys:

* ``# axis: x`` (``x``, ``y`` or ``z``: :func:`rigtools.rigs.platform.axis`);
* ``# design: paper`` (``paper`` or ``improved``:
  :func:`rigtools.design.vibration.paper_design`, ``improved_design``).

There is no default: a record without them is refused, naming the key.

Nominal model: the closed-loop design model of the axis, run as its digital
controller runs it (:class:`IsolationLoop`).  The axis is
:func:`~rigtools.physics.axis.base_excited_plant` (paper eq. 8-10 with
the base as an inertial torque), the top accelerometer's reading its
conditioning H_c of a_top; both are continuous and sampled exactly, the torque
held over each sample, the base acceleration interpolated linearly (first-order
hold).  The controller is the design's (:mod:`rigtools.design.vibration`) at
the record's rate: the regulator (12) with its notch by Tustin, pre-warped at
the notch as :func:`~rigtools.design.vibration.discrete_controller` makes
it; the position loop of ``position_gains`` on the encoder, its derivative a
backward difference through the design's first-order filter; the viscous
compensation on the encoder speed; the base feedforward on the base reading.
The total command computed at sample k acts from sample k + 1 (the design's one
sample of latency).  At low frequency this is ``closed_loop(d)`` (checked by
the tests); above 10 Hz the latency matters: the paper's loop has a lightly
damped closed-loop mode near 33 Hz.

The base acceleration the axis feels is the base reading with its conditioning
undone (:func:`base_acceleration`: the anti-alias filter's polynomial by
central differences, the AC coupling by a leaky integration): the encoder's
position loop responds to the true base motion, not to its conditioned
reading, so the conditioning cannot simply be moved across the loop.

The nominal model has two free parameters that every real record needs:

* ``loop_gain_ratio``: the acceleration loop's gain over the design's (the
  drive's torque constant, the feedback accelerometer's sensitivity and the
  regulator gain are never exactly as designed);
* ``top_gain``: the top channel's sensitivity over the base channel's (two
  accelerometers are never calibrated alike).

A constant offset of the top channel (``top_offset_m_per_s2``, a converter
offset) is estimated with ``top_gain`` by linear least squares inside every
evaluation.  The first ``SETTLE_S`` of the record are left out of the fit: the
model starts at rest and a record may not.  The parameters reported are those
identified on the first two thirds (the part every model is fitted on).

Causes, each an extension of this loop in the physics of the axis:

* ``resonance`` (``f_Hz``, ``zeta``): a mode between the axis and the top
  accelerometer (a flexible upper base or sensor mount): the sensor reads
  E a_top with E(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2), the
  absolute transmissibility of a base-excited mode; both the loop and the
  record see it.  Sought from 5 Hz to ``RESONANCE_REACH`` times the top of the
  excited band (beyond, it changes the band by less than 1/REACH^2), damping
  ratio 0.005-0.15 (a mode, not a low-pass).
* ``time-delay`` (``delay_s``): latency beyond the design's one sample
  (computation, a converter), in the loop only: the record is sampled before
  it.  Fractions of a sample are held exactly (the interval's two parts).
* ``command-saturation`` (no contract parameter; the fitted limit is reported
  as ``limit_Nm`` in the extended model's parameters and in the evidence): the
  total torque command (acceleration loop, position loop, compensation) is
  clipped at +-limit, simulated sample by sample at the record's rate.  A
  limit that high or higher than the model's peak command is no effect.
* ``sensor-filter`` (``fc_Hz``): an extra low-pass in the top channel's
  conditioning, of the anti-alias filter's kind (2nd-order Butterworth): it
  delays the fed-back reading (the loop) and filters the recorded one.
* ``friction`` (``Tc_Nm``; the extended model's parameters add the
  compensation: ``compensation_share``, ``compensation_Nm``,
  ``viscous_compensation_share``): the friction at the screw that the
  compensation leaves, acting on the simulated screw speed in the
  sample-by-sample loop (:meth:`IsolationLoop.simulate`).

The friction the compensation leaves.  The axis's friction at the screw is the
direction-dependent Stribeck law T_f(w) = sign(w) [Tc + (Ts - Tc) exp(-(w/vs)^2)]
+ c w (Chapter 10, paper Fig. 6); the book's compensation
(``campaign.compensation_for``, paper Sec. V.B) adds rho T_f(w_f) to the command,
w_f the encoder speed through the compensation's first-order filter
(``compensation_filter_Hz``), and nothing inside its dead band (|w_f| < 0.5 rad/s,
where it reads the set-point's speed, zero in these tests).  The residual
T_f(w) - rho T_f(w_f) is therefore

* while the screw slides one way and the filtered speed agrees: (1 - rho) T_f,
  nothing at rho = 1 (the two directions' offset (Tc+ - Tc-)/2 cancels with its
  compensation, or is a constant torque the position loop holds);
* from a reversal of the screw to the reversal of w_f, a lag of
  atan(f/f_v) / (2 pi f) (15 ms at 5 Hz behind a 10 Hz filter): the friction has
  flipped and the compensation has not, (1 + rho) Tc against the new motion --
  a pulse twice a cycle, much longer than the few milliseconds the screw spends
  below the Stribeck speed or inside the dead band;
* at standstill, the static friction, up to Ts, holding the screw (the upper base
  then rides with the lower one).

The cause is that in the loop.  A Coulomb torque ``Tc_Nm`` acts on the screw,
held over each sample, and holds the screw where the torque that would stop it
is within ``Tc_Nm`` (:meth:`IsolationLoop._friction`).  Against it, the
controller ran one of two compensations (:data:`FRICTION_MODES`, the one that fits
the first two thirds better is kept): ``curve``, a share ``compensation_share``
of the friction law, its Coulomb torque ``compensation_Nm`` = share Tc sign(w_f)
(ramped over the dead band's 0.5 rad/s) and its viscous slope share c w_f, on the
loop's own filtered encoder speed (the book's compensation); or ``viscous``, the
design's viscous part c w_f alone.  One Coulomb level stands for Coulomb and
static friction: the screw crosses the Stribeck region in a few milliseconds, so
the static level and the Stribeck speed trade against Tc in these records, and a
breakaway above the sliding level makes the simulated record jump whenever a
parameter moves a breakaway by a sample, which least squares cannot follow; a
smooth sign law (tanh) would need a slope at zero speed too stiff for a 1 kHz
step.  The fitted ``Tc_Nm`` is the level that kicks the loop as the real friction
does: between the Coulomb and static levels (near their mean on the virtual
platform's records).  Where the base hardly turns the screw the friction is not
tried.

Judgement (:class:`~rigtools.diagnosis.engine.TimeSeriesKind`): every model is
fitted on the first two thirds by simulation from the base reading and judged
by its simulation over the whole record, on the last third.  A model whose loop
is unstable is no model of a record (the loop would have run away): the fit
refuses it.  The held-out residual is examined against the base reading and the
design's torque command.  A record with friction is judged by a free-running
simulation whose reversals are kicks: a small error in the 33 Hz ringing they
leave moves the next reversal, so the fit of such a record stays below that of a
linear one (75-92 % on the paper's tests on the virtual platform, against 7-35 %
for the nominal model); above the 0-10 Hz working band the kicks, twice a cycle,
drive that mode and the record falls out of step with any simulation.  For the
same reason friction with another cause may be out of reach of the forward
selection: with an extra filter the friction's kicks ring where the filter has
moved the mode, and neither cause alone improves the held-out fit.

Refusals: records shorter than ``MIN_DURATION_S`` or ``MIN_SAMPLES``, sampled
outside ``MIN_RATE_HZ``..``MAX_RATE_HZ``, without the ``axis``/``design`` keys,
or whose base does not excite the loop's band (then ``loop_gain_ratio``
cannot be identified); a cause is not tried where the base cannot show it (a
resonance far above the excited band, a limit below what any drive would
have), friction where the design model hardly turns the screw.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal
from scipy.linalg import expm
from scipy.optimize import least_squares

from rigtools.rigs.platform import axis as platform_axis
from rigtools.physics.axis import base_excited_plant
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.design.vibration import VibrationDesign, acceleration_controller, improved_design, paper_design, position_gains
from rigtools.records import Record
from rigtools.diagnosis.engine import CauseInfo, FittedModel, NotIdentifiable, Structure, TimeSeriesKind

__all__ = ["Isolation", "IsolationLoop", "SampledLoop", "LoopCauses", "DESIGNS", "FRICTION_MODES", "design_for",
           "base_acceleration", "loop_for"]

TAU = 2 * math.pi

#: The designs a record may name in its ``design`` key.
DESIGNS = {"paper": paper_design, "improved": improved_design}

MIN_DURATION_S = 3.0
MIN_SAMPLES = 600
MIN_RATE_HZ = 400.0
MAX_RATE_HZ = 5000.0
SETTLE_S = 0.25
#: fewest times the base reading's rms (above 0.5 Hz) exceeds its own noise floor
MIN_BASE_SNR = 20.0
#: a drive is never limited below this fraction of the axis's rated torque
MIN_LIMIT_FRACTION = 0.005
#: a resonance is sought up to this many times the top of the excited band
RESONANCE_REACH = 6.0
#: the dynamic causes need the base to excite a band spanning at least this ratio
MIN_BAND_RATIO = 1.5
#: the friction compensation's Coulomb torque ramps from zero to full over this speed [rad/s]
COMPENSATION_BAND_RAD_PER_S = 0.5
#: the friction's and the compensation's Coulomb torques are sought up to this fraction of the
#: axis's rated torque
MAX_FRICTION_FRACTION = 0.2
#: evaluations of the short search that picks the friction's compensation (:data:`FRICTION_MODES`)
MODE_SEARCH_NFEV = 6
#: a latency shorter than this many samples is no effect
MIN_DELAY_SAMPLES = 0.1
#: a Coulomb torque below this fraction of the rated torque is no effect
MIN_FRICTION_FRACTION = 0.002
#: the largest share of the friction law a compensation is sought at (over-compensation included)
MAX_COMPENSATION_SHARE = 1.5

_ORDER = ("resonance", "sensor-filter", "time-delay", "command-saturation", "friction")
_PARAMS = {"resonance": ("f_Hz", "zeta"), "sensor-filter": ("fc_Hz",), "time-delay": ("delay_s",),
           "command-saturation": ("limit_Nm",), "friction": ("Tc_Nm", "compensation_share")}
#: what the record's controller compensates: "curve" -- a share of the friction law, its Coulomb torque
#: and its viscous slope together (the book's compensation); "viscous" -- the design's viscous part alone
FRICTION_MODES = ("curve", "viscous")


def design_for(axis_name: str, design_name: str) -> VibrationDesign:
    """The controller ``design_name`` ('paper' or 'improved') of axis ``axis_name``."""
    if design_name not in DESIGNS:
        raise ValueError(f"unknown design {design_name!r}; known: {', '.join(DESIGNS)}")
    platform_axis(axis_name)  # ValueError naming the axes
    return DESIGNS[design_name](axis_name)


# --------------------------------------------------------------------------------------------
# the sampled loop


@dataclass(frozen=True)
class LoopCauses:
    """The causes' parameters in SI (None / 0: absent)."""

    f_Hz: float | None = None
    zeta: float = 0.05
    fc_Hz: float | None = None
    delay_s: float = 0.0
    limit_Nm: float | None = None
    friction_Nm: float = 0.0
    compensation_Nm: float = 0.0
    viscous_share: float = 1.0


def _ss(sys):
    sys = ct.ss(sys)
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))


def _series(first, second):
    """State-space of ``second`` after ``first`` (SISO blocks as (A, B, C, D))."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    B = np.vstack([B1, B2 @ D1])
    C = np.hstack([D2 @ C1, C2])
    return A, B, C, D2 @ D1


def _mode(f_Hz, zeta):
    w = TAU * f_Hz
    return _ss(ct.tf([2 * zeta * w, w * w], [1.0, 2 * zeta * w, w * w]))


def _butterworth(fc_Hz):
    w = TAU * fc_Hz
    return _ss(ct.tf([w * w], [1.0, math.sqrt(2.0) * w, w * w]))


def _hold_integrals(A, B, h):
    """(Phi, int_0^h e^{As} ds B, int_0^h e^{As} (h - s)/h ds B) by one matrix exponential."""
    n, m = A.shape[0], B.shape[1]
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * h
    M[:n, n:n + m] = B * h
    M[n:n + m, n + m:] = np.eye(m)
    E = expm(M)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


def _discrete_tf(num, den, dt):
    """A SISO discrete block (A, B, C, D) from polynomials in z."""
    return _ss(ct.tf(num, den, dt))


def base_acceleration(b, dt: float, cond: Conditioning, leak_Hz: float = 0.002) -> np.ndarray:
    """The lower base's acceleration from its conditioned reading ``b``: H_c undone.

    The anti-alias low-pass is undone by its denominator polynomial applied as central
    differences (exact to (w dt)^2 / 6 in the band; no gain at the Nyquist frequency), the
    AC coupling by a leaky integration, (s + w_h) / (s + w_leak), whose corner ``leak_Hz``
    keeps a converter offset from running away.
    """
    b = np.asarray(b, dtype=float)
    a = b
    if cond.lowpass_Hz:
        wl = TAU * cond.lowpass_Hz
        _, poly = signal.butter(cond.lowpass_order, wl, analog=True)
        poly = np.asarray(poly) / poly[-1]           # a(s) / a(0): coefficients of s^n .. s^0
        terms, deriv = poly[-1] * b, b
        for c in poly[-2::-1]:
            deriv = np.gradient(deriv, dt)
            terms = terms + c * deriv
        a = terms
    if cond.highpass_Hz:
        wh, we = TAU * cond.highpass_Hz, TAU * leak_Hz
        num, den = signal.bilinear([1.0, wh], [1.0, we], fs=1.0 / dt)
        a = signal.lfilter(num, den, a)
    return a


@dataclass(frozen=True)
class SampledLoop:
    """The sampled closed loop of :meth:`IsolationLoop.sampled`:

    ``X[k+1] = A X + B0 a[k] + B1 a[k+1] + Bb b[k] + Bw w[k] + Bf f[k]``,
    ``[top, u, v, w_f][k] = C X + Db b[k]``,

    a the base acceleration, b its reading, w a torque added to the command (held and
    delayed with it), f a torque on the screw held over the sample (friction, in the
    direction of positive travel), u the command, v the travel speed [m/s] and w_f the
    screw speed [rad/s] the compensation reads (the filtered encoder speed)."""

    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    Bb: np.ndarray
    Bw: np.ndarray
    Bf: np.ndarray
    C: np.ndarray
    Db: np.ndarray


class IsolationLoop:
    """The design's digital loop of one axis at step ``dt``, with any of the kind's causes.

    The axis (``base_excited_plant``) and the top accelerometer's conditioning are
    continuous and sampled exactly (the torque held, the base acceleration interpolated
    linearly); the controller is the design's, digital at the record's rate:

    * the regulator and notch, ``acceleration_controller(d, with_conditioning=False)`` by
      Tustin with the notch pre-warped (:func:`~rigtools.design.vibration.discrete_controller`);
    * the position PD of ``position_gains`` on the encoder, its derivative a backward
      difference through the design's first-order filter (pole matched), its integral (if
      any) a running sum;
    * the viscous compensation ``c v_m / r`` on the encoder speed (a backward difference
      through the compensation filter), the base feedforward on the base reading;
    * the sum held from one controller sample later (``latency_s``), clipped if a limit is given.

    At low frequency it is the design model ``closed_loop(d)`` (the tests check it).
    """

    def __init__(self, design: VibrationDesign, dt: float):
        self.design = d = design
        self.dt = float(dt)
        p = d.axis
        plant = base_excited_plant(p)
        A, B, C, D = _ss(plant)
        # inputs [T_m, a_b]; outputs [a_top, x, v, x_m, v_m]: keep a_top, x_m and v
        self._plant = (A, B, C[[0, 3, 2]], D[[0, 3, 2]])
        # a torque on the screw (friction): the base's column is -M r times it, and the base's
        # feedthrough to a_top is 1 plus -M r times the torque's
        mr = -p.moving_mass_kg * p.r_m_per_rad
        self._screw = (B[:, 1] / mr, (D[0, 1] - 1.0) / mr)
        if np.any(np.abs(D[[2, 3]]) > 0):
            raise RuntimeError("IsolationLoop: the encoder is expected to have no feedthrough")
        self._cond = _ss(conditioning(d.conditioning))
        if abs(float(self._cond[3][0, 0])) > 1e-12:
            raise RuntimeError("IsolationLoop: the conditioning must be strictly proper (an anti-alias low-pass)")
        self.latency_s = 1.0 / d.sample_rate_Hz
        self._blocks = self._controller_blocks(d, self.dt)
        self._linear_cache: dict = {}

    @staticmethod
    def _controller_blocks(d: VibrationDesign, dt: float):
        """[(block, input, sign, role)]: the digital controller's parts; role 'loop' is scaled by
        the loop gain, 'speed' is the viscous compensation on the filtered speed (scaled by the
        compensation's share of the design's, its output is ``c`` times that speed)."""
        p = d.axis
        r = p.r_m_per_rad
        blocks = []
        reg = ct.ss(acceleration_controller(d, with_conditioning=False))
        if d.notch_Hz:
            reg = ct.c2d(reg, dt, method="tustin", prewarp_frequency=TAU * d.notch_Hz)
        else:
            reg = ct.c2d(reg, dt, method="tustin")
        blocks.append((_ss(reg), "top", -1.0, "loop"))
        kp, kd = position_gains(d)
        a_d = math.exp(-TAU * d.derivative_filter_Hz * dt)
        blocks.append(((np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[kp]])), "encoder", -1.0, ""))
        blocks.append((_discrete_tf([kd * (1 - a_d) / dt, -kd * (1 - a_d) / dt], [1.0, -a_d], dt),
                       "encoder", -1.0, ""))
        if d.position_integral_Hz:
            ki = kp * TAU * d.position_integral_Hz * dt
            blocks.append((_discrete_tf([ki, 0.0], [1.0, -1.0], dt), "encoder", -1.0, ""))
        # the compensation's speed: a backward difference of the encoder through the compensation
        # filter (minus the base's speed, high-passed, where the design predicts it); the viscous
        # compensation is c times it (always built: the friction cause reads the speed from it)
        a_v = math.exp(-TAU * d.compensation_filter_Hz * dt)
        k = p.c_Nms / r
        blocks.append((_discrete_tf([k * (1 - a_v) / dt, -k * (1 - a_v) / dt], [1.0, -a_v], dt),
                       "encoder", 1.0, "speed"))
        if d.predicted_speed:
            wv = TAU * d.compensation_filter_Hz
            blocks.append((_discrete_tf([k * (1 - a_v) / wv, 0.0], [1.0, -a_v], dt), "base", -1.0, "speed"))
        if d.feedforward:
            jrot = p.J_total_kgm2 - p.moving_mass_kg * r ** 2
            kf = d.feedforward * jrot / r
            blocks.append(((np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[kf]])), "base", -1.0, ""))
        return blocks

    # -- the linear closed loop as one sampled system ----------------------------------------

    def matrices(self, g: float, causes: LoopCauses):
        """The sampled closed loop, state X:

        ``X[k+1] = A X + B0 a[k] + B1 a[k+1] + Bb b[k] + Bw w[k]``,
        ``[top, u, v][k] = C X + Db b[k]``,

        with a the base acceleration (interpolated linearly between samples), b the base
        reading (feedforward), u the torque command, w its clipped excess and v the axis's
        travel speed relative to the lower base.  (:meth:`sampled` adds the friction's input.)"""
        s = self.sampled(g, causes)
        return s.A, s.B0, s.B1, s.Bb, s.Bw, s.C[:3], s.Db[:3]

    def sampled(self, g: float, causes: LoopCauses) -> "SampledLoop":
        """The sampled closed loop with a torque ``f`` on the screw held over each sample (the
        friction's input, ``Bf``) and a fourth output, the screw speed the compensation reads,
        ``w_f`` [rad/s]; see :meth:`matrices` and :class:`SampledLoop`."""
        h = self.dt
        d = self.design
        Ap, Bp, Cp, Dp = self._plant
        n_p = Ap.shape[0]
        E = None
        if causes.f_Hz:
            E = _mode(causes.f_Hz, causes.zeta)
        if causes.fc_Hz:
            E = _butterworth(causes.fc_Hz) if E is None else _series(E, _butterworth(causes.fc_Hz))
        # continuous part: plant, E on a_top, then H_c: inputs [T, a, T_screw], outputs [s, x_m]
        sensor = self._cond if E is None else _series(E, self._cond)
        As, Bs, Cs, Ds = sensor
        n_s = As.shape[0]
        n = n_p + n_s
        A = np.zeros((n, n))
        A[:n_p, :n_p] = Ap
        A[n_p:, :n_p] = Bs @ Cp[[0]]
        A[n_p:, n_p:] = As
        b_screw, d_screw = self._screw
        B = np.zeros((n, 3))
        B[:n_p, :2] = Bp
        B[:n_p, 2] = b_screw
        B[n_p:, :2] = Bs @ Dp[[0]]
        B[n_p:, 2] = Bs[:, 0] * d_screw
        c_top = np.concatenate([Ds[0, 0] * Cp[0], Cs[0]])
        c_enc = np.concatenate([Cp[1], np.zeros(n_s)])
        c_speed = np.concatenate([Cp[2], np.zeros(n_s)])
        if abs(Ds[0, 0] * Dp[0, 0]) + abs(Ds[0, 0] * Dp[0, 1]) + abs(Ds[0, 0] * d_screw) > 0:
            raise RuntimeError("IsolationLoop: the top reading must not pass the torque or base directly")
        # delay from the command to the torque: the design's latency and the cause's
        total = (self.latency_s + causes.delay_s) / h
        m = int(math.floor(total + 1e-9))
        frac = total - m
        if frac < 1e-6:
            frac = 0.0
        Phi, G_full, G_ramp = _hold_integrals(A, B, h)
        Ga0 = G_full[:, 1] - G_ramp[:, 1]
        Ga1 = G_ramp[:, 1]
        if frac:
            _, G_part, _ = _hold_integrals(A, B[:, [0]], (1.0 - frac) * h)
            Gt_new, Gt_old = G_part[:, 0], G_full[:, 0] - G_part[:, 0]
        else:
            Gt_new, Gt_old = G_full[:, 0], np.zeros(n)
        # controller: one state block per part
        n_k = sum(blk[0].shape[0] for blk, *_ in self._blocks)
        n_d = max(m + (1 if frac else 0), 0)
        N = n + n_k + n_d
        Acl = np.zeros((N, N))
        B0, B1, Bb, Bw, Bf = (np.zeros(N) for _ in range(5))
        cu = np.zeros(N)   # command u = cu X + du b
        du = 0.0
        cw = np.zeros(N)   # the compensation's speed w_f = cw X + dw b
        dw = 0.0
        Acl[:n, :n] = Phi
        B0[:n], B1[:n] = Ga0, Ga1
        Bf[:n] = G_full[:, 2]
        r = d.axis.r_m_per_rad
        i = n
        for (Ak, Bk, Ck, Dk), source, sign, role in self._blocks:
            gain = sign * (g if role == "loop" else
                           d.viscous_compensation * causes.viscous_share if role == "speed" else 1.0)
            nk = Ak.shape[0]
            if source == "base":
                row_in, d_in = np.zeros(N), 1.0
            else:
                row_in = np.zeros(N)
                row_in[:n] = c_top if source == "top" else c_enc
                d_in = 0.0
            if nk:
                Acl[i:i + nk, i:i + nk] = Ak
                Acl[i:i + nk] += np.outer(Bk[:, 0], row_in)
                Bb[i:i + nk] += Bk[:, 0] * d_in
            if role == "speed":
                # the block's output is c w_f (c v_f / r, v_f in m/s)
                to_w = sign / d.axis.c_Nms
                if nk:
                    cw[i:i + nk] += to_w * Ck[0]
                cw += to_w * Dk[0, 0] * row_in
                dw += to_w * Dk[0, 0] * d_in
            if nk:
                cu[i:i + nk] += gain * Ck[0]
            cu += gain * Dk[0, 0] * row_in
            du += gain * Dk[0, 0] * d_in
            i += nk
        idl = n + n_k

        def held(j):
            """(row over X, coefficient of b, coefficient of w) of c[k - j] = u + w."""
            if j == 0:
                return cu, du, 1.0
            row = np.zeros(N)
            row[idl + j - 1] = 1.0
            return row, 0.0, 0.0

        for j, G in ((m, Gt_new), (m + 1, Gt_old)):
            if j == m + 1 and not frac:
                continue
            row, cb, cwj = held(j)
            Acl[:n] += np.outer(G, row)
            Bb[:n] += G * cb
            Bw[:n] += G * cwj
        if n_d:
            Acl[idl] += cu
            Bb[idl] += du
            Bw[idl] += 1.0
            for j in range(1, n_d):
                Acl[idl + j, idl + j - 1] = 1.0
        pad = np.zeros(N - n)
        C = np.vstack([np.concatenate([c_top, pad]), cu, np.concatenate([c_speed, pad]), cw])
        Db = np.array([0.0, du, 0.0, dw])
        return SampledLoop(Acl, B0, B1, Bb, Bw, Bf, C, Db)

    # -- simulation ---------------------------------------------------------------------------

    def spectral_radius(self, g: float = 1.0, causes: LoopCauses = LoopCauses()) -> float:
        """Largest |eigenvalue| of the sampled linear loop (< 1: stable)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.matrices(g, causes)[0]))))

    def simulate(self, a, b, g: float = 1.0, causes: LoopCauses = LoopCauses(), torques=None,
                 with_torques: bool = False):
        """Top reading, torque command and travel speed of the loop from rest (rows of a
        (3, n) array), for the base acceleration ``a`` (see :func:`base_acceleration`) and
        the base reading ``b``.

        With friction in ``causes`` the loop is stepped through it (:meth:`_friction`);
        ``with_torques`` then also returns the friction's torque on the screw and the
        compensation's (and the clip's) on the command, sample by sample.  ``torques``
        = (f, w) instead holds those torques as given inputs of the linear loop (the
        friction's own parameters in ``causes`` are then not used).

        An unstable loop returns ``inf`` throughout: its record could not have been taken.
        """
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        friction = torques is None and (causes.friction_Nm > 0 or causes.compensation_Nm > 0)
        if friction:
            # the linear loop does not depend on the friction's levels: a search that moves only them
            # finds it here
            key = (float(g), causes.f_Hz, causes.zeta, causes.fc_Hz, causes.delay_s, causes.limit_Nm,
                   causes.viscous_share, a.size, a.__array_interface__["data"][0],
                   b.__array_interface__["data"][0], float(a[-1]), float(b[-1]))
            hit = self._linear_cache.get(key)
            if hit is not None:
                y, f, w = self._friction(*hit, causes)
                return (y[:3], f, w) if with_torques else y[:3]
        s = self.sampled(g, causes)
        lam, V = np.linalg.eig(s.A)
        if np.max(np.abs(lam)) >= 1.0:
            y = np.full((3, a.size), np.inf)
            return (y, np.zeros(a.size), np.zeros(a.size)) if with_torques else y
        Vi = np.linalg.inv(V)
        a_next = np.concatenate([a[1:], a[-1:]])
        inputs = ((s.B0, s.B1, s.Bb), (a, a_next, b))
        if torques is not None:
            f, w = (np.asarray(t, dtype=float)[:a.size] for t in torques)
            y = self._linear(lam, V, Vi, inputs[0] + (s.Bf, s.Bw), inputs[1] + (f, w), s.C[:3], s.Db[:3], b)
            return y
        if friction:
            y = self._linear(lam, V, Vi, *inputs, s.C, s.Db, b)
            self._linear_cache[key] = (lam, V, Vi, s, y)
            while len(self._linear_cache) > 4:
                self._linear_cache.pop(next(iter(self._linear_cache)))
            y, f, w = self._friction(lam, V, Vi, s, y, causes)
            return (y[:3], f, w) if with_torques else y[:3]
        y = self._linear(lam, V, Vi, *inputs, s.C[:3], s.Db[:3], b)
        if causes.limit_Nm is not None:
            y = self._saturate(lam, V, Vi, s.Bw, s.C[:3], y, causes.limit_Nm)
        return (y, np.zeros(a.size), np.zeros(a.size)) if with_torques else y

    @staticmethod
    def _pairs(lam):
        """Modes to run (one of each conjugate pair) and their weights (2 for a pair)."""
        scale = np.maximum(1.0, np.abs(lam))
        keep = np.imag(lam) >= -1e-12 * scale
        weight = np.where(np.abs(np.imag(lam)) > 1e-12 * scale, 2.0, 1.0)
        return np.flatnonzero(keep), weight

    def _linear(self, lam, V, Vi, Bs, inputs, C, Db, b):
        """Outputs of the linear loop from rest by modal decomposition: one first-order
        recursion a mode (scipy's lfilter), conjugate pairs once."""
        qs = [Vi @ B for B in Bs]
        Cm = C @ V
        y = np.outer(Db, b)
        idx, weight = self._pairs(lam)
        for i in idx:
            drive = sum(q[i] * u for q, u in zip(qs, inputs))
            z = signal.lfilter([0.0, 1.0], [1.0, -lam[i]], drive)
            y += weight[i] * np.real(np.outer(Cm[:, i], z))
        return y

    def _saturate(self, lam, V, Vi, Bw, C, y_lin, limit):
        """Outputs with the command clipped at +-limit.

        The clipped excess w[k] = clip(u[k]) - u[k] drives the loop through Bw; its effect is
        carried in modal coordinates, dz[k+1] = lam dz[k] + q w[k], stepped sample by sample
        only where the command exceeds the limit and jumped (lam^j) across the samples
        between; the outputs then add the response to w, one recursion a mode.
        """
        n = y_lin.shape[1]
        u_lin = y_lin[1]
        if not np.any(np.abs(u_lin) > limit):
            return y_lin
        idx, weight = self._pairs(lam)
        lam_k = lam[idx]
        qw = (Vi @ Bw)[idx]
        cu = weight[idx] * (C[1] @ V)[idx]
        w = np.zeros(n)
        dz = np.zeros(lam_k.size, dtype=complex)
        window = 64
        powers = lam_k[None, :] ** np.arange(window + 1)[:, None]     # lam^j, j = 0..window
        k = 0
        while k < n:
            # the commands over the next window with the correction carried so far (no new clip)
            end = min(n, k + window)
            ahead = u_lin[k:end] + np.real(powers[:end - k] @ (cu * dz))
            over = np.flatnonzero(np.abs(ahead) > limit)
            if not over.size:
                dz = dz * powers[end - k]
                k = end
                continue
            j = int(over[0])
            dz = dz * powers[j]
            k += j
            # step through the clipped samples one by one
            while k < n:
                uk = u_lin[k] + float(np.real(cu @ dz))
                if -limit <= uk <= limit:
                    break
                wk = (limit if uk > 0 else -limit) - uk
                w[k] = wk
                dz = lam_k * dz + qw * wk
                k += 1
        # the outputs' response to w
        y = y_lin.copy()
        Cm = C @ V
        for i in idx:
            z = signal.lfilter([0.0, 1.0], [1.0, -lam[i]], (Vi[i] @ Bw) * w)
            y += weight[i] * np.real(np.outer(Cm[:, i], z))
        return y


    def _friction(self, lam, V, Vi, s: "SampledLoop", y_lin, causes: LoopCauses):
        """Outputs [top, u, v, w_f] with the friction at the screw and the compensation's
        Coulomb torque (and the clip, if a limit is given), sample by sample.

        The friction torque f[k] on the screw is held over sample k; the drive D (every other
        torque, in the friction's units) is taken as constant over the sample, so that the
        speed at k + 1 is v[k] + g (D + f), g the speed one sample of screw torque makes.
        Sliding one way (sign s), f = -s Tc; if the speed would reach zero within the sample
        (at the fraction alpha), the screw sticks for the rest of it when |D| <= Tc (f holds
        it: f = -alpha s Tc - (1 - alpha) D, and the speed is zero at k + 1) and slides back
        otherwise (f = -alpha s Tc + (1 - alpha) s Tc); stuck, it stays when |D| <= Tc and
        breaks away against -sign(D) Tc when not.  Every branch meets its neighbours where
        they border, so the outputs are continuous in Tc (a least-squares fit can follow them).

        The compensation adds Tk clip(w_f / band) to the command at sample k (acting one
        latency later, as the command does), w_f the compensation's speed.

        Between events (a reversal of the screw, of the compensation's speed, the clip) both
        torques are constant and the loop's modes are jumped ahead by windows (lam^j); the
        samples at and around an event are stepped one by one.
        """
        n = y_lin.shape[1]
        r = self.design.axis.r_m_per_rad
        Tc, Tk, band = float(causes.friction_Nm), float(causes.compensation_Nm), COMPENSATION_BAND_RAD_PER_S
        limit = causes.limit_Nm
        idx, weight = self._pairs(lam)
        lk = lam[idx]
        Cm = (s.C @ V)[:, idx] * weight[idx]
        c_u, c_v, c_w = Cm[1], Cm[2] / r, Cm[3]
        qf, qw = (Vi @ s.Bf)[idx], (Vi @ s.Bw)[idx]
        gf = float(np.real(c_v @ qf))
        c_vl, g_w = c_v * lk, float(np.real(c_v @ qw))     # the speed one sample ahead
        if not gf > 0:
            raise RuntimeError("IsolationLoop: a torque on the screw must speed it up")
        J = 96                                                      # samples a window looks ahead
        pad = np.full(J + 2, np.nan)
        v_lin, w_lin, u_lin = (np.concatenate([row, pad]) for row in (y_lin[2] / r, y_lin[3], y_lin[1]))
        f = np.zeros(n)
        w = np.zeros(n)
        dz = np.zeros(lk.size, dtype=complex)
        P = lk[None, :] ** np.arange(J + 2)[:, None]                 # lam^j, j = 0 .. J + 1
        Sg = (1.0 - P) / (1.0 - lk)[None, :]                         # sum_{i<j} lam^i
        # a window's speed (J + 2 rows), compensation speed and command (J + 1 rows each) at once
        PP = np.vstack([P * c_v, P[:-1] * c_w, P[:-1] * c_u])
        SS = np.vstack([Sg * c_v, Sg[:-1] * c_w, Sg[:-1] * c_u])
        SSf, SSw = np.real(SS @ qf), np.real(SS @ qw)                # per N m of friction, of compensation
        rows = np.vstack([c_v, c_w, c_u, c_vl])                      # one sample's outputs
        lim = math.inf if limit is None else float(limit)
        stuck = True
        cool, wait = 0, 0        # after a window that fails at once, step a few samples first
        k = 0
        while k < n - 1:
            v_k, wf_k, u_k, v_ahead = np.real(rows @ dz).tolist()
            v_k = 0.0 if stuck else v_lin[k] + v_k
            wf_k += w_lin[k]
            if wait:
                wait -= 1
            elif not stuck and v_k != 0.0 and (abs(wf_k) >= band or not Tk):
                # constant torques: the next event ahead
                sg = 1.0 if v_k > 0 else -1.0
                sw = 1.0 if wf_k > 0 else -1.0
                fc, wc = -sg * Tc, sw * Tk
                ahead = (PP @ dz).real + fc * SSf + wc * SSw
                pos = sg * (v_lin[k:k + J + 2] + ahead[:J + 2]) > 0
                ok = pos[:-1] & pos[1:]
                if Tk:
                    ok &= sw * (w_lin[k:k + J + 1] + ahead[J + 2:2 * J + 3]) >= band
                if limit is not None:
                    ok &= np.abs(u_lin[k:k + J + 1] + ahead[2 * J + 3:] + wc) <= lim
                j = J + 1 if ok.all() else int(ok.argmin())
                j = min(j, n - 1 - k)
                if j:
                    f[k:k + j] = fc
                    w[k:k + j] = wc
                    dz = P[j] * dz + Sg[j] * (qf * fc + qw * wc)
                    k += j
                    cool = 0
                    continue
                cool = min(2 * cool + 1, 16)
                wait = cool
            # one sample: the compensation (and the clip), then the friction
            wk = Tk * max(-1.0, min(1.0, wf_k / band))
            if limit is not None:
                tot = u_lin[k] + u_k + wk
                wk += max(-lim, min(lim, tot)) - tot
            D = (v_lin[k + 1] + v_ahead + g_w * wk - v_k) / gf
            if stuck:
                if abs(D) <= Tc:
                    fk = -D
                else:
                    fk, stuck = -math.copysign(Tc, D), False
            else:
                sg = 1.0 if v_k > 0 else -1.0
                acc = D - sg * Tc
                if sg * (v_k + gf * acc) > 0:
                    fk = -sg * Tc
                else:
                    alpha = v_k / (-gf * acc)
                    if abs(D) <= Tc:
                        fk, stuck = -alpha * sg * Tc - (1.0 - alpha) * D, True
                    else:
                        fk = sg * Tc * (1.0 - 2.0 * alpha)
            f[k], w[k] = fk, wk
            dz = lk * dz + qf * fk + qw * wk
            k += 1
        # the outputs' response to the friction and the compensation, one recursion a mode
        y = y_lin.copy()
        Cfull = s.C @ V
        for i in idx:
            z = signal.lfilter([0.0, 1.0], [1.0, -lam[i]], (Vi[i] @ s.Bf) * f + (Vi[i] @ s.Bw) * w)
            y += weight[i] * np.real(np.outer(Cfull[:, i], z))
        return y, f, w


_LOOPS: dict = {}


def loop_for(design: VibrationDesign, dt: float) -> IsolationLoop:
    """The :class:`IsolationLoop` of ``design`` at step ``dt`` (built once, then cached)."""
    key = (repr(design), round(float(dt), 12))
    if key not in _LOOPS:
        _LOOPS[key] = IsolationLoop(design, dt)
    return _LOOPS[key]


# --------------------------------------------------------------------------------------------
# the kind


def _excited_band(b, fs):
    """(f_lo, f_hi, snr): the band holding 2..98 % of the base reading's power above 0.5 Hz
    (Welch, 4 s segments or half the record), and the ratio of its rms to the noise floor's."""
    nper = int(min(b.size // 2, round(4 * fs)))
    f, P = signal.welch(b - np.mean(b), fs, nperseg=nper)
    df = f[1] - f[0]
    use = f >= 0.5
    f, P = f[use], P[use]
    # the noise floor: the median level of the top half of the spectrum, where no shaker reaches
    floor = float(np.median(P[f >= 0.25 * fs])) if np.any(f >= 0.25 * fs) else 0.0
    signal_power = np.clip(P - floor, 0.0, None)
    total = float(signal_power.sum())
    if total <= 0:
        return 0.0, 0.0, 0.0
    cum = np.cumsum(signal_power) / total
    f_lo = float(f[np.searchsorted(cum, 0.02)])
    f_hi = float(f[min(np.searchsorted(cum, 0.98), f.size - 1)])
    noise_rms = math.sqrt(max(floor, 1e-30) * df * f.size)
    return f_lo, f_hi, math.sqrt(total * df) / noise_rms


@dataclass
class _Model(FittedModel):
    cost: float = math.inf
    peak_command_Nm: float = 0.0
    clipped_fraction: float = 0.0
    rated_torque_Nm: float = math.inf
    dt_s: float = 0.0
    torques: tuple | None = None      # friction: (screw, command) torques over the fitted samples


class Isolation(TimeSeriesKind):
    """The upper base's acceleration under the vibration loop (see the module docstring)."""

    name = "isolation"
    nominal_parameters = ("loop_gain_ratio", "top_gain")
    causes = {
        "resonance": CauseInfo(
            "resonance", ("f_Hz", "zeta"),
            "a mode between the axis and the top accelerometer (a flexible upper base or sensor mount): "
            "the accelerometer reads more than the axis moves near the mode, and the loop feeds it back"),
        "time-delay": CauseInfo(
            "time-delay", ("delay_s",),
            "latency in the loop beyond the design's one sample: the torque answers the reading late"),
        "command-saturation": CauseInfo(
            "command-saturation", (),
            "the torque command is clipped at the drive's limit, so the loop cannot push as hard as it asks "
            "at the peaks"),
        "sensor-filter": CauseInfo(
            "sensor-filter", ("fc_Hz",),
            "an extra low-pass in the top accelerometer's conditioning: the loop sees the upper base late and "
            "the record shows it filtered"),
        "friction": CauseInfo(
            "friction", ("Tc_Nm",),
            "Coulomb friction at the screw that the compensation leaves: it flips at every reversal of the "
            "screw, before the compensation (fed a filtered, lagging speed) follows, and holds the screw "
            "where the drive cannot break it away, each time kicking the loop"),
    }

    # -- data -------------------------------------------------------------------------

    @staticmethod
    def _key(record: Record, key: str, choices) -> str:
        where = record.path or "record"
        if key not in record.metadata:
            raise NotIdentifiable(
                f"{where}: missing metadata key '{key}': an isolation record must say which axis and which "
                f"controller it was taken with, '# axis: x|y|z' and '# design: {'|'.join(DESIGNS)}'; "
                "without them the design model (and loop_gain_ratio, top_gain) cannot be set up")
        value = record.metadata[key].strip()
        if value not in choices:
            raise NotIdentifiable(f"{where}: metadata '{key}: {value}' is not one of {', '.join(choices)}")
        return value

    def prepare(self, record: Record):
        where = record.path or "record"
        axis_name = self._key(record, "axis", ("x", "y", "z"))
        design_name = self._key(record, "design", tuple(DESIGNS))
        design = design_for(axis_name, design_name)
        t = record["time"].astype(float)
        b = record["base"].astype(float)
        y = record["top"].astype(float)
        n = y.size
        dt = float(np.median(np.diff(t)))
        fs = 1.0 / dt
        if not MIN_RATE_HZ <= fs <= MAX_RATE_HZ:
            raise NotIdentifiable(
                f"{where}: sampled at {fs:.4g} Hz; the loop model runs the design's digital controller at the "
                f"record's rate, which must lie within {MIN_RATE_HZ:g}..{MAX_RATE_HZ:g} Hz")
        if n < MIN_SAMPLES or n * dt < MIN_DURATION_S:
            raise NotIdentifiable(
                f"{where}: a record of {n} samples ({n * dt:.3g} s) is too short to fit loop_gain_ratio and "
                f"top_gain on its first two thirds and judge them on the last; at least {MIN_SAMPLES} samples "
                f"and {MIN_DURATION_S:g} s are needed")
        if np.ptp(y) == 0:
            raise NotIdentifiable(f"{where}: the top reading is constant: the channel is dead, top_gain cannot be "
                                  "identified")
        f_lo, f_hi, snr = _excited_band(b, fs)
        if snr < MIN_BASE_SNR:
            raise NotIdentifiable(
                f"{where}: the base reading does not excite the loop (its rms above 0.5 Hz is {snr:.3g} times the "
                f"noise floor, at least {MIN_BASE_SNR:g} are needed): loop_gain_ratio and top_gain cannot be "
                "identified")
        train, _ = self.split(n)
        settle = int(round(SETTLE_S * fs))
        if np.std(b[settle:train[-1] + 1]) < 0.5 * np.std(b):
            raise NotIdentifiable(f"{where}: the base hardly moves during the first two thirds, where the models "
                                  "are fitted: loop_gain_ratio cannot be identified")
        loop = loop_for(design, dt)
        a = base_acceleration(b, dt, design.conditioning)
        data = {"t": t, "b": b, "a": a, "y": y, "dt": dt, "fs": fs, "design": design, "loop": loop,
                "axis": axis_name, "design_name": design_name, "band": (f_lo, f_hi), "settle": settle,
                "_fits": {}}
        nominal = loop.simulate(a, b)
        if not np.all(np.isfinite(nominal)):
            raise NotIdentifiable(f"{where}: the {design_name} design of axis {axis_name} is unstable at "
                                  f"{fs:g} Hz; it cannot have taken this record")
        data["nominal_command"] = nominal[1]
        data["nominal_speed"] = nominal[2]
        data["peak_command_Nm"] = float(np.max(np.abs(nominal[1][settle:])))
        data["peak_speed_rad_per_s"] = float(np.max(np.abs(nominal[2][settle:]))) / design.axis.r_m_per_rad
        data["friction_mode"] = None
        return data

    # -- search ranges ------------------------------------------------------------------

    def _bounds(self, cause, data):
        f_lo, f_hi = data["band"]
        nyq = 0.5 * data["fs"]
        if cause == "resonance":
            return {"f_Hz": (5.0, min(0.45 * data["fs"], RESONANCE_REACH * max(f_hi, 5.0))),
                    "zeta": (0.005, 0.15)}
        if cause == "sensor-filter":
            return {"fc_Hz": (2.0, min(0.9 * nyq, 10.0 * max(f_hi, 5.0)))}
        if cause == "time-delay":
            return {"delay_s": (0.0, 0.02)}
        if cause == "command-saturation":
            return {"limit_Nm": (MIN_LIMIT_FRACTION * data["design"].axis.torque_max_Nm,
                                 1.5 * data["peak_command_Nm"])}
        if cause == "friction":
            top = MAX_FRICTION_FRACTION * data["design"].axis.torque_max_Nm
            return {"Tc_Nm": (0.0, top), "compensation_share": (0.0, MAX_COMPENSATION_SHARE)}
        raise KeyError(cause)

    def not_identifiable(self, cause, data):
        f_lo, f_hi = data["band"]
        if cause in ("resonance", "time-delay", "sensor-filter") and f_hi < MIN_BAND_RATIO * f_lo:
            return (f"the base excites only {f_lo:.3g}..{f_hi:.3g} Hz; at one frequency a "
                    f"{cause.replace('-', ' ')} cannot be told from the loop gain and the top's sensitivity "
                    f"(a band spanning {MIN_BAND_RATIO:g} times is needed)")
        if cause == "resonance":
            lo, hi = self._bounds(cause, data)["f_Hz"]
            if hi <= 2.0 * lo:
                return (f"the base excites {f_lo:.2g}..{f_hi:.2g} Hz; a mode is sought up to {RESONANCE_REACH:g} times "
                        f"the top of that band, which leaves no range above {lo:g} Hz: a resonance above the band "
                        "the base excites changes nothing the record holds")
        if cause == "friction" and data["peak_speed_rad_per_s"] < 4 * COMPENSATION_BAND_RAD_PER_S:
            return (f"the design model turns the screw at most {data['peak_speed_rad_per_s']:.2g} rad/s: it hardly "
                    "slides, and a Coulomb torque that only acts at its reversals cannot be told from the loop's "
                    "stiffness")
        if cause == "command-saturation":
            floor = MIN_LIMIT_FRACTION * data["design"].axis.torque_max_Nm
            if data["peak_command_Nm"] <= 1.05 * floor:
                return (f"at this base level the design's command peaks at {data['peak_command_Nm']:.3g} N m, "
                        f"below {100 * MIN_LIMIT_FRACTION:g} % of the axis's rated {data['design'].axis.torque_max_Nm:.3g} "
                        "N m: no drive limit is that low, the saturation is unreachable")
        return None

    def regressors(self, data):
        test = self.held_out(data)
        return {"the base reading": data["b"][test],
                "the design's torque command": data["nominal_command"][test]}

    # -- models -----------------------------------------------------------------------

    @staticmethod
    def _names(causes, data):
        names = ["loop_gain_ratio"]
        for c in _ORDER:
            if c in causes:
                names += [nm for nm in _PARAMS[c] if nm != "compensation_share" or data["friction_mode"] == "curve"]
        return names

    @staticmethod
    def _causes_of(names, theta, data) -> tuple[float, LoopCauses]:
        p = dict(zip(names, theta))
        tc = p.get("Tc_Nm", 0.0)
        share = p.get("compensation_share", 0.0)
        curve = data["friction_mode"] == "curve" and "Tc_Nm" in p
        return p["loop_gain_ratio"], LoopCauses(f_Hz=p.get("f_Hz"), zeta=p.get("zeta", 0.05),
                                                fc_Hz=p.get("fc_Hz"), delay_s=p.get("delay_s", 0.0),
                                                limit_Nm=p.get("limit_Nm"), friction_Nm=tc,
                                                compensation_Nm=share * tc if curve else 0.0,
                                                viscous_share=share if curve else 1.0)

    def _simulate(self, names, theta, data, m=None, torques=None):
        g, lc = self._causes_of(names, theta, data)
        sl = slice(None) if m is None else slice(0, m)
        return data["loop"].simulate(data["a"][sl], data["b"][sl], g, lc, torques=torques)

    def _evaluate(self, names, theta, data, m, torques=None):
        """Residual on the fitted samples with top_gain and the offset projected out, the
        linear coefficients and the simulation (with the friction's torques held as given,
        if ``torques``)."""
        sim = self._simulate(names, theta, data, m, torques)
        s = data["settle"]
        y = data["y"][s:m]
        yh = sim[0][s:m]
        if not np.all(np.isfinite(yh)):
            return np.full(y.size, 10.0 * (np.std(y) + 1.0)), (0.0, 0.0), sim
        X = np.column_stack([yh, np.ones_like(yh)])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        return y - X @ coef, (float(coef[0]), float(coef[1])), sim

    # transformed search coordinates: logs of frequencies and damping, delay in ms, limit in N m
    _LOG = ("loop_gain_ratio", "f_Hz", "zeta", "fc_Hz")

    def _to_z(self, names, theta):
        return np.array([math.log(v) if n in self._LOG else (1e3 * v if n == "delay_s" else v)
                         for n, v in zip(names, theta)])

    def _from_z(self, names, z):
        return np.array([math.exp(v) if n in self._LOG else (1e-3 * v if n == "delay_s" else v)
                         for n, v in zip(names, z)])

    def _box(self, names, data, causes):
        lo, hi = [], []
        for n in names:
            if n == "loop_gain_ratio":
                a, b = 0.2, 3.0
            else:
                cause = next(c for c in causes if n in _PARAMS[c])
                a, b = self._bounds(cause, data)[n]
            lo.append(a)
            hi.append(b)
        return self._to_z(names, lo), self._to_z(names, hi)

    def _solve(self, names, z0, lo, hi, data, m, max_nfev):
        span = hi - lo
        z0 = np.clip(z0, lo + 1e-6 * span, hi - 1e-6 * span)
        res = least_squares(lambda z: self._evaluate(names, self._from_z(names, z), data, m)[0], z0,
                            bounds=(lo, hi), method="trf", diff_step=1e-4, x_scale="jac",
                            ftol=1e-8, xtol=1e-8, max_nfev=max_nfev)
        return res.x, 2.0 * res.cost

    def _grid(self, cause, data):
        """Values of a cause's parameters to try."""
        b = self._bounds(cause, data)
        if cause == "resonance":
            lo, hi = b["f_Hz"]
            fs = np.geomspace(lo * 1.05, hi * 0.97, 16)
            return [[f, z] for f in fs for z in (0.02, 0.07)]
        if cause == "sensor-filter":
            lo, hi = b["fc_Hz"]
            return [[f] for f in np.geomspace(lo * 1.5, hi * 0.97, 12)]
        if cause == "time-delay":
            return [[x * 1e-3] for x in (0.05, 0.15, 0.3, 0.5, 0.8, 1.2, 2.0, 3.5, 6.0, 10.0)]
        if cause == "command-saturation":
            peak = data["peak_command_Nm"]
            lo = b["limit_Nm"][0]
            return [[max(f * peak, lo * 1.01)] for f in (0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95)]
        raise KeyError(cause)

    def _friction_starts(self, bp, rest, data, m):
        """Starting values of the friction's parameters from its effect linearised about the
        sub-model: the loop's response to -sign(v) on the screw and to clip(w_f / band) on the
        command, v and w_f the sub-model's speeds, regressed with its top reading on the fitted
        samples (linear least squares) give the Coulomb level and the compensation's."""
        names = self._names(rest, data)
        g, lc = self._causes_of(names, [bp[nm] for nm in names], data)
        loop = data["loop"]
        a, b = data["a"][:m], data["b"][:m]
        s = loop.sampled(g, lc)
        lam, V = np.linalg.eig(s.A)
        hi = self._bounds("friction", data)["Tc_Nm"][1]
        tc, share = 0.1 * hi, 0.5
        if np.max(np.abs(lam)) < 1.0:
            Vi = np.linalg.inv(V)
            y = loop._linear(lam, V, Vi, (s.B0, s.B1, s.Bb), (a, np.r_[a[1:], a[-1:]], b), s.C, s.Db, b)
            zero = np.zeros(4)
            R1 = loop._linear(lam, V, Vi, (s.Bf,), (-np.sign(y[2]),), s.C, zero, b)[0]
            R2 = loop._linear(lam, V, Vi, (s.Bw,), (np.clip(y[3] / COMPENSATION_BAND_RAD_PER_S, -1, 1),),
                              s.C, zero, b)[0]
            st = data["settle"]
            X = np.column_stack([y[0], R1, R2, np.ones(m)])[st:]
            coef, *_ = np.linalg.lstsq(X, data["y"][st:m], rcond=None)
            k = coef[0] if abs(coef[0]) > 1e-9 else 1.0
            tc = float(np.clip(coef[1] / k, 0.02 * hi, 0.9 * hi))
            share = float(np.clip(coef[2] / k / tc, 0.0, MAX_COMPENSATION_SHARE))
        if data["friction_mode"] == "curve":
            return [[tc, share], [tc, 1.0], [1.5 * tc, 0.5 * (1.0 + share)]]
        return [[tc], [2.0 * tc]]

    def _friction_grid(self, data):
        """Coulomb levels to try besides the linearised start (where the screw sticks for long, the
        linearisation about a sliding screw misleads): 0.6-6 % of the rated torque, the compensation
        at a share of 0.75."""
        rated = data["design"].axis.torque_max_Nm
        levels = [f * rated for f in (0.006, 0.015, 0.03, 0.06)]
        return [[tc, 0.75] for tc in levels] if data["friction_mode"] == "curve" else [[tc] for tc in levels]

    def _friction_mode(self, data, part):
        """Which compensation the record's controller ran (:data:`FRICTION_MODES`): the one whose
        friction model fits the first two thirds better after a short search; its search is then
        carried on."""
        key = (("friction",), int(part[-1]) + 1)
        best = None
        for mode in FRICTION_MODES:
            data["friction_mode"] = mode
            data["_fits"].pop(key, None)
            try:
                model = self.fit(("friction",), data, part, budget=MODE_SEARCH_NFEV)
            except NotIdentifiable:
                continue
            if best is None or model.cost < best[1].cost:
                best = (mode, model)
        data["_fits"].pop(key, None)
        if best is None:
            data["friction_mode"] = None
            raise NotIdentifiable("every friction model that fits the first two thirds makes the loop unstable")
        data["friction_mode"] = best[0]
        try:
            model = self.fit(("friction",), data, part, start=best[1].theta)
        except NotIdentifiable:
            model = best[1]
        data["_fits"][key] = model if model.cost <= best[1].cost else best[1]

    def fit(self, causes, data, part=None, start=None, budget=None) -> FittedModel:
        causes = tuple(c for c in _ORDER if c in causes)
        n = data["y"].size
        m = n if part is None else int(part[-1]) + 1
        if part is not None and not np.array_equal(part, np.arange(m)):
            raise ValueError("Isolation.fit: the part fitted must be the first samples of the record")
        key = (causes, m)
        cache = data["_fits"]
        if key in cache and start is None:
            return cache[key]
        if "friction" in causes and data["friction_mode"] is None:
            self._friction_mode(data, np.arange(self.split(n)[0][-1] + 1))
            return self.fit(causes, data, part, start)
        names = self._names(causes, data)
        lo, hi = self._box(names, data, causes)
        m_fit = self.split(n)[0][-1] + 1
        if start is not None:
            z, cost = self._solve(names, self._to_z(names, start), lo, hi, data, m, 40)
        elif m != m_fit:
            # the whole record: the parameters are those identified on the first two thirds
            # (searching again with the held-out part would let it steer the model judged on it)
            return self.fit(causes, data, part=np.arange(m_fit))
        elif not causes:
            z, cost = self._solve(names, self._to_z(names, [1.0]), lo, hi, data, m, 40)
        else:
            # extend the best sub-model by the missing cause from the best points of a grid
            subsets = [tuple(c for c in causes if c != drop) for drop in causes]
            rest = min(subsets, key=lambda r: self.fit(r, data, part).cost)
            new = next(c for c in causes if c not in rest)
            base = self.fit(rest, data, part)
            bp = dict(zip(self._names(rest, data), base.theta))
            trials = []
            # the loop gain at the sub-model's value and at the design's: a cause left out biases it,
            # and with it the cause may sit across an unstable region from the truth
            gains = sorted({float(bp["loop_gain_ratio"]), 1.0})
            grid = self._friction_starts(bp, rest, data, m) if new == "friction" else self._grid(new, data)
            # with friction in the sub-model, a grid point of a linear cause is judged with the friction's
            # torques held as the sub-model made them (a linear simulation); the search then steps the
            # friction through the loop again
            held = base.torques if new != "command-saturation" else None
            if new == "friction":
                # the grid of levels at the design's loop gain only
                grid = [(q, gains) for q in grid] + [(q, [1.0]) for q in self._friction_grid(data)]
            else:
                grid = [(q, gains) for q in grid]
            for gvals, gains_q in grid:
                for g0 in gains_q:
                    q = dict(bp)
                    q["loop_gain_ratio"] = g0
                    q.update(zip(_PARAMS[new], gvals))
                    theta = [q[nm] for nm in names]
                    r = self._evaluate(names, theta, data, m, held)[0]
                    trials.append((float(r @ r), self._to_z(names, theta)))
            trials.sort(key=lambda item: item[0])
            z, cost = self._solve(names, trials[0][1], lo, hi, data, m, budget or (25 if len(causes) == 1 else 12))
        return self._finish(causes, names, self._from_z(names, z), data, m, key, cache=start is None)

    def _finish(self, causes, names, theta, data, m, key, cache=True):
        """The fitted model of ``theta`` on the first ``m`` samples (cached under ``key``)."""
        residual, (gain, offset), sim = self._evaluate(names, theta, data, m)
        if not np.all(np.isfinite(sim[0])):
            raise NotIdentifiable(f"every {' + '.join(causes) or 'nominal'} model that fits the first two thirds "
                                  "makes the loop unstable: a stable loop's record cannot show it")
        params = dict(zip(names, map(float, theta)))
        params["top_gain"] = gain
        params["top_offset_m_per_s2"] = offset
        if "friction" in causes:
            g_, lc = self._causes_of(names, theta, data)
            _, *model_torques = data["loop"].simulate(data["a"][:m], data["b"][:m], g_, lc, with_torques=True)
            params["compensation_Nm"] = float(lc.compensation_Nm)
            params["viscous_compensation_share"] = float(lc.viscous_share)
        th = theta.copy()

        def predict(dd, th=th, nm=tuple(names), k=gain, c0=offset):
            top = self._simulate(list(nm), th, dd)[0]
            return k * top + c0 if np.all(np.isfinite(top)) else top

        model = _Model(causes, params, predict, th)
        model.cost = float(residual @ residual)
        if "friction" in causes:
            model.torques = tuple(model_torques)
        model.rated_torque_Nm = data["design"].axis.torque_max_Nm
        model.dt_s = data["dt"]
        s = data["settle"]
        model.peak_command_Nm = float(np.max(np.abs(sim[1][s:m]))) if np.all(np.isfinite(sim[1])) else math.inf
        if "command-saturation" in causes:
            model.clipped_fraction = float(np.mean(np.abs(sim[1][s:m]) > params["limit_Nm"]))
        if cache:
            data["_fits"][key] = model
        return model

    def no_effect(self, cause, fitted, ctx=None):
        p = fitted.parameters
        if cause == "time-delay":
            # less than a tenth of a sample trades against the loop gain and the timing of friction's kicks
            return p["delay_s"] < MIN_DELAY_SAMPLES * fitted.dt_s
        if cause == "command-saturation":
            return fitted.clipped_fraction < 0.002
        if cause == "friction":
            return p["Tc_Nm"] < MIN_FRICTION_FRACTION * fitted.rated_torque_Nm
        return False

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        p = fitted.parameters
        cut = f"cuts the held-out rms error of the top by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        if cause == "resonance":
            return (f"the upper base reads as if the accelerometer sat on a mode at {p['f_Hz']:.3g} Hz "
                    f"(damping ratio {p['zeta']:.2g}) between it and the axis; that mode in the loop and in the "
                    f"reading {cut}")
        if cause == "time-delay":
            return (f"the loop answers the top reading {1e3 * p['delay_s']:.2g} ms later than the design's one "
                    f"sample; that latency {cut}")
        if cause == "command-saturation":
            return (f"the design's torque command would peak at {fitted.peak_command_Nm:.3g} N m; clipped at "
                    f"+-{p['limit_Nm']:.3g} N m ({100 * fitted.clipped_fraction:.0f} % of the samples) it {cut}")
        if cause == "friction":
            if "compensation_share" in p:
                against = (f"against a compensation of {p['compensation_share']:.2g} of it (and of the viscous "
                           "slope) that follows the filtered encoder speed late")
            else:
                against = "which the controller does not compensate (only the design's viscous part)"
            return (f"a Coulomb torque of {p['Tc_Nm']:.2g} N m at the screw, holding it at its reversals and flipping "
                    f"as it turns, {against}, kicks the loop at every reversal; that friction {cut}")
        return (f"the top reading lags and is smoothed as through a 2nd-order low-pass at {p['fc_Hz']:.3g} Hz in "
                f"its conditioning, which the loop also sees; that filter {cut}")
