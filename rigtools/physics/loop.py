"""The sampled digital loop: a continuous plant under a discrete controller.

One implementation of the platform's digital loop (paper Sections V.A-V.C), used
by the chapters' design model (:func:`rigtools.design.vibration.digital_loop`) and
by the ``isolation`` diagnosis, whose causes extend it.

What is modelled
----------------
* **The plant and its sensor**, continuous and sampled exactly: a plant with
  inputs ``[command torque T, base acceleration a, torque on the screw f]`` and
  outputs ``[measured acceleration, encoder travel, travel speed]``, its measured
  acceleration read through a strictly proper conditioning H_c (an anti-alias
  low-pass), optionally behind an extra sensor chain E (a mode under the
  accelerometer, :func:`mode_filter`; an extra low-pass, :func:`butterworth2`).
  The torques are held over each sample (zero-order hold), the base acceleration
  interpolated linearly (first-order hold); both through
  ``scipy.signal.cont2discrete`` (:func:`hold_integrals`).
* **The controller**: discrete SISO blocks (:class:`ControllerBlock`) on the
  sampled reading, the encoder or the base reading, each with a role: ``"loop"``
  (scaled by the loop gain g), ``"speed"`` (the compensation's speed, scaled by
  the viscous share; its output is c w_f) or none.
* **Latency**: the total command computed at sample k acts one latency later
  (``latency_s``, one controller sample), plus an optional extra delay; a fraction
  of a sample is held exactly (the interval's two parts).
* **Clipping**: the command clipped at +-limit (:meth:`DigitalLoop.simulate`).
* **The friction hook**: a Coulomb torque on the screw, held over each sample, with
  the stick rule of :func:`rigtools.physics.friction.stick_rule`, and a Coulomb
  compensation on the loop's own filtered encoder speed w_f, ramped over a band.

The friction the compensation leaves
------------------------------------
The screw's friction is the Stribeck law of :mod:`rigtools.physics.friction`; a
compensation adds rho T_f(w_f) to the command, w_f the encoder speed through a
first-order filter, so the residual T_f(w) - rho T_f(w_f) is (1 - rho) T_f while
the screw slides one way; from a reversal of the screw to the reversal of w_f (a
lag of atan(f/f_v) / (2 pi f), 15 ms at 5 Hz behind a 10 Hz filter) the friction
has flipped and the compensation has not, (1 + rho) Tc against the new motion;
at standstill the static friction holds the screw (the upper base then rides with
the lower one).  The loop's hook is that: one Coulomb level ``friction_Nm`` on
the screw (it stands for Coulomb and static friction: the screw crosses the
Stribeck region in a few milliseconds, and a breakaway above the sliding level
would make the simulation jump whenever a parameter moves a breakaway by a
sample, which least squares cannot follow) against a Coulomb compensation
``compensation_Nm`` clip(w_f / band) and the viscous part at ``viscous_share``.

Stepping: the linear loop is simulated by modal decomposition (one first-order
recursion a mode, :func:`scipy.signal.lfilter`); the clip and the friction are
stepped sample by sample only around their events and the modes jumped
(lam^j) across the samples between, which gives the plain recursion to rounding.
An unstable loop returns ``inf`` throughout: its record could not have been taken.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal

from rigtools.physics.friction import stick_rule

__all__ = ["LoopCauses", "SampledLoop", "ControllerBlock", "DigitalLoop", "base_acceleration", "hold_integrals", "series",
           "mode_filter", "butterworth2", "state_space"]

TAU = 2 * math.pi
#: samples a window looks ahead while the clip or the friction is jumped over
_CLIP_WINDOW = 64
_FRICTION_WINDOW = 96


@dataclass(frozen=True)
class LoopCauses:
    """What may differ from the design in the loop, in SI (None / 0: absent).

    Attributes
    ----------
    f_Hz, zeta : float
        A mode between the axis and the accelerometer, E(s) = (2 zeta w s + w^2) /
        (s^2 + 2 zeta w s + w^2) (None: none).
    fc_Hz : float
        An extra 2nd-order Butterworth low-pass in the reading (None: none).
    delay_s : float
        Latency beyond the design's one sample.
    limit_Nm : float
        The command's clip (None: none).
    friction_Nm : float
        Coulomb friction at the screw.
    compensation_Nm : float
        Coulomb compensation on the filtered encoder speed.
    viscous_share : float
        Share of the design's viscous compensation.
    """

    f_Hz: float | None = None
    zeta: float = 0.05
    fc_Hz: float | None = None
    delay_s: float = 0.0
    limit_Nm: float | None = None
    friction_Nm: float = 0.0
    compensation_Nm: float = 0.0
    viscous_share: float = 1.0


@dataclass(frozen=True)
class SampledLoop:
    """The sampled closed loop of :meth:`DigitalLoop.sampled`.

    ``X[k+1] = A X + B0 a[k] + B1 a[k+1] + Bb b[k] + Bw w[k] + Bf f[k]``,
    ``[top, u, v, w_f][k] = C X + Db b[k]``,

    a the base acceleration, b its reading, w a torque added to the command (held and
    delayed with it), f a torque on the screw held over the sample (friction, in the
    direction of positive travel), u the command, v the travel speed [m/s] and w_f the
    screw speed [rad/s] the compensation reads (the filtered encoder speed).

    Attributes
    ----------
    A, B0, B1, Bb, Bw, Bf : ndarray
        State matrix and input columns.
    C : ndarray
        Output rows (top, u, v, w_f).
    Db : ndarray
        Feedthrough of the base reading.
    """

    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    Bb: np.ndarray
    Bw: np.ndarray
    Bf: np.ndarray
    C: np.ndarray
    Db: np.ndarray


@dataclass(frozen=True)
class ControllerBlock:
    """One discrete SISO block of the controller.

    Attributes
    ----------
    ss : tuple of ndarray
        Its (A, B, C, D) at the loop's step.
    source : str
        What it reads: ``"top"`` (the sampled reading), ``"encoder"`` or ``"base"``
        (the base reading).
    sign : float
        Its sign in the command.
    role : str
        ``"loop"`` (scaled by the loop gain), ``"speed"`` (the compensation's speed,
        output c w_f, scaled by the viscous share) or ``""``.
    """

    ss: tuple
    source: str
    sign: float
    role: str = ""


def state_space(sys) -> tuple:
    """(A, B, C, D) of a python-control system as float arrays.

    Parameters
    ----------
    sys : LTI
        A python-control system.

    Returns
    -------
    tuple of ndarray
    """
    sys = ct.ss(sys)
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))


def series(first, second) -> tuple:
    """State space of ``second`` after ``first`` (SISO blocks as (A, B, C, D)).

    Parameters
    ----------
    first, second : tuple of ndarray
        The blocks.

    Returns
    -------
    tuple of ndarray
        (A, B, C, D), the first block's states first.
    """
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    B = np.vstack([B1, B2 @ D1])
    C = np.hstack([D2 @ C1, C2])
    return A, B, C, D2 @ D1


def mode_filter(f_Hz: float, zeta: float) -> tuple:
    """The absolute transmissibility of a base-excited mode, (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2).

    Parameters
    ----------
    f_Hz : float
        Its natural frequency.
    zeta : float
        Its damping ratio.

    Returns
    -------
    tuple of ndarray
        (A, B, C, D).
    """
    w = TAU * f_Hz
    return state_space(ct.tf([2 * zeta * w, w * w], [1.0, 2 * zeta * w, w * w]))


def butterworth2(fc_Hz: float) -> tuple:
    """A 2nd-order Butterworth low-pass at ``fc_Hz``.

    Parameters
    ----------
    fc_Hz : float
        Its corner.

    Returns
    -------
    tuple of ndarray
        (A, B, C, D).
    """
    w = TAU * fc_Hz
    return state_space(ct.tf([w * w], [1.0, math.sqrt(2.0) * w, w * w]))


def hold_integrals(A, B, h: float):
    """The exact sampling of x' = A x + B u over a step ``h``, by ``scipy.signal.cont2discrete``.

    Parameters
    ----------
    A, B : ndarray
        The continuous system.
    h : float
        The step.

    Returns
    -------
    Phi : ndarray
        e^{A h}.
    full : ndarray
        int_0^h e^{As} ds B, the input held over the step (zero-order hold).
    ramp : ndarray
        int_0^h e^{As} (h - s)/h ds B, the share of the step's end value of a
        linearly interpolated input (first-order hold): x[k+1] = Phi x + (full - ramp)
        u[k] + ramp u[k+1].
    """
    n, m = B.shape
    # foh with C = I gives D_d = the ramp integral and B_d = full - ramp + Phi ramp
    Phi, Bd, _, ramp, _ = signal.cont2discrete((A, B, np.eye(n), np.zeros((n, m))), h, method="foh")
    return Phi, Bd + ramp - Phi @ ramp, ramp


def _held(A, B, h):
    """int_0^h e^{As} ds B (zero-order hold)."""
    return signal.cont2discrete((A, B, np.zeros((1, A.shape[0])), np.zeros((1, B.shape[1]))), h,
                                method="zoh")[1]


class DigitalLoop:
    """A continuous plant under a digital controller at step ``dt``: see the module docstring.

    Parameters
    ----------
    plant : tuple of ndarray
        (A, B, C, D): inputs [command torque, base acceleration, torque on the screw],
        outputs [measured acceleration, encoder travel, travel speed]; the encoder and
        the speed without feedthrough.
    conditioning : tuple of ndarray
        The reading's conditioning H_c, strictly proper.
    blocks : sequence of ControllerBlock
        The controller.
    dt : float
        The controller's step [s].
    latency_s : float
        From a sample to the command's action (the design's one sample).
    r_m_per_rad : float
        The screw's travel per radian (the friction acts on w = v / r).
    speed_torque_Nms : float
        The "speed" blocks' output per rad/s of w_f (the viscous coefficient c).
    speed_share : float
        The design's share of the viscous compensation.
    band_rad_per_s : float
        The compensation's Coulomb torque ramps from zero to full over this speed.
    """

    def __init__(self, plant, conditioning, blocks, dt: float, latency_s: float, r_m_per_rad: float,
                 speed_torque_Nms: float, speed_share: float, band_rad_per_s: float = 0.5):
        A, B, C, D = (np.asarray(m, dtype=float) for m in plant)
        if np.any(np.abs(D[1:]) > 0):
            raise RuntimeError("DigitalLoop: the encoder and the speed are expected to have no feedthrough")
        self._plant = (A, B, C, D)
        self._cond = tuple(np.asarray(m, dtype=float) for m in conditioning)
        if abs(float(self._cond[3][0, 0])) > 1e-12:
            raise RuntimeError("DigitalLoop: the conditioning must be strictly proper (an anti-alias low-pass)")
        self._blocks = tuple(blocks)
        self.dt = float(dt)
        self.latency_s = float(latency_s)
        self.r_m_per_rad = float(r_m_per_rad)
        self._c = float(speed_torque_Nms)
        self._share = float(speed_share)
        self.band_rad_per_s = float(band_rad_per_s)

    # -- the linear closed loop as one sampled system ----------------------------------------

    def matrices(self, g: float, causes: LoopCauses):
        """The sampled closed loop without the friction's input.

        Parameters
        ----------
        g : float
            The loop gain over the design's.
        causes : LoopCauses
            What differs from the design.

        Returns
        -------
        tuple of ndarray
            (A, B0, B1, Bb, Bw, C, Db) of :class:`SampledLoop`, outputs [top, u, v].
        """
        s = self.sampled(g, causes)
        return s.A, s.B0, s.B1, s.Bb, s.Bw, s.C[:3], s.Db[:3]

    def sampled(self, g: float, causes: LoopCauses) -> SampledLoop:
        """The sampled closed loop with the friction's input and the compensation's speed.

        Parameters
        ----------
        g : float
            The loop gain over the design's.
        causes : LoopCauses
            What differs from the design.

        Returns
        -------
        SampledLoop
        """
        h = self.dt
        Ap, Bp, Cp, Dp = self._plant
        n_p = Ap.shape[0]
        E = None
        if causes.f_Hz:
            E = mode_filter(causes.f_Hz, causes.zeta)
        if causes.fc_Hz:
            E = butterworth2(causes.fc_Hz) if E is None else series(E, butterworth2(causes.fc_Hz))
        # continuous part: plant, E on the reading, then H_c: inputs [T, a, T_screw]
        As, Bs, Cs, Ds = self._cond if E is None else series(E, self._cond)
        n_s = As.shape[0]
        n = n_p + n_s
        A = np.zeros((n, n))
        A[:n_p, :n_p] = Ap
        A[n_p:, :n_p] = Bs @ Cp[[0]]
        A[n_p:, n_p:] = As
        B = np.zeros((n, 3))
        B[:n_p] = Bp
        B[n_p:] = Bs @ Dp[[0]]
        c_top = np.concatenate([Ds[0, 0] * Cp[0], Cs[0]])
        c_enc = np.concatenate([Cp[1], np.zeros(n_s)])
        c_speed = np.concatenate([Cp[2], np.zeros(n_s)])
        if np.sum(np.abs(Ds[0, 0] * Dp[0])) > 0:
            raise RuntimeError("DigitalLoop: the reading must not pass the torque or base directly")
        # delay from the command to the torque: the design's latency and the cause's
        total = (self.latency_s + causes.delay_s) / h
        m = int(math.floor(total + 1e-9))
        frac = total - m
        if frac < 1e-6:
            frac = 0.0
        Phi, G_full, G_ramp = hold_integrals(A, B, h)
        Ga0 = G_full[:, 1] - G_ramp[:, 1]
        Ga1 = G_ramp[:, 1]
        if frac:
            G_part = _held(A, B[:, [0]], (1.0 - frac) * h)
            Gt_new, Gt_old = G_part[:, 0], G_full[:, 0] - G_part[:, 0]
        else:
            Gt_new, Gt_old = G_full[:, 0], np.zeros(n)
        # controller: one state block per part
        n_k = sum(blk.ss[0].shape[0] for blk in self._blocks)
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
        i = n
        for blk in self._blocks:
            (Ak, Bk, Ck, Dk), source, sign, role = blk.ss, blk.source, blk.sign, blk.role
            gain = sign * (g if role == "loop" else self._share * causes.viscous_share if role == "speed" else 1.0)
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
                # the block's output is c w_f
                to_w = sign / self._c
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
        """Largest |eigenvalue| of the sampled linear loop (< 1: stable).

        Parameters
        ----------
        g : float
            The loop gain over the design's.
        causes : LoopCauses
            What differs from the design.

        Returns
        -------
        float
        """
        return float(np.max(np.abs(np.linalg.eigvals(self.matrices(g, causes)[0]))))

    @staticmethod
    def modes(s: SampledLoop):
        """The eigen-decomposition (lam, V, V^-1) of a sampled loop, or None if it is unstable.

        Parameters
        ----------
        s : SampledLoop
            The loop.

        Returns
        -------
        tuple or None
        """
        lam, V = np.linalg.eig(s.A)
        if np.max(np.abs(lam)) >= 1.0:
            return None
        return lam, V, np.linalg.inv(V)

    def simulate(self, a, b, g: float = 1.0, causes: LoopCauses = LoopCauses(), torques=None,
                 with_torques: bool = False, cache: dict | None = None):
        """Top reading, torque command and travel speed of the loop from rest.

        Parameters
        ----------
        a : array_like
            The base acceleration.
        b : array_like
            The base reading (feedforward).
        g : float
            The loop gain over the design's.
        causes : LoopCauses
            What differs from the design; with friction the loop is stepped through it.
        torques : (array_like, array_like), optional
            The friction's torque on the screw and the compensation's (and the clip's) on
            the command, held as given inputs of the linear loop (the friction's own
            parameters in ``causes`` are then not used).
        with_torques : bool
            Also return those torques, sample by sample.
        cache : dict, optional
            Where the linear loop is kept while only the friction's levels move (a
            record's memo: a search over those levels finds it there).

        Returns
        -------
        ndarray or tuple
            Rows (top, u, v) of a (3, n) array (``inf`` throughout if the loop is
            unstable); with ``with_torques``, also the two torques.
        """
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        friction = torques is None and (causes.friction_Nm > 0 or causes.compensation_Nm > 0)
        key = None
        if friction and cache is not None:
            key = ("linear", float(g), causes.f_Hz, causes.zeta, causes.fc_Hz, causes.delay_s, causes.limit_Nm,
                   causes.viscous_share, a.size)
            hit = cache.get(key)
            if hit is not None:
                y, f, w = self._friction(*hit, causes)
                return (y[:3], f, w) if with_torques else y[:3]
        s = self.sampled(g, causes)
        modes = self.modes(s)
        if modes is None:
            y = np.full((3, a.size), np.inf)
            return (y, np.zeros(a.size), np.zeros(a.size)) if with_torques else y
        a_next = np.concatenate([a[1:], a[-1:]])
        Bs, inputs = (s.B0, s.B1, s.Bb), (a, a_next, b)
        if torques is not None:
            f, w = (np.asarray(t, dtype=float)[:a.size] for t in torques)
            return self.linear(modes, Bs + (s.Bf, s.Bw), inputs + (f, w), s.C[:3], s.Db[:3], b)
        if friction:
            y = self.linear(modes, Bs, inputs, s.C, s.Db, b)
            if key is not None:
                cache[key] = (*modes, s, y)
            y, f, w = self._friction(*modes, s, y, causes)
            return (y[:3], f, w) if with_torques else y[:3]
        y = self.linear(modes, Bs, inputs, s.C[:3], s.Db[:3], b)
        if causes.limit_Nm is not None:
            y = self._saturate(*modes, s.Bw, s.C[:3], y, causes.limit_Nm)
        return (y, np.zeros(a.size), np.zeros(a.size)) if with_torques else y

    @staticmethod
    def _pairs(lam):
        """Modes to run (one of each conjugate pair) and their weights (2 for a pair)."""
        scale = np.maximum(1.0, np.abs(lam))
        keep = np.imag(lam) >= -1e-12 * scale
        weight = np.where(np.abs(np.imag(lam)) > 1e-12 * scale, 2.0, 1.0)
        return np.flatnonzero(keep), weight

    def linear(self, modes, Bs, inputs, C, Db, b) -> np.ndarray:
        """Outputs of the linear loop from rest by modal decomposition (one recursion a mode).

        Parameters
        ----------
        modes : tuple
            :meth:`modes` of the loop.
        Bs : sequence of ndarray
            Input columns.
        inputs : sequence of ndarray
            The inputs, one per column.
        C, Db : ndarray
            Output rows and the base reading's feedthrough.
        b : ndarray
            The base reading.

        Returns
        -------
        ndarray
            One row per output row.
        """
        lam, V, Vi = modes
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
        """Outputs with the command clipped at +-limit: the clipped excess w[k] = clip(u[k]) - u[k]
        carried in modal coordinates, stepped only where the command exceeds the limit."""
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
        window = _CLIP_WINDOW
        powers = lam_k[None, :] ** np.arange(window + 1)[:, None]     # lam^j, j = 0..window
        k = 0
        while k < n:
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
            while k < n:
                uk = u_lin[k] + float(np.real(cu @ dz))
                if -limit <= uk <= limit:
                    break
                wk = (limit if uk > 0 else -limit) - uk
                w[k] = wk
                dz = lam_k * dz + qw * wk
                k += 1
        y = y_lin.copy()
        Cm = C @ V
        for i in idx:
            z = signal.lfilter([0.0, 1.0], [1.0, -lam[i]], (Vi[i] @ Bw) * w)
            y += weight[i] * np.real(np.outer(Cm[:, i], z))
        return y

    def _friction(self, lam, V, Vi, s: SampledLoop, y_lin, causes: LoopCauses):
        """Outputs [top, u, v, w_f] with the friction at the screw and the compensation's
        Coulomb torque (and the clip, if a limit is given), sample by sample.

        The friction torque f[k] on the screw is held over sample k; the drive D (every other
        torque, in the friction's units) is taken as constant over the sample, so that the
        speed at k + 1 is v[k] + g (D + f).  Sliding one way (sign s), f = -s Tc; if the speed
        would reach zero within the sample (at the fraction alpha), the stick rule decides the
        rest of it: held (f = -alpha s Tc - (1 - alpha) D, the speed zero at k + 1) or sliding
        back (f = s Tc (1 - 2 alpha)); stuck, the stick rule holds it or breaks it away against
        -sign(D) Tc.  Every branch meets its neighbours where they border, so the outputs are
        continuous in Tc.  The compensation adds Tk clip(w_f / band) to the command.

        Between events (a reversal of the screw, of the compensation's speed, the clip) both
        torques are constant and the loop's modes are jumped ahead by windows (lam^j).
        """
        n = y_lin.shape[1]
        r = self.r_m_per_rad
        Tc, Tk, band = float(causes.friction_Nm), float(causes.compensation_Nm), self.band_rad_per_s
        limit = causes.limit_Nm
        idx, weight = self._pairs(lam)
        lk = lam[idx]
        Cm = (s.C @ V)[:, idx] * weight[idx]
        c_u, c_v, c_w = Cm[1], Cm[2] / r, Cm[3]
        qf, qw = (Vi @ s.Bf)[idx], (Vi @ s.Bw)[idx]
        gf = float(np.real(c_v @ qf))
        c_vl, g_w = c_v * lk, float(np.real(c_v @ qw))     # the speed one sample ahead
        if not gf > 0:
            raise RuntimeError("DigitalLoop: a torque on the screw must speed it up")
        J = _FRICTION_WINDOW
        pad = np.full(J + 2, np.nan)
        v_lin, w_lin, u_lin = (np.concatenate([row, pad]) for row in (y_lin[2] / r, y_lin[3], y_lin[1]))
        f = np.zeros(n)
        w = np.zeros(n)
        dz = np.zeros(lk.size, dtype=complex)
        P = lk[None, :] ** np.arange(J + 2)[:, None]                 # lam^j, j = 0 .. J + 1
        Sg = (1.0 - P) / (1.0 - lk)[None, :]                         # sum_{i<j} lam^i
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
                stuck, fk = stick_rule(-D, Tc)
            else:
                sg = 1.0 if v_k > 0 else -1.0
                acc = D - sg * Tc
                if sg * (v_k + gf * acc) > 0:
                    fk = -sg * Tc
                else:
                    alpha = v_k / (-gf * acc)
                    holds, held = stick_rule(-D, Tc)
                    if holds:
                        fk, stuck = -alpha * sg * Tc + (1.0 - alpha) * held, True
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


def base_acceleration(b, dt: float, cond, leak_Hz: float = 0.002) -> np.ndarray:
    """The base's acceleration from its conditioned reading ``b``: the conditioning H_c undone.

    The anti-alias low-pass is undone by its denominator polynomial applied as central
    differences (exact to (w dt)^2 / 6 in the band; no gain at the Nyquist frequency), the
    AC coupling by a leaky integration, (s + w_h) / (s + w_leak), whose corner ``leak_Hz``
    keeps a converter offset from running away.

    Parameters
    ----------
    b : array_like
        The conditioned reading [m/s^2].
    dt : float
        Its sample interval [s].
    cond : Conditioning
        The conditioning (:class:`rigtools.physics.conditioning.Conditioning`).
    leak_Hz : float
        The leaky integration's corner.

    Returns
    -------
    ndarray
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
