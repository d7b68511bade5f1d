"""Experiment kind ``servo``: the carriage position x [mm] driven by the servo command u [V].

Nominal model: (5.37), G(s) = k / (s (tau s + 1)), parameters ``k_mm_per_Vs`` and
``tau_s``, with the initial position and velocity as nuisance parameters (x(0) is
theta3 of the thesis's Example 4.1).  The command is held between samples, so the
model is sampled exactly by a zero-order hold: with a = exp(-T/tau),

    v[n+1] = a v[n] + (1 - a) w[n],      x[n+1] = x[n] + T w[n] + tau (1 - a)(v[n] - w[n]),

where w = k u is the commanded speed.  Causes, each an extension of this model
written in the physics of the actuator:

* ``dead-zone`` (``u0_V``): Coulomb friction in the actuator.  The drive meets a
  friction force of k u0 (in speed units) against the motion,
  tau dv/dt = w - k u0 sign(v) - v, and the carriage sticks while |w| <= k u0; in
  steady motion this is the static dead zone of thesis 6.5.1,
  v = k (u - sign(u) u0).  Friction acts by the direction of motion, not of the
  command, which is what stops the carriage early when the command drops.
* ``velocity-saturation`` (``vmax_mm_per_s``): the speed the drive can command is
  limited to +-vmax (the servo's supply); the lag then approaches it.
* ``backlash`` (``width_mm``): play of that width between the screw and the
  carriage; the carriage follows the screw only when pushed (a play operator).
* ``time-delay`` (``delay_s``): a transport delay of the command; a fraction of a
  sample is held exactly (the two parts of each sample interval; with friction, by the
  equivalent held input, exact for the speed).
* ``asymmetric-gain`` (``k_neg_ratio``): the gain for negative commands is
  k_neg_ratio times that for positive ones.

Judgement: each model is fitted on the first two thirds of the record by its
simulation from the start (output error, thesis 4.3.2), and judged by simulation
from the input on the last third.  The output integrates, so an error of speed
accumulates: the held-out simulation starts from the measured position at the
split (the mean of the model's error over the last five samples before it is
removed from the held-out part) with the model's own velocity there.  Every
model is judged on the same split with the same rule.  Records may come from
closed-loop operation: the simulation is driven by the recorded command, which
is what the servo received.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal
from scipy.optimize import least_squares

from rigtools.records import Record
from rigtools.diagnosis.engine import CauseInfo, FittedModel, NotIdentifiable, Structure, TimeSeriesKind, Validated

__all__ = ["Servo", "simulate_servo"]

_ORDER = ("dead-zone", "velocity-saturation", "backlash", "time-delay", "asymmetric-gain")
_PARAMS = {"dead-zone": ("u0_V",), "velocity-saturation": ("vmax_mm_per_s",),
           "backlash": ("width_mm", "play_position"), "time-delay": ("delay_s",),
           "asymmetric-gain": ("k_neg_ratio",)}
_ANCHOR_SAMPLES = 5


def _names(causes) -> list[str]:
    names = ["k_mm_per_Vs", "tau_s", "x0_mm", "v0_mm_per_s"]
    for c in _ORDER:
        if c in causes:
            names += list(_PARAMS[c])
    return names


def _coulomb_lag(w, f, vmax, a, tau, dt, v0):
    """Speed and position increments of tau dv/dt = clip(w - f sign(v), +-vmax) - v with stiction.

    Exact between samples (w held); a stop inside an interval is located by its time.
    Pure Python floats: the state decides the next equation, so this cannot be a filter.
    """
    c = tau * (1.0 - a)
    lim = vmax if vmax is not None else math.inf
    v = float(v0)
    dx = [0.0] * len(w)
    for n, wn in enumerate(w):
        if v > 0.0:
            s = 1.0
        elif v < 0.0:
            s = -1.0
        elif wn > f:
            s = 1.0
        elif wn < -f:
            s = -1.0
        else:
            continue  # stuck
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
        # the carriage stops inside this interval, at t1
        t1 = tau * math.log((v - target) / -target)
        step = target * t1 + tau * v
        if -f <= wn <= f:
            v = 0.0
        else:
            s2 = -s
            target2 = wn - f * s2
            if target2 > lim:
                target2 = lim
            elif target2 < -lim:
                target2 = -lim
            e = math.exp(-(dt - t1) / tau)
            v = target2 * (1.0 - e)
            step += target2 * (dt - t1) - target2 * tau * (1.0 - e)
        dx[n] = step
    return np.asarray(dx)


def _play(x, width, start):
    """Backlash: the carriage follows the screw position ``x`` only when pushed (play operator).

    On a run where x only rises the carriage is max(c, x - w/2), where it only falls
    min(c, x + w/2); runs are handled with numpy when they are few, else sample by sample.
    """
    x = np.asarray(x, dtype=float)
    h = 0.5 * width
    c = float(start)
    d = np.sign(np.diff(x))
    d[d == 0] = 1.0
    edges = np.flatnonzero(d[1:] != d[:-1]) + 1
    if edges.size < x.size // 40:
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


def simulate_servo(u, dt: float, k_mm_per_Vs: float, tau_s: float, x0_mm: float = 0.0, v0_mm_per_s: float = 0.0,
                   u0_V: float = 0.0, vmax_mm_per_s: float | None = None, width_mm: float = 0.0,
                   play_position: float = 0.0, delay_s: float = 0.0, k_neg_ratio: float = 1.0) -> np.ndarray:
    """Carriage position x[n] [mm] of the servo model with any of the kind's causes.

    With every cause at its neutral value (u0 = 0, no vmax, no play, no delay, ratio 1)
    this is the sampled (5.37).  ``play_position`` in [-1, 1] places the carriage in the
    gap at the start (0: centred).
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
    a = math.exp(-dt / tau_s)
    f = k_mm_per_Vs * u0_V
    if vmax_mm_per_s is not None and f == 0.0:
        wb = np.clip(wb, -vmax_mm_per_s, vmax_mm_per_s)
    if frac > 1e-9:
        wa = np.concatenate([[wb[0]], wb[:-1]])
        a1 = math.exp(-frac * dt / tau_s)
        a2 = a / a1
        gain_a, gain_b = (1.0 - a1) * a2, 1.0 - a2
    else:
        wa, gain_a, gain_b = wb, 0.0, 1.0 - a
    if f > 0.0:
        # friction decides the next equation: an equivalent held input for the interval
        # (exact for the speed, for the position to second order in the fraction)
        w_eq = (gain_a * wa + gain_b * wb) / (1.0 - a)
        dx = _coulomb_lag(w_eq.tolist(), f, vmax_mm_per_s, a, tau_s, dt, v0_mm_per_s)
    else:
        # v[n], the speed at the start of interval n: v[n+1] = a v[n] + g_a wa[n] + g_b wb[n]
        v = signal.lfilter([0.0, 1.0], [1.0, -a], gain_a * wa + gain_b * wb, zi=[v0_mm_per_s])[0]
        if frac > 1e-9:
            # the interval's two parts: wa for frac T, then wb, both exactly
            ft, rt = frac * dt, (1.0 - frac) * dt
            v_mid = wa + (v - wa) * a1
            dx = wa * ft + (v - wa) * tau_s * (1.0 - a1) + wb * rt + (v_mid - wb) * tau_s * (1.0 - a2)
        else:
            dx = dt * wb + tau_s * (1.0 - a) * (v - wb)
    x = x0_mm + np.concatenate([[0.0], np.cumsum(dx[:-1])])
    if width_mm > 0.0:
        x = _play(x, width_mm, x[0] + 0.5 * width_mm * play_position)
    return x


