"""The second route of the ``isolation`` hidden-effect tests, written with numpy and scipy alone.

A lumped model of the platform's y axis from its equations of motion -- the screw and
motor inertias on the belt, a smooth (tanh) friction with an exponential Stribeck bump,
the moving mass carried by the screw as the inertial torque of the lower base's motion --
integrated by fourth-order Runge-Kutta together with the analogue electronics: the top
accelerometer on a spring-damper mount (a small mass), the AC coupling as an RC stage and
the anti-alias filters as Sallen-Key stages; sample-and-hold at 1 kHz, white noise and
16-bit steps, an encoder; the controller coded here as difference equations (the lead-lag
regulator and the notch each by its own bilinear transform, scipy.signal.bilinear); one
sample of latency and a planted delay's fraction of a sample integrated exactly (the step
split where the torque changes).  The parameters are the book's for the y axis and the
paper's design, written here as numbers: nothing of ``rigtools`` but the record writer is
used (tests/planted_isolation.py imports this module and writes the records).

The ``case`` the functions take is any object with the attributes of
``planted_isolation.Case`` (seed, cause, size, zeta, excitation, f0_Hz, f1_Hz, amplitude,
duration_s, loop_gain, accel_noise, coulomb_Nm, static_ratio, stribeck_rad_per_s,
compensation_share).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

TAU = 2 * math.pi
FS = 1000.0
#: the compensation's dead band [rad/s]
DEAD_BAND_RAD_PER_S = 0.5

# the y axis (Chapter 9's parameter set): 7.5 kg on a 20 mm lead, a 45 Hz belt damped by 2 %
MOVING_MASS_KG = 7.5
LEAD_M = 0.020
J_SCREW_KGM2 = 2.0e-5
J_MOTOR_KGM2 = 1.5e-5
BELT_HZ = 45.0
BELT_DAMPING = 0.02
C_NMS = 1.35e-3
FORCE_MAX_N = 500.0
# the accelerometers' conditioning: a 0.2 Hz AC coupling, a 2nd-order 60 Hz Butterworth
HIGHPASS_HZ = 0.2
LOWPASS_HZ = 60.0
# the paper's design: regulator gain, its pole and zero, the notch at the belt, the position loop, the filters
MU_NM_PER_M_S2 = 0.28
POLE_HZ = 2.0
ZERO_HZ = 20.0
NOTCH_DEPTH = 0.05
NOTCH_WIDTH = 0.5
POSITION_HZ = 2.0
POSITION_DAMPING = 1.1
DERIVATIVE_FILTER_HZ = 100.0
SPEED_FILTER_HZ = 10.0


def base_motion(case):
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


class OdePlatform:
    """The y axis, its accelerometers and its controller, integrated by RK4 at 2-4 kHz."""

    def __init__(self, case, limit_Nm: float):
        self.case = case
        # RK4 at 2 kHz, at 4 kHz with a stiff sensor mount
        self.SUB = 4 if case.cause in ("resonance", "friction") else 2
        self.limit = limit_Nm
        r = LEAD_M / TAU
        Js = J_SCREW_KGM2 + MOVING_MASS_KG * r * r           # the screw with the moving mass on its lead
        Jm = J_MOTOR_KGM2
        wb = TAU * BELT_HZ
        j_red = 1 / (1 / Js + 1 / Jm)
        k = wb * wb * j_red                                 # the belt's free-free mode at BELT_HZ
        cb = 2 * BELT_DAMPING * wb * j_red
        cv = C_NMS
        self.r, self.Js, self.M = r, Js, MOVING_MASS_KG
        wh, wl = TAU * HIGHPASS_HZ, TAU * LOWPASS_HZ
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
        """Difference equations of the paper's controller at 1 kHz: the lead-lag regulator (12) and the
        notch, each by its own bilinear transform pre-warped at the notch (scipy.signal.bilinear at the
        rate c / 2 that maps s = c (z - 1)/(z + 1)); the position PD placed on the rigid axis, its
        derivative a backward difference through a first-order filter."""
        dt = 1.0 / FS
        wn = TAU * BELT_HZ
        c = wn / math.tan(wn * dt / 2)         # s = c (z - 1)/(z + 1), exact at the notch
        wz, wp = TAU * ZERO_HZ, TAU * POLE_HZ
        mu = MU_NM_PER_M_S2 * self.case.loop_gain

        def tustin(num, den):
            b, a = signal.bilinear(num, den, fs=c / 2)
            return b / a[0], a / a[0]

        b_ll, a_ll = tustin([mu / wz, mu], [1.0 / wp, 1.0])
        b_n, a_n = tustin([1.0, 2 * NOTCH_DEPTH * wn, wn ** 2], [1.0, 2 * NOTCH_WIDTH * wn, wn ** 2])
        # the rigid axis J_tot/r x'' = u placed at POSITION_HZ with damping POSITION_DAMPING
        m_ax = (self.Js + J_MOTOR_KGM2) / self.r
        w = TAU * POSITION_HZ
        kp, kd = m_ax * w * w, m_ax * 2 * POSITION_DAMPING * w
        a_f = math.exp(-TAU * DERIVATIVE_FILTER_HZ * dt)
        b_d, a_d = np.array([kd * (1 - a_f) / dt, -kd * (1 - a_f) / dt]), np.array([1.0, -a_f])
        a_v = math.exp(-TAU * SPEED_FILTER_HZ * dt)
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
        cv = C_NMS / self.r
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
                comp = (case.compensation_share * (math.copysign(self._law(w_f), w_f) + C_NMS * w_f)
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


def ode_record(case, limit_Nm=None):
    """(time, base reading, top reading, command) of ``case`` on the ODE platform, its drive clipped at
    ``limit_Nm`` (default the axis's rated torque)."""
    limit = limit_Nm if limit_Nm is not None else FORCE_MAX_N * LEAD_M / TAU
    return OdePlatform(case, limit).run()
