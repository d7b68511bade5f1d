"""Experiment kind ``shaker-stroke``: peak frame acceleration over carriage position and speed.

Nominal model: the approximate linkage (5.47) with the thesis's scale and bias
calibration (5.49), solved for the acceleration,

    a = r_d omega^2 |x - b_x| / (r_A (1 - a_x)),

parameters ``ax`` and ``bx_mm`` (:func:`rigtools.physics.linkage.displacement_amplitude`).
The output judged by the fit (4.19) is the displacement amplitude at the fundamental,
``1000 a / omega^2`` in mm, the quantity of the thesis's Fig. 6.3, in which the
carriage-position error weighs the same at every speed.  Every model includes the
accelerometer's specified DC-100 Hz response (:func:`rigtools.physics.accelerometer.sensor_gain`;
its droop is at most 0.2 % below 25 Hz).

Causes (:data:`CAUSES`):

* ``mounting-offset`` (``h_mm``, ``b_mm``): the actuator sits ``h`` off the
  rocker line with carriage offset ``b`` (Fig. 5.3); the frame motion is the
  exact linkage (5.26) solved in closed form, and ``a`` its fundamental times
  omega^2 (:func:`rigtools.physics.linkage.fundamental_amplitude`).  The carriage
  position the rig reports comes from (5.30) with the drawing's b, so ``b`` also
  shifts the true position by b - 45 mm.  It replaces the empirical bias b_x,
  which stood in for it; the scale a_x stays.
* ``accelerometer-lowpass`` (``fc_Hz``): a first-order low-pass between frame
  and reading, |H| = 1 / sqrt(1 + (f / fc)^2) with f = omega / 2 pi
  (:func:`rigtools.physics.accelerometer.lowpass_gain`), beyond the accelerometer's
  specified response.  It is searched in q = 1 / fc^2, in which no filter (q = 0)
  is an interior point of the search's reach.
"""
from __future__ import annotations

import math

import numpy as np

from rigtools import config
from rigtools.diagnosis.catalogue import Cause
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, TableKind
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.physics.accelerometer import lowpass_gain, sensor_gain
from rigtools.physics.linkage import displacement_amplitude, fundamental_amplitude
from rigtools.records import Record
from rigtools.rigs.shaker import TABLE_6_1

__all__ = ["ShakerStroke", "CAUSES"]

config.register({
    # crank angles per revolution of the mounted linkage's fundamental
    "kind.shaker-stroke.crank_samples": 32,
    # carriage positions (mm) a record may hold: beyond the stroke of about 5..105 mm (5.30)
    "kind.shaker-stroke.x_min_mm": -30.0,
    "kind.shaker-stroke.x_max_mm": 150.0,
    # the nominal model needs the positions to span this much (mm)
    "kind.shaker-stroke.min_span_mm": 5.0,
    # mounting-offset: distinct positions (to 0.1 mm) and their span (mm)
    "kind.shaker-stroke.offset_min_positions": 5,
    "kind.shaker-stroke.offset_min_span_mm": 30.0,
    # accelerometer-lowpass: distinct speeds (to 1 rad/s) and the ratio of the largest to the smallest
    "kind.shaker-stroke.lowpass_min_speeds": 3,
    "kind.shaker-stroke.lowpass_min_speed_ratio": 1.5,
})

_MM_PER_M = 1e3
_X = "the carriage position x"
_OMEGA = "the shaker speed omega"

#: The nominal model's searched parameters: the scale 1 / (1 - a_x) and the bias of (5.49).
NOMINAL = ParameterSpace((
    Parameter("inv_scale", 1e-3, 1e3, summary="1 / (1 - ax): the scale of the calibration (5.49)"),
    Parameter("bx_mm", -200.0, 200.0, summary="the bias b_x of the calibration (5.49)"),
))

CAUSES = {
    "mounting-offset": Cause(
        "mounting-offset",
        (Parameter("h_mm", -40.0, 40.0, starts=(-20.0, -5.0, 5.0, 12.0, 20.0, 30.0), no_effect=0.0,
                   summary="offset of the actuator line from the rocker line"),
         Parameter("b_mm", 0.0, 100.0, starts=(33.0, 45.0, 57.0),
                   summary="carriage offset D-G along the rocker (the drawing's is 45 mm)")),
        "the actuator is mounted off the rocker line (thesis Fig. 5.3), so the carriage rides "
        "along the rocker as it swings and the frame amplitude is not proportional to x",
        evidence=("the residual of the approximate linkage follows the carriage position "
                  "(a cubic in x explains {r2[" + _X + "]:.0f} % of it); the exact linkage with the "
                  "actuator {h_mm:.1f} mm off the rocker line (b = {b_mm:.1f} mm) cuts the "
                  "held-out rms error by {reduction_pct:.0f} % (p = {p_value:.1g})")),
    "accelerometer-lowpass": Cause(
        "accelerometer-lowpass",
        (Parameter("fc_Hz", 1.0, math.inf, no_effect=math.inf, negligible=(1e4, math.inf),
                   summary="corner of a first-order low-pass after the accelerometer"),),
        "a low-pass between the frame and the reading attenuates the acceleration "
        "more at higher shaker speed",
        evidence=("the residual falls with shaker speed (a cubic in omega explains "
                  "{r2[" + _OMEGA + "]:.0f} % of it); a first-order low-pass at "
                  "{fc_Hz:.1f} Hz cuts the held-out rms error by {reduction_pct:.0f} % (p = {p_value:.1g})")),
}

