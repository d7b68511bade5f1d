"""Experiment kind ``isolation``: the platform's upper-base acceleration under the vibration loop.

The record holds one axis's two accelerometers at the controller's rate through their conditioning,
``base [m/s^2]`` (lower base) and ``top [m/s^2]`` (upper base, fed back: paper eq. 11-12), and names
``# axis: x|y|z`` and ``# design: paper|improved``.  Nominal model: the chapter's design model as its
digital controller runs it (:func:`rigtools.design.vibration.digital_loop`, :mod:`rigtools.physics.loop`)
from the base acceleration the axis feels (the reading with its conditioning undone); parameters
``loop_gain_ratio`` and ``top_gain``, a top offset projected out.  Causes extend that loop
(:class:`~rigtools.physics.loop.LoopCauses`): a mode under the accelerometer, extra latency, the command
clipped, an extra low-pass in the top channel, the Coulomb friction the compensation leaves (against one
of :data:`FRICTION_MODES`).  Models are fitted on the first two thirds by simulation, judged on the last
third; an unstable loop is refused.  Friction's kicks ring the loop's 33 Hz mode: such fits stay lower.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from rigtools import config
from rigtools.design.vibration import VibrationDesign, digital_loop, improved_design, paper_design
from rigtools.diagnosis.catalogue import Cause, Context, evidence_fields
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, TimeSeriesKind
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.loop import LoopCauses, base_acceleration
from rigtools.records import Record
from rigtools.rigs.platform import axis as platform_axis

__all__ = ["Isolation", "DESIGNS", "FRICTION_MODES", "design_for"]

#: The designs a record may name in its ``design`` key.
DESIGNS = {"paper": paper_design, "improved": improved_design}
#: what the controller compensates: "curve" -- a share of the friction law (Coulomb and viscous), "viscous" alone
FRICTION_MODES = ("curve", "viscous")

config.register({  # bounds, start grids ((lower factor, upper factor, count) inside the bounds), refusals, no-effect levels
    "kind.isolation.min_duration_s": 3.0, "kind.isolation.min_samples": 600, "kind.isolation.settle_s": 0.25,
    "kind.isolation.rate_Hz": (400.0, 5000.0), "kind.isolation.min_moving_share": 0.5, "kind.isolation.tiny": 1e-30,
    "kind.isolation.min_base_snr": 20.0, "kind.isolation.band_low_Hz": 0.5, "kind.isolation.welch_s": 4.0,
    "kind.isolation.floor_from": 0.25, "kind.isolation.band_quantiles": (0.02, 0.98), "kind.isolation.min_gain": 1e-9,
    "kind.isolation.min_band_ratio": 1.5, "kind.isolation.gain_bounds": (0.2, 3.0), "kind.isolation.above": 1.01,
    "kind.isolation.resonance_Hz": (5.0, 0.45), "kind.isolation.resonance_reach": 6.0, "kind.isolation.slide_bands": 4,
    "kind.isolation.filter_Hz": (2.0, 0.9, 10.0), "kind.isolation.min_band_top_Hz": 5.0, "kind.isolation.limit_reach": 1.5,
    "kind.isolation.min_limit_fraction": 0.005, "kind.isolation.unreachable": 1.05, "kind.isolation.start_margin": 1e-6,
    "kind.isolation.compensation_band_rad_per_s": 0.5, "kind.isolation.max_friction_fraction": 0.2,
    "kind.isolation.max_compensation_share": 1.5, "kind.isolation.failed_residual": 10.0,
    "kind.isolation.min_delay_samples": 0.1, "kind.isolation.min_clipped_fraction": 0.002,
    "kind.isolation.min_friction_fraction": 0.002, "kind.isolation.friction_share": 0.75,
    "kind.isolation.resonance_grid": (1.05, 0.97, 16), "kind.isolation.resonance_zetas": (0.02, 0.07),
    "kind.isolation.filter_grid": (1.5, 0.97, 12), "kind.isolation.delay_ms": (0.05, 0.15, 0.3, 0.5, 0.8, 1.2, 2.0, 3.5, 6.0, 10.0),
    "kind.isolation.limit_fractions": (0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95),
    # the friction's levels at the design's gain; its linearised start: level, share, clip (of the top), a second level
    "kind.isolation.friction_levels": (0.006, 0.015, 0.03, 0.06), "kind.isolation.friction_start": (0.1, 0.5, 0.02, 0.9, 1.5),
    # evaluations: a refit from a start, one cause, more causes, the short search of a friction mode
    "kind.isolation.nfev": (40, 25, 12, 6), "kind.isolation.lsq": {"diff_step": 1e-4, "ftol": 1e-8, "xtol": 1e-8},
})


def _c(name):
    return config.get("kind.isolation." + name)


_CUT = "cuts the held-out rms error of the top by {reduction_pct:.0f} % (p = {p_value:.1g})"

_CAUSES = (
    Cause("resonance", (Parameter("f_Hz", 5.0, 2500.0, log=True), Parameter("zeta", 0.005, 0.15, log=True)),
          "a mode between the axis and the top accelerometer (a flexible upper base or sensor mount): the "
          "accelerometer reads more than the axis moves near the mode, and the loop feeds it back",
          "the upper base reads as if the accelerometer sat on a mode at {f_Hz:.3g} Hz (damping ratio {zeta:.2g}) "
          "between it and the axis; that mode in the loop and in the reading " + _CUT),
    Cause("time-delay", (Parameter("delay_s", 0.0, 0.02, no_effect=0.0),),
          "latency in the loop beyond the design's one sample: the torque answers the reading late",
          "the loop answers the top reading {delay_ms:.2g} ms later than the design's one sample; that latency " + _CUT),
    Cause("command-saturation", (),
          "the torque command is clipped at the drive's limit, so the loop cannot push as hard as it asks at the peaks",
          "the design's torque command would peak at {peak_command_Nm:.3g} N m; clipped at +-{limit_Nm:.3g} N m "
          "({clipped_pct:.0f} % of the samples) it " + _CUT,
          nuisance=(Parameter("limit_Nm", 0.0, 100.0),), dof=0),
    Cause("sensor-filter", (Parameter("fc_Hz", 2.0, 2500.0, log=True),),
          "an extra low-pass in the top accelerometer's conditioning: the loop sees the upper base late and the "
          "record shows it filtered",
          "the top reading lags and is smoothed as through a 2nd-order low-pass at {fc_Hz:.3g} Hz in its "
          "conditioning, which the loop also sees; that filter " + _CUT),
    Cause("friction", (Parameter("Tc_Nm", 0.0, 1.0, no_effect=0.0),),
          "Coulomb friction at the screw that the compensation leaves: it flips at every reversal of the screw, "
          "before the compensation (fed a filtered, lagging speed) follows, and holds the screw where the drive "
          "cannot break it away, each time kicking the loop",
          "a Coulomb torque of {Tc_Nm:.2g} N m at the screw, holding it at its reversals and flipping as it turns, "
          "{against}, kicks the loop at every reversal; that friction " + _CUT,
          nuisance=(Parameter("compensation_share", 0.0, 1.5),), dof=1),
)
_AGAINST = ("against a compensation of {:.2g} of it (and of the viscous slope) that follows the filtered encoder "
            "speed late", "which the controller does not compensate (only the design's viscous part)")
_ORDER = ("resonance", "sensor-filter", "time-delay", "command-saturation", "friction")
_PARAMS = {c.id: c.names + tuple(p.name for p in c.nuisance) for c in _CAUSES}
#: searched in milliseconds (the search's relative steps then suit a fraction of a sample)
_MS, _TO_MS, _FROM_MS = "delay_s", 1000.0, 1e-3


def design_for(axis_name: str, design_name: str) -> VibrationDesign:
    """The controller ``design_name`` of axis ``axis_name``.

    Parameters
    ----------
    axis_name, design_name : str
        'x', 'y' or 'z'; a key of :data:`DESIGNS`.

    Returns
    -------
    VibrationDesign
    """
    if design_name not in DESIGNS:
        raise ValueError(f"unknown design {design_name!r}; known: {', '.join(DESIGNS)}")
    platform_axis(axis_name)  # ValueError naming the axes
    return DESIGNS[design_name](axis_name)


def _excited_band(b, fs):
    """(f_lo, f_hi, snr): the band of the base reading's power (Welch) and its rms over the noise floor's."""
    f, P = signal.welch(b - np.mean(b), fs, nperseg=int(min(b.size // 2, round(_c("welch_s") * fs))))
    df, use = f[1] - f[0], f >= _c("band_low_Hz")
    f, P = f[use], P[use]
    floor = float(np.median(P[f >= _c("floor_from") * fs])) if np.any(f >= _c("floor_from") * fs) else 0
    power = np.clip(P - floor, 0, None)
    if (total := float(power.sum())) <= 0:
        return 0, 0, 0
    cum = np.cumsum(power) / total
    q_lo, q_hi = _c("band_quantiles")
    f_lo, f_hi = float(f[np.searchsorted(cum, q_lo)]), float(f[min(np.searchsorted(cum, q_hi), f.size - 1)])
    return f_lo, f_hi, math.sqrt(total * df) / math.sqrt(max(floor, _c("tiny")) * df * f.size)


@dataclass
class _Model(FittedModel):
    cost: float = math.inf
    peak_command_Nm: float = 0.0
    clipped_fraction: float = 0.0
    torques: tuple | None = None      # friction: (screw, command) torques over the fitted samples


class Isolation(TimeSeriesKind):
    """The upper base's acceleration under the vibration loop (see the module docstring).

    Attributes
    ----------
    causes : dict
        The :class:`~rigtools.diagnosis.catalogue.Cause` declarations by id.
    """

    name = "isolation"
    nominal_parameters = ("loop_gain_ratio", "top_gain")
    causes = {c.id: c for c in _CAUSES}

    @staticmethod
    def _key(record: Record, key: str, choices) -> str:  # the axis or design a record names
        if key not in record.metadata:
            raise NotIdentifiable(
                f"{record.path or 'record'}: missing metadata key '{key}': an isolation record must say which axis "
                f"and which controller it was taken with, '# axis: x|y|z' and '# design: {'|'.join(DESIGNS)}'; "
                "without them the design model (and loop_gain_ratio, top_gain) cannot be set up")
        if (value := record.metadata[key].strip()) not in choices:
            raise NotIdentifiable(f"{record.path or 'record'}: metadata '{key}: {value}' is not one of {', '.join(choices)}")
        return value

    def prepare(self, record: Record):
        where = record.path or "record"
        axis_name, design_name = self._key(record, "axis", ("x", "y", "z")), self._key(record, "design", tuple(DESIGNS))
        design = design_for(axis_name, design_name)
        t, b, y = (record[k].astype(float) for k in ("time", "base", "top"))
        n, dt = y.size, float(np.median(np.diff(t)))
        fs, (lo, hi) = 1 / dt, _c("rate_Hz")
        if not lo <= fs <= hi:
            raise NotIdentifiable(f"{where}: sampled at {fs:.4g} Hz; the loop model runs the design's digital "
                                  f"controller at the record's rate, which must lie within {lo:g}..{hi:g} Hz")
        if n < _c("min_samples") or n * dt < _c("min_duration_s"):
            raise NotIdentifiable(
                f"{where}: a record of {n} samples ({n * dt:.3g} s) is too short to fit loop_gain_ratio and "
                f"top_gain on its first two thirds and judge them on the last; at least {_c('min_samples')} samples "
                f"and {_c('min_duration_s'):g} s are needed")
        if np.ptp(y) == 0:
            raise NotIdentifiable(f"{where}: the top reading is constant: the channel is dead, top_gain cannot be identified")
        f_lo, f_hi, snr = _excited_band(b, fs)
        if snr < _c("min_base_snr"):
            raise NotIdentifiable(
                f"{where}: the base reading does not excite the loop (its rms above {_c('band_low_Hz'):g} Hz is "
                f"{snr:.3g} times the noise floor, at least {_c('min_base_snr'):g} are needed): loop_gain_ratio and "
                "top_gain cannot be identified")
        settle = int(round(_c("settle_s") * fs))
        if np.std(b[settle:self.split(n)[0][-1] + 1]) < _c("min_moving_share") * np.std(b):
            raise NotIdentifiable(f"{where}: the base hardly moves during the first two thirds, where the models "
                                  "are fitted: loop_gain_ratio cannot be identified")
        loop, a = digital_loop(design, dt, _c("compensation_band_rad_per_s")), base_acceleration(b, dt, design.conditioning)
        ctx = Context({"t": t, "b": b, "a": a, "y": y, "dt": dt, "fs": fs, "design": design, "loop": loop,
                       "band": (f_lo, f_hi), "settle": settle}, record)
        ctx.memo.update(fits={}, friction_mode=None)
        if not np.all(np.isfinite(nominal := loop.simulate(a, b))):
            raise NotIdentifiable(f"{where}: the {design_name} design of axis {axis_name} is unstable at "
                                  f"{fs:g} Hz; it cannot have taken this record")
        ctx.update(nominal_command=nominal[1], peak_command_Nm=float(np.max(np.abs(nominal[1][settle:]))),
                   peak_speed_rad_per_s=float(np.max(np.abs(nominal[2][settle:]))) / design.axis.r_m_per_rad)
        return ctx

    def _bounds(self, cause, data):
        f_hi = max(data["band"][1], _c("min_band_top_Hz"))
        fs, rated = data["fs"], data["design"].axis.torque_max_Nm
        out = {p.name: (p.lower, p.upper) for p in self.causes[cause].space.parameters}
        if cause == "resonance":
            out["f_Hz"] = (_c("resonance_Hz")[0], min(_c("resonance_Hz")[1] * fs, _c("resonance_reach") * f_hi))
        if cause == "sensor-filter":
            lo, nyq, reach = _c("filter_Hz")
            out["fc_Hz"] = (lo, min(nyq * fs / 2, reach * f_hi))
        if cause in ("resonance", "sensor-filter", "time-delay"):
            return out
        if cause == "command-saturation":
            return {"limit_Nm": (_c("min_limit_fraction") * rated, _c("limit_reach") * data["peak_command_Nm"])}
        return {"Tc_Nm": (0, _c("max_friction_fraction") * rated), "compensation_share": (0, _c("max_compensation_share"))}

    def not_identifiable(self, cause, data):
        f_lo, f_hi = data["band"]
        ratio = _c("min_band_ratio")
        if cause in ("resonance", "time-delay", "sensor-filter") and f_hi < ratio * f_lo:
            return (f"the base excites only {f_lo:.3g}..{f_hi:.3g} Hz; at one frequency a {cause.replace('-', ' ')} "
                    f"cannot be told from the loop gain and the top's sensitivity (a band spanning {ratio:g} times "
                    "is needed)")
        if cause == "resonance" and (fb := self._bounds(cause, data)["f_Hz"])[1] <= 2 * (lo := fb[0]):
            return (f"the base excites {f_lo:.2g}..{f_hi:.2g} Hz; a mode is sought up to {_c('resonance_reach'):g} "
                    f"times the top of that band, which leaves no range above {lo:g} Hz: a resonance above the "
                    "band the base excites changes nothing the record holds")
        if cause == "friction" and data["peak_speed_rad_per_s"] < _c("slide_bands") * _c("compensation_band_rad_per_s"):
            return (f"the design model turns the screw at most {data['peak_speed_rad_per_s']:.2g} rad/s: it hardly "
                    "slides, and a Coulomb torque that only acts at its reversals cannot be told from the loop's "
                    "stiffness")
        rated = data["design"].axis.torque_max_Nm
        if cause == "command-saturation" and data["peak_command_Nm"] <= (
                _c("unreachable") * _c("min_limit_fraction") * rated):
            return (f"at this base level the design's command peaks at {data['peak_command_Nm']:.3g} N m, below "
                    f"{100 * _c('min_limit_fraction'):g} % of the axis's rated {rated:.3g} N m: no drive limit is "
                    "that low, the saturation is unreachable")
        return None

    def regressors(self, data):
        test = self.held_out(data)
        return {"the base reading": data["b"][test], "the design's torque command": data["nominal_command"][test]}

    @staticmethod
    def _names(causes, data):
        curve = data.memo["friction_mode"] == "curve"
        return ["loop_gain_ratio"] + [nm for c in _ORDER if c in causes for nm in _PARAMS[c]
                                      if nm != "compensation_share" or curve]

    @staticmethod
    def _causes_of(names, theta, data) -> tuple[float, LoopCauses]:
        p = dict(zip(names, theta))
        tc, share = p.get("Tc_Nm", 0), p.get("compensation_share", 0)
        curve = data.memo["friction_mode"] == "curve" and "Tc_Nm" in p
        return p["loop_gain_ratio"], LoopCauses(
            f_Hz=p.get("f_Hz"), zeta=p.get("zeta", LoopCauses.zeta), fc_Hz=p.get("fc_Hz"), delay_s=p.get("delay_s", 0),
            limit_Nm=p.get("limit_Nm"), friction_Nm=tc, compensation_Nm=share * tc if curve else 0,
            viscous_share=share if curve else 1)

    def _simulate(self, names, theta, data, m=None, torques=None):
        g, lc = self._causes_of(names, theta, data)
        sl = slice(None) if m is None else slice(0, m)
        memo = data.memo if isinstance(data, Context) else None
        return data["loop"].simulate(data["a"][sl], data["b"][sl], g, lc, torques=torques, cache=memo)

    def _evaluate(self, names, theta, data, m, torques=None):
        """Residual with top_gain and the offset projected out, those two and the simulation."""
        sim = self._simulate(names, theta, data, m, torques)
        y, yh = data["y"][data["settle"]:m], sim[0][data["settle"]:m]
        if not np.all(np.isfinite(yh)):
            return np.full(y.size, _c("failed_residual") * (np.std(y) + 1)), (0, 0), sim
        X = np.column_stack([yh, np.ones_like(yh)])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        return y - X @ coef, (float(coef[0]), float(coef[1])), sim

    def _space(self, names, causes, data) -> ParameterSpace:
        """The searched parameters with this record's bounds (log where declared; the delay in ms)."""
        params = [Parameter("loop_gain_ratio", *_c("gain_bounds"), log=True)]
        for nm in names[1:]:
            cause = next(c for c in causes if nm in _PARAMS[c])
            lo, hi = self._bounds(cause, data)[nm]
            k = _TO_MS if nm == _MS else 1
            params.append(Parameter(nm, k * lo, k * hi, log=self.causes[cause].space[nm].log))
        return ParameterSpace(tuple(params))

    def _solve(self, names, theta0, space, data, m, max_nfev):
        """The bounded search from ``theta0``: (theta, cost)."""
        scale, inv = (np.array([k if nm == _MS else 1 for nm in names]) for k in (_TO_MS, _FROM_MS))
        lo, hi = space._bounds_internal()
        margin = _c("start_margin") * (hi - lo)
        z0 = np.clip(space.to_internal(np.asarray(theta0) * scale), lo + margin, hi - margin)
        res = multistart_least_squares(
            lambda v: self._evaluate(names, np.array([v[nm] for nm in names]) * inv, data, m)[0], space,
            starts=[space.from_internal(z0)], max_nfev=max_nfev, **_c("lsq"))
        return np.array([res.values[nm] for nm in names]) * inv, 2 * res.cost

    def _grid(self, cause, data):
        """Values of a cause's parameters to try."""
        b = self._bounds(cause, data)
        if cause == "resonance":
            (lo, hi), (a, z, k) = b["f_Hz"], _c("resonance_grid")
            return [[f, zeta] for f in np.geomspace(lo * a, hi * z, k) for zeta in _c("resonance_zetas")]
        if cause == "sensor-filter":
            (lo, hi), (a, z, k) = b["fc_Hz"], _c("filter_grid")
            return [[f] for f in np.geomspace(lo * a, hi * z, k)]
        if cause == "time-delay":
            return [[x * _FROM_MS] for x in _c("delay_ms")]
        lo, peak = b["limit_Nm"][0], data["peak_command_Nm"]
        return [[max(f * peak, lo * _c("above"))] for f in _c("limit_fractions")]

    def _friction_starts(self, bp, rest, data, m):
        """Starts of the friction's parameters from its effect linearised about the sub-model (the loop's
        response to -sign(v) on the screw and to clip(w_f / band) on the command, regressed with its top
        reading), then the levels ``friction_levels`` at the design's loop gain (where the screw sticks
        for long the linearisation about a sliding screw misleads)."""
        names = self._names(rest, data)
        g, lc = self._causes_of(names, [bp[nm] for nm in names], data)
        loop, (a, b), st = data["loop"], (data["a"][:m], data["b"][:m]), data["settle"]
        s = loop.sampled(g, lc)
        hi = self._bounds("friction", data)["Tc_Nm"][1]
        first, half, low, high, more = _c("friction_start")
        tc, share = first * hi, half
        if (modes := loop.modes(s)) is not None:
            y = loop.linear(modes, (s.B0, s.B1, s.Bb), (a, np.r_[a[1:], a[-1:]], b), s.C, s.Db, b)
            R1 = loop.linear(modes, (s.Bf,), (-np.sign(y[2]),), s.C, np.zeros(4), b)[0]
            R2 = loop.linear(modes, (s.Bw,), (np.clip(y[3] / loop.band_rad_per_s, -1, 1),), s.C, np.zeros(4), b)[0]
            coef, *_ = np.linalg.lstsq(np.column_stack([y[0], R1, R2, np.ones(m)])[st:], data["y"][st:m], rcond=None)
            k = coef[0] if abs(coef[0]) > _c("min_gain") else 1
            tc = float(np.clip(coef[1] / k, low * hi, high * hi))
            share = float(np.clip(coef[2] / k / tc, 0, _c("max_compensation_share")))
        levels = [f * data["design"].axis.torque_max_Nm for f in _c("friction_levels")]
        gains = sorted({float(bp["loop_gain_ratio"]), 1})
        if data.memo["friction_mode"] == "curve":
            starts = [[tc, share], [tc, 1], [more * tc, (1 + share) / 2]]
            return [(q, gains) for q in starts] + [([x, _c("friction_share")], [1]) for x in levels]
        return [(q, gains) for q in ([tc], [2 * tc])] + [([x], [1]) for x in levels]

    def _friction_mode(self, data, part):
        """Which compensation the record's controller ran (:data:`FRICTION_MODES`): the one whose friction
        model fits the first two thirds better after a short search; its search is then carried on."""
        key, fits, best = (("friction",), int(part[-1]) + 1), data.memo["fits"], None
        for mode in FRICTION_MODES:
            data.memo["friction_mode"] = mode
            fits.pop(key, None)
            try:
                model = self.fit(("friction",), data, part, budget=_c("nfev")[3])
            except NotIdentifiable:
                continue
            best = (mode, model) if best is None or model.cost < best[1].cost else best
        fits.pop(key, None)
        if best is None:
            data.memo["friction_mode"] = None
            raise NotIdentifiable("every friction model that fits the first two thirds makes the loop unstable")
        data.memo["friction_mode"] = best[0]
        try:
            model = self.fit(("friction",), data, part, start=best[1].theta)
        except NotIdentifiable:
            model = best[1]
        fits[key] = model if model.cost <= best[1].cost else best[1]

    def fit(self, causes, data, part=None, start=None, budget=None) -> FittedModel:
        causes, n = tuple(c for c in _ORDER if c in causes), data["y"].size
        m = n if part is None else int(part[-1]) + 1
        if part is not None and not np.array_equal(part, np.arange(m)):
            raise ValueError("Isolation.fit: the part fitted must be the first samples of the record")
        key, cache = (causes, m), data.memo["fits"]
        if key in cache and start is None:
            return cache[key]
        m_fit = self.split(n)[0][-1] + 1
        if "friction" in causes and data.memo["friction_mode"] is None:
            self._friction_mode(data, np.arange(m_fit))
            return self.fit(causes, data, part, start)
        names, (refit, one, more, _) = self._names(causes, data), _c("nfev")
        space = self._space(names, causes, data)
        if start is not None:
            theta, cost = self._solve(names, start, space, data, m, refit)
        elif m != m_fit:
            # the whole record: the parameters identified on the first two thirds (searching again with the
            # held-out part would let it steer the model judged on it)
            return self.fit(causes, data, part=np.arange(m_fit))
        elif not causes:
            theta, cost = self._solve(names, [1], space, data, m, refit)
        else:
            # extend the best sub-model by the missing cause from the best points of a grid, at the sub-model's
            # loop gain and at the design's (a cause left out biases it); with friction in the sub-model a grid
            # point of a linear cause is judged with the friction's torques held as the sub-model made them
            rest = min((tuple(c for c in causes if c != drop) for drop in causes),
                       key=lambda r: self.fit(r, data, part).cost)
            new, base = next(c for c in causes if c not in rest), self.fit(rest, data, part)
            bp = dict(zip(self._names(rest, data), base.theta))
            held = base.torques if new != "command-saturation" else None
            gains = sorted({float(bp["loop_gain_ratio"]), 1})
            grid = (self._friction_starts(bp, rest, data, m) if new == "friction"
                    else [(q, gains) for q in self._grid(new, data)])
            trials = []
            for values, gains_q in grid:
                for g0 in gains_q:
                    q = dict(bp, loop_gain_ratio=g0, **dict(zip(_PARAMS[new], values)))
                    r = self._evaluate(names, theta := [q[nm] for nm in names], data, m, held)[0]
                    trials.append((float(r @ r), theta))
            trials.sort(key=lambda item: item[0])
            theta, cost = self._solve(names, trials[0][1], space, data, m, budget or (one if len(causes) == 1 else more))
        return self._finish(causes, names, theta, data, m, key, cache=start is None)

    def _finish(self, causes, names, theta, data, m, key, cache=True):
        """The fitted model of ``theta`` on the first ``m`` samples (cached under ``key``)."""
        residual, (gain, offset), sim = self._evaluate(names, theta, data, m)
        if not np.all(np.isfinite(sim[0])):
            raise NotIdentifiable(f"every {' + '.join(causes) or 'nominal'} model that fits the first two thirds "
                                  "makes the loop unstable: a stable loop's record cannot show it")
        params = dict(zip(names, map(float, theta)), top_gain=gain, top_offset_m_per_s2=offset)
        th, torques = np.array(theta, dtype=float), None
        if "friction" in causes:
            g_, lc = self._causes_of(names, th, data)
            _, *torques = data["loop"].simulate(data["a"][:m], data["b"][:m], g_, lc, with_torques=True, cache=data.memo)
            params.update(compensation_Nm=float(lc.compensation_Nm), viscous_compensation_share=float(lc.viscous_share))

        def predict(dd, th=th, nm=tuple(names), k=gain, c0=offset):
            top = self._simulate(list(nm), th, dd)[0]
            return k * top + c0 if np.all(np.isfinite(top)) else top

        u = sim[1][data["settle"]:m]
        model = _Model(causes, params, predict, th, cost=float(residual @ residual),
                       torques=tuple(torques) if torques else None,
                       peak_command_Nm=float(np.max(np.abs(u))) if np.all(np.isfinite(sim[1])) else math.inf)
        if "command-saturation" in causes:
            model.clipped_fraction = float(np.mean(np.abs(u) > params["limit_Nm"]))
        if cache:
            data.memo["fits"][key] = model
        return model

    def no_effect(self, cause, fitted, ctx=None):
        # a tenth of a sample trades against the loop gain and the timing of friction's kicks
        p = fitted.parameters
        return {"time-delay": lambda: p["delay_s"] < _c("min_delay_samples") * ctx["dt"],
                "command-saturation": lambda: fitted.clipped_fraction < _c("min_clipped_fraction"),
                "friction": lambda: p["Tc_Nm"] < _c("min_friction_fraction") * ctx["design"].axis.torque_max_Nm,
                }.get(cause, lambda: False)()

    def evidence(self, cause, fitted, before, gain, ctx=None):
        fields = evidence_fields(fitted.parameters, gain.reduction, gain.p_value, before)
        share = fields.get("compensation_share")
        fields.update(peak_command_Nm=fitted.peak_command_Nm, clipped_pct=100 * fitted.clipped_fraction,
                      delay_ms=1000 * fields.get("delay_s", 0), against=_AGAINST[share is None].format(share))
        return self.causes[cause].sentence(fields)
