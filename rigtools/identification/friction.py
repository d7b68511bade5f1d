"""Friction of a platform axis: identification of the law from the paper's tests.

Torques are at the ball screw in N m, speeds of the screw in rad/s (with the
1:1 belt, the motor's speed in steady motion); a positive speed drives the
upper base in +x and the friction torque the motor must supply has the sign of
the speed.

The laws are those of :mod:`rigtools.physics.friction` (paper Section IV.A, Figs. 4-6;
Armstrong-Helouvry 1991, Olsson et al. 1998):

* Coulomb + viscous, ``T = Tc sign(v) + c v`` -- the model behind the viscous
  coefficient c of eq. (5), read off as the slope of Fig. 5;
* exponential Stribeck,
  ``T = sign(v) [Tc + (Ts - Tc) exp(-(|v| / vs)^delta)] + c v``, which joins the
  static friction Ts of the breakaway tests (Fig. 4) to the sliding line.  The
  exponent is ``delta = 2`` (the Gaussian shape of Armstrong-Helouvry and of
  LuGre): the curve leaves the static level with zero slope, so that ``vs`` is
  plainly the speed at which the hump has fallen to 1/e, and the compensation
  torque built on it has no kink at the edge of its band;
* direction-dependent parameters (:class:`rigtools.physics.friction.Friction`):
  Fig. 6 is not symmetric, which the paper puts down to misaligned guides and
  screw;
* an optional torque offset ``T0`` (a current-sensor offset of the drive, or an
  unbalanced load), which adds to every reading alike;
* an optional variation along the stroke, :class:`FrictionAlongStroke`, a
  factor ``1 + a1 x + a2 x^2`` on the whole law (misalignment preloads the nut
  and the guides by an amount that changes with the position x).

At rest (``v = 0``) the sliding law is not defined: the friction is whatever
torque, up to the static level, keeps the axis still.  The functions here
return 0 there (plus the offset).

Identification follows the paper's tests: :func:`fit_viscous` fits the line of
each direction to constant-velocity tests at speeds above the Stribeck region
(Fig. 5), :func:`breakaway_torque` reads the static friction from a torque ramp
(Fig. 4), :func:`fit_stribeck` fits the Stribeck curve of each direction
through both with ``scipy.optimize.least_squares`` and gives standard errors
(Fig. 6), and :func:`fit_along_stroke` fits the variation along the stroke to
breakaway tests at several positions.  The friction-compensating torque of
Section V.B is :func:`rigtools.design.compensation.compensation_torque`; the
chapter's figures are in :mod:`rigtools.figures.friction`.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from scipy import stats

from rigtools.identification.nls import fit_curve
from rigtools.identification.regression import linear_regression
from rigtools.physics.friction import DELTA, Friction, FrictionAlongStroke, friction_torque

__all__ = ["fit_along_stroke", "DirectionLine", "ViscousFit", "fit_viscous", "Breakaway", "breakaway_torque",
           "StribeckFit", "fit_stribeck", "direction_difference", "low_speed_excess"]


_FRICTION_FIELDS = tuple(f.name for f in fields(Friction))


def _speeds(v, caller: str) -> np.ndarray:
    w = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(w)):
        raise ValueError(f"{caller}: the speeds must be finite")
    return w


def _check_delta(delta, caller):
    if not (np.ndim(delta) == 0 and np.isfinite(delta) and delta > 0):
        raise ValueError(f"{caller}: the Stribeck exponent delta must be a positive number, got {delta!r}")


# --- friction along the stroke ---------------------------------------------------------------


def _along_model(theta, d):
    level = np.where(d["sign"] > 0, theta[0], theta[1])
    return level * (1.0 + theta[2] * d["x"] + theta[3] * d["x"] ** 2)


def fit_along_stroke(x_m, breakaway_Nm) -> FrictionAlongStroke:
    """Fit ``|T_break| = Ts_dir (1 + a1 x + a2 x^2)`` to signed breakaway torques at several positions.

    The factor is common to both directions (misalignment loads the nut and guides whichever
    way the axis moves); each direction keeps its own static level.  Nonlinear least squares
    (:func:`rigtools.identification.nls.fit_curve`) with standard errors from its covariance.

    Parameters
    ----------
    x_m : array_like
        Positions of the breakaway tests [m] (4 distinct at least).
    breakaway_Nm : array_like
        Their signed breakaway torques [N m] (the sign is the direction).

    Returns
    -------
    FrictionAlongStroke
        ``a1_per_m``, ``a2_per_m2`` and their standard errors.
    """
    x = _speeds(x_m, "fit_along_stroke").ravel()
    t = _speeds(breakaway_Nm, "fit_along_stroke").ravel()
    if x.shape != t.shape:
        raise ValueError(f"fit_along_stroke: {x.size} positions but {t.size} breakaway torques")
    if np.any(t == 0):
        raise ValueError("fit_along_stroke: a breakaway torque of zero has no direction")
    distinct = np.unique(np.round(x, 6)).size
    if distinct < 4:
        raise ValueError(f"fit_along_stroke: {distinct} distinct positions cannot identify a1_per_m and "
                         "a2_per_m2 with their errors; breakaway tests at 4 positions at least are needed")
    sign = np.sign(t)
    d = {"x": x, "sign": sign}
    start = [float(np.mean(np.abs(t[sign > 0]))) if np.any(sign > 0) else 1.0,
             float(np.mean(np.abs(t[sign < 0]))) if np.any(sign < 0) else 1.0, 0.0, 0.0]
    names = ("Ts_pos", "Ts_neg", "a1_per_m", "a2_per_m2")
    if not (np.any(sign > 0) and np.any(sign < 0)):
        # one direction only: its level, the other unused
        fit = fit_curve(lambda th, dd: _along_model([th[0], th[0], th[1], th[2]], dd), d, np.abs(t),
                        [max(start[0], start[1]), 0.0, 0.0], names=("Ts", "a1_per_m", "a2_per_m2"))
        se = fit.std_errors
        return FrictionAlongStroke(float(fit.x[1]), float(fit.x[2]), float(se[1]), float(se[2]))
    fit = fit_curve(_along_model, d, np.abs(t), start, names=names)
    se = fit.std_errors
    return FrictionAlongStroke(float(fit.x[2]), float(fit.x[3]), float(se[2]), float(se[3]))


# --- constant-velocity tests (Fig. 5) --------------------------------------------------------

@dataclass(frozen=True)
class DirectionLine:
    """The sliding line of one direction, ``|T| = Tc + c |v|``, with standard errors.

    Parameters
    ----------
    direction : int
        +1 or -1.
    Tc_Nm, c_Nms : float
        Coulomb level and viscous slope.
    se_Tc_Nm, se_c_Nms : float
        Their standard errors.
    rows : int
        Tests the line was fitted to.
    sigma_Nm : float
        The rms residual of the line.
    """

    direction: int       # +1 or -1
    Tc_Nm: float
    c_Nms: float
    se_Tc_Nm: float
    se_c_Nms: float
    rows: int
    sigma_Nm: float      # rms residual of the line

    def torque(self, v):
        """The line's torque ``direction Tc + c v`` at speeds ``v`` [rad/s].

        Parameters
        ----------
        v : array_like
            Speed [rad/s].

        Returns
        -------
        ndarray
        """
        w = np.asarray(v, dtype=float)
        return self.direction * self.Tc_Nm + self.c_Nms * w


@dataclass(frozen=True)
class ViscousFit:
    """The Coulomb + viscous lines of both directions fitted to constant-velocity tests (Fig. 5).

    Parameters
    ----------
    positive, negative : DirectionLine or None
        The line of each direction (None where the tests have none).
    v_min_rad_per_s : float
        The slowest speed the lines were fitted to.
    """

    positive: DirectionLine | None
    negative: DirectionLine | None
    v_min_rad_per_s: float

    @property
    def lines(self) -> tuple[DirectionLine, ...]:
        """The fitted lines, positive first."""
        return tuple(d for d in (self.positive, self.negative) if d is not None)

    @property
    def c_mean_Nms(self) -> float:
        """The mean viscous coefficient, the c of eq. (5)."""
        return float(np.mean([d.c_Nms for d in self.lines]))


def _table(v, T, caller):
    v = _speeds(v, caller).ravel()
    T = np.asarray(T, dtype=float).ravel()
    if v.shape != T.shape:
        raise ValueError(f"{caller}: {v.size} speeds but {T.size} torques")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{caller}: the torques must be finite")
    return v, T


def fit_viscous(v, T, v_min_rad_per_s: float = 20.0) -> ViscousFit:
    """Fit ``T = +-Tc + c v`` per direction to constant-velocity tests with ``|v| >= v_min``.

    ``v_min_rad_per_s`` keeps the rows in the Stribeck region out: by default 20 rad/s, five
    Stribeck velocities of the platform's axes.  A direction with no rows is left out (None);
    one with fewer than 3 distinct speeds is refused.

    Parameters
    ----------
    v, T : array_like
        Constant-velocity tests: screw speed [rad/s] and steady torque [N m].
    v_min_rad_per_s : float
        The slowest speed used.

    Returns
    -------
    ViscousFit
    """
    v, T = _table(v, T, "fit_viscous")
    if not v_min_rad_per_s >= 0:
        raise ValueError("fit_viscous: v_min_rad_per_s must be non-negative")
    out = {}
    for sign in (1, -1):
        rows = sign * v >= max(v_min_rad_per_s, 1e-12)
        if not np.any(rows):
            out[sign] = None
            continue
        vv, tt = v[rows], T[rows]
        distinct = np.unique(np.round(vv, 6)).size
        if distinct < 3:
            raise ValueError(f"fit_viscous: the {'positive' if sign > 0 else 'negative'} direction has {distinct} "
                             f"distinct speed(s) above {v_min_rad_per_s:g} rad/s; Tc and c need 3 at least")
        reg = linear_regression(np.column_stack([np.full(vv.size, float(sign)), vv]), tt, names=("Tc", "c"))
        out[sign] = DirectionLine(sign, float(reg["Tc"]), float(reg["c"]), reg.std_error("Tc"), reg.std_error("c"),
                                  int(vv.size), reg.sigma)
    if out[1] is None and out[-1] is None:
        raise ValueError(f"fit_viscous: no speed reaches {v_min_rad_per_s:g} rad/s; the constant-velocity tests "
                         "must extend beyond the Stribeck region")
    return ViscousFit(out[1], out[-1], float(v_min_rad_per_s))


# --- breakaway tests (Fig. 4) ----------------------------------------------------------------

@dataclass(frozen=True)
class Breakaway:
    """Where a torque ramp set the axis moving: the static friction read off the ramp.

    Parameters
    ----------
    torque_Nm : float
        The signed torque at breakaway.
    time_s : float
        When the axis broke away.
    index : int
        The sample there.
    direction : int
        +1 or -1.
    """

    torque_Nm: float     # signed torque at breakaway
    time_s: float
    index: int
    direction: int


def breakaway_torque(time_s, torque_Nm, motor_angle_rad, threshold_rad_per_s: float = 1.0,
                     window_s: float = 0.01) -> Breakaway:
    """The torque at which a slowly ramped motor torque sets the axis moving (Fig. 4).

    Motion is detected on the motor encoder: the speed over ``window_s`` (the angle's change
    over that time) exceeds ``threshold_rad_per_s``.  The threshold must lie above the speed at
    which the ramp winds up the belt before the screw moves (ramp rate over the belt's
    stiffness, 0.17 rad/s for 0.2 N m/s on the x axis).  A Stribeck law is flat at rest, so
    the axis gathers speed slowly once it breaks away and the threshold is crossed some
    20 ms late; the onset is taken where the speed last stood within a quarter of the
    threshold of the creep before (the median speed up to the detection), and the
    breakaway torque is the reading averaged over the window ending there.

    Parameters
    ----------
    time_s, torque_Nm, motor_angle_rad : array_like
        The test's samples: time, torque reading, motor encoder angle.
    threshold_rad_per_s : float
        The encoder speed that counts as motion.
    window_s : float
        The window the speed is taken over.

    Returns
    -------
    Breakaway
    """
    caller = "breakaway_torque"
    t = np.asarray(time_s, dtype=float).ravel()
    q = np.asarray(torque_Nm, dtype=float).ravel()
    th = np.asarray(motor_angle_rad, dtype=float).ravel()
    if not (t.shape == q.shape == th.shape):
        raise ValueError(f"{caller}: time, torque and angle differ in length ({t.size}, {q.size}, {th.size})")
    for name, a in (("time_s", t), ("torque_Nm", q), ("motor_angle_rad", th)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{caller}: {name} holds non-finite values")
    if t.size < 10:
        raise ValueError(f"{caller}: {t.size} samples are too few for a breakaway test")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError(f"{caller}: time must increase strictly")
    h = float(np.median(dt))
    n = max(1, int(round(window_s / h)))
    if t.size <= 2 * n:
        raise ValueError(f"{caller}: the record ({t.size} samples) is shorter than two detection windows")
    speed = (th[n:] - th[:-n]) / (t[n:] - t[:-n])
    moving = np.flatnonzero(np.abs(speed) > threshold_rad_per_s)
    if moving.size == 0:
        raise ValueError(f"{caller}: the axis did not move: the torque reached {np.max(np.abs(q)):.4g} N m and the "
                         f"encoder speed stayed below {threshold_rad_per_s:g} rad/s; the static friction is "
                         "higher (ramp further) or the threshold too high")
    start = int(moving[0])          # the window [start, start + n] shows the motion
    if start < n:
        raise ValueError(f"{caller}: the axis moved in the first {window_s:g} s: it was not at rest when the "
                         "ramp began")
    # the onset: back from the detection to where the speed last stood at the creep of the ramp
    # winding up the belt (the median speed before), plus a quarter of the threshold
    creep = float(np.median(speed[:start]))
    calm = np.flatnonzero(np.abs(speed[:start + 1] - creep) <= 0.25 * threshold_rad_per_s)
    onset = int(calm[-1]) + n if calm.size else start   # the window ending there still shows no motion
    onset = min(onset, start + n)
    before = q[max(onset - n, 0):onset + 1]
    direction = int(np.sign(speed[start]))
    return Breakaway(float(np.mean(before)), float(t[onset]), onset, direction)


# --- the Stribeck curve (Fig. 6) -------------------------------------------------------------

@dataclass(frozen=True)
class StribeckFit:
    """The direction-dependent Stribeck curve fitted to constant-velocity and breakaway tests.

    Parameters
    ----------
    friction : Friction
        The estimate.
    std_errors : dict
        The standard error of each of its fields.
    covariance : ndarray
        That of ``theta`` = (Tc_pos, Ts_pos, c_pos, Tc_neg, Ts_neg, c_neg, vs).
    delta : float
        The Stribeck exponent, fixed.
    fit_percent : float
        The fit (4.19) of the curve to its measurements.
    residual : ndarray
        The residual (weighted).
    rows : int
        Measurements fitted.
    """

    friction: Friction
    std_errors: dict
    covariance: np.ndarray
    delta: float
    fit_percent: float
    residual: np.ndarray
    rows: int

    @property
    def theta(self) -> np.ndarray:
        """The estimate as a vector, in the order of :class:`Friction`'s fields."""
        return np.array([getattr(self.friction, f) for f in _FRICTION_FIELDS])

    def curve(self, v):
        """The fitted curve at speeds ``v``.

        Parameters
        ----------
        v : array_like
            Speed [rad/s].

        Returns
        -------
        ndarray
        """
        return friction_torque(v, self.friction, delta=self.delta)

    def band(self, v, level: float = 0.95):
        """The curve and its pointwise confidence band (delta method).

        Parameters
        ----------
        v : array_like
            Speed [rad/s].
        level : float
            Confidence level.

        Returns
        -------
        T, low, high : ndarray
        """
        v = _speeds(v, "StribeckFit.band").ravel()
        theta = self.theta
        base = self.curve(v)
        jac = np.empty((v.size, theta.size))
        for j in range(theta.size):
            step = 1e-6 * max(abs(theta[j]), 1e-6)
            up = theta.copy()
            up[j] += step
            jac[:, j] = (friction_torque(v, Friction(*up), delta=self.delta) - base) / step
        sd = np.sqrt(np.einsum("ij,jk,ik->i", jac, self.covariance, jac))
        z = stats.norm.ppf(0.5 + level / 2)
        return base, base - z * sd, base + z * sd


