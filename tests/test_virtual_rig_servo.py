"""The virtual carriage servo: its DC motor and back-EMF servo give the behaviour they were designed for,
backlash, delay and polarity, the records written as the rig computer would, and the controllers."""
import numpy as np
import pytest
from scipy.linalg import expm

from rigtools.identification.servo import identify_servo
from rigtools.rigs.servo import DAQ_LSB_V, POSITION_OFFSET_MM, POTENTIOMETER_B_S_MM, POTENTIOMETER_K_S_MM_PER_V
from rigtools.virtual_rig.servo import OpenLoop, PController, Potentiometer, ServoHardware, VirtualServo

DT = 0.01


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


HW = ServoHardware.design()


def quiet(hw=HW, **kw):
    return VirtualServo(hardware=hw.with_(load_torque_rms_Nm=0.0), potentiometer=Potentiometer(noise_V=0.0),
                        **kw)


def test_design_gives_the_behaviour_asked_for():
    hw = ServoHardware.design(6.0, 0.09, dead_zone_V=0.4, velocity_limit_mm_per_s=30.0)
    assert hw.static_gain_mm_per_Vs == pytest.approx(6.0, rel=1e-12)
    assert hw.equivalent_tau_s == pytest.approx(0.09, rel=1e-9)
    assert hw.dead_zone_V == pytest.approx(0.4, rel=1e-12)
    assert hw.velocity_limit_mm_per_s == pytest.approx(30.0, rel=1e-12)
    with pytest.raises(ValueError, match="tau_s"):
        ServoHardware.design(tau_s=1e-5)
    with pytest.raises(ValueError, match="dead_zone_V"):
        ServoHardware.design(dead_zone_V=-0.1)


