"""Experiment kind ``mount``: transmissibility of the gimbal's mount at several base levels.

The record holds, for every run of a stepped-sine test, the shaker frequency
``f`` and the amplitudes at that frequency of the base and top accelerations
(two accelerometers, under and above the mount).  Only magnitudes: integrating
the accelerations to positions is unreliable (thesis Section 1.3), so the mount
is identified by nonlinear least squares on the magnitude of the
transmissibility (thesis 4.6.1).

Judged output: the transmissibility in decibels, ``20 log10(top / base)``.
An accelerometer's errors are proportional to its reading (sensitivity,
cross-axis coupling, the amplitude estimate), so the same relative error weighs
the same at the isolation floor (-20 dB) as at the resonance peak (+15 dB); on a
linear scale the few rows near the resonance would decide the fit alone.  The
accelerometers' own DC-100 Hz response is the same in both channels and cancels
in the ratio.

Weighting: every row is weighted by the inverse of its standard deviation in dB
under an error model, a relative error of each channel (``RELATIVE_ERROR``) and
an additive amplitude noise (``AMPLITUDE_NOISE_M_PER_S2``, or the record's
metadata ``amplitude_noise_m_per_s2``), so that the quietest runs, the noisiest
in dB, do not decide the fit.  The held-out errors the engine tests
(:class:`WeightedValidated`) are standardised the same way; ``fit_percent`` stays
the fit of the transmissibility in dB.  A cause must also change the prediction
of some row by ``MIN_EFFECT_SIGMAS`` standard deviations, or it is taken as no
effect, however much noise it fits.

Nominal model: the linear base-excited spring-damper, ``|T|`` of
:func:`rigtools.mount.transmissibility` (``fn_Hz``, ``zeta``); it does not depend
on the base level.

Causes (first-harmonic models, :func:`rigtools.mount.harmonic_balance`):

* ``friction-damping`` (``mu_m_per_s2``): the roll damper's dry friction per
  payload mass; its describing function is a dashpot ``4 mu / (pi w Z)`` that
  weakens as the amplitude grows, so the resonance rises with the base level and
  the mount sticks (``T = 1``) at low levels.  ``zeta`` stays as the viscous part.
* ``stiffening-spring`` (``k3_per_m2s2``): a cubic spring per payload mass; by
  harmonic balance the resonance moves up the backbone
  ``f_n sqrt(1 + 3 k3 Z^2 / (4 w_n^2))`` as the level grows (upper branch).
* ``second-mode`` (``f2_Hz``, ``mass_ratio``, ``zeta2``): a second mass on the top
  plate (a rocking mode of the gimbal seen along the vertical): an anti-resonance
  of the top at ``f2_Hz`` and a second peak; it does not depend on the level.
  ``zeta2`` is bounded by 0.3: an overdamped "mode" shows no notch and would only
  bend the curve, which is not what the cause claims.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.identification.nls import fit_curve
from rigtools.identification.mount import MIN_BAND_RATIO, MIN_FREQUENCIES, MIN_SPREAD_DB, level_groups, peak_start
from rigtools.physics.mount import harmonic_balance, transmissibility
from rigtools.records import Record
from rigtools.physics.accelerometer import SENSOR_RANGE_M_PER_S2
from rigtools.diagnosis.engine import (CauseInfo, FittedModel, NotIdentifiable, Structure, TableKind, Validated,
                      metadata_number)

__all__ = ["Mount", "WeightedValidated", "level_groups", "measured_peaks"]

#: The causes in the order their parameters follow the nominal ones in ``theta``.
_ORDER = ("friction-damping", "stiffening-spring", "second-mode")
#: k3 is fitted in units of 1e6 / (m^2 s^2), which keeps the parameter vector near unity.
_K3_UNIT = 1e6
#: The error model that weights the rows of the fit: each channel's amplitude has a relative
#: error (sensitivity, cross-axis) and an additive noise (the CXL04LP3's noise through the
#: amplitude estimate of a 1 s run at 1 kHz, about 0.01 m/s^2 * sqrt(2 / 1000)).  A record may
#: state its own in the metadata keys ``relative_error`` and ``amplitude_noise_m_per_s2``.
RELATIVE_ERROR = 0.003
AMPLITUDE_NOISE_M_PER_S2 = 5e-4
_DB_PER_NEPER = 20.0 / np.log(10.0)
#: Amplitudes at the fundamental from this value up come from a clipped CXL04LP3 (range +-4 g):
#: a sine clipped at L has a fundamental of up to 4 L / pi, unclipped it stays below L.
CLIPPED_M_PER_S2 = 0.98 * SENSOR_RANGE_M_PER_S2
#: A cause must change the prediction of some row by this many standard deviations of the error model.
MIN_EFFECT_SIGMAS = 3.0
#: The least spread of base levels (largest / smallest) that separates amplitude-dependent effects.
MIN_LEVEL_RATIO = 1.5


def _db(t):
    return 20.0 * np.log10(t)


@dataclass(frozen=True)
class WeightedValidated(Validated):
    """Held-out transmissibility in dB, whose ``error`` is standardised by the error model.

    ``fit_percent`` is the fit (4.19) of the transmissibility in dB; ``error`` (what the
    significance and structure tests see) is ``w (y - y_hat)``, so that the rows with the
    smallest amplitudes, the noisiest in dB, do not decide them; ``error_db`` is
    ``y - y_hat`` in dB.
    """

    weights: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        return self.weights * (self.y - self.y_hat)

    @property
    def error_db(self) -> np.ndarray:
        return self.y - self.y_hat


class Mount(TableKind):
    name = "mount"
    nominal_parameters = ("fn_Hz", "zeta")
    causes = {
        "friction-damping": CauseInfo(
            "friction-damping", ("mu_m_per_s2",),
            "the damping falls as the base level grows, the signature of dry (Coulomb) friction in the "
            "roll damper"),
        "stiffening-spring": CauseInfo(
            "stiffening-spring", ("k3_per_m2s2",),
            "the resonance moves up with the base level, the signature of springs that stiffen with "
            "deflection"),
        "second-mode": CauseInfo(
            "second-mode", ("f2_Hz", "mass_ratio", "zeta2"),
            "a notch and a second peak above the mount's resonance, independent of the base level: a "
            "second mass on its own spring"),
    }

    def __init__(self):
        self._memo: dict = {}
        self._memo_y = None
        self._memo_y_data = None

    # -- data -------------------------------------------------------------------------
    def prepare(self, record: Record):
        where = record.path or "record"
        f = np.asarray(record["f"], float)
        base = np.asarray(record["base"], float)
        top = np.asarray(record["top"], float)
        for name, v in (("f", f), ("base", base), ("top", top)):
            bad = np.flatnonzero(v <= 0)
            if bad.size:
                what = "a frequency" if name == "f" else "an amplitude"
                raise NotIdentifiable(f"{where}: {name} is {what} and must be positive; row {bad[0] + 1} holds "
                                      f"{v[bad[0]]:g}")
        for name, v in (("base", base), ("top", top)):
            over = np.flatnonzero(v >= CLIPPED_M_PER_S2)
            if over.size:
                raise NotIdentifiable(f"{where}: the {name} amplitude {v[over[0]]:.4g} m/s^2 in row {over[0] + 1} "
                                      f"reaches the accelerometer's range (+-4 g); a clipped reading cannot be "
                                      "fitted: repeat the run at a lower level or leave it out")
        distinct = np.unique(np.round(f, 2))
        if distinct.size == 1:
            raise NotIdentifiable(f"{where}: every row is at {distinct[0]:g} Hz; a single frequency cannot "
                                  "identify fn_Hz and zeta")
        if distinct.size < MIN_FREQUENCIES:
            raise NotIdentifiable(f"{where}: {distinct.size} distinct frequencies cannot identify fn_Hz and zeta; "
                                  f"at least {MIN_FREQUENCIES} are needed")
        ratio = f.max() / f.min()
        if ratio < MIN_BAND_RATIO:
            raise NotIdentifiable(f"{where}: the band {f.min():.3g}-{f.max():.3g} Hz is too narrow (ratio "
                                  f"{ratio:.2f} < {MIN_BAND_RATIO:g}) to identify fn_Hz and zeta; it must span "
                                  "the resonance")
        noise = self._metadata_number(record, "amplitude_noise_m_per_s2", AMPLITUDE_NOISE_M_PER_S2)
        rel = self._metadata_number(record, "relative_error", RELATIVE_ERROR)
        sigma_db = _DB_PER_NEPER * np.sqrt(2 * rel**2 + (noise / top) ** 2 + (noise / base) ** 2)
        data = {"f": f, "base": base, "top": top, "y": _db(top / base), "w": 1.0 / sigma_db}
        if np.ptp(data["y"]) < MIN_SPREAD_DB:
            raise NotIdentifiable(f"{where}: the transmissibility stays within {np.ptp(data['y']):.2g} dB over "
                                  "the record; the mount did not move relative to its base and fn_Hz, zeta "
                                  "cannot be identified")
        fn = self._fit_nominal(data).parameters["fn_Hz"]
        if not f.min() / 1.1 <= fn <= 1.1 * f.max():
            raise NotIdentifiable(f"{where}: the fitted resonance, {fn:.3g} Hz, lies outside the band "
                                  f"{f.min():.3g}-{f.max():.3g} Hz; the record cannot identify fn_Hz and zeta")
        return data

    @staticmethod
    def _metadata_number(record, key, default):
        return metadata_number(record, key, default)

    def not_identifiable(self, cause, data):
        if cause in ("friction-damping", "stiffening-spring"):
            ratio = data["base"].max() / data["base"].min()
            if ratio < MIN_LEVEL_RATIO:
                return (f"the base levels span a ratio of {ratio:.2f} ({data['base'].min():.3g}-"
                        f"{data['base'].max():.3g} m/s^2); an amplitude-dependent effect needs levels apart "
                        f"by at least {MIN_LEVEL_RATIO:g}")
        if cause == "second-mode":
            n = np.unique(np.round(data["f"], 2)).size
            if n < 8:
                return f"the record has {n} distinct frequencies; a second mode needs at least 8"
        return None

    def validate(self, causes, data) -> WeightedValidated:
        plain = super().validate(causes, data)
        return WeightedValidated(plain.y, plain.y_hat, data["w"])

    def regressors(self, data):
        return {"the frequency f": data["f"], "the base level": np.log(data["base"])}

    # -- models -----------------------------------------------------------------------
    @staticmethod
    def _canonical(causes):
        unknown = [c for c in causes if c not in _ORDER]
        if unknown:
            raise KeyError(f"mount: unknown cause(s) {unknown}; the catalogue has {list(_ORDER)}")
        return tuple(c for c in _ORDER if c in causes)

    @staticmethod
    def _names(causes):
        names = ["fn_Hz", "zeta"]
        if "friction-damping" in causes:
            names.append("mu_m_per_s2")
        if "stiffening-spring" in causes:
            names.append("k3_per_m2s2")
        if "second-mode" in causes:
            names += ["f2_Hz", "mass_ratio", "zeta2"]
        return names

    @staticmethod
    def _unpack(causes, theta):
        p = dict(zip(Mount._names(causes), theta))
        if "k3_per_m2s2" in p:
            p["k3_per_m2s2"] = p["k3_per_m2s2"] * _K3_UNIT
        return p

    @staticmethod
    def _predict(causes, theta, d):
        p = Mount._unpack(causes, theta)
        if not causes:
            return _db(transmissibility(d["f"], p["fn_Hz"], p["zeta"]))
        second = (p["f2_Hz"], p["mass_ratio"], p["zeta2"]) if "second-mode" in causes else None
        hb = harmonic_balance(d["f"], d["base"], p["fn_Hz"], p["zeta"], mu_m_per_s2=p.get("mu_m_per_s2", 0.0),
                              k3_per_m2s2=p.get("k3_per_m2s2", 0.0), second_mode=second)
        return _db(hb.transmissibility)

    def _bounds(self, causes, d):
        f = d["f"]
        lower = [0.3 * f.min(), 1e-3]
        upper = [3.0 * f.max(), 2.0]
        if "friction-damping" in causes:
            lower.append(0.0)
            upper.append(2.0 * d["base"].max())
        if "stiffening-spring" in causes:
            lower.append(0.0)
            upper.append(1e6)
        if "second-mode" in causes:
            lower += [0.5 * f.min(), 1e-4, 2e-3]
            upper += [2.0 * f.max(), 0.9, 0.3]
        return np.array(lower), np.array(upper)

    def _solve(self, causes, d, starts):
        lower, upper = self._bounds(causes, d)
        names = self._names(causes)
        best = None
        for s0 in starts:
            s0 = np.clip(np.asarray(s0, float), lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
            fit = fit_curve(lambda th, dd: self._predict(causes, th, dd), d, d["y"], s0, names=names,
                            bounds=(lower, upper), weights=d["w"], require_identifiable=False, method="trf")
            if best is None or fit.cost < best.cost:
                best = fit
        return best

    def _nominal_starts(self, d):
        return peak_start(d["f"], d["y"])

    def _fit_nominal(self, d):
        fit = self._solve((), d, self._nominal_starts(d))
        return self._model((), fit.x)

    def _model(self, causes, theta):
        theta = np.array(theta, float)
        p = self._unpack(causes, theta)
        return FittedModel(causes, p, lambda dd, th=theta, cs=causes: self._predict(cs, th, dd), theta)

    def _cause_starts(self, cause, nominal_theta, d):
        fn, zeta = nominal_theta[0], nominal_theta[1]
        wn = 2 * np.pi * fn
        a_min, a_max = float(d["base"].min()), float(d["base"].max())
        if cause == "friction-damping":
            return [[fn, zeta * zf, mu] for zf, mu in ((0.5, 0.25 * a_min), (0.2, 0.6 * a_min), (1.0, 0.05 * a_min))]
        if cause == "stiffening-spring":
            z_max = a_max / (2 * max(zeta, 0.02) * wn**2)
            return [[fn, zeta, 2 * s * wn**2 / (0.75 * z_max**2) / _K3_UNIT] for s in (0.01, 0.05, 0.2)]
        f = d["f"]
        lo, hi = max(f.min(), 1.15 * fn), f.max()
        grid = np.geomspace(lo, hi, 5) if hi > lo else np.array([hi])
        return [[fn, zeta, f2, 0.1, 0.05] for f2 in grid]

    def _memo_for(self, data):
        if self._memo_y is not data["y"]:
            self._memo, self._memo_y, self._memo_y_data = {}, data["y"], data
        return self._memo

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = self._canonical(causes)
        memo = self._memo_for(data) if part is None and start is None else None
        if memo is not None and causes in memo:
            return memo[causes]
        d = self.subset(data, part)
        if start is not None:
            model = self._model(causes, self._solve(causes, d, [start]).x)
        elif not causes:
            model = self._fit_nominal(d)
        else:
            nominal = self.fit((), data, part)
            if len(causes) == 1:
                starts = self._cause_starts(causes[0], nominal.theta, d)
                # and the nominal itself with the cause switched off, so the extension cannot lose
                starts.append(list(nominal.theta) + self._off(causes[0], d))
            else:
                starts = [self._combined_start(causes, data, part, nominal)]
            model = self._model(causes, self._solve(causes, d, starts).x)
        if memo is not None:
            memo[causes] = model
        return model

    def _off(self, cause, d):
        """The cause's parameters (in ``theta``'s order) with the cause (almost) switched off."""
        if cause == "second-mode":
            return [2.0 * d["f"].max(), 1e-3, 0.05]
        return [0.0]

    def _combined_start(self, causes, data, part, nominal):
        """Start of a multi-cause fit: the best fit of one cause fewer, plus the single-cause fit of the rest."""
        best = None
        for drop in causes:
            rest = tuple(c for c in causes if c != drop)
            sub = self.fit(rest, data, part)
            d = self.subset(data, part)
            cost = float(np.sum((d["w"] * (sub.predict(d) - d["y"])) ** 2))
            if best is None or cost < best[0]:
                best = (cost, drop, sub)
        _, drop, sub = best
        single = self.fit((drop,), data, part)
        theta = list(sub.theta[:2])
        for c in causes:
            src = sub if c != drop else single
            theta += self._cause_slice(c, src)
        return theta

    def _cause_slice(self, cause, model):
        names = self._names(model.causes)
        want = {"friction-damping": ["mu_m_per_s2"], "stiffening-spring": ["k3_per_m2s2"],
                "second-mode": ["f2_Hz", "mass_ratio", "zeta2"]}[cause]
        return [float(model.theta[names.index(n)]) for n in want]

    def effect_size(self, cause, fitted, data=None) -> float:
        """Largest change, in standard deviations of the error model, that ``cause`` makes to the
        predicted transmissibility of ``fitted`` over the record's rows (the cause switched off,
        every other parameter kept)."""
        data = self._memo_y_data if data is None else data
        causes = fitted.causes
        theta = np.array(fitted.theta, float)
        # no friction, no cubic term, no mass on the second spring (D = 1)
        switch = {"friction-damping": "mu_m_per_s2", "stiffening-spring": "k3_per_m2s2",
                  "second-mode": "mass_ratio"}[cause]
        theta[self._names(causes).index(switch)] = 0.0
        with_cause = fitted.predict(data)
        without = self._predict(causes, theta, data)
        return float(np.max(np.abs(with_cause - without) * data["w"]))

    def no_effect(self, cause, fitted, ctx=None):
        # a cause that changes no row by three standard deviations of the error model is not one
        # the record shows, however much noise it fits
        return self.effect_size(cause, fitted) < MIN_EFFECT_SIGMAS

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        p = fitted.parameters
        cut = f"cuts the held-out rms error by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        peaks = measured_peaks(self._memo_y_data) if self._memo_y_data is not None else []
        low, high = (peaks[0], peaks[-1]) if len(peaks) > 1 else (None, None)
        if cause == "friction-damping":
            seen = (f"the measured peak rises from {low[2]:.1f} dB at {low[0]:.2g} m/s^2 to {high[2]:.1f} dB at "
                    f"{high[0]:.2g} m/s^2, which no linear mount does; " if low else "")
            return (f"{seen}dry friction of {p['mu_m_per_s2']:.3g} m/s^2 per unit payload mass, whose equivalent "
                    f"damping falls as the amplitude grows, {cut}")
        if cause == "stiffening-spring":
            seen = (f"the measured peak moves from {low[1]:.2f} Hz at {low[0]:.2g} m/s^2 to {high[1]:.2f} Hz at "
                    f"{high[0]:.2g} m/s^2; " if low else "")
            return (f"{seen}a cubic spring k3 = {p['k3_per_m2s2']:.3g} 1/(m^2 s^2), whose resonance moves up "
                    f"with amplitude, {cut}")
        s = {x.regressor: x for x in before}["the frequency f"]
        return (f"the residual follows the frequency at every level alike (a cubic in f explains "
                f"{100 * s.r_squared:.0f} % of it); a second mode at {p['f2_Hz']:.3g} Hz carrying "
                f"{100 * p['mass_ratio']:.0f} % of the payload {cut}")


def measured_peaks(data):
    """``(level m/s^2, frequency Hz, transmissibility dB)`` of the measured peak at each base level."""
    labels = level_groups(data["base"])
    out = []
    for g in np.unique(labels):
        rows = np.flatnonzero(labels == g)
        i = rows[np.argmax(data["y"][rows])]
        out.append((float(np.median(data["base"][rows])), float(data["f"][i]), float(data["y"][i])))
    return out
