"""Experiment kind ``axis-friction``: steady motor torque against constant screw speed.

Each row is one constant-velocity run of a platform axis (paper Figs. 5-6): the screw speed
``v`` [rad/s] and the mean motor torque ``T`` [N m] that held it.  The rows are independent set
points, judged by five-fold cross-validation.  The nominal model is symmetric Coulomb +
viscous friction, ``T = Tc sign(v) + c v`` (``Tc_Nm``, ``c_Nms``), the model behind the viscous
coefficient of eq. (5); the causes (:data:`CAUSES`) extend it, with the law of
:mod:`rigtools.physics.friction`:

* ``stribeck`` (``Ts_Nm``, ``vs_rad_per_s``): the friction rises towards the static level Ts at
  low speed, ``+ sign(v) (Ts - Tc) exp(-(|v|/vs)^delta)``, Ts >= Tc; the exponent is a shape
  parameter in [1, 3] (the book's law fixes it at 2; measured curves fall off faster or more
  slowly, and a fixed shape would leave their tails as structure), reported as ``delta``;
* ``asymmetric-friction`` (``Tc_neg_Nm``, ``c_neg_Nms``, ``Ts_neg_Nm``): the negative direction has
  its own level, slope and (with ``stribeck``) hump; with it the nominal parameters and
  ``Ts_Nm`` are those of the positive direction;
* ``torque-offset`` (``T0_Nm``): a constant in every reading (a current-sensor offset, a load).

Offset or asymmetry.  A difference of the Coulomb levels alone is exactly an offset, reported
as the simpler ``torque-offset``; ``asymmetric-friction`` counts as no effect unless its slopes
(or humps) differ by ``min_asymmetry_sigmas`` standard errors or it predicts the held-out rows
significantly better than an offset in its place (both with a hump where the record shows one);
conversely an offset counts as no effect where the directions so differ significantly.

The hump's shape (vs, delta) is searched by
:func:`~rigtools.identification.search.multistart_least_squares` over the declared parameters
(vs bounded by the record's speeds) from the best point of a grid, the linear parameters solved
inside; humps are bounded, ``0 <= Ts - Tc <= 2 max|T|``, a hump a direction's rows hardly see is
the other's, and a fold keeps the shape of the fit to the whole record.  A row's error is
``sqrt(noise^2 + (relative T)^2)`` (metadata ``torque_noise_Nm``, ``relative_error``): weighted
least squares, and held-out errors standardised alike (``fit_percent`` stays in N m).

Refusals: rows at zero speed (at rest the friction is any torque up to the static level), too
few rows or speeds, torque that opposes the speed; ``torque-offset`` and ``asymmetric-friction``
are not tested with speeds of one sign, ``stribeck`` not on speeds spanning less than a decade.
"""
from __future__ import annotations

import math

import numpy as np

from rigtools import config
from rigtools.diagnosis.catalogue import Cause, evidence_fields
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, Structure, TableKind, metadata_number
from rigtools.diagnosis.kinds.mount import WeightedValidated
from rigtools.diagnosis.statistics import Improvement, improvement_test
from rigtools.identification.friction import direction_difference, low_speed_excess
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.friction import DELTA, stribeck_level
from rigtools.records import Record

__all__ = ["AxisFriction", "CAUSES"]

_K = "kind.axis-friction."
config.register({
    _K + "relative_error": 0.01,        # the friction's own relative scatter from run to run
    _K + "torque_noise_Nm": 5e-4,       # the noise of a torque reading averaged over a run
    _K + "hump_support": 0.1,           # least share of its hump the slowest row of a direction must see
    _K + "hump_max_share": 2.0,         # a hump is bounded by this multiple of the largest |T|
    _K + "min_asymmetry_sigmas": 4.0,   # slopes (humps) this many standard errors apart: an asymmetry
    _K + "min_stribeck_decades": 1.0,   # least spread of |v| (decades) to test a hump ...
    _K + "min_stribeck_speeds": 6,      # ... and least number of distinct speeds
    _K + "min_speed_ratio": 2.0,        # least fastest / slowest speed to tell Tc from c
    _K + "vs_upper_share": 0.3,         # vs is searched up to this share of the fastest speed
    _K + "vs_grid_points": 14,          # the grid of vs the shape search starts from
    _K + "same_speed_rtol": 0.03,       # rows whose |v| agree within this are one speed
    _K + "slowest_rtol": 1e-3,          # rows this close to the slowest speed are at it
})

