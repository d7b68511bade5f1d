"""Experiment kind ``shaker-frame``: the frame acceleration of the shaker in time.

Nominal model: one tone, the model behind the thesis's amplitude and frequency
estimation (Section 4.4), ``a(t) = offset + A cos(omega t + phi)``, parameters
``A_m_per_s2``, ``omega_rad_s``, ``phase_rad`` (at t = 0 s of the record's time) and
``offset_m_per_s2``.  It is fitted by maximum likelihood
(:func:`rigtools.spectra.estimate_tone`) on the first two thirds of the record and
judged by evaluating it, from time alone, on the last third.

The causes (:data:`CAUSES`) extend the tone into the acceleration of a frame whose
height is a periodic function of the crank angle theta, turned by a motor whose speed
may ripple (:func:`rigtools.physics.linkage.crank_angle`), read by a sensor that may
saturate (:func:`rigtools.physics.accelerometer.saturate`).  Harmonic k of the frame
motion is :func:`rigtools.physics.linkage.harmonic_acceleration` of the crank angle
(:func:`~rigtools.physics.linkage.frame_acceleration_basis`); for theta = omega t it
is a tone.

* ``linkage-overtones`` (``A2_m_per_s2``, ``A3_m_per_s2``, ...): harmonics k = 2..K of
  the crank frequency, as the linkage makes them (Chapter 1); the phases are internal
  and K (at most 6) is chosen on the fitted part by the Bayesian information criterion.
* ``speed-ripple`` (``ripple_Hz``, ``depth``): a speed ``omega (1 + depth cos(omega_r t
  + psi))``, which both frequency- and amplitude-modulates every harmonic (sidebands at
  k f0 +- ripple_Hz), sought between two periods of the fitted part and 0.8 of the frame
  frequency (a ripple at the crank frequency is an overtone).
* ``sensor-saturation`` (``limit_m_per_s2``): the reading is clipped to +-limit (the
  CXL04LP3 reads +-4 g = 39.2 m/s^2; gravity along the axis makes it one-sided).

The tunable numbers are ``kind.shaker-frame.*`` in :mod:`rigtools.config`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from rigtools import config
from rigtools.diagnosis.catalogue import Cause
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, TimeSeriesKind
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.accelerometer import STANDARD_GRAVITY_M_PER_S2, saturate
from rigtools.physics.linkage import frame_acceleration_basis as _design
from rigtools.records import Record
from rigtools.spectra import estimate_tone

__all__ = ["ShakerFrame", "MAX_HARMONIC", "CAUSES"]

#: The highest overtone the kind fits (the linkage's 4th harmonic of acceleration is already
#: below 0.1 % of the fundamental, Chapter 1).
MAX_HARMONIC = 6
OVERTONE_PARAMETERS = tuple(f"A{k}_m_per_s2" for k in range(2, MAX_HARMONIC + 1))

config.register({
    "kind.shaker-frame.min_periods": 3.0,              # fewest periods of the tone in the fitted part
    "kind.shaker-frame.detection_pfa": 1e-3,           # false-alarm probability of the tone's detection
    "kind.shaker-frame.max_harmonic_fraction": 0.45,   # harmonics up to this fraction of the sampling rate
    "kind.shaker-frame.omega_xtol": 1e-9,              # the frequency's refinement, relative to omega
    "kind.shaker-frame.rail_fraction": 0.01,           # within this share of the range of an extreme: a rail
    "kind.shaker-frame.min_ripple_periods": 2.0,       # fewest ripple periods in the fitted part
    "kind.shaker-frame.max_ripple_fraction": 0.8,      # highest ripple, relative to the tone's frequency
    "kind.shaker-frame.ripple_peaks": 2,               # sideband peaks a ripple is started from
    "kind.shaker-frame.ripple_start_step": 1e-6,       # the start's Gauss-Newton difference in depth
    "kind.shaker-frame.ripple_start_depth": 0.3,       # the start's largest depth
    "kind.shaker-frame.max_depth": 0.45,               # the search's largest depth
    "kind.shaker-frame.frequency_reach": 0.5,          # frequencies searched within +- this share of the start
    "kind.shaker-frame.limit_reach": (1e-3, 10.0),     # the limit searched over these times the record's extreme
    "kind.shaker-frame.saturation_scale": 1e-3,        # the saturation search's scales, relative ...
    "kind.shaker-frame.saturation_scale_floor": 1e-6,  # ... and absolute
    "kind.shaker-frame.min_clipped_fraction": 0.005,   # a limit that cuts fewer samples does nothing
})

_SSE_FLOOR = 1e-300
_RIPPLE = ("omega_rad_s", "ripple_rad_s", "depth_cos", "depth_sin")
_CRANK = "the crank angle"


def _drop(f):
    return f"cuts the held-out rms error by {f['reduction_pct']:.0f} % (p = {f['p_value']:.1g})"


def _overtones_evidence(f):
    top = sum(k in f for k in OVERTONE_PARAMETERS) + 1
    which = "the 2nd harmonic" if top == 2 else f"harmonics 2 to {top}"
    phase = max((v for k, v in f["r2"].items() if k.startswith(_CRANK)), default=None)
    lead = (f"the one-tone residual repeats with the crank angle (a cubic in its harmonics "
            f"explains {phase:.0f} % of it); " if phase is not None else "")
    return (f"{lead}{which} of the crank frequency, the 2nd at "
            f"{100 * f['A2_m_per_s2'] / f['A_m_per_s2']:.1f} % of the fundamental, {_drop(f)}")


def _ripple_evidence(f):
    return (f"the tone is modulated: a speed ripple of {100 * f['depth']:.2g} % at "
            f"{f['ripple_Hz']:.3g} Hz (sidebands at {f['omega_rad_s'] / (2 * np.pi):.3g} "
            f"+- {f['ripple_Hz']:.3g} Hz) {_drop(f)}")


def _saturation_evidence(f):
    return (f"the record sits at {f['limit_m_per_s2']:.3g} m/s^2 "
            f"({f['limit_m_per_s2'] / STANDARD_GRAVITY_M_PER_S2:.2f} g) where the tone would go beyond it; "
            f"clipping the model there {_drop(f)}")


CAUSES = {
    "linkage-overtones": Cause(
        "linkage-overtones",
        tuple(Parameter(name, 0.0, np.inf, no_effect=0.0, summary=f"acceleration amplitude of harmonic {k}")
              for k, name in enumerate(OVERTONE_PARAMETERS, 2)),
        "the linkage makes the frame motion periodic but not sinusoidal: harmonics of the crank "
        "frequency, four times larger in acceleration than in displacement for the second",
        evidence=_overtones_evidence),
    "speed-ripple": Cause(
        "speed-ripple",
        (Parameter("ripple_Hz", 0.0, np.inf, summary="frequency of the speed ripple"),
         Parameter("depth", 0.0, 0.45, no_effect=0.0, negligible=(0.0, 1e-4),
                   summary="relative depth of the speed ripple")),
        "the motor's speed ripples, so the crank angle and every harmonic are modulated in "
        "frequency and amplitude (sidebands at the crank frequency plus and minus the ripple's)",
        evidence=_ripple_evidence),
    "sensor-saturation": Cause(
        "sensor-saturation",
        (Parameter("limit_m_per_s2", 0.0, np.inf, no_effect=np.inf, summary="the sensor's range"),),
        "the accelerometer reads beyond its range as its limit: the record has flat tops",
        evidence=_saturation_evidence),
}


@dataclass
class _FrameModel(FittedModel):
    """A fitted frame model; reports only the overtones the fit chose.  ``clipped_fraction``:
    the fraction of the fitted samples the model's limit cuts."""

    clipped_fraction: float = 0

    def cause_parameters(self, info) -> dict[str, float]:
        return {p: self.parameters[p] for p in info.names if p in self.parameters}


