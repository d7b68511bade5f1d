"""Seeded random ``isolation`` records with a planted cause, made by two routes.

Neither route uses the kind's equations (the exactly sampled loop of
``rigtools.diagnosis.kinds.isolation`` with its base reconstructed from the
reading):

* ``rig``: the lead's virtual platform (:mod:`rigtools.virtual_rig.platform`):
  the two-inertia axis stepped at 4 kHz with Karnopp stick-slip friction,
  conditioned accelerometers (Tustin filters at 4 kHz) with noise and a 16-bit
  converter, the 10000-count encoder, the 1 kHz controller with one sample of
  latency, the torque clipped and converted by a 16-bit DAC; the planted effects
  are its own options (a mode under the top accelerometer, an extra latency in
  steps of 0.25 ms, a lower torque limit, an extra 2nd-order low-pass).
* ``ode``: a lumped model written here from the equations of motion, the
  screw and motor inertias on the belt with a smooth (tanh) Coulomb friction,
  integrated by fourth-order Runge-Kutta at 4 kHz together with the analogue
  electronics: the accelerometer on a spring-damper mount (a small mass), the
  AC coupling as an RC stage and the anti-alias filters as Sallen-Key stages;
  sample-and-hold at 1 kHz, white noise and 16-bit steps, an encoder; the
  controller coded here as difference equations (each factor mapped by its own
  bilinear transform); the latency's fraction of a sample integrated exactly
  (the step split where the torque changes).

Friction cases (:func:`draw_friction_cases`) give each route its own friction and
compensation, neither the kind's Coulomb law with its stick rule:

* ``rig``: the axis's direction-dependent Stribeck law with Karnopp stick-slip,
  its levels (Coulomb and static) scaled by 0.5-1.3, against the book's
  compensation of that law (its dead band, the set-point's speed, zero here, below
  0.5 rad/s) at a share of 0.5-1.0, or none but the design's viscous part;
* ``ode``: a smooth law, tanh(w / 0.2 rad/s) [Tc + (Ts - Tc) exp(-|w| / vs)] with an
  exponential Stribeck bump (Tc 0.02-0.08 N m, Ts 1.2-1.6 Tc, vs 2-5 rad/s), the
  screw creeping instead of sticking, against a compensation coded here: the same
  law and the viscous slope at a share of 0.5-1.0 on the controller's filtered
  encoder speed, nothing below 0.5 rad/s, or none but the viscous part.

The truth for ``Tc_Nm`` is the midpoint of the Coulomb and static levels (for the
rig, over both directions): a Coulomb law that kicks the loop at each reversal as
a Stribeck one does lies between the two.

The excitation (a sweep, a multisine or band-limited noise, 1-20 Hz and 2-8 m/s^2;
up to 30-50 Hz where a resonance is planted, which the base must reach), the
noise, the loop's actual gain (its drive) and the top channel's sensitivity are
drawn too.  The planted sizes are drawn inside the range where the paper's loop
stays stable: the design has a 3 dB gain margin and less than half a millisecond
of delay margin, and an upper-base mode below about 110 Hz destabilises it at its
design gain (below 100 Hz at 0.75 of it), so a mode is planted at 100-150 Hz on a
drive with 0.6-0.75 of the design's gain and a latency at 0.25-0.4 ms on a drive at 0.9-1 of it, and a low-pass of 15-40 Hz (which
also takes phase) on one at 0.85-0.98 of it: an
unstable loop leaves no record to diagnose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import signal

from rigtools.design.compensation import compensation_torque
from rigtools.physics.friction import Friction
from rigtools.rigs.platform import axis
from rigtools.design.vibration import paper_design, position_gains
from rigtools.records import make_record
from rigtools.virtual_rig.platform import PlatformHardware, Sensors, VirtualPlatformAxis

#: the causes :func:`draw_cases` plants (friction cases come from :func:`draw_friction_cases`)
LOOP_CAUSES = ("resonance", "time-delay", "command-saturation", "sensor-filter", None)
CAUSES = LOOP_CAUSES[:-1] + ("friction", None)
MAIN = {"resonance": "f_Hz", "time-delay": "delay_s", "command-saturation": "limit_Nm",
        "sensor-filter": "fc_Hz", "friction": "Tc_Nm"}
#: the compensation's dead band [rad/s]: below it the book's compensation reads the set-point's speed
DEAD_BAND_RAD_PER_S = 0.5
TAU = 2 * math.pi
FS = 1000.0


@dataclass(frozen=True)
class Case:
    seed: int
    cause: str | None
    route: str                  # "rig" or "ode"
    excitation: str             # "sweep", "multisine" or "noise"
    f0_Hz: float
    f1_Hz: float
    amplitude: float            # peak base acceleration [m/s^2]
    duration_s: float
    size: float                 # the planted main parameter (nan when clean)
    zeta: float                 # the resonance's damping
    saturation_fraction: float  # of the peak command (saturation only)
    loop_gain: float            # the drive's actual gain over the design's
    top_sensitivity: float      # the top channel's over the base's
    accel_noise: float          # m/s^2 rms
    torque_noise: float         # N m rms (rig)
    coulomb_Nm: float           # residual friction (ode)
    friction_scale: float = 1.0          # friction: the rig's levels over the axis's
    static_ratio: float = 1.0            # friction: Ts / Tc (ode)
    stribeck_rad_per_s: float = 3.0      # friction: the Stribeck speed (ode)
    compensation_share: float = 0.0      # friction: the compensation's share of the law (0: viscous only)

    @property
    def friction_truth_Nm(self) -> float:
        """The midpoint of the Coulomb and static levels the case plants."""
        if self.route == "rig":
            f = axis("y").friction
            return self.friction_scale * 0.25 * (f.Tc_pos_Nm + f.Tc_neg_Nm + f.Ts_pos_Nm + f.Ts_neg_Nm)
        return 0.5 * self.coulomb_Nm * (1.0 + self.static_ratio)


def draw_cases(n: int, master_seed: int, extra_clean: int = 0) -> list[Case]:
    """``n`` cases whose causes are a shuffled balanced list, ``extra_clean`` more clean ones;
    each cause's cases alternate between the routes; everything else random."""
    rng = np.random.default_rng(master_seed)
    causes = [LOOP_CAUSES[i % len(LOOP_CAUSES)] for i in range(n)] + [None] * extra_clean
    rng.shuffle(causes)
    seen: dict = {}
    cases = []
    for cause in causes:
        j = seen[cause] = seen.get(cause, -1) + 1
        excitation = ("sweep", "multisine", "noise")[int(rng.integers(3))]
        f0 = float(rng.uniform(1.0, 3.0))
        # a mode and a latency show where the loop runs out of phase, above the isolation band:
        # the base must reach there (a broadband test); the others get either kind of test
        broad = cause in ("resonance", "time-delay") or rng.uniform() < 0.3
        f1 = float(rng.uniform(30.0, 50.0)) if broad else float(rng.uniform(10.0, 20.0))
        # a latency shows in the loop's response where it works hard: a low-level record leaves
        # it in the noise
        amplitude = float(rng.uniform(4.0, 8.0) if cause == "time-delay" else rng.uniform(2.0, 8.0))
        zeta = float(rng.uniform(0.02, 0.1))
        if cause == "resonance":
            size = rng.uniform(100.0, 150.0)
        elif cause == "time-delay":
            size = rng.uniform(0.25e-3, 0.4e-3)
        elif cause == "sensor-filter":
            size = rng.uniform(15.0, 40.0)
        elif cause == "command-saturation":
            size = math.nan      # the limit follows from the record's peak command
        else:
            size = math.nan
        route = ("rig", "ode")[j % 2]
        if cause == "time-delay" and route == "rig":
            size = 0.25e-3       # the virtual platform steps its latency by quarter milliseconds
        cases.append(Case(int(rng.integers(1 << 30)), cause, route, excitation, f0, f1,
                          amplitude, float(rng.uniform(6.0, 8.0)), float(size), zeta,
                          float(rng.uniform(0.4, 0.8)),
                          # the drive's gain: within the margin that the planted mode or latency
                          # leaves (a mode near 100 Hz needs a drive well below the design's gain)
                          float(rng.uniform(0.6, 0.75) if cause == "resonance" else
                                rng.uniform(0.9, 1.0) if cause == "time-delay" else
                                rng.uniform(0.85, 0.98) if cause == "sensor-filter" else rng.uniform(0.9, 1.08)),
                          float(rng.uniform(0.97, 1.03)), float(rng.uniform(0.005, 0.015)),
                          float(rng.uniform(0.0002, 0.0008)),
                          # a clean case is the design model's axis: viscous friction only
                          0.0 if cause is None else float(rng.uniform(0.0, 0.0006))))
    return cases