#: ``accelerometer-lowpass`` is searched in q = 1 / fc^2 (1/Hz^2): fc from 1 Hz to no filter.
_LOWPASS_SEARCH = ParameterSpace((Parameter("q_per_Hz2", 0.0, 1.0, starts=(1e-4, 1e-3),
                                            summary="1 / fc^2 of the low-pass"),))


def _corner_hz(q):
    return 1 / math.sqrt(q) if q > 0 else math.inf


class ShakerStroke(TableKind):
    """The ``shaker-stroke`` kind: the approximate linkage calibrated by (5.49), and its causes.

    Parameters
    ----------
    geometry : ShakerGeometry
        The drawing's linkage (Table 6.1): r_d / r_A of the nominal model, and the
        linkage the ``mounting-offset`` cause changes ``h`` and ``b`` of.
    """

    name = "shaker-stroke"
    nominal_parameters = ("ax", "bx_mm")
    causes = CAUSES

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
        lo, hi = config.get("kind.shaker-stroke.x_min_mm"), config.get("kind.shaker-stroke.x_max_mm")
        if x.min() < lo or x.max() > hi:
            raise NotIdentifiable(f"{where}: carriage positions {x.min():.4g}..{x.max():.4g} mm lie outside "
                                  f"{lo:g}..{hi:g} mm, beyond the shaker's stroke (about 5..105 mm, eq. 5.30)")
        if np.unique(np.round(x, 6)).size < 2:
            raise NotIdentifiable(f"{where}: a single carriage position cannot identify ax and bx_mm")
        span = config.get("kind.shaker-stroke.min_span_mm")
        if np.ptp(x) < span:
            raise NotIdentifiable(f"{where}: the carriage positions span {np.ptp(x):.2g} mm; "
                                  f"at least {span:g} mm are needed to identify ax and bx_mm")
        # judged in the displacement amplitude at the fundamental, a / omega^2 in mm
        # (the quantity of thesis Fig. 6.3): the carriage-position error then weighs
        # the same at every speed
        return {"x": x, "omega": w, "a": a, "y": _MM_PER_M * a / w**2}

    def not_identifiable(self, cause, data):
        if cause == "mounting-offset":
            nx = np.unique(np.round(data["x"], 1)).size
            need = config.get("kind.shaker-stroke.offset_min_positions")
            if nx < need:
                return f"the record has {nx} distinct carriage positions; the linkage needs at least {need}"
            span = config.get("kind.shaker-stroke.offset_min_span_mm")
            if np.ptp(data["x"]) < span:
                return f"the carriage positions span less than {span:g} mm"
        if cause == "accelerometer-lowpass":
            w = data["omega"]
            nw = np.unique(np.round(w, 0)).size
            need = config.get("kind.shaker-stroke.lowpass_min_speeds")
            ratio = config.get("kind.shaker-stroke.lowpass_min_speed_ratio")
            if nw < need or w.max() / w.min() < ratio:
                return (f"the record has {nw} distinct speeds spanning a ratio of {w.max() / w.min():.2f}; "
                        f"a low-pass needs at least {need} speeds spanning {ratio:g}")
        return None

    def regressors(self, data):
        return {_X: data["x"], _OMEGA: data["omega"]}

    # -- models -----------------------------------------------------------------------
    def _space(self, causes) -> ParameterSpace:
        if "mounting-offset" in causes:
            space = ParameterSpace((NOMINAL["inv_scale"],)) + CAUSES["mounting-offset"].space
        else:
            space = NOMINAL
        if "accelerometer-lowpass" in causes:
            space = space + _LOWPASS_SEARCH
        return space

    def _predict(self, causes, p, data):
        """The peak acceleration the accelerometer reads, in m/s^2 over omega^2 in mm."""
        x, w = data["x"], data["omega"]
        g = self.geometry
        if "mounting-offset" in causes:
            x_true = x + (p["b_mm"] - g.b)
            amp = fundamental_amplitude(x_true, g.with_(h=p["h_mm"], b=p["b_mm"]),
                                        n_samples=config.get("kind.shaker-stroke.crank_samples"))
        else:
            amp = displacement_amplitude(np.abs(x - p["bx_mm"]), g)
        a = amp * p["inv_scale"] * sensor_gain(w)
        if "accelerometer-lowpass" in causes:
            a = a * lowpass_gain(w, _corner_hz(p["q_per_Hz2"]), 1)
        return a

    def fit(self, causes, data, part=None, start=None) -> FittedModel:
        d = self.subset(data, part)
        x, w, y = d["x"], d["omega"], d["y"]
        space = self._space(causes)
        if start is not None:
            starts = [space.from_internal(start)]
        else:
            # linear start: d = (r_d / r_A) (c1 x + c0), the thesis's regression solved for d
            s = displacement_amplitude(1, self.geometry) * sensor_gain(w)
            (c1, c0), *_ = np.linalg.lstsq(np.column_stack([s * x, s]), y, rcond=None)
            c1 = max(c1, NOMINAL["inv_scale"].lower)
            first = {"inv_scale": c1, "bx_mm": -c0 / c1}
            starts = [{**grid, **{k: v for k, v in first.items() if k in grid}} for grid in space.start_grid()]
        found = multistart_least_squares(lambda p: self._predict(causes, p, d) - y, space, starts)
        p = found.values
        params = {"ax": 1 - 1 / p["inv_scale"]}
        for name in ("bx_mm", "h_mm", "b_mm"):
            if name in p:
                params[name] = p[name]
        if "q_per_Hz2" in p:
            params["fc_Hz"] = float(_corner_hz(p["q_per_Hz2"]))
        model_causes = tuple(causes)
        return FittedModel(model_causes, params, lambda dd, v=dict(p): self._predict(model_causes, v, dd),
                           found.internal)
