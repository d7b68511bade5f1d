"""The ``shaker-frame`` kind: its declared causes and numbers, the records it refuses, and a planted
truth of each cause recovered (the hidden-effect tests, tests/test_hidden_frame.py, draw many)."""
import numpy as np
import pytest

from rigtools import config
from rigtools.diagnosis import NotIdentifiable, diagnose
from rigtools.diagnosis.catalogue import Cause
from rigtools.diagnosis.kinds.shaker_frame import CAUSES, MAX_HARMONIC, ShakerFrame
from rigtools.records import make_record
from rigtools.virtual_rig.frame import frame_record


def test_the_causes_are_declared():
    assert set(CAUSES) == {"linkage-overtones", "speed-ripple", "sensor-saturation"}
    assert all(isinstance(c, Cause) for c in CAUSES.values())
    assert CAUSES["speed-ripple"].names == ("ripple_Hz", "depth")
    assert CAUSES["linkage-overtones"].names == tuple(f"A{k}_m_per_s2" for k in range(2, MAX_HARMONIC + 1))
    assert CAUSES["speed-ripple"].is_negligible({"ripple_Hz": 3.0, "depth": 5e-5})
    assert not CAUSES["speed-ripple"].is_negligible({"ripple_Hz": 3.0, "depth": 0.01})
    assert config.defaults["kind.shaker-frame.max_depth"] == 0.45
    assert ShakerFrame().causes is CAUSES


def test_a_planted_ripple_and_overtone_are_recovered():
    # a(t) = 9.8 + 20 cos(theta) + 2 cos(2 theta + 1), theta = w t + (d w / w_r) sin(w_r t)
    fs, n = 1000.0, 3000
    t = np.arange(n) / fs
    w, w_r, d = 100.0, 2 * np.pi * 2.5, 0.02
    theta = w * t + d * w / w_r * np.sin(w_r * t)
    th1, th2 = w * (1 + d * np.cos(w_r * t)), -w * w_r * d * np.sin(w_r * t)
    # the second derivative of -A_k cos(k theta + phi) / (k w)^2
    acc = 9.8
    for k, amp, phi in ((1, 20.0, 0.0), (2, 2.0, 1.0)):
        acc = acc + amp / (k * w) ** 2 * (k**2 * th1**2 * np.cos(k * theta + phi) + k * th2 * np.sin(k * theta + phi))
    acc = acc + np.random.default_rng(3).normal(0, 0.01, n)
    result = diagnose(frame_record(t, acc, fs, title="planted"))
    assert set(result.causes) == {"speed-ripple", "linkage-overtones"}
    p = result.extended_parameters
    assert p["ripple_Hz"] == pytest.approx(2.5, rel=1e-3)
    assert p["depth"] == pytest.approx(0.02, rel=0.02)
    assert p["A2_m_per_s2"] == pytest.approx(2.0, rel=0.01)
    assert p["A_m_per_s2"] == pytest.approx(20.0, rel=1e-3)


def _tone_record(f_hz, n, fs=1000.0, amp=5.0, noise=0.01, seed=0):
    t = np.arange(n) / fs
    a = amp * np.cos(2 * np.pi * f_hz * t) + np.random.default_rng(seed).normal(0, noise, n)
    return frame_record(t, a, fs, title="test")


def test_a_constant_record_is_refused():
    t = np.arange(200) / 1000.0
    record = make_record("shaker-frame", {"time [s]": t, "a [m/s^2]": np.full(200, 9.8)}, sample_rate_hz="1000")
    with pytest.raises(NotIdentifiable, match="constant"):
        diagnose(record)


def test_a_record_of_noise_alone_is_refused():
    t = np.arange(2000) / 1000.0
    a = np.random.default_rng(1).normal(0, 1.0, 2000)
    record = frame_record(t, a, 1000.0, title="noise")
    with pytest.raises(NotIdentifiable, match="no tone stands out"):
        diagnose(record)


def test_a_record_of_too_few_periods_is_refused():
    with pytest.raises(NotIdentifiable, match="periods"):
        diagnose(_tone_record(1.5, 2000))


def test_overtones_above_nyquist_are_not_tested():
    result = diagnose(_tone_record(240.0, 2000))
    assert result.findings == []
    assert any(n.startswith("linkage-overtones not tested") and "Nyquist" not in n and "0.45" in n
               for n in result.notes), result.notes
