"""Experiment kind ``shaker-frame``: the frame acceleration of the shaker in time.

Nominal model: one tone, the model behind the thesis's amplitude and frequency
estimation (Section 4.4),

    a(t) = offset + A cos(omega t + phi),

parameters ``A_m_per_s2``, ``omega_rad_s``, ``phase_rad`` (at t = 0 s of the
record's time) and ``offset_m_per_s2``.  It is fitted by maximum likelihood
(:func:`rigtools.spectra.estimate_tone`) on the first two thirds of the record
and judged by evaluating it, from time alone, on the last third.

The causes extend the tone into the acceleration of a frame whose height is a
periodic function of the crank angle theta, turned by a motor whose speed may
ripple, read by a sensor that may saturate.  Harmonic k of the frame motion,
with acceleration amplitude A_k at constant speed, reads

    a_k(t) = A_k [ (theta'/omega)^2 cos(k theta + phi_k) + theta''/(k omega^2) sin(k theta + phi_k) ],

the second time derivative of ``-A_k cos(k theta + phi_k) / (k omega)^2``;
for theta = omega t it is the tone.

* ``linkage-overtones`` (``A2_m_per_s2``, ``A3_m_per_s2``, ...): harmonics
  k = 2..K of the crank frequency, as the linkage makes them (Chapter 1); the
  phases are internal and K (at most 6) is chosen on the fitted part by the
  Bayesian information criterion.
* ``speed-ripple`` (``ripple_Hz``, ``depth``): the crank angle is
  ``omega t + (depth omega / omega_r) sin(omega_r t + psi)``, a speed
  ``omega (1 + depth cos(omega_r t + psi))``, which both frequency- and
  amplitude-modulates every harmonic (sidebands at k f0 +- ripple_Hz).
  The ripple is sought between two periods of the fitted part and 0.8 of the
  frame frequency (a ripple at the crank frequency is an overtone).
* ``sensor-saturation`` (``limit_m_per_s2``): the reading is clipped to
  +-limit (the CXL04LP3 reads +-4 g = 39.2 m/s^2; gravity along the axis
  makes the clipping one-sided).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from rigtools.records import Record
from rigtools.spectra import estimate_tone
from rigtools.diagnosis.engine import CauseInfo, FittedModel, NotIdentifiable, Structure, TimeSeriesKind

__all__ = ["ShakerFrame", "MAX_HARMONIC"]

#: The highest overtone the kind fits (the linkage's 4th harmonic of acceleration is already
#: below 0.1 % of the fundamental, Chapter 1).
MAX_HARMONIC = 6
OVERTONE_PARAMETERS = tuple(f"A{k}_m_per_s2" for k in range(2, MAX_HARMONIC + 1))
# fewest periods of the tone in the fitted part; fewest ripple periods in it
_MIN_PERIODS = 3.0
_MIN_RIPPLE_PERIODS = 2.0
_MAX_RIPPLE_FRACTION = 0.8
# false-alarm probability of the tone's detection over all bins
_DETECTION_PFA = 1e-3


@dataclass
class _FrameModel(FittedModel):
    """A fitted frame model; reports only the overtones the fit chose.

    ``clipped_fraction`` is the fraction of the fitted samples the model's limit cuts.
    """

    clipped_fraction: float = 0.0

    def cause_parameters(self, info: CauseInfo) -> dict[str, float]:
        return {p: self.parameters[p] for p in info.parameters if p in self.parameters}


@dataclass(frozen=True)
class _Structure:
    """Which parts a frame model has: the highest harmonic, ripple, saturation."""

    harmonics: int
    ripple: bool
    saturation: bool

    @property
    def n_linear(self) -> int:
        return 1 + 2 * self.harmonics


def _design(t, omega, harmonics, ripple=None):
    """Columns: 1, then for each harmonic k the two quadratures of a_k(t) (module docstring)."""
    if ripple is None:
        theta, m2, q = omega * t, None, None
    else:
        w_r, u, v = ripple
        c, s = np.cos(w_r * t), np.sin(w_r * t)
        d_cos = u * c - v * s          # depth cos(w_r t + psi)
        d_sin = u * s + v * c          # depth sin(w_r t + psi)
        theta = omega * t + omega / w_r * d_sin
        m2 = (1.0 + d_cos) ** 2        # (theta' / omega)^2
        q = -(w_r / omega) * d_sin     # theta'' / omega^2
    cols = [np.ones_like(t)]
    for k in range(1, harmonics + 1):
        ck, sk = np.cos(k * theta), np.sin(k * theta)
        if m2 is None:
            cols += [ck, sk]
        else:
            cols += [m2 * ck + q / k * sk, m2 * sk - q / k * ck]
    return np.column_stack(cols)


def _unpack(struct: _Structure, theta):
    i = 0
    omega = theta[i]
    i += 1
    ripple = None
    if struct.ripple:
        ripple = tuple(theta[i:i + 3])
        i += 3
    coef = theta[i:i + struct.n_linear]
    i += struct.n_linear
    limit = theta[i] if struct.saturation else None
    return omega, ripple, coef, limit


def _evaluate(struct: _Structure, theta, t):
    omega, ripple, coef, limit = _unpack(struct, theta)
    a = _design(t, omega, struct.harmonics, ripple) @ coef
    if limit is not None:
        a = np.clip(a, -limit, limit)
    return a


def _linear(t, y, omega, harmonics, ripple=None):
    """Least-squares coefficients for fixed nonlinear parameters, and the sum of squares."""
    phi = _design(t, omega, harmonics, ripple)
    coef, *_ = np.linalg.lstsq(phi, y, rcond=None)
    r = y - phi @ coef
    return coef, float(r @ r)


def _rails(y):
    """Samples at or near the record's extremes (where a saturated sensor sits)."""
    delta = 0.01 * np.ptp(y)
    return (y >= y.max() - delta) | (y <= y.min() + delta)


