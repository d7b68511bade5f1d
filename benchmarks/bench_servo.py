"""servo_fit_seconds, servo_predictor_speedup: the gray-box fit of a long servo record.

A record of 10^5 samples (1000 s at 100 Hz; 2 * 10^4 when quick) is made by the virtual
servo without friction (random command steps, the load torque and the potentiometer's noise
on), and Example 4.1 (output error, theta = (-1/tau, k/tau, x(0))) is fitted to it:
``servo_fit_seconds`` is the wall time of that whole fit.  ``servo_predictor_speedup`` is the
time of one prediction by python-control's ``forced_response`` on the sampled model over the
time of the fit's own lfilter predictor, measured side by side on the same record; the two
predictions must agree to 1e-6 mm before the ratio counts.  The fit must return the rig's k
within 0.5 % and tau within 3 %.
"""
import time

import control as ct
import numpy as np

from rigtools.identification.graybox import _predict
from rigtools.identification.servo import SERVO_OUTPUT_ERROR, identify_servo
from rigtools.physics.servo import ServoModel
from rigtools.virtual_rig.servo import ServoHardware, VirtualServo

DT = 0.01


def run(quick: bool = False) -> dict:
    n = 20_000 if quick else 100_000
    rig = VirtualServo(hardware=ServoHardware.design(dead_zone_V=0.0, velocity_limit_mm_per_s=60.0), seed=41)
    record = rig.random_steps_experiment(n * DT, low_V=0.3, high_V=3.0)
    u, x = record["u"], record["x"]
    t0 = time.perf_counter()
    fit = identify_servo(u, x, DT, form="oe")
    seconds = time.perf_counter() - t0
    if abs(fit.k_mm_per_Vs / 8.0 - 1) > 0.005 or abs(fit.tau_s / 0.07 - 1) > 0.03:
        raise AssertionError(f"servo benchmark: the fit gave k = {fit.k_mm_per_Vs:.4g}, tau = {fit.tau_s:.4g}")

    theta = fit.fit.theta
    model = ServoModel(fit.k_mm_per_Vs, fit.tau_s)
    sampled = ct.c2d(model.state_space(), DT)
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        ours = _predict(SERVO_OUTPUT_ERROR, theta, u[:, None], x, DT, "oe", None)[0]
    t_ours = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    for _ in range(reps):
        peer = np.asarray(ct.forced_response(sampled, U=u, X0=[theta[2], 0.0]).outputs).ravel()
    t_peer = (time.perf_counter() - t0) / reps
    err = float(np.max(np.abs(ours - peer)))
    if err > 1e-6:
        raise AssertionError(f"servo benchmark: the two predictors differ by {err:.3g} mm")
    return {"servo_fit_seconds": round(seconds, 2), "servo_predictor_speedup": round(t_peer / t_ours, 1)}
