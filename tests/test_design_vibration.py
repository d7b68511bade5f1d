"""The platform's vibration control, its virtual rig and the paper's tests: numbers."""
import math
import warnings

import numpy as np
import pytest

from rigtools.physics.axis import open_loop_transmissibility
from rigtools.virtual_rig.campaign import TESTS, dwell_isolation, run_test, tone_amplitude
from rigtools.physics.friction import Friction
from rigtools.rigs.platform import axis
from rigtools.design.vibration import PAPER_MU, closed_loop, improved_design, isolation_ratio, mu_for_isolation, notch, paper_design, position_gains, regulator, sensitivity, stability_margins
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.virtual_rig.platform import (PlatformHardware, Sensors, VirtualPlatformAxis, circle_reference,
                                           sine_base, stribeck_torque, sweep_base)

TAU = 2 * math.pi
NO_FRICTION = Friction(0.0, 0.0, 1.35e-3, 0.0, 0.0, 1.35e-3, 4.0)


def _quiet_hw(name, **kw):
    return PlatformHardware(axis(name), friction=NO_FRICTION, torque_noise_Nm=0.0,
                            sensors=Sensors(accel_noise_m_per_s2=0.0), **kw)


def _ratio(run, f, t0=3.0):
    m = run.time >= t0
    return tone_amplitude(run.time[m], run.base_true[m], f) / tone_amplitude(run.time[m], run.top_true[m], f)


def test_regulator_is_eq_12():
    d = paper_design("y")
    R = regulator(d)
    s = 1j * TAU * 5.0
    expected = d.mu_Nm_per_m_s2 * (1 + s / (TAU * 20)) / (1 + s / (TAU * 2))
    assert abs(R(s) - expected) < 1e-12
    assert abs(R(0) - d.mu_Nm_per_m_s2) < 1e-12
    # high-frequency gain mu * f_p / f_z
    assert abs(abs(R(1j * 1e7)) - d.mu_Nm_per_m_s2 * 0.1) < 1e-6


def test_notch_depth_at_its_frequency_and_unity_away():
    N = notch(48.0, depth=0.05, width=0.5)
    assert abs(abs(N(1j * TAU * 48.0)) - 0.1) < 1e-9
    assert abs(abs(N(1j * TAU * 1.0)) - 1) < 2e-3 and abs(abs(N(1j * TAU * 5000.0)) - 1) < 2e-3


def test_conditioning_band():
    H = conditioning(Conditioning(0.2, 60.0))
    assert abs(abs(H(1j * TAU * 60.0)) - 1 / math.sqrt(2)) < 0.02     # Butterworth corner (with the HP ~1)
    assert abs(abs(H(1j * TAU * 5.0)) - 1) < 0.01
    assert abs(abs(H(1j * TAU * 0.2)) - 1 / math.sqrt(2)) < 0.01


def test_position_gains_place_the_rigid_poles():
    for name, f in (("x", 2.0), ("z", 1.0)):
        d = paper_design(name).with_(viscous_compensation=0.0)
        p = axis(name)
        kp, kd = position_gains(d)
        m = p.J_total_kgm2 / p.r_m_per_rad
        k_total = kp + p.balance_stiffness_N_per_m * p.r_m_per_rad
        wn = math.sqrt(k_total / m)
        assert abs(wn / TAU - f) < 1e-9
        assert abs(kd / (2 * m * wn) - 1.1) < 1e-9


def test_design_model_without_control_is_the_open_loop():
    d = paper_design("y").with_(mu_Nm_per_m_s2=0.0, viscous_compensation=0.0)
    cl = closed_loop(d, acceleration_loop=False)
    # with the position loop open too (kp = kd = 0) the closed loop is the drive-off axis
    d0 = d.with_(position_Hz=1e-9, position_damping=0.0)
    T0 = open_loop_transmissibility(axis("y"))
    for f in (2.0, 7.0, 30.0):
        assert abs(isolation_ratio(d0, f, acceleration_loop=False)[0] - 1 / abs(T0(1j * TAU * f))) < 1e-3 * (
            1 / abs(T0(1j * TAU * f)))
    assert np.all(cl.poles().real < 0)


def test_mu_for_isolation_gives_four_at_5Hz_in_the_design_model():
    mu = mu_for_isolation("x")
    assert 0.2 < mu < PAPER_MU
    assert abs(isolation_ratio(paper_design("x", mu=mu), 5.0)[0] - 4.0) < 1e-4


