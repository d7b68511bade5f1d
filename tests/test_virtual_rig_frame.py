"""The virtual frame rig: the shaker's accelerometer in time, the inverter motor's ripple, the
reference exciter, the record writer."""
import numpy as np
import pytest

from rigtools.physics.accelerometer import STANDARD_GRAVITY_M_PER_S2 as G
from rigtools.spectra import estimate_tone
from rigtools.virtual_rig import Accelerometer, VirtualShaker
from rigtools.virtual_rig.frame import FrameRig, InverterMotor, ReferenceExciter, frame_record


def test_frame_rig_is_the_virtual_shaker_when_the_motor_is_steady_and_gravity_is_off():
    shaker = VirtualShaker(run_s=0.5)
    t1, a1 = shaker.frame_acceleration(40.0, 90.0, np.random.default_rng(5))
    t2, a2 = FrameRig(shaker, InverterMotor(), 0.0).frame_acceleration(40.0, 90.0, np.random.default_rng(5))
    assert np.array_equal(t1, t2) and np.array_equal(a1, a2)


def test_inverter_motor_ripples_the_crank_speed_as_specified():
    motor = InverterMotor.slip_beat(100.0, 0.03, 0.02)
    # twice the slip frequency of a four-pole motor: 2 s p omega / (2 pi (1 - s))
    assert motor.ripple_Hz == pytest.approx(2 * 0.03 * 2 * 100.0 / (2 * np.pi * 0.97), rel=1e-12)
    k = np.arange(20001)
    dt = 1e-4
    theta = motor.crank_angle(100.0, k, dt, 0.3)
    speed = np.gradient(theta, dt)
    t = k * dt
    expected = 100.0 * (1 + 0.02 * np.cos(2 * np.pi * motor.ripple_Hz * t))
    np.testing.assert_allclose(speed[1:-1], expected[1:-1], rtol=1e-6)
    with pytest.raises(ValueError, match="depth"):
        InverterMotor(2.0, 0.7)
    with pytest.raises(ValueError, match="ripple_Hz"):
        InverterMotor(0.0, 0.01)


def test_frame_record_reads_gravity_and_the_linkage_and_clips_at_the_range():
    rig = FrameRig(VirtualShaker(seed=3))
    record = rig.record(60.0, 100.0)
    assert record.experiment == "shaker-frame" and record.metadata["sample_rate_hz"] == "1000"
    tone = estimate_tone(record["a"], 1000.0)
    assert tone.offset == pytest.approx(G, abs=0.01)
    assert tone.amplitude == pytest.approx(rig.shaker.reading_at_fundamental(60.0, 100.0), rel=2e-3)
    clipped = rig.record(100.0, 120.0)["a"]
    lsb = rig.shaker.accelerometer.lsb_m_per_s2
    assert clipped.max() == pytest.approx(4 * G, abs=lsb)
    assert np.count_nonzero(clipped >= clipped.max() - 1e-9) > 50


def test_reference_exciter_reads_one_tone_of_the_stroke():
    ex = ReferenceExciter(Accelerometer(gain=0.95), seed=2)
    a = ex.record(1.5, 80.0)["a"]
    tone = estimate_tone(a, 1000.0)
    droop = 1 / np.sqrt(1 + (80.0 / (2 * np.pi) / 100.0) ** 4)
    assert tone.amplitude == pytest.approx(0.95 * 1.5e-3 * 80.0**2 * droop, rel=2e-3)
    assert tone.offset == pytest.approx(0.95 * G, abs=0.01)
    with pytest.raises(ValueError, match="stroke_mm"):
        ex.record(0.0, 80.0)
    with pytest.raises(ValueError, match="omega_rad_s"):
        ex.record(1.0, -80.0)
    with pytest.raises(ValueError, match="omega_rad_s"):
        FrameRig().frame_acceleration(50.0, 0.0, np.random.default_rng(0))


def test_frame_record_rounds_and_names_its_rate():
    t = np.arange(100) / 1000.0 + 4e-7
    a = np.sin(t * 300) + 1.23456789
    rec = frame_record(t, a, 1000.0, title="t")
    assert rec.metadata["sample_rate_hz"] == "1000"
    np.testing.assert_array_equal(rec["time"], np.round(t, 6))
    np.testing.assert_array_equal(rec["a"], np.round(a, 5))