def _stribeck_model(theta, d):
    f = Friction(*theta)
    return friction_torque(d["v"], f, delta=d["delta"])


def fit_stribeck(v, T, breakaway_Nm=None, delta: float = DELTA, weights: str = "auto") -> StribeckFit:
    """Fit the direction-dependent Stribeck curve through constant-velocity tests and breakaway torques.

    The fit is ``scipy.optimize.least_squares`` (through :func:`rigtools.identification.nls.fit_curve`)
    with Ts >= Tc, c >= 0 and vs > 0, started from the lines of :func:`fit_viscous` and a grid of vs;
    standard errors from ``sigma^2 (J^T J)^-1``.  Both directions are needed.

    Parameters
    ----------
    v, T : array_like
        Constant-velocity tests: screw speed [rad/s] (non-zero) and steady torque [N m].
    breakaway_Nm : array_like, optional
        Signed breakaway torques [N m] (Fig. 4), each a measurement of the curve's
        limit at 0+ (positive) or 0- (negative), i.e. of Ts_pos or -Ts_neg.
    delta : float
        The Stribeck exponent, fixed.
    weights : str
        ``"auto"`` weights each group (constant-velocity rows, breakaway torques of each
        direction) by the inverse of its scatter, estimated from the data (a first unweighted
        fit for the rows, the sample deviation for the breakaways); ``"equal"`` weights all alike.

    Returns
    -------
    StribeckFit
    """
    caller = "fit_stribeck"
    v, T = _table(v, T, caller)
    _check_delta(delta, caller)
    if np.any(v == 0):
        raise ValueError(f"{caller}: {np.count_nonzero(v == 0)} row(s) at zero speed: at rest the friction is "
                         "any torque up to the static level, not a point of the curve; give breakaway "
                         "torques for it")
    b = np.zeros(0) if breakaway_Nm is None else _speeds(breakaway_Nm, caller).ravel()
    if np.any(b == 0):
        raise ValueError(f"{caller}: a breakaway torque of zero has no direction")
    for sign, name in ((1, "positive"), (-1, "negative")):
        if not np.any(sign * v > 0):
            raise ValueError(f"{caller}: no constant-velocity test in the {name} direction; the direction-"
                             "dependent curve needs both")
    if v.size + b.size < 2 * 7:
        raise ValueError(f"{caller}: {v.size} tests and {b.size} breakaway torques are too few for the seven "
                         "parameters of the curve (14 measurements at least)")
    vmax = float(np.max(np.abs(v)))
    # starts: the lines above the Stribeck region (or of all rows if there are too few)
    try:
        lines = fit_viscous(v, T, v_min_rad_per_s=min(20.0, 0.3 * vmax))
        pos, neg = lines.positive, lines.negative
    except ValueError:
        pos = neg = None
    def _line(d, sign):
        if d is not None:
            return max(d.Tc_Nm, 1e-6), max(d.c_Nms, 0.0)
        rows = sign * v > 0
        return max(float(np.median(np.abs(T[rows]))), 1e-6), 0.0
    (tcp, cp), (tcn, cn) = _line(pos, 1), _line(neg, -1)
    tsp = max(float(np.mean(b[b > 0])) if np.any(b > 0) else tcp, tcp)
    tsn = max(float(-np.mean(b[b < 0])) if np.any(b < 0) else tcn, tcn)
    vv = np.concatenate([v, np.where(b > 0, 1e-9, -1e-9)])   # a breakaway is the curve at 0+ / 0-
    yy = np.concatenate([T, b])
    group = np.concatenate([np.zeros(v.size, int), np.where(b > 0, 1, 2)])
    d = {"v": vv, "delta": float(delta)}
    vmin = float(np.min(np.abs(v)))
    lower = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05 * vmin])
    upper = np.array([np.inf, np.inf, np.inf, np.inf, np.inf, np.inf, 2.0 * vmax])
    names = ("Tc_pos_Nm", "Ts_pos_Nm", "c_pos_Nms", "Tc_neg_Nm", "Ts_neg_Nm", "c_neg_Nms", "vs_rad_per_s")

    def solve(w):
        best = None
        for vs0 in np.geomspace(max(0.2 * vmin, 1e-3), vmax, 7):
            x0 = np.clip([tcp, tsp, cp, tcn, tsn, cn, vs0], lower, np.where(np.isfinite(upper), upper, 1e9))
            fit = fit_curve(_stribeck_model, d, yy, x0, names=names, bounds=(lower, upper), weights=w,
                            require_identifiable=False)
            if best is None or fit.cost < best.cost:
                best = fit
        return best

    w = np.ones_like(yy)
    fit = solve(w)
    if weights == "auto":
        sig = np.empty(3)
        res = fit.residual
        sig[0] = np.sqrt(np.mean(res[group == 0] ** 2)) * np.sqrt(v.size / max(v.size - 7, 1))
        for g in (1, 2):
            rows = group == g
            sig[g] = np.std(yy[rows], ddof=1) if np.count_nonzero(rows) > 1 else sig[0]
        sig = np.maximum(sig, 1e-3 * max(sig.max(), 1e-12))
        fit = solve(1.0 / sig[group])
    elif weights != "equal":
        raise ValueError(f"{caller}: weights must be 'auto' or 'equal', got {weights!r}")
    theta = fit.x
    # identifiability of the hump: vs must be seen in the data, not pushed to a bound
    hump = max(theta[1] - theta[0], theta[4] - theta[3])
    se_vs = float(fit.std_errors[6])
    at_bound = theta[6] <= 1.01 * lower[6] or theta[6] >= 0.99 * upper[6]
    # how much a relative change of vs changes any measured torque (the hump must reach the rows)
    step = 1e-4 * theta[6]
    up = theta.copy()
    up[6] += step
    seen = float(np.max(np.abs(_stribeck_model(up, d) - _stribeck_model(theta, d)))) * theta[6] / step
    blind = seen < 1e-3 * float(np.max(np.abs(yy)))
    if hump > 0 and (at_bound or blind or not np.isfinite(se_vs) or se_vs > 0.5 * theta[6]):
        raise ValueError(f"{caller}: vs_rad_per_s cannot be identified ({theta[6]:.3g} +- {se_vs:.2g} rad/s); "
                         "the tests need speeds where the friction falls from the static level (the slowest "
                         f"here is {vmin:.3g} rad/s)")
    se = {k: float(e) for k, e in zip(_FRICTION_FIELDS, fit.std_errors)}
    return StribeckFit(Friction(*map(float, theta)), se, fit.covariance, float(delta), fit.fit_percent,
                       fit.residual, yy.size)