def _hann_spectrum(r, fs, pad=4):
    n = r.size
    w = np.hanning(n)
    spec = np.abs(np.fft.rfft((r - r.mean()) * w, pad * n)) * 2 / w.sum()
    return np.fft.rfftfreq(pad * n, 1.0 / fs), spec


class ShakerFrame(TimeSeriesKind):
    """The frame acceleration: one tone, and what the linkage, the motor and the sensor add.

    The held-out errors are tested as independent samples (``correlated = False``): the
    models have no input and no state, the measurement noise of an accelerometer sampled
    by a DAQ is white, and the residual of a model that leaves a periodic cause out is a
    deterministic periodic signal, whose autocorrelation says nothing about how many
    independent noise samples there are (counting "effective samples" from it would make
    a cause look insignificant exactly when a second one is also present).
    """

    name = "shaker-frame"
    correlated = False
    nominal_parameters = ("A_m_per_s2", "omega_rad_s", "phase_rad", "offset_m_per_s2")
    causes = {
        "linkage-overtones": CauseInfo(
            "linkage-overtones", OVERTONE_PARAMETERS,
            "the linkage makes the frame motion periodic but not sinusoidal: harmonics of the crank "
            "frequency, four times larger in acceleration than in displacement for the second"),
        "speed-ripple": CauseInfo(
            "speed-ripple", ("ripple_Hz", "depth"),
            "the motor's speed ripples, so the crank angle and every harmonic are modulated in "
            "frequency and amplitude (sidebands at the crank frequency plus and minus the ripple's)"),
        "sensor-saturation": CauseInfo(
            "sensor-saturation", ("limit_m_per_s2",),
            "the accelerometer reads beyond its range as its limit: the record has flat tops"),
    }

    # -- data -------------------------------------------------------------------------
    def prepare(self, record: Record):
        where = record.path or "record"
        t = record["time"].astype(float)
        y = record["a"].astype(float)
        fs = float(record.sample_rate_hz)
        if np.ptp(y) == 0:
            raise NotIdentifiable(f"{where}: the acceleration is constant; A_m_per_s2, omega_rad_s and "
                                  "phase_rad cannot be identified")
        train, _ = self.split(y.size)
        t_fit = train.size / fs
        try:
            tone = estimate_tone(y, fs)
        except ValueError as exc:
            raise NotIdentifiable(f"{where}: {exc}") from exc
        r = y - tone(t - t[0])
        sigma2 = float(r @ r) / max(y.size - 4, 1)
        # the periodogram peak of a tone against the largest of N/2 noise bins (exponential
        # with mean sigma^2): the tone must stand out at a false-alarm probability of 1e-3
        peak = y.size * tone.amplitude**2 / (4 * sigma2) if sigma2 > 0 else np.inf
        if peak < np.log(y.size / 2 / _DETECTION_PFA):
            raise NotIdentifiable(f"{where}: no tone stands out of the noise (periodogram peak {peak:.1f} "
                                  "noise variances); A_m_per_s2, omega_rad_s and phase_rad cannot be identified")
        if tone.frequency_hz * t_fit < _MIN_PERIODS:
            raise NotIdentifiable(
                f"{where}: the fitted part ({t_fit:.3g} s) holds {tone.frequency_hz * t_fit:.1f} periods of the "
                f"{tone.frequency_hz:.3g} Hz tone; at least {_MIN_PERIODS:g} are needed to identify omega_rad_s")
        omega = 2 * np.pi * tone.frequency_hz
        theta_ref = omega * (t - t[0]) + tone.phase_rad
        return {"t": t, "y": y, "fs": fs, "f0_hz": tone.frequency_hz, "theta_ref": theta_ref,
                "t_fit": t_fit}

    def not_identifiable(self, cause, data):
        f0, fs = data["f0_hz"], data["fs"]
        if cause == "linkage-overtones" and 2 * f0 >= 0.45 * fs:
            return (f"the second harmonic ({2 * f0:.3g} Hz) lies above 0.45 of the sampling rate "
                    f"({fs:g} Hz); the record cannot show overtones")
        # a speed ripple is always testable: three periods of the tone in the fitted part (which
        # prepare demands) leave a band between two ripple periods and 0.8 of the tone's frequency
        return None

    def regressors(self, data):
        """The crank angle's second and third harmonics (a cubic in each also holds the 4th, 6th
        and 9th) and time.  The fundamental is left out on purpose: on the held-out third its
        residual is dominated by the extrapolated error of the fitted frequency, which grows with
        time and is no cause."""
        test = self.held_out(data)
        th = data["theta_ref"][test]
        return {"the crank angle (cos 2 theta)": np.cos(2 * th),
                "the crank angle (sin 2 theta)": np.sin(2 * th),
                "the crank angle (cos 3 theta)": np.cos(3 * th),
                "the crank angle (sin 3 theta)": np.sin(3 * th),
                "time": data["t"][test]}

    # -- models -----------------------------------------------------------------------
    def _max_harmonic(self, data):
        return int(max(1, min(MAX_HARMONIC, np.floor(0.45 * data["fs"] / data["f0_hz"]))))

    def _refine_omega(self, t, y, omega0, harmonics, t_span):
        """Maximise the concentrated likelihood of the harmonic model over omega near omega0."""
        half = 0.5 * 2 * np.pi / t_span
        res = minimize_scalar(lambda w: _linear(t, y, w, harmonics)[1], bounds=(omega0 - half, omega0 + half),
                              method="bounded", options={"xatol": 1e-9 * omega0})
        return float(res.x)

    def _ripple_start(self, t, y, use, fs, omega, harmonics, t_span):
        """Candidate (omega_r, u, v): the strongest sideband pairs in the residual's spectrum, and
        one Gauss-Newton step in (u, v) from no ripple on the samples ``use``."""
        coef, _ = _linear(t[use], y[use], omega, harmonics)
        base = _design(t, omega, harmonics) @ coef
        r = y - base
        f, spec = _hann_spectrum(r, fs)
        f0 = omega / (2 * np.pi)
        lo, hi = _MIN_RIPPLE_PERIODS / t_span, _MAX_RIPPLE_FRACTION * f0
        fr = f[(f >= lo) & (f <= hi)]
        if fr.size == 0:
            return []
        power = np.interp(f0 + fr, f, spec) ** 2 + np.interp(f0 - fr, f, spec) ** 2
        peaks = [i for i in range(1, fr.size - 1) if power[i] >= power[i - 1] and power[i] >= power[i + 1]]
        peaks = sorted(peaks or [int(np.argmax(power))], key=lambda i: -power[i])[:2]
        starts = []
        eps = 1e-6
        tu, ru, bu = t[use], r[use], base[use]
        for i in peaks:
            w_r = 2 * np.pi * fr[i]
            jac = np.column_stack([(_design(tu, omega, harmonics, (w_r, eps, 0.0)) @ coef - bu) / eps,
                                   (_design(tu, omega, harmonics, (w_r, 0.0, eps)) @ coef - bu) / eps])
            (u, v), *_ = np.linalg.lstsq(jac, ru, rcond=None)
            d = np.hypot(u, v)
            if d > 0.3:
                u, v = 0.3 * u / d, 0.3 * v / d
            starts.append((w_r, float(u), float(v)))
        return starts

    def _choose_harmonics(self, t, y, omega, kmax, t_span, ripple=None):
        """Highest harmonic K in 2..kmax by the Bayesian information criterion, and omega
        (refined for each K by the concentrated likelihood when there is no ripple)."""
        n = y.size
        best = None
        for k in range(2, kmax + 1):
            w = omega if ripple is not None else self._refine_omega(t, y, omega, k, t_span)
            _, sse = _linear(t, y, w, k, ripple)
            bic = n * np.log(max(sse, 1e-300) / n) + (2 * k + 2) * np.log(n)
            if best is None or bic < best[0]:
                best = (bic, k, w)
        return best[1], best[2]

    def _fit_ripple(self, tt, y, use, fs, omega, harmonics, t_span, starts=None):
        """Nonlinear least squares of (omega, omega_r, u, v), the coefficients projected out;
        the best of the starts.  Returns (omega, (omega_r, u, v))."""
        lo = 2 * np.pi * _MIN_RIPPLE_PERIODS / t_span
        hi = _MAX_RIPPLE_FRACTION * omega
        if lo >= hi:
            raise NotIdentifiable(f"the fitted part ({t_span:.3g} s) is too short for a ripple below "
                                  f"{hi / (2 * np.pi):.3g} Hz")
        if starts is None:
            starts = [(omega,) + st for st in self._ripple_start(tt, y, use, fs, omega, harmonics, t_span)]
        if not starts:
            raise NotIdentifiable("no sideband of the frame frequency to start a ripple from")
        tu, yu = tt[use], y[use]
        lower = [0.5 * omega, lo, -0.45, -0.45]
        upper = [1.5 * omega, hi, 0.45, 0.45]

        def projected(p):
            phi = _design(tu, p[0], harmonics, tuple(p[1:]))
            c, *_ = np.linalg.lstsq(phi, yu, rcond=None)
            return phi @ c - yu

        best = None
        for p0 in starts:
            p0 = np.clip(np.asarray(p0, float), np.array(lower) * (1 + 1e-9), np.array(upper) * (1 - 1e-9))
            res = least_squares(projected, p0, x_scale="jac", bounds=(lower, upper), method="trf")
            if best is None or res.cost < best.cost:
                best = res
        return float(best.x[0]), tuple(float(v) for v in best.x[1:])

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        # ``start`` is not used: every fit starts from its own data, since the number of
        # overtones, and so the parameter vector, may differ between the parts of a record
        idx = np.arange(data["y"].size) if part is None else np.asarray(part)
        t, y, fs = data["t"][idx], data["y"][idx], data["fs"]
        t0 = data["t"][0]
        tt = t - t0  # the models run on time from the record's start; phases are converted at the end
        t_span = tt[-1] - tt[0] + 1.0 / fs
        causes = tuple(causes)
        overtones = "linkage-overtones" in causes
        ripple = "speed-ripple" in causes
        saturation = "sensor-saturation" in causes
        reason = self.not_identifiable("linkage-overtones", data) if overtones else None
        if reason:
            raise NotIdentifiable(reason)
        # the unclipped parts of the model are started on the samples away from the extremes
        use = ~_rails(y) if saturation else np.ones(y.size, bool)
        omega = 2 * np.pi * estimate_tone(y, fs).frequency_hz
        kmax = self._max_harmonic(data)
        harmonics = 1
        if overtones:
            harmonics, omega = self._choose_harmonics(tt[use], y[use], omega, kmax, t_span)
        rip = None
        if ripple:
            omega, rip = self._fit_ripple(tt, y, use, fs, omega, harmonics, t_span)
            if overtones:
                # sidebands hide the weaker overtones from the first choice: choose again
                # with the ripple in the model, then refit the ripple from where it was
                k_new, _ = self._choose_harmonics(tt[use], y[use], omega, kmax, t_span, rip)
                if k_new != harmonics:
                    harmonics = k_new
                    omega, rip = self._fit_ripple(tt, y, use, fs, omega, harmonics, t_span,
                                                  starts=[(omega,) + rip])
        coef, _ = _linear(tt[use], y[use], omega, harmonics, rip)
        struct = _Structure(harmonics, ripple, saturation)
        theta = np.r_[omega, rip if rip is not None else [], coef]
        if saturation:
            theta = self._fit_saturation(struct, theta, tt, y)
        model = self._fitted(struct, theta, causes, t0)
        if saturation:
            unclipped = _evaluate(_Structure(harmonics, ripple, False), theta[:-1], tt)
            model.clipped_fraction = float(np.mean(np.abs(unclipped) > theta[-1]))
        return model

    def _fit_saturation(self, struct, theta_unclipped, tt, y):
        """Joint least squares of the clipped model, from the unclipped fit and the record's extreme."""
        limit0 = float(np.max(np.abs(y)))
        p0 = np.r_[theta_unclipped, limit0]
        scale = np.r_[np.abs(p0[:-1]) * 1e-3 + 1e-6, limit0 * 1e-3]
        lower = np.full(p0.size, -np.inf)
        upper = np.full(p0.size, np.inf)
        lower[0], upper[0] = 0.5 * p0[0], 1.5 * p0[0]
        if struct.ripple:
            lower[1:4] = [p0[1] * 0.5, -0.45, -0.45]
            upper[1:4] = [p0[1] * 1.5, 0.45, 0.45]
        lower[-1], upper[-1] = 1e-3 * limit0, 10 * limit0
        finite = np.isfinite(lower)
        p0[finite] = np.clip(p0[finite], lower[finite] * (1 + 1e-9) + 1e-12, upper[finite] * (1 - 1e-9) - 1e-12)
        res = least_squares(lambda p: _evaluate(struct, p, tt) - y, p0, x_scale=scale,
                            bounds=(lower, upper), method="trf")
        return res.x

    def _fitted(self, struct: _Structure, theta, causes, t0) -> FittedModel:
        omega, ripple, coef, limit = _unpack(struct, theta)
        params = {}
        a1, b1 = coef[1], coef[2]
        params["A_m_per_s2"] = float(np.hypot(a1, b1))
        params["omega_rad_s"] = float(omega)
        # phase at t = 0 s of the record's time (the model runs from its first sample)
        params["phase_rad"] = float(np.angle(np.exp(1j * (np.arctan2(-b1, a1) - omega * t0))))
        params["offset_m_per_s2"] = float(coef[0])
        for k in range(2, struct.harmonics + 1):
            params[f"A{k}_m_per_s2"] = float(np.hypot(coef[2 * k - 1], coef[2 * k]))
        if ripple is not None:
            w_r, u, v = ripple
            params["ripple_Hz"] = float(w_r / (2 * np.pi))
            params["depth"] = float(np.hypot(u, v))
        if limit is not None:
            params["limit_m_per_s2"] = float(limit)
        theta = np.asarray(theta, float)

        def predict(data, th=theta, s=struct, t_start=t0):
            return _evaluate(s, th, data["t"] - t_start)

        return _FrameModel(tuple(causes), params, predict, theta)

    # -- judgement --------------------------------------------------------------------
    def no_effect(self, cause, fitted, ctx=None):
        p = fitted.parameters
        if cause == "speed-ripple":
            return p["depth"] < 1e-4
        if cause == "linkage-overtones":
            return not any(k in p for k in OVERTONE_PARAMETERS)
        if cause == "sensor-saturation":
            # a limit that cuts (almost) no sample of the model does nothing
            return getattr(fitted, "clipped_fraction", 0.0) < 0.005
        return False

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        p = fitted.parameters
        by_name = {s.regressor: s for s in before}
        phase = max((by_name[k] for k in by_name if k.startswith("the crank angle")),
                    key=lambda s: s.r_squared, default=None)
        drop = f"cuts the held-out rms error by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        if cause == "linkage-overtones":
            top = sum(k in p for k in OVERTONE_PARAMETERS) + 1
            which = "the 2nd harmonic" if top == 2 else f"harmonics 2 to {top}"
            lead = (f"the one-tone residual repeats with the crank angle (a cubic in its harmonics "
                    f"explains {100 * phase.r_squared:.0f} % of it); " if phase else "")
            return (f"{lead}{which} of the crank frequency, the 2nd at "
                    f"{100 * p['A2_m_per_s2'] / p['A_m_per_s2']:.1f} % of the fundamental, {drop}")
        if cause == "speed-ripple":
            return (f"the tone is modulated: a speed ripple of {100 * p['depth']:.2g} % at "
                    f"{p['ripple_Hz']:.3g} Hz (sidebands at {p['omega_rad_s'] / (2 * np.pi):.3g} "
                    f"+- {p['ripple_Hz']:.3g} Hz) {drop}")
        return (f"the record sits at {p['limit_m_per_s2']:.3g} m/s^2 "
                f"({p['limit_m_per_s2'] / 9.80665:.2f} g) where the tone would go beyond it; "
                f"clipping the model there {drop}")
