"""Experiment kind ``axis-dynamics``: the force on one platform axis predicted from its measured motion.

A record holds time, the motor's force (its current times K_t / r, N) and the motor encoder's
position (m), typically in closed loop.  The nominal model is the rigid axis ``M x'' + c x' = F``
(``M_kg``, ``c_Ns_per_m``, :func:`rigtools.physics.axis.rigid_plant`) in the inverse-dynamics form
of DESIGN section 5, fitted on the first two thirds of the samples kept and judged on the last
third every fs / (2 filter_Hz) samples, where a correct model's filtered noise is near independent.
Position and force pass through one zero-phase 2nd-order low-pass L, its corner the highest
frequency (up to min(100 Hz, fs/5)) where the counts' noise in the acceleration, (2 pi f)^4 q^2 /
(6 fs) a hertz, holds at most 0.1 % of its power below; velocity and acceleration are five-point
differences of L[x], every regressor is filtered by L, and ``y`` is L[F].  Each model fits the
force's lag to the motion (+-1.5 samples, a linear phase) as a nuisance.  Left out: rest (below
2 % of the 95th percentile of the speed, 20 counts/s, 10 ms each side: friction is indeterminate
there), 1 mm each side of a reversal (a compliance winds up against static friction), the ends.

Causes (:data:`CAUSES`; friction acts on the screw, its law :mod:`rigtools.physics.friction`):
``coulomb`` F_c sign(v); ``force-offset`` F0 (a sensor offset, a weight, friction higher one way);
``stribeck`` sign(v) (Fs - F_c) exp(-(v/vs)^2) (F_c = 0 without ``coulomb``); ``spring`` k (x -
x_mean); ``belt-resonance``: the encoder reads the motor and the force is the motor's, so the belt
of eq. (8) lies between them, G = x / x_m (:func:`rigtools.physics.axis.screw_over_motor`), and
``F = M (1 - rho) x_m'' + G [M rho x_m'' + c x_m'] + G f(v) + F0``.  G's pole (the locked-motor
mode) is what a position-controlled record determines, ``f_Hz``; the free-free ``free_Hz`` needs
rho too and is reported, not asserted.  No effect: a level or offset below 1 % of the force's
rms, a spring whose force over the travel is below that, a belt beyond the band or at rho = 1/2.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal
from scipy.optimize import lsq_linear, minimize_scalar

from rigtools import config
from rigtools.diagnosis.catalogue import Cause, Context
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, TimeSeriesKind, Validated
from rigtools.identification.hammer import encoder_band_Hz, fractional_delay, near_reversals, reversals, \
    five_point_derivative
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.axis import screw_over_motor_filter
from rigtools.physics.friction import stribeck_level
from rigtools.records import Record

__all__ = ["AxisDynamics", "CAUSES"]

_K = "kind.axis-dynamics."
config.register({
    # the record: sample rate [Hz] to differentiate twice, samples, duration [s] and travel [m]
    _K + "min_rate_Hz": 200.0, _K + "min_samples": 600, _K + "min_duration_s": 2.0, _K + "min_travel_m": 1e-5,
    # the band: at most filter_max_Hz and a share of the rate, at least filter_min_Hz, where the counts'
    # noise holds at most noise_share of the acceleration's power; Welch's segment, the filter's padding
    _K + "filter_max_Hz": 100.0, _K + "filter_rate_share": 0.2, _K + "filter_min_Hz": 10.0,
    _K + "noise_share": 1e-3, _K + "welch_segment": 1024, _K + "filter_padlen": 600,
    # left out: rest (below a share of the 95th percentile of the speed and a number of counts a
    # second, with a guard each side), the take-up at reversals, the filter's settling at the ends
    _K + "speed_quantile": 0.95, _K + "rest_share": 0.02, _K + "rest_counts_per_s": 20.0,
    _K + "rest_guard_s": 0.010, _K + "takeup_m": 1e-3, _K + "takeup_share": 0.05, _K + "edge_s": 0.15,
    # at least this many moving samples; at most this correlation of acceleration and speed
    _K + "min_moving": 300, _K + "max_correlation": 0.995,
    # the force's lag [samples]: searched within +-lag_span on a grid of lag_step
    _K + "lag_span": 1.5, _K + "lag_step": 0.5,
    # identifiable: friction needs a share of the motion each way; Stribeck (share of top speed, share
    # of samples) slow and fast and reversals; a spring counts and travel [m]; a belt a share of the
    # acceleration's power above belt_above_Hz
    _K + "direction_share": 0.1, _K + "slow": (0.4, 0.05), _K + "fast": (0.6, 0.1), _K + "min_reversals": 2,
    _K + "spring_counts": 200, _K + "spring_span_m": 5e-4, _K + "belt_above_Hz": 8.0, _K + "belt_power_share": 0.02,
    # no effect: below a share of the force's rms; a belt mode beyond a share of the band, or at rho's edge
    _K + "no_effect_share": 0.01, _K + "belt_band_edge": 0.79, _K + "rho_edge": 0.01,
    # the searches: vs between shares of the top speed on a grid (Brent to xatol in log vs); f_Hz up to a
    # share of the band, its start grid inside its bounds by fl_margin, starts fl_distinct apart (log)
    _K + "vs_shares": (0.002, 0.35), _K + "vs_grid": 9, _K + "vs_xatol": 0.01, _K + "fl_max_share": 0.8,
    _K + "fl_grid": 9, _K + "fl_margin": 1.2, _K + "fl_distinct": 0.25, _K + "belt_starts": 2,
    _K + "search": {"max_nfev": 15, "diff_step": 1e-3, "ftol": 1e-5, "xtol": 1e-5},
})

_ORDER = ("coulomb", "force-offset", "stribeck", "spring", "belt-resonance")
#: The linear parameters of every model: the nominal ones, and the hump Fs - F_c.
_LINEAR = (Parameter("M_kg", 1e-6, math.inf, summary="the axis's mass at the upper base"),
           Parameter("c_Ns_per_m", 0.0, math.inf, summary="the viscous coefficient"),
           Parameter("hump_N", 0.0, math.inf, summary="the Stribeck hump, Fs - F_c"))
#: The search's nuisances: the force's lag [samples] and the belt's inertia ratio and damping.
_LAG = Parameter("lag", -1.5, 1.5, summary="the force's lag behind the motion [samples]")
_BELT = (Parameter("screw_ratio", 0.5, 0.98, starts=(0.6, 0.8, 0.92),
                   summary="the screw side's share of the inertia (at least half: table and screw)"),
         Parameter("zeta", 0.003, 0.4, log=True, starts=(0.05,), summary="the belt mode's damping ratio"))

_CUT = " cuts the held-out rms error of the force by {reduction_pct:.0f} % (p = {p_value:.1g})"
CAUSES = {
    "coulomb": Cause("coulomb", (Parameter("Fc_N", 0.0, math.inf, no_effect=0.0),),
                     "Coulomb friction: a force of constant size against the motion",
                     "the force the model leaves over steps with the direction of motion (sign v explains "
                     "{r2[the direction of motion]:.0f} % of it); a friction of constant size against the motion" + _CUT),
    "force-offset": Cause("force-offset", (Parameter("F0_N", -math.inf, math.inf, no_effect=0.0),),
                          "a constant part of the force moves nothing (a current-sensor offset, an unbalanced "
                          "weight, or friction that is higher in one direction)",
                          "the force holds a constant part that moves nothing; an offset" + _CUT),
    "stribeck": Cause("stribeck", (Parameter("Fs_N", 0.0, math.inf),
                                   Parameter("vs_m_per_s", 1e-6, 1.0, log=True, no_effect=math.inf)),
                      "Stribeck friction: the friction is higher near rest and falls with speed",
                      "the friction is higher near rest than at speed; a Stribeck term" + _CUT),
    "spring": Cause("spring", (Parameter("k_N_per_m", -math.inf, math.inf, no_effect=0.0),),
                    "a spring pulls the upper base toward a rest position",
                    "the force the model leaves over follows the position (a cubic in x explains "
                    "{r2[the position]:.0f} % of it); a spring" + _CUT),
    "belt-resonance": Cause("belt-resonance", (Parameter("f_Hz", 3.0, 1e3, log=True, no_effect=math.inf),),
                            "the belt between motor and screw is compliant: the force, read at the motor, sees "
                            "the two-inertia axis with its free-free mode",
                            "force and motor position are not one mass apart: the screw side swings on the belt "
                            "against the motor (with the motor torque-free, the free-free mode is at "
                            "{free_Hz:.3g} Hz); the two-inertia axis" + _CUT, nuisance=_BELT, dof=1),
}
_BOUNDS = {p.name: (p.lower, p.upper) for p in _LINEAR + tuple(q for c in CAUSES.values() for q in c.parameters)}


def _cfg(name):
    return config.get(_K + name)


class AxisDynamics(TimeSeriesKind):
    """The ``axis-dynamics`` kind: force from measured motion (see the module docstring).

    Attributes
    ----------
    causes : dict
        :data:`CAUSES`, on the nominal parameters ``("M_kg", "c_Ns_per_m")``.
    """

    name = "axis-dynamics"
    nominal_parameters = ("M_kg", "c_Ns_per_m")
    causes = CAUSES
    output = "filtered force L[F] [N]"
    abscissa = "time [s]"
    correlated = False

    # -- data -------------------------------------------------------------------------
    def prepare(self, record: Record):
        where = record.path or "record"
        t, F, x = (np.asarray(record[c], dtype=float) for c in ("time", "force", "position"))
        n, dt = t.size, float(np.median(np.diff(t)))
        fs = 1 / dt
        if fs < _cfg("min_rate_Hz"):
            raise NotIdentifiable(f"{where}: sampled at {fs:.4g} Hz; the inverse dynamics needs at least "
                                  f"{_cfg('min_rate_Hz'):g} Hz to differentiate the position twice")
        if n < _cfg("min_samples") or n * dt < _cfg("min_duration_s"):
            raise NotIdentifiable(f"{where}: a record of {n} samples ({n * dt:.3g} s) is too short: M_kg and "
                                  "c_Ns_per_m are fitted on two thirds and judged on the last third, which needs "
                                  "at least 2 s and 600 samples")
        steps = np.abs(np.diff(x))
        steps = steps[steps > 0]
        quantum = float(np.min(steps)) if steps.size else 0
        if steps.size == 0 or np.ptp(x) < max(50 * quantum, _cfg("min_travel_m")):
            raise NotIdentifiable(f"{where}: the axis does not move (the position spans {np.ptp(x) * 10 ** 6:.3g} um): "
                                  "M_kg and c_Ns_per_m cannot be identified")
        if np.ptp(F) == 0:
            raise NotIdentifiable(f"{where}: the force is constant throughout: nothing drives the axis")
        fc = encoder_band_Hz(x, dt, quantum, min(_cfg("filter_max_Hz"), _cfg("filter_rate_share") * fs),
                             _cfg("noise_share"), _cfg("filter_min_Hz"), _cfg("welch_segment"))
        b, a = signal.butter(2, fc / (fs / 2))
        L = lambda z: signal.filtfilt(b, a, z, padtype="odd", padlen=min(_cfg("filter_padlen"), n - 1))
        x0 = float(x[0])
        xf = L(x - x0)
        v = five_point_derivative(xf, dt)
        acc = five_point_derivative(v, dt)
        Ff = L(F)
        v95 = float(np.quantile(np.abs(v), _cfg("speed_quantile")))
        rest = max(_cfg("rest_share") * v95, _cfg("rest_counts_per_s") * quantum)
        guard = int(round(_cfg("rest_guard_s") * fs))
        still = np.abs(v) <= rest
        moving = ~(np.convolve(still.astype(float), np.ones(2 * guard + 1), mode="same") > 0) if guard > 0 else ~still
        takeup = min(_cfg("takeup_m"), _cfg("takeup_share") * float(np.ptp(xf)))
        if takeup > 0:
            moving &= ~near_reversals(xf, v, rest, takeup)
        edge = int(round(_cfg("edge_s") * fs))
        keep = moving.copy()
        keep[:edge] = False
        keep[n - edge:] = False
        if keep.sum() < _cfg("min_moving"):
            raise NotIdentifiable(f"{where}: the axis moves in only {keep.sum()} samples (faster than "
                                  f"{rest * 1000:.3g} mm/s, away from rest and the record's ends): too few to identify "
                                  "M_kg and c_Ns_per_m")
        if np.std(acc[keep]) == 0 or np.std(v[keep]) == 0:
            raise NotIdentifiable(f"{where}: the motion is unexciting: the acceleration or the speed does not vary")
        corr = abs(np.corrcoef(acc[keep], v[keep])[0, 1])
        if corr > _cfg("max_correlation"):
            raise NotIdentifiable(f"{where}: acceleration and speed move together (correlation {corr:.3f}): M_kg "
                                  "cannot be told from c_Ns_per_m")
        idx = np.flatnonzero(keep)
        ctx = Context({"t": t, "dt": dt, "fs": fs, "filter_Hz": fc, "L": L, "x": xf + x0, "xf": xf, "v": v,
                       "a": acc, "F": F, "Ff": Ff, "keep": idx, "y": Ff[idx], "rest_m_per_s": rest,
                       "quantum_m": quantum, "v95": v95, "x_mean_f": float(np.mean(xf[idx]))}, record)
        ctx.memo.update(cols={"sign": L(np.sign(v))}, fits={})
        return ctx

    # -- identifiability --------------------------------------------------------------
    def not_identifiable(self, cause, data):
        v = data["v"][data["keep"]]
        if cause in ("coulomb", "stribeck"):
            pos, neg = np.mean(v > 0), np.mean(v < 0)
            if min(pos, neg) < _cfg("direction_share"):
                return (f"the axis moves forward in {100 * pos:.0f} % and backward in {100 * neg:.0f} % of the "
                        "samples it moves in: friction against the motion cannot be told from a force offset "
                        "without at least 10 % in each direction")
        if cause == "stribeck":
            (slow, low_need), (fast, high_need) = _cfg("slow"), _cfg("fast")
            low, high = np.mean(np.abs(v) < slow * data["v95"]), np.mean(np.abs(v) > fast * data["v95"])
            turns = len(reversals(v, data["rest_m_per_s"]))
            if turns < _cfg("min_reversals") or low < low_need or high < high_need:
                return (f"the record holds {turns} reversal(s), {100 * low:.0f} % of its moving samples "
                        f"below 40 % of its top speed and {100 * high:.0f} % above 60 % of it: a friction that "
                        "falls with speed needs at least 2 reversals, 5 % slow and 10 % fast")
        if cause == "spring":
            span = float(np.ptp(data["x"][data["keep"]]))
            if span < max(_cfg("spring_counts") * data["quantum_m"], _cfg("spring_span_m")):
                return (f"the position spans {span * 1000:.3g} mm: too little to tell a spring from a force offset "
                        "(0.5 mm and 200 counts are needed)")
        if cause == "belt-resonance":
            a = data["a"]
            f, p = signal.welch(a - a.mean(), fs=data["fs"], nperseg=min(_cfg("welch_segment"), a.size))
            share = float(np.sum(p[f > _cfg("belt_above_Hz")]) / np.sum(p)) if np.sum(p) > 0 else 0
            if share < _cfg("belt_power_share"):
                return (f"{100 * share:.1f} % of the acceleration's power lies above 8 Hz: a belt mode would show only "
                        "as a share of the mass, and f_Hz cannot be identified (2 % are needed)")
        return None

    def held_out(self, data) -> np.ndarray:
        step = max(1, int(round(data["fs"] / (2 * data["filter_Hz"]))))
        return self.split(data["y"].size)[1][::step]

    def validate(self, causes, data) -> Validated:
        train, _ = self.split(data["y"].size)
        test = self.held_out(data)
        y_hat = np.asarray(self.fit(causes, data, part=train).predict(data), dtype=float)
        return Validated(data["y"][test], y_hat[test])

    def regressors(self, data):
        k = data["keep"][self.held_out(data)]
        v = data["v"][k]
        return {"the direction of motion": np.sign(v), "the velocity": v,
                "the position": data["x"][k], "the acceleration": data["a"][k]}

    # -- models -----------------------------------------------------------------------
    @staticmethod
    def _column(data, key, fn):
        cache = data.memo.setdefault("cols", {})
        return cache[key] if key in cache else cache.setdefault(key, fn())

    def _design(self, causes, data, vs=None, belt=None, c_per_M=0):
        """Columns (full length, filtered) and their names for the linear parameters."""
        L = data["L"]
        a, v, xf = data["a"], data["v"], data["xf"]
        sgn = self._column(data, "sign", lambda: L(np.sign(v)))
        G, inertia, v_s, x_s = None, a, v, xf
        if belt is not None:
            f0, rho, zeta = belt
            b, den = screw_over_motor_filter(f0, rho, zeta, c_per_M, data["fs"])
            zi = signal.lfilter_zi(b, den)
            G = lambda z: signal.lfilter(b, den, z, zi=zi * z[0])[0]
            a_s, v_s, x_s = G(a), G(v), G(xf)
            # friction acts on the screw: its argument is the screw's speed, its force goes through the belt
            inertia, sgn = (1 - rho) * a + rho * a_s, G(sgn)
        cols, names = [inertia, v_s], ["M_kg", "c_Ns_per_m"]
        if "coulomb" in causes:
            cols, names = cols + [sgn], names + ["Fc_N"]
        if "stribeck" in causes:
            hump = lambda: L(np.sign(v) * stribeck_level(v, 0, 1, vs))
            cols, names = cols + [self._column(data, ("hump", vs), hump) if G is None else G(hump())], names + ["hump_N"]
        if "spring" in causes:
            # about the record's mean position: a rest position elsewhere adds a constant, an offset
            cols, names = cols + [x_s - data["x_mean_f"]], names + ["k_N_per_m"]
        if "force-offset" in causes:
            cols, names = cols + [np.ones_like(a)], names + ["F0_N"]
        return np.column_stack(cols), names

    @staticmethod
    def _solve(X, names, y, rows):
        lo, hi = (np.array([_BOUNDS[n][i] for n in names]) for i in (0, 1))
        A = X[rows]
        coef = np.linalg.lstsq(A, y, rcond=None)[0]
        if np.any(coef < lo) or np.any(coef > hi):
            scale = np.sqrt(np.mean(A * A, axis=0))
            scale[scale == 0] = 1
            coef = lsq_linear(A / scale, y, bounds=(lo * scale, hi * scale), method="bvls").x / scale
        r = y - A @ coef
        return coef, float(r @ r)

    def _evaluate(self, causes, data, rows, vs=None, belt=None, lag=0):
        """Linear parameters by bounded least squares on ``rows`` of the kept samples, for given nonlinear
        parameters and lag; the belt filter's c/M iterated to agree with the fit.  Returns the
        coefficients, their names, the cost, the design and the c/M used."""
        y, idx = data["y"][rows], data["keep"][rows]
        c_per_M = 0
        for i in range(2 if belt is not None else 1):
            if i:
                c_per_M = coef[1] / coef[0]
            X, names = self._design(causes, data, vs, belt, c_per_M)
            X = fractional_delay(X, lag)
            coef, cost = self._solve(X, names, y, idx)
        return coef, names, cost, X, c_per_M

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = tuple(c for c in _ORDER if c in causes)
        m = data["y"].size if part is None else int(part[-1]) + 1
        cache = data.memo.setdefault("fits", {})
        if (causes, m) in cache and start is None:
            return cache[(causes, m)]
        rows = np.arange(m)
        if "stribeck" in causes or "belt-resonance" in causes:
            nl = self._nonlinear(causes, data, rows)
        else:
            nl = {"lag": self._best_lag(causes, data, rows)}
        vs, belt, lag = nl.get("vs"), nl.get("belt"), nl["lag"]
        coef, names, cost, _, c_per_M = self._evaluate(causes, data, rows, vs, belt, lag)
        p = dict(zip(names, (float(c) for c in coef)))
        params = {k: p[k] for k in ("M_kg", "c_Ns_per_m", "Fc_N", "F0_N") if k in p}
        if "stribeck" in causes:
            params.update(Fs_N=p["hump_N"] + p.get("Fc_N", 0), vs_m_per_s=float(vs))
        if "spring" in causes:
            params["k_N_per_m"] = p["k_N_per_m"]
        if belt is not None:
            f0, rho, zeta = belt
            params.update(f_Hz=float(f0 * math.sqrt(1 - rho)), free_Hz=float(f0), screw_ratio=float(rho),
                          zeta=float(zeta))
        params["lag_s"] = lag * data["dt"]
        theta = np.array(coef, dtype=float)

        def predict(dd, cs=causes, th=theta, vs=vs, belt=belt, cpm=c_per_M, lag=lag):
            X, _ = self._design(cs, dd, vs, belt, cpm)
            return fractional_delay(X, lag)[dd["keep"]] @ th

        model = FittedModel(causes, params, predict, theta)
        model.cost, model.nonlinear = cost, nl
        if start is None:
            cache[(causes, m)] = model
        return model

    def _warm_starts(self, causes, data, m):
        """Nonlinear parameters of fits already made: the same causes on another part, then the largest
        fitted subset of these causes (on this part first)."""
        out = []
        for (cs, mm), model in data.memo["fits"].items():
            if cs == causes and mm != m:
                out.append((0, model.nonlinear))
            elif cs != causes and set(cs) < set(causes) and model.nonlinear:
                out.append((1 + (mm != m) + (len(causes) - len(cs)), model.nonlinear))
        out.sort(key=lambda item: item[0])
        return [nl for _, nl in out]

    def _best_lag(self, causes, data, rows, vs=None, belt=None):
        """The force's lag [samples] on a grid of ``lag_step`` within +-``lag_span``, refined by a parabola."""
        span, step = _cfg("lag_span"), _cfg("lag_step")
        grid = np.arange(-span, span + step / 2, step)
        costs = np.array([self._evaluate(causes, data, rows, vs, belt, g)[2] for g in grid])
        j = int(np.argmin(costs))
        if 0 < j < grid.size - 1:
            den = costs[j - 1] - 2 * costs[j] + costs[j + 1]
            d = (costs[j - 1] - costs[j + 1]) / 2 / den if den > 0 else 0
            return float(grid[j] + step * np.clip(d, -1 / 2, 1 / 2))
        return float(grid[j])

    def _vs_space(self, data):
        (lo, hi), v95 = _cfg("vs_shares"), data["v95"]
        return CAUSES["stribeck"].space["vs_m_per_s"].with_(lower=max(lo * v95, 2 * data["rest_m_per_s"]),
                                                            upper=hi * v95)

    def _nonlinear(self, causes, data, rows):
        """The nonlinear parameters and the force's lag: from a fit already made, else a grid; then a bounded
        search with the linear parameters solved inside."""
        vs_p = self._vs_space(data)
        warm = self._warm_starts(causes, data, rows.size)
        lag0 = warm[0].get("lag", 0) if warm else self._best_lag((), data, rows)
        if "belt-resonance" not in causes:
            # Stribeck's speed on a grid at the lag of the nearest model, then the lag, then the speed
            def cost_vs(lv, lag):
                return self._evaluate(causes, data, rows, vs=math.exp(lv), lag=lag)[2]
            grid = np.linspace(math.log(vs_p.lower), math.log(vs_p.upper), _cfg("vs_grid"))
            j = int(np.argmin([cost_vs(g, lag0) for g in grid]))
            lag = self._best_lag(causes, data, rows, vs=math.exp(grid[j]))
            res = minimize_scalar(lambda lv: cost_vs(lv, lag), bounds=(grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]),
                                  method="bounded", options={"xatol": _cfg("vs_xatol")})
            return {"vs": math.exp(res.x) if res.fun < cost_vs(grid[j], lag) else math.exp(grid[j]), "lag": lag}
        # belt: f_Hz = f0 sqrt(1 - rho), the pole of G, with the inertia ratio, damping and lag [+ vs]
        f_p = CAUSES["belt-resonance"].parameters[0].with_(upper=_cfg("fl_max_share") * data["filter_Hz"])
        space = ParameterSpace((f_p,) + _BELT + (_LAG.with_(lower=-_cfg("lag_span"), upper=_cfg("lag_span")),)
                               + ((vs_p,) if "stribeck" in causes else ()))
        idx = data["keep"][rows]

        def resid(p):
            rho = p["screw_ratio"]
            coef, _, _, X, _ = self._evaluate(causes, data, rows, vs=p.get("vs_m_per_s"),
                                              belt=(p["f_Hz"] / math.sqrt(1 - rho), rho, p["zeta"]), lag=p["lag"])
            return data["y"][rows] - X[idx] @ coef

        def point(nl):
            f0, rho, zeta = nl["belt"]
            out = {"f_Hz": f0 * math.sqrt(1 - rho), "screw_ratio": rho, "zeta": zeta, "lag": nl.get("lag", lag0)}
            return out | ({"vs_m_per_s": nl.get("vs", math.sqrt(vs_p.lower * vs_p.upper))} if "stribeck" in causes else {})

        starts = [point(nl) for nl in warm if "belt" in nl][:1]
        if not (starts and any(cs == causes for (cs, mm) in data.memo["fits"] if mm != rows.size)):
            lag_0 = float(np.clip(lag0, -_cfg("lag_span"), _cfg("lag_span")))
            vs0 = {"vs_m_per_s": warm[0]["vs"] if warm and "vs" in warm[0] else math.sqrt(vs_p.lower * vs_p.upper)}
            margin = _cfg("fl_margin")
            trial = []
            for fl in np.geomspace(f_p.lower * margin, f_p.upper / margin, _cfg("fl_grid")):
                for rho in _BELT[0].starts:
                    z = {"f_Hz": float(fl), "screw_ratio": rho, "zeta": _BELT[1].starts[0], "lag": lag_0}
                    z |= vs0 if "stribeck" in causes else {}
                    r = resid(z)
                    trial.append((float(r @ r), fl, z))
            seen = []
            for _, fl, z in sorted(trial, key=lambda item: item[0]):
                if all(abs(math.log(fl / g)) > _cfg("fl_distinct") for g in seen):
                    starts.append(z)
                    seen.append(fl)
                if len(seen) == _cfg("belt_starts"):
                    break
        best = multistart_least_squares(resid, space, starts, **_cfg("search")).values
        rho = best["screw_ratio"]
        out = {"belt": (best["f_Hz"] / math.sqrt(1 - rho), rho, best["zeta"]), "lag": best["lag"]}
        return out | ({"vs": best["vs_m_per_s"]} if "stribeck" in causes else {})

    # -- judgement --------------------------------------------------------------------
    def no_effect(self, cause, fitted, ctx=None):
        """A friction level or an offset below ``no_effect_share`` of the force's rms, a spring whose force
        over the record's travel is below that, or a belt mode beyond the band: no effect."""
        p = fitted.parameters
        small = _cfg("no_effect_share") * float(np.std(ctx["y"]))
        if cause == "coulomb":
            return p["Fc_N"] < small
        if cause == "force-offset":
            return abs(p["F0_N"]) < small
        if cause == "stribeck":
            return p["Fs_N"] - p.get("Fc_N", 0) < small
        if cause == "spring":
            return abs(p["k_N_per_m"]) * float(np.std(ctx["x"][ctx["keep"]])) < small
        if cause == "belt-resonance":
            # a frequency beyond the band, or a fit run to the edge of the inertia ratio: no resonance
            return (p["f_Hz"] >= _cfg("belt_band_edge") * ctx["filter_Hz"]
                    or p["screw_ratio"] <= _BELT[0].lower + _cfg("rho_edge"))
        return False