def test_paper_and_improved_designs_are_stable_with_latency():
    for name in "xyz":
        for d in (paper_design(name), improved_design(name)):
            m = stability_margins(d, delay_s=1.5e-3)
            assert m["stable"], (name, d.name, m)
            assert m["gain_margin_dB"] > 2.0
    # and without the notch the paper's gain puts the belt mode out of reach of stability
    assert not stability_margins(paper_design("y", notch_on=False), delay_s=1.5e-3)["stable"]


def test_sensitivity_is_one_over_one_plus_L_and_small_in_band():
    d = paper_design("y")
    S = sensitivity(d, [5.0, 500.0])
    assert S[0] < 0.5
    assert abs(S[1] - 1) < 0.05


def test_stribeck_torque_directional_levels():
    f = axis("x").friction
    assert abs(stribeck_torque(1e-9, f) - f.Ts_pos_Nm) < 1e-6
    assert abs(stribeck_torque(-1e-9, f) + f.Ts_neg_Nm) < 1e-6
    w = 100.0
    assert abs(stribeck_torque(w, f) - (f.Tc_pos_Nm + f.c_pos_Nms * w)) < 1e-9
    assert stribeck_torque(0.0, f) == 0.0


def test_virtual_axis_drive_off_matches_the_linear_transmissibility():
    run = VirtualPlatformAxis(_quiet_hw("y"), None, seed=1).run(4.0, base=sine_base(5.0, 4.0))
    T = open_loop_transmissibility(axis("y"))
    assert abs(_ratio(run, 5.0, 2.0) * abs(T(1j * TAU * 5.0)) - 1) < 0.01


@pytest.mark.parametrize("f", [5.0, 10.0])
def test_virtual_axis_without_friction_matches_the_design_model(f):
    d = paper_design("y")
    run = VirtualPlatformAxis(_quiet_hw("y"), d, seed=1).run(5.0, base=sine_base(f, 4.0))
    lin = isolation_ratio(d, f, delay_s=1.5e-3)[0]
    assert abs(_ratio(run, f) / lin - 1) < 0.03


def test_sine_base_has_the_asked_amplitude_and_keeps_the_table_in_place():
    a = sine_base(5.0, 4.0, ramp_s=1.0)
    t = np.arange(0, 4, 1e-4)
    acc = a(t)
    assert abs(np.max(np.abs(acc[t > 2])) - 4.0) < 0.01
    # the table's speed, integrated from rest, has no mean drift
    v = np.cumsum(acc) * 1e-4
    assert abs(np.mean(v[t > 2])) < 1e-3


def test_sweep_base_amplitude():
    a = sweep_base(3.0, 10.0, 10.0, 6.0)
    t = np.arange(1.0, 10.0, 1e-4)
    assert abs(np.max(np.abs(a(t))) - 6.0) < 0.1


def test_circle_reference_is_a_circle_after_the_ramp():
    x, z = circle_reference(0.075, 8.0, "x"), circle_reference(0.075, 8.0, "z")
    t = np.linspace(2.5, 12, 500)
    assert np.allclose(np.hypot(x(t), z(t)), 0.075, atol=1e-12)
    assert abs(x(0.0)) < 1e-12 and abs(z(0.0)) < 1e-12


def test_run_test_refuses_unknown_test():
    with pytest.raises(ValueError, match="tests 1-4"):
        run_test(5)


@pytest.fixture(scope="module")
def paper_results():
    return {n: run_test(n) for n in TESTS}


def test_paper_test3_reproduces_four_times(paper_results):
    assert abs(paper_results[3].isolation - 4.0) < 0.4


def test_paper_test4_about_three_at_10Hz(paper_results):
    f, ratio = paper_results[4].sweep
    at10 = ratio[np.argmin(np.abs(f - 10.0))]
    assert 2.6 < at10 < 3.6
    # isolation falls with frequency across the sweep, as the paper's Fig. 19
    assert ratio[0] > ratio[-1]


def test_paper_tests_stay_in_the_actuator_limits(paper_results):
    for r in paper_results.values():
        for run in r.runs.values():
            assert not run.stroke_exceeded
            assert run.saturated_fraction == 0.0


def test_circle_followed_within_a_few_mm(paper_results):
    assert paper_results[3].circle_error_mm_rms < 4.0


def test_improved_design_isolates_ten_times_over_1_to_10Hz():
    f, ratio, travel_mm, torque = dwell_isolation(improved_design, "y")
    assert np.min(ratio) >= 10.0, np.round(ratio, 1)
    assert np.max(travel_mm) < 100.0
    assert np.max(torque) < axis("y").torque_max_Nm