@dataclass(frozen=True)
class _Structure:
    """Which parts a frame model has: the highest harmonic, ripple, saturation."""
    harmonics: int
    ripple: bool
    saturation: bool

    n_linear = property(lambda self: 1 + 2 * self.harmonics)


def _unpack(struct: _Structure, theta):
    i = 4 if struct.ripple else 1
    ripple = tuple(theta[1:4]) if struct.ripple else None
    limit = theta[i + struct.n_linear] if struct.saturation else None
    return theta[0], ripple, theta[i:i + struct.n_linear], limit


def _evaluate(struct: _Structure, theta, t):
    omega, ripple, coef, limit = _unpack(struct, theta)
    a = _design(t, omega, struct.harmonics, ripple) @ coef
    if limit is not None:
        a = saturate(a, limit)
    return a


def _linear(t, y, omega, harmonics, ripple=None):
    """Least-squares coefficients for fixed nonlinear parameters, and the sum of squares."""
    phi = _design(t, omega, harmonics, ripple)
    coef, *_ = np.linalg.lstsq(phi, y, rcond=None)
    r = y - phi @ coef
    return coef, float(r @ r)


def _rails(y):
    """Samples at or near the record's extremes (where a saturated sensor sits)."""
    delta = config.get("kind.shaker-frame.rail_fraction") * np.ptp(y)
    return (y >= y.max() - delta) | (y <= y.min() + delta)


