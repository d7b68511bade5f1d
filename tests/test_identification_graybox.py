"""Gray-box identification (thesis 4.3.2, Examples 4.1 and 4.2): planted parameters, the predictors
against python-control, the covariance against Monte Carlo, the Kalman gains, refusals."""
import time

import control as ct
import numpy as np
import pytest
from scipy import linalg

from rigtools.identification import (GrayBoxModel, IdentificationError, continuous_kalman_gain, fit_graybox,
                                     sampled_kalman_gain, sampled_noise_covariance)
from rigtools.identification.graybox import _filter_outputs
from rigtools.diagnosis.statistics import whiteness
from rigtools.identification.servo import SERVO_INNOVATIONS, SERVO_OUTPUT_ERROR
from rigtools.physics.servo import ServoModel

K, TAU, X0, DT = 8.0, 0.07, 50.0, 0.01
THETA = np.array([-1 / TAU, K / TAU, X0])


def steps(n, seed, levels=(-2.0, -1.0, 1.0, 2.0), hold=40):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


def servo_output(u, k=K, tau=TAU, x0=X0):
    return ServoModel(k, tau).simulate(u, DT, x0)


def test_noise_free_record_gives_the_planted_parameters_exactly():
    u = steps(3000, 0)
    fit = fit_graybox(SERVO_OUTPUT_ERROR, u, servo_output(u), DT, [-10.0, 100.0, 49.0])
    np.testing.assert_allclose(fit.theta, THETA, rtol=1e-7)
    assert fit.fit_percent > 99.9999
    assert fit.kalman_gain is None and fit.form == "oe"
    assert fit.parameters == {n: float(v) for n, v in zip(fit.names, fit.theta)}


def test_output_error_predictor_is_the_simulation_python_control_computes():
    u = steps(500, 1)
    sysd = ct.c2d(ServoModel(K, TAU).state_space(), DT)
    ref = ct.forced_response(sysd, U=u, X0=[X0, 0.0]).outputs
    np.testing.assert_allclose(servo_output(u), ref, rtol=0, atol=1e-9)


def test_filter_outputs_of_a_third_order_system_with_an_initial_state():
    rng = np.random.default_rng(2)
    a = np.array([[0.9, 0.1, 0.0], [-0.05, 0.8, 0.2], [0.0, -0.1, 0.7]])
    b = rng.normal(size=(3, 2))
    c = rng.normal(size=(1, 3))
    d = np.array([[0.3, -0.1]])
    x0 = rng.normal(size=3)
    u = rng.normal(size=(400, 2))
    ref = np.asarray(ct.forced_response(ct.ss(a, b, c, d, True), U=u.T, X0=x0).outputs).ravel()
    out = _filter_outputs(a, [b[:, 0], b[:, 1]], c, d[0], x0, [u[:, 0], u[:, 1]])
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-10)


def test_standard_errors_match_the_spread_over_repeated_noise():
    # white noise on a fixed design: sigma^2 (J^T J)^-1 is the covariance of the estimate
    u = steps(1500, 3)
    clean = servo_output(u)
    rng = np.random.default_rng(4)
    est, se, covered = [], [], 0
    for _ in range(40):
        fit = fit_graybox(SERVO_OUTPUT_ERROR, u, clean + rng.normal(0, 0.05, u.size), DT, THETA * 1.05)
        est.append(fit.theta)
        se.append([fit.std_errors[n] for n in fit.names])
        ci = fit.confidence_intervals(0.95)
        covered += all(ci[n][0] <= t <= ci[n][1] for n, t in zip(fit.names, THETA))
    est, se = np.array(est), np.mean(se, axis=0)
    np.testing.assert_allclose(np.std(est, axis=0, ddof=1), se, rtol=0.3)
    assert np.all(np.abs(est.mean(axis=0) - THETA) < 4 * se / np.sqrt(len(est)) + 1e-9)
    assert covered >= 33  # 95 % intervals, 40 trials (binomial 5 % tail: 34)


def test_the_interval_is_symmetric_in_the_parameter_and_widens_with_the_level():
    u = steps(800, 5)
    fit = fit_graybox(SERVO_OUTPUT_ERROR, u, servo_output(u) + np.random.default_rng(5).normal(0, 0.02, 800), DT,
                      THETA)
    c90, c99 = fit.confidence_intervals(0.90), fit.confidence_intervals(0.99)
    for n, t in fit.parameters.items():
        assert c90[n][0] - t == pytest.approx(t - c90[n][1])
        assert c99[n][0] < c90[n][0] < t < c90[n][1] < c99[n][1]
    with pytest.raises(ValueError, match="level"):
        fit.confidence_intervals(1.5)


