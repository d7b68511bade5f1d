"""Experiment kind ``servo``: the carriage position x [mm] driven by the servo command u [V].

Nominal model: the chapter's (5.37), G(s) = k / (s (tau s + 1)), parameters
``k_mm_per_Vs`` and ``tau_s``, with the initial position and velocity as nuisance
parameters (x(0) is theta3 of the thesis's Example 4.1), simulated by
:func:`rigtools.physics.servo.simulate_servo` (the zero-order hold of the
command).  Each cause switches on one of that function's non-ideal blocks:

* ``dead-zone`` (``u0_V``): Coulomb friction in the actuator, worth k u0 of speed
  against the motion (the carriage sticks while the drive cannot overcome it); in
  steady motion the static dead zone of thesis 6.5.1, v = k (u - sign(u) u0).
* ``velocity-saturation`` (``vmax_mm_per_s``): the speed the drive can command is
  limited to +-vmax (the servo's supply); the lag then approaches it.
* ``backlash`` (``width_mm``): play of that width between the screw and the
  carriage (a play operator); where the carriage starts in the gap is a nuisance.
* ``time-delay`` (``delay_s``): a transport delay of the command, fractions of a
  sample included.
* ``asymmetric-gain`` (``k_neg_ratio``): the gain for negative commands is
  k_neg_ratio times that for positive ones.

Judgement: each model is fitted on the first two thirds of the record by its
simulation from the start (output error, thesis 4.3.2), and judged by simulation
from the input on the last third, started from the measured position at the split
(the output integrates: an error of speed accumulates).  A closed-loop record is
simulated from its recorded command, which is what the servo received.  The fit
(:class:`rigtools.identification.servo.ServoProjection`) projects out what enters
linearly; a cause extends the best sub-model already fitted from the best points of
a grid over tau and the cause's declared starts.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

from rigtools import config
from rigtools.diagnosis.catalogue import Cause, Context, evidence_fields
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, Structure, TimeSeriesKind, Validated
from rigtools.identification.search import Parameter, ParameterSpace
from rigtools.identification.servo import ServoProjection, measurement_noise_variance, projected_parameters
from rigtools.physics.servo import simulate_servo
from rigtools.records import Record
from rigtools.rigs.servo import U_MAX_V

__all__ = ["Servo"]

config.register({
    "kind.servo.min_samples": 150, "kind.servo.min_duration_s": 1.5, "kind.servo.min_span_mm": 0.2,
    "kind.servo.min_span_per_noise": 20.0, "kind.servo.velocity_window": 11,
    "kind.servo.reversal_speed_mm_per_s": 0.5, "kind.servo.anchor_samples": 5,
    # identifiability
    "kind.servo.zero_command_V": 1e-6, "kind.servo.both_directions_fraction": 0.02,
    "kind.servo.top_speed_quantile": 0.995, "kind.servo.near_top_speed": 0.9, "kind.servo.min_dwell_s": 0.3,
    "kind.servo.min_reversals": 3, "kind.servo.min_command_changes": 3, "kind.servo.min_direction_fraction": 0.1,
    # search boxes that depend on the record
    "kind.servo.tau_min_per_dt": 0.2, "kind.servo.v0_per_k_bound_V": 20.0,
    "kind.servo.u0_max_per_umax": 0.95, "kind.servo.u0_start_max_per_umax": 0.9,
    "kind.servo.vmax_per_k_bounds_per_umax": (0.01, 3.0),
    "kind.servo.vmax_starts_per_umax": (0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95),
    "kind.servo.vmax_neutral_per_umax": 1.05, "kind.servo.delay_max_per_duration": 0.1,
    # the search
    "kind.servo.start_margin": 1e-6, "kind.servo.tolerance": 1e-7, "kind.servo.max_nfev": 30,
    "kind.servo.neutral_max_nfev": 8, "kind.servo.polish_starts": 2, "kind.servo.wrong_sign_penalty": 10.0,
    "kind.servo.profile_tau_min_per_dt": 0.3, "kind.servo.profile_tau_s": (0.003, 3.0, 24),
    "kind.servo.tau_factors": (0.7, 0.85, 1.0, 1.2), "kind.servo.first_cause_tau_s": (0.015, 0.4, 8),
    # evidence and "no effect"
    "kind.servo.dead_zone_inside_fraction": 0.02, "kind.servo.rest_speed_mm_per_s": 0.3,
    "kind.servo.rest_speed_per_friction": 0.1, "kind.servo.saturation_no_effect": 0.98,
})


def _get(name: str):
    return config.get("kind.servo." + name)


_NOMINAL = (Parameter("k_mm_per_Vs", 1e-3, 1e3, summary="gain k of (5.37)"),
            Parameter("tau_s", 1e-4, 5.0, summary="time constant tau of (5.37)"),
            Parameter("x0_mm", -math.inf, math.inf, summary="position at the first sample"),
            Parameter("v0_mm_per_s", -500.0, 500.0, no_effect=0.0, summary="velocity at the first sample"))
_CUT = "cuts the held-out rms error by {reduction_pct:.0f} % (p = {p_value:.1g})"


def _dead_zone_evidence(f) -> str:
    if f["inside_fraction"] >= _get("dead_zone_inside_fraction"):
        return ("where the command lies within +-{u0_V:.3g} V ({inside_pct:.0f} % of the samples) the carriage is "
                "at rest {rest_pct:.0f} % of the time, while the model without friction moves it at "
                "{inside_linear_speed:.2g} mm/s rms; Coulomb friction worth that dead zone " + _CUT).format_map(f)
    return ("the carriage runs {friction_mm_per_s:.2g} mm/s slower than the linear model wherever it moves, as if "
            "the command were {u0_V:.3g} V smaller; Coulomb friction worth a dead zone of +-{u0_V:.3g} V "
            + _CUT).format_map(f)


CAUSES = {c.id: c for c in (
    Cause("dead-zone", (Parameter("u0_V", 0.0, U_MAX_V, starts=(0.05, 0.15, 0.3, 0.5, 0.8, 1.3, 2.0),
                                  no_effect=0.0, negligible=(-math.inf, 0.005), summary="dead zone"),),
          "Coulomb friction in the actuator gives the servo a dead zone: the carriage sticks "
          "while |u| <= u0 and moves at k (u - sign(u) u0) beyond (thesis 6.5.1)", _dead_zone_evidence),
    Cause("velocity-saturation", (Parameter("vmax_mm_per_s", 0.1, 1e3, no_effect=math.inf,
                                            summary="speed limit"),),
          "the actuator cannot go faster than vmax, however large the command",
          "the carriage never goes faster than about {record_top_speed_mm_per_s:.3g} mm/s while the linear model "
          "commands up to {top_speed_mm_per_s:.3g} mm/s; a speed limit of {vmax_mm_per_s:.3g} mm/s " + _CUT),
    Cause("backlash", (Parameter("width_mm", 0.0, 30.0, starts=(0.15, 0.4, 0.8, 1.4, 2.4, 4.0, 6.5), no_effect=0.0,
                                 negligible=(-math.inf, 0.01), summary="width of the play"),),
          "play between the screw and the carriage: after a reversal the screw turns "
          "through the gap before the carriage moves",
          "the held-out error steps with the direction of motion (which explains {r2[the direction of motion]:.0f} % "
          "of it); play of {width_mm:.3g} mm between screw and carriage " + _CUT,
          nuisance=(Parameter("play_position", -1.0, 1.0, starts=(0.0,), no_effect=0.0,
                              summary="where the carriage starts in the gap, -1..1"),), dof=1),
    Cause("time-delay", (Parameter("delay_s", 0.0, 0.5, starts=(0.01, 0.025, 0.045, 0.07, 0.1, 0.14, 0.19, 0.25, 0.33),
                                   no_effect=0.0, negligible=(-math.inf, 1e-3), summary="transport delay"),),
          "a transport delay between the command and the servo",
          "the simulation moves before the carriage does: its held-out error follows the velocity "
          "({r2[the measured velocity]:.0f} % explained); a delay of {delay_ms:.0f} ms " + _CUT),
    Cause("asymmetric-gain", (Parameter("k_neg_ratio", 0.1, 10.0, starts=(0.5, 0.6, 0.7, 0.8, 0.9, 1.12, 1.27, 1.45,
                                                                           1.7, 2.0),
                                        no_effect=1.0, negligible=(0.995, 1.005), summary="gain ratio, - over +"),),
          "the servo's gain differs between the two directions",
          "the carriage moves {k_neg_ratio:.3g} times as fast for a negative command as for a positive one; "
          "a gain per direction " + _CUT),
)}
_ORDER = tuple(CAUSES)


def _declared(causes) -> tuple[Parameter, ...]:
    return _NOMINAL + tuple(p for c in causes for p in CAUSES[c].parameters + CAUSES[c].nuisance)


def _reversals(ctx):
    th = max(_get("reversal_speed_mm_per_s"), ctx["noise_mm"] / ctx["dt"])
    state, count = 0, 0
    for value in ctx["v"]:
        if value > th:
            count += state == -1
            state = 1
        elif value < -th:
            count += state == 1
            state = -1
    return count, th


def _problem(causes, ctx, m) -> ServoProjection:
    """The fit of one model on the first ``m`` samples, its search box fitted to the record."""
    declared = _declared(causes)
    lin = projected_parameters(p.name for p in declared)
    umax = float(np.max(np.abs(ctx["u"])))
    box = {"tau_s": (_get("tau_min_per_dt") * ctx["dt"], None), "u0_V": (None, _get("u0_max_per_umax") * umax),
           "delay_s": (None, min(CAUSES["time-delay"].parameters[0].upper,
                                 _get("delay_max_per_duration") * ctx["u"].size * ctx["dt"]))}
    if "k_mm_per_Vs" in lin:  # v0 and vmax per unit gain
        vlo, vhi = _get("vmax_per_k_bounds_per_umax")
        box.update({"v0_mm_per_s": (-_get("v0_per_k_bound_V"), _get("v0_per_k_bound_V")),
                    "vmax_mm_per_s": (vlo * umax, vhi * umax)})
    searched = []
    for p in declared:
        if p.name not in lin:
            lo, hi = box.get(p.name, (None, None))
            searched.append(p.with_(lower=p.lower if lo is None else lo, upper=p.upper if hi is None else hi,
                                    starts=()))
    return ServoProjection(ctx["u"][:m], ctx["y"][:m], ctx["dt"], ParameterSpace(tuple(searched)),
                           _get("wrong_sign_penalty"), _get("start_margin"))


def _solve(problem, starts, max_nfev=None):
    return problem.solve(starts, _get("max_nfev") if max_nfev is None else max_nfev, _get("tolerance"))


def _dead_zone_refusal(ctx):
    u = ctx["u"]
    mags = np.unique(np.round(np.abs(u[np.abs(u) > _get("zero_command_V")]), 2))
    if min(np.mean(u > 0), np.mean(u < 0)) < _get("both_directions_fraction") and mags.size < 2:
        return "the command takes one magnitude in one direction only: a dead zone cannot be told from the gain"
    return None


def _saturation_refusal(ctx):
    speed = np.abs(ctx["v"])
    peak = float(np.quantile(speed, _get("top_speed_quantile")))
    near, need = _get("near_top_speed"), _get("min_dwell_s")
    dwell = float(np.sum(speed >= near * peak)) * ctx["dt"]
    if peak <= 0 or dwell < need:
        return (f"the speed never dwells near its peak ({dwell:.2g} s within {100 * (1 - near):.0f} % of {peak:.3g} "
                f"mm/s; {need:g} s are needed), so a speed limit cannot be told from the lag")
    return None


def _backlash_refusal(ctx):
    count, th = _reversals(ctx)
    if count < _get("min_reversals"):
        return (f"the carriage reverses {count} time(s) (at more than {th:.2g} mm/s); play in the screw "
                f"shows only at reversals and needs at least {_get('min_reversals')}")
    return None


def _delay_refusal(ctx):
    changes = int(np.sum(np.diff(ctx["u"]) != 0))
    if changes < _get("min_command_changes"):
        return (f"the command changes {changes} time(s); a delay needs at least {_get('min_command_changes')} "
                "changes to be timed")
    return None


def _asymmetry_refusal(ctx):
    pos, neg, need = np.mean(ctx["u"] > 0), np.mean(ctx["u"] < 0), _get("min_direction_fraction")
    if min(pos, neg) < need:
        return (f"the command is positive in {100 * pos:.0f} % and negative in {100 * neg:.0f} % of the "
                f"samples; comparing the directions needs at least {100 * need:.0f} % each")
    return None


_REFUSALS = {"dead-zone": _dead_zone_refusal, "velocity-saturation": _saturation_refusal,
             "backlash": _backlash_refusal, "time-delay": _delay_refusal, "asymmetric-gain": _asymmetry_refusal}


class Servo(TimeSeriesKind):
    """The ``servo`` kind: the chapter's servo (5.37) and the causes of :data:`CAUSES`.

    Attributes
    ----------
    causes : dict
        The catalogue's causes by id (:class:`~rigtools.diagnosis.catalogue.Cause`).
    """

    name = "servo"
    nominal_parameters = ("k_mm_per_Vs", "tau_s")
    causes = CAUSES
    output = "x [mm]"
    abscissa = "time [s]"

    # -- data -------------------------------------------------------------------------

    def prepare(self, record: Record) -> Context:
        where = record.path or "record"
        t = record["time"].astype(float)
        u = record["u"].astype(float)
        x = record["x"].astype(float)
        dt = float(np.median(np.diff(t)))
        n = x.size
        if n < _get("min_samples") or n * dt < _get("min_duration_s"):
            raise NotIdentifiable(f"{where}: a servo record of {n} samples ({n * dt:.3g} s) is too short to "
                                  "identify k_mm_per_Vs and tau_s on two thirds of it and judge them on the last "
                                  f"third; at least {_get('min_samples')} samples and {_get('min_duration_s'):g} s "
                                  "are needed")
        if np.ptp(u) == 0:
            raise NotIdentifiable(f"{where}: the command u is constant ({u[0]:g} V) throughout: without a change "
                                  "of command the record cannot identify tau_s, nor k_mm_per_Vs apart from the "
                                  "initial velocity")
        noise = math.sqrt(measurement_noise_variance(x))
        if np.ptp(x) < max(_get("min_span_mm"), _get("min_span_per_noise") * noise):
            raise NotIdentifiable(f"{where}: the carriage does not move (x spans {np.ptp(x):.3g} mm against a "
                                  f"reading noise of {noise:.2g} mm): k_mm_per_Vs and tau_s cannot be identified "
                                  "(is the command inside the servo's dead zone?)")
        if np.ptp(u[self.split(n)[0]]) == 0:
            raise NotIdentifiable(f"{where}: the command is constant over the first two thirds of the record, "
                                  "where the models are fitted: tau_s cannot be identified")
        v = signal.savgol_filter(x, _get("velocity_window"), 2, deriv=1, delta=dt)
        return Context({"t": t, "u": u, "y": x, "dt": dt, "noise_mm": noise, "v": v}, record)

    def not_identifiable(self, cause, ctx):
        return _REFUSALS[cause](ctx)

    def regressors(self, ctx):
        test = self.held_out(ctx)
        u, v = ctx["u"][test], ctx["v"][test]
        th = _reversals(ctx)[1]
        direction = np.where(v > th, 1, np.where(v < -th, -1, 0)).astype(float)
        return {"the command u": u, "the measured velocity": v, "the direction of motion": direction}

    # -- models -----------------------------------------------------------------------

    @staticmethod
    def _simulate(causes, theta, ctx):
        p = dict(zip((q.name for q in _declared(causes)), theta))
        return simulate_servo(ctx["u"], ctx["dt"], p.pop("k_mm_per_Vs"), p.pop("tau_s"), p.pop("x0_mm"),
                              p.pop("v0_mm_per_s"), **p)

    def _starts(self, cause, ctx, base):
        """Full parameter sets to try for a new cause, the neutral one (no effect) first."""
        umax = float(np.max(np.abs(ctx["u"])))
        info = CAUSES[cause]
        if cause == "velocity-saturation":  # the starts as commands, vmax / k, relative to the largest
            grid = (_get("vmax_neutral_per_umax"),) + tuple(_get("vmax_starts_per_umax"))
            return [{**base, "vmax_mm_per_s": g * umax * base["k_mm_per_Vs"]} for g in grid]
        first = info.parameters[0]
        values = [g for g in first.starts
                  if cause != "dead-zone" or g < _get("u0_start_max_per_umax") * umax]
        rest = {p.name: (p.starts or (p.no_effect,))[0] for p in info.nuisance}
        return [{**base, **rest, first.name: g} for g in [first.no_effect] + values]

    def fit(self, causes, ctx, part=None, start=None) -> FittedModel:
        causes = tuple(c for c in _ORDER if c in causes)
        m = ctx["y"].size if part is None else int(part[-1]) + 1
        if part is not None and not np.array_equal(part, np.arange(m)):
            raise ValueError("Servo.fit: the part fitted must be the first samples of the record")
        cache = ctx.memo.setdefault("servo.fits", {})
        if (causes, m) in cache:
            return cache[(causes, m)]
        problem = _problem(causes, ctx, m)
        names = [p.name for p in _declared(causes)]
        if start is not None:
            # a start from a fitted model's theta (the kind's parameter layout)
            z = _solve(problem, [problem.start(dict(zip(names, np.asarray(start, float))))])
        elif not causes:
            # a profile over tau, then a polish (tau is the only parameter left)
            lo, hi, count = _get("profile_tau_s")
            taus = np.geomspace(max(_get("profile_tau_min_per_dt") * ctx["dt"], lo), hi, count)
            z = _solve(problem, [min((problem.start({"tau_s": tau}) for tau in taus), key=problem.cost)])
            if problem.evaluate(z)[1]["k_mm_per_Vs"] <= 0:
                raise NotIdentifiable("the carriage does not follow the command (no positive gain fits): "
                                      "k_mm_per_Vs cannot be identified")
        else:
            # extend the best sub-model already fitted (else the one without the last cause) by the
            # missing cause, from the best points of a grid over tau and the cause's starts
            subsets = [tuple(c for c in causes if c != drop) for drop in causes]
            fitted = [(cache[(r, m)].cost, r) for r in subsets if (r, m) in cache]
            rest = min(fitted)[1] if fitted else subsets[-1]
            new = next(c for c in causes if c not in rest)
            base = dict(self.fit(rest, ctx, part).all_parameters)
            tau0 = base["tau_s"]
            if rest:
                taus = tau0 * np.array(_get("tau_factors"))
            else:
                lo, hi, count = _get("first_cause_tau_s")
                taus = tau0 * np.r_[np.geomspace(lo, hi, count) / tau0, 1]
            trials = sorted(((problem.cost(z), i, z) for i, q in enumerate(self._starts(new, ctx, base))
                             for z in (problem.start({**q, "tau_s": float(tau)}) for tau in taus)),
                            key=lambda item: item[0])
            if trials[0][1] == 0:
                # "no effect" is best on the grid: a short search from there lets the other
                # parameters trade (a delay against tau, say)
                z = _solve(problem, [trials[0][2]], _get("neutral_max_nfev"))
            else:
                z = _solve(problem, [t[2] for t in trials[:_get("polish_starts")]])
        residual, params = problem.evaluate(z)
        theta = np.array([params[n] for n in names])
        nuisance = {p.name for c in causes for p in CAUSES[c].nuisance}
        shown = {n: float(params[n]) for n in names if n not in nuisance}
        model = FittedModel(causes, shown, lambda c, th=theta, cs=causes: self._simulate(cs, th, c), theta)
        model.all_parameters = params
        model.cost = float(residual @ residual)
        model.numbers = self._numbers(params, ctx)
        if start is None:
            cache[(causes, m)] = model
        return model

    @staticmethod
    def _numbers(params, ctx) -> dict:
        """What the evidence and the "no effect" rule need besides the parameters."""
        u, v = ctx["u"], ctx["v"]
        k = params["k_mm_per_Vs"]
        # the fastest speed the model commands; a limit above it does nothing
        out = {"top_speed_mm_per_s": float(k * max(params.get("k_neg_ratio", 1), 1) * np.max(np.abs(u))),
               "record_top_speed_mm_per_s": float(np.quantile(np.abs(v), _get("top_speed_quantile"))),
               "delay_ms": 1000 * params.get("delay_s", 0)}
        if "u0_V" in params:
            inside = np.abs(u) <= params["u0_V"]
            rest = np.abs(v) < max(_get("rest_speed_mm_per_s"), _get("rest_speed_per_friction") * k * params["u0_V"])
            out.update(inside_fraction=float(np.mean(inside)), inside_pct=100 * float(np.mean(inside)),
                       rest_pct=100 * (float(np.mean(rest[inside])) if inside.any() else 0),
                       inside_linear_speed=float(k * np.sqrt(np.mean(u[inside] ** 2))) if inside.any() else 0,
                       friction_mm_per_s=k * params["u0_V"])
        return out

    def held_out_prediction(self, model: FittedModel, ctx) -> np.ndarray:
        """The model's simulation over the held-out part, started from the measured position at the split.

        Parameters
        ----------
        model : FittedModel
            A model fitted on the first part.
        ctx : Context
            The prepared record.

        Returns
        -------
        ndarray
            x over the held-out part [mm].
        """
        train, test = self.split(ctx["y"].size)
        sim = np.asarray(model.predict(ctx), dtype=float)
        last = train[-_get("anchor_samples"):]
        return sim[test] + float(np.mean(ctx["y"][last] - sim[last]))

    def validate(self, causes, ctx) -> Validated:
        train, test = self.split(ctx["y"].size)
        model = self.fit(causes, ctx, part=train)
        return Validated(ctx["y"][test], self.held_out_prediction(model, ctx))

    def no_effect(self, cause, fitted, ctx=None):
        if cause == "velocity-saturation":
            return fitted.parameters["vmax_mm_per_s"] >= _get("saturation_no_effect") * fitted.numbers[
                "top_speed_mm_per_s"]
        return super().no_effect(cause, fitted, ctx)

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        fields = evidence_fields(fitted.parameters, gain.reduction, gain.p_value, before)
        fields.update(fitted.numbers)
        return self.causes[cause].sentence(fields)
