"""Experiment kind ``mount``: transmissibility of the gimbal's mount at several base levels.

The record holds, for every run of a stepped-sine test, the shaker frequency ``f`` and
the amplitudes at that frequency of the base and top accelerations.  Only magnitudes
(integrating accelerations to positions is unreliable, thesis Section 1.3): the mount is
identified by nonlinear least squares on the transmissibility in decibels,
``20 log10(top / base)`` (thesis 4.6.1), so that the same relative error of an
accelerometer weighs the same at the isolation floor as at the resonance peak.

Every row is weighted by the inverse of its standard deviation in dB under an error
model: a relative error of each channel and an additive amplitude noise (the named
defaults ``kind.mount.*``, or the record's metadata ``relative_error`` and
``amplitude_noise_m_per_s2``).  The held-out errors the engine tests
(:class:`WeightedValidated`) are standardised the same way; ``fit_percent`` stays the
fit of the transmissibility in dB.  A cause must also change the prediction of some row
by ``kind.mount.min_effect_sigmas`` standard deviations, or it is taken as no effect.

Nominal model: the chapter's linear mount, ``|T|`` of
:func:`rigtools.physics.mount.transmissibility` (``fn_Hz``, ``zeta``).  Causes
(:data:`CAUSES`) extend it through the chapter's first-harmonic model,
:func:`rigtools.physics.mount.harmonic_balance`:

* ``friction-damping`` (``mu_m_per_s2``): the roll damper's dry friction per payload
  mass, a dashpot ``4 mu / (pi w Z)`` that weakens as the amplitude grows: the
  resonance rises with the base level and the mount sticks at low levels;
* ``stiffening-spring`` (``k3_per_m2s2``): a cubic spring per payload mass; the
  resonance moves up the backbone ``f_n sqrt(1 + 3 k3 Z^2 / (4 w_n^2))`` with the level;
* ``second-mode`` (``f2_Hz``, ``mass_ratio``, ``zeta2``): a second mass on the top
  plate: a notch at ``f2_Hz`` and a second peak, independent of the level (``zeta2`` is
  bounded by 0.3: an overdamped "mode" shows no notch).

Every fit is one bounded multistart search
(:func:`rigtools.identification.search.multistart_least_squares`) over the declared
parameters, with bounds from the record's band and levels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rigtools import config
from rigtools.diagnosis.catalogue import Cause, Context, evidence_fields
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, Structure, TableKind, Validated, metadata_number
from rigtools.identification.mount import (MIN_BAND_RATIO, MIN_FREQUENCIES, MIN_SPREAD_DB, linear_mount_space,
                                           measured_peaks, peak_start)
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.accelerometer import SENSOR_RANGE_M_PER_S2
from rigtools.physics.mount import harmonic_balance, transmissibility
from rigtools.records import Record

__all__ = ["Mount", "WeightedValidated", "CAUSES"]

config.register({
    # the rows' error model: a relative error of each channel and an additive noise (the CXL04LP3's through
    # the amplitude estimate of a 1 s run at 1 kHz, about 0.01 m/s^2 * sqrt(2 / 1000))
    "kind.mount.relative_error": 0.003,
    "kind.mount.amplitude_noise_m_per_s2": 5e-4,
    # amplitudes from this share of the sensor's range (+-4 g) up come from a clipped sensor (a sine clipped
    # at L has a fundamental of up to 4 L / pi; unclipped it stays below L)
    "kind.mount.clipped_share_of_range": 0.98,
    # a cause must change the prediction of some row by this many standard deviations of the error model
    "kind.mount.min_effect_sigmas": 3.0,
    # the least spread of base levels (largest / smallest) that separates amplitude-dependent effects, and
    # the fewest distinct frequencies that identify a second mode
    "kind.mount.min_level_ratio": 1.5,
    "kind.mount.second_mode_min_frequencies": 8,
    # the fitted resonance must lie within this factor of the band
    "kind.mount.resonance_band_margin": 1.1,
    # bounds: mu up to this multiple of the highest base level; f2 over these factors of the band
    "kind.mount.mu_upper_per_base": 2.0,
    "kind.mount.f2_band_factors": (0.5, 2.0),
    # starts: friction (zeta over the nominal's, mu over the lowest level); stiffening: backbone shifts at
    # the linear resonance amplitude of the highest level (zeta taken no smaller than the minimum); second
    # mode: a grid of f2 from a factor over fn to the band's top, with (mass_ratio, zeta2)
    "kind.mount.friction_starts": ((0.5, 0.25), (0.2, 0.6), (1.0, 0.05)),
    "kind.mount.stiffening_shifts": (0.01, 0.05, 0.2),
    "kind.mount.stiffening_min_zeta": 0.02,
    "kind.mount.f2_grid_points": 5,
    "kind.mount.f2_grid_low_per_fn": 1.15,
    "kind.mount.second_mode_start": (0.1, 0.05),
    # the second mode (almost) switched off: f2 over the band's top, mass_ratio, zeta2
    "kind.mount.second_mode_off": (2.0, 1e-3, 0.05),
})

#: k3 is searched in units of 1e6 / (m^2 s^2), which keeps the parameter vector near unity.
_K3_UNIT = 1e6
_K3, _K3_SEARCHED = "k3_per_m2s2", "k3_per_m2s2/1e6"
#: (3/4) k3 Z^2 is the cubic spring's first harmonic over Z (harmonic balance).
_CUBIC_FUNDAMENTAL = 0.75
_DB_PER_NEPER = 20.0 / np.log(10.0)


def _db(t):  # transmissibility in dB
    return 20 * np.log10(t)


def _evidence_friction(x) -> str:
    low, high = _extreme_peaks(x)
    seen = (f"the measured peak rises from {low[2]:.1f} dB at {low[0]:.2g} m/s^2 to {high[2]:.1f} dB at "
            f"{high[0]:.2g} m/s^2, which no linear mount does; " if low else "")
    return (f"{seen}dry friction of {x['mu_m_per_s2']:.3g} m/s^2 per unit payload mass, whose equivalent "
            f"damping falls as the amplitude grows, {_cut(x)}")


def _evidence_stiffening(x) -> str:
    low, high = _extreme_peaks(x)
    seen = (f"the measured peak moves from {low[1]:.2f} Hz at {low[0]:.2g} m/s^2 to {high[1]:.2f} Hz at "
            f"{high[0]:.2g} m/s^2; " if low else "")
    return (f"{seen}a cubic spring k3 = {x[_K3]:.3g} 1/(m^2 s^2), whose resonance moves up with amplitude, "
            f"{_cut(x)}")


def _evidence_second_mode(x) -> str:
    return (f"the residual follows the frequency at every level alike (a cubic in f explains "
            f"{x['r2']['the frequency f']:.0f} % of it); a second mode at {x['f2_Hz']:.3g} Hz carrying "
            f"{100 * x['mass_ratio']:.0f} % of the payload {_cut(x)}")


def _cut(x) -> str:
    return f"cuts the held-out rms error by {x['reduction_pct']:.0f} % (p = {x['p_value']:.1g})"


def _extreme_peaks(x):  # the measured peaks of the lowest and the highest base level
    return (x["peaks"][0], x["peaks"][-1]) if len(x["peaks"]) > 1 else (None, None)


#: The causes, in the order their parameters follow the nominal ones in ``theta``.  Bounds that
#: depend on the record (``mu``'s, ``f2``'s) are set by :meth:`Mount._space`.
CAUSES = (
    Cause("friction-damping",
          (Parameter("mu_m_per_s2", 0.0, math.inf, no_effect=0.0, summary="dry friction per payload mass"),),
          "the damping falls as the base level grows, the signature of dry (Coulomb) friction in the roll damper",
          _evidence_friction),
    Cause("stiffening-spring",
          (Parameter(_K3, 0.0, 1e12, no_effect=0.0, summary="cubic stiffness per payload mass"),),
          "the resonance moves up with the base level, the signature of springs that stiffen with deflection",
          _evidence_stiffening),
    Cause("second-mode",
          (Parameter("f2_Hz", 0.0, math.inf, summary="the second mode's frequency"),
           Parameter("mass_ratio", 1e-4, 0.9, no_effect=0.0, summary="the second mass over the payload's"),
           Parameter("zeta2", 2e-3, 0.3, summary="the second mode's damping ratio")),
          "a notch and a second peak above the mount's resonance, independent of the base level: a second mass "
          "on its own spring",
          _evidence_second_mode),
)
_BY_ID = {c.id: c for c in CAUSES}
_ORDER = tuple(_BY_ID)


@dataclass(frozen=True)
class WeightedValidated(Validated):
    """Held-out transmissibility in dB; ``error`` (what the tests see) is ``w (y - y_hat)``, so that the
    noisiest rows in dB do not decide them; ``fit_percent`` is the fit (4.19) in dB.

    Parameters
    ----------
    y, y_hat : ndarray
        Measured and predicted held-out outputs.
    weights : ndarray
        The rows' weights (1 / standard deviation).
    """

    weights: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:  # the standardised held-out error
        return self.weights * (self.y - self.y_hat)

    @property
    def error_db(self) -> np.ndarray:  # the held-out error in dB
        return self.y - self.y_hat


class Mount(TableKind):
    """The ``mount`` kind: the linear mount extended by :data:`CAUSES`, weighted rows, k-fold validation.

    Attributes
    ----------
    name, nominal_parameters, causes : the kind's id, the nominal parameters, :data:`CAUSES` by id.
    """

    name = "mount"
    nominal_parameters = ("fn_Hz", "zeta")
    causes = _BY_ID

    def prepare(self, record: Record) -> Context:
        """``f``, ``base``, ``top``, ``y`` (dB), ``w`` (weights) in a Context, or NotIdentifiable."""
        where = record.path or "record"
        f, base, top = (np.asarray(record[k], float) for k in ("f", "base", "top"))
        for name, v in (("f", f), ("base", base), ("top", top)):
            bad = np.flatnonzero(v <= 0)
            if bad.size:
                what = "a frequency" if name == "f" else "an amplitude"
                raise NotIdentifiable(f"{where}: {name} is {what} and must be positive; row {bad[0] + 1} holds "
                                      f"{v[bad[0]]:g}")
        clipped = config.get("kind.mount.clipped_share_of_range") * SENSOR_RANGE_M_PER_S2
        for name, v in (("base", base), ("top", top)):
            over = np.flatnonzero(v >= clipped)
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
        noise = metadata_number(record, "amplitude_noise_m_per_s2", config.get("kind.mount.amplitude_noise_m_per_s2"))
        rel = metadata_number(record, "relative_error", config.get("kind.mount.relative_error"))
        sigma_db = _DB_PER_NEPER * np.sqrt(2 * rel**2 + (noise / top) ** 2 + (noise / base) ** 2)
        data = Context({"f": f, "base": base, "top": top, "y": _db(top / base), "w": 1 / sigma_db}, record)
        if np.ptp(data["y"]) < MIN_SPREAD_DB:
            raise NotIdentifiable(f"{where}: the transmissibility stays within {np.ptp(data['y']):.2g} dB over "
                                  "the record; the mount did not move relative to its base and fn_Hz, zeta "
                                  "cannot be identified")
        fn = self.fit((), data).parameters["fn_Hz"]
        margin = config.get("kind.mount.resonance_band_margin")
        if not f.min() / margin <= fn <= margin * f.max():
            raise NotIdentifiable(f"{where}: the fitted resonance, {fn:.3g} Hz, lies outside the band "
                                  f"{f.min():.3g}-{f.max():.3g} Hz; the record cannot identify fn_Hz and zeta")
        return data

    def not_identifiable(self, cause, data):
        """Why the record cannot identify ``cause``: one base level for an amplitude effect, few frequencies."""
        if cause in ("friction-damping", "stiffening-spring"):
            ratio = data["base"].max() / data["base"].min()
            least = config.get("kind.mount.min_level_ratio")
            if ratio < least:
                return (f"the base levels span a ratio of {ratio:.2f} ({data['base'].min():.3g}-"
                        f"{data['base'].max():.3g} m/s^2); an amplitude-dependent effect needs levels apart "
                        f"by at least {least:g}")
        if cause == "second-mode":
            n = np.unique(np.round(data["f"], 2)).size
            least = config.get("kind.mount.second_mode_min_frequencies")
            if n < least:
                return f"the record has {n} distinct frequencies; a second mode needs at least {least}"
        return None

    def validate(self, causes, data) -> WeightedValidated:  # k-fold, errors standardised by the weights
        plain = super().validate(causes, data)
        return WeightedValidated(plain.y, plain.y_hat, data["w"])

    def regressors(self, data):
        return {"the frequency f": data["f"], "the base level": np.log(data["base"])}

    @staticmethod
    def _canonical(causes):
        if any(c not in _ORDER for c in causes):
            raise KeyError(f"mount: unknown cause(s) {[c for c in causes if c not in _ORDER]}; the catalogue "
                           f"has {list(_ORDER)}")
        return tuple(c for c in _ORDER if c in causes)

    @staticmethod
    def _names(causes):
        return ["fn_Hz", "zeta"] + [n for c in causes for n in _BY_ID[c].names]

    @staticmethod
    def _unpack(causes, theta):
        p = dict(zip(Mount._names(causes), theta))
        if _K3 in p:
            p[_K3] = p[_K3] * _K3_UNIT
        return p

    @staticmethod
    def _predict(causes, theta, d):
        p = Mount._unpack(causes, theta)
        if not causes:
            return _db(transmissibility(d["f"], p["fn_Hz"], p["zeta"]))
        second = (p["f2_Hz"], p["mass_ratio"], p["zeta2"]) if "second-mode" in causes else None
        hb = harmonic_balance(d["f"], d["base"], p["fn_Hz"], p["zeta"], mu_m_per_s2=p.get("mu_m_per_s2", 0),
                              k3_per_m2s2=p.get(_K3, 0), second_mode=second)
        return _db(hb.transmissibility)

    @staticmethod
    def _space(causes, d) -> ParameterSpace:
        """The searched space of the model with ``causes`` on the rows ``d`` (k3 in units of 1e6)."""
        f = d["f"]
        f2_lo, f2_hi = config.get("kind.mount.f2_band_factors")
        record_bounds = {"mu_m_per_s2": (0, config.get("kind.mount.mu_upper_per_base") * d["base"].max()),
                         "f2_Hz": (f2_lo * f.min(), f2_hi * f.max()),
                         _K3: (0, _BY_ID["stiffening-spring"].parameters[0].upper / _K3_UNIT)}
        params = list(linear_mount_space(f).parameters)
        for c in causes:
            for p in _BY_ID[c].parameters:
                lo, hi = record_bounds.get(p.name, (p.lower, p.upper))
                params.append(p.with_(name=_K3_SEARCHED if p.name == _K3 else p.name, lower=lo, upper=hi))
        return ParameterSpace(tuple(params))

    def _solve(self, causes, d, starts):
        space = self._space(causes, d)
        names = space.names

        def residual(values):
            return d["w"] * (d["y"] - self._predict(causes, np.array([values[n] for n in names]), d))

        result = multistart_least_squares(residual, space, [dict(zip(names, s)) for s in starts])
        return self._model(causes, result.vector())

    def _model(self, causes, theta):
        theta = np.array(theta, float)
        return FittedModel(causes, self._unpack(causes, theta), lambda dd: self._predict(causes, theta, dd), theta)

    def _cause_starts(self, cause, nominal_theta, d):
        fn, zeta = nominal_theta[0], nominal_theta[1]
        wn = 2 * np.pi * fn
        a_min, a_max = float(d["base"].min()), float(d["base"].max())
        if cause == "friction-damping":
            return [[fn, zeta * zf, mf * a_min] for zf, mf in config.get("kind.mount.friction_starts")]
        if cause == "stiffening-spring":
            z_max = a_max / (2 * max(zeta, config.get("kind.mount.stiffening_min_zeta")) * wn**2)
            return [[fn, zeta, 2 * s * wn**2 / (_CUBIC_FUNDAMENTAL * z_max**2) / _K3_UNIT]
                    for s in config.get("kind.mount.stiffening_shifts")]
        f = d["f"]
        lo, hi = max(f.min(), config.get("kind.mount.f2_grid_low_per_fn") * fn), f.max()
        grid = np.geomspace(lo, hi, config.get("kind.mount.f2_grid_points")) if hi > lo else np.array([hi])
        return [[fn, zeta, f2, *config.get("kind.mount.second_mode_start")] for f2 in grid]

    def _off(self, cause, d):
        """The cause's parameters (in ``theta``'s order) with the cause (almost) switched off."""
        if cause == "second-mode":
            f2_factor, rho, zeta2 = config.get("kind.mount.second_mode_off")
            return [f2_factor * d["f"].max(), rho, zeta2]
        return [p.no_effect for p in _BY_ID[cause].parameters]

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        """The model with ``causes`` fitted on the rows ``part`` (all if None), from ``start`` (a ``theta``)
        if given; fits of the whole record are kept in the Context's ``memo``."""
        causes = self._canonical(causes)
        memo = data.memo if isinstance(data, Context) and part is None and start is None else None
        if memo is not None and ("fit", causes) in memo:
            return memo["fit", causes]
        d = self.subset(data, part)
        if start is not None:
            model = self._solve(causes, d, [start])
        elif not causes:
            model = self._solve((), d, peak_start(d["f"], d["y"]))
        else:
            nominal = self.fit((), data, part)
            if len(causes) == 1:
                starts = self._cause_starts(causes[0], nominal.theta, d)
                # and the nominal itself with the cause switched off, so the extension cannot lose
                starts.append(list(nominal.theta) + self._off(causes[0], d))
            else:
                starts = [self._combined_start(causes, data, part)]
            model = self._solve(causes, d, starts)
        if memo is not None:
            memo["fit", causes] = model
        return model

    def _combined_start(self, causes, data, part):
        """Start of a multi-cause fit: the best fit of one cause fewer, plus the single-cause fit of the rest."""
        best = None
        d = self.subset(data, part)
        for drop in causes:
            rest = tuple(c for c in causes if c != drop)
            sub = self.fit(rest, data, part)
            cost = float(np.sum((d["w"] * (sub.predict(d) - d["y"])) ** 2))
            if best is None or cost < best[0]:
                best = (cost, drop, sub)
        _, drop, sub = best
        single = self.fit((drop,), data, part)
        theta = list(sub.theta[:2])
        for c in causes:
            src = sub if c != drop else single
            names = self._names(src.causes)
            theta += [float(src.theta[names.index(n)]) for n in _BY_ID[c].names]
        return theta

    def effect_size(self, cause, fitted, data) -> float:
        """Largest change, in standard deviations of the error model, that ``cause`` makes to the prediction
        of ``fitted`` over the rows of ``data`` (the cause switched off, every other parameter kept)."""
        theta = np.array(fitted.theta, float)
        names = self._names(fitted.causes)
        # no friction, no cubic term, no mass on the second spring (D = 1)
        for p in _BY_ID[cause].parameters:
            if p.no_effect is not None:
                theta[names.index(p.name)] = p.no_effect
        with_cause = fitted.predict(data)
        without = self._predict(fitted.causes, theta, data)
        return float(np.max(np.abs(with_cause - without) * data["w"]))

    def no_effect(self, cause, fitted, ctx=None):
        """No row changed by ``kind.mount.min_effect_sigmas`` standard deviations: no effect at all."""
        return self.effect_size(cause, fitted, ctx) < config.get("kind.mount.min_effect_sigmas")

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        """The declared evidence, with the measured peak of each base level (:func:`measured_peaks`)."""
        fields = evidence_fields(fitted.parameters, gain.reduction, gain.p_value, before)
        fields["peaks"] = measured_peaks(ctx) if ctx is not None else []
        return _BY_ID[cause].sentence(fields)