def _offset_sentence(f) -> str:
    d = f["difference"]
    seen = (f"T(+v) - |T(-v)| stays at {np.median(d[:, 1]):.3g} N m (between {d[:, 1].min():.3g} and "
            f"{d[:, 1].max():.3g}) from {d[0, 0]:.3g} to {d[-1, 0]:.3g} rad/s: " if d.shape[0] >= 2 else "")
    return (f"{seen}both directions are shifted alike, and an offset cuts the held-out rms error by "
            f"{f['reduction_pct']:.0f} % (p = {f['p_value']:.1g})")


def _asymmetry_sentence(f) -> str:
    d, judged = f["difference"], f["beyond_offset"]
    than = (f"the slopes or humps of the directions differ by {judged[0]:.0f} standard errors; "
            if judged is not None else "")
    seen = (f"T(+v) - |T(-v)| is {d[0, 1]:.3g} N m at {d[0, 0]:.3g} rad/s and {d[-1, 1]:.3g} N m at "
            f"{d[-1, 0]:.3g} rad/s, " if d.shape[0] >= 2 else "")
    return (f"{seen}a difference between the directions that changes with speed, which no offset makes; "
            f"{than}direction-dependent friction cuts the held-out rms error by {f['reduction_pct']:.0f} % "
            f"(p = {f['p_value']:.1g})")


#: The cause table (DESIGN section 5).  The hump's speed is searched (log) between the record's
#: slowest speed and a share of its fastest (:meth:`AxisFriction.shape_space`); its exponent is a
#: nuisance of the hump's shape, searched on its start grid and reported in the extended model.
CAUSES = {
    "stribeck": Cause(
        "stribeck", (Parameter("Ts_Nm", 0.0, math.inf, summary="the static level at rest"),
                     Parameter("vs_rad_per_s", 1e-3, 1e4, log=True, no_effect=math.inf,
                               summary="the Stribeck speed, where the hump has fallen to 1/e")),
        "the friction rises towards a static level at low speed (the Stribeck effect)",
        evidence="at the slowest speed, {v_low:.3g} rad/s, the torque lies {excess:.3g} N m above the "
                 "Coulomb + viscous line through the faster half of the tests; a Stribeck hump cuts the "
                 "held-out rms error by {reduction_pct:.0f} % (p = {p_value:.1g})",
        nuisance=(Parameter("delta", 1.0, 3.0, starts=(1.0, 1.4, 2.0, 2.8), no_effect=DELTA,
                            summary="the Stribeck exponent (2: Gaussian, the book's law)"),), dof=2),
    "asymmetric-friction": Cause(
        "asymmetric-friction", (Parameter("Tc_neg_Nm", 0.0, math.inf, summary="the negative Coulomb level"),
                                Parameter("c_neg_Nms", 0.0, math.inf, summary="the negative viscous slope"),
                                Parameter("Ts_neg_Nm", 0.0, math.inf, summary="the negative static level")),
        "the friction differs between the directions of motion, by more than an offset "
        "(misaligned guides and screw, paper Fig. 6)", evidence=_asymmetry_sentence),
    "torque-offset": Cause(
        "torque-offset", (Parameter("T0_Nm", -math.inf, math.inf, no_effect=0.0, summary="the offset"),),
        "a constant torque adds to every reading (a current-sensor offset or an unbalanced load)",
        evidence=_offset_sentence),
}


def _columns(causes, v, vs, delta=DELTA):
    """Regressor columns of the model (linear given vs and delta) and their names."""
    pos = v > 0
    up, down = pos.astype(float), (~pos).astype(float)
    s = np.sign(v)
    e = stribeck_level(v, 0, 1, vs, delta)          # the hump of unit height
    asym, offset, hump = ("asymmetric-friction" in causes), ("torque-offset" in causes), ("stribeck" in causes)
    if asym and offset:
        # a level difference and an offset are one and the same: the offset carries it
        cols, names = [s, up * v, down * v], ["Tc", "c", "c_neg"]
    elif asym:
        cols, names = [up, up * v, -down, down * v], ["Tc", "c", "Tc_neg", "c_neg"]
    else:
        cols, names = [s, v] + ([s * e] if hump else []), ["Tc", "c"] + (["h"] if hump else [])
    if asym and hump:
        cols, names = cols + [up * e, -down * e], names + ["h", "h_neg"]
    if offset:
        cols, names = cols + [np.ones_like(v)], names + ["T0"]
    return np.column_stack(cols), names