def _velocity(rig, u, seconds=2.5, start_mm=20.0):
    n = int(seconds / DT)
    rec = rig.with_(start_mm=start_mm).run(OpenLoop(np.full(n, u)), seconds)
    t, x = rec["time"], rec["x"]
    return np.polyfit(t[n // 2:], x[n // 2:], 1)[0]


def test_the_rig_has_the_static_velocity_its_physics_says():
    rig = quiet()
    for u in (1.0, 2.0, 3.5):
        assert _velocity(rig, u) == pytest.approx(8.0 * (u - 0.6), rel=2e-3)
    assert _velocity(rig, -2.0, start_mm=95.0) == pytest.approx(-8.0 * 1.4, rel=2e-3)
    assert abs(_velocity(rig, 0.4)) < 0.05          # inside the dead zone: a creep at most
    assert _velocity(rig, 9.0, seconds=2.0, start_mm=10.0) == pytest.approx(40.0, rel=2e-3)  # the rails


def test_the_rigs_step_response_is_first_order_with_the_designed_lag():
    hw = ServoHardware.design(dead_zone_V=0.0)
    rig = quiet(hw, start_mm=10.0)
    u = np.r_[np.zeros(20), np.full(150, 2.0)]
    x = rig.run(OpenLoop(u), len(u) * DT)["x"]
    r = identify_servo(u, x, DT)
    assert r.k_mm_per_Vs == pytest.approx(8.0, rel=5e-3) and r.tau_s == pytest.approx(0.07, rel=0.02)


def test_backlash_delay_and_polarity_in_the_rig():
    hw = ServoHardware.design(dead_zone_V=0.0)
    u = np.r_[np.full(100, 2.0), np.full(100, -2.0)]
    base = quiet(hw).run(OpenLoop(u), 2.0)["x"]
    gap = quiet(hw.with_(backlash_mm=1.5)).run(OpenLoop(u), 2.0)["x"]
    # the carriage starts in the middle of the gap: it trails the screw by half the gap going
    # out, and leads it by half the gap coming back, after the screw has crossed the gap
    assert gap[99] - base[99] == pytest.approx(-0.75, abs=0.02)
    assert gap[-1] - base[-1] == pytest.approx(0.75, abs=0.02)
    late = quiet(hw.with_(delay_s=0.1)).run(OpenLoop(u), 2.0)["x"]
    np.testing.assert_allclose(late[10:90], base[:80], atol=0.01)
    slow = quiet(hw.with_(negative_gain_ratio=0.5)).run(OpenLoop(-u), 2.0)["x"]
    d_base = quiet(hw).run(OpenLoop(-u), 2.0)["x"]
    assert (slow[99] - slow[0]) == pytest.approx(0.5 * (d_base[99] - d_base[0]), rel=0.01)


def test_internal_step_does_not_change_the_record():
    u = steps(400, 7, levels=(-3.0, -1.0, 0.0, 0.5, 1.0, 3.0))
    coarse = quiet(steps_per_sample=10).run(OpenLoop(u), 4.0)["x"]
    fine = quiet(steps_per_sample=40).run(OpenLoop(u), 4.0)["x"]
    assert np.max(np.abs(coarse - fine)) < 0.02


def test_records_are_written_as_the_rig_computer_would():
    rec = VirtualServo(seed=3).run(OpenLoop(np.r_[np.zeros(50), np.full(50, 12.0)]), 1.0, title="t")
    assert rec.experiment == "servo" and rec.columns == ["time [s]", "u [V]", "x [mm]"]
    assert rec.metadata["sample_rate_hz"] == "100" and rec.sample_rate_hz == 100.0
    assert rec["u"].max() == pytest.approx(10.0, abs=1e-4)  # the DAQ's range
    assert rec["x"][0] == pytest.approx(55.0, abs=0.1)       # x = 5 mm + x_s (5.30)
    reading = (rec["x"] - POSITION_OFFSET_MM - POTENTIOMETER_B_S_MM) / POTENTIOMETER_K_S_MM_PER_V
    steps_ = np.diff(np.unique(np.round(reading / DAQ_LSB_V, 6)))
    assert np.allclose(steps_, np.round(steps_), atol=0.01)   # 16-bit steps of the potentiometer


def test_random_steps_keep_the_carriage_in_the_stroke():
    rec = VirtualServo(seed=4).random_steps_experiment(30.0, high_V=4.0)
    assert 5.0 < rec["x"].min() and rec["x"].max() < 105.0
    moving = VirtualServo(seed=4).random_steps_experiment(30.0, low_V=1.2, keep_direction=True,
                                                          zero_fraction=0.0)
    assert np.count_nonzero(np.diff(np.sign(moving["u"]))) <= 8


def test_compensation_removes_the_steady_error_of_p_control():
    r = lambda t: 60.0  # noqa: E731
    rig = VirtualServo(seed=5, start_mm=50.0)
    plain = rig.run(PController(r, 0.3), 5.0)["x"]
    comp = rig.run(PController(r, 0.3, compensation_V=0.6), 5.0)["x"]
    assert np.mean(60.0 - plain[-100:]) == pytest.approx(0.6 / 0.3, rel=0.05)  # u0 / K_c
    assert abs(np.mean(60.0 - comp[-100:])) < 0.1


def test_rig_refusals():
    with pytest.raises(ValueError, match="duration_s"):
        VirtualServo().run(OpenLoop([0.0]), -1.0)
    with pytest.raises(ValueError, match="outside the stroke"):
        VirtualServo(start_mm=200.0).run(OpenLoop(np.zeros(10)), 0.1)
    with pytest.raises(ValueError, match="returned"):
        VirtualServo().run(lambda n, t, x: float("nan"), 0.1)
    with pytest.raises(ValueError, match="gain_V_per_mm"):
        PController(lambda t: 0.0, 0.0)


def test_the_discretisation_is_the_zero_order_hold_of_the_loop():
    rig = VirtualServo()
    a, bm = rig.hardware._loop_matrices()
    h = 1e-4
    phi, gam = rig._discretised(h)
    np.testing.assert_allclose(phi, expm(a * h), rtol=1e-12, atol=1e-15)
    # Gamma = int_0^h e^(A s) ds B, by the trapezoid rule on a fine grid
    s = np.linspace(0.0, h, 2001)
    integral = np.trapezoid(np.array([expm(a * si) @ bm for si in s]), s, axis=0)
    np.testing.assert_allclose(gam, integral, rtol=1e-6, atol=1e-12)


def test_p_control_compensation_is_the_chapters():
    ctrl = PController(lambda t: 60.0, 0.3, compensation_V=0.6)
    assert ctrl(0, 0.0, 50.0) == pytest.approx(0.3 * 10.0 + 0.6)
    assert ctrl(0, 0.0, 70.0) == pytest.approx(-0.3 * 10.0 - 0.6)
    assert ctrl(0, 0.0, 60.0) == 0.0
