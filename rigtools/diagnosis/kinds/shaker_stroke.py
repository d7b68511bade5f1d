"""Experiment kind ``shaker-stroke``: peak frame acceleration over carriage position and speed.

Nominal model: the approximate linkage (5.47) with the thesis's scale and bias
calibration (5.49), solved for the acceleration,

    a = r_d omega^2 |x - b_x| / (r_A (1 - a_x)),

parameters ``ax`` and ``bx_mm``.  The output judged by the fit (4.19) is the
displacement amplitude at the fundamental, ``1000 a / omega^2`` in mm, the
quantity of the thesis's Fig. 6.3, in which the carriage-position error
weighs the same at every speed.

Causes:

* ``mounting-offset`` (``h_mm``, ``b_mm``): the actuator sits ``h`` off the
  rocker line with carriage offset ``b`` (Fig. 5.3); the frame motion is the
  exact linkage (5.26) solved in closed form, and ``a`` its fundamental times
  omega^2.  The carriage position the rig reports comes from (5.30) with the
  drawing's b, so ``b`` also shifts the true position by b - 45 mm.  It
  replaces the empirical bias b_x, which stood in for it; the scale a_x stays.
* ``accelerometer-lowpass`` (``fc_Hz``): a first-order low-pass between frame
  and reading, |H| = 1 / sqrt(1 + (f / fc)^2) with f = omega / 2 pi, beyond the
  accelerometer's specified DC-100 Hz response, which every model includes.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from rigtools.records import Record
from rigtools.physics.linkage import TABLE_6_1, fundamental_amplitude
from rigtools.physics.accelerometer import sensor_gain
from rigtools.diagnosis.engine import CauseInfo, FittedModel, NotIdentifiable, Structure, TableKind

__all__ = ["ShakerStroke"]

_N_CRANK = 32


# The frame accelerometer's specified DC-100 Hz response is part of every model (its
# droop is at most 0.2 % below 25 Hz); ``accelerometer-lowpass`` is a further
# first-order low-pass that is not in the specification.
_sensor_gain = sensor_gain


def _lowpass_gain(omega, q):
    """|H| of a first-order low-pass; q = 1 / fc^2 in 1/Hz^2."""
    f = omega / (2 * np.pi)
    return 1.0 / np.sqrt(1.0 + q * f * f)


class ShakerStroke(TableKind):
    name = "shaker-stroke"
    nominal_parameters = ("ax", "bx_mm")
    causes = {
        "mounting-offset": CauseInfo(
            "mounting-offset", ("h_mm", "b_mm"),
            "the actuator is mounted off the rocker line (thesis Fig. 5.3), so the carriage rides "
            "along the rocker as it swings and the frame amplitude is not proportional to x"),
        "accelerometer-lowpass": CauseInfo(
            "accelerometer-lowpass", ("fc_Hz",),
            "a low-pass between the frame and the reading attenuates the acceleration "
            "more at higher shaker speed"),
    }

    def __init__(self, geometry=TABLE_6_1):
        self.geometry = geometry

    # -- data -------------------------------------------------------------------------
    def prepare(self, record: Record):
        x = record["x"].astype(float)
        w = record["omega"].astype(float)
        a = record["a"].astype(float)
        where = record.path or "record"
        if np.any(w <= 0):
            raise NotIdentifiable(f"{where}: omega must be positive in every row")
        if np.any(a < 0):
            raise NotIdentifiable(f"{where}: a is a peak amplitude and cannot be negative")
        lo, hi = -30.0, 150.0
        if x.min() < lo or x.max() > hi:
            raise NotIdentifiable(f"{where}: carriage positions {x.min():.4g}..{x.max():.4g} mm lie outside "
                                  f"{lo:g}..{hi:g} mm, beyond the shaker's stroke (about 5..105 mm, eq. 5.30)")
        if np.unique(np.round(x, 6)).size < 2:
            raise NotIdentifiable(f"{where}: a single carriage position cannot identify ax and bx_mm")
        if np.ptp(x) < 5.0:
            raise NotIdentifiable(f"{where}: the carriage positions span {np.ptp(x):.2g} mm; "
                                  "at least 5 mm are needed to identify ax and bx_mm")
        # judged in the displacement amplitude at the fundamental, a / omega^2 in mm
        # (the quantity of thesis Fig. 6.3): the carriage-position error then weighs
        # the same at every speed
        return {"x": x, "omega": w, "a": a, "y": 1e3 * a / w**2}

    def not_identifiable(self, cause, data):
        if cause == "mounting-offset":
            nx = np.unique(np.round(data["x"], 1)).size
            if nx < 5:
                return f"the record has {nx} distinct carriage positions; the linkage needs at least 5"
            if np.ptp(data["x"]) < 30.0:
                return "the carriage positions span less than 30 mm"
        if cause == "accelerometer-lowpass":
            w = data["omega"]
            nw = np.unique(np.round(w, 0)).size
            if nw < 3 or w.max() / w.min() < 1.5:
                return (f"the record has {nw} distinct speeds spanning a ratio of {w.max() / w.min():.2f}; "
                        "a low-pass needs at least 3 speeds spanning 1.5")
        return None

    def regressors(self, data):
        return {"the carriage position x": data["x"], "the shaker speed omega": data["omega"]}

    # -- models -----------------------------------------------------------------------

    def _predict(self, causes, theta, data):
        x, w = data["x"], data["omega"]
        i = 0
        if "mounting-offset" in causes:
            inv_scale, h, b = theta[0], theta[1], theta[2]
            i = 3
            geo = self.geometry.with_(h=h, b=b)
            x_true = x + (b - self.geometry.b)
            amp_mm = fundamental_amplitude(x_true, geo, n_samples=_N_CRANK)
            a = amp_mm * inv_scale
        else:
            c1, bx = theta[0], theta[1]
            i = 2
            a = self.geometry.r_d / self.geometry.r_A * np.abs(x - bx) * c1
        a = a * _sensor_gain(w)
        if "accelerometer-lowpass" in causes:
            a = a * _lowpass_gain(w, theta[i])
        return a

    def _names(self, causes):
        names = ["inv_scale", "h_mm", "b_mm"] if "mounting-offset" in causes else ["inv_scale", "bx_mm"]
        if "accelerometer-lowpass" in causes:
            names.append("q_per_Hz2")
        return names

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        d = self.subset(data, part)
        x, w, y = d["x"], d["omega"], d["y"]
        # linear start: d = (r_d / r_A) (c1 x + c0), the thesis's regression solved for d
        s = self.geometry.r_d / self.geometry.r_A * _sensor_gain(w)
        phi = np.column_stack([s * x, s])
        (c1, c0), *_ = np.linalg.lstsq(phi, y, rcond=None)
        if c1 <= 0:
            c1, c0 = max(c1, 1e-3), c0
        bx0 = -c0 / c1
        starts = []
        if "mounting-offset" in causes:
            for h0 in (-20.0, -5.0, 5.0, 12.0, 20.0, 30.0):
                for b0 in (self.geometry.b - 12.0, self.geometry.b, self.geometry.b + 12.0):
                    starts.append([c1, h0, b0])
            lower, upper = [1e-3, -40.0, 0.0], [1e3, 40.0, 100.0]
        else:
            starts.append([c1, bx0])
            lower, upper = [1e-3, -200.0], [1e3, 200.0]
        if "accelerometer-lowpass" in causes:
            starts = [s0 + [q0] for s0 in starts for q0 in (1e-4, 1e-3)]
            lower, upper = lower + [0.0], upper + [1.0]
        if start is not None:
            starts = [list(start)]
        best = None
        for s0 in starts:
            s0 = np.clip(s0, np.array(lower) + 1e-9, np.array(upper) - 1e-9)
            res = least_squares(lambda th: self._predict(causes, th, d) - y, s0,
                                bounds=(lower, upper), x_scale="jac", method="trf")
            if best is None or res.cost < best.cost:
                best = res
        theta = best.x
        names = self._names(causes)
        p = dict(zip(names, theta))
        params = {"ax": 1.0 - 1.0 / p["inv_scale"]}
        if "mounting-offset" in causes:
            params["h_mm"], params["b_mm"] = p["h_mm"], p["b_mm"]
        else:
            params["bx_mm"] = p["bx_mm"]
        if "accelerometer-lowpass" in causes:
            q = p["q_per_Hz2"]
            params["fc_Hz"] = float(1.0 / np.sqrt(q)) if q > 0 else float("inf")
        model_causes = tuple(causes)
        return FittedModel(model_causes, params, lambda dd, th=theta: self._predict(model_causes, th, dd), theta)

    def no_effect(self, cause, fitted, ctx=None):
        if cause == "accelerometer-lowpass":
            return not np.isfinite(fitted.parameters["fc_Hz"]) or fitted.parameters["fc_Hz"] > 1e4
        return False

    def evidence(self, cause, fitted, before: list[Structure], gain, ctx=None):
        by_name = {s.regressor: s for s in before}
        if cause == "mounting-offset":
            s = by_name["the carriage position x"]
            p = fitted.parameters
            return (f"the residual of the approximate linkage follows the carriage position "
                    f"(a cubic in x explains {100 * s.r_squared:.0f} % of it); the exact linkage with the "
                    f"actuator {p['h_mm']:.1f} mm off the rocker line (b = {p['b_mm']:.1f} mm) cuts the "
                    f"held-out rms error by {100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})")
        s = by_name["the shaker speed omega"]
        return (f"the residual falls with shaker speed (a cubic in omega explains "
                f"{100 * s.r_squared:.0f} % of it); a first-order low-pass at "
                f"{fitted.parameters['fc_Hz']:.1f} Hz cuts the held-out rms error by "
                f"{100 * gain.reduction:.0f} % (p = {gain.p_value:.1g})")
