"""Fits of the carriage servo: the static velocity and the dead zone (6.5.1), the gray-box k and tau (6.5.2),
and the variable-projection fit of the servo with its non-ideal blocks."""
from pathlib import Path

import numpy as np
import pytest

from rigtools.identification import IdentificationError
from rigtools.identification.search import Parameter, ParameterSpace
from rigtools.identification.servo import (ServoProjection, command_holds, fit_dead_zone, identify_servo,
                                           measurement_noise_variance, projected_parameters, static_velocities)
from rigtools.physics.servo import ServoModel, dead_zone, simulate_servo
from rigtools.records import load_record

DT = 0.01
DATA = Path(__file__).resolve().parents[1] / "data" / "servo"


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


def test_command_holds_finds_the_runs():
    assert command_holds([0, 0, 1, 1, 1, 2, 0, 0], min_samples=2) == [(0, 2), (2, 5), (6, 8)]


def test_static_velocities_and_dead_zone_from_exact_ramps():
    k, u0 = 7.5, 0.45
    levels = np.array([0.2, 0.8, 1.5, 2.5, 3.5, -0.3, -0.9, -1.6, -2.4, -3.0])
    u = np.repeat(levels, 120)
    v = k * dead_zone(u, u0)
    x = 50.0 + np.concatenate([[0.0], np.cumsum(v[:-1] * DT)])
    sv = static_velocities(np.arange(u.size) * DT, u, x)
    np.testing.assert_allclose(sv.u_V, levels)
    np.testing.assert_allclose(sv.v_mm_per_s, k * dead_zone(levels, u0), atol=1e-9)
    dz = fit_dead_zone(sv.u_V, sv.v_mm_per_s)
    assert dz.k_mm_per_Vs == pytest.approx(k, rel=1e-9) and dz.u0_V == pytest.approx(u0, rel=1e-9)
    assert dz.sides["positive"] == pytest.approx((k, u0)) and dz.sides["negative"] == pytest.approx((k, u0))
    assert not dz.moving[0] and not dz.moving[5]  # inside the dead zone
    np.testing.assert_allclose(dz.velocity(levels), sv.v_mm_per_s, atol=1e-9)


def test_dead_zone_standard_errors_are_calibrated():
    rng = np.random.default_rng(1)
    u = np.array([1.0, 1.5, 2.0, 2.5, 3.0, -1.0, -1.5, -2.0, -2.5, -3.0])
    est, se = [], []
    for _ in range(300):
        dz = fit_dead_zone(u, 8.0 * dead_zone(u, 0.6) + rng.normal(0, 0.05, u.size))
        est.append(dz.u0_V)
        se.append(dz.u0_std)
    assert np.std(est) == pytest.approx(np.mean(se), rel=0.15)
    assert abs(np.mean(est) - 0.6) < 4 * np.std(est) / np.sqrt(300)


def test_static_velocity_refusals():
    with pytest.raises(ValueError, match="at least two"):
        static_velocities(np.arange(100) * DT, np.ones(100), np.arange(100.0))
    with pytest.raises(ValueError, match="at least three"):
        fit_dead_zone([1.0, 2.0, 0.1], [8.0, 16.0, 0.0])
    with pytest.raises(ValueError, match="NaN"):
        fit_dead_zone([1.0, 2.0, np.nan], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="increase"):
        static_velocities([0.0, 0.02, 0.01, 0.03], np.ones(4), np.ones(4))


def test_identify_servo_returns_k_and_tau_with_their_errors():
    u = steps(4000, 2)
    x = ServoModel(6.5, 0.11).simulate(u, DT, 40.0) + np.random.default_rng(3).normal(0, 0.01, 4000)
    r = identify_servo(u, x, DT)
    assert r.k_mm_per_Vs == pytest.approx(6.5, abs=4 * r.k_std + 1e-4)
    assert r.tau_s == pytest.approx(0.11, abs=4 * r.tau_std + 1e-5)
    ci = r.confidence_intervals(0.999)
    assert ci["k_mm_per_Vs"][0] < 6.5 < ci["k_mm_per_Vs"][1]
    # delta method: tau = -1/theta1 has the standard error se(theta1) / theta1^2
    assert r.tau_std == pytest.approx(r.fit.std_errors["theta1"] / r.fit.parameters["theta1"] ** 2, rel=1e-9)
    assert r.model == ServoModel(r.k_mm_per_Vs, r.tau_s)