def _smoothed_velocity(x, dt):
    n = x.size
    window = min(11, n - (1 - n % 2))
    if window < 5:
        return np.gradient(x, dt)
    return signal.savgol_filter(x, window, 2, deriv=1, delta=dt)


class _Projection:
    """The fit of one model by variable projection (Golub and Pereyra; Ljung 1999, Sec. 10.1).

    The simulation is linear in the start position x0, and, once the friction and the speed
    limit are written as commands (u0 in V, vmax / k in V) and the start velocity as v0 / k,
    homogeneous in the gain k (without friction also linear in v0).  Those are solved by
    least squares inside every evaluation, so the nonlinear search runs over tau and the
    causes' parameters only.  Backlash breaks the homogeneity; then only x0 is projected.
    """

    def __init__(self, causes, data, m):
        self.causes = causes
        self.names = _names(causes)
        self.homogeneous = "backlash" not in causes
        self.linear = self.homogeneous and "dead-zone" not in causes
        if self.homogeneous:
            self.lin = ["k_mm_per_Vs", "x0_mm"] + (["v0_mm_per_s"] if self.linear else [])
        else:
            self.lin = ["x0_mm"]
        self.nl = [n for n in self.names if n not in self.lin]
        self.u, self.y, self.dt, self.m = data["u"][:m], data["y"][:m], data["dt"], m
        umax = float(np.max(np.abs(data["u"])))
        duration = data["u"].size * data["dt"]
        box = {"k_mm_per_Vs": (1e-3, 1e3), "tau_s": (0.2 * self.dt, 5.0),
               "v0_mm_per_s": (-20.0, 20.0) if self.homogeneous else (-500.0, 500.0),
               "u0_V": (0.0, 0.95 * umax),
               "vmax_mm_per_s": (0.01 * umax, 3.0 * umax) if self.homogeneous else (0.1, 1e3),
               "width_mm": (0.0, 30.0), "play_position": (-1.0, 1.0),
               "delay_s": (0.0, min(0.5, 0.1 * duration)), "k_neg_ratio": (0.1, 10.0)}
        self.lower = np.array([box[n][0] for n in self.nl])
        self.upper = np.array([box[n][1] for n in self.nl])

    def start(self, params) -> np.ndarray:
        """The search vector for full parameters (missing ones at neutral values)."""
        k = params.get("k_mm_per_Vs", 1.0)
        z = []
        for n in self.nl:
            v = params.get(n, {"v0_mm_per_s": 0.0, "u0_V": 0.0, "width_mm": 0.0, "play_position": 0.0,
                               "delay_s": 0.0, "k_neg_ratio": 1.0}.get(n, 0.0))
            if self.homogeneous and n in ("vmax_mm_per_s", "v0_mm_per_s"):
                v = v / k
            z.append(v)
        span = self.upper - self.lower
        return np.clip(np.array(z, dtype=float), self.lower + 1e-6 * span, self.upper - 1e-6 * span)

    def evaluate(self, z):
        """Residual and full parameters at the search vector z."""
        p = dict(zip(self.nl, z))
        k1 = 1.0 if self.homogeneous else p["k_mm_per_Vs"]
        tau = p["tau_s"]
        v0 = 0.0 if self.linear else p.get("v0_mm_per_s", 0.0)
        vmax = p.get("vmax_mm_per_s")
        unit = simulate_servo(self.u, self.dt, k1, tau, 0.0, v0, u0_V=p.get("u0_V", 0.0),
                              vmax_mm_per_s=vmax, width_mm=p.get("width_mm", 0.0),
                              play_position=p.get("play_position", 0.0), delay_s=p.get("delay_s", 0.0),
                              k_neg_ratio=p.get("k_neg_ratio", 1.0))
        y = self.y
        params = dict(p)
        if not self.homogeneous:
            x0 = float(np.mean(y - unit))
            params["x0_mm"] = x0
            return y - unit - x0, params
        cols = [unit, np.ones(self.m)]
        if self.linear:
            cols.append(tau * (1.0 - np.exp(-np.arange(self.m) * (self.dt / tau))))
        gram = np.array([[a @ b for b in cols] for a in cols])
        rhs = np.array([a @ y for a in cols])
        try:
            coef = np.linalg.solve(gram, rhs)
        except np.linalg.LinAlgError:
            coef = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)[0]
        k = float(coef[0])
        residual = y - sum(c * col for c, col in zip(coef, cols))
        params["k_mm_per_Vs"], params["x0_mm"] = k, float(coef[1])
        params["v0_mm_per_s"] = float(coef[2]) if self.linear else v0 * k
        if vmax is not None:
            params["vmax_mm_per_s"] = vmax * k
        if k <= 0:
            residual = np.full_like(y, 10.0 * (np.std(y) + 1.0))  # a gain of the wrong sign
        return residual, params

    def cost(self, z) -> float:
        r = self.evaluate(z)[0]
        return float(r @ r)

    def solve(self, z0, max_nfev: int = 30) -> np.ndarray:
        res = least_squares(lambda z: self.evaluate(z)[0], z0, bounds=(self.lower, self.upper),
                            x_scale="jac", method="trf", ftol=1e-7, xtol=1e-7, max_nfev=max_nfev)
        return res.x


