"""The carriage servo (thesis Section 5.4): control voltage u [V] to carriage position x [mm].

The ideal servo makes the static velocity proportional to the control signal,
v = k u (5.33), with a first-order lag of time constant tau (5.34); the
position integrates the velocity (5.35).  With the state (x, v):

    d/dt (x, v) = [[0, 1], [0, -1/tau]] (x, v) + [0, k/tau] u     (5.37a)
    y = x                                                            (5.37b)
    G(s) = k / (s (tau s + 1))                                       (5.38)

The command is held between the DAQ's samples, so the model is sampled by a
zero-order hold (4.8)-(4.9), :meth:`ServoModel.discrete`, through
:func:`scipy.signal.cont2discrete`.  Every simulation of the servo reads that
one hold: the open-loop :func:`simulate_servo` and the sample-by-sample
:class:`SampledServo` a controller closes its loop around.

:func:`simulate_servo` extends (5.37) by the servo's non-ideal blocks, each
neutral by default:

* Coulomb friction ``u0_V`` in the actuator (in command units: a friction
  worth k u0 of speed), tau dv/dt = w - k u0 sign(v) - v with w = k u; at rest
  the carriage sticks while the drive cannot overcome it (the stick rule of
  :func:`rigtools.physics.friction.stick_rule`), and in steady motion this is
  the static dead zone v = k (u - sign(u) u0) of thesis 6.5.1, :func:`dead_zone`;
* a speed limit ``vmax_mm_per_s`` on what the drive can command;
* backlash ``width_mm`` between the screw and the carriage (a play operator,
  :func:`play_operator`);
* a transport delay ``delay_s`` of the command, a fraction of a sample included
  (each sample interval then holds two commands, both exactly);
* an asymmetric gain: ``k_neg_ratio`` times k for negative commands.

Also here: the static dead zone and its compensation of 6.5.3.  The book's
numbers (the nominal servo, the DAQ) are in :mod:`rigtools.rigs.servo`; the
fits (static velocity, gray-box) in :mod:`rigtools.identification.servo`.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal

from rigtools.physics.friction import stick_rule

__all__ = ["ServoModel", "SampledServo", "simulate_servo", "play_operator", "dead_zone", "compensate_dead_zone"]

#: A delay's fraction of a sample below this is taken as none (round-off of delay_s / dt).
_FRACTION_TOL = 1e-9


def _positive(value, name: str, caller: str) -> float:
    if not (np.ndim(value) == 0 and np.isfinite(value) and value > 0):
        raise ValueError(f"{caller}: {name} must be positive, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class ServoModel:
    """The linear servo model (5.37).

    Parameters
    ----------
    k_mm_per_Vs : float
        The gain k: static velocity per volt [mm/(V s)].
    tau_s : float
        The time constant tau of the velocity's lag [s].
    """

    k_mm_per_Vs: float
    tau_s: float

    def __post_init__(self):
        _positive(self.k_mm_per_Vs, "k_mm_per_Vs", "ServoModel")
        _positive(self.tau_s, "tau_s", "ServoModel")

    def _matrices(self):
        a = np.array([[0.0, 1.0], [0.0, -1.0 / self.tau_s]])
        b = np.array([[0.0], [self.k_mm_per_Vs / self.tau_s]])
        return a, b, np.array([[1.0, 0.0]]), np.array([[0.0]])

    def state_space(self) -> ct.StateSpace:
        """(5.37) as a python-control system.

        Returns
        -------
        control.StateSpace
            States carriage position x [mm] and velocity v [mm/s], input u [V], output x.
        """
        a, b, c, d = self._matrices()
        return ct.ss(a, b, c, d, name="servo", inputs="u", outputs="x", states=["x", "v"])

    def transfer_function(self) -> ct.TransferFunction:
        """(5.38): G(s) = k / (s (tau s + 1)).

        Returns
        -------
        control.TransferFunction
        """
        return ct.tf([self.k_mm_per_Vs], [self.tau_s, 1.0, 0.0], name="servo", inputs="u", outputs="x")

    def discrete(self, dt: float):
        """The zero-order-hold sampling (4.8)-(4.9) of (5.37), by :func:`scipy.signal.cont2discrete`.

        With a = exp(-T / tau) it is Phi = [[1, tau (1 - a)], [0, a]] and
        Gamma = k [T - tau (1 - a), 1 - a]^T.

        Parameters
        ----------
        dt : float
            The sample period T [s].

        Returns
        -------
        phi : ndarray, shape (2, 2)
        gamma : ndarray, shape (2, 1)
        """
        dt = _positive(dt, "dt", "ServoModel.discrete")
        phi, gamma, _, _, _ = signal.cont2discrete(self._matrices(), dt, method="zoh")
        return phi, gamma

    def simulate(self, u, dt: float, x0_mm: float = 0.0, v0_mm_per_s: float = 0.0) -> np.ndarray:
        """Carriage position x[n] [mm] of (5.37) for the command u[n] [V] held between samples.

        Parameters
        ----------
        u : array_like
            The command at the samples [V].
        dt : float
            The sample period [s].
        x0_mm, v0_mm_per_s : float
            The state at the first sample.

        Returns
        -------
        ndarray
            :func:`simulate_servo` with every non-ideal block neutral.
        """
        return simulate_servo(u, dt, self.k_mm_per_Vs, self.tau_s, x0_mm, v0_mm_per_s)


def dead_zone(u, u0_V: float):
    """The servo's static dead zone (thesis 6.5.1).

    Parameters
    ----------
    u : float or array_like
        The command [V].
    u0_V : float
        The half-width of the dead zone [V] (non-negative).

    Returns
    -------
    float or ndarray
        0 for |u| <= u0, and u - sign(u) u0 beyond.
    """
    u = np.asarray(u, dtype=float)
    if u0_V < 0:
        raise ValueError(f"dead_zone: u0_V must be non-negative, got {u0_V!r}")
    return np.sign(u) * np.maximum(np.abs(u) - u0_V, 0.0)


def compensate_dead_zone(u, u0_V: float, u_max_V: float = math.inf):
    """The modified control-signal transformation (thesis 6.5.3): add sign(u) u0 to a nonzero command.

    ``dead_zone(compensate_dead_zone(u, u0), u0) == u`` wherever the result stays
    within +-u_max_V.

    Parameters
    ----------
    u : float or array_like
        The controller's command [V].
    u0_V : float
        The dead zone to compensate [V] (non-negative).
    u_max_V : float
        The output range the result is clipped to (the DAQ's +-10 V,
        :data:`rigtools.rigs.servo.U_MAX_V`; default: no limit).

    Returns
    -------
    float or ndarray
    """
    u = np.asarray(u, dtype=float)
    if u0_V < 0:
        raise ValueError(f"compensate_dead_zone: u0_V must be non-negative, got {u0_V!r}")
    return np.clip(u + np.sign(u) * u0_V, -u_max_V, u_max_V)


@dataclass(frozen=True, eq=False)
class SampledServo:
    """(5.37) sampled by the zero-order hold, moved one sample at a time: the plant of a sampled loop.

    Between two samples the voltage after the dead zone is constant, so the
    hold of :meth:`ServoModel.discrete` moves the servo exactly.

    Parameters
    ----------
    model : ServoModel
        The servo that moves.
    dt : float
        The sample period [s].
    dead_zone_V : float
        A static dead zone on the voltage (:func:`dead_zone`) [V].
    """

    model: ServoModel
    dt: float
    dead_zone_V: float = 0.0

    def __post_init__(self):
        if not isinstance(self.model, ServoModel):
            raise TypeError(f"SampledServo: model must be a ServoModel, got {type(self.model).__name__}")
        if not (np.ndim(self.dead_zone_V) == 0 and np.isfinite(self.dead_zone_V) and self.dead_zone_V >= 0):
            raise ValueError(f"SampledServo: dead_zone_V must be a non-negative number, got {self.dead_zone_V!r}")
        phi, gamma = self.model.discrete(self.dt)
        object.__setattr__(self, "_phi", phi)
        object.__setattr__(self, "_gamma", gamma.ravel())

    def step(self, state, u_V: float):
        """The state one sample later, and the voltage that moved the servo.

        Parameters
        ----------
        state : ndarray, shape (2,)
            (x [mm], v [mm/s]) at this sample.
        u_V : float
            The voltage held over the sample period.

        Returns
        -------
        state : ndarray, shape (2,)
        effective_V : float
            ``dead_zone(u_V, dead_zone_V)``.
        """
        effective = dead_zone(u_V, self.dead_zone_V)
        return self._phi @ state + self._gamma * effective, effective


@functools.lru_cache(maxsize=256)
def _hold(tau_s: float, dt: float):
    """(a, c) of the zero-order hold over dt: v -> a v + (1 - a) w and x -> x + T w + c (v - w)."""
    phi, _ = ServoModel(1.0, tau_s).discrete(dt)
    return float(phi[1, 1]), float(phi[0, 1])


def _coulomb_lag(w, f, vmax, a, c, tau, dt, v0):
    """Position increments of tau dv/dt = clip(w - f sign(v), +-vmax) - v, with the carriage stuck at rest
    while the stick rule holds it (|w| <= f).

    Exact between samples (w held); a stop inside an interval is located by its time.
    Pure Python floats: the state decides the next equation, so this cannot be a filter;
    the stick rule depends on the command alone and is decided for every sample at once.
    """
    lim = vmax if vmax is not None else math.inf
    holds_at, friction_at = (x.tolist() for x in stick_rule(w, f))
    v = float(v0)
    w = w.tolist()
    dx = [0.0] * len(w)
    for n, wn in enumerate(w):
        if v > 0.0:
            s = 1.0
        elif v < 0.0:
            s = -1.0
        elif holds_at[n]:
            continue
        else:
            s = 1.0 if friction_at[n] > 0.0 else -1.0
        target = wn - f * s
        if target > lim:
            target = lim
        elif target < -lim:
            target = -lim
        v_new = target + (v - target) * a
        if v_new * s > 0.0 or v == 0.0:
            dx[n] = target * dt + (v - target) * c
            v = v_new
            continue
        # the carriage stops inside this interval, at t1; then it sticks or reverses
        t1 = tau * math.log((v - target) / -target)
        step = target * t1 + tau * v
        if holds_at[n]:
            v = 0.0
        else:
            target2 = wn - friction_at[n]
            if target2 > lim:
                target2 = lim
            elif target2 < -lim:
                target2 = -lim
            e = math.exp(-(dt - t1) / tau)
            v = target2 * (1.0 - e)
            step += target2 * (dt - t1) - target2 * tau * (1.0 - e)
        dx[n] = step
    return np.asarray(dx)


def play_operator(x, width_mm: float, start_mm: float) -> np.ndarray:
    """Backlash: the carriage follows the screw position ``x`` only when pushed across the gap.

    On a run where x only rises the carriage is max(c, x - w/2), where it only
    falls min(c, x + w/2).

    Parameters
    ----------
    x : array_like
        The screw's (nut's) position [mm].
    width_mm : float
        The gap w.
    start_mm : float
        The carriage's position before the first sample (moved into the gap).

    Returns
    -------
    ndarray
        The carriage position [mm].
    """
    x = np.asarray(x, dtype=float)
    h = 0.5 * width_mm
    c = float(start_mm)
    d = np.sign(np.diff(x))
    d[d == 0] = 1.0
    edges = np.flatnonzero(d[1:] != d[:-1]) + 1
    if edges.size < x.size // 40:
        # few runs: each run with numpy
        out = np.empty_like(x)
        bounds = np.r_[0, edges, x.size - 1]
        out[0] = c = min(max(c, x[0] - h), x[0] + h)
        for a, b in zip(bounds[:-1], bounds[1:]):
            seg = x[a + 1:b + 1]
            if d[a] > 0:
                out[a + 1:b + 1] = np.maximum(c, seg - h)
            else:
                out[a + 1:b + 1] = np.minimum(c, seg + h)
            c = out[b]
        return out
    out = [0.0] * x.size
    for n, xn in enumerate(x.tolist()):
        if c < xn - h:
            c = xn - h
        elif c > xn + h:
            c = xn + h
        out[n] = c
    return np.asarray(out)


def simulate_servo(u, dt: float, k_mm_per_Vs: float, tau_s: float, x0_mm: float = 0.0,
                   v0_mm_per_s: float = 0.0, *, u0_V: float = 0.0, vmax_mm_per_s: float | None = None,
                   width_mm: float = 0.0, play_position: float = 0.0, delay_s: float = 0.0,
                   k_neg_ratio: float = 1.0) -> np.ndarray:
    """Carriage position x[n] [mm] of the servo (5.37) with its non-ideal blocks (module docstring).

    With every block neutral (the defaults) this is the zero-order-hold sampling of (5.37).

    Parameters
    ----------
    u : array_like
        The command u[n] [V], held between samples.
    dt : float
        The sample period [s].
    k_mm_per_Vs, tau_s : float
        The gain and the time constant of (5.37).
    x0_mm, v0_mm_per_s : float
        Position and velocity at the first sample.
    u0_V : float
        Coulomb friction in the actuator, in command units (the dead zone it makes) [V].
    vmax_mm_per_s : float or None
        The speed the drive can command at most (None: no limit).
    width_mm : float
        Backlash between screw and carriage.
    play_position : float
        Where the carriage starts in the gap, -1..1 (0: centred).
    delay_s : float
        Transport delay of the command (before the record the command is taken as its
        first value).
    k_neg_ratio : float
        Gain for negative commands over gain for positive ones.

    Returns
    -------
    ndarray
        x at the samples.
    """
    u = np.asarray(u, dtype=float)
    if u.ndim != 1 or u.size < 2 or not np.all(np.isfinite(u)):
        raise ValueError("simulate_servo: u must be a finite one-dimensional array of at least two samples")
    if not (dt > 0 and k_mm_per_Vs > 0 and tau_s > 0):
        raise ValueError("simulate_servo: dt, k_mm_per_Vs and tau_s must be positive")
    w = k_mm_per_Vs * np.where(u < 0.0, k_neg_ratio * u, u)
    # transport delay d = m T + f T: the interval n sees w[n-m-1] for f T, then w[n-m]
    m = int(math.floor(delay_s / dt + 1e-12))
    frac = delay_s / dt - m
    wb = np.concatenate([np.full(m, w[0]), w])[: w.size] if m > 0 else w
    a, c = _hold(float(tau_s), float(dt))
    f = k_mm_per_Vs * u0_V
    if vmax_mm_per_s is not None and f == 0.0:
        wb = np.clip(wb, -vmax_mm_per_s, vmax_mm_per_s)
    split = frac > _FRACTION_TOL
    if split:
        wa = np.concatenate([[wb[0]], wb[:-1]])
        a1, c1 = _hold(float(tau_s), frac * dt)
        a2, c2 = _hold(float(tau_s), (1.0 - frac) * dt)
        gain_a, gain_b = (1.0 - a1) * a2, 1.0 - a2
    else:
        wa, gain_a, gain_b = wb, 0.0, 1.0 - a
    if f > 0.0:
        # friction decides the next equation: an equivalent held input for the interval
        # (exact for the speed, for the position to second order in the fraction)
        w_eq = (gain_a * wa + gain_b * wb) / (1.0 - a)
        dx = _coulomb_lag(w_eq, f, vmax_mm_per_s, a, c, tau_s, dt, v0_mm_per_s)
    else:
        # v[n], the speed at the start of interval n: v[n+1] = a v[n] + g_a wa[n] + g_b wb[n]
        v = signal.lfilter([0.0, 1.0], [1.0, -a], gain_a * wa + gain_b * wb, zi=[v0_mm_per_s])[0]
        if split:
            # the interval's two parts: wa for frac T, then wb, both exactly
            v_mid = wa + (v - wa) * a1
            dx = wa * (frac * dt) + (v - wa) * c1 + wb * ((1.0 - frac) * dt) + (v_mid - wb) * c2
        else:
            dx = dt * wb + c * (v - wb)
    x = x0_mm + np.concatenate([[0.0], np.cumsum(dx[:-1])])
    if width_mm > 0.0:
        x = play_operator(x, width_mm, x[0] + 0.5 * width_mm * play_position)
    return x
