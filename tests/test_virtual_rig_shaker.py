"""The virtual shaker: its set-point grid, its noise-free reading, one run's estimate of it."""
import numpy as np
import pytest

from rigtools.physics.accelerometer import sensor_gain
from rigtools.physics.linkage import fundamental_amplitude
from rigtools.rigs.shaker import TABLE_6_1
from rigtools.virtual_rig import Accelerometer, VirtualShaker, operating_grid


def test_operating_grid_keeps_the_accelerometer_in_range():
    x, w = operating_grid()
    planned = x * 9.0 / 207.0 * 1e-3 * w**2
    assert planned.max() <= 0.85 * 4 * 9.80665
    assert (5.0, 30.0) in set(zip(x, w)) and x.size < 21 * 9


def test_reading_at_fundamental_is_the_linkage_times_the_sensor():
    rig = VirtualShaker(accelerometer=Accelerometer(gain=0.9, extra_lowpass_hz=40.0), position_offset_mm=1.5)
    w = 100.0
    got = rig.reading_at_fundamental(50.0, w)
    f = w / (2 * np.pi)
    expected = (0.9 * sensor_gain(w) / np.sqrt(1 + (f / 40.0) ** 2) * 1e-3 * w**2
                * fundamental_amplitude(51.5, TABLE_6_1, n_samples=128))
    assert got == pytest.approx(float(expected), rel=1e-13)


def test_one_run_estimates_the_reading():
    rig = VirtualShaker(run_s=1.0, seed=3)
    w_hat, a_hat = rig.peak_acceleration(60.0, 90.0, np.random.default_rng(3))
    assert w_hat == pytest.approx(90.0, rel=1e-4)
    assert a_hat == pytest.approx(float(rig.reading_at_fundamental(60.0, 90.0)), rel=5e-3)


def test_stroke_experiment_writes_a_record():
    x = np.repeat([20.0, 40.0, 60.0, 80.0], 2)
    rec = VirtualShaker(run_s=0.3, internal_rate_hz=5000.0).stroke_experiment(x, np.tile([50.0, 80.0], 4))
    assert rec.experiment == "shaker-stroke" and len(rec) == 8
    np.testing.assert_allclose(rec["x"], x, atol=0.2)
    assert rec.metadata["run"] == "0.3 s at 1000 Hz per set point"