def test_sampled_noise_covariance_by_quadrature():
    a = np.array([[0.0, 1.0], [0.0, -1 / TAU]])
    r1 = np.diag([0.3, 2.0])
    s = np.linspace(0.0, DT, 2001)
    vals = np.array([linalg.expm(a * si) @ r1 @ linalg.expm(a * si).T for si in s])
    quad = np.trapezoid(vals, s, axis=0)
    np.testing.assert_allclose(sampled_noise_covariance(a, r1, DT), quad, rtol=1e-6, atol=1e-14)


def test_sampled_kalman_gain_is_the_predictor_gain_of_the_riccati_solution():
    a = np.array([[0.0, 1.0], [0.0, -1 / TAU]])
    c = np.array([[1.0, 0.0]])
    r1, r2 = np.diag([1e-3, 2.0]), 9e-4
    phi = linalg.expm(a * DT)
    q = sampled_noise_covariance(a, r1, DT)
    p = linalg.solve_discrete_are(phi.T, c.T, q, np.array([[r2]]))
    expected = phi @ p @ c.T / (c @ p @ c.T + r2)
    np.testing.assert_allclose(sampled_kalman_gain(a, c, r1, r2, DT), expected.ravel(), rtol=1e-8)


def test_thesis_route_approaches_the_sampled_gain_as_the_sample_shrinks():
    # (4.14)-(4.15) with R2 read as an intensity R2 T, carried over one sample by (4.9)
    a = np.array([[0.0, 1.0], [0.0, -1 / TAU]])
    c = np.array([[1.0, 0.0]])
    r1, r2 = np.diag([1e-3, 2.0]), 9e-4
    errors = []
    for dt in (0.01, 0.001, 0.0001):
        k_cont, k_49 = continuous_kalman_gain(a, c, r1, r2, dt)
        p = linalg.solve_continuous_are(a.T, c.T, r1, np.array([[r2 * dt]]))
        np.testing.assert_allclose(k_cont, (p @ c.T).ravel() / (r2 * dt), rtol=1e-8)
        errors.append(np.max(np.abs(k_49 / sampled_kalman_gain(a, c, r1, r2, dt) - 1)))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.01


def _innovations_record(n, seed, r1, r2):
    """The discrete innovations model of the sampled servo with process noise on (x, v)."""
    rng = np.random.default_rng(seed)
    a = np.array([[0.0, 1.0], [0.0, -1 / TAU]])
    # the zero-order hold in closed form, e = exp(-T / tau) (the record is the test's own)
    e = np.exp(-DT / TAU)
    phi = np.array([[1.0, TAU * (1.0 - e)], [0.0, e]])
    gamma = np.array([[K * (DT - TAU * (1.0 - e))], [K * (1.0 - e)]])
    q = sampled_noise_covariance(a, r1, DT)
    w = rng.multivariate_normal(np.zeros(2), q, n)
    u = steps(n, seed + 1)
    x = np.array([X0, 0.0])
    y = np.empty(n)
    for i in range(n):
        y[i] = x[0] + np.sqrt(r2) * rng.standard_normal()
        x = phi @ x + gamma[:, 0] * u[i] + w[i]
    return u, y


def test_innovations_form_recovers_process_noise_and_whitens_the_errors():
    r1, r2 = np.diag([1e-4, 4.0]), 4e-4
    u, y = _innovations_record(6000, 7, r1, r2)
    start = [-12.0, 100.0, 49.9, 1e-3, 1.0]
    inn = fit_graybox(SERVO_INNOVATIONS, u, y, DT, start, form="innovations", measurement_noise=r2)
    oe = fit_graybox(SERVO_OUTPUT_ERROR, u, y, DT, start[:3])
    p = inn.parameters
    ci = inn.confidence_intervals(0.99)
    assert ci["theta1"][0] <= -1 / TAU <= ci["theta1"][1]
    assert ci["theta2"][0] <= K / TAU <= ci["theta2"][1]
    assert ci["theta5"][0] <= 4.0 <= ci["theta5"][1]
    assert p["theta5"] == pytest.approx(4.0, rel=0.3)
    assert whiteness(inn.residual).p_value > 0.01       # the innovations are white
    assert whiteness(oe.residual).p_value < 1e-6        # the simulation errors are not
    assert inn.fit_percent_prediction > inn.fit_percent_simulation
    a = np.array([[0.0, 1.0], [0.0, p["theta1"]]])
    np.testing.assert_allclose(inn.kalman_gain, sampled_kalman_gain(
        a, [[1.0, 0.0]], np.diag([p["theta4"], p["theta5"]]), r2, DT), rtol=1e-6)


