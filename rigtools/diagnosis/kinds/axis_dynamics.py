"""Experiment kind ``axis-dynamics``: the force on one platform axis predicted from its measured motion.

A record holds time, the force the motor applies (its measured current times
K_t / r, in N) and the position read by the motor's encoder (m), typically
under closed-loop position control.  The nominal model is the rigid axis

    M x'' + c x' = F                                   (``M_kg``, ``c_Ns_per_m``)

in the **inverse-dynamics form** DESIGN section 5 allows: the force is predicted
from the measured motion.  Every model is fitted on the first two thirds of the
samples kept (below) and judged on the last third.

Derivatives and the band.  The encoder quantises the position, so x'' by
differences is noise at high frequency, and noise in a regressor biases least
squares toward zero by its share of the regressor's power (errors in variables).
Position and force pass through the same zero-phase low-pass L (a 2nd-order
Butterworth run forwards and backwards), whose corner ``filter_Hz`` is the
highest frequency, up to min(100 Hz, fs/5), at which the counts' noise in the
acceleration, (2 pi f)^4 q^2 / (6 fs) a hertz, holds at most 0.1 % of the
acceleration's power below it.  Velocity and acceleration are five-point
differences of L[x]; every regressor is filtered by L too, those nonlinear in
the motion (sign v) included, so that L[F] = M L[x''] + c L[x'] + F_c L[sign x']
+ ... holds for the linear-in-parameters models.  The judged output ``y`` is L[F].

The force's lag.  A drive's current and its encoder are not read at quite the
same instant, and the current a sample holds was applied over the interval
before it: each model fits the force's lag to the motion (within +-1.5 samples,
a linear phase applied to its regressors) as a nuisance, so that no cause is
credited with fixing the timing.

Closed loop.  Under position control the force answers the position error, so
the force's noise at one instant moves the axis later, and with a non-causal
filter the regressors at t carry a trace of the noise at t.  Least squares is
then biased by the noise's share of the band, small when the excitation (the
reference the loop follows) dominates it; a record does not hold the reference,
so an instrumental variable is not at hand, and the held-out judgement guards
against what bias remains.  The hidden-effect tests run on closed-loop records.

Samples left out (the same for every model).  At rest friction is indeterminate
(anything within the static level holds the axis): samples slower than 2 % of
the speed's 95th percentile (at least 20 counts a second) go, with 10 ms on each
side.  Within 1 mm of a reversal, on both sides, a compliance between motor and
screw winds up against static friction while the screw stands (the platform's
belt takes 0.3 mm): those go too.  And the filter's settling at both ends.

Held-out errors are taken every fs / (2 filter_Hz) samples, where the filtered
noise of a correct model is close to independent; the kind declares them
uncorrelated, and the engine's tests count them so.

Causes (each an extension of the nominal model; friction acts on the screw):

* ``coulomb`` (``Fc_N``): Coulomb friction F_c sign(v);
* ``force-offset`` (``F0_N``): a constant in the force that moves nothing (the
  current sensor's offset, an unbalanced weight, a friction level higher in one
  direction: F_c+ and F_c- are F_c sign v plus (F_c+ - F_c-) / 2);
* ``stribeck`` (``Fs_N``, ``vs_m_per_s``): the static level Fs at rest falling to
  the Coulomb level, sign(v) (Fs - F_c) exp(-(v/vs)^2); without ``coulomb`` in the
  model F_c = 0 (full-film lubrication, friction vanishing with speed);
* ``spring`` (``k_N_per_m``): a spring on the upper base (a pneumatic balance,
  a cable), k (x - x_mean) about the record's mean position; a rest position
  elsewhere adds a constant force, which is reported as ``force-offset``;
* ``belt-resonance`` (``f_Hz``; internal ``free_Hz``, ``screw_ratio``, ``zeta``):
  the encoder reads the motor and the force is the motor's, so a compliant belt
  puts the two-inertia axis of eq. (8) between them.  With the screw side a
  share rho >= 1/2 of the mass, the belt stiffness k = w0^2 rho (1 - rho) M for
  the free-free mode w0 (``free_Hz``) and its damping zeta, the upper base
  follows the motor through G(s) = (c_b s + k) / (rho M s^2 + (c + c_b) s + k),
  and the force is

      F = M (1 - rho) x_m'' + G [M rho x_m'' + c x_m'] + G f(v) + F0,

  f the friction and spring forces at the screw.  G's pole, w0 sqrt(1 - rho) =
  sqrt(k / J*), is the screw side swinging on the belt against the motor (the
  locked-motor frequency of :func:`rigtools.physics.axis.belt_modes`);
  it is what a position-controlled record determines, and it is ``f_Hz``.
  The free-free frequency, which the hammer test measures, needs rho as well,
  which such a record determines only roughly: it is reported, not asserted.

No effect: a friction level or offset below 1 % of the force's rms, a spring
whose force over the record's travel is below that, a belt whose frequency lies
beyond the band or whose fit runs to rho = 1/2.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal
from scipy.optimize import least_squares, lsq_linear, minimize_scalar

from rigtools.figures.style import COLORS, PlotHandle
from rigtools.records import Record
from rigtools.diagnosis.engine import CauseInfo, FittedModel, NotIdentifiable, Structure, TimeSeriesKind, Validated

__all__ = ["AxisDynamics", "belt_filter", "plot_held_out_force"]

TAU = 2.0 * math.pi
_ORDER = ("coulomb", "force-offset", "stribeck", "spring", "belt-resonance")
_REST_GUARD_S = 0.010
_EDGE_S = 0.15
_TAKEUP_M = 1.0e-3
_FILTER_MAX_HZ = 100.0
_LAG_SPAN = 1.5
_NO_EFFECT_SHARE = 0.01
_RHO_MIN = 0.5        # the screw side (table and screw) carries at least half of the inertia


def belt_filter(f_Hz: float, screw_ratio: float, zeta: float, c_per_M: float, fs: float):
    """G(z): the upper base's travel over the motor's, by Tustin prewarped at G's pole
    (see the module docstring).  Returns (b, a) for :func:`scipy.signal.lfilter`."""
    w0 = TAU * f_Hz
    rho = screw_ratio
    kk = w0 ** 2 * rho * (1.0 - rho)                 # k / M
    cb = 2.0 * zeta * w0 * rho * (1.0 - rho)         # c_b / M
    wl = math.sqrt(kk / rho)
    K = wl / math.tan(wl / (2.0 * fs)) if wl < 0.95 * math.pi * fs else 2.0 * fs
    # s = K (1 - 1/z) / (1 + 1/z) in (cb s + kk) / (rho s^2 + (c/M + cb) s + kk)
    a1 = c_per_M + cb
    b = np.array([cb * K + kk, 2.0 * kk, kk - cb * K])
    a = np.array([rho * K * K + a1 * K + kk, 2.0 * (kk - rho * K * K), rho * K * K - a1 * K + kk])
    return b / a[0], a / a[0]


def _derivative(z, dt):
    """dz/dt by the five-point central difference (gain error (w T)^4 / 30), np.gradient at the ends."""
    d = np.gradient(z, dt)
    if z.size > 4:
        d[2:-2] = (z[:-4] - 8.0 * z[1:-3] + 8.0 * z[3:-1] - z[4:]) / (12.0 * dt)
    return d


def _band(x, dt, quantum, f_max, share=1e-3, f_min=10.0):
    """The low-pass's corner [Hz]: the highest frequency up to ``f_max`` at which the encoder's
    quantisation noise in the acceleration, (2 pi f)^4 q^2 / (6 f_s) a hertz, holds at most ``share``
    of the acceleration's power below it.  Noise in a regressor biases least squares toward zero
    by about that share (errors in variables), so the band ends where the counts stop resolving
    the motion."""
    fs = 1.0 / dt
    a = _derivative(_derivative(x - x[0], dt), dt)[4:-4]
    f, p = signal.welch(a - a.mean(), fs=fs, nperseg=min(1024, a.size))
    noise = (TAU * f) ** 4 * quantum ** 2 / (6.0 * fs)
    sig = np.clip(p - noise, 0.0, None)
    df = f[1] - f[0]
    cum_s, cum_n = np.cumsum(sig) * df, np.cumsum(noise) * df
    ok = (cum_n <= share * cum_s) & (f >= f_min) & (f <= f_max)
    return float(f[ok].max()) if ok.any() else float(f_min)


def _shift(X, lag):
    """Columns delayed by ``lag`` samples, X(t - lag T), by a linear phase in the frequency domain:
    exact for signals band-limited below the Nyquist frequency (the columns are low-passed), and,
    unlike an interpolation between samples, without smoothing (which would favour half-sample
    lags whenever the columns carry noise)."""
    if lag == 0.0:
        return X
    n = X.shape[0]
    phase = np.exp(-2j * np.pi * np.fft.rfftfreq(n) * lag)
    return np.fft.irfft(np.fft.rfft(X, axis=0) * phase[:, None], n=n, axis=0)


def _taking_up(x, v, rest, distance):
    """True within ``distance`` (in travel) of a reversal, on both sides of it: while a compliance
    between motor and screw winds up against static friction the screw stands and the motor moves.
    Both sides, so that the samples kept hold as much acceleration as deceleration.  A reversal is
    where the speed changes sign beyond +-``rest``."""
    n = x.size
    out = np.zeros(n, dtype=bool)
    state, turns = 0, []
    for i, vi in enumerate(v.tolist()):
        if vi > rest and state != 1:
            if state == -1:
                turns.append(i)
            state = 1
        elif vi < -rest and state != -1:
            if state == 1:
                turns.append(i)
            state = -1
    if not turns:
        return out
    # the reversal's position: the extreme of x between the two crossings of +-rest around it
    bounds = [0] + turns + [n]
    for j, i in enumerate(turns):
        lo, hi = bounds[j], bounds[j + 2]
        seg = x[lo:hi]
        k = lo + int(np.argmax(seg) if x[i] > x[lo] else np.argmin(seg))
        near = np.abs(x[lo:hi] - x[k]) < distance
        out[lo:hi] |= near
    return out


class AxisDynamics(TimeSeriesKind):
    name = "axis-dynamics"
    nominal_parameters = ("M_kg", "c_Ns_per_m")
    causes = {
        "coulomb": CauseInfo(
            "coulomb", ("Fc_N",),
            "Coulomb friction: a force of constant size against the motion"),
        "force-offset": CauseInfo(
            "force-offset", ("F0_N",),
            "a constant part of the force moves nothing (a current-sensor offset, an unbalanced "
            "weight, or friction that is higher in one direction)"),
        "stribeck": CauseInfo(
            "stribeck", ("Fs_N", "vs_m_per_s"),
            "Stribeck friction: the friction is higher near rest and falls with speed"),
        "spring": CauseInfo(
            "spring", ("k_N_per_m",),
            "a spring pulls the upper base toward a rest position"),
        "belt-resonance": CauseInfo(
            "belt-resonance", ("f_Hz",),
            "the belt between motor and screw is compliant: the force, read at the motor, sees the "
            "two-inertia axis with its free-free mode"),
    }

    # -- data -------------------------------------------------------------------------

    def prepare(self, record: Record):
        where = record.path or "record"
        t = np.asarray(record["time"], dtype=float)
        F = np.asarray(record["force"], dtype=float)
        x = np.asarray(record["position"], dtype=float)
        n = t.size
        dt = float(np.median(np.diff(t)))
        fs = 1.0 / dt
        duration = n * dt
        if fs < 200.0:
            raise NotIdentifiable(f"{where}: sampled at {fs:.4g} Hz; the inverse dynamics needs at least 200 Hz "
                                  "to differentiate the position twice")
        if n < 600 or duration < 2.0:
            raise NotIdentifiable(f"{where}: a record of {n} samples ({duration:.3g} s) is too short: M_kg and "
                                  "c_Ns_per_m are fitted on two thirds and judged on the last third, which needs "
                                  "at least 2 s and 600 samples")
        steps = np.abs(np.diff(x))
        steps = steps[steps > 0]
        quantum = float(np.min(steps)) if steps.size else 0.0
        if steps.size == 0 or np.ptp(x) < max(50 * quantum, 1e-5):
            raise NotIdentifiable(f"{where}: the axis does not move (the position spans {np.ptp(x) * 1e6:.3g} um): "
                                  "M_kg and c_Ns_per_m cannot be identified")
        if np.ptp(F) == 0:
            raise NotIdentifiable(f"{where}: the force is constant throughout: nothing drives the axis")
        fc = _band(x, dt, quantum, min(_FILTER_MAX_HZ, 0.2 * fs))
        b, a = signal.butter(2, fc / (0.5 * fs))
        L = lambda z: signal.filtfilt(b, a, z, padtype="odd", padlen=min(3 * 200, n - 1))
        x0 = float(x[0])
        xf = L(x - x0)
        v = _derivative(xf, dt)
        acc = _derivative(v, dt)
        Ff = L(F)
        speed = np.abs(v)
        v95 = float(np.quantile(speed, 0.95))
        rest = max(0.02 * v95, 20.0 * quantum)
        moving = speed > rest
        guard = int(round(_REST_GUARD_S * fs))
        if guard > 0:
            still = ~moving
            grown = np.convolve(still.astype(float), np.ones(2 * guard + 1), mode="same") > 0
            moving = ~grown
        takeup = min(_TAKEUP_M, 0.05 * float(np.ptp(xf)))
        if takeup > 0:
            moving &= ~_taking_up(xf, v, rest, takeup)
        edge = int(round(_EDGE_S * fs))
        keep = moving.copy()
        keep[:edge] = False
        keep[n - edge:] = False
        if keep.sum() < 300:
            raise NotIdentifiable(f"{where}: the axis moves in only {keep.sum()} samples (faster than "
                                  f"{rest * 1e3:.3g} mm/s, away from rest and the record's ends): too few to identify "
                                  "M_kg and c_Ns_per_m")
        sa, sv = np.std(acc[keep]), np.std(v[keep])
        if sa == 0 or sv == 0:
            raise NotIdentifiable(f"{where}: the motion is unexciting: the acceleration or the speed does not vary")
        corr = abs(np.corrcoef(acc[keep], v[keep])[0, 1])
        if corr > 0.995:
            raise NotIdentifiable(f"{where}: acceleration and speed move together (correlation {corr:.3f}): M_kg "
                                  "cannot be told from c_Ns_per_m")
        idx = np.flatnonzero(keep)
        sgn = L(np.sign(v))
        return {"t": t, "dt": dt, "fs": fs, "filter_Hz": fc, "L": L, "x": xf + x0, "xf": xf, "v": v, "a": acc,
                "F": F, "Ff": Ff, "keep": idx, "y": Ff[idx], "rest_m_per_s": rest, "quantum_m": quantum,
                "v95": v95, "x_mean_f": float(np.mean(xf[idx])), "_cols": {"sign": sgn}, "_fits": {}}

    # -- identifiability --------------------------------------------------------------

    def _reversals(self, data):
        v = data["v"]
        th = data["rest_m_per_s"]
        state, count = 0, 0
        for value in v[data["keep"]]:
            if value > th:
                count += state == -1
                state = 1
            elif value < -th:
                count += state == 1
                state = -1
        return count

    def not_identifiable(self, cause, data):
        v = data["v"][data["keep"]]
        if cause in ("coulomb", "stribeck"):
            pos, neg = np.mean(v > 0), np.mean(v < 0)
            if min(pos, neg) < 0.1:
                return (f"the axis moves forward in {100 * pos:.0f} % and backward in {100 * neg:.0f} % of the "
                        "samples it moves in: friction against the motion cannot be told from a force offset "
                        "without at least 10 % in each direction")
        if cause == "stribeck":
            low = np.mean(np.abs(v) < 0.4 * data["v95"])
            high = np.mean(np.abs(v) > 0.6 * data["v95"])
            if self._reversals(data) < 2 or low < 0.05 or high < 0.1:
                return (f"the record holds {self._reversals(data)} reversal(s), {100 * low:.0f} % of its moving samples "
                        f"below 40 % of its top speed and {100 * high:.0f} % above 60 % of it: a friction that "
                        "falls with speed needs at least 2 reversals, 5 % slow and 10 % fast")
        if cause == "spring":
            span = float(np.ptp(data["x"][data["keep"]]))
            if span < max(200 * data["quantum_m"], 5e-4):
                return (f"the position spans {span * 1e3:.3g} mm: too little to tell a spring from a force offset "
                        "(0.5 mm and 200 counts are needed)")
        if cause == "belt-resonance":
            a = data["a"]
            fs = data["fs"]
            f, p = signal.welch(a - a.mean(), fs=fs, nperseg=min(1024, a.size))
            share = float(np.sum(p[f > 8.0]) / np.sum(p)) if np.sum(p) > 0 else 0.0
            if share < 0.02:
                return (f"{100 * share:.1f} % of the acceleration's power lies above 8 Hz: a belt mode would show only "
                        "as a share of the mass, and f_Hz cannot be identified (2 % are needed)")
        return None

    # held-out errors, taken every ``step``-th sample: the filtered noise of a correct model is then
    # close to independent (its band is the filter's), so the tests count them as independent
    correlated = False

    @staticmethod
    def _step(data) -> int:
        return max(1, int(round(data["fs"] / (2.0 * data["filter_Hz"]))))

    def held_out(self, data) -> np.ndarray:
        return self.split(data["y"].size)[1][::self._step(data)]

    def validate(self, causes, data) -> Validated:
        train, _ = self.split(data["y"].size)
        model = self.fit(causes, data, part=train)
        test = self.held_out(data)
        y_hat = np.asarray(model.predict(data), dtype=float)
        return Validated(data["y"][test], y_hat[test])

    def regressors(self, data):
        test = self.held_out(data)
        k = data["keep"][test]
        v = data["v"][k]
        return {"the direction of motion": np.sign(v), "the velocity": v,
                "the position": data["x"][k], "the acceleration": data["a"][k]}

    # -- models -----------------------------------------------------------------------

    def _column(self, data, key, fn):
        cache = data["_cols"]
        if key not in cache:
            cache[key] = fn()
        return cache[key]

    def _design(self, causes, data, vs=None, belt=None, c_per_M=0.0):
        """Columns (full length, filtered) and their names for the linear parameters."""
        L, fs = data["L"], data["fs"]
        a, v, xf = data["a"], data["v"], data["xf"]
        if belt is not None:
            f0, rho, zeta = belt
            b, den = belt_filter(f0, rho, zeta, c_per_M, fs)
            zi = signal.lfilter_zi(b, den)
            G = lambda z: signal.lfilter(b, den, z, zi=zi * z[0])[0]
            a_s, v_s, x_s = G(a), G(v), G(xf)
            inertia = (1.0 - rho) * a + rho * a_s
            # friction acts on the screw: its argument is the screw's speed, its force goes through the belt
            sgn = G(self._column(data, "sign", lambda: L(np.sign(v))))
            fric_arg = v
            through = G
        else:
            inertia, v_s, x_s = a, v, xf
            sgn = self._column(data, "sign", lambda: L(np.sign(v)))
            fric_arg = v
            through = None
        cols, names = [inertia, v_s], ["M_kg", "c_Ns_per_m"]
        if "coulomb" in causes:
            cols.append(sgn)
            names.append("Fc_N")
        if "stribeck" in causes:
            if through is None:
                hump = self._column(data, ("hump", vs), lambda: L(np.sign(v) * np.exp(-(v / vs) ** 2)))
            else:
                hump = through(L(np.sign(fric_arg) * np.exp(-(fric_arg / vs) ** 2)))
            cols.append(hump)
            names.append("hump_N")
        if "spring" in causes:
            # about the record's mean position: a rest position elsewhere adds a constant, which is
            # an offset of the force and reported as one
            cols.append(x_s - data["x_mean_f"])
            names.append("k_N_per_m")
        if "force-offset" in causes:
            cols.append(np.ones_like(a))
            names.append("F0_N")
        return np.column_stack(cols), names

    _BOUNDS = {"M_kg": (1e-6, np.inf), "c_Ns_per_m": (0.0, np.inf), "Fc_N": (0.0, np.inf), "hump_N": (0.0, np.inf),
               "k_N_per_m": (-np.inf, np.inf), "F0_N": (-np.inf, np.inf)}

    def _solve(self, X, names, y, rows):
        lo = np.array([self._BOUNDS[n][0] for n in names])
        hi = np.array([self._BOUNDS[n][1] for n in names])
        A = X[rows]
        coef = np.linalg.lstsq(A, y, rcond=None)[0]
        if np.any(coef < lo) or np.any(coef > hi):
            scale = np.sqrt(np.mean(A * A, axis=0))
            scale[scale == 0] = 1.0
            sol = lsq_linear(A / scale, y, bounds=(lo * scale, hi * scale), method="bvls")
            coef = sol.x / scale
        r = y - A @ coef
        return coef, float(r @ r)

    def _evaluate(self, causes, data, rows, vs=None, belt=None, lag=0.0):
        """Linear parameters by bounded least squares on ``rows`` of the kept samples, for given
        nonlinear parameters and the force's lag (samples); the belt filter's c/M iterated to agree
        with the fit."""
        keep = data["keep"]
        y = data["y"][rows]
        idx = keep[rows]
        c_per_M = 0.0
        iterations = 2 if belt is not None else 1
        for i in range(iterations):
            X, names = self._design(causes, data, vs, belt, c_per_M)
            X = _shift(X, lag)
            coef, cost = self._solve(X, names, y, idx)
            if i < iterations - 1:
                c_per_M = coef[1] / coef[0]
        self._last_c_per_M = c_per_M
        return coef, names, cost, X

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = tuple(c for c in _ORDER if c in causes)
        m = data["y"].size if part is None else int(part[-1]) + 1
        key = (causes, m)
        cache = data["_fits"]
        if key in cache and start is None:
            return cache[key]
        rows = np.arange(m)
        if "stribeck" in causes or "belt-resonance" in causes:
            nl = self._nonlinear(causes, data, rows)
        else:
            nl = {"lag": self._best_lag(causes, data, rows)}
        model_nl = nl
        lag = nl["lag"]
        coef, names, cost, _ = self._evaluate(causes, data, rows, nl.get("vs"), nl.get("belt"), lag)
        c_per_M = self._last_c_per_M
        p = dict(zip(names, (float(c) for c in coef)))
        params = {"M_kg": p["M_kg"], "c_Ns_per_m": p["c_Ns_per_m"]}
        if "coulomb" in causes:
            params["Fc_N"] = p["Fc_N"]
        if "force-offset" in causes:
            params["F0_N"] = p["F0_N"]
        if "stribeck" in causes:
            params["Fs_N"] = p["hump_N"] + p.get("Fc_N", 0.0)
            params["vs_m_per_s"] = float(nl["vs"])
        if "spring" in causes:
            params["k_N_per_m"] = p["k_N_per_m"]
        if "belt-resonance" in causes:
            f0, rho, zeta = nl["belt"]
            params["f_Hz"] = float(f0 * math.sqrt(1.0 - rho))
            params["free_Hz"] = float(f0)
            params["screw_ratio"] = float(rho)
            params["zeta"] = float(zeta)
        theta = np.array(coef, dtype=float)
        vs, belt = nl.get("vs"), nl.get("belt")

        params["lag_s"] = lag * data["dt"]

        def predict(dd, cs=causes, th=theta, vs=vs, belt=belt, cpm=c_per_M, lag=lag):
            X, _ = self._design(cs, dd, vs, belt, cpm)
            return _shift(X, lag)[dd["keep"]] @ th

        model = FittedModel(causes, params, predict, theta)
        model.cost = cost
        model.nonlinear = model_nl
        model.filter_Hz = data["filter_Hz"]
        model.force_rms = float(np.std(data["y"]))
        model.travel_std = float(np.std(data["x"][data["keep"]]))
        if start is None:
            cache[key] = model
        return model

    def _warm_starts(self, causes, data, m):
        """Nonlinear parameters of fits already made: the same causes on another part, then the
        largest fitted subset of these causes (on this part first)."""
        out = []
        cache = data["_fits"]
        for (cs, mm), model in cache.items():
            if cs == causes and mm != m:
                out.append((0, model.nonlinear))
        for (cs, mm), model in cache.items():
            if cs != causes and set(cs) < set(causes) and model.nonlinear:
                out.append((1 + (mm != m) + (len(causes) - len(cs)), model.nonlinear))
        out.sort(key=lambda item: item[0])
        return [nl for _, nl in out]

    def _best_lag(self, causes, data, rows, vs=None, belt=None, around=None):
        """The force's lag [samples] within +-``_LAG_SPAN`` (a grid of half samples, refined by a
        parabola), for fixed nonlinear parameters."""
        grid = np.arange(-_LAG_SPAN, _LAG_SPAN + 1e-9, 0.5)
        costs = np.array([self._evaluate(causes, data, rows, vs, belt, g)[2] for g in grid])
        j = int(np.argmin(costs))
        if 0 < j < grid.size - 1:
            den = costs[j - 1] - 2 * costs[j] + costs[j + 1]
            d = 0.5 * (costs[j - 1] - costs[j + 1]) / den if den > 0 else 0.0
            return float(grid[j] + 0.5 * np.clip(d, -0.5, 0.5))
        return float(grid[j])

    def _nonlinear(self, causes, data, rows):
        """The nonlinear parameters and the force's lag: from a fit already made, else a grid; then
        a bounded search with the linear parameters solved inside."""
        v95 = data["v95"]
        fc = data["filter_Hz"]
        vs_lo, vs_hi = max(0.002 * v95, 2 * data["rest_m_per_s"]), 0.35 * v95
        warm = self._warm_starts(causes, data, rows.size)
        lag0 = warm[0].get("lag", 0.0) if warm else self._best_lag((), data, rows)
        if "belt-resonance" not in causes:
            # Stribeck's speed on a grid at the lag of the nearest model, then the lag, then the speed
            def cost_vs(lv, lag):
                return self._evaluate(causes, data, rows, vs=math.exp(lv), lag=lag)[2]
            grid = np.linspace(math.log(vs_lo), math.log(vs_hi), 9)
            costs = [cost_vs(g, lag0) for g in grid]
            j = int(np.argmin(costs))
            lag = self._best_lag(causes, data, rows, vs=math.exp(grid[j]))
            lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
            res = minimize_scalar(lambda lv: cost_vs(lv, lag), bounds=(lo, hi), method="bounded",
                                  options={"xatol": 0.01})
            vs = math.exp(res.x) if res.fun < cost_vs(grid[j], lag) else math.exp(grid[j])
            return {"vs": vs, "lag": lag}
        # belt: search over (log f_l, rho, log zeta, lag) [+ log vs], f_l = f0 sqrt(1 - rho) the pole of G
        with_vs = "stribeck" in causes
        fl_lo, fl_hi = 3.0, 0.8 * fc
        lower = np.array([math.log(fl_lo), _RHO_MIN, math.log(0.003), -_LAG_SPAN] + ([math.log(vs_lo)] if with_vs else []))
        upper = np.array([math.log(fl_hi), 0.98, math.log(0.4), _LAG_SPAN] + ([math.log(vs_hi)] if with_vs else []))
        vs_mid = math.sqrt(vs_lo * vs_hi)

        def unpack(z):
            fl, rho, zeta = math.exp(z[0]), z[1], math.exp(z[2])
            vs = math.exp(z[4]) if with_vs else None
            return fl / math.sqrt(1.0 - rho), rho, zeta, float(z[3]), vs

        def pack(nl):
            if "belt" not in nl:
                return None
            f0, rho, zeta = nl["belt"]
            z = [math.log(f0 * math.sqrt(1.0 - rho)), rho, math.log(zeta), nl.get("lag", lag0)]
            if with_vs:
                z.append(math.log(nl.get("vs", vs_mid)))
            return np.clip(np.array(z), lower + 1e-9, upper - 1e-9)

        idx = data["keep"][rows]

        def resid(z):
            f0, rho, zeta, lag, vs = unpack(z)
            coef, names, cost, X = self._evaluate(causes, data, rows, vs=vs, belt=(f0, rho, zeta), lag=lag)
            return data["y"][rows] - X[idx] @ coef

        starts = [z for z in (pack(nl) for nl in warm) if z is not None][:1]
        exact = bool(starts) and any(cs == causes for (cs, mm) in data["_fits"] if mm != rows.size)
        if not exact:
            vs0 = [math.log(warm[0]["vs"]) if warm and "vs" in warm[0] else math.log(vs_mid)] if with_vs else []
            trial = []
            for fl in np.geomspace(fl_lo * 1.2, fl_hi / 1.2, 9):
                for rho in (0.6, 0.8, 0.92):
                    z = np.array([math.log(fl), rho, math.log(0.05), float(np.clip(lag0, -_LAG_SPAN, _LAG_SPAN))] + vs0)
                    r = resid(z)
                    trial.append((float(r @ r), fl, z))
            trial.sort(key=lambda item: item[0])
            seen = []
            for _, fl, z in trial:
                if all(abs(math.log(fl / g)) > 0.25 for g in seen):
                    starts.append(z)
                    seen.append(fl)
                if len(seen) == 2:
                    break
        best = None
        for z0 in starts:
            res = least_squares(resid, z0, bounds=(lower, upper), method="trf", x_scale="jac", max_nfev=15,
                                diff_step=1e-3, ftol=1e-5, xtol=1e-5)
            if best is None or res.cost < best.cost:
                best = res
        f0, rho, zeta, lag, vs = unpack(best.x)
        out = {"belt": (f0, rho, zeta), "lag": lag}
        if with_vs:
            out["vs"] = vs
        return out

    # -- judgement --------------------------------------------------------------------

    def no_effect(self, cause, fitted, ctx=None):
        """A friction level or an offset below 1 % of the force's rms, a spring whose force over
        the record's travel is below that, or a belt mode beyond the band: no effect."""
        p = fitted.parameters
        small = _NO_EFFECT_SHARE * fitted.force_rms
        if cause == "coulomb":
            return p["Fc_N"] < small
        if cause == "force-offset":
            return abs(p["F0_N"]) < small
        if cause == "stribeck":
            return p["Fs_N"] - p.get("Fc_N", 0.0) < small
        if cause == "spring":
            return abs(p["k_N_per_m"]) * fitted.travel_std < small
        if cause == "belt-resonance":
            # a frequency beyond the band, or a fit run to the edge of the inertia ratio: no resonance
            # the record shows
            return p["f_Hz"] >= 0.79 * fitted.filter_Hz or p["screw_ratio"] <= _RHO_MIN + 0.01
        return False

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        """One sentence: what the residual showed and what the cause did to it (the cause's numbers are
        the finding's own, refitted with the final model)."""
        by = {s.regressor: s for s in before}
        cut = f"cuts the held-out rms error of the force by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        if cause == "coulomb":
            s = by["the direction of motion"]
            return (f"the force the model leaves over steps with the direction of motion (sign v explains "
                    f"{100 * s.r_squared:.0f} % of it); a friction of constant size against the motion {cut}")
        if cause == "force-offset":
            return f"the force holds a constant part that moves nothing; an offset {cut}"
        if cause == "stribeck":
            return f"the friction is higher near rest than at speed; a Stribeck term {cut}"
        if cause == "spring":
            s = by["the position"]
            return (f"the force the model leaves over follows the position (a cubic in x explains "
                    f"{100 * s.r_squared:.0f} % of it); a spring {cut}")
        return (f"force and motor position are not one mass apart: the screw side swings on the belt against the "
                f"motor (with the motor torque-free, the free-free mode is at {fitted.parameters['free_Hz']:.3g} Hz); "
                f"the two-inertia axis {cut}")