def _hann_spectrum(r, fs, pad=4):
    w = np.hanning(r.size)
    return np.fft.rfftfreq(pad * r.size, 1 / fs), np.abs(np.fft.rfft((r - r.mean()) * w, pad * r.size)) * 2 / w.sum()


def _reach(name, value):
    """A searched parameter within the configured reach of ``value``."""
    r = config.get("kind.shaker-frame.frequency_reach")
    return Parameter(name, (1 - r) * value, (1 + r) * value)


def _depths():
    d = config.get("kind.shaker-frame.max_depth")
    return (Parameter("depth_cos", -d, d), Parameter("depth_sin", -d, d))


class ShakerFrame(TimeSeriesKind):
    """The frame acceleration: one tone, and what the linkage, the motor and the sensor add.

    The held-out errors are tested as independent samples (``correlated = False``): the models
    have no input and no state, the noise of an accelerometer sampled by a DAQ is white, and
    the residual of a model that leaves a periodic cause out is a deterministic periodic signal,
    whose autocorrelation says nothing about how many independent noise samples there are.

    Attributes
    ----------
    causes : dict of Cause
        :data:`CAUSES`.
    """

    name = "shaker-frame"
    correlated = False
    nominal_parameters = ("A_m_per_s2", "omega_rad_s", "phase_rad", "offset_m_per_s2")
    causes = CAUSES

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
        # with mean sigma^2): the tone must stand out at the configured false-alarm probability
        peak = y.size * tone.amplitude**2 / (4 * sigma2) if sigma2 > 0 else np.inf
        if peak < np.log(y.size / 2 / config.get("kind.shaker-frame.detection_pfa")):
            raise NotIdentifiable(f"{where}: no tone stands out of the noise (periodogram peak {peak:.1f} "
                                  "noise variances); A_m_per_s2, omega_rad_s and phase_rad cannot be identified")
        min_periods = config.get("kind.shaker-frame.min_periods")
        if tone.frequency_hz * t_fit < min_periods:
            raise NotIdentifiable(
                f"{where}: the fitted part ({t_fit:.3g} s) holds {tone.frequency_hz * t_fit:.1f} periods of the "
                f"{tone.frequency_hz:.3g} Hz tone; at least {min_periods:g} are needed to identify omega_rad_s")
        omega = 2 * np.pi * tone.frequency_hz
        theta_ref = omega * (t - t[0]) + tone.phase_rad
        return {"t": t, "y": y, "fs": fs, "f0_hz": tone.frequency_hz, "theta_ref": theta_ref,
                "t_fit": t_fit}

    def not_identifiable(self, cause, data):
        f0, fs = data["f0_hz"], data["fs"]
        top = config.get("kind.shaker-frame.max_harmonic_fraction")
        if cause == "linkage-overtones" and 2 * f0 >= top * fs:
            return (f"the second harmonic ({2 * f0:.3g} Hz) lies above {top:g} of the sampling rate "
                    f"({fs:g} Hz); the record cannot show overtones")
        # a speed ripple is always testable: three periods of the tone in the fitted part (which
        # prepare demands) leave a band between two ripple periods and 0.8 of the tone's frequency
        return None

    def regressors(self, data):
        """The crank angle's 2nd and 3rd harmonics (a cubic in each holds the 4th, 6th and 9th) and
        time; not the fundamental, whose held-out residual is the extrapolated error of the fitted
        frequency, which grows with time and is no cause."""
        test = self.held_out(data)
        th = data["theta_ref"][test]
        out = {f"{_CRANK} ({f} {k} theta)": fn(k * th) for k in (2, 3) for f, fn in (("cos", np.cos), ("sin", np.sin))}
        return {**out, "time": data["t"][test]}

    # -- models -----------------------------------------------------------------------
    def _max_harmonic(self, data):
        top = config.get("kind.shaker-frame.max_harmonic_fraction")
        return int(max(1, min(MAX_HARMONIC, np.floor(top * data["fs"] / data["f0_hz"]))))

    def _refine_omega(self, t, y, omega0, harmonics, t_span):
        """Maximise the concentrated likelihood of the harmonic model over omega near omega0
        (within half a cycle over the span)."""
        half = np.pi / t_span
        res = minimize_scalar(lambda w: _linear(t, y, w, harmonics)[1], bounds=(omega0 - half, omega0 + half),
                              method="bounded",
                              options={"xatol": config.get("kind.shaker-frame.omega_xtol") * omega0})
        return float(res.x)

    def _ripple_band(self, omega, t_span):
        return (2 * np.pi * config.get("kind.shaker-frame.min_ripple_periods") / t_span,
                config.get("kind.shaker-frame.max_ripple_fraction") * omega)

    def _ripple_start(self, t, y, use, fs, omega, harmonics, t_span):
        """Candidate (omega_r, u, v): the strongest sideband pairs in the residual's spectrum, and
        one Gauss-Newton step in (u, v) from no ripple on the samples ``use``."""
        coef, _ = _linear(t[use], y[use], omega, harmonics)
        base = _design(t, omega, harmonics) @ coef
        r = y - base
        f, spec = _hann_spectrum(r, fs)
        f0 = omega / (2 * np.pi)
        lo = config.get("kind.shaker-frame.min_ripple_periods") / t_span
        hi = config.get("kind.shaker-frame.max_ripple_fraction") * f0
        fr = f[(f >= lo) & (f <= hi)]
        if fr.size == 0:
            return []
        power = np.interp(f0 + fr, f, spec) ** 2 + np.interp(f0 - fr, f, spec) ** 2
        peaks = [i for i in range(1, fr.size - 1) if power[i] >= power[i - 1] and power[i] >= power[i + 1]]
        peaks = sorted(peaks or [int(np.argmax(power))], key=lambda i: -power[i])
        starts = []
        eps = config.get("kind.shaker-frame.ripple_start_step")
        most = config.get("kind.shaker-frame.ripple_start_depth")
        tu, ru, bu = t[use], r[use], base[use]
        for i in peaks[:config.get("kind.shaker-frame.ripple_peaks")]:
            w_r = 2 * np.pi * fr[i]
            jac = np.column_stack([(_design(tu, omega, harmonics, (w_r, eps, 0)) @ coef - bu) / eps,
                                   (_design(tu, omega, harmonics, (w_r, 0, eps)) @ coef - bu) / eps])
            (u, v), *_ = np.linalg.lstsq(jac, ru, rcond=None)
            d = np.hypot(u, v)
            if d > most:
                u, v = most * u / d, most * v / d
            starts.append({"ripple_rad_s": w_r, "depth_cos": float(u), "depth_sin": float(v)})
        return starts

    def _choose_harmonics(self, t, y, omega, kmax, t_span, ripple=None):
        """Highest harmonic K in 2..kmax by the Bayesian information criterion, and omega
        (refined for each K by the concentrated likelihood when there is no ripple)."""
        n = y.size
        best = None
        for k in range(2, kmax + 1):
            w = omega if ripple is not None else self._refine_omega(t, y, omega, k, t_span)
            _, sse = _linear(t, y, w, k, ripple)
            bic = n * np.log(max(sse, _SSE_FLOOR) / n) + (2 * k + 2) * np.log(n)
            if best is None or bic < best[0]:
                best = (bic, k, w)
        return best[1], best[2]

    def _fit_ripple(self, tt, y, use, fs, omega, harmonics, t_span, starts=None):
        """Nonlinear least squares of (omega, omega_r, u, v), the coefficients projected out;
        the best of the starts.  Returns (omega, (omega_r, u, v))."""
        lo, hi = self._ripple_band(omega, t_span)
        if lo >= hi:
            raise NotIdentifiable(f"the fitted part ({t_span:.3g} s) is too short for a ripple below "
                                  f"{hi / (2 * np.pi):.3g} Hz")
        if starts is None:
            starts = [{"omega_rad_s": omega, **st}
                      for st in self._ripple_start(tt, y, use, fs, omega, harmonics, t_span)]
        if not starts:
            raise NotIdentifiable("no sideband of the frame frequency to start a ripple from")
        tu, yu = tt[use], y[use]
        space = ParameterSpace((_reach("omega_rad_s", omega), Parameter("ripple_rad_s", lo, hi)) + _depths())

        def projected(p):
            phi = _design(tu, p["omega_rad_s"], harmonics, tuple(p[k] for k in _RIPPLE[1:]))
            c, *_ = np.linalg.lstsq(phi, yu, rcond=None)
            return phi @ c - yu

        p = multistart_least_squares(projected, space, starts).values
        return p["omega_rad_s"], tuple(p[k] for k in _RIPPLE[1:])

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        # ``start`` is not used: every fit starts from its own data, since the number of
        # overtones, and so the parameter vector, may differ between the parts of a record
        idx = np.arange(data["y"].size) if part is None else np.asarray(part)
        t, y, fs = data["t"][idx], data["y"][idx], data["fs"]
        t0 = data["t"][0]
        tt = t - t0  # the models run on time from the record's start; phases are converted at the end
        t_span = tt[-1] - tt[0] + 1 / fs
        causes = tuple(causes)
        overtones, ripple, saturation = (c in causes for c in CAUSES)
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
                                                  starts=[dict(zip(_RIPPLE, (omega,) + rip))])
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
        rel = config.get("kind.shaker-frame.saturation_scale")
        scale = np.r_[np.abs(p0[:-1]) * rel + config.get("kind.shaker-frame.saturation_scale_floor"), limit0 * rel]
        params = [_reach("omega_rad_s", p0[0])]
        if struct.ripple:
            params += [_reach("ripple_rad_s", p0[1]), *_depths()]
        params += [Parameter(f"c{i}", -np.inf, np.inf) for i in range(struct.n_linear)]
        low, high = config.get("kind.shaker-frame.limit_reach")
        params.append(Parameter("limit_m_per_s2", low * limit0, high * limit0))
        space = ParameterSpace(tuple(params))
        found = multistart_least_squares(lambda p: _evaluate(struct, space.to_internal(p), tt) - y, space,
                                         [dict(zip(space.names, p0))], x_scale=scale)
        return found.vector()

    def _fitted(self, struct: _Structure, theta, causes, t0) -> FittedModel:
        omega, ripple, coef, limit = _unpack(struct, theta)
        a1, b1 = coef[1], coef[2]
        # the phase at t = 0 s of the record's time (the model runs from its first sample)
        params = {"A_m_per_s2": float(np.hypot(a1, b1)), "omega_rad_s": float(omega),
                  "phase_rad": float(np.angle(np.exp(1j * (np.arctan2(-b1, a1) - omega * t0)))),
                  "offset_m_per_s2": float(coef[0])}
        for k in range(2, struct.harmonics + 1):
            params[f"A{k}_m_per_s2"] = float(np.hypot(coef[2 * k - 1], coef[2 * k]))
        if ripple is not None:
            params["ripple_Hz"], params["depth"] = float(ripple[0] / (2 * np.pi)), float(np.hypot(*ripple[1:]))
        if limit is not None:
            params["limit_m_per_s2"] = float(limit)
        theta = np.asarray(theta, float)
        return _FrameModel(tuple(causes), params, lambda data: _evaluate(struct, theta, data["t"] - t0), theta)

    # -- judgement --------------------------------------------------------------------
    def no_effect(self, cause, fitted, ctx=None):
        if cause == "linkage-overtones":
            return not any(k in fitted.parameters for k in OVERTONE_PARAMETERS)
        if cause == "sensor-saturation":
            # a limit that cuts (almost) no sample of the model does nothing
            return fitted.clipped_fraction < config.get("kind.shaker-frame.min_clipped_fraction")
        return super().no_effect(cause, fitted, ctx)