def draw_friction_cases(n: int, master_seed: int) -> list[Case]:
    """``n`` friction cases alternating between the routes, everything else random: the levels, the
    compensation (none, or a share of 0.5-1.0: a third of the cases each way at least), the test.

    The static level is drawn no higher than the inertial torque M r |a_b| the base exceeds for a
    tenth of the record: where the screw sticks nearly all the time the upper base rides with the
    lower one -- there is no isolation -- and the instants it breaks away are a matter of chance."""
    rng = np.random.default_rng(master_seed)
    shares = [0.0 if i % 3 == 0 else 1.0 for i in range(n)]
    rng.shuffle(shares)
    p = axis("y")
    f = p.friction
    static_mean = 0.5 * (f.Ts_pos_Nm + f.Ts_neg_Nm)
    cases = []
    for j in range(n):
        excitation = ("sweep", "multisine", "noise")[int(rng.integers(3))]
        f0 = float(rng.uniform(1.0, 3.0))
        # the platform's working band (the paper's 0-10 Hz): above it the friction's kicks, twice a cycle of
        # the base, drive the loop's lightly damped 33 Hz mode, and the record falls out of step with any
        # simulation of it
        f1 = float(rng.uniform(8.0, 12.0))
        share = float(rng.uniform(0.5, 1.0)) * shares[j]
        route = ("rig", "ode")[j % 2]
        case = Case(int(rng.integers(1 << 30)), "friction", route, excitation, f0, f1,
                    float(rng.uniform(3.0, 8.0)), float(rng.uniform(6.0, 8.0)), math.nan, 0.05, 0.0,
                    float(rng.uniform(0.9, 1.08)), float(rng.uniform(0.97, 1.03)),
                    float(rng.uniform(0.005, 0.015)), float(rng.uniform(0.0002, 0.0008)), math.nan,
                    static_ratio=float(rng.uniform(1.2, 1.6)), stribeck_rad_per_s=float(rng.uniform(2.0, 5.0)),
                    compensation_share=share)
        t = np.arange(0.5, case.duration_s, 1e-3)
        reach = p.moving_mass_kg * p.r_m_per_rad * float(np.quantile(np.abs(base_motion(case)(t)), 0.9))
        level = float(rng.uniform(0.5, 1.0))      # of the most the record allows, within the ranges
        if route == "rig":
            scale = min(1.3, max(0.5, level * reach / static_mean))
            case = replace(case, friction_scale=scale, coulomb_Nm=0.0)
        else:
            coulomb = min(0.08, max(0.02, level * reach / case.static_ratio))
            case = replace(case, coulomb_Nm=coulomb)
        cases.append(replace(case, size=case.friction_truth_Nm))
    return cases