class Servo(TimeSeriesKind):
    name = "servo"
    nominal_parameters = ("k_mm_per_Vs", "tau_s")
    causes = {
        "dead-zone": CauseInfo(
            "dead-zone", ("u0_V",),
            "Coulomb friction in the actuator gives the servo a dead zone: the carriage sticks "
            "while |u| <= u0 and moves at k (u - sign(u) u0) beyond (thesis 6.5.1)"),
        "velocity-saturation": CauseInfo(
            "velocity-saturation", ("vmax_mm_per_s",),
            "the actuator cannot go faster than vmax, however large the command"),
        "backlash": CauseInfo(
            "backlash", ("width_mm",),
            "play between the screw and the carriage: after a reversal the screw turns "
            "through the gap before the carriage moves"),
        "time-delay": CauseInfo(
            "time-delay", ("delay_s",),
            "a transport delay between the command and the servo"),
        "asymmetric-gain": CauseInfo(
            "asymmetric-gain", ("k_neg_ratio",),
            "the servo's gain differs between the two directions"),
    }

    # -- data -------------------------------------------------------------------------

    def prepare(self, record: Record):
        where = record.path or "record"
        t = record["time"].astype(float)
        u = record["u"].astype(float)
        x = record["x"].astype(float)
        dt = float(np.median(np.diff(t)))
        n = x.size
        if n < 150 or n * dt < 1.5:
            raise NotIdentifiable(f"{where}: a servo record of {n} samples ({n * dt:.3g} s) is too short to "
                                  "identify k_mm_per_Vs and tau_s on two thirds of it and judge them on the last "
                                  "third; at least 150 samples and 1.5 s are needed")
        if np.ptp(u) == 0:
            raise NotIdentifiable(f"{where}: the command u is constant ({u[0]:g} V) throughout: without a change "
                                  "of command the record cannot identify tau_s, nor k_mm_per_Vs apart from the "
                                  "initial velocity")
        d2 = np.diff(x, 2)
        noise = float(np.median(np.abs(d2 - np.median(d2))) / 0.6745 / math.sqrt(6.0))
        if np.ptp(x) < max(0.2, 20.0 * noise):
            raise NotIdentifiable(f"{where}: the carriage does not move (x spans {np.ptp(x):.3g} mm against a "
                                  f"reading noise of {noise:.2g} mm): k_mm_per_Vs and tau_s cannot be identified "
                                  "(is the command inside the servo's dead zone?)")
        train, _ = self.split(n)
        u_train = u[train]
        if np.ptp(u_train) == 0:
            raise NotIdentifiable(f"{where}: the command is constant over the first two thirds of the record, "
                                  "where the models are fitted: tau_s cannot be identified")
        v_meas = _smoothed_velocity(x, dt)
        return {"t": t, "u": u, "y": x, "dt": dt, "noise_mm": noise, "v": v_meas, "_fits": {}}

    def _reversals(self, data):
        v = data["v"]
        th = max(0.5, 5.0 * data["noise_mm"] / data["dt"] / 5.0)
        state, count = 0, 0
        for value in v:
            if value > th:
                count += state == -1
                state = 1
            elif value < -th:
                count += state == 1
                state = -1
        return count, th

    def not_identifiable(self, cause, data):
        u, v, dt = data["u"], data["v"], data["dt"]
        n = u.size
        if cause == "dead-zone":
            moving = np.abs(u) > 1e-6
            mags = np.unique(np.round(np.abs(u[moving]), 2))
            both = min(np.mean(u > 0), np.mean(u < 0)) >= 0.02
            if not both and mags.size < 2:
                return ("the command takes one magnitude in one direction only: a dead zone cannot be told "
                        "from the gain")
        if cause == "velocity-saturation":
            speed = np.abs(v)
            peak = float(np.quantile(speed, 0.995))
            dwell = float(np.sum(speed >= 0.9 * peak)) * dt
            if peak <= 0 or dwell < 0.3:
                return (f"the speed never dwells near its peak ({dwell:.2g} s within 10 % of {peak:.3g} mm/s; "
                        "0.3 s are needed), so a speed limit cannot be told from the lag")
        if cause == "backlash":
            count, th = self._reversals(data)
            if count < 3:
                return (f"the carriage reverses {count} time(s) (at more than {th:.2g} mm/s); play in the screw "
                        "shows only at reversals and needs at least 3")
        if cause == "time-delay":
            changes = int(np.sum(np.diff(u) != 0))
            if changes < 3:
                return f"the command changes {changes} time(s); a delay needs at least 3 changes to be timed"
        if cause == "asymmetric-gain":
            pos, neg = np.mean(u > 0), np.mean(u < 0)
            if min(pos, neg) < 0.1:
                return (f"the command is positive in {100 * pos:.0f} % and negative in {100 * neg:.0f} % of the "
                        "samples; comparing the directions needs at least 10 % each")
        return None

    def regressors(self, data):
        test = self.held_out(data)
        u, v = data["u"][test], data["v"][test]
        th = self._reversals(data)[1]
        direction = np.where(v > th, 1.0, np.where(v < -th, -1.0, 0.0))
        return {"the command u": u, "the measured velocity": v, "the direction of motion": direction}

    # -- models -----------------------------------------------------------------------

    @staticmethod
    def _simulate(causes, theta, data):
        p = dict(zip(_names(causes), theta))
        return simulate_servo(data["u"], data["dt"], p["k_mm_per_Vs"], p["tau_s"], p["x0_mm"], p["v0_mm_per_s"],
                              u0_V=p.get("u0_V", 0.0), vmax_mm_per_s=p.get("vmax_mm_per_s"),
                              width_mm=p.get("width_mm", 0.0), play_position=p.get("play_position", 0.0),
                              delay_s=p.get("delay_s", 0.0), k_neg_ratio=p.get("k_neg_ratio", 1.0))

    def _grid(self, cause, data):
        """Values of a cause's parameters to try, the neutral one (no effect) first; speed
        limits as commands (vmax / k, in V), the other parameters in their own units."""
        umax = float(np.max(np.abs(data["u"])))
        if cause == "dead-zone":
            return [[0.0]] + [[g] for g in (0.05, 0.15, 0.3, 0.5, 0.8, 1.3, 2.0) if g < 0.9 * umax]
        if cause == "velocity-saturation":
            return [[1.05 * umax]] + [[g * umax] for g in (0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95)]
        if cause == "backlash":
            return [[0.0, 0.0]] + [[g, 0.0] for g in (0.15, 0.4, 0.8, 1.4, 2.4, 4.0, 6.5)]
        if cause == "time-delay":
            return [[g] for g in (0.0, 0.01, 0.025, 0.045, 0.07, 0.1, 0.14, 0.19, 0.25, 0.33)]
        if cause == "asymmetric-gain":
            return [[g] for g in (1.0, 0.5, 0.6, 0.7, 0.8, 0.9, 1.12, 1.27, 1.45, 1.7, 2.0)]
        raise KeyError(cause)

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = tuple(c for c in _ORDER if c in causes)
        m = data["y"].size if part is None else int(part[-1]) + 1
        if part is not None and not np.array_equal(part, np.arange(m)):
            raise ValueError("Servo.fit: the part fitted must be the first samples of the record")
        key = (causes, m)
        cache = data["_fits"]
        if key in cache:
            return cache[key]
        problem = _Projection(causes, data, m)
        if start is not None:
            # a start from a fitted model's theta (the kind's parameter layout)
            z = problem.solve(problem.start(dict(zip(_names(causes), np.asarray(start, float)))))
        elif not causes:
            # a profile over tau, then a polish (tau is the only parameter left)
            starts = [problem.start({"tau_s": tau}) for tau in np.geomspace(max(0.3 * data["dt"], 0.003), 3.0, 24)]
            z = min(starts, key=problem.cost)
            z = problem.solve(z)
            if problem.evaluate(z)[1]["k_mm_per_Vs"] <= 0:
                raise NotIdentifiable("the carriage does not follow the command (no positive gain fits): "
                                      "k_mm_per_Vs cannot be identified")
        else:
            # extend the best sub-model already fitted (else the one without the last cause) by the
            # missing cause, from the best points of a grid over tau and the cause's parameters
            subsets = [tuple(c for c in causes if c != drop) for drop in causes]
            fitted = [(cache[(r, m)].cost, r) for r in subsets if (r, m) in cache]
            rest = min(fitted)[1] if fitted else subsets[-1]
            new = next(c for c in causes if c not in rest)
            base = self.fit(rest, data, part)
            bp = dict(base.parameters_all)
            taus = bp["tau_s"] * (np.array([0.7, 0.85, 1.0, 1.2]) if rest else
                                  np.r_[np.geomspace(0.015, 0.4, 8) / bp["tau_s"], 1.0])
            trials = []
            for i, g in enumerate(self._grid(new, data)):
                for tau in taus:
                    q = dict(bp)
                    q.update(zip(_PARAMS[new], g))
                    if new == "velocity-saturation":
                        q["vmax_mm_per_s"] = g[0] * bp["k_mm_per_Vs"]
                    q["tau_s"] = float(tau)
                    z = problem.start(q)
                    trials.append((problem.cost(z), i, z))
            trials.sort(key=lambda item: item[0])
            if trials[0][1] == 0:
                # "no effect" is best on the grid: a short search from there lets the other
                # parameters trade (a delay against tau, say)
                z = problem.solve(trials[0][2], max_nfev=8)
            else:
                z = min((problem.solve(t[2]) for t in trials[:2]), key=problem.cost)
        residual, params = problem.evaluate(z)
        names = _names(causes)
        theta = np.array([params[n] for n in names])
        shown = {n: float(params[n]) for n in names if n != "play_position"}
        model = FittedModel(causes, shown, lambda dd, th=theta, cs=causes: self._simulate(cs, th, dd), theta)
        model.parameters_all = params
        model.cost = float(residual @ residual)
        u = data["u"]
        ratio = max(params.get("k_neg_ratio", 1.0), 1.0)
        # the fastest speed the model commands; a limit above it does nothing
        model.top_speed_mm_per_s = float(params["k_mm_per_Vs"] * ratio * np.max(np.abs(u)))
        model.record_top_speed_mm_per_s = float(np.quantile(np.abs(data["v"]), 0.995))
        if "dead-zone" in causes:
            inside = np.abs(u) <= params["u0_V"]
            model.inside_fraction = float(np.mean(inside))
            rest = np.abs(data["v"]) < max(0.3, 0.1 * params["k_mm_per_Vs"] * params["u0_V"])
            model.inside_at_rest = float(np.mean(rest[inside])) if inside.any() else 0.0
            model.inside_linear_speed = (float(params["k_mm_per_Vs"] * np.sqrt(np.mean(u[inside] ** 2)))
                                         if inside.any() else 0.0)
        if start is None:
            cache[key] = model
        return model

    def held_out_prediction(self, model: FittedModel, data) -> np.ndarray:
        """The model's simulation over the held-out part, started from the measured position at the split."""
        train, test = self.split(data["y"].size)
        sim = np.asarray(model.predict(data), dtype=float)
        last = train[-_ANCHOR_SAMPLES:]
        return sim[test] + float(np.mean(data["y"][last] - sim[last]))

    def validate(self, causes, data) -> Validated:
        train, test = self.split(data["y"].size)
        model = self.fit(causes, data, part=train)
        return Validated(data["y"][test], self.held_out_prediction(model, data))

    def no_effect(self, cause, fitted, ctx=None):
        p = fitted.parameters
        if cause == "dead-zone":
            return p["u0_V"] < 0.005
        if cause == "velocity-saturation":
            return p["vmax_mm_per_s"] >= 0.98 * getattr(fitted, "top_speed_mm_per_s", math.inf)
        if cause == "backlash":
            return p["width_mm"] < 0.01
        if cause == "time-delay":
            return p["delay_s"] < 1e-3
        if cause == "asymmetric-gain":
            return abs(p["k_neg_ratio"] - 1.0) < 0.005
        return False

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        by = {s.regressor: s for s in before}
        p = fitted.parameters
        cut = f"cuts the held-out rms error by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        if cause == "dead-zone":
            if fitted.inside_fraction >= 0.02:
                return (f"where the command lies within +-{p['u0_V']:.3g} V ({100 * fitted.inside_fraction:.0f} % "
                        f"of the samples) the carriage is at rest {100 * fitted.inside_at_rest:.0f} % of the time, "
                        f"while the model without friction moves it at {fitted.inside_linear_speed:.2g} mm/s rms; "
                        f"Coulomb friction worth that dead zone {cut}")
            return (f"the carriage runs {p['k_mm_per_Vs'] * p['u0_V']:.2g} mm/s slower than the linear model "
                    f"wherever it moves, as if the command were {p['u0_V']:.3g} V smaller; Coulomb friction worth "
                    f"a dead zone of +-{p['u0_V']:.3g} V {cut}")
        if cause == "velocity-saturation":
            return (f"the carriage never goes faster than about {fitted.record_top_speed_mm_per_s:.3g} mm/s while "
                    f"the linear model commands up to {fitted.top_speed_mm_per_s:.3g} mm/s; a speed limit of "
                    f"{p['vmax_mm_per_s']:.3g} mm/s {cut}")
        if cause == "backlash":
            s = by["the direction of motion"]
            return (f"the held-out error steps with the direction of motion (which explains "
                    f"{100 * s.r_squared:.0f} % of it); play of {p['width_mm']:.3g} mm between screw and carriage {cut}")
        if cause == "time-delay":
            s = by["the measured velocity"]
            return (f"the simulation moves before the carriage does: its held-out error follows the velocity "
                    f"({100 * s.r_squared:.0f} % explained); a delay of {1000 * p['delay_s']:.0f} ms {cut}")
        ratio = p["k_neg_ratio"]
        return (f"the carriage moves {ratio:.3g} times as fast for a negative command as for a positive one; "
                f"a gain per direction {cut}")
