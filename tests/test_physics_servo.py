"""The carriage servo's physics: (5.37) sampled by the zero-order hold, its simulation, the static dead zone
and its compensation, and the non-ideal blocks against fine integrations and closed forms."""
import math

import control as ct
import numpy as np
import pytest

from rigtools.physics.servo import (SampledServo, ServoModel, compensate_dead_zone, dead_zone, play_operator,
                                    simulate_servo)
from rigtools.rigs.servo import SERVO_NOMINAL

DT = 0.01


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


def test_zoh_is_the_closed_form_and_python_controls():
    for k, tau, dt in ((8.0, 0.07, 0.01), (3.0, 0.2, 0.05), (12.0, 0.01, 0.001)):
        phi, gamma = ServoModel(k, tau).discrete(dt)
        a = np.exp(-dt / tau)
        np.testing.assert_allclose(phi, [[1.0, tau * (1 - a)], [0.0, a]], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(gamma.ravel(), [k * (dt - tau * (1 - a)), k * (1 - a)], rtol=1e-9)
        d = ct.c2d(ServoModel(k, tau).state_space(), dt)
        np.testing.assert_array_equal(phi, d.A)
        np.testing.assert_array_equal(gamma, d.B)


def test_simulation_equals_forced_response_with_initial_velocity():
    u = steps(700, 0)
    m = ServoModel(7.0, 0.09)
    ref = ct.forced_response(ct.c2d(m.state_space(), DT), U=u, X0=[20.0, 3.0]).outputs
    np.testing.assert_allclose(m.simulate(u, DT, 20.0, 3.0), np.asarray(ref).ravel(), rtol=0, atol=1e-9)


def test_ramp_asymptote_lags_by_tau():
    # x(t) -> k u (t - tau) for a step from rest: the time constant is the ramp's lag
    u = np.ones(300)
    x = SERVO_NOMINAL.simulate(u, DT)
    t = np.arange(300) * DT
    assert x[-1] == pytest.approx(SERVO_NOMINAL.k_mm_per_Vs * (t[-1] - SERVO_NOMINAL.tau_s), rel=1e-9)


def test_dead_zone_and_its_compensation_are_inverse():
    u = np.linspace(-9.0, 9.0, 181)
    np.testing.assert_allclose(dead_zone(compensate_dead_zone(u, 0.6), 0.6), u, atol=1e-12)
    assert dead_zone(0.5, 0.6) == 0.0 and dead_zone(-1.0, 0.6) == pytest.approx(-0.4)


def test_neutral_catalogue_model_is_the_sampled_5_37():
    u = steps(600, 8)
    np.testing.assert_allclose(simulate_servo(u, DT, 8.0, 0.07, 30.0, 2.0),
                               ServoModel(8.0, 0.07).simulate(u, DT, 30.0, 2.0), atol=1e-9)


def test_coulomb_lag_against_a_fine_euler_integration():
    u = steps(800, 9, levels=(-2.5, -1.0, -0.4, 0.0, 0.5, 0.9, 2.0, 3.0))
    x = simulate_servo(u, DT, 8.0, 0.07, 0.0, 0.0, u0_V=0.6)
    f, h, v, pos, out = 8.0 * 0.6, DT / 500, 0.0, 0.0, []
    for un in u:
        out.append(pos)
        w = 8.0 * un
        for _ in range(500):
            if v == 0.0 and abs(w) <= f:
                continue
            s = math.copysign(1.0, v) if v != 0.0 else math.copysign(1.0, w)
            vn = v + h * ((w - f * s) - v) / 0.07
            if v != 0.0 and vn * v < 0.0 and abs(w) <= f:
                vn = 0.0
            pos += 0.5 * h * (v + vn)
            v = vn
    assert np.max(np.abs(x - np.array(out))) < 2e-3
    # steady motion: k (u - u0)
    assert np.diff(simulate_servo(np.full(400, 2.0), DT, 8.0, 0.07, u0_V=0.6))[-1] / DT == pytest.approx(8.0 * 1.4)


def test_speed_limit_and_play_operator():
    u = np.full(300, 5.0)
    x = simulate_servo(u, DT, 8.0, 0.07, vmax_mm_per_s=25.0)
    assert np.diff(x)[-1] / DT == pytest.approx(25.0, rel=1e-9)
    rng = np.random.default_rng(10)
    xm = np.cumsum(rng.normal(0, 0.3, 3000))
    for width in (0.2, 1.0):
        c, ref = xm[0], []
        for xi in xm:
            c = min(max(c, xi - width / 2), xi + width / 2)
            ref.append(c)
        np.testing.assert_allclose(play_operator(xm, width, xm[0]), ref, atol=1e-12)


def test_fractional_delay_against_a_fine_zero_order_hold():
    u = steps(300, 11)
    d = 0.037
    x = simulate_servo(u, DT, 8.0, 0.07, delay_s=d)
    fine = 100
    uf = np.repeat(u, fine)
    shift = int(round(d / DT * fine))
    uf = np.r_[np.full(shift, u[0]), uf[:-shift]]
    ref = ServoModel(8.0, 0.07).simulate(uf, DT / fine)[::fine]
    assert np.max(np.abs(x - ref)) < 1e-3
    u0 = np.r_[np.zeros(10), u]  # before the record the command is taken as its first value
    np.testing.assert_allclose(simulate_servo(u0, DT, 8.0, 0.07, delay_s=0.03)[3:],
                               simulate_servo(u0, DT, 8.0, 0.07)[:-3], atol=1e-9)


def test_asymmetric_gain_scales_negative_commands():
    u = np.r_[np.full(200, -1.0)]
    x = simulate_servo(u, DT, 8.0, 0.07, k_neg_ratio=0.75)
    assert np.diff(x)[-1] / DT == pytest.approx(-6.0, rel=1e-9)


def test_model_refusals_and_forms():
    with pytest.raises(ValueError, match="k_mm_per_Vs must be positive"):
        ServoModel(0.0, 0.07)
    with pytest.raises(ValueError, match="tau_s must be positive"):
        ServoModel(8.0, -1.0)
    with pytest.raises(ValueError, match="dt must be positive"):
        SERVO_NOMINAL.discrete(0.0)
    g = SERVO_NOMINAL.transfer_function()
    assert complex(g(1j)) == pytest.approx(8.0 / (1j * (0.07j + 1.0)), rel=1e-12)  # (5.38)
    np.testing.assert_allclose(np.sort(SERVO_NOMINAL.state_space().poles().real), [-1 / 0.07, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match="u0_V must be non-negative"):
        dead_zone(1.0, -0.1)
    assert compensate_dead_zone(9.8, 0.6, 10.0) == 10.0 and compensate_dead_zone(0.0, 0.6) == 0.0


def test_sampled_servo_steps_the_hold_behind_its_dead_zone():
    plant = SampledServo(SERVO_NOMINAL, DT, dead_zone_V=0.6)
    phi, gamma = SERVO_NOMINAL.discrete(DT)
    state, effective = plant.step(np.array([10.0, 2.0]), 1.5)
    assert effective == pytest.approx(0.9)
    np.testing.assert_allclose(state, phi @ [10.0, 2.0] + gamma.ravel() * 0.9, rtol=1e-15)
    # a long run equals the open-loop simulation of the command after the dead zone
    u = steps(400, 3)
    x, out = np.array([5.0, 0.0]), []
    for un in u:
        out.append(x[0])
        x, _ = plant.step(x, un)
    np.testing.assert_allclose(out, SERVO_NOMINAL.simulate(dead_zone(u, 0.6), DT, 5.0), atol=1e-9)
    with pytest.raises(ValueError, match="dead_zone_V"):
        SampledServo(SERVO_NOMINAL, DT, -0.1)


def test_coulomb_friction_sticks_where_the_stick_rule_holds():
    # at rest, a command within the dead zone does not move the carriage; one beyond it does
    assert np.ptp(simulate_servo(np.full(100, 0.59), DT, 8.0, 0.07, u0_V=0.6)) == 0.0
    assert simulate_servo(np.full(100, 0.61), DT, 8.0, 0.07, u0_V=0.6)[-1] > 0.0
    # a command dropped into the dead zone: the carriage coasts to a stop within a few tau, then stays
    u = np.r_[np.full(100, 2.0), np.full(100, 0.3)]
    x = simulate_servo(u, DT, 8.0, 0.07, u0_V=0.6)
    assert np.ptp(x[130:]) == 0.0 and x[110] > x[100]
    # a command reversed: friction acts by the direction of motion until the stop
    # (tau dv/dt = -w - f - v from v = k (u - u0) stops after tau ln((v + w + f) / (w + f)))
    w, f, v = 8.0 * 2.0, 8.0 * 0.6, 8.0 * 1.4
    t1 = 0.07 * math.log((v + w + f) / (w + f))
    u = np.r_[np.full(200, 2.0), np.full(100, -2.0)]
    xr = simulate_servo(u, DT, 8.0, 0.07, u0_V=0.6)
    assert np.argmax(xr) == 200 + int(t1 / DT)  # the last sample before the stop