def curve_compensation(friction: Friction, share: float):
    """The book's compensation of ``friction`` (``campaign.compensation_for`` for a law of one's own):
    ``share`` times the law, zero inside the dead band."""
    v0 = 0.5 * DEAD_BAND_RAD_PER_S

    def compensation(w: float) -> float:
        a = abs(w)
        if a <= v0:
            return 0.0
        return share * min((a - v0) / v0, 1.0) * compensation_torque(w, friction, v_band_rad_per_s=1e-3)
    return compensation


# --------------------------------------------------------------------------------------------
# the base excitation, a continuous function of time


def base_motion(case: Case):
    """a_b(t) [m/s^2]: the case's excitation faded in over 0.5 s (a half cosine)."""
    rng = np.random.default_rng(case.seed + 1)
    f0, f1, amp, dur = case.f0_Hz, case.f1_Hz, case.amplitude, case.duration_s
    if case.excitation == "sweep":
        k = (f1 - f0) / dur

        def shape(t):
            return np.sin(TAU * (f0 * t + 0.5 * k * t * t))
        peak = 1.0
    else:
        count = 12 if case.excitation == "multisine" else 150
        if case.excitation == "multisine":
            f = np.geomspace(f0, f1, count)
        else:
            f = rng.uniform(f0, f1, count)
        ph = rng.uniform(0, TAU, count)
        a = 1.0 / np.sqrt(count)

        def shape(t):
            t = np.atleast_1d(t)
            return a * np.sin(TAU * np.outer(t, f) + ph).sum(axis=1)
        probe = shape(np.linspace(0, dur, 4000))
        peak = float(np.max(np.abs(probe)))

    def a_b(t):
        t = np.asarray(t, dtype=float)
        ramp = 0.5 * (1 - np.cos(np.pi * np.clip(t / 0.5, 0, 1)))
        return amp / peak * ramp * np.reshape(shape(t.ravel()), t.shape)
    return a_b


