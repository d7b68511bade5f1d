"""Virtual friction tests on one platform axis: constant-velocity runs and breakaway ramps.

What is simulated (none of it is the book's friction model, which is a static curve):

* the axis: the two-inertia model of eq. (8) (:func:`rigtools.physics.axis.matrices`,
  motor and screw coupled by the belt), stepped exactly over 0.25 ms (zero-order hold,
  :func:`scipy.signal.cont2discrete`), every run of a test in parallel;
* friction at the screw: the direction-dependent Stribeck law of the axis
  (:class:`rigtools.physics.friction.Friction`, :func:`~rigtools.physics.friction.stribeck_level`,
  or one given), times a factor that
  grows along the stroke away from the point where guides and screw are in line
  (:class:`Misalignment`, a V shape the book's models do not have), times a random
  run-to-run factor (temperature, lubricant film); at rest a Karnopp stick-slip rule
  (:func:`rigtools.physics.friction.stick_rule`): the screw sticks while the torque that
  would hold it is within the static level;
* the motor: cogging (6 and 12 periods per revolution) and a torque ripple
  proportional to the torque; the drive reports its measured current as a torque, with
  noise, an optional offset and 12-bit quantisation over the torque limit;
* the encoder on the motor, 10000 counts per revolution (the virtual platform's,
  :class:`rigtools.virtual_rig.platform.Sensors`);
* the tests' controllers at 1 kHz: for constant velocity, a PI speed loop on the encoder
  (proportional on the filtered encoder speed, integral on the angle error, an
  acceleration feed-forward) that ramps to the set speed, settles, and holds it over a
  window of whole ripple periods centred on the middle of the stroke; for breakaway, an
  open-loop torque ramp from rest that stops when the encoder speed over 10 ms exceeds
  1 rad/s (the belt winds up before the screw moves, so the first counts are not yet motion).

A constant-velocity record holds, per run, the mean encoder speed and the mean torque
reading over the window: an ``axis-friction`` record (DESIGN section 4).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.signal import cont2discrete

from rigtools.physics.axis import AxisParameters, matrices
from rigtools.physics.friction import Friction, stick_rule, stribeck_level
from rigtools.records import Record, make_record
from rigtools.rigs.platform import ENCODER_COUNTS_PER_REV, SAMPLE_RATE_HZ, axis

__all__ = ["DEFAULT_SPEEDS", "Misalignment", "BreakawayRun", "ConstantVelocityRuns",
           "FrictionTestRig", "FRICTION_X_RIG", "FRICTION_CLEAN_RIG", "FRICTION_OFFSET_RIG"]

TAU = 2 * math.pi
#: The motor encoder of the virtual platform (rigtools.virtual_rig.platform.Sensors).
N_SUB = 4
#: The set speeds of the book's constant-velocity test, per direction [rad/s].
DEFAULT_SPEEDS = (0.5, 0.8, 1.2, 1.8, 2.5, 3.5, 4.5, 6.0, 8.0, 11.0, 15.0, 20.0, 30.0, 45.0, 60.0, 80.0,
                  100.0, 125.0, 150.0)
_RIPPLE_PERIOD_RAD = TAU / 6          # the longest period of cogging and ripple on the motor angle


@dataclass(frozen=True)
class Misalignment:
    """Guides and screw out of line: the friction grows along the stroke away from where they cross.

    ``factor = 1 + gain |x - x_a| / stroke``.

    Parameters
    ----------
    aligned_at_m : float
        Where guides and screw are in line, x_a [m].
    gain : float
        The friction's rise per stroke away from there.
    """

    aligned_at_m: float = -0.03
    gain: float = 0.08

    def factor(self, x_m, stroke_m: float):
        """The factor on the friction at positions ``x_m``.

        Parameters
        ----------
        x_m : array_like
            Positions [m].
        stroke_m : float
            The stroke either side of the centre [m].

        Returns
        -------
        ndarray
        """
        return 1.0 + self.gain * np.abs(np.asarray(x_m, dtype=float) - self.aligned_at_m) / stroke_m


@dataclass(frozen=True)
class BreakawayRun:
    """One breakaway test: what the rig records, and the truth for the tests of the book.

    Parameters
    ----------
    time_s, torque_Nm, motor_angle_rad : ndarray
        The samples: time, the drive's torque reading, the encoder in rad.
    position_m : float
        Where on the stroke.
    direction : int
        +1 or -1.
    static_Nm : float
        The static level of this run (the truth).
    """

    time_s: np.ndarray
    torque_Nm: np.ndarray          # the drive's torque reading
    motor_angle_rad: np.ndarray    # the encoder, in rad
    position_m: float              # where on the stroke
    direction: int
    static_Nm: float               # the static level of this run (truth)


@dataclass(frozen=True)
class ConstantVelocityRuns:
    """Per run: set speed, mean encoder speed and mean torque reading over the window, the
    window's span along the stroke, and (truths the rig knows, a laboratory would not) the run's
    friction factor, whether the screw stuck during the window and the rms of the screw's speed
    over it relative to the set speed.

    Parameters
    ----------
    set_speed, v, T : ndarray
        Set speed, mean encoder speed [rad/s] and mean torque reading [N m] of each run.
    window_m : ndarray
        (runs, 2): the window's start and end position.
    run_factor : ndarray
        The run's friction factor.
    stick_slip : ndarray
        Whether the screw stuck during the window.
    screw_speed_spread : ndarray
        The rms deviation of the screw's speed over the set speed.
    """

    set_speed: np.ndarray
    v: np.ndarray
    T: np.ndarray
    window_m: np.ndarray           # (runs, 2): window start and end position
    run_factor: np.ndarray
    stick_slip: np.ndarray         # bool: the screw stuck during the window
    screw_speed_spread: np.ndarray # rms deviation of the screw's speed / the set speed


@dataclass(frozen=True)
class FrictionTestRig:
    """A platform axis set up for friction tests (see the module docstring).

    Parameters
    ----------
    axis : AxisParameters
        The axis.
    friction : Friction or None
        The friction law (None: the axis's own).
    delta : float
        Its Stribeck exponent.
    misalignment : Misalignment
        The friction's rise along the stroke.
    torque_offset_Nm, torque_noise_Nm : float
        The torque reading's offset and noise.
    cogging_Nm, ripple_fraction : float
        The motor's cogging torque and torque ripple.
    run_to_run : float
        The friction's relative scatter from run to run.
    speed_bandwidth_Hz, acceleration_rad_per_s2 : float
        The speed loop's bandwidth and the ramp's acceleration.
    settle_s, settle_rad, window_s : float
        Settling time and angle before the window, and the window's length.
    seed : int
        The seed of the rig's noise.
    """

    axis: AxisParameters = field(default_factory=lambda: axis("x"))
    friction: Friction | None = None        # None: the axis's own
    delta: float = 2.0
    misalignment: Misalignment = field(default_factory=Misalignment)
    torque_offset_Nm: float = 0.0
    torque_noise_Nm: float = 0.003
    cogging_Nm: float = 0.004
    ripple_fraction: float = 0.02
    run_to_run: float = 0.01
    speed_bandwidth_Hz: float = 15.0
    acceleration_rad_per_s2: float = 3000.0
    settle_s: float = 0.12
    settle_rad: float = 0.5
    window_s: float = 0.4
    seed: int = 0

    def with_(self, **changes) -> "FrictionTestRig":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values.

        Returns
        -------
        FrictionTestRig
        """
        return replace(self, **changes)

    @property
    def friction_law(self) -> Friction:
        """The friction the rig simulates."""
        return self.axis.friction if self.friction is None else self.friction

    # -- the plant --------------------------------------------------------------------
    def _plant(self, h):
        p = self.axis
        M, C, K = matrices(p)
        C = C.copy()
        C[0, 0] -= p.c_Nms              # the viscous part is in the friction law
        Mi = np.linalg.inv(M)
        A = np.block([[-Mi @ C, -Mi @ K], [np.eye(2), np.zeros((2, 2))]])
        B = np.zeros((4, 2))
        B[:2] = Mi @ np.array([[0.0, 1.0], [1.0, 0.0]])   # inputs [T_m, T_d]: T_m on the motor
        Phi, G, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 2))), h, method="zoh")
        return Phi, G[:, 0], G[:, 1]

    def _sliding(self, w, tc, ts, c, vs):
        return np.sign(w) * stribeck_level(w, tc, ts, vs, self.delta) + c * w

    def _simulate(self, n_ticks, x0_m, run_factor, command, rng):
        """Step every run for ``n_ticks`` controller samples; ``command(k, theta_enc)`` gives the
        torque commands.  Returns, per run and tick, the encoder angle, the torque reading, whether
        the screw stuck and the screw's speed."""
        p = self.axis
        f = self.friction_law
        n = x0_m.size
        dt = 1.0 / SAMPLE_RATE_HZ
        h = dt / N_SUB
        Phi, Gm, Gd = self._plant(h)
        g = Gd[0]
        r = p.r_m_per_rad
        count = TAU / ENCODER_COUNTS_PER_REV
        lsb = 2 * p.torque_max_Nm / 2 ** 12
        ph = rng.uniform(0, TAU, 3)
        X = np.zeros((n, 4))
        X[:, 3] = rng.uniform(0, TAU, n)      # the motor's angle at rest: where the cogging is
        # at rest the belt carries the cogging torque (the screw sticks against it)
        cog0 = self.cogging_Nm * (np.sin(6 * X[:, 3] + ph[1]) + 0.5 * np.sin(12 * X[:, 3] + ph[2]))
        X[:, 2] = X[:, 3] - cog0 / p.k_belt_Nm_per_rad
        th_s0 = X[:, 2].copy()
        stuck = np.ones(n, bool)
        enc = np.zeros((n, n_ticks))
        reading = np.zeros((n, n_ticks))
        stuck_log = np.zeros((n, n_ticks), bool)
        screw = np.zeros((n, n_ticks))
        noise = rng.normal(0.0, self.torque_noise_Nm, (n_ticks, n))
        tcp, tsp, cp = f.Tc_pos_Nm, f.Ts_pos_Nm, f.c_pos_Nms
        tcn, tsn, cn = f.Tc_neg_Nm, f.Ts_neg_Nm, f.c_neg_Nms
        vs = f.vs_rad_per_s
        for k in range(n_ticks):
            th_enc = np.floor(X[:, 3] / count) * count
            enc[:, k] = th_enc
            t_cmd = np.clip(command(k, th_enc), -p.torque_max_Nm, p.torque_max_Nm)
            reading[:, k] = np.round((t_cmd + self.torque_offset_Nm + noise[k]) / lsb) * lsb
            for _ in range(N_SUB):
                thm = X[:, 3]
                t_m = (t_cmd * (1.0 + self.ripple_fraction * np.sin(6 * thm + ph[0]))
                       + self.cogging_Nm * (np.sin(6 * thm + ph[1]) + 0.5 * np.sin(12 * thm + ph[2])))
                x_pos = x0_m + r * (X[:, 2] - th_s0)
                level = run_factor * self.misalignment.factor(x_pos, p.stroke_m)
                Xf = X @ Phi.T + np.outer(t_m, Gm)          # the step without friction
                w = X[:, 0]
                # sliding friction at the present speed
                pos = w > 0
                t_f = level * self._sliding(w, np.where(pos, tcp, tcn), np.where(pos, tsp, tsn),
                                            np.where(pos, cp, cn), vs)
                td = -t_f
                need = -Xf[:, 0] / g                        # the torque that would hold the screw
                toward = np.where(stuck, Xf[:, 0], w)
                ts_lim = level * np.where(toward > 0, tsp, tsn)
                reverses = ~stuck & ((Xf[:, 0] + g * td) * w < 0)
                check = stuck | reverses
                can_hold, held = stick_rule(need, ts_lim)
                holds = check & can_hold
                # held, or breaking away from rest against the static level; else sliding
                td = np.where(holds | (stuck & ~can_hold), held, td)
                stuck = holds
                X = Xf + np.outer(td, Gd)
                X[stuck, 0] = 0.0
                stuck_log[:, k] |= stuck
            screw[:, k] = X[:, 0]
        return enc, reading, stuck_log, screw

    # -- constant-velocity test (Fig. 5) ----------------------------------------------
    def _plan(self, speeds):
        p = self.axis
        r = p.r_m_per_rad
        v = np.abs(speeds)
        a = self.acceleration_rad_per_s2
        d_acc = v ** 2 / (2 * a)
        # settle for a time (the speed loop) and for an angle (the belt winds up by Ts / k_belt
        # before the screw follows, 0.1 rad on the x axis)
        t_set = np.maximum(self.settle_s, self.settle_rad / np.maximum(v, 1e-12))
        d_set = v * t_set
        half_stroke = (p.stroke_m - 0.005) / r
        d_w = np.ceil(np.maximum(v * self.window_s, _RIPPLE_PERIOD_RAD) / _RIPPLE_PERIOD_RAD) * _RIPPLE_PERIOD_RAD
        d_max = 2 * half_stroke - 2 * (d_acc + d_set)
        d_w = np.where(d_w > d_max, np.floor(d_max / _RIPPLE_PERIOD_RAD) * _RIPPLE_PERIOD_RAD, d_w)
        if np.any(d_w < _RIPPLE_PERIOD_RAD):
            bad = float(v[d_w < _RIPPLE_PERIOD_RAD].min())
            raise ValueError(f"constant-velocity test: {bad:g} rad/s is too fast for the stroke of "
                             f"+-{1e3 * p.stroke_m:g} mm (accelerating and settling leave no window)")
        start = d_acc + d_set + d_w / 2           # screw angle before the centre where the run begins
        t_acc = v / a
        t0 = t_acc + t_set                        # time the window begins
        return start, t_acc, t0, d_w / np.maximum(v, 1e-12)

    def constant_velocity_runs(self, speeds) -> ConstantVelocityRuns:
        """Run one constant-velocity test at each signed set speed [rad/s] (see the module docstring)."""
        speeds = np.asarray(speeds, dtype=float).ravel()
        if speeds.size == 0 or not np.all(np.isfinite(speeds)) or np.any(speeds == 0):
            raise ValueError("constant-velocity test: the set speeds must be finite and non-zero")
        p = self.axis
        r = p.r_m_per_rad
        rng = np.random.default_rng(self.seed)
        start, t_acc, t0, tw = self._plan(speeds)
        sgn = np.sign(speeds)
        x0 = -sgn * start * r
        dt = 1.0 / SAMPLE_RATE_HZ
        i0 = np.ceil(t0 / dt).astype(int)
        nw = np.maximum(1, np.round(tw / dt).astype(int))
        n_ticks = int(np.max(i0 + nw)) + 2
        run_factor = 1.0 + self.run_to_run * rng.standard_normal(speeds.size)
        wc = TAU * self.speed_bandwidth_Hz
        J = p.J_total_kgm2
        kp, ki = J * wc, J * wc * wc / 3.0
        a_v = math.exp(-TAU * 300.0 * dt)        # the encoder speed's 300 Hz filter
        a = self.acceleration_rad_per_s2
        state = {"prev": None, "wf": np.zeros(speeds.size), "th0": None}

        def command(k, th_enc):
            t = k * dt
            if state["prev"] is None:
                state["prev"] = th_enc.copy()
                state["th0"] = th_enc.copy()
            w_raw = (th_enc - state["prev"]) / dt
            state["prev"] = th_enc
            state["wf"] = a_v * state["wf"] + (1 - a_v) * w_raw
            accel = t < t_acc
            w_ref = sgn * np.where(accel, a * t, np.abs(speeds))
            th_ref = state["th0"] + sgn * np.where(accel, 0.5 * a * t * t, 0.5 * a * t_acc ** 2 + np.abs(speeds) * (t - t_acc))
            alpha = np.where(accel, sgn * a, 0.0)
            return kp * (w_ref - state["wf"]) + ki * (th_ref - th_enc) + J * alpha

        enc, reading, stuck, screw = self._simulate(n_ticks, x0, run_factor, command, rng)
        rows = np.arange(speeds.size)
        v = (enc[rows, i0 + nw] - enc[rows, i0]) / (nw * dt)
        T = np.array([reading[i, i0[i]:i0[i] + nw[i]].mean() for i in rows])
        slip = np.array([stuck[i, i0[i]:i0[i] + nw[i]].any() for i in rows])
        spread = np.array([np.std(screw[i, i0[i]:i0[i] + nw[i]]) / abs(speeds[i]) for i in rows])
        # the window's span along the stroke (centred on the middle by construction)
        half = 0.5 * np.abs(speeds) * nw * dt * r
        win = np.column_stack([-half, half])
        return ConstantVelocityRuns(speeds, v, T, win, run_factor, slip, spread)

    def constant_velocity_test(self, speeds=None, repeats: int = 1, title: str = "constant-velocity friction test",
                               **metadata) -> Record:
        """An ``axis-friction`` record: mean speed and torque per run, at the set speeds
        (``DEFAULT_SPEEDS`` in both directions if None), each repeated ``repeats`` times."""
        if speeds is None:
            base = np.array(DEFAULT_SPEEDS)
            speeds = np.concatenate([-base[::-1], base])
        speeds = np.tile(np.asarray(speeds, dtype=float).ravel(), int(repeats))
        runs = self.constant_velocity_runs(speeds)
        order = np.argsort(runs.v, kind="stable")
        return make_record("axis-friction", {"v [rad/s]": np.round(runs.v[order], 4),
                                             "T [N m]": np.round(runs.T[order], 5)},
                           title=title, axis=self.axis.name,
                           source=f"virtual friction rig (rigtools.virtual_rig.platform_friction), seed {self.seed}",
                           **metadata)

    # -- breakaway test (Fig. 4) --------------------------------------------------------
    def breakaway_runs(self, positions_m, directions=(1, -1), ramp_Nm_per_s: float = 0.2,
                       threshold_rad_per_s: float = 1.0, after_s: float = 0.05,
                       repeats: int = 1) -> list[BreakawayRun]:
        """One torque ramp from rest at each (position, direction) pair, ``repeats`` times (each at
        another motor angle, so another cogging torque): the axis sits at the position, the
        torque rises at ``ramp_Nm_per_s`` until the encoder speed over 10 ms exceeds
        ``threshold_rad_per_s``, then drops to zero; recorded until ``after_s`` later.  Runs are
        ordered by position, then direction, then repeat."""
        if int(repeats) < 1:
            raise ValueError("breakaway test: repeats must be at least 1")
        pos = np.repeat(np.asarray(positions_m, dtype=float).ravel(), int(repeats))
        dirs = np.asarray(directions, dtype=int).ravel()
        if not np.all(np.isin(dirs, (1, -1))):
            raise ValueError("breakaway test: directions must be +1 or -1")
        if np.any(np.abs(pos) > self.axis.stroke_m):
            raise ValueError(f"breakaway test: positions must lie within +-{self.axis.stroke_m} m")
        if not ramp_Nm_per_s > 0:
            raise ValueError("breakaway test: the ramp must be positive")
        xx, dd = np.meshgrid(np.asarray(positions_m, dtype=float).ravel(), dirs, indexing="ij")
        xx = np.repeat(xx.ravel(), int(repeats))
        dd = np.repeat(dd.ravel(), int(repeats))
        rng = np.random.default_rng(self.seed + 1)
        run_factor = 1.0 + self.run_to_run * rng.standard_normal(xx.size)
        f = self.friction_law
        level = run_factor * self.misalignment.factor(xx, self.axis.stroke_m)
        static = level * np.where(dd > 0, f.Ts_pos_Nm, f.Ts_neg_Nm)
        dt = 1.0 / SAMPLE_RATE_HZ
        n_ticks = int(np.ceil((1.3 * (np.max(static) + 0.02) / ramp_Nm_per_s + after_s) / dt)) + 10
        nwin = int(round(0.01 / dt))
        hist = []
        stop = np.full(xx.size, -1)

        def command(k, th_enc):
            hist.append(th_enc.copy())
            if k >= nwin:
                speed = (th_enc - hist[k - nwin]) / (nwin * dt)
                newly = (stop < 0) & (np.abs(speed) > threshold_rad_per_s)
                stop[newly] = k
            ramping = stop < 0
            return np.where(ramping, dd * ramp_Nm_per_s * k * dt, 0.0)

        enc, reading, _, _ = self._simulate(n_ticks, xx, run_factor, command, rng)
        t = np.arange(n_ticks) * dt
        out = []
        for i in range(xx.size):
            end = n_ticks if stop[i] < 0 else min(n_ticks, stop[i] + int(round(after_s / dt)))
            out.append(BreakawayRun(t[:end], reading[i, :end], enc[i, :end], float(xx[i]), int(dd[i]),
                                    float(static[i])))
        return out


def _aligned_coulomb_viscous(name: str = "x") -> Friction:
    """Symmetric Coulomb + viscous friction at the mean levels of axis ``name`` (no Stribeck hump)."""
    p = axis(name)
    f = p.friction
    tc = 0.5 * (f.Tc_pos_Nm + f.Tc_neg_Nm)
    return Friction(tc, tc, p.c_Nms, tc, tc, p.c_Nms, f.vs_rad_per_s)


#: The rigs that write data/platform/friction_*.csv.
FRICTION_X_RIG = FrictionTestRig(seed=31)
FRICTION_CLEAN_RIG = FrictionTestRig(friction=_aligned_coulomb_viscous("x"), misalignment=Misalignment(gain=0.0),
                                     seed=32)
FRICTION_OFFSET_RIG = FRICTION_CLEAN_RIG.with_(torque_offset_Nm=0.012, seed=33)