def test_identify_servo_through_a_known_dead_zone():
    u = steps(3000, 4, levels=(-3.0, -1.5, -0.4, 0.4, 1.5, 3.0))
    x = ServoModel(8.0, 0.07).simulate(dead_zone(u, 0.6), DT, 50.0)
    r = identify_servo(u, x, DT, input_dead_zone_V=0.6)
    assert r.k_mm_per_Vs == pytest.approx(8.0, rel=1e-6) and r.tau_s == pytest.approx(0.07, rel=1e-6)
    biased = identify_servo(u, x, DT)
    assert biased.fit.fit_percent < 99.0


def test_identify_servo_refuses_unexciting_records():
    with pytest.raises(IdentificationError, match="constant"):
        identify_servo(np.full(200, 2.0), np.linspace(0, 40, 200), DT)
    with pytest.raises(IdentificationError, match="does not move"):
        identify_servo(steps(200, 5), 50.0 + np.random.default_rng(0).normal(0, 0.01, 200), DT)
    with pytest.raises(IdentificationError, match="inside the dead zone"):
        identify_servo(steps(200, 5, levels=(-0.3, 0.3)), np.linspace(0, 1, 200), DT, input_dead_zone_V=0.5)
    with pytest.raises(ValueError, match="form"):
        identify_servo(steps(200, 5), np.linspace(0, 40, 200), DT, form="bj")


def test_measurement_noise_variance_ignores_the_motion():
    u = steps(5000, 6)
    x = ServoModel(8.0, 0.07).simulate(u, DT, 50.0) + np.random.default_rng(6).normal(0, 0.03, 5000)
    assert measurement_noise_variance(x) == pytest.approx(0.03**2, rel=0.1)


def test_static_record_gives_the_dead_zone():
    rec = load_record(DATA / "static_velocity.csv")
    sv = static_velocities(rec["time"], rec["u"], rec["x"])
    dz = fit_dead_zone(sv.u_V, sv.v_mm_per_s)
    assert dz.u0_V == pytest.approx(0.6, abs=4 * dz.u0_std + 0.002)
    assert dz.k_mm_per_Vs == pytest.approx(8.0, rel=0.005)


def test_projected_parameters_follow_the_homogeneity():
    assert projected_parameters(["tau_s"]) == ("k_mm_per_Vs", "x0_mm", "v0_mm_per_s")
    assert projected_parameters(["tau_s", "u0_V", "v0_mm_per_s"]) == ("k_mm_per_Vs", "x0_mm")
    assert projected_parameters(["k_mm_per_Vs", "tau_s", "width_mm"]) == ("x0_mm",)


def test_projection_recovers_a_planted_servo_with_friction():
    u = steps(2000, 4, levels=(-3.0, -1.5, -0.4, 0.0, 0.4, 1.5, 3.0))
    y = simulate_servo(u, DT, 7.5, 0.08, 40.0, u0_V=0.45)
    space = ParameterSpace((Parameter("tau_s", 0.002, 5.0), Parameter("v0_mm_per_s", -20.0, 20.0),
                            Parameter("u0_V", 0.0, 2.5)))
    problem = ServoProjection(u, y, DT, space)
    z = problem.solve([problem.start({"tau_s": 0.05, "u0_V": 0.3})], 60, 1e-10)
    residual, params = problem.evaluate(z)
    assert params["k_mm_per_Vs"] == pytest.approx(7.5, rel=1e-6)
    assert params["tau_s"] == pytest.approx(0.08, rel=1e-6)
    assert params["u0_V"] == pytest.approx(0.45, rel=1e-6)
    assert params["x0_mm"] == pytest.approx(40.0, abs=1e-6)
    assert np.max(np.abs(residual)) < 1e-5
    # a speed limit is searched per unit gain: the start divides it by k
    limited = ServoProjection(u, y, DT, ParameterSpace((Parameter("tau_s", 0.002, 5.0),
                                                        Parameter("vmax_mm_per_s", 0.03, 9.0))))
    assert limited.start({"k_mm_per_Vs": 8.0, "tau_s": 0.07, "vmax_mm_per_s": 24.0})[1] == pytest.approx(3.0)
