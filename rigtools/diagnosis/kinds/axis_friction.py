"""Experiment kind ``axis-friction``: steady motor torque against constant screw speed.

Each row is one constant-velocity run of a platform axis (paper Figs. 5-6): the
screw speed ``v`` [rad/s] and the mean motor torque ``T`` [N m] that held it.  The
rows are independent set points, judged by five-fold cross-validation.

Nominal model: symmetric Coulomb + viscous friction, ``T = Tc sign(v) + c v``
(``Tc_Nm``, ``c_Nms``), the model behind the viscous coefficient of eq. (5).

Causes (each an extension; with ``asymmetric-friction`` the nominal parameters
and ``Ts_Nm`` become those of the positive direction):

* ``stribeck`` (``Ts_Nm``, ``vs_rad_per_s``): the friction rises towards the static
  level Ts at low speed, ``+ sign(v) (Ts - Tc) exp(-(|v|/vs)^delta)``, Ts >= Tc.  The
  exponent is fitted with vs as a shape parameter in ``DELTA_RANGE`` (the book's law,
  :mod:`rigtools.identification.friction`, fixes it at 2; measured curves fall off faster or
  more slowly, and a fixed shape would leave their tails as structure that other
  causes then try to explain); it is reported among the extended model's parameters
  as ``delta``;
* ``asymmetric-friction`` (``Tc_neg_Nm``, ``c_neg_Nms``, ``Ts_neg_Nm``): the negative
  direction has its own Coulomb level, slope and (with ``stribeck``) hump; without
  ``stribeck`` there is no hump and ``Ts_neg_Nm`` equals ``Tc_neg_Nm``;
* ``torque-offset`` (``T0_Nm``): a constant added to every reading (a current-sensor
  offset, an unbalanced load).

Offset or asymmetry.  An offset makes ``T(+v) - |T(-v)| = 2 T0`` the same at every
speed; an asymmetry of the slopes makes that difference grow with |v| and one of
the humps makes it change at low speed.  A difference of the Coulomb levels alone
is, in steady-torque data, exactly an offset, and the catalogue reports it as the
simpler ``torque-offset``: ``asymmetric-friction`` counts as no effect unless its
slopes (or humps) differ by ``MIN_ASYMMETRY_SIGMAS`` standard errors or it predicts
the held-out rows significantly better than the same model with an offset in its
place (the engine's test and thresholds).  Both are judged with a Stribeck hump in
the model when the record can identify one, so that a hump not yet found does not
hide a difference of slopes.  Conversely ``torque-offset`` counts as no effect where
the slopes or humps differ by that much and the asymmetry is itself a significant
extension of the current model: the difference between the directions is then an
asymmetry, which carries any difference of levels too.  In a model with
both, the offset carries the difference of levels (``Tc_neg_Nm`` equals ``Tc_Nm``) and
the asymmetry the rest; the engine's pruning then keeps whichever the data need.

Humps are bounded, ``0 <= Ts - Tc <= 2 max|T|``, and a direction whose slowest row sees
less than ``HUMP_SUPPORT`` of its hump (a fold of the cross-validation that holds out
that direction's slow rows) takes the other direction's hump; a fold keeps the hump's
shape (vs, delta) of the fit to the whole record.

Weighting: a row's error is taken as ``sqrt(noise^2 + (relative T)^2)``, an additive
reading noise (``TORQUE_NOISE_NM``) and a relative scatter of the friction itself from
run to run (``RELATIVE_ERROR``: temperature, the lubricant film), which a record may
state in its metadata (``torque_noise_Nm``, ``relative_error``).  The models are fitted
by weighted least squares and the held-out errors the engine tests are standardised
the same way (:class:`~rigtools.diagnosis.kinds.mount.WeightedValidated`), so the few
large torques at the highest speeds do not decide the tests; only the ratio of the two
constants matters for them.  ``fit_percent`` stays the fit of the torque in N m.

Limit: the engine adds one cause at a time, and a hump and an asymmetry mask each
other; on the x axis's friction with a 1 % scatter, 10 speeds per direction show
neither alone significantly (the pair would be), 12 suffice.

Refusals: rows at zero speed (at rest the friction is any torque up to the static
level, so the model has no value to compare with; breakaway tests measure it), too
few rows or speeds, torque that opposes the speed (a reversed sign convention);
``torque-offset`` and ``asymmetric-friction`` are not tested on a record with speeds
of one sign, ``stribeck`` not on one whose speeds span less than a decade.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from rigtools.records import Record
from rigtools.diagnosis.engine import (ALPHA, MIN_REDUCTION, CauseInfo, FittedModel, NotIdentifiable, Structure, TableKind,
                      metadata_number)
from rigtools.diagnosis.statistics import Improvement, improvement_test
from rigtools.diagnosis.kinds.mount import WeightedValidated

__all__ = ["AxisFriction", "MIN_ASYMMETRY_SIGMAS", "STRIBECK_DELTA", "RELATIVE_ERROR", "TORQUE_NOISE_NM"]

#: The Stribeck exponent of the book's law (:data:`rigtools.identification.friction.DELTA`), where
#: the shape is not fitted.
STRIBECK_DELTA = 2.0
#: The range of the hump's exponent delta, a shape parameter fitted with vs (real Stribeck
#: curves fall off more slowly or faster than the Gaussian), and the grid its search starts on.
DELTA_RANGE = (1.0, 3.0)
DELTA_GRID = (1.0, 1.4, 2.0, 2.8)
#: The error model that weights the rows: the friction's own scatter from run to run, relative,
#: and the noise of a torque reading averaged over a run.
RELATIVE_ERROR = 0.01
TORQUE_NOISE_NM = 5e-4
#: The least height, relative to the hump, at which the slowest row of a direction must still see
#: the hump for that direction's rows to identify it.
HUMP_SUPPORT = 0.1
#: Standard errors by which the slopes or humps of the two directions differ, above which an
#: asymmetry is more than an offset even where it does not predict significantly better.
MIN_ASYMMETRY_SIGMAS = 4.0
#: The least spread of speeds (largest |v| over smallest) to test a Stribeck hump.
MIN_STRIBECK_DECADES = 1.0


class _Fit(FittedModel):
    """A fitted friction model with the standard errors of its linear parameters."""

    def __init__(self, causes, parameters, predict, theta, std_errors, covariance, names):
        super().__init__(causes, parameters, predict, theta)
        self.std_errors = std_errors
        self.covariance = covariance
        self.names = names


def _columns(causes, v, vs, delta=STRIBECK_DELTA):
    """Regressor columns of the model (linear given vs and delta) and their names."""
    pos = v > 0
    s = np.sign(v)
    e = np.exp(-(np.abs(v) / vs) ** delta)
    asym = "asymmetric-friction" in causes
    cols, names = [], []
    offset = "torque-offset" in causes
    if asym and offset:
        # a level difference and an offset are one and the same: the offset carries it
        cols += [s, np.where(pos, v, 0.0), np.where(pos, 0.0, v)]
        names += ["Tc", "c", "c_neg"]
        if "stribeck" in causes:
            cols += [np.where(pos, e, 0.0), np.where(pos, 0.0, -e)]
            names += ["h", "h_neg"]
    elif asym:
        cols += [np.where(pos, 1.0, 0.0), np.where(pos, v, 0.0), np.where(pos, 0.0, -1.0), np.where(pos, 0.0, v)]
        names += ["Tc", "c", "Tc_neg", "c_neg"]
        if "stribeck" in causes:
            cols += [np.where(pos, e, 0.0), np.where(pos, 0.0, -e)]
            names += ["h", "h_neg"]
    else:
        cols += [s, v]
        names += ["Tc", "c"]
        if "stribeck" in causes:
            cols.append(s * e)
            names.append("h")
    if offset:
        cols.append(np.ones_like(v))
        names.append("T0")
    return np.column_stack(cols), names


class AxisFriction(TableKind):
    name = "axis-friction"
    nominal_parameters = ("Tc_Nm", "c_Nms")
    causes = {
        "stribeck": CauseInfo(
            "stribeck", ("Ts_Nm", "vs_rad_per_s"),
            "the friction rises towards a static level at low speed (the Stribeck effect)"),
        "asymmetric-friction": CauseInfo(
            "asymmetric-friction", ("Tc_neg_Nm", "c_neg_Nms", "Ts_neg_Nm"),
            "the friction differs between the directions of motion, by more than an offset "
            "(misaligned guides and screw, paper Fig. 6)"),
        "torque-offset": CauseInfo(
            "torque-offset", ("T0_Nm",),
            "a constant torque adds to every reading (a current-sensor offset or an unbalanced load)"),
    }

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
        if speeds[-1] / speeds[0] < 2.0:
            raise NotIdentifiable(f"{where}: the speeds span {speeds[0]:.3g}-{speeds[-1]:.3g} rad/s, a ratio under "
                                  "2; Coulomb level Tc_Nm and viscous slope c_Nms cannot be told apart")
        agree = np.mean(np.sign(T) == np.sign(v))
        if agree < 0.5:
            raise NotIdentifiable(f"{where}: the torque opposes the speed in {100 * (1 - agree):.0f} % of the rows; "
                                  "the torque that holds a constant speed has the sign of the speed (is the sign "
                                  "of one column reversed?)")
        noise = self._metadata_number(record, "torque_noise_Nm", TORQUE_NOISE_NM)
        rel = self._metadata_number(record, "relative_error", RELATIVE_ERROR)
        data = {"v": v, "y": T, "w": 1.0 / np.sqrt(noise ** 2 + (rel * T) ** 2)}
        self._data = data
        self._validations = {}
        return data

    @staticmethod
    def _metadata_number(record, key, default):
        return metadata_number(record, key, default)

    def validate(self, causes, data) -> WeightedValidated:
        plain = super().validate(causes, data)
        return WeightedValidated(plain.y, plain.y_hat, data["w"])

    def not_identifiable(self, cause, data):
        v = data["v"]
        n_pos = np.unique(np.round(v[v > 0], 6)).size
        n_neg = np.unique(np.round(v[v < 0], 6)).size
        if cause in ("torque-offset", "asymmetric-friction"):
            need = 2 if cause == "torque-offset" else 3
            if min(n_pos, n_neg) < need:
                return (f"the record has {n_pos} positive and {n_neg} negative speeds; {cause} compares the "
                        f"directions and needs at least {need} speeds in each")
        if cause == "stribeck":
            a = np.abs(v)
            n = np.unique(np.round(a, 6)).size
            ratio = a.max() / a.min()
            if n < 6 or ratio < 10 ** MIN_STRIBECK_DECADES:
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
        unknown = [c for c in causes if c not in AxisFriction.causes]
        if unknown:
            raise KeyError(f"axis-friction: unknown cause(s) {unknown}")
        return tuple(c for c in AxisFriction.causes if c in causes)

    @staticmethod
    def _solve_linear(causes, v, y, w, vs, delta):
        """Weighted least squares of the linear parameters given vs and delta.

        The humps are bounded to ``0 <= h <= 2 max|T|`` (a hump is a rise of the friction) by an
        active set: a hump outside is fixed at its bound and the rest solved again.  A hump the
        rows hardly reach (it has decayed below ``HUMP_SUPPORT`` of its height at the slowest
        row of its direction, as on a fold that holds out a direction's slow rows) is not
        identified by them: a direction's hump then takes the other's, and a hump neither
        direction supports is zero.
        """
        phi, names = _columns(causes, v, vs, delta)
        support = np.max(np.abs(phi), axis=0)
        t_max = float(np.max(np.abs(y)))
        phi, y = phi * w[:, None], y * w
        idx = {n: i for i, n in enumerate(names)}
        tie = None
        fixed: dict[int, float] = {}
        if "h_neg" in idx:
            weak = [n for n in ("h", "h_neg") if support[idx[n]] < HUMP_SUPPORT]
            if len(weak) == 2:
                fixed.update({idx["h"]: 0.0, idx["h_neg"]: 0.0})
            elif weak:
                tie = (idx["h"], idx["h_neg"])
        elif "h" in idx and support[idx["h"]] < HUMP_SUPPORT:
            fixed[idx["h"]] = 0.0
        design = phi
        if tie is not None:
            # one shared hump: the column of h carries both, h_neg follows it
            design = phi.copy()
            design[:, tie[0]] += design[:, tie[1]]
            fixed[tie[1]] = 0.0
        humps = [idx[n] for n in ("h", "h_neg") if n in idx]
        for _ in range(len(humps) + 1):
            free = [i for i in range(len(names)) if i not in fixed]
            rhs = y - sum((design[:, i] * b for i, b in fixed.items()), np.zeros_like(y))
            sol, *_ = np.linalg.lstsq(design[:, free], rhs, rcond=None)
            beta = np.zeros(len(names))
            beta[free] = sol
            for i, b in fixed.items():
                beta[i] = b
            out = {i: (0.0 if beta[i] < 0 else 2.0 * t_max) for i in humps
                   if i not in fixed and not 0.0 <= beta[i] <= 2.0 * t_max}
            if not out:
                break
            fixed.update(out)
        if tie is not None:
            beta[tie[1]] = beta[tie[0]]
        r = y - phi @ beta
        return beta, names, float(r @ r), phi

    def _stribeck_shape(self, causes, data, v, y, w, start):
        """vs and delta of the hump: a grid over (log vs, delta) refined by Nelder-Mead, the linear
        parameters solved inside (variable projection); from a start, both are kept."""
        a = np.abs(data["v"])
        lo, hi = np.log(a.min()), np.log(0.3 * a.max())

        def sse(lv, dl):
            return self._solve_linear(causes, v, y, w, np.exp(lv), dl)[2]

        if start is not None and np.isfinite(start[0]):
            # a fold keeps the shape of the fit to the whole record: refitted on a fold, the hump's
            # speed can wander to where the fold has no rows, and its height with it
            return float(start[0]), float(start[1])
        grid = [(lv, dl) for lv in np.linspace(lo, hi, 14) for dl in DELTA_GRID]
        costs = [sse(lv, dl) for lv, dl in grid]
        x0 = np.array(grid[int(np.argmin(costs))])
        opt = minimize(lambda x: sse(x[0], x[1]), x0, method="Nelder-Mead", bounds=[(lo, hi), DELTA_RANGE],
                       options={"xatol": 2e-3, "fatol": 1e-9 * max(min(costs), 1e-30), "maxiter": 120})
        x = opt.x if opt.fun <= min(costs) else x0
        return float(np.exp(x[0])), float(x[1])

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        causes = self._canonical(causes)
        d = self.subset(data, part)
        v, y, w = d["v"], d["y"], d["w"]
        if y.size <= 2 + 3 * ("asymmetric-friction" in causes) + 2 * ("stribeck" in causes):
            raise NotIdentifiable(f"{y.size} rows are too few for the model with {list(causes) or 'no causes'}")
        vs, delta = None, None
        if "stribeck" in causes:
            vs, delta = self._stribeck_shape(causes, data, v, y, w, start)
        beta, names, sse_, phi = self._solve_linear(causes, v, y, w, vs or 1.0, delta or STRIBECK_DELTA)
        dof = max(y.size - len(names) - 2 * (vs is not None), 1)
        sigma2 = sse_ / dof
        cov = sigma2 * np.linalg.pinv(phi.T @ phi)
        se = dict(zip(names, np.sqrt(np.maximum(np.diag(cov), 0.0))))
        b = dict(zip(names, beta))
        params = {"Tc_Nm": b["Tc"], "c_Nms": b["c"]}
        if "stribeck" in causes:
            params["Ts_Nm"] = b["Tc"] + b["h"]
            params["vs_rad_per_s"] = vs
            params["delta"] = delta
        if "asymmetric-friction" in causes:
            tc_neg = b.get("Tc_neg", b["Tc"])
            params["Tc_neg_Nm"] = tc_neg
            params["c_neg_Nms"] = b["c_neg"]
            params["Ts_neg_Nm"] = tc_neg + b.get("h_neg", 0.0)
        if "torque-offset" in causes:
            params["T0_Nm"] = b["T0"]
        params = {k: float(val) for k, val in params.items()}
        theta = np.concatenate([[vs or np.nan, delta or np.nan], beta])

        def predict(dd, beta=beta, vs=vs or 1.0, delta=delta or STRIBECK_DELTA, causes=causes):
            ph, _ = _columns(causes, dd["v"], vs, delta)
            return ph @ beta

        return _Fit(causes, params, predict, theta, se, cov, names)

    def _difference_sigmas(self, fitted: _Fit, a: str, b: str) -> float:
        i, j = fitted.names.index(a), fitted.names.index(b)
        cov = fitted.covariance
        var = cov[i, i] + cov[j, j] - 2 * cov[i, j]
        diff = fitted.theta[2 + i] - fitted.theta[2 + j]
        return float(abs(diff) / np.sqrt(var)) if var > 0 else (np.inf if diff else 0.0)

    def asymmetry_sigmas(self, fitted: _Fit) -> float:
        """How many standard errors the slopes (or humps) of the two directions differ by."""
        z = self._difference_sigmas(fitted, "c", "c_neg")
        if "h_neg" in fitted.names:
            z = max(z, self._difference_sigmas(fitted, "h", "h_neg"))
        return z

    def _validated(self, causes, data):
        key = (id(data["y"]), self._canonical(causes))
        if key not in self._validations:
            if len(self._validations) > 64:
                self._validations.clear()
            self._validations[key] = self.validate(causes, data)
        return self._validations[key]

    def _judged(self, causes, data):
        """``causes`` with ``asymmetric-friction``, and with ``stribeck`` if the record can identify it:
        a hump the model lacks leaves a residual that hides a difference of slopes."""
        judge = set(causes) | {"asymmetric-friction"}
        if self.not_identifiable("stribeck", data) is None:
            judge.add("stribeck")
        return self._canonical(tuple(judge))

    def beyond_offset(self, causes, data) -> tuple[float, Improvement]:
        """Is the asymmetry of a model with ``causes`` more than an offset?  Returns the standard
        errors by which its slopes (or humps) differ and the held-out improvement over the same
        model with ``torque-offset`` in the asymmetry's place (both as :meth:`_judged`)."""
        judge = self._judged(causes, data)
        alt = tuple((set(judge) - {"asymmetric-friction"}) | {"torque-offset"})
        with_asym, without = self._validated(judge, data), self._validated(alt, data)
        extra = 1 + ("stribeck" in judge)          # Tc_neg, c_neg (and h_neg) against T0
        z = self.asymmetry_sigmas(self.fit(judge, data))
        return z, improvement_test(without.error, with_asym.error, extra)

    def no_effect(self, cause, fitted, ctx=None):
        if cause == "asymmetric-friction":
            # a difference of levels alone is an offset, which torque-offset says with one
            # parameter: the slopes or humps must differ, or the asymmetry predict better
            # than an offset in its place
            z, gain = self.beyond_offset(fitted.causes, self._data)
            fitted.beyond_offset = (z, gain)
            return z < MIN_ASYMMETRY_SIGMAS and not gain.significant(ALPHA, MIN_REDUCTION)
        if cause == "torque-offset" and "asymmetric-friction" not in fitted.causes:
            # where the slopes or humps of the directions plainly differ and the asymmetry is
            # itself significant here, the difference between the directions is an asymmetry,
            # which carries any difference of levels too
            data = self._data
            if self.not_identifiable("asymmetric-friction", data) is None:
                current = tuple(c for c in fitted.causes if c != "torque-offset")
                z, _ = self.beyond_offset(current, data)
                if z >= MIN_ASYMMETRY_SIGMAS:
                    gain = improvement_test(self._validated(current, data).error,
                                            self._validated(current + ("asymmetric-friction",), data).error,
                                            len(self.causes["asymmetric-friction"].parameters))
                    return gain.significant(ALPHA, MIN_REDUCTION)
        if cause == "stribeck":
            p = fitted.parameters
            hump = max(p["Ts_Nm"] - p["Tc_Nm"], p.get("Ts_neg_Nm", 0.0) - p.get("Tc_neg_Nm", 0.0))
            return hump <= 0.0
        return False

    # -- evidence ---------------------------------------------------------------------
    @staticmethod
    def direction_difference(data):
        """``(|v|, T(+v) - |T(-v)|)`` at the speed magnitudes measured in both directions: rows whose
        |v| agree within 3 % form one speed, and the difference is of their mean torques."""
        v, y = data["v"], data["y"]
        order = np.argsort(np.abs(v))
        a = np.abs(v)[order]
        groups, current = [], [order[0]]
        for i, ai in zip(order[1:], a[1:]):
            if ai <= 1.03 * np.abs(v[current[0]]):
                current.append(i)
            else:
                groups.append(current)
                current = [i]
        groups.append(current)
        out = []
        for g in groups:
            g = np.array(g)
            up, down = g[v[g] > 0], g[v[g] < 0]
            if up.size and down.size:
                out.append((np.abs(v[g]).mean(), y[up].mean() + y[down].mean()))
        return np.array(out).reshape(-1, 2)

    @staticmethod
    def low_speed_excess(data):
        """``(v_low, excess)``: how far the mean |T| at the slowest speed lies above the line
        through the faster half of the rows, extrapolated to it."""
        a, t = np.abs(data["v"]), np.abs(data["y"])
        fast = a >= np.median(a)
        slope, icpt = np.polyfit(a[fast], t[fast], 1)
        low = a <= np.min(a) * 1.001
        return float(np.min(a)), float(np.mean(t[low]) - (icpt + slope * np.min(a)))

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        data = self._data
        cut = f"cuts the held-out rms error by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})"
        if cause == "stribeck":
            v_low, excess = self.low_speed_excess(data)
            return (f"at the slowest speed, {v_low:.3g} rad/s, the torque lies {excess:.3g} N m above the "
                    f"Coulomb + viscous line through the faster half of the tests; a Stribeck hump {cut}")
        diff = self.direction_difference(data)
        if cause == "torque-offset":
            seen = (f"T(+v) - |T(-v)| stays at {np.median(diff[:, 1]):.3g} N m (between {diff[:, 1].min():.3g} and "
                    f"{diff[:, 1].max():.3g}) from {diff[0, 0]:.3g} to {diff[-1, 0]:.3g} rad/s: "
                    if diff.shape[0] >= 2 else "")
            return f"{seen}both directions are shifted alike, and an offset {cut}"
        judged = getattr(fitted, "beyond_offset", None)
        than = (f"the slopes or humps of the directions differ by {judged[0]:.0f} standard errors; "
                if judged is not None else "")
        seen = (f"T(+v) - |T(-v)| is {diff[0, 1]:.3g} N m at {diff[0, 0]:.3g} rad/s and {diff[-1, 1]:.3g} N m at "
                f"{diff[-1, 0]:.3g} rad/s, " if diff.shape[0] >= 2 else "")
        return (f"{seen}a difference between the directions that changes with speed, which no offset makes; "
                f"{than}direction-dependent friction {cut}")