# --- what the tests show at a glance (the diagnosis's evidence) --------------------------------

def direction_difference(v, T, rtol: float = 0.03) -> np.ndarray:
    """The difference between the directions, ``T(+v) - |T(-v)|``, at the speeds measured in both.

    An offset T0 makes it ``2 T0`` at every speed; an asymmetry of the slopes makes it grow with
    |v|, one of the humps makes it change at low speed.

    Parameters
    ----------
    v, T : array_like
        Constant-velocity tests: speed [rad/s] and steady torque [N m].
    rtol : float
        Rows whose |v| agree within this relative tolerance (of the slowest of them) are one speed;
        the difference is of their mean torques.

    Returns
    -------
    ndarray
        Rows ``(|v|, T(+v) - |T(-v)|)``, slowest first.
    """
    v, y = _table(v, T, "direction_difference")
    order = np.argsort(np.abs(v))
    a = np.abs(v)[order]
    groups, start = [], 0
    for k in range(1, a.size + 1):
        if k == a.size or a[k] > (1 + rtol) * a[start]:
            groups.append(order[start:k])
            start = k
    out = []
    for g in groups:
        up, down = g[v[g] > 0], g[v[g] < 0]
        if up.size and down.size:
            out.append((np.abs(v[g]).mean(), y[up].mean() + y[down].mean()))
    return np.array(out).reshape(-1, 2)


def low_speed_excess(v, T, rtol: float = 1e-3) -> tuple[float, float]:
    """How far the mean |T| at the slowest speed lies above the line through the faster half of the tests.

    Parameters
    ----------
    v, T : array_like
        Constant-velocity tests: speed [rad/s] and steady torque [N m].
    rtol : float
        Rows within this relative tolerance of the slowest speed are at it.

    Returns
    -------
    v_low, excess : float
        The slowest speed [rad/s] and the excess of the torque there over the line through the
        faster half of the tests, extrapolated to it [N m].
    """
    v, t = _table(v, T, "low_speed_excess")
    a, t = np.abs(v), np.abs(t)
    fast = a >= np.median(a)
    slope, icpt = np.polyfit(a[fast], t[fast], 1)
    low = a <= np.min(a) * (1 + rtol)
    return float(np.min(a)), float(np.mean(t[low]) - (icpt + slope * np.min(a)))