def test_a_noise_intensity_driven_to_zero_is_reported_at_its_limit():
    r1, r2 = np.diag([0.0, 4.0]), 4e-4
    u, y = _innovations_record(3000, 8, r1, r2)
    inn = fit_graybox(SERVO_INNOVATIONS, u, y, DT, [-12.0, 100.0, 49.9, 1e-9, 1.0], form="innovations",
                      measurement_noise=r2)
    assert inn.at_limit == ("theta4",)
    assert inn.parameters["theta4"] < 1e-12 and np.isnan(inn.std_errors["theta4"])
    assert all(np.isnan(inn.confidence_intervals()["theta4"]))
    assert "theta4 = " in inn.table() and "lower limit" in inn.table()
    assert inn.parameters["theta5"] == pytest.approx(4.0, rel=0.3)  # the others keep their intervals
    assert np.isfinite(inn.std_errors["theta5"])


def test_a_long_record_is_fitted_quickly():
    u = steps(100_000, 9)
    y = servo_output(u) + np.random.default_rng(9).normal(0, 0.01, u.size)
    t0 = time.process_time()
    fit = fit_graybox(SERVO_OUTPUT_ERROR, u, y, DT, [-10.0, 100.0, 49.0])
    assert time.process_time() - t0 < 30.0
    assert -fit.parameters["theta2"] / fit.parameters["theta1"] == pytest.approx(K, rel=1e-4)


# --- refusals -------------------------------------------------------------------------------

def _model_product():
    # k and a second gain enter only as their product: not separately identifiable
    return GrayBoxModel(lambda th: ([[0.0, 1.0], [0.0, -1 / TAU]], [[0.0], [th[0] * th[1] / TAU]], [[1.0, 0.0]],
                                    [[0.0]]), ("k1", "k2"))


@pytest.mark.parametrize("bad, message", [
    (dict(y=np.zeros((10, 2))), "one-dimensional"),
    (dict(u=np.ones(50)), "samples but y has"),
    (dict(y_nan=True), "NaN"),
    (dict(n=15), "too few"),
    (dict(y_const=True), "constant"),
    (dict(dt=0.0), "positive"),
    (dict(theta0=[1.0]), "theta0 has 1"),
    (dict(form="arx"), "form must be"),
])
def test_bad_data_is_refused(bad, message):
    n = bad.get("n", 300)
    u = steps(n, 10)
    y = servo_output(u)
    if "y" in bad:
        y = bad["y"]
    if "u" in bad:
        u = bad["u"]
    if bad.get("y_nan"):
        y = y.copy()
        y[7] = np.nan
    if bad.get("y_const"):
        y = np.full(n, 3.0)
    with pytest.raises(ValueError, match=message):
        fit_graybox(SERVO_OUTPUT_ERROR, u, y, bad.get("dt", DT), bad.get("theta0", THETA),
                    form=bad.get("form", "oe"))


def test_zero_input_names_what_cannot_be_identified():
    y = 50.0 + np.random.default_rng(11).normal(0, 0.01, 400)
    with pytest.raises(IdentificationError, match="theta1, theta2, theta3"):
        fit_graybox(SERVO_OUTPUT_ERROR, np.zeros(400), y, DT, THETA)


def test_parameters_that_enter_only_together_are_named():
    u = steps(600, 12)
    y = servo_output(u, x0=0.0)
    with pytest.raises(IdentificationError, match="k1, k2"):
        fit_graybox(_model_product(), u, y, DT, [2.0, 3.0])


def test_innovations_form_needs_the_measurement_noise():
    u = steps(300, 13)
    with pytest.raises(ValueError, match="R2"):
        fit_graybox(SERVO_INNOVATIONS, u, servo_output(u), DT, [-14.0, 110.0, 50.0, 1e-3, 1.0], form="innovations")
    with pytest.raises(ValueError, match="process_noise"):
        fit_graybox(SERVO_OUTPUT_ERROR, u, servo_output(u), DT, THETA, form="innovations", measurement_noise=1e-4)
