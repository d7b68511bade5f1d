"""The second route of the ``servo`` hidden-effect tests: a carriage servo written with numpy and scipy alone.

Nothing of :mod:`rigtools` is used but the record writer.  The physics is its own:

* the drive: a voltage amplifier (gain per polarity, optionally a transport delay of the
  command, clipped at its supply rails) feeding a DC motor whose armature current
  follows its voltage, i = (V - K v) / R (the electrical lag is far faster than the
  mechanics), so that the back-EMF K v damps the motion;
* the mechanics: the motor, screw and carriage as one mass M with viscous damping c,
  M dv/dt = K i - c v - F_friction + F_load, with Coulomb friction of level F_c in
  sliding and a slightly higher static level F_s at rest (stick-slip: the carriage
  stops when v reaches zero and stays there while the net force stays below F_s),
  and a band-limited random load force;
* the carriage behind the nut through a stiff compliant contact across the backlash gap,
  dx_c/dt = kappa * (the part of x_nut - x_c beyond half the gap), stepped by backward
  Euler on a fine grid of the nut's motion;
* its own potentiometer: white noise and 16-bit steps.

The hybrid system (sliding forward, sliding backward, stuck) is integrated by
:func:`scipy.integrate.solve_ivp` over every interval in which the amplifier's
input and the load are constant, with an event for the stop (v = 0); the net force
at rest is constant over such an interval, so the breakaway is decided at its start.
The excitation (random command steps, or P control to random set points) is written
here too.

The motor constants are chosen so that the static velocity is k (u - sign(u) u0)
for the case's k and dead zone u0, and the speed's time constant M R / (R c + K^2)
is the case's tau.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from rigtools.records import make_record

#: DAQ rate [Hz], output range [V] and the potentiometer's 16-bit step [mm] (12.1 mm/V over +-10 V).
RATE_HZ = 100.0
U_MAX_V = 10.0
LSB_MM = 20.0 / 65536 * 12.1
#: The share of the damping that is mechanical (the rest is the back-EMF's).
MECHANICAL_SHARE = 0.2
#: Static over sliding friction, the contact's stiffness across the gap [1/s] and its steps per
#: sample, the load's bandwidth [Hz].
STICTION = 1.03
KAPPA_PER_S = 3000.0
CONTACT_STEPS = 20
LOAD_HZ = 20.0


def _motor(k_mm_per_Vs: float, tau_s: float):
    """(R, K, c, M) with static gain k and time constant tau (R = 1 ohm)."""
    r = 1.0
    # k = K / (R c + K^2) with R c = share / (1 - share) K^2
    big = 1.0 / (k_mm_per_Vs * (1.0 + MECHANICAL_SHARE / (1.0 - MECHANICAL_SHARE)))
    c = MECHANICAL_SHARE / (1.0 - MECHANICAL_SHARE) * big**2 / r
    m = tau_s * (r * c + big**2) / r
    return r, big, c, m


class Carriage:
    """The hybrid carriage: state (v, x_nut), the carriage x_c, and the friction's mode (+1, -1 sliding; 0 stuck)."""

    def __init__(self, k, tau, u0_V=0.0, rail_V=math.inf, width_mm=0.0, neg_ratio=1.0, x0_mm=50.0):
        self.r, self.k, self.c, self.m = _motor(k, tau)
        self.fc = u0_V * self.k / self.r            # the breakaway force at rest is K u0 / R
        self.fs = STICTION * self.fc
        self.rail, self.half, self.neg = rail_V, 0.5 * width_mm, neg_ratio
        self.y = np.array([0.0, x0_mm])
        self.xc = x0_mm
        self.mode = 0 if self.fc > 0 else 1

    def voltage(self, u):
        v = u * (self.neg if u < 0 else 1.0)
        return min(max(v, -self.rail), self.rail)

    def _rhs(self, t, y, volts, load):
        v = y[0]
        friction = self.fc * self.mode if self.fc > 0 else 0.0
        current = (volts - self.k * v) / self.r
        return [(self.k * current - self.c * v - friction + load) / self.m, v]

    def _contact(self, h, nut):
        """The carriage dragged across the gap: backward Euler of the contact on the nut's fine grid."""
        xc, gain = self.xc, KAPPA_PER_S * h
        for xn in nut:
            if xn - xc > self.half:
                xc = (xc + gain * (xn - self.half)) / (1.0 + gain)
            elif xn - xc < -self.half:
                xc = (xc + gain * (xn + self.half)) / (1.0 + gain)
        self.xc = xc

    def _decide(self, volts, load):
        """At rest: stuck while the net force stays within the static level, else sliding its way."""
        demand = self.k * volts / self.r + load
        self.mode = 0 if abs(demand) <= self.fs else (1 if demand > 0 else -1)

    def advance(self, duration, u, load):
        """Move for ``duration`` seconds with the command u held and a constant load force."""
        volts = self.voltage(u)
        if self.fc > 0 and self.mode == 0:
            self._decide(volts, load)  # the drive and the load are new: does it break away?
        t, end = 0.0, duration
        grid = np.linspace(0.0, duration, CONTACT_STEPS + 1)[1:]
        nut = []
        while end - t > 1e-12 and self.mode != 0:  # stuck: nothing moves for the rest of the interval
            events = None
            if self.fc > 0:
                stop = lambda tt, y, *a: y[0]  # noqa: E731
                stop.terminal, stop.direction = True, -self.mode
                events = [stop]
            sol = solve_ivp(self._rhs, (t, end), self.y, args=(volts, load), events=events, rtol=1e-8, atol=1e-10,
                            t_eval=grid[grid > t] if self.half > 0 else None)
            if self.half > 0:
                nut += sol.y[1].tolist()
            t = sol.t_events[0][0] if sol.status == 1 else end
            self.y = (sol.y_events[0][0] if sol.status == 1 else sol.y[:, -1]).copy()
            if sol.status == 1:  # the carriage stops: it sticks, or slides back
                self.y[0] = 0.0
                self._decide(volts, load)
        if self.half > 0:
            nut += [self.y[1]] * (CONTACT_STEPS - len(nut))
            self._contact(duration / CONTACT_STEPS, nut)
            return self.xc
        return self.y[1]