def _solve_linear(causes, v, y, w, vs, delta):
    """Weighted least squares of the linear parameters given vs and delta: coefficients, names,
    weighted residual and design.  Humps outside ``0 <= h <= top`` are fixed at the bound (an active
    set); a hump the rows hardly reach takes the other direction's, or is zero."""
    phi, names = _columns(causes, v, vs, delta)
    support = np.max(np.abs(phi), axis=0)
    top = config.get(_K + "hump_max_share") * float(np.max(np.abs(y)))
    weak_below = config.get(_K + "hump_support")
    phi, y = phi * w[:, None], y * w
    idx = {n: i for i, n in enumerate(names)}
    tie = None
    fixed: dict[int, float] = {}
    if "h_neg" in idx:
        weak = [n for n in ("h", "h_neg") if support[idx[n]] < weak_below]
        if len(weak) == 2:
            fixed.update({idx["h"]: 0, idx["h_neg"]: 0})
        elif weak:
            tie = (idx["h"], idx["h_neg"])
    elif "h" in idx and support[idx["h"]] < weak_below:
        fixed[idx["h"]] = 0
    design = phi
    if tie is not None:
        # one shared hump: the column of h carries both, h_neg follows it
        design = phi.copy()
        design[:, tie[0]] += design[:, tie[1]]
        fixed[tie[1]] = 0
    humps = [idx[n] for n in ("h", "h_neg") if n in idx]
    for _ in range(len(humps) + 1):
        free = [i for i in range(len(names)) if i not in fixed]
        rhs = y - sum((design[:, i] * b for i, b in fixed.items()), np.zeros_like(y))
        sol, *_ = np.linalg.lstsq(design[:, free], rhs, rcond=None)
        beta = np.zeros(len(names))
        beta[free] = sol
        for i, b in fixed.items():
            beta[i] = b
        out = {i: (0 if beta[i] < 0 else top) for i in humps if i not in fixed and not 0 <= beta[i] <= top}
        if not out:
            break
        fixed.update(out)
    if tie is not None:
        beta[tie[1]] = beta[tie[0]]
    return beta, names, y - phi @ beta, phi


def _distinct(a) -> int:
    return int(np.unique(np.round(a, 6)).size)