def plot_held_out_force(result, ax=None, window_s: float | None = 1.0) -> PlotHandle:
    """The filtered force on the held-out part (the judged output), the nominal and the extended
    model's predictions, over the first ``window_s`` of it (None: all).  ``result`` is a
    :class:`~rigtools.diagnosis.engine.Diagnosis` of this kind."""
    import matplotlib.pyplot as plt
    data = result.data
    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 3.6))
    kind = AxisDynamics()
    test = kind.held_out(data)
    t = data["t"][data["keep"][test]]
    keep = np.ones(t.size, dtype=bool) if window_s is None else t <= t[0] + window_s
    t = t[keep]
    # the samples left out (at rest, at reversals) are gaps, not lines
    gap = np.r_[False, np.diff(t) > 1.5 * np.median(np.diff(t))]

    def broken(y):
        return np.where(gap, np.nan, y[keep])

    lines = [ax.plot(t, result.nominal_validation.y[keep], ls="none", marker=".", ms=3,
                     color=COLORS["measured"], label="measured (filtered)")[0],
             ax.plot(t, broken(result.nominal_validation.y_hat), color=COLORS["nominal"], lw=1.2,
                     label=f"nominal, fit {result.nominal_fit_percent:.1f} %")[0]]
    if result.findings:
        lines.append(ax.plot(t, broken(result.extended_validation.y_hat), color=COLORS["extended"], lw=1.2,
                             label=f"extended ({' + '.join(result.extended_causes)}), fit "
                                   f"{result.extended_fit_percent:.1f} %")[0])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize=8.5)
    return PlotHandle(ax.figure, (ax,), tuple(lines))