def _steps(case, rng):
    """Random command levels held for random times, turned back near the ends of the stroke."""
    saturate = case.cause == "velocity-saturation"
    top = rng.uniform(1.5, 2.2) * case.size if saturate else rng.uniform(18.0, 28.0)
    high = min(top / case.k_mm_per_Vs, 9.5)
    low = rng.uniform(0.1, 0.3) if case.cause == "dead-zone" else 0.3
    longest = rng.uniform(1.0, 2.0)
    state = {"left": 0, "level": 0.0}

    def command(n, x):
        if state["left"] <= 0:
            state["left"] = max(1, int(round(rng.uniform(0.3, longest) * RATE_HZ)))
            size = 0.0 if rng.uniform() < 0.1 else rng.uniform(low, high)
            sign = 1.0 if x < 30.0 else -1.0 if x > 80.0 else (1.0 if rng.uniform() < 0.5 else -1.0)
            state["level"] = sign * size
        if (x < 13.0 and state["level"] < 0) or (x > 97.0 and state["level"] > 0):
            state["level"] = -state["level"]
        state["left"] -= 1
        return state["level"]

    return command


def _pcontrol(case, rng):
    """u = K_c (r - x) to random set points in 20-90 mm."""
    gain = rng.uniform(0.2, 0.4) * 8.0 / case.k_mm_per_Vs
    jump = (15.0, 35.0) if case.cause == "velocity-saturation" else (3.0, 12.0)
    times, values, t, r = [], [], 0.0, 55.0
    while t < case.duration_s:
        s = rng.uniform(*jump) * (1.0 if rng.uniform() < 0.5 else -1.0)
        r = float(np.clip(r + s if 20.0 <= r + s <= 90.0 else r - s, 20.0, 90.0))
        times.append(t)
        values.append(r)
        t += rng.uniform(1.0, 3.0)
    times, values = np.array(times), np.array(values)
    return lambda n, x: gain * (values[np.searchsorted(times, n / RATE_HZ, side="right") - 1] - x)


def carriage_record(case):
    """A ``servo`` record of the case, by this module's physics.

    ``case`` has ``seed``, ``cause`` (None or a cause id), ``size`` (the planted value of
    the cause's main parameter), ``experiment`` (``"steps"`` or ``"pcontrol"``),
    ``k_mm_per_Vs``, ``tau_s``, ``noise_mm``, ``load`` (0..1) and ``duration_s``.
    """
    rng = np.random.default_rng(case.seed + 7_000_001)
    cause, size = case.cause, case.size
    limit = size if cause == "velocity-saturation" else rng.uniform(50.0, 70.0)
    x0 = float(rng.uniform(40.0, 70.0))
    body = Carriage(case.k_mm_per_Vs, case.tau_s, u0_V=size if cause == "dead-zone" else 0.0,
                    rail_V=limit / case.k_mm_per_Vs, width_mm=size if cause == "backlash" else 0.0,
                    neg_ratio=size if cause == "asymmetric-gain" else 1.0, x0_mm=x0)
    delay = size if cause == "time-delay" else 0.0
    whole, frac = divmod(delay * RATE_HZ, 1.0)
    whole = int(whole)
    excite = (_steps if case.experiment == "steps" else _pcontrol)(case, rng)
    n = int(round(case.duration_s * RATE_HZ))
    dt = 1.0 / RATE_HZ
    rho = math.exp(-2 * math.pi * LOAD_HZ * dt)
    load_sd = 0.5 * case.load * body.m                # a force worth 0.5 mm/s^2 rms at full load
    load = 0.0
    u_rec, x_rec, sent = np.empty(n), np.empty(n), []
    xc = x0
    for i in range(n):
        x_meas = round((xc + case.noise_mm * rng.standard_normal()) / LSB_MM) * LSB_MM
        u = float(np.clip(excite(i, x_meas), -U_MAX_V, U_MAX_V))
        u_rec[i], x_rec[i] = u, x_meas
        sent.append(u)
        load = rho * load + math.sqrt(1 - rho**2) * load_sd * rng.standard_normal()
        # the amplifier sees the command of d = (whole + frac) samples ago: the old one for frac T
        late, now = (sent[i - whole - 1] if i - whole - 1 >= 0 else 0.0), (sent[i - whole] if i >= whole else 0.0)
        if frac > 1e-9:
            body.advance(frac * dt, late, load)
        xc = body.advance((1.0 - frac) * dt, now, load)
    t = np.arange(n) / RATE_HZ
    return make_record("servo", {"time [s]": np.round(t, 6), "u [V]": u_rec, "x [mm]": np.round(x_rec, 5)},
                       title="planted case, independent carriage", sample_rate_hz=f"{RATE_HZ:g}")
