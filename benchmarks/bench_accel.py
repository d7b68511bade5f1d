"""accel_error_pct_*: worst acceleration error over the operating range (x 10-100 mm, omega 30-150 rad/s).

The setpoint rules are calibrated on data/shaker/stroke.csv; the truth is the
virtual rig that wrote it (its accelerometer's noise-free reading).
"""
from pathlib import Path

import numpy as np

from rigtools.diagnosis import diagnose
from rigtools.records import load_record
from rigtools.design.stroke import setpoint_errors
from rigtools.virtual_rig.datasets import STROKE_RIG

DATA = Path(__file__).resolve().parents[1] / "data"


def run(quick: bool = False) -> dict:
    record = load_record(DATA / "shaker" / "stroke.csv")
    errors = setpoint_errors(record, STROKE_RIG.reading_at_fundamental, diagnose(record).extended_parameters)
    return {"accel_error_pct_extended_max": round(float(np.abs(errors["extended"]).max()), 3),
            "accel_error_pct_approximate_max": round(float(np.abs(errors["approximate"]).max()), 2)}