class AxisFriction(TableKind):
    """The ``axis-friction`` kind: steady torque against constant speed (see the module docstring).

    Attributes
    ----------
    causes : dict
        :data:`CAUSES`, on the nominal parameters ``("Tc_Nm", "c_Nms")``.
    """

    name = "axis-friction"
    nominal_parameters = ("Tc_Nm", "c_Nms")
    causes = CAUSES
    output = "steady torque T [N m]"
    abscissa = "screw speed v [rad/s]"

    # -- data -------------------------------------------------------------------------
    def prepare(self, record: Record):
        where = record.path or "record"
        v = np.asarray(record["v"], dtype=float)
        T = np.asarray(record["T"], dtype=float)
        zero = np.flatnonzero(v == 0)
        if zero.size:
            raise NotIdentifiable(
                f"{where}: row {zero[0] + 1} is at zero speed; at rest the friction is any torque up to the "
                "static level that keeps the axis still, so the model has no value there (the static friction "
                "is measured by breakaway tests); leave zero-speed rows out")
        speeds = np.unique(np.round(np.abs(v), 6))
        if speeds.size < 3:
            raise NotIdentifiable(f"{where}: {speeds.size} distinct speed magnitude(s); Tc_Nm and c_Nms need "
                                  "at least 3 (a level and a slope)")
        ratio = config.get(_K + "min_speed_ratio")
        if speeds[-1] / speeds[0] < ratio:
            raise NotIdentifiable(f"{where}: the speeds span {speeds[0]:.3g}-{speeds[-1]:.3g} rad/s, a ratio under "
                                  f"{ratio:g}; Coulomb level Tc_Nm and viscous slope c_Nms cannot be told apart")
        agree = np.mean(np.sign(T) == np.sign(v))
        if 2 * agree < 1:
            raise NotIdentifiable(f"{where}: the torque opposes the speed in {100 * (1 - agree):.0f} % of the rows; "
                                  "the torque that holds a constant speed has the sign of the speed (is the sign "
                                  "of one column reversed?)")
        noise = metadata_number(record, "torque_noise_Nm", config.get(_K + "torque_noise_Nm"))
        rel = metadata_number(record, "relative_error", config.get(_K + "relative_error"))
        return {"v": v, "y": T, "w": 1 / np.sqrt(noise ** 2 + (rel * T) ** 2)}

    def validate(self, causes, data) -> WeightedValidated:
        plain = super().validate(causes, data)
        return WeightedValidated(plain.y, plain.y_hat, data["w"])

    def not_identifiable(self, cause, data):
        v = data["v"]
        n_pos, n_neg = _distinct(v[v > 0]), _distinct(v[v < 0])
        if cause in ("torque-offset", "asymmetric-friction"):
            need = 2 if cause == "torque-offset" else 3
            if min(n_pos, n_neg) < need:
                return (f"the record has {n_pos} positive and {n_neg} negative speeds; {cause} compares the "
                        f"directions and needs at least {need} speeds in each")
        if cause == "stribeck":
            a = np.abs(v)
            n, ratio = _distinct(a), a.max() / a.min()
            if n < config.get(_K + "min_stribeck_speeds") or ratio < 10 ** config.get(_K + "min_stribeck_decades"):
                return (f"the speeds span {a.min():.3g}-{a.max():.3g} rad/s ({n} distinct); a Stribeck hump needs "
                        "6 distinct speeds spanning a decade at least, from where it rises to where it has decayed")
        return None

    def regressors(self, data):
        v = data["v"]
        la = np.log10(np.abs(v))
        return {"the speed v": v, "log10 |v|, both directions alike": la, "sign(v) log10 |v|": np.sign(v) * la}

    # -- models -----------------------------------------------------------------------
    @staticmethod
    def _canonical(causes):
        unknown = [c for c in causes if c not in CAUSES]
        if unknown:
            raise KeyError(f"axis-friction: unknown cause(s) {unknown}")
        return tuple(c for c in CAUSES if c in causes)

    @staticmethod
    def shape_space(v):
        """The hump's shape searched on speeds ``v``: vs (log) from the slowest to a share of the fastest."""
        a, space = np.abs(v), CAUSES["stribeck"].space
        return ParameterSpace((space["vs_rad_per_s"].with_(lower=float(a.min()), upper=float(
            config.get(_K + "vs_upper_share") * a.max())), space["delta"]))

    def _stribeck_shape(self, causes, data, v, y, w, start):
        """vs and delta of the hump: the best point of a grid over (log vs, delta), refined by the bounded
        search with the linear parameters solved inside (variable projection); from a start, both are kept."""
        if start is not None and np.isfinite(start[0]):
            # a fold keeps the shape of the fit to the whole record: refitted on a fold, the hump's
            # speed can wander to where the fold has no rows, and its height with it
            return float(start[0]), float(start[1])
        space = self.shape_space(data["v"])
        vs_p, dl_p = space["vs_rad_per_s"], space["delta"]

        def residual(p):
            return _solve_linear(causes, v, y, w, p["vs_rad_per_s"], p["delta"])[2]

        grid = [{"vs_rad_per_s": float(np.exp(lv)), "delta": dl}
                for lv in np.linspace(np.log(vs_p.lower), np.log(vs_p.upper), config.get(_K + "vs_grid_points"))
                for dl in dl_p.starts]
        costs = [float(r @ r) for r in map(residual, grid)]
        x0 = grid[int(np.argmin(costs))]
        best = multistart_least_squares(residual, space, starts=[x0])
        x = best.values if 2 * best.cost <= min(costs) else x0
        return float(x["vs_rad_per_s"]), float(x["delta"])

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = self._canonical(causes)
        d = self.subset(data, part)
        v, y, w = d["v"], d["y"], d["w"]
        if y.size <= 2 + 3 * ("asymmetric-friction" in causes) + 2 * ("stribeck" in causes):
            raise NotIdentifiable(f"{y.size} rows are too few for the model with {list(causes) or 'no causes'}")
        vs, delta = None, None
        if "stribeck" in causes:
            vs, delta = self._stribeck_shape(causes, data, v, y, w, start)
        beta, names, r, phi = _solve_linear(causes, v, y, w, vs or 1, delta or DELTA)
        dof = max(y.size - len(names) - 2 * (vs is not None), 1)
        cov = float(r @ r) / dof * np.linalg.pinv(phi.T @ phi)
        se = dict(zip(names, np.sqrt(np.maximum(np.diag(cov), 0))))
        b = dict(zip(names, beta))
        params = {"Tc_Nm": b["Tc"], "c_Nms": b["c"]}
        if "stribeck" in causes:
            params.update(Ts_Nm=b["Tc"] + b["h"], vs_rad_per_s=vs, delta=delta)
        if "asymmetric-friction" in causes:
            tc_neg = b.get("Tc_neg", b["Tc"])
            params.update(Tc_neg_Nm=tc_neg, c_neg_Nms=b["c_neg"], Ts_neg_Nm=tc_neg + b.get("h_neg", 0))
        if "torque-offset" in causes:
            params["T0_Nm"] = b["T0"]
        params = {k: float(val) for k, val in params.items()}
        theta = np.concatenate([[vs or np.nan, delta or np.nan], beta])

        def predict(dd, beta=beta, vs=vs or 1, delta=delta or DELTA, causes=causes):
            return _columns(causes, dd["v"], vs, delta)[0] @ beta

        model = FittedModel(causes, params, predict, theta)
        model.std_errors, model.covariance, model.names = se, cov, names
        return model

    @staticmethod
    def _difference_sigmas(fitted, a: str, b: str) -> float:
        i, j = fitted.names.index(a), fitted.names.index(b)
        cov = fitted.covariance
        var = cov[i, i] + cov[j, j] - 2 * cov[i, j]
        diff = fitted.theta[2 + i] - fitted.theta[2 + j]
        return float(abs(diff) / np.sqrt(var)) if var > 0 else (math.inf if diff else 0)

    def asymmetry_sigmas(self, fitted) -> float:
        """How many standard errors the slopes (or humps) of the two directions differ by."""
        z = self._difference_sigmas(fitted, "c", "c_neg")
        if "h_neg" in fitted.names:
            z = max(z, self._difference_sigmas(fitted, "h", "h_neg"))
        return z

    def _validated(self, causes, ctx):
        """The validation of ``causes`` on the whole record, once per record (the context's memo)."""
        key = ("validated", self._canonical(causes))
        if key not in ctx.memo:
            ctx.memo[key] = self.validate(causes, ctx)
        return ctx.memo[key]

    def _judged(self, causes, data):
        """``causes`` with ``asymmetric-friction``, and with ``stribeck`` if the record can identify it:
        a hump the model lacks leaves a residual that hides a difference of slopes."""
        judge = set(causes) | {"asymmetric-friction"}
        if self.not_identifiable("stribeck", data) is None:
            judge.add("stribeck")
        return self._canonical(tuple(judge))

    def beyond_offset(self, causes, ctx) -> tuple[float, Improvement]:
        """Is the asymmetry of a model with ``causes`` more than an offset?  The standard errors by which
        its slopes (or humps) differ, and its held-out improvement over the same model with
        ``torque-offset`` in the asymmetry's place (both as :meth:`_judged`)."""
        judge = self._judged(causes, ctx)
        alt = tuple((set(judge) - {"asymmetric-friction"}) | {"torque-offset"})
        with_asym, without = self._validated(judge, ctx), self._validated(alt, ctx)
        extra = 1 + ("stribeck" in judge)          # Tc_neg, c_neg (and h_neg) against T0
        z = self.asymmetry_sigmas(self.fit(judge, ctx))
        return z, improvement_test(without.error, with_asym.error, extra)

    def no_effect(self, cause, fitted, ctx=None):
        alpha, min_reduction = config.get("diagnosis.alpha"), config.get("diagnosis.min_reduction")
        sigmas = config.get(_K + "min_asymmetry_sigmas")
        if cause == "asymmetric-friction":
            # a difference of levels alone is an offset, which torque-offset says with one
            # parameter: the slopes or humps must differ, or the asymmetry predict better
            # than an offset in its place
            z, gain = self.beyond_offset(fitted.causes, ctx)
            ctx.memo[("beyond_offset", fitted.causes)] = (z, gain)
            return z < sigmas and not gain.significant(alpha, min_reduction)
        if cause == "torque-offset" and "asymmetric-friction" not in fitted.causes:
            # where the slopes or humps of the directions plainly differ and the asymmetry is
            # itself significant here, the difference between the directions is an asymmetry,
            # which carries any difference of levels too
            if self.not_identifiable("asymmetric-friction", ctx) is None:
                current = tuple(c for c in fitted.causes if c != "torque-offset")
                z, _ = self.beyond_offset(current, ctx)
                if z >= sigmas:
                    gain = improvement_test(self._validated(current, ctx).error,
                                            self._validated(current + ("asymmetric-friction",), ctx).error,
                                            CAUSES["asymmetric-friction"].extra_parameters)
                    return gain.significant(alpha, min_reduction)
        if cause == "stribeck":
            p = fitted.parameters
            return max(p["Ts_Nm"] - p["Tc_Nm"], p.get("Ts_neg_Nm", 0) - p.get("Tc_neg_Nm", 0)) <= 0
        return False

    # -- evidence ---------------------------------------------------------------------
    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        fields = evidence_fields(fitted.parameters, gain.reduction, gain.p_value, before)
        if cause == "stribeck":
            fields["v_low"], fields["excess"] = low_speed_excess(ctx["v"], ctx["y"], config.get(_K + "slowest_rtol"))
        else:
            fields["difference"] = direction_difference(ctx["v"], ctx["y"], config.get(_K + "same_speed_rtol"))
            fields["beyond_offset"] = ctx.memo.get(("beyond_offset", fitted.causes))
        return CAUSES[cause].sentence(fields)