# --------------------------------------------------------------------------------------------
# route 1: the lead's virtual platform


def _rig_record(case: Case, limit_Nm=None):
    p = axis("y")
    d = paper_design("y")
    c = p.c_Nms
    friction = Friction(0.0, 0.0, c, 0.0, 0.0, c, p.friction.vs_rad_per_s)   # a linear axis
    compensation = None
    if case.cause == "friction":
        f, k = p.friction, case.friction_scale
        friction = Friction(k * f.Tc_pos_Nm, k * f.Ts_pos_Nm, f.c_pos_Nms, k * f.Tc_neg_Nm, k * f.Ts_neg_Nm,
                            f.c_neg_Nms, f.vs_rad_per_s)
        if case.compensation_share:
            compensation = curve_compensation(friction, case.compensation_share)
    kw = {}
    if case.cause == "resonance":
        kw = dict(resonance_Hz=case.size, resonance_zeta=case.zeta)
    elif case.cause == "time-delay":
        kw = dict(extra_delay_s=case.size)
    elif case.cause == "sensor-filter":
        kw = dict(sensor_filter_Hz=case.size)
    if limit_Nm is not None:
        kw["torque_limit_Nm"] = limit_Nm
    hw = PlatformHardware(p, friction=friction, torque_noise_Nm=case.torque_noise,
                          sensors=Sensors(accel_noise_m_per_s2=case.accel_noise, conditioning=d.conditioning), **kw)
    rig_design = d.with_(mu_Nm_per_m_s2=case.loop_gain * d.mu_Nm_per_m_s2)
    run = VirtualPlatformAxis(hw, rig_design, compensation, seed=case.seed).run(case.duration_s, base=base_motion(case))
    return run.time, run.base, run.top, run.command


# --------------------------------------------------------------------------------------------
# route 2: equations of motion and analogue electronics, integrated here


