"""isolation_ratio_paper_design, isolation_ratio_improved_min_1_10Hz, circle_tracking_error_mm_rms.

The paper's four tests (Section VI) simulated on the virtual platform with the
paper's design (:func:`rigtools.design.vibration.paper_design`; friction
compensation from the identified Stribeck curve): the isolation ratio, lower-base
over upper-base acceleration amplitude at the excitation (for the sweep its
minimum over 3-10 Hz), per test; the paper reports about 4 at 5 Hz (test 3) and
3 at 10 Hz (test 4).  The improved design's smallest isolation over sinusoidal
dwells at 1, 2, ..., 10 Hz (4 m/s^2, 2 m/s^2 at 1 Hz where the table's 50 mm
stroke limits it), which must be at least 10 with the travel within +-100 mm and
the torque within its limit.  The circle's tracking error (test 3, x and z
together, below 2 Hz) in mm rms.  ``quick`` runs the same (it takes ~20 s).
"""
import numpy as np

from rigtools.virtual_rig.campaign import dwell_isolation, run_test
from rigtools.rigs.platform import axis
from rigtools.design.vibration import improved_design


def run(quick: bool = False) -> dict:
    results = {n: run_test(n) for n in (1, 2, 3, 4)}
    f, ratio, travel_mm, torque = dwell_isolation(improved_design, "y")
    p = axis("y")
    if np.max(travel_mm) > 1e3 * p.stroke_m or np.max(torque) > p.torque_max_Nm:
        raise AssertionError(f"improved design leaves the actuator's limits: travel {np.max(travel_mm):.1f} mm, "
                             f"torque {np.max(torque):.2f} N m")
    return {
        "isolation_ratio_paper_design": {
            "test1_y_5Hz": round(results[1].isolation, 2),
            "test2_z_9Hz": round(results[2].isolation, 2),
            "test3_x_5Hz": round(results[3].isolation, 2),
            "test4_sweep_min": round(results[4].isolation, 2),
        },
        "isolation_ratio_improved_min_1_10Hz": round(float(np.min(ratio)), 2),
        "circle_tracking_error_mm_rms": round(results[3].circle_error_mm_rms, 2),
    }