class _OdePlatform:
    """The y axis, its accelerometers and its controller, integrated by RK4 at 4 kHz."""

    def __init__(self, case: Case, limit_Nm: float):
        self.case = case
        # RK4 at 2 kHz, at 4 kHz with a stiff sensor mount
        self.SUB = 4 if case.cause in ("resonance", "friction") else 2
        p = self.p = axis("y")
        d = self.d = paper_design("y")
        self.limit = limit_Nm
        r = p.r_m_per_rad
        Js, Jm = p.J_star_kgm2, p.J_motor_star_kgm2
        k, cb, cv = p.k_belt_Nm_per_rad, p.c_belt_Nms_per_rad, p.c_Nms
        self.r, self.Js, self.M = r, Js, p.moving_mass_kg
        cond = d.conditioning
        wh, wl = TAU * cond.highpass_Hz, TAU * cond.lowpass_Hz
        # states: 0 w, 1 w_m, 2 th, 3 th_m | top: 4 e, 5 e' (mount), 6 rc, 7 sk, 8 sk', 9 f, 10 f' |
        # base: 11 rc, 12 sk, 13 sk'
        n = 14
        A = np.zeros((n, n))
        # screw: Js w' = -cv w - cb (w - w_m) - k (th - th_m) - M r a_b - friction
        A[0, 0], A[0, 1], A[0, 2], A[0, 3] = -(cv + cb) / Js, cb / Js, -k / Js, k / Js
        # motor: Jm w_m' = T - cb (w_m - w) - k (th_m - th)
        A[1, 0], A[1, 1], A[1, 2], A[1, 3] = cb / Jm, -cb / Jm, k / Jm, -k / Jm
        A[2, 0] = A[3, 1] = 1.0
        self.A_plant = A[:4, :4].copy()
        self.bT = np.zeros(n)
        self.bT[1] = 1.0 / Jm
        self.bA = np.zeros(n)
        self.bA[0] = -self.M * r / Js
        self.bF = np.zeros(n)
        self.bF[0] = -1.0 / Js
        self.A = A
        self.wh, self.wl = wh, wl
        self.mount = (TAU * case.size, case.zeta) if case.cause == "resonance" else None
        self.extra = TAU * case.size if case.cause == "sensor-filter" else None
        self.n = n
        self.coulomb = case.coulomb_Nm
        if case.cause == "friction":
            self.static = case.static_ratio * case.coulomb_Nm
            self.vs = case.stribeck_rad_per_s
        else:
            self.static, self.vs = case.coulomb_Nm, 1.0

    def _rhs(self, x, T, ab):
        p = self.A @ x[:14]
        dx = p + self.bT * T + self.bA * ab
        fr = self._law(x[0]) * math.tanh(x[0] / (0.2 if self.case.cause == "friction" else 0.05))
        dx[0] -= fr / self.Js
        acc = dx[0]                       # screw's angular acceleration
        a_top = ab + self.r * acc
        # the accelerometer's mount: e = x_s - x_top, e'' = -a_top - 2 z w e' - w^2 e
        if self.mount is not None:
            w, z = self.mount
            dx[4] = x[5]
            dx[5] = -a_top - 2 * z * w * x[5] - w * w * x[4]
            a_s = -2 * z * w * x[5] - w * w * x[4]
        else:
            a_s = a_top
        # AC coupling (RC): rc' = -wh rc + a_s, output a_s - wh rc
        dx[6] = -self.wh * x[6] + a_s
        hp = a_s - self.wh * x[6]
        # Sallen-Key anti-alias: sk'' = wl^2 (hp - sk) - sqrt2 wl sk'
        dx[7] = x[8]
        dx[8] = self.wl ** 2 * (hp - x[7]) - math.sqrt(2) * self.wl * x[8]
        if self.extra is not None:
            wf = self.extra
            dx[9] = x[10]
            dx[10] = wf * wf * (x[7] - x[9]) - math.sqrt(2) * wf * x[10]
        dx[11] = -self.wh * x[11] + ab
        dx[12] = x[13]
        dx[13] = self.wl ** 2 * (ab - self.wh * x[11] - x[12]) - math.sqrt(2) * self.wl * x[13]
        return dx

    def _law(self, w):
        """The friction's level at speed w: Coulomb with an exponential Stribeck bump."""
        return self.coulomb + (self.static - self.coulomb) * math.exp(-abs(w) / self.vs)

    def _rk4(self, x, T, t, h, a_b):
        a0, a1, a2 = a_b(t), a_b(t + 0.5 * h), a_b(t + h)
        k1 = self._rhs(x, T, a0)
        k2 = self._rhs(x + 0.5 * h * k1, T, a1)
        k3 = self._rhs(x + 0.5 * h * k2, T, a1)
        k4 = self._rhs(x + h * k3, T, a2)
        return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)

    def _controller(self):
        """Difference equations of the design's controller at 1 kHz, coded here: the regulator
        (12) and the notch by Tustin with the transform pre-warped at the notch (as the design
        specifies), factor by factor; the derivative a backward difference through the design's
        first-order filter, as the controller's code does it."""
        d, dt = self.d, 1.0 / FS
        wn = TAU * d.notch_Hz
        c = wn / math.tan(wn * dt / 2)         # s = c (z - 1)/(z + 1), exact at the notch
        wz, wp = TAU * d.zero_Hz, TAU * d.pole_Hz
        mu = d.mu_Nm_per_m_s2 * self.case.loop_gain

        def tustin(num, den):
            """Bilinear map of a polynomial ratio in s (highest power first) with constant c."""
            order = max(len(num), len(den)) - 1
            num = np.r_[np.zeros(order + 1 - len(num)), num]
            den = np.r_[np.zeros(order + 1 - len(den)), den]
            def term(i):    # c^(n-i) (z - 1)^(n-i) (z + 1)^i, coefficients in z (highest first)
                out = np.array([c ** (order - i)])
                for _ in range(order - i):
                    out = np.polymul(out, [1.0, -1.0])
                for _ in range(i):
                    out = np.polymul(out, [1.0, 1.0])
                return out
            b = sum(num[i] * term(i) for i in range(order + 1))
            a = sum(den[i] * term(i) for i in range(order + 1))
            return b / a[0], a / a[0]

        b_ll, a_ll = tustin([mu / wz, mu], [1.0 / wp, 1.0])
        b_n, a_n = tustin([1.0, 2 * d.notch_depth * wn, wn ** 2], [1.0, 2 * d.notch_width * wn, wn ** 2])
        kp, kd = position_gains(d)
        a_f = math.exp(-TAU * d.derivative_filter_Hz * dt)
        b_d, a_d = np.array([kd * (1 - a_f) / dt, -kd * (1 - a_f) / dt]), np.array([1.0, -a_f])
        a_v = math.exp(-TAU * d.compensation_filter_Hz * dt)
        return (b_ll, a_ll), (b_n, a_n), kp, (b_d, a_d), a_v

    def run(self):
        case = self.case
        rng = np.random.default_rng(case.seed)
        n = int(round(case.duration_s * FS))
        dt = 1.0 / FS
        h = dt / self.SUB
        fine = 0.5 * h
        a_fine = base_motion(case)(np.arange(int(round(case.duration_s / fine)) + 2 * self.SUB + 4) * fine)

        def a_b(tt):
            # the base acceleration on a grid of half steps, linear between (the split steps fall between)
            q = tt / fine
            i = int(q)
            return a_fine[i] + (q - i) * (a_fine[i + 1] - a_fine[i])
        (b_ll, a_ll), (b_n, a_n), kp, (b_d, a_d), a_v = self._controller()
        z_ll = np.zeros(1)
        z_n = np.zeros(2)
        z_d = np.zeros(1)
        lsb = 100.0 / 2 ** 16
        count = TAU / 10000
        dac = 2 * self.limit / 2 ** 16
        cv = self.d.viscous_compensation * self.p.c_Nms / self.r
        # the torque applied: one sample of latency plus the planted delay (whole samples and a fraction)
        delay = 1.0 + (case.size * FS if case.cause == "time-delay" else 0.0)
        m_delay = int(math.floor(delay))
        frac = delay - m_delay
        queue = [0.0] * (m_delay + 2)
        x = np.zeros(self.n)
        xe_prev, v_f = 0.0, 0.0
        top, base, cmd = np.zeros(n), np.zeros(n), np.zeros(n)
        out_row = 9 if self.extra is not None else 7
        for k in range(n):
            t = k * dt
            top_m = round((x[out_row] + case.accel_noise * rng.standard_normal()) / lsb) * lsb
            base_m = round((x[12] + case.accel_noise * rng.standard_normal()) / lsb) * lsb
            xe = round(x[3] / count) * count * self.r
            y_ll, z_ll = signal.lfilter(b_ll, a_ll, [top_m], zi=z_ll)
            y_n, z_n = signal.lfilter(b_n, a_n, y_ll, zi=z_n)
            y_d, z_d = signal.lfilter(b_d, a_d, [-xe], zi=z_d)
            v = (xe - xe_prev) / dt if k else 0.0
            xe_prev = xe
            v_f = a_v * v_f + (1 - a_v) * v
            if case.cause == "friction" and case.compensation_share:
                # a share of the law and its viscous slope on the filtered speed, nothing in the dead band
                w_f = v_f / self.r
                comp = (case.compensation_share * (math.copysign(self._law(w_f), w_f) + self.p.c_Nms * w_f)
                        if abs(w_f) >= DEAD_BAND_RAD_PER_S else 0.0)
            else:
                comp = cv * v_f
            u = -float(y_n[0]) + kp * (-xe) + float(y_d[0]) + comp
            tq = round(min(max(u, -self.limit), self.limit) / dac) * dac
            top[k], base[k], cmd[k] = top_m, base_m, u
            queue.append(tq)
            new, old = queue[-1 - m_delay], queue[-2 - m_delay]
            # one sample of plant: the old torque for frac of it, then the new
            pieces = [(frac * dt, old), ((1 - frac) * dt, new)] if frac > 1e-9 else [(dt, new)]
            tt = t
            for span, T in pieces:
                steps = max(1, int(round(span / h)))
                hh = span / steps
                for _ in range(steps):
                    x = self._rk4(x, T, tt, hh, a_b)
                    tt += hh
            del queue[0]
        return np.arange(n) * dt, base, top, cmd


def _ode_record(case: Case, limit_Nm=None):
    limit = limit_Nm if limit_Nm is not None else axis("y").torque_max_Nm
    return _OdePlatform(case, limit).run()


def make_case_record(case: Case):
    """The record of ``case``; for a saturation, the limit is ``saturation_fraction`` of the peak
    command of the same run without it (the command as the route's controller computed it)."""
    route = _rig_record if case.route == "rig" else _ode_record
    limit = None
    if case.cause == "command-saturation":
        t, _, _, cmd = route(case)
        limit = case.saturation_fraction * float(np.max(np.abs(cmd[t >= 0.25])))
    t, base, top, _ = route(case, limit)
    rec = make_record("isolation", {"time [s]": np.round(t, 6), "base [m/s^2]": base,
                                    "top [m/s^2]": case.top_sensitivity * top},
                      title=f"planted case, {case.route} route", axis="y", design="paper", sample_rate_hz="1000")
    return rec, limit
